//! The sampled FT-MSSC: errors of the six channels, the chains, adaptive gains and allocation.

use std::sync::Arc;

use nalgebra::{Matrix3, Vector3, Vector6};

use super::adaptation::{self, ADAPTIVE_STATES};
use super::allocation::{Allocator, InputMatrix};
use super::chain::{evaluate_chains, ChainGains, ChainInput, ChainOutput, ChainPowers};
use super::law::{ControlLaw, SampleInput, StageInput};
use super::setpoint::Tracked;
use super::signals::ChainChannels;
use super::swing::SwingFeedback;
use super::{MassModel, MsscConfig};
use crate::error::{Result, SlungError};
use crate::log::{Channel, Log};
use crate::math::log_so3;
use crate::plant::{Plant, Rates, ACT, POS, RATE, VEL};
use crate::reference::{Reference, ReferenceSample};
use crate::rotors::{TiltTrig, WrenchJacobian};

pub use super::adaptation::CHANNELS;

/// What one control sample produced.
#[derive(Debug, Clone, Default)]
pub struct ControlSample {
    pub chains: [ChainOutput; CHANNELS],
    /// Feed-forward part f of z3' = f + B U (6 values).
    pub drift: Vector6<f64>,
    pub allocation: super::Allocation,
    /// The swing feedback added to z2d of x and y [m/s].
    pub swing_feedback: [f64; 2],
    /// Its input before the gain and the washout: the payload's offset direction minus
    /// the quasi-static one (docs/control.md §7).
    pub swing_input: [f64; 2],
}

/// One actuator's state bounds, rate limit and preferred state.
#[derive(Debug, Clone, Copy)]
struct Actuator {
    lower: f64,
    upper: f64,
    rate: f64,
    preferred: f64,
}

/// The robust (or, with `adaptive`, the adaptive) FT-MSSC bound to one plant.
#[derive(Debug, Clone)]
pub struct Mssc {
    pub config: MsscConfig,
    translation: ChainGains,
    rotation: ChainGains,
    /// The six chains' exponents, from `translation` (x, y, z) and `rotation`.
    powers: ChainPowers<CHANNELS>,
    reference: Tracked,
    allocator: Allocator,
    jacobian: WrenchJacobian,
    input: InputMatrix,
    /// Per actuator: state bounds, rate limit and preferred state (the plant's, kept here
    /// for one loop over plain slices).
    actuators: Vec<Actuator>,
    pull: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    last: ControlSample,
    inertia: Vector3<f64>,
    vehicle_mass: f64,
    total_mass: f64,
    swing: SwingFeedback,
    /// Control period of the latest sample [s] (0 before the first): bounds the approach
    /// of the adaptive gains to their caps (see `state_derivative`).
    hold: f64,
    /// A position set from outside the run (`set_command`) that replaces the reference's
    /// position from the next sample on; the reference's attitude still applies.
    channels: MsscChannels,
}

/// The log fields of the FT-MSSC.
#[derive(Debug, Clone, Copy, Default)]
struct MsscChannels {
    chains: ChainChannels,
    swing_feedback: Channel,
}

