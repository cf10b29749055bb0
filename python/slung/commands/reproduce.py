"""``slung reproduce``: the paper's four simulations with both controllers, and the report."""

from __future__ import annotations

import argparse
from typing import Any

NAME = "reproduce"


def main(args: argparse.Namespace) -> int:
    from ..report import reproduce

    if args.seeds < 1:
        raise SystemExit("slung reproduce: --seeds must be >= 1")
    reproduce(
        args.out,
        seeds=args.seeds,
        amplitude=args.amplitude,
        workers=args.workers,
        variants=not args.no_variants,
        progress=not args.quiet,
        figure_format=args.format,
        dpi=args.dpi,
        animate=args.animate,
    )
    return 0


def add_parser(sub: Any) -> None:
    p = sub.add_parser(
        NAME,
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
