"""Compare the controllers (``slung compare``): every controller on the comparison's
scenarios, each with the swing feedback off and on; a table per scenario, a ranking with
the conditions it holds under, and figures (docs/control.md §14).

:func:`make_jobs` plans the runs (:data:`SCENARIOS` that are shipped x :data:`CONTROLLERS`
x swing feedback off/on), :func:`compare` runs them through :func:`slung.batch.run_many`,
measures each with :func:`slung.evaluation.compare_figures` and writes ``comparison.md``
(:func:`render`), ``comparison.json`` and one figure per scenario and swing setting
through :class:`slung.output.OutputDir`. Every number in the text comes from the runs.
"""

from __future__ import annotations

import json
import math
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

from . import __version__
from .batch import Job, run_many
from .control import Controller, Feedback
from .disturbances import Generated
from .evaluation import RESIDUAL_WINDOW_S, ComparisonFigures, compare_figures, json_clean
from .output import OutputDir
from .progress import ProgressBar
from .result import Result
from .scenarios import Scenario, preset, shipped

__all__ = ["CONTROLLERS", "SCENARIOS", "Comparison", "Entry", "compare", "make_jobs", "render"]

SCENARIOS: tuple[str, ...] = (
    "step",
    "square",
    "quad_step",
    "quad_circle",
    "step_shaped",
    "gusty_step",
)
"""The scenarios the comparison flies, those of them that are shipped (:func:`shipped`)."""
CONTROLLERS: tuple[str, ...] = ("robust", "adaptive", "geometric", "pid")
"""The controllers, by their scenario-file names."""
SWING = ("off", "on")
"""Swing feedback off (k_s = 0) and on (k_s as the scenario gives its controllers)."""


@dataclass
class Entry:
    """One run of the comparison and what it measured."""

    scenario: str
    controller: str
    swing: str
    swing_gain: float
    figures: ComparisonFigures


@dataclass
class Comparison:
    """What :func:`compare` ran and measured: the ``entries`` in plan order, the scenarios
    and controllers as run, the kept results (for the figures), the files written and the
    wall time [s]."""

    entries: list[Entry]
    scenarios: dict[str, Scenario]
    controllers: dict[tuple[str, str, str], Feedback]
    results: dict[tuple[str, str, str], Result] = field(default_factory=dict)
    files: list[Path] = field(default_factory=list)
    elapsed: float = 0.0

    @property
    def all_ok(self) -> bool:
        return all(e.figures.status == "ok" for e in self.entries)


def _label(scenario: str, controller: str, swing: str) -> str:
    return f"{scenario}/{controller}/swing {swing}"


def make_jobs(scenarios: dict[str, Scenario]) -> list[Job]:
    """Every run: each scenario x :data:`CONTROLLERS` x swing feedback off and on. Off
    sets k_s = 0; on keeps the k_s the scenario gives the controller (its default unless
    the file overrides it)."""
    jobs = []
    for name, sc in scenarios.items():
        for c in CONTROLLERS:
            on = sc.controller(c)
            for swing in SWING:
                ctrl = on.with_(swing_gain=0.0) if swing == "off" else on
                jobs.append(Job(sc, ctrl, label=_label(name, c, swing), keep=True))
    return jobs


def _slim(result: Result) -> Result:
    return result.keeping(("time", "position", "reference", "euler", "swing", "tension"))


