//! Small numeric helpers shared by the plant and the controllers.

use nalgebra::{Matrix3, Vector3};

/// Saturation `sat(z) = clamp(z, -1, 1)`: the boundary-layer switching function.
#[inline]
pub fn sat(z: f64) -> f64 {
    z.clamp(-1.0, 1.0)
}

/// `(sin x, cos x)` by the fdlibm/musl kernels for |x| <= pi/4 (error < 1 ulp), which
/// skip libm's argument reduction and rounding-mode guards: rotor tilts are bounded, so
/// this is the common case in the plant's hot loop. Larger |x| falls back to libm.
#[inline]
pub fn sin_cos_small(x: f64) -> (f64, f64) {
    if x.abs() > std::f64::consts::FRAC_PI_4 {
        return x.sin_cos();
    }
    sin_cos_kernel(x)
}

/// `sin_cos_small` of N values side by side (they vectorise), each lane bit for bit the
/// single value's.
#[inline(always)]
pub fn sin_cos_small_lanes<const N: usize>(x: [f64; N]) -> ([f64; N], [f64; N]) {
    let (mut sin, mut cos) = ([0.0; N], [0.0; N]);
    let mut all_small = true;
    for i in 0..N {
        (sin[i], cos[i]) = sin_cos_kernel(x[i]);
        all_small &= x[i].abs() <= std::f64::consts::FRAC_PI_4;
    }
    if !all_small {
        for i in 0..N {
            (sin[i], cos[i]) = sin_cos_small(x[i]);
        }
    }
    (sin, cos)
}

#[inline(always)]
fn sin_cos_kernel(x: f64) -> (f64, f64) {
    const S1: f64 = -0.16666666666666632;
    const S2: f64 = 0.00833333333332249;
    const S3: f64 = -0.0001984126982985795;
    const S4: f64 = 2.7557313707070068e-06;
    const S5: f64 = -2.5050760253406863e-08;
    const S6: f64 = 1.58969099521155e-10;
    const C1: f64 = 0.0416666666666666;
    const C2: f64 = -0.001388888888887411;
    const C3: f64 = 2.480158728947673e-05;
    const C4: f64 = -2.7557314351390663e-07;
    const C5: f64 = 2.087572321298175e-09;
    const C6: f64 = -1.1359647557788195e-11;
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let sin = x + z * x * (S1 + z * r);
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let one_minus = 1.0 - hz;
    let cos = one_minus + (((1.0 - one_minus) - hz) + z * r);
    (sin, cos)
}

/// Unit quaternion (w, x, y, z) from ZYX Euler angles, `R = Rz(psi) Ry(theta) Rx(phi)`.
pub fn quat_from_euler(roll: f64, pitch: f64, yaw: f64) -> [f64; 4] {
    let (sr, cr) = (0.5 * roll).sin_cos();
    let (sp, cp) = (0.5 * pitch).sin_cos();
    let (sy, cy) = (0.5 * yaw).sin_cos();
    [
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    ]
}

/// Rotation matrix of a quaternion (w, x, y, z); the quaternion need not be unit
/// (RK4 stages drift off the unit sphere between renormalisations).
#[inline]
pub fn rotation_from_quat(q: &[f64]) -> Matrix3<f64> {
    let (w, x, y, z) = (q[0], q[1], q[2], q[3]);
    let s = 2.0 / (w * w + x * x + y * y + z * z);
    let (xx, yy, zz) = (x * x * s, y * y * s, z * z * s);
    let (xy, xz, yz) = (x * y * s, x * z * s, y * z * s);
    let (wx, wy, wz) = (w * x * s, w * y * s, w * z * s);
    Matrix3::new(
        1.0 - yy - zz,
        xy - wz,
        xz + wy,
        xy + wz,
        1.0 - xx - zz,
        yz - wx,
        xz - wy,
        yz + wx,
        1.0 - xx - yy,
    )
}

/// ZYX Euler angles (roll, pitch, yaw) of a rotation matrix.
pub fn euler_from_rotation(r: &Matrix3<f64>) -> [f64; 3] {
    [
        r[(2, 1)].atan2(r[(2, 2)]),
        (-r[(2, 0)]).clamp(-1.0, 1.0).asin(),
        r[(1, 0)].atan2(r[(0, 0)]),
    ]
}

