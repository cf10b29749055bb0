"""Swing-aware references: the payload's pendulum mode as a closed loop sees it, and input
shapers tuned to it (docs/references.md §2-§3).

A closed loop moves the payload's pendulum mode away from both textbook values (the
vehicle held, sqrt(g/l); the vehicle free, sqrt((M+m) g/(M l))): :func:`identify_modes`
measures it from one seeded run. A :class:`Shaper` (ZV, ZVD or EI; Singer & Seering,
"Preshaping command inputs to reduce system vibration", 1990; Singhose, Seering & Singer,
"Residual vibration reduction using vector diagrams to generate shaping inputs", 1994)
tuned to a :class:`Mode` is a train of impulses; convolved with a reference it leaves the
mode (nearly) unexcited. The core computes the impulses; :meth:`Shaper.residual` gives the
vibration a shaper leaves in any mode, for insensitivity curves.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from . import _core
from .errors import parameter_error
from .schema import check_fields, default

if TYPE_CHECKING:
    from .params import Plant
    from .sim import Control

__all__ = ["Impulses", "Mode", "Shaper", "ShaperMethod", "identify_modes", "swing_mode"]

ShaperMethod = Literal["zv", "zvd", "ei"]

_SHAPER = "reference.shaper"
_KIND = "profile"  # any kind that takes a shaper: their `shaper` tables are the same


def _shaper_default(name: str) -> Any:
    return default(f"{_SHAPER}.{name}@{_KIND}")


@dataclass(frozen=True)
class Mode:
    """A lightly damped mode: natural frequency ``frequency`` omega_n [rad/s] and damping
    ratio ``damping`` zeta."""

    frequency: float
    damping: float

    @property
    def damped_frequency(self) -> float:
        """omega_d = omega_n sqrt(1 - zeta^2) [rad/s]: what a swing oscillates at."""
        return self.frequency * math.sqrt(1.0 - self.damping**2)

    @property
    def period(self) -> float:
        """The damped period 2 pi/omega_d [s]."""
        return 2.0 * math.pi / self.damped_frequency

    @property
    def pole(self) -> complex:
        """The pole with positive imaginary part, -zeta omega_n + i omega_d [1/s]."""
        return complex(-self.damping * self.frequency, self.damped_frequency)


@dataclass(frozen=True)
class Impulses:
    """A shaper's impulses: ``amplitudes[i]`` at ``times[i]`` [s] (the first at 0;
    positive, summing to 1)."""

    times: tuple[float, ...]
    amplitudes: tuple[float, ...]


@dataclass
class Shaper:
    """An input shaper tuned to one mode (the ``shaper`` table of a reference).

    Attributes:
        method: ``"zv"`` (zero vibration: two impulses half a damped period apart),
            ``"zvd"`` (zero vibration and derivative: three over one period, insensitive
            to the frequency to first order) or ``"ei"`` (extra insensitive: three over
            one period, leaving ``vibration`` at the design frequency and none at two
            frequencies either side).
        frequency: the mode's natural frequency omega_n [rad/s] (default: the default
            robust loop's swing mode, docs/references.md §2).
        damping: the mode's damping ratio zeta, in [0, 1).
        vibration: EI only: the residual vibration V left at the design frequency, in
            (0, 1).
    """

    method: ShaperMethod = _shaper_default("method")
    frequency: float = _shaper_default("frequency")
    damping: float = _shaper_default("damping")
    vibration: float = _shaper_default("vibration")

    def __post_init__(self) -> None:
        check_fields(self, _SHAPER, [f.name for f in fields(self)], _KIND)

    @classmethod
    def zv(cls, mode: Mode) -> Shaper:
        """The ZV shaper of ``mode``."""
        return cls("zv", mode.frequency, mode.damping)

    @classmethod
    def zvd(cls, mode: Mode) -> Shaper:
        """The ZVD shaper of ``mode``."""
        return cls("zvd", mode.frequency, mode.damping)

    @classmethod
    def ei(cls, mode: Mode, vibration: float = _shaper_default("vibration")) -> Shaper:
        """The EI shaper of ``mode`` leaving ``vibration`` at its frequency."""
        return cls("ei", mode.frequency, mode.damping, vibration)

    @property
    def mode(self) -> Mode:
        """The mode the shaper is tuned to."""
        return Mode(self.frequency, self.damping)

    @property
    def impulses(self) -> Impulses:
        """The shaper's impulses (times [s], amplitudes), as the core convolves them."""
        times, amplitudes = _core.shaper_impulses(self.to_dict())
        return Impulses(tuple(times), tuple(amplitudes))

    @property
    def duration(self) -> float:
        """The time from the first impulse to the last [s]: what shaping adds to a move."""
        return self.impulses.times[-1]

    def residual(self, mode: Mode) -> float:
        """The residual vibration the shaper leaves in ``mode``, as a fraction of what a
        single unit impulse leaves (Singer & Seering's V):
        ``|sum_i A_i exp(-p (t_n - t_i))|`` with p the mode's pole and t_n the last
        impulse's time. 0: cancelled; 1: no better than unshaped."""
        imp = self.impulses
        t = np.asarray(imp.times)
        terms = np.asarray(imp.amplitudes) * np.exp(mode.pole * (t[-1] - t))
        return float(abs(terms.sum()))

    def to_dict(self) -> dict[str, Any]:
        return {
            "method": self.method,
            "frequency": self.frequency,
            "damping": self.damping,
            "vibration": self.vibration,
        }


