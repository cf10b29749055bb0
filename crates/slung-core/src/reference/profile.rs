//! A straight rest-to-rest move under speed, acceleration and jerk limits
//! (docs/references.md §4).
//!
//! The fraction of the distance covered is the unit step convolved with three unit-area
//! boxes of widths w1 = D/v_max, w2 = v_max/a_max and w3 = a_max/j_max: each box bounds
//! one derivative (a box of width w has height 1/w), so the speed never exceeds v_max,
//! the acceleration never exceeds a_max, and the jerk is piecewise constant. When the
//! move is long enough to cruise (w1 >= w2 + w3, w2 >= w3) it is the time-optimal
//! jerk-limited ("S-curve") move and reaches all three limits; shorter moves stay below
//! v_max and a_max.
//!
//! With an input shaper the limits bound the shaped move ([`super::shaping::Shaped`]):
//! its impulses are positive and sum to 1, so the shaped speed never exceeds the base
//! move's. The shaped acceleration is the impulse-weighted sum of delayed copies of the
//! base's; while those copies' acceleration pulses do not overlap (each pulse, of length
//! w2 + w3, shorter than the impulses' spacing) its peak is the largest amplitude times
//! the base's. The base then accelerates at a_max/A_max (and jerks at j_max/A_max), the
//! fastest move whose shaped acceleration peaks at a_max; otherwise at a_max.

use nalgebra::Vector3;

use super::shaping::{Impulses, ShaperConfig};
use super::{Reference, ReferenceSample};
use crate::config::{Config, Field, Range, Visitor};
use crate::error::Result;
use crate::math::rotation_from_euler;

/// A limited straight move (the `profile` block).
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// Where the move starts and ends [m].
    pub start: [f64; 3],
    pub target: [f64; 3],
    /// When it starts [s]; before, the start holds.
    pub start_time: f64,
    /// Limits along the path: speed [m/s], acceleration [m/s^2], jerk [m/s^3].
    pub v_max: f64,
    pub a_max: f64,
    pub j_max: f64,
    /// Heading, held [rad].
    pub yaw: f64,
    /// An input shaper convolved with the move; None: unshaped.
    pub shaper: Option<ShaperConfig>,
}

impl Default for Profile {
    fn default() -> Self {
        Profile {
            start: [0.0; 3],
            target: [0.0; 3],
            start_time: 0.0,
            v_max: 1.0,
            a_max: 1.5,
            j_max: 20.0,
            yaw: 0.0,
            shaper: None,
        }
    }
}

impl Config for Profile {
    fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<()> {
        use Range as R;
        v.numbers(
            &Field::new("start", R::ANY, "m", "where the move starts (x, y, z)"),
            &mut self.start,
        )?;
        v.numbers(
            &Field::new("target", R::ANY, "m", "where the move ends (x, y, z)"),
            &mut self.target,
        )?;
        v.number(
            &Field::new(
                "start_time",
                R::ANY,
                "s",
                "when the move starts; the start holds before",
            ),
            &mut self.start_time,
        )?;
        v.number(
            &Field::new("v_max", R::POSITIVE, "m/s", "largest speed along the path"),
            &mut self.v_max,
        )?;
        v.number(
            &Field::new(
                "a_max",
                R::POSITIVE,
                "m/s^2",
                "largest acceleration along the path",
            ),
            &mut self.a_max,
        )?;
        v.number(
            &Field::new(
                "j_max",
                R::POSITIVE,
                "m/s^3",
                "largest jerk along the path (a move too short to cruise may reach up to \
                 twice it)",
            ),
            &mut self.j_max,
        )?;
        v.number(
            &Field::new("yaw", R::ANY, "rad", "heading, held"),
            &mut self.yaw,
        )?;
        v.optional_table(
            &Field::plain(
                "shaper",
                "input shaper convolved with the move; None: unshaped",
            ),
            &mut self.shaper,
        )
    }
}

/// The move, ready to evaluate.
#[derive(Debug, Clone)]
pub struct ProfileReference {
    start: Vector3<f64>,
    /// target - start [m].
    travel: Vector3<f64>,
    start_time: f64,
    widths: [f64; 3],
    yaw: f64,
}

impl ProfileReference {
    /// The base move of `p`, for the shaper's `impulses` when there is one.
    pub fn new(p: &Profile, impulses: Option<&Impulses>) -> Self {
        let start = Vector3::from(p.start);
        let travel = Vector3::from(p.target) - start;
        let mut scale = 1.0;
        if let Some(i) = impulses {
            let peak = i.amplitudes.iter().copied().fold(0.0, f64::max);
            let spacing = i
                .times
                .windows(2)
                .map(|w| w[1] - w[0])
                .fold(f64::INFINITY, f64::min);
            let pulse = p.v_max / (p.a_max / peak) + p.a_max / p.j_max;
            if pulse <= spacing {
                scale = 1.0 / peak;
            }
        }
        let (a, j) = (p.a_max * scale, p.j_max * scale);
        ProfileReference {
            start,
            travel,
            start_time: p.start_time,
            widths: [travel.norm() / p.v_max, p.v_max / a, a / j],
            yaw: p.yaw,
        }
    }

    /// When the move starts and ends [s].
    pub fn span(&self) -> (f64, f64) {
        (
            self.start_time,
            self.start_time + self.widths.iter().sum::<f64>(),
        )
    }

    /// The covered fraction of the distance and its first four derivatives at time `s`
    /// from the start: the eight shifted copies of the step's third integral
    /// `max(s, 0)^3/6` (and of its derivatives), with the signs of the three boxes'
    /// differences, over w1 w2 w3.
    fn fraction(&self, s: f64) -> [f64; 4] {
        let [w1, w2, w3] = self.widths;
        let mut out = [0.0; 4];
        for corner in 0..8 {
            let shift = [w1, w2, w3]
                .iter()
                .enumerate()
                .filter(|(i, _)| corner >> i & 1 == 1)
                .map(|(_, w)| w)
                .sum::<f64>();
            let sign = if (corner as u32).count_ones().is_multiple_of(2) {
                1.0
            } else {
                -1.0
            };
            let x = s - shift;
            if x > 0.0 {
                out[0] += sign * x * x * x / 6.0;
                out[1] += sign * x * x / 2.0;
                out[2] += sign * x;
                out[3] += sign;
            }
        }
        let scale = 1.0 / (w1 * w2 * w3);
        out.map(|v| v * scale)
    }
}

impl Reference for ProfileReference {
    fn sample(&self, t: f64) -> ReferenceSample {
        let (begin, end) = self.span();
        let attitude = rotation_from_euler(0.0, 0.0, self.yaw);
        if t <= begin || self.travel == Vector3::zeros() {
            return ReferenceSample::at_rest(self.start, attitude, self.yaw);
        }
        if t >= end {
            return ReferenceSample::at_rest(self.start + self.travel, attitude, self.yaw);
        }
        let [p, v, a, j] = self.fraction(t - begin);
        ReferenceSample {
            position: self.start + self.travel * p,
            velocity: self.travel * v,
            acceleration: self.travel * a,
            jerk: self.travel * j,
            // The snap is a train of impulses at the jerk's switches: zero in between.
            ..ReferenceSample::at_rest(Vector3::zeros(), attitude, self.yaw)
        }
    }
}