/// Rotation matrix of ZYX Euler angles.
pub fn rotation_from_euler(roll: f64, pitch: f64, yaw: f64) -> Matrix3<f64> {
    rotation_from_quat(&quat_from_euler(roll, pitch, yaw))
}

/// The rotation vector `log(R)` (axis times angle, angle in [0, pi]).
pub fn log_so3(r: &Matrix3<f64>) -> Vector3<f64> {
    let cos_angle = ((r.trace() - 1.0) * 0.5).clamp(-1.0, 1.0);
    let angle = cos_angle.acos();
    let skew = Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    );
    if angle < 1e-6 {
        // First-order series: log(R) = vee(R - R^T)/2 (1 + angle^2/6).
        return skew * (0.5 * (1.0 + angle * angle / 6.0));
    }
    if std::f64::consts::PI - angle > 1e-6 {
        return skew * (0.5 * angle / angle.sin());
    }
    // Near pi the skew part vanishes: take the axis from the symmetric part.
    let b = (r + r.transpose()) * 0.5 - Matrix3::identity() * cos_angle;
    let col = (0..3)
        .max_by(|&i, &j| b[(i, i)].total_cmp(&b[(j, j)]))
        .unwrap_or(0);
    let mut axis: Vector3<f64> = b.column(col).into();
    axis /= axis.norm();
    if axis.dot(&skew) < 0.0 {
        axis = -axis;
    }
    axis * angle
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_angle_sin_cos_is_within_one_ulp_of_libm() {
        let mut worst: f64 = 0.0;
        for i in 0..=20_000 {
            let x = -1.2 + 2.4 * i as f64 / 20_000.0;
            let (s, c) = sin_cos_small(x);
            let (s_ref, c_ref) = x.sin_cos();
            for (a, b) in [(s, s_ref), (c, c_ref)] {
                let ulp = f64::EPSILON * b.abs().max(f64::MIN_POSITIVE);
                worst = worst.max((a - b).abs() / ulp);
            }
        }
        assert!(worst <= 1.0, "worst error {worst} ulp");
    }

    #[test]
    fn sin_cos_lanes_equal_the_single_values_bit_for_bit() {
        let groups = [
            [0.1, -0.3, 0.7, 0.0, -0.0, 1e-300, 0.78, -0.5],
            // One lane beyond pi/4 sends the group through libm's fallback, lane by lane.
            [0.1, -0.3, 2.5, 0.0, -7.0, 1e-300, 0.78, f64::NAN],
        ];
        for x in groups {
            let (sin, cos) = sin_cos_small_lanes(x);
            for i in 0..x.len() {
                let (s, c) = sin_cos_small(x[i]);
                assert_eq!(sin[i].to_bits(), s.to_bits(), "sin {}", x[i]);
                assert_eq!(cos[i].to_bits(), c.to_bits(), "cos {}", x[i]);
            }
        }
    }

    #[test]
    fn euler_round_trip_and_zyx_order() {
        let (roll, pitch, yaw) = (0.3, 0.4, 0.5);
        let r = rotation_from_euler(roll, pitch, yaw);
        let rz = Matrix3::new(
            yaw.cos(),
            -yaw.sin(),
            0.0,
            yaw.sin(),
            yaw.cos(),
            0.0,
            0.0,
            0.0,
            1.0,
        );
        let ry = Matrix3::new(
            pitch.cos(),
            0.0,
            pitch.sin(),
            0.0,
            1.0,
            0.0,
            -pitch.sin(),
            0.0,
            pitch.cos(),
        );
        let rx = Matrix3::new(
            1.0,
            0.0,
            0.0,
            0.0,
            roll.cos(),
            -roll.sin(),
            0.0,
            roll.sin(),
            roll.cos(),
        );
        assert!((r - rz * ry * rx).norm() < 1e-14);
        let e = euler_from_rotation(&r);
        assert!((e[0] - roll).abs() < 1e-14);
        assert!((e[1] - pitch).abs() < 1e-14);
        assert!((e[2] - yaw).abs() < 1e-14);
    }

    #[test]
    fn log_inverts_exp() {
        for v in [
            Vector3::new(0.3, -0.2, 0.1),
            Vector3::new(1e-8, 2e-8, 0.0),
            Vector3::new(0.0, 0.0, std::f64::consts::PI - 1e-9),
        ] {
            let r = nalgebra::Rotation3::new(v).into_inner();
            assert!((log_so3(&r) - v).norm() < 1e-7, "{v:?}");
        }
    }
}
