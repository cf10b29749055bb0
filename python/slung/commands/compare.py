"""``slung compare``: every controller on the comparison's scenarios, swing feedback off
and on; a table, the ranking with its conditions, and figures."""

from __future__ import annotations

import argparse
from typing import Any

NAME = "compare"


def main(args: argparse.Namespace) -> int:
    from ..comparison import compare

    if args.workers is not None and args.workers < 1:
        raise SystemExit("slung compare: --workers must be >= 1")
    comparison = compare(args.out, workers=args.workers, progress=not args.quiet, force=args.force)
    return 0 if comparison.all_ok else 1


def add_parser(sub: Any) -> None:
    from ..comparison import CONTROLLERS, SCENARIOS

    p = sub.add_parser(
        NAME,
        help="fly every controller on the comparison's scenarios; write a table and figures",
        description=f"Fly the controllers {', '.join(CONTROLLERS)} on the scenarios "
        f"{', '.join(SCENARIOS)} (those that are shipped), each with the swing feedback off "
        "and on, and write DIR/comparison.md (conditions, tables, ranking), comparison.json "
        "and compare_NAME_swing_{off,on}.png. `slung reproduce` stays the paper's.",
    )
    p.add_argument(
        "--out", default="compare", metavar="DIR", help="output directory (default: ./compare)"
    )
    p.add_argument(
        "--force", action="store_true", help="write into a non-empty directory slung did not make"
    )
    p.add_argument(
        "--workers", type=int, default=None, help="parallel runs (default: the CPU count)"
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=main)
