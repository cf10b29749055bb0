//! The schema as data (every field with its rule, unit and default), and a configuration
//! written back as a [`Value`] tree.

use super::reader::{expected_choice, expected_integer, EXPECTED_NAMES};
use super::{
    expected_number, expected_numbers, Choice, Config, Field, Len, Path, Range, Tagged, Value,
    Visitor,
};
use crate::error::Result;

/// One field of the schema.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldInfo {
    /// Full path, e.g. `plant.vehicle.mass`.
    pub path: String,
    /// `number`, `numbers` (fixed count), `vector`, `optional_vector`, `rows`, `triples`,
    /// `integer`, `flag`, `choice`, `optional_names`, `table`, `optional_table` or
    /// `tagged`.
    pub kind: &'static str,
    /// Allowed values of each number (number-valued kinds).
    pub range: Option<Range>,
    /// Fixed number of values (`numbers`).
    pub count: Option<usize>,
    /// Whether a `vector` must hold at least one value.
    pub non_empty: bool,
    /// Bounds of an `integer`.
    pub integer_bounds: Option<(usize, usize)>,
    /// Allowed names of a `choice`, or the kinds of a `tagged` block.
    pub choices: Vec<&'static str>,
    pub unit: &'static str,
    pub doc: &'static str,
    /// The default value.
    pub default: Value,
    /// What the field accepts, in the words of the error messages.
    pub expected: String,
    /// What each number of a vector or row field accepts (its elements' messages).
    pub expected_each: Option<String>,
    /// For a field of one kind of a tagged block: the path of its `kind` and that kind.
    pub when: Option<(String, &'static str)>,
}

/// Every field of `T`, depth first, with the defaults of `T::default()`.
pub fn schema<T: Config>() -> Vec<FieldInfo> {
    let mut writer = SchemaWriter {
        path: Path::root(),
        when: None,
        out: Vec::new(),
    };
    T::default()
        .visit(&mut writer)
        .expect("describing a schema cannot fail");
    writer.out
}

/// `config` as a [`Value`] map (tagged blocks carry their `kind`).
pub fn to_value<T: Config>(config: &T) -> Value {
    let mut writer = ValueWriter::default();
    // Visiting takes `&mut`; writing changes nothing, so a copy serves.
    config
        .clone()
        .visit(&mut writer)
        .expect("writing a configuration cannot fail");
    Value::Map(writer.entries)
}

struct SchemaWriter {
    path: Path,
    when: Option<(String, &'static str)>,
    out: Vec<FieldInfo>,
}

impl SchemaWriter {
    #[allow(clippy::too_many_arguments)]
    fn push(
        &mut self,
        f: &Field,
        kind: &'static str,
        range: Option<Range>,
        count: Option<usize>,
        default: Value,
        expected: String,
    ) {
        self.out.push(FieldInfo {
            path: self.path.key(f.key).to_string(),
            kind,
            range,
            count,
            non_empty: false,
            integer_bounds: None,
            choices: Vec::new(),
            unit: f.unit,
            doc: f.doc,
            default,
            expected,
            expected_each: range.map(|_| expected_number(f)),
            when: self.when.clone(),
        });
    }

    fn nested(
        &mut self,
        key: &str,
        walk: impl FnOnce(&mut SchemaWriter) -> Result<()>,
    ) -> Result<()> {
        let mut sub = SchemaWriter {
            path: self.path.key(key),
            when: self.when.clone(),
            out: Vec::new(),
        };
        walk(&mut sub)?;
        self.out.extend(sub.out);
        Ok(())
    }
}

fn names_value(names: &Option<Vec<String>>) -> Value {
    names.as_ref().map_or(Value::Null, |names| {
        Value::List(names.iter().cloned().map(Value::Str).collect())
    })
}

fn floats(values: &[f64]) -> Value {
    Value::List(values.iter().map(|v| Value::Float(*v)).collect())
}

fn rows_value<R: AsRef<[f64]>>(rows: &[R]) -> Value {
    Value::List(rows.iter().map(|r| floats(r.as_ref())).collect())
}

impl Visitor for SchemaWriter {
    fn number(&mut self, f: &Field, value: &mut f64) -> Result<()> {
        self.push(
            f,
            "number",
            Some(f.range),
            None,
            Value::Float(*value),
            expected_number(f),
        );
        Ok(())
    }

