"""The one entry point of a run: :func:`simulate`."""

from __future__ import annotations

import warnings
from collections.abc import Callable
from typing import Any, Union

from . import _core, errors
from .control import Controller, OpenLoop
from .params import Initial, Plant, Settings
from .progress import ProgressBar
from .result import Result
from .schedules import Disturbance, Waypoints

Control = Union[Controller, OpenLoop, None]


def run_config(
    plant: Plant | None = None,
    control: Control = None,
    *,
    reference: Waypoints | None = None,
    initial: Initial | None = None,
    settings: Settings | None = None,
    disturbance: Disturbance | None = None,
) -> dict[str, Any]:
    """The plain-dict description of a run that the Rust core consumes."""
    plant = plant or Plant()
    if isinstance(control, Controller):
        if reference is None:
            err = errors.ParameterError("reference = None: a closed-loop run needs slung.Waypoints")
            err.parameter, err.expected = "reference", "slung.Waypoints"
            raise err
        control_dict: dict[str, Any] = {
            "kind": "mssc",
            "config": control.to_dict(),
            "reference": reference.to_dict(),
        }
    elif isinstance(control, OpenLoop) or control is None:
        control_dict = (control or OpenLoop()).to_dict()
    else:
        raise errors.ParameterError(
            f"control = {control!r}: expected a slung.Controller, slung.OpenLoop or None"
        )
    return {
        "plant": plant.to_dict(),
        "settings": (settings or Settings()).to_dict(),
        "initial": (initial or Initial()).to_dict(),
        "disturbance": (disturbance or Disturbance()).to_dict(),
        "control": control_dict,
    }


def simulate(
    plant: Plant | None = None,
    control: Control = None,
    *,
    reference: Waypoints | None = None,
    initial: Initial | None = None,
    settings: Settings | None = None,
    disturbance: Disturbance | None = None,
    progress: bool | Callable[[int, int], Any] = False,
    raise_on_failure: bool = True,
) -> Result:
    """Simulate one run, entirely in Rust with the GIL released.

    Args:
        plant: the vehicle, payload and limits (default: the specification's, docs/spec.md §2).
        control: a :class:`Controller` (closed loop; needs ``reference``), an
            :class:`OpenLoop` actuator-rate schedule, or None (actuators held).
        reference: waypoints for the closed loop.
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
    """
    config = run_config(
        plant,
        control,
        reference=reference,
        initial=initial,
        settings=settings,
        disturbance=disturbance,
    )
    n_rotors = config["plant"]["vehicle"]["n_rotors"]
    if progress is True:
        with ProgressBar("simulating") as bar:
            raw = _core.simulate(config, bar.update)
    else:
        raw = _core.simulate(config, progress or None)
    result = Result.from_core(raw, n_rotors)
    if result.failure is not None and raise_on_failure:
        cls = getattr(errors, result.failure["kind"], errors.SimulationError)
        exc = cls(result.failure["message"])
        for key in ("time", "state", "value"):
            setattr(exc, key, result.failure.get(key))
        exc.result = result
        raise exc
    if result.slack_time is not None:
        warnings.warn(
            f"the cable went slack at t = {result.slack_time:.4f} s (min tension "
            f"{result.min_tension:.3f} N): the rigid-cable model is invalid from then on",
            errors.SlackCableWarning,
            stacklevel=2,
        )
    return result
