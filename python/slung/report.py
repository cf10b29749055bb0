"""Reproduce the paper: run its four scenarios with both controllers, measure, and write
``report.md``, ``metrics.json``, ``extras.json`` and figures (``slung reproduce``).

:func:`reproduce` plans the runs (:class:`Plan`), executes them through
:func:`slung.batch.run_prepared` (the figures are drawn while the seed runs proceed),
measures each with :func:`slung.evaluation.evaluate`, assembles the two documents (shape in
``docs/reproduce.md``), judges the paper's claims once (:func:`slung.claims.judge`) and
renders the report (:func:`slung.render.render_report`). The paper's numbers are in
:mod:`slung.paper`.
"""

from __future__ import annotations

import contextlib
import json
import sys
import threading
import time
import warnings
from collections.abc import Callable, Mapping
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, TextIO

from . import __version__
from .batch import Job, prepare, run_many, run_prepared
from .claims import CONTROLLERS, Claim, Context, judge
from .control import Adaptive, Controller
from .disturbances import Generated
from .errors import SlackCableWarning, parameter_error
from .evaluation import RunRecord, aggregate, evaluate, json_clean, seed_details
from .output import OutputDir
from .paper import PAPER_SIM, PAPER_TABLE2, PAPER_TABLE3, TABLE1_GAMMA
from .plots import DEFAULT_DPI, FORMATS
from .progress import ProgressBar
from .render import fmt_number, fmt_time, render_report
from .result import Result
from .scenarios import PAPER, Scenario, preset

__all__ = [
    "PAPER_TABLE2",
    "PAPER_TABLE3",
    "Job",
    "Plan",
    "Reproduction",
    "aggregate",
    "evaluate",
    "reproduce",
    "run_many",
]

PAPER_PRESETS = ("paper", "paper_adaptive")

# --------------------------------------------------------------------------- the plan


@dataclass
class Plan:
    """What :func:`reproduce` runs: the paper's ``scenarios`` (as run, i.e. with a
    ``duration`` override applied), the constant disturbance ``scaled`` by ``amplitude``,
    ``seeds`` more seeds (1..seeds) of each random scenario logged every ``log_every``
    steps, whether the ``variants`` of the adaptive law and the ``figures`` are made, every
    :class:`Job`, and the :class:`~slung.claims.Context` the claims are measured with; the
    figures' file format (``png``, ``pdf``, ``svg``) and PNG ``dpi``, and whether an
    animation of each scenario is written (``animate``)."""

    scenarios: dict[str, Scenario]
    scaled: Scenario
    seeds: int
    amplitude: float
    log_every: int
    variants: bool
    figures: bool
    jobs: list[Job] = field(default_factory=list)
    context: Context = field(default_factory=Context)
    figure_format: str = "png"
    dpi: int = DEFAULT_DPI
    animate: bool = False

    @property
    def seed_list(self) -> list[int]:
        return list(range(1, self.seeds + 1))

    @property
    def reference_seed(self) -> int | None:
        """The seed of the random scenarios' reference runs (their files' ``seed``)."""
        return next((sc.seed for sc in self.scenarios.values() if sc.random), None)


def _variants() -> dict[str, Controller]:
    """Variations of the adaptive law (docs/spec.md §5), each with the robust defaults otherwise."""
    return {
        "adaptive D (switching_gain)": Controller(adaptive=Adaptive(target="switching_gain")),
        "adaptive nu and D (both)": Controller(adaptive=Adaptive(target="both")),
        "paper form sqrt(1+l^2)": Controller(adaptive=Adaptive(form="paper")),
    }


def _jobs(plan: Plan) -> list[Job]:
    """Every run: reference runs (kept for figures) and seed runs of each scenario, the
    scaled constant disturbance, the paper's presets on the step, and the variants."""
    jobs: list[Job] = []
    for sc in [*plan.scenarios.values(), plan.scaled]:
        seed_settings = replace(sc.settings, log_every=plan.log_every)
        for c in CONTROLLERS:
            jobs.append(Job(sc, c, label=f"{sc.name}/{c}", keep=True))
            if sc.random:
                jobs += [
                    Job(sc, c, seed=s, settings=seed_settings, label=f"{sc.name}/{c}/seed")
                    for s in plan.seed_list
                ]
    for c in PAPER_PRESETS:
        jobs.append(Job(plan.scenarios["step"], c, label=f"paper_preset/{c}", keep=True))
    if plan.variants:
        for name, sc in plan.scenarios.items():
            for vname, ctrl in _variants().items():
                jobs.append(Job(sc, ctrl, label=f"variant/{name}/{vname}"))
    return jobs


