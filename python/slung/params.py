"""Parameter objects: the vehicle, payload, actuator limits, simulation settings and the
initial state. Defaults come from the Rust core (one place); ranges are checked there too,
so a bad value raises :class:`slung.ParameterError` naming it and its allowed range."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

from . import _core
from .errors import ParameterError

DEFAULTS: dict[str, Any] = _core.defaults()
_VEHICLE = DEFAULTS["plant"]["vehicle"]
_PAYLOAD = DEFAULTS["plant"]["payload"]
_LIMITS = DEFAULTS["plant"]["limits"]
_SETTINGS = DEFAULTS["settings"]
NOMINAL_HOVER_SPEED: float = DEFAULTS["nominal_hover_speed"]
"""The paper's hover rotor speed, 29,700 rpm, in rad/s."""


def as_float(name: str, value: Any) -> float:
    """``value`` as a float, or a ParameterError naming ``name``."""
    if isinstance(value, bool):
        raise _type_error(name, value, "a number")
    try:
        return float(value)
    except (TypeError, ValueError):
        raise _type_error(name, value, "a number") from None


def as_floats(name: str, value: Any, count: int | None) -> tuple[float, ...]:
    """``value`` as a tuple of ``count`` floats (any length when None)."""
    if (
        isinstance(value, (str, bytes))
        or not isinstance(value, Sequence)
        and not hasattr(value, "__len__")
    ):
        raise _type_error(name, value, f"{count} numbers" if count else "a sequence of numbers")
    values = tuple(as_float(f"{name}[{i}]", v) for i, v in enumerate(value))
    if count is not None and len(values) != count:
        raise _type_error(name, value, f"{count} floats, got {len(values)}")
    return values


def coerce_floats(obj: Any, prefix: str, names: Sequence[str]) -> None:
    """Replace each attribute in ``names`` of ``obj`` by itself as a float; errors name it
    as ``prefix.name``."""
    for name in names:
        setattr(obj, name, as_float(f"{prefix}.{name}", getattr(obj, name)))


def _type_error(name: str, value: Any, expected: str) -> ParameterError:
    err = ParameterError(f"{name} = {value!r}: expected {expected}")
    err.parameter, err.value, err.expected = name, value, expected
    return err


@dataclass
class Vehicle:
    """The multirotor: rigid body and n evenly spaced rotors, rotor 1 on the body x axis.

    Attributes:
        mass: vehicle mass M [kg].
        inertia: principal moments (Ixx, Iyy, Izz) [kg m^2].
        arm_length: hub distance from the centre of mass L [m].
        n_rotors: number of rotors n (2..64).
        k_f: thrust coefficient [N s^2/rad^2], thrust = k_f omega^2.
        k_c: reaction-torque coefficient [N m s^2/rad^2], torque = k_c omega^2.
        drag: linear translational drag c_v [N s/m].
        tilt: whether the rotors tilt (alpha, beta); False is the ordinary multirotor.
    """

    mass: float = _VEHICLE["mass"]
    inertia: tuple[float, float, float] = tuple(_VEHICLE["inertia"])  # type: ignore[assignment]
    arm_length: float = _VEHICLE["arm_length"]
    n_rotors: int = _VEHICLE["n_rotors"]
    k_f: float = _VEHICLE["k_f"]
    k_c: float = _VEHICLE["k_c"]
    drag: float = _VEHICLE["drag"]
    tilt: bool = _VEHICLE["tilt"]

    def __post_init__(self) -> None:
        coerce_floats(self, "vehicle", ("mass", "arm_length", "k_f", "k_c", "drag"))
        self.inertia = as_floats("vehicle.inertia", self.inertia, 3)  # type: ignore[assignment]
        n_rotors = as_float("vehicle.n_rotors", self.n_rotors)
        # Negative or huge integers cannot even reach the core (usize): name them here.
        if not n_rotors.is_integer() or not 0 <= n_rotors < 2**32:
            raise _type_error("vehicle.n_rotors", self.n_rotors, "an integer in 2..=64")
        self.n_rotors = int(n_rotors)
        self.tilt = bool(self.tilt)
        _core.validate_plant({"vehicle": self.to_dict()})

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["inertia"] = list(self.inertia)
        return d


