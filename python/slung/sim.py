"""The one entry point of a run: :func:`simulate`."""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence
from typing import Any, Union

from . import _core
from .control import FEEDBACK, Feedback, OpenLoop
from .errors import Interrupted, SlackCableWarning, parameter_error
from .params import Initial, Plant, Settings
from .progress import ProgressBar
from .result import Result, Status
from .schedules import Disturbance, Waypoints

Control = Union[Feedback, OpenLoop, None]
ReferenceLike = Union[Waypoints, Sequence[float], None]


def _expect(name: str, value: Any, cls: type, hint: str = "") -> None:
    if not isinstance(value, cls):
        raise parameter_error(name, value, f"a slung.{cls.__name__}{hint}")


def _reference(reference: ReferenceLike) -> Waypoints | None:
    """The reference: waypoints, or a plain position (x, y, z) held from t = 0 on."""
    if reference is None or isinstance(reference, Waypoints):
        return reference
    if isinstance(reference, (list, tuple)) or hasattr(reference, "__array__"):
        try:
            return Waypoints.hold(reference)  # type: ignore[arg-type]
        except Exception:
            pass
    raise parameter_error(
        "reference", reference, "slung.Waypoints, or a position (x, y, z) [m] to hold"
    )


def run_config(
    plant: Plant | None = None,
    control: Control = None,
    *,
    reference: ReferenceLike = None,
    initial: Initial | None = None,
    settings: Settings | None = None,
    disturbance: Disturbance | None = None,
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
    ):
        if value is not None:
            _expect(name, value, cls)
    waypoints = _reference(reference)
    if isinstance(control, FEEDBACK) and waypoints is None:
        raise parameter_error(
            "reference", None, "slung.Waypoints or a position (x, y, z) for the closed loop"
        )
    return {
        "plant": plant.to_dict(),
        "settings": (settings or Settings()).to_dict(),
        "initial": (initial or Initial()).to_dict(),
        "disturbance": (disturbance or Disturbance()).to_dict(),
        "reference": None if waypoints is None else waypoints.to_dict(),
        "controller": (control or OpenLoop()).config(),
    }


def finish(raw: dict[str, Any], raise_on_failure: bool, stacklevel: int = 3) -> Result:
    """A :class:`Result` from the core's outcome: Ctrl-C raises :class:`Interrupted`, a
    failure raises its :class:`SimulationError` when ``raise_on_failure``, a slack cable
    warns."""
    result = Result.from_core(raw)
    if raw["keyboard_interrupt"]:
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
    progress: bool | Callable[[int, int], Any] = False,
    raise_on_failure: bool = True,
) -> Result:
    """Simulate one run, entirely in Rust with the GIL released.

    Args:
        plant: the vehicle, payload and limits (default: the specification's,
            docs/spec.md §2).
        control: a :class:`Controller` (the FT-MSSC), a :class:`Geometric` or a
            :class:`Pid` (the baselines) -- each a closed loop that needs ``reference`` --,
            an :class:`OpenLoop` actuator-rate schedule, or None (actuators held).
        reference: :class:`Waypoints` for the closed loop, or a position (x, y, z) [m] to
            hold from t = 0 on.
        initial: the initial state (default: at rest at the origin, level, at trim).
        settings: step, duration, control period, log stride.
        disturbance: force [N] / torque [N m] schedules on the vehicle.
        progress: True for a progress bar on stderr, or a callable ``(done, total)`` that
            may return False to stop the run.
        raise_on_failure: raise a :class:`SimulationError` (with the partial ``result``)
            when the run diverges; False returns the partial result with ``status``
            ``"diverged"`` instead.

    Returns:
        A :class:`Result` of named numpy arrays. A run whose cable went slack is returned
        with status ``"slack_cable"`` and a :class:`SlackCableWarning`.

    Raises:
        ParameterError: an argument or parameter is invalid (nothing ran).
        SimulationError: the run failed (``raise_on_failure``).
        Interrupted: Ctrl-C (a ``KeyboardInterrupt``; ``.result`` holds the partial run).
    """
    config = run_config(
        plant,
        control,
        reference=reference,
        initial=initial,
        settings=settings,
        disturbance=disturbance,
    )
    if progress is True:
        with ProgressBar("simulating") as bar:
            raw = _core.simulate(config, bar.update)
    elif progress is False or progress is None:
        raw = _core.simulate(config, None)
    elif callable(progress):
        raw = _core.simulate(config, progress)
    else:
        raise parameter_error("progress", progress, "True, False or a callable (done, total)")
    return finish(raw, raise_on_failure)
