"""Run files: a run's log and outcome in one file, HDF5 (``.h5``, ``.hdf5``) or numpy
(``.npz``). A run streams into an HDF5 file while the core runs (:func:`stream`);
:meth:`slung.Result.save` writes either kind and :func:`load` reads either back.

HDF5 layout (``format = "slung-run"``, ``format_version = 1``; docs/io.md):

- one dataset per logged array at the root, named as the array, shape
  ``(N, *field shape)``, float64 (flags: booleans), chunked along the rows and resizable;
  its attributes ``unit``, ``labels`` (one per component, row-major), ``description``
  and ``flag``;
- root attributes: ``format``, ``format_version``, ``slung_version``, ``channels`` (the
  array names in the core's order), ``units`` (JSON: name to unit), the outcome --
  ``status`` (``"running"`` until the run ends), ``steps``, ``min_tension`` [N],
  ``slack_time`` [s] (NaN: never), ``failure`` (JSON: ``kind``, ``message``, ``time``,
  ``state``, ``value``; ``null``), ``final_state`` -- and, when known, the run
  configuration's blocks ``settings``, ``plant``, ``controller``, ``initial``,
  ``reference``, ``disturbance`` and ``wind`` (JSON each).

A ``.npz`` file holds the same arrays under their names, ``__final_state__``, and
``__slung__``: one JSON string with the fields' descriptions, the outcome and the
configuration.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from . import _core, errors
from ._optional import need
from .errors import parameter_error
from .output import OutputDir, OutputError, safe_name
from .result import BLOCK_ROWS, CableEvent, Result, Status

__all__ = ["CHUNK_STEPS", "FORMAT", "load", "output_file", "save", "stream"]

FORMAT = "slung-run"
FORMAT_VERSION = 1
HDF5_SUFFIXES = (".h5", ".hdf5")
NPZ_SUFFIX = ".npz"
CHUNK_STEPS = 20_000
"""Integration steps a streamed run advances between writes (about 40 ms of a closed
loop, 20 MB of log at every step with every channel)."""
CHUNK_VALUES = 1 << 15
"""Values per HDF5 chunk of a dataset (256 KiB of float64): rows = this / width."""
CONFIG_BLOCKS = ("settings", "plant", "controller", "initial", "reference", "disturbance", "wind")
_LIBVER = ("v110", "latest")
"""HDF5 1.10 file format or later: attributes larger than 64 KiB (a long schedule in the
configuration) are stored densely instead of failing."""


def _json(value: Any) -> str:
    """``value`` (plain data, numpy arrays and scalars) as JSON; NaN kept as ``NaN``."""

    def plain(v: Any) -> Any:
        if isinstance(v, np.ndarray):
            return v.tolist()
        if isinstance(v, np.generic):
            return v.item()
        raise TypeError(f"cannot write {type(v).__name__} to a run file")

    return json.dumps(value, default=plain)


def _text(value: Any) -> str:
    return value.decode() if isinstance(value, bytes) else str(value)


# --------------------------------------------------------------------------- output paths


def output_file(path: str | Path, suffixes: tuple[str, ...]) -> tuple[OutputDir, str]:
    """The directory and name of output file ``path``, checked before any run: its suffix
    is one of ``suffixes``, its name plain (letters, digits, ``-``, ``_``, ``.``), its
    directory an existing writable one, and it is no symbolic link."""
    path = Path(path)
    if path.suffix.lower() not in suffixes:
        raise parameter_error("output", str(path), "a file name ending in " + " or ".join(suffixes))
    if safe_name(path.name) != path.name:
        raise parameter_error(
            "output", str(path), "a file name of letters, digits, '-', '_' and '.' only"
        )
    parent = path.parent
    if not parent.is_dir():
        raise OutputError(f"{parent}: no such directory (for the output file {path.name})")
    directory = OutputDir(parent)
    directory.file(path.name)  # refuses a symbolic link
    return directory, path.name


# --------------------------------------------------------------------------- HDF5


class H5Writer:
    """Writes a run into an open HDF5 file: the datasets of ``fields`` (the core's log
    schema), then blocks of rows (:meth:`append`), then the outcome (:meth:`conclude`)."""

    def __init__(self, file: Any, fields: Mapping[str, Mapping[str, Any]], config: Any) -> None:
        self.file = file
        self.names = list(fields)
        self.rows = 0
        """Rows every dataset holds (a block cut short, e.g. by Ctrl-C, is not counted)."""
        for name, spec in fields.items():
            shape = tuple(int(d) for d in spec["shape"])
            rows = max(1, CHUNK_VALUES // max(1, math.prod(shape)))
            ds = file.create_dataset(
                name,
                shape=(0, *shape),
                maxshape=(None, *shape),
                chunks=(rows, *shape),
                dtype=bool if spec["flag"] else "f8",
            )
            ds.attrs["unit"] = spec["unit"]
            ds.attrs["labels"] = list(spec["labels"])
            ds.attrs["description"] = spec["description"]
            ds.attrs["flag"] = bool(spec["flag"])
        attrs = file.attrs
        attrs["format"] = FORMAT
        attrs["format_version"] = FORMAT_VERSION
        attrs["slung_version"] = _core.__version__
        attrs["channels"] = self.names
        attrs["units"] = _json({name: spec["unit"] for name, spec in fields.items()})
        for block in CONFIG_BLOCKS:
            if config is not None and block in config:
                attrs[block] = _json(config[block])
        attrs["status"] = "running"

    def append(self, arrays: Mapping[str, Any]) -> None:
        """Appends rows: one array per dataset, each with the same number of rows."""
        count = len(arrays[self.names[0]]) if self.names else 0
        if count == 0:
            return
        for name in self.names:
            ds = self.file[name]
            ds.resize(self.rows + count, axis=0)
            ds[self.rows :] = arrays[name]
        self.rows += count

    def conclude(self, result: Result) -> None:
        """Writes the outcome of ``result`` (its arrays are not written here), every
        dataset cut to the rows written whole."""
        for name in self.names:
            self.file[name].resize(self.rows, axis=0)
        attrs = self.file.attrs
        attrs["steps"] = int(result.steps)
        attrs["min_tension"] = float(result.min_tension)
        attrs["slack_time"] = math.nan if result.slack_time is None else float(result.slack_time)
        attrs["failure"] = _json(result.failure)
        attrs["final_state"] = np.asarray(result.final_state, dtype=float)
        attrs["status"] = str(result.status)
        attrs["cable_events"] = _json([dataclasses.asdict(e) for e in result.cable_events])


class H5Arrays(Mapping[str, Any]):
    """The datasets of an open run file, by array name, in the core's order; each read
    when sliced."""

    def __init__(self, file: Any, names: list[str]) -> None:
        self.file = file
        self._names = names

    def __getitem__(self, name: str) -> Any:
        if name not in self._names:
            raise KeyError(name)
        return self.file[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._names)

    def __len__(self) -> int:
        return len(self._names)

    def close(self) -> None:
        self.file.close()


def _error(failure: Mapping[str, Any] | None) -> BaseException | None:
    """The exception of a failure as :attr:`slung.Result.failure` describes it."""
    if failure is None:
        return None
    cls = getattr(errors, failure["kind"], None)
    if not (isinstance(cls, type) and issubclass(cls, errors.SimulationError)):
        cls = errors.SimulationError
    exc = cls(failure["message"])
    for key in ("time", "state", "value"):
        setattr(exc, key, failure.get(key))
    return exc


def _outcome(meta: Mapping[str, Any]) -> dict[str, Any]:
    """The Result fields of a file's outcome (``status`` ... ``final_state``)."""
    slack = float(meta["slack_time"])
    return {
        "status": Status(_text(meta["status"])),
        "error": _error(json.loads(_text(meta["failure"]))),
        "slack_time": None if math.isnan(slack) else slack,
        "min_tension": float(meta["min_tension"]),
        "steps": int(meta["steps"]),
        "final_state": np.asarray(meta["final_state"], dtype=float),
        "cable_events": [CableEvent(**e) for e in json.loads(_text(meta["cable_events"]))],
    }