def compare(
    out: str | Path | None,
    *,
    scenarios: Sequence[str] | None = None,
    workers: int | None = None,
    progress: bool = True,
    force: bool = False,
    stream: TextIO | None = None,
) -> Comparison:
    """Run the comparison and, with ``out``, write ``comparison.md``, ``comparison.json``
    and ``compare_NAME_swing_on.png`` / ``_swing_off.png`` there (the directory is checked
    before any run). ``scenarios`` defaults to those of :data:`SCENARIOS` that are shipped.
    Prints a summary to ``stream`` (stdout)."""
    stream = stream or sys.stdout
    directory = OutputDir(out, force=force).check() if out is not None else None
    names = [n for n in (scenarios or SCENARIOS) if n in shipped()]
    by_name = {n: preset(n) for n in names}
    jobs = make_jobs(by_name)
    t0 = time.perf_counter()

    def reduce(job: Job, result: Result, _generated: Generated) -> tuple[ComparisonFigures, Result]:
        return compare_figures(job, result), _slim(result)

    with ProgressBar("slung compare", stream=sys.stderr) as bar:
        bar.enabled = bar.enabled and progress
        measured = run_many(jobs, reduce=reduce, workers=workers, progress=bar.update)
    comparison = Comparison([], by_name, {})
    for job, (figures, result) in zip(jobs, measured):
        scenario, controller, swing = job.label.split("/")
        swing = swing.removeprefix("swing ")
        ctrl: Feedback = job.controller  # type: ignore[assignment]
        key = (scenario, controller, swing)
        comparison.controllers[key] = ctrl
        comparison.results[key] = result
        comparison.entries.append(Entry(scenario, controller, swing, ctrl.swing_gain, figures))
    comparison.elapsed = time.perf_counter() - t0
    if directory is not None:
        comparison.files = _write(comparison, directory)
    stream.write(summary(comparison) + "\n")
    return comparison


def _write(comparison: Comparison, directory: OutputDir) -> list[Path]:
    from .plots import plot_states

    files = [
        directory.write_text("comparison.md", render(comparison)),
        directory.write_text(
            "comparison.json", json.dumps(json_clean(document(comparison)), indent=1) + "\n"
        ),
    ]
    for name in comparison.scenarios:
        for swing in SWING:
            runs = {c: comparison.results[(name, c, swing)] for c in CONTROLLERS}
            figure = plot_states(runs, title=f"{name}: every controller, swing feedback {swing}")
            files.append(
                directory.save_figure(figure, f"compare_{name}_swing_{swing}.png", dpi=110)
            )
    return files


# --------------------------------------------------------------------------- the documents


def document(comparison: Comparison) -> dict[str, Any]:
    """``comparison.json``: the conditions and every run's figures."""
    return {
        "slung_version": __version__,
        "conditions": {
            name: {
                "scenario": sc.to_dict(),
                "plant": sc.plant.to_dict(),
                "controllers": {
                    f"{c}/swing {s}": comparison.controllers[(name, c, s)].to_dict()
                    for c in CONTROLLERS
                    for s in SWING
                },
            }
            for name, sc in comparison.scenarios.items()
        },
        "residual_window_s": RESIDUAL_WINDOW_S,
        "runs": [
            {
                "scenario": e.scenario,
                "controller": e.controller,
                "swing_feedback": e.swing,
                "swing_gain": e.swing_gain,
                **e.figures.to_dict(),
            }
            for e in comparison.entries
        ],
    }


def _num(v: float, digits: int = 2) -> str:
    return "–" if v is None or not math.isfinite(v) else f"{v:.{digits}f}"


def _time(v: float) -> str:
    return "never" if not math.isfinite(v) else f"{v:.2f}"


def _primary(e: Entry) -> float:
    """What the ranking orders by first: the delivered time of a step, the tracking RMS of
    a curve; infinite for a run that failed or never delivered."""
    f = e.figures
    value = f.delivered_s if f.kind == "step" else f.tracking_rms_m
    return value if f.status == "ok" and math.isfinite(value) else math.inf


def _rank_key(e: Entry) -> tuple[float, float, float]:
    """The ranking's order: the primary figure, then (steps never delivered) the arrival
    time, then the peak swing; failed runs last."""
    f = e.figures
    failed = f.status != "ok"
    arrival = f.arrival_s if not failed and math.isfinite(f.arrival_s) else math.inf
    return (_primary(e), arrival, math.inf if failed else f.peak_swing_deg)


def _entries(comparison: Comparison, scenario: str, swing: str | None = None) -> list[Entry]:
    return [
        e
        for e in comparison.entries
        if e.scenario == scenario and (swing is None or e.swing == swing)
    ]


def _structure(ctrl: Feedback, sc: Scenario) -> str:
    if not isinstance(ctrl, Controller):
        return ""
    law = "adaptive FT-MSSC" if ctrl.adaptive is not None else "robust FT-MSSC"
    cascaded = ctrl.structure == "cascaded" or (
        ctrl.structure == "auto" and not sc.plant.vehicle.tilt
    )
    return f"{law}, {'cascaded' if cascaded else 'six channels'}"


