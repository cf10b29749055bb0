"""The one entry point of a run: :func:`simulate`."""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any, Union

from . import _core
from .control import FEEDBACK, Feedback, OpenLoop
from .errors import Interrupted, SlackCableWarning, parameter_error
from .params import Initial, Plant, Settings
from .progress import ProgressBar
from .result import Result, Status
from .schedules import Disturbance, Waypoints
from .trajectory import Trajectory
from .wind import Wind

Control = Union[Feedback, OpenLoop, None]
Reference = Union[Waypoints, Trajectory]
ReferenceLike = Union[Waypoints, Trajectory, Sequence[float], None]


def _expect(name: str, value: Any, cls: type, hint: str = "") -> None:
    if not isinstance(value, cls):
        raise parameter_error(name, value, f"a slung.{cls.__name__}{hint}")


def _reference(reference: ReferenceLike) -> Reference | None:
    """The reference: waypoints, a trajectory, or a plain position (x, y, z) held from
    t = 0 on."""
    if reference is None or isinstance(reference, (Waypoints, Trajectory)):
        return reference
    if isinstance(reference, (list, tuple)) or hasattr(reference, "__array__"):
        try:
            return Waypoints.hold(reference)  # type: ignore[arg-type]
        except Exception:
            pass
    raise parameter_error(
        "reference",
        reference,
        "slung.Waypoints, a slung.Trajectory, or a position (x, y, z) [m] to hold",
    )


def run_config(
    plant: Plant | None = None,
    control: Control = None,
    *,
    reference: ReferenceLike = None,
    initial: Initial | None = None,
    settings: Settings | None = None,
    disturbance: Disturbance | None = None,
    wind: Wind | None = None,
) -> dict[str, Any]:
    """The run configuration (plain data, in the namespace of the scenario files) that the
    Rust core checks and runs. Arguments as for :func:`simulate`."""
    plant = Plant() if plant is None else plant
    hint = " (a controller goes in control=...)" if isinstance(plant, (*FEEDBACK, OpenLoop)) else ""
    _expect("plant", plant, Plant, hint)
    if control is not None and not isinstance(control, (*FEEDBACK, OpenLoop)):
        raise parameter_error(
            "control",
            control,
            "a slung.Controller, a slung.Geometric, a slung.Pid, a slung.OpenLoop or None",
        )
    for name, value, cls in (
        ("initial", initial, Initial),
        ("settings", settings, Settings),
        ("disturbance", disturbance, Disturbance),
        ("wind", wind, Wind),
    ):
        if value is not None:
            _expect(name, value, cls)
    tracked = _reference(reference)
    if isinstance(control, FEEDBACK) and tracked is None:
        raise parameter_error(
            "reference",
            None,
            "slung.Waypoints, a slung.Trajectory or a position (x, y, z) for the closed loop",
        )
    settings = settings or Settings()
    config = {
        "plant": plant.to_dict(),
        "settings": settings.to_dict(),
        "initial": (initial or Initial()).to_dict(),
        "disturbance": (disturbance or Disturbance()).to_dict(),
        "reference": None if tracked is None else tracked.to_dict(),
        "controller": (control or OpenLoop()).config(),
    }
    if wind is not None:
        config["wind"] = wind.schedule(settings.duration)
    return config


def finish(
    raw: dict[str, Any],
    raise_on_failure: bool,
    stacklevel: int = 3,
    config: dict[str, Any] | None = None,
) -> Result:
    """A :class:`Result` from the core's outcome (``config``: the run's configuration),
    handed back as :func:`conclude` says."""
    result = Result.from_core(raw, config)
    return conclude(result, raw["keyboard_interrupt"], raise_on_failure, stacklevel + 1)


def conclude(
    result: Result, keyboard_interrupt: bool, raise_on_failure: bool, stacklevel: int = 3
) -> Result:
    """``result`` handed back: Ctrl-C raises :class:`Interrupted`, a failure raises its
    :class:`SimulationError` when ``raise_on_failure``, a slack cable warns."""
    if keyboard_interrupt:
        exc = Interrupted(f"interrupted at t = {result.t[-1] if len(result.t) else 0.0:.4f} s")
        exc.result = result
        raise exc
    if result.error is not None and raise_on_failure:
        result.error.result = result  # type: ignore[attr-defined]
        raise result.error
    if result.slack_time is not None and result.status == Status.SLACK_CABLE:
        warnings.warn(
            f"the cable went slack at t = {result.slack_time:.4f} s (min tension "
            f"{result.min_tension:.3f} N): the rigid-cable model is invalid from then on",
            SlackCableWarning,
            stacklevel=stacklevel,
        )
    return result


