//! Rotor geometry, thrust and reaction torque (paper eqs 2-10, docs/spec.md §2).

use nalgebra::Vector3;

use crate::math::{sin_cos_small, sin_cos_small_lanes};
use crate::params::VehicleParams;

/// Rotors whose tilt sines and cosines are computed together (two vector registers' worth
/// of alpha and beta each).
const TILT_LANES: usize = 4;

/// The 6 x 3n Jacobian of the body wrench (F_b; tau_b) with respect to the actuator
/// state a = (alpha_1..n, beta_1..n, omega_1..n), stored one column per actuator.
pub type WrenchJacobian = Vec<[f64; 6]>;

/// The body wrench of the rotors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wrench {
    /// Force F_b in the body frame [N].
    pub force: Vector3<f64>,
    /// Torque tau_b in the body frame [N m].
    pub torque: Vector3<f64>,
}

/// Rotor i's placement and spin, kept together for the hot loop.
#[derive(Debug, Clone, Copy)]
struct RotorGeometry {
    cos_azimuth: f64,
    sin_azimuth: f64,
    /// sigma_i k_c, sigma_i = +1, -1, ... the spin direction: the sign of the reaction
    /// torque along the rotor axis.
    spin_k_c: f64,
}

/// The rotor set of an n-rotor vehicle with tilting rotors.
#[derive(Debug, Clone)]
pub struct Rotors {
    n: usize,
    arm_length: f64,
    k_f: f64,
    geometry: Vec<RotorGeometry>,
}

impl Rotors {
    pub fn new(vehicle: &VehicleParams) -> Self {
        let n = vehicle.n_rotors;
        let geometry: Vec<RotorGeometry> = (0..n)
            .map(|i| {
                let azimuth = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
                let spin = if i % 2 == 0 { 1.0 } else { -1.0 };
                RotorGeometry {
                    cos_azimuth: azimuth.cos(),
                    sin_azimuth: azimuth.sin(),
                    spin_k_c: spin * vehicle.k_c,
                }
            })
            .collect();
        Rotors {
            n,
            arm_length: vehicle.arm_length,
            k_f: vehicle.k_f,
            geometry,
        }
    }

    /// `Rz(azimuth_i) v`.
    #[inline]
    fn to_body(&self, i: usize, v: [f64; 3]) -> Vector3<f64> {
        let g = &self.geometry[i];
        let (c, s) = (g.cos_azimuth, g.sin_azimuth);
        Vector3::new(c * v[0] - s * v[1], s * v[0] + c * v[1], v[2])
    }

    /// Thrust axis `R_i e3 = Rz(azimuth_i) Rx(alpha) Ry(beta) e3` in the body frame (eq 2).
    #[inline]
    pub fn axis(&self, i: usize, alpha: f64, beta: f64) -> Vector3<f64> {
        let (sa, ca) = sin_cos_small(alpha);
        let (sb, cb) = sin_cos_small(beta);
        self.to_body(i, [sb, -sa * cb, ca * cb])
    }

    /// Body force F_b [N] and torque tau_b [N m] (docs/spec.md §2; paper eqs 9-10 with spin sign).
    /// `act` is the actuator state (alpha_1..n, beta_1..n, omega_1..n).
    pub fn wrench(&self, act: &[f64]) -> Wrench {
        let mut sum = WrenchSum::default();
        self.for_each_rotor(act, |i, trig, omega| {
            self.add_rotor_wrench(&mut sum, i, trig, omega)
        });
        sum.into()
    }

    /// `wrench`, also writing each rotor's tilt sines and cosines into `trig`.
    pub fn wrench_keeping_trig(&self, act: &[f64], trig: &mut [TiltTrig]) -> Wrench {
        let trig = &mut trig[..self.n];
        let mut sum = WrenchSum::default();
        self.for_each_rotor(act, |i, t, omega| {
            trig[i] = t;
            self.add_rotor_wrench(&mut sum, i, t, omega);
        });
        sum.into()
    }