    fn numbers<const N: usize>(&mut self, f: &Field, value: &mut [f64; N]) -> Result<()> {
        let expected = expected_numbers(f, Some(N), Len::Any);
        self.push(
            f,
            "numbers",
            Some(f.range),
            Some(N),
            floats(value),
            expected,
        );
        Ok(())
    }

    fn vector(&mut self, f: &Field, value: &mut Vec<f64>, len: Len) -> Result<()> {
        let expected = expected_numbers(f, None, len);
        self.push(f, "vector", Some(f.range), None, floats(value), expected);
        if let Some(last) = self.out.last_mut() {
            last.non_empty = len == Len::NonEmpty;
        }
        Ok(())
    }

    fn optional_vector(&mut self, f: &Field, value: &mut Option<Vec<f64>>) -> Result<()> {
        let default = value.as_deref().map_or(Value::Null, floats);
        let expected = format!("{}, or None", expected_numbers(f, None, Len::Any));
        self.push(f, "optional_vector", Some(f.range), None, default, expected);
        Ok(())
    }

    fn rows(&mut self, f: &Field, value: &mut Vec<Vec<f64>>) -> Result<()> {
        let expected = format!("a list of rows of numbers{}", f.unit_suffix());
        self.push(f, "rows", Some(f.range), None, rows_value(value), expected);
        Ok(())
    }

    fn triples(&mut self, f: &Field, value: &mut Vec<[f64; 3]>) -> Result<()> {
        let expected = format!("a list of rows of 3 numbers{}", f.unit_suffix());
        self.push(
            f,
            "triples",
            Some(f.range),
            Some(3),
            rows_value(value),
            expected,
        );
        Ok(())
    }

    fn integer(&mut self, f: &Field, value: &mut usize, min: usize, max: usize) -> Result<()> {
        self.push(
            f,
            "integer",
            None,
            None,
            Value::Int(*value as i64),
            expected_integer(min, max),
        );
        if let Some(last) = self.out.last_mut() {
            last.integer_bounds = Some((min, max));
        }
        Ok(())
    }

    fn flag(&mut self, f: &Field, value: &mut bool) -> Result<()> {
        self.push(
            f,
            "flag",
            None,
            None,
            Value::Bool(*value),
            "True or False".into(),
        );
        Ok(())
    }

    fn choice<E: Choice>(&mut self, f: &Field, value: &mut E) -> Result<()> {
        let default = Value::Str(value.name().to_string());
        self.push(f, "choice", None, None, default, expected_choice(E::NAMES));
        if let Some(last) = self.out.last_mut() {
            last.choices = E::NAMES.to_vec();
        }
        Ok(())
    }

    fn optional_names(&mut self, f: &Field, value: &mut Option<Vec<String>>) -> Result<()> {
        let default = names_value(value);
        self.push(
            f,
            "optional_names",
            None,
            None,
            default,
            EXPECTED_NAMES.into(),
        );
        Ok(())
    }

    fn table<T: Config>(&mut self, f: &Field, value: &mut T) -> Result<()> {
        self.push(f, "table", None, None, Value::Null, "a table (dict)".into());
        self.nested(f.key, |sub| value.visit(sub))
    }

    fn optional_table<T: Config>(&mut self, f: &Field, value: &mut Option<T>) -> Result<()> {
        let default = match value {
            Some(v) => to_value(v),
            None => Value::Null,
        };
        let expected = "a table (dict), or None".to_string();
        self.push(f, "optional_table", None, None, default, expected);
        let mut block = value.clone().unwrap_or_default();
        self.nested(f.key, |sub| block.visit(sub))
    }

