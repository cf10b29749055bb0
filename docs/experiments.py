"""Produces the numbers quoted in docs/control.md.

Run from the repository root, with the package installed (``pip install -e .``)::

    python docs/experiments.py            # every section, about half a minute
    python docs/experiments.py adaptive   # only the sections whose name contains a word

Every run is deterministic (the random disturbances are drawn from the seeds printed with
them). Unless a line says otherwise, a run is the paper's scenario 1: from rest at the
origin with attitude (0.3, 0.4, 0.5) rad and the payload hanging, a step to (3, 2, 1) m at
t = 0, 20 s, the specification's defaults (1 ms step, control at 1 kHz).

Columns of the step tables:
    status    "ok", "diverged" (a run-time check stopped it) or "slack_cable"
    fail      time of the failure [s] ("-" for none), slack: first time T < 0 [s]
    settle    2 % settling time of x, y, z [s] (nan: not settled by the end of the run)
    level     last time the attitude error exceeds 0.5 deg, plus one sample [s]
    peak      largest |theta_x| or |theta_y| [deg] (theta_x is not wrapped: a payload that
              loops over the vehicle shows more than 360)
    after10   largest swing angle over t >= 10 s [deg]
    minT      smallest cable tension [N]
    sat       share of control samples with some actuator limit binding [%]
    miss      distance from the target at the end of the run [m]
    chatter   total variation of U, each actuator scaled by its rate limit (dimensionless)
    c_t min   smallest share of the translational demand the allocation applied (1: never
              scaled; the rotational share is reported in section 9)
"""

from __future__ import annotations

import math
import sys
import time
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np

import slung
from slung import metrics

TARGET = (3.0, 2.0, 1.0)
M_VEHICLE = slung.Vehicle().mass
LIMITS = slung.Limits()
C = slung.Controller
A = slung.Adaptive


def run(
    control: slung.Controller | slung.Geometric | slung.Pid,
    *,
    target: tuple[float, float, float] = TARGET,
    initial: slung.Initial | None = None,
    settings: slung.Settings | None = None,
    disturbance: slung.Disturbance | None = None,
    plant: slung.Plant | None = None,
) -> slung.Result:
    """One closed-loop run; failures come back as a status, never as an exception."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", slung.SlackCableWarning)
        return slung.simulate(
            plant=plant,
            control=control,
            reference=slung.Waypoints.hold(target),
            initial=initial or slung.paper_initial(),
            settings=settings,
            disturbance=disturbance,
            raise_on_failure=False,
        )


def chatter(r: slung.Result) -> float:
    """Total variation of U with each actuator's rate scaled by its limit."""
    n = r.n_rotors
    u_max = np.array([LIMITS.tilt_rate_max] * (2 * n) + [LIMITS.omega_rate_max] * n)
    return float((np.abs(np.diff(r.u, axis=0)) / u_max).sum())


def stats(r: slung.Result, target: tuple[float, float, float] = TARGET) -> dict[str, Any]:
    t = r.time
    swing = np.degrees(np.abs(r.swing))
    settle = []
    for axis in range(3):
        if target[axis] == 0.0:
            info = metrics.step_info(t, r.position[:, axis], y_init=0.0, y_final=0.0, abs_band=0.02)
        else:
            info = metrics.step_info(t, r.position[:, axis], y_init=0.0, y_final=target[axis])
        settle.append(info["SettlingTime"])
    tilt = np.degrees(np.abs(r.euler)).max(axis=1)
    above = np.nonzero(tilt > 0.5)[0]
    level = 0.0 if above.size == 0 else (t[above[-1] + 1] if above[-1] + 1 < t.size else math.nan)
    return {
        "status": r.status,
        "fail": r.failure["time"] if r.failure else None,
        "slack": r.slack_time,
        "settle": settle,
        "level": level,
        "peak": float(swing.max()),
        "after10": float(swing[t >= 10.0].max()) if t[-1] >= 10.0 else math.nan,
        "minT": r.min_tension,
        "sat": 100.0 * metrics.saturation_fraction(r.saturated),
        "miss": float(np.linalg.norm(r.position[-1] - np.asarray(target))),
        "chatter": chatter(r),
        # + 0.0: no "-0.000"; the baselines have no allocation (nan).
        "c_t": float(r.allocation_scale[:, 1].min()) + 0.0
        if "allocation_scale" in r.arrays
        else math.nan,
    }


