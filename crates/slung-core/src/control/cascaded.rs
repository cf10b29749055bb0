//! The cascaded FT-MSSC for a vehicle with fixed rotors (docs/control.md §12).
//!
//! With fixed rotors the input matrix B has rank 4: only the thrust along the body z axis
//! and the three moments respond to the rotor speeds, so the paper's six independent chains
//! are ill posed. The cascade keeps the paper's chain on every channel and closes the
//! missing lateral authority through the attitude:
//! - the translation chains (x, y, z; errors p - p_ref, v - v_ref, a - a_ref) give the
//!   acceleration virtual control z3d, hence the desired acceleration a_d = a_ref + z3d;
//! - the thrust vector that gives a_d at the current state, with the payload-aware mass:
//!   `F_d = R F_b + M_nom (a_d - a)` (exact for the cable-aware M_nom: the vehicle's
//!   acceleration is affine in the rotor force with slope M_nom^-1, docs/control.md §5);
//! - the attitude target R_d: body z along F_d, the reference's heading, with the body rates
//!   and angular acceleration the reference's jerk and snap give it (`attitude.rs`);
//! - the attitude chains (roll, pitch, yaw; errors log(R_d^T R), omega - R^T R_d Omega_d and
//!   its derivative) track it;
//! - the rotor speeds are allocated (`Allocator`, attitude first) to the rotational rows and
//!   to the translational rows of B, whose reachable part is the thrust along b3 the
//!   translation chains' commanded jerk asks for.

use std::sync::Arc;

use nalgebra::{Matrix3, Vector3, Vector6};

use super::adaptation::{self, ADAPTIVE_STATES, CHANNELS};
use super::allocation::{Allocation, Allocator, InputMatrix};
use super::attitude::{attitude_from_thrust, AttitudeTarget, Jet};
use super::chain::{evaluate_chains, ChainGains, ChainInput, ChainOutput, ChainPowers};
use super::fixed_rotors::ActuatorRange;
use super::law::{ControlLaw, SampleInput, StageInput};
use super::setpoint::Tracked;
use super::signals::ChainChannels;
use super::swing::SwingFeedback;
use super::{MassModel, MsscConfig};
use crate::error::Result;
use crate::log::{Channel, FieldSpec, Log};
use crate::math::{euler_from_rotation, log_so3};
use crate::plant::{Plant, Rates, ACT, POS, RATE, VEL};
use crate::reference::{Reference, ReferenceSample};
use crate::rotors::{TiltTrig, WrenchJacobian};

/// What one control sample of the cascade produced.
#[derive(Debug, Clone, Default)]
pub struct CascadeSample {
    /// x, y, z, then roll, pitch, yaw (attitude errors relative to the target).
    pub chains: [ChainOutput; CHANNELS],
    /// The thrust vector F_d, world frame [N].
    pub force: Vector3<f64>,
    /// The attitude target R_d and its rates.
    pub target: Option<AttitudeTarget>,
    /// The allocation over the rotor speeds.
    pub allocation: Allocation,
    /// The swing feedback's input and the feedback added to z2d of x and y [m/s].
    pub swing_input: [f64; 2],
    pub swing_feedback: [f64; 2],
}

/// The chains at one state, with what the cascade derived between its two halves.
struct Cascade {
    chains: [ChainOutput; CHANNELS],
    swing_input: [f64; 2],
    swing_feedback: [f64; 2],
    force: Vector3<f64>,
    target: AttitudeTarget,
    reference: ReferenceSample,
}

/// The robust (or, with `adaptive`, the adaptive) cascaded FT-MSSC bound to one plant.
#[derive(Debug, Clone)]
pub struct CascadedMssc {
    pub config: MsscConfig,
    translation: ChainGains,
    rotation: ChainGains,
    translation_powers: ChainPowers<3>,
    rotation_powers: ChainPowers<3>,
    reference: Tracked,
    allocator: Allocator,
    jacobian: WrenchJacobian,
    /// B's rotor-speed columns.
    input: InputMatrix,
    actuators: Vec<ActuatorRange>,
    pull: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    /// The rates asked for before limits, every actuator (tilts, then rotor speeds).
    requested: Vec<f64>,
    last: CascadeSample,
    inertia: Vector3<f64>,
    vehicle_mass: f64,
    total_mass: f64,
    weight: f64,
    swing: SwingFeedback,
    hover_speed: f64,
    n_rotors: usize,
    /// Control period of the latest sample [s] (0 before the first).
    hold: f64,
    channels: CascadeChannels,
}

#[derive(Debug, Clone, Copy, Default)]
struct CascadeChannels {
    chains: ChainChannels,
    attitude_target: Channel,
    force_command: Channel,
    swing_feedback: Channel,
}

