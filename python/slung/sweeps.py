"""Sweeps: one scenario over a grid of parameter values x controllers x seeds, run locally
through the batch API or on any :class:`concurrent.futures.Executor` (a dask.distributed
``Client`` included), measured into one pandas DataFrame (docs/io.md).

A grid maps paths in the scenario files' namespace (``plant.payload.mass``,
``controller.gamma``, ``settings.dt``, ``disturbance.magnitude``, ``amplitude``; see
:func:`sweep_keys`) to the values to try. Each grid point is the scenario with those
paths set, read back through the scenario-file reader, so every value is checked as a
file's would be. Every run is deterministic and measured where it runs, so the frame does
not depend on where or in what chunks the runs went.
"""

from __future__ import annotations

import concurrent.futures
import difflib
import itertools
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import fields
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ._optional import need
from .batch import Job, run_many
from .errors import ParameterError, parameter_error
from .evaluation import CHANNELS, evaluate
from .progress import ProgressBar
from .scenario_format import CONTROLLER_NAMES, DISTURBANCE_KEYS, MetricsSpec
from .scenarios import Scenario, resolve
from .scenarios import scenario_from_dict as _from_file_data
from .schema import FIELDS

if TYPE_CHECKING:
    import pandas as pd

    from .disturbances import Generated
    from .result import Result

__all__ = ["METRICS", "parse_values", "sweep", "sweep_keys"]

METRICS = (
    "settling_s",
    "settling_x_s",
    "settling_y_s",
    "settling_z_s",
    "overshoot_pct",
    "undershoot_pct",
    "peak_swing_deg",
    "residual_swing_deg",
    "min_tension_n",
    "saturation_fraction",
    "control_total_variation",
    "tracking_rms_m",
    "final_error_m",
    "end_time_s",
    "slack_time_s",
)
"""The figures of each run in a sweep's frame (besides ``status``): the arrival time for
the claims and each axis's settling time [s], overshoot and undershoot [%], peak and
residual swing [deg], minimum cable tension [N], saturated fraction of samples, total
variation of U (normalised by the rate limits), RMS tracking error and final error [m],
when the run ended and when the cable first went slack [s] (NaN: never) -- as
:func:`slung.evaluation.evaluate` defines them."""

CHUNK_RUNS = 8
"""Runs per task sent to an executor (default)."""

_SWEEPABLE_KINDS = ("number", "numbers", "vector", "optional_vector", "integer", "flag", "choice")


def sweep_keys(scenario: Scenario) -> list[str]:
    """The paths a sweep of ``scenario`` may set: the run configuration's fields under
    ``plant``, ``settings``, ``initial`` and ``controller`` (the FT-MSSC's, with
    ``controller.adaptive.*``), ``amplitude``, the keys of the scenario's disturbance kind
    (``disturbance.*``) and ``metrics.*``."""
    keys = []
    for f in FIELDS.values():
        path, when = f["path"], f["when"]
        top = path.split(".", 1)[0]
        if f["kind"] not in _SWEEPABLE_KINDS:
            continue
        if (top in ("plant", "settings", "initial") and when is None) or (
            top == "controller" and when is not None and when[1] == "mssc"
        ):
            keys.append(path)
    keys.append("amplitude")
    keys += [f"disturbance.{k}" for k in DISTURBANCE_KEYS[scenario.disturbance.kind][1:]]
    keys += [f"metrics.{f.name}" for f in fields(MetricsSpec)]
    return keys


def _unknown_key(key: str, known: list[str]) -> ParameterError:
    close = difflib.get_close_matches(key, known, n=4, cutoff=0.6)
    hint = f"did you mean {', '.join(close)}? " if close else ""
    return parameter_error(
        "grid", key, f"a path a sweep can set ({hint}all of them: slung.sweeps.sweep_keys)"
    )


def _field(key: str) -> dict[str, Any] | None:
    """The schema field at path ``key`` (the FT-MSSC's for ``controller.*``)."""
    return FIELDS.get(key) or FIELDS.get(f"{key}@mssc")


def parse_values(key: str, text: str) -> list[Any]:
    """The values of ``--param key=text``: ``a:b:n`` is n points from a to b inclusive
    (evenly spaced), ``v1,v2,...`` a list, ``v`` one value. Values are numbers (whole
    numbers for integer fields), ``true``/``false`` for flags, names for choices."""
    f = _field(key)
    kind = f["kind"] if f else "number"
    if kind not in ("number", "integer", "flag", "choice"):
        raise parameter_error(
            key, text, "one number per value (sweep vector fields from Python: slung.sweep)"
        )
    text = text.strip()
    if re.fullmatch(r"[^,:]+:[^,:]+:[^,:]+", text):
        if kind not in ("number", "integer"):
            raise parameter_error(key, text, "a list of values (a:b:n is for numbers)")
        a, b, n = text.split(":")
        try:
            start, stop, count = float(a), float(b), int(n)
        except ValueError:
            raise parameter_error(
                key, text, "start:stop:n, two numbers and a whole number of points >= 1"
            ) from None
        if count < 1 or not (math.isfinite(start) and math.isfinite(stop)):
            raise parameter_error(key, text, "start:stop:n with finite bounds and n >= 1")
        values = [float(v) for v in np.linspace(start, stop, count)]
        return [_typed(key, kind, v) for v in values]
    items = [t.strip() for t in text.split(",")]
    if not all(items):
        raise parameter_error(key, text, "comma-separated values, none empty")
    return [_typed(key, kind, item) for item in items]


