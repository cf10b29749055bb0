//! The recorded signals of a run, built from named fields.
//!
//! Whoever records a signal declares it once ([`Log::declare`]: name, shape, unit,
//! component labels) and gets a [`Channel`] back; samples are written through the
//! channel, so a value can only land in its own field. A row is complete when every
//! field has received its values ([`Log::end_row`] checks this in debug builds).
//!
//! A log may record only some of the fields declared ([`Log::selecting`]): a field left
//! out gets a channel that records nothing, so it costs no memory and writing to it is
//! one test of the channel (recorders skip computing a value nobody records with
//! [`Channel::is_recorded`]).

use crate::error::{Result, SlungError};

/// What a recorded field holds.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldSpec {
    /// Name, e.g. `position`.
    pub name: &'static str,
    /// Shape of one sample: `[]` for a scalar, `[3]`, `[6, 3]`.
    pub shape: Vec<usize>,
    /// Unit of the values (one line: `m`, `rad/s`, or per component where they differ).
    pub unit: String,
    /// One label per value of a sample, row-major: `x`, `theta_y`, `omega_3`, `x_1`.
    pub labels: Vec<String>,
    /// Whether the values are flags (0 or 1).
    pub flag: bool,
    /// What it is, one line.
    pub description: &'static str,
}

impl FieldSpec {
    /// A field of the given shape; labels default to the component indices.
    pub fn new(
        name: &'static str,
        shape: &[usize],
        unit: impl Into<String>,
        description: &'static str,
    ) -> Self {
        let width = shape.iter().product::<usize>();
        FieldSpec {
            name,
            shape: shape.to_vec(),
            unit: unit.into(),
            labels: (0..width).map(|i| i.to_string()).collect(),
            flag: false,
            description,
        }
    }

    /// With these component labels (one per value).
    pub fn labels<S: Into<String>>(mut self, labels: impl IntoIterator<Item = S>) -> Self {
        self.labels = labels.into_iter().map(Into::into).collect();
        assert_eq!(
            self.labels.len(),
            self.width(),
            "one label per value of {}",
            self.name
        );
        self
    }

    /// Marks the values as flags.
    pub fn flags(mut self) -> Self {
        self.flag = true;
        self
    }

    /// Values per sample.
    pub fn width(&self) -> usize {
        self.shape.iter().product()
    }
}

/// The handle of one declared field; the default channel records nothing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Channel {
    /// The field's place among the recorded ones (None: not recorded).
    index: Option<usize>,
    width: usize,
}

impl Channel {
    /// Whether the log records this field (a value nobody records need not be computed).
    #[inline]
    pub fn is_recorded(&self) -> bool {
        self.index.is_some()
    }
}

/// The recorded fields, one row per logged sample.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Log {
    specs: Vec<FieldSpec>,
    data: Vec<Vec<f64>>,
    rows: usize,
    /// The names of the fields to record (None: every field declared).
    selection: Option<Vec<String>>,
    /// Every field declared, recorded or not, in declaration order.
    declared: Vec<&'static str>,
}

/// One field and its recorded values (`rows x width`, row-major).
#[derive(Debug, Clone, Copy)]
pub struct FieldView<'a> {
    pub spec: &'a FieldSpec,
    pub data: &'a [f64],
}

impl FieldView<'_> {
    pub fn width(&self) -> usize {
        self.spec.width()
    }
}

impl Log {
    /// A log that records only the fields named in `selection` (every field when None);
    /// [`Log::check_selection`] refuses names that no field declared.
    pub fn selecting(selection: Option<Vec<String>>) -> Self {
        Log {
            selection,
            ..Log::default()
        }
    }