HEADER = (
    f"| {'run':<36} | {'status':<11} | {'fail':>6} | {'slack':>6} | {'settle x, y, z':<18} "
    f"| {'level':>5} | {'peak':>6} | {'after10':>7} | {'minT':>5} | {'sat':>6} "
    f"| {'miss':>7} | {'chatter':>7} | {'c_t min':>7} |"
)


def fmt(x: float | None, spec: str) -> str:
    return "-" if x is None else format(x, spec)


def row(name: str, s: dict[str, Any]) -> str:
    settle = ", ".join(fmt(v, ".2f") for v in s["settle"])
    return (
        f"| {name:<36} | {s['status']:<11} | {fmt(s['fail'], '.2f'):>6} "
        f"| {fmt(s['slack'], '.2f'):>6} | {settle:<18} | {s['level']:5.2f} "
        f"| {s['peak']:6.2f} | {s['after10']:7.3f} | {s['minT']:5.2f} | {s['sat']:6.2f} "
        f"| {s['miss']:7.3f} | {s['chatter']:7.1f} | {s['c_t']:7.3f} |"
    )


def table(title: str, runs: list[tuple[str, slung.Result]]) -> None:
    print(f"\n### {title}\n")
    print(HEADER)
    print("|" + "|".join("-" * (len(c) + 0) for c in HEADER.split("|")[1:-1]) + "|")
    for name, r in runs:
        print(row(name, stats(r)))


def pulses(seed: int, rate: float = 0.5, duration: float = 20.0) -> slung.Disturbance:
    """docs/spec.md §6 scenario 4: Poisson arrivals, durations U(0.05, 0.3) s, each axis 5(2u - 1)
    m/s^2, applied as force M D on the vehicle."""
    rng = np.random.default_rng(seed)
    starts = []
    t = rng.exponential(1.0 / rate)
    while t < duration:
        starts.append(t)
        t += rng.exponential(1.0 / rate)
    lengths = rng.uniform(0.05, 0.3, len(starts))
    values = M_VEHICLE * 5.0 * (2.0 * rng.uniform(size=(len(starts), 3)) - 1.0)
    return slung.Disturbance(force=slung.Schedule.pulses(starts, lengths, values))


def constant(seed: int, scale: float) -> slung.Disturbance:
    """docs/spec.md §6 scenario 3: D = (0.1 u1, 0.05 u2, 0.025 u3) m/s^2 times scale, force M D."""
    u = np.random.default_rng(seed).uniform(size=3)
    d = scale * np.array([0.1, 0.05, 0.025]) * u
    return slung.Disturbance(force=slung.Schedule.constant(list(M_VEHICLE * d)))


def tracking_after(r: slung.Result, t0: float = 8.0) -> tuple[float, float]:
    """Largest and RMS distance from the target over t >= t0 [m]."""
    e = np.linalg.norm(r.position - np.asarray(TARGET), axis=1)[r.time >= t0]
    return float(e.max()), float(np.sqrt(np.mean(e**2)))


# --------------------------------------------------------------------------- sections


def virtual_limits() -> None:
    runs = [
        ("default", run(C())),
        ("no limits (v_max = a_max = 1e6)", run(C(v_max=1e6, a_max=1e6))),
        (
            "no limits, max_position = 1000 m",
            run(C(v_max=1e6, a_max=1e6), settings=slung.Settings(max_position=1e3)),
        ),
        ("no limits, k_s = 0", run(C(v_max=1e6, a_max=1e6, swing_gain=0.0))),
        ("gamma 1.5 + limits, k_s = 0", run(C.preset("paper").with_(v_max=1.0, a_max=1.5))),
        (
            "gamma 1.5 + limits, k_s = 2",
            run(C.preset("paper").with_(v_max=1.0, a_max=1.5, swing_gain=2.0)),
        ),
    ]
    table("1. Virtual-control limits (v_max = 1 m/s, a_max = 1.5 m/s^2) and gamma", runs)
    print()
    for name, r in runs:
        if r.failure:
            print(f"{name}: failure: {r.failure['message']}")
    r = runs[2][1]
    early = r.time < 1.0
    print(
        "no limits: largest |z3d| over the first second (x, y, z) [m/s^2]: "
        + ", ".join(f"{v:.1f}" for v in np.abs(r.z3d[early, :3]).max(axis=0))
        + f"; sideways authority at the tilt limit g tan(30 deg) = "
        f"{9.81 * math.tan(LIMITS.tilt_max):.2f} m/s^2"
    )
    print(
        "no limits, max_position = 1000 m: largest |theta_x|, |theta_y| = "
        + ", ".join(f"{v:.1f}" for v in np.degrees(np.abs(r.swing)).max(axis=0))
        + " deg; final position "
        + ", ".join(f"{v:.1f}" for v in r.position[-1])
        + " m; largest attitude error after 3 s "
        f"{np.degrees(np.abs(r.euler[r.time >= 3.0])).max():.1f} deg"
    )


