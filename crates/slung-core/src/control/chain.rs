//! One channel's third-order sliding-surface chain (paper eqs 41, 42, 46, 48, 55; docs/spec.md §5).

use crate::math::sat;
use crate::power::{Exponents, SignedLog};

/// Powers, gains and limits of one channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainGains {
    /// Q_i = p_i / q_i for the three levels.
    pub q: [f64; 3],
    /// Finite-time exponent gamma.
    pub gamma: f64,
    /// Linear gains k_i.
    pub k: [f64; 3],
    /// Switching gain D and its boundary layer phi.
    pub switching_gain: f64,
    pub boundary_layer: f64,
    /// Limits on the virtual controls |z2d| and |z3d| (infinite for none).
    pub z2d_max: f64,
    pub z3d_max: f64,
}

/// What the chain computes for one channel.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ChainOutput {
    /// Sliding variables s1, s2, s3.
    pub s: [f64; 3],
    /// Virtual controls z2d, z3d (after their limits).
    pub z2d: f64,
    pub z3d: f64,
    /// Commanded rate of z3 (jerk or angular-acceleration rate).
    pub w: f64,
}

/// One channel's inputs to its chain.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ChainInput {
    /// Errors z = (z1, z2, z3).
    pub z: [f64; 3],
    /// Finite-time gains in force (nu_i, or nu_i,eff for the adaptive law).
    pub nu: [f64; 3],
    /// Added to z2d before its limit (swing feedback).
    pub z2d_offset: f64,
    /// The switching gain D in force (the adaptive switching gain overrides it).
    pub switching_gain: f64,
}

/// The exponents of several channels' chains, split once: they depend on the gains only.
#[derive(Debug, Clone, Copy)]
pub struct ChainPowers<const N: usize> {
    /// 1/Q_i: the errors' and the virtual controls' powers in s_i.
    inverse: [Exponents<N>; 3],
    /// Q_2 and Q_3: the linear terms of levels 2 and 3.
    linear: [Exponents<N>; 2],
    /// ((1+Q_1)γ − 1)/Q_1, (1+Q_2)γ − 1, (1+Q_3)γ − 1: the finite-time terms, level 1's
    /// applied to z1 (see `evaluate_chains`).
    finite_time: [Exponents<N>; 3],
    /// (1+Q_i)γ: the adaptive law's driving terms |s_i|^((1+Q_i)γ) (paper eq 60).
    adaptation: [Exponents<N>; 3],
}

impl<const N: usize> ChainPowers<N> {
    pub fn new(gains: [&ChainGains; N]) -> Self {
        use std::array::from_fn;
        let finite_time = |c: usize, level: usize| {
            let g = gains[c];
            let e = (1.0 + g.q[level]) * g.gamma - 1.0;
            if level == 0 {
                e / g.q[0]
            } else {
                e
            }
        };
        Self {
            inverse: from_fn(|level| Exponents::new(from_fn(|c| 1.0 / gains[c].q[level]))),
            linear: from_fn(|l| Exponents::new(from_fn(|c| gains[c].q[l + 1]))),
            finite_time: from_fn(|level| Exponents::new(from_fn(|c| finite_time(c, level)))),
            adaptation: from_fn(|level| {
                Exponents::new(from_fn(|c| (1.0 + gains[c].q[level]) * gains[c].gamma))
            }),
        }
    }

    /// The adaptive law's driving terms |s_i|^((1+Q_i)γ) (paper eq 60) of each channel's
    /// chain, `[channel][level]`.
    pub fn adaptation_drives(&self, chains: &[ChainOutput; N]) -> [[f64; 3]; N] {
        use std::array::from_fn;
        let drives: [[f64; N]; 3] = from_fn(|level| {
            SignedLog::new(from_fn(|c| chains[c].s[level].abs())).sig(&self.adaptation[level])
        });
        from_fn(|c| from_fn(|level| drives[level][c]))
    }
}

