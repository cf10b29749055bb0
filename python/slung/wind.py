"""Wind models (docs/model.md §8): the air's velocity w(t) [m/s] in the world frame, which
the vehicle's linear drag and the payload's quadratic drag act against. A model becomes,
once per run, a schedule of samples that the Rust core interpolates linearly at every RK4
stage (no Python call per step); :meth:`Wind.velocities` gives exactly the values a run
sees, through the same schedule and the core's interpolation. Controllers do not know the
wind.

- :meth:`Wind.constant`: a constant wind.
- :meth:`Wind.gust`: a (1 - cos) gust, ``w = amplitude (1 - cos(2 pi (t - start) /
  duration)) / 2`` during ``[start, start + duration]``, zero outside; sampled at
  :data:`SAMPLE_STEP` (at least 64 intervals over the gust).
- :meth:`Wind.dryden`: Dryden turbulence about a mean wind, the shaping filters of
  MIL-F-8785C (its low-altitude length scales and intensities as presets), generated at
  :data:`SAMPLE_STEP` by the core's exact discrete filters.

Draw order of the turbulence (one ``numpy.random.default_rng(seed)``): a single
``rng.standard_normal((N, 5))`` for the N samples 0, h, 2h, ... of a run; in each row
the longitudinal draw, then the lateral filter's two, then the vertical filter's two; row
0 draws the filters' first states from their stationary distributions, row k the step
to sample k. A longer horizon extends the same draws: its first samples equal a shorter
one's.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any, Literal

import numpy as np

from . import _core
from .errors import parameter_error

__all__ = [
    "AIRSPEED_FLOOR",
    "INTENSITIES",
    "SAMPLE_STEP",
    "Wind",
    "low_altitude_turbulence",
]

SAMPLE_STEP = 0.01
"""Step of the turbulence and gust schedules [s] (100 Hz)."""

AIRSPEED_FLOOR = 1.0
"""Least airspeed of the frozen-turbulence conversion [m/s]: a mean wind slower than this
(or none) converts the turbulence's spatial scales at this speed."""

FOOT = 0.3048
KNOT = 1852.0 / 3600.0

INTENSITIES: dict[str, float] = {"light": 15.0, "moderate": 30.0, "severe": 45.0}
"""MIL-F-8785C's wind speed at 20 ft, W20 [kt], of each turbulence intensity."""

ALTITUDE_RANGE = (10.0 * FOOT, 1000.0 * FOOT)
"""The low-altitude model's range of altitudes [m] (10 ft to 1000 ft); altitudes outside
are clamped to it."""

DEFAULT_ALTITUDE = ALTITUDE_RANGE[0]
"""Altitude of the presets unless given [m]: the model's lowest (a small multirotor flies
below it)."""

Kind = Literal["constant", "gust", "dryden"]
_MIN_GUST_INTERVALS = 64


def low_altitude_turbulence(
    altitude: float, intensity: str
) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """MIL-F-8785C's low-altitude intensities (sigma_u, sigma_v, sigma_w) [m/s] and length
    scales (L_u, L_v, L_w) [m] at ``altitude`` [m] (clamped to :data:`ALTITUDE_RANGE`) for
    ``intensity`` (light, moderate, severe): with h in ft, L_w = h,
    L_u = L_v = h / (0.177 + 0.000823 h)^1.2, sigma_w = 0.1 W20,
    sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4."""
    h = min(max(altitude, ALTITUDE_RANGE[0]), ALTITUDE_RANGE[1]) / FOOT
    base = 0.177 + 0.000823 * h
    sigma_w = 0.1 * INTENSITIES[intensity] * KNOT
    sigma_u = sigma_w / base**0.4
    length_u = h / base**1.2 * FOOT
    return (sigma_u, sigma_u, sigma_w), (length_u, length_u, h * FOOT)


def _vector(name: str, value: Any, rule: str, ok: Any) -> tuple[float, float, float]:
    try:
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        v = np.zeros(0)
    if isinstance(value, (str, bytes)) or v.shape != (3,) or not bool(np.all(ok(v))):
        raise parameter_error(name, value, f"3 numbers (x, y, z), each {rule}")
    return (float(v[0]), float(v[1]), float(v[2]))


