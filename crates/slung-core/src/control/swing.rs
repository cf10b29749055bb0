//! The swing feedback every law shares (docs/control.md §7): its input, the payload's
//! horizontal offset beyond the quasi-static one of the reference's acceleration; the
//! optional washout that passes only the input's changes; and the velocity-level term
//! k_s l (input - washout).

use nalgebra::Vector3;

use crate::log::{Channel, FieldSpec, Log};
use crate::reference::ReferenceSample;

/// Washout states (x, y), when a law has a washout.
const WASHOUT_STATES: usize = 2;

/// One law's swing feedback: its gain, and its washout with the washout states' place
/// among the law's states.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwingFeedback {
    /// k_s l [m/s per unit offset].
    gain: f64,
    cable_length: f64,
    gravity: f64,
    /// Washout time constant tau [s]; 0 = none.
    washout: f64,
    /// Index of the first washout state.
    first_state: usize,
}

impl SwingFeedback {
    /// The feedback of gain `swing_gain` = k_s [1/s] on a cable of `cable_length` l [m]
    /// under `gravity` g [m/s^2]; a washout of time constant `washout` [s] (0: none) whose
    /// two states follow the law's first `first_state` ones.
    pub fn new(
        swing_gain: f64,
        cable_length: f64,
        gravity: f64,
        washout: f64,
        first_state: usize,
    ) -> Self {
        SwingFeedback {
            gain: swing_gain * cable_length,
            cable_length,
            gravity,
            washout,
            first_state,
        }
    }

    /// The washout states it adds to the law's (0 or 2).
    pub fn n_states(&self) -> usize {
        if self.has_washout() {
            WASHOUT_STATES
        } else {
            0
        }
    }

    pub fn has_washout(&self) -> bool {
        self.washout > 0.0
    }

    /// The name of the law's state `i` if it is a washout state.
    pub fn state_name(&self, i: usize) -> Option<String> {
        (self.has_washout() && i >= self.first_state)
            .then(|| format!("swing_washout[{}]", ["x", "y"][i - self.first_state]))
    }

    /// The input: the payload's horizontal offset direction r_x,y (`cable`, the unit
    /// cable direction) minus the quasi-static one, that of a payload carried along the
    /// reference without swinging: along -(a_L + g e3), with the payload's acceleration
    /// a_L = a_ref + l r'' = a_ref - (l/g) s_ref to first order in l/g (s_ref the
    /// reference's snap); an offset of about -l a_ref/g.
    #[inline]
    pub fn input(&self, cable: &Vector3<f64>, reference: &ReferenceSample) -> [f64; 2] {
        let g = self.gravity;
        let a = reference.acceleration - reference.snap * (self.cable_length / g);
        let norm = Vector3::new(a.x, a.y, g + a.z)
            .norm()
            .max(f64::MIN_POSITIVE);
        // `0.0 - a/n` rather than `-a/n`: a step's zero acceleration gives +0, and
        // `r - (+0)` is r to the bit (`r - (-0)` would turn a hanging payload's -0 into +0).
        std::array::from_fn(|c| cable[c] - (0.0 - a[c] / norm))
    }

    /// The feedback added to the velocity command of x and y [m/s]: k_s l times the
    /// input, less the washout states (of the law's `states`) when there is a washout.
    #[inline]
    pub fn feedback(&self, input: [f64; 2], states: &[f64]) -> [f64; 2] {
        let w = self.first_state;
        std::array::from_fn(|c| {
            if self.has_washout() {
                (input[c] - states[w + c]) * self.gain
            } else {
                input[c] * self.gain
            }
        })
    }

    /// The washout states' derivatives, (input - state)/tau, into `out` (the law's state
    /// derivatives): a first-order lag whose difference from the input is the high-passed
    /// input. Nothing without a washout.
    #[inline]
    pub fn washout_rates(&self, input: [f64; 2], states: &[f64], out: &mut [f64]) {
        if self.has_washout() {
            let w = self.first_state;
            for c in 0..WASHOUT_STATES {
                out[w + c] = (input[c] - states[w + c]) / self.washout;
            }
        }
    }

    /// Declares the log field of the feedback (x, y) [m/s].
    pub fn declare_log(log: &mut Log) -> Channel {
        log.declare(
            FieldSpec::new(
                "swing_feedback",
                &[2],
                "m/s",
                "swing feedback added to the velocity virtual control of x and y",
            )
            .labels(["x", "y"]),
        )
    }
}
