//! The coupled vehicle-payload dynamics (paper eqs 7-26, docs/spec.md §2-3).
//!
//! State layout (all SI, world frame unless noted), `17 + 3n` values:
//! position p (3), velocity v (3), attitude quaternion (w, x, y, z) (4), body rates (3),
//! swing angles (theta_x, theta_y) (2), swing rates (2), actuators
//! (alpha_1..n, beta_1..n, omega_1..n) (3n); a cable that can go slack adds the payload's
//! position and velocity (6), the free payload's state while the cable is slack
//! (docs/model.md §4).

use nalgebra::{Matrix3, Vector2, Vector3};

use crate::error::Result;
use crate::math::{quat_from_euler, rotation_from_quat, sin_cos_small_lanes};
use crate::params::{CableModel, PlantParams};
use crate::rotors::{Rotors, TiltTrig, Wrench};

pub const POS: usize = 0;
pub const VEL: usize = 3;
pub const QUAT: usize = 6;
pub const RATE: usize = 10;
pub const SWING: usize = 13;
pub const SWING_RATE: usize = 15;
pub const ACT: usize = 17;

/// What acts on the system from outside at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Disturbance {
    /// Force on the vehicle, world frame [N].
    pub force: Vector3<f64>,
    /// Torque on the vehicle, body frame [N m].
    pub torque: Vector3<f64>,
    /// Air velocity (wind), world frame [m/s]: drag acts on the velocity relative to it.
    pub wind: Vector3<f64>,
}

/// Whether the cable pulls (the payload on its sphere, described by the swing angles) or
/// the payload flies free (described by its own position and velocity).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CableState {
    Taut,
    Slack,
}

/// Everything the dynamics compute at one state, besides the state derivative itself.
#[derive(Debug, Clone, Copy)]
pub struct Rates {
    /// Attitude as a rotation matrix (body to world).
    pub rotation: Matrix3<f64>,
    /// Rotor force F_b in the body frame [N].
    pub force_body: Vector3<f64>,
    /// Rotor torque tau_b in the body frame [N m].
    pub torque_body: Vector3<f64>,
    /// Vehicle acceleration [m/s^2].
    pub accel: Vector3<f64>,
    /// Body angular acceleration [rad/s^2].
    pub ang_accel: Vector3<f64>,
    /// Swing-angle accelerations [rad/s^2].
    pub swing_accel: Vector2<f64>,
    /// Unit cable direction r(theta), vehicle to payload (while slack: the unit vector
    /// from the vehicle to the payload).
    pub cable: Vector3<f64>,
    /// Payload acceleration [m/s^2].
    pub payload_accel: Vector3<f64>,
    /// Cable tension T [N] (docs/spec.md §3); 0 while slack.
    pub tension: f64,
}

/// Cable direction r(theta) = Rx(theta_x) Ry(theta_y) (-e3) and its derivatives.
struct CableKinematics {
    r: Vector3<f64>,
    /// J = dr/dtheta, columns d/dtheta_x and d/dtheta_y.
    jx: Vector3<f64>,
    jy: Vector3<f64>,
    /// h = sum_jk d2r/dtheta_j dtheta_k thetadot_j thetadot_k, so r'' = J theta'' + h.
    h: Vector3<f64>,
    /// cos(theta_y).
    cos_y: f64,
}

impl CableKinematics {
    #[inline(always)]
    fn new(theta: [f64; 2], theta_dot: [f64; 2]) -> Self {
        // Swings are mostly below 45 deg: the kernels serve them, libm the rest.
        let ([sx, sy], [cx, cy]) = sin_cos_small_lanes(theta);
        let (wx, wy) = (theta_dot[0], theta_dot[1]);
        let r = Vector3::new(-sy, sx * cy, -cx * cy);
        let jx = Vector3::new(0.0, cx * cy, sx * cy);
        let jy = Vector3::new(-cy, -sx * sy, cx * sy);
        let dxx = Vector3::new(0.0, -sx * cy, cx * cy);
        let dxy = Vector3::new(0.0, -cx * sy, -sx * sy);
        let dyy = Vector3::new(sy, -sx * cy, cx * cy);
        let h = dxx * (wx * wx) + dxy * (2.0 * wx * wy) + dyy * (wy * wy);
        CableKinematics {
            r,
            jx,
            jy,
            h,
            cos_y: cy,
        }
    }
}

/// The rotor wrench at the latest actuator state it was asked for. Within an RK4 step
/// under a held input the actuators take the same values at the two midpoint stages (and
/// keep them while their rates are zero), so the trigonometry is done once for both. The
/// key is compared bit for bit, so the result is exactly `Rotors::wrench`. A memo made
/// by `keeping_trig` also keeps the tilts' sines and cosines at the key, for a control
/// sample that needs them again for the wrench Jacobian.
#[derive(Debug, Clone)]
pub struct WrenchMemo {
    key: Vec<u64>,
    /// The tilts' sines and cosines at the key (empty when not kept).
    trig: Vec<TiltTrig>,
    wrench: Option<Wrench>,
}

