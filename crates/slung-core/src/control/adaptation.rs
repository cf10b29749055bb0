//! The adaptive FT-MSSC's gains (paper eqs 59, 60, 69, 73, 74; docs/control.md §8) for a
//! law with the six channels x, y, z, roll, pitch, yaw: one lambda per channel and level,
//! then one adaptive switching gain per channel, as controller states. The six-channel
//! design (`mssc.rs`) and the cascade (`cascaded.rs`) both read them here.

use super::chain::ChainOutput;
use super::{AdaptiveConfig, AdaptiveForm, AdaptiveTarget};

/// x, y, z, roll, pitch, yaw.
pub const CHANNELS: usize = 6;
/// One lambda per channel and level.
pub const LAMBDAS: usize = 3 * CHANNELS;
/// The lambdas, then one adaptive switching gain per channel.
pub const ADAPTIVE_STATES: usize = LAMBDAS + CHANNELS;

/// The adaptive states a law with `adaptive` has (none for a robust law).
pub fn n_states(adaptive: Option<&AdaptiveConfig>) -> usize {
    if adaptive.is_some() {
        ADAPTIVE_STATES
    } else {
        0
    }
}

/// The name of adaptive state `i`.
pub fn state_name(i: usize) -> String {
    if i < LAMBDAS {
        format!("adaptive_gain[{}][{}]", i / 3, i % 3)
    } else {
        format!("adaptive_switching_gain[{}]", i - LAMBDAS)
    }
}

/// The finite-time gains in force for `channel`: `nu + sqrt(1 + lambda^2) - 1` (the
/// specification's form) or `nu + sqrt(1 + lambda^2)` (the paper's), or `nu` alone.
#[inline]
pub fn finite_time_gains(
    nu: [f64; 3],
    adaptive: Option<&AdaptiveConfig>,
    channel: usize,
    states: &[f64],
) -> [f64; 3] {
    match adaptive {
        Some(a) if a.target != AdaptiveTarget::SwitchingGain => {
            let offset = match a.form {
                AdaptiveForm::Spec => -1.0,
                AdaptiveForm::Paper => 0.0,
            };
            let mut out = nu;
            for (level, v) in out.iter_mut().enumerate() {
                let lambda = states[3 * channel + level];
                *v += (1.0 + lambda * lambda).sqrt() + offset;
            }
            out
        }
        _ => nu,
    }
}

/// The switching gain in force for `channel`: D, plus its adaptive part when it adapts.
#[inline]
pub fn switching_gain(
    d: f64,
    adaptive: Option<&AdaptiveConfig>,
    channel: usize,
    states: &[f64],
) -> f64 {
    match adaptive {
        Some(a) if a.target != AdaptiveTarget::FiniteTimeGain => d + states[LAMBDAS + channel],
        _ => d,
    }
}

/// The adaptive states' derivatives into `out[..ADAPTIVE_STATES]`, from the chains at that
/// state and their driving terms `|s_i|^((1+Q_i) gamma)` (`drives[channel][level]`).
/// Each gain stops at its cap when rising and at 0 when falling, and approaches the cap no
/// faster than `(cap - value)/hold`, so that one RK4 step under a control period `hold`
/// cannot carry it past (no bound before the first sample, `hold = 0`).
pub fn rates(
    a: &AdaptiveConfig,
    chains: &[ChainOutput; CHANNELS],
    drives: &[[f64; 3]; CHANNELS],
    states: &[f64],
    hold: f64,
    out: &mut [f64],
) {
    let gated = |value: f64, rate: f64, cap: f64| {
        if (value >= cap && rate > 0.0) || (value <= 0.0 && rate < 0.0) {
            0.0
        } else if rate > 0.0 && hold > 0.0 {
            rate.min((cap - value) / hold)
        } else {
            rate
        }
    };
    for (c, chain) in chains.iter().enumerate() {
        for level in 0..3 {
            let i = 3 * c + level;
            out[i] = if a.target == AdaptiveTarget::SwitchingGain {
                0.0
            } else {
                gated(
                    states[i],
                    a.rate[level] * drives[c][level] - a.leakage * states[i],
                    a.cap,
                )
            };
        }
        let i = LAMBDAS + c;
        out[i] = if a.target == AdaptiveTarget::FiniteTimeGain {
            0.0
        } else {
            gated(
                states[i],
                a.switching_rate * chain.s[2].abs() - a.leakage * states[i],
                a.switching_cap,
            )
        };
    }
}
