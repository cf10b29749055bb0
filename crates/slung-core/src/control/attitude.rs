//! The attitude a thrust direction and a heading ask for, with its body rates and angular
//! acceleration: the differential flatness of a multirotor with fixed rotors (Mellinger &
//! Kumar, "Minimum snap trajectory generation and control for quadrotors", ICRA 2011),
//! shared by the controllers that tilt the whole vehicle to point its thrust
//! (docs/control.md §12).

use nalgebra::{Matrix3, Vector3};

/// A vector and its first two time derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jet {
    pub value: Vector3<f64>,
    pub rate: Vector3<f64>,
    pub accel: Vector3<f64>,
}

impl Jet {
    pub fn new(value: Vector3<f64>, rate: Vector3<f64>, accel: Vector3<f64>) -> Self {
        Jet { value, rate, accel }
    }

    fn cross(&self, other: &Jet) -> Jet {
        let (a, b) = (self, other);
        Jet {
            value: a.value.cross(&b.value),
            rate: a.rate.cross(&b.value) + a.value.cross(&b.rate),
            accel: a.accel.cross(&b.value) + a.rate.cross(&b.rate) * 2.0 + a.value.cross(&b.accel),
        }
    }

    /// `v/|v|` and its derivatives (`v` must not vanish).
    fn normalised(&self) -> Jet {
        let v = self;
        let s = v.value.norm();
        let n = v.value / s;
        let s_rate = n.dot(&v.rate);
        let n_rate = (v.rate - n * s_rate) / s;
        let s_accel = n_rate.dot(&v.rate) + n.dot(&v.accel);
        let n_accel = (v.accel - n_rate * (2.0 * s_rate) - n * s_accel) / s;
        Jet {
            value: n,
            rate: n_rate,
            accel: n_accel,
        }
    }
}

/// A desired attitude with its rates, in the body frame of that attitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeTarget {
    /// Body to world.
    pub rotation: Matrix3<f64>,
    /// Angular velocity Omega_d [rad/s], `R_d' = R_d [Omega_d]x`.
    pub body_rate: Vector3<f64>,
    /// Its derivative [rad/s^2].
    pub body_accel: Vector3<f64>,
}

/// The attitude whose body z axis points along `thrust` (a force, or anything along it,
/// with its first two derivatives) and whose ZYX yaw is `yaw` [rad], with the rates these
/// derivatives and `yaw_rate` [rad/s], `yaw_accel` [rad/s^2] give it.
///
/// `b3 = F/|F|`; `b1 = (y_c x b3)/|y_c x b3|` with `y_c = (-sin psi, cos psi, 0)`, so that
/// b1 lies in the vertical plane of heading psi and the attitude's ZYX yaw is psi exactly
/// (the body x axis of `Rz(psi) Ry(theta) Rx(phi)` is orthogonal to y_c); `b2 = b3 x b1`.
/// Then `Omega = (R^T R')^v` and `Omega' = (skew part of R^T R'')^v`, since
/// `R'' = R ([Omega]x^2 + [Omega']x)` and `[Omega]x^2` is symmetric.
///
/// A thrust of zero length, or one pointing along y_c (a vehicle on its side), has no
/// such attitude; the caller keeps the thrust away from both.
pub fn attitude_from_thrust(
    thrust: &Jet,
    yaw: f64,
    yaw_rate: f64,
    yaw_accel: f64,
) -> AttitudeTarget {
    let (s, c) = yaw.sin_cos();
    let heading_side = Jet {
        value: Vector3::new(-s, c, 0.0),
        rate: Vector3::new(-c, -s, 0.0) * yaw_rate,
        accel: Vector3::new(-c, -s, 0.0) * yaw_accel
            + Vector3::new(s, -c, 0.0) * (yaw_rate * yaw_rate),
    };
    let b3 = thrust.normalised();
    let b1 = heading_side.cross(&b3).normalised();
    let b2 = b3.cross(&b1);
    let column = |f: fn(&Jet) -> Vector3<f64>| Matrix3::from_columns(&[f(&b1), f(&b2), f(&b3)]);
    let rotation = column(|j| j.value);
    let rate = rotation.transpose() * column(|j| j.rate);
    let accel = rotation.transpose() * column(|j| j.accel);
    AttitudeTarget {
        rotation,
        body_rate: vee_of_skew_part(&rate),
        body_accel: vee_of_skew_part(&accel),
    }
}

