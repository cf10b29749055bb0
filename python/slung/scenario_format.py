"""The scenario-file format: the keys a scenario file may hold besides the run
configuration (their kinds and allowed values), the reader that checks a file's contents
naming the file and the key, and the safe reading of the file itself.

:func:`scenario_fields` turns a file's parsed contents into the fields of a
:class:`slung.scenarios.Scenario`; the run-configuration tables (``[reference]``,
``[initial]``, ``[settings]``, ``[plant]``, ``[controller]``) are checked by the core in one
call (``_core.validate_config``), the rest here. :func:`slung.scenarios.load_scenario` is
the public entry point.
"""

from __future__ import annotations

import dataclasses
import math
import os
import stat
import sys
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from . import _core
from .control import Controller, Geometric, Pid
from .disturbances import DISTURBANCE_KINDS, DisturbanceSpec
from .errors import ParameterError, TheoryWarning
from .params import Initial, Limits, Payload, Plant, Settings, Vehicle
from .schedules import Waypoints
from .schema import FIELDS, show
from .sim import Reference
from .trajectory import Trajectory
from .wind import INTENSITIES, Wind

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python < 3.11 only
    import tomli as tomllib

__all__ = [
    "BASELINES",
    "CONTROLLER_NAMES",
    "DISTURBANCE_KEYS",
    "MAX_SCENARIO_BYTES",
    "PAPER_EULER",
    "MetricsSpec",
    "file_error",
    "read_toml",
    "scenario_fields",
]

CONTROLLER_NAMES: tuple[str, ...] = (
    "robust",
    "adaptive",
    "default",
    "paper",
    "paper_adaptive",
    "geometric",
    "pid",
)
"""The controllers a scenario file may list: the FT-MSSC presets (``Controller.preset``)
and the two baselines, ``"geometric"`` (:class:`slung.Geometric`) and ``"pid"``
(:class:`slung.Pid`), with their defaults."""
BASELINES: dict[str, type[Geometric] | type[Pid]] = {"geometric": Geometric, "pid": Pid}
PAPER_EULER = (0.3, 0.4, 0.5)


@dataclass
class MetricsSpec:
    """How a scenario's runs are measured.

    Attributes:
        settling_threshold: relative settling band of a moving axis (MATLAB's 2 %).
        position_band: absolute band [m] for an axis that does not move in a leg.
        swing_band_deg: absolute band [deg] for the swing angles' settling times (the
            paper's aim: swing suppressed to <= 1 deg).
        tracking_from: the tracking error of a curve is measured from this time on [s]
            (after the start-up transient).
    """

    settling_threshold: float = 0.02
    position_band: float = 0.02
    swing_band_deg: float = 1.0
    tracking_from: float = 0.0

    def to_dict(self) -> dict[str, float]:
        return {
            "settling_threshold": self.settling_threshold,
            "position_band": self.position_band,
            "swing_band_deg": self.swing_band_deg,
            "tracking_from": self.tracking_from,
        }


def file_error(
    parameter: str, value: Any, expected: str, message: str | None = None, source: str | None = None
) -> ParameterError:
    """A :class:`ParameterError` for ``parameter`` (a scenario-file key) given ``value``:
    ``message`` (default ``parameter = value``), what is ``expected``, and the file
    ``source`` first when known."""
    text = message or f"{parameter} = {show(value)}"
    text = f"{text}: expected {expected}"
    if source:
        text = f"{source}: {text}"
    err = ParameterError(text)
    err.parameter, err.value, err.expected, err.file = parameter, value, expected, source
    return err


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


@dataclass(frozen=True)
class _Field:
    """A scenario-level key: its kind, what it accepts, and an extra check."""

    kind: str  # number, int, str, choice, numbers, rows, choices
    expected: str
    check: Callable[[Any], bool] | None = None
    count: int | None = None  # for numbers / rows: items per vector
    choices: tuple[str, ...] = ()


def _nonneg(unit: str) -> _Field:
    return _Field("number", f"a number >= 0 [{unit}]", lambda v: math.isfinite(v) and v >= 0)


def _pos(unit: str) -> _Field:
    return _Field("number", f"a number > 0 [{unit}]", lambda v: math.isfinite(v) and v > 0)