def _settings(settings: dict[str, Any]) -> str:
    parts = []
    for k, v in settings.items():
        if k == "swing_gain":
            continue
        if isinstance(v, dict):
            v = "{" + _settings(v) + "}"
        elif isinstance(v, (tuple, list)):
            v = "(" + ", ".join(f"{x:g}" for x in v) + ")"
        elif isinstance(v, float):
            v = f"{v:g}"
        parts.append(f"{k} = {v}")
    return ", ".join(parts)


def _table(comparison: Comparison, name: str) -> list[str]:
    entries = _entries(comparison, name)
    curve = entries[0].figures.kind == "curve"
    sc = comparison.scenarios[name]
    middle = (
        f"tracking RMS, t ≥ {sc.metrics.tracking_from:g} s [m]"
        if curve
        else "arrival [s] | delivered [s]"
    )
    lines = [
        f"| controller | swing feedback, k_s [1/s] | status | {middle} | peak swing [°] | "
        f"residual swing [°] | effort | saturated [%] |",
        "|---|---|---|" + ("---|" if curve else "---|---|") + "---|---|---|---|",
    ]
    for e in entries:
        f = e.figures
        status = f.status if f.status == "ok" else f"{f.status} at {f.end_time_s:.2f} s"
        value = (
            _num(f.tracking_rms_m, 3) if curve else f"{_time(f.arrival_s)} | {_time(f.delivered_s)}"
        )
        lines.append(
            f"| {e.controller} | {e.swing}, {e.swing_gain:g} | {status} | {value} | "
            f"{_num(f.peak_swing_deg)} | {_num(f.residual_swing_deg, 3)} | {_num(f.effort, 3)} | "
            f"{_num(f.saturation_pct)} |"
        )
    return lines


def ranked(comparison: Comparison, name: str, swing: str) -> list[Entry]:
    """The runs of scenario ``name`` with swing feedback ``swing``, best first."""
    return sorted(_entries(comparison, name, swing), key=_rank_key)


def _ranking(comparison: Comparison, name: str, swing: str) -> str:
    entries = ranked(comparison, name, swing)
    curve = entries[0].figures.kind == "curve"
    unit = " m" if curve else " s"
    parts = []
    for e in entries:
        value = _primary(e)
        if math.isfinite(value):
            parts.append(f"{e.controller} {value:.{3 if curve else 2}f}{unit}")
        elif e.figures.status != "ok":
            parts.append(f"{e.controller} ({e.figures.status})")
        elif math.isfinite(e.figures.arrival_s):
            parts.append(f"{e.controller} (never delivered; arrival {e.figures.arrival_s:.2f} s)")
        else:
            parts.append(f"{e.controller} (never delivered, never arrived)")
    return ", ".join(parts)


def _least_swing(comparison: Comparison, name: str, swing: str) -> Entry:
    return min(_entries(comparison, name, swing), key=lambda e: e.figures.peak_swing_deg)