    /// Adds rotor i's force and torque to `sum`.
    #[inline(always)]
    fn add_rotor_wrench(&self, sum: &mut WrenchSum, i: usize, trig: TiltTrig, omega: f64) {
        let TiltTrig {
            sin_alpha: sa,
            cos_alpha: ca,
            sin_beta: sb,
            cos_beta: cb,
        } = trig;
        let geometry = &self.geometry[i];
        let u = [sb, -sa * cb, ca * cb];
        let w2 = omega * omega;
        // In the rotor's azimuth frame O_i = L e1, so O_i x u = L (0, -u_z, u_y).
        let k_f_l = self.k_f * self.arm_length;
        let f = self.k_f * w2;
        let kc = geometry.spin_k_c * w2;
        let t = [
            -kc * u[0],
            -k_f_l * w2 * u[2] - kc * u[1],
            k_f_l * w2 * u[1] - kc * u[2],
        ];
        let (c, s) = (geometry.cos_azimuth, geometry.sin_azimuth);
        let (force, torque) = (&mut sum.force, &mut sum.torque);
        force[0] += f * (c * u[0] - s * u[1]);
        force[1] += f * (s * u[0] + c * u[1]);
        force[2] += f * u[2];
        torque[0] += c * t[0] - s * t[1];
        torque[1] += s * t[0] + c * t[1];
        torque[2] += t[2];
    }

    /// Calls `f(i, tilt sines and cosines of rotor i, omega_i)` for each rotor in turn,
    /// the sines and cosines computed for `TILT_LANES` rotors at a time, side by side.
    #[inline(always)]
    fn for_each_rotor<F>(&self, act: &[f64], mut f: F)
    where
        F: FnMut(usize, TiltTrig, f64),
    {
        let n = self.n;
        let (alpha, rest) = act[..3 * n].split_at(n);
        let (beta, omega) = rest.split_at(n);
        for first in (0..n).step_by(TILT_LANES) {
            let count = TILT_LANES.min(n - first);
            // Unused lanes of the last group hold 0.
            let mut tilts = [0.0; 2 * TILT_LANES];
            tilts[..count].copy_from_slice(&alpha[first..first + count]);
            tilts[TILT_LANES..TILT_LANES + count].copy_from_slice(&beta[first..first + count]);
            let (sin, cos) = sin_cos_small_lanes(tilts);
            for k in 0..count {
                let b = TILT_LANES + k;
                let trig = TiltTrig {
                    sin_alpha: sin[k],
                    cos_alpha: cos[k],
                    sin_beta: sin[b],
                    cos_beta: cos[b],
                };
                f(first + k, trig, omega[first + k]);
            }
        }
    }

    /// Fills the 6 x 3n wrench Jacobian d(F_b, tau_b)/da (paper eqs 31-35). Each column
    /// is the wrench of a direction d (the axis or one of its derivatives) times a scale
    /// (omega^2, or 2 omega for the speed), formed in the rotor's azimuth frame as in
    /// `wrench` and turned into the body frame once.
    pub fn wrench_jacobian(&self, act: &[f64], jac: &mut [[f64; 6]]) {
        self.for_each_rotor(act, |i, trig, omega| {
            self.rotor_jacobian(jac, i, trig, omega)
        });
    }

    /// `wrench_jacobian` from the tilts' sines and cosines (`wrench_keeping_trig`'s) and the
    /// rotor speeds.
    pub fn wrench_jacobian_at(&self, trig: &[TiltTrig], omega: &[f64], jac: &mut [[f64; 6]]) {
        for (i, (trig, &omega)) in trig[..self.n].iter().zip(&omega[..self.n]).enumerate() {
            self.rotor_jacobian(jac, i, *trig, omega);
        }
    }

