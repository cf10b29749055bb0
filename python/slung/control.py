"""Controller settings: the robust and adaptive FT-MSSC (paper §2.3-2.4, docs/spec.md §5;
six channels, or cascaded for fixed rotors, docs/control.md §12), named presets, the two
baselines (geometric tracking on SE(3) and cascaded PID, docs/control.md §13), and the
open-loop input schedule. Fields, defaults and ranges are the core's schema
(:mod:`slung.schema`)."""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, fields, replace
from typing import Any, Literal, Union

from . import _core
from .errors import TheoryWarning, parameter_error
from .schedules import Schedule
from .schema import check_fields, default

AdaptiveForm = Literal["spec", "paper"]
AdaptiveTarget = Literal["finite_time_gain", "switching_gain", "both"]
MassModel = Literal["vehicle", "total", "cable_aware"]
Structure = Literal["auto", "six_channel", "cascaded"]

_MSSC = "mssc"


def _kind_default(kind: str, name: str) -> Any:
    value = default(f"controller.{name}@{kind}")
    return tuple(value) if isinstance(value, list) else value


def _default(name: str) -> Any:
    return _kind_default(_MSSC, name)


def _adaptive_default(name: str) -> Any:
    return _default(f"adaptive.{name}")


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

    rate: tuple[float, float, float] = _adaptive_default("rate")
    leakage: float = _adaptive_default("leakage")
    cap: float = _adaptive_default("cap")
    form: AdaptiveForm = _adaptive_default("form")
    target: AdaptiveTarget = _adaptive_default("target")
    switching_rate: float = _adaptive_default("switching_rate")
    switching_cap: float = _adaptive_default("switching_cap")

    def __post_init__(self) -> None:
        check_fields(self, "controller.adaptive", [f.name for f in fields(self)], _MSSC)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass
