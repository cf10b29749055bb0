//! One schema for every configuration block, validated once, in one place.
//!
//! Each configuration struct describes its fields once, in [`Config::visit`]: key, type,
//! allowed range, unit and meaning. Four visitors walk that description:
//! - [`read`] builds the struct from a [`Value`] tree (what Python, a TOML file or a dict
//!   gives), checking type and range of every field as it goes and refusing unknown keys;
//! - [`validate`] checks a struct built in Rust against the same rules;
//! - [`schema`] lists every field with its path, rule, unit, default and meaning (exported
//!   to Python, whose parameter classes check their own fields with it);
//! - [`to_value`] writes a struct back as a [`Value`] tree (the defaults, a normalised
//!   configuration).
//!
//! Every error names the field by its full path in the namespace of the scenario files
//! (`plant.vehicle.mass`, `controller.adaptive.cap`, `settings.duration`), the value as
//! given, and what is allowed, with units.

mod reader;
mod schema;
mod value;

pub use reader::{read, read_at, validate};
pub use schema::{schema, to_value, FieldInfo};
pub use value::{python_float, Value};

use crate::error::{Result, SlungError};

/// The allowed interval of a number; every number must also be finite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    pub min: f64,
    pub max: f64,
    /// Whether `min` itself is excluded.
    pub min_open: bool,
    /// Whether `max` itself is excluded.
    pub max_open: bool,
}

impl Range {
    /// Any finite number.
    pub const ANY: Range = Range {
        min: f64::NEG_INFINITY,
        max: f64::INFINITY,
        min_open: true,
        max_open: true,
    };
    /// `> 0`.
    pub const POSITIVE: Range = Range {
        min: 0.0,
        min_open: true,
        ..Range::ANY
    };
    /// `>= 0`.
    pub const NON_NEGATIVE: Range = Range {
        min: 0.0,
        min_open: false,
        ..Range::ANY
    };

    /// The open interval (min, max).
    pub const fn open(min: f64, max: f64) -> Range {
        Range {
            min,
            max,
            min_open: true,
            max_open: true,
        }
    }

    /// The interval (min, max].
    pub const fn open_closed(min: f64, max: f64) -> Range {
        Range {
            min,
            max,
            min_open: true,
            max_open: false,
        }
    }

    pub fn contains(&self, v: f64) -> bool {
        v.is_finite()
            && (if self.min_open {
                v > self.min
            } else {
                v >= self.min
            })
            && (if self.max_open {
                v < self.max
            } else {
                v <= self.max
            })
    }

    /// "a finite number > 0", "a number in (0, 1.5707963267948966)", "a finite number".
    pub fn describe(&self) -> String {
        // Bounds as people write them: 0, not 0.0.
        let bound = |v: f64| {
            if v == v.trunc() && v.abs() < 1e15 {
                format!("{}", v as i64)
            } else {
                python_float(v)
            }
        };
        let lo = self.min.is_finite();
        let hi = self.max.is_finite();
        match (lo, hi) {
            (false, false) => "a finite number".to_string(),
            (true, false) => format!(
                "a finite number {} {}",
                if self.min_open { ">" } else { ">=" },
                bound(self.min)
            ),
            (false, true) => format!(
                "a finite number {} {}",
                if self.max_open { "<" } else { "<=" },
                bound(self.max)
            ),
            (true, true) => format!(
                "a number in {}{}, {}{}",
                if self.min_open { "(" } else { "[" },
                bound(self.min),
                bound(self.max),
                if self.max_open { ")" } else { "]" },
            ),
        }
    }
}

/// One field of a configuration block.
#[derive(Debug, Clone, Copy)]
pub struct Field {
    /// The key within its block (`mass`); the path adds the blocks above it.
    pub key: &'static str,
    /// Allowed values of each number in the field.
    pub range: Range,
    /// SI unit of each number (empty for dimensionless).
    pub unit: &'static str,
    /// What the field means, one line.
    pub doc: &'static str,
}

impl Field {
    pub const fn new(
        key: &'static str,
        range: Range,
        unit: &'static str,
        doc: &'static str,
    ) -> Self {
        Field {
            key,
            range,
            unit,
            doc,
        }
    }

    /// A field that is not a number (flag, choice, table): its range is unused.
    pub const fn plain(key: &'static str, doc: &'static str) -> Self {
        Field::new(key, Range::ANY, "", doc)
    }

    fn unit_suffix(&self) -> String {
        if self.unit.is_empty() {
            String::new()
        } else {
            format!(" [{}]", self.unit)
        }
    }
}

/// How many values a vector field holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Len {
    Any,
    NonEmpty,
}

/// A string-valued choice (an enum of the configuration).
pub trait Choice: Copy + Sized + 'static {
    /// The allowed names, in the order they are listed in errors.
    const NAMES: &'static [&'static str];
    fn name(&self) -> &'static str;
    fn from_name(name: &str) -> Option<Self>;
}