/// Evaluates the chains of several channels (`powers` from their gains), each exactly as
/// `ChainGains::evaluate` does, level by level across the channels: a level's powers of
/// different channels do not depend on each other, so they are computed side by side.
/// Without `with_w`, the commanded rates are left NaN and their powers skipped (the
/// adaptive law at the RK4 stages needs only the sliding variables).
pub fn evaluate_chains<const N: usize>(
    gains: [&ChainGains; N],
    powers: &ChainPowers<N>,
    inputs: &[ChainInput; N],
    with_w: bool,
) -> [ChainOutput; N] {
    use std::array::from_fn;
    let ChainPowers {
        inverse,
        linear,
        finite_time,
        ..
    } = powers;
    // Level 1 from z1 directly: sig^(Q1)(s1) = z1 and sig^(e)(s1) = sig^(e/Q1)(z1), so one
    // logarithm gives s1 and the finite-time term, and the linear term is exact.
    let z1_log = SignedLog::new(from_fn(|c| inputs[c].z[0]));
    let s1 = z1_log.sig(&inverse[0]);
    let s1_finite = z1_log.sig(&finite_time[0]);
    let z2d: [f64; N] = from_fn(|c| {
        let (g, input) = (gains[c], &inputs[c]);
        (-g.k[0] * input.z[0] - input.nu[0] * s1_finite[c] + input.z2d_offset)
            .clamp(-g.z2d_max, g.z2d_max)
    });
    // The errors' own powers of levels 2 and 3 need no virtual control.
    let z2_power = SignedLog::new(from_fn(|c| inputs[c].z[1])).sig(&inverse[1]);
    let z3_power = SignedLog::new(from_fn(|c| inputs[c].z[2])).sig(&inverse[2]);
    let z2d_power = SignedLog::new(z2d).sig(&inverse[1]);
    let s2: [f64; N] = from_fn(|c| z2_power[c] - z2d_power[c]);
    // Each later sliding variable is raised to two powers: one logarithm serves both.
    let s2_log = SignedLog::new(s2);
    let (s2_linear, s2_finite) = (s2_log.sig(&linear[0]), s2_log.sig(&finite_time[1]));
    let z3d: [f64; N] = from_fn(|c| {
        let (g, input) = (gains[c], &inputs[c]);
        (-g.k[1] * s2_linear[c] - input.nu[1] * s2_finite[c]).clamp(-g.z3d_max, g.z3d_max)
    });
    let z3d_power = SignedLog::new(z3d).sig(&inverse[2]);
    let s3: [f64; N] = from_fn(|c| z3_power[c] - z3d_power[c]);
    let w: [f64; N] = if with_w {
        let s3_log = SignedLog::new(s3);
        let (s3_linear, s3_finite) = (s3_log.sig(&linear[1]), s3_log.sig(&finite_time[2]));
        from_fn(|c| {
            let (g, input) = (gains[c], &inputs[c]);
            let switching = if input.switching_gain > 0.0 {
                input.switching_gain * sat(s3[c] / g.boundary_layer)
            } else {
                0.0
            };
            -g.k[2] * s3_linear[c] - input.nu[2] * s3_finite[c] - switching
        })
    } else {
        [f64::NAN; N]
    };
    from_fn(|c| ChainOutput {
        s: [s1[c], s2[c], s3[c]],
        z2d: z2d[c],
        z3d: z3d[c],
        w: w[c],
    })
}

impl ChainGains {
    /// Evaluates the chain for errors z = (z1, z2, z3). `nu` are the finite-time gains in
    /// force (nu_i, or nu_i,eff for the adaptive law), `z2d_offset` is added to z2d before
    /// its limit (swing feedback), `switching_gain` overrides D (adaptive switching gain).
    #[inline]
    pub fn evaluate(
        &self,
        z: [f64; 3],
        nu: [f64; 3],
        z2d_offset: f64,
        switching_gain: f64,
    ) -> ChainOutput {
        let input = ChainInput {
            z,
            nu,
            z2d_offset,
            switching_gain,
        };
        evaluate_chains([self], &ChainPowers::new([self]), &[input], true)[0]
    }
}