def _choice(*choices: str) -> _Field:
    return _Field("choice", "one of " + ", ".join(repr(c) for c in choices), None, None, choices)


_TOP = {
    "name": _Field("str", "a string"),
    "description": _Field("str", "a string"),
    "seed": _Field("int", "an integer >= 0", lambda v: v >= 0),
    "amplitude": _nonneg("dimensionless scale on the disturbance"),
    "controllers": _Field(
        "choices",
        "a non-empty list of " + ", ".join(repr(c) for c in CONTROLLER_NAMES),
        None,
        None,
        CONTROLLER_NAMES,
    ),
}
_RUN_BLOCKS = ("reference", "initial", "settings", "plant", "controller")
_SECTIONS = (*_RUN_BLOCKS, "disturbance", "wind", "metrics")
_DISTURBANCE = {
    "kind": _choice(*DISTURBANCE_KINDS),
    "scale": _Field("numbers", "3 numbers >= 0 [m/s^2]", lambda v: all(x >= 0 for x in v), 3),
    "rate": _pos("1/s"),
    "duration": _Field("numbers", "[lo, hi] with 0 < lo <= hi [s]", lambda v: 0 < v[0] <= v[1], 2),
    "magnitude": _nonneg("m/s^2"),
    "start": _nonneg("s"),
    "end": _pos("s"),
    "times": _Field(
        "numbers",
        "a non-empty, strictly increasing list of times [s]",
        lambda v: len(v) > 0 and all(b > a for a, b in zip(v, v[1:])),
    ),
    "values": _Field("rows", "one row of 3 numbers (x, y, z) per time", None, 3),
    "quantity": _choice("acceleration", "force"),
}
DISTURBANCE_KEYS = {
    "none": ("kind",),
    "constant": ("kind", "scale"),
    "pulses": ("kind", "rate", "duration", "magnitude", "start", "end"),
    "table": ("kind", "times", "values", "quantity"),
}
_VELOCITY = _Field("numbers", "3 numbers (x, y, z) [m/s]", lambda v: all(map(math.isfinite, v)), 3)
_WIND = {
    "kind": _choice("constant", "gust", "dryden"),
    "mean": _VELOCITY,
    "amplitude": _VELOCITY,
    "start": _Field("number", "a finite time [s]", math.isfinite),
    "duration": _pos("s"),
    "sigma": _Field(
        "numbers", "3 numbers >= 0 (sigma_u, sigma_v, sigma_w) [m/s]", lambda v: min(v) >= 0, 3
    ),
    "intensity": _choice(*INTENSITIES),
    "length_scale": _Field("numbers", "3 numbers > 0 (L_u, L_v, L_w) [m]", lambda v: min(v) > 0, 3),
    "altitude": _Field("number", "a finite altitude [m]", math.isfinite),
    "airspeed": _pos("m/s"),
}
_WIND_KEYS = {
    "constant": ("kind", "mean"),
    "gust": ("kind", "amplitude", "start", "duration"),
    "dryden": ("kind", "mean", "sigma", "intensity", "length_scale", "altitude", "airspeed"),
}
_WIND_REQUIRED = {"constant": ("mean",), "gust": ("amplitude", "duration"), "dryden": ()}
_METRICS = {
    "settling_threshold": _Field("number", "a number in (0, 1)", lambda v: 0 < v < 1),
    "position_band": _pos("m"),
    "swing_band_deg": _pos("deg"),
    "tracking_from": _nonneg("s"),
}


