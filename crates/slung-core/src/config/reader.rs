//! Building a configuration from a [`Value`] tree, and checking one built in Rust.

use super::{
    expected_number, expected_numbers, Choice, Config, Field, Len, Path, Tagged, Value, Visitor,
};
use crate::config::python_float;
use crate::error::{Result, SlungError};

/// Builds a `T` from `value` (a map of its fields; absent fields keep their defaults),
/// checking every field's type and range and the block's own cross-field rules.
pub fn read<T: Config>(value: &Value) -> Result<T> {
    read_at(value, &Path::root())
}

/// As [`read`], for a block that sits at `path` (`plant`): errors name its fields there.
pub fn read_at<T: Config>(value: &Value, path: &Path) -> Result<T> {
    let mut out = T::default();
    let Value::Map(entries) = value else {
        let name = if path.as_str().is_empty() {
            "configuration"
        } else {
            path.as_str()
        };
        return Err(SlungError::invalid(name, value, "a table (dict)"));
    };
    let mut reader = Reader::new(entries, path.clone());
    out.visit(&mut reader)?;
    reader.finish()?;
    out.check(path)?;
    Ok(out)
}

/// Checks a configuration block built in Rust against the rules `read` applies; `path`
/// is where the block sits (`plant`, or the root for a whole run configuration).
pub fn validate<T: Config>(config: &mut T, path: &Path) -> Result<()> {
    config.visit(&mut Validator { path: path.clone() })?;
    config.check(path)
}

struct Reader<'a> {
    entries: &'a [(String, Value)],
    path: Path,
    used: Vec<bool>,
    keys: Vec<&'static str>,
}

impl<'a> Reader<'a> {
    fn new(entries: &'a [(String, Value)], path: Path) -> Self {
        Reader {
            entries,
            path,
            used: vec![false; entries.len()],
            keys: Vec::new(),
        }
    }

    /// The entry for `key`, marked as used, or None when absent.
    fn take(&mut self, key: &'static str) -> Option<&'a Value> {
        self.keys.push(key);
        let i = self.entries.iter().position(|(k, _)| k == key)?;
        self.used[i] = true;
        Some(&self.entries[i].1)
    }

    /// Refuses a key no field claimed.
    fn finish(&self) -> Result<()> {
        match self.used.iter().position(|u| !u) {
            None => Ok(()),
            Some(i) => Err(SlungError::UnknownKey {
                name: self.path.key(&self.entries[i].0).to_string(),
                block: if self.path.as_str().is_empty() {
                    "the configuration".to_string()
                } else {
                    format!("[{}]", self.path)
                },
                allowed: self.keys.join(", "),
            }),
        }
    }

    fn number_from(path: &Path, f: &Field, v: &Value) -> Result<f64> {
        match v.as_number() {
            Some(x) if f.range.contains(x) => Ok(x),
            _ => Err(path.error(v, expected_number(f))),
        }
    }

    /// The numbers of a vector field, each in range; `count` fixes the length.
    fn numbers_from(
        path: &Path,
        f: &Field,
        v: &Value,
        count: Option<usize>,
        len: Len,
    ) -> Result<Vec<f64>> {
        let expected = || expected_numbers(f, count, len);
        let Some(items) = v.items() else {
            return Err(path.error(v, expected()));
        };
        if count.is_some_and(|n| n != items.len()) || (len == Len::NonEmpty && items.is_empty()) {
            return Err(path.error(v, expected()));
        }
        items
            .iter()
            .enumerate()
            .map(|(i, item)| match item.as_number() {
                Some(x) if f.range.contains(x) => Ok(x),
                Some(_) => Err(path.index(i).error(item, expected_number(f))),
                None => Err(path.error(v, expected())),
            })
            .collect()
    }

    fn rows_from(path: &Path, f: &Field, v: &Value, width: Option<usize>) -> Result<Vec<Vec<f64>>> {
        let expected = || match width {
            Some(w) => format!("a list of rows of {w} numbers{}", f.unit_suffix()),
            None => format!("a list of rows of numbers{}", f.unit_suffix()),
        };
        let Some(rows) = v.items() else {
            return Err(path.error(v, expected()));
        };
        rows.iter()
            .enumerate()
            .map(|(i, row)| {
                let row_path = path.index(i);
                let Some(items) = row.items() else {
                    return Err(row_path.error(row, expected()));
                };
                if width.is_some_and(|w| w != items.len()) {
                    return Err(row_path.error(row, expected()));
                }
                items
                    .iter()
                    .enumerate()
                    .map(|(j, item)| match item.as_number() {
                        Some(x) if f.range.contains(x) => Ok(x),
                        _ => Err(row_path.index(j).error(item, expected_number(f))),
                    })
                    .collect()
            })
            .collect()
    }
}

impl Visitor for Reader<'_> {
    fn number(&mut self, f: &Field, value: &mut f64) -> Result<()> {
        if let Some(v) = self.take(f.key) {
            *value = Self::number_from(&self.path.key(f.key), f, v)?;
        }
        Ok(())
    }

