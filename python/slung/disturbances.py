"""Seeded disturbance generators (docs/spec.md §6): the schedules the Rust core consumes.

Every generator takes a seed, draws every random number from one
``numpy.random.default_rng(seed)`` in a documented order, and returns a
:class:`Generated`: the :class:`~slung.Disturbance` to pass to :func:`slung.simulate` and
the ``draws`` (every number drawn, and what was made of it), so a report can list them and a
run can be repeated exactly. The same seed gives the identical schedule on every platform
(numpy's PCG64 bit generator and its ``random``/``exponential``/``uniform`` methods are
stable across versions for a given seed).

All three kinds are accelerations D [m/s^2] applied as the force ``M * amplitude * D`` [N]
on the vehicle (world frame), with M the vehicle mass:

- ``constant``: ``D = scale * u``, ``u ~ U(0, 1)^3`` drawn once (paper: ``scale = (0.1,
  0.05, 0.025)``), applied from t = 0 on.
- ``pulses``: Poisson arrivals of the given rate on ``[start, end)``, each pulse lasting
  ``U(duration)`` seconds with per-axis magnitude ``magnitude * (2u - 1)``; overlapping
  pulses add (:meth:`slung.Schedule.pulses`).
- ``table``: a user-given piecewise-constant table (no random numbers).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from .errors import ParameterError
from .schedules import Disturbance, Schedule
from .wind import Wind

__all__ = [
    "DISTURBANCE_KINDS",
    "DisturbanceSpec",
    "Generated",
    "constant",
    "pulses",
    "table",
]

DisturbanceKind = Literal["none", "constant", "pulses", "table"]
DISTURBANCE_KINDS: tuple[str, ...] = ("none", "constant", "pulses", "table")

MAX_PULSES = 1e5
"""Most pulses a ``pulses`` disturbance may expect over its window (rate times window):
a bound on the time (a few seconds) and the memory (about 40 MB) that generating and
running them takes. The paper's rate, 0.5/s over 20 s, expects 10."""

PAPER_CONSTANT_SCALE = (0.1, 0.05, 0.025)
"""The paper's constant disturbance bounds per axis [m/s^2] (Simulation 3)."""


def _error(parameter: str, value: Any, expected: str, message: str | None = None) -> ParameterError:
    err = ParameterError(message or f"{parameter} = {value!r}: expected {expected}")
    err.parameter, err.value, err.expected = parameter, value, expected
    return err


def _check_mass_amplitude(mass: float, amplitude: float) -> tuple[float, float]:
    mass, amplitude = float(mass), float(amplitude)
    if not (np.isfinite(mass) and mass > 0):
        raise _error("mass", mass, "a vehicle mass > 0 [kg]")
    if not (np.isfinite(amplitude) and amplitude >= 0):
        raise _error("amplitude", amplitude, "a finite scale >= 0")
    return mass, amplitude


def _rng(seed: Any) -> np.random.Generator:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise _error("seed", seed, "an integer >= 0")
    return np.random.default_rng(int(seed))


@dataclass
class Generated:
    """A generated disturbance: ``disturbance`` for :func:`slung.simulate`, its force
    ``schedule`` [N], ``draws``, a JSON-ready record of every number drawn, and the run's
    ``wind`` (a scenario's, seeded for the run; None: still air)."""

    disturbance: Disturbance
    schedule: Schedule | None
    draws: dict[str, Any] = field(default_factory=dict)
    wind: Wind | None = None


def constant(
    seed: int,
    *,
    mass: float,
    scale: Sequence[float] = PAPER_CONSTANT_SCALE,
    amplitude: float = 1.0,
    start: float = 0.0,
) -> Generated:
    """A constant force ``M * amplitude * scale * u`` [N] from ``start`` [s] on.

    Draw order: ``u = rng.random(3)`` (one U(0, 1) number per axis x, y, z).
    ``draws`` holds ``u``, the acceleration ``D`` [m/s^2] (amplitude included) and the
    force [N].
    """
    mass, amplitude = _check_mass_amplitude(mass, amplitude)
    scale_a = np.asarray(scale, dtype=float)
    if scale_a.shape != (3,) or not np.all(np.isfinite(scale_a)):
        raise _error("scale", list(scale), "3 finite numbers [m/s^2]")
    u = _rng(seed).random(3)
    accel = amplitude * scale_a * u
    force = mass * accel
    schedule = Schedule.constant(force.tolist(), start=float(start))
    draws = {
        "kind": "constant",
        "seed": int(seed),
        "amplitude": amplitude,
        "scale_m_s2": scale_a.tolist(),
        "u": u.tolist(),
        "accel_m_s2": accel.tolist(),
        "force_n": force.tolist(),
    }
    return Generated(Disturbance(force=schedule), schedule, draws)


