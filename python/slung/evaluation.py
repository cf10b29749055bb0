"""What a run measured, and statistics over seeds.

:func:`evaluate` turns one run into a :class:`RunRecord`: its :class:`RunFigures` (the RUN
object of ``metrics.json``, shape in ``docs/reproduce.md`` §5), its :class:`RunDetails`
(what ``extras.json`` adds: swing step metrics, per-leg figures, tracking, failure times)
and the disturbance's random draws. :func:`aggregate` gives the mean and sample standard
deviation of every numeric figure over runs, leaving out the undefined ones (NaN), and
:func:`seed_details` the seed summary of ``extras.json``. :func:`json_clean` makes any of
it JSON-ready (NaN becomes null).

A step metric (:data:`StepInfo`) stays the dict of :func:`slung.metrics.step_info`, keyed
by MATLAB's ``stepinfo`` names, plus ``band_mode``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from .batch import Job
from .disturbances import Generated
from .metrics import (
    STEP_INFO_KEYS,
    control_effort,
    delivery_time,
    saturation_fraction,
    step_info,
    swing_stats,
    total_variation,
    tracking_rms,
)
from .result import Result
from .scenarios import Leg, Scenario

__all__ = [
    "AXES",
    "CHANNELS",
    "LOST_ERROR_M",
    "RESIDUAL_WINDOW_S",
    "STATUSES",
    "ComparisonFigures",
    "LegFigures",
    "RunDetails",
    "RunFigures",
    "RunRecord",
    "StepInfo",
    "SwingFigures",
    "aggregate",
    "compare_figures",
    "evaluate",
    "json_clean",
    "lookup",
    "nancount",
    "nanmean",
    "nanstd",
    "seed_details",
]

AXES = ("x", "y", "z")
CHANNELS = (
    "time",
    "position",
    "swing",
    "tension",
    "saturated",
    "u",
    "reference",
    "euler",
    "actuators",
)
"""The log arrays :func:`evaluate` reads: a run measured only needs these
(``settings.channels``)."""
STATUSES = ("ok", "diverged", "slack_cable")
LOST_ERROR_M = 10.0
"""Position error [m] beyond which a run that has not tripped a divergence limit is called
lost (it no longer tracks the reference)."""

StepInfo = dict[str, Any]
"""The figures of :func:`slung.metrics.step_info` (``RiseTime`` ... ``PeakTime``; NaN when
undefined) and ``band_mode`` (``"relative"`` or ``"absolute"``)."""

# --------------------------------------------------------------------------- records


@dataclass
class SwingFigures:
    """Swing statistics of one run [deg], each ``[θx, θy]``: max, mean and RMS of |θ| over
    the record, and the residual (max |θ| after arrival at the last target; NaN if the
    vehicle never arrives)."""

    max: list[float]
    mean: list[float]
    rms: list[float]
    residual: list[float]

    @classmethod
    def undefined(cls) -> SwingFigures:
        nan2 = [math.nan, math.nan]
        return cls(list(nan2), list(nan2), list(nan2), list(nan2))


@dataclass
class RunFigures:
    """The RUN object of ``metrics.json`` (without ``seeds``): see ``docs/reproduce.md``."""

    status: str
    seed: int | None
    position: dict[str, StepInfo]
    """x, y, z: each axis against its own step (the first leg in which it moves)."""
    swing_deg: SwingFigures
    min_tension_n: float
    saturation_fraction: float
    control_total_variation: float
    """Total variation of U, each actuator normalised by its rate limit."""

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass
class LegFigures:
    """One leg of the reference: step metrics of each axis on the leg's own time axis
    (t - start) and the arrival time (the latest axis settling time, from the leg's start;
    NaN if an axis never settles)."""

    start_s: float
    end_s: float
    origin_m: list[float]
    target_m: list[float]
    position: dict[str, StepInfo]
    arrival_s: float


@dataclass
class RunDetails:
    """What ``extras.json`` keeps of a run besides its RUN figures. Times [s] are
    absolute unless named otherwise; a ``*_time_s`` of None means it never happened."""

    label: str
    controller: str
    status: str
    seed: int | None
    end_time_s: float
    failure: dict[str, Any] | None
    slack_time_s: float | None
    settling_s: float
    """Arrival time for the claims [s from the step]: the latest axis settling time;
    several legs: the mean over the legs that move. NaN: never."""
    arrival_time_s: float
    """When the vehicle arrives at its last target (absolute) [s]; NaN: never."""
    overshoot_pct: float
    undershoot_pct: float
    peak_swing_deg: float
    swing_signed_mean_deg: list[float]
    swing_last_2s_deg: list[float]
    swing_step: dict[str, StepInfo]
    """theta_x, theta_y [deg] against 0 with the absolute swing band."""
    legs: list[LegFigures]
    tracking_rms_m: float
    final_error_m: float
    lost_time_s: float | None
    swing_over_90_time_s: float | None
    tilt_over_90_time_s: float | None
    peak_attitude_deg: list[float]

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass
class RunRecord:
    """Everything measured of one run; ``result`` is kept (slimmed) only for figures."""

    run: RunFigures
    extra: RunDetails
    draws: dict[str, Any]
    result: Result | None = field(default=None, repr=False)

    def to_dict(self) -> dict[str, Any]:
        """``{"run": RUN, "extra": {...}, "draws": {...}}`` (NaN kept; see :func:`json_clean`)."""
        return {"run": self.run.to_dict(), "extra": self.extra.to_dict(), "draws": self.draws}


# --------------------------------------------------------------------------- metrics of one run


def _nan_info(band_mode: str = "relative") -> StepInfo:
    d: StepInfo = {k: math.nan for k in STEP_INFO_KEYS}
    d["band_mode"] = band_mode
    return d


def _finite_prefix(result: Result) -> int:
    """Number of leading samples whose position and swing are finite."""
    ok = np.isfinite(result.position).all(axis=1) & np.isfinite(result.swing).all(axis=1)
    bad = np.flatnonzero(~ok)
    return int(bad[0]) if bad.size else len(ok)


def _axis_info(t: np.ndarray, y: np.ndarray, leg: Leg, axis: int, scenario: Scenario) -> StepInfo:
    """step_info of one position axis over one leg, on the leg's time axis (t - start)."""
    y0, y1 = leg.origin[axis], leg.target[axis]
    moving = y0 != y1
    band = None if moving else scenario.metrics.position_band
    sel = (t >= leg.start - 1e-12) & (t <= leg.end + 1e-12)
    if sel.sum() < 2:
        return _nan_info("relative" if moving else "absolute")
    try:
        return step_info(
            t[sel] - leg.start,
            y[sel],
            y_init=y0,
            y_final=y1,
            settling_threshold=scenario.metrics.settling_threshold,
            abs_band=band,
        )
    except ValueError:
        return _nan_info("relative" if moving else "absolute")