impl Mssc {
    /// The controller for `plant`, tracking `reference`.
    pub fn new(config: MsscConfig, reference: Arc<dyn Reference>, plant: &Plant) -> Result<Self> {
        config.validate()?;
        if !plant.params.vehicle.tilt {
            return Err(SlungError::invalid(
                "plant.vehicle.tilt",
                "False",
                "true: the six-channel FT-MSSC needs a fully actuated vehicle (tilting \
                 rotors); with fixed rotors B has rank 4 and the design is ill posed",
            ));
        }
        let n_act = plant.n_actuators();
        let n = plant.n_rotors();
        let weight = (0..n_act)
            .map(|j| plant.actuator_rate_max(j).powi(2))
            .collect();
        let actuators = (0..n_act)
            .map(|j| {
                let (lower, upper) = plant.actuator_bounds(j);
                Actuator {
                    lower,
                    upper,
                    rate: plant.actuator_rate_max(j),
                    preferred: if j >= 2 * n { plant.hover_speed() } else { 0.0 },
                }
            })
            .collect();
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
            z2d_max: f64::INFINITY,
            z3d_max: f64::INFINITY,
            ..translation
        };
        let (t, r) = (&translation, &rotation);
        let powers = ChainPowers::new([t, t, t, r, r, r]);
        Ok(Mssc {
            translation,
            rotation,
            powers,
            reference: Tracked::new(reference),
            allocator: Allocator::new(weight),
            jacobian: vec![[0.0; 6]; n_act],
            input: vec![[0.0; 6]; n_act],
            actuators,
            pull: vec![0.0; n_act],
            lower: vec![0.0; n_act],
            upper: vec![0.0; n_act],
            last: ControlSample::default(),
            inertia: plant.inertia(),
            vehicle_mass: plant.params.vehicle.mass,
            total_mass: plant.total_mass(),
            swing: SwingFeedback::new(
                config.swing_gain,
                plant.params.payload.length,
                plant.params.gravity,
                config.swing_washout,
                adaptation::n_states(config.adaptive.as_ref()),
            ),
            hold: 0.0,
            channels: MsscChannels::default(),
            config,
        })
    }

    /// Number of controller states integrated with the plant: the adaptive gains, then
    /// the swing feedback's washout states.
    pub fn n_states(&self) -> usize {
        adaptation::n_states(self.config.adaptive.as_ref()) + self.swing.n_states()
    }

    /// Names of the controller states, for error messages.
    pub fn state_name(&self, i: usize) -> String {
        self.swing
            .state_name(i)
            .unwrap_or_else(|| adaptation::state_name(i))
    }

    /// The six chains at state x (errors of docs/spec.md §5 with the reference's
    /// derivatives: translation z = (p - p_ref, v - v_ref, a - a_ref), rotation
    /// z = (log(R_ref^T R), w - w_ref, w' - w'_ref)). `states` are the controller's own states.
    pub fn chains(
        &self,
        t: f64,
        x: &[f64],
        rates: &Rates,
        states: &[f64],
    ) -> [ChainOutput; CHANNELS] {
        let reference = self.reference.sample(t);
        let swing = self.swing.input(&rates.cable, &reference);
        self.chains_with(&reference, swing, x, rates, states, true)
    }

    /// The reference's body rate and its derivative in the body frame: the heading's
    /// rate about the world vertical, w_ref = psi' R^T e3 (zero, to the bit, when the
    /// heading is still).
    #[inline]
    fn reference_spin(
        reference: &ReferenceSample,
        rates: &Rates,
        omega: &Vector3<f64>,
    ) -> (Vector3<f64>, Vector3<f64>) {
        if reference.yaw_rate == 0.0 && reference.yaw_acceleration == 0.0 {
            return (Vector3::zeros(), Vector3::zeros());
        }
        let up = rates.rotation.transpose() * Vector3::z();
        let spin = up * reference.yaw_rate;
        (spin, up * reference.yaw_acceleration - omega.cross(&spin))
    }

    /// `chains` at a sampled reference and swing input, with the commanded rates w only
    /// when `with_w`.
    fn chains_with(
        &self,
        reference: &ReferenceSample,
        swing: [f64; 2],
        x: &[f64],
        rates: &Rates,
        states: &[f64],
        with_w: bool,
    ) -> [ChainOutput; CHANNELS] {
        let (p_ref, v_ref, a_ref) = (
            reference.position,
            reference.velocity,
            reference.acceleration,
        );
        let attitude_error = log_so3(&(reference.attitude.transpose() * rates.rotation));
        let omega = Vector3::new(x[RATE], x[RATE + 1], x[RATE + 2]);
        let (spin, spin_rate) = Self::reference_spin(reference, rates, &omega);
        // Swing feedback (docs/spec.md §5): the vehicle moves toward the payload's horizontal offset.
        let offset = self.swing.feedback(swing, states);
        let adaptive = self.config.adaptive.as_ref();
        let inputs: [ChainInput; CHANNELS] = std::array::from_fn(|c| {
            let (z, z2d_offset) = if c < 3 {
                (
                    [
                        x[POS + c] - p_ref[c],
                        x[VEL + c] - v_ref[c],
                        rates.accel[c] - a_ref[c],
                    ],
                    if c < 2 { offset[c] } else { 0.0 },
                )
            } else {
                let a = c - 3;
                (
                    [
                        attitude_error[a],
                        x[RATE + a] - spin[a],
                        rates.ang_accel[a] - spin_rate[a],
                    ],
                    0.0,
                )
            };
            ChainInput {
                z,
                nu: adaptation::finite_time_gains(self.config.nu, adaptive, c, states),
                z2d_offset,
                switching_gain: adaptation::switching_gain(
                    self.config.switching_gain,
                    adaptive,
                    c,
                    states,
                ),
            }
        });
        let (t_gains, r_gains) = (&self.translation, &self.rotation);
        evaluate_chains(
            [t_gains, t_gains, t_gains, r_gains, r_gains, r_gains],
            &self.powers,
            &inputs,
            with_w,
        )
    }

    /// Derivatives of the adaptive gains (paper eqs 60, 69, 74 with the specification's leakage and
    /// cap) and of the washout states, written into `out[..n_states()]`.
    pub fn state_derivative(
        &self,
        t: f64,
        x: &[f64],
        rates: &Rates,
        states: &[f64],
        out: &mut [f64],
    ) {
        if self.config.adaptive.is_none() && !self.swing.has_washout() {
            return;
        }
        let reference = self.reference.sample(t);
        let swing = self.swing.input(&rates.cable, &reference);
        if self.config.adaptive.is_some() {
            let chains = self.chains_with(&reference, swing, x, rates, states, false);
            self.adaptation_rates(&chains, states, out);
        }
        self.swing.washout_rates(swing, states, out);
    }

    /// `state_derivative` from the chains at that state, when they are known already (the
    /// control sample at the start of a step has just computed them).
    pub fn adaptation_rates(
        &self,
        chains: &[ChainOutput; CHANNELS],
        states: &[f64],
        out: &mut [f64],
    ) {
        if let Some(a) = &self.config.adaptive {
            let drives = self.powers.adaptation_drives(chains);
            adaptation::rates(a, chains, &drives, states, self.hold, out);
        }
    }

    /// One control sample: chains, feed-forward, input matrix and allocation.
    /// `hold` is the control period [s] over which the result is held.
    pub fn sample(
        &mut self,
        t: f64,
        x: &[f64],
        rates: &Rates,
        states: &[f64],
        plant: &Plant,
        hold: f64,
    ) -> &ControlSample {
        self.sample_at(t, x, rates, states, plant, hold, None)
    }

    /// `sample`, with the tilts' sines and cosines at x when they are known already (the
    /// wrench memo has them from the rates at x).
    #[allow(clippy::too_many_arguments)]
    pub fn sample_at(
        &mut self,
        t: f64,
        x: &[f64],
        rates: &Rates,
        states: &[f64],
        plant: &Plant,
        hold: f64,
        trig: Option<&[TiltTrig]>,
    ) -> &ControlSample {
        let n_act = plant.n_actuators();
        let act = &x[ACT..ACT + n_act];
        match trig {
            Some(trig) => {
                let omega = &act[2 * plant.n_rotors()..];
                plant
                    .rotors
                    .wrench_jacobian_at(trig, omega, &mut self.jacobian);
            }
            None => plant.rotors.wrench_jacobian(act, &mut self.jacobian),
        }
        self.hold = hold;
        let reference = self.reference.sample(t);
        let swing = self.swing.input(&rates.cable, &reference);
        let chains = self.chains_with(&reference, swing, x, rates, states, true);

        let omega = Vector3::new(x[RATE], x[RATE + 1], x[RATE + 2]);
        let r = rates.rotation;
        let inv_mass = match self.config.mass_model {
            MassModel::Vehicle => Matrix3::identity() / self.vehicle_mass,
            MassModel::Total => Matrix3::identity() / self.total_mass,
            MassModel::CableAware => {
                let rr = rates.cable * rates.cable.transpose();
                (Matrix3::identity() - rr) / self.vehicle_mass + rr / self.total_mass
            }
        };
        // Translation: d/dt (R F_b) = R (w x F_b) + R dF_b/da U.
        let drift_t = inv_mass * (r * omega.cross(&rates.force_body));
        // Rotation: d/dt w' = I^-1 (dtau/da U - w' x I w - w x I w').
        let i_omega = self.inertia.component_mul(&omega);
        let i_alpha = self.inertia.component_mul(&rates.ang_accel);
        let drift_r =
            -(rates.ang_accel.cross(&i_omega) + omega.cross(&i_alpha)).component_div(&self.inertia);
        input_matrix(
            &mut self.input,
            &self.jacobian,
            &(inv_mass * r),
            &self.inertia.map(|v| 1.0 / v),
        );
        let drift = Vector6::new(
            drift_t[0], drift_t[1], drift_t[2], drift_r[0], drift_r[1], drift_r[2],
        );
        // The reference's jerk is fed forward (z3 = a - a_ref, so z3' = jerk - j_ref); as
        // `w - (f - j_ref)`, a step's zero jerk leaves every bit as it was.
        let demand: [f64; 6] = std::array::from_fn(|c| {
            if c < 3 {
                chains[c].w - (drift[c] - reference.jerk[c])
            } else {
                chains[c].w - drift[c]
            }
        });
        pull_and_limits(
            &mut self.pull,
            &mut self.lower,
            &mut self.upper,
            act,
            &self.actuators,
            -self.config.null_space_gain,
            hold,
        );
        self.allocator.allocate_into(
            &self.input,
            &demand,
            &self.pull,
            &self.lower,
            &self.upper,
            &mut self.last.allocation,
        );
        self.last.chains = chains;
        self.last.drift = drift;
        self.last.swing_input = swing;
        self.last.swing_feedback = self.swing.feedback(swing, states);
        &self.last
    }

    /// The most recent control sample.
    pub fn last_sample(&self) -> &ControlSample {
        &self.last
    }
}

