"""Many runs at once: Monte-Carlo seeds, gain sweeps. The runs execute in Rust across
threads with the GIL released; Python only describes them and collects the results."""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from typing import Any, TypeVar, overload

from . import _core
from .errors import Interrupted, parameter_error
from .progress import ProgressBar
from .result import Result
from .sim import run_config

T = TypeVar("T")


def _count(name: str, value: int | None) -> int | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise parameter_error(name, value, "an integer >= 1, or None")
    return value


@overload
def simulate_batch(
    runs: Sequence[Mapping[str, Any]],
    *,
    threads: int | None = None,
    progress: bool = False,
    chunk_size: int | None = None,
    reduce: None = None,
) -> list[Result]: ...


@overload
def simulate_batch(
    runs: Sequence[Mapping[str, Any]],
    *,
    threads: int | None = None,
    progress: bool = False,
    chunk_size: int | None = None,
    reduce: Callable[[Result], T],
) -> list[T]: ...


def simulate_batch(
    runs: Sequence[Mapping[str, Any]],
    *,
    threads: int | None = None,
    progress: bool = False,
    chunk_size: int | None = None,
    reduce: Callable[[Result], Any] | None = None,
) -> list[Any]:
    """Simulate many runs in parallel and return their results in order.

    Args:
        runs: one mapping per run with the keyword arguments of :func:`slung.simulate`
            (``plant``, ``control``, ``reference``, ``initial``, ``settings``,
            ``disturbance``). Use ``Settings(log_every=...)`` to keep only a decimated log.
        threads: worker threads, >= 1 (default: one per core).
        progress: show a progress bar (the batch runs in chunks so that it moves).
        chunk_size: runs per call into Rust, >= 1 (default: four per thread).
        reduce: applied to each :class:`Result` as its chunk returns, e.g. a function
            returning a few metrics: then only those are kept, not the logs (Monte-Carlo
            studies in little memory).

    Returns:
        One :class:`Result` (or ``reduce(result)``) per run, identical to what
        ``simulate`` gives for that run alone. Runs that diverge are returned with
        ``status == "diverged"`` rather than raised; a slack cable gives ``"slack_cable"``.

    Raises:
        ParameterError: a run's configuration is invalid (its index is named; nothing ran).
        Interrupted: Ctrl-C; ``.results`` holds the runs completed so far (None for the
            others), reduced as asked.
    """
    if isinstance(runs, (str, bytes)) or not isinstance(runs, Sequence):
        raise parameter_error("runs", runs, "a sequence of mappings of simulate's arguments")
    for i, run in enumerate(runs):
        if not isinstance(run, Mapping):
            raise parameter_error(f"runs[{i}]", run, "a mapping of simulate's arguments")
    configs = [run_config(**run) for run in runs]
    workers = _count("threads", threads) or os.cpu_count() or 1
    chunk = _count("chunk_size", chunk_size) or 4 * workers
    results: list[Any] = []
    with ProgressBar("batch", force=False) as bar:
        bar.enabled = bar.enabled and progress
        for start in range(0, len(configs), chunk):
            raws, interrupted = _core.simulate_batch(configs[start : start + chunk], workers)
            for raw in raws:
                if raw is None or raw["keyboard_interrupt"]:
                    results.append(None)
                    continue
                result = Result.from_core(raw)
                results.append(result if reduce is None else reduce(result))
            if interrupted:
                results.extend([None] * (len(configs) - len(results)))
                exc = Interrupted(
                    f"batch interrupted: {sum(r is not None for r in results)} "
                    f"of {len(configs)} runs completed"
                )
                exc.results = results
                raise exc
            bar.update(len(results), len(configs))
    return results
