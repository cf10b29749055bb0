//! Classical fixed-step fourth-order Runge-Kutta.

/// Work buffers for RK4 on a state of fixed length.
#[derive(Debug, Clone)]
pub struct Rk4 {
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    stage: Vec<f64>,
}

impl Rk4 {
    pub fn new(len: usize) -> Self {
        Rk4 {
            k2: vec![0.0; len],
            k3: vec![0.0; len],
            k4: vec![0.0; len],
            stage: vec![0.0; len],
        }
    }

    /// Advances `x` from t to t + dt. `k1` is f(t, x), which the caller has usually
    /// computed already (for control and logging); `f(t, x, dx)` writes the derivative.
    pub fn step<F>(&mut self, t: f64, dt: f64, x: &mut [f64], k1: &[f64], mut f: F)
    where
        F: FnMut(f64, &[f64], &mut [f64]),
    {
        let half = 0.5 * dt;
        // Zipped iterators: no bounds checks, so the compiler vectorises the combinations.
        let n = x.len();
        let (k1, k2, k3, k4) = (
            &k1[..n],
            &mut self.k2[..n],
            &mut self.k3[..n],
            &mut self.k4[..n],
        );
        let stage = &mut self.stage[..n];
        for ((s, &x), &k) in stage.iter_mut().zip(&*x).zip(k1) {
            *s = x + half * k;
        }
        f(t + half, stage, k2);
        for ((s, &x), &k) in stage.iter_mut().zip(&*x).zip(&*k2) {
            *s = x + half * k;
        }
        f(t + half, stage, k3);
        for ((s, &x), &k) in stage.iter_mut().zip(&*x).zip(&*k3) {
            *s = x + dt * k;
        }
        f(t + dt, stage, k4);
        let sixth = dt / 6.0;
        for ((((x, &a), &b), &c), &d) in x.iter_mut().zip(k1).zip(&*k2).zip(&*k3).zip(&*k4) {
            *x += sixth * (a + 2.0 * (b + c) + d);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Harmonic oscillator: the global error of RK4 falls 16x when dt halves.
    #[test]
    fn fourth_order_on_the_harmonic_oscillator() {
        let error = |steps: usize| {
            let dt = 10.0 / steps as f64;
            let mut x = [1.0, 0.0];
            let mut rk = Rk4::new(2);
            let f = |_t: f64, x: &[f64], dx: &mut [f64]| {
                dx[0] = x[1];
                dx[1] = -x[0];
            };
            for i in 0..steps {
                let k1 = [x[1], -x[0]];
                rk.step(i as f64 * dt, dt, &mut x, &k1, f);
            }
            ((x[0] - 10f64.cos()).powi(2) + (x[1] + 10f64.sin()).powi(2)).sqrt()
        };
        let ratio = error(200) / error(400);
        assert!((ratio - 16.0).abs() < 0.5, "ratio {ratio}");
    }
}
