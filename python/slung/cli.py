"""The ``slung`` command: ``slung reproduce``, ``slung run NAME|FILE.toml``, ``slung demo``,
``slung scenarios``."""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from . import __version__
from .errors import ParameterError, SlungError
from .scenarios import Scenario, load_scenario, preset, scenario_file, shipped


def _reproduce(args: argparse.Namespace) -> int:
    from .report import reproduce

    if args.seeds < 1:
        raise SystemExit("slung reproduce: --seeds must be >= 1")
    reproduce(
        args.out,
        seeds=args.seeds,
        amplitude=args.amplitude,
        workers=args.workers,
        variants=not args.no_variants,
        progress=not args.quiet,
    )
    return 0


def _scenario(name_or_path: str) -> Scenario:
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


def _run(args: argparse.Namespace) -> int:
    from .batch import Job, run_many
    from .disturbances import Generated
    from .evaluation import evaluate, json_clean
    from .plots import plot_inputs, plot_states
    from .result import Result

    scenario = _scenario(args.scenario)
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
        plot_states(
            runs,
            title=f"{scenario.name}: positions and payload swing",
            path=out / f"{scenario.name}_states.png",
        )
        plot_inputs(
            runs,
            title=f"{scenario.name}: actuator states",
            path=out / f"{scenario.name}_inputs.png",
        )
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
        print(f"wrote {out}/{scenario.name}_states.png, _inputs.png, _metrics.json")
    return 0


def _demo(args: argparse.Namespace) -> int:
    from .control import Controller
    from .params import Settings

    scenario = preset("step")
    print(f"demo: {scenario.description} Robust controller, {args.duration:g} s.")
    t0 = time.perf_counter()
    result, _ = scenario.run(
        Controller(), settings=Settings(duration=args.duration), progress=sys.stderr.isatty()
    )
    print(result.summary())
    print(f"({time.perf_counter() - t0:.2f} s wall time; `slung reproduce` runs the paper)")
    return 0


def _scenarios(args: argparse.Namespace) -> int:
    for name in shipped():
        print(f"{name:<26} {scenario_file(name)}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="slung",
        description="Multirotor with a slung payload: reproduce the paper, run scenarios.",
    )
    parser.add_argument("--version", action="version", version=f"slung {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser(
        "reproduce",
        help="run the paper's four simulations with both controllers; write a report",
        description="Run the four scenarios x {robust, adaptive} (random ones: the seed-0 "
        "reference run plus N seeds) and write DIR/report.md, metrics.json, extras.json "
        "and figures.",
    )
    p.add_argument(
        "--out", default="reproduce", metavar="DIR", help="output directory (default: ./reproduce)"
    )
    p.add_argument(
        "--seeds",
        type=int,
        default=20,
        metavar="N",
        help="seeds per random scenario besides seed 0 (default: 20)",
    )
    p.add_argument(
        "--amplitude",
        type=float,
        default=10.0,
        help="scale of the extra constant-disturbance run (default: 10)",
    )
    p.add_argument(
        "--workers", type=int, default=None, help="parallel runs (default: the CPU count)"
    )
    p.add_argument(
        "--no-variants", action="store_true", help="skip the variations of the adaptive law"
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_reproduce)

    p = sub.add_parser(
        "run",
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
    p.set_defaults(func=_run)

    p = sub.add_parser("demo", help="a short step run; prints its summary")
    p.add_argument("--duration", type=float, default=5.0, help="simulated time [s] (default 5)")
    p.set_defaults(func=_demo)

    p = sub.add_parser(
        "scenarios",
        help="list the shipped scenarios and their files",
        description="List the shipped scenarios (every TOML file in slung/scenario_files/), "
        "each with its file: run one with `slung run NAME`, or copy its file, edit it and "
        "run `slung run FILE.toml`.",
    )
    p.set_defaults(func=_scenarios)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``slung`` console script; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except SlungError as exc:
        print(f"slung {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"slung {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
