//! What the two baselines (geometric, PID; docs/control.md §13) share: the translation
//! loop, saturated the way the FT-MSSC's chain is (the position error gives a velocity
//! command within +-v_max, the velocity error an acceleration command within +-a_max, per
//! axis, with the reference's velocity and acceleration fed forward on top of each, and the
//! swing feedback added to the velocity command before its limit), the thrust direction
//! and attitude target from its acceleration command, the untilted mixer and the servo to
//! rotor-speed rates, and the signals they log (`BaselineCore`). A baseline adds its
//! attitude law (the thrust and moment from the attitude target) and its own states.

use std::sync::Arc;

use nalgebra::{Matrix3, Vector3};

use super::attitude::{attitude_from_thrust, AttitudeTarget, Jet};
use super::fixed_rotors::{FixedRotors, RotorServo};
use super::law::SampleInput;
use super::setpoint::Tracked;
use super::swing::SwingFeedback;
use crate::config::{Field, Range, Visitor};
use crate::error::Result;
use crate::log::{Channel, FieldSpec, Log};
use crate::math::euler_from_rotation;
use crate::plant::{Plant, POS, RATE, VEL};
use crate::reference::{Reference, ReferenceSample};

/// Gains and limits of the translation loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OuterLoop {
    /// Velocity command per metre of position error [1/s].
    pub position_gain: f64,
    /// Acceleration command per m/s of velocity error [1/s].
    pub velocity_gain: f64,
    pub v_max: f64,
    pub a_max: f64,
    /// The FT-MSSC's swing feedback at the velocity level, without a washout.
    pub swing: SwingFeedback,
}

/// What the translation loop asks for at one sample.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct OuterCommand {
    /// Velocity command, reference velocity included [m/s].
    pub velocity: Vector3<f64>,
    /// Acceleration command, reference acceleration included [m/s^2].
    pub acceleration: Vector3<f64>,
    /// Per axis: +1 when the velocity limit bound from above, -1 from below, 0 not.
    pub velocity_limited: [f64; 3],
    /// Per axis: the same for the acceleration limit.
    pub limited: [f64; 3],
}

/// +1 when `value` exceeds `limit`, -1 when it is below `-limit`, 0 inside.
fn side(value: f64, limit: f64) -> f64 {
    if value > limit {
        1.0
    } else if value < -limit {
        -1.0
    } else {
        0.0
    }
}

impl OuterLoop {
    /// The loop of the given gains [1/s] and limits for `plant`, with the FT-MSSC's swing
    /// feedback of gain `swing_gain` [1/s] (no washout).
    pub fn new(
        position_gain: f64,
        velocity_gain: f64,
        v_max: f64,
        a_max: f64,
        swing_gain: f64,
        plant: &Plant,
    ) -> Self {
        OuterLoop {
            position_gain,
            velocity_gain,
            v_max,
            a_max,
            swing: SwingFeedback::new(
                swing_gain,
                plant.params.payload.length,
                plant.params.gravity,
                0.0,
                0,
            ),
        }
    }

    /// The commands at vehicle position `p` and velocity `v` with unit cable direction
    /// `cable`; `integral` [m/s^2] is added to the feedback acceleration before its limit
    /// (the PID's integral term; zero for none).
    pub fn command(
        &self,
        p: &Vector3<f64>,
        v: &Vector3<f64>,
        cable: &Vector3<f64>,
        reference: &ReferenceSample,
        integral: &Vector3<f64>,
    ) -> OuterCommand {
        let offset = self.swing.feedback(self.swing.input(cable, reference), &[]);
        let mut out = OuterCommand::default();
        for c in 0..3 {
            let swing = if c < 2 { offset[c] } else { 0.0 };
            let velocity = -self.position_gain * (p[c] - reference.position[c]) + swing;
            out.velocity_limited[c] = side(velocity, self.v_max);
            out.velocity[c] = reference.velocity[c] + velocity.clamp(-self.v_max, self.v_max);
            let feedback = self.velocity_gain * (out.velocity[c] - v[c]) + integral[c];
            out.limited[c] = side(feedback, self.a_max);
            out.acceleration[c] =
                reference.acceleration[c] + feedback.clamp(-self.a_max, self.a_max);
        }
        out
    }
}

/// The signals of one baseline sample.
#[derive(Debug, Clone, Default)]
pub struct BaselineSignals {
    pub command: OuterCommand,
    /// The attitude asked for.
    pub attitude: Matrix3<f64>,
    /// Collective thrust [N] and body moment [N m] asked for.
    pub thrust: f64,
    pub moment: Vector3<f64>,
    /// Rotor speeds asked for [rad/s].
    pub speeds: Vec<f64>,
}

/// The log fields of a baseline.
#[derive(Debug, Clone, Copy, Default)]
pub struct BaselineChannels {
    velocity_command: Channel,
    acceleration_command: Channel,
    attitude_target: Channel,
    thrust_command: Channel,
    moment_command: Channel,
    rotor_speed_command: Channel,
}

