"""Many runs at once: Monte-Carlo seeds, gain sweeps. The runs execute in Rust across
threads with the GIL released; Python only describes them and collects the results.

:func:`simulate_batch` takes the keyword arguments of :func:`slung.simulate`, one mapping
per run. :func:`run_many` takes scenario runs (:class:`Job`: a scenario, a controller, a
seed) and is the one place where ``slung run`` and ``slung reproduce`` execute runs.
"""

from __future__ import annotations

import os
import threading
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, TypeVar, overload

from . import _core
from .errors import Interrupted, SlackCableWarning, parameter_error
from .progress import ProgressBar
from .result import Result
from .sim import run_config

if TYPE_CHECKING:
    from .control import Feedback
    from .disturbances import Generated
    from .params import Settings
    from .scenarios import Scenario

__all__ = ["Job", "run_many", "simulate_batch"]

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
    stop: threading.Event | None = None,
) -> list[Result]: ...


@overload
def simulate_batch(
    runs: Sequence[Mapping[str, Any]],
    *,
    threads: int | None = None,
    progress: bool = False,
    chunk_size: int | None = None,
    reduce: Callable[[Result], T],
    stop: threading.Event | None = None,
) -> list[T]: ...


def simulate_batch(
    runs: Sequence[Mapping[str, Any]],
    *,
    threads: int | None = None,
    progress: bool = False,
    chunk_size: int | None = None,
    reduce: Callable[[Result], Any] | None = None,
    stop: threading.Event | None = None,
) -> list[Any]:
    """Simulate many runs in parallel and return their results in order.

    Args:
        runs: one mapping per run with the keyword arguments of :func:`slung.simulate`
            (``plant``, ``control``, ``reference``, ``initial``, ``settings``,
            ``disturbance``, ``wind``). Use ``Settings(log_every=...)`` to keep only a
            decimated log.
        threads: worker threads, >= 1 (default: one per core).
        progress: show a progress bar (the batch runs in chunks so that it moves).
        chunk_size: runs per call into Rust, >= 1 (default: four per thread).
        reduce: applied to each :class:`Result` as its chunk returns, e.g. a function
            returning a few metrics: then only those are kept, not the logs (Monte-Carlo
            studies in little memory; :func:`run_many` does this with the reproduce
            metrics).
        stop: an event that, once set, stops the batch as Ctrl-C does (within about
            20 ms plus 10,000 steps of a run). Ctrl-C reaches the main thread only: a
            batch run in another thread is stopped by an event that the main thread sets.

    Returns:
        One :class:`Result` (or ``reduce(result)``) per run, identical to what
        ``simulate`` gives for that run alone. Runs that diverge are returned with
        ``status == "diverged"`` rather than raised; a slack cable gives ``"slack_cable"``.

    Raises:
        ParameterError: a run's configuration is invalid (its index is named; nothing ran).
        Interrupted: Ctrl-C (or ``stop``); ``.results`` holds the runs completed so far
            (None for the others), reduced as asked.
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
            part = configs[start : start + chunk]
            raws, interrupted = _core.simulate_batch(part, workers, stop)
            for raw, config in zip(raws, part):
                if raw is None or raw["keyboard_interrupt"]:
                    results.append(None)
                    continue
                result = Result.from_core(raw, config)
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


# --------------------------------------------------------------------------- scenario runs


@dataclass
class Job:
    """One run: ``scenario`` with ``controller`` (a name of
    :data:`slung.scenarios.CONTROLLER_NAMES`, or a controller object), the disturbance's
    and wind's ``seed`` (None: the scenario's), optional ``settings`` and ``amplitude``
    overrides; ``label`` names it in reports; ``keep`` keeps its Result for figures."""

    scenario: Scenario
    controller: str | Feedback
    seed: int | None = None
    settings: Settings | None = None
    amplitude: float | None = None
    label: str = ""
    keep: bool = False


Prepared = tuple[Job, "Feedback", "Generated"]
"""A job with its controller and disturbance built (see :func:`prepare`)."""


def _workers(workers: int | None, n_jobs: int) -> int:
    if workers is None:
        workers = os.cpu_count() or 1
    return max(1, min(int(workers), n_jobs))


def run_many(
    jobs: Sequence[Job],
    *,
    reduce: Callable[[Job, Result, Generated], T] | None = None,
    workers: int | None = None,
    progress: Callable[[int, int], Any] | None = None,
) -> list[T]:
    """Run ``jobs`` and return ``reduce(job, result, generated)`` of each, in job order
    (default: the ``(result, generated)`` pair). Runs go to :func:`simulate_batch` in
    chunks of four runs per worker; the core runs each chunk across ``workers`` threads
    (default: the CPU count) with the GIL released. Every run is deterministic, so the
    output does not depend on ``workers``. Failed runs are returned (status
    ``"diverged"``/``"lost"``/``"slack_cable"``), not raised; Ctrl-C raises
    :class:`Interrupted` with the completed runs' outputs in ``results``. Results are
    reduced in the calling thread as each chunk returns, and ``progress(done, total)`` is
    called from it after each chunk.

    This is the single entry point for batches of scenario runs (``slung run``;
    ``slung reproduce`` calls its two halves, :func:`prepare` and :func:`run_prepared`,
    itself)."""

    with warnings.catch_warnings():
        # A slack cable is reported through Result.status; filtered once, for all workers.
        warnings.simplefilter("ignore", SlackCableWarning)
        return run_prepared(prepare(jobs), reduce, workers, progress)


def prepare(jobs: Sequence[Job]) -> list[Prepared]:
    """Controllers and disturbances, built in the calling thread (building may touch the
    warning filters, which are process-wide); workers then only simulate."""
    return [
        (
            job,
            job.scenario.controller(job.controller),
            job.scenario.generate_disturbance(job.seed, job.amplitude),
        )
        for job in jobs
    ]


def run_prepared(
    prepared: Sequence[Prepared],
    reduce: Callable[[Job, Result, Generated], T] | None,
    workers: int | None,
    progress: Callable[[int, int], Any] | None,
    stop: threading.Event | None = None,
) -> list[T]:
    """The body of :func:`run_many` (no warning-filter changes: thread-safe, so a caller
    may run it in a background thread with the slack-cable warning filtered once, and
    stop it with ``stop``, see :func:`simulate_batch`). The runs go to the core's batch
    API in chunks (so that progress moves); results are reduced here, in the calling
    thread, as each chunk returns. Ctrl-C raises :class:`Interrupted` whose ``results``
    hold, in job order, what the completed runs gave (None for the others)."""
    total = len(prepared)
    out: list[Any] = []
    n = _workers(workers, total)
    chunk = 4 * n

    def reduced(job: Job, generated: Generated, result: Result) -> Any:
        return (result, generated) if reduce is None else reduce(job, result, generated)

    if progress:
        progress(0, total)
    for start in range(0, total, chunk):
        part = prepared[start : start + chunk]
        runs = [
            job.scenario.run_kwargs(ctrl, generated, job.settings) for job, ctrl, generated in part
        ]
        try:
            results = simulate_batch(runs, threads=n, stop=stop)
        except Interrupted as exc:
            for (job, _, generated), result in zip(part, exc.results):
                out.append(None if result is None else reduced(job, generated, result))
            out.extend([None] * (total - len(out)))
            exc.results = out
            done = sum(r is not None for r in out)
            exc.args = (f"interrupted: {done} of {total} runs completed",)
            raise
        for (job, _, generated), result in zip(part, results):
            out.append(reduced(job, generated, result))
        if progress:
            progress(len(out), total)
    return out
