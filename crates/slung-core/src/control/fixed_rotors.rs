//! Actuation with the rotors untilted, shared by the cascaded FT-MSSC and the baselines
//! (docs/control.md §12-13): the rate box every law keeps its rates in, the mixer from
//! collective thrust and body moments to rotor speeds, and the inner servo from commanded
//! rotor speeds to rotor-speed rates.

use nalgebra::{DMatrix, Vector3, Vector4};

use crate::error::{Result, SlungError};
use crate::plant::{Plant, ACT};

/// The rates actuator j may take over a hold of `hold` seconds from `value`: its rate limit,
/// tightened so that the held rate cannot carry it past a state limit (the FT-MSSC's box,
/// docs/control.md §4). Always contains 0.
#[inline]
pub fn rate_box(value: f64, lower: f64, upper: f64, rate_max: f64, hold: f64) -> (f64, f64) {
    (
        (-rate_max).max(((lower - value) / hold).min(0.0)),
        rate_max.min(((upper - value) / hold).max(0.0)),
    )
}

/// One actuator's state bounds and rate limit (the plant's).
#[derive(Debug, Clone, Copy)]
pub struct ActuatorRange {
    pub lower: f64,
    pub upper: f64,
    pub rate: f64,
}

impl ActuatorRange {
    /// Every actuator of `plant`, in the state's order (tilts, then rotor speeds).
    pub fn of(plant: &Plant) -> Vec<ActuatorRange> {
        (0..plant.n_actuators())
            .map(|j| {
                let (lower, upper) = plant.actuator_bounds(j);
                ActuatorRange {
                    lower,
                    upper,
                    rate: plant.actuator_rate_max(j),
                }
            })
            .collect()
    }

    /// `rate_box` of this actuator at `value`.
    #[inline]
    pub fn rate_box(&self, value: f64, hold: f64) -> (f64, f64) {
        rate_box(value, self.lower, self.upper, self.rate, hold)
    }
}

/// The rotors at zero tilt as a thrust-and-moment device: rotor i gives thrust
/// `k_f omega_i^2` along body z, and (T; tau) = A (omega_1^2 .. omega_n^2) with the 4 x n
/// matrix A read off the plant's own wrench Jacobian.
#[derive(Debug, Clone)]
pub struct FixedRotors {
    /// The minimum-norm inverse of A, `A^T (A A^T)^-1`, one row (4 values) per rotor:
    /// squared rotor speeds per unit of (T, tau_x, tau_y, tau_z).
    mix: Vec<[f64; 4]>,
    /// Squared speed limits [rad^2/s^2].
    squared_min: f64,
    squared_max: f64,
}

impl FixedRotors {
    /// The mixer of `plant`'s rotors; refuses a rotor set that cannot give a collective
    /// thrust and three independent moments untilted (fewer than four rotors, or no
    /// reaction torque for yaw). `controller` names the law in the message.
    pub fn new(plant: &Plant, controller: &str) -> Result<Self> {
        let n = plant.n_rotors();
        let mut act = vec![0.0; 3 * n];
        act[2 * n..].fill(1.0);
        let mut jacobian = vec![[0.0; 6]; 3 * n];
        plant.rotors.wrench_jacobian(&act, &mut jacobian);
        // At omega = 1 the speed column is 2 d(wrench)/d(omega^2); rows F_z and tau.
        let a = DMatrix::from_fn(4, n, |r, i| 0.5 * jacobian[2 * n + i][r + 2]);
        // Rows scaled to unit length, so that the rank test does not depend on units.
        let scaled = DMatrix::from_fn(4, n, |r, i| a[(r, i)] / a.row(r).norm().max(1e-300));
        let singular = scaled.singular_values();
        let smallest = singular.iter().copied().fold(f64::INFINITY, f64::min);
        let gram_inverse = (&a * a.transpose()).try_inverse();
        let (true, Some(gram_inverse)) = (n >= 4 && smallest > 1e-9, gram_inverse) else {
            return Err(SlungError::invalid(
                "plant.vehicle.n_rotors",
                n,
                format!(
                    "a rotor set whose untilted rotors give a collective thrust and three \
                     independent moments (at least 4 rotors and vehicle.k_c > 0), for \
                     controller.kind = '{controller}'"
                ),
            ));
        };
        let inverse = a.transpose() * gram_inverse;
        let limits = &plant.params.limits;
        Ok(FixedRotors {
            mix: (0..n)
                .map(|i| std::array::from_fn(|c| inverse[(i, c)]))
                .collect(),
            squared_min: limits.omega_min * limits.omega_min,
            squared_max: limits.omega_max * limits.omega_max,
        })
    }