def paper_preset() -> None:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        paper = C.preset("paper")
        paper_adaptive = C.preset("paper_adaptive")
    runs = [
        ("paper, default settings", run(paper)),
        ("paper, max_position = 50 m", run(paper, settings=slung.Settings(max_position=50.0))),
        ("paper, max_position = 1000 m", run(paper, settings=slung.Settings(max_position=1e3))),
        ("paper, k_s = 2", run(paper.with_(swing_gain=2.0))),
        ("paper_adaptive, default settings", run(paper_adaptive)),
        (
            "paper_adaptive, max_position = 1000 m",
            run(paper_adaptive, settings=slung.Settings(max_position=1e3)),
        ),
    ]
    table("2. The paper preset (Table 1: gamma = 1.5, no limits, no swing feedback)", runs)
    print("\nwarning: " + str(caught[0].message))
    for name, r in runs:
        flipped = np.nonzero(np.degrees(np.abs(r.euler)).max(axis=1) > 90.0)[0]
        print(
            f"{name}: final position "
            + ", ".join(f"{v:.1f}" for v in r.position[-1])
            + f" m at t = {r.time[-1]:.2f} s; attitude error first past 90 deg "
            + (f"at {r.time[flipped[0]]:.2f} s" if flipped.size else "never")
            + ("; failure: " + r.failure["message"] if r.failure else "")
        )


def swing() -> None:
    table(
        "3. Swing feedback k_s at the velocity level",
        [(f"k_s = {ks:g}", run(C(swing_gain=ks))) for ks in (0.0, 0.5, 1.0, 2.0, 4.0)],
    )
    natural = slung.Payload().damping / (2 * slung.Payload().mass * slung.Payload().length ** 2)
    print(
        f"\nhover at the origin, payload released from theta_x = 10 deg (natural c/(2 m l^2) "
        f"= {natural:.3f}/s):"
    )
    for ks in (0.0, 2.0):
        r = run(
            C(swing_gain=ks),
            target=(0.0, 0.0, 0.0),
            initial=slung.Initial(swing=(math.radians(10.0), 0.0)),
        )
        sw = np.degrees(np.abs(r.swing)).max(axis=1)
        a1, a2 = sw[r.time <= 4.0].max(), sw[r.time >= 16.0].max()
        print(
            f"  k_s = {ks:g}: peak over [0, 4] s {a1:.3f} deg, over [16, 20] s {a2:.2e} deg, "
            f"envelope decay {math.log(a1 / a2) / 16.0:.3f}/s"
        )