impl CascadedMssc {
    /// The cascade for `plant` (fixed or tilting rotors; tilts are pulled to zero at the
    /// null-space gain), tracking `reference`.
    pub fn new(config: MsscConfig, reference: Arc<dyn Reference>, plant: &Plant) -> Result<Self> {
        config.validate()?;
        // The same refusal as the baselines': untilted rotors must give a thrust and three
        // independent moments (at least four rotors, a reaction torque for yaw).
        super::fixed_rotors::FixedRotors::new(plant, "mssc")?;
        let n = plant.n_rotors();
        let actuators = ActuatorRange::of(plant);
        let weight = actuators[2 * n..].iter().map(|a| a.rate * a.rate).collect();
        let translation = ChainGains {
            q: config.q,
            gamma: config.gamma,
            k: config.k,
            switching_gain: config.switching_gain,
            boundary_layer: config.boundary_layer,
            z2d_max: config.v_max,
            z3d_max: config.a_max,
        };
        let rotation = ChainGains {
            k: config.attitude_k,
            z2d_max: f64::INFINITY,
            z3d_max: f64::INFINITY,
            ..translation
        };
        let (t, r) = (&translation, &rotation);
        Ok(CascadedMssc {
            translation_powers: ChainPowers::new([t, t, t]),
            rotation_powers: ChainPowers::new([r, r, r]),
            translation,
            rotation,
            reference: Tracked::new(reference),
            allocator: Allocator::new(weight),
            jacobian: vec![[0.0; 6]; 3 * n],
            input: vec![[0.0; 6]; n],
            actuators,
            pull: vec![0.0; n],
            lower: vec![0.0; n],
            upper: vec![0.0; n],
            requested: vec![0.0; 3 * n],
            last: CascadeSample::default(),
            inertia: plant.inertia(),
            vehicle_mass: plant.params.vehicle.mass,
            total_mass: plant.total_mass(),
            weight: plant.total_mass() * plant.params.gravity,
            swing: SwingFeedback::new(
                config.swing_gain,
                plant.params.payload.length,
                plant.params.gravity,
                config.swing_washout,
                adaptation::n_states(config.adaptive.as_ref()),
            ),
            hover_speed: plant.hover_speed(),
            n_rotors: n,
            hold: 0.0,
            channels: CascadeChannels::default(),
            config,
        })
    }

    /// M_nom and M_nom^-1 of the mass model at cable direction `cable`.
    fn masses(&self, cable: &Vector3<f64>) -> (Matrix3<f64>, Matrix3<f64>) {
        let (big_m, total) = (self.vehicle_mass, self.total_mass);
        let eye = Matrix3::identity();
        match self.config.mass_model {
            MassModel::Vehicle => (eye * big_m, eye / big_m),
            MassModel::Total => (eye * total, eye / total),
            MassModel::CableAware => {
                let rr = cable * cable.transpose();
                (
                    (eye - rr) * big_m + rr * total,
                    (eye - rr) / big_m + rr / total,
                )
            }
        }
    }