impl ControlLaw for Mssc {
    fn n_states(&self) -> usize {
        Mssc::n_states(self)
    }

    fn state_name(&self, i: usize) -> String {
        Mssc::state_name(self, i)
    }

    fn declare_log(&mut self, log: &mut Log) {
        let n_rotors = self.actuators.len() / 3;
        self.channels = MsscChannels {
            chains: ChainChannels::declare(log, n_rotors, "sliding variables s_1..s_3 per channel"),
            swing_feedback: SwingFeedback::declare_log(log),
        };
    }

    fn sample(&mut self, input: &SampleInput<'_>, u: &mut [f64], saturated: &mut [bool]) {
        let s = self.sample_at(
            input.t,
            input.x,
            input.rates,
            input.states,
            input.plant,
            input.hold,
            input.tilt_trig,
        );
        u.copy_from_slice(&s.allocation.u);
        saturated.copy_from_slice(&s.allocation.saturated);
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
            &s.allocation.requested,
            &s.allocation.scale,
            adaptive,
        );
        log.put(c.swing_feedback, &s.swing_feedback);
    }

    fn state_derivative(&self, input: &StageInput<'_>, out: &mut [f64]) {
        Mssc::state_derivative(self, input.t, input.x, input.rates, input.states, out)
    }

    fn state_derivative_at_sample(&self, input: &StageInput<'_>, out: &mut [f64]) {
        self.adaptation_rates(&self.last.chains, input.states, out);
        self.swing
            .washout_rates(self.last.swing_input, input.states, out);
    }

    fn uses_tilt_trig(&self) -> bool {
        true
    }

    /// The command is a position set-point p_ref (x, y, z) [m] that replaces the
    /// reference's position from the next sample on (an agent moving the target).
    fn set_command(&mut self, command: &[f64]) -> Result<()> {
        self.reference.set(command)
    }
}