def adaptive() -> None:
    cap = A().cap
    runs = [
        ("robust (default)", run(C())),
        (f"adaptive nu, spec form, cap {cap:g}", run(C(adaptive=A()))),
        (f"adaptive nu, paper form, cap {cap:g}", run(C(adaptive=A(form="paper")))),
        ("adaptive nu, spec form, cap 10", run(C(adaptive=A(cap=10.0)))),
        ("adaptive nu, paper form, cap 10", run(C(adaptive=A(form="paper", cap=10.0)))),
        ("adaptive nu, spec form, cap 1", run(C(adaptive=A(cap=1.0)))),
        ("adaptive D (switching_gain)", run(C(adaptive=A(target="switching_gain")))),
        (f"adaptive nu and D (both), cap {cap:g}", run(C(adaptive=A(target="both")))),
        ("adaptive nu, cap 10, rho = 0.1", run(C(adaptive=A(cap=10.0, rate=(0.1,) * 3)))),
        ("adaptive nu, cap 10, rho = 0.01", run(C(adaptive=A(cap=10.0, rate=(0.01,) * 3)))),
        ("adaptive nu, cap 10, leakage 1/s", run(C(adaptive=A(cap=10.0, leakage=1.0)))),
    ]
    table("4. Adaptive variants (rho = 1, no leakage unless stated)", runs)
    print("\npaper Table 3 style (simulation 1), swing [deg] as theta_x, theta_y:")
    for name, r in runs[:3]:
        sw = metrics.swing_stats(r.time, r.swing[:, 0], r.swing[:, 1])
        print(
            f"  {name}: "
            + "; ".join(f"{k} {sw[k][0]:.2f}, {sw[k][1]:.2f}" for k in ("max", "mean", "rms"))
        )
    print("  (paper: robust max 18.07, 11.22; mean 0.092, 2.2; RMS 2.6, 2.9;")
    print("          adaptive max 4.63, 3.32; mean 0.024, 1.2; RMS 1.1, 1.81)\n")
    for name, r in runs[1:8]:
        lam = r.adaptive_gain
        top = lam.max()
        at_top = np.argwhere(lam >= 0.999 * top) if top > 0 else np.zeros((0, 3))
        first = (
            f"; largest lambda {top:.2f}, first reached at {r.time[int(at_top[0, 0])]:.2f} s"
            if at_top.size
            else ""
        )
        print(
            f"{name}: final lambda per level (x / y / z channels): "
            + " / ".join(", ".join(f"{v:.2f}" for v in lam[-1, c]) for c in range(3))
            + "; final adaptive D (x, y, z, roll, pitch, yaw): "
            + ", ".join(f"{v:.2f}" for v in r.adaptive_switching_gain[-1])
            + first
        )


def disturbances() -> None:
    ctrls = [
        ("robust D = 1", C()),
        ("robust D = 0", C(switching_gain=0.0)),
        ("robust D = 5", C(switching_gain=5.0)),
        ("adaptive nu (spec form)", C(adaptive=A())),
        ("adaptive nu (paper form)", C(adaptive=A(form="paper"))),
        ("adaptive nu (spec form), cap 10", C(adaptive=A(cap=10.0))),
        ("adaptive D", C(adaptive=A(target="switching_gain"))),
    ]
    for scale in (1.0, 10.0):
        table(
            f"5a. Constant disturbance (scenario 3, seed 1), amplitude x{scale:g}",
            [(name, run(c, disturbance=constant(1, scale))) for name, c in ctrls],
        )
    for seed in (1, 2):
        runs = [(name, run(c, disturbance=pulses(seed))) for name, c in ctrls]
        table(f"5b. Intermittent pulses (scenario 4, seed {seed})", runs)
        for name, r in runs:
            worst, rms = tracking_after(r)
            print(f"{name}: distance from target over t >= 8 s: max {worst:.3f} m, RMS {rms:.4f} m")


def mass_models() -> None:
    for m in (1.0, 3.0):
        plant = slung.Plant(payload=slung.Payload(mass=m))
        runs = []
        for model in ("cable_aware", "vehicle", "total"):
            runs.append((f"{model}, step", run(C(mass_model=model), plant=plant)))
            runs.append(
                (
                    f"{model}, pulses seed 2",
                    run(C(mass_model=model), plant=plant, disturbance=pulses(2)),
                )
            )
        table(f"6. Mass models M_nom, payload m = {m:g} kg", runs)


def control_period() -> None:
    runs = []
    for period in (1e-3, 5e-3, 10e-3, 20e-3, 50e-3):
        runs.append(
            (
                f"control period {1e3 * period:g} ms",
                run(C(), settings=slung.Settings(control_period=period)),
            )
        )
    table("7. Control period (integration step 1 ms)", runs)
    ref = runs[0][1]
    for name, r in runs[1:]:
        n = min(len(r.time), len(ref.time))
        dp = np.abs(r.position[:n] - ref.position[:n]).max()
        dsw = np.degrees(np.abs(r.swing[:n] - ref.swing[:n])).max()
        print(f"{name}: largest difference from 1 ms: position {dp:.4f} m, swing {dsw:.3f} deg")