    fn tagged<T: Tagged>(&mut self, f: &Field, value: &mut T) -> Result<()> {
        let default = Value::Str(value.kind().to_string());
        self.push(f, "tagged", None, None, default, expected_choice(T::KINDS));
        if let Some(last) = self.out.last_mut() {
            last.choices = T::KINDS.to_vec();
        }
        let kind_path = self.path.key(f.key).key("kind").to_string();
        for &kind in T::KINDS {
            let mut block = T::of_kind(kind);
            let mut sub = SchemaWriter {
                path: self.path.key(f.key),
                when: Some((kind_path.clone(), kind)),
                out: Vec::new(),
            };
            block.visit_kind(&mut sub)?;
            self.out.extend(sub.out);
        }
        Ok(())
    }

    fn optional_tagged<T: Tagged>(&mut self, f: &Field, value: &mut Option<T>) -> Result<()> {
        let mut block = value.clone().unwrap_or_default();
        self.tagged(f, &mut block)?;
        if let Some(last) = self
            .out
            .iter_mut()
            .rev()
            .find(|i| i.path == self.path.key(f.key).as_str())
        {
            last.kind = "optional_tagged";
            last.default = Value::Null;
        }
        Ok(())
    }
}

#[derive(Default)]
struct ValueWriter {
    entries: Vec<(String, Value)>,
}

impl ValueWriter {
    fn put(&mut self, f: &Field, value: Value) -> Result<()> {
        self.entries.push((f.key.to_string(), value));
        Ok(())
    }

    fn block(walk: impl FnOnce(&mut ValueWriter) -> Result<()>) -> Result<Value> {
        let mut sub = ValueWriter::default();
        walk(&mut sub)?;
        Ok(Value::Map(sub.entries))
    }
}

impl Visitor for ValueWriter {
    fn number(&mut self, f: &Field, value: &mut f64) -> Result<()> {
        self.put(f, Value::Float(*value))
    }

    fn numbers<const N: usize>(&mut self, f: &Field, value: &mut [f64; N]) -> Result<()> {
        self.put(f, floats(value))
    }

    fn vector(&mut self, f: &Field, value: &mut Vec<f64>, _len: Len) -> Result<()> {
        self.put(f, floats(value))
    }

    fn optional_vector(&mut self, f: &Field, value: &mut Option<Vec<f64>>) -> Result<()> {
        self.put(f, value.as_deref().map_or(Value::Null, floats))
    }

    fn rows(&mut self, f: &Field, value: &mut Vec<Vec<f64>>) -> Result<()> {
        self.put(f, rows_value(value))
    }

    fn triples(&mut self, f: &Field, value: &mut Vec<[f64; 3]>) -> Result<()> {
        self.put(f, rows_value(value))
    }

    fn integer(&mut self, f: &Field, value: &mut usize, _min: usize, _max: usize) -> Result<()> {
        self.put(f, Value::Int(*value as i64))
    }

    fn flag(&mut self, f: &Field, value: &mut bool) -> Result<()> {
        self.put(f, Value::Bool(*value))
    }

    fn choice<E: Choice>(&mut self, f: &Field, value: &mut E) -> Result<()> {
        self.put(f, Value::Str(value.name().to_string()))
    }

    fn optional_names(&mut self, f: &Field, value: &mut Option<Vec<String>>) -> Result<()> {
        self.put(f, names_value(value))
    }

    fn table<T: Config>(&mut self, f: &Field, value: &mut T) -> Result<()> {
        let v = Self::block(|sub| value.visit(sub))?;
        self.put(f, v)
    }

    fn optional_table<T: Config>(&mut self, f: &Field, value: &mut Option<T>) -> Result<()> {
        match value {
            Some(v) => self.table(f, v),
            None => self.put(f, Value::Null),
        }
    }

    fn tagged<T: Tagged>(&mut self, f: &Field, value: &mut T) -> Result<()> {
        let kind = Value::Str(value.kind().to_string());
        let Value::Map(mut entries) = Self::block(|sub| value.visit_kind(sub))? else {
            unreachable!("a block is a map")
        };
        entries.insert(0, ("kind".to_string(), kind));
        self.put(f, Value::Map(entries))
    }

    fn optional_tagged<T: Tagged>(&mut self, f: &Field, value: &mut Option<T>) -> Result<()> {
        match value {
            Some(v) => self.tagged(f, v),
            None => self.put(f, Value::Null),
        }
    }
}