class _Reader:
    """Checks one scenario file's scenario-level keys, naming file and key."""

    def __init__(self, source: str) -> None:
        self.source = source

    def error(
        self, key: str, value: Any, expected: str, message: str | None = None
    ) -> ParameterError:
        return file_error(key, value, expected, message, self.source)

    def table(self, data: Any, section: str) -> dict[str, Any]:
        if not isinstance(data, dict):
            raise self.error(section, data, "a table", f"[{section}] = {show(data)}")
        return data

    def section(
        self,
        data: dict[str, Any],
        section: str,
        schema: dict[str, _Field],
        subsections: Sequence[str] = (),
    ) -> dict[str, Any]:
        """Checked values of ``data`` (the table ``section``) with ``schema``."""
        data = self.table(data, section)
        out: dict[str, Any] = {}
        for key, value in data.items():
            qualified = f"{section}.{key}" if section else key
            if key in subsections:
                continue
            if key not in schema:
                allowed = ", ".join([*schema, *subsections])
                where = f"[{section}]" if section else "the top level"
                raise self.error(
                    qualified,
                    key,
                    f"one of the keys {allowed}",
                    f"unknown key {qualified!r} in {where}",
                )
            out[key] = self.value(qualified, value, schema[key])
        return out

    def value(self, key: str, value: Any, f: _Field) -> Any:
        bad = self.error(key, value, f.expected)
        if f.kind == "number":
            if not _is_number(value):
                raise bad
            value = float(value)
        elif f.kind == "int":
            if isinstance(value, bool) or not isinstance(value, int):
                raise bad
        elif f.kind == "str":
            if not isinstance(value, str):
                raise bad
        elif f.kind == "choice":
            if value not in f.choices:
                raise bad
        elif f.kind == "choices":
            if not isinstance(value, list) or not value or any(v not in f.choices for v in value):
                raise bad
            value = tuple(value)
        elif f.kind == "numbers":
            if not isinstance(value, list) or not all(_is_number(v) for v in value):
                raise bad
            if f.count is not None and len(value) != f.count:
                raise bad
            value = [float(v) for v in value]
        elif f.kind == "rows":
            if not isinstance(value, list) or not all(
                isinstance(r, list) and len(r) == f.count and all(_is_number(v) for v in r)
                for r in value
            ):
                raise bad
            value = [[float(v) for v in r] for r in value]
        if f.check is not None and not f.check(value):
            raise bad
        return value

    def build(self, key: str, make: Callable[[], Any]) -> Any:
        """Run a constructor, re-raising its ParameterError with the file's name."""
        try:
            return make()
        except ParameterError as exc:
            raise file_error(
                exc.parameter or key,
                exc.value,
                exc.expected or str(exc),
                None if exc.parameter else str(exc),
                self.source,
            ) from None


def _disturbance(r: _Reader, data: dict[str, Any]) -> DisturbanceSpec:
    dist_data = r.table(data.get("disturbance", {"kind": "none"}), "disturbance")
    dist = r.section(dist_data, "disturbance", _DISTURBANCE)
    kind = dist.get("kind", "none")
    allowed = DISTURBANCE_KEYS[kind]
    for key in dist:
        if key not in allowed:
            raise r.error(
                f"disturbance.{key}",
                dist[key],
                "one of the keys " + ", ".join(allowed),
                f"key disturbance.{key} does not apply to kind = {kind!r}",
            )
    if kind == "table":
        for key in ("times", "values"):
            if key not in dist:
                raise r.error(
                    f"disturbance.{key}",
                    None,
                    _DISTURBANCE[key].expected,
                    f"missing key disturbance.{key} (kind = 'table')",
                )
        if len(dist["values"]) != len(dist["times"]):
            raise r.error(
                "disturbance.values",
                dist["values"],
                f"{len(dist['times'])} rows (one per disturbance time)",
            )
    if "start" in dist and "end" in dist and dist["end"] <= dist["start"]:
        raise r.error(
            "disturbance.end", dist["end"], f"a time > disturbance.start = {dist['start']} [s]"
        )
    return r.build("disturbance", lambda: DisturbanceSpec(**dist))  # type: ignore[no-any-return]


def _wind(r: _Reader, data: dict[str, Any]) -> Wind | None:
    """The ``[wind]`` table: a wind model (its seed is the scenario's), or None."""
    if "wind" not in data:
        return None
    wind = r.section(r.table(data["wind"], "wind"), "wind", _WIND)
    if "kind" not in wind:
        raise r.error("wind.kind", None, _WIND["kind"].expected, "missing key wind.kind")
    kind = wind.pop("kind")
    for key in wind:
        if key not in _WIND_KEYS[kind]:
            raise r.error(
                f"wind.{key}",
                wind[key],
                "one of the keys " + ", ".join(_WIND_KEYS[kind]),
                f"key wind.{key} does not apply to kind = {kind!r}",
            )
    for key in _WIND_REQUIRED[kind]:
        if key not in wind:
            raise r.error(
                f"wind.{key}", None, _WIND[key].expected, f"missing key wind.{key} ({kind!r})"
            )
    if kind == "constant":
        return r.build("wind", lambda: Wind.constant(wind["mean"]))  # type: ignore[no-any-return]
    if kind == "gust":
        return r.build("wind", lambda: Wind.gust(**{"start": 0.0, **wind}))  # type: ignore[no-any-return]
    return r.build("wind", lambda: Wind.dryden(**wind))  # type: ignore[no-any-return]


