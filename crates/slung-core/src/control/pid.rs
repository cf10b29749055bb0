//! Cascaded PID, the practitioner's baseline (docs/control.md §13): a position PID with
//! anti-windup (the saturated loop of `baseline.rs` plus an integral of the position error)
//! gives an acceleration command; its direction and the reference's heading give the
//! attitude command (with the reference's feed-forward rates, `attitude.rs`), tracked by a
//! PD on the ZYX Euler angles; the collective thrust keeps the commanded vertical force at
//! the current tilt. The rotors, untilted, are mixed to rotor speeds that the servo tracks.

use std::sync::Arc;

use nalgebra::Vector3;

use super::baseline::{baseline_limits, servo_gain, AttitudeInput, BaselineCore, OuterLoop};
use super::law::{ControlLaw, SampleInput, StageInput};
use crate::config::{Config, Field, Range, Visitor};
use crate::error::Result;
use crate::log::{Channel, FieldSpec, Log};
use crate::math::euler_from_rotation;
use crate::plant::{Plant, POS};
use crate::reference::Reference;

/// The thrust keeps the commanded vertical force up to this tilt's cosine (60 deg): beyond
/// it, compensating the tilt would ask for more thrust than is useful.
const TILT_COMPENSATION_FLOOR: f64 = 0.5;

/// Settings of the cascaded PID.
#[derive(Debug, Clone, PartialEq)]
pub struct PidConfig {
    /// Velocity command per metre of position error [1/s].
    pub k_p: f64,
    /// Acceleration command per m/s of velocity error [1/s].
    pub k_v: f64,
    /// Acceleration command per metre-second of integrated position error [1/s^3].
    pub k_i: f64,
    /// Largest |integral term| [m/s^2].
    pub integral_limit: f64,
    /// Attitude gain per unit inertia [1/s^2].
    pub k_att: f64,
    /// Angular-rate gain per unit inertia [1/s].
    pub k_rate: f64,
    pub v_max: f64,
    pub a_max: f64,
    pub swing_gain: f64,
    /// Gain of the rotor-speed servo [1/s].
    pub servo_gain: f64,
}

impl Default for PidConfig {
    fn default() -> Self {
        PidConfig {
            k_p: 2.0,
            k_v: 5.0,
            k_i: 1.0,
            integral_limit: 0.5,
            k_att: 400.0,
            k_rate: 28.0,
            v_max: 1.0,
            a_max: 1.5,
            swing_gain: 2.0,
            servo_gain: 100.0,
        }
    }
}

impl Config for PidConfig {
    fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<()> {
        use Range as R;
        v.number(
            &Field::new(
                "k_p",
                R::POSITIVE,
                "1/s",
                "velocity command per metre of position error",
            ),
            &mut self.k_p,
        )?;
        v.number(
            &Field::new(
                "k_v",
                R::POSITIVE,
                "1/s",
                "acceleration command per m/s of velocity error",
            ),
            &mut self.k_v,
        )?;
        v.number(
            &Field::new(
                "k_i",
                R::NON_NEGATIVE,
                "1/s^3",
                "acceleration command per m s of integrated position error; 0: no integral",
            ),
            &mut self.k_i,
        )?;
        v.number(
            &Field::new(
                "integral_limit",
                R::NON_NEGATIVE,
                "m/s^2",
                "largest |integral term| (anti-windup)",
            ),
            &mut self.integral_limit,
        )?;
        v.number(
            &Field::new(
                "k_att",
                R::POSITIVE,
                "1/s^2",
                "attitude gain per unit inertia",
            ),
            &mut self.k_att,
        )?;
        v.number(
            &Field::new(
                "k_rate",
                R::POSITIVE,
                "1/s",
                "angular-rate gain per unit inertia",
            ),
            &mut self.k_rate,
        )?;
        baseline_limits(v, &mut self.v_max, &mut self.a_max, &mut self.swing_gain)?;
        servo_gain(v, &mut self.servo_gain)
    }
}