impl WrenchMemo {
    pub fn new(n_actuators: usize) -> Self {
        WrenchMemo {
            key: vec![0; n_actuators],
            trig: Vec::new(),
            wrench: None,
        }
    }

    /// A memo that also keeps the tilts' sines and cosines (`tilt_trig`).
    pub fn keeping_trig(n_actuators: usize) -> Self {
        WrenchMemo {
            trig: vec![TiltTrig::default(); n_actuators / 3],
            ..Self::new(n_actuators)
        }
    }

    #[inline]
    pub fn get(&mut self, rotors: &Rotors, act: &[f64]) -> Wrench {
        // One pass compares and renews the key (a loop that only stores it would become a
        // call to memcpy).
        let mut same = true;
        for (k, a) in self.key[..act.len()].iter_mut().zip(act) {
            let bits = a.to_bits();
            same &= *k == bits;
            *k = bits;
        }
        if let (true, Some(w)) = (same, self.wrench) {
            return w;
        }
        // Kept only when asked for: only a control sample reads them again, and an
        // open-loop run would pay for the stores at every renewal.
        let w = if self.trig.is_empty() {
            rotors.wrench(act)
        } else {
            rotors.wrench_keeping_trig(act, &mut self.trig)
        };
        self.wrench = Some(w);
        w
    }

    /// The tilts' sines and cosines at the actuator state of the latest `get`, if kept.
    pub fn tilt_trig(&self) -> Option<&[TiltTrig]> {
        (!self.trig.is_empty()).then_some(&self.trig[..])
    }
}

/// The multirotor with its slung payload.
#[derive(Debug, Clone)]
pub struct Plant {
    pub params: PlantParams,
    pub rotors: Rotors,
    inertia: Vector3<f64>,
    /// Lower and upper bound of each actuator state (tilt fixed at 0 without tilting rotors).
    lower: Vec<f64>,
    upper: Vec<f64>,
    /// Largest |rate| of each actuator.
    rate_max: Vec<f64>,
    coupling: Coupling,
    /// Index of the free payload's position (velocity follows) when the cable can go slack.
    free_payload: Option<usize>,
}

/// Constants of the vehicle-payload coupling, computed once (the same expressions the
/// dynamics would evaluate at every call).
#[derive(Debug, Clone, Copy)]
struct Coupling {
    /// M + m [kg].
    total: f64,
    /// m l / (M + m) [m].
    k: f64,
    /// Inverse of the Schur complement's constant factor, (M + m) / (m M l^2).
    inv_schur: f64,
    /// 1 / (M + m).
    inv_total: f64,
    /// 1 / M.
    inv_vehicle: f64,
    /// The payload's drag per squared airspeed, rho C_d A / 2 [kg/m].
    payload_drag: f64,
}

impl Plant {
    pub fn new(params: PlantParams) -> Result<Self> {
        params.validate()?;
        let n = params.vehicle.n_rotors;
        let lim = &params.limits;
        let tilt = if params.vehicle.tilt {
            lim.tilt_max
        } else {
            0.0
        };
        let tilt_rate = if params.vehicle.tilt {
            lim.tilt_rate_max
        } else {
            0.0
        };
        let mut lower = vec![-tilt; 2 * n];
        lower.extend(std::iter::repeat_n(lim.omega_min, n));
        let mut upper = vec![tilt; 2 * n];
        upper.extend(std::iter::repeat_n(lim.omega_max, n));
        let mut rate_max = vec![tilt_rate; 2 * n];
        rate_max.extend(std::iter::repeat_n(lim.omega_rate_max, n));
        let (big_m, m, l) = (
            params.vehicle.mass,
            params.payload.mass,
            params.payload.length,
        );
        let total = big_m + m;
        let coupling = Coupling {
            total,
            k: m * l / total,
            inv_schur: total / (m * big_m * l * l),
            inv_total: 1.0 / total,
            inv_vehicle: 1.0 / big_m,
            payload_drag: 0.5 * params.air_density * params.payload.drag_area,
        };
        let free_payload = (params.payload.cable == CableModel::Slack).then_some(ACT + 3 * n);
        Ok(Plant {
            coupling,
            free_payload,
            rotors: Rotors::new(&params.vehicle),
            inertia: Vector3::from(params.vehicle.inertia),
            lower,
            upper,
            rate_max,
            params,
        })
    }

    pub fn n_rotors(&self) -> usize {
        self.params.vehicle.n_rotors
    }

    /// Number of actuator states, 3n.
    pub fn n_actuators(&self) -> usize {
        3 * self.n_rotors()
    }

    /// Number of plant states: 17 + 3n, and 6 more for a cable that can go slack.
    pub fn n_states(&self) -> usize {
        ACT + self.n_actuators() + if self.free_payload.is_some() { 6 } else { 0 }
    }

    /// Whether the cable can go slack (the state then holds the free payload).
    pub fn cable_can_go_slack(&self) -> bool {
        self.free_payload.is_some()
    }

