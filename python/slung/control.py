"""Controller settings: the robust and adaptive FT-MSSC (paper §2.3-2.4, docs/spec.md §5), named
presets, and the open-loop input schedule."""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace
from typing import Any, Literal

from . import _core
from .errors import TheoryWarning
from .params import DEFAULTS, as_floats, coerce_floats
from .schedules import Schedule

_C = DEFAULTS["controller"]
_A = DEFAULTS["adaptive"]

AdaptiveForm = Literal["spec", "paper"]
AdaptiveTarget = Literal["finite_time_gain", "switching_gain", "both"]
MassModel = Literal["vehicle", "total", "cable_aware"]


@dataclass
class Adaptive:
    """The adaptive law: ``nu_eff = nu + sqrt(1 + lambda^2) - 1`` (``form="spec"``; the
    paper's ``"paper"`` form drops the -1), ``dlambda/dt = rate |s|^((1+Q) gamma) -
    leakage lambda``, ``0 <= lambda <= cap``.

    Attributes:
        rate: adaptation rates rho_i of the three levels.
        leakage: sigma [1/s]; 0 makes every gain non-decreasing.
        cap: lambda_max.
        form: ``"spec"`` or ``"paper"``.
        target: where the adaptation acts: ``"finite_time_gain"`` (the paper's law),
            ``"switching_gain"`` (an adaptive D that learns the disturbance bound) or
            ``"both"``.
        switching_rate: rate of the adaptive switching gain, dD/dt = rate |s3|.
        switching_cap: cap on the adaptive part of D [m/s^3 or rad/s^3].
    """

    rate: tuple[float, float, float] = tuple(_A["rate"])  # type: ignore[assignment]
    leakage: float = _A["leakage"]
    cap: float = _A["cap"]
    form: AdaptiveForm = _A["form"]
    target: AdaptiveTarget = _A["target"]
    switching_rate: float = _A["switching_rate"]
    switching_cap: float = _A["switching_cap"]

    def __post_init__(self) -> None:
        self.rate = as_floats("controller.adaptive.rate", self.rate, 3)  # type: ignore[assignment]
        coerce_floats(
            self, "controller.adaptive", ("leakage", "cap", "switching_rate", "switching_cap")
        )

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["rate"] = list(self.rate)
        return d