def _context(scenarios: Mapping[str, Scenario]) -> Context:
    step = scenarios["step"]
    return Context(
        settling_pct=100 * step.metrics.settling_threshold,
        swing_band_deg=step.metrics.swing_band_deg,
        duration_s=max(sc.settings.duration for sc in scenarios.values()),
        moving_legs={
            name: sum(g.origin != g.target for g in sc.legs)
            for name, sc in scenarios.items()
            if len(sc.legs) > 1
        },
    )


def make_plan(
    *,
    seeds: int = 20,
    amplitude: float = 10.0,
    variants: bool = True,
    figures: bool = True,
    log_every: int = 1,
    duration: float | None = None,
    figure_format: str = "png",
    dpi: int = DEFAULT_DPI,
    animate: bool = False,
) -> Plan:
    """The runs of :func:`reproduce` (same arguments)."""
    if figure_format not in FORMATS:
        raise parameter_error("figure_format", figure_format, "one of " + ", ".join(FORMATS))
    if isinstance(dpi, bool) or not isinstance(dpi, int) or not 10 <= dpi <= 2400:
        raise parameter_error("dpi", dpi, "an integer in [10, 2400] [dots per inch]")
    scenarios = {name: preset(name) for name in PAPER}
    if duration is not None:
        scenarios = {
            n: sc.with_(settings=replace(sc.settings, duration=float(duration)))
            for n, sc in scenarios.items()
        }
    scaled = scenarios["constant_disturbance"].with_(
        name="constant_disturbance_scaled", amplitude=float(amplitude)
    )
    plan = Plan(scenarios, scaled, seeds, float(amplitude), int(log_every), variants, figures)
    plan.figure_format, plan.dpi, plan.animate = figure_format, dpi, animate
    plan.jobs = _jobs(plan)
    plan.context = _context(scenarios)
    return plan


# --------------------------------------------------------------------------- running


@dataclass
class Reproduction:
    """Everything :func:`reproduce` produced: the ``metrics`` and ``extras`` documents,
    kept Results (for figures), the files written, the wall time [s] and its phases, the
    console summary, the :class:`Plan` that was run and the paper's claims judged on it."""

    metrics: dict[str, Any]
    extras: dict[str, Any]
    plan: Plan
    results: dict[str, dict[str, Result]] = field(default_factory=dict)
    files: list[Path] = field(default_factory=list)
    elapsed: float = 0.0
    timings: dict[str, float] = field(default_factory=dict)
    summary: str = ""
    claims: list[Claim] = field(default_factory=list)
    failed: list[str] = field(default_factory=list)
    """The runs of the paper's four scenarios (robust and adaptive, every seed) that did
    not end ok, as ``label (seed, status)``: ``slung reproduce`` then exits with 1. The
    runs with the paper's own settings and the variants are reported, not counted."""


def _slim(result: Result) -> Result:
    """A copy keeping only what the figures need."""
    return result.keeping(
        (
            "time",
            "position",
            "reference",
            "swing",
            "tension",
            "actuators",
            "u",
            "euler",
            "payload_position",
        )
    )


def _kept(rec: RunRecord) -> Result:
    """The Result a reference run kept for the figures."""
    if rec.result is None:
        raise RuntimeError(f"run {rec.extra.label!r} kept no Result")
    return rec.result


def _evaluate_keep(job: Job, result: Result, generated: Generated) -> RunRecord:
    rec = evaluate(job, result, generated)
    if job.keep:
        rec.result = _slim(result)
    return rec


