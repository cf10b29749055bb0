//! A waypoint schedule: steps of position and attitude.

use nalgebra::{Matrix3, Vector3};

use super::{check_increasing, check_one_per_time, Reference, ReferenceSample};
use crate::config::{Config, Field, Len, Path, Range, Visitor};
use crate::error::Result;
use crate::math::rotation_from_euler;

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
        let n = self.times.len();
        check_one_per_time(path, "positions", self.positions.len(), n)?;
        if !self.attitudes.is_empty() {
            check_one_per_time(path, "attitudes", self.attitudes.len(), n)?;
        }
        Ok(())
    }
}

/// Waypoints in a form quick to evaluate.
#[derive(Debug, Clone)]
pub(super) struct WaypointReference {
    times: Vec<f64>,
    positions: Vec<Vector3<f64>>,
    rotations: Vec<Matrix3<f64>>,
    yaws: Vec<f64>,
}

impl WaypointReference {
    pub(super) fn new(w: &Waypoints) -> Self {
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