def pulses(
    seed: int,
    *,
    mass: float,
    rate: float = 0.5,
    duration: tuple[float, float] = (0.05, 0.3),
    magnitude: float = 5.0,
    start: float = 0.0,
    end: float = 20.0,
    amplitude: float = 1.0,
) -> Generated:
    """Intermittent pulses: Poisson arrivals (``rate`` [1/s]) on ``[start, end)`` [s].

    Draw order, pulse after pulse: the gap to the next arrival ``rng.exponential(1/rate)``
    (stop once the arrival time reaches ``end``), then its duration
    ``rng.uniform(*duration)`` [s], then ``u = rng.random(3)``; the pulse's acceleration is
    ``amplitude * magnitude * (2u - 1)`` [m/s^2] per axis, applied as ``M`` times that [N].
    Pulses that overlap add up. ``draws["pulses"]`` lists every pulse with all its numbers.
    At most :data:`MAX_PULSES` pulses may be expected (``rate * (end - start)``); building
    the schedule takes O(n log n) in their number.
    """
    mass, amplitude = _check_mass_amplitude(mass, amplitude)
    rate, magnitude, start, end = float(rate), float(magnitude), float(start), float(end)
    if not (np.isfinite(rate) and rate > 0):
        raise _error("rate", rate, "an arrival rate > 0 [1/s]")
    lo, hi = (float(v) for v in duration)
    if not (0 < lo <= hi and np.isfinite(hi)):
        raise _error("duration", list(duration), "[lo, hi] with 0 < lo <= hi [s]")
    if not (np.isfinite(magnitude) and magnitude >= 0):
        raise _error("magnitude", magnitude, "a magnitude >= 0 [m/s^2]")
    if not (np.isfinite(start) and np.isfinite(end) and start < end):
        raise _error("end", end, f"a time > start = {start} [s]")
    if rate * (end - start) > MAX_PULSES:
        raise _error(
            "rate",
            rate,
            f"at most {MAX_PULSES:.0e} expected pulses over the window: rate * (end - start) "
            f"<= {MAX_PULSES:.0e} (here {rate * (end - start):.3g})",
        )
    rng = _rng(seed)
    gaps, starts, durations, us = [], [], [], []
    t = start
    while True:
        gap = float(rng.exponential(1.0 / rate))
        t += gap
        if t >= end:
            break
        gaps.append(gap)
        starts.append(t)
        durations.append(float(rng.uniform(lo, hi)))
        us.append(rng.random(3))
    u_all = np.array(us).reshape(-1, 3)
    accel = amplitude * magnitude * (2.0 * u_all - 1.0)
    records: list[dict[str, Any]] = [
        {"gap_s": g, "start_s": s, "duration_s": d, "u": u, "accel_m_s2": a, "force_n": f}
        for g, s, d, u, a, f in zip(
            gaps, starts, durations, u_all.tolist(), accel.tolist(), (mass * accel).tolist()
        )
    ]
    draws = {
        "kind": "pulses",
        "seed": int(seed),
        "amplitude": amplitude,
        "rate_per_s": rate,
        "duration_s": [lo, hi],
        "magnitude_m_s2": magnitude,
        "window_s": [start, end],
        "last_gap_s": gap,
        "pulses": records,
    }
    if not records:
        return Generated(Disturbance(), None, draws)
    schedule = Schedule.pulses(
        [r["start_s"] for r in records],
        [r["duration_s"] for r in records],
        [r["force_n"] for r in records],
    )
    return Generated(Disturbance(force=schedule), schedule, draws)