    fn numbers<const N: usize>(&mut self, f: &Field, value: &mut [f64; N]) -> Result<()> {
        if let Some(v) = self.take(f.key) {
            let numbers = Self::numbers_from(&self.path.key(f.key), f, v, Some(N), Len::Any)?;
            value.copy_from_slice(&numbers);
        }
        Ok(())
    }

    fn vector(&mut self, f: &Field, value: &mut Vec<f64>, len: Len) -> Result<()> {
        if let Some(v) = self.take(f.key) {
            *value = Self::numbers_from(&self.path.key(f.key), f, v, None, len)?;
        }
        Ok(())
    }

    fn optional_vector(&mut self, f: &Field, value: &mut Option<Vec<f64>>) -> Result<()> {
        match self.take(f.key) {
            None => {}
            Some(Value::Null) => *value = None,
            Some(v) => {
                *value = Some(Self::numbers_from(
                    &self.path.key(f.key),
                    f,
                    v,
                    None,
                    Len::Any,
                )?)
            }
        }
        Ok(())
    }

    fn rows(&mut self, f: &Field, value: &mut Vec<Vec<f64>>) -> Result<()> {
        if let Some(v) = self.take(f.key) {
            *value = Self::rows_from(&self.path.key(f.key), f, v, None)?;
        }
        Ok(())
    }

    fn triples(&mut self, f: &Field, value: &mut Vec<[f64; 3]>) -> Result<()> {
        if let Some(v) = self.take(f.key) {
            let rows = Self::rows_from(&self.path.key(f.key), f, v, Some(3))?;
            *value = rows.iter().map(|r| [r[0], r[1], r[2]]).collect();
        }
        Ok(())
    }

    fn integer(&mut self, f: &Field, value: &mut usize, min: usize, max: usize) -> Result<()> {
        if let Some(v) = self.take(f.key) {
            *value = match v {
                Value::Int(i) if (min as i128..=max as i128).contains(&(*i as i128)) => *i as usize,
                _ => return Err(self.path.key(f.key).error(v, expected_integer(min, max))),
            };
        }
        Ok(())
    }

    fn flag(&mut self, f: &Field, value: &mut bool) -> Result<()> {
        if let Some(v) = self.take(f.key) {
            *value = match v {
                Value::Bool(b) => *b,
                _ => return Err(self.path.key(f.key).error(v, "True or False")),
            };
        }
        Ok(())
    }

    fn choice<E: Choice>(&mut self, f: &Field, value: &mut E) -> Result<()> {
        if let Some(v) = self.take(f.key) {
            *value = match v {
                Value::Str(s) => E::from_name(s),
                _ => None,
            }
            .ok_or_else(|| self.path.key(f.key).error(v, expected_choice(E::NAMES)))?;
        }
        Ok(())
    }