/// The cascaded PID bound to one plant. Its states are the integrals of the position error
/// (x, y, z) [m s].
#[derive(Debug, Clone)]
pub struct Pid {
    pub config: PidConfig,
    core: BaselineCore,
    integral: Channel,
}

impl Pid {
    pub fn new(config: PidConfig, reference: Arc<dyn Reference>, plant: &Plant) -> Result<Self> {
        crate::config::validate(
            &mut config.clone(),
            &crate::config::Path::root().key("controller"),
        )?;
        let outer = OuterLoop::new(
            config.k_p,
            config.k_v,
            config.v_max,
            config.a_max,
            config.swing_gain,
            plant,
        );
        Ok(Pid {
            core: BaselineCore::new("pid", outer, config.servo_gain, reference, plant)?,
            integral: Channel::default(),
            config,
        })
    }

    /// The integral term [m/s^2] of the integrals `states`.
    fn integral_term(&self, states: &[f64]) -> Vector3<f64> {
        -Vector3::new(states[0], states[1], states[2]) * self.config.k_i
    }
}

/// `angle` wrapped into (-pi, pi].
fn wrap(angle: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let a = (angle + PI).rem_euclid(TAU) - PI;
    if a == -PI {
        PI
    } else {
        a
    }
}

impl ControlLaw for Pid {
    fn n_states(&self) -> usize {
        3
    }

    fn state_name(&self, i: usize) -> String {
        format!("position_error_integral.{}", ["x", "y", "z"][i])
    }

    fn declare_log(&mut self, log: &mut Log) {
        self.core.declare_log(log);
        self.integral = log.declare(
            FieldSpec::new(
                "position_error_integral",
                &[3],
                "m s",
                "integral of the position error (the PID's states)",
            )
            .labels(["x", "y", "z"]),
        );
    }

    fn sample(&mut self, input: &SampleInput<'_>, u: &mut [f64], saturated: &mut [bool]) {
        let (k_att, k_rate) = (self.config.k_att, self.config.k_rate);
        let attitude = |a: &AttitudeInput<'_>| {
            let (r, target) = (a.rotation, a.target);
            let (euler, wanted) = (
                euler_from_rotation(r),
                euler_from_rotation(&target.rotation),
            );
            let angle_error = Vector3::from_fn(|k, _| wrap(euler[k] - wanted[k]));
            let moment = (-angle_error * k_att - (a.omega - target.body_rate) * k_rate
                + target.body_accel)
                .component_mul(&a.inertia);
            (a.force.z / r[(2, 2)].max(TILT_COMPENSATION_FLOOR), moment)
        };
        let integral = self.integral_term(input.states);
        self.core.sample(input, &integral, attitude, u, saturated);
    }

    fn record(&self, log: &mut Log, states: &[f64]) {
        self.core.record(log);
        log.put(self.integral, states);
    }

    fn set_command(&mut self, command: &[f64]) -> Result<()> {
        self.core.set_command(command)
    }

    /// The position error, integrated only while neither command of its axis is at its
    /// limit (conditional integration, as of the latest sample: a limited command means a
    /// large error that the integral would only wind up on) and the integral term stays
    /// within `integral_limit`.
    fn state_derivative(&self, input: &StageInput<'_>, out: &mut [f64]) {
        let reference = self.core.reference.sample(input.t);
        let limit = self.config.integral_limit;
        for c in 0..3 {
            let error = input.x[POS + c] - reference.position[c];
            // The integral term -k_i I moves against the error.
            let push = -error;
            let term = -self.config.k_i * input.states[c];
            let command = &self.core.last.command;
            let limited = command.velocity_limited[c] != 0.0 || command.limited[c] != 0.0;
            let capped = (term >= limit && push > 0.0) || (term <= -limit && push < 0.0);
            out[c] = if limited || capped { 0.0 } else { error };
        }
    }
}