def _primary_leg(scenario: Scenario, axis: int, t_end: float) -> Leg:
    """The first leg in which ``axis`` moves, or the whole run if it never does."""
    for leg in scenario.legs:
        if leg.origin[axis] != leg.target[axis]:
            return leg
    first = scenario.legs[0]
    return Leg(0.0, t_end, first.origin, first.origin)


def _leg_arrival(infos: Mapping[str, StepInfo]) -> float:
    """Arrival time in a leg (relative to its start): the latest axis settling time."""
    times = [float(infos[a]["SettlingTime"]) for a in AXES]
    return math.nan if any(math.isnan(v) for v in times) else max(times)


def _normalised_tv(result: Result, scenario: Scenario) -> float:
    """Total variation of U, each actuator's rate divided by its rate limit (so tilt rates
    [rad/s] and rotor accelerations [rad/s^2] add up as dimensionless numbers)."""
    u = np.asarray(result.u, dtype=float)
    u = u[np.isfinite(u).all(axis=1)]
    if len(u) < 2:
        return math.nan
    n = result.n_rotors
    lim = scenario.plant.limits
    if u.shape[1] == 3 * n:
        scale = np.r_[np.full(2 * n, lim.tilt_rate_max), np.full(n, lim.omega_rate_max)]
    elif u.shape[1] == n:
        scale = np.full(n, lim.omega_rate_max)
    else:
        scale = np.ones(u.shape[1])
    return total_variation(u / scale)


def _first_time(t: np.ndarray, mask: np.ndarray) -> float | None:
    idx = np.flatnonzero(mask)
    return float(t[idx[0]]) if idx.size else None


def _legs(scenario: Scenario, t: np.ndarray, pos: np.ndarray) -> list[LegFigures]:
    out = []
    for leg in scenario.legs:
        infos = {a: _axis_info(t, pos[:, i], leg, i, scenario) for i, a in enumerate(AXES)}
        out.append(
            LegFigures(
                start_s=leg.start,
                end_s=leg.end,
                origin_m=list(leg.origin),
                target_m=list(leg.target),
                position=infos,
                arrival_s=_leg_arrival(infos),
            )
        )
    return out


