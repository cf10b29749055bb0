"""Measures the figures docs/model.md §4 and §8 quote for the air and the cable, at the
full sizes of their bars (the tests in tests/test_air.py check them at smaller sizes).

- Steady wind: the robust controller without swing feedback holding (0, 0, 1) in 8 m/s
  along x with a payload drag area of 0.05 m^2: the largest distance from the hold point
  and the largest relative error of the payload's angle from vertical against
  atan(F_d / (m g)), from 15 s to 20 s.
- Dryden: the longitudinal component at V = 10 m/s, sigma_u = 1.5 m/s, L_u = 200 m over
  50 seeds x 3600 s: the mean sample variance against sigma_u^2 and the mean
  autocorrelation at lag L_u / V against sigma_u^2 / e.
- slack_recovery with each controller: status, the cable's events, the largest relative
  error of the slack payload's acceleration (differences of its logged velocity) against
  gravity plus drag, and the energy change over each re-tension's step.

Run: ``python scripts/air_bars.py`` (about a minute).
"""

from __future__ import annotations

import math

import numpy as np

import slung
from slung.scenarios import preset
from slung.wind import SAMPLE_STEP


def steady_wind() -> None:
    plant = slung.Plant(payload=slung.Payload(drag_area=0.05))
    result = slung.simulate(
        plant,
        slung.Controller.preset("robust").with_(swing_gain=0.0),
        reference=(0.0, 0.0, 1.0),
        settings=slung.Settings(duration=20.0),
        wind=slung.Wind.constant((8.0, 0.0, 0.0)),
    )
    late = result.t >= 15.0
    error = np.linalg.norm(result.position[late] - [0.0, 0.0, 1.0], axis=1).max()
    cable = result.payload_position[late] - result.position[late]
    angle = np.arccos(-cable[:, 2] / np.linalg.norm(cable, axis=1))
    drag = 0.5 * plant.air_density * plant.payload.drag_area * 8.0**2
    expected = math.atan(drag / (plant.payload.mass * plant.gravity))
    print(
        f"steady wind: status {result.status}, hold error <= {error:.2e} m (bar 0.05), "
        f"angle {np.degrees(expected):.3f} deg, worst relative error "
        f"{np.abs(angle / expected - 1).max():.2%} (bar 3 %)"
    )


def dryden() -> None:
    v, sigma, length, duration, seeds = 10.0, 1.5, 200.0, 3600.0, 50
    lag = round(length / v / SAMPLE_STEP)
    variance, correlation = [], []
    for seed in range(seeds):
        wind = slung.Wind.dryden(
            (v, 0.0, 0.0), sigma=(sigma, 1.0, 1.0), length_scale=(length, length, length), seed=seed
        )
        u = wind.schedule(duration)["values"][:-1, 0] - v
        u -= u.mean()
        variance.append(u.var())
        correlation.append(np.mean(u[:-lag] * u[lag:]))
    print(
        f"dryden ({seeds} seeds x {duration:.0f} s): mean variance "
        f"{np.mean(variance) / sigma**2 - 1:+.2%} of sigma^2 (bar 5 %), R(L/V) "
        f"{np.mean(correlation) / (sigma**2 * math.exp(-1)) - 1:+.2%} of sigma^2/e (bar 15 %)"
    )


def slack_recovery() -> None:
    sc = preset("slack_recovery")
    plant, dt = sc.plant, sc.settings.dt
    big_m, m, g = plant.vehicle.mass, plant.payload.mass, plant.gravity
    k = 0.5 * plant.air_density * plant.payload.drag_area
    for name in sc.controllers:
        r, _ = sc.run(name)
        vel = r.payload_velocity
        if r.cable_taut.all():
            print(
                f"slack_recovery/{name}: status {r.status}, the cable taut throughout "
                f"(minimum tension {r.tension.min():.2f} N)"
            )
            continue
        free = -k / m * np.linalg.norm(vel, axis=1)[:, None] * vel - [0.0, 0.0, g]
        slack = ~r.cable_taut
        inner = np.flatnonzero(slack[:-2] & slack[1:-1] & slack[2:]) + 1
        difference = (vel[inner + 1] - vel[inner - 1]) / (2 * dt)
        worst = (
            np.linalg.norm(difference - free[inner], axis=1) / np.linalg.norm(free[inner], axis=1)
        ).max()
        energy = (
            0.5 * big_m * (r.velocity**2).sum(1)
            + 0.5 * m * (vel**2).sum(1)
            + big_m * g * r.position[:, 2]
            + m * g * r.payload_position[:, 2]
        )
        print(
            f"slack_recovery/{name}: status {r.status}, slack for "
            f"{slack.sum() * dt:.3f} s, slack acceleration vs gravity + drag {worst:.1e}"
        )
        for e in r.cable_events:
            step = int(math.floor(e.time / dt))
            change = energy[step + 1] - energy[step]
            print(
                f"  t = {e.time:.6f} s: {'taut' if e.taut else 'slack'}, lost "
                f"{e.energy_lost:.4f} J, energy change over the step {change:+.4f} J"
            )


if __name__ == "__main__":
    steady_wind()
    dryden()
    slack_recovery()