    pub fn inertia(&self) -> Vector3<f64> {
        self.inertia
    }

    pub fn actuator_bounds(&self, j: usize) -> (f64, f64) {
        (self.lower[j], self.upper[j])
    }

    pub fn actuator_rate_max(&self, j: usize) -> f64 {
        self.rate_max[j]
    }

    /// Total mass M + m [kg].
    pub fn total_mass(&self) -> f64 {
        self.params.vehicle.mass + self.params.payload.mass
    }

    /// Rotor speed at which n equal untilted rotors carry the total weight [rad/s].
    pub fn hover_speed(&self) -> f64 {
        self.params.hover_speed()
    }

    /// A state at rest at `position`, attitude `euler` (roll, pitch, yaw), swing angles
    /// `swing` with rates `swing_rate`, zero tilt and every rotor at the hover speed.
    pub fn hover_state(
        &self,
        position: [f64; 3],
        euler: [f64; 3],
        swing: [f64; 2],
        swing_rate: [f64; 2],
    ) -> Vec<f64> {
        let n = self.n_rotors();
        let mut x = vec![0.0; self.n_states()];
        x[POS..POS + 3].copy_from_slice(&position);
        x[QUAT..QUAT + 4].copy_from_slice(&quat_from_euler(euler[0], euler[1], euler[2]));
        x[SWING..SWING + 2].copy_from_slice(&swing);
        x[SWING_RATE..SWING_RATE + 2].copy_from_slice(&swing_rate);
        for w in &mut x[ACT + 2 * n..ACT + 3 * n] {
            *w = self.hover_speed();
        }
        self.sync(CableState::Taut, &mut x);
        x
    }

    /// The dynamics at state `x` under a disturbance: everything but the actuator rates,
    /// which do not enter the mechanics (the wrench is a function of the state).
    pub fn rates(&self, x: &[f64], dist: &Disturbance) -> Rates {
        self.rates_with_wrench(x, self.rotors.wrench(&x[ACT..]), dist)
    }

    /// The dynamics in cable state `cable` (the free flight of vehicle and payload while
    /// slack), with the rotor wrench from `memo`.
    #[inline(always)]
    pub fn rates_in(
        &self,
        cable: CableState,
        x: &[f64],
        dist: &Disturbance,
        memo: &mut WrenchMemo,
    ) -> Rates {
        match cable {
            CableState::Taut => self.rates_memo(x, dist, memo),
            CableState::Slack => {
                let wrench = memo.get(&self.rotors, &x[ACT..ACT + self.n_actuators()]);
                self.free_rates(x, wrench, dist)
            }
        }
    }

    /// As `rates`, taking the rotor wrench from `memo` when the actuators are unchanged.
    #[inline(always)]
    pub fn rates_memo(&self, x: &[f64], dist: &Disturbance, memo: &mut WrenchMemo) -> Rates {
        let wrench = memo.get(&self.rotors, &x[ACT..ACT + self.n_actuators()]);
        self.rates_with_wrench(x, wrench, dist)
    }

    /// As `rates`, with the rotor wrench at `x` already known. Inlined into each caller,
    /// so that the RK4 stages, which use neither, skip the payload acceleration and tension.
    #[inline(always)]
    fn rates_with_wrench(&self, x: &[f64], wrench: Wrench, dist: &Disturbance) -> Rates {
        // Two instances: without payload drag the dynamics are today's to the last bit and
        // instruction.
        if self.coupling.payload_drag > 0.0 {
            self.coupled_rates::<true>(x, wrench, dist)
        } else {
            self.coupled_rates::<false>(x, wrench, dist)
        }
    }

