"""``slung sweep``: a scenario over a grid of parameters x seeds, locally or on a dask
cluster; writes the frame (CSV, and Parquet with pyarrow) and a heat map of one metric."""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any

NAME = "sweep"


def _grid(params: list[str]) -> dict[str, list[Any]]:
    from ..errors import parameter_error
    from ..sweeps import parse_values

    grid: dict[str, list[Any]] = {}
    for param in params:
        key, sep, spec = param.partition("=")
        if not sep or not key.strip() or not spec.strip():
            raise parameter_error("--param", param, "PATH=start:stop:n or PATH=v1,v2,...")
        if key.strip() in grid:
            raise parameter_error("--param", param, "each path once")
        grid[key.strip()] = parse_values(key.strip(), spec)
    return grid


def main(args: argparse.Namespace) -> int:
    from .._optional import have, need
    from ..errors import parameter_error
    from ..output import OutputDir
    from ..plots import plot_sweep
    from ..scenarios import resolve
    from ..sweeps import METRICS, sweep

    need("pandas", "io")
    if args.metric not in METRICS:
        raise parameter_error("--metric", args.metric, "one of " + ", ".join(METRICS))
    if args.seeds is not None and args.seeds < 1:
        raise parameter_error("--seeds", args.seeds, "a count >= 1")
    scenario = resolve(args.scenario)
    grid = _grid(args.param)
    controllers = tuple(args.controller) if args.controller else ("robust",)
    out = OutputDir(args.out, force=args.force).check()
    client = None
    if args.scheduler:
        distributed = need("distributed", "dask")
        client = distributed.Client(args.scheduler)
    t0 = time.perf_counter()
    try:
        frame = sweep(
            scenario,
            grid,
            seeds=args.seeds,
            controllers=controllers,
            executor=client,
            threads=args.workers,
            progress=not args.quiet,
        )
    finally:
        if client is not None:
            client.close()
    elapsed = time.perf_counter() - t0
    written = [out.write_text("sweep.csv", frame.to_csv(index=False))]
    if have("pyarrow"):
        with out.writing("sweep.parquet") as temp:
            frame.to_parquet(temp, index=False)
        written.append(out.file("sweep.parquet"))
    figure = plot_sweep(frame, args.metric, list(grid), title=f"{scenario.name}: {args.metric}")
    written.append(out.save_figure(figure, f"sweep_{args.metric}.png", dpi=110))
    counts = frame["status"].value_counts().to_dict()
    statuses = ", ".join(f"{n} {s}" for s, n in counts.items())
    where = f"on {args.scheduler}" if args.scheduler else "locally"
    print(f"{scenario.name}: {len(frame)} runs ({statuses}) {where} in {elapsed:.1f} s")
    ok = frame[frame["status"] == "ok"]
    means = ok.groupby([*grid, "controller"])[args.metric].mean()
    print(f"{args.metric}, mean over seeds of the runs that ended ok:")
    print(means.to_string())
    print("wrote " + ", ".join(str(p) for p in written))
    if not args.quiet and len(frame) != len(ok):
        print(
            f"{len(frame) - len(ok)} run(s) did not end ok (see the status column)", file=sys.stderr
        )
    return 0 if len(ok) == len(frame) else 1


def add_parser(sub: Any) -> None:
    p = sub.add_parser(
        NAME,
        help="run a scenario over a grid of parameters x seeds (locally or on dask)",
        description="Run a scenario (a shipped one by name, or a TOML file) at every point "
        "of a grid of parameters in the scenario files' namespace, with each controller "
        "and seed, and measure each run. Writes DIR/sweep.csv (and sweep.parquet when "
        "pyarrow is installed), one row per run, and DIR/sweep_METRIC.png, the metric "
        "(mean over seeds) over the first two parameters.",
    )
    p.add_argument("scenario", metavar="NAME|FILE.toml", help="the scenario to sweep")
    p.add_argument(
        "--param",
        action="append",
        required=True,
        metavar="PATH=VALUES",
        help="a path and its values: start:stop:n (n points from start to stop "
        "inclusive) or v1,v2,... (repeatable), e.g. plant.payload.mass=0.5:2.0:7",
    )
    p.add_argument(
        "--seeds", type=int, default=None, metavar="N", help="seeds 0..N-1 (default: the file's)"
    )
    p.add_argument(
        "--controller",
        action="append",
        metavar="NAME",
        help="controller preset (repeatable; default robust)",
    )
    p.add_argument(
        "--metric",
        default="settling_s",
        help="the metric of the heat map (default settling_s; the frame holds them all)",
    )
    p.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="a dask.distributed scheduler to run on (e.g. tcp://host:8786; needs slung[dask])",
    )
    p.add_argument(
        "--workers", type=int, default=None, help="threads per batch of runs (default: CPU count)"
    )
    p.add_argument("--out", default="sweep", metavar="DIR", help="output directory (./sweep)")
    p.add_argument("--force", action="store_true", help="write into a non-empty directory")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=main)
