"""One schema: the parameter classes, scenario files and raw configurations are checked by
the same rules (the core's), with the same messages, in the namespace of the scenario
files; natural mistakes in the Python API are named errors."""

from __future__ import annotations

import dataclasses
import math
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import slung
from slung import _core
from slung.scenarios import load_scenario
from slung.schema import FIELDS, check, json_schema, show

DEFAULTS = _core.defaults()

CLASSES = [
    (slung.Vehicle, DEFAULTS["plant"]["vehicle"]),
    (slung.Payload, DEFAULTS["plant"]["payload"]),
    (slung.Limits, DEFAULTS["plant"]["limits"]),
    (slung.Settings, DEFAULTS["settings"]),
    (slung.Initial, DEFAULTS["initial"]),
    (slung.Adaptive, DEFAULTS["adaptive"]),
    (slung.Controller, DEFAULTS["controller"]),
    (slung.Geometric, DEFAULTS["geometric"]),
    (slung.Pid, DEFAULTS["pid"]),
]


@pytest.mark.parametrize("cls, core", CLASSES, ids=[c.__name__ for c, _ in CLASSES])
def test_each_parameter_class_has_the_cores_fields_and_defaults(cls, core):
    fields = {f.name for f in dataclasses.fields(cls) if f.init}
    assert fields == set(core)
    made = cls().to_dict()
    for key, value in core.items():
        expected = tuple(value) if isinstance(value, list) else value
        got = made[key]
        got = tuple(got) if isinstance(got, list) else got
        assert got == expected, key


def test_plant_has_the_cores_blocks():
    assert {f.name for f in dataclasses.fields(slung.Plant)} == set(DEFAULTS["plant"])


def _kind(cls: type) -> str:
    """The controller kind of a controller class."""
    return getattr(cls, "KIND", "mssc")


def _run_config(block: str, key: str, value: Any, kind: str = "mssc") -> dict[str, Any]:
    """A minimal raw run configuration with ``block.key = value`` (``kind``: the
    controller's, for the controller block)."""
    config: dict[str, Any] = {"settings": {"duration": 0.002}}
    node = config
    for part in block.split("."):
        node = node.setdefault(part, {})
    node[key] = value
    if block == "controller":
        node["kind"] = kind
        config["reference"] = {"kind": "waypoints", "times": [0.0], "positions": [[0, 0, 0]]}
    return config


