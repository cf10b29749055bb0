//! Plain configuration data, and how a value is shown in an error.

use std::fmt;

/// A configuration value as it arrives from Python, a TOML file or a dict: a tree of
/// plain data. Errors show it as Python would print it.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Null,
    Bool(bool),
    Int(i64),
    Float(f64),
    Str(String),
    List(Vec<Value>),
    /// A numeric array (numpy), row-major, with its shape.
    Array {
        shape: Vec<usize>,
        data: Vec<f64>,
    },
    /// Keys in the order given.
    Map(Vec<(String, Value)>),
    /// Anything else (bytes, a set, an object), by its type name and printed form.
    Other {
        type_name: String,
        repr: String,
    },
}

/// Lists longer than this are shown by their first items and their length.
const SHOWN_ITEMS: usize = 8;

impl Value {
    /// A number given as an integer or a float.
    pub fn as_number(&self) -> Option<f64> {
        match self {
            Value::Float(v) => Some(*v),
            Value::Int(v) => Some(*v as f64),
            _ => None,
        }
    }

    /// The items of a list, or of a one-dimensional array.
    pub fn items(&self) -> Option<Vec<Value>> {
        match self {
            Value::List(items) => Some(items.clone()),
            Value::Array { shape, data } if shape.len() == 1 => {
                Some(data.iter().map(|v| Value::Float(*v)).collect())
            }
            Value::Array { shape, data } if shape.len() == 2 => {
                let width = shape[1];
                Some(
                    (0..shape[0])
                        .map(|r| Value::Array {
                            shape: vec![width],
                            data: data[r * width..(r + 1) * width].to_vec(),
                        })
                        .collect(),
                )
            }
            _ => None,
        }
    }

    /// The numbers of a flat list or one-dimensional array (None if anything else).
    pub fn numbers(&self) -> Option<Vec<f64>> {
        match self {
            Value::Array { shape, data } if shape.len() == 1 => Some(data.clone()),
            Value::List(items) => items.iter().map(Value::as_number).collect(),
            _ => None,
        }
    }

    /// A map's entry, by key.
    pub fn get(&self, key: &str) -> Option<&Value> {
        match self {
            Value::Map(entries) => entries.iter().find(|(k, _)| k == key).map(|(_, v)| v),
            _ => None,
        }
    }
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Null => f.write_str("None"),
            Value::Bool(b) => f.write_str(if *b { "True" } else { "False" }),
            Value::Int(v) => write!(f, "{v}"),
            Value::Float(v) => f.write_str(&python_float(*v)),
            Value::Str(s) => f.write_str(&python_str(s)),
            Value::List(items) => {
                f.write_str("[")?;
                for (i, item) in items.iter().take(SHOWN_ITEMS).enumerate() {
                    if i > 0 {
                        f.write_str(", ")?;
                    }
                    write!(f, "{item}")?;
                }
                if items.len() > SHOWN_ITEMS {
                    write!(f, ", ... ({} items)", items.len())?;
                }
                f.write_str("]")
            }
            Value::Array { shape, data } => {
                if shape.len() == 1 {
                    Value::List(data.iter().map(|v| Value::Float(*v)).collect()).fmt(f)
                } else {
                    let dims: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
                    write!(f, "an array of shape ({})", dims.join(", "))
                }
            }
            Value::Map(entries) => {
                f.write_str("{")?;
                for (i, (k, v)) in entries.iter().take(SHOWN_ITEMS).enumerate() {
                    if i > 0 {
                        f.write_str(", ")?;
                    }
                    write!(f, "{}: {v}", python_str(k))?;
                }
                if entries.len() > SHOWN_ITEMS {
                    write!(f, ", ... ({} items)", entries.len())?;
                }
                f.write_str("}")
            }
            Value::Other { repr, .. } => f.write_str(repr),
        }
    }
}

/// A float as Python's `repr` prints it: shortest round-trip digits, `5.0` for integral
/// values, exponent form (`1e+300`, `1.52e-06`) outside [1e-4, 1e16).
pub fn python_float(v: f64) -> String {
    if v.is_nan() {
        return "nan".to_string();
    }
    if v.is_infinite() {
        return if v > 0.0 { "inf" } else { "-inf" }.to_string();
    }
    let magnitude = v.abs();
    if magnitude == 0.0 || (1e-4..1e16).contains(&magnitude) {
        // Debug prints the shortest round-trip digits, with ".0" for integral values, and
        // switches to exponent form at the same magnitudes as Python.
        return format!("{v:?}");
    }
    let s = format!("{v:e}");
    let (mantissa, exponent) = s.split_once('e').expect("exponent form");
    let exponent: i32 = exponent.parse().expect("integer exponent");
    let sign = if exponent < 0 { '-' } else { '+' };
    format!("{mantissa}e{sign}{:02}", exponent.abs())
}

/// A string as Python's `repr` prints it (single quotes unless it holds one and no
/// double quote).
fn python_str(s: &str) -> String {
    let quote = if s.contains('\'') && !s.contains('"') {
        '"'
    } else {
        '\''
    };
    let mut out = String::with_capacity(s.len() + 2);
    out.push(quote);
    for c in s.chars() {
        match c {
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if c == quote => {
                out.push('\\');
                out.push(c);
            }
            c if (c as u32) < 0x20 || c as u32 == 0x7f => {
                out.push_str(&format!("\\x{:02x}", c as u32));
            }
            c => out.push(c),
        }
    }
    out.push(quote);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_print_as_python_repr_does() {
        for (v, s) in [
            (5.0, "5.0"),
            (0.1, "0.1"),
            (-2.5, "-2.5"),
            (1.52e-6, "1.52e-06"),
            (1e300, "1e+300"),
            (1e16, "1e+16"),
            (1e15, "1000000000000000.0"),
            (0.0001, "0.0001"),
            (0.00015, "0.00015"),
            (9.5e-5, "9.5e-05"),
            (123456789.125, "123456789.125"),
            (-0.0, "-0.0"),
            (f64::NAN, "nan"),
            (f64::NEG_INFINITY, "-inf"),
        ] {
            assert_eq!(python_float(v), s, "{v:?}");
        }
    }

    #[test]
    fn values_print_as_python_does() {
        let v = Value::Map(vec![
            ("mass".into(), Value::Str("5".into())),
            ("tilt".into(), Value::Bool(false)),
            (
                "n".into(),
                Value::List(vec![Value::Int(1), Value::Float(2.0)]),
            ),
            ("x".into(), Value::Null),
        ]);
        assert_eq!(
            v.to_string(),
            "{'mass': '5', 'tilt': False, 'n': [1, 2.0], 'x': None}"
        );
        let long = Value::List((0..20).map(Value::Int).collect());
        assert_eq!(long.to_string(), "[0, 1, 2, 3, 4, 5, 6, 7, ... (20 items)]");
        assert_eq!(Value::Str("it's".into()).to_string(), "\"it's\"");
    }
}