    #[inline(always)]
    fn coupled_rates<const PAYLOAD_DRAG: bool>(
        &self,
        x: &[f64],
        wrench: Wrench,
        dist: &Disturbance,
    ) -> Rates {
        let vehicle = &self.params.vehicle;
        let payload = &self.params.payload;
        let g = self.params.gravity;
        let (m, l) = (payload.mass, payload.length);
        let Coupling {
            total,
            k,
            inv_schur,
            inv_total,
            ..
        } = self.coupling;

        let rotation = rotation_from_quat(&x[QUAT..QUAT + 4]);
        let Wrench {
            force: force_body,
            torque: torque_body,
        } = wrench;
        let velocity = Vector3::new(x[VEL], x[VEL + 1], x[VEL + 2]);
        let omega = Vector3::new(x[RATE], x[RATE + 1], x[RATE + 2]);
        let theta_dot = [x[SWING_RATE], x[SWING_RATE + 1]];
        let cable = CableKinematics::new([x[SWING], x[SWING + 1]], theta_dot);

        // Lagrange's equations for q = (p, theta) (paper eq 11, derived afresh; docs/spec.md §3):
        //   (M+m) p'' + m l J theta'' = F - (M+m) g e3 - m l h
        //   m l J^T p'' + m l^2 J^T J theta'' = -c theta' - m l J^T (l h + g e3)
        // with J^T J = diag(cos^2 theta_y, 1). Eliminating p'' (Schur complement) leaves a
        // diagonal 2x2 system for theta''.
        let force = rotation * force_body - (velocity - dist.wind) * vehicle.drag + dist.force;
        let mut b1 = force - Vector3::new(0.0, 0.0, total * g) - cable.h * (m * l);
        let lhg = cable.h * l + Vector3::new(0.0, 0.0, g);
        let mut b2 = Vector2::new(
            -payload.damping * theta_dot[0] - m * l * cable.jx.dot(&lhg),
            -payload.damping * theta_dot[1] - m * l * cable.jy.dot(&lhg),
        );
        // The payload's drag F_L acts at p + l r: generalised forces F_L on p and
        // l J^T F_L on theta (virtual work).
        let mut payload_drag = Vector3::zeros();
        if PAYLOAD_DRAG {
            let v_load = velocity + (cable.jx * theta_dot[0] + cable.jy * theta_dot[1]) * l;
            payload_drag = quadratic_drag(self.coupling.payload_drag, v_load - dist.wind);
            b1 += payload_drag;
            b2 += Vector2::new(cable.jx.dot(&payload_drag), cable.jy.dot(&payload_drag)) * l;
        }
        let cy = cable.cos_y;
        let swing_accel = Vector2::new(
            (b2[0] - k * cable.jx.dot(&b1)) * inv_schur / (cy * cy),
            (b2[1] - k * cable.jy.dot(&b1)) * inv_schur,
        );
        let r_ddot = cable.jx * swing_accel[0] + cable.jy * swing_accel[1] + cable.h;
        let accel =
            (b1 - (cable.jx * swing_accel[0] + cable.jy * swing_accel[1]) * (m * l)) * inv_total;
        let payload_accel = accel + r_ddot * l;
        // The payload's Newton law m p_L'' = -m g e3 - T r + F_L (+ the hinge damping,
        // perpendicular to r).
        let mut tension = -m * cable.r.dot(&(payload_accel + Vector3::new(0.0, 0.0, g)));
        if PAYLOAD_DRAG {
            tension += cable.r.dot(&payload_drag);
        }

        // Euler's equation (paper eq 10): I w' = tau_b - w x I w + tau_dist.
        let i_omega = self.inertia.component_mul(&omega);
        let ang_accel =
            (torque_body - omega.cross(&i_omega) + dist.torque).component_div(&self.inertia);

        Rates {
            rotation,
            force_body,
            torque_body,
            accel,
            ang_accel,
            swing_accel,
            cable: cable.r,
            payload_accel,
            tension,
        }
    }

    /// The dynamics while the cable is slack: the vehicle flies alone (no cable force, no
    /// hinge moment), the payload ballistically under gravity and its drag.
    fn free_rates(&self, x: &[f64], wrench: Wrench, dist: &Disturbance) -> Rates {
        let g = self.params.gravity;
        let rotation = rotation_from_quat(&x[QUAT..QUAT + 4]);
        let velocity = Vector3::new(x[VEL], x[VEL + 1], x[VEL + 2]);
        let omega = Vector3::new(x[RATE], x[RATE + 1], x[RATE + 2]);
        let force = rotation * wrench.force - (velocity - dist.wind) * self.params.vehicle.drag
            + dist.force;
        let accel = force * self.coupling.inv_vehicle - Vector3::new(0.0, 0.0, g);
        let (p_load, v_load) = self.free_payload_state(x);
        let mut payload_accel = Vector3::new(0.0, 0.0, -g);
        if self.coupling.payload_drag > 0.0 {
            payload_accel += quadratic_drag(self.coupling.payload_drag, v_load - dist.wind)
                / self.params.payload.mass;
        }
        let i_omega = self.inertia.component_mul(&omega);
        let ang_accel =
            (wrench.torque - omega.cross(&i_omega) + dist.torque).component_div(&self.inertia);
        Rates {
            rotation,
            force_body: wrench.force,
            torque_body: wrench.torque,
            accel,
            ang_accel,
            swing_accel: Vector2::zeros(),
            cable: self.direction_to_payload(x, p_load),
            payload_accel,
            tension: 0.0,
        }
    }

    /// The unit vector from the vehicle to the free payload at `p_load` (the cable's
    /// direction r(theta) in the degenerate case of a payload at the vehicle).
    fn direction_to_payload(&self, x: &[f64], p_load: Vector3<f64>) -> Vector3<f64> {
        let rel = p_load - Vector3::new(x[POS], x[POS + 1], x[POS + 2]);
        let d = rel.norm();
        if d > 0.0 {
            rel / d
        } else {
            CableKinematics::new([x[SWING], x[SWING + 1]], [0.0, 0.0]).r
        }
    }

    /// The free payload's position and velocity slots (a plant whose cable can go slack).
    fn free_payload_state(&self, x: &[f64]) -> (Vector3<f64>, Vector3<f64>) {
        let i = self.free_payload.expect("a cable that can go slack");
        (
            Vector3::new(x[i], x[i + 1], x[i + 2]),
            Vector3::new(x[i + 3], x[i + 4], x[i + 5]),
        )
    }

