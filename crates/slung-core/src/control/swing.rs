//! The swing feedback every law shares (docs/control.md §7): its input, the payload's
//! horizontal offset beyond the quasi-static one of the reference's acceleration; the
//! optional washout that passes only the input's changes; and the velocity-level term
//! k_s l (input - washout).

use nalgebra::Vector3;

use crate::reference::ReferenceSample;

/// Washout states (x, y), when a law has a washout.
pub const WASHOUT_STATES: usize = 2;

/// The input: the payload's horizontal offset direction r_x,y (`cable`, the unit cable
/// direction) minus the quasi-static one, that of a payload carried along the reference
/// without swinging: along -(a_L + g e3), with the payload's acceleration
/// a_L = a_ref + l r'' = a_ref - (l/g) s_ref to first order in l/g (s_ref the reference's
/// snap); an offset of about -l a_ref/g.
#[inline]
pub fn input(
    cable: &Vector3<f64>,
    reference: &ReferenceSample,
    cable_length: f64,
    gravity: f64,
) -> [f64; 2] {
    let a = reference.acceleration - reference.snap * (cable_length / gravity);
    let norm = Vector3::new(a.x, a.y, gravity + a.z)
        .norm()
        .max(f64::MIN_POSITIVE);
    // `0.0 - a/n` rather than `-a/n`: a step's zero acceleration gives +0, and
    // `r - (+0)` is r to the bit (`r - (-0)` would turn a hanging payload's -0 into +0).
    std::array::from_fn(|c| cable[c] - (0.0 - a[c] / norm))
}

/// The feedback added to the velocity command of x and y [m/s]: `gain` (k_s l) times the
/// input, less the washout states when there are any.
#[inline]
pub fn feedback(input: [f64; 2], washout: Option<&[f64]>, gain: f64) -> [f64; 2] {
    std::array::from_fn(|c| match washout {
        Some(states) => (input[c] - states[c]) * gain,
        None => input[c] * gain,
    })
}

/// The washout states' derivatives, (input - state)/tau, into `out`: a first-order lag
/// whose difference from the input is the high-passed input.
#[inline]
pub fn washout_rates(input: [f64; 2], states: &[f64], tau: f64, out: &mut [f64]) {
    for c in 0..WASHOUT_STATES {
        out[c] = (input[c] - states[c]) / tau;
    }
}
