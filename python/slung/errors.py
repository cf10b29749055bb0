"""The exception hierarchy of slung: every error it raises is a :class:`SlungError`, except
:class:`Interrupted` (Ctrl-C), which is a :class:`KeyboardInterrupt` so that ``except
Exception`` and ``raise_on_failure=False`` never swallow it."""

from __future__ import annotations

from typing import Any


class SlungError(Exception):
    """Base class of every error raised by slung."""


class ParameterError(SlungError, ValueError):
    """A parameter is invalid. ``parameter`` names it by its full path
    (``plant.vehicle.mass``), ``value`` is what was given, ``expected`` the allowed range
    with units, and ``file`` the scenario file it came from (or None)."""

    parameter: str | None = None
    value: Any = None
    expected: str | None = None
    file: str | None = None


class SimulationError(SlungError, RuntimeError):
    """A run stopped early. ``time`` [s] says when, ``state`` which state, and ``result``
    holds the trajectory up to that point (a :class:`slung.Result`)."""

    time: float | None = None
    state: str | None = None
    value: float | None = None
    result: Any = None


class DivergenceError(SimulationError):
    """A state became non-finite or left its bounds (position, body rate): the run stopped
    for a numerical failure, not a lost mission (:class:`LostReferenceError`)."""


class SwingSingularityError(SimulationError):
    """|theta_y| reached the singularity of the swing parametrisation (90 deg)."""


class LostReferenceError(SimulationError):
    """The vehicle stayed farther than ``settings.lost_distance`` from its reference for
    ``settings.lost_time`` without getting any closer to it; ``value`` is that distance [m]."""


class SlackCableError(SimulationError):
    """The cable tension became negative (raised only with ``stop_on_slack``)."""


class SimulationInterrupted(SimulationError):
    """A progress callback returned False: the run stopped there."""


class Interrupted(KeyboardInterrupt):
    """Ctrl-C stopped a run or a batch. ``result`` holds the partial result of a single
    run (a :class:`slung.Result`), ``results`` the runs of a batch that completed (None
    for those that did not)."""

    result: Any = None
    results: Any = None


class SlackCableWarning(RuntimeWarning):
    """The cable went slack during a run: the rigid-cable model was invalid from then on."""


class TheoryWarning(UserWarning):
    """Controller settings break the conditions of the paper's stability theorem."""


def parameter_error(parameter: str, value: Any, expected: str) -> ParameterError:
    """A :class:`ParameterError` for an argument of the Python API: ``parameter = value:
    expected ...`` (``value`` shown by its ``repr``)."""
    err = ParameterError(f"{parameter} = {value!r}: expected {expected}")
    err.parameter, err.value, err.expected = parameter, value, expected
    return err