    /// The parts of the derivative that depend on the cable state, for a plant whose cable
    /// can go slack, after `derivative_from_rates` has written the rest: while taut the
    /// free payload is not integrated (`sync` rewrites it after the step); while slack the
    /// swing angles are not (they are a chart of the direction, rewritten by `sync`) and
    /// the payload flies with the rates' acceleration.
    #[inline]
    pub fn cable_derivative(&self, cable: CableState, x: &[f64], rates: &Rates, dx: &mut [f64]) {
        let i = self.free_payload.expect("a cable that can go slack");
        match cable {
            CableState::Taut => dx[i..i + 6].fill(0.0),
            CableState::Slack => {
                dx[SWING..SWING + 4].fill(0.0);
                for k in 0..3 {
                    dx[i + k] = x[i + 3 + k];
                    dx[i + 3 + k] = rates.payload_accel[k];
                }
            }
        }
    }

    /// Makes the state's two descriptions of the payload agree after a step in cable state
    /// `cable` (a no-op for a rigid cable). While taut, the free payload's slots take the
    /// position p + l r(theta) and velocity v + l J theta'. While slack, the swing angles
    /// take the direction from the vehicle to the payload (theta_x continued from its
    /// previous value, not wrapped) and the swing rates that direction's rate of change.
    pub fn sync(&self, cable: CableState, x: &mut [f64]) {
        let Some(i) = self.free_payload else {
            return;
        };
        match cable {
            CableState::Taut => {
                let p_load = self.taut_payload_position(x);
                let v_load = self.taut_payload_velocity(x);
                x[i..i + 3].copy_from_slice(p_load.as_slice());
                x[i + 3..i + 6].copy_from_slice(v_load.as_slice());
            }
            CableState::Slack => {
                let (p_load, v_load) = self.free_payload_state(x);
                let p = Vector3::new(x[POS], x[POS + 1], x[POS + 2]);
                let v = Vector3::new(x[VEL], x[VEL + 1], x[VEL + 2]);
                let rel = p_load - p;
                let d = rel.norm();
                if d == 0.0 {
                    return;
                }
                let n = rel / d;
                // r(theta) = (-sin theta_y, sin theta_x cos theta_y, -cos theta_x cos theta_y).
                let theta_y = (-n[0]).clamp(-1.0, 1.0).asin();
                let principal = n[1].atan2(-n[2]);
                let previous = x[SWING];
                let theta_x = previous + wrap_to_pi(principal - previous);
                let c = CableKinematics::new([theta_x, theta_y], [0.0, 0.0]);
                // r' = J theta', J^T J = diag(cos^2 theta_y, 1), r' = (v_L - v)_perp / d.
                let rel_vel = v_load - v;
                x[SWING] = theta_x;
                x[SWING + 1] = theta_y;
                x[SWING_RATE] = c.jx.dot(&rel_vel) / (d * c.cos_y * c.cos_y);
                x[SWING_RATE + 1] = c.jy.dot(&rel_vel) / d;
            }
        }
    }

    /// The free payload's distance from the vehicle |p_L - p| [m].
    pub fn payload_distance(&self, x: &[f64]) -> f64 {
        let (p_load, _) = self.free_payload_state(x);
        (p_load - Vector3::new(x[POS], x[POS + 1], x[POS + 2])).norm()
    }

    /// The cable becomes taut again: an inelastic impulse along it (docs/model.md §4). The
    /// impulse J = mu v_r, mu = M m / (M + m), removes the separating speed v_r = n.(v_L - v)
    /// and conserves the linear momentum; the state then takes the taut description (the
    /// payload at distance l along n). Returns the kinetic energy lost, mu v_r^2 / 2 [J].
    pub fn retension(&self, x: &mut [f64]) -> f64 {
        let i = self.free_payload.expect("a cable that can go slack");
        let (p_load, v_load) = self.free_payload_state(x);
        let p = Vector3::new(x[POS], x[POS + 1], x[POS + 2]);
        let v = Vector3::new(x[VEL], x[VEL + 1], x[VEL + 2]);
        let n = self.direction_to_payload(x, p_load);
        let (big_m, m) = (self.params.vehicle.mass, self.params.payload.mass);
        let mu = big_m * m / (big_m + m);
        let separating = n.dot(&(v_load - v)).max(0.0);
        let impulse = mu * separating;
        let v_new = v + n * (impulse / big_m);
        let v_load_new = v_load - n * (impulse / m);
        x[VEL..VEL + 3].copy_from_slice(v_new.as_slice());
        x[i + 3..i + 6].copy_from_slice(v_load_new.as_slice());
        // The payload onto the sphere of radius l along n (a shift of |d - l|, within the
        // event location's tolerance), then the swing angles and rates from it.
        let on_sphere = p + n * self.params.payload.length;
        x[i..i + 3].copy_from_slice(on_sphere.as_slice());
        self.sync(CableState::Slack, x);
        self.sync(CableState::Taut, x);
        0.5 * mu * separating * separating
    }

