"""A plain numpy/Python implementation of slung's closed loop, for tests and benchmarks only.

This file is a *reference*: it is never imported by the ``slung`` package, and the physics
of the project lives in the Rust core (``crates/slung-core``). It exists for two reasons:

* ``tests/test_numpy_baseline.py`` checks that an independent, readable implementation
  of the same equations agrees with the Rust core to ~1e-8 on short runs;
* ``benches/side_by_side.py`` uses it as the baseline a user would otherwise write, to
  measure how much faster the Rust core is.

It is written the way a user would write it with numpy: one function per concept, small
arrays, no vectorisation across time steps and no micro-optimisation. It mirrors the Rust
sources closely (``plant.rs``, ``rotors.rs``, ``math.rs``, ``rk4.rs``, ``sim.rs``,
``control/{chain,mssc,allocation}.rs``) and supports the robust FT-MSSC with waypoint
references and piecewise-constant disturbance schedules (no adaptive law, no open loop).

Usage (``benches`` is not a package: load this file by path, and register it in
``sys.modules`` before executing it, as ``dataclasses`` looks its module up)::

    spec = importlib.util.spec_from_file_location("numpy_baseline", "benches/numpy_baseline.py")
    nb = importlib.util.module_from_spec(spec)
    sys.modules["numpy_baseline"] = nb
    spec.loader.exec_module(nb)
    config = slung.sim.run_config(plant, slung.Controller(), reference=..., initial=..., ...)
    out = nb.simulate_baseline(config)  # dict of numpy arrays, shaped like _core.simulate's
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

# State layout (plant.rs): p(3) v(3) q(4, w x y z) omega(3) theta(2) theta_dot(2) a(3n).
POS, VEL, QUAT, RATE, SWING, SWING_RATE, ACT = 0, 3, 6, 10, 13, 15, 17
E3 = np.array([0.0, 0.0, 1.0])


# ----------------------------------------------------------------------------- math helpers


def sig(z: np.ndarray, a: float) -> np.ndarray:
    """``sign(z) |z|^a`` elementwise (a > 0, so sig(0) = 0)."""
    return np.sign(z) * np.abs(z) ** a


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product of 3-vectors (or of rows of (k, 3) arrays)."""
    return np.stack(
        [
            a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
            a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
            a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0],
        ],
        axis=-1,
    )