def _swing(
    scenario: Scenario, t: np.ndarray, swing: np.ndarray, arrival: float
) -> tuple[SwingFigures, dict[str, StepInfo]]:
    """Swing statistics [deg] (residual from ``arrival``) and the swing angles' step
    metrics against 0 with the scenario's absolute band."""
    if len(t) < 2:
        return SwingFigures.undefined(), {n: _nan_info("absolute") for n in ("theta_x", "theta_y")}
    stats = swing_stats(
        t, swing[:, 0], swing[:, 1], t_arrive=None if math.isnan(arrival) else arrival
    )
    figures = SwingFigures(stats["max"], stats["mean"], stats["rms"], stats["residual"])
    band = scenario.metrics.swing_band_deg
    steps = {}
    for j, name in enumerate(("theta_x", "theta_y")):
        try:
            steps[name] = step_info(
                t, np.degrees(swing[:, j]), y_init=0.0, y_final=0.0, abs_band=band
            )
        except ValueError:
            steps[name] = _nan_info("absolute")
    return figures, steps


def _claims_arrival(
    scenario: Scenario, position: Mapping[str, StepInfo], legs: list[LegFigures]
) -> float:
    """The arrival time the claims compare [s from the step]: one leg: the latest axis
    settling time; several: the mean over the legs that move (NaN if one never settles)."""
    if len(scenario.legs) == 1:
        return _leg_arrival(position)
    arrivals = [g.arrival_s for g, leg in zip(legs, scenario.legs) if leg.origin != leg.target]
    return math.nan if any(math.isnan(v) for v in arrivals) else float(np.mean(arrivals))


def evaluate(job: Job, result: Result, generated: Generated) -> RunRecord:
    """The figures of one run (see :class:`RunFigures` and :class:`RunDetails`).

    Position: per axis step_info against that axis's own step (the first leg in which it
    moves; an axis that never moves gets an absolute band); swing statistics [deg]
    (residual: after the vehicle arrives at the last waypoint); minimum cable tension [N];
    saturation fraction and the normalised total variation of U. ``draws`` holds every
    random number of the disturbance.
    """
    sc = job.scenario
    k = _finite_prefix(result)
    t, pos, swing = result.t[:k], result.position[:k], result.swing[:k]
    t_end = float(t[-1]) if k else 0.0
    seed = job.seed if job.seed is not None else sc.seed
    seed = seed if sc.random else None

    position = {
        a: _axis_info(t, pos[:, i], _primary_leg(sc, i, sc.settings.duration), i, sc)
        for i, a in enumerate(AXES)
    }
    legs = _legs(sc, t, pos)
    arrival_abs = legs[-1].start_s + legs[-1].arrival_s
    swing_deg, swing_step = _swing(sc, t, swing, arrival_abs)
    tension = result.tension[np.isfinite(result.tension)]
    run = RunFigures(
        status=result.status,
        seed=seed,
        position=position,
        swing_deg=swing_deg,
        min_tension_n=float(result.min_tension) if tension.size else math.nan,
        saturation_fraction=saturation_fraction(result.saturated) if k else math.nan,
        control_total_variation=_normalised_tv(result, sc),
    )

    moving = [a for i, a in enumerate(AXES) if any(g.origin[i] != g.target[i] for g in sc.legs)]
    err = np.linalg.norm(pos - result.reference[:k], axis=1) if k else np.zeros(0)
    euler = result.euler[:k]
    nan2 = [math.nan] * 2
    extra = RunDetails(
        label=job.label,
        controller=job.controller if isinstance(job.controller, str) else "custom",
        status=result.status,
        seed=seed,
        end_time_s=t_end,
        failure=result.failure,
        slack_time_s=result.slack_time,
        settling_s=_claims_arrival(sc, position, legs),
        arrival_time_s=arrival_abs,
        # A scenario that only holds its position has no step to overshoot.
        overshoot_pct=max((float(position[a]["Overshoot"]) for a in moving), default=math.nan),
        undershoot_pct=max((float(position[a]["Undershoot"]) for a in moving), default=math.nan),
        peak_swing_deg=max(swing_deg.max),
        swing_signed_mean_deg=np.degrees(swing.mean(axis=0)).tolist() if k else nan2,
        swing_last_2s_deg=(
            np.degrees(np.abs(swing[t >= t_end - 2.0])).max(axis=0).tolist() if k else nan2
        ),
        swing_step=swing_step,
        legs=legs,
        tracking_rms_m=tracking_rms(t, pos, result.reference[:k]) if k >= 2 else math.nan,
        final_error_m=float(err[-1]) if k else math.nan,
        lost_time_s=_first_time(t, err > LOST_ERROR_M),
        swing_over_90_time_s=_first_time(t, np.abs(swing).max(axis=1) > math.pi / 2),
        tilt_over_90_time_s=_first_time(t, np.abs(euler[:, :2]).max(axis=1) > math.pi / 2),
        peak_attitude_deg=np.degrees(np.abs(euler).max(axis=0)).tolist() if k else [],
    )
    return RunRecord(run, extra, generated.draws)