    /// Rate of actuator j under the command `u`, stopped at its state limits.
    #[inline]
    pub fn actuator_rate(&self, j: usize, value: f64, u: f64) -> f64 {
        gated_rate(value, u, self.lower[j], self.upper[j])
    }

    /// Whether the held rates `u` keep every actuator off its limits over a step `dt` from
    /// the actuator state `act`: then no RK4 stage of that step needs the limit gate
    /// (`derivative_from_rates_ungated` gives the same derivative for less), and the step
    /// ends inside the limits (the projection needs no clamp).
    #[inline(always)]
    pub fn rates_stay_inside(&self, act: &[f64], u: &[f64], dt: f64) -> bool {
        let n_act = self.n_actuators();
        let (lower, upper) = (&self.lower[..n_act], &self.upper[..n_act]);
        // Every stage value lies between a and fl(a + dt u) (rounding is monotone), the
        // step's result within a + dt u (1 +- 1e-15): twice the reach covers both.
        act[..n_act]
            .iter()
            .zip(&u[..n_act])
            .zip(lower.iter().zip(upper))
            .fold(true, |inside, ((&a, &u), (&lo, &hi))| {
                let reach = a + 2.0 * dt * u;
                inside & (a < hi) & (a > lo) & (reach < hi) & (reach > lo)
            })
    }

    /// Writes the plant-state derivative into `dx[..n_states]` from precomputed `rates`.
    #[inline]
    pub fn derivative_from_rates(&self, x: &[f64], rates: &Rates, u: &[f64], dx: &mut [f64]) {
        self.write_derivative(x, rates, u, true, dx);
    }

    /// As `derivative_from_rates` without the actuator-limit gate: for stages of a step
    /// for which `rates_stay_inside` holds.
    #[inline]
    pub fn derivative_from_rates_ungated(
        &self,
        x: &[f64],
        rates: &Rates,
        u: &[f64],
        dx: &mut [f64],
    ) {
        self.write_derivative(x, rates, u, false, dx);
    }

    #[inline(always)]
    fn write_derivative(&self, x: &[f64], rates: &Rates, u: &[f64], gate: bool, dx: &mut [f64]) {
        let n_act = self.n_actuators();
        // Fixed-length views, so that the constant indices below need no bounds checks.
        let (dx, dx_act) = dx[..ACT + n_act].split_at_mut(ACT);
        let (x, x_act) = x[..ACT + n_act].split_at(ACT);
        for k in 0..3 {
            dx[POS + k] = x[VEL + k];
            dx[VEL + k] = rates.accel[k];
            dx[RATE + k] = rates.ang_accel[k];
        }
        // q' = q (x) (0, w) / 2.
        let (w, qx, qy, qz) = (x[QUAT], x[QUAT + 1], x[QUAT + 2], x[QUAT + 3]);
        let (ox, oy, oz) = (x[RATE], x[RATE + 1], x[RATE + 2]);
        dx[QUAT] = -0.5 * (qx * ox + qy * oy + qz * oz);
        dx[QUAT + 1] = 0.5 * (w * ox + qy * oz - qz * oy);
        dx[QUAT + 2] = 0.5 * (w * oy + qz * ox - qx * oz);
        dx[QUAT + 3] = 0.5 * (w * oz + qx * oy - qy * ox);
        dx[SWING] = x[SWING_RATE];
        dx[SWING + 1] = x[SWING_RATE + 1];
        dx[SWING_RATE] = rates.swing_accel[0];
        dx[SWING_RATE + 1] = rates.swing_accel[1];
        let u = &u[..n_act];
        if !gate {
            dx_act.copy_from_slice(u);
            return;
        }
        let (lower, upper) = (&self.lower[..n_act], &self.upper[..n_act]);
        for j in 0..n_act {
            dx_act[j] = gated_rate(x_act[j], u[j], lower[j], upper[j]);
        }
    }

    /// The full plant-state derivative at `x` under actuator rates `u`.
    pub fn derivative(&self, x: &[f64], u: &[f64], dist: &Disturbance, dx: &mut [f64]) -> Rates {
        let rates = self.rates(x, dist);
        self.derivative_from_rates(x, &rates, u, dx);
        rates
    }

    /// Keeps the state on its manifold after a step: unit quaternion, actuators in range.
    pub fn project(&self, x: &mut [f64]) {
        self.normalise_quaternion(x);
        let n_act = self.n_actuators();
        let act = &mut x[ACT..ACT + n_act];
        let (lower, upper) = (&self.lower[..n_act], &self.upper[..n_act]);
        for j in 0..n_act {
            // As `clamp` (a NaN stays NaN for the run-time check), without its assert.
            let v = act[j];
            act[j] = if v < lower[j] {
                lower[j]
            } else if v > upper[j] {
                upper[j]
            } else {
                v
            };
        }
    }

