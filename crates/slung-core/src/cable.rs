//! A cable that can go slack (docs/model.md §4): its state, the events where it changes,
//! and where within an RK4 step they happen.
//!
//! The loop integrates a step in the current cable state, then evaluates that state's
//! event function at the step's end: the tension while taut, the cable's reach
//! `l (1 + REACH_MARGIN) - |p_L - p|` while slack. Where it has changed sign, the
//! event is located within the step by root finding on the RK4 step's length from the
//! step's start (every trial is a shorter RK4 step of the same state), the state switches
//! there (going slack changes nothing but the description; re-tension is an inelastic
//! impulse), and the rest of the step is integrated in the new state.

use crate::error::{Result, SlungError};
use crate::plant::{CableState, Plant, WrenchMemo};
use crate::rk4::Rk4;
use crate::run_config::Exogenous;

/// The slack payload re-tensions the cable once it is this much (relative) beyond the
/// cable's length: far above the round-off of `|p_L - p|` (which would otherwise end
/// every slack interval at once), far below any physical stretch (1 nm on a 1 m cable).
pub const REACH_MARGIN: f64 = 1e-9;

/// An event is located to this fraction of the step.
const LOCATE_TOLERANCE: f64 = 1e-12;

/// More switches than this within one step stop the run (a state that chatters).
const MAX_SWITCHES_PER_STEP: usize = 16;

/// A change of the cable's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CableEvent {
    /// When it happened [s].
    pub time: f64,
    /// The cable's state from then on.
    pub taut: bool,
    /// Kinetic energy the re-tension impulse took out, mu v_r^2 / 2 [J] (0 going slack).
    pub energy_lost: f64,
}

/// The cable state of a run whose cable can go slack, and its history.
#[derive(Debug, Clone)]
pub struct Cable {
    pub state: CableState,
    pub events: Vec<CableEvent>,
    /// The state and derivative at the start of the segment being integrated.
    start: Vec<f64>,
    k1: Vec<f64>,
    /// For the event function's rotor wrench (the loop's memo serves the stages).
    memo: WrenchMemo,
}

impl Cable {
    /// A taut cable for a state of `len` values and a plant with `n_actuators`.
    pub fn new(len: usize, n_actuators: usize) -> Self {
        Cable {
            state: CableState::Taut,
            events: Vec::new(),
            start: vec![0.0; len],
            k1: vec![0.0; len],
            memo: WrenchMemo::new(n_actuators),
        }
    }

    /// Whether the cable is taut.
    pub fn is_taut(&self) -> bool {
        self.state == CableState::Taut
    }

    /// The first time the cable went slack.
    pub fn first_slack(&self) -> Option<f64> {
        self.events.iter().find(|e| !e.taut).map(|e| e.time)
    }

    /// The cable goes slack at time t (state `x`, whose free payload takes the taut one's
    /// position and velocity: nothing moves).
    pub fn go_slack(&mut self, plant: &Plant, t: f64, x: &mut [f64]) {
        plant.sync(CableState::Taut, x);
        self.state = CableState::Slack;
        self.events.push(CableEvent {
            time: t,
            taut: false,
            energy_lost: 0.0,
        });
    }

    /// The cable becomes taut at time t through the re-tension impulse. Where the taut
    /// cable would then push (negative tension), the payload stays free: the impulse
    /// took out its separating speed and it falls back inside the cable's reach.
    fn retension(&mut self, plant: &Plant, exogenous: &Exogenous, t: f64, x: &mut [f64]) {
        let energy_lost = plant.retension(x);
        self.state = CableState::Taut;
        self.events.push(CableEvent {
            time: t,
            taut: true,
            energy_lost,
        });
        if event_function(CableState::Taut, &mut self.memo, plant, exogenous, t, x) < 0.0 {
            self.go_slack(plant, t, x);
        }
    }

