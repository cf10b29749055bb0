//! The reference a control law tracks, read through one interface: position and its
//! derivatives up to snap, attitude and yaw, at any time. Waypoints are one kind.

use std::sync::Arc;

use nalgebra::{Matrix3, Vector3};

use crate::config::{Config, Field, Len, Path, Range, Tagged, Visitor};
use crate::error::Result;
use crate::math::rotation_from_euler;

/// The reference at one instant (world frame, SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceSample {
    /// Position [m].
    pub position: Vector3<f64>,
    /// Velocity [m/s].
    pub velocity: Vector3<f64>,
    /// Acceleration [m/s^2].
    pub acceleration: Vector3<f64>,
    /// Jerk [m/s^3].
    pub jerk: Vector3<f64>,
    /// Snap [m/s^4].
    pub snap: Vector3<f64>,
    /// Attitude (body to world): the reference's full attitude where it gives one.
    pub attitude: Matrix3<f64>,
    /// Heading psi [rad] and its first two derivatives.
    pub yaw: f64,
    pub yaw_rate: f64,
    pub yaw_acceleration: f64,
}

impl ReferenceSample {
    /// At rest at `position` with attitude `attitude` and heading `yaw`.
    pub fn at_rest(position: Vector3<f64>, attitude: Matrix3<f64>, yaw: f64) -> Self {
        ReferenceSample {
            position,
            velocity: Vector3::zeros(),
            acceleration: Vector3::zeros(),
            jerk: Vector3::zeros(),
            snap: Vector3::zeros(),
            attitude,
            yaw,
            yaw_rate: 0.0,
            yaw_acceleration: 0.0,
        }
    }
}

/// Something a control law can track.
pub trait Reference: Send + Sync + std::fmt::Debug {
    /// The reference at time `t` [s].
    fn sample(&self, t: f64) -> ReferenceSample;

    /// The reference position at time `t` [m]: what the run's checks read at every step
    /// (override it where it is cheaper than a whole sample).
    fn position(&self, t: f64) -> Vector3<f64> {
        self.sample(t).position
    }
}

/// A waypoint schedule: position and attitude held from each time until the next (a
/// step at each time); before the first time the first waypoint holds.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Waypoints {
    /// Switching times [s], strictly increasing.
    pub times: Vec<f64>,
    /// Positions [m], one per time.
    pub positions: Vec<[f64; 3]>,
    /// ZYX Euler angles (roll, pitch, yaw) [rad], one per time; empty means level.
    pub attitudes: Vec<[f64; 3]>,
}

impl Config for Waypoints {
    fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<()> {
        v.vector(
            &Field::new(
                "times",
                Range::ANY,
                "s",
                "switching times, strictly increasing",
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
        v.triples(
            &Field::new(
                "attitudes",
                Range::ANY,
                "rad",
                "one ZYX attitude (roll, pitch, yaw) per time; empty: level",
            ),
            &mut self.attitudes,
        )
    }

    fn check(&self, path: &Path) -> Result<()> {
        check_increasing(&path.key("times"), &self.times)?;
        let rows = |key: &str, n: usize| {
            path.key(key).error(
                format!("{n} rows"),
                format!("one row per time ({} rows)", self.times.len()),
            )
        };
        if self.positions.len() != self.times.len() {
            return Err(rows("positions", self.positions.len()));
        }
        if !self.attitudes.is_empty() && self.attitudes.len() != self.times.len() {
            return Err(rows("attitudes", self.attitudes.len()));
        }
        Ok(())
    }
}

/// Refuses times that are not strictly increasing.
pub(crate) fn check_increasing(path: &Path, times: &[f64]) -> Result<()> {
    match (1..times.len()).find(|&i| times[i] <= times[i - 1]) {
        None => Ok(()),
        Some(i) => Err(path.index(i).error(
            crate::config::python_float(times[i]),
            format!(
                "a time > {} = {} [s] (times strictly increasing)",
                path.index(i - 1),
                crate::config::python_float(times[i - 1])
            ),
        )),
    }
}

/// Waypoints in a form quick to evaluate.
#[derive(Debug, Clone)]
struct WaypointReference {
    times: Vec<f64>,
    positions: Vec<Vector3<f64>>,
    rotations: Vec<Matrix3<f64>>,
    yaws: Vec<f64>,
}

impl WaypointReference {
    fn new(w: &Waypoints) -> Self {
        let attitudes = if w.attitudes.is_empty() {
            vec![[0.0; 3]; w.times.len()]
        } else {
            w.attitudes.clone()
        };
        WaypointReference {
            times: w.times.clone(),
            positions: w.positions.iter().map(|p| Vector3::from(*p)).collect(),
            rotations: attitudes
                .iter()
                .map(|a| rotation_from_euler(a[0], a[1], a[2]))
                .collect(),
            yaws: attitudes.iter().map(|a| a[2]).collect(),
        }
    }
}

impl WaypointReference {
    /// The waypoint that holds at time t.
    #[inline]
    fn index(&self, t: f64) -> usize {
        self.times.partition_point(|&ti| ti <= t).max(1) - 1
    }
}

impl Reference for WaypointReference {
    #[inline]
    fn sample(&self, t: f64) -> ReferenceSample {
        let i = self.index(t);
        ReferenceSample::at_rest(self.positions[i], self.rotations[i], self.yaws[i])
    }

    #[inline]
    fn position(&self, t: f64) -> Vector3<f64> {
        self.positions[self.index(t)]
    }
}

/// What the controller tracks, by kind (the `[reference]` block).
#[derive(Debug, Clone, PartialEq)]
pub enum ReferenceSpec {
    Waypoints(Waypoints),
}

impl Default for ReferenceSpec {
    fn default() -> Self {
        ReferenceSpec::Waypoints(Waypoints::default())
    }
}

impl Tagged for ReferenceSpec {
    const KINDS: &'static [&'static str] = &["waypoints"];

    fn kind(&self) -> &'static str {
        match self {
            ReferenceSpec::Waypoints(_) => "waypoints",
        }
    }

    fn of_kind(_kind: &str) -> Self {
        ReferenceSpec::default()
    }

    fn visit_kind<V: Visitor>(&mut self, v: &mut V) -> Result<()> {
        match self {
            ReferenceSpec::Waypoints(w) => w.visit(v),
        }
    }

    fn check(&self, path: &Path) -> Result<()> {
        match self {
            ReferenceSpec::Waypoints(w) => w.check(path),
        }
    }
}

impl ReferenceSpec {
    /// The reference, ready to evaluate (shared by the run and its control law).
    pub fn build(&self) -> Arc<dyn Reference> {
        match self {
            ReferenceSpec::Waypoints(w) => Arc::new(WaypointReference::new(w)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn waypoints_hold_each_target_until_the_next_time() {
        let w = Waypoints {
            times: vec![0.0, 4.0],
            positions: vec![[1.0, 0.0, 0.0], [1.0, 1.0, 0.0]],
            attitudes: vec![[0.0, 0.0, 0.5], [0.0, 0.0, -0.5]],
        };
        let r = ReferenceSpec::Waypoints(w).build();
        assert_eq!(r.sample(-1.0).position, Vector3::new(1.0, 0.0, 0.0));
        assert_eq!(r.sample(3.999).yaw, 0.5);
        let s = r.sample(4.0);
        assert_eq!(s.position, Vector3::new(1.0, 1.0, 0.0));
        assert_eq!(s.attitude, rotation_from_euler(0.0, 0.0, -0.5));
        assert_eq!(
            (s.velocity, s.acceleration),
            (Vector3::zeros(), Vector3::zeros())
        );
    }
}