# --------------------------------------------------------------------------- comparison

RESIDUAL_WINDOW_S = 2.0
"""The comparison's residual swing is the largest swing over the last this many seconds
of a run [s]."""


@dataclass
class ComparisonFigures:
    """What ``slung compare`` measures of one run (docs/control.md §14). A step scenario
    (its targets held, or a move that comes to rest) has an arrival and a delivered time
    and no tracking error; a curve (:attr:`Scenario.curve`: still moving at the end) the
    tracking error and neither time. NaN: undefined or never.

    Attributes:
        kind: ``"step"`` or ``"curve"``.
        arrival_s: the latest axis settling time into the settling band, from the step [s]
            (several moving legs: their mean, each from its own start).
        delivered_s: the time from which the position is in that band and the swing
            below the swing band for good [s], likewise.
        tracking_rms_m: position RMS error against the reference over t >= the scenario's
            ``metrics.tracking_from`` [m].
        peak_swing_deg: largest of |θx| and |θy| over the run [deg].
        residual_swing_deg: largest of |θx| and |θy| over the last
            :data:`RESIDUAL_WINDOW_S` of the run [deg].
        effort: :func:`slung.metrics.control_effort` of the applied rates U.
        saturation_pct: samples at which a limit bound an actuator [%].
    """

    status: str
    kind: str
    end_time_s: float
    arrival_s: float
    delivered_s: float
    tracking_rms_m: float
    peak_swing_deg: float
    residual_swing_deg: float
    effort: float
    saturation_pct: float

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def _rate_limits(result: Result, scenario: Scenario) -> np.ndarray:
    """Each actuator's rate limit, as the plant has it (fixed tilts: 0)."""
    n = result.n_rotors
    lim = scenario.plant.limits
    tilt = lim.tilt_rate_max if scenario.plant.vehicle.tilt else 0.0
    return np.concatenate([np.full(2 * n, tilt), np.full(n, lim.omega_rate_max)])


def _mean_over_moving_legs(scenario: Scenario, values: list[float]) -> float:
    moving = [v for v, leg in zip(values, scenario.legs) if leg.origin != leg.target]
    return math.nan if not moving or any(math.isnan(v) for v in moving) else float(np.mean(moving))


def compare_figures(job: Job, result: Result) -> ComparisonFigures:
    """The comparison's figures of one run (see :class:`ComparisonFigures`), over the
    run's finite samples."""
    sc = job.scenario
    k = _finite_prefix(result)
    t, pos, swing = result.t[:k], result.position[:k], result.swing[:k]
    nan = math.nan
    if k < 2:
        kind = "curve" if sc.curve else "step"
        return ComparisonFigures(str(result.status), kind, 0.0, nan, nan, nan, nan, nan, nan, nan)
    swing_deg = np.degrees(np.abs(swing)).max(axis=1)
    arrival = delivered = rms = nan
    if not sc.curve:
        kind = "step"
        metrics = sc.metrics
        arrivals, deliveries = [], []
        for leg, figures in zip(sc.legs, _legs(sc, t, pos)):
            arrivals.append(figures.arrival_s)
            sel = (t >= leg.start - 1e-12) & (t <= leg.end + 1e-12)
            deliveries.append(
                delivery_time(
                    t[sel] - leg.start,
                    pos[sel],
                    swing[sel],
                    leg.origin,
                    leg.target,
                    settling_threshold=metrics.settling_threshold,
                    position_band=metrics.position_band,
                    swing_band_deg=metrics.swing_band_deg,
                )
                if sel.sum() >= 2
                else nan
            )
        arrival = _mean_over_moving_legs(sc, arrivals)
        delivered = _mean_over_moving_legs(sc, deliveries)
    else:
        kind = "curve"
        sel = t >= sc.metrics.tracking_from
        if sel.sum() >= 2:
            rms = tracking_rms(t[sel], pos[sel], result.reference[:k][sel])
    u = np.asarray(result.u[:k], dtype=float)
    return ComparisonFigures(
        status=str(result.status),
        kind=kind,
        end_time_s=float(t[-1]),
        arrival_s=arrival,
        delivered_s=delivered,
        tracking_rms_m=rms,
        peak_swing_deg=float(swing_deg.max()),
        residual_swing_deg=float(swing_deg[t >= t[-1] - RESIDUAL_WINDOW_S].max()),
        effort=control_effort(u, _rate_limits(result, sc)),
        saturation_pct=100.0 * saturation_fraction(result.saturated[:k]),
    )