def _controller_config(name: str, overrides: dict[str, Any], adaptive: dict[str, Any]) -> Any:
    """The ``controller`` block of controller ``name`` with the file's overrides (those of
    its fields it has)."""
    if name in BASELINES:
        d = BASELINES[name]().to_dict()
        d.update({k: v for k, v in overrides.items() if k in d})
        return {"kind": BASELINES[name].KIND, **d}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TheoryWarning)
        d = Controller.preset(name).to_dict()
    d.update({k: v for k, v in overrides.items() if k not in _BASELINE_ONLY})
    if d["adaptive"] is not None:
        d["adaptive"] = {**d["adaptive"], **adaptive}
    return {"kind": "mssc", **d}


_BASELINE_ONLY = frozenset(
    {f.name for cls in BASELINES.values() for f in dataclasses.fields(cls)}
    - {f.name for f in dataclasses.fields(Controller)}
)
"""Keys of ``[controller]`` that only the baselines have."""


def _run_blocks(r: _Reader, data: dict[str, Any], controllers: Sequence[str]) -> dict[str, Any]:
    """The run-configuration blocks of the file, checked by the core for each controller
    (and once with every override applied to the FT-MSSC, and to each baseline the file
    overrides a field of); returns them with the core's defaults filled in, plus the
    file's controller overrides."""
    blocks = {key: r.table(data.get(key, {}), key) for key in _RUN_BLOCKS}
    if "reference" not in data:
        raise r.error(
            "reference",
            None,
            "a [reference] table (waypoints: times and positions; or a kind of trajectory)",
            "missing table [reference]",
        )
    reference = {"kind": "waypoints", **blocks["reference"]}
    kind = reference["kind"]
    required = {"waypoints": ("times", "positions"), "min_jerk": ("times", "positions")}
    required["min_snap"] = required["min_jerk"]
    for key in required.get(kind, ()) if isinstance(kind, str) else ():
        if key not in reference:
            raise r.error(
                f"reference.{key}",
                None,
                f"reference.{key}: {FIELDS[f'reference.{key}@{kind}']['expected']}",
                f"missing key reference.{key}",
            )
    initial = {"euler": list(PAPER_EULER), **blocks["initial"]}
    settings = {"duration": 20.0, **blocks["settings"]}
    overrides = dict(blocks["controller"])
    adaptive = r.table(overrides.pop("adaptive", {}), "controller.adaptive")
    base = {
        "plant": blocks["plant"],
        "settings": settings,
        "initial": initial,
        "reference": reference,
    }
    # Keys no FT-MSSC has go to the baselines that have them; any other key is checked as
    # an FT-MSSC field (an unknown key is refused there, naming the allowed ones).
    every_override = [
        {
            "kind": "mssc",
            **{k: v for k, v in overrides.items() if k not in _BASELINE_ONLY},
            "adaptive": adaptive,
        }
    ]
    for cls in BASELINES.values():
        own = {f.name for f in dataclasses.fields(cls)}
        if own & _BASELINE_ONLY & set(overrides):
            every_override.append(
                {"kind": cls.KIND, **{k: v for k, v in overrides.items() if k in own}}
            )
    checked: dict[str, Any] = {}
    for controller in (
        *every_override,
        *(_controller_config(c, overrides, adaptive) for c in controllers),
    ):
        checked = _core.validate_config({**base, "controller": controller}, r.source)["config"]
    return {**checked, "controller_overrides": overrides, "adaptive_overrides": adaptive}


def _plant(config: dict[str, Any]) -> Plant:
    return Plant(
        vehicle=Vehicle(**config["vehicle"]),
        payload=Payload(**config["payload"]),
        limits=Limits(**config["limits"]),
        gravity=config["gravity"],
    )


