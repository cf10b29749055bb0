"""``slung run``: one scenario (a shipped one by name, or a TOML file) with its controllers."""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path
from typing import Any

from .. import __version__
from ..errors import ParameterError
from ..scenarios import Scenario, load_scenario, preset, shipped
from .reproduce import add_figure_arguments

NAME = "run"


def resolve(name_or_path: str) -> Scenario:
    """A scenario file's path, or the name of a shipped scenario."""
    if Path(name_or_path).is_file():
        return load_scenario(name_or_path)
    names = shipped()
    if name_or_path in names:
        return preset(name_or_path)
    looks_like_path = name_or_path.endswith(".toml") or any(c in name_or_path for c in "/\\")
    if looks_like_path:
        return load_scenario(name_or_path)  # raises: cannot read, naming the file
    err = ParameterError(
        f"{name_or_path!r} is neither a scenario file nor a shipped scenario: expected a "
        f"path to a TOML file or one of {', '.join(names)}"
    )
    err.parameter, err.value, err.expected = "scenario", name_or_path, ", ".join(names)
    raise err


def main(args: argparse.Namespace) -> int:
    from ..batch import Job, run_many
    from ..disturbances import Generated
    from ..evaluation import evaluate, json_clean
    from ..output import OutputDir
    from ..plots import plot_inputs, plot_states, run_events
    from ..result import Result

    scenario = resolve(args.scenario)
    names = tuple(args.controller) if args.controller else scenario.controllers
    for name in names:
        scenario.controller(name)  # fail early on an unknown name
    seed = args.seed if args.seed is not None else scenario.seed
    jobs = [Job(scenario, c, seed=seed, label=c, keep=True) for c in names]
    t0 = time.perf_counter()
    pairs: list[tuple[Result, Generated]] = run_many(jobs, workers=args.workers)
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
        arrival = rec.extra.settling_s
        residual = rec.run.swing_deg.residual
        if math.isnan(arrival):
            print("arrival: never (not all axes inside their settling bands)")
        else:
            print(
                f"arrival [s]: {arrival:.3f}; residual swing after it [deg]: "
                + ", ".join(f"{v:.3f}" for v in residual)
            )
    print(f"\n{len(jobs)} run(s) in {elapsed:.1f} s")
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        runs = {job.label: res for job, (res, _g) in zip(jobs, pairs)}
        figures = OutputDir(out)
        for kind, fig in (
            (
                "states",
                plot_states(
                    runs,
                    title=f"{scenario.name}: positions, attitude and payload swing",
                    scenario=scenario,
                    events={k: run_events(r) for k, r in records.items()},
                ),
            ),
            (
                "inputs",
                plot_inputs(
                    runs,
                    title=f"{scenario.name}: actuators and commanded rates U",
                    plant=scenario.plant,
                ),
            ),
        ):
            figures.save_figure(fig, f"{scenario.name}_{kind}.{args.format}", dpi=args.dpi)
        doc = {
            "slung_version": __version__,
            "scenario": scenario.to_dict(),
            "runs": {
                k: {**r.run.to_dict(), "extra": r.extra.to_dict(), "draws": r.draws}
                for k, r in records.items()
            },
        }
        (out / f"{scenario.name}_metrics.json").write_text(
            json.dumps(json_clean(doc), indent=1) + "\n"
        )
        print(
            f"wrote {out}/{scenario.name}_states.{args.format}, _inputs.{args.format}, "
            "_metrics.json"
        )
    return 0 if all(res.status == "ok" for res, _g in pairs) else 1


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
    p.add_argument("--out", default=None, metavar="DIR", help="write figures and metrics here")
    p.add_argument("--workers", type=int, default=None, help="parallel runs")
    add_figure_arguments(p)
    p.set_defaults(func=main)