def table(
    times: Sequence[float],
    values: Any,
    *,
    mass: float,
    quantity: Literal["acceleration", "force"] = "acceleration",
    amplitude: float = 1.0,
) -> Generated:
    """A user-given piecewise-constant disturbance: ``values[i]`` (3 numbers, x y z) holds
    from ``times[i]`` [s] to ``times[i+1]``; zero before ``times[0]``. ``quantity`` says
    whether values are accelerations [m/s^2] (multiplied by M) or forces [N]; either way
    they are multiplied by ``amplitude``."""
    mass, amplitude = _check_mass_amplitude(mass, amplitude)
    if quantity not in ("acceleration", "force"):
        raise _error("quantity", quantity, "'acceleration' or 'force'")
    t = np.asarray(times, dtype=float)
    v = np.asarray(values, dtype=float)
    if t.ndim != 1 or t.size == 0 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
        raise _error("times", list(times), "a non-empty, strictly increasing list of times [s]")
    if v.shape != (t.size, 3) or not np.all(np.isfinite(v)):
        raise _error("values", values, f"{t.size} rows of 3 finite numbers (x, y, z)")
    force = amplitude * (mass * v if quantity == "acceleration" else v)
    schedule = Schedule(t.tolist(), force.tolist(), name="disturbance")
    draws = {
        "kind": "table",
        "seed": None,
        "amplitude": amplitude,
        "quantity": quantity,
        "times_s": t.tolist(),
        "force_n": force.tolist(),
    }
    return Generated(Disturbance(force=schedule), schedule, draws)


@dataclass
class DisturbanceSpec:
    """What disturbance a scenario applies; :meth:`generate` makes it for one seed.

    Attributes:
        kind: ``"none"``, ``"constant"``, ``"pulses"`` or ``"table"``.
        scale: constant: per-axis bound [m/s^2] multiplying u ~ U(0, 1).
        rate: pulses: Poisson arrival rate [1/s].
        duration: pulses: [lo, hi] of the uniform pulse duration [s].
        magnitude: pulses: per-axis magnitude bound [m/s^2] (magnitude (2u - 1)).
        start, end: pulses: arrival window [s]; ``end=None`` means the run's duration.
        times, values, quantity: table: see :func:`table`.
    """

    kind: DisturbanceKind = "none"
    scale: tuple[float, float, float] = PAPER_CONSTANT_SCALE
    rate: float = 0.5
    duration: tuple[float, float] = (0.05, 0.3)
    magnitude: float = 5.0
    start: float = 0.0
    end: float | None = None
    times: tuple[float, ...] = ()
    values: tuple[tuple[float, float, float], ...] = ()
    quantity: Literal["acceleration", "force"] = "acceleration"

    def __post_init__(self) -> None:
        if self.kind not in DISTURBANCE_KINDS:
            raise _error("disturbance.kind", self.kind, ", ".join(DISTURBANCE_KINDS))
        self.scale = tuple(float(v) for v in self.scale)  # type: ignore[assignment]
        self.duration = tuple(float(v) for v in self.duration)  # type: ignore[assignment]
        self.times = tuple(float(v) for v in self.times)
        self.values = tuple(tuple(float(x) for x in row) for row in self.values)  # type: ignore[misc]

    @property
    def random(self) -> bool:
        """Whether the disturbance depends on the seed."""
        return self.kind in ("constant", "pulses")

    def generate(
        self, seed: int | None, *, mass: float, horizon: float, amplitude: float = 1.0
    ) -> Generated:
        """The disturbance for ``seed`` on a vehicle of ``mass`` [kg] over a run of
        ``horizon`` [s]."""
        if self.kind == "none":
            return Generated(Disturbance(), None, {"kind": "none", "seed": None})
        if self.kind == "table":
            return table(
                self.times, self.values, mass=mass, quantity=self.quantity, amplitude=amplitude
            )
        if seed is None:
            raise _error("seed", seed, f"an integer >= 0 (a {self.kind} disturbance is random)")
        if self.kind == "constant":
            return constant(seed, mass=mass, scale=self.scale, amplitude=amplitude)
        return pulses(
            seed,
            mass=mass,
            rate=self.rate,
            duration=self.duration,  # type: ignore[arg-type]
            magnitude=self.magnitude,
            start=self.start,
            end=horizon if self.end is None else self.end,
            amplitude=amplitude,
        )

    def to_dict(self) -> dict[str, Any]:
        """The keys that matter for this kind (as in a scenario file's [disturbance])."""
        d: dict[str, Any] = {"kind": self.kind}
        if self.kind == "constant":
            d["scale"] = list(self.scale)
        elif self.kind == "pulses":
            d.update(
                rate=self.rate,
                duration=list(self.duration),
                magnitude=self.magnitude,
                start=self.start,
            )
            if self.end is not None:
                d["end"] = self.end
        elif self.kind == "table":
            d.update(
                times=list(self.times),
                values=[list(r) for r in self.values],
                quantity=self.quantity,
            )
        return d