/// `((A - A^T)/2)^v`.
fn vee_of_skew_part(a: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        a[(2, 1)] - a[(1, 2)],
        a[(0, 2)] - a[(2, 0)],
        a[(1, 0)] - a[(0, 1)],
    ) * 0.5
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::euler_from_rotation;

    /// A smooth thrust and heading history: tilting, turning, changing length.
    fn history(t: f64) -> (Vector3<f64>, f64) {
        let thrust = Vector3::new(
            2.0 * (0.7 * t).sin() + 0.5,
            -1.5 * (1.1 * t).cos(),
            9.0 + (0.9 * t).sin(),
        );
        (thrust, 0.4 * t + 0.3 * (1.3 * t).sin())
    }

    fn target_at(t: f64) -> AttitudeTarget {
        let h = 1e-4;
        let (f, yaw) = history(t);
        let (f_up, yaw_up) = history(t + h);
        let (f_down, yaw_down) = history(t - h);
        let jet = Jet::new(
            f,
            (f_up - f_down) / (2.0 * h),
            (f_up - f * 2.0 + f_down) / (h * h),
        );
        attitude_from_thrust(
            &jet,
            yaw,
            (yaw_up - yaw_down) / (2.0 * h),
            (yaw_up - 2.0 * yaw + yaw_down) / (h * h),
        )
    }

    #[test]
    fn the_attitude_points_the_thrust_and_has_the_heading() {
        for k in 0..50 {
            let t = 0.2 * k as f64;
            let (f, yaw) = history(t);
            let r = target_at(t).rotation;
            assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-14);
            assert!((r.determinant() - 1.0).abs() < 1e-14);
            assert!((r.column(2) - f / f.norm()).norm() < 1e-14);
            let zyx_yaw = euler_from_rotation(&r)[2];
            let wrapped = (zyx_yaw - yaw + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                - std::f64::consts::PI;
            assert!(wrapped.abs() < 1e-13, "t = {t}: yaw {zyx_yaw} vs {yaw}");
        }
    }

    #[test]
    fn rates_are_the_derivatives_of_the_attitude() {
        // R' = R [Omega]x and Omega' against central differences of the attitude itself.
        let h = 1e-3;
        for k in 0..20 {
            let t = 0.37 * k as f64;
            let target = target_at(t);
            let (up, down) = (target_at(t + h), target_at(t - h));
            let r_rate = (up.rotation - down.rotation) / (2.0 * h);
            let omega = vee_of_skew_part(&(target.rotation.transpose() * r_rate));
            assert!(
                (omega - target.body_rate).norm() < 1e-5 * (1.0 + omega.norm()),
                "t = {t}: {omega:?} vs {:?}",
                target.body_rate
            );
            let omega_rate = (up.body_rate - down.body_rate) / (2.0 * h);
            assert!(
                (omega_rate - target.body_accel).norm() < 1e-4 * (1.0 + omega_rate.norm()),
                "t = {t}: {omega_rate:?} vs {:?}",
                target.body_accel
            );
        }
    }

    #[test]
    fn a_vertical_thrust_at_rest_is_the_heading_rotation() {
        let jet = Jet::new(
            Vector3::new(0.0, 0.0, 3.0),
            Vector3::zeros(),
            Vector3::zeros(),
        );
        let target = attitude_from_thrust(&jet, 0.7, 0.2, 0.0);
        let expected = crate::math::rotation_from_euler(0.0, 0.0, 0.7);
        assert!((target.rotation - expected).norm() < 1e-15);
        assert!((target.body_rate - Vector3::new(0.0, 0.0, 0.2)).norm() < 1e-15);
        assert!(target.body_accel.norm() < 1e-15);
    }
}
