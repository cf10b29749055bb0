"""The plant's dynamics against an independent symbolic derivation (docs/spec.md §2-3).

Everything the Rust core computes in closed form is re-derived here by sympy from first
principles, without reusing the core's formulas:

* translation and swing: Lagrange's equations of vehicle (point mass M at p) and payload
  (point mass m at p + l r(theta)), q = (x, y, z, theta_x, theta_y), generalised forces by
  virtual work (the world force R F_b - c_v (v - w) + F_dist acting at p; the payload's
  quadratic drag F_L = -rho C_d A |v_L - w| (v_L - w) / 2 acting at p + l r(theta), with
  v_L sympy's time derivative of that point; -c_theta theta' on the angles), gravity
  through the potential. sympy forms M(q) and the right-hand side; numpy solves
  M(q) q'' = rhs at each state;
* the rotor wrench: R_i = Rz(2 pi i/n) Rx(alpha_i) Ry(beta_i) (sympy's active rotations),
  thrust k_f w_i^2 R_i e3 at O_i = Rz(2 pi i/n) [L, 0, 0], reaction torque
  -sigma_i k_c w_i^2 R_i e3 with sigma = +1, -1, ...;
* attitude: Euler's equation I w' = tau_b - w x I w + tau_dist, and the quaternion
  kinematics q' = q (x) (0, w) / 2 with sympy's Quaternion algebra; R from sympy's
  Quaternion.to_rotation_matrix;
* the cable tension from the payload's Newton law, T = -m r^T (p_L'' + g e3) + r^T F_L,
  p_L'' differentiated by sympy.

These are compared with ``slung._core.plant_derivative`` at many random states and random
parameters: every component of the state derivative and the tension agree to 1e-9
relative.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

sp = pytest.importorskip("sympy")
from sympy.algebras.quaternion import Quaternion  # noqa: E402

from slung import _core  # noqa: E402

RTOL = 1e-9
N_STATES = 200

# State layout of crates/slung-core/src/plant.rs.
POS, VEL, QUAT, RATE, SWING, SWING_RATE, ACT = 0, 3, 6, 10, 13, 15, 17


# --------------------------------------------------------------------------- derivation
def _derive_translation_and_swing():
    """M(q), the right-hand side of M(q) q'' = rhs, and p_L'' as numpy functions."""
    t = sp.Symbol("t")
    big_m, m, l, g, c_theta = sp.symbols("M m l g c_theta", positive=True)  # noqa: E741
    fx, fy, fz = sp.symbols("F_x F_y F_z")  # world force on the vehicle
    lx, ly, lz = sp.symbols("L_x L_y L_z")  # the payload's drag, world frame
    names = ("x", "y", "z", "theta_x", "theta_y")
    q_t = [sp.Function(n)(t) for n in names]
    q_s = sp.symbols("x y z thx thy")
    qd_s = sp.symbols("xd yd zd thxd thyd")
    qdd_s = sp.symbols("xdd ydd zdd thxdd thydd")

    x, y, z, thx, thy = q_t
    p = sp.Matrix([x, y, z])
    r = sp.Matrix([-sp.sin(thy), sp.sin(thx) * sp.cos(thy), -sp.cos(thx) * sp.cos(thy)])
    p_load = p + l * r
    v = p.diff(t)
    v_load = p_load.diff(t)
    kinetic = big_m / 2 * v.dot(v) + m / 2 * v_load.dot(v_load)
    potential = big_m * g * z + m * g * p_load[2]
    lagrangian = kinetic - potential

    # Generalised forces by virtual work: F acts at p, the payload's drag at p_load;
    # damping on the swing angles.
    force = sp.Matrix([fx, fy, fz])
    load_force = sp.Matrix([lx, ly, lz])
    generalised = [force.dot(p.diff(qj)) + load_force.dot(p_load.diff(qj)) for qj in q_t]
    generalised[3] += -c_theta * thx.diff(t)
    generalised[4] += -c_theta * thy.diff(t)

    eom = [
        lagrangian.diff(qj.diff(t)).diff(t) - lagrangian.diff(qj) - qf
        for qj, qf in zip(q_t, generalised)
    ]

    def plain(expr):
        subs = {qj.diff(t, 2): s for qj, s in zip(q_t, qdd_s)}
        expr = expr.subs(subs)
        expr = expr.subs({qj.diff(t): s for qj, s in zip(q_t, qd_s)})
        return expr.subs({qj: s for qj, s in zip(q_t, q_s)})

    eom_s = sp.Matrix([plain(e) for e in eom])
    mass = eom_s.jacobian(qdd_s)
    rhs = -eom_s.subs({s: 0 for s in qdd_s})
    assert not any(s in mass.free_symbols for s in qdd_s)
    assert sp.simplify(mass - mass.T) == sp.zeros(5, 5)

    params = (big_m, m, l, g, c_theta)
    mass_fn = sp.lambdify((q_s, params), mass, "numpy", cse=True)
    rhs_fn = sp.lambdify((q_s, qd_s, (fx, fy, fz), (lx, ly, lz), params), rhs, "numpy", cse=True)
    accel_load = plain(p_load.diff(t, 2))
    accel_load_fn = sp.lambdify((q_s, qd_s, qdd_s, params), accel_load, "numpy", cse=True)
    velocity_load_fn = sp.lambdify((q_s, qd_s, params), plain(v_load), "numpy", cse=True)
    r_fn = sp.lambdify((q_s,), plain(r), "numpy")
    jac_fn = sp.lambdify((q_s,), plain(r.jacobian([thx, thy])), "numpy")
    return mass_fn, rhs_fn, accel_load_fn, velocity_load_fn, r_fn, jac_fn


def _derive_rotor():
    """Force and torque of one rotor in the body frame, as a numpy function."""
    azimuth, alpha, beta, omega = sp.symbols("psi alpha beta omega", real=True)
    k_f, k_c, arm, spin = sp.symbols("k_f k_c L sigma", real=True)
    e3 = sp.Matrix([0, 0, 1])
    rotor = sp.rot_ccw_axis3(azimuth) * sp.rot_ccw_axis1(alpha) * sp.rot_ccw_axis2(beta)
    axis = rotor * e3
    hub = sp.rot_ccw_axis3(azimuth) * sp.Matrix([arm, 0, 0])
    thrust = k_f * omega**2 * axis
    torque = hub.cross(thrust) - spin * k_c * omega**2 * axis
    return sp.lambdify(
        (azimuth, alpha, beta, omega, k_f, k_c, arm, spin),
        (thrust, torque),
        "numpy",
        cse=True,
    )


def _derive_attitude():
    """Quaternion rate, rotation matrix and body angular acceleration."""
    qw, qx, qy, qz = sp.symbols("q_w q_x q_y q_z", real=True)
    wx, wy, wz = sp.symbols("w_x w_y w_z", real=True)
    ixx, iyy, izz = sp.symbols("I_xx I_yy I_zz", positive=True)
    tau = sp.Matrix(sp.symbols("tau_x tau_y tau_z", real=True))
    quat = Quaternion(qw, qx, qy, qz)
    rate = quat * Quaternion(0, wx, wy, wz) / 2
    quat_rate = sp.Matrix([rate.a, rate.b, rate.c, rate.d])
    rotation = quat.to_rotation_matrix()
    inertia = sp.diag(ixx, iyy, izz)
    w = sp.Matrix([wx, wy, wz])
    # Euler's equation: the body-frame rate of the angular momentum I w plus w x I w
    # equals the applied torque.
    ang_accel = inertia.inv() * (tau - w.cross(inertia * w))
    quat_s, w_s, i_s = (qw, qx, qy, qz), (wx, wy, wz), (ixx, iyy, izz)
    return (
        sp.lambdify((quat_s, w_s), quat_rate, "numpy"),
        sp.lambdify((quat_s,), rotation, "numpy"),
        sp.lambdify((w_s, i_s, tuple(tau)), ang_accel, "numpy", cse=True),
    )


@pytest.fixture(scope="module")
def model():
    mass_fn, rhs_fn, accel_load_fn, velocity_load_fn, r_fn, jac_fn = _derive_translation_and_swing()
    quat_rate_fn, rotation_fn, ang_accel_fn = _derive_attitude()
    return {
        "mass": mass_fn,
        "rhs": rhs_fn,
        "accel_load": accel_load_fn,
        "velocity_load": velocity_load_fn,
        "r": r_fn,
        "cable_jacobian": jac_fn,
        "rotor": _derive_rotor(),
        "quat_rate": quat_rate_fn,
        "rotation": rotation_fn,
        "ang_accel": ang_accel_fn,
    }


# --------------------------------------------------------------------------- reference
def _flat(a) -> np.ndarray:
    return np.asarray(a, dtype=float).reshape(-1)


def reference(model, plant: dict, state: np.ndarray, u: np.ndarray, force, torque, wind):
    """The state derivative and the tension from the symbolic model."""
    veh, pay = plant["vehicle"], plant["payload"]
    n = veh["n_rotors"]
    act = state[ACT:]
    force_body = np.zeros(3)
    torque_body = np.zeros(3)
    for i in range(n):
        f_i, t_i = model["rotor"](
            2 * math.pi * i / n,
            act[i],
            act[n + i],
            act[2 * n + i],
            veh["k_f"],
            veh["k_c"],
            veh["arm_length"],
            1.0 if i % 2 == 0 else -1.0,
        )
        force_body += _flat(f_i)
        torque_body += _flat(t_i)

    quat = state[QUAT : QUAT + 4]
    omega = state[RATE : RATE + 3]
    rotation = np.asarray(model["rotation"](quat), dtype=float)
    wind = np.asarray(wind, dtype=float)
    air = state[VEL : VEL + 3] - wind
    world_force = rotation @ force_body - veh["drag"] * air + np.asarray(force)

    q = np.concatenate([state[POS : POS + 3], state[SWING : SWING + 2]])
    qd = np.concatenate([state[VEL : VEL + 3], state[SWING_RATE : SWING_RATE + 2]])
    params = (veh["mass"], pay["mass"], pay["length"], plant["gravity"], pay["damping"])
    load_air = _flat(model["velocity_load"](q, qd, params)) - wind
    drag = 0.5 * plant["air_density"] * pay["drag_area"]
    load_force = -drag * np.linalg.norm(load_air) * load_air
    mass = np.asarray(model["mass"](q, params), dtype=float)
    rhs = _flat(model["rhs"](q, qd, world_force, load_force, params))
    qdd = np.linalg.solve(mass, rhs)
    accel_load = _flat(model["accel_load"](q, qd, qdd, params))
    r = _flat(model["r"](q))
    jac = np.asarray(model["cable_jacobian"](q), dtype=float)
    gravity = np.array([0.0, 0.0, plant["gravity"]])
    tension = -pay["mass"] * r @ (accel_load + gravity) + r @ load_force

    dx = np.empty_like(state)
    dx[POS : POS + 3] = state[VEL : VEL + 3]
    dx[VEL : VEL + 3] = qdd[:3]
    dx[QUAT : QUAT + 4] = _flat(model["quat_rate"](quat, omega))
    total_torque = torque_body + np.asarray(torque)
    dx[RATE : RATE + 3] = _flat(model["ang_accel"](omega, veh["inertia"], total_torque))
    dx[SWING : SWING + 2] = state[SWING_RATE : SWING_RATE + 2]
    dx[SWING_RATE : SWING_RATE + 2] = qdd[3:]
    dx[ACT:] = u  # every actuator strictly inside its limits
    return dx, {
        "tension": tension,
        "force_body": force_body,
        "torque_body": torque_body,
        "payload_accel": accel_load,
        "world_force": world_force,
        "load_force": load_force,
        "r": r,
        "cable_jacobian": jac,
        "swing_rate": qd[3:],
    }


# --------------------------------------------------------------------------- random cases
def random_case(rng: np.random.Generator):
    """Random parameters, state (strictly inside every limit), input and disturbance."""
    n = int(rng.choice([2, 3, 4, 5, 6, 8]))
    k_f = rng.uniform(0.5e-6, 3e-6)
    tilt_max = rng.uniform(0.2, 1.2)
    omega_min, omega_max = sorted(rng.uniform(300.0, 6000.0, 2))
    plant = {
        "vehicle": {
            "mass": rng.uniform(1.0, 10.0),
            "inertia": list(rng.uniform(0.005, 0.1, 3)),
            "arm_length": rng.uniform(0.1, 0.5),
            "n_rotors": n,
            "k_f": k_f,
            "k_c": rng.uniform(0.005, 0.03) * k_f,
            "drag": rng.uniform(0.0, 1.0),
            "tilt": True,
        },
        "payload": {
            "mass": rng.uniform(0.1, 3.0),
            "length": rng.uniform(0.3, 3.0),
            "damping": rng.uniform(0.0, 0.5),
            # Half the cases without drag (today's model), half with.
            "drag_area": rng.choice([0.0, rng.uniform(0.0, 0.2)]),
        },
        "limits": {
            "tilt_max": tilt_max,
            "tilt_rate_max": 10.0,
            "omega_min": omega_min,
            "omega_max": omega_max + 1.0,
            "omega_rate_max": 1e5,
        },
        "gravity": rng.uniform(9.0, 10.0),
        "air_density": rng.uniform(0.5, 1.5),
    }
    quat = rng.normal(size=4)
    quat /= np.linalg.norm(quat)
    state = np.concatenate(
        [
            rng.uniform(-10.0, 10.0, 3),  # position
            rng.uniform(-5.0, 5.0, 3),  # velocity
            quat,
            rng.uniform(-8.0, 8.0, 3),  # body rates
            rng.uniform(-1.2, 1.2, 2),  # swing angles
            rng.uniform(-3.0, 3.0, 2),  # swing rates
            rng.uniform(-0.99, 0.99, 2 * n) * tilt_max,
            rng.uniform(omega_min, omega_max, n),
        ]
    )
    u = np.concatenate([rng.uniform(-10.0, 10.0, 2 * n), rng.uniform(-1e5, 1e5, n)])
    force = list(rng.uniform(-30.0, 30.0, 3))
    torque = list(rng.uniform(-1.0, 1.0, 3))
    wind = list(rng.uniform(-12.0, 12.0, 3))
    return plant, state, u, force, torque, wind


BLOCKS = {
    "position": slice(POS, POS + 3),
    "velocity": slice(VEL, VEL + 3),
    "quaternion": slice(QUAT, QUAT + 4),
    "body_rate": slice(RATE, RATE + 3),
    "swing": slice(SWING, SWING + 2),
    "swing_rate": slice(SWING_RATE, SWING_RATE + 2),
}


def relative_error(got: np.ndarray, want: np.ndarray) -> float:
    """Largest componentwise |got - want| / |want|, with a block's norm as the floor
    under a component that is (nearly) zero by cancellation."""
    floor = max(np.linalg.norm(want), 1e-300)
    return float(np.max(np.abs(got - want) / np.maximum(np.abs(want), 1e-3 * floor)))


@pytest.fixture(scope="module")
def cases(model):
    rng = np.random.default_rng(20240607)
    out = []
    for _ in range(N_STATES):
        plant, state, u, force, torque, wind = random_case(rng)
        dx, extra = _core.plant_derivative(plant, state, u, force, torque, wind)
        want, want_extra = reference(model, plant, state, u, force, torque, wind)
        out.append((plant, state, u, force, torque, dx, extra, want, want_extra))
    return out


# --------------------------------------------------------------------------- tests
def test_every_derivative_component_agrees_with_the_symbolic_model(cases):
    worst = dict.fromkeys(BLOCKS, 0.0)
    for plant, state, _u, _f, _t, dx, _extra, want, _we in cases:
        assert dx.shape == state.shape
        for name, block in BLOCKS.items():
            err = relative_error(dx[block], want[block])
            worst[name] = max(worst[name], err)
            assert err <= RTOL, (name, err, plant, state.tolist())
    print("worst relative error per block:", {k: f"{v:.1e}" for k, v in worst.items()})


def test_actuator_rates_pass_through_inside_the_limits(cases):
    for _p, _state, u, _f, _t, dx, _e, _w, _we in cases:
        np.testing.assert_array_equal(dx[ACT:], u)


def test_tension_wrench_and_payload_acceleration_agree(cases):
    worst = 0.0
    for _p, _s, _u, _f, _t, _dx, extra, _w, want in cases:
        err = abs(extra["tension"] - want["tension"]) / abs(want["tension"])
        worst = max(worst, err)
        assert err <= RTOL, (extra["tension"], want["tension"])
        for name in ("force_body", "torque_body", "payload_accel"):
            err = relative_error(np.asarray(extra[name]), want[name])
            assert err <= RTOL, (name, err)
    print(f"worst relative tension error: {worst:.1e}")


def test_the_cases_cover_the_stated_ranges(cases):
    swings = np.array([c[1][SWING : SWING + 2] for c in cases])
    assert np.abs(swings).max() > 1.1
    tensions = np.array([c[8]["tension"] for c in cases])
    # Random rates and forces give both taut and (unphysically) slack instants: the
    # formula must hold for either sign.
    assert (tensions > 0).any() and (tensions < 0).any()
    assert {c[0]["vehicle"]["n_rotors"] for c in cases} >= {2, 3, 4, 6}
    drags = np.array([np.linalg.norm(c[8]["load_force"]) for c in cases])
    assert (drags == 0).sum() > 50 and (drags > 1.0).sum() > 50


def test_newton_for_the_vehicle_alone_with_the_cable_force(cases):
    """docs/spec.md §2: M v' = R F_b - M g e3 + F_drag + F_dist + F_cable. The cable pulls the
    vehicle with T r; the swing damping -c theta' is a pair of internal forces at the
    joint: F_d on the payload, perpendicular to the cable with l J^T F_d = -c theta', and
    -F_d on the vehicle."""
    for plant, _s, _u, _f, _t, dx, extra, _w, want in cases:
        big_m, g = plant["vehicle"]["mass"], plant["gravity"]
        pay = plant["payload"]
        jac = want["cable_jacobian"]
        damping = -pay["damping"] * want["swing_rate"] / pay["length"]
        f_d = jac @ np.linalg.solve(jac.T @ jac, damping)
        total = (
            want["world_force"]
            - big_m * g * np.array([0.0, 0.0, 1.0])
            + extra["tension"] * want["r"]
            - f_d
        )
        scale = np.abs(total).max() + big_m * g
        np.testing.assert_allclose(big_m * dx[VEL : VEL + 3], total, rtol=0, atol=1e-9 * scale)


def test_newton_for_the_payload_with_its_drag(cases):
    """m p_L'' = -m g e3 - T r + F_L + F_d: the cable pulls the payload with -T r, its
    drag F_L acts on it alone, and the hinge damping's F_d (as above)."""
    for plant, _s, _u, _f, _t, _dx, extra, _w, want in cases:
        pay, g = plant["payload"], plant["gravity"]
        jac = want["cable_jacobian"]
        damping = -pay["damping"] * want["swing_rate"] / pay["length"]
        f_d = jac @ np.linalg.solve(jac.T @ jac, damping)
        total = (
            -pay["mass"] * g * np.array([0.0, 0.0, 1.0])
            - extra["tension"] * want["r"]
            + want["load_force"]
            + f_d
        )
        scale = np.abs(total).max() + pay["mass"] * g
        got = pay["mass"] * np.asarray(extra["payload_accel"])
        np.testing.assert_allclose(got, total, rtol=0, atol=1e-9 * scale)


