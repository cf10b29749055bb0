"""Schedules of time (disturbances, open-loop inputs) and waypoints. Each checks its
fields at construction with the core's rules (:mod:`slung.schema`)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .errors import parameter_error
from .schema import check, check_increasing, check_row_count


@dataclass
class Schedule:
    """A piecewise-constant signal: ``values[i]`` holds from ``times[i]`` [s] until
    ``times[i+1]``; before ``times[0]`` the signal is zero. ``values`` is (k, width).
    ``name`` is the schedule's path in errors (e.g. ``disturbance.force``)."""

    times: tuple[float, ...]
    values: tuple[tuple[float, ...], ...]

    def __init__(
        self, times: Sequence[float] | np.ndarray, values: Any, name: str = "schedule"
    ) -> None:
        self.times = check("disturbance.force.times", times, f"{name}.times")
        if isinstance(values, np.ndarray) and values.ndim == 1 and len(self.times) == 1:
            values = values.reshape(1, -1)
        self.values = check("disturbance.force.values", values, f"{name}.values")
        check_increasing(f"{name}.times", self.times)
        check_row_count(f"{name}.values", len(self.values), len(self.times))

    @classmethod
    def constant(
        cls, value: Sequence[float], start: float = 0.0, name: str = "schedule"
    ) -> Schedule:
        """``value`` from ``start`` [s] on."""
        return cls([start], [value], name=name)

    @classmethod
    def pulses(cls, starts: Sequence[float], durations: Sequence[float], values: Any) -> Schedule:
        """The sum of rectangular pulses: pulse i adds ``values[i]`` over
        [starts[i], starts[i] + durations[i]). Overlapping pulses add up: each row is the
        correctly rounded sum of the pulses active then (where at most two overlap, the
        plain floating-point sum). O(n log n) in the number of pulses n."""
        v = np.atleast_2d(np.asarray(values, dtype=float))
        width = v.shape[1] if v.size else 3
        start = np.asarray(starts, dtype=float)
        end = start + np.asarray(durations, dtype=float)
        edges, index = np.unique(np.concatenate([[0.0], start, end]), return_inverse=True)
        n = len(start)
        # Exact sums: every value is an integer multiple of 2^lowest (Python integers).
        mantissa, exponent = np.frexp(v)
        mantissa = np.ldexp(mantissa, 53).astype(np.int64)
        exponent = exponent.astype(np.int64) - 53
        lowest = int(exponent.min()) if v.size else 0
        scaled = np.empty(v.shape, dtype=object)
        for k in range(width):
            pairs = zip(mantissa[:, k].tolist(), (exponent[:, k] - lowest).tolist())
            scaled[:, k] = [m << e for m, e in pairs]
        steps = np.zeros((len(edges), width), dtype=object)
        np.add.at(steps, index[1 : 1 + n], scaled)
        np.subtract.at(steps, index[1 + n :], scaled)
        totals = np.cumsum(steps, axis=0).tolist()
        rows = np.array([[math.ldexp(float(x), lowest) for x in row] for row in totals])
        return cls(edges, rows)

    @property
    def width(self) -> int:
        return len(self.values[0]) if self.values else 0

    def at(self, t: float) -> np.ndarray:
        """The value in force at time ``t`` [s]."""
        i = int(np.searchsorted(self.times, t, side="right"))
        if i == 0:
            return np.zeros(self.width)
        return np.array(self.values[i - 1])

    def to_dict(self) -> dict[str, Any]:
        return {"times": list(self.times), "values": [list(r) for r in self.values]}


def _force_schedule(name: str, value: Any) -> Schedule | None:
    """A disturbance schedule, or a plain 3-vector as a constant from t = 0 on."""
    if value is None or isinstance(value, Schedule):
        return value
    try:
        vector = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        vector = None
    if vector is not None and vector.shape == (3,) and not isinstance(value, (str, bytes)):
        return Schedule.constant(value, name=name)
    raise parameter_error(
        name, value, "a slung.Schedule of (x, y, z) rows, or 3 numbers (constant)"
    )


@dataclass
class Disturbance:
    """External disturbances on the vehicle: ``force`` [N] in the world frame and
    ``torque`` [N m] in the body frame, each a 3-wide :class:`Schedule`, a plain 3-vector
    (a constant from t = 0 on) or None."""

    force: Schedule | None = None
    torque: Schedule | None = None

    def __post_init__(self) -> None:
        self.force = _force_schedule("disturbance.force", self.force)
        self.torque = _force_schedule("disturbance.torque", self.torque)

    def to_dict(self) -> dict[str, Any]:
        empty: dict[str, list[Any]] = {"times": [], "values": []}
        return {
            "force": self.force.to_dict() if self.force else empty,
            "torque": self.torque.to_dict() if self.torque else empty,
        }


@dataclass
class Waypoints:
    """Reference positions [m] and ZYX attitudes [rad], each held from its time [s] on
    (the first one also before its time)."""

    times: tuple[float, ...]
    positions: tuple[tuple[float, float, float], ...]
    attitudes: tuple[tuple[float, float, float], ...] | None = None

    def __init__(
        self,
        times: Sequence[float],
        positions: Sequence[Sequence[float]],
        attitudes: Sequence[Sequence[float]] | None = None,
    ) -> None:
        self.times = check("reference.times@waypoints", times)
        self.positions = check("reference.positions@waypoints", positions)
        self.attitudes = (
            None if attitudes is None else check("reference.attitudes@waypoints", attitudes)
        )
        check_increasing("reference.times", self.times)
        check_row_count("reference.positions", len(self.positions), len(self.times))
        if self.attitudes is not None:
            check_row_count("reference.attitudes", len(self.attitudes), len(self.times))

    @classmethod
    def hold(cls, position: Sequence[float], yaw: float = 0.0) -> Waypoints:
        """One target from t = 0 on (a step), level, with heading ``yaw`` [rad]."""
        return cls([0.0], [position], [(0.0, 0.0, yaw)])

    def to_dict(self) -> dict[str, Any]:
        return {
            "kind": "waypoints",
            "times": list(self.times),
            "positions": [list(p) for p in self.positions],
            "attitudes": [] if self.attitudes is None else [list(a) for a in self.attitudes],
        }
