"""Parameter objects: the vehicle, payload, actuator limits, simulation settings and the
initial state. Their fields, defaults and allowed ranges are the core's schema
(:mod:`slung.schema`): each object checks its own fields at construction and raises
:class:`slung.ParameterError` naming the field by its path (``plant.vehicle.mass``), the
value given and the allowed range with units. Rules across objects (the control period
against the step, the initial actuators against the rotor count) are checked once per
run, by the core."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields
from typing import Any

from . import _core
from .errors import parameter_error
from .schema import check_fields, default

DEFAULTS: dict[str, Any] = _core.defaults()
NOMINAL_HOVER_SPEED: float = DEFAULTS["nominal_hover_speed"]
"""The paper's hover rotor speed, 29,700 rpm, in rad/s."""


def _own_fields(obj: Any) -> list[str]:
    return [f.name for f in fields(obj) if f.init]


def _tuple(key: str) -> Any:
    return tuple(default(key))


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
        drag: linear translational drag c_v [N s/m], on the velocity relative to the air.
        tilt: whether the rotors tilt (alpha, beta); False is the ordinary multirotor.
    """

    mass: float = default("plant.vehicle.mass")
    inertia: tuple[float, float, float] = _tuple("plant.vehicle.inertia")
    arm_length: float = default("plant.vehicle.arm_length")
    n_rotors: int = default("plant.vehicle.n_rotors")
    k_f: float = default("plant.vehicle.k_f")
    k_c: float = default("plant.vehicle.k_c")
    drag: float = default("plant.vehicle.drag")
    tilt: bool = default("plant.vehicle.tilt")

    def __post_init__(self) -> None:
        check_fields(self, "plant.vehicle", _own_fields(self))

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass
class Payload:
    """The slung payload: a point mass on a massless, inextensible cable hinged at the
    vehicle's centre of mass.

    Attributes:
        mass: payload mass m [kg].
        length: cable length l [m].
        damping: linear damping c_theta on both swing angles [N m s].
        drag_area: drag area C_d A [m^2] of the payload's quadratic drag
            ``-rho C_d A |v_L - w| (v_L - w) / 2`` (rho: ``Plant.air_density``, w the wind).
        cable: ``"rigid"`` (always taut; a negative tension only flags the run
            ``slack_cable``) or ``"slack"`` (the payload flies free while the cable would
            push, and re-tensions it through an inelastic impulse; docs/model.md §4).
    """

    mass: float = default("plant.payload.mass")
    length: float = default("plant.payload.length")
    damping: float = default("plant.payload.damping")
    drag_area: float = default("plant.payload.drag_area")
    cable: str = default("plant.payload.cable")

    def __post_init__(self) -> None:
        check_fields(self, "plant.payload", _own_fields(self))

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass
class Limits:
    """Actuator limits; the integrator clips to them and reports saturation.

    Attributes:
        tilt_max: largest |alpha|, |beta| [rad].
        tilt_rate_max: largest tilt rate [rad/s].
        omega_min: slowest rotor speed [rad/s] (default 0.2 x 29,700 rpm).
        omega_max: fastest rotor speed [rad/s] (default 1.6 x 29,700 rpm), > omega_min.
        omega_rate_max: largest rotor acceleration [rad/s^2].
    """

    tilt_max: float = default("plant.limits.tilt_max")
    tilt_rate_max: float = default("plant.limits.tilt_rate_max")
    omega_min: float = default("plant.limits.omega_min")
    omega_max: float = default("plant.limits.omega_max")
    omega_rate_max: float = default("plant.limits.omega_rate_max")

    def __post_init__(self) -> None:
        check_fields(self, "plant.limits", _own_fields(self))

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def _block(path: str, value: Any, cls: type) -> None:
    if not isinstance(value, cls):
        raise parameter_error(path, value, f"a slung.{cls.__name__}")


@dataclass
class Plant:
    """Everything physical: vehicle, payload, limits, gravity g [m/s^2] (along -z) and
    the air density rho [kg/m^3] of the payload's drag."""

    vehicle: Vehicle = field(default_factory=Vehicle)
    payload: Payload = field(default_factory=Payload)
    limits: Limits = field(default_factory=Limits)
    gravity: float = default("plant.gravity")
    air_density: float = default("plant.air_density")

    def __post_init__(self) -> None:
        _block("plant.vehicle", self.vehicle, Vehicle)
        _block("plant.payload", self.payload, Payload)
        _block("plant.limits", self.limits, Limits)
        check_fields(self, "plant", ["gravity", "air_density"])

    def to_dict(self) -> dict[str, Any]:
        return {
            "vehicle": self.vehicle.to_dict(),
            "payload": self.payload.to_dict(),
            "limits": self.limits.to_dict(),
            "gravity": self.gravity,
            "air_density": self.air_density,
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
        duration: simulated time [s], at least one step.
        control_period: control sample period [s], a whole multiple of dt and at most the
            duration (zero-order hold).
        log_every: record every n-th step (and the last one).
        stop_on_slack: raise SlackCableError when the cable goes slack instead of flagging.
        max_position: distance [m] on any axis from the box spanned by the initial position
            and the reference position (the initial position alone without a reference)
            beyond which the run has diverged.
        max_body_rate: |body rate| beyond which the run has diverged [rad/s].
        swing_limit: largest |theta_y| before the swing singularity [rad].
        max_log_bytes: largest log a run may keep in memory [bytes] (default 2 GiB).
        channels: names of the log fields to record (``time`` always is), e.g.
            ``("position", "swing")``; None records every field. A field left out costs
            no memory; an unknown name is refused when the run is built, with the
            names the run logs.
        lost_distance: distance from the reference [m] beyond which a run that gets no
            closer to it for ``lost_time`` [s] ends as ``"lost"`` (runs with a reference).
        lost_time: see ``lost_distance`` [s].
    """

    dt: float = default("settings.dt")
    duration: float = default("settings.duration")
    control_period: float = default("settings.control_period")
    log_every: int = default("settings.log_every")
    stop_on_slack: bool = default("settings.stop_on_slack")
    max_position: float = default("settings.max_position")
    max_body_rate: float = default("settings.max_body_rate")
    swing_limit: float = default("settings.swing_limit")
    max_log_bytes: int = default("settings.max_log_bytes")
    channels: tuple[str, ...] | None = default("settings.channels")
    lost_distance: float = default("settings.lost_distance")
    lost_time: float = default("settings.lost_time")

    def __post_init__(self) -> None:
        check_fields(self, "settings", _own_fields(self))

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
            world x and y axes from hanging straight down; |theta_y| < pi/2.
        swing_rate: swing rates [rad/s].
        actuators: (alpha_1..n, beta_1..n, omega_1..n) [rad, rad, rad/s], or None for trim.
    """

    position: tuple[float, float, float] = _tuple("initial.position")
    velocity: tuple[float, float, float] = _tuple("initial.velocity")
    euler: tuple[float, float, float] = _tuple("initial.euler")
    body_rate: tuple[float, float, float] = _tuple("initial.body_rate")
    swing: tuple[float, float] = _tuple("initial.swing")
    swing_rate: tuple[float, float] = _tuple("initial.swing_rate")
    actuators: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        check_fields(self, "initial", _own_fields(self))

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def paper_initial() -> Initial:
    """The paper's initial condition (§3): at rest at the origin, attitude (0.3, 0.4, 0.5)
    rad, payload hanging."""
    return Initial(euler=(0.3, 0.4, 0.5))