def quat_from_euler(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of ZYX Euler angles, R = Rz(yaw) Ry(pitch) Rx(roll)."""
    sr, cr = math.sin(0.5 * roll), math.cos(0.5 * roll)
    sp, cp = math.sin(0.5 * pitch), math.cos(0.5 * pitch)
    sy, cy = math.sin(0.5 * yaw), math.cos(0.5 * yaw)
    return np.array(
        [
            cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
        ]
    )


def rotation_from_quat(q: np.ndarray) -> np.ndarray:
    """Rotation matrix of a (not necessarily unit) quaternion (w, x, y, z)."""
    w, x, y, z = q
    s = 2.0 / (w * w + x * x + y * y + z * z)
    xx, yy, zz = x * x * s, y * y * s, z * z * s
    xy, xz, yz = x * y * s, x * z * s, y * z * s
    wx, wy, wz = w * x * s, w * y * s, w * z * s
    return np.array(
        [
            [1.0 - yy - zz, xy - wz, xz + wy],
            [xy + wz, 1.0 - xx - zz, yz - wx],
            [xz - wy, yz + wx, 1.0 - xx - yy],
        ]
    )


def euler_from_rotation(r: np.ndarray) -> np.ndarray:
    """ZYX Euler angles (roll, pitch, yaw) of a rotation matrix."""
    return np.array(
        [
            math.atan2(r[2, 1], r[2, 2]),
            math.asin(min(max(-r[2, 0], -1.0), 1.0)),
            math.atan2(r[1, 0], r[0, 0]),
        ]
    )


def log_so3(r: np.ndarray) -> np.ndarray:
    """Rotation vector log(R) (axis times angle, angle in [0, pi])."""
    cos_angle = min(max((np.trace(r) - 1.0) * 0.5, -1.0), 1.0)
    angle = math.acos(cos_angle)
    skew = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    if angle < 1e-6:
        return skew * (0.5 * (1.0 + angle * angle / 6.0))
    if math.pi - angle > 1e-6:
        return skew * (0.5 * angle / math.sin(angle))
    b = 0.5 * (r + r.T) - np.eye(3) * cos_angle
    axis = b[:, int(np.argmax(np.diag(b)))]
    axis = axis / np.linalg.norm(axis)
    if axis @ skew < 0.0:
        axis = -axis
    return axis * angle


def schedule_at(times: list[float], values: list[list[float]], t: float) -> np.ndarray | None:
    """The row of a piecewise-constant schedule in force at t (None before the first time)."""
    i = int(np.searchsorted(times, t, side="right"))
    return None if i == 0 else np.asarray(values[i - 1], dtype=float)


# ----------------------------------------------------------------------------- the plant


@dataclass
class Plant:
    """Parameters of the vehicle, rotors, payload and actuator limits (docs/spec.md §2-3)."""

    n: int
    mass: float
    payload_mass: float
    length: float
    damping: float
    drag: float
    gravity: float
    inertia: np.ndarray  # (3,)
    k_f: float
    k_c: float
    azimuth_cos: np.ndarray  # (n,)
    azimuth_sin: np.ndarray  # (n,)
    hub: np.ndarray  # (n, 3) rotor positions O_i in the body frame
    spin: np.ndarray  # (n,) +1, -1, ...
    lower: np.ndarray  # (3n,) actuator state bounds
    upper: np.ndarray
    rate_max: np.ndarray  # (3n,) largest |actuator rate|

    @property
    def total_mass(self) -> float:
        return self.mass + self.payload_mass

    @property
    def hover_speed(self) -> float:
        return math.sqrt(self.total_mass * self.gravity / (self.n * self.k_f))


def make_plant(p: dict[str, Any]) -> Plant:
    """The plant of a config's ``plant`` dict."""
    v, load, lim = p["vehicle"], p["payload"], p["limits"]
    n = int(v["n_rotors"])
    azimuth = 2.0 * np.pi * np.arange(n) / n
    c, s = np.cos(azimuth), np.sin(azimuth)
    tilt = lim["tilt_max"] if v["tilt"] else 0.0
    tilt_rate = lim["tilt_rate_max"] if v["tilt"] else 0.0
    return Plant(
        n=n,
        mass=v["mass"],
        payload_mass=load["mass"],
        length=load["length"],
        damping=load["damping"],
        drag=v["drag"],
        gravity=p["gravity"],
        inertia=np.array(v["inertia"], dtype=float),
        k_f=v["k_f"],
        k_c=v["k_c"],
        azimuth_cos=c,
        azimuth_sin=s,
        hub=np.column_stack([v["arm_length"] * c, v["arm_length"] * s, np.zeros(n)]),
        spin=np.where(np.arange(n) % 2 == 0, 1.0, -1.0),
        lower=np.concatenate([np.full(2 * n, -tilt), np.full(n, lim["omega_min"])]),
        upper=np.concatenate([np.full(2 * n, tilt), np.full(n, lim["omega_max"])]),
        rate_max=np.concatenate([np.full(2 * n, tilt_rate), np.full(n, lim["omega_rate_max"])]),
    )


def to_body(plant: Plant, v: np.ndarray) -> np.ndarray:
    """Rz(azimuth_i) applied to row i of an (n, 3) array of rotor-frame vectors."""
    c, s = plant.azimuth_cos, plant.azimuth_sin
    return np.column_stack([c * v[:, 0] - s * v[:, 1], s * v[:, 0] + c * v[:, 1], v[:, 2]])


def rotor_axes(plant: Plant, alpha: np.ndarray, beta: np.ndarray) -> np.ndarray:
    """Thrust axes R_i e3 = Rz(azimuth_i) Rx(alpha_i) Ry(beta_i) e3, (n, 3), body frame."""
    sa, ca, sb, cb = np.sin(alpha), np.cos(alpha), np.sin(beta), np.cos(beta)
    return to_body(plant, np.column_stack([sb, -sa * cb, ca * cb]))


def unit_wrench(plant: Plant, axes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-rotor force and torque per unit omega^2 along the given axes, each (n, 3)."""
    force = axes * plant.k_f
    torque = cross(plant.hub, force) - axes * (plant.spin * plant.k_c)[:, None]
    return force, torque


def rotor_wrench(plant: Plant, act: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Body force F_b [N] and torque tau_b [N m] of the actuator state (alpha, beta, omega)."""
    n = plant.n
    force, torque = unit_wrench(plant, rotor_axes(plant, act[:n], act[n : 2 * n]))
    w2 = act[2 * n :] ** 2
    return w2 @ force, w2 @ torque


def wrench_jacobian(plant: Plant, act: np.ndarray) -> np.ndarray:
    """The 6 x 3n Jacobian d(F_b, tau_b)/d(alpha, beta, omega)."""
    n = plant.n
    alpha, beta, omega = act[:n], act[n : 2 * n], act[2 * n :]
    sa, ca, sb, cb = np.sin(alpha), np.cos(alpha), np.sin(beta), np.cos(beta)
    zero = np.zeros(n)
    directions = [
        (to_body(plant, np.column_stack([zero, -ca * cb, -sa * cb])), omega**2),  # d/d alpha
        (to_body(plant, np.column_stack([cb, sa * sb, -ca * sb])), omega**2),  # d/d beta
        (to_body(plant, np.column_stack([sb, -sa * cb, ca * cb])), 2.0 * omega),  # d/d omega
    ]
    jac = np.zeros((6, 3 * n))
    for block, (axes, scale) in enumerate(directions):
        force, torque = unit_wrench(plant, axes)
        jac[:3, block * n : (block + 1) * n] = (force * scale[:, None]).T
        jac[3:, block * n : (block + 1) * n] = (torque * scale[:, None]).T
    return jac


def cable_kinematics(theta: np.ndarray, theta_dot: np.ndarray):
    """Cable direction r(theta) = Rx(theta_x) Ry(theta_y) (-e3), its Jacobian columns and
    h = sum_jk d2r/dtheta_j dtheta_k thetadot_j thetadot_k (so r'' = J theta'' + h)."""
    sx, cx = math.sin(theta[0]), math.cos(theta[0])
    sy, cy = math.sin(theta[1]), math.cos(theta[1])
    wx, wy = theta_dot
    r = np.array([-sy, sx * cy, -cx * cy])
    jx = np.array([0.0, cx * cy, sx * cy])
    jy = np.array([-cy, -sx * sy, cx * sy])
    dxx = np.array([0.0, -sx * cy, cx * cy])
    dxy = np.array([0.0, -cx * sy, -sx * sy])
    dyy = np.array([sy, -sx * cy, cx * cy])
    h = dxx * (wx * wx) + dxy * (2.0 * wx * wy) + dyy * (wy * wy)
    return r, jx, jy, h


@dataclass
class Rates:
    """What the dynamics compute at one state (plant.rs ``Rates``)."""

    rotation: np.ndarray
    force_body: np.ndarray
    torque_body: np.ndarray
    accel: np.ndarray
    ang_accel: np.ndarray
    swing_accel: np.ndarray
    cable: np.ndarray
    tension: float


def plant_rates(plant: Plant, x: np.ndarray, f_dist: np.ndarray, t_dist: np.ndarray) -> Rates:
    """Accelerations at state x: Lagrange's equations for q = (p, theta) solved by the
    Schur complement (a diagonal 2x2 system for theta''), and Euler's equation."""
    big_m, m, ell, g = plant.mass, plant.payload_mass, plant.length, plant.gravity
    total = big_m + m
    rotation = rotation_from_quat(x[QUAT : QUAT + 4])
    force_body, torque_body = rotor_wrench(plant, x[ACT:])
    velocity, omega = x[VEL : VEL + 3], x[RATE : RATE + 3]
    theta_dot = x[SWING_RATE : SWING_RATE + 2]
    r, jx, jy, h = cable_kinematics(x[SWING : SWING + 2], theta_dot)

    force = rotation @ force_body - velocity * plant.drag + f_dist
    b1 = force - E3 * (total * g) - h * (m * ell)
    lhg = h * ell + E3 * g
    b2 = -plant.damping * theta_dot - m * ell * np.array([jx @ lhg, jy @ lhg])
    k = m * ell / total
    schur = m * big_m * ell * ell / total
    cy = math.cos(x[SWING + 1])
    swing_accel = np.array(
        [(b2[0] - k * (jx @ b1)) / (schur * cy * cy), (b2[1] - k * (jy @ b1)) / schur]
    )
    j_theta = jx * swing_accel[0] + jy * swing_accel[1]
    accel = (b1 - j_theta * (m * ell)) / total
    payload_accel = accel + (j_theta + h) * ell
    tension = -m * (r @ (payload_accel + E3 * g))

    ang_accel = (torque_body - cross(omega, plant.inertia * omega) + t_dist) / plant.inertia
    return Rates(rotation, force_body, torque_body, accel, ang_accel, swing_accel, r, tension)


def actuator_rates(plant: Plant, act: np.ndarray, u: np.ndarray) -> np.ndarray:
    """The commanded actuator rates, stopped where an actuator sits at a limit."""
    stopped = ((act >= plant.upper) & (u > 0.0)) | ((act <= plant.lower) & (u < 0.0))
    return np.where(stopped, 0.0, u)


def quaternion_rate(q: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """q' = q (x) (0, omega) / 2."""
    w, qx, qy, qz = q
    ox, oy, oz = omega
    return 0.5 * np.array(
        [
            -(qx * ox + qy * oy + qz * oz),
            w * ox + qy * oz - qz * oy,
            w * oy + qz * ox - qx * oz,
            w * oz + qx * oy - qy * ox,
        ]
    )


def plant_derivative(plant: Plant, x: np.ndarray, rates: Rates, u: np.ndarray) -> np.ndarray:
    """The state derivative from precomputed rates, under actuator rates u."""
    return np.concatenate(
        [
            x[VEL : VEL + 3],
            rates.accel,
            quaternion_rate(x[QUAT : QUAT + 4], x[RATE : RATE + 3]),
            rates.ang_accel,
            x[SWING_RATE : SWING_RATE + 2],
            rates.swing_accel,
            actuator_rates(plant, x[ACT:], u),
        ]
    )


def project(plant: Plant, x: np.ndarray) -> np.ndarray:
    """Unit quaternion and actuators inside their bounds, after a step."""
    x = x.copy()
    x[QUAT : QUAT + 4] /= np.linalg.norm(x[QUAT : QUAT + 4])
    x[ACT:] = np.clip(x[ACT:], plant.lower, plant.upper)
    return x


def initial_state(plant: Plant, init: dict[str, Any]) -> np.ndarray:
    """The state of a config's ``initial`` dict (actuators at hover trim unless given)."""
    n = plant.n
    x = np.zeros(ACT + 3 * n)
    x[POS : POS + 3] = init["position"]
    x[VEL : VEL + 3] = init["velocity"]
    x[QUAT : QUAT + 4] = quat_from_euler(*init["euler"])
    x[RATE : RATE + 3] = init["body_rate"]
    x[SWING : SWING + 2] = init["swing"]
    x[SWING_RATE : SWING_RATE + 2] = init["swing_rate"]
    if init.get("actuators") is None:
        x[ACT + 2 * n :] = plant.hover_speed
    else:
        x[ACT:] = init["actuators"]
    return x


def payload_position(plant: Plant, x: np.ndarray) -> np.ndarray:
    r, _, _, _ = cable_kinematics(x[SWING : SWING + 2], np.zeros(2))
    return x[POS : POS + 3] + r * plant.length


# ----------------------------------------------------------------------------- integration


def rk4_step(f, t: float, dt: float, x: np.ndarray, k1: np.ndarray) -> np.ndarray:
    """One classical RK4 step from (t, x); k1 = f(t, x) is given by the caller."""
    k2 = f(t + 0.5 * dt, x + 0.5 * dt * k1)
    k3 = f(t + 0.5 * dt, x + 0.5 * dt * k2)
    k4 = f(t + dt, x + dt * k3)
    return x + dt / 6.0 * (k1 + 2.0 * (k2 + k3) + k4)


# ----------------------------------------------------------------------------- the controller


@dataclass
class Controller:
    """The robust FT-MSSC's settings (docs/spec.md §5), per channel where they differ."""

    q: np.ndarray  # (3,) Q_1..3
    gamma: float
    k: np.ndarray  # (3,)
    nu: np.ndarray  # (3,)
    switching_gain: float
    boundary_layer: float
    z2d_max: np.ndarray  # (6,): v_max on translation, none on rotation
    z3d_max: np.ndarray  # (6,)
    swing_gain: float
    null_space_gain: float
    mass_model: str
    ref_times: list[float]
    ref_positions: np.ndarray  # (k, 3)
    ref_rotations: list[np.ndarray]


def make_controller(c: dict[str, Any], ref: dict[str, Any]) -> Controller:
    """The controller of a config's ``controller`` and ``reference`` blocks (robust FT-MSSC
    tracking waypoints only)."""
    if c.get("kind") != "mssc" or ref.get("kind", "waypoints") != "waypoints":
        raise ValueError("the numpy baseline implements the FT-MSSC tracking waypoints")
    if c.get("adaptive") is not None:
        raise ValueError("the numpy baseline implements the robust FT-MSSC only")
    attitudes = ref.get("attitudes") or [[0.0, 0.0, 0.0]] * len(ref["times"])
    if min((1.0 + q) * c["gamma"] - 1.0 for q in c["q"]) <= 0.0:
        raise ValueError("the numpy baseline needs (1 + Q_i) gamma > 1 (positive sig powers)")
    inf = math.inf
    return Controller(
        q=np.array(c["q"], dtype=float),
        gamma=c["gamma"],
        k=np.array(c["k"], dtype=float),
        nu=np.array(c["nu"], dtype=float),
        switching_gain=c["switching_gain"],
        boundary_layer=c["boundary_layer"],
        z2d_max=np.array([c["v_max"]] * 3 + [inf] * 3),
        z3d_max=np.array([c["a_max"]] * 3 + [inf] * 3),
        swing_gain=c["swing_gain"],
        null_space_gain=c["null_space_gain"],
        mass_model=c["mass_model"],
        ref_times=list(ref["times"]),
        ref_positions=np.array(ref["positions"], dtype=float),
        ref_rotations=[rotation_from_quat(quat_from_euler(*a)) for a in attitudes],
    )


def reference_at(ctrl: Controller, t: float) -> tuple[np.ndarray, np.ndarray]:
    """Reference position and attitude in force at t (the first one also before its time)."""
    i = max(int(np.searchsorted(ctrl.ref_times, t, side="right")), 1) - 1
    return ctrl.ref_positions[i], ctrl.ref_rotations[i]


def channel_errors(
    ctrl: Controller, plant: Plant, t: float, x: np.ndarray, rates: Rates
) -> np.ndarray:
    """Errors (z1, z2, z3) of the six channels x, y, z, roll, pitch, yaw, as a (6, 3) array."""
    p_ref, r_ref = reference_at(ctrl, t)
    attitude_error = log_so3(r_ref.T @ rates.rotation)
    translation = np.column_stack([x[POS : POS + 3] - p_ref, x[VEL : VEL + 3], rates.accel])
    rotation = np.column_stack([attitude_error, x[RATE : RATE + 3], rates.ang_accel])
    return np.vstack([translation, rotation])


def swing_feedback(ctrl: Controller, plant: Plant, rates: Rates) -> np.ndarray:
    """Velocity-level offset k_s l r_xy(theta) on x and y: move toward the payload."""
    offset = np.zeros(6)
    offset[:2] = (rates.cable * (ctrl.swing_gain * plant.length))[:2]
    return offset


def sliding_chains(ctrl: Controller, z: np.ndarray, z2d_offset: np.ndarray):
    """The third-order sliding-surface chain of every channel (chain.rs), vectorised over
    the six channels. Returns (s (6, 3), z2d, z3d, w)."""
    q1, q2, q3 = ctrl.q
    g, k, nu = ctrl.gamma, ctrl.k, ctrl.nu
    s1 = sig(z[:, 0], 1.0 / q1)
    z2d = -k[0] * sig(s1, q1) - nu[0] * sig(s1, (1.0 + q1) * g - 1.0) + z2d_offset
    z2d = np.clip(z2d, -ctrl.z2d_max, ctrl.z2d_max)
    s2 = sig(z[:, 1], 1.0 / q2) - sig(z2d, 1.0 / q2)
    z3d = -k[1] * sig(s2, q2) - nu[1] * sig(s2, (1.0 + q2) * g - 1.0)
    z3d = np.clip(z3d, -ctrl.z3d_max, ctrl.z3d_max)
    s3 = sig(z[:, 2], 1.0 / q3) - sig(z3d, 1.0 / q3)
    if ctrl.switching_gain > 0.0:
        switching = ctrl.switching_gain * np.clip(s3 / ctrl.boundary_layer, -1.0, 1.0)
    else:
        switching = np.zeros(6)
    w = -k[2] * sig(s3, q3) - nu[2] * sig(s3, (1.0 + q3) * g - 1.0) - switching
    return np.column_stack([s1, s2, s3]), z2d, z3d, w


def inverse_mass(ctrl: Controller, plant: Plant, cable: np.ndarray) -> np.ndarray:
    """M_nom^-1: vehicle, total, or cable-aware (I - r r^T)/M + r r^T/(M + m)."""
    if ctrl.mass_model == "vehicle":
        return np.eye(3) / plant.mass
    if ctrl.mass_model == "total":
        return np.eye(3) / plant.total_mass
    rr = np.outer(cable, cable)
    return (np.eye(3) - rr) / plant.mass + rr / plant.total_mass


def drift_and_input_matrix(
    ctrl: Controller, plant: Plant, x: np.ndarray, rates: Rates
) -> tuple[np.ndarray, np.ndarray]:
    """f and B of z3' = f + B U: translation f = M^-1 R (w x F_b), B = M^-1 R dF_b/da;
    rotation f = -I^-1 (w' x I w + w x I w'), B = I^-1 dtau_b/da."""
    omega, inertia = x[RATE : RATE + 3], plant.inertia
    jac = wrench_jacobian(plant, x[ACT:])
    inv_m = inverse_mass(ctrl, plant, rates.cable)
    drift_t = inv_m @ (rates.rotation @ cross(omega, rates.force_body))
    drift_r = (
        -(cross(rates.ang_accel, inertia * omega) + cross(omega, inertia * rates.ang_accel))
        / inertia
    )
    b = np.vstack([(inv_m @ rates.rotation) @ jac[:3], jac[3:] / inertia[:, None]])
    return np.concatenate([drift_t, drift_r]), b


def rate_box(plant: Plant, act: np.ndarray, hold: float) -> tuple[np.ndarray, np.ndarray]:
    """Rate limits, tightened so a rate held for one control period stays inside the
    actuator's state limits."""
    lower = np.maximum(-plant.rate_max, np.minimum((plant.lower - act) / hold, 0.0))
    upper = np.minimum(plant.rate_max, np.maximum((plant.upper - act) / hold, 0.0))
    return lower, upper


def largest_step(
    base: np.ndarray, direction: np.ndarray, lower: np.ndarray, upper: np.ndarray
) -> float:
    """The largest c in [0, 1] with lower <= base + c direction <= upper."""
    c = 1.0
    for j in range(len(base)):
        if direction[j] > 0.0:
            c = min(c, (upper[j] - base[j]) / direction[j])
        elif direction[j] < 0.0:
            c = min(c, (lower[j] - base[j]) / direction[j])
    return min(max(c, 0.0), 1.0)


def weighted_directions(b, weight, rhs, ridge=0.0):
    """W B^T (B W B^T + ridge max(diag) I)^-1 rhs, or None when that is singular: a
    Cholesky pivot below 1e-10 of its diagonal entry (as allocation.rs judges it)."""
    wbt = weight[:, None] * b.T
    gram = b @ wbt
    gram = gram + ridge * np.diag(gram).max() * np.eye(6)
    try:
        factor = np.linalg.cholesky(gram)
    except np.linalg.LinAlgError:
        return None
    if np.any(np.diag(factor) ** 2 <= 1e-10 * np.diag(gram)):
        return None
    return wbt @ np.linalg.solve(factor.T, np.linalg.solve(factor, rhs))


def allocate(b, demand, pull, weight, lower, upper):
    """Weighted minimum-norm U = W B^T (B W B^T)^-1 demand plus the null-space pull
    N pull, N = I - W B^T (B W B^T)^-1 B, with zero weight for the actuators at a state
    limit (a box at least 99 % one-sided). Inside the rate box the rotational demand is
    served first, then the translational, then the pull, each scaled along its own
    direction. Returns (u, requested, saturated, scale)."""
    rot = np.concatenate([np.zeros(3), demand[3:]])
    trans = np.concatenate([demand[:3], np.zeros(3)])
    rhs = np.column_stack([rot, trans, b @ pull])
    tolerance = 0.01 * (upper - lower)
    at_limit = (upper <= tolerance) | (lower >= -tolerance)
    free = np.where(at_limit, 0.0, weight)
    solved = weighted_directions(b, free, rhs)
    if solved is None:
        # The free actuators do not span the six axes: serve the part of the demand they
        # can reach (a slightly regularised solve, as allocation.rs).
        solved = weighted_directions(b, free, rhs, ridge=1e-9)
    if solved is None:
        solved = np.zeros((len(pull), 3))
    u_rot, u_trans = solved[:, 0], solved[:, 1]
    u_pull = pull - solved[:, 2]
    requested = u_rot + u_trans + u_pull
    saturated = (requested < lower) | (requested > upper) | at_limit
    u = np.zeros_like(pull)
    scale = np.zeros(3)
    for i, direction in enumerate([u_rot, u_trans, u_pull]):
        scale[i] = largest_step(u, direction, lower, upper)
        u = u + scale[i] * direction
    return u, requested, saturated, scale


def control_sample(
    ctrl: Controller, plant: Plant, t: float, x: np.ndarray, rates: Rates, hold: float
) -> dict[str, np.ndarray]:
    """One control sample: chains, feed-forward, input matrix and prioritised allocation."""
    z = channel_errors(ctrl, plant, t, x, rates)
    s, z2d, z3d, w = sliding_chains(ctrl, z, swing_feedback(ctrl, plant, rates))
    drift, b = drift_and_input_matrix(ctrl, plant, x, rates)
    act = x[ACT:]
    preferred = np.concatenate([np.zeros(2 * plant.n), np.full(plant.n, plant.hover_speed)])
    pull = -ctrl.null_space_gain * (act - preferred)
    lower, upper = rate_box(plant, act, hold)
    u, requested, saturated, scale = allocate(b, w - drift, pull, plant.rate_max**2, lower, upper)
    return {
        "u": u,
        "saturated": saturated,
        "reference": reference_at(ctrl, t)[0],
        "sliding": s,
        "z2d": z2d,
        "z3d": z3d,
        "w": w,
        "u_requested": requested,
        "allocation_scale": scale,
    }


# ----------------------------------------------------------------------------- the run


def disturbance_at(dist: dict[str, Any], t: float) -> tuple[np.ndarray, np.ndarray]:
    """Force (world) [N] and torque (body) [N m] on the vehicle at t."""
    out = []
    for name in ("force", "torque"):
        s = dist.get(name) or {"times": [], "values": []}
        row = schedule_at(s["times"], s["values"], t)
        out.append(np.zeros(3) if row is None else row)
    return out[0], out[1]


def failure_of(settings: dict[str, Any], x: np.ndarray) -> str | None:
    """What makes the state a diverged run (sim.rs ``check``), or None."""
    if not np.all(np.isfinite(x)):
        return "non-finite state"
    if np.any(np.abs(x[POS : POS + 3]) > settings["max_position"]):
        return "position beyond max_position"
    if np.any(np.abs(x[RATE : RATE + 3]) > settings["max_body_rate"]):
        return "body rate beyond max_body_rate"
    if abs(x[SWING + 1]) > settings["swing_limit"]:
        return "theta_y beyond swing_limit"
    return None


def simulate_baseline(config: dict[str, Any]) -> dict[str, np.ndarray]:
    """Run a closed-loop configuration (the dict of ``slung.sim.run_config``, robust
    controller) and return the logged arrays, shaped like ``slung._core.simulate``'s
    ``fields`` (``time`` (N,), ``position`` (N, 3), ..., ``actuators``/``u`` (N, 3n),
    ``sliding`` (N, 6, 3)), plus ``final_state``, ``steps`` and ``min_tension``; a run that
    diverges stops early, as in Rust, and adds ``failure_time``."""
    plant = make_plant(config["plant"])
    ctrl = make_controller(config["controller"], config["reference"])
    settings, dist = config["settings"], config["disturbance"]
    dt, hold = settings["dt"], settings["control_period"]
    steps = math.floor(settings["duration"] / dt + 0.5)
    control_every = math.floor(hold / dt + 0.5)
    log_every = settings["log_every"]
    x = initial_state(plant, config["initial"])

    def f(t: float, xs: np.ndarray) -> np.ndarray:
        return plant_derivative(plant, xs, plant_rates(plant, xs, *disturbance_at(dist, t)), u)

    log: dict[str, list[np.ndarray]] = {}

    def record(name: str, value: Any) -> None:
        log.setdefault(name, []).append(np.asarray(value, dtype=float))

    sample: dict[str, np.ndarray] = {}
    u = np.zeros(3 * plant.n)
    saturated = np.zeros(3 * plant.n, dtype=bool)
    min_tension, failure_time, step = math.inf, None, 0
    while True:
        t = step * dt
        rates = plant_rates(plant, x, *disturbance_at(dist, t))
        if step % control_every == 0:
            sample = control_sample(ctrl, plant, t, x, rates, hold)
            u, saturated = sample["u"], sample["saturated"]
            saturated = saturated | (actuator_rates(plant, x[ACT:], u) != u)
        min_tension = min(min_tension, rates.tension)
        slack = rates.tension < 0.0 and settings["stop_on_slack"]
        if step % log_every == 0 or step == steps or slack:
            record("time", t)
            record("position", x[POS : POS + 3])
            record("velocity", x[VEL : VEL + 3])
            record("euler", euler_from_rotation(rates.rotation))
            record("body_rate", x[RATE : RATE + 3])
            record("swing", x[SWING : SWING + 2])
            record("swing_rate", x[SWING_RATE : SWING_RATE + 2])
            record("payload_position", payload_position(plant, x))
            record("tension", rates.tension)
            record("actuators", x[ACT:])
            record("u", u)
            record("saturated", saturated)
            for name in ("reference", "sliding", "z2d", "z3d", "w", "u_requested"):
                record(name, sample[name])
            record("allocation_scale", sample["allocation_scale"])
        if slack:
            failure_time = t
            break
        if step == steps:
            break
        k1 = plant_derivative(plant, x, rates, u)
        x = project(plant, rk4_step(f, t, dt, x, k1))
        step += 1
        if failure_of(settings, x) is not None:
            failure_time = step * dt
            break

    out = {name: np.array(rows) for name, rows in log.items()}
    out["final_state"] = x
    out["steps"] = np.array(step)
    out["min_tension"] = np.array(min_tension)
    if failure_time is not None:
        out["failure_time"] = np.array(failure_time)
    return out
