//! Minimum-jerk and minimum-snap paths through waypoints at given times
//! (docs/references.md §1).
//!
//! Among all paths through the points at their times that start and end at rest, the
//! one minimising the integral of the squared r-th derivative (r = 3: jerk, r = 4: snap,
//! Mellinger & Kumar, "Minimum snap trajectory generation and control for quadrotors",
//! 2011) is a polynomial of degree 2r - 1 on each segment whose derivatives 1 .. 2r - 2
//! are continuous at the interior points (the Euler-Lagrange equation is p^(2r) = 0
//! between the points; the natural conditions make the rest continuous). That fixes the
//! 2r coefficients of every segment: one linear system for the whole path, solved once
//! when the reference is built. With two points it is the classic rest-to-rest
//! polynomial, `10 s^3 - 15 s^4 + 6 s^5` for jerk, `35 s^4 - 84 s^5 + 70 s^6 - 20 s^7`
//! for snap.

use nalgebra::{DMatrix, Vector3};

use super::shaping::ShaperConfig;
use super::{check_increasing, check_one_per_time, Reference, ReferenceSample};
use crate::config::{Config, Field, Len, Path, Range, Visitor};
use crate::error::Result;
use crate::math::rotation_from_euler;

/// Points to pass through at given times (the `min_jerk` and `min_snap` blocks).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PolynomialPath {
    /// Times of the points [s], strictly increasing.
    pub times: Vec<f64>,
    /// Positions [m], one per time.
    pub positions: Vec<[f64; 3]>,
    /// Headings [rad], one per time; empty: heading 0 throughout.
    pub yaws: Vec<f64>,
    /// An input shaper convolved with the path; None: unshaped.
    pub shaper: Option<ShaperConfig>,
}

impl Config for PolynomialPath {
    fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<()> {
        v.vector(
            &Field::new(
                "times",
                Range::ANY,
                "s",
                "times of the points, strictly increasing; before the first the first point \
                 holds, after the last the last",
            ),
            &mut self.times,
            Len::NonEmpty,
        )?;
        v.triples(
            &Field::new(
                "positions",
                Range::ANY,
                "m",
                "one position (x, y, z) per time",
            ),
            &mut self.positions,
        )?;
        v.vector(
            &Field::new(
                "yaws",
                Range::ANY,
                "rad",
                "one heading per time, interpolated like the positions; empty: 0 throughout",
            ),
            &mut self.yaws,
            Len::Any,
        )?;
        v.optional_table(
            &Field::plain(
                "shaper",
                "input shaper convolved with the path; None: unshaped",
            ),
            &mut self.shaper,
        )
    }

    fn check(&self, path: &Path) -> Result<()> {
        if self.times.is_empty() {
            return Err(path
                .key("times")
                .error("[]", "a non-empty list of numbers [s]"));
        }
        check_increasing(&path.key("times"), &self.times)?;
        let n = self.times.len();
        check_one_per_time(path, "positions", self.positions.len(), n)?;
        if !self.yaws.is_empty() {
            check_one_per_time(path, "yaws", self.yaws.len(), n)?;
        }
        Ok(())
    }
}

/// Coefficients per segment: at most 8 (degree 7), in the local time s in [0, 1].
const MAX_COEFFICIENTS: usize = 8;
/// x, y, z and the heading.
const CHANNELS: usize = 4;
type Segment = [[f64; MAX_COEFFICIENTS]; CHANNELS];

/// The piecewise polynomial minimising the integral of the squared `order`-th derivative.
#[derive(Debug, Clone)]
pub struct Spline {
    times: Vec<f64>,
    /// Coefficients of s^j on each segment, per channel.
    segments: Vec<Segment>,
    /// The first and last point (x, y, z, heading), held outside the times.
    first: [f64; CHANNELS],
    last: [f64; CHANNELS],
    coefficients: usize,
}

/// d^k/ds^k of s^j at s: j!/(j-k)! s^(j-k), for j = 0 .. n - 1.
fn derivative_row(k: usize, s: f64, n: usize) -> [f64; MAX_COEFFICIENTS] {
    let mut row = [0.0; MAX_COEFFICIENTS];
    for (j, entry) in row.iter_mut().enumerate().take(n).skip(k) {
        let falling: f64 = ((j - k + 1)..=j).map(|m| m as f64).product();
        *entry = falling * s.powi((j - k) as i32);
    }
    row
}