    /// The rotor speeds [rad/s] that give collective thrust `thrust` [N] and body moment
    /// `moment` [N m] (minimum-norm squared speeds), each clipped to the speed limits;
    /// `clipped` says which were.
    pub fn speeds(
        &self,
        thrust: f64,
        moment: &Vector3<f64>,
        speeds: &mut [f64],
        clipped: &mut [bool],
    ) {
        let wrench = Vector4::new(thrust, moment.x, moment.y, moment.z);
        for ((row, speed), clipped) in self.mix.iter().zip(speeds).zip(clipped) {
            let squared: f64 = (0..4).map(|c| row[c] * wrench[c]).sum();
            let limited = squared.clamp(self.squared_min, self.squared_max);
            *clipped = limited != squared;
            *speed = limited.sqrt();
        }
    }
}

/// The inner servo of the baselines (docs/control.md §13): each rotor speed approaches its
/// command at `gain` [1/s], `d omega_i/dt = gain (omega_i,cmd - omega_i)`, and each tilt is
/// pulled to zero at the same rate; every rate is kept inside its `rate_box`.
#[derive(Debug, Clone)]
pub struct RotorServo {
    gain: f64,
    actuators: Vec<ActuatorRange>,
}

impl RotorServo {
    pub fn new(gain: f64, plant: &Plant) -> Self {
        RotorServo {
            gain,
            actuators: ActuatorRange::of(plant),
        }
    }

    /// The actuator rates for the plant state `x` and commanded rotor speeds (`clipped`:
    /// which commands hit a speed limit), held for `hold` [s]. An actuator is flagged
    /// saturated when its command was clipped or its rate left the box.
    pub fn rates(
        &self,
        x: &[f64],
        speeds: &[f64],
        clipped: &[bool],
        hold: f64,
        u: &mut [f64],
        saturated: &mut [bool],
    ) {
        let n_act = self.actuators.len();
        let n = n_act / 3;
        for (j, range) in self.actuators.iter().enumerate() {
            let value = x[ACT + j];
            let (target, command_clipped) = if j < 2 * n {
                (0.0, false)
            } else {
                (speeds[j - 2 * n], clipped[j - 2 * n])
            };
            let request = self.gain * (target - value);
            let (lower, upper) = range.rate_box(value, hold);
            u[j] = request.clamp(lower, upper);
            saturated[j] = command_clipped || request < lower || request > upper;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{PlantParams, VehicleParams};
    use crate::rotors::Wrench;

    fn plant(n_rotors: usize, tilt: bool) -> Plant {
        Plant::new(PlantParams {
            vehicle: VehicleParams {
                n_rotors,
                tilt,
                ..VehicleParams::default()
            },
            ..PlantParams::default()
        })
        .unwrap()
    }

    #[test]
    fn the_speeds_give_the_asked_thrust_and_moment() {
        for n in [4, 6, 8] {
            let p = plant(n, false);
            let mixer = FixedRotors::new(&p, "test").unwrap();
            let (thrust, moment) = (61.0, Vector3::new(0.3, -0.2, 0.05));
            let mut speeds = vec![0.0; n];
            let mut clipped = vec![true; n];
            mixer.speeds(thrust, &moment, &mut speeds, &mut clipped);
            assert!(clipped.iter().all(|c| !c), "n = {n}: {speeds:?}");
            let mut act = vec![0.0; 3 * n];
            act[2 * n..].copy_from_slice(&speeds);
            let Wrench { force, torque } = p.rotors.wrench(&act);
            assert!(
                (force - Vector3::new(0.0, 0.0, thrust)).norm() < 1e-10,
                "n = {n}"
            );
            assert!((torque - moment).norm() < 1e-10, "n = {n}: {torque:?}");
        }
    }

    #[test]
    fn too_few_rotors_or_no_yaw_torque_are_refused() {
        for n in [2, 3] {
            let err = FixedRotors::new(&plant(n, false), "geometric").unwrap_err();
            assert!(err.to_string().contains("plant.vehicle.n_rotors"), "{err}");
        }
        let no_yaw = Plant::new(PlantParams {
            vehicle: VehicleParams {
                k_c: 0.0,
                ..VehicleParams::default()
            },
            ..PlantParams::default()
        })
        .unwrap();
        assert!(FixedRotors::new(&no_yaw, "pid").is_err());
    }

    #[test]
    fn the_servo_stays_in_the_box_and_pulls_tilts_to_zero() {
        let p = plant(4, true);
        let servo = RotorServo::new(100.0, &p);
        let mut x = p.hover_state([0.0; 3], [0.0; 3], [0.0; 2], [0.0; 2]);
        x[ACT] = 0.2;
        let hover = p.hover_speed();
        let speeds = [hover + 10.0, hover + 5000.0, hover, 0.0];
        let clipped = [false, false, false, true];
        let (mut u, mut saturated) = (vec![0.0; 12], vec![false; 12]);
        servo.rates(&x, &speeds, &clipped, 1e-3, &mut u, &mut saturated);
        assert_eq!(u[0], -10.0);
        assert!(saturated[0] && !saturated[1]);
        assert_eq!(u[8], 1000.0);
        assert_eq!(u[9], 1e5);
        assert!(!saturated[8] && saturated[9] && !saturated[10] && saturated[11]);
    }
}