/// Implements [`Choice`] for a field-less enum: `choice!(MassModel { Vehicle = "vehicle", ... })`.
#[macro_export]
macro_rules! choice {
    ($ty:ident { $($variant:ident = $name:literal),+ $(,)? }) => {
        impl $crate::config::Choice for $ty {
            const NAMES: &'static [&'static str] = &[$($name),+];
            fn name(&self) -> &'static str {
                match self { $($ty::$variant => $name),+ }
            }
            fn from_name(name: &str) -> Option<Self> {
                match name { $($name => Some($ty::$variant),)+ _ => None }
            }
        }
    };
}

/// A configuration block: a struct whose fields are described once, in `visit`.
pub trait Config: Default + Clone {
    /// Walks every field, in the order they are documented.
    fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<()>;

    /// Rules across fields of this block, after each field passed its own; `path` is the
    /// block's path (`plant.limits`), for naming fields in errors.
    fn check(&self, _path: &Path) -> Result<()> {
        Ok(())
    }
}

/// A block that is one of several kinds, selected by its `kind` key.
pub trait Tagged: Default + Clone {
    /// The kinds, by name.
    const KINDS: &'static [&'static str];
    fn kind(&self) -> &'static str;
    /// The default block of a kind (one of `KINDS`).
    fn of_kind(kind: &str) -> Self;
    /// Walks the fields of the current kind (besides `kind` itself).
    fn visit_kind<V: Visitor>(&mut self, v: &mut V) -> Result<()>;
    /// As [`Config::check`].
    fn check(&self, _path: &Path) -> Result<()> {
        Ok(())
    }
}

/// What a visitor does with each kind of field.
pub trait Visitor {
    fn number(&mut self, f: &Field, value: &mut f64) -> Result<()>;
    fn numbers<const N: usize>(&mut self, f: &Field, value: &mut [f64; N]) -> Result<()>;
    fn vector(&mut self, f: &Field, value: &mut Vec<f64>, len: Len) -> Result<()>;
    /// A vector that may be absent (None): e.g. the initial actuator state.
    fn optional_vector(&mut self, f: &Field, value: &mut Option<Vec<f64>>) -> Result<()>;
    /// Rows of equal width (checked against the context by the block's `check`).
    fn rows(&mut self, f: &Field, value: &mut Vec<Vec<f64>>) -> Result<()>;
    /// Rows of three numbers (positions, attitudes).
    fn triples(&mut self, f: &Field, value: &mut Vec<[f64; 3]>) -> Result<()>;
    fn integer(&mut self, f: &Field, value: &mut usize, min: usize, max: usize) -> Result<()>;
    fn flag(&mut self, f: &Field, value: &mut bool) -> Result<()>;
    fn choice<E: Choice>(&mut self, f: &Field, value: &mut E) -> Result<()>;
    /// A list of names that may be absent (None), e.g. the log fields to record; the
    /// block's `check` or its user checks the names themselves.
    fn optional_names(&mut self, f: &Field, value: &mut Option<Vec<String>>) -> Result<()>;
    fn table<T: Config>(&mut self, f: &Field, value: &mut T) -> Result<()>;
    /// A block that may be absent (None), e.g. the adaptive law of a controller.
    fn optional_table<T: Config>(&mut self, f: &Field, value: &mut Option<T>) -> Result<()>;
    fn tagged<T: Tagged>(&mut self, f: &Field, value: &mut T) -> Result<()>;
    fn optional_tagged<T: Tagged>(&mut self, f: &Field, value: &mut Option<T>) -> Result<()>;
}

/// The path of a block or field: `plant.vehicle.inertia[1]`.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Path(String);

impl Path {
    pub fn root() -> Self {
        Path(String::new())
    }

    pub fn key(&self, key: &str) -> Path {
        if self.0.is_empty() {
            Path(key.to_string())
        } else {
            Path(format!("{}.{key}", self.0))
        }
    }

    pub fn index(&self, i: usize) -> Path {
        Path(format!("{}[{i}]", self.0))
    }

    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// An error naming this path: "`path` = `value`: expected `expected`".
    pub fn error(&self, value: impl std::fmt::Display, expected: impl Into<String>) -> SlungError {
        SlungError::invalid(self.0.clone(), value, expected)
    }
}

impl std::fmt::Display for Path {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// What a number field accepts, in words: "a number > 0 [kg]".
pub(crate) fn expected_number(f: &Field) -> String {
    format!("{}{}", f.range.describe(), f.unit_suffix())
}

/// "3 numbers, each > 0 [kg m^2]".
pub(crate) fn expected_numbers(f: &Field, count: Option<usize>, len: Len) -> String {
    let each = f.range.describe();
    let each = each
        .trim_start_matches("a ")
        .trim_start_matches("finite ")
        .replacen("number", "", 1);
    let each = each.trim();
    let what = match (count, len) {
        (Some(n), _) => format!("{n} numbers"),
        (None, Len::NonEmpty) => "a non-empty list of numbers".to_string(),
        (None, Len::Any) => "a list of numbers".to_string(),
    };
    let rule = if each.is_empty() {
        String::new()
    } else {
        format!(", each {each}")
    };
    format!("{what}{rule}{}", f.unit_suffix())
}