def tuning() -> None:
    sweeps: list[tuple[str, Callable[[float], slung.Controller], tuple[float, ...]]] = [
        ("gamma", lambda v: C(gamma=v), (0.7, 0.8, 0.9, 0.95)),
        ("nu (all levels)", lambda v: C(nu=(v, v, v)), (0.0, 0.1, 0.3, 1.0)),
        ("D", lambda v: C(switching_gain=v), (0.0, 1.0, 5.0, 20.0)),
        ("phi", lambda v: C(boundary_layer=v), (1e-5, 1e-4, 5e-3, 0.05, 0.5)),
        ("v_max", lambda v: C(v_max=v), (0.5, 1.0, 2.0)),
        ("a_max", lambda v: C(a_max=v), (0.75, 1.5, 3.0, 5.0)),
        ("K_n", lambda v: C(null_space_gain=v), (0.0, 0.1, 1.0, 5.0)),
    ]
    for name, make, values in sweeps:
        runs = [(f"{name} = {v:g}", run(make(v))) for v in values]
        table(f"8. Tuning: {name}", runs)
        if name == "K_n":
            for label, r in runs:
                speeds = r.rotor_speed[-1]
                tilt = np.degrees(np.abs(r.actuators[-1, : 2 * r.n_rotors])).max()
                print(
                    f"{label}: at 20 s rotor speeds span {np.ptp(speeds):.2f} rad/s "
                    f"(trim {slung.Plant().hover_speed:.1f}), largest |tilt| {tilt:.3f} deg"
                )
    r = run(C(switching_gain=1.0, boundary_layer=0.05), disturbance=pulses(2))
    r0 = run(C(switching_gain=1.0, boundary_layer=1e-4), disturbance=pulses(2))
    print(
        f"\npulses seed 2: chatter with phi = 0.05: {chatter(r):.1f}, phi = 1e-4: {chatter(r0):.1f}"
    )


def box(r: slung.Result, hold: float = 1e-3) -> tuple[np.ndarray, np.ndarray]:
    """The allocation's hold-tightened rate box (lower, upper) at every logged sample, as
    `Mssc::sample` builds it from the actuator state (control period `hold`)."""
    n = r.n_rotors
    lo = np.array([-LIMITS.tilt_max] * (2 * n) + [LIMITS.omega_min] * n)
    hi = np.array([LIMITS.tilt_max] * (2 * n) + [LIMITS.omega_max] * n)
    u_max = np.array([LIMITS.tilt_rate_max] * (2 * n) + [LIMITS.omega_rate_max] * n)
    a = r.actuators
    lower = np.maximum(-u_max, np.minimum((lo - a) / hold, 0.0))
    upper = np.minimum(u_max, np.maximum((hi - a) / hold, 0.0))
    return lower, upper