    /// Rotor i's three columns (alpha_i, beta_i, omega_i) of the wrench Jacobian.
    #[inline(always)]
    fn rotor_jacobian(&self, jac: &mut [[f64; 6]], i: usize, trig: TiltTrig, omega: f64) {
        let TiltTrig {
            sin_alpha: sa,
            cos_alpha: ca,
            sin_beta: sb,
            cos_beta: cb,
        } = trig;
        let n = self.n;
        let k_f_l = self.k_f * self.arm_length;
        let geometry = &self.geometry[i];
        let w2 = omega * omega;
        let (c, s) = (geometry.cos_azimuth, geometry.sin_azimuth);
        for (col, d, scale) in [
            (i, [0.0, -ca * cb, -sa * cb], w2),
            (n + i, [cb, sa * sb, -ca * sb], w2),
            (2 * n + i, [sb, -sa * cb, ca * cb], 2.0 * omega),
        ] {
            let (f, l, kc) = (self.k_f * scale, k_f_l * scale, geometry.spin_k_c * scale);
            let t = [-kc * d[0], -l * d[2] - kc * d[1], l * d[1] - kc * d[2]];
            jac[col] = [
                f * (c * d[0] - s * d[1]),
                f * (s * d[0] + c * d[1]),
                f * d[2],
                c * t[0] - s * t[1],
                s * t[0] + c * t[1],
                t[2],
            ];
        }
    }
}

/// One rotor's tilt sines and cosines.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TiltTrig {
    pub sin_alpha: f64,
    pub cos_alpha: f64,
    pub sin_beta: f64,
    pub cos_beta: f64,
}

/// Force and torque summed over the rotors, in rotor order.
#[derive(Default)]
struct WrenchSum {
    force: [f64; 3],
    torque: [f64; 3],
}

