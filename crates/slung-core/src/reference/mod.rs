//! The reference a control law tracks, read through one interface: position and its
//! derivatives up to snap, attitude and yaw, at any time (docs/references.md). The
//! kinds: waypoints (steps), minimum-jerk and minimum-snap paths through points, a
//! circle, a figure-eight, and a limited straight move; the smooth ones may be
//! convolved with an input shaper.

mod orbit;
mod profile;
mod shaping;
mod spline;
mod waypoints;

use std::sync::Arc;

use nalgebra::{Matrix3, Vector3};

use crate::config::{Config, Path, Tagged, Visitor};
use crate::error::{Result, SlungError};

pub use orbit::{Curve, Orbit, OrbitReference};
pub use profile::{Profile, ProfileReference};
pub use shaping::{Impulses, Shaped, ShaperConfig, ShaperMethod, DEFAULT_MODE};
pub use spline::{PolynomialPath, Spline};
use waypoints::WaypointReference;
pub use waypoints::Waypoints;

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

    /// The reference position at time `t` [m]: what the run's checks read (override it
    /// where it is cheaper than a whole sample).
    fn position(&self, t: f64) -> Vector3<f64> {
        self.sample(t).position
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

/// Refuses `key`'s `rows` rows (under `path`) unless there is one per time (`times`).
pub(crate) fn check_one_per_time(path: &Path, key: &str, rows: usize, times: usize) -> Result<()> {
    if rows == times {
        return Ok(());
    }
    Err(path.key(key).error(
        format!("{rows} rows"),
        format!("one row per time ({times} rows)"),
    ))
}

/// What the controller tracks, by kind (the `[reference]` block).
#[derive(Debug, Clone, PartialEq)]
pub enum ReferenceSpec {
    Waypoints(Waypoints),
    /// Minimum-jerk path through points at given times.
    MinJerk(PolynomialPath),
    /// Minimum-snap path through points at given times.
    MinSnap(PolynomialPath),
    Circle(Orbit),
    FigureEight(Orbit),
    /// A limited straight rest-to-rest move.
    Profile(Profile),
}

impl Default for ReferenceSpec {
    fn default() -> Self {
        ReferenceSpec::Waypoints(Waypoints::default())
    }
}

impl Tagged for ReferenceSpec {
    const KINDS: &'static [&'static str] = &[
        "waypoints",
        "min_jerk",
        "min_snap",
        "circle",
        "figure_eight",
        "profile",
    ];

    fn kind(&self) -> &'static str {
        match self {
            ReferenceSpec::Waypoints(_) => "waypoints",
            ReferenceSpec::MinJerk(_) => "min_jerk",
            ReferenceSpec::MinSnap(_) => "min_snap",
            ReferenceSpec::Circle(_) => "circle",
            ReferenceSpec::FigureEight(_) => "figure_eight",
            ReferenceSpec::Profile(_) => "profile",
        }
    }

    fn of_kind(kind: &str) -> Self {
        match kind {
            "min_jerk" => ReferenceSpec::MinJerk(PolynomialPath::default()),
            "min_snap" => ReferenceSpec::MinSnap(PolynomialPath::default()),
            "circle" => ReferenceSpec::Circle(Orbit::default()),
            "figure_eight" => ReferenceSpec::FigureEight(Orbit::default()),
            "profile" => ReferenceSpec::Profile(Profile::default()),
            _ => ReferenceSpec::default(),
        }
    }

    fn visit_kind<V: Visitor>(&mut self, v: &mut V) -> Result<()> {
        match self {
            ReferenceSpec::Waypoints(w) => w.visit(v),
            ReferenceSpec::MinJerk(p) | ReferenceSpec::MinSnap(p) => p.visit(v),
            ReferenceSpec::Circle(o) | ReferenceSpec::FigureEight(o) => o.visit(v),
            ReferenceSpec::Profile(p) => p.visit(v),
        }
    }

    fn check(&self, path: &Path) -> Result<()> {
        match self {
            ReferenceSpec::Waypoints(w) => w.check(path),
            ReferenceSpec::MinJerk(p) | ReferenceSpec::MinSnap(p) => p.check(path),
            ReferenceSpec::Circle(o) | ReferenceSpec::FigureEight(o) => o.check(path),
            ReferenceSpec::Profile(p) => p.check(path),
        }
    }
}

/// `base`, convolved with `shaper` when there is one.
fn shaped<R: Reference + 'static>(
    base: R,
    shaper: &Option<ShaperConfig>,
    (start, end): (f64, f64),
) -> Arc<dyn Reference> {
    match shaper {
        Some(s) => Arc::new(Shaped::new(base, s.impulses(), start, end)),
        None => Arc::new(base),
    }
}

impl ReferenceSpec {
    /// The reference, ready to evaluate (shared by the run and its control law).
    pub fn build(&self) -> Result<Arc<dyn Reference>> {
        Ok(match self {
            ReferenceSpec::Waypoints(w) => Arc::new(WaypointReference::new(w)),
            ReferenceSpec::MinJerk(p) | ReferenceSpec::MinSnap(p) => {
                let order = if matches!(self, ReferenceSpec::MinJerk(_)) {
                    3
                } else {
                    4
                };
                let spline = Spline::new(p, order).ok_or_else(|| {
                    SlungError::invalid(
                        "reference.times",
                        format!("{:?}", p.times),
                        "segment durations the path's linear system can be solved for \
                         (these are too disparate)",
                    )
                })?;
                let span = spline.span();
                shaped(spline, &p.shaper, span)
            }
            ReferenceSpec::Circle(o) => Arc::new(OrbitReference::new(o, Curve::Circle)),
            ReferenceSpec::FigureEight(o) => Arc::new(OrbitReference::new(o, Curve::FigureEight)),
            ReferenceSpec::Profile(p) => {
                let impulses = p.shaper.as_ref().map(ShaperConfig::impulses);
                let profile = ProfileReference::new(p, impulses.as_ref());
                let span = profile.span();
                shaped(profile, &p.shaper, span)
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::rotation_from_euler;

    #[test]
    fn waypoints_hold_each_target_until_the_next_time() {
        let w = Waypoints {
            times: vec![0.0, 4.0],
            positions: vec![[1.0, 0.0, 0.0], [1.0, 1.0, 0.0]],
            attitudes: vec![[0.0, 0.0, 0.5], [0.0, 0.0, -0.5]],
        };
        let r = ReferenceSpec::Waypoints(w).build().unwrap();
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