def _typed(key: str, kind: str, value: str | float) -> Any:
    """One value of ``--param`` as its field takes it."""
    if kind == "flag":
        if str(value).lower() not in ("true", "false"):
            raise parameter_error(key, value, "true or false")
        return str(value).lower() == "true"
    if kind == "choice":
        return str(value)
    try:
        number = float(value)
    except ValueError:
        raise parameter_error(key, value, "a number") from None
    if kind == "integer":
        if number != round(number):
            raise parameter_error(key, value, "a whole number")
        return int(round(number))
    return number


def _plain(value: Any) -> Any:
    """A grid value as plain Python data (numpy scalars and arrays unwrapped)."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return value


def _set(data: dict[str, Any], path: str, value: Any) -> None:
    keys = path.split(".")
    node = data
    for k in keys[:-1]:
        node = node.setdefault(k, {})
    node[keys[-1]] = value


def _seeds(seeds: int | Sequence[int] | None, scenario: Scenario) -> list[int | None]:
    if seeds is None:
        return [scenario.seed]
    if isinstance(seeds, bool):
        raise parameter_error("seeds", seeds, "a count >= 1, a list of seeds >= 0, or None")
    if isinstance(seeds, (int, np.integer)):
        if seeds < 1:
            raise parameter_error("seeds", seeds, "a count >= 1 (seeds 0..count-1)")
        return list(range(int(seeds)))
    out = list(seeds)
    if not out or not all(
        isinstance(s, (int, np.integer)) and not isinstance(s, bool) and s >= 0 for s in out
    ):
        raise parameter_error("seeds", seeds, "a non-empty list of integer seeds >= 0")
    return [int(s) for s in out]


def points(
    scenario: Scenario, grid: Mapping[str, Sequence[Any]], controllers: Sequence[str]
) -> list[tuple[dict[str, Any], Scenario]]:
    """Each grid point (the cartesian product of the values, in the grid's key order) and
    its scenario, every value checked as a scenario file's would be."""
    if not isinstance(grid, Mapping) or not grid:
        raise parameter_error("grid", grid, "a non-empty mapping of paths to lists of values")
    known = sweep_keys(scenario)
    for key, values in grid.items():
        if key not in known:
            raise _unknown_key(key, known)
        if isinstance(values, (str, bytes)) or not isinstance(values, (Sequence, np.ndarray)):
            raise parameter_error(f"grid[{key!r}]", values, "a list of values")
        if len(values) == 0:
            raise parameter_error(f"grid[{key!r}]", values, "at least one value")
    base = scenario.file_data()
    base["controllers"] = list(controllers)
    # Runs that are measured need only the arrays the metrics read.
    base["settings"]["channels"] = list(CHANNELS)
    out = []
    for combo in itertools.product(*(list(v) for v in grid.values())):
        point = {k: _plain(v) for k, v in zip(grid, combo)}
        data = _copy(base)
        for key, value in point.items():
            _set(data, key, value)
        where = ", ".join(f"{k}={v!r}" for k, v in point.items())
        out.append((point, _from_file_data(data, f"{scenario.name} [{where}]")))
    return out


def _copy(data: Any) -> Any:
    """A copy of nested dicts (the leaves are immutable or replaced, not changed)."""
    if isinstance(data, dict):
        return {k: _copy(v) for k, v in data.items()}
    return data


def _row(job: Job, result: Result, generated: Generated) -> dict[str, Any]:
    """The figures of one run (:data:`METRICS`) and its status."""
    record = evaluate(job, result, generated)
    run, extra = record.run, record.extra
    return {
        "status": str(result.status),
        "settling_s": extra.settling_s,
        **{f"settling_{a}_s": float(run.position[a]["SettlingTime"]) for a in "xyz"},
        "overshoot_pct": extra.overshoot_pct,
        "undershoot_pct": extra.undershoot_pct,
        "peak_swing_deg": extra.peak_swing_deg,
        "residual_swing_deg": float(np.max(run.swing_deg.residual)),
        "min_tension_n": run.min_tension_n,
        "saturation_fraction": run.saturation_fraction,
        "control_total_variation": run.control_total_variation,
        "tracking_rms_m": extra.tracking_rms_m,
        "final_error_m": extra.final_error_m,
        "end_time_s": extra.end_time_s,
        "slack_time_s": math.nan if extra.slack_time_s is None else extra.slack_time_s,
    }


def measure(jobs: Sequence[Job], threads: int | None = None) -> list[dict[str, Any]]:
    """Runs ``jobs`` through the batch API (``threads`` per call, default the CPU count)
    and measures each: the task a sweep sends to an executor."""
    return run_many(jobs, reduce=_row, workers=threads)


def _executor(executor: Any) -> concurrent.futures.Executor:
    if hasattr(executor, "get_executor"):  # a dask.distributed Client
        executor = executor.get_executor()
    if not isinstance(executor, concurrent.futures.Executor):
        raise parameter_error(
            "executor", executor, "None, a concurrent.futures.Executor or a dask Client"
        )
    return executor


def sweep(
    scenario: Scenario | str | Path,
    grid: Mapping[str, Sequence[Any]],
    *,
    seeds: int | Sequence[int] | None = None,
    controllers: Sequence[str] = ("robust",),
    executor: Any = None,
    chunk_size: int = CHUNK_RUNS,
    threads: int | None = None,
    progress: bool = False,
) -> pd.DataFrame:
    """Runs ``scenario`` at every point of ``grid`` with each of ``controllers`` and
    ``seeds``, and measures each run.

    Args:
        scenario: a :class:`Scenario`, a shipped scenario's name or a scenario file.
        grid: paths in the scenario files' namespace (:func:`sweep_keys`) to the values
            to try, e.g. ``{"plant.payload.mass": [0.5, 1.0], "controller.gamma":
            [0.7, 0.9]}``; the runs are the cartesian product, in key order.
        seeds: a count N (seeds 0..N-1), a list of seeds, or None (the scenario's seed).
            A scenario whose disturbance is not random gives the same run for every seed.
        controllers: controller presets (``"robust"``, ``"adaptive"``, ...).
        executor: None runs locally through the batch API (Rust threads); otherwise a
            :class:`concurrent.futures.Executor` or a dask.distributed ``Client`` (its
            ``get_executor()``), given ``chunk_size`` runs per task.
        chunk_size: runs per task on an executor.
        threads: threads per batch call, where it runs (default: that machine's CPU count).
        progress: a progress bar over the runs on stderr.

    Returns:
        A pandas DataFrame, one row per run in grid x controller x seed order: a column
        per grid path with its value, ``controller``, ``seed``, ``status`` (a run that
        diverged is a row with its status) and the figures of :data:`METRICS`. The same
        grid and seeds give the same frame, bit for bit, locally and on any executor.

    Raises:
        ParameterError: an unknown path (with close matches), a value out of its range
            or an invalid combination, naming the grid point (nothing ran).
    """
    pd = need("pandas", "io")
    if not isinstance(scenario, Scenario):
        scenario = resolve(scenario)
    if isinstance(controllers, str) or not controllers:
        raise parameter_error("controllers", controllers, "a non-empty list of preset names")
    for name in controllers:
        if name not in CONTROLLER_NAMES:
            raise parameter_error("controllers", name, "names among " + ", ".join(CONTROLLER_NAMES))
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, int) or chunk_size < 1:
        raise parameter_error("chunk_size", chunk_size, "an integer >= 1")
    seed_list = _seeds(seeds, scenario)
    grid_points = points(scenario, grid, controllers)
    jobs, labels = [], []
    for point, at in grid_points:
        for controller in controllers:
            for seed in seed_list:
                jobs.append(Job(at, controller, seed=seed, label=controller))
                labels.append({**point, "controller": controller, "seed": seed})
    with ProgressBar("sweep", force=False) as bar:
        bar.enabled = bar.enabled and progress
        if executor is None:
            rows = run_many(jobs, reduce=_row, workers=threads, progress=bar.update)
        else:
            rows = _on(_executor(executor), jobs, chunk_size, threads, bar)
    frame = pd.DataFrame([{**label, **row} for label, row in zip(labels, rows)])
    frame["seed"] = pd.array([s for s in frame["seed"]], dtype="Int64")
    return frame


def _on(
    executor: concurrent.futures.Executor,
    jobs: list[Job],
    chunk_size: int,
    threads: int | None,
    bar: ProgressBar,
) -> list[dict[str, Any]]:
    """The rows of ``jobs`` run on ``executor`` in chunks, in job order."""
    chunks = [jobs[i : i + chunk_size] for i in range(0, len(jobs), chunk_size)]
    futures = {executor.submit(measure, chunk, threads): i for i, chunk in enumerate(chunks)}
    parts: list[list[dict[str, Any]]] = [[] for _ in chunks]
    done = 0
    bar.update(0, len(jobs))
    try:
        for future in concurrent.futures.as_completed(futures):
            i = futures[future]
            parts[i] = future.result()
            done += len(chunks[i])
            bar.update(done, len(jobs))
    except BaseException:
        for future in futures:
            future.cancel()
        raise
    return [row for part in parts for row in part]