    /// Declares a field; the channel writes into it (or records nothing when the log's
    /// selection leaves the field out). Names are unique.
    pub fn declare(&mut self, spec: FieldSpec) -> Channel {
        assert!(
            !self.declared.contains(&spec.name),
            "log field {} declared twice",
            spec.name
        );
        self.declared.push(spec.name);
        let width = spec.width();
        let recorded = self
            .selection
            .as_ref()
            .is_none_or(|names| names.iter().any(|n| n == spec.name));
        if !recorded {
            return Channel { index: None, width };
        }
        let channel = Channel {
            index: Some(self.specs.len()),
            width,
        };
        self.specs.push(spec);
        self.data.push(Vec::new());
        channel
    }

    /// Refuses a selection naming a field that was not declared: the error names the
    /// field `path` (`settings.channels[2]`) and lists the declared ones.
    pub fn check_selection(&self, path: &crate::config::Path) -> Result<()> {
        let names = self.selection.as_deref().unwrap_or_default();
        match names
            .iter()
            .position(|n| !self.declared.contains(&n.as_str()))
        {
            None => Ok(()),
            Some(i) => Err(path.index(i).error(
                format!("'{}'", names[i]),
                format!(
                    "the name of a field this run logs: {}",
                    self.declared.join(", ")
                ),
            )),
        }
    }

    /// Every field declared, recorded or not, in declaration order.
    pub fn declared(&self) -> &[&'static str] {
        &self.declared
    }

    /// Appends one sample of a field (nothing if the field is not recorded).
    #[inline]
    pub fn put(&mut self, channel: Channel, values: &[f64]) {
        let Some(index) = channel.index else {
            return;
        };
        assert_eq!(values.len(), channel.width, "{}", self.specs[index].name);
        self.data[index].extend_from_slice(values);
    }

    /// Appends one sample of a field from an iterator of its values (not consumed if
    /// the field is not recorded).
    #[inline]
    pub fn put_iter(&mut self, channel: Channel, values: impl IntoIterator<Item = f64>) {
        let Some(index) = channel.index else {
            return;
        };
        let data = &mut self.data[index];
        let before = data.len();
        data.extend(values);
        debug_assert_eq!(
            data.len() - before,
            channel.width,
            "{}",
            self.specs[index].name
        );
    }

    /// Closes a row; every field must have received exactly one sample.
    #[inline]
    pub fn end_row(&mut self) {
        self.rows += 1;
        debug_assert!(
            self.specs
                .iter()
                .zip(&self.data)
                .all(|(s, d)| d.len() == self.rows * s.width()),
            "a log row was left incomplete"
        );
    }

    /// Number of complete rows.
    pub fn len(&self) -> usize {
        self.rows
    }

    pub fn is_empty(&self) -> bool {
        self.rows == 0
    }

    /// The recorded fields, in declaration order.
    pub fn specs(&self) -> &[FieldSpec] {
        &self.specs
    }

    /// Values per row over the recorded fields.
    pub fn row_width(&self) -> usize {
        self.specs.iter().map(FieldSpec::width).sum()
    }