    /// The attitude part of `project`: for a step after which the actuators are known to
    /// be inside their limits (`rates_stay_inside`).
    pub fn normalise_quaternion(&self, x: &mut [f64]) {
        let q_norm = x[QUAT..QUAT + 4].iter().map(|v| v * v).sum::<f64>().sqrt();
        for q in &mut x[QUAT..QUAT + 4] {
            *q /= q_norm;
        }
    }

    /// Payload position [m]: p + l r(theta), or the free payload's slots (which `sync`
    /// keeps current in either cable state) for a cable that can go slack.
    pub fn payload_position(&self, x: &[f64]) -> Vector3<f64> {
        match self.free_payload {
            Some(_) => self.free_payload_state(x).0,
            None => self.taut_payload_position(x),
        }
    }

    /// Payload velocity [m/s]: v + l J theta', or the free payload's slots.
    pub fn payload_velocity(&self, x: &[f64]) -> Vector3<f64> {
        match self.free_payload {
            Some(_) => self.free_payload_state(x).1,
            None => self.taut_payload_velocity(x),
        }
    }

    fn taut_payload_position(&self, x: &[f64]) -> Vector3<f64> {
        let r = CableKinematics::new([x[SWING], x[SWING + 1]], [0.0, 0.0]).r;
        Vector3::new(x[POS], x[POS + 1], x[POS + 2]) + r * self.params.payload.length
    }

    fn taut_payload_velocity(&self, x: &[f64]) -> Vector3<f64> {
        let c = CableKinematics::new([x[SWING], x[SWING + 1]], [0.0, 0.0]);
        Vector3::new(x[VEL], x[VEL + 1], x[VEL + 2])
            + (c.jx * x[SWING_RATE] + c.jy * x[SWING_RATE + 1]) * self.params.payload.length
    }

    /// Total mechanical energy (kinetic + gravitational) of vehicle and payload [J].
    pub fn energy(&self, x: &[f64]) -> f64 {
        let (big_m, m, g) = (
            self.params.vehicle.mass,
            self.params.payload.mass,
            self.params.gravity,
        );
        let v = Vector3::new(x[VEL], x[VEL + 1], x[VEL + 2]);
        let omega = Vector3::new(x[RATE], x[RATE + 1], x[RATE + 2]);
        let v_load = self.payload_velocity(x);
        0.5 * big_m * v.norm_squared()
            + 0.5 * m * v_load.norm_squared()
            + 0.5 * omega.dot(&self.inertia.component_mul(&omega))
            + big_m * g * x[POS + 2]
            + m * g * self.payload_position(x)[2]
    }

    /// Power delivered by the rotor wrench: (R F_b) . v + tau_b . w [W].
    pub fn rotor_power(&self, x: &[f64]) -> f64 {
        let rotation = rotation_from_quat(&x[QUAT..QUAT + 4]);
        let Wrench { force, torque } = self.rotors.wrench(&x[ACT..ACT + self.n_actuators()]);
        let v = Vector3::new(x[VEL], x[VEL + 1], x[VEL + 2]);
        let omega = Vector3::new(x[RATE], x[RATE + 1], x[RATE + 2]);
        (rotation * force).dot(&v) + torque.dot(&omega)
    }
}

/// Quadratic drag -k |v_air| v_air on a body moving at `v_air` relative to the air
/// (k = rho C_d A / 2).
#[inline]
fn quadratic_drag(k: f64, v_air: Vector3<f64>) -> Vector3<f64> {
    v_air * (-k * v_air.norm())
}

/// `angle` moved by a whole number of turns into [-pi, pi].
fn wrap_to_pi(angle: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    angle - tau * (angle / tau).round()
}

/// The rate `u` of an actuator at `value`, zero where it would push past a state limit.
#[inline]
fn gated_rate(value: f64, u: f64, lower: f64, upper: f64) -> f64 {
    if (value >= upper && u > 0.0) || (value <= lower && u < 0.0) {
        0.0
    } else {
        u
    }
}

/// Labels of the 3n actuator values of a plant with `n` rotors: `alpha_1`..`alpha_n`,
/// `beta_1`..`beta_n`, `omega_1`..`omega_n`.
pub fn actuator_labels(n: usize) -> Vec<String> {
    ["alpha", "beta", "omega"]
        .iter()
        .flat_map(|kind| (1..=n).map(move |i| format!("{kind}_{i}")))
        .collect()
}

