"""Reproduce the paper: run the four scenarios with both controllers, measure, and write
``report.md``, ``metrics.json``, ``extras.json`` and figures (``slung reproduce``).

:func:`run_many` (with its body ``run_prepared``, which :func:`reproduce` calls directly)
is the one place runs are executed: it hands them to :func:`slung.simulate_batch` in
chunks, and the core runs each chunk across threads with the GIL released.
:func:`evaluate` turns one run into the metrics record of ``metrics.json`` (shape documented
in ``docs/reproduce.md``), :func:`reproduce` does it all.
"""

from __future__ import annotations

import json
import math
import sys
import time
import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from . import __version__
from .batch import Job, prepare, run_many, run_prepared
from .control import Adaptive, Controller
from .disturbances import Generated
from .errors import SlackCableWarning
from .metrics import (
    STEP_INFO_KEYS,
    saturation_fraction,
    step_info,
    swing_stats,
    total_variation,
    tracking_rms,
)
from .paper import PAPER_SIM, PAPER_TABLE2, PAPER_TABLE3
from .progress import ProgressBar
from .result import Result
from .scenarios import SCENARIO_NAMES, Leg, Scenario, presets

__all__ = [
    "PAPER_TABLE2",
    "PAPER_TABLE3",
    "Job",
    "Reproduction",
    "aggregate",
    "evaluate",
    "reproduce",
    "run_many",
]

CONTROLLERS = ("robust", "adaptive")
AXES = ("x", "y", "z")
LOST_ERROR_M = 10.0
"""Position error [m] beyond which a run that has not tripped a divergence limit is called
lost (it no longer tracks the reference)."""

TABLE2_LABELS = {
    "RiseTime": "Rise Time [s]",
    "TransientTime": "Transient Time [s]",
    "SettlingTime": "Settling Time [s]",
    "SettlingMin": "Settling Min",
    "SettlingMax": "Settling Max",
    "Overshoot": "Overshoot [%]",
    "Undershoot": "Undershoot [%]",
    "Peak": "Peak",
    "PeakTime": "Peak Time [s]",
}

# --------------------------------------------------------------------------- metrics of one run


def _nan_info(band_mode: str = "relative") -> dict[str, Any]:
    d: dict[str, Any] = {k: math.nan for k in STEP_INFO_KEYS}
    d["band_mode"] = band_mode
    return d


def _finite_prefix(result: Result) -> int:
    """Number of leading samples whose position and swing are finite."""
    ok = np.isfinite(result.position).all(axis=1) & np.isfinite(result.swing).all(axis=1)
    bad = np.flatnonzero(~ok)
    return int(bad[0]) if bad.size else len(ok)


def _axis_info(
    t: np.ndarray, y: np.ndarray, leg: Leg, axis: int, scenario: Scenario
) -> dict[str, Any]:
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


def _leg_arrival(infos: Mapping[str, Mapping[str, Any]]) -> float:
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


def evaluate(job: Job, result: Result, generated: Generated) -> dict[str, Any]:
    """The metrics of one run: ``{"run": RUN, "extra": {...}, "draws": {...}}``.

    ``run`` is the RUN object of ``metrics.json`` (without ``seeds``): status, seed, per
    axis step_info of the position (each axis against its own step: the first leg in
    which it moves; an axis that never moves gets an absolute band), swing statistics
    [deg] (residual: after the vehicle arrives at the last waypoint), minimum cable
    tension [N], saturation fraction and the normalised total variation of U. ``extra``
    holds what metrics.json has no place for (swing step metrics, per-leg figures,
    tracking RMS, failure times); ``draws`` every random number of the disturbance.
    """
    sc = job.scenario
    k = _finite_prefix(result)
    t = result.t[:k]
    pos = result.position[:k]
    swing = result.swing[:k]
    t_end = float(t[-1]) if k else 0.0
    seed = job.seed if job.seed is not None else sc.seed
    seed = seed if sc.random else None

    position = {
        a: _axis_info(t, pos[:, i], _primary_leg(sc, i, sc.settings.duration), i, sc)
        for i, a in enumerate(AXES)
    }
    legs: list[dict[str, Any]] = []
    for leg in sc.legs:
        infos = {a: _axis_info(t, pos[:, i], leg, i, sc) for i, a in enumerate(AXES)}
        legs.append(
            {
                "start_s": leg.start,
                "end_s": leg.end,
                "origin_m": list(leg.origin),
                "target_m": list(leg.target),
                "position": infos,
                "arrival_s": _leg_arrival(infos),
            }
        )
    last = legs[-1]
    arrival_abs = last["start_s"] + last["arrival_s"]
    if k >= 2:
        swing_deg = swing_stats(
            t, swing[:, 0], swing[:, 1], t_arrive=None if math.isnan(arrival_abs) else arrival_abs
        )
        band = sc.metrics.swing_band_deg
        swing_step = {}
        for j, name in enumerate(("theta_x", "theta_y")):
            try:
                swing_step[name] = step_info(
                    t, np.degrees(swing[:, j]), y_init=0.0, y_final=0.0, abs_band=band
                )
            except ValueError:
                swing_step[name] = _nan_info("absolute")
    else:
        nan2 = [math.nan, math.nan]
        swing_deg = {"max": nan2, "mean": nan2, "rms": nan2, "residual": nan2}
        swing_step = {n: _nan_info("absolute") for n in ("theta_x", "theta_y")}
    tension = result.tension[np.isfinite(result.tension)]
    run = {
        "status": result.status,
        "seed": seed,
        "position": position,
        "swing_deg": swing_deg,
        "min_tension_n": float(result.min_tension) if tension.size else math.nan,
        "saturation_fraction": saturation_fraction(result.saturated) if k else math.nan,
        "control_total_variation": _normalised_tv(result, sc),
    }

    # Figures for the claims: arrival time, over/undershoot of the moving axes.
    moving = [a for i, a in enumerate(AXES) if any(g.origin[i] != g.target[i] for g in sc.legs)]
    if len(sc.legs) == 1:
        settling = _leg_arrival(position)
    else:  # the mean arrival time over the legs that move
        arrivals = [g["arrival_s"] for g, leg in zip(legs, sc.legs) if leg.origin != leg.target]
        settling = math.nan if any(math.isnan(v) for v in arrivals) else float(np.mean(arrivals))
    err = np.linalg.norm(pos - result.reference[:k], axis=1) if k else np.zeros(0)
    euler = result.euler[:k]
    extra = {
        "label": job.label,
        "controller": job.controller if isinstance(job.controller, str) else "custom",
        "status": result.status,
        "seed": seed,
        "end_time_s": t_end,
        "failure": result.failure,
        "slack_time_s": result.slack_time,
        "settling_s": settling,
        "arrival_time_s": arrival_abs,
        "overshoot_pct": max(float(position[a]["Overshoot"]) for a in moving),
        "undershoot_pct": max(float(position[a]["Undershoot"]) for a in moving),
        "peak_swing_deg": max(swing_deg["max"]),
        "swing_signed_mean_deg": np.degrees(swing.mean(axis=0)).tolist() if k else [math.nan] * 2,
        "swing_last_2s_deg": (
            np.degrees(np.abs(swing[t >= t_end - 2.0])).max(axis=0).tolist()
            if k
            else [math.nan] * 2
        ),
        "swing_step": swing_step,
        "legs": legs,
        "tracking_rms_m": tracking_rms(t, pos, result.reference[:k]) if k >= 2 else math.nan,
        "final_error_m": float(err[-1]) if k else math.nan,
        "lost_time_s": _first_time(t, err > LOST_ERROR_M),
        "swing_over_90_time_s": _first_time(t, np.abs(swing).max(axis=1) > math.pi / 2),
        "tilt_over_90_time_s": _first_time(t, np.abs(euler[:, :2]).max(axis=1) > math.pi / 2),
        "peak_attitude_deg": np.degrees(np.abs(euler).max(axis=0)).tolist() if k else [],
    }
    return {"run": run, "extra": extra, "draws": generated.draws}