def _number(name: str, value: Any, rule: str, ok: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise parameter_error(name, value, rule)
    x = float(value)
    if not (math.isfinite(x) and ok(x)):
        raise parameter_error(name, value, rule)
    return x


def _finite(v: Any) -> Any:
    return np.isfinite(v)


def _positive(x: float) -> bool:
    return x > 0


def _any(x: float) -> bool:
    return True


@dataclass(frozen=True)
class Wind:
    """A wind model; build one with :meth:`constant`, :meth:`gust` or :meth:`dryden` and
    pass it as ``simulate(..., wind=...)``.

    Attributes:
        kind: ``"constant"``, ``"gust"`` or ``"dryden"``.
        mean: constant and dryden: the (mean) wind (x, y, z) [m/s], world frame.
        amplitude: gust: the peak wind (x, y, z) [m/s].
        start, duration: gust: when it begins and how long it lasts [s].
        sigma: dryden: explicit intensities (sigma_u, sigma_v, sigma_w) [m/s], or None.
        intensity: dryden: the preset (light, moderate, severe) when ``sigma`` is None.
        length_scale: dryden: explicit (L_u, L_v, L_w) [m], or None (the preset's).
        altitude: dryden: altitude of the presets [m], clamped to 10..1000 ft.
        airspeed: dryden: airspeed V of the frozen-turbulence conversion [m/s]; None:
            |mean|, at least :data:`AIRSPEED_FLOOR`.
        seed: dryden: the seed of its random draws.
    """

    kind: Kind
    mean: tuple[float, float, float] = (0.0, 0.0, 0.0)
    amplitude: tuple[float, float, float] = (0.0, 0.0, 0.0)
    start: float = 0.0
    duration: float = 1.0
    sigma: tuple[float, float, float] | None = None
    intensity: str | None = None
    length_scale: tuple[float, float, float] | None = None
    altitude: float = DEFAULT_ALTITUDE
    airspeed: float | None = None
    seed: int = 0

    @classmethod
    def constant(cls, velocity: Sequence[float]) -> Wind:
        """A constant wind ``velocity`` (x, y, z) [m/s], world frame."""
        return cls("constant", mean=velocity)  # type: ignore[arg-type]

    @classmethod
    def gust(cls, amplitude: Sequence[float], start: float, duration: float) -> Wind:
        """A (1 - cos) gust peaking at ``amplitude`` (x, y, z) [m/s] half-way through
        ``[start, start + duration]`` [s]; still air before and after."""
        return cls("gust", amplitude=amplitude, start=start, duration=duration)  # type: ignore[arg-type]

    @classmethod
    def dryden(
        cls,
        mean: Sequence[float] = (0.0, 0.0, 0.0),
        *,
        sigma: Sequence[float] | None = None,
        intensity: str | None = None,
        length_scale: Sequence[float] | None = None,
        altitude: float = DEFAULT_ALTITUDE,
        airspeed: float | None = None,
        seed: int = 0,
    ) -> Wind:
        """Dryden turbulence about the ``mean`` wind (x, y, z) [m/s].

        The longitudinal component u lies along the mean wind's horizontal direction
        (world x when it has none), the lateral v 90 degrees to its left, the vertical w
        up. Intensities: ``sigma`` (sigma_u, sigma_v, sigma_w) [m/s] or the preset
        ``intensity`` (light, moderate, severe; default moderate) at ``altitude`` [m];
        length scales: ``length_scale`` (L_u, L_v, L_w) [m] or the preset's at
        ``altitude`` (see :func:`low_altitude_turbulence`). ``airspeed`` [m/s] converts
        the spatial scales to time (frozen turbulence); default |mean|, at least
        :data:`AIRSPEED_FLOOR`. ``seed``: see the module's draw order.
        """
        return cls(
            "dryden",
            mean=mean,  # type: ignore[arg-type]
            sigma=sigma,  # type: ignore[arg-type]
            intensity=intensity,
            length_scale=length_scale,  # type: ignore[arg-type]
            altitude=altitude,
            airspeed=airspeed,
            seed=seed,
        )

    def __post_init__(self) -> None:
        """Checks every field (whichever way the wind was made) and normalises it."""
        if self.kind not in ("constant", "gust", "dryden"):
            raise parameter_error("wind.kind", self.kind, "constant, gust or dryden")

        def put(name: str, value: Any) -> None:
            object.__setattr__(self, name, value)

        finite = "finite [m/s]"
        put("mean", _vector("wind.mean", self.mean, finite, _finite))
        put("amplitude", _vector("wind.amplitude", self.amplitude, finite, _finite))
        put("start", _number("wind.start", self.start, "a finite time [s]", _any))
        put("duration", _number("wind.duration", self.duration, "a duration > 0 [s]", _positive))
        if self.sigma is not None:
            if self.intensity is not None:
                raise parameter_error(
                    "wind.intensity", self.intensity, "None when wind.sigma is given"
                )
            rule = ">= 0 [m/s]"
            put("sigma", _vector("wind.sigma", self.sigma, rule, lambda v: _finite(v) & (v >= 0)))
        elif self.kind == "dryden":
            put("intensity", self.intensity or "moderate")
        if self.intensity is not None and self.intensity not in INTENSITIES:
            raise parameter_error("wind.intensity", self.intensity, "light, moderate or severe")
        if self.length_scale is not None:
            length = _vector(
                "wind.length_scale", self.length_scale, "> 0 [m]", lambda v: _finite(v) & (v > 0)
            )
            put("length_scale", length)
        put("altitude", _number("wind.altitude", self.altitude, "a finite altitude [m]", _any))
        if self.airspeed is not None:
            rule = "a speed > 0 [m/s], or None"
            put("airspeed", _number("wind.airspeed", self.airspeed, rule, _positive))
        seed = self.seed
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise parameter_error("wind.seed", seed, "an integer >= 0")
        put("seed", int(seed))

    @property
    def random(self) -> bool:
        """Whether the wind depends on its seed."""
        return self.kind == "dryden"

    def with_seed(self, seed: int) -> Wind:
        """This wind with another seed (a scenario's runs draw their own turbulence)."""
        return replace(self, seed=seed) if self.random else self

    def turbulence(
        self,
    ) -> tuple[tuple[float, float, float], tuple[float, float, float], float]:
        """The Dryden model's intensities [m/s], length scales [m] and airspeed [m/s], the
        presets resolved."""
        preset_sigma, preset_length = low_altitude_turbulence(
            self.altitude, self.intensity or "moderate"
        )
        sigma = self.sigma if self.sigma is not None else preset_sigma
        length = self.length_scale if self.length_scale is not None else preset_length
        speed = float(np.linalg.norm(self.mean))
        airspeed = self.airspeed if self.airspeed is not None else max(speed, AIRSPEED_FLOOR)
        return sigma, length, airspeed

    def schedule(self, duration: float) -> dict[str, np.ndarray]:
        """The run configuration's ``wind`` block for a run of ``duration`` [s]: sample
        ``times`` [s] and ``values`` (N, 3) [m/s], linear in between, held at the ends."""
        if self.kind == "constant":
            return {"times": np.zeros(1), "values": np.array([self.mean])}
        if self.kind == "gust":
            n = max(math.ceil(self.duration / SAMPLE_STEP), _MIN_GUST_INTERVALS)
            phase = np.arange(n + 1) / n
            times = self.start + self.duration * phase
            shape = 0.5 * (1.0 - np.cos(2.0 * np.pi * phase))
            return {"times": times, "values": shape[:, None] * np.array(self.amplitude)}
        rows = int(max(duration, 0.0) / SAMPLE_STEP) + 2
        noise = np.random.default_rng(self.seed).standard_normal((rows, 5))
        sigma, length, airspeed = self.turbulence()
        values = _core.dryden_wind(noise, self.mean, sigma, length, airspeed, SAMPLE_STEP)
        return {"times": SAMPLE_STEP * np.arange(rows), "values": values}

    def velocities(self, t: Any) -> np.ndarray:
        """The wind (N, 3) [m/s] at the times ``t`` [s]: the values a run sees there."""
        times = np.asarray(t, dtype=float).reshape(-1)
        if not np.all(np.isfinite(times)):
            raise parameter_error("t", t, "finite times [s]")
        horizon = float(times.max()) if times.size else 0.0
        return _core.wind_values(self.schedule(horizon), times)

    def draws(self) -> dict[str, Any]:
        """A JSON-ready record of the model (for the turbulence: the seed and the resolved
        parameters; the draws themselves follow from the seed)."""
        if self.kind == "constant":
            return {"kind": "constant", "mean_m_s": list(self.mean)}
        if self.kind == "gust":
            return {
                "kind": "gust",
                "amplitude_m_s": list(self.amplitude),
                "start_s": self.start,
                "duration_s": self.duration,
            }
        sigma, length, airspeed = self.turbulence()
        return {
            "kind": "dryden",
            "seed": self.seed,
            "mean_m_s": list(self.mean),
            "sigma_m_s": list(sigma),
            "length_scale_m": list(length),
            "airspeed_m_s": airspeed,
            "step_s": SAMPLE_STEP,
        }

    def to_dict(self) -> dict[str, Any]:
        """The keys of a scenario file's ``[wind]`` table for this model (the seed is the
        scenario's)."""
        if self.kind == "constant":
            return {"kind": "constant", "mean": list(self.mean)}
        if self.kind == "gust":
            return {
                "kind": "gust",
                "amplitude": list(self.amplitude),
                "start": self.start,
                "duration": self.duration,
            }
        d: dict[str, Any] = {"kind": "dryden", "mean": list(self.mean), "altitude": self.altitude}
        if self.sigma is not None:
            d["sigma"] = list(self.sigma)
        else:
            d["intensity"] = self.intensity
        if self.length_scale is not None:
            d["length_scale"] = list(self.length_scale)
        if self.airspeed is not None:
            d["airspeed"] = self.airspeed
        return d