def _toml(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value + '"'
    if isinstance(value, float) and math.isinf(value):
        return "inf" if value > 0 else "-inf"
    if isinstance(value, float) and math.isnan(value):
        return "nan"
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return repr(value)


# (class, block, key, value): values at and around each rule's edges, plus wrong types.
EDGES: list[tuple[type, str, str, Any]] = [
    *[
        (slung.Vehicle, "plant.vehicle", "mass", v)
        for v in (0.0, -0.0, 5e-324, 1.0, -1.0, math.inf, math.nan, "5", True, 2, [1.0])
    ],
    *[(slung.Vehicle, "plant.vehicle", "n_rotors", v) for v in (1, 2, 64, 65, 4.0, "6", True)],
    *[(slung.Vehicle, "plant.vehicle", "tilt", v) for v in (True, "false", 0, 1.0)],
    *[(slung.Vehicle, "plant.vehicle", "k_c", v) for v in (0.0, -1e-12, 1e300)],
    *[
        (slung.Vehicle, "plant.vehicle", "inertia", v)
        for v in ([1.0, 1.0, 1.0], [1.0, 0.0, 1.0], [1.0, 1.0], [1.0, "a", 1.0], 1.0)
    ],
    *[(slung.Payload, "plant.payload", "damping", v) for v in (0.0, -0.1, math.nan)],
    *[(slung.Payload, "plant.payload", "drag_area", v) for v in (0.0, 0.05, -0.01, math.inf, "0")],
    *[(slung.Payload, "plant.payload", "cable", v) for v in ("rigid", "slack", "loose", 1, None)],
    *[(slung.Plant, "plant", "air_density", v) for v in (0.0, 1.225, -1.0, math.nan)],
    *[(slung.Limits, "plant.limits", "omega_min", v) for v in (0.0, 1.0, -1.0)],
    *[(slung.Limits, "plant.limits", "tilt_max", v) for v in (0.0, 1.5707963267948966, 1.5, 1.6)],
    *[(slung.Settings, "settings", "duration", v) for v in (0.0, 0.002, -1.0, math.inf)],
    *[(slung.Settings, "settings", "log_every", v) for v in (0, 1, 2.0, -3, "1")],
    *[(slung.Settings, "settings", "stop_on_slack", v) for v in (False, "false", None)],
    *[(slung.Settings, "settings", "swing_limit", v) for v in (0.0, 1.0, 1.5707963267948966)],
    *[
        (slung.Settings, "settings", "channels", v)
        for v in (None, [], ["position", "swing"], "position", [1.0], ["swing", 2], 3)
    ],
    *[
        (slung.Initial, "initial", "position", v)
        for v in ([0.0, 0.0, 0.0], [0.0, 0.0], [0.0, math.nan, 0.0], "abc")
    ],
    *[(slung.Controller, "controller", "gamma", v) for v in (0.0, -0.5, "x", 0.9)],
    *[(slung.Controller, "controller", "boundary_layer", v) for v in (0.0, -0.01, 0.05)],
    *[
        (slung.Controller, "controller", "mass_model", v)
        for v in ("total", "mass", 1, "cable_aware")
    ],
    *[(slung.Controller, "controller", "nu", v) for v in ([0.0, 0.0, 0.0], [0.1, -0.1, 0.1])],
    *[(slung.Controller, "controller", "swing_washout", v) for v in (0.0, -1.0, 2.0, "2")],
    *[
        (slung.Controller, "controller", "structure", v)
        for v in ("cascaded", "six_channel", "auto", "hybrid", 2)
    ],
    *[
        (slung.Controller, "controller", "attitude_k", v)
        for v in ([1.0, 2.0, 3.0], [1.0, 0.0, 1.0])
    ],
    *[(slung.Geometric, "controller", "k_x", v) for v in (16.0, 0.0, -1.0, "x")],
    *[(slung.Geometric, "controller", "servo_gain", v) for v in (100.0, 0.0, math.inf)],
    *[(slung.Pid, "controller", "k_i", v) for v in (0.0, -0.5, 1.0)],
    *[(slung.Pid, "controller", "integral_limit", v) for v in (0.0, -1.0, 0.5)],
]


def _outcome(call) -> str | None:
    """The ParameterError message of ``call()`` (None when it is accepted)."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            call()
    except slung.ParameterError as err:
        return str(err)
    return None


@pytest.mark.parametrize(
    "cls, block, key, value", EDGES, ids=[f"{b}.{k}={v!r}" for _, b, k, v in EDGES]
)
def test_python_classes_scenario_files_and_the_core_agree(cls, block, key, value, tmp_path):
    kind = _kind(cls)
    core = _outcome(lambda: _core.validate_config(_run_config(block, key, value, kind)))
    python = _outcome(lambda: cls(**{key: value}))
    assert core == python
    if core is not None:
        assert core.startswith(f"{block}.{key}")
    # A scenario file holding the value: the same verdict and message, the file named.
    if value is not None:
        settings = "" if block == "settings" else "[settings]\nduration = 0.002\n"
        listed = f'controllers = ["{kind}"]\n' if kind != "mssc" else ""
        file = tmp_path / "edge.toml"
        file.write_text(
            f"{listed}[reference]\ntimes = [0.0]\npositions = [[0.0, 0.0, 0.0]]\n"
            f"{settings}[{block}]\n{key} = {_toml(value)}\n"
        )
        from_file = _outcome(lambda: load_scenario(file))
        assert from_file == (None if core is None else f"{file}: {core}")


def test_values_show_as_python_prints_them_in_core_and_python_messages():
    for value in (-1e300, -1.52e-6, -5.0, -0.0, "it's", [1.0] * 12, {"a": 1}, b"5", {1, 2}):
        with pytest.raises(slung.ParameterError) as core:
            _core.validate_config({"plant": {"vehicle": {"mass": value}}})
        with pytest.raises(slung.ParameterError) as python:
            check("plant.vehicle.mass", value)
        assert str(core.value) == str(python.value), value
        assert f"= {show(value)}:" in str(core.value)
        assert python.value.value is value or python.value.value == value


def test_errors_carry_the_value_as_given():
    with pytest.raises(slung.ParameterError) as err:
        _core.simulate({"plant": {"vehicle": {"inertia": [0.02, -1.0, 0.04]}}})
    assert err.value.parameter == "plant.vehicle.inertia[1]"
    assert err.value.value == -1.0 and isinstance(err.value.value, float)


def test_a_plant_that_cannot_hover_is_reported_as_such():
    with pytest.raises(slung.ParameterError) as err:
        slung.simulate(
            slung.Plant(payload=slung.Payload(mass=20.0)), settings=slung.Settings(duration=0.01)
        )
    message = str(err.value)
    assert err.value.parameter == "plant.payload.mass"
    assert "hovering" in message and "omega_max" in message and "% of the weight" in message


def test_the_json_schema_lists_every_block_with_bounds_and_units():
    doc = json_schema()
    assert doc["type"] == "object" and doc["additionalProperties"] is False
    mass = doc["properties"]["plant"]["properties"]["vehicle"]["properties"]["mass"]
    assert mass == {
        "description": "vehicle mass M [kg]",
        "type": "number",
        "exclusiveMinimum": 0.0,
        "default": 5.0,
    }
    kinds = doc["properties"]["controller"]["properties"]["kind"]["enum"]
    assert kinds == ["open_loop", "mssc", "geometric", "pid"]
    assert len(FIELDS) > 60


# --------------------------------------------------------------------------- natural mistakes


def test_a_position_given_as_reference_is_a_hold_at_that_point():
    short = slung.Settings(duration=0.2)
    a = slung.simulate(control=slung.Controller(), reference=(3, 2, 1), settings=short)
    b = slung.simulate(
        control=slung.Controller(), reference=slung.Waypoints.hold((3, 2, 1)), settings=short
    )
    np.testing.assert_array_equal(a.position, b.position)


def test_a_plain_vector_disturbance_is_a_constant():
    short = slung.Settings(duration=0.2)
    a = slung.simulate(
        disturbance=slung.Disturbance(force=(1, 0, 0), torque=np.zeros(3)), settings=short
    )
    b = slung.simulate(
        disturbance=slung.Disturbance(force=slung.Schedule.constant([1, 0, 0])), settings=short
    )
    np.testing.assert_array_equal(a.position, b.position)
    assert a.position[-1, 0] > 0.0


@pytest.mark.parametrize(
    "call, parameter, fragment",
    [
        (lambda: slung.simulate(slung.Controller()), "plant", "control=..."),
        (lambda: slung.simulate(control="robust"), "control", "slung.Controller"),
        (lambda: slung.simulate(settings={"duration": 1.0}), "settings", "slung.Settings"),
        (lambda: slung.simulate(initial=(0, 0, 0)), "initial", "slung.Initial"),
        (
            lambda: slung.simulate(control=slung.Controller(), reference="here"),
            "reference",
            "position",
        ),
        (lambda: slung.simulate(control=slung.Controller()), "reference", "closed loop"),
        (lambda: slung.Disturbance(force="strong"), "disturbance.force", "3 numbers"),
        (lambda: slung.Plant(vehicle=slung.Payload()), "plant.vehicle", "slung.Vehicle"),
        (lambda: slung.Controller(adaptive=True), "controller.adaptive", "slung.Adaptive"),
        (lambda: slung.Settings(duration=-1), "settings.duration", "> 0"),
        (
            lambda: slung.Waypoints(times=[1, 0], positions=[(0, 0, 0)] * 2),
            "reference.times[1]",
            "increasing",
        ),
        (
            lambda: slung.Waypoints(times=[0, 1], positions=[(0, 0, 0)]),
            "reference.positions",
            "one row per time",
        ),
        (lambda: slung.Vehicle(mass="5"), "plant.vehicle.mass", "a finite number"),
        (lambda: slung.Vehicle(mass=b"5"), "plant.vehicle.mass", "a finite number"),
        (lambda: slung.Vehicle(n_rotors="6"), "plant.vehicle.n_rotors", "an integer"),
        (lambda: slung.Vehicle(tilt="false"), "plant.vehicle.tilt", "True or False"),
        (lambda: slung.Settings(stop_on_slack="false"), "settings.stop_on_slack", "True or False"),
        (lambda: slung.Initial(position={3.0: 0, 1.0: 0, 2.0: 0}), "initial.position", "3 numbers"),
        (lambda: slung.simulate_batch([{}], threads=-1), "threads", ">= 1"),
        (lambda: slung.simulate_batch([{}], chunk_size=-1), "chunk_size", ">= 1"),
        (lambda: slung.simulate_batch("runs"), "runs", "sequence"),
        (lambda: slung.simulate(progress="yes"), "progress", "callable"),
    ],
)
def test_natural_mistakes_are_named_parameter_errors(call, parameter, fragment):
    with pytest.raises(slung.ParameterError) as err:
        call()
    assert err.value.parameter == parameter, str(err.value)
    assert fragment in str(err.value)


def test_the_status_is_the_cores_enum_and_compares_as_text():
    assert [s.value for s in slung.Status] == _core.run_statuses()
    r = slung.simulate(settings=slung.Settings(duration=0.01))
    assert r.status == "ok" and r.status is slung.Status.OK and str(r.status) == "ok"


def test_units_and_labels_come_from_the_core():
    r = slung.simulate(
        control=slung.Controller(), reference=(0, 0, 0), settings=slung.Settings(duration=0.01)
    )
    assert r.units["position"] == "m" and r.units["tension"] == "N"
    assert r.labels["position"] == ["x", "y", "z"]
    assert r.labels["swing"] == ["theta_x", "theta_y"]
    assert r.labels["sliding"][:4] == ["x_1", "x_2", "x_3", "y_1"]
    assert r.labels["actuators"][8] == "omega_1"
    assert r.sliding.shape == (len(r.t), 6, 3) and r.saturated.dtype == bool
    assert set(r.units) == set(r.arrays)


def test_every_shipped_scenario_file_passes_the_cores_validation():
    folder = Path(slung.scenarios.__file__).parent
    files = sorted(folder.glob("scenario*/*.toml"))
    assert len(files) >= 4
    for file in files:
        load_scenario(file)
