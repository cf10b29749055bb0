//! Schedules of time: piecewise-constant (disturbances, open-loop inputs) and piecewise-
//! linear (the wind).

use crate::config::{Config, Field, Len, Path, Range, Visitor};
use crate::error::Result;
use crate::reference::{check_increasing, check_one_per_time};

/// A piecewise-constant signal: `values[i]` holds from `times[i]` until `times[i + 1]`;
/// before `times[0]` the signal is zero.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Schedule {
    /// Switching times [s], strictly increasing.
    pub times: Vec<f64>,
    /// One row per switching time.
    pub values: Vec<Vec<f64>>,
}

impl Config for Schedule {
    fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<()> {
        visit_table(
            v,
            &mut self.times,
            &mut self.values,
            "held until the next time",
        )
    }

    fn check(&self, path: &Path) -> Result<()> {
        check_rows(path, &self.times, &self.values)
    }
}

/// The fields of a table of rows over time (`between`: what the signal does between
/// two times).
fn visit_table<V: Visitor>(
    v: &mut V,
    times: &mut Vec<f64>,
    values: &mut Vec<Vec<f64>>,
    between: &'static str,
) -> Result<()> {
    v.vector(
        &Field::new(
            "times",
            Range::ANY,
            "s",
            "times of the rows, strictly increasing",
        ),
        times,
        Len::Any,
    )?;
    v.rows(&Field::plain("values", between), values)
}

/// Times strictly increasing, one row per time.
fn check_rows(path: &Path, times: &[f64], values: &[Vec<f64>]) -> Result<()> {
    check_increasing(&path.key("times"), times)?;
    check_one_per_time(path, "values", values.len(), times.len())
}

/// Refuses rows whose width is not `width` (`what` says what a row holds).
fn check_width(path: &Path, values: &[Vec<f64>], width: usize, what: &str) -> Result<()> {
    match values.iter().position(|row| row.len() != width) {
        None => Ok(()),
        Some(i) => Err(path.key("values").index(i).error(
            format!("{} values", values[i].len()),
            format!("{width} values ({what})"),
        )),
    }
}

impl Schedule {
    /// A constant signal from t = 0 on.
    pub fn constant(value: Vec<f64>) -> Self {
        Schedule {
            times: vec![0.0],
            values: vec![value],
        }
    }

    /// Refuses rows of another width than `width` (`what` says what a row holds).
    pub fn check_width(&self, path: &Path, width: usize, what: &str) -> Result<()> {
        check_width(path, &self.values, width, what)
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

/// A piecewise-linear signal through `(times[i], values[i])`: linear between samples, the
/// first value before the first time and the last after the last; zero when empty.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LinearSchedule {
    /// Sample times [s], strictly increasing.
    pub times: Vec<f64>,
    /// One row per time.
    pub values: Vec<Vec<f64>>,
}

impl Config for LinearSchedule {
    fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<()> {
        visit_table(
            v,
            &mut self.times,
            &mut self.values,
            "linear between the times",
        )
    }

    fn check(&self, path: &Path) -> Result<()> {
        check_rows(path, &self.times, &self.values)
    }
}

impl LinearSchedule {
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// Refuses rows of another width than `width`.
    pub fn check_width(&self, path: &Path, width: usize, what: &str) -> Result<()> {
        check_width(path, &self.values, width, what)
    }

    /// Writes the value at time `t` into `out`.
    #[inline]
    pub fn fill(&self, t: f64, out: &mut [f64]) {
        let n = self.times.len();
        if n == 0 {
            out.fill(0.0);
            return;
        }
        let i = self.times.partition_point(|&ti| ti <= t);
        if i == 0 {
            out.copy_from_slice(&self.values[0]);
        } else if i == n {
            out.copy_from_slice(&self.values[n - 1]);
        } else {
            let (t0, t1) = (self.times[i - 1], self.times[i]);
            let s = (t - t0) / (t1 - t0);
            let (a, b) = (&self.values[i - 1], &self.values[i]);
            for (k, o) in out.iter_mut().enumerate() {
                *o = a[k] + s * (b[k] - a[k]);
            }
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
        let path = Path::root().key("disturbance").key("force");
        let bad_order = Schedule {
            times: vec![1.0, 1.0],
            values: vec![vec![0.0], vec![0.0]],
        };
        let err = bad_order.check(&path).unwrap_err().to_string();
        assert!(err.contains("disturbance.force.times[1] = 1.0"), "{err}");
        let bad_width = Schedule {
            times: vec![0.0],
            values: vec![vec![0.0, 1.0]],
        };
        let err = bad_width.check_width(&path, 3, "x, y, z").unwrap_err();
        assert!(
            err.to_string().contains("disturbance.force.values[0]"),
            "{err}"
        );
    }

    #[test]
    fn linear_schedule_interpolates_and_holds_its_ends() {
        let s = LinearSchedule {
            times: vec![1.0, 3.0],
            values: vec![vec![0.0, 2.0], vec![4.0, -2.0]],
        };
        let at = |t: f64| {
            let mut out = [0.0; 2];
            s.fill(t, &mut out);
            out
        };
        assert_eq!(at(0.0), [0.0, 2.0]);
        assert_eq!(at(2.0), [2.0, 0.0]);
        assert_eq!(at(2.5), [3.0, -1.0]);
        assert_eq!(at(9.0), [4.0, -2.0]);
        let mut out = [7.0; 3];
        LinearSchedule::default().fill(1.0, &mut out);
        assert_eq!(out, [0.0; 3]);
    }
}
