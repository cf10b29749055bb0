"""Smooth references (docs/references.md): minimum-jerk and minimum-snap paths through
points at given times, a circle, a figure-eight and a limited straight move, optionally
convolved with an input shaper. The core evaluates them (position, velocity,
acceleration, jerk, snap and heading at any time); a :class:`Trajectory` describes one
and checks its fields with the core's schema."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from . import _core
from .errors import parameter_error
from .schema import check, check_increasing, check_row_count, default, error, fields_under
from .shaping import Shaper, swing_mode

if TYPE_CHECKING:
    from .params import Plant
    from .sim import Control

__all__ = ["KINDS", "Trajectory"]

KINDS: tuple[str, ...] = ("min_jerk", "min_snap", "circle", "figure_eight", "profile")
"""The reference kinds a :class:`Trajectory` describes (``waypoints`` is
:class:`slung.Waypoints`)."""

_VECTORS = ("times", "positions", "yaws", "center", "start", "target")


def _field_default(kind: str, name: str) -> Any:
    return default(f"reference.{name}@{kind}")


@dataclass(frozen=True, init=False)
class Trajectory:
    """A smooth reference: its ``kind`` and its fields (the ``[reference]`` block of a
    scenario file), built by the class methods. ``to_dict()`` gives the block,
    :meth:`sample` evaluates it (in the core) and :attr:`final_position` is where it
    ends. The last point holds after the end, the first before the start."""

    kind: str
    fields: Mapping[str, Any]

    def __init__(self, kind: str, **fields: Any) -> None:
        if kind not in KINDS:
            raise parameter_error("reference.kind", kind, "one of " + ", ".join(map(repr, KINDS)))
        allowed = fields_under("reference", kind)
        checked: dict[str, Any] = {}
        for name, value in fields.items():
            if name not in allowed:
                keys = ", ".join(["kind", *allowed])
                err = error(f"reference.{name}", value, f"one of {keys}")
                err.args = (
                    f"unknown key 'reference.{name}' in [reference]: expected one of {keys}",
                )
                raise err
            if name == "shaper":
                checked[name] = _shaper(value)
            else:
                checked[name] = check(f"reference.{name}@{kind}", value)
        if "times" in checked:
            check_increasing("reference.times", checked["times"])
            count = len(checked["times"])
            check_row_count("reference.positions", len(checked.get("positions", ())), count)
            if checked.get("yaws"):
                check_row_count("reference.yaws", len(checked["yaws"]), count)
        object.__setattr__(self, "kind", kind)
        object.__setattr__(self, "fields", checked)

    # ------------------------------------------------------------------ constructors

    @classmethod
    def min_jerk(
        cls,
        times: Sequence[float],
        positions: Sequence[Sequence[float]],
        yaws: Sequence[float] | None = None,
        shaper: Shaper | None = None,
    ) -> Trajectory:
        """The path of least integrated squared jerk through ``positions`` [m] at
        ``times`` [s], at rest at both ends: quintic segments continuous up to their
        4th derivative. ``yaws`` [rad], one per time, are interpolated the same way
        (default: heading 0). ``shaper``: convolve the path with it."""
        return cls._polynomial("min_jerk", times, positions, yaws, shaper)

    @classmethod
    def min_snap(
        cls,
        times: Sequence[float],
        positions: Sequence[Sequence[float]],
        yaws: Sequence[float] | None = None,
        shaper: Shaper | None = None,
    ) -> Trajectory:
        """As :meth:`min_jerk`, of least integrated squared snap (Mellinger & Kumar,
        "Minimum snap trajectory generation and control for quadrotors", 2011): 7th-degree
        segments continuous up to their 6th derivative."""
        return cls._polynomial("min_snap", times, positions, yaws, shaper)

    @classmethod
    def _polynomial(
        cls,
        kind: str,
        times: Sequence[float],
        positions: Sequence[Sequence[float]],
        yaws: Sequence[float] | None,
        shaper: Shaper | None,
    ) -> Trajectory:
        fields: dict[str, Any] = {"times": times, "positions": positions}
        if yaws is not None:
            fields["yaws"] = yaws
        if shaper is not None:
            fields["shaper"] = shaper
        return cls(kind, **fields)

    @classmethod
    def circle(
        cls,
        center: Sequence[float],
        radius: float,
        period: float,
        yaw: float = _field_default("circle", "yaw"),
        ramp: float = _field_default("circle", "ramp"),
        phase: float = _field_default("circle", "phase"),
        start_time: float = _field_default("circle", "start_time"),
    ) -> Trajectory:
        """A horizontal circle anticlockwise (seen from above) about ``center`` [m] of
        ``radius`` [m], one lap every ``period`` [s] at full speed, starting at rest at
        ``center + radius (cos, sin)(phase)`` [rad] at ``start_time`` [s]; the speed rises
        smoothly over ``ramp`` [s] (default 4 s). ``yaw`` [rad] is held."""
        return cls(
            "circle",
            center=center,
            radius=radius,
            period=period,
            yaw=yaw,
            ramp=ramp,
            phase=phase,
            start_time=start_time,
        )

    @classmethod
    def figure_eight(
        cls,
        center: Sequence[float],
        radius: float,
        period: float,
        yaw: float = _field_default("figure_eight", "yaw"),
        ramp: float = _field_default("figure_eight", "ramp"),
        phase: float = _field_default("figure_eight", "phase"),
        start_time: float = _field_default("figure_eight", "start_time"),
    ) -> Trajectory:
        """A horizontal figure-eight (Gerono's lemniscate) about ``center`` [m]:
        ``center + (radius sin θ, radius/2 sin 2θ, 0)``, ``2 radius`` wide along x, one
        lap every ``period`` [s] at full speed, starting at rest at the crossing (phase
        0) at ``start_time`` [s]; the speed rises smoothly over ``ramp`` [s]. ``yaw``
        [rad] is held."""
        return cls(
            "figure_eight",
            center=center,
            radius=radius,
            period=period,
            yaw=yaw,
            ramp=ramp,
            phase=phase,
            start_time=start_time,
        )

    @classmethod
    def profile(
        cls,
        start: Sequence[float],
        target: Sequence[float],
        v_max: float = _field_default("profile", "v_max"),
        a_max: float = _field_default("profile", "a_max"),
        j_max: float = _field_default("profile", "j_max"),
        start_time: float = _field_default("profile", "start_time"),
        yaw: float = _field_default("profile", "yaw"),
        shaper: Shaper | None = None,
    ) -> Trajectory:
        """A straight rest-to-rest move from ``start`` to ``target`` [m] at
        ``start_time`` [s], as fast as its speed ``v_max`` [m/s], acceleration ``a_max``
        [m/s^2] and jerk ``j_max`` [m/s^3] allow along the path (the jerk-limited
        "S-curve"). With a ``shaper`` the limits bound the shaped move."""
        fields: dict[str, Any] = {
            "start": start,
            "target": target,
            "v_max": v_max,
            "a_max": a_max,
            "j_max": j_max,
            "start_time": start_time,
            "yaw": yaw,
        }
        if shaper is not None:
            fields["shaper"] = shaper
        return cls("profile", **fields)

    @classmethod
    def swing_aware(
        cls,
        start: Sequence[float],
        target: Sequence[float],
        control: Control = None,
        plant: Plant | None = None,
        *,
        method: str = "zv",
        v_max: float = _field_default("profile", "v_max"),
        a_max: float = _field_default("profile", "a_max"),
        j_max: float = _field_default("profile", "j_max"),
        start_time: float = _field_default("profile", "start_time"),
        yaw: float = _field_default("profile", "yaw"),
    ) -> Trajectory:
        """A :meth:`profile` move shaped for the payload's swing mode as the closed loop
        of ``control`` on ``plant`` sees it (:func:`slung.shaping.swing_mode`; one run)
        with the shaper ``method`` (``"zv"``, ``"zvd"`` or ``"ei"``)."""
        mode = swing_mode(control, plant)
        shaper = Shaper(method, mode.frequency, mode.damping)  # type: ignore[arg-type]
        return cls.profile(start, target, v_max, a_max, j_max, start_time, yaw, shaper)

    @classmethod
    def from_dict(cls, block: Mapping[str, Any]) -> Trajectory:
        """A trajectory from a ``[reference]`` block with its ``kind`` (a shaper as a
        table)."""
        fields = {k: v for k, v in block.items() if k != "kind"}
        if isinstance(fields.get("shaper"), Mapping):
            fields["shaper"] = Shaper(**fields["shaper"])
        elif "shaper" in fields and fields["shaper"] is None:
            del fields["shaper"]
        return cls(str(block.get("kind")), **fields)

    # ------------------------------------------------------------------ use

    @property
    def shaper(self) -> Shaper | None:
        return self.fields.get("shaper")

    def to_dict(self) -> dict[str, Any]:
        """The ``[reference]`` block: ``{"kind": ..., ...}``."""
        out: dict[str, Any] = {"kind": self.kind}
        for name, value in self.fields.items():
            if name == "shaper":
                out[name] = value.to_dict()
            elif name in _VECTORS:
                out[name] = [list(v) if isinstance(v, tuple) else v for v in value]
            else:
                out[name] = value
        return out

    def sample(self, times: Any) -> dict[str, np.ndarray]:
        """The reference at ``times`` [s], as the controller sees it: ``position`` [m],
        ``velocity`` [m/s], ``acceleration`` [m/s^2], ``jerk`` [m/s^3], ``snap``
        [m/s^4] (N, 3), ``yaw`` [rad], ``yaw_rate`` [rad/s], ``yaw_acceleration``
        [rad/s^2] (N,)."""
        t = np.ascontiguousarray(np.atleast_1d(np.asarray(times, dtype=float)))
        return _core.reference_samples(self.to_dict(), t)

    def final_position(self, duration: float) -> tuple[float, float, float]:
        """Where the reference is at the end of a run of ``duration`` [s] (its last
        point, once it has ended): the target of its metrics."""
        p = self.sample([duration])["position"][0]
        return (float(p[0]), float(p[1]), float(p[2]))


def _shaper(value: Any) -> Shaper:
    if isinstance(value, Shaper):
        return value
    raise parameter_error("reference.shaper", value, "a slung.Shaper")