class Controller:
    """The FT-MSSC: on all six channels (x, y, z, roll, pitch, yaw) for tilting rotors, or
    cascaded for fixed rotors (``structure``; docs/control.md §12). Defaults are
    docs/spec.md §5's.

    Attributes:
        q: powers Q_i = p_i/q_i of the three levels (paper Table 1: 6/10, 15/19, 9/13).
        gamma: finite-time exponent; the theory needs 0 < gamma < 1, (1+Q_i) gamma > 1.
        k: linear gains k_i per level (paper: 2, 6, 50) [1/s].
        nu: finite-time gains nu_i per level.
        switching_gain: D, the switching gain for the disturbance bound [m/s^3, rad/s^3].
        boundary_layer: phi of sat(s3/phi); > 0 whenever D > 0.
        v_max: limit on the translational velocity virtual control [m/s].
        a_max: limit on the translational acceleration virtual control [m/s^2].
        swing_gain: payload-offset feedback k_s at the velocity level [1/s]; 0 = off. It
            acts on the offset beyond the quasi-static one of the reference's
            acceleration (docs/control.md §7).
        swing_washout: time constant tau of a washout (high-pass filter) on the swing
            feedback's input [s], so that a steady payload offset (a steady side force
            on the payload) does not move the vehicle off its point; 0 = off.
        null_space_gain: pull of the actuators toward trim in B's null space K_n [1/s].
        mass_model: ``"cable_aware"``, ``"vehicle"`` or ``"total"`` (M_nom of
            docs/spec.md §5).
        structure: ``"auto"`` (six channels on a vehicle with tilting rotors, the cascade
            on one with fixed rotors), ``"six_channel"`` or ``"cascaded"`` (either vehicle;
            tilts held at zero).
        attitude_k: linear gains of the cascade's attitude chains [1/s] (the six-channel
            design uses ``k`` on every channel).
        adaptive: the adaptive law, or None for the robust controller.
        allow_unproven: run settings that break the theorem's conditions (the paper's).

    Construction checks every field (as the core does) and, in one call into the core,
    the theorem's conditions across them: broken conditions raise, or warn with
    :class:`TheoryWarning` under ``allow_unproven``.
    """

    q: tuple[float, float, float] = _default("q")
    gamma: float = _default("gamma")
    k: tuple[float, float, float] = _default("k")
    nu: tuple[float, float, float] = _default("nu")
    switching_gain: float = _default("switching_gain")
    boundary_layer: float = _default("boundary_layer")
    v_max: float = _default("v_max")
    a_max: float = _default("a_max")
    swing_gain: float = _default("swing_gain")
    swing_washout: float = _default("swing_washout")
    null_space_gain: float = _default("null_space_gain")
    mass_model: MassModel = _default("mass_model")
    structure: Structure = _default("structure")
    attitude_k: tuple[float, float, float] = _default("attitude_k")
    adaptive: Adaptive | None = None
    allow_unproven: bool = _default("allow_unproven")
    violations: tuple[str, ...] = field(default=(), init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        own = [f.name for f in fields(self) if f.init and f.name != "adaptive"]
        check_fields(self, "controller", own, _MSSC)
        if self.adaptive is not None and not isinstance(self.adaptive, Adaptive):
            raise parameter_error("controller.adaptive", self.adaptive, "a slung.Adaptive or None")
        self.violations = tuple(_core.controller_violations(self.to_dict()))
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
        """The ``[controller]`` block's fields (without its ``kind``)."""
        d = {f.name: getattr(self, f.name) for f in fields(self) if f.init}
        d["adaptive"] = None if self.adaptive is None else self.adaptive.to_dict()
        return d

    def config(self) -> dict[str, Any]:
        """The ``controller`` block of a run configuration."""
        return {"kind": _MSSC, **self.to_dict()}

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
            raise parameter_error("preset", name, "one of " + ", ".join(sorted(presets)))
        return presets[name]()

    def with_(self, **changes: Any) -> Controller:
        """A copy with some settings changed."""
        return replace(self, **changes)


def paper_controller(adaptive: bool = False) -> Controller:
    """The paper's Table 1 and §3 settings: Q = 6/10, 15/19, 9/13, gamma = 1.5, k = 2, 6,
    50, and none of the specification's additions (no virtual-control limits, no swing
    feedback). It breaks the theorem (gamma > 1): it is accepted with a
    :class:`TheoryWarning`."""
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


_GEOMETRIC = "geometric"
_PID = "pid"


class _Baseline:
    """What the baselines share: field checks, the configuration block, copies."""

    KIND = ""

    def __post_init__(self) -> None:
        check_fields(self, "controller", [f.name for f in fields(self)], self.KIND)  # type: ignore[arg-type]

    def to_dict(self) -> dict[str, Any]:
        """The ``[controller]`` block's fields (without its ``kind``)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}  # type: ignore[arg-type]

    def config(self) -> dict[str, Any]:
        """The ``controller`` block of a run configuration."""
        return {"kind": self.KIND, **self.to_dict()}

    def with_(self, **changes: Any) -> Any:
        """A copy with some settings changed."""
        return replace(self, **changes)  # type: ignore[type-var]


@dataclass
class Geometric(_Baseline):
    """Geometric tracking control on SE(3) (Lee, Leok & McClamroch, CDC 2010), the
    baseline most multirotor simulators ship, with the reference's feed-forward
    (docs/control.md §13). On a vehicle with tilting rotors the tilts are held at zero.

    Attributes:
        k_x: position gain per unit mass [1/s^2].
        k_v: velocity gain per unit mass [1/s].
        k_r: attitude gain k_R per unit inertia [1/s^2].
        k_omega: angular-rate gain k_Omega per unit inertia [1/s].
        v_max: limit on the velocity command's feedback part [m/s] (as the FT-MSSC's).
        a_max: limit on the acceleration command's feedback part [m/s^2].
        swing_gain: payload-offset feedback k_s at the velocity level [1/s], on the
            offset beyond the quasi-static one (as the FT-MSSC's); 0 = off.
        servo_gain: gain of the servo from commanded rotor speeds to rotor-speed rates
            [1/s].
    """

    KIND = _GEOMETRIC

    k_x: float = _kind_default(_GEOMETRIC, "k_x")
    k_v: float = _kind_default(_GEOMETRIC, "k_v")
    k_r: float = _kind_default(_GEOMETRIC, "k_r")
    k_omega: float = _kind_default(_GEOMETRIC, "k_omega")
    v_max: float = _kind_default(_GEOMETRIC, "v_max")
    a_max: float = _kind_default(_GEOMETRIC, "a_max")
    swing_gain: float = _kind_default(_GEOMETRIC, "swing_gain")
    servo_gain: float = _kind_default(_GEOMETRIC, "servo_gain")


@dataclass
class Pid(_Baseline):
    """Cascaded PID, the practitioner's baseline (docs/control.md §13): a position PID
    with anti-windup gives an acceleration command, an attitude PD on the ZYX Euler
    angles tracks its direction. On a vehicle with tilting rotors the tilts are held at
    zero.

    Attributes:
        k_p: velocity command per metre of position error [1/s].
        k_v: acceleration command per m/s of velocity error [1/s].
        k_i: acceleration command per m s of integrated position error [1/s^3].
        integral_limit: largest |integral term| [m/s^2].
        k_att: attitude gain per unit inertia [1/s^2].
        k_rate: angular-rate gain per unit inertia [1/s].
        v_max: limit on the velocity command's feedback part [m/s] (as the FT-MSSC's).
        a_max: limit on the acceleration command's feedback part [m/s^2].
        swing_gain: payload-offset feedback k_s at the velocity level [1/s], on the
            offset beyond the quasi-static one (as the FT-MSSC's); 0 = off.
        servo_gain: gain of the servo from commanded rotor speeds to rotor-speed rates
            [1/s].
    """

    KIND = _PID

    k_p: float = _kind_default(_PID, "k_p")
    k_v: float = _kind_default(_PID, "k_v")
    k_i: float = _kind_default(_PID, "k_i")
    integral_limit: float = _kind_default(_PID, "integral_limit")
    k_att: float = _kind_default(_PID, "k_att")
    k_rate: float = _kind_default(_PID, "k_rate")
    v_max: float = _kind_default(_PID, "v_max")
    a_max: float = _kind_default(_PID, "a_max")
    swing_gain: float = _kind_default(_PID, "swing_gain")
    servo_gain: float = _kind_default(_PID, "servo_gain")


Feedback = Union[Controller, Geometric, Pid]
"""A law that tracks a reference."""
FEEDBACK: tuple[type, ...] = (Controller, Geometric, Pid)


@dataclass
class OpenLoop:
    """Open-loop control: a piecewise-constant schedule of actuator rates U =
    (dalpha_1..n, dbeta_1..n, domega_1..n) [rad/s, rad/s, rad/s^2]; None holds every
    actuator still."""

    schedule: Schedule | None = None

    def __post_init__(self) -> None:
        if self.schedule is not None and not isinstance(self.schedule, Schedule):
            raise parameter_error("controller.schedule", self.schedule, "a slung.Schedule or None")

    def config(self) -> dict[str, Any]:
        """The ``controller`` block of a run configuration."""
        empty: dict[str, list[Any]] = {"times": [], "values": []}
        return {
            "kind": "open_loop",
            "schedule": self.schedule.to_dict() if self.schedule else empty,
        }