impl Spline {
    /// The path of minimum integrated squared `order`-th derivative (3: jerk, 4: snap)
    /// through `path`'s points, at rest at both ends. `None` when the linear system is
    /// singular to working precision (segment durations too disparate).
    pub fn new(path: &PolynomialPath, order: usize) -> Option<Self> {
        let n = 2 * order;
        let point = |i: usize| -> [f64; CHANNELS] {
            let p = path.positions[i];
            [p[0], p[1], p[2], path.yaws.get(i).copied().unwrap_or(0.0)]
        };
        let count = path.times.len();
        let first = point(0);
        let last = point(count - 1);
        let segments = count - 1;
        if segments == 0 {
            return Some(Spline {
                times: path.times.clone(),
                segments: Vec::new(),
                first,
                last,
                coefficients: n,
            });
        }
        let size = n * segments;
        let mut matrix = DMatrix::<f64>::zeros(size, size);
        let mut rhs = DMatrix::<f64>::zeros(size, CHANNELS);
        let mut row = 0;
        let mut put = |row: &mut usize, segment: usize, entries: &[f64], scale: f64| {
            for (j, e) in entries.iter().enumerate().take(n) {
                matrix[(*row, segment * n + j)] += scale * e;
            }
        };
        for i in 0..segments {
            for (s, value) in [(0.0, point(i)), (1.0, point(i + 1))] {
                put(&mut row, i, &derivative_row(0, s, n), 1.0);
                for c in 0..CHANNELS {
                    rhs[(row, c)] = value[c];
                }
                row += 1;
            }
        }
        for k in 1..order {
            put(&mut row, 0, &derivative_row(k, 0.0, n), 1.0);
            row += 1;
            put(&mut row, segments - 1, &derivative_row(k, 1.0, n), 1.0);
            row += 1;
        }
        // d^k/dt^k = T^-k d^k/ds^k: each join's row is scaled by T_i^k.
        for i in 0..segments - 1 {
            let ratio =
                (path.times[i + 1] - path.times[i]) / (path.times[i + 2] - path.times[i + 1]);
            for k in 1..=(n - 2) {
                put(&mut row, i, &derivative_row(k, 1.0, n), 1.0);
                put(
                    &mut row,
                    i + 1,
                    &derivative_row(k, 0.0, n),
                    -ratio.powi(k as i32),
                );
                row += 1;
            }
        }
        debug_assert_eq!(row, size);
        let solution = matrix.lu().solve(&rhs)?;
        if solution.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let segments = (0..segments)
            .map(|i| {
                std::array::from_fn(|c| {
                    std::array::from_fn(|j| if j < n { solution[(i * n + j, c)] } else { 0.0 })
                })
            })
            .collect();
        Some(Spline {
            times: path.times.clone(),
            segments,
            first,
            last,
            coefficients: n,
        })
    }

    /// When the path starts and ends [s].
    pub fn span(&self) -> (f64, f64) {
        (
            self.times[0],
            *self.times.last().expect("at least one time"),
        )
    }
}

fn held(p: [f64; CHANNELS]) -> ReferenceSample {
    ReferenceSample::at_rest(
        Vector3::new(p[0], p[1], p[2]),
        rotation_from_euler(0.0, 0.0, p[3]),
        p[3],
    )
}

impl Reference for Spline {
    fn sample(&self, t: f64) -> ReferenceSample {
        let (start, end) = self.span();
        if t <= start || self.segments.is_empty() {
            return held(self.first);
        }
        if t >= end {
            return held(self.last);
        }
        let i = self.times.partition_point(|&ti| ti <= t) - 1;
        let duration = self.times[i + 1] - self.times[i];
        let s = (t - self.times[i]) / duration;
        let segment = &self.segments[i];
        // derivatives[k][c]: d^k/dt^k of channel c.
        let mut derivatives = [[0.0; CHANNELS]; 5];
        for (k, out) in derivatives.iter_mut().enumerate() {
            let row = derivative_row(k, s, self.coefficients);
            let scale = duration.powi(-(k as i32));
            for c in 0..CHANNELS {
                let value: f64 = row.iter().zip(&segment[c]).map(|(r, a)| r * a).sum();
                out[c] = value * scale;
            }
        }
        let v3 = |k: usize| Vector3::new(derivatives[k][0], derivatives[k][1], derivatives[k][2]);
        let yaw = derivatives[0][3];
        ReferenceSample {
            position: v3(0),
            velocity: v3(1),
            acceleration: v3(2),
            jerk: v3(3),
            snap: v3(4),
            attitude: rotation_from_euler(0.0, 0.0, yaw),
            yaw,
            yaw_rate: derivatives[1][3],
            yaw_acceleration: derivatives[2][3],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn path(times: &[f64], xs: &[f64]) -> PolynomialPath {
        PolynomialPath {
            times: times.to_vec(),
            positions: xs.iter().map(|&x| [x, -0.5 * x, 2.0 * x]).collect(),
            yaws: xs.iter().map(|&x| 0.1 * x).collect(),
            shaper: None,
        }
    }

    #[test]
    fn two_points_give_the_classic_rest_to_rest_polynomials() {
        let p = path(&[1.0, 3.0], &[0.0, 2.0]);
        for (order, shape) in [
            (
                3,
                (|s: f64| s.powi(3) * (10.0 - 15.0 * s + 6.0 * s * s)) as fn(f64) -> f64,
            ),
            (4, |s: f64| {
                s.powi(4) * (35.0 - 84.0 * s + 70.0 * s * s - 20.0 * s.powi(3))
            }),
        ] {
            let spline = Spline::new(&p, order).unwrap();
            for k in 0..=20 {
                let s = k as f64 / 20.0;
                let got = spline.sample(1.0 + 2.0 * s);
                let want = 2.0 * shape(s);
                assert!((got.position.x - want).abs() < 1e-12, "order {order} s {s}");
                assert!((got.position.y + 0.5 * want).abs() < 1e-12);
                assert!((got.yaw - 0.1 * want).abs() < 1e-12);
            }
        }
    }
}