# --------------------------------------------------------------------------- statistics


_NOT_FIGURES = ("status", "seed", "band_mode", "label", "controller", "failure")


def _numeric_tree(obj: Any) -> Any:
    """The numeric leaves of a record (strings, None and seeds dropped)."""
    if isinstance(obj, Mapping):
        out = {}
        for k, v in obj.items():
            if k in _NOT_FIGURES:
                continue
            sub = _numeric_tree(v)
            if sub is not None:
                out[k] = sub
        return out
    if isinstance(obj, (list, tuple)):
        if obj and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in obj):
            return [float(v) for v in obj]
        return None
    if isinstance(obj, (int, float)) and not isinstance(obj, bool):
        return float(obj)
    return None


def _stack(trees: list[Any], reducer: Callable[[np.ndarray], float]) -> Any:
    first = trees[0]
    if isinstance(first, dict):
        return {
            k: _stack([t[k] for t in trees if isinstance(t, dict) and k in t], reducer)
            for k in first
        }
    if isinstance(first, list):
        arr = np.array([t for t in trees if isinstance(t, list) and len(t) == len(first)])
        return [reducer(arr[:, j]) for j in range(arr.shape[1])]
    return reducer(np.array(trees, dtype=float))


def nanmean(x: np.ndarray) -> float:
    """Mean of the finite values (NaN if there are none)."""
    x = x[np.isfinite(x)]
    return float(x.mean()) if x.size else math.nan


def nanstd(x: np.ndarray) -> float:
    """Sample standard deviation (ddof = 1) of the finite values; 0 for one value, NaN
    for none."""
    x = x[np.isfinite(x)]
    return float(x.std(ddof=1)) if x.size >= 2 else (0.0 if x.size == 1 else math.nan)


def nancount(x: np.ndarray) -> float:
    """How many values are finite."""
    return float(np.isfinite(x).sum())


def aggregate(records: Sequence[Mapping[str, Any]], n: int | None = None) -> dict[str, Any]:
    """``{"n", "mean", "std"}`` over runs (RUN dicts, or extras): the mean and sample
    standard deviation (ddof = 1) of every numeric figure over the runs whose status is
    "ok", each figure over the runs where it is defined (a NaN, e.g. a settling time of a
    run that never settles, is left out; ``finite`` in extras counts them)."""
    ok = [r for r in records if r.get("status") == "ok"]
    trees = [_numeric_tree(r) for r in ok]
    out: dict[str, Any] = {"n": len(records) if n is None else n}
    if not trees:
        out["mean"], out["std"] = {}, {}
        return out
    out["mean"] = _stack(trees, nanmean)
    out["std"] = _stack(trees, nanstd)
    return out


def seed_details(records: Sequence[RunRecord]) -> dict[str, Any]:
    """The seed summary of ``extras.json``: :func:`aggregate` of the runs' details, with
    ``finite`` (how many ok runs define each figure), ``statuses`` (runs per status) and
    ``runs`` (each seed's status, arrival, peak swing and undershoot)."""
    details = [r.extra.to_dict() for r in records]
    out = aggregate(details, n=len(details))
    ok = [d for d in details if d["status"] == "ok"]
    out["finite"] = _stack([_numeric_tree(d) for d in ok], nancount) if ok else {}
    out["statuses"] = {s: sum(d["status"] == s for d in details) for s in STATUSES}
    out["runs"] = [
        {
            "seed": r.run.seed,
            "status": r.extra.status,
            "settling_s": r.extra.settling_s,
            "peak_swing_deg": r.extra.peak_swing_deg,
            "undershoot_pct": r.extra.undershoot_pct,
        }
        for r in records
    ]
    return out


def json_clean(obj: Any) -> Any:
    """``obj`` with numpy scalars and arrays as Python ones and NaN/inf as None (JSON has
    no NaN), tuples as lists and keys as strings."""
    if isinstance(obj, Mapping):
        return {str(k): json_clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_clean(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, np.ndarray):
        return json_clean(obj.tolist())
    return obj


def lookup(doc: Any, *path: Any) -> Any:
    """``doc[path[0]][path[1]]...`` in a JSON document (list items by index), or None as
    soon as a key is missing."""
    for p in path:
        if doc is None:
            return None
        doc = doc[p] if isinstance(doc, list) else doc.get(p)
    return doc
