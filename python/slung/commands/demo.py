"""``slung demo``: a short step run and its summary."""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any

NAME = "demo"


def main(args: argparse.Namespace) -> int:
    from ..control import Controller
    from ..params import Settings
    from ..scenarios import preset

    scenario = preset("step")
    print(f"demo: {scenario.description} Robust controller, {args.duration:g} s.")
    t0 = time.perf_counter()
    result, _ = scenario.run(
        Controller(), settings=Settings(duration=args.duration), progress=sys.stderr.isatty()
    )
    print(result.summary())
    print(f"({time.perf_counter() - t0:.2f} s wall time; `slung reproduce` runs the paper)")
    return 0


def add_parser(sub: Any) -> None:
    p = sub.add_parser(NAME, help="a short step run; prints its summary")
    p.add_argument("--duration", type=float, default=5.0, help="simulated time [s] (default 5)")
    p.set_defaults(func=main)
