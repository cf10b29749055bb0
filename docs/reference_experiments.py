"""Produces the numbers quoted in docs/references.md.

Run from the repository root, with the package installed (``pip install -e .``)::

    python docs/reference_experiments.py           # every section, about a minute
    python docs/reference_experiments.py length    # only the sections whose name contains a word

Every run is deterministic (no random input). Unless a line says otherwise, a step run is
the paper's scenario 1 (from rest at the origin with attitude (0.3, 0.4, 0.5) rad to
(3, 2, 1) m, 20 s) with the default robust FT-MSSC.

Columns of the step tables:
    delivered  from when every axis stays within 2 % of its step and the payload within
               1 deg (slung.metrics.delivery_time) [s]
    peak       largest |theta_x| or |theta_y| [deg]
    v_ref      largest reference speed along the path [m/s]
    a_ref      largest reference acceleration along the path [m/s^2]
    ends       when the reference reaches its target [s]
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable

import numpy as np

import slung
from slung.metrics import delivery_time
from slung.scenarios import preset
from slung.shaping import Mode, Shaper, identify_modes, swing_mode

TARGET = (3.0, 2.0, 1.0)
ORIGIN = (0.0, 0.0, 0.0)


def fly(
    reference: slung.Waypoints | slung.Trajectory,
    control: slung.Controller | None = None,
    plant: slung.Plant | None = None,
    duration: float = 20.0,
) -> slung.Result:
    return slung.simulate(
        plant,
        control or slung.Controller(),
        reference=reference,
        initial=slung.paper_initial(),
        settings=slung.Settings(duration=duration),
        raise_on_failure=False,
    )


def ends(r: slung.Result) -> float:
    """When the reference comes to rest at its target for good [s]."""
    moving = np.flatnonzero(
        (np.abs(r.reference - TARGET).max(axis=1) > 0)
        | (np.abs(r.reference_velocity).max(axis=1) > 0)
    )
    return float(r.t[moving[-1] + 1]) if moving.size else 0.0


def step_row(name: str, r: slung.Result) -> None:
    delivered = delivery_time(r.t, r.position, r.swing, ORIGIN, TARGET)
    peak = np.degrees(np.abs(r.swing)).max()
    v = np.linalg.norm(r.reference_velocity, axis=1).max()
    a = np.linalg.norm(r.reference_acceleration, axis=1).max()
    print(
        f"  {name:44s} delivered {delivered:6.3f}  peak {peak:5.2f}  v_ref {v:5.3f}  "
        f"a_ref {a:5.3f}  ends {ends(r):6.3f}  {r.status}"
    )


def modes() -> None:
    print("[R1] The swing mode as the closed loop sees it (release from rest, matrix pencil)")
    for amp in (2.0, 5.0, 10.0):
        found = identify_modes(amplitude=math.radians(amp))
        text = ", ".join(
            f"omega_n {m.frequency:.3f} rad/s, zeta {m.damping:.3f} "
            f"(omega_d {m.damped_frequency:.3f})"
            for m in found
        )
        print(f"  default loop, released from {amp:4.1f} deg: {text}")
    for order in (4, 6):
        found = identify_modes(order=order)
        print(f"  order {order}: " + ", ".join(f"{m.frequency:.3f}/{m.damping:.3f}" for m in found))
    held = swing_mode(slung.Controller(swing_gain=0.0))
    print(
        f"  swing feedback off (k_s = 0): omega_n {held.frequency:.3f}, zeta {held.damping:.4f}; "
        f"sqrt(g/l) = {math.sqrt(9.81):.3f}; vehicle free sqrt((M+m)g/(M l)) = "
        f"{math.sqrt(6 * 9.81 / 5):.3f}"
    )
    for ks in (1.0, 4.0):
        m = swing_mode(slung.Controller(swing_gain=ks))
        print(f"  k_s = {ks:g}: omega_n {m.frequency:.3f}, zeta {m.damping:.3f}")
    # The loop's linear part: Q_i = 1, nu = 0, level 3 instantaneous, the vehicle tracking
    # its acceleration demand; (e, d) = (tracking error, offset beyond the quasi-static):
    # (s^2 + w0^2)(s^2 + k2 s + k1 k2) + k2 k_s s^2 = 0.
    k1, k2, ks, w0 = 2.0, 6.0, 2.0, math.sqrt(9.81)
    poly = np.polymul([1, 0, w0**2], [1, k2, k1 * k2]) + np.array([0, 0, k2 * ks, 0, 0])
    roots = [r for r in np.roots(poly) if r.imag > 0]
    print(
        "  linear part of the loop (Q = 1, nu = 0): "
        + ", ".join(f"omega_n {abs(r):.3f}, zeta {-r.real / abs(r):.3f}" for r in roots)
    )


def delivery() -> None:
    mode = swing_mode()
    print(
        "[R2] Delivering the step (ZV/ZVD/EI tuned to omega_n "
        f"{mode.frequency:.3f}, zeta {mode.damping:.3f})"
    )
    step_row("step (waypoints, the paper's)", fly(slung.Waypoints.hold(TARGET)))
    zv = Shaper.zv(mode).impulses
    stair = slung.Waypoints(
        zv.times, [tuple(np.cumsum(zv.amplitudes)[i] * np.array(TARGET)) for i in range(2)]
    )
    step_row("ZV-shaped step (a staircase of waypoints)", fly(stair))
    step_row("profile, unshaped", fly(slung.Trajectory.profile(ORIGIN, TARGET, j_max=30.0)))
    for method in ("zv", "zvd", "ei"):
        shaper = Shaper(method, mode.frequency, mode.damping)  # type: ignore[arg-type]
        tr = slung.Trajectory.profile(ORIGIN, TARGET, j_max=30.0, shaper=shaper)
        for name in ("robust", "adaptive"):
            step_row(f"profile, {method.upper()}, {name}", fly(tr, slung.Controller.preset(name)))
        # The same shaper on a base move that accelerates at 1.5 m/s^2 (shaped peak lower).
        peak = max(shaper.impulses.amplitudes)
        base = slung.Trajectory.profile(
            ORIGIN, TARGET, a_max=1.5 * peak, j_max=30.0 * peak, shaper=shaper
        )
        step_row(f"profile, {method.upper()}, base at 1.5 m/s^2", fly(base))
    for a in (1.2, 1.35, 1.5, 1.8):
        tr = slung.Trajectory.profile(ORIGIN, TARGET, a_max=a, j_max=30.0, shaper=Shaper.zv(mode))
        step_row(f"profile, ZV, a_max {a:g}", fly(tr))
    for j in (15.0, 30.0, 60.0):
        tr = slung.Trajectory.profile(ORIGIN, TARGET, j_max=j, shaper=Shaper.zv(mode))
        step_row(f"profile, ZV, j_max {j:g}", fly(tr))
    shipped = preset("step_shaped")
    r, _ = shipped.run("robust")
    step_row("shipped step_shaped, robust", r)
    after = fly(slung.Trajectory.profile(ORIGIN, TARGET, j_max=30.0, shaper=Shaper.zv(mode)))
    post = after.t >= ends(after)
    fitted = _fit(after.t[post], after.swing[post, 1])
    print(
        "  ZV profile, swing after the reference ends: "
        + ", ".join(
            f"omega_n {m.frequency:.2f} zeta {m.damping:.2f} amplitude {a:.3f} deg"
            for m, a in fitted
        )
    )
    second = identify_modes()[1]
    print(
        f"  a ZV shaper for the second mode ({second.frequency:.3f}, {second.damping:.3f}) would "
        f"add {Shaper.zv(second).duration:.3f} s; the swing shaper's largest impulse "
        f"{max(Shaper.zv(Mode(2.45, 0.27)).impulses.amplitudes):.4f}"
    )


def _fit(t: np.ndarray, y: np.ndarray, order: int = 4) -> list[tuple[Mode, float]]:
    """Modes and amplitudes [deg] of a free response (matrix pencil on 20 ms samples)."""
    from slung.shaping import _pencil_poles

    step = 0.02
    k = round(step / (t[1] - t[0]))
    samples = y[::k]
    poles = _pencil_poles(samples, step, order)
    z = np.exp(poles * step)
    basis = np.vander(z, len(samples), increasing=True).T
    c = np.linalg.lstsq(basis, samples.astype(complex), rcond=None)[0]
    return [
        (Mode(abs(p), -p.real / abs(p)), float(np.degrees(2 * abs(ci))))
        for p, ci in zip(poles, c)
        if p.imag > 0
    ]


def length() -> None:
    nominal = swing_mode()
    shapers = {m: Shaper(m, nominal.frequency, nominal.damping) for m in ("zv", "zvd", "ei")}  # type: ignore[arg-type]
    print("[R3] Cable length the shapers tolerate (tuned at l = 1 m)")
    print(
        "  l [m]  mode omega_n/zeta   residual (linear mode): ZV     ZVD    EI   |  "
        "simulated: ZV     ZVD    EI"
    )
    lengths = (0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.8, 2.0)
    bands: dict[tuple[str, float], list[float]] = {(m, v): [] for m in shapers for v in (0.05, 0.1)}
    for cable in lengths:
        plant = slung.Plant(payload=slung.Payload(length=cable))
        m = swing_mode(plant=plant)
        linear = {k: s.residual(m) for k, s in shapers.items()}
        plain = _residual_swing(plant, None)
        simulated = {k: _residual_swing(plant, s) / plain for k, s in shapers.items()}
        for (k, tolerated), inside in bands.items():
            if simulated[k] <= tolerated:
                inside.append(cable)
        print(
            f"  {cable:4.2f}   {m.frequency:5.3f}/{m.damping:5.3f}          "
            + "  ".join(f"{linear[k]:6.3f}" for k in shapers)
            + "   |          "
            + "  ".join(f"{simulated[k]:6.3f}" for k in shapers)
        )
    for (k, tolerated), inside in bands.items():
        print(
            f"  {k.upper()}: simulated residual <= {tolerated:.0%} of the unshaped move's for "
            f"l in {inside}"
        )


def _residual_swing(plant: slung.Plant, shaper: Shaper | None) -> float:
    """Largest |theta_y| [deg] over 2 s starting 1.5 s after the move ends (the fast,
    well-damped mode has died out by then), the step profile from the payload at rest."""
    tr = slung.Trajectory.profile(ORIGIN, TARGET, j_max=30.0, shaper=shaper)
    r = slung.simulate(
        plant,
        slung.Controller(),
        reference=tr,
        settings=slung.Settings(duration=14.0),
        raise_on_failure=False,
    )
    t_end = ends(r)
    window = (r.t >= t_end + 1.5) & (r.t <= t_end + 3.5)
    return float(np.degrees(np.abs(r.swing[window, 1])).max())


def tracking() -> None:
    print("[R4] Tracking a circle (centre (0, 0, 1), radius 1.5 m, 6 s a lap, 4 s ramp)")
    circle = slung.Trajectory.circle((0.0, 0.0, 1.0), 1.5, 6.0, ramp=4.0)
    start = tuple(circle.sample([0.0])["position"][0])
    t = np.arange(0.0, 16.0, 0.01)
    dense = slung.Waypoints(t, circle.sample(t)["position"])
    for name, ref in (("the circle", circle), ("its positions every 10 ms as waypoints", dense)):
        r = slung.simulate(
            control=slung.Controller(),
            reference=ref,
            initial=slung.Initial(position=start),
            settings=slung.Settings(duration=16.0),
        )
        steady = r.t >= 8.0
        err = np.linalg.norm(r.position - circle.sample(r.t)["position"], axis=1)
        theta_x, theta_y = r.swing[:, 0], r.swing[:, 1]
        plain = 2.0 * np.hypot(np.sin(theta_y), np.sin(theta_x) * np.cos(theta_y))
        print(
            f"  {name:40s} RMS error over t >= 8 s {np.sqrt(np.mean(err[steady] ** 2)):.4f} m, "
            f"peak swing {np.degrees(np.abs(r.swing[steady])).max():5.2f} deg, mean |swing "
            f"feedback| {np.linalg.norm(r.swing_feedback[steady], axis=1).mean():.4f} m/s "
            f"(k_s l |r_xy| {plain[steady].mean():.4f})"
        )


def washout() -> None:
    print("[R5] The washout: hover, payload released from 10 deg")
    for ks, tau in ((0.0, 0.0), (2.0, 0.0), (2.0, 1.0), (2.0, 2.0), (2.0, 5.0)):
        r = slung.simulate(
            control=slung.Controller(swing_gain=ks, swing_washout=tau),
            reference=(0.0, 0.0, 0.0),
            initial=slung.Initial(swing=(0.0, math.radians(10.0))),
            settings=slung.Settings(duration=12.0),
        )
        late = r.t >= 8.0
        print(
            f"  k_s {ks:g}, tau {tau:g} s: swing after 8 s "
            f"{np.degrees(np.abs(r.swing[late])).max():.4f} deg, largest vehicle excursion "
            f"{np.abs(r.position[:, 0]).max():.4f} m"
        )
    r = fly(preset("step_shaped").reference, slung.Controller(swing_washout=5.0))
    step_row("step_shaped, robust with a 5 s washout", r)


SECTIONS: dict[str, Callable[[], None]] = {
    "modes": modes,
    "delivery": delivery,
    "length": length,
    "tracking": tracking,
    "washout": washout,
}


def main(argv: list[str]) -> None:
    start = time.perf_counter()
    for name, section in SECTIONS.items():
        if not argv or any(word in name for word in argv):
            section()
            print()
    print(f"done in {time.perf_counter() - start:.1f} s")


if __name__ == "__main__":
    main(sys.argv[1:])
