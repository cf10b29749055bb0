//! Open-loop control: a piecewise-constant schedule of actuator rates, or a command set
//! from outside the run, clipped to the rate limits.

use super::law::{ControlLaw, SampleInput};
use crate::config::{python_float, Config, Field, Path, Visitor};
use crate::error::{Result, SlungError};
use crate::plant::Plant;
use crate::schedule::Schedule;

/// The open loop's configuration: the actuator-rate schedule (3n values per row:
/// alpha, beta, omega rates [rad/s, rad/s, rad/s^2]); empty holds every actuator still.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct OpenLoopConfig {
    pub schedule: Schedule,
}

impl Config for OpenLoopConfig {
    fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<()> {
        v.table(
            &Field::plain(
                "schedule",
                "actuator rates [rad/s, rad/s, rad/s^2], 3n per row",
            ),
            &mut self.schedule,
        )
    }
}

impl OpenLoopConfig {
    /// Checks the schedule's rows against the plant (3n actuator rates each).
    pub fn check_against(&self, path: &Path, plant: &Plant) -> Result<()> {
        self.schedule.check_width(
            &path.key("schedule"),
            plant.n_actuators(),
            "3n actuator rates: alpha, beta, omega of each rotor",
        )
    }
}

/// The open loop, bound to a plant.
#[derive(Debug, Clone)]
pub struct OpenLoop {
    schedule: Schedule,
    /// The schedule row (or the command) held in `u`, already clipped.
    held_row: Option<usize>,
    u: Vec<f64>,
    rate_limited: Vec<bool>,
    /// A command set from outside; it replaces the schedule from the next sample on.
    command: Option<Vec<f64>>,
    rate_max: Vec<f64>,
}

/// `held_row` of a command: no schedule row has this index.
const COMMAND_ROW: usize = usize::MAX;

impl OpenLoop {
    pub fn new(config: &OpenLoopConfig, plant: &Plant) -> Self {
        let n = plant.n_actuators();
        OpenLoop {
            schedule: config.schedule.clone(),
            held_row: None,
            u: vec![0.0; n],
            rate_limited: vec![false; n],
            command: None,
            rate_max: (0..n).map(|j| plant.actuator_rate_max(j)).collect(),
        }
    }
}

/// Clips `u` to the rate limits, flagging what was clipped.
fn clip(u: &mut [f64], limited: &mut [bool], rate_max: &[f64]) {
    for ((u, limited), &r) in u.iter_mut().zip(limited).zip(rate_max) {
        *limited = u.abs() > r;
        *u = u.clamp(-r, r);
    }
}

impl ControlLaw for OpenLoop {
    fn sample(&mut self, input: &SampleInput<'_>, u: &mut [f64], saturated: &mut [bool]) {
        if let Some(command) = self.command.take() {
            self.held_row = Some(COMMAND_ROW);
            self.u.copy_from_slice(&command);
            clip(&mut self.u, &mut self.rate_limited, &self.rate_max);
        } else if self.held_row != Some(COMMAND_ROW) {
            // The clipped row and its flags change only when the row does.
            let row = self.schedule.row_index(input.t);
            if self.held_row != Some(row) {
                self.held_row = Some(row);
                self.schedule.fill(input.t, &mut self.u);
                clip(&mut self.u, &mut self.rate_limited, &self.rate_max);
            }
        }
        u.copy_from_slice(&self.u);
        saturated.copy_from_slice(&self.rate_limited);
    }

    fn set_command(&mut self, command: &[f64]) -> Result<()> {
        if command.len() != self.u.len() {
            return Err(SlungError::invalid(
                "command",
                format!("{} values", command.len()),
                format!(
                    "{} actuator rates (alpha, beta, omega of each rotor)",
                    self.u.len()
                ),
            ));
        }
        if let Some(i) = command.iter().position(|v| !v.is_finite()) {
            return Err(SlungError::invalid(
                format!("command[{i}]"),
                python_float(command[i]),
                "a finite actuator rate",
            ));
        }
        self.command = Some(command.to_vec());
        Ok(())
    }
}