impl From<WrenchSum> for Wrench {
    fn from(sum: WrenchSum) -> Self {
        Wrench {
            force: Vector3::from(sum.force),
            torque: Vector3::from(sum.torque),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rotors(n: usize) -> Rotors {
        Rotors::new(&VehicleParams {
            n_rotors: n,
            ..VehicleParams::default()
        })
    }

    #[test]
    fn untilted_quadrotor_matches_the_textbook_wrench() {
        let v = VehicleParams::default();
        let r = rotors(4);
        let w = [3000.0, 3100.0, 3200.0, 2900.0];
        let mut act = vec![0.0; 8];
        act.extend_from_slice(&w);
        let Wrench {
            force: f,
            torque: t,
        } = r.wrench(&act);
        let thrust: Vec<f64> = w.iter().map(|w| v.k_f * w * w).collect();
        let yaw: Vec<f64> = w.iter().map(|w| v.k_c * w * w).collect();
        // Rotors on +x, +y, -x, -y; rotor 1 spins so its reaction torque is -z.
        let expected_t = Vector3::new(
            v.arm_length * (thrust[1] - thrust[3]),
            v.arm_length * (thrust[2] - thrust[0]),
            -yaw[0] + yaw[1] - yaw[2] + yaw[3],
        );
        assert!((f - Vector3::new(0.0, 0.0, thrust.iter().sum())).norm() < 1e-12);
        assert!((t - expected_t).norm() < 1e-12);
    }

    #[test]
    fn tilted_rotor_gives_lateral_force_and_torque() {
        let v = VehicleParams::default();
        let r = rotors(4);
        let (alpha, omega) = (0.2, 3000.0);
        let mut act = vec![0.0; 12];
        act[0] = alpha; // rotor 1 (on +x) tilted about the body x axis
        act[8] = omega;
        let Wrench {
            force: f,
            torque: t,
        } = r.wrench(&act);
        let thrust = v.k_f * omega * omega;
        let n = Vector3::new(0.0, -alpha.sin(), alpha.cos());
        assert!((f - n * thrust).norm() < 1e-12);
        let expected_t =
            Vector3::new(v.arm_length, 0.0, 0.0).cross(&(n * thrust)) - n * v.k_c * omega * omega;
        assert!((t - expected_t).norm() < 1e-12);
        assert!(f.y < 0.0 && t.z.abs() > v.k_c * omega * omega * alpha.cos() - 1e-12);
    }

    #[test]
    fn jacobian_matches_finite_differences_for_several_rotor_counts() {
        for n in [2, 3, 4, 6, 8] {
            let r = rotors(n);
            let act: Vec<f64> = (0..3 * n)
                .map(|j| match j / n {
                    0 => 0.1 * ((j as f64) * 0.7).sin(),
                    1 => -0.15 * ((j as f64) * 1.3).cos(),
                    _ => 3000.0 + 100.0 * j as f64,
                })
                .collect();
            let mut jac = vec![[0.0; 6]; 3 * n];
            r.wrench_jacobian(&act, &mut jac);
            for col in 0..3 * n {
                let h = if col >= 2 * n { 1e-2 } else { 1e-6 };
                let (mut up, mut down) = (act.clone(), act.clone());
                up[col] += h;
                down[col] -= h;
                let Wrench {
                    force: fu,
                    torque: tu,
                } = r.wrench(&up);
                let Wrench {
                    force: fd,
                    torque: td,
                } = r.wrench(&down);
                for row in 0..6 {
                    let fdiff = if row < 3 {
                        (fu[row] - fd[row]) / (2.0 * h)
                    } else {
                        (tu[row - 3] - td[row - 3]) / (2.0 * h)
                    };
                    let scale = jac[col].iter().fold(1e-12_f64, |m, v| m.max(v.abs()));
                    assert!(
                        (fdiff - jac[col][row]).abs() < 1e-6 * scale,
                        "n={n} row={row} col={col}: {fdiff} vs {}",
                        jac[col][row]
                    );
                }
            }
        }
    }

    #[test]
    fn kept_sines_and_cosines_give_the_same_wrench_and_jacobian() {
        for n in [2, 3, 4, 5, 8, 9] {
            let r = rotors(n);
            let act: Vec<f64> = (0..3 * n)
                .map(|j| match j / n {
                    0 => 0.3 * ((j as f64) * 0.7).sin(),
                    // One tilt beyond pi/4, where the kernels hand over to libm.
                    1 if j == n => 0.9,
                    1 => -0.25 * ((j as f64) * 1.3).cos(),
                    _ => 3000.0 + 100.0 * j as f64,
                })
                .collect();
            let mut trig = vec![TiltTrig::default(); n];
            assert_eq!(r.wrench_keeping_trig(&act, &mut trig), r.wrench(&act));
            for (i, t) in trig.iter().enumerate() {
                let (sa, ca) = sin_cos_small(act[i]);
                let (sb, cb) = sin_cos_small(act[n + i]);
                let expected = TiltTrig {
                    sin_alpha: sa,
                    cos_alpha: ca,
                    sin_beta: sb,
                    cos_beta: cb,
                };
                assert_eq!(*t, expected, "n={n} rotor {i}");
            }
            let (mut from_act, mut from_trig) = (vec![[0.0; 6]; 3 * n], vec![[1.0; 6]; 3 * n]);
            r.wrench_jacobian(&act, &mut from_act);
            r.wrench_jacobian_at(&trig, &act[2 * n..], &mut from_trig);
            assert_eq!(from_act, from_trig, "n={n}");
        }
    }

    #[test]
    fn equal_speeds_balance_for_even_rotor_counts() {
        for n in [2, 4, 6] {
            let r = rotors(n);
            let mut act = vec![0.0; 2 * n];
            act.extend(std::iter::repeat_n(3000.0, n));
            let Wrench {
                force: f,
                torque: t,
            } = r.wrench(&act);
            assert!(t.norm() < 1e-9 * f.norm(), "n={n}: {t:?}");
            assert!((f.z - n as f64 * 1.52e-6 * 9e6).abs() < 1e-9);
        }
    }
}
