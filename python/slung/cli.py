"""The ``slung`` command. Each subcommand lives in its own module in
:mod:`slung.commands`; this module builds the parser and turns outcomes into exit
statuses."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from . import __version__
from .commands import compare, demo, reproduce, run, scenarios
from .errors import Interrupted, SlungError

COMMANDS = (reproduce, compare, run, demo, scenarios)
"""The subcommand modules, in the order ``slung --help`` lists them."""

EXIT_STATUSES = """exit status:
  0    every run ended ok
  1    a run diverged, or its cable went slack under the rigid-cable model
  2    bad input, or a file or directory could not be read or written
  130  interrupted (Ctrl-C); what was kept is said on stderr"""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="slung",
        description="Multirotor with a slung payload: reproduce the paper, compare the "
        "controllers, run scenarios.",
        epilog=EXIT_STATUSES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"slung {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    for command in COMMANDS:
        command.add_parser(sub)
    for p in sub.choices.values():
        p.epilog = EXIT_STATUSES
        p.formatter_class = argparse.RawDescriptionHelpFormatter
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``slung`` console script; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except (SlungError, OSError) as exc:
        print(f"slung {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except Interrupted as exc:
        kept = exc.results if exc.results is not None else ([exc.result] if exc.result else [])
        done = sum(r is not None for r in kept)
        print(f"slung {args.command}: interrupted; {done} run(s) had completed", file=sys.stderr)
        return 130
    except KeyboardInterrupt:
        print(f"slung {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
