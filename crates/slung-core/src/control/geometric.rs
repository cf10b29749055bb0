//! Geometric tracking control on SE(3) (Lee, Leok & McClamroch, "Geometric tracking control
//! of a quadrotor UAV on SE(3)", CDC 2010), in z-up form, with the reference's feed-forward:
//! the baseline most multirotor simulators ship (docs/control.md §13).
//!
//! Translation: the saturated loop of `baseline.rs` gives the acceleration command a_c
//! (Lee's `-k_x e_x - k_v e_v + m x_d''` while no limit binds), `F_d = m (a_c + g e3)` with
//! m the vehicle and payload together, thrust `f = F_d . R e3`. Attitude: `R_d` with body z
//! along F_d and the reference's heading, `Omega_d`, `Omega_d'` from the reference's jerk and
//! snap (`attitude.rs`), and Lee's moment
//! `M = J (-k_R e_R - k_Omega e_Omega) + Omega x J Omega - J (Omega^ R^T R_d Omega_d - R^T R_d Omega_d')`
//! (gains per unit inertia). The rotors, untilted (a tilting vehicle's tilts are held at
//! zero), are mixed to rotor speeds that the servo tracks.

use std::sync::Arc;

use nalgebra::{Matrix3, Vector3};

use super::baseline::{baseline_limits, servo_gain, AttitudeInput, BaselineCore, OuterLoop};
use super::law::{ControlLaw, SampleInput};
use crate::config::{Config, Field, Range, Visitor};
use crate::error::Result;
use crate::log::Log;
use crate::plant::Plant;
use crate::reference::Reference;

/// Settings of the geometric controller.
#[derive(Debug, Clone, PartialEq)]
pub struct GeometricConfig {
    /// Position gain k_x per unit mass [1/s^2].
    pub k_x: f64,
    /// Velocity gain k_v per unit mass [1/s].
    pub k_v: f64,
    /// Attitude gain k_R per unit inertia [1/s^2].
    pub k_r: f64,
    /// Angular-rate gain k_Omega per unit inertia [1/s].
    pub k_omega: f64,
    /// Limit on the velocity command's feedback part [m/s].
    pub v_max: f64,
    /// Limit on the acceleration command's feedback part [m/s^2].
    pub a_max: f64,
    /// Payload-offset feedback k_s at the velocity level [1/s]; 0 = off.
    pub swing_gain: f64,
    /// Gain of the rotor-speed servo [1/s].
    pub servo_gain: f64,
}

impl Default for GeometricConfig {
    fn default() -> Self {
        GeometricConfig {
            // Lee et al.'s example per unit mass (k_x = 16 m, k_v = 5.6 m). Their attitude
            // gains per unit inertia (107/s^2, 31/s) leave a pole at 3.95 rad/s, beside the
            // pendulum: with the payload the loop is unstable (docs/control.md §13). An
            // inner loop at 20 rad/s, damping 0.7, instead.
            k_x: 16.0,
            k_v: 5.6,
            k_r: 400.0,
            k_omega: 28.0,
            v_max: 1.0,
            a_max: 1.5,
            swing_gain: 2.0,
            servo_gain: 100.0,
        }
    }
}

impl Config for GeometricConfig {
    fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<()> {
        use Range as R;
        v.number(
            &Field::new(
                "k_x",
                R::POSITIVE,
                "1/s^2",
                "position gain k_x per unit mass",
            ),
            &mut self.k_x,
        )?;
        v.number(
            &Field::new("k_v", R::POSITIVE, "1/s", "velocity gain k_v per unit mass"),
            &mut self.k_v,
        )?;
        v.number(
            &Field::new(
                "k_r",
                R::POSITIVE,
                "1/s^2",
                "attitude gain k_R per unit inertia",
            ),
            &mut self.k_r,
        )?;
        v.number(
            &Field::new(
                "k_omega",
                R::POSITIVE,
                "1/s",
                "angular-rate gain k_Omega per unit inertia",
            ),
            &mut self.k_omega,
        )?;
        baseline_limits(v, &mut self.v_max, &mut self.a_max, &mut self.swing_gain)?;
        servo_gain(v, &mut self.servo_gain)
    }
}

/// Lee et al.'s attitude errors: the error function `Psi = tr(I - R_d^T R)/2`,
/// `e_R = (R_d^T R - R^T R_d)^v / 2` and `e_Omega = Omega - R^T R_d Omega_d`.
pub fn attitude_errors(
    r: &Matrix3<f64>,
    r_d: &Matrix3<f64>,
    omega: &Vector3<f64>,
    omega_d: &Vector3<f64>,
) -> (f64, Vector3<f64>, Vector3<f64>) {
    let e = r_d.transpose() * r;
    let psi = 0.5 * (3.0 - e.trace());
    let e_r = Vector3::new(
        e[(2, 1)] - e[(1, 2)],
        e[(0, 2)] - e[(2, 0)],
        e[(1, 0)] - e[(0, 1)],
    ) * 0.5;
    (psi, e_r, omega - e.transpose() * omega_d)
}