/// Human-readable name of state component `i` of a plant with `n` rotors.
pub fn state_name(i: usize, n: usize) -> String {
    const FIXED: [&str; ACT] = [
        "position.x",
        "position.y",
        "position.z",
        "velocity.x",
        "velocity.y",
        "velocity.z",
        "quaternion.w",
        "quaternion.x",
        "quaternion.y",
        "quaternion.z",
        "body_rate.x",
        "body_rate.y",
        "body_rate.z",
        "theta_x",
        "theta_y",
        "theta_x_rate",
        "theta_y_rate",
    ];
    if i < ACT {
        FIXED[i].to_string()
    } else if i < ACT + 3 * n {
        let j = i - ACT;
        let kind = ["alpha", "beta", "rotor_speed"][j / n];
        format!("{kind}[{}]", j % n)
    } else {
        format!("controller_state[{}]", i - ACT - 3 * n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrench_memo_returns_the_wrench_of_the_actuators_it_is_given() {
        let plant = Plant::new(PlantParams::default()).unwrap();
        let n = plant.n_actuators();
        let mut act: Vec<f64> = (0..n).map(|j| 0.01 * j as f64 + 0.02).collect();
        for w in &mut act[2 * plant.n_rotors()..] {
            *w = 3000.0 + *w * 1e4;
        }
        for keep in [false, true] {
            let mut memo = if keep {
                WrenchMemo::keeping_trig(n)
            } else {
                WrenchMemo::new(n)
            };
            // The sines and cosines the memo keeps are those at its latest state.
            let trig_is_current = |memo: &WrenchMemo, act: &[f64]| {
                let mut trig = vec![TiltTrig::default(); plant.n_rotors()];
                plant.rotors.wrench_keeping_trig(act, &mut trig);
                memo.tilt_trig() == keep.then_some(&trig[..])
            };
            for j in 0..n {
                assert_eq!(memo.get(&plant.rotors, &act), plant.rotors.wrench(&act));
                assert_eq!(memo.get(&plant.rotors, &act), plant.rotors.wrench(&act));
                assert!(trig_is_current(&memo, &act), "actuator {j}");
                // A small change of one actuator is seen.
                let before = memo.get(&plant.rotors, &act);
                act[j] *= 1.0 + 1e-9;
                let fresh = plant.rotors.wrench(&act);
                assert_ne!(fresh, before, "actuator {j}");
                assert_eq!(memo.get(&plant.rotors, &act), fresh);
                assert!(trig_is_current(&memo, &act), "actuator {j}");
            }
        }
    }

    #[test]
    fn the_limit_gate_is_skipped_only_when_no_stage_can_reach_a_limit() {
        let plant = Plant::new(PlantParams::default()).unwrap();
        let (n, n_act) = (plant.n_rotors(), plant.n_actuators());
        let dt = 1e-3;
        let rates = plant.rates(
            &plant.hover_state([0.0; 3], [0.0; 3], [0.0; 2], [0.0; 2]),
            &Disturbance::default(),
        );
        let mut dx_gated = vec![0.0; plant.n_states()];
        let mut dx_ungated = dx_gated.clone();
        let (mut inside, mut outside) = (0, 0);
        for case in 0..2000 {
            let mut x = plant.hover_state([0.0; 3], [0.0; 3], [0.0; 2], [0.0; 2]);
            let mut u = vec![0.0; n_act];
            for j in 0..n_act {
                let (lo, hi) = plant.actuator_bounds(j);
                let r = plant.actuator_rate_max(j);
                // Deterministic spread of states, many within a step's reach of a limit.
                let phase = ((case * n_act + j) as f64 * 0.618_033_988_75).fract();
                let near = if phase < 0.5 { lo } else { hi };
                x[ACT + j] = if case % 3 == 0 {
                    lo + (hi - lo) * phase
                } else {
                    near - (near - 0.5 * (lo + hi)).signum() * r * dt * phase * 2.0
                };
                u[j] = r * (2.0 * ((case + 7 * j) as f64 * 0.414_213_562_37).fract() - 1.0);
            }
            if plant.rates_stay_inside(&x[ACT..], &u, dt) {
                inside += 1;
                // Every RK4 stage of the step: the derivative needs no gate.
                for s in [0.0, 0.5, 1.0] {
                    let mut stage = x.clone();
                    for j in 0..n_act {
                        stage[ACT + j] += s * dt * u[j];
                    }
                    plant.derivative_from_rates(&stage, &rates, &u, &mut dx_gated);
                    plant.derivative_from_rates_ungated(&stage, &rates, &u, &mut dx_ungated);
                    assert_eq!(dx_gated, dx_ungated, "case {case}, stage {s}");
                }
                // The RK4 combination of four equal slopes ends inside: no clamp needed.
                let mut end = x.clone();
                for j in 0..n_act {
                    end[ACT + j] += dt / 6.0 * (u[j] + 2.0 * (u[j] + u[j]) + u[j]);
                }
                let mut projected = end.clone();
                plant.project(&mut projected);
                assert_eq!(projected[ACT..], end[ACT..], "case {case}");
            } else {
                outside += 1;
            }
        }
        assert!(
            inside > 100 && outside > 100,
            "inside {inside}, outside {outside} (n = {n})"
        );
        // At a limit and pushing outward: never skipped.
        let mut x = plant.hover_state([0.0; 3], [0.0; 3], [0.0; 2], [0.0; 2]);
        x[ACT] = plant.actuator_bounds(0).1;
        let mut u = vec![0.0; n_act];
        u[0] = 1e-9;
        assert!(!plant.rates_stay_inside(&x[ACT..], &u, dt));
    }
}
