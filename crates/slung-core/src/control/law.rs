//! The seam between the simulation loop and whatever sets the actuator rates.
//!
//! The loop knows a controller only as a [`ControlLaw`]: at each control sample it asks
//! for the actuator rates U (held until the next sample), integrates the law's own states
//! (if it has any) with the plant's by RK4, and lets it record its signals in the log.
//! A new law plugs in by implementing the trait and a configuration kind
//! (`ControllerSpec` in `run_config.rs`); the loop does not change.

use crate::error::{Result, SlungError};
use crate::log::Log;
use crate::plant::{Plant, Rates};
use crate::rotors::TiltTrig;

/// What a law sees at a control sample.
#[derive(Clone, Copy)]
pub struct SampleInput<'a> {
    /// Time [s].
    pub t: f64,
    /// The plant state (layout in `plant.rs`).
    pub x: &'a [f64],
    /// The law's own states (`n_states` values).
    pub states: &'a [f64],
    /// The plant's dynamics at `x` (accelerations, attitude, rotor wrench, cable).
    pub rates: &'a Rates,
    pub plant: &'a Plant,
    /// Control period [s]: the rates are held this long.
    pub hold: f64,
    /// The rotor tilts' sines and cosines at `x`, when the loop has them (see
    /// [`ControlLaw::uses_tilt_trig`]).
    pub tilt_trig: Option<&'a [TiltTrig]>,
}

/// What a law sees at an RK4 stage, to give the derivative of its states.
#[derive(Clone, Copy)]
pub struct StageInput<'a> {
    /// Stage time [s].
    pub t: f64,
    /// The plant state at the stage.
    pub x: &'a [f64],
    /// The law's own states at the stage.
    pub states: &'a [f64],
    /// The plant's dynamics at the stage.
    pub rates: &'a Rates,
}

/// A controller: a sampled law from the plant state to actuator rates, with optional
/// continuous states of its own.
pub trait ControlLaw: Send + Sync {
    /// Number of states the law integrates with the plant (adaptive gains, integrators).
    fn n_states(&self) -> usize {
        0
    }

    /// The name of state `i`, for a divergence message.
    fn state_name(&self, i: usize) -> String {
        format!("controller_state[{i}]")
    }

    /// Declares the signals the law records (called once, before the run).
    fn declare_log(&mut self, _log: &mut Log) {}

    /// One control sample: writes the actuator rates U into `u` (3n values: alpha, beta,
    /// omega rates) and, per actuator, whether the law had to limit it.
    fn sample(&mut self, input: &SampleInput<'_>, u: &mut [f64], saturated: &mut [bool]);

    /// Records the law's signals of the latest sample (`states`: its current states).
    fn record(&self, _log: &mut Log, _states: &[f64]) {}

    /// The derivative of the law's states at an RK4 stage, into `out` (`n_states` values).
    fn state_derivative(&self, _input: &StageInput<'_>, _out: &mut [f64]) {}

    /// `state_derivative` at the state of the sample just taken (a law may reuse that
    /// sample's work).
    fn state_derivative_at_sample(&self, input: &StageInput<'_>, out: &mut [f64]) {
        self.state_derivative(input, out)
    }

    /// Whether the law reads `SampleInput::tilt_trig` (the loop then keeps them).
    fn uses_tilt_trig(&self) -> bool {
        false
    }

    /// Replaces the law's command from outside the run, applied from the next sample on:
    /// the open loop's 3n actuator rates, a tracking law's position set-point (an agent's
    /// action; `setpoint::Tracked`). Laws without one refuse.
    fn set_command(&mut self, _command: &[f64]) -> Result<()> {
        Err(SlungError::invalid(
            "command",
            "a command",
            "a controller that takes commands (the open loop, a law that tracks a reference)",
        ))
    }
}