    /// The six chains at state x, the thrust vector and attitude target between them.
    fn cascade(&self, t: f64, x: &[f64], rates: &Rates, states: &[f64], with_w: bool) -> Cascade {
        let reference = self.reference.sample(t);
        let adaptive = self.config.adaptive.as_ref();
        let input = |c: usize, z: [f64; 3], z2d_offset: f64| ChainInput {
            z,
            nu: adaptation::finite_time_gains(self.config.nu, adaptive, c, states),
            z2d_offset,
            switching_gain: adaptation::switching_gain(
                self.config.switching_gain,
                adaptive,
                c,
                states,
            ),
        };
        // Swing feedback (docs/control.md §7): toward the payload's horizontal offset beyond
        // the quasi-static one, as the six-channel design's.
        let swing_input = self.swing.input(&rates.cable, &reference);
        let offset = self.swing.feedback(swing_input, states);
        let translation: [ChainInput; 3] = std::array::from_fn(|c| {
            let z = [
                x[POS + c] - reference.position[c],
                x[VEL + c] - reference.velocity[c],
                rates.accel[c] - reference.acceleration[c],
            ];
            input(c, z, if c < 2 { offset[c] } else { 0.0 })
        });
        let g = &self.translation;
        let t_out = evaluate_chains([g, g, g], &self.translation_powers, &translation, with_w);

        let (mass, _) = self.masses(&rates.cable);
        let z3 = Vector3::from_fn(|c, _| translation[c].z[2]);
        let z3d = Vector3::from_fn(|c, _| t_out[c].z3d);
        let rotor_force = rates.rotation * rates.force_body;
        let mut force = rotor_force - mass * (z3 - z3d);
        // Upside down, weightless or NaN: no attitude points such a thrust; keep the current.
        if force.z.is_nan() || force.z <= 1e-3 * self.weight {
            force = if rotor_force.z > 0.0 {
                rotor_force
            } else {
                Vector3::z() * self.weight
            };
        }
        let thrust = Jet::new(force, mass * reference.jerk, mass * reference.snap);
        let target = attitude_from_thrust(
            &thrust,
            reference.yaw,
            reference.yaw_rate,
            reference.yaw_acceleration,
        );

        let error = target.rotation.transpose() * rates.rotation;
        let attitude_error = log_so3(&error);
        let to_body = error.transpose();
        let omega = Vector3::new(x[RATE], x[RATE + 1], x[RATE + 2]);
        let omega_d = to_body * target.body_rate;
        // d/dt (omega - R^T R_d Omega_d) = omega' + omega x (R^T R_d Omega_d) - R^T R_d Omega_d'.
        let rate_error_rate = rates.ang_accel + omega.cross(&omega_d) - to_body * target.body_accel;
        let rotation: [ChainInput; 3] = std::array::from_fn(|a| {
            let z = [attitude_error[a], omega[a] - omega_d[a], rate_error_rate[a]];
            input(3 + a, z, 0.0)
        });
        let g = &self.rotation;
        let r_out = evaluate_chains([g, g, g], &self.rotation_powers, &rotation, with_w);
        Cascade {
            chains: std::array::from_fn(|c| if c < 3 { t_out[c] } else { r_out[c - 3] }),
            swing_input,
            swing_feedback: offset,
            force,
            target,
            reference,
        }
    }

    /// The adaptive states' derivatives from the chains at that state.
    fn adaptation_rates(&self, chains: &[ChainOutput; CHANNELS], states: &[f64], out: &mut [f64]) {
        let Some(a) = &self.config.adaptive else {
            return;
        };
        let t: [ChainOutput; 3] = std::array::from_fn(|c| chains[c]);
        let r: [ChainOutput; 3] = std::array::from_fn(|c| chains[c + 3]);
        let (t, r) = (
            self.translation_powers.adaptation_drives(&t),
            self.rotation_powers.adaptation_drives(&r),
        );
        let drives = std::array::from_fn(|c| if c < 3 { t[c] } else { r[c - 3] });
        adaptation::rates(a, chains, &drives, states, self.hold, out);
    }

    /// One control sample; the rates to apply are written into `u` (every actuator).
    #[allow(clippy::too_many_arguments)]
    fn sample_into(
        &mut self,
        t: f64,
        x: &[f64],
        rates: &Rates,
        states: &[f64],
        plant: &Plant,
        hold: f64,
        trig: Option<&[TiltTrig]>,
        u: &mut [f64],
        saturated: &mut [bool],
    ) {
        let n = self.n_rotors;
        let act = &x[ACT..ACT + 3 * n];
        match trig {
            Some(trig) => plant
                .rotors
                .wrench_jacobian_at(trig, &act[2 * n..], &mut self.jacobian),
            None => plant.rotors.wrench_jacobian(act, &mut self.jacobian),
        }
        self.hold = hold;
        let cascade = self.cascade(t, x, rates, states, true);

        let omega = Vector3::new(x[RATE], x[RATE + 1], x[RATE + 2]);
        let (_, inv_mass) = self.masses(&rates.cable);
        // As the six-channel design (docs/control.md §4): d/dt (R F_b) = R (w x F_b) + R dF_b/da U,
        // d/dt w' = I^-1 (dtau/da U - w' x I w - w x I w').
        let drift_t = inv_mass * (rates.rotation * omega.cross(&rates.force_body));
        let i_omega = self.inertia.component_mul(&omega);
        let i_alpha = self.inertia.component_mul(&rates.ang_accel);
        let drift_r =
            -(rates.ang_accel.cross(&i_omega) + omega.cross(&i_alpha)).component_div(&self.inertia);
        let map_t = inv_mass * rates.rotation;
        for (col, jac) in self.input.iter_mut().zip(&self.jacobian[2 * n..]) {
            let dt = map_t * Vector3::new(jac[0], jac[1], jac[2]);
            for k in 0..3 {
                col[k] = dt[k];
                col[k + 3] = jac[k + 3] / self.inertia[k];
            }
        }
        let drift = Vector6::new(
            drift_t[0], drift_t[1], drift_t[2], drift_r[0], drift_r[1], drift_r[2],
        );
        let chains = &cascade.chains;
        let demand: [f64; 6] = std::array::from_fn(|c| {
            let feed_forward = if c < 3 {
                cascade.reference.jerk[c]
            } else {
                0.0
            };
            feed_forward + chains[c].w - drift[c]
        });
        let gain = self.config.null_space_gain;
        for i in 0..n {
            let j = 2 * n + i;
            self.pull[i] = -gain * (act[j] - self.hover_speed);
            (self.lower[i], self.upper[i]) = self.actuators[j].rate_box(act[j], hold);
        }
        self.allocator.allocate_into(
            &self.input,
            &demand,
            &self.pull,
            &self.lower,
            &self.upper,
            &mut self.last.allocation,
        );
        let allocation = &self.last.allocation;
        for j in 0..3 * n {
            if j < 2 * n {
                // Tilts (if any) pulled to zero, like the null-space pull of the six channels.
                let request = -gain * act[j];
                let (lower, upper) = self.actuators[j].rate_box(act[j], hold);
                self.requested[j] = request;
                u[j] = request.clamp(lower, upper);
                saturated[j] = request < lower || request > upper;
            } else {
                self.requested[j] = allocation.requested[j - 2 * n];
                u[j] = allocation.u[j - 2 * n];
                saturated[j] = allocation.saturated[j - 2 * n];
            }
        }
        self.last.chains = cascade.chains;
        self.last.swing_input = cascade.swing_input;
        self.last.swing_feedback = cascade.swing_feedback;
        self.last.force = cascade.force;
        self.last.target = Some(cascade.target);
    }