    fn optional_names(&mut self, f: &Field, value: &mut Option<Vec<String>>) -> Result<()> {
        let path = self.path.key(f.key);
        match self.take(f.key) {
            None => {}
            Some(Value::Null) => *value = None,
            Some(v) => {
                let Some(items) = v.items() else {
                    return Err(path.error(v, EXPECTED_NAMES));
                };
                let names = items
                    .iter()
                    .enumerate()
                    .map(|(i, item)| match item {
                        Value::Str(s) => Ok(s.clone()),
                        _ => Err(path.index(i).error(item, "a name (a string)")),
                    })
                    .collect::<Result<_>>()?;
                *value = Some(names);
            }
        }
        Ok(())
    }

    fn table<T: Config>(&mut self, f: &Field, value: &mut T) -> Result<()> {
        let path = self.path.key(f.key);
        if let Some(v) = self.take(f.key) {
            let Value::Map(entries) = v else {
                return Err(path.error(v, "a table (dict)"));
            };
            let mut sub = Reader::new(entries, path.clone());
            value.visit(&mut sub)?;
            sub.finish()?;
        }
        value.check(&path)
    }

    fn optional_table<T: Config>(&mut self, f: &Field, value: &mut Option<T>) -> Result<()> {
        let path = self.path.key(f.key);
        match self.take(f.key) {
            None => {}
            Some(Value::Null) => *value = None,
            Some(v) => {
                let Value::Map(entries) = v else {
                    return Err(path.error(v, "a table (dict), or None"));
                };
                let mut block = value.take().unwrap_or_default();
                let mut sub = Reader::new(entries, path.clone());
                block.visit(&mut sub)?;
                sub.finish()?;
                *value = Some(block);
            }
        }
        if let Some(block) = value {
            block.check(&path)?;
        }
        Ok(())
    }

    fn tagged<T: Tagged>(&mut self, f: &Field, value: &mut T) -> Result<()> {
        let path = self.path.key(f.key);
        if let Some(v) = self.take(f.key) {
            read_tagged(&path, v, value)?;
        }
        value.check(&path)
    }

    fn optional_tagged<T: Tagged>(&mut self, f: &Field, value: &mut Option<T>) -> Result<()> {
        let path = self.path.key(f.key);
        match self.take(f.key) {
            None => {}
            Some(Value::Null) => *value = None,
            Some(v) => {
                let mut block = value.take().unwrap_or_default();
                read_tagged(&path, v, &mut block)?;
                *value = Some(block);
            }
        }
        if let Some(block) = value {
            block.check(&path)?;
        }
        Ok(())
    }
}

/// A tagged block from a map: its `kind` (default: the current one) selects the fields.
fn read_tagged<T: Tagged>(path: &Path, v: &Value, value: &mut T) -> Result<()> {
    let Value::Map(entries) = v else {
        return Err(path.error(v, "a table (dict)"));
    };
    let mut sub = Reader::new(entries, path.clone());
    if let Some(kind) = sub.take("kind") {
        match kind {
            Value::Str(s) if T::KINDS.contains(&s.as_str()) => {
                if s != value.kind() {
                    *value = T::of_kind(s);
                }
            }
            _ => return Err(path.key("kind").error(kind, expected_choice(T::KINDS))),
        }
    }
    value.visit_kind(&mut sub)?;
    sub.finish()
}

/// What an `optional_names` field accepts.
pub(crate) const EXPECTED_NAMES: &str = "a list of names (strings), or None";

pub(crate) fn expected_integer(min: usize, max: usize) -> String {
    if max == usize::MAX {
        format!("an integer >= {min}")
    } else {
        format!("an integer in {min}..={max}")
    }
}

pub(crate) fn expected_choice(names: &[&str]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("'{n}'")).collect();
    format!("one of {}", quoted.join(", "))
}

/// Checks the fields of a configuration built in Rust.
struct Validator {
    path: Path,
}