/// The geometric controller bound to one plant.
#[derive(Debug, Clone)]
pub struct Geometric {
    pub config: GeometricConfig,
    core: BaselineCore,
}

impl Geometric {
    pub fn new(
        config: GeometricConfig,
        reference: Arc<dyn Reference>,
        plant: &Plant,
    ) -> Result<Self> {
        crate::config::validate(
            &mut config.clone(),
            &crate::config::Path::root().key("controller"),
        )?;
        let outer = OuterLoop::new(
            config.k_x / config.k_v,
            config.k_v,
            config.v_max,
            config.a_max,
            config.swing_gain,
            plant,
        );
        Ok(Geometric {
            core: BaselineCore::new("geometric", outer, config.servo_gain, reference, plant)?,
            config,
        })
    }
}

impl ControlLaw for Geometric {
    fn declare_log(&mut self, log: &mut Log) {
        self.core.declare_log(log);
    }

    fn sample(&mut self, input: &SampleInput<'_>, u: &mut [f64], saturated: &mut [bool]) {
        let (k_r, k_omega) = (self.config.k_r, self.config.k_omega);
        let attitude = |a: &AttitudeInput<'_>| {
            let (r, omega, target, j) = (a.rotation, a.omega, a.target, a.inertia);
            let (_, e_r, e_omega) = attitude_errors(r, &target.rotation, &omega, &target.body_rate);
            let to_body = r.transpose() * target.rotation;
            let moment = (-e_r * k_r - e_omega * k_omega).component_mul(&j)
                + omega.cross(&j.component_mul(&omega))
                - (omega.cross(&(to_body * target.body_rate)) - to_body * target.body_accel)
                    .component_mul(&j);
            (a.force.dot(&r.column(2)), moment)
        };
        self.core
            .sample(input, &Vector3::zeros(), attitude, u, saturated);
    }

    fn record(&self, log: &mut Log, _states: &[f64]) {
        self.core.record(log);
    }

    fn set_command(&mut self, command: &[f64]) -> Result<()> {
        self.core.set_command(command)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;

    fn rotation(v: [f64; 3]) -> Matrix3<f64> {
        Rotation3::new(Vector3::from(v)).into_inner()
    }

    #[test]
    fn attitude_errors_have_their_closed_forms() {
        // E = R_d^T R = exp(theta [a]x): Psi = 1 - cos theta, e_R = sin theta a.
        for (k, v) in [[0.3, -0.2, 0.5], [1e-7, 0.0, 2e-7], [2.0, 1.0, -0.5]]
            .into_iter()
            .enumerate()
        {
            let r_d = rotation([0.1 * k as f64, -0.4, 0.7]);
            let r = r_d * rotation(v);
            let theta = Vector3::from(v).norm();
            let axis = Vector3::from(v) / theta;
            let (psi, e_r, _) = attitude_errors(&r, &r_d, &Vector3::zeros(), &Vector3::zeros());
            assert!((psi - (1.0 - theta.cos())).abs() < 1e-15, "{v:?}");
            assert!((e_r - axis * theta.sin()).norm() < 1e-15, "{v:?}");
        }
    }

    #[test]
    fn the_error_function_changes_at_e_r_dot_e_omega() {
        // Lee et al., Prop. 1: Psi' = e_R . e_Omega, for any R_d(t) with R_d' = R_d [Omega_d]x.
        let (omega, omega_d) = (Vector3::new(0.4, -1.1, 0.3), Vector3::new(-0.2, 0.5, 0.9));
        let (r0, r_d0) = (rotation([0.5, 0.2, -0.9]), rotation([-0.1, 0.3, 0.2]));
        let at = |t: f64| {
            let r = r0 * rotation((omega * t).into());
            let r_d = r_d0 * rotation((omega_d * t).into());
            attitude_errors(&r, &r_d, &omega, &omega_d)
        };
        let h = 1e-5;
        let rate = (at(h).0 - at(-h).0) / (2.0 * h);
        let (_, e_r, e_omega) = at(0.0);
        assert!(
            (rate - e_r.dot(&e_omega)).abs() < 1e-9,
            "{rate} vs {}",
            e_r.dot(&e_omega)
        );
    }
}