def simulate(
    plant: Plant | None = None,
    control: Control = None,
    *,
    reference: ReferenceLike = None,
    initial: Initial | None = None,
    settings: Settings | None = None,
    disturbance: Disturbance | None = None,
    wind: Wind | None = None,
    progress: bool | Callable[[int, int], Any] = False,
    raise_on_failure: bool = True,
    channels: Sequence[str] | None = None,
    output: str | Path | None = None,
    chunk_steps: int | None = None,
) -> Result:
    """Simulate one run, entirely in Rust with the GIL released.

    Args:
        plant: the vehicle, payload and limits (default: the specification's,
            docs/spec.md §2).
        control: a :class:`Controller` (the FT-MSSC), a :class:`Geometric` or a
            :class:`Pid` (the baselines) -- each a closed loop that needs ``reference`` --,
            an :class:`OpenLoop` actuator-rate schedule, or None (actuators held).
        reference: what the closed loop tracks: :class:`Waypoints`, a smooth
            :class:`Trajectory`, or a position (x, y, z) [m] to hold from t = 0 on.
        initial: the initial state (default: at rest at the origin, level, at trim).
        settings: step, duration, control period, log stride.
        disturbance: force [N] / torque [N m] schedules on the vehicle.
        wind: a :class:`Wind` (the air's velocity; default still air): the vehicle's
            drag and the payload's act on the velocities relative to it. The result then
            logs ``wind`` (N, 3) [m/s]. The controller does not know it.
        progress: True for a progress bar on stderr, or a callable ``(done, total)`` that
            may return False to stop the run.
        raise_on_failure: raise a :class:`SimulationError` (with the partial ``result``)
            when the run diverges; False returns the partial result with ``status``
            ``"diverged"`` instead.
        channels: the arrays to log (``time`` always is), e.g. ``["position",
            "swing"]``; None logs every one (``settings.channels``, which this replaces).
            An array left out costs no memory and no logging work.
        output: an HDF5 file (``.h5``/``.hdf5``, needs ``slung[io]``) to stream every
            logged sample to while the core runs, instead of keeping the log in memory:
            written under a temporary name and renamed into place however the run ends,
            with the run's configuration, units and status (docs/io.md).
        chunk_steps: with ``output``, integration steps between writes (default 20,000);
            it does not change what is written.

    Returns:
        A :class:`Result` of named numpy arrays (with ``output``: backed by the file, its
        arrays h5py datasets read when sliced). A run whose rigid cable went slack is
        returned with status ``"slack_cable"`` and a :class:`SlackCableWarning`; a cable
        that can go slack (``Payload(cable="slack")``) does so with status ``"ok"``
        (``result.cable_taut``, ``result.cable_events``).

    Raises:
        ParameterError: an argument or parameter is invalid (nothing ran).
        SimulationError: the run failed (``raise_on_failure``).
        Interrupted: Ctrl-C (a ``KeyboardInterrupt``; ``.result`` holds the partial run).
    """
    if channels is not None:
        if isinstance(channels, str):
            raise parameter_error("channels", channels, "a list of array names, or None")
        settings = replace(settings or Settings(), channels=tuple(channels))
    config = run_config(
        plant,
        control,
        reference=reference,
        initial=initial,
        settings=settings,
        disturbance=disturbance,
        wind=wind,
    )
    if not (progress is None or isinstance(progress, bool) or callable(progress)):
        raise parameter_error("progress", progress, "True, False or a callable (done, total)")
    if output is None:
        if chunk_steps is not None:
            raise parameter_error("chunk_steps", chunk_steps, "None without output=...")
        with ProgressBar("simulating", force=False) as bar:
            bar.enabled = bar.enabled and progress is True
            callback = bar.update if progress is True else (progress or None)
            raw = _core.simulate(config, callback)
        return finish(raw, raise_on_failure, config=config)
    return _stream(config, output, chunk_steps, progress, raise_on_failure)


def _stream(
    config: dict[str, Any],
    output: str | Path,
    chunk_steps: int | None,
    progress: bool | Callable[[int, int], Any] | None,
    raise_on_failure: bool,
) -> Result:
    """:func:`simulate` with ``output``: the run streamed to an HDF5 file."""
    from .store import CHUNK_STEPS, HDF5_SUFFIXES, output_file, stream

    steps = CHUNK_STEPS if chunk_steps is None else chunk_steps
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 1:
        raise parameter_error("chunk_steps", chunk_steps, "an integer >= 1, or None")
    directory, name = output_file(output, HDF5_SUFFIXES)
    with ProgressBar("simulating", force=False) as bar:
        bar.enabled = bar.enabled and progress is True
        callback = bar.update if progress is True else (progress or None)
        result, keyboard = stream(config, directory, name, chunk_steps=steps, progress=callback)
    return conclude(result, keyboard, raise_on_failure, stacklevel=4)