def _execute(
    plan: Plan, workers: int | None, progress: bool, figures_dir: OutputDir | None
) -> tuple[dict[int, RunRecord], list[Path], float]:
    """Run every job: the reference runs first (their Results make the figures), then the
    rest in a background thread while the figures are drawn (plotting is single-threaded
    Python, the runs are not). Returns the records by ``id(job)``, the figure files and
    the time spent drawing [s]. Ctrl-C (which only this, the main, thread receives) or
    any error while drawing stops the background runs before it propagates."""
    jobs = plan.jobs
    ref_jobs = [j for j in jobs if j.keep]
    rest_jobs = [j for j in jobs if not j.keep]
    bar = ProgressBar("slung reproduce", stream=sys.stderr)

    def prog(offset: int) -> Callable[[int, int], Any] | None:
        return (lambda d, _t: bar.update(offset + d, len(jobs))) if progress else None

    figure_files: list[Path] = []
    t_fig = 0.0
    with bar, warnings.catch_warnings():
        warnings.simplefilter("ignore", SlackCableWarning)  # reported through the status
        ref_prepared, rest_prepared = prepare(ref_jobs), prepare(rest_jobs)
        ref_records = run_prepared(ref_prepared, _evaluate_keep, workers, prog(0))
        rest_progress = prog(len(ref_jobs))
        if figures_dir is not None:
            stop = threading.Event()
            with ThreadPoolExecutor(max_workers=1) as background:
                pending = background.submit(
                    run_prepared, rest_prepared, _evaluate_keep, workers, rest_progress, stop
                )
                try:
                    t1 = time.perf_counter()
                    by_label = {j.label: r for j, r in zip(ref_jobs, ref_records)}
                    figure_files = write_figures(by_label, plan, figures_dir)
                    t_fig = time.perf_counter() - t1
                    rest_records = pending.result()
                except BaseException:
                    stop.set()  # the background batch ends within ~20 ms
                    raise
        else:
            rest_records = run_prepared(rest_prepared, _evaluate_keep, workers, rest_progress)
    pairs = zip([*ref_jobs, *rest_jobs], [*ref_records, *rest_records])
    return {id(j): r for j, r in pairs}, figure_files, t_fig


# --------------------------------------------------------------------------- the documents


def _settings_document(plan: Plan) -> dict[str, Any]:
    """``metrics.json`` → ``settings``: everything needed to rerun."""
    step = plan.scenarios["step"]
    return {
        "seeds": plan.seeds,
        "reference_seed": plan.reference_seed,
        "seed_list": plan.seed_list,
        "simulation": step.settings.to_dict(),
        "seed_runs_log_every": plan.log_every,
        "initial": step.initial.to_dict(),
        "plant": step.plant.to_dict(),
        "controllers": {c: step.controller(c).to_dict() for c in (*CONTROLLERS, *PAPER_PRESETS)},
        "variants": {v: ctrl.to_dict() for v, ctrl in _variants().items()} if plan.variants else {},
        "runs": {sc.name: sc.to_dict() for sc in [*plan.scenarios.values(), plan.scaled]},
        "metrics": {
            **step.metrics.to_dict(),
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
            n: {**sc.disturbance.to_dict(), "amplitude": sc.amplitude}
            for n, sc in plan.scenarios.items()
            if sc.random
        },
    }


def _controller_documents(
    sc: Scenario, c: str, by_label: Mapping[str, list[RunRecord]]
) -> tuple[dict[str, Any], dict[str, Any]]:
    """One scenario and controller: its RUN (metrics.json) and its extras (the reference
    run's details; random scenarios: the seeds' statistics)."""
    ref = by_label[f"{sc.name}/{c}"][0]
    run = ref.run.to_dict()
    extra: dict[str, Any] = {"reference": ref.extra.to_dict()}
    if sc.random:
        seeded = by_label.get(f"{sc.name}/{c}/seed", [])
        run["seeds"] = aggregate([r.run.to_dict() for r in seeded], n=len(seeded))
        extra["seeds"] = seed_details(seeded)
    return run, extra


def _draws(sc: Scenario, by_label: Mapping[str, list[RunRecord]]) -> dict[str, Any]:
    """Every random draw of a scenario's runs, by seed (the first controller's runs: the
    draws depend on the seed only)."""
    if not sc.random:
        return {}
    records = [*by_label[f"{sc.name}/{CONTROLLERS[0]}"]]
    records += by_label.get(f"{sc.name}/{CONTROLLERS[0]}/seed", [])
    return {str(r.draws["seed"]): r.draws for r in records}


def _with_run(rec: RunRecord) -> dict[str, Any]:
    return rec.extra.to_dict() | {"run": rec.run.to_dict()}


