"""Property-based tests (docs/reliability.md): random valid run configurations, a few of
their fields perturbed (values out of range, of the wrong type, non-finite), go through the
core. Whatever comes in: a ParameterError or a result, never a panic or another exception;
a result with status ok is finite and inside its own bounds; a batch gives every run bit
for bit what it gives alone.

The examples are derandomised, so that CI runs the same ones each time (300 of them). Set
``SLUNG_HYPOTHESIS=explore`` to draw 3000 new ones.
"""

from __future__ import annotations

import math
import os
from typing import Any

import numpy as np
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import slung
from slung import _core

settings.register_profile(
    "slung",
    max_examples=300,
    deadline=None,
    database=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    "explore",
    parent=settings.get_profile("slung"),
    max_examples=3000,
    derandomize=False,
)
settings.load_profile(os.environ.get("SLUNG_HYPOTHESIS", "slung"))


def floats(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


def vector(lo: float, hi: float, n: int = 3) -> st.SearchStrategy[list[float]]:
    return st.lists(floats(lo, hi), min_size=n, max_size=n)


@st.composite
def valid_configs(draw: st.DrawFn) -> dict[str, Any]:
    """A run configuration inside every field's range (it may still break a rule across
    fields: a plant that cannot hover, a control period longer than the run)."""
    dt = draw(st.sampled_from([5e-4, 1e-3, 2e-3]))
    steps = draw(st.integers(1, 250))
    settings_block = {
        "dt": dt,
        "duration": steps * dt,
        "control_period": draw(st.integers(1, 4)) * dt,
        "log_every": draw(st.integers(1, 30)),
        "stop_on_slack": draw(st.booleans()),
        # Small bounds as often as large ones, so that the checks act in short runs.
        "max_position": draw(st.one_of(floats(0.05, 1.0), floats(1.0, 200.0))),
        "max_body_rate": draw(st.one_of(floats(0.5, 5.0), floats(5.0, 200.0))),
        "swing_limit": draw(floats(0.2, 1.55)),
        "lost_distance": draw(floats(0.05, 20.0)),
        "lost_time": draw(floats(0.01, 1.0)),
    }
    plant = {
        "vehicle": {
            "mass": draw(floats(2.0, 8.0)),
            "n_rotors": draw(st.sampled_from([4, 6, 8])),
            "arm_length": draw(floats(0.1, 0.5)),
            "drag": draw(floats(0.0, 2.0)),
        },
        "payload": {
            "mass": draw(floats(0.05, 2.0)),
            "length": draw(floats(0.2, 3.0)),
            "damping": draw(floats(0.0, 1.0)),
        },
    }
    initial = {
        "position": draw(vector(-50.0, 50.0)),
        "velocity": draw(vector(-5.0, 5.0)),
        "euler": draw(vector(-0.8, 0.8)),
        "body_rate": draw(vector(-3.0, 3.0)),
        "swing": draw(vector(-1.2, 1.2, 2)),
        "swing_rate": draw(vector(-2.0, 2.0, 2)),
    }
    config: dict[str, Any] = {"plant": plant, "settings": settings_block, "initial": initial}
    kind = draw(st.sampled_from(["open_loop", "mssc", "mssc_adaptive"]))
    if kind != "open_loop" or draw(st.booleans()):
        target = draw(vector(-60.0, 60.0))
        config["reference"] = {"kind": "waypoints", "times": [0.0], "positions": [target]}
    if kind == "open_loop":
        config["controller"] = {"kind": "open_loop"}
    else:
        controller: dict[str, Any] = {
            "kind": "mssc",
            "gamma": draw(floats(0.5, 0.99)),
            "v_max": draw(floats(0.2, 3.0)),
            "swing_gain": draw(floats(0.0, 4.0)),
        }
        if kind == "mssc_adaptive":
            controller["adaptive"] = {"cap": draw(floats(0.0, 2.0))}
        config["controller"] = controller
    if draw(st.booleans()):
        force = draw(vector(-20.0, 20.0))
        config["disturbance"] = {"force": {"times": [0.0], "values": [force]}}
    return config


JUNK = [math.nan, math.inf, -math.inf, -1.0, 0.0, 1e308, -(10**30), "1", b"1", None, True, [], {}]


@st.composite
def perturbed_configs(draw: st.DrawFn) -> dict[str, Any]:
    """A valid configuration with up to three leaves replaced by junk."""
    config = draw(valid_configs())
    leaves = []

    def walk(node: dict[str, Any], path: tuple[str, ...]) -> None:
        for key, value in node.items():
            if isinstance(value, dict):
                walk(value, (*path, key))
            elif key != "kind":
                leaves.append((*path, key))

    walk(config, ())
    for path in draw(st.lists(st.sampled_from(sorted(leaves)), max_size=3, unique=True)):
        node = config
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = draw(st.sampled_from(JUNK))
    return config


def outcome(config: dict[str, Any]) -> dict[str, Any] | None:
    """The core's outcome, or None for a ParameterError; anything else fails the test
    (a PanicException is a BaseException, so it is caught here too)."""
    try:
        return _core.simulate(config)
    except slung.ParameterError:
        return None


def assert_inside_its_bounds(config: dict[str, Any], raw: dict[str, Any]) -> None:
    s = {**_core.defaults()["settings"], **config["settings"]}
    fields = raw["fields"]
    for name, values in fields.items():
        assert np.all(np.isfinite(values)), name
    assert np.all(np.isfinite(raw["final_state"]))
    assert raw["steps"] == round(s["duration"] / s["dt"])
    assert math.isclose(fields["time"][-1], raw["steps"] * s["dt"])
    start = np.asarray(config["initial"]["position"])
    target = fields["reference"] if "reference" in fields else start
    lo = np.minimum(start, target) - s["max_position"]
    hi = np.maximum(start, target) + s["max_position"]
    position = fields["position"]
    assert np.all((position >= lo) & (position <= hi))
    assert np.all(np.abs(fields["body_rate"]) <= s["max_body_rate"])
    assert np.all(np.abs(fields["swing"][:, 1]) <= s["swing_limit"])
    if s["stop_on_slack"]:
        assert raw["slack_time"] is None


@given(perturbed_configs())
def test_any_configuration_gives_a_parameter_error_or_a_sound_result(config):
    raw = outcome(config)
    event("parameter error" if raw is None else raw["status"])
    if raw is None:
        return
    assert raw["status"] in _core.run_statuses()
    if raw["status"] in ("diverged", "lost"):
        assert isinstance(raw["error"], slung.SimulationError)
    if raw["status"] == "ok":
        assert raw["error"] is None
        assert_inside_its_bounds(config, raw)


@given(st.lists(valid_configs(), min_size=2, max_size=3))
def test_a_batch_gives_each_run_what_it_gives_alone(configs):
    alone = [outcome(c) for c in configs]
    runnable = [c for c, raw in zip(configs, alone) if raw is not None]
    if not runnable:
        return
    batch, interrupted = _core.simulate_batch(runnable, 2)
    assert not interrupted
    for b, a in zip(batch, [raw for raw in alone if raw is not None]):
        assert (b["status"], b["steps"]) == (a["status"], a["steps"])
        assert b["fields"].keys() == a["fields"].keys()
        for name in a["fields"]:
            np.testing.assert_array_equal(b["fields"][name], a["fields"][name], err_msg=name)
        np.testing.assert_array_equal(b["final_state"], a["final_state"])