impl Validator {
    fn within(&self, path: &Path, f: &Field, x: f64) -> Result<()> {
        if f.range.contains(x) {
            Ok(())
        } else {
            Err(path.error(python_float(x), expected_number(f)))
        }
    }

    fn all_within(&self, f: &Field, values: &[f64]) -> Result<()> {
        let path = self.path.key(f.key);
        for (i, &x) in values.iter().enumerate() {
            self.within(&path.index(i), f, x)?;
        }
        Ok(())
    }

    fn nested<R>(
        &mut self,
        key: &str,
        walk: impl FnOnce(&mut Validator) -> Result<R>,
    ) -> Result<R> {
        let mut sub = Validator {
            path: self.path.key(key),
        };
        walk(&mut sub)
    }
}

impl Visitor for Validator {
    fn number(&mut self, f: &Field, value: &mut f64) -> Result<()> {
        self.within(&self.path.key(f.key), f, *value)
    }

    fn numbers<const N: usize>(&mut self, f: &Field, value: &mut [f64; N]) -> Result<()> {
        self.all_within(f, value)
    }

    fn vector(&mut self, f: &Field, value: &mut Vec<f64>, len: Len) -> Result<()> {
        if len == Len::NonEmpty && value.is_empty() {
            return Err(self
                .path
                .key(f.key)
                .error("[]", expected_numbers(f, None, len)));
        }
        self.all_within(f, value)
    }

    fn optional_vector(&mut self, f: &Field, value: &mut Option<Vec<f64>>) -> Result<()> {
        match value {
            Some(v) => self.all_within(f, v),
            None => Ok(()),
        }
    }

    fn rows(&mut self, f: &Field, value: &mut Vec<Vec<f64>>) -> Result<()> {
        let path = self.path.key(f.key);
        for (i, row) in value.iter().enumerate() {
            for (j, &x) in row.iter().enumerate() {
                self.within(&path.index(i).index(j), f, x)?;
            }
        }
        Ok(())
    }

    fn triples(&mut self, f: &Field, value: &mut Vec<[f64; 3]>) -> Result<()> {
        let path = self.path.key(f.key);
        for (i, row) in value.iter().enumerate() {
            for (j, &x) in row.iter().enumerate() {
                self.within(&path.index(i).index(j), f, x)?;
            }
        }
        Ok(())
    }

    fn integer(&mut self, f: &Field, value: &mut usize, min: usize, max: usize) -> Result<()> {
        if (min..=max).contains(value) {
            Ok(())
        } else {
            Err(self
                .path
                .key(f.key)
                .error(*value, expected_integer(min, max)))
        }
    }

    fn flag(&mut self, _f: &Field, _value: &mut bool) -> Result<()> {
        Ok(())
    }

    fn choice<E: Choice>(&mut self, _f: &Field, _value: &mut E) -> Result<()> {
        Ok(())
    }

    fn optional_names(&mut self, _f: &Field, _value: &mut Option<Vec<String>>) -> Result<()> {
        Ok(())
    }

    fn table<T: Config>(&mut self, f: &Field, value: &mut T) -> Result<()> {
        self.nested(f.key, |sub| {
            value.visit(sub)?;
            value.check(&sub.path)
        })
    }

    fn optional_table<T: Config>(&mut self, f: &Field, value: &mut Option<T>) -> Result<()> {
        match value {
            Some(v) => self.table(f, v),
            None => Ok(()),
        }
    }

    fn tagged<T: Tagged>(&mut self, f: &Field, value: &mut T) -> Result<()> {
        self.nested(f.key, |sub| {
            value.visit_kind(sub)?;
            value.check(&sub.path)
        })
    }

    fn optional_tagged<T: Tagged>(&mut self, f: &Field, value: &mut Option<T>) -> Result<()> {
        match value {
            Some(v) => self.tagged(f, v),
            None => Ok(()),
        }
    }
}