def actuator_name(j: int, n: int) -> str:
    return ("alpha", "beta", "omega")[j // n] + f"_{j % n + 1}"


def allocation() -> None:
    print("\n### 9. Prioritised allocation under large late pulses (0.3 s from t = 12 s)\n")
    print(
        "| pulse | status | min rot scale | rot scale < 1 [% samples] | rot scale < 0.01 [%] "
        "| trans scale < 0.01 [%] | an actuator at a state limit [%] "
        "| max attitude err 11.9-14 s [deg] | max miss 11.9-14 s [m] | minT [N] |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    cases = []
    for amp in (5.0, 10.0, 20.0):
        force = [amp * M_VEHICLE] * 3
        cases.append(
            (
                f"force {amp:g} m/s^2 x M on x, y, z",
                slung.Disturbance(force=slung.Schedule.pulses([12.0], [0.3], [force])),
            )
        )
    for tq in (0.5, 2.0):
        cases.append(
            (
                f"torque {tq:g} N m on each axis",
                slung.Disturbance(torque=slung.Schedule.pulses([12.0], [0.3], [[tq, tq, tq]])),
            )
        )
    for name, d in cases:
        r = run(C(), disturbance=d)
        s = r.allocation_scale
        lower, upper = box(r)
        tolerance = 0.01 * (upper - lower)  # allocation.rs `at_limit`
        at_limit = ((upper <= tolerance) | (lower >= -tolerance)).any(axis=1)
        w = (r.time > 11.9) & (r.time < 14.0)
        att = np.degrees(np.abs(r.euler[w])).max()
        miss = np.linalg.norm(r.position[w] - np.asarray(TARGET), axis=1).max()
        print(
            f"| {name} | {r.status} | {s[:, 0].min() + 0.0:.1e} "
            f"| {100 * np.mean(s[:, 0] < 1 - 1e-12):.2f} "
            f"| {100 * np.mean(s[:, 0] < 0.01):.2f} | {100 * np.mean(s[:, 1] < 0.01):.2f} "
            f"| {100 * np.mean(at_limit):.2f} "
            f"| {att:.3f} | {miss:.3f} | {r.tension[w].min():.2f} |"
        )


def finite_time() -> None:
    print("\n### 10. Finite-time terms: a 5 cm step in z from a level hover, 10 s\n")
    for nu in (0.0, 0.1, 0.5):
        r = run(
            C(nu=(nu, nu, nu)),
            target=(0.0, 0.0, 0.05),
            initial=slung.Initial(),
            settings=slung.Settings(duration=10.0),
        )
        e = np.abs(r.position[:, 2] - 0.05)
        above = np.nonzero(e >= 1e-6)[0]
        reach = r.time[above[-1] + 1] if above[-1] + 1 < r.time.size else math.nan
        print(
            f"nu = {nu:g}: |e_z| < 1e-6 m from {reach:.3f} s; max |e_z| over [8, 10] s "
            f"{e[r.time >= 8.0].max():.1e} m"
        )


QUAD = slung.Plant(vehicle=slung.Vehicle(tilt=False))


def quadrotor() -> None:
    """[E12] Fixed rotors: the cascade and the baselines on the step, swing feedback on and
    off; the cascade's attitude gains; the geometric controller's attitude and servo gains."""
    runs = []
    for k_s in (2.0, 0.0):
        for name, ctrl in (
            ("robust (cascaded)", C(swing_gain=k_s)),
            ("adaptive (cascaded)", C(swing_gain=k_s, adaptive=A())),
            ("geometric", slung.Geometric(swing_gain=k_s)),
            ("pid", slung.Pid(swing_gain=k_s)),
        ):
            runs.append((f"{name}, k_s = {k_s:g}", run(ctrl, plant=QUAD)))
    table("12a. Fixed rotors (tilt = false), the step", runs)
    table(
        "12b. The cascade's attitude gains attitude_k",
        [
            (f"attitude_k = {k}", run(C(attitude_k=k), plant=QUAD))
            for k in (
                (2.0, 6.0, 50.0),
                (5.0, 15.0, 50.0),
                (8.0, 20.0, 60.0),
                (10.0, 25.0, 60.0),
                (12.0, 30.0, 60.0),
                (15.0, 30.0, 80.0),
                (15.0, 40.0, 60.0),
            )
        ],
    )
    lee = (8.81 / 0.082, 2.54 / 0.082)
    table(
        "12c. Geometric: attitude gains (k_R, k_Omega) and servo gain",
        [
            (
                f"k_R, k_Omega = {lee[0]:.1f}, {lee[1]:.1f} (Lee's)",
                run(slung.Geometric(k_r=lee[0], k_omega=lee[1]), plant=QUAD),
            ),
            ("k_R, k_Omega = 400, 28 (default)", run(slung.Geometric(), plant=QUAD)),
            ("servo_gain = 30", run(slung.Geometric(servo_gain=30.0), plant=QUAD)),
            ("servo_gain = 300", run(slung.Geometric(servo_gain=300.0), plant=QUAD)),
        ],
    )
    for name, ctrl in (("geometric", slung.Geometric()), ("pid", slung.Pid())):
        quad, tilting = run(ctrl, plant=QUAD), run(ctrl)
        print(
            f"{name} on the tilting vehicle (tilts held at zero) vs fixed rotors: largest "
            f"position difference {np.abs(quad.position - tilting.position).max():.1e} m, "
            f"largest |tilt| {np.abs(tilting.actuators[:, :8]).max():.1e} rad"
        )


SECTIONS: list[tuple[str, Callable[[], None]]] = [
    ("virtual_limits", virtual_limits),
    ("paper_preset", paper_preset),
    ("swing", swing),
    ("adaptive", adaptive),
    ("disturbances", disturbances),
    ("mass_models", mass_models),
    ("control_period", control_period),
    ("tuning", tuning),
    ("allocation", allocation),
    ("finite_time", finite_time),
    ("quadrotor", quadrotor),
]


def main(argv: list[str]) -> None:
    start = time.perf_counter()
    # The paper preset's TheoryWarning is expected (and shown once, in its section).
    warnings.filterwarnings("ignore", category=slung.TheoryWarning)
    print(f"slung {slung.__version__}: numbers for docs/control.md")
    print(f"defaults: {C()}")
    print(f"          {A()}")
    print(f"          {slung.Settings()}")
    for name, section in SECTIONS:
        if not argv or any(word in name for word in argv):
            section()
    print(f"\n(done in {time.perf_counter() - start:.1f} s)")


if __name__ == "__main__":
    main(sys.argv[1:])
