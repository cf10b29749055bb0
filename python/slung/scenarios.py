"""Scenarios (docs/spec.md §6): the shipped scenario files, the paper's four among them.

The shipped scenarios are the TOML files in ``slung/scenario_files/`` (:func:`scenario_dir`),
one per name (:func:`shipped`); ``preset(name)`` reads one into a :class:`Scenario` with
:func:`load_scenario`, and :func:`scenario_file` gives its path. The paper's four are
:data:`PAPER`: ``"step"``, ``"square"``, ``"constant_disturbance"`` and
``"intermittent_disturbance"``. A user copies a file, edits it and runs it with
``slung run FILE.toml`` (or a shipped one with ``slung run NAME``). A scenario file's errors
(unknown key, wrong type, value out of range) raise :class:`slung.ParameterError` naming the
file, the key and the allowed values.
The file format itself (the keys besides the run configuration, the checks, the safe
reading) is :mod:`slung.scenario_format`.

Common to all four (paper §3): start at rest at the origin with attitude (0.3, 0.4, 0.5)
rad, payload hanging at rest, actuators at trim, level attitude reference, 20 s.

The square: the paper writes the path (0,0,0) -> (1,0,0) -> (1,1,0) -> (1,0,0) -> (0,0,0);
the fourth point is a typo for a unit square traced anticlockwise, so we use (0,1,0).
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from .control import FEEDBACK, Controller, Feedback
from .disturbances import DisturbanceSpec, Generated
from .errors import ParameterError, SlackCableWarning, TheoryWarning
from .params import Initial, Plant, Settings
from .result import Result
from .scenario_format import (
    BASELINES,
    CONTROLLER_NAMES,
    DISTURBANCE_KEYS,
    MAX_SCENARIO_BYTES,
    PAPER_EULER,
    MetricsSpec,
    file_error,
    read_toml,
    scenario_fields,
)
from .sim import Reference, simulate
from .trajectory import Trajectory
from .wind import Wind

__all__ = [
    "CONTROLLER_NAMES",
    "MAX_SCENARIO_BYTES",
    "PAPER",
    "Leg",
    "MetricsSpec",
    "Scenario",
    "load_scenario",
    "preset",
    "presets",
    "resolve",
    "scenario_dir",
    "scenario_file",
    "scenario_from_dict",
    "shipped",
]

PAPER: tuple[str, ...] = ("step", "square", "constant_disturbance", "intermittent_disturbance")
"""The paper's four simulations, in the paper's order (Sim 1..4): the shipped scenarios
that ``slung reproduce`` runs and renders against the paper's tables."""


@dataclass(frozen=True)
class Leg:
    """One segment of the reference: from ``start`` to ``end`` [s] the target is
    ``target`` [m], coming from ``origin`` [m] (the previous target, or the initial
    position). Step metrics of a leg are measured on its own time axis (t - start)."""

    start: float
    end: float
    origin: tuple[float, float, float]
    target: tuple[float, float, float]


def legs_from_reference(reference: Reference, initial: Initial, duration: float) -> tuple[Leg, ...]:
    """One leg per waypoint: waypoint i holds from its time to the next one's (or the end).
    A smooth trajectory is one leg over the whole run, from the initial position to where
    the reference is at the end (its last point, once it has ended)."""
    origin = tuple(initial.position)
    if isinstance(reference, Trajectory):
        target = reference.final_position(duration)
        return (Leg(0.0, duration, origin, target),)  # type: ignore[arg-type]
    legs = []
    for i, (t0, target) in enumerate(zip(reference.times, reference.positions)):
        t1 = reference.times[i + 1] if i + 1 < len(reference.times) else duration
        start = 0.0 if i == 0 else t0
        legs.append(Leg(start, t1, origin, tuple(target)))  # type: ignore[arg-type]
        origin = tuple(target)
    return tuple(legs)


