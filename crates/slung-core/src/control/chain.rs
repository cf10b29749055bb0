//! One channel's third-order sliding-surface chain (paper eqs 41, 42, 46, 48, 55; SPEC §5).

use crate::math::{sat, sig};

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

/// Evaluates the chains of several channels, each exactly as `ChainGains::evaluate` does,
/// level by level across the channels: a level's powers of different channels do not
/// depend on each other, so these long-latency libm calls overlap instead of waiting for
/// one another (~15 % off the six chains of a control sample).
/// Without `with_w`, the commanded rates are left NaN and their powers skipped (the
/// adaptive law at the RK4 stages needs only the sliding variables).
pub fn evaluate_chains<const N: usize>(
    gains: [&ChainGains; N],
    inputs: &[ChainInput; N],
    with_w: bool,
) -> [ChainOutput; N] {
    use std::array::from_fn;
    let exponent = |c: usize, level: usize| (1.0 + gains[c].q[level]) * gains[c].gamma - 1.0;
    let s1: [f64; N] = from_fn(|c| sig(inputs[c].z[0], 1.0 / gains[c].q[0]));
    let z2d: [f64; N] = from_fn(|c| {
        let (g, input) = (gains[c], &inputs[c]);
        (-g.k[0] * sig(s1[c], g.q[0]) - input.nu[0] * sig(s1[c], exponent(c, 0)) + input.z2d_offset)
            .clamp(-g.z2d_max, g.z2d_max)
    });
    // The errors' own powers of levels 2 and 3 need no virtual control.
    let z2_power: [f64; N] = from_fn(|c| sig(inputs[c].z[1], 1.0 / gains[c].q[1]));
    let z3_power: [f64; N] = from_fn(|c| sig(inputs[c].z[2], 1.0 / gains[c].q[2]));
    let s2: [f64; N] = from_fn(|c| z2_power[c] - sig(z2d[c], 1.0 / gains[c].q[1]));
    let z3d: [f64; N] = from_fn(|c| {
        let (g, input) = (gains[c], &inputs[c]);
        (-g.k[1] * sig(s2[c], g.q[1]) - input.nu[1] * sig(s2[c], exponent(c, 1)))
            .clamp(-g.z3d_max, g.z3d_max)
    });
    let s3: [f64; N] = from_fn(|c| z3_power[c] - sig(z3d[c], 1.0 / gains[c].q[2]));
    from_fn(|c| {
        let (g, input) = (gains[c], &inputs[c]);
        let switching = if input.switching_gain > 0.0 {
            input.switching_gain * sat(s3[c] / g.boundary_layer)
        } else {
            0.0
        };
        let w = if with_w {
            -g.k[2] * sig(s3[c], g.q[2]) - input.nu[2] * sig(s3[c], exponent(c, 2)) - switching
        } else {
            f64::NAN
        };
        ChainOutput {
            s: [s1[c], s2[c], s3[c]],
            z2d: z2d[c],
            z3d: z3d[c],
            w,
        }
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
        evaluate_chains([self], &[input], true)[0]
    }

    /// Exponent of the adaptive law's driving term |s_i|^((1+Q_i) gamma) (paper eq 60).
    #[inline]
    pub fn adaptation_power(&self, level: usize) -> f64 {
        (1.0 + self.q[level]) * self.gamma
    }
}