def _not_a_run(path: Path, why: str) -> errors.ParameterError:
    return parameter_error("path", str(path), f"a slung run file ({why})")


def _load_h5(path: Path) -> Result:
    h5py = need("h5py", "io")
    file = h5py.File(path, "r")
    try:
        attrs = file.attrs
        if _text(attrs.get("format", "")) != FORMAT:
            raise _not_a_run(path, "this HDF5 file has no format = 'slung-run' attribute")
        if _text(attrs["status"]) == "running":
            raise _not_a_run(path, "its run never concluded: the process writing it was killed")
        names = [_text(n) for n in attrs["channels"]]
        fields = {}
        for name in names:
            ds = file[name]
            fields[name] = {
                "shape": [int(d) for d in ds.shape[1:]],
                "unit": _text(ds.attrs["unit"]),
                "labels": [_text(x) for x in ds.attrs["labels"]],
                "flag": bool(ds.attrs["flag"]),
                "description": _text(ds.attrs["description"]),
            }
        config = {b: json.loads(_text(attrs[b])) for b in CONFIG_BLOCKS if b in attrs}
        outcome = _outcome(attrs)
    except BaseException:
        file.close()
        raise
    return Result(
        arrays=H5Arrays(file, names),
        fields=fields,
        config=config or None,
        source=path,
        **outcome,
    )


def _write_h5(result: Result, temp: Path) -> None:
    h5py = need("h5py", "io")
    with h5py.File(temp, "w", libver=_LIBVER) as file:
        writer = H5Writer(file, result.fields, result.config)
        rows = len(result.t) if "time" in result.arrays else 0
        for start in range(0, rows, BLOCK_ROWS):
            writer.append({n: result.arrays[n][start : start + BLOCK_ROWS] for n in writer.names})
        writer.conclude(result)


# --------------------------------------------------------------------------- npz


