"""``slung reproduce``: the paper's four simulations with both controllers, and the report."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

NAME = "reproduce"


def main(args: argparse.Namespace) -> int:
    from ..output import OutputDir
    from ..report import reproduce

    if args.seeds < 1:
        raise SystemExit("slung reproduce: --seeds must be >= 1")
    if args.logs:
        from .._optional import need

        need("h5py", "io")  # before the runs, not after
    args.output_dir = OutputDir(args.out, force=args.force)  # reported if interrupted
    rep = reproduce(
        args.output_dir,
        seeds=args.seeds,
        amplitude=args.amplitude,
        workers=args.workers,
        variants=not args.no_variants,
        progress=not args.quiet,
        figure_format=args.format,
        dpi=args.dpi,
        animate=args.animate,
    )
    if args.logs:
        _save_logs(rep.results, Path(args.out) / "logs")
    for label in rep.failed:
        print(f"slung reproduce: not ok: {label}", file=sys.stderr)
    return 1 if rep.failed else 0


def _save_logs(results: dict[str, dict[str, Any]], folder: Path) -> None:
    """The reference runs' logs (the arrays the figures draw), one HDF5 file each:
    ``logs/<scenario>_<controller>.h5``."""
    from ..output import OutputDir

    logs = OutputDir(folder).check()
    written = [
        result.save(logs.file(f"{scenario}_{controller}.h5"))
        for scenario, runs in results.items()
        for controller, result in runs.items()
    ]
    print(f"wrote {len(written)} run logs to {folder}/")


def add_parser(sub: Any) -> None:
    p = sub.add_parser(
        NAME,
        help="run the paper's four simulations with both controllers; write a report",
        description="Run the four scenarios x {robust, adaptive} (random ones: the seed-0 "
        "reference run plus N seeds) and write DIR/report.md, metrics.json, extras.json "
        "and figures.",
    )
    p.add_argument(
        "--out",
        default="reproduce",
        metavar="DIR",
        help="output directory, new or made by slung (default: ./reproduce)",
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
    p.add_argument(
        "--logs",
        action="store_true",
        help="also save the reference runs' logs (the arrays the figures draw) as "
        "DIR/logs/<scenario>_<controller>.h5 (HDF5; needs slung[io])",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument(
        "--force",
        action="store_true",
        help="write into --out even if it is a non-empty directory slung did not make",
    )
    add_figure_arguments(p)
    p.add_argument(
        "--animate",
        action="store_true",
        help="also write NAME.gif per scenario, robust and adaptive side by side",
    )
    p.set_defaults(func=main)


def add_figure_arguments(p: Any) -> None:
    """``--format`` and ``--dpi`` of the figures (also ``slung run``'s)."""
    from ..plots import DEFAULT_DPI, FORMATS

    p.add_argument(
        "--format", choices=FORMATS, default="png", help="figure file format (default: png)"
    )
    p.add_argument(
        "--dpi",
        type=int,
        default=DEFAULT_DPI,
        help=f"resolution of PNG figures [dots per inch] (default: {DEFAULT_DPI})",
    )