// The loops below are functions of their own so that their slices are arguments: the
// compiler then knows the written ones alias nothing and vectorizes without run-time
// overlap checks (inlined or not).

/// Columns of B: translation rows `map_t dF_b/da`, rotation rows `I^-1 dtau_b/da`.
#[inline]
fn input_matrix(
    input: &mut [[f64; 6]],
    jacobian: &[[f64; 6]],
    map_t: &Matrix3<f64>,
    inv_inertia: &Vector3<f64>,
) {
    for (col, jac) in input.iter_mut().zip(jacobian) {
        let dt = map_t * Vector3::new(jac[0], jac[1], jac[2]);
        for k in 0..3 {
            col[k] = dt[k];
            col[k + 3] = jac[k + 3] * inv_inertia[k];
        }
    }
}

/// The null-space pull toward the preferred state and the rate limits, tightened so that
/// the held rate cannot carry the state past its limit.
#[inline]
fn pull_and_limits(
    pull: &mut [f64],
    lower: &mut [f64],
    upper: &mut [f64],
    act: &[f64],
    actuators: &[Actuator],
    gain: f64,
    hold: f64,
) {
    for ((((pull, lower), upper), &a), limits) in pull
        .iter_mut()
        .zip(lower)
        .zip(upper)
        .zip(act)
        .zip(actuators)
    {
        *pull = gain * (a - limits.preferred);
        *lower = (-limits.rate).max(((limits.lower - a) / hold).min(0.0));
        *upper = limits.rate.min(((limits.upper - a) / hold).max(0.0));
    }
}