@dataclass
class Scenario:
    """A simulation of the paper (or a user's variation of one).

    Attributes:
        name: short name (a preset's name, or the file's).
        description: one line on what it is.
        reference: the waypoints, or a smooth :class:`slung.Trajectory`.
        initial: the initial state.
        settings: integration and logging settings (``duration`` is the run length).
        disturbance: what disturbance to apply (generated per seed).
        wind: the wind (None: still air); a turbulent one draws its turbulence from the
            run's seed.
        legs: segments of the reference for metrics (default: one per waypoint).
        amplitude: scale on the disturbance (1 = the paper's).
        seed: the seed of the reference run (random disturbances only).
        controllers: controllers to run (:data:`CONTROLLER_NAMES`).
        plant: the vehicle, payload and limits.
        controller_overrides: controller settings changed from the presets; each
            controller takes those of its fields it has.
        adaptive_overrides: adaptive-law settings changed from the presets' (adaptive
            controllers only).
        metrics: measurement bands.
    """

    name: str
    description: str
    reference: Reference
    initial: Initial = field(default_factory=lambda: Initial(euler=PAPER_EULER))
    settings: Settings = field(default_factory=lambda: Settings(duration=20.0))
    disturbance: DisturbanceSpec = field(default_factory=DisturbanceSpec)
    legs: tuple[Leg, ...] = ()
    amplitude: float = 1.0
    seed: int | None = 0
    controllers: tuple[str, ...] = ("robust", "adaptive")
    plant: Plant = field(default_factory=Plant)
    controller_overrides: dict[str, Any] = field(default_factory=dict)
    adaptive_overrides: dict[str, Any] = field(default_factory=dict)
    metrics: MetricsSpec = field(default_factory=MetricsSpec)
    wind: Wind | None = None

    def __post_init__(self) -> None:
        self.controllers = tuple(self.controllers)
        if not self.legs:
            self.legs = legs_from_reference(self.reference, self.initial, self.settings.duration)

    @property
    def curve(self) -> bool:
        """Whether the reference is still moving when the run ends (a circle, a
        figure-eight): such a run is measured by its tracking error, not by an arrival
        and a delivery (a move that comes to rest, such as ``step_shaped``'s, is a step)."""
        if not isinstance(self.reference, Trajectory):
            return False
        end = self.reference.sample([self.settings.duration])["velocity"][0]
        return bool(np.linalg.norm(end) > 1e-9)

    @property
    def random(self) -> bool:
        """Whether the scenario's disturbance or wind depends on the seed."""
        return self.disturbance.random or (self.wind is not None and self.wind.random)

    @property
    def last_waypoint_time(self) -> float:
        return self.legs[-1].start

    def with_(self, **changes: Any) -> Scenario:
        """A copy with some fields changed (legs recomputed unless given)."""
        if "legs" not in changes and ({"reference", "initial", "settings"} & set(changes)):
            changes["legs"] = ()
        return replace(self, **changes)

    def generate_disturbance(
        self, seed: int | None = None, amplitude: float | None = None
    ) -> Generated:
        """The disturbance and wind of the run with ``seed`` (default: the scenario's
        seed)."""
        seed = self.seed if seed is None else seed
        generated = self.disturbance.generate(
            seed,
            mass=self.plant.vehicle.mass,
            horizon=self.settings.duration,
            amplitude=self.amplitude if amplitude is None else amplitude,
        )
        if self.wind is None:
            return generated
        if self.wind.random and seed is None:
            raise file_error("seed", seed, "an integer >= 0 (the wind is turbulent)")
        wind = self.wind.with_seed(seed) if seed is not None else self.wind
        return replace(generated, wind=wind, draws={**generated.draws, "wind": wind.draws()})

    def controller(self, name: str | Feedback) -> Feedback:
        """The controller ``name`` (one of :data:`CONTROLLER_NAMES`) with this scenario's
        overrides applied (those of its fields it has); a controller object is returned
        as it is."""
        if isinstance(name, FEEDBACK):
            return name  # type: ignore[return-value]
        if name not in CONTROLLER_NAMES:
            raise file_error(
                "controllers", name, ", ".join(CONTROLLER_NAMES), f"controller {name!r}"
            )
        if name in BASELINES:
            cls = BASELINES[name]
            own = {f.name for f in dataclasses.fields(cls)}
            return cls(**{k: v for k, v in self.controller_overrides.items() if k in own})
        with warnings.catch_warnings():
            if name.startswith("paper"):
                warnings.simplefilter("ignore", TheoryWarning)
            ctrl = Controller.preset(name)
            own = {f.name for f in dataclasses.fields(Controller) if f.init}
            overrides = {k: v for k, v in self.controller_overrides.items() if k in own}
            if overrides:
                ctrl = ctrl.with_(**overrides)
            if ctrl.adaptive is not None and self.adaptive_overrides:
                ctrl = ctrl.with_(adaptive=replace(ctrl.adaptive, **self.adaptive_overrides))
        return ctrl

    def run(
        self,
        controller: str | Feedback = "robust",
        *,
        seed: int | None = None,
        settings: Settings | None = None,
        amplitude: float | None = None,
        progress: bool | Callable[[int, int], Any] = False,
        quiet: bool = True,
    ) -> tuple[Result, Generated]:
        """Simulate the scenario once; a failed run is returned, not raised (its
        ``status`` says ``"diverged"`` or ``"slack_cable"``). Returns the result and the
        generated disturbance (with its draws). ``quiet`` silences the slack-cable warning
        (the status reports it); it changes the process's warning filters for the call, so
        threads should pass False and filter once themselves (as ``run_many`` does)."""
        generated = self.generate_disturbance(seed, amplitude)
        ctrl = self.controller(controller)
        if not quiet:
            return self._simulate(ctrl, generated, settings, progress), generated
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SlackCableWarning)
            return self._simulate(ctrl, generated, settings, progress), generated

    def run_kwargs(
        self, ctrl: Feedback, generated: Generated, settings: Settings | None
    ) -> dict[str, Any]:
        """The keyword arguments of :func:`slung.simulate` for one run of this scenario."""
        return {
            "plant": self.plant,
            "control": ctrl,
            "reference": self.reference,
            "initial": self.initial,
            "settings": settings or self.settings,
            "disturbance": generated.disturbance,
            "wind": generated.wind,
        }

    def _simulate(
        self,
        ctrl: Feedback,
        generated: Generated,
        settings: Settings | None,
        progress: bool | Callable[[int, int], Any] = False,
    ) -> Result:
        return simulate(
            **self.run_kwargs(ctrl, generated, settings),
            progress=progress,
            raise_on_failure=False,
        )

    def file_data(self) -> dict[str, Any]:
        """The scenario as the parsed contents of a scenario file, which
        :func:`scenario_from_dict` reads back into an equal Scenario (its legs are
        recomputed from the reference). Sweeps change a copy of it by path."""
        dist = self.disturbance
        disturbance: dict[str, Any] = {"kind": dist.kind}
        for key in DISTURBANCE_KEYS[dist.kind][1:]:
            value = getattr(dist, key)
            if value is not None:
                disturbance[key] = value
        controller: dict[str, Any] = dict(self.controller_overrides)
        if self.adaptive_overrides:
            controller["adaptive"] = dict(self.adaptive_overrides)
        data: dict[str, Any] = {
            "name": self.name,
            "description": self.description,
            "amplitude": self.amplitude,
            "controllers": list(self.controllers),
            "reference": self.reference.to_dict(),
            "initial": self.initial.to_dict(),
            "settings": self.settings.to_dict(),
            "plant": self.plant.to_dict(),
            "controller": controller,
            "disturbance": disturbance,
            "metrics": self.metrics.to_dict(),
        }
        if self.wind is not None:
            data["wind"] = self.wind.to_dict()
        if self.seed is not None:
            data["seed"] = self.seed
        return _as_toml_data(data)  # type: ignore[no-any-return]

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready description (what a scenario file holds)."""
        return {
            "name": self.name,
            "description": self.description,
            "seed": self.seed,
            "amplitude": self.amplitude,
            "controllers": list(self.controllers),
            "plant": self.plant.to_dict(),
            "reference": self.reference.to_dict(),
            "initial": self.initial.to_dict(),
            "settings": self.settings.to_dict(),
            "disturbance": self.disturbance.to_dict(),
            "wind": None if self.wind is None else self.wind.to_dict(),
            "metrics": self.metrics.to_dict(),
            "legs": [
                {"start": g.start, "end": g.end, "origin": list(g.origin), "target": list(g.target)}
                for g in self.legs
            ],
            "controller_overrides": dict(self.controller_overrides),
            "adaptive_overrides": dict(self.adaptive_overrides),
        }


def _as_toml_data(value: Any) -> Any:
    """``value`` with tuples as lists, as a TOML file's contents are parsed."""
    if isinstance(value, dict):
        return {k: _as_toml_data(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_as_toml_data(v) for v in value]
    return value


# --------------------------------------------------------------------------- presets


def scenario_dir() -> Path:
    """The folder of the shipped scenario files (``slung/scenario_files/``): every
    ``NAME.toml`` in it is the preset ``NAME``."""
    return Path(__file__).with_name("scenario_files")


def shipped() -> tuple[str, ...]:
    """The names of the shipped scenarios: every ``*.toml`` file in :func:`scenario_dir`,
    the paper's four first (in :data:`PAPER`'s order), then the others by name."""
    names = {p.stem for p in scenario_dir().glob("*.toml") if p.is_file()}
    return (*(n for n in PAPER if n in names), *sorted(names - set(PAPER)))


def scenario_file(name: str) -> Path:
    """The path of the shipped scenario file ``name`` (one of :func:`shipped`)."""
    names = shipped()
    if name not in names:
        raise file_error("scenario", name, ", ".join(names), f"scenario {name!r}")
    return scenario_dir() / f"{name}.toml"


def preset(name: str) -> Scenario:
    """The shipped scenario ``name`` (one of :func:`shipped`; the paper's are
    :data:`PAPER`), read from its file with :func:`load_scenario` (a fresh object each
    call)."""
    return load_scenario(scenario_file(name))


def presets() -> dict[str, Scenario]:
    """Every shipped scenario, by name, in the order of :func:`shipped`."""
    return {name: preset(name) for name in shipped()}


def resolve(name_or_path: str | Path) -> Scenario:
    """The scenario in the file ``name_or_path``, or the shipped scenario of that name."""
    if Path(name_or_path).is_file():
        return load_scenario(name_or_path)
    name = str(name_or_path)
    names = shipped()
    if name in names:
        return preset(name)
    looks_like_path = name.endswith(".toml") or any(c in name for c in "/\\")
    if looks_like_path:
        return load_scenario(name)  # raises: cannot read, naming the file
    err = ParameterError(
        f"{name!r} is neither a scenario file nor a shipped scenario: expected a "
        f"path to a TOML file or one of {', '.join(names)}"
    )
    err.parameter, err.value, err.expected = "scenario", name, ", ".join(names)
    raise err


# --------------------------------------------------------------------------- scenario files
#
# A scenario file holds scenario-level keys (name, seed, controllers, the disturbance
# generator, metrics), checked here, and the blocks of a run configuration (reference,
# initial, settings, plant, controller), which the core checks, once, with its schema.


def scenario_from_dict(data: dict[str, Any], source: str = "<scenario>") -> Scenario:
    """A :class:`Scenario` from the parsed contents of a scenario file (``source`` names
    it in errors). Missing keys take the presets' values (paper initial state, 20 s)."""
    return Scenario(**scenario_fields(data, source))


def load_scenario(path: str | Path) -> Scenario:
    """Read a scenario file (TOML). Errors name the file, the key and the allowed values.

    The file's tables: top-level ``name``, ``description``, ``seed``, ``amplitude``,
    ``controllers``; ``[reference]`` (``kind`` = ``"waypoints"``, the default, with
    ``times``, ``positions`` and optional ``attitudes``; or a smooth trajectory:
    ``"min_jerk"``, ``"min_snap"`` (``times``, ``positions``, optional ``yaws``),
    ``"circle"``, ``"figure_eight"`` (``center``, ``radius``, ``period``, ``yaw``,
    ``ramp``, ``phase``, ``start_time``) or ``"profile"`` (``start``, ``target``,
    ``v_max``, ``a_max``, ``j_max``, ``start_time``, ``yaw``), the polynomial ones and the
    profile with an optional ``[reference.shaper]``), ``[initial]``, ``[settings]``,
    ``[disturbance]`` (``kind`` = none, constant, pulses or table, and that kind's keys),
    ``[wind]`` (``kind`` = constant (``mean``), gust (``amplitude``, ``start``,
    ``duration``) or dryden (``mean``, ``sigma`` or ``intensity``, ``length_scale``,
    ``altitude``, ``airspeed``), seeded by the scenario's ``seed``; see
    :class:`slung.Wind`), ``[metrics]``, ``[plant]``
    (``gravity``; ``[plant.vehicle]``, ``[plant.payload]``, ``[plant.limits]``) and
    ``[controller]`` (overrides of the presets; ``[controller.adaptive]``). Every key of
    ``[reference]``, ``[initial]``, ``[settings]``, ``[plant]`` and ``[controller]`` is a
    field of the run configuration: :data:`slung.schema.FIELDS` lists them with their
    units and ranges. See the shipped files (``slung/scenario_files/*.toml``) for
    examples.
    """
    return scenario_from_dict(*read_toml(path))
