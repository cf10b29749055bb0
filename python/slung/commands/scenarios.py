"""``slung scenarios``: the shipped scenarios and their files."""

from __future__ import annotations

import argparse
from typing import Any

from ..scenarios import scenario_file, shipped

NAME = "scenarios"


def main(args: argparse.Namespace) -> int:
    for name in shipped():
        print(f"{name:<26} {scenario_file(name)}")
    return 0


def add_parser(sub: Any) -> None:
    p = sub.add_parser(
        NAME,
        help="list the shipped scenarios and their files",
        description="List the shipped scenarios (every TOML file in slung/scenario_files/), "
        "each with its file: run one with `slung run NAME`, or copy its file, edit it and "
        "run `slung run FILE.toml`.",
    )
    p.set_defaults(func=main)