    /// The most recent control sample.
    pub fn last_sample(&self) -> &CascadeSample {
        &self.last
    }
}

impl ControlLaw for CascadedMssc {
    fn n_states(&self) -> usize {
        adaptation::n_states(self.config.adaptive.as_ref()) + self.swing.n_states()
    }

    fn state_name(&self, i: usize) -> String {
        self.swing
            .state_name(i)
            .unwrap_or_else(|| adaptation::state_name(i))
    }

    fn declare_log(&mut self, log: &mut Log) {
        let xyz = ["x", "y", "z"];
        self.channels = CascadeChannels {
            chains: ChainChannels::declare(
                log,
                self.n_rotors,
                "sliding variables s_1..s_3 per channel (attitude relative to its target)",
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
            force_command: log.declare(
                FieldSpec::new(
                    "force_command",
                    &[3],
                    "N",
                    "the rotor force the controller asks for, world frame",
                )
                .labels(xyz),
            ),
            swing_feedback: SwingFeedback::declare_log(log),
        };
    }

    fn sample(&mut self, input: &SampleInput<'_>, u: &mut [f64], saturated: &mut [bool]) {
        self.sample_into(
            input.t,
            input.x,
            input.rates,
            input.states,
            input.plant,
            input.hold,
            input.tilt_trig,
            u,
            saturated,
        );
    }

    fn record(&self, log: &mut Log, states: &[f64]) {
        let (c, s) = (&self.channels, &self.last);
        let adaptive = self
            .config
            .adaptive
            .as_ref()
            .map(|_| &states[..ADAPTIVE_STATES]);
        c.chains.record(
            log,
            &s.chains,
            &self.requested,
            &s.allocation.scale,
            adaptive,
        );
        let euler = s
            .target
            .map_or([f64::NAN; 3], |t| euler_from_rotation(&t.rotation));
        log.put(c.attitude_target, &euler);
        log.put(c.force_command, s.force.as_slice());
        log.put(c.swing_feedback, &s.swing_feedback);
    }

    fn state_derivative(&self, input: &StageInput<'_>, out: &mut [f64]) {
        if self.config.adaptive.is_some() {
            let cascade = self.cascade(input.t, input.x, input.rates, input.states, false);
            self.adaptation_rates(&cascade.chains, input.states, out);
            self.swing
                .washout_rates(cascade.swing_input, input.states, out);
        } else if self.swing.has_washout() {
            let reference = self.reference.sample(input.t);
            let swing_input = self.swing.input(&input.rates.cable, &reference);
            self.swing.washout_rates(swing_input, input.states, out);
        }
    }

    fn state_derivative_at_sample(&self, input: &StageInput<'_>, out: &mut [f64]) {
        self.adaptation_rates(&self.last.chains, input.states, out);
        self.swing
            .washout_rates(self.last.swing_input, input.states, out);
    }

    fn uses_tilt_trig(&self) -> bool {
        true
    }

    /// A position set-point (x, y, z) [m] in place of the reference's position from the
    /// next sample on, as the six-channel design's.
    fn set_command(&mut self, command: &[f64]) -> Result<()> {
        self.reference.set(command)
    }
}