def _slim(result: Result) -> Result:
    """A copy keeping only what the figures need."""
    keep = ("time", "position", "reference", "swing", "tension", "actuators", "euler")
    return Result(
        arrays={k: v for k, v in result.arrays.items() if k in keep},
        n_rotors=result.n_rotors,
        failure=result.failure,
        slack_time=result.slack_time,
        min_tension=result.min_tension,
        steps=result.steps,
    )


def _evaluate_keep(job: Job, result: Result, generated: Generated) -> dict[str, Any]:
    rec = evaluate(job, result, generated)
    if job.keep:
        rec["result"] = _slim(result)
    return rec


# --------------------------------------------------------------------------- aggregation


def _numeric_tree(obj: Any) -> Any:
    """The numeric leaves of a record (strings, None and seeds dropped)."""
    if isinstance(obj, Mapping):
        out = {}
        for k, v in obj.items():
            if k in ("status", "seed", "band_mode", "label", "controller", "failure"):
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


def _nanmean(x: np.ndarray) -> float:
    x = x[np.isfinite(x)]
    return float(x.mean()) if x.size else math.nan


def _nanstd(x: np.ndarray) -> float:
    x = x[np.isfinite(x)]
    return float(x.std(ddof=1)) if x.size >= 2 else (0.0 if x.size == 1 else math.nan)


def _nancount(x: np.ndarray) -> float:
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
    out["mean"] = _stack(trees, _nanmean)
    out["std"] = _stack(trees, _nanstd)
    return out


# --------------------------------------------------------------------------- reproduce


@dataclass
class Reproduction:
    """Everything :func:`reproduce` produced: the ``metrics`` and ``extras`` documents,
    kept Results (for figures), the files written and the wall time [s]."""

    metrics: dict[str, Any]
    extras: dict[str, Any]
    results: dict[str, dict[str, Result]] = field(default_factory=dict)
    files: list[Path] = field(default_factory=list)
    elapsed: float = 0.0
    timings: dict[str, float] = field(default_factory=dict)
    summary: str = ""


def _variants() -> dict[str, Controller]:
    """Variations of the adaptive law (docs/spec.md §5), each with the robust defaults otherwise."""
    return {
        "adaptive D (switching_gain)": Controller(adaptive=Adaptive(target="switching_gain")),
        "adaptive nu and D (both)": Controller(adaptive=Adaptive(target="both")),
        "paper form sqrt(1+l^2)": Controller(adaptive=Adaptive(form="paper")),
    }