def render(comparison: Comparison) -> str:
    """``comparison.md``: conditions, a table per scenario, the ranking."""
    n = len(comparison.entries)
    lines = [
        "# Controller comparison",
        "",
        f"slung {__version__}: {n} runs ({len(comparison.scenarios)} scenarios × "
        f"{len(CONTROLLERS)} controllers × swing feedback off and on) in "
        f"{comparison.elapsed:.1f} s. Every number below is measured on these runs.",
        "",
        "## Conditions",
        "",
        "- **Simulation.** Exact state feedback (the controllers read the true state; the "
        "FT-MSSC also the true acceleration), no sensor noise, no delay, zero-order hold at "
        "the control period; the plant is the project's model (docs/model.md).",
        "- **Controllers** (their defaults; none tuned to a scenario):",
    ]
    first = next(iter(comparison.scenarios))
    for c in CONTROLLERS:
        for name, sc in comparison.scenarios.items():
            ctrl = comparison.controllers[(name, c, "on")]
            structure = _structure(ctrl, sc)
            note = f" ({structure})" if structure else ""
            if name == first or structure != _structure(
                comparison.controllers[(first, c, "on")], comparison.scenarios[first]
            ):
                where = "" if name == first else f" on {name}"
                lines.append(f"  - `{c}`{where}{note}: {_settings(ctrl.to_dict())}.")
    lines += [
        "- **Saturation, the same for all**: the position error's velocity command is limited "
        "to ±v_max and the velocity error's acceleration command to ±a_max, per axis, with "
        "the reference's own velocity and acceleration fed forward on top (values above).",
        "- **Swing feedback**: every controller runs twice, with the payload-offset feedback "
        "k_s l (r(θ) − r*) at the velocity level off (k_s = 0) and on (k_s as in each "
        "table); r* is the offset of a payload carried along the reference without swinging "
        "(zero on a held target).",
        "- **Scenarios**:",
    ]
    for name, sc in comparison.scenarios.items():
        vehicle = "tilting rotors" if sc.plant.vehicle.tilt else "fixed rotors (tilt = false)"
        lines.append(
            f"  - `{name}` ({vehicle}, {sc.settings.duration:g} s, step {sc.settings.dt:g} s, "
            f"control every {sc.settings.control_period:g} s): {sc.description}"
        )
    metrics = next(iter(comparison.scenarios.values())).metrics
    lines += [
        "- **Figures**: a *step* (a scenario whose targets are held, or whose move comes to "
        "rest) has its *arrival* "
        f"(every axis within {100 * metrics.settling_threshold:g} % of its step for good; an "
        f"axis that does not move within {metrics.position_band:g} m) and its *delivered* "
        f"time (the same and max(|θx|, |θy|) < {metrics.swing_band_deg:g}° from then on), "
        "from the step, the mean over the moving legs for several; a *curve* (a reference "
        "still moving at the end) its position "
        "RMS error from the scenario's tracking start. *Peak swing*: the largest |θx|, |θy| "
        f"of the run; *residual*: the largest over its last {RESIDUAL_WINDOW_S:g} s; "
        "*effort*: sqrt(mean Σ_j (U_j/U_max,j)²), each actuator's rate relative to its limit; "
        "*saturated*: samples at which a limit bound an actuator.",
        "",
        "## Results",
        "",
    ]
    for name in comparison.scenarios:
        lines += [f"### {name}", "", *_table(comparison, name), ""]
    lines += [
        "## Ranking",
        "",
        "By delivered time on the steps and tracking RMS on the curves; runs that never "
        "delivered after those that did, by arrival time, then by peak swing; failed runs "
        "last. Under the conditions above:",
        "",
    ]
    wins: dict[str, int] = {c: 0 for c in CONTROLLERS}
    for name in comparison.scenarios:
        for swing in SWING:
            best = ranked(comparison, name, swing)[0]
            if math.isfinite(_primary(best)):
                wins[best.controller] += 1
            least = _least_swing(comparison, name, swing)
            lines.append(
                f"- `{name}`, swing feedback {swing}: {_ranking(comparison, name, swing)}; "
                f"least peak swing: {least.controller} ({least.figures.peak_swing_deg:.2f}°)."
            )
    cases = 2 * len(comparison.scenarios)
    tally = ", ".join(f"{c} {wins[c]}" for c in sorted(wins, key=lambda c: -wins[c]))
    lines += [
        "",
        f"First places (a delivery or a tracked curve) over the {cases} scenario × "
        f"swing-feedback cases: {tally}. This "
        "ranks the controllers as configured here, on these scenarios; other gains, "
        "noise, delays or model error may order them differently.",
        "",
    ]
    return "\n".join(lines)


def summary(comparison: Comparison) -> str:
    """One line per run for the console."""
    lines = [f"slung compare: {len(comparison.entries)} runs in {comparison.elapsed:.1f} s"]
    lines.append(
        f"{'scenario':<14}{'controller':<11}{'swing':<7}{'status':<12}"
        f"{'delivered [s] / RMS [m]':>24}{'peak swing [°]':>16}"
    )
    for e in comparison.entries:
        f = e.figures
        value = _time(f.delivered_s) if f.kind == "step" else _num(f.tracking_rms_m, 3)
        lines.append(
            f"{e.scenario:<14}{e.controller:<11}{e.swing:<7}{f.status:<12}{value:>24}"
            f"{_num(f.peak_swing_deg):>16}"
        )
    if comparison.files:
        lines.append(f"report: {comparison.files[0]}  (comparison.json, compare_*.png)")
    return "\n".join(lines)