    /// Integrates one step from (t, x) to `t_end` with the held input, switching the cable
    /// state at every event within the step. `k1` is the derivative at (t, x) in the
    /// current state; `stage(state, t, x, dx)` writes the derivative in a cable state.
    #[allow(clippy::too_many_arguments)]
    pub fn step<F>(
        &mut self,
        plant: &Plant,
        exogenous: &Exogenous,
        rk4: &mut Rk4,
        t: f64,
        t_end: f64,
        x: &mut [f64],
        k1: &[f64],
        stage: &mut F,
    ) -> Result<()>
    where
        F: FnMut(CableState, f64, &[f64], &mut [f64]),
    {
        self.start.copy_from_slice(x);
        self.k1.copy_from_slice(k1);
        let mut t0 = t;
        for _ in 0..=MAX_SWITCHES_PER_STEP {
            let state = self.state;
            // The RK4 step of length h from the segment's start, in this cable state.
            let mut segment = |start: &[f64], k1: &[f64], h: f64, x: &mut [f64]| {
                x.copy_from_slice(start);
                rk4.step(t0, h, x, k1, |ts, xs, dx| stage(state, ts, xs, dx));
                plant.project(x);
            };
            let h = t_end - t0;
            segment(&self.start, &self.k1, h, x);
            let at_end = event_function(state, &mut self.memo, plant, exogenous, t_end, x);
            if at_end >= 0.0 {
                plant.sync(state, x);
                return Ok(());
            }
            let at_start = event_function(state, &mut self.memo, plant, exogenous, t0, &self.start);
            let (start, k1, memo) = (&self.start, &self.k1, &mut self.memo);
            let (_, s) = locate(
                |s| {
                    segment(start, k1, s, x);
                    event_function(state, memo, plant, exogenous, t0 + s, x)
                },
                (0.0, at_start),
                (h, at_end),
                LOCATE_TOLERANCE * h,
            );
            segment(start, k1, s, x);
            t0 += s;
            match state {
                CableState::Taut => self.go_slack(plant, t0, x),
                CableState::Slack => self.retension(plant, exogenous, t0, x),
            }
            self.start.copy_from_slice(x);
            stage(self.state, t0, x, &mut self.k1);
        }
        Err(SlungError::Diverged {
            time: t0,
            state: format!(
                "cable state switches within one step (more than {MAX_SWITCHES_PER_STEP})"
            ),
            value: (MAX_SWITCHES_PER_STEP + 1) as f64,
        })
    }
}

/// Non-negative while the cable stays in `state`: the tension [N] while taut, the reach
/// `l (1 + REACH_MARGIN) - |p_L - p|` [m] while slack.
fn event_function(
    state: CableState,
    memo: &mut WrenchMemo,
    plant: &Plant,
    exogenous: &Exogenous,
    t: f64,
    x: &[f64],
) -> f64 {
    match state {
        CableState::Taut => {
            plant
                .rates_in(CableState::Taut, x, &exogenous.at(t), memo)
                .tension
        }
        CableState::Slack => {
            plant.params.payload.length * (1.0 + REACH_MARGIN) - plant.payload_distance(x)
        }
    }
}

/// Narrows the bracket `(lo, f(lo) >= 0)`, `(hi, f(hi) < 0)` of a sign change of `f` to a
/// width of at most `tolerance`, by the Illinois method (regula falsi that halves the
/// weight of an end kept twice), with a bisection every fourth trial so that the bracket
/// shrinks however f is shaped. Returns the final `(lo, hi)`.
fn locate(
    mut f: impl FnMut(f64) -> f64,
    (mut lo, mut f_lo): (f64, f64),
    (mut hi, mut f_hi): (f64, f64),
    tolerance: f64,
) -> (f64, f64) {
    let mut kept = 0i8;
    for trial in 0..200 {
        if hi - lo <= tolerance {
            break;
        }
        let secant = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
        let s = if trial % 4 == 3 || !(secant > lo && secant < hi) {
            0.5 * (lo + hi)
        } else {
            secant
        };
        let f_s = f(s);
        if f_s >= 0.0 {
            (lo, f_lo) = (s, f_s);
            if kept > 0 {
                f_hi *= 0.5;
            }
            kept = 1;
        } else {
            (hi, f_hi) = (s, f_s);
            if kept < 0 {
                f_lo *= 0.5;
            }
            kept = -1;
        }
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locate_narrows_the_bracket_to_the_root() {
        for (root, shape) in [(0.3, 1.0), (0.999, 3.0), (1e-7, 0.5)] {
            let mut calls = 0;
            let f = |s: f64| {
                calls += 1;
                // Positive before the root, negative after, steep on one side.
                (root - s) * (1.0 + shape * s * s).powf(shape)
            };
            let (lo, hi) = locate(f, (0.0, root), (1.0, (root - 1.0) * 8.0), 1e-13);
            assert!(hi - lo <= 1e-13, "{lo} {hi}");
            assert!(lo <= root && root <= hi, "{root}: [{lo}, {hi}]");
            assert!(calls < 60, "{calls} trials for root {root}");
        }
    }
}