def scenario_fields(data: dict[str, Any], source: str = "<scenario>") -> dict[str, Any]:
    """The fields of a :class:`slung.scenarios.Scenario` from the parsed contents of a
    scenario file (``source`` names it in errors), every value checked. Missing keys take
    the presets' values (paper initial state, 20 s)."""
    r = _Reader(source)
    top = r.section(r.table(data, "the top level"), "", _TOP, _SECTIONS)
    controllers = top.get("controllers", ("robust", "adaptive"))
    disturbance = _disturbance(r, data)
    wind = _wind(r, data)
    metrics = MetricsSpec(**r.section(data.get("metrics", {}), "metrics", _METRICS))
    run = _run_blocks(r, data, controllers)
    reference: Reference
    if run["reference"]["kind"] == "waypoints":
        waypoints = {k: v for k, v in run["reference"].items() if k != "kind"}
        # Level attitudes by default, one per waypoint (docs/spec.md §6).
        waypoints["attitudes"] = waypoints["attitudes"] or [[0.0, 0.0, 0.0]] * len(
            waypoints["times"]
        )
        reference = Waypoints(**waypoints)
    else:
        reference = r.build("reference", lambda: Trajectory.from_dict(run["reference"]))
    overrides = dict(run["controller_overrides"])
    for key in ("q", "k", "nu", "attitude_k"):
        if key in overrides:
            overrides[key] = tuple(overrides[key])
    adaptive = dict(run["adaptive_overrides"])
    if "rate" in adaptive:
        adaptive["rate"] = tuple(adaptive["rate"])
    return dict(
        name=top.get("name", Path(source).stem),
        description=top.get("description", ""),
        reference=reference,
        initial=Initial(**run["initial"]),
        settings=Settings(**run["settings"]),
        disturbance=disturbance,
        amplitude=top.get("amplitude", 1.0),
        seed=top.get("seed", 0 if disturbance.random or (wind and wind.random) else None),
        controllers=controllers,
        plant=_plant(run["plant"]),
        controller_overrides=overrides,
        adaptive_overrides=adaptive,
        metrics=metrics,
        wind=wind,
    )


def read_toml(path: str | Path) -> tuple[dict[str, Any], str]:
    """The parsed contents of the scenario file ``path`` and the name errors give it. The
    file must be a regular file of at most :data:`MAX_SCENARIO_BYTES` of UTF-8 TOML."""
    path = Path(path)
    source = str(path)

    def refuse(expected: str, message: str) -> ParameterError:
        return file_error("path", source, expected, message, source)

    text = _read_text(path, refuse)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise refuse("valid TOML", f"not valid TOML ({exc})") from None
    except RecursionError:
        raise refuse("valid TOML", "not valid TOML (nested too deeply)") from None
    return data, source


MAX_SCENARIO_BYTES = 8 << 20
"""The largest scenario file read (8 MiB); a larger one is refused before parsing."""


def _read_text(path: Path, refuse: Callable[[str, str], ParameterError]) -> str:
    """The UTF-8 text of a regular file of at most :data:`MAX_SCENARIO_BYTES`. A FIFO or a
    device (which could block or never end) is refused without reading from it."""
    expected = "a readable TOML scenario file"
    try:
        # O_NONBLOCK: opening a FIFO must not wait for a writer.
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as exc:
        raise refuse(expected, f"cannot read scenario file ({exc.strerror})") from None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise refuse(expected, "not a regular file (a directory, a FIFO or a device)")
        chunks, size = [], 0
        while size <= MAX_SCENARIO_BYTES:
            chunk = os.read(fd, 1 << 20)
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
    except OSError as exc:
        raise refuse(expected, f"cannot read scenario file ({exc.strerror})") from None
    finally:
        os.close(fd)
    data = b"".join(chunks)
    if len(data) > MAX_SCENARIO_BYTES:
        raise refuse(
            f"a file of at most {MAX_SCENARIO_BYTES} bytes",
            f"larger than {MAX_SCENARIO_BYTES >> 20} MiB",
        )
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise refuse("UTF-8 text", f"not UTF-8 text (byte {exc.start}: {exc.reason})") from None
