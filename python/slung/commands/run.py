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
from ..output import OutputDir
from ..scenarios import Scenario, load_scenario, preset, shipped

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
    from ..plots import plot_inputs, plot_states
    from ..result import Result

    scenario = resolve(args.scenario)
    names = tuple(args.controller) if args.controller else scenario.controllers
    controllers = {name: scenario.controller(name) for name in names}  # unknown names fail
    seed = args.seed if args.seed is not None else scenario.seed
    outputs = [f"{scenario.name}_{kind}" for kind in ("states.png", "inputs.png", "metrics.json")]
    out = OutputDir(args.out, force=args.force).check(outputs) if args.out else None
    args.output = out  # what the CLI reports as written if interrupted
    jobs = [Job(scenario, name, seed=seed, label=name, keep=True) for name in names]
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
            with out.writing(states) as path:
                plot_states(runs, title=f"{scenario.name}: positions and payload swing", path=path)
            with out.writing(inputs) as path:
                plot_inputs(runs, title=f"{scenario.name}: actuator states", path=path)
            out.write_text(metrics, json.dumps(json_clean(doc), indent=1) + "\n")
        print("wrote " + ", ".join(str(p) for p in out.written))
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
    p.add_argument(
        "--out",
        default=None,
        metavar="DIR",
        help="write figures and metrics here (a new directory, or one slung made)",
    )
    p.add_argument(
        "--force",
        action="store_true",
        help="write into --out even if it is a non-empty directory slung did not make",
    )
    p.add_argument("--workers", type=int, default=None, help="parallel runs")
    p.set_defaults(func=main)