def _documents(
    plan: Plan, by_label: Mapping[str, list[RunRecord]]
) -> tuple[dict[str, Any], dict[str, Any], dict[str, dict[str, Result]]]:
    """``metrics.json``, ``extras.json`` (NaN not yet cleaned) and the kept Results."""
    metrics_scen: dict[str, Any] = {}
    extras_scen: dict[str, Any] = {}
    results: dict[str, dict[str, Result]] = {}
    draws: dict[str, Any] = {}
    for sc in [*plan.scenarios.values(), plan.scaled]:
        docs = {c: _controller_documents(sc, c, by_label) for c in CONTROLLERS}
        metrics_scen[sc.name] = {c: run for c, (run, _) in docs.items()}
        extras_scen[sc.name] = {c: extra for c, (_, extra) in docs.items()}
        results[sc.name] = {c: _kept(by_label[f"{sc.name}/{c}"][0]) for c in CONTROLLERS}
        draws[sc.name] = _draws(sc, by_label)
    presets = {c: by_label[f"paper_preset/{c}"][0] for c in PAPER_PRESETS}
    results["paper_preset"] = {c: _kept(rec) for c, rec in presets.items()}
    variants: dict[str, Any] = {}
    if plan.variants:
        variants = {
            name: {v: _with_run(by_label[f"variant/{name}/{v}"][0]) for v in _variants()}
            for name in plan.scenarios
        }
    metrics = {
        "slung_version": __version__,
        "settings": _settings_document(plan),
        "scenarios": {n: metrics_scen[n] for n in plan.scenarios},
    }
    extras = {
        "slung_version": __version__,
        "scenarios": extras_scen,
        "amplitude_scaled": {
            "scenario": "constant_disturbance",
            "amplitude": plan.amplitude,
            "metrics": metrics_scen[plan.scaled.name],
        },
        "paper_preset": {c: _with_run(rec) for c, rec in presets.items()},
        "variants": variants,
        "draws": draws,
    }
    return metrics, extras, results


# --------------------------------------------------------------------------- reproduce


def reproduce(
    out: str | Path | OutputDir | None = "reproduce",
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
    force: bool = False,
    figure_format: str = "png",
    dpi: int = DEFAULT_DPI,
    animate: bool = False,
) -> Reproduction:
    """Run the paper's four scenarios with the robust and adaptive controllers and write
    the report into ``out`` (None: write nothing). ``out`` is checked before any run
    (:class:`slung.output.OutputDir`: a non-empty directory that slung did not make is
    refused unless ``force``); every file is written to a temporary name and all are
    renamed into place together at the end, so an interrupted reproduction leaves the
    directory as it was.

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
    shortens every run (for quick checks; the paper's runs are 20 s). ``figure_format``
    (``png``, ``pdf``, ``svg``) and ``dpi`` (PNG) are the figures'; ``animate`` writes
    ``NAME.gif`` for each scenario, robust and adaptive side by side (:func:`slung.animate`).
    """
    t0 = time.perf_counter()
    stream = stream or sys.stdout
    if out is not None and not isinstance(out, OutputDir):
        out = OutputDir(out, force=force)
    plan = make_plan(
        seeds=seeds,
        amplitude=amplitude,
        variants=variants,
        figures=figures,
        log_every=log_every,
        duration=duration,
        figure_format=figure_format,
        dpi=dpi,
        animate=animate,
    )
    out_dir = None if out is None else out.check(output_names(plan))
    with contextlib.nullcontext() if out_dir is None else out_dir.all_or_nothing():
        figures_dir = out_dir if figures else None
        by_id, figure_files, t_fig = _execute(plan, workers, progress, figures_dir)
        t_runs = time.perf_counter() - t0
        by_label: dict[str, list[RunRecord]] = {}
        for job in plan.jobs:
            by_label.setdefault(job.label, []).append(by_id[id(job)])
        metrics, extras, results = _documents(plan, by_label)
        rep = Reproduction(json_clean(metrics), json_clean(extras), plan, results)
        rep.claims = judge(rep.metrics, rep.extras, list(plan.scenarios), plan.context)
        rep.failed = [
            f"{job.label} (seed {by_id[id(job)].run.seed}, {by_id[id(job)].run.status})"
            for job in plan.jobs
            if job.label.split("/")[0] in plan.scenarios and by_id[id(job)].run.status != "ok"
        ]
        rep.timings["runs (with figures alongside)" if figure_files else "runs"] = t_runs
        if figure_files:
            rep.timings["figures"] = t_fig
        rep.elapsed = time.perf_counter() - t0
        if out_dir is not None:
            out_dir.write_text("metrics.json", json.dumps(rep.metrics, indent=1) + "\n")
            out_dir.write_text("extras.json", json.dumps(rep.extras, indent=1) + "\n")
            out_dir.write_text("report.md", render_report(rep))
    if out_dir is not None:
        rep.files = list(out_dir.written)
    rep.summary = summary(rep, None if out_dir is None else out_dir.path, plan.figure_format)
    stream.write(rep.summary + "\n")
    return rep


