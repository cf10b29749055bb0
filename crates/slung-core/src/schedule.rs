//! Piecewise-constant schedules: disturbances, open-loop inputs and waypoints.

use serde::{Deserialize, Serialize};

use crate::error::{Result, SlungError};

/// A piecewise-constant signal: `values[i]` holds from `times[i]` until `times[i + 1]`;
/// before `times[0]` the signal is zero.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Schedule {
    /// Switching times [s], strictly increasing.
    pub times: Vec<f64>,
    /// One row per switching time.
    pub values: Vec<Vec<f64>>,
}

impl Schedule {
    /// A constant signal from t = 0 on.
    pub fn constant(value: Vec<f64>) -> Self {
        Schedule {
            times: vec![0.0],
            values: vec![value],
        }
    }

    /// Checks shape and values; `name` names the schedule in errors.
    pub fn validate(&self, name: &str, width: usize) -> Result<()> {
        if self.times.len() != self.values.len() {
            return Err(SlungError::invalid(
                format!("{name}.values"),
                format!("{} rows", self.values.len()),
                format!("one row per time ({} rows)", self.times.len()),
            ));
        }
        for (i, t) in self.times.iter().enumerate() {
            if !t.is_finite() || (i > 0 && *t <= self.times[i - 1]) {
                return Err(SlungError::invalid(
                    format!("{name}.times[{i}]"),
                    t,
                    "finite, strictly increasing times",
                ));
            }
        }
        for (i, row) in self.values.iter().enumerate() {
            if row.len() != width {
                return Err(SlungError::invalid(
                    format!("{name}.values[{i}]"),
                    format!("{} values", row.len()),
                    format!("{width} values"),
                ));
            }
            if let Some(j) = row.iter().position(|v| !v.is_finite()) {
                return Err(SlungError::invalid(
                    format!("{name}.values[{i}][{j}]"),
                    row[j],
                    "a finite number",
                ));
            }
        }
        Ok(())
    }

    /// The row in force at time t, or None before the first switching time.
    #[inline]
    pub fn at(&self, t: f64) -> Option<&[f64]> {
        match self.row_index(t) {
            0 => None,
            i => Some(&self.values[i - 1]),
        }
    }

    /// 0 before the first switching time, else 1 + the index of the row in force at t.
    #[inline]
    pub fn row_index(&self, t: f64) -> usize {
        self.times.partition_point(|&ti| ti <= t)
    }

    /// Writes the value at time t into `out` (zeros before the first switching time).
    #[inline]
    pub fn fill(&self, t: f64, out: &mut [f64]) {
        match self.at(t) {
            Some(row) => out.copy_from_slice(row),
            None => out.fill(0.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn holds_each_value_until_the_next_time() {
        let s = Schedule {
            times: vec![1.0, 2.0],
            values: vec![vec![5.0], vec![-1.0]],
        };
        assert_eq!(s.at(0.5), None);
        assert_eq!(s.at(1.0), Some(&[5.0][..]));
        assert_eq!(s.at(1.999), Some(&[5.0][..]));
        assert_eq!(s.at(7.0), Some(&[-1.0][..]));
    }

    #[test]
    fn rejects_bad_shapes_and_orders() {
        let bad_order = Schedule {
            times: vec![1.0, 1.0],
            values: vec![vec![0.0], vec![0.0]],
        };
        assert!(bad_order.validate("s", 1).is_err());
        let bad_width = Schedule {
            times: vec![0.0],
            values: vec![vec![0.0, 1.0]],
        };
        let err = bad_width.validate("disturbance.force", 3).unwrap_err();
        assert!(err.to_string().contains("disturbance.force.values[0]"));
    }
}