@dataclass
class Payload:
    """The slung payload: a point mass on a rigid massless cable at the centre of mass.

    Attributes:
        mass: payload mass m [kg].
        length: cable length l [m].
        damping: linear damping c_theta on both swing angles [N m s].
    """

    mass: float = _PAYLOAD["mass"]
    length: float = _PAYLOAD["length"]
    damping: float = _PAYLOAD["damping"]

    def __post_init__(self) -> None:
        coerce_floats(self, "payload", ("mass", "length", "damping"))
        _core.validate_plant({"payload": self.to_dict()})

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass
class Limits:
    """Actuator limits; the integrator clips to them and reports saturation.

    Attributes:
        tilt_max: largest |alpha|, |beta| [rad].
        tilt_rate_max: largest tilt rate [rad/s].
        omega_min: slowest rotor speed [rad/s] (default 0.2 x 29,700 rpm).
        omega_max: fastest rotor speed [rad/s] (default 1.6 x 29,700 rpm).
        omega_rate_max: largest rotor acceleration [rad/s^2].
    """

    tilt_max: float = _LIMITS["tilt_max"]
    tilt_rate_max: float = _LIMITS["tilt_rate_max"]
    omega_min: float = _LIMITS["omega_min"]
    omega_max: float = _LIMITS["omega_max"]
    omega_rate_max: float = _LIMITS["omega_rate_max"]

    def __post_init__(self) -> None:
        coerce_floats(self, "limits", list(asdict(self)))
        _core.validate_plant({"limits": self.to_dict()})

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass
class Plant:
    """Everything physical: vehicle, payload, limits and gravity g [m/s^2] (along -z)."""

    vehicle: Vehicle = field(default_factory=Vehicle)
    payload: Payload = field(default_factory=Payload)
    limits: Limits = field(default_factory=Limits)
    gravity: float = DEFAULTS["plant"]["gravity"]

    def __post_init__(self) -> None:
        self.gravity = as_float("gravity", self.gravity)
        _core.validate_plant(self.to_dict())

    def to_dict(self) -> dict[str, Any]:
        return {
            "vehicle": self.vehicle.to_dict(),
            "payload": self.payload.to_dict(),
            "limits": self.limits.to_dict(),
            "gravity": self.gravity,
        }

    @property
    def hover_speed(self) -> float:
        """Rotor speed at which n untilted rotors carry the total weight [rad/s]."""
        return float(_core.hover_speed(self.to_dict()))


@dataclass
class Settings:
    """Integration, control and logging settings.

    Attributes:
        dt: integration step [s].
        duration: simulated time [s].
        control_period: control sample period [s], a whole multiple of dt (zero-order hold).
        log_every: record every n-th step (and the last one).
        stop_on_slack: raise SlackCableError when the cable goes slack instead of flagging.
        max_position: |position| beyond which the run has diverged [m].
        max_body_rate: |body rate| beyond which the run has diverged [rad/s].
        swing_limit: largest |theta_y| before the swing singularity [rad].
    """

    dt: float = _SETTINGS["dt"]
    duration: float = _SETTINGS["duration"]
    control_period: float = _SETTINGS["control_period"]
    log_every: int = _SETTINGS["log_every"]
    stop_on_slack: bool = _SETTINGS["stop_on_slack"]
    max_position: float = _SETTINGS["max_position"]
    max_body_rate: float = _SETTINGS["max_body_rate"]
    swing_limit: float = _SETTINGS["swing_limit"]

    def __post_init__(self) -> None:
        coerce_floats(
            self,
            "settings",
            ("dt", "duration", "control_period", "max_position", "max_body_rate", "swing_limit"),
        )
        log_every = as_float("settings.log_every", self.log_every)
        if not log_every.is_integer() or not 1 <= log_every < 2**63:
            raise _type_error("settings.log_every", self.log_every, "an integer >= 1")
        self.log_every = int(log_every)
        self.stop_on_slack = bool(self.stop_on_slack)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass
class Initial:
    """Initial state. Actuators default to zero tilt with every rotor at the hover trim
    speed of the total mass, whatever the attitude (docs/spec.md §2).

    Attributes:
        position: vehicle position [m].
        velocity: vehicle velocity [m/s].
        euler: ZYX Euler angles (roll, pitch, yaw) [rad].
        body_rate: body angular rates [rad/s].
        swing: swing angles (theta_x, theta_y) [rad]: rotations of the cable about the
            world x and y axes from hanging straight down.
        swing_rate: swing rates [rad/s].
        actuators: (alpha_1..n, beta_1..n, omega_1..n) [rad, rad, rad/s], or None for trim.
    """

    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)
    euler: tuple[float, float, float] = (0.0, 0.0, 0.0)
    body_rate: tuple[float, float, float] = (0.0, 0.0, 0.0)
    swing: tuple[float, float] = (0.0, 0.0)
    swing_rate: tuple[float, float] = (0.0, 0.0)
    actuators: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        for name, count in (
            ("position", 3),
            ("velocity", 3),
            ("euler", 3),
            ("body_rate", 3),
            ("swing", 2),
            ("swing_rate", 2),
        ):
            values = as_floats(f"initial.{name}", getattr(self, name), count)
            if not all(math.isfinite(v) for v in values):
                raise _type_error(f"initial.{name}", values, f"{count} finite numbers")
            setattr(self, name, values)
        if self.actuators is not None:
            self.actuators = as_floats("initial.actuators", self.actuators, None)

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {k: list(v) for k, v in asdict(self).items() if v is not None}
        d["actuators"] = None if self.actuators is None else list(self.actuators)
        return d


def paper_initial() -> Initial:
    """The paper's initial condition (§3): at rest at the origin, attitude (0.3, 0.4, 0.5)
    rad, payload hanging."""
    return Initial(euler=(0.3, 0.4, 0.5))
