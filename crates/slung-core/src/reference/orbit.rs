//! Closed curves flown at a steady rate after a smooth start: a horizontal circle and a
//! figure-eight (docs/references.md §1).
//!
//! Both are traced by a phase θ(t) whose rate rises from rest to Ω = 2π/period over the
//! ramp time, as the rest-to-rest minimum-jerk polynomial does:
//! θ' = Ω σ(τ), σ = 10τ³ - 15τ⁴ + 6τ⁵, τ = (t - start_time)/ramp, so that θ'' and θ'''
//! start and end at zero and the position is continuous up to its jerk.

use nalgebra::{Complex, Vector3};

use super::{Reference, ReferenceSample};
use crate::config::{Config, Field, Range, Visitor};
use crate::error::Result;
use crate::math::rotation_from_euler;

/// A closed horizontal curve (the `circle` and `figure_eight` blocks).
#[derive(Debug, Clone, PartialEq)]
pub struct Orbit {
    /// Centre [m] (its z is the flight height).
    pub center: [f64; 3],
    /// Radius of the circle; half the width of the figure-eight along x [m].
    pub radius: f64,
    /// Time of one lap at full speed [s].
    pub period: f64,
    /// Heading, held [rad].
    pub yaw: f64,
    /// Time over which the phase rate rises from rest to full speed [s].
    pub ramp: f64,
    /// The phase at the start [rad].
    pub phase: f64,
    /// When the motion starts [s]; the start point holds before.
    pub start_time: f64,
}

impl Default for Orbit {
    fn default() -> Self {
        Orbit {
            center: [0.0; 3],
            radius: 1.0,
            period: 10.0,
            yaw: 0.0,
            // About 1.5 periods of the default swing mode (2.66 s): the ramp's jerk stays
            // small against the pendulum, and the peak tangential acceleration is
            // 1.875 R Ω/ramp (0.29 m/s^2 for R = 1 m, 10 s).
            ramp: 4.0,
            phase: 0.0,
            start_time: 0.0,
        }
    }
}

impl Config for Orbit {
    fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<()> {
        use Range as R;
        v.numbers(
            &Field::new(
                "center",
                R::ANY,
                "m",
                "centre (x, y, z); z is the flight height",
            ),
            &mut self.center,
        )?;
        v.number(
            &Field::new(
                "radius",
                R::POSITIVE,
                "m",
                "circle: radius; figure-eight: half its width along x (its lobes are \
                 radius/2 high along y)",
            ),
            &mut self.radius,
        )?;
        v.number(
            &Field::new("period", R::POSITIVE, "s", "time of one lap at full speed"),
            &mut self.period,
        )?;
        v.number(
            &Field::new("yaw", R::ANY, "rad", "heading, held"),
            &mut self.yaw,
        )?;
        v.number(
            &Field::new(
                "ramp",
                R::NON_NEGATIVE,
                "s",
                "time over which the speed rises smoothly from rest (0: full speed at once)",
            ),
            &mut self.ramp,
        )?;
        v.number(
            &Field::new(
                "phase",
                R::ANY,
                "rad",
                "phase at the start: the circle starts at centre + radius (cos, sin)(phase)",
            ),
            &mut self.phase,
        )?;
        v.number(
            &Field::new(
                "start_time",
                R::ANY,
                "s",
                "when the motion starts; the start point holds before",
            ),
            &mut self.start_time,
        )
    }
}

/// Which curve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Curve {
    /// centre + R (cos θ, sin θ, 0).
    Circle,
    /// Gerono's lemniscate: centre + (R sin θ, (R/2) sin 2θ, 0).
    FigureEight,
}

/// A curve, ready to evaluate.
#[derive(Debug, Clone)]
pub struct OrbitReference {
    orbit: Orbit,
    curve: Curve,
}

impl OrbitReference {
    pub fn new(orbit: &Orbit, curve: Curve) -> Self {
        OrbitReference {
            orbit: orbit.clone(),
            curve,
        }
    }

    /// The phase θ and its first four time derivatives at t.
    fn phase(&self, t: f64) -> [f64; 5] {
        let o = &self.orbit;
        let omega = 2.0 * std::f64::consts::PI / o.period;
        let elapsed = t - o.start_time;
        if elapsed <= 0.0 {
            return [o.phase, 0.0, 0.0, 0.0, 0.0];
        }
        if elapsed >= o.ramp {
            return [
                o.phase + omega * (elapsed - o.ramp / 2.0),
                omega,
                0.0,
                0.0,
                0.0,
            ];
        }
        let (r, s) = (o.ramp, elapsed / o.ramp);
        let s2 = s * s;
        [
            o.phase + omega * r * s2 * s2 * (2.5 - 3.0 * s + s2),
            omega * s2 * s * (10.0 - 15.0 * s + 6.0 * s2),
            omega / r * s2 * (30.0 - 60.0 * s + 30.0 * s2),
            omega / (r * r) * s * (60.0 - 180.0 * s + 120.0 * s2),
            omega / (r * r * r) * (60.0 - 360.0 * s + 360.0 * s2),
        ]
    }
}

/// `amplitude e^(i n θ)` and its first four time derivatives, from θ's.
fn rotating(amplitude: f64, n: f64, theta: &[f64; 5]) -> [Complex<f64>; 5] {
    let [th, d1, d2, d3, d4] = theta.map(|v| v * n);
    let i = Complex::new(0.0, 1.0);
    let z = Complex::from_polar(amplitude, th);
    [
        z,
        i * d1 * z,
        (i * d2 - d1 * d1) * z,
        (i * (d3 - d1 * d1 * d1) - 3.0 * d1 * d2) * z,
        (i * (d4 - 6.0 * d1 * d1 * d2) - 3.0 * d2 * d2 - 4.0 * d1 * d3 + d1.powi(4)) * z,
    ]
}

impl Reference for OrbitReference {
    fn sample(&self, t: f64) -> ReferenceSample {
        let o = &self.orbit;
        let theta = self.phase(t);
        let planar: [(f64, f64); 5] = match self.curve {
            Curve::Circle => rotating(o.radius, 1.0, &theta).map(|z| (z.re, z.im)),
            Curve::FigureEight => {
                let x = rotating(o.radius, 1.0, &theta);
                let y = rotating(o.radius / 2.0, 2.0, &theta);
                std::array::from_fn(|k| (x[k].im, y[k].im))
            }
        };
        let v = |k: usize| Vector3::new(planar[k].0, planar[k].1, 0.0);
        ReferenceSample {
            position: Vector3::from(o.center) + v(0),
            velocity: v(1),
            acceleration: v(2),
            jerk: v(3),
            snap: v(4),
            ..ReferenceSample::at_rest(
                Vector3::zeros(),
                rotation_from_euler(0.0, 0.0, o.yaw),
                o.yaw,
            )
        }
    }
}
