//! Dryden turbulence (docs/model.md §8): the shaping filters of the three components in
//! the forms of MIL-F-8785C, turned into time series by the frozen-turbulence conversion
//! at an airspeed V and discretised exactly at the sample step h, so that the sampled
//! series has exactly the model's variance and autocorrelation at every lag k h.
//!
//! - Longitudinal u: R(tau) = sigma^2 e^(-V tau / L), a first-order filter:
//!   u_{k+1} = a u_k + sigma sqrt(1 - a^2) n_k, a = e^(-V h / L).
//! - Lateral v, vertical w: R(tau) = sigma^2 e^(-V tau / L) (1 - V tau / (2 L)), a
//!   second-order filter with a double pole at -V/L: state z with dz = A z dt + B dW,
//!   A = lambda (N - I) (lambda = V/L, N the 2x2 nilpotent [[0, 1], [0, 0]]), stationary
//!   covariance P = [[1/2, 1/2], [1/2, 1]], output y = sigma sqrt(3/2) (c z_1 + z_2) with
//!   c = 1/sqrt(3) - 1; sampled exactly, z_{k+1} = Phi z_k + G n_k with Phi = e^(A h) and
//!   G G^T = P - Phi P Phi^T.
//!
//! Every series starts from the stationary distribution (no transient): its first state
//! is drawn from N(0, P).

use nalgebra::{Matrix2, Vector2, Vector3};

/// One component's exact discrete filter: state `s_{k+1} = transition s_k + noise_gain n_k`,
/// output `y_k = output . s_k`, first state `s_0 = initial_gain n_0`, with n ~ N(0, I) of
/// `dim` values (the second state unused by the first-order filter).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ComponentFilter {
    pub dim: usize,
    pub transition: Matrix2<f64>,
    pub noise_gain: Matrix2<f64>,
    pub output: Vector2<f64>,
    pub initial_gain: Matrix2<f64>,
}

/// e^x minus the first `terms` terms of its Taylor series, without cancellation for
/// small x.
fn exp_tail(x: f64, terms: u32) -> f64 {
    if x.abs() >= 1.0 {
        let mut sum = 0.0;
        let mut term = 1.0;
        for k in 0..terms {
            sum += term;
            term *= x / f64::from(k + 1);
        }
        return x.exp() - sum;
    }
    let mut term = (1..=terms).fold(1.0, |t, k| t * x / f64::from(k));
    let mut sum = 0.0;
    let mut k = terms;
    loop {
        sum += term;
        k += 1;
        term *= x / f64::from(k);
        if term.abs() <= 1e-18 * sum.abs() {
            return sum;
        }
    }
}

impl ComponentFilter {
    /// The longitudinal form, sigma [m/s], length scale L [m], airspeed V [m/s], step h [s].
    pub fn longitudinal(sigma: f64, length: f64, airspeed: f64, step: f64) -> Self {
        let e = airspeed * step / length;
        let a = (-e).exp();
        let mut transition = Matrix2::zeros();
        transition[(0, 0)] = a;
        let mut noise_gain = Matrix2::zeros();
        noise_gain[(0, 0)] = sigma * (-(-2.0 * e).exp_m1()).sqrt();
        let mut initial_gain = Matrix2::zeros();
        initial_gain[(0, 0)] = sigma;
        ComponentFilter {
            dim: 1,
            transition,
            noise_gain,
            output: Vector2::new(1.0, 0.0),
            initial_gain,
        }
    }

    /// The lateral (and vertical) form.
    pub fn transverse(sigma: f64, length: f64, airspeed: f64, step: f64) -> Self {
        let e = airspeed * step / length;
        let a2 = (-2.0 * e).exp();
        // P - Phi P Phi^T with Phi = a [[1, e], [0, 1]], each entry as a^2 times a Taylor
        // tail (its leading terms cancel exactly).
        let q11 = a2 * 0.5 * exp_tail(2.0 * e, 3);
        let q12 = a2 * 0.5 * exp_tail(2.0 * e, 2);
        let q22 = a2 * exp_tail(2.0 * e, 1);
        let g11 = q11.sqrt();
        let g21 = q12 / g11;
        let g22 = ((q11 * q22 - q12 * q12) / q11).sqrt();
        let a = (-e).exp();
        let half = 0.5f64.sqrt();
        let c = 1.0 / 3f64.sqrt() - 1.0;
        let scale = sigma * 1.5f64.sqrt();
        ComponentFilter {
            dim: 2,
            transition: Matrix2::new(a, a * e, 0.0, a),
            noise_gain: Matrix2::new(g11, 0.0, g21, g22),
            output: Vector2::new(scale * c, scale),
            initial_gain: Matrix2::new(half, 0.0, half, half),
        }
    }