def _json_clean(obj: Any) -> Any:
    if isinstance(obj, Mapping):
        return {str(k): _json_clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_json_clean(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, np.ndarray):
        return _json_clean(obj.tolist())
    return obj


def reproduce(
    out: str | Path | None = "reproduce",
    *,
    seeds: int = 20,
    amplitude: float = 10.0,
    workers: int | None = None,
    variants: bool = True,
    figures: bool = True,
    progress: bool = True,
    log_every: int = 1,
    duration: float | None = None,
    stream: TextIO | None = None,
) -> Reproduction:
    """Run the paper's four scenarios with the robust and adaptive controllers and write
    the report into ``out`` (None: write nothing).

    Runs: each scenario once with each controller (the reference run; seed 0 for the
    random ones), and for the two random scenarios ``seeds`` more seeds (1..seeds) each;
    besides, the constant disturbance at ``amplitude`` times the paper's (seed 0 and the
    same seeds), the paper's own controller settings (``paper`` and ``paper_adaptive``
    presets) on the step, and (``variants``) three variations of the adaptive law on every
    scenario's reference run.

    ``log_every`` is the log stride of the multi-seed runs (reference runs always log every
    step, for the figures). The default 1 keeps every figure of a seed run comparable with
    the reference run's: the chattering figure (total variation of U) is up to ~19 % lower at
    a stride of 10 (Sim 4), and a stride of 10 saves only 3-12 % of the run time. ``duration``
    shortens every run (for quick checks; the paper's runs are 20 s).
    """
    t0 = time.perf_counter()
    stream = stream or sys.stdout
    scen = presets()
    if duration is not None:
        scen = {
            n: sc.with_(settings=replace(sc.settings, duration=float(duration)))
            for n, sc in scen.items()
        }
    scaled = scen["constant_disturbance"].with_(
        name="constant_disturbance_scaled", amplitude=float(amplitude)
    )
    seed_list = list(range(1, seeds + 1))
    jobs: list[Job] = []
    for name, sc in scen.items():
        seed_settings = replace(sc.settings, log_every=int(log_every))
        for c in CONTROLLERS:
            jobs.append(Job(sc, c, label=f"{name}/{c}", keep=True))
            if sc.random:
                jobs += [
                    Job(sc, c, seed=s, settings=seed_settings, label=f"{name}/{c}/seed")
                    for s in seed_list
                ]
    seed_settings = replace(scaled.settings, log_every=int(log_every))
    for c in CONTROLLERS:
        jobs.append(Job(scaled, c, label=f"{scaled.name}/{c}", keep=True))
        jobs += [
            Job(scaled, c, seed=s, settings=seed_settings, label=f"{scaled.name}/{c}/seed")
            for s in seed_list
        ]
    for c in ("paper", "paper_adaptive"):
        jobs.append(Job(scen["step"], c, label=f"paper_preset/{c}", keep=True))
    if variants:
        for name, sc in scen.items():
            for vname, ctrl in _variants().items():
                jobs.append(Job(sc, ctrl, label=f"variant/{name}/{vname}"))

    # Reference runs first (their Results make the figures), then the rest on the pool while
    # the figures are drawn: plotting is single-threaded Python, the runs are not.
    ref_jobs = [j for j in jobs if j.keep]
    rest_jobs = [j for j in jobs if not j.keep]
    bar = ProgressBar("slung reproduce", stream=sys.stderr)

    def prog(offset: int) -> Callable[[int, int], Any] | None:
        return (lambda d, _t: bar.update(offset + d, len(jobs))) if progress else None

    out_dir = None if out is None else Path(out)
    figure_files: list[Path] = []
    t_fig = 0.0
    with bar, warnings.catch_warnings():
        warnings.simplefilter("ignore", SlackCableWarning)  # reported through the status
        ref_prepared, rest_prepared = prepare(ref_jobs), prepare(rest_jobs)
        ref_records = run_prepared(ref_prepared, _evaluate_keep, workers, prog(0))
        if out_dir is not None and figures:
            out_dir.mkdir(parents=True, exist_ok=True)
            with ThreadPoolExecutor(max_workers=1) as background:
                pending = background.submit(
                    run_prepared, rest_prepared, _evaluate_keep, workers, prog(len(ref_jobs))
                )
                t1 = time.perf_counter()
                figure_files = write_figures(
                    {j.label: r for j, r in zip(ref_jobs, ref_records)}, scen, out_dir
                )
                t_fig = time.perf_counter() - t1
                rest_records = pending.result()
        else:
            rest_records = run_prepared(rest_prepared, _evaluate_keep, workers, prog(len(ref_jobs)))
    t_runs = time.perf_counter() - t0
    by_job = {id(j): r for j, r in zip([*ref_jobs, *rest_jobs], [*ref_records, *rest_records])}
    records = [by_job[id(j)] for j in jobs]

    # ---- assemble
    by_label: dict[str, list[dict[str, Any]]] = {}
    for job, rec in zip(jobs, records):
        by_label.setdefault(job.label, []).append(rec)
    results: dict[str, dict[str, Result]] = {}
    metrics_scen: dict[str, Any] = {}
    extras_scen: dict[str, Any] = {}
    draws: dict[str, Any] = {}
    for name in [*scen, scaled.name]:
        metrics_scen[name], extras_scen[name], results[name] = {}, {}, {}
        draws[name] = {}
        sc = scaled if name == scaled.name else scen[name]
        for c in CONTROLLERS:
            ref = by_label[f"{name}/{c}"][0]
            run = dict(ref["run"])
            extra: dict[str, Any] = {"reference": ref["extra"]}
            results[name][c] = ref["result"]
            if sc.random:
                seeded = by_label.get(f"{name}/{c}/seed", [])
                run["seeds"] = aggregate([r["run"] for r in seeded], n=len(seeded))
                ex = [r["extra"] for r in seeded]
                extra["seeds"] = aggregate(ex, n=len(ex))
                ok = [e for e in ex if e["status"] == "ok"]
                extra["seeds"]["finite"] = (
                    _stack([_numeric_tree(e) for e in ok], _nancount) if ok else {}
                )
                extra["seeds"]["statuses"] = {
                    s: sum(e["status"] == s for e in ex) for s in ("ok", "diverged", "slack_cable")
                }
                extra["seeds"]["runs"] = [
                    {
                        "seed": r["run"]["seed"],
                        **{
                            k: r["extra"][k]
                            for k in ("status", "settling_s", "peak_swing_deg", "undershoot_pct")
                        },
                    }
                    for r in seeded
                ]
                if c == CONTROLLERS[0]:
                    draws[name] = {str(ref["draws"]["seed"]): ref["draws"]}
                    draws[name].update({str(r["draws"]["seed"]): r["draws"] for r in seeded})
            metrics_scen[name][c] = run
            extras_scen[name][c] = extra
    paper = {c: by_label[f"paper_preset/{c}"][0] for c in ("paper", "paper_adaptive")}
    results["paper_preset"] = {c: rec["result"] for c, rec in paper.items()}
    variant_out: dict[str, Any] = {}
    if variants:
        for name in scen:
            variant_out[name] = {
                v: by_label[f"variant/{name}/{v}"][0]["extra"]
                | {"run": by_label[f"variant/{name}/{v}"][0]["run"]}
                for v in _variants()
            }

    ref_settings = scen["step"].settings
    metrics = {
        "slung_version": __version__,
        "settings": {
            "seeds": seeds,
            "reference_seed": 0,
            "seed_list": seed_list,
            "simulation": ref_settings.to_dict(),
            "seed_runs_log_every": int(log_every),
            "initial": scen["step"].initial.to_dict(),
            "plant": scen["step"].plant.to_dict(),
            "controllers": {c: scen["step"].controller(c).to_dict() for c in CONTROLLERS},
            "metrics": {
                **scen["step"].metrics.to_dict(),
                "position": "step_info of each axis against its own step (the first leg in "
                "which it moves, times from that leg's start); an axis that never moves: "
                "absolute band position_band around its value",
                "swing_residual": "max |theta| after arrival at the last waypoint",
                "control_total_variation": "sum over actuators of TV(u_j) / rate_limit_j "
                "(dimensionless), u logged every step",
                "seeds": "mean and sample std (ddof=1) over seeds 1..N with status ok; "
                "undefined (NaN) figures left out; null = undefined",
            },
            "disturbances": {
                n: {**scen[n].disturbance.to_dict(), "amplitude": scen[n].amplitude}
                for n in scen
                if scen[n].random
            },
        },
        "scenarios": {n: metrics_scen[n] for n in scen},
    }
    extras = {
        "slung_version": __version__,
        "scenarios": extras_scen,
        "amplitude_scaled": {
            "scenario": "constant_disturbance",
            "amplitude": float(amplitude),
            "metrics": metrics_scen[scaled.name],
        },
        "paper_preset": {c: rec["extra"] | {"run": rec["run"]} for c, rec in paper.items()},
        "variants": variant_out,
        "draws": draws,
    }
    rep = Reproduction(_json_clean(metrics), _json_clean(extras), results)
    rep.timings["runs (with figures alongside)" if figure_files else "runs"] = t_runs
    if figure_files:
        rep.timings["figures"] = t_fig
    rep.elapsed = time.perf_counter() - t0
    if out_dir is not None:
        out_dir.mkdir(parents=True, exist_ok=True)
        (out_dir / "metrics.json").write_text(json.dumps(rep.metrics, indent=1) + "\n")
        (out_dir / "extras.json").write_text(json.dumps(rep.extras, indent=1) + "\n")
        (out_dir / "report.md").write_text(
            render_report(rep, seeds=seeds, amplitude=amplitude, n_runs=len(jobs), figures=figures)
        )
        rep.files = [
            *figure_files,
            *(out_dir / f for f in ("metrics.json", "extras.json", "report.md")),
        ]
    rep.summary = summary(rep, out)
    stream.write(rep.summary + "\n")
    return rep


# --------------------------------------------------------------------------- figures


def write_figures(
    records: Mapping[str, Mapping[str, Any]], scen: Mapping[str, Scenario], out: Path
) -> list[Path]:
    """The per-scenario PNGs from the reference runs' records (by job label):
    ``NAME_states.png`` (paper Figs 2, 4, 6, 8), ``NAME_inputs.png`` (Figs 3, 5, 7, 9) and
    ``paper_preset_states.png``."""
    from .plots import plot_inputs, plot_states

    files = []
    for name, sc in scen.items():
        fig_no = 2 * PAPER_SIM[name]
        runs = {c: records[f"{name}/{c}"]["result"] for c in CONTROLLERS}
        draws = records[f"{name}/{CONTROLLERS[0]}"]["draws"]
        pulses = [(p["start_s"], p["start_s"] + p["duration_s"]) for p in draws.get("pulses", [])]
        seed = f", seed {sc.seed}" if sc.random else ""
        path = out / f"{name}_states.png"
        plot_states(
            runs,
            title=f"{name}{seed}: positions and payload swing (cf. paper Fig. {fig_no})",
            pulses=pulses,
            path=path,
        )
        files.append(path)
        path = out / f"{name}_inputs.png"
        plot_inputs(
            runs, title=f"{name}{seed}: actuator states (cf. paper Fig. {fig_no + 1})", path=path
        )
        files.append(path)
    path = out / "paper_preset_states.png"
    plot_states(
        {c: records[f"paper_preset/{c}"]["result"] for c in ("paper", "paper_adaptive")},
        title="step with the paper's Table 1 settings (gamma = 1.5, no limits, no swing feedback)",
        path=path,
    )
    files.append(path)
    return files


# --------------------------------------------------------------------------- formatting


def _f(v: Any, digits: int = 3) -> str:
    """A number for a table: 3 significant digits, '—' when undefined."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "—"
    v = float(v)
    if v == 0:
        return "0"
    if abs(v) >= 1e4 or abs(v) < 1e-3:
        return f"{v:.{digits - 1}e}"
    return f"{v:.{digits}g}"


def _t(v: Any) -> str:
    """A time [s]: 'never' when undefined (never settles / never reached)."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "never"
    return f"{float(v):.2f}"


def _pm(mean: Any, std: Any, fmt: Callable[[Any], str] = _f) -> str:
    if mean is None:
        return "—"
    return f"{fmt(mean)} ± {fmt(std)}"


def _get(d: Any, *path: Any) -> Any:
    for p in path:
        if d is None:
            return None
        d = d[p] if isinstance(d, list) else d.get(p)
    return d


def _table(header: Sequence[str], rows: Iterable[Sequence[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def _key_fmt(key: str) -> Callable[[Any], str]:
    return _t if key.endswith("Time") else _f


def _cell(info: Mapping[str, Any] | None, key: str) -> str:
    """One step_info figure: 'never' for a time never reached, '—' when undefined (rise
    time and percentages in absolute-band mode)."""
    if info is None:
        return "—"
    v = info.get(key)
    if info.get("band_mode") == "absolute" and key in ("RiseTime", "Overshoot", "Undershoot"):
        return "—"
    return _key_fmt(key)(v)


def _claim_values(rep: Reproduction, name: str, key: str) -> tuple[float, float, str]:
    """(robust, adaptive, how) for a claims figure: the reference run for deterministic
    scenarios, the mean over seeds for random ones."""
    vals = []
    how = "reference run"
    for c in CONTROLLERS:
        ex = rep.extras["scenarios"][name][c]
        if "seeds" in ex:
            v = _get(ex["seeds"], "mean", key)
            n = ex["seeds"]["n"]
            how = f"mean of {n} seeds"
        else:
            v = ex["reference"][key]
        vals.append(math.nan if v is None else float(v))
    return vals[0], vals[1], how


def _compare(robust: float, adaptive: float, lower_is_better: bool = True) -> tuple[str, float]:
    """('better'|'worse'|'same', relative change [%] of adaptive vs robust)."""
    if math.isnan(robust) and math.isnan(adaptive):
        return "same", math.nan
    if math.isnan(adaptive):  # adaptive never settles
        return "worse", math.inf
    if math.isnan(robust):
        return "better", -math.inf
    if robust == 0 and adaptive == 0:
        return "same", 0.0
    change = 100.0 * (adaptive - robust) / abs(robust) if robust else math.inf
    if abs(change) < 5.0:
        return "same", change
    better = change < 0 if lower_is_better else change > 0
    return ("better" if better else "worse"), change


def _pct(v: float) -> str:
    if math.isinf(v):
        return "∞"
    return "—" if math.isnan(v) else f"{v:+.0f} %"


def claims(rep: Reproduction) -> list[tuple[str, str, list[str]]]:
    """The paper's claims, each as (claim, verdict, evidence lines)."""
    out = []
    specs = [
        (
            "The adaptive controller reduces the settling time (paper: by ~20 %; Abstract, "
            "§4, §5).",
            "settling_s",
            "arrival time (all three axes inside their 2 % bands; square: mean over its 4 "
            "legs) [s]",
            _t,
        ),
        (
            "The adaptive controller reduces the undershoot (paper: by ~30 %; §4, §5).",
            "undershoot_pct",
            "largest position undershoot over the moving axes [%]",
            _f,
        ),
        (
            "The adaptive controller reduces the payload swing (paper Table 3: peak swing "
            "3-4 times smaller).",
            "peak_swing_deg",
            "peak swing max(|θx|, |θy|) [deg]",
            _f,
        ),
        (
            'The adaptive controller makes smaller, smoother control adjustments ("helps in '
            'the elimination of chattering", §4).',
            "control_total_variation",
            "total variation of U, normalised by the rate limits",
            _f,
        ),
    ]
    for text, key, what, fmt in specs:
        verdicts, lines = [], []
        for name in SCENARIO_NAMES:
            if key == "control_total_variation":
                vals = []
                how = "reference run"
                for c in CONTROLLERS:
                    m = rep.metrics["scenarios"][name][c]
                    if "seeds" in m:
                        vals.append(_get(m["seeds"], "mean", key))
                        how = f"mean of {m['seeds']['n']} seeds"
                    else:
                        vals.append(m[key])
                r, a = (math.nan if v is None else float(v) for v in vals)
            else:
                r, a, how = _claim_values(rep, name, key)
            verdict, change = _compare(r, a)
            verdicts.append(verdict)
            lines.append(
                f"{name} ({how}): robust {fmt(r)}, adaptive {fmt(a)} ({_pct(change)}): "
                f"adaptive {verdict if verdict != 'same' else 'no different'}"
            )
        if all(v == "better" for v in verdicts):
            verdict = "holds"
        elif not any(v == "better" for v in verdicts):
            verdict = "does not hold"
        else:
            verdict = "holds in some scenarios only"
        out.append((f"{text} Measured: {what}.", verdict, lines))

    # The paper's performance aims (§3): swing <= 1 deg within a finite time (< 2 s).
    lines, ok = [], []
    for name in SCENARIO_NAMES:
        for c in CONTROLLERS:
            ex = rep.extras["scenarios"][name][c]["reference"]
            times = [ex["swing_step"][n]["SettlingTime"] for n in ("theta_x", "theta_y")]
            st = math.nan if any(v is None for v in times) else max(times)
            arrival = ex["arrival_time_s"]
            last_wp = ex["legs"][-1]["start_s"]
            t_ref = arrival if arrival is not None else last_wp
            where = (
                f"arrival at t = {arrival:.2f} s"
                if arrival is not None
                else f"the last waypoint at t = {last_wp:g} s (it never arrives within "
                "the 2 % band)"
            )
            seed = ex["seed"]
            pulses = (
                _get(rep.extras, "draws", name, str(seed), "pulses") if seed is not None else None
            )
            if pulses and math.isfinite(st):
                ends = [p["start_s"] + p["duration_s"] for p in pulses]
                before = [e for e in ends if t_ref < e <= st]
                if before:
                    t_ref = max(before)
                    where = f"the end of the last disturbance pulse before it, t = {t_ref:.2f} s"
            after = st - t_ref if math.isfinite(st) else math.nan
            good = math.isfinite(after) and after < 2.0
            ok.append(good)
            last2 = max(ex["swing_last_2s_deg"])
            settle = (
                "never (in the 20 s)"
                if not math.isfinite(st)
                else f"from t = {st:.2f} s, {after:+.2f} s after {where}"
            )
            lines.append(
                f"{name}/{c}: |θ| inside ±1 deg for good {settle}; max |θ| over the last 2 s "
                f"{_f(last2)} deg"
            )
    verdict = (
        "holds" if all(ok) else ("does not hold" if not any(ok) else "holds in some runs only")
    )
    out.append(
        (
            "The swing is suppressed to <= 1 deg within a finite time (< 2 s; paper §3's aim). "
            "Measured: when both |θx| and |θy| enter ±1 deg for good, relative to the vehicle's "
            "arrival at its last target, or to the end of the last disturbance pulse before it "
            "(reference runs).",
            verdict,
            lines,
        )
    )

    lines = []
    bad = 0
    for c, ex in rep.extras["paper_preset"].items():
        status = ex["status"]
        when = []
        if ex["failure"]:
            when.append(
                f"diverged at t = {_t(ex['failure'].get('time'))} s ({ex['failure'].get('state')})"
            )
        if ex["slack_time_s"] is not None:
            when.append(f"cable slack from t = {_t(ex['slack_time_s'])} s")
        if ex["lost_time_s"] is not None:
            when.append(f"position error > {LOST_ERROR_M:g} m from t = {_t(ex['lost_time_s'])} s")
        if ex["swing_over_90_time_s"] is not None:
            when.append(f"swing past 90 deg at t = {_t(ex['swing_over_90_time_s'])} s")
        sat = ex["run"]["saturation_fraction"]
        if when or status != "ok":
            bad += 1
        lines.append(
            f"`{c}` preset: core status `{status}`, "
            + ("; ".join(when) or "tracks the step")
            + f"; final position error {_f(ex['final_error_m'])} m, saturated "
            f"{_f(100 * sat if sat is not None else None)} % of the time, peak swing "
            f"{_f(ex['peak_swing_deg'])} deg"
        )
    out.append(
        (
            "The paper's own settings (Table 1: gamma = 1.5, k = 2, 6, 50; no limits on the "
            "virtual controls, no swing feedback) stabilise the system.",
            "does not hold"
            if bad == len(rep.extras["paper_preset"])
            else ("holds" if bad == 0 else "holds for one preset only"),
            lines,
        )
    )
    return out


def render_report(
    rep: Reproduction, *, seeds: int, amplitude: float, n_runs: int, figures: bool = True
) -> str:
    """The Markdown report."""
    m, ex = rep.metrics, rep.extras
    sc = m["scenarios"]
    cols = [(n, c) for n in SCENARIO_NAMES for c in CONTROLLERS]
    head = ["Parameter", ""] + [f"Sim {PAPER_SIM[n]} {c}" for n, c in cols]
    L: list[str] = []
    L.append("# slung reproduction of the paper's Tables 2-3 and Figures 2-9\n")
    L.append(
        f"slung {m['slung_version']}: {n_runs} closed-loop runs of 20 s in "
        f"{rep.elapsed:.1f} s wall time. Random scenarios: reference run seed 0 plus {seeds} "
        f"seeds (1..{seeds}). How each table maps to the paper, and every interpretation, "
        "is in `docs/reproduce.md`. Machine-readable: `metrics.json` (shape documented "
        "there) and `extras.json` (everything else, including every random draw).\n"
    )
    L.append(
        "Scenarios (docs/spec.md §6): Sim 1 `step` to (3, 2, 1) m; Sim 2 `square` (unit square, "
        "a corner every 4 s; the paper's repeated (1,0,0) read as (0,1,0)); Sim 3 "
        "`constant_disturbance` (force M·D, D = (0.1u1, 0.05u2, 0.025u3) m/s²); Sim 4 "
        "`intermittent_disturbance` (Poisson pulses, 0.5/s, U(0.05, 0.3) s, ±5 m/s² per axis). "
        "All start at rest at the origin, attitude (0.3, 0.4, 0.5) rad.\n"
    )

    # Claims first: the headline.
    L.append("## Which of the paper's claims hold here\n")
    for text, verdict, lines in claims(rep):
        L.append(f"- **{verdict.upper()}**: {text}")
        L += [f"  - {s}" for s in lines]
    L.append("")
    L.append(
        "Note: the paper's own Table 2 does not support its settling-time claim either: its "
        "adaptive Settling and Transient Times are longer than the robust ones in all four "
        "simulations (e.g. 9.13 vs 8.23 s).\n"
    )

    # Table 2
    L.append("## Table 2: step-response characteristics\n")
    L.append(
        "The paper's numbers (overshoots ~1e4 %, peaks ~0.1, settling min < 0) are step "
        "metrics of a signal that starts and ends near zero; the paper does not say which. "
        "We give the position of each axis against its own step (MATLAB R2021b `stepinfo` "
        "definitions, 2 % band; `x / y / z`), and, in Table 2b, the swing angles with an "
        "absolute ±1 deg band. For Sim 2 each axis is measured over the first leg in which "
        "it moves (x: 4-8 s, y: 8-12 s; times from the leg's start); z never moves and gets "
        "an absolute ±2 cm band over the whole run (its rise time and percentages are "
        "undefined: —). Sims 3-4: the seed-0 run (multi-seed below). '—' = undefined, "
        "'never' = the level is never reached / the signal never settles in the record.\n"
    )
    rows = []
    for key in STEP_INFO_KEYS:
        rows.append([TABLE2_LABELS[key], "paper", *PAPER_TABLE2[key]])
        rows.append(
            [
                "",
                "ours x / y / z",
                *(
                    " / ".join(_cell(_get(sc, n, c, "position", a), key) for a in AXES)
                    for n, c in cols
                ),
            ]
        )
    L.append(_table(head, rows) + "\n")

    L.append("### Table 2b: step metrics of the swing angles [deg], absolute band ±1 deg\n")
    L.append(
        "y_init = y_final = 0: Settling (= Transient) Time is when |θ| enters ±1 deg for "
        "good; Peak is max |θ| [deg] and Peak Time when it occurs; Settling Min/Max the "
        "extremes of θ [deg]. Cells: `θx / θy`.\n"
    )
    rows = []
    for key in ("TransientTime", "SettlingTime", "SettlingMin", "SettlingMax", "Peak", "PeakTime"):
        rows.append([TABLE2_LABELS[key], "paper", *PAPER_TABLE2[key]])
        rows.append(
            [
                "",
                "ours θx / θy",
                *(
                    " / ".join(
                        _cell(_get(ex, "scenarios", n, c, "reference", "swing_step", th), key)
                        for th in ("theta_x", "theta_y")
                    )
                    for n, c in cols
                ),
            ]
        )
    L.append(_table(head, rows) + "\n")

    # Square legs
    L.append("### Sim 2 (`square`) per leg\n")
    L.append(
        "Settling time of each axis within each leg [s from the leg's start] (2 % of the "
        "step for a moving axis, ±2 cm for one that should hold), and the leg's arrival "
        "time (all three axes settled).\n"
    )
    rows = []
    for c in CONTROLLERS:
        for leg in ex["scenarios"]["square"][c]["reference"]["legs"]:
            tgt = "(" + ", ".join(f"{v:g}" for v in leg["target_m"]) + ")"
            rows.append(
                [
                    c,
                    f"{leg['start_s']:g}-{leg['end_s']:g} s",
                    tgt,
                    *(_t(leg["position"][a]["SettlingTime"]) for a in AXES),
                    _f(max((leg["position"][a]["Overshoot"] or 0.0) for a in AXES)),
                    _t(leg["arrival_s"]),
                ]
            )
    L.append(
        _table(
            [
                "controller",
                "leg",
                "target [m]",
                "x settles",
                "y settles",
                "z settles",
                "max overshoot [%]",
                "arrival [s]",
            ],
            rows,
        )
        + "\n"
    )

    # Table 3
    L.append("## Table 3: payload swing [deg]\n")
    L.append(
        "Ours: max, mean and RMS of |θ| over the 20 s (docs/spec.md §7), and the residual swing "
        "(max |θ| after the vehicle has arrived at its last target; — if it never arrives). "
        "The paper's 'mean' is far below its RMS (0.092 vs 2.6 deg), which suggests a "
        "signed mean; we give the signed mean too. Sims 3-4: the seed-0 run. Cells: "
        "`paper / ours`.\n"
    )
    rows = []
    for n, c in cols:
        r = sc[n][c]["swing_deg"]
        e = ex["scenarios"][n][c]["reference"]
        p = PAPER_TABLE3[(n, c)]
        rows.append(
            [
                f"Sim {PAPER_SIM[n]}",
                c,
                *(f"{p[i]:g} / {_f(r['max'][i])}" for i in range(2)),
                *(f"{p[2 + i]:g} / {_f(r['mean'][i])}" for i in range(2)),
                *(_f(e["swing_signed_mean_deg"][i]) for i in range(2)),
                *(f"{p[4 + i]:g} / {_f(r['rms'][i])}" for i in range(2)),
                *(_f(r["residual"][i]) for i in range(2)),
            ]
        )
    L.append(
        _table(
            [
                "",
                "",
                "Max θx",
                "Max θy",
                "Mean θx",
                "Mean θy",
                "signed mean θx",
                "signed mean θy",
                "RMS θx",
                "RMS θy",
                "residual θx",
                "residual θy",
            ],
            rows,
        )
        + "\n"
    )

    # Other metrics
    L.append("## Other figures (reference runs)\n")
    rows = []
    for n, c in cols:
        r, e = sc[n][c], ex["scenarios"][n][c]["reference"]
        rows.append(
            [
                f"Sim {PAPER_SIM[n]}",
                c,
                f"`{r['status']}`",
                _t(e["settling_s"]),
                _f(e["tracking_rms_m"]),
                _f(e["final_error_m"]),
                _f(r["min_tension_n"]),
                _f(100 * r["saturation_fraction"]),
                _f(r["control_total_variation"]),
            ]
        )
    L.append(
        _table(
            [
                "",
                "",
                "status",
                "arrival [s]",
                "tracking RMS [m]",
                "final error [m]",
                "min tension [N]",
                "saturated [% of samples]",
                "TV(U) [normalised]",
            ],
            rows,
        )
        + "\n"
    )

    # Multi-seed
    L.append(f"## Multi-seed summaries (seeds 1..{seeds}, mean ± sample std)\n")
    L.append(
        "Over the runs with status ok; a figure undefined in a run (e.g. never settles) is "
        "left out of its mean, and the count of runs where it is defined is given where it "
        "is not all of them.\n"
    )
    multi = [(n, sc[n], ex["scenarios"][n]) for n in SCENARIO_NAMES if "seeds" in sc[n]["robust"]]
    scaled_m = ex["amplitude_scaled"]["metrics"]
    scaled_e = ex["scenarios"].get("constant_disturbance_scaled")
    if scaled_e is not None:
        multi.append((f"constant_disturbance ×{amplitude:g}", scaled_m, scaled_e))
    rows = []
    for label, mm, ee in multi:
        for c in CONTROLLERS:
            s, es = mm[c]["seeds"], ee[c]["seeds"]
            n_ok = es["statuses"]["ok"]

            def cnt(path: Sequence[Any], es: Any = es, n_ok: int = n_ok) -> str:
                k = _get(es["finite"], *path)
                return "" if k is None or int(k) == n_ok else f" ({int(k)}/{n_ok})"

            rows.append(
                [
                    label,
                    c,
                    f"{n_ok}/{s['n']}",
                    _pm(_get(es, "mean", "settling_s"), _get(es, "std", "settling_s"), _t)
                    + cnt(["settling_s"]),
                    *(
                        _pm(
                            _get(s, "mean", "position", a, "SettlingTime"),
                            _get(s, "std", "position", a, "SettlingTime"),
                            _t,
                        )
                        + cnt(["position", a, "SettlingTime"])
                        for a in AXES
                    ),
                    _pm(_get(es, "mean", "undershoot_pct"), _get(es, "std", "undershoot_pct")),
                    _pm(_get(es, "mean", "peak_swing_deg"), _get(es, "std", "peak_swing_deg")),
                    " / ".join(
                        _pm(
                            _get(s, "mean", "swing_deg", "rms", i),
                            _get(s, "std", "swing_deg", "rms", i),
                        )
                        for i in range(2)
                    ),
                    " / ".join(
                        _pm(
                            _get(s, "mean", "swing_deg", "residual", i),
                            _get(s, "std", "swing_deg", "residual", i),
                        )
                        for i in range(2)
                    ),
                    _pm(_get(s, "mean", "min_tension_n"), _get(s, "std", "min_tension_n")),
                    _pm(
                        _get(s, "mean", "control_total_variation"),
                        _get(s, "std", "control_total_variation"),
                    ),
                ]
            )
    L.append(
        _table(
            [
                "scenario",
                "",
                "ok runs",
                "arrival [s]",
                "x settles [s]",
                "y settles [s]",
                "z settles [s]",
                "undershoot [%]",
                "peak swing [deg]",
                "RMS θx / θy [deg]",
                "residual θx / θy [deg]",
                "min tension [N]",
                "TV(U)",
            ],
            rows,
        )
        + "\n"
    )
    L.append(
        f"At the paper's amplitude the constant force is at most M·0.1 m/s² = 0.5 N, next to "
        f"a weight of ~59 N: it changes almost nothing (the paper reports a 52 deg swing "
        f"here). The ×{amplitude:g} row applies {amplitude:g} times the paper's D (reference "
        "run seed 0 plus the same seeds).\n"
    )

    # Draws
    L.append("## Random draws of the seed-0 runs\n")
    d3 = ex["draws"]["constant_disturbance"].get("0", {})
    if d3:
        L.append(
            "Sim 3 (seed 0): u = ("
            + ", ".join(f"{v:.6f}" for v in d3["u"])
            + "), D = ("
            + ", ".join(f"{v:.6f}" for v in d3["accel_m_s2"])
            + ") m/s², force = ("
            + ", ".join(f"{v:.6f}" for v in d3["force_n"])
            + ") N.\n"
        )
    d4 = ex["draws"]["intermittent_disturbance"].get("0", {})
    if d4:
        L.append(f"Sim 4 (seed 0): {len(d4['pulses'])} pulses.\n")
        L.append(
            _table(
                ["#", "start [s]", "duration [s]", "u", "D [m/s²]", "force [N]"],
                [
                    [
                        str(i + 1),
                        f"{p['start_s']:.4f}",
                        f"{p['duration_s']:.4f}",
                        ", ".join(f"{v:.4f}" for v in p["u"]),
                        ", ".join(f"{v:+.3f}" for v in p["accel_m_s2"]),
                        ", ".join(f"{v:+.2f}" for v in p["force_n"]),
                    ]
                    for i, p in enumerate(d4["pulses"])
                ],
            )
            + "\n"
        )
    L.append("Every other seed's draws are in `extras.json` under `draws`.\n")

    # Paper preset
    L.append("## The paper's own controller settings\n")
    L.append(
        "Presets `paper` and `paper_adaptive`: Table 1 exactly (Q = 6/10, 15/19, 9/13, "
        "gamma = 1.5, k = 2, 6, 50), without the specification's limits on the virtual "
        "controls or the swing feedback, on Sim 1. gamma = 1.5 breaks the theorem's 0 < gamma < 1. "
        "Figure: `paper_preset_states.png`.\n"
    )
    for _text, verdict, lines in claims(rep)[-1:]:
        L += [f"- {s}" for s in lines]
        L.append(f"\nVerdict: {verdict}.\n")

    # Variants
    if ex["variants"]:
        L.append("## Variations of the adaptive law (reference runs)\n")
        L.append(
            "docs/spec.md §5: where the adaptation acts. `adaptive` is the paper's law on the "
            "finite-time gains with the specification's `sqrt(1+λ²) − 1`; the others adapt the "
            "switching gain D (learning the disturbance bound), both, or use the paper's "
            "`sqrt(1+λ²)` form. Same defaults otherwise; none tuned to a scenario.\n"
        )
        rows = []
        for n in SCENARIO_NAMES:
            entries = [
                ("robust", ex["scenarios"][n]["robust"]["reference"], sc[n]["robust"]),
                ("adaptive", ex["scenarios"][n]["adaptive"]["reference"], sc[n]["adaptive"]),
            ]
            entries += [(v, e, e["run"]) for v, e in ex["variants"][n].items()]
            for v, e, r in entries:
                rows.append(
                    [
                        f"Sim {PAPER_SIM[n]}",
                        v,
                        f"`{e['status']}`",
                        _t(e["settling_s"]),
                        _f(e["undershoot_pct"]),
                        _f(e["peak_swing_deg"]),
                        " / ".join(_f(x) for x in r["swing_deg"]["residual"]),
                        _f(r["control_total_variation"]),
                    ]
                )
        L.append(
            _table(
                [
                    "",
                    "controller",
                    "status",
                    "arrival [s]",
                    "undershoot [%]",
                    "peak swing [deg]",
                    "residual θx / θy [deg]",
                    "TV(U)",
                ],
                rows,
            )
            + "\n"
        )

    if figures:
        L.append("## Figures\n")
        rows = []
        for n in SCENARIO_NAMES:
            k = PAPER_SIM[n]
            rows.append(
                [
                    f"Fig. {2 * k}",
                    f"`{n}_states.png`",
                    "positions x, y, z [m] with the reference; swing θx, θy [deg]; "
                    "cable tension [N]; robust and adaptive overlaid",
                ]
            )
            rows.append(
                [
                    f"Fig. {2 * k + 1}",
                    f"`{n}_inputs.png`",
                    "tilt angles α_i, β_i [deg] and rotor speeds ω_i [rad/s], robust | adaptive",
                ]
            )
        rows.append(["—", "`paper_preset_states.png`", "the paper's Table 1 settings on Sim 1"])
        L.append(_table(["paper", "file", "content"], rows) + "\n")
    return "\n".join(L)


def summary(rep: Reproduction, out: str | Path | None) -> str:
    """A one-screen summary for the console."""
    m, ex = rep.metrics, rep.extras
    phases = ", ".join(f"{k} {v:.1f} s" for k, v in rep.timings.items())
    lines = [f"slung {m['slung_version']} reproduce: done in {rep.elapsed:.1f} s ({phases})"]
    lines.append(
        f"{'scenario':<26}{'controller':<11}{'status':<12}{'arrival [s]':>12}"
        f"{'peak swing [°]':>15}{'residual [°]':>13}{'min T [N]':>10}"
    )
    for n in SCENARIO_NAMES:
        for c in CONTROLLERS:
            r, e = m["scenarios"][n][c], ex["scenarios"][n][c]["reference"]
            res = max((v for v in r["swing_deg"]["residual"] if v is not None), default=None)
            lines.append(
                f"{n:<26}{c:<11}{r['status']:<12}{_t(e['settling_s']):>12}"
                f"{_f(e['peak_swing_deg']):>15}{_f(res):>13}{_f(r['min_tension_n']):>10}"
            )
    for text, verdict, _lines in claims(rep):
        lines.append(f"[{verdict}] {text.split(' Measured:')[0]}")
    if out is not None:
        lines.append(f"report: {Path(out) / 'report.md'}  (metrics.json, extras.json, *.png)")
    return "\n".join(lines)