def test_initial_state_quaternion_is_zyx_euler(model):
    """The API's ZYX Euler angles: R = Rz(yaw) Ry(pitch) Rx(roll) (docs/spec.md §1)."""
    rng = np.random.default_rng(7)
    a = sp.Symbol("a")
    rx, ry, rz = (
        sp.lambdify(a, f(a), "numpy")
        for f in (sp.rot_ccw_axis1, sp.rot_ccw_axis2, sp.rot_ccw_axis3)
    )
    for _ in range(20):
        roll, pitch, yaw = rng.uniform(-1.5, 1.5, 3)
        x = _core.initial_state({}, {"euler": [roll, pitch, yaw]})
        got = np.asarray(model["rotation"](x[QUAT : QUAT + 4]), dtype=float)
        want = np.asarray(rz(yaw)) @ np.asarray(ry(pitch)) @ np.asarray(rx(roll))
        np.testing.assert_allclose(got, want, atol=1e-14)


def test_an_actuator_at_its_limit_does_not_move_past_it():
    plant = {}
    x = _core.initial_state(plant, {})
    limits = _core.defaults()["plant"]["limits"]
    n = 4
    x[ACT] = limits["tilt_max"]
    x[ACT + 2 * n] = limits["omega_max"]
    u = np.full(3 * n, 1.0)
    dx, _ = _core.plant_derivative(plant, x, u)
    assert dx[ACT] == 0.0 and dx[ACT + 2 * n] == 0.0
    assert dx[ACT + 1] == 1.0 and dx[ACT + 2 * n + 1] == 1.0
    dx, _ = _core.plant_derivative(plant, x, -u)
    assert dx[ACT] == -1.0 and dx[ACT + 2 * n] == -1.0