impl BaselineChannels {
    pub fn declare(log: &mut Log, n_rotors: usize) -> Self {
        let xyz = ["x", "y", "z"];
        BaselineChannels {
            velocity_command: log.declare(
                FieldSpec::new(
                    "velocity_command",
                    &[3],
                    "m/s",
                    "velocity command, reference velocity included",
                )
                .labels(xyz),
            ),
            acceleration_command: log.declare(
                FieldSpec::new(
                    "acceleration_command",
                    &[3],
                    "m/s^2",
                    "acceleration command, reference acceleration included",
                )
                .labels(xyz),
            ),
            attitude_target: log.declare(
                FieldSpec::new(
                    "attitude_target",
                    &[3],
                    "rad",
                    "the attitude the controller asks for, as ZYX Euler angles",
                )
                .labels(["roll", "pitch", "yaw"]),
            ),
            thrust_command: log.declare(FieldSpec::new(
                "thrust_command",
                &[],
                "N",
                "collective thrust asked for",
            )),
            moment_command: log.declare(
                FieldSpec::new("moment_command", &[3], "N m", "body moment asked for").labels(xyz),
            ),
            rotor_speed_command: log.declare(
                FieldSpec::new(
                    "rotor_speed_command",
                    &[n_rotors],
                    "rad/s",
                    "rotor speeds the servo tracks",
                )
                .labels((1..=n_rotors).map(|i| format!("omega_{i}"))),
            ),
        }
    }

    pub fn record(&self, log: &mut Log, s: &BaselineSignals) {
        log.put(self.velocity_command, s.command.velocity.as_slice());
        log.put(self.acceleration_command, s.command.acceleration.as_slice());
        log.put(self.attitude_target, &euler_from_rotation(&s.attitude));
        log.put(self.thrust_command, &[s.thrust]);
        log.put(self.moment_command, s.moment.as_slice());
        log.put(self.rotor_speed_command, &s.speeds);
    }
}

/// The saturation and swing-feedback fields every baseline has, described once.
pub(crate) fn baseline_limits<V: Visitor>(
    v: &mut V,
    v_max: &mut f64,
    a_max: &mut f64,
    swing_gain: &mut f64,
) -> Result<()> {
    use Range as R;
    v.number(
        &Field::new(
            "v_max",
            R::POSITIVE,
            "m/s",
            "limit on the velocity command's feedback part",
        ),
        v_max,
    )?;
    v.number(
        &Field::new(
            "a_max",
            R::POSITIVE,
            "m/s^2",
            "limit on the acceleration command's feedback part",
        ),
        a_max,
    )?;
    v.number(
        &Field::new(
            "swing_gain",
            R::NON_NEGATIVE,
            "1/s",
            "payload-offset feedback k_s at the velocity level; 0: off",
        ),
        swing_gain,
    )
}

/// The servo-gain field every baseline has, described once.
pub(crate) fn servo_gain<V: Visitor>(v: &mut V, gain: &mut f64) -> Result<()> {
    v.number(
        &Field::new(
            "servo_gain",
            Range::POSITIVE,
            "1/s",
            "gain of the servo from commanded rotor speeds to rotor-speed rates",
        ),
        gain,
    )
}

/// What an attitude law sees at one sample: the vehicle's attitude and body rate, the
/// force the translation loop asks of the rotors (world frame, gravity included), the
/// attitude target along it, and the vehicle's inertia.
pub struct AttitudeInput<'a> {
    pub rotation: &'a Matrix3<f64>,
    pub omega: Vector3<f64>,
    pub force: Vector3<f64>,
    pub target: &'a AttitudeTarget,
    /// Principal moments of inertia [kg m^2].
    pub inertia: Vector3<f64>,
}

/// The parts both baselines share, bound to one plant.
#[derive(Debug, Clone)]
pub struct BaselineCore {
    pub outer: OuterLoop,
    pub reference: Tracked,
    mixer: FixedRotors,
    servo: RotorServo,
    inertia: Vector3<f64>,
    total_mass: f64,
    gravity: f64,
    clipped: Vec<bool>,
    /// The latest sample's signals.
    pub last: BaselineSignals,
    channels: BaselineChannels,
}

impl BaselineCore {
    /// The core of the baseline `name` (for errors) on `plant`, its translation loop
    /// `outer`, its servo gain [1/s].
    pub fn new(
        name: &'static str,
        outer: OuterLoop,
        servo_gain: f64,
        reference: Arc<dyn Reference>,
        plant: &Plant,
    ) -> Result<Self> {
        let n = plant.n_rotors();
        Ok(BaselineCore {
            outer,
            reference: Tracked::new(reference),
            mixer: FixedRotors::new(plant, name)?,
            servo: RotorServo::new(servo_gain, plant),
            inertia: plant.inertia(),
            total_mass: plant.total_mass(),
            gravity: plant.params.gravity,
            clipped: vec![false; n],
            last: BaselineSignals {
                speeds: vec![0.0; n],
                ..BaselineSignals::default()
            },
            channels: BaselineChannels::default(),
        })
    }

    pub fn declare_log(&mut self, log: &mut Log) {
        self.channels = BaselineChannels::declare(log, self.clipped.len());
    }