def _pencil_poles(y: np.ndarray, step: float, order: int) -> np.ndarray:
    """The poles [1/s] of a sum of ``order`` damped exponentials fitted to samples ``y``
    taken every ``step`` seconds, by the matrix-pencil method (Hua & Sarkar, "Matrix
    pencil method for estimating parameters of exponentially damped/undamped sinusoids in
    noise", 1990): the signal subspace of the Hankel matrix of the samples, shifted by one
    sample, is multiplied by the poles' exponentials."""
    width = len(y) // 2
    hankel = np.lib.stride_tricks.sliding_window_view(y, width + 1)
    _, _, vh = np.linalg.svd(hankel, full_matrices=False)
    basis = vh[:order].conj().T
    shift = np.linalg.pinv(basis[:-1]) @ basis[1:]
    return np.log(np.linalg.eigvals(shift).astype(complex)) / step  # type: ignore[no-any-return]


def identify_modes(
    control: Control = None,
    plant: Plant | None = None,
    *,
    amplitude: float = math.radians(5.0),
    duration: float = 8.0,
    sample_period: float = 0.02,
    order: int = 4,
) -> tuple[Mode, ...]:
    """The oscillatory modes of a closed loop's swing, slowest first, identified from one
    run: the vehicle holds the origin while the payload is released from rest at
    ``amplitude`` [rad] about the world y axis; its swing theta_y, sampled every
    ``sample_period`` [s] for ``duration`` [s], is fitted with ``order`` damped
    exponentials by the matrix-pencil method. The run has no random input: the result is
    the same every time.

    Args:
        control: the closed loop's controller (default: the robust FT-MSSC).
        plant: the plant (default: the specification's).
        amplitude: the release angle [rad]; the loop is not linear, so its damping grows
            somewhat with the amplitude (docs/references.md §2).
        duration: the length of the record [s].
        sample_period: the record's sample period [s], a whole multiple of the
            integration step (1 ms).
        order: the number of exponentials fitted (two per oscillatory mode).
    """
    from .control import Controller
    from .params import Initial, Settings
    from .sim import simulate

    if order < 2:
        raise parameter_error("order", order, "an integer >= 2 (two per oscillatory mode)")
    stride = round(sample_period / 1e-3)
    if stride < 1 or abs(stride * 1e-3 - sample_period) > 1e-12:
        raise parameter_error(
            "sample_period", sample_period, "a whole multiple of the 1 ms integration step [s]"
        )
    result = simulate(
        plant,
        Controller() if control is None else control,
        reference=(0.0, 0.0, 0.0),
        initial=Initial(swing=(0.0, amplitude)),
        settings=Settings(duration=duration, log_every=stride),
    )
    poles = _pencil_poles(result.swing[:, 1], sample_period, order)
    modes = [Mode(float(abs(p)), float(-p.real / abs(p))) for p in poles if p.imag > 0]
    return tuple(sorted(modes, key=lambda m: m.frequency))


def swing_mode(control: Control = None, plant: Plant | None = None, **kwargs: Any) -> Mode:
    """The payload's pendulum mode as the closed loop sees it: the slowest mode of
    :func:`identify_modes` (same arguments)."""
    modes = identify_modes(control, plant, **kwargs)
    if not modes:
        raise parameter_error("control", control, "a closed loop whose swing oscillates")
    return modes[0]
