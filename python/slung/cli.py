"""The ``slung`` command. Each subcommand lives in its own module in
:mod:`slung.commands`; this module builds the parser and turns outcomes into exit
statuses."""

from __future__ import annotations

import argparse
import gc
import sys
from collections.abc import Sequence

from . import __version__
from .commands import compare, demo, reproduce, run, scenarios, sweep
from .errors import Interrupted, SlungError

COMMANDS = (reproduce, compare, run, sweep, demo, scenarios)
"""The subcommand modules, in the order ``slung --help`` lists them."""

EXIT_STATUSES = """exit status:
  0    every run ended ok
  1    a run diverged or lost its reference, or its cable went slack under the
       rigid-cable model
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
    """The ``slung`` command line (``argv``: its arguments); returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except (SlungError, OSError, MemoryError) as exc:
        message = " ".join(str(exc).split()) or type(exc).__name__
        print(f"slung {args.command}: error: {message}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        print(f"slung {args.command}: interrupted; {kept(args, exc)}", file=sys.stderr)
        return 130


def kept(args: argparse.Namespace, exc: KeyboardInterrupt) -> str:
    """What an interrupted command kept: the runs that had completed (when it knows) and
    the files written (a command puts its :class:`~slung.output.OutputDir` in
    ``args.output_dir``)."""
    parts = []
    if isinstance(exc, Interrupted) and exc.results is not None:
        done = sum(r is not None for r in exc.results)
        parts.append(f"{done} of {len(exc.results)} run(s) had completed")
    out = getattr(args, "output_dir", None)
    if out is not None and out.written:
        parts.append("wrote " + ", ".join(str(p) for p in out.written))
    elif out is not None:
        parts.append(f"nothing written to {out.path}")
    return "; ".join(parts) or "nothing kept"


def console() -> None:
    """The ``slung`` console script: :func:`main`, then exit with its status."""
    status = main()
    # The interpreter's last collection walks every object that numpy and matplotlib made
    # (0.3 s on a loaded machine, most of the time Ctrl-C may take): nothing needs it now.
    gc.freeze()
    sys.exit(status)


if __name__ == "__main__":  # pragma: no cover
    console()