def summary(rep: Reproduction, out: str | Path | None, figure_format: str = "png") -> str:
    """A one-screen summary for the console."""
    m, ex = rep.metrics, rep.extras
    phases = ", ".join(f"{k} {v:.1f} s" for k, v in rep.timings.items())
    lines = [f"slung {m['slung_version']} reproduce: done in {rep.elapsed:.1f} s ({phases})"]
    lines.append(
        f"{'scenario':<26}{'controller':<11}{'status':<12}{'arrival [s]':>12}"
        f"{'peak swing [°]':>15}{'residual [°]':>13}{'min T [N]':>10}"
    )
    for n in m["scenarios"]:
        for c in CONTROLLERS:
            r, e = m["scenarios"][n][c], ex["scenarios"][n][c]["reference"]
            res = max((v for v in r["swing_deg"]["residual"] if v is not None), default=None)
            lines.append(
                f"{n:<26}{c:<11}{r['status']:<12}{fmt_time(e['settling_s']):>12}"
                f"{fmt_number(e['peak_swing_deg']):>15}{fmt_number(res):>13}"
                f"{fmt_number(r['min_tension_n']):>10}"
            )
    for claim in rep.claims:
        lines.append(f"[{claim.verdict}] {claim.text}")
    if out is not None:
        lines.append(
            f"report: {Path(out) / 'report.md'}  (metrics.json, extras.json, *.{figure_format})"
        )
    return "\n".join(lines)


# --------------------------------------------------------------------------- figures


def output_names(plan: Plan) -> list[str]:
    """The files :func:`reproduce` writes for ``plan``."""
    ext = plan.figure_format
    figures = [f"{n}_{kind}.{ext}" for n in plan.scenarios for kind in ("states", "inputs")]
    figures.append(f"paper_preset_states.{ext}")
    if plan.animate:
        figures += [f"{n}.gif" for n in plan.scenarios]
    return [*(figures if plan.figures else []), "metrics.json", "extras.json", "report.md"]


def write_figures(records: Mapping[str, RunRecord], plan: Plan, out: OutputDir) -> list[Path]:
    """The per-scenario figures from the reference runs' records (by job label), in
    ``plan.figure_format``: ``NAME_states`` (paper Figs 2, 4, 6, 8, with the settling
    bands and each run's arrival / delivered markers), ``NAME_inputs`` (Figs 3, 5, 7, 9:
    actuators and commanded rates U, both controllers overlaid, limits drawn) and
    ``paper_preset_states``; with ``plan.animate``, ``NAME.gif`` (robust and adaptive side
    by side)."""
    from .animate import animate
    from .plots import plot_inputs, plot_states, run_events

    ext, dpi = plan.figure_format, plan.dpi
    files = []
    for name, sc in plan.scenarios.items():
        fig_no = 2 * PAPER_SIM[name]
        labels = {c: f"{name}/{c}" for c in CONTROLLERS}
        runs = {c: _kept(records[label]) for c, label in labels.items()}
        events = {c: run_events(records[label]) for c, label in labels.items()}
        draws = records[f"{name}/{CONTROLLERS[0]}"].draws
        pulses = [(p["start_s"], p["start_s"] + p["duration_s"]) for p in draws.get("pulses", [])]
        seed = f", seed {sc.seed}" if sc.random else ""
        fig = plot_states(
            runs,
            title=f"{name}{seed}: positions, attitude and payload swing (cf. paper Fig. {fig_no})",
            pulses=pulses,
            scenario=sc,
            events=events,
        )
        files.append(out.save_figure(fig, f"{name}_states.{ext}", dpi=dpi))
        fig = plot_inputs(
            runs,
            title=f"{name}{seed}: actuators and commanded rates U (cf. paper Fig. {fig_no + 1})",
            plant=sc.plant,
        )
        files.append(out.save_figure(fig, f"{name}_inputs.{ext}", dpi=dpi))
        if plan.animate:
            with out.writing(f"{name}.gif") as path:
                animate(runs, path, plant=sc.plant)
            files.append(out.file(f"{name}.gif"))
    fig = plot_states(
        {c: _kept(records[f"paper_preset/{c}"]) for c in PAPER_PRESETS},
        title=f"step with the paper's Table 1 settings (gamma = {TABLE1_GAMMA:g}, no limits, "
        "no swing feedback)",
    )
    files.append(out.save_figure(fig, f"paper_preset_states.{ext}", dpi=dpi))
    return files