@dataclass
class Controller:
    """The FT-MSSC on all six channels (x, y, z, roll, pitch, yaw). Defaults are docs/spec.md §5's.

    Attributes:
        q: powers Q_i = p_i/q_i of the three levels (paper Table 1: 6/10, 15/19, 9/13).
        gamma: finite-time exponent; the theory needs 0 < gamma < 1, (1+Q_i) gamma > 1.
        k: linear gains k_i per level (paper: 2, 6, 50) [1/s].
        nu: finite-time gains nu_i per level.
        switching_gain: D, the switching gain for the disturbance bound [m/s^3, rad/s^3].
        boundary_layer: phi of sat(s3/phi); > 0 whenever D > 0.
        v_max: limit on the translational velocity virtual control [m/s].
        a_max: limit on the translational acceleration virtual control [m/s^2].
        swing_gain: payload-offset feedback k_s at the velocity level [1/s]; 0 = off.
        null_space_gain: pull of the actuators toward trim in B's null space K_n [1/s].
        mass_model: ``"cable_aware"``, ``"vehicle"`` or ``"total"`` (M_nom of docs/spec.md §5).
        adaptive: the adaptive law, or None for the robust controller.
        allow_unproven: run settings that break the theorem's conditions (the paper's).
    """

    q: tuple[float, float, float] = tuple(_C["q"])  # type: ignore[assignment]
    gamma: float = _C["gamma"]
    k: tuple[float, float, float] = tuple(_C["k"])  # type: ignore[assignment]
    nu: tuple[float, float, float] = tuple(_C["nu"])  # type: ignore[assignment]
    switching_gain: float = _C["switching_gain"]
    boundary_layer: float = _C["boundary_layer"]
    v_max: float = _C["v_max"]
    a_max: float = _C["a_max"]
    swing_gain: float = _C["swing_gain"]
    null_space_gain: float = _C["null_space_gain"]
    mass_model: MassModel = _C["mass_model"]
    adaptive: Adaptive | None = None
    allow_unproven: bool = False
    violations: tuple[str, ...] = field(default=(), init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for name in ("q", "k", "nu"):
            setattr(self, name, as_floats(f"controller.{name}", getattr(self, name), 3))
        coerce_floats(
            self,
            "controller",
            (
                "gamma",
                "switching_gain",
                "boundary_layer",
                "v_max",
                "a_max",
                "swing_gain",
                "null_space_gain",
            ),
        )
        self.violations = tuple(_core.validate_controller(self.to_dict()))
        if self.violations:
            warnings.warn(
                "controller settings break the stability theorem's conditions: "
                + "; ".join(self.violations),
                TheoryWarning,
                stacklevel=3,
            )

    @property
    def is_adaptive(self) -> bool:
        return self.adaptive is not None

    def to_dict(self) -> dict[str, Any]:
        d = {k: v for k, v in asdict(self).items() if k != "violations"}
        for name in ("q", "k", "nu"):
            d[name] = list(d[name])
        d["adaptive"] = None if self.adaptive is None else self.adaptive.to_dict()
        return d

    @classmethod
    def robust(cls, **overrides: Any) -> Controller:
        """The robust FT-MSSC with the specification's defaults (overrides by keyword)."""
        return cls(**overrides)

    @classmethod
    def adaptive_default(cls, adaptive: Adaptive | None = None, **overrides: Any) -> Controller:
        """The adaptive FT-MSSC: the robust defaults plus the adaptive law."""
        return cls(adaptive=adaptive or Adaptive(), **overrides)

    @classmethod
    def preset(cls, name: str) -> Controller:
        """A named preset: ``"default"`` / ``"robust"``, ``"adaptive"``, ``"paper"`` (Table
        1 exactly, gamma = 1.5: warns that it breaks the theorem) or ``"paper_adaptive"``."""
        presets: dict[str, Callable[[], Controller]] = {
            "default": cls.robust,
            "robust": cls.robust,
            "adaptive": cls.adaptive_default,
            "paper": lambda: paper_controller(adaptive=False),
            "paper_adaptive": lambda: paper_controller(adaptive=True),
        }
        if name not in presets:
            from .errors import ParameterError

            err = ParameterError(
                f"controller preset {name!r}: expected one of {', '.join(sorted(presets))}"
            )
            err.parameter, err.value, err.expected = "preset", name, ", ".join(sorted(presets))
            raise err
        return presets[name]()

    def with_(self, **changes: Any) -> Controller:
        """A copy with some settings changed."""
        return replace(self, **changes)


def paper_controller(adaptive: bool = False) -> Controller:
    """The paper's Table 1 and §3 settings: Q = 6/10, 15/19, 9/13, gamma = 1.5, k = 2, 6,
    50, and none of the specification's additions (no virtual-control limits, no swing feedback). It
    breaks the theorem (gamma > 1): it is accepted with a :class:`TheoryWarning`."""
    return Controller(
        q=(6 / 10, 15 / 19, 9 / 13),
        gamma=1.5,
        k=(2.0, 6.0, 50.0),
        v_max=1e6,
        a_max=1e6,
        swing_gain=0.0,
        adaptive=Adaptive(form="paper") if adaptive else None,
        allow_unproven=True,
    )


@dataclass
class OpenLoop:
    """Open-loop control: a piecewise-constant schedule of actuator rates U =
    (dalpha_1..n, dbeta_1..n, domega_1..n) [rad/s, rad/s, rad/s^2]; None holds every
    actuator still."""

    schedule: Schedule | None = None

    def to_dict(self) -> dict[str, Any]:
        empty: dict[str, list[Any]] = {"times": [], "values": []}
        return {
            "kind": "open_loop",
            "schedule": self.schedule.to_dict() if self.schedule else empty,
        }