def _write_npz(result: Result, temp: Path) -> None:
    meta = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "slung_version": _core.__version__,
        "channels": list(result.arrays),
        "fields": result.fields,
        "status": str(result.status),
        "steps": int(result.steps),
        "min_tension": float(result.min_tension),
        "slack_time": math.nan if result.slack_time is None else float(result.slack_time),
        "failure": result.failure,
        "config": result.config,
        "cable_events": _json([dataclasses.asdict(e) for e in result.cable_events]),
    }
    entries: dict[str, Any] = {name: np.asarray(values) for name, values in result.arrays.items()}
    entries["__slung__"] = np.array(_json(meta))
    entries["__final_state__"] = np.asarray(result.final_state, dtype=float)
    with open(temp, "wb") as fh:
        np.savez(fh, **entries)


def _load_npz(path: Path) -> Result:
    with np.load(path, allow_pickle=False) as archive:
        if "__slung__" not in archive.files:
            raise _not_a_run(path, "this .npz file has no __slung__ entry")
        meta = json.loads(str(archive["__slung__"]))
        if meta.get("format") != FORMAT:
            raise _not_a_run(path, "its __slung__ entry is not of format 'slung-run'")
        arrays = {name: archive[name] for name in meta["channels"]}
        meta["final_state"] = archive["__final_state__"]
    meta["failure"] = _json(meta["failure"])
    return Result(
        arrays=arrays,
        fields=meta["fields"],
        config=meta["config"],
        source=path,
        **_outcome(meta),
    )


# --------------------------------------------------------------------------- entry points


def save(result: Result, path: str | Path) -> Path:
    """Writes ``result`` to ``path`` (``.npz``, ``.h5`` or ``.hdf5``) through a temporary
    name renamed into place; returns the path (see :meth:`slung.Result.save`)."""
    directory, name = output_file(path, (*HDF5_SUFFIXES, NPZ_SUFFIX))
    write = _write_npz if Path(name).suffix.lower() == NPZ_SUFFIX else _write_h5
    with directory.writing(name) as temp:
        write(result, temp)
    return directory.file(name)


def load(path: str | Path) -> Result:
    """The run saved in ``path``: an HDF5 file (a streamed run, or
    :meth:`slung.Result.save`) whose arrays stay on disk as h5py datasets, read when
    sliced (``with slung.load(p) as r: ...`` closes the file), or an ``.npz`` file read
    into memory. Raises ParameterError for a file that is not a slung run, OSError if it
    cannot be read."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in HDF5_SUFFIXES:
        return _load_h5(path)
    if suffix == NPZ_SUFFIX:
        return _load_npz(path)
    raise parameter_error("path", str(path), "a run file ending in .h5, .hdf5 or .npz")


def stream(
    config: dict[str, Any],
    directory: OutputDir,
    name: str,
    *,
    chunk_steps: int = CHUNK_STEPS,
    progress: Callable[[int, int], Any] | None = None,
) -> tuple[Result, bool]:
    """Runs ``config`` and streams every logged row into the HDF5 file ``name`` of
    ``directory`` while the core runs: the core advances ``chunk_steps`` steps with the GIL
    released, the rows logged meanwhile are appended to the datasets, and so on. The file
    is written under a temporary name and renamed into place however the run ends (done,
    diverged, interrupted, or an error while writing), with the outcome as far as it got.
    ``progress(done, total)`` is called after each chunk and may return False to stop.

    Returns the result read back from the file (arrays on disk) and whether Ctrl-C
    stopped the run. Raises ParameterError (nothing written) for an invalid
    configuration."""
    h5py = need("h5py", "io")
    run = _core.Run(config, keep_log=False)
    target = directory.file(name)
    keyboard = False
    with directory.streaming(name) as temp, h5py.File(temp, "w", libver=_LIBVER) as file:
        writer = H5Writer(file, run.log_schema(), config)
        try:
            keyboard = _advance(run, writer, chunk_steps, progress)
        except KeyboardInterrupt:
            keyboard = True
        except BaseException:
            run.interrupt()
            _conclude(run, writer, config)
            raise
        if keyboard:
            run.interrupt()
        _conclude(run, writer, config)
    return _load_h5(target), keyboard


def _advance(
    run: _core.Run, writer: H5Writer, chunk_steps: int, progress: Callable[[int, int], Any] | None
) -> bool:
    """Advances ``run`` to its end, a chunk at a time, writing each chunk's rows; returns
    whether Ctrl-C stopped it (the core then ended it as interrupted)."""
    total = run.steps
    while True:
        try:
            finished = run.advance(chunk_steps)
        except KeyboardInterrupt:
            writer.append(run.take_log())
            return True
        writer.append(run.take_log())
        if finished:
            return False
        if progress is not None and progress(run.steps_done, total) is False:
            run.interrupt()


def _conclude(run: _core.Run, writer: H5Writer, config: dict[str, Any]) -> None:
    raw = run.finish()
    writer.append(raw["fields"])
    writer.conclude(Result.from_core(raw, config))
