"""``slung run``: one scenario (a shipped one by name, or a TOML file) with its controllers."""

from __future__ import annotations

import argparse
import json
import math
import time
from typing import Any

from .. import __version__
from ..output import OutputDir
from ..scenarios import resolve
from .reproduce import add_figure_arguments

NAME = "run"


def main(args: argparse.Namespace) -> int:
    from ..batch import Job, run_many
    from ..disturbances import Generated
    from ..evaluation import evaluate, json_clean
    from ..plots import plot_inputs, plot_states, run_events
    from ..result import Result

    scenario = resolve(args.scenario)
    names = tuple(args.controller) if args.controller else scenario.controllers
    controllers = {name: scenario.controller(name) for name in names}  # unknown names fail
    seed = args.seed if args.seed is not None else scenario.seed
    kinds = (f"states.{args.format}", f"inputs.{args.format}", "metrics.json")
    outputs = [f"{scenario.name}_{kind}" for kind in kinds]
    out = OutputDir(args.out, force=args.force).check(outputs) if args.out else None
    args.output_dir = out  # what the CLI reports as written if interrupted
    jobs = [Job(scenario, name, seed=seed, label=name, keep=True) for name in names]
    t0 = time.perf_counter()
    if args.output:
        pairs: list[tuple[Result, Generated]] = _streamed(jobs, args.output, args.force)
    else:
        pairs = run_many(jobs, workers=args.workers)
    elapsed = time.perf_counter() - t0
    records = {}
    print(f"{scenario.name}: {scenario.description}")
    if scenario.random:
        print(f"seed {seed}, amplitude {scenario.amplitude:g}")
    for job, (result, generated) in zip(jobs, pairs):
        rec = evaluate(job, result, generated)
        records[job.label] = rec
        print(f"\n== {job.label} ==")
        print(result.summary())
        _print_figures(scenario, rec, result)
    print(f"\n{len(jobs)} run(s) in {elapsed:.1f} s")
    if out is not None:
        runs = {job.label: res for job, (res, _g) in zip(jobs, pairs)}
        ran = scenario.with_(controllers=names, seed=seed)
        doc = {
            "slung_version": __version__,
            "scenario": ran.to_dict(),
            "controllers": {name: ctrl.to_dict() for name, ctrl in controllers.items()},
            "runs": {
                k: {**r.run.to_dict(), "extra": r.extra.to_dict(), "draws": r.draws}
                for k, r in records.items()
            },
        }
        states, inputs, metrics = outputs
        with out.all_or_nothing():
            figure = plot_states(
                runs,
                title=f"{scenario.name}: positions, attitude and payload swing",
                scenario=scenario,
                events={k: run_events(r) for k, r in records.items()},
            )
            out.save_figure(figure, states, dpi=args.dpi)
            figure = plot_inputs(
                runs,
                title=f"{scenario.name}: actuators and commanded rates U",
                plant=scenario.plant,
            )
            out.save_figure(figure, inputs, dpi=args.dpi)
            out.write_text(metrics, json.dumps(json_clean(doc), indent=1) + "\n")
        print("wrote " + ", ".join(str(p) for p in out.written))
    return 0 if all(res.status == "ok" for res, _g in pairs) else 1


def _print_figures(scenario: Any, rec: Any, result: Any) -> None:
    """A curve's tracking error, or a step's arrival and delivered time."""
    from ..metrics import delivery_time, tracking_rms

    bands = scenario.metrics
    if scenario.curve:
        sel = result.t >= bands.tracking_from
        if sel.sum() >= 2 and "reference" in result.arrays:
            rms = tracking_rms(result.t[sel], result.position[sel], result.reference[sel])
            print(f"tracking RMS over t >= {bands.tracking_from:g} s [m]: {rms:.4f}")
        return
    arrival = rec.extra.settling_s
    residual = rec.run.swing_deg.residual
    if math.isnan(arrival):
        print("arrival: never (not all axes inside their settling bands)")
    else:
        print(
            f"arrival [s]: {arrival:.3f}; residual swing after it [deg]: "
            + ", ".join(f"{v:.3f}" for v in residual)
        )
    if len(result.t) >= 2:
        delivered = delivery_time(
            result.t,
            result.position,
            result.swing,
            scenario.legs[-1].origin,
            scenario.legs[-1].target,
            settling_threshold=bands.settling_threshold,
            position_band=bands.position_band,
            swing_band_deg=bands.swing_band_deg,
        )
        when = "never" if math.isnan(delivered) else f"{delivered:.3f}"
        print(
            f"delivered [s]: {when} (at the last target and the payload within "
            f"{bands.swing_band_deg:g} deg from then on)"
        )


def _streamed(jobs: list[Any], folder: str, force: bool) -> list[tuple[Any, Any]]:
    """Each job streamed to ``folder/<scenario>_<controller>.h5`` as it runs, one after
    the other; returns each result (the arrays the metrics and figures read, from the
    file) with its disturbance."""
    from ..batch import prepare
    from ..errors import Interrupted
    from ..evaluation import CHANNELS
    from ..output import OutputDir
    from ..progress import ProgressBar
    from ..sim import run_config
    from ..store import stream

    directory = OutputDir(folder, force=force).check()
    pairs = []
    for job, ctrl, generated in prepare(jobs):
        config = run_config(**job.scenario.run_kwargs(ctrl, generated, job.settings))
        name = f"{job.scenario.name}_{job.label}.h5"
        with ProgressBar(f"{job.label} -> {name}") as bar:
            streamed, keyboard = stream(config, directory, name, progress=bar.update)
        with streamed:
            if keyboard:
                exc = Interrupted(f"interrupted; {directory.file(name)} holds the run so far")
                exc.result = streamed
                raise exc
            pairs.append((streamed.in_memory(CHANNELS), generated))
        print(f"wrote {directory.file(name)}")
    return pairs


def add_parser(sub: Any) -> None:
    p = sub.add_parser(
        NAME,
        help="run one scenario: a shipped one by name, or a TOML file",
        description="Run a shipped scenario (NAME; `slung scenarios` lists them with their "
        "files, to copy and edit) or the scenario in FILE.toml, with the controllers it "
        "names (default: robust and adaptive).",
    )
    p.add_argument(
        "scenario",
        metavar="NAME|FILE.toml",
        help="a shipped scenario's name (`slung scenarios`) or a scenario file's path",
    )
    p.add_argument(
        "--controller",
        action="append",
        metavar="NAME",
        help="controller preset to run instead of the file's (repeatable)",
    )
    p.add_argument("--seed", type=int, default=None, help="disturbance seed (random kinds)")
    p.add_argument(
        "--out",
        default=None,
        metavar="DIR",
        help="write figures and metrics here (a new directory, or one slung made)",
    )
    p.add_argument(
        "--force",
        action="store_true",
        help="write into --out or --output even if it is a non-empty directory slung did not make",
    )
    p.add_argument("--workers", type=int, default=None, help="parallel runs")
    p.add_argument(
        "--output",
        default=None,
        metavar="DIR",
        help="stream each run's whole log to DIR/<scenario>_<controller>.h5 (HDF5) as it "
        "runs, one run after the other, instead of holding it in memory (needs slung[io])",
    )
    add_figure_arguments(p)
    p.set_defaults(func=main)