    /// A field by name.
    pub fn field(&self, name: &str) -> Option<FieldView<'_>> {
        let i = self.specs.iter().position(|s| s.name == name)?;
        Some(FieldView {
            spec: &self.specs[i],
            data: &self.data[i],
        })
    }

    /// Every field with its values.
    pub fn fields(&self) -> impl Iterator<Item = FieldView<'_>> {
        self.specs
            .iter()
            .zip(&self.data)
            .map(|(spec, data)| FieldView { spec, data })
    }

    /// The fields and their values, consumed.
    pub fn into_fields(self) -> impl Iterator<Item = (FieldSpec, Vec<f64>)> {
        self.specs.into_iter().zip(self.data)
    }

    /// Reserves room for `rows` more rows, or says how much memory was missing.
    pub fn try_reserve(&mut self, rows: usize) -> Result<()> {
        for (spec, data) in self.specs.iter().zip(&mut self.data) {
            let values = rows.checked_mul(spec.width());
            if values
                .and_then(|n| data.try_reserve_exact(n).ok())
                .is_none()
            {
                let bytes = rows as f64
                    * self.specs.iter().map(FieldSpec::width).sum::<usize>() as f64
                    * 8.0;
                return Err(SlungError::invalid(
                    "settings.log_every",
                    "the log",
                    format!(
                        "a log that fits in memory ({:.0} MB could not be reserved): log fewer \
                         samples (a larger settings.log_every) or stream the run to a file",
                        bytes / 1e6
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The rows recorded so far, handed over; the log keeps its fields and starts empty.
    pub fn take_rows(&mut self) -> Log {
        let data = self.data.iter_mut().map(std::mem::take).collect();
        Log {
            specs: self.specs.clone(),
            data,
            rows: std::mem::replace(&mut self.rows, 0),
            selection: self.selection.clone(),
            declared: self.declared.clone(),
        }
    }

    /// Appends the rows of `other` (same fields, in the same order).
    pub fn append(&mut self, other: Log) {
        assert_eq!(self.specs, other.specs, "appending a log with other fields");
        for (d, o) in self.data.iter_mut().zip(other.data) {
            d.extend(o);
        }
        self.rows += other.rows;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn channels_write_into_their_own_fields() {
        let mut log = Log::default();
        let a = log.declare(FieldSpec::new("a", &[], "s", "scalar"));
        let b = log.declare(FieldSpec::new("b", &[2], "m", "pair").labels(["x", "y"]));
        for k in 0..3 {
            log.put(b, &[k as f64, -(k as f64)]);
            log.put(a, &[10.0 + k as f64]);
            log.end_row();
        }
        assert_eq!(log.len(), 3);
        assert_eq!(log.field("a").unwrap().data, &[10.0, 11.0, 12.0]);
        assert_eq!(
            log.field("b").unwrap().data,
            &[0.0, 0.0, 1.0, -1.0, 2.0, -2.0]
        );
        assert_eq!(log.field("b").unwrap().spec.labels, ["x", "y"]);
        let first = log.take_rows();
        assert_eq!((first.len(), log.len()), (3, 0));
        log.put(a, &[13.0]);
        log.put(b, &[3.0, -3.0]);
        log.end_row();
        let mut all = first;
        all.append(log);
        assert_eq!(all.field("a").unwrap().data, &[10.0, 11.0, 12.0, 13.0]);
    }

    #[test]
    fn a_field_left_out_of_the_selection_records_nothing() {
        let mut log = Log::selecting(Some(vec!["b".to_string()]));
        let a = log.declare(FieldSpec::new("a", &[], "s", "scalar"));
        let b = log.declare(FieldSpec::new("b", &[2], "m", "pair"));
        assert!(!a.is_recorded() && b.is_recorded());
        log.put(a, &[1.0]);
        log.put_iter(
            a,
            std::iter::from_fn(|| panic!("a left-out field's values are read")),
        );
        log.put(b, &[2.0, 3.0]);
        log.end_row();
        assert_eq!(log.specs().len(), 1);
        assert!(log.field("a").is_none());
        assert_eq!(log.field("b").unwrap().data, &[2.0, 3.0]);
        assert_eq!(log.row_width(), 2);
        assert_eq!(log.declared(), ["a", "b"]);
        log.check_selection(&crate::config::Path::root().key("channels"))
            .unwrap();
    }

    #[test]
    fn a_selection_naming_an_undeclared_field_is_refused_with_the_known_ones() {
        let mut log = Log::selecting(Some(vec!["a".into(), "c".into()]));
        log.declare(FieldSpec::new("a", &[], "s", "scalar"));
        log.declare(FieldSpec::new("b", &[], "s", "scalar"));
        let err = log
            .check_selection(&crate::config::Path::root().key("channels"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("channels[1]") && err.contains("'c'"), "{err}");
        assert!(err.contains("a, b"), "{err}");
    }

    #[test]
    #[should_panic(expected = "b")]
    fn a_sample_of_the_wrong_width_is_refused() {
        let mut log = Log::default();
        let b = log.declare(FieldSpec::new("b", &[2], "m", "pair"));
        log.put(b, &[1.0, 2.0, 3.0]);
    }
}