    /// A position set-point (x, y, z) [m] in place of the reference's position from the
    /// next sample on (`ControlLaw::set_command`).
    pub fn set_command(&mut self, command: &[f64]) -> Result<()> {
        self.reference.set(command)
    }

    pub fn record(&self, log: &mut Log) {
        self.channels.record(log, &self.last);
    }

    /// One sample: the translation loop's command (with `integral` [m/s^2] added, zero
    /// for none), the force `m (a_c + g e3)` with m the vehicle and payload together, the
    /// attitude target with body z along it and the reference's heading, then `attitude`'s
    /// thrust [N] and moment [N m] mixed to rotor speeds that the servo's rates `u` track.
    pub fn sample(
        &mut self,
        input: &SampleInput<'_>,
        integral: &Vector3<f64>,
        attitude: impl FnOnce(&AttitudeInput<'_>) -> (f64, Vector3<f64>),
        u: &mut [f64],
        saturated: &mut [bool],
    ) {
        let (x, rates) = (input.x, input.rates);
        let reference = self.reference.sample(input.t);
        let p = Vector3::new(x[POS], x[POS + 1], x[POS + 2]);
        let v = Vector3::new(x[VEL], x[VEL + 1], x[VEL + 2]);
        let command = self
            .outer
            .command(&p, &v, &rates.cable, &reference, integral);
        let m = self.total_mass;
        let force = (command.acceleration + Vector3::z() * self.gravity) * m;
        let target = attitude_from_thrust(
            &Jet::new(force, reference.jerk * m, reference.snap * m),
            reference.yaw,
            reference.yaw_rate,
            reference.yaw_acceleration,
        );
        let (thrust, moment) = attitude(&AttitudeInput {
            rotation: &rates.rotation,
            omega: Vector3::new(x[RATE], x[RATE + 1], x[RATE + 2]),
            force,
            target: &target,
            inertia: self.inertia,
        });
        self.mixer
            .speeds(thrust, &moment, &mut self.last.speeds, &mut self.clipped);
        self.servo.rates(
            x,
            &self.last.speeds,
            &self.clipped,
            input.hold,
            u,
            saturated,
        );
        self.last.command = command;
        self.last.attitude = target.rotation;
        self.last.thrust = thrust;
        self.last.moment = moment;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn loop_() -> OuterLoop {
        OuterLoop {
            position_gain: 2.0,
            velocity_gain: 5.0,
            v_max: 1.0,
            a_max: 1.5,
            swing: SwingFeedback::new(2.0, 1.0, 9.81, 0.0, 0),
        }
    }

    #[test]
    fn small_errors_give_the_linear_law_with_feed_forward() {
        let mut r = ReferenceSample::at_rest(Vector3::new(1.0, 2.0, 3.0), Matrix3::identity(), 0.0);
        r.velocity = Vector3::new(0.5, -0.5, 0.1);
        r.acceleration = Vector3::new(0.2, 0.0, -0.3);
        let p = Vector3::new(1.1, 1.95, 3.0);
        let v = Vector3::new(0.45, -0.4, 0.1);
        let cable = Vector3::new(0.01, -0.02, -1.0).normalize();
        let c = loop_().command(&p, &v, &cable, &r, &Vector3::new(0.01, 0.0, 0.0));
        // The payload carried along the reference without swinging hangs along
        // -(a_ref + g e3): the feedback acts on the offset beyond that.
        let hanging = -(r.acceleration + Vector3::z() * 9.81).normalize();
        for k in 0..3 {
            let swing = if k < 2 {
                2.0 * (cable[k] - hanging[k])
            } else {
                0.0
            };
            let vel = r.velocity[k] - 2.0 * (p[k] - r.position[k]) + swing;
            let extra = if k == 0 { 0.01 } else { 0.0 };
            let acc = r.acceleration[k] + 5.0 * (vel - v[k]) + extra;
            assert!((c.velocity[k] - vel).abs() < 1e-15);
            assert!((c.acceleration[k] - acc).abs() < 1e-14);
            assert_eq!((c.limited[k], c.velocity_limited[k]), (0.0, 0.0));
        }
    }

    #[test]
    fn large_errors_are_limited_per_axis_on_top_of_the_reference() {
        let mut r =
            ReferenceSample::at_rest(Vector3::new(3.0, -2.0, 0.0), Matrix3::identity(), 0.0);
        r.velocity = Vector3::new(1.2, 0.0, 0.0);
        r.acceleration = Vector3::new(0.8, 0.0, 0.0);
        let c = loop_().command(
            &Vector3::zeros(),
            &Vector3::zeros(),
            &-Vector3::z(),
            &r,
            &Vector3::zeros(),
        );
        assert_eq!(c.velocity, Vector3::new(2.2, -1.0, 0.0));
        assert_eq!(c.acceleration, Vector3::new(2.3, -1.5, 0.0));
        assert_eq!(c.limited, [1.0, -1.0, 0.0]);
        assert_eq!(c.velocity_limited, [1.0, -1.0, 0.0]);
    }
}