    /// The series of `rows` samples driven by `noise` (row-major, `stride` values per row,
    /// this component's `dim` normals from column `column` on): row 0 draws the first
    /// state, row k the transition to sample k.
    fn series(&self, noise: &[f64], stride: usize, column: usize, out: &mut [f64]) {
        let draw = |k: usize| {
            let n = &noise[k * stride + column..];
            Vector2::new(n[0], if self.dim == 2 { n[1] } else { 0.0 })
        };
        let mut s = self.initial_gain * draw(0);
        for (k, y) in out.iter_mut().enumerate() {
            if k > 0 {
                s = self.transition * s + self.noise_gain * draw(k);
            }
            *y = self.output.dot(&s);
        }
    }
}

/// Dryden turbulence about a mean wind, in the world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dryden {
    /// Mean wind [m/s], world frame.
    pub mean: [f64; 3],
    /// Intensities (sigma_u, sigma_v, sigma_w) [m/s].
    pub sigma: [f64; 3],
    /// Length scales (L_u, L_v, L_w) [m].
    pub length_scale: [f64; 3],
    /// Airspeed V of the frozen-turbulence conversion [m/s].
    pub airspeed: f64,
    /// Sample step h [s].
    pub step: f64,
}

/// Normal draws per sample: 1 longitudinal, 2 lateral, 2 vertical.
pub const NOISE_PER_SAMPLE: usize = 5;

impl Dryden {
    /// The three filters (u, v, w).
    pub fn filters(&self) -> [ComponentFilter; 3] {
        let (s, l, v, h) = (self.sigma, self.length_scale, self.airspeed, self.step);
        [
            ComponentFilter::longitudinal(s[0], l[0], v, h),
            ComponentFilter::transverse(s[1], l[1], v, h),
            ComponentFilter::transverse(s[2], l[2], v, h),
        ]
    }

    /// The turbulence's axes in the world frame: longitudinal along the mean wind's
    /// horizontal direction (world x when it has none), lateral 90 degrees to its left,
    /// vertical up.
    pub fn axes(&self) -> [Vector3<f64>; 3] {
        let horizontal = Vector3::new(self.mean[0], self.mean[1], 0.0);
        let norm = horizontal.norm();
        let along = if norm > 0.0 {
            horizontal / norm
        } else {
            Vector3::x()
        };
        let up = Vector3::z();
        [along, up.cross(&along), up]
    }

    /// The wind velocity [m/s], world frame, at samples 0, h, 2h, ... (one per row of
    /// `noise`, which holds `NOISE_PER_SAMPLE` standard normal draws per row: u, then v's
    /// two, then w's two), as rows (x, y, z).
    pub fn wind(&self, noise: &[f64]) -> Vec<[f64; 3]> {
        let rows = noise.len() / NOISE_PER_SAMPLE;
        let mut components = [vec![0.0; rows], vec![0.0; rows], vec![0.0; rows]];
        for (filter, (column, out)) in self
            .filters()
            .iter()
            .zip([0, 1, 3].into_iter().zip(&mut components))
        {
            filter.series(noise, NOISE_PER_SAMPLE, column, out);
        }
        let axes = self.axes();
        (0..rows)
            .map(|k| {
                let w = Vector3::from(self.mean)
                    + axes[0] * components[0][k]
                    + axes[1] * components[1][k]
                    + axes[2] * components[2][k];
                [w[0], w[1], w[2]]
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_tail_matches_the_direct_difference_where_that_is_accurate() {
        for x in [1e-3f64, 0.05, 0.5, 0.99, 1.0, 3.0] {
            for terms in 1..4u32 {
                let direct = x.exp()
                    - (0..terms)
                        .map(|k| x.powi(k as i32) / (1..=k).map(f64::from).product::<f64>())
                        .sum::<f64>();
                let tail = exp_tail(x, terms);
                let leading = x.powi(terms as i32) / (1..=terms).map(f64::from).product::<f64>();
                // The direct difference loses about eps / leading term relative.
                let tolerance = 1e-15 / leading + 1e-14;
                assert!(
                    ((tail - direct) / tail).abs() < tolerance,
                    "x {x} terms {terms}: {tail} vs {direct}"
                );
            }
        }
    }
}
