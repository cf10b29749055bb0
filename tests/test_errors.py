"""Bad input: every invalid parameter raises slung.SlungError (and ValueError) naming the
parameter and its allowed range; no Rust panic ever reaches Python."""

from __future__ import annotations

import math
import random
import re
import warnings

import numpy as np
import pytest

import slung
from slung import (
    Controller,
    Initial,
    Limits,
    OpenLoop,
    ParameterError,
    Payload,
    Plant,
    Schedule,
    Settings,
    SlungError,
    Vehicle,
    Waypoints,
    _core,
    simulate,
)

TINY = {"duration": 0.01}


def run(**kw):
    kw.setdefault("settings", Settings(**TINY))
    return simulate(**kw)


def closed_loop(plant=None, controller=None):
    return run(
        plant=plant,
        control=controller or Controller(),
        reference=Waypoints.hold((1.0, 0.0, 0.0)),
    )


def expect_parameter_error(call, name: str, *expected: str) -> ParameterError:
    """`call()` raises a ParameterError (a SlungError and a ValueError) whose message names
    `name` and contains every fragment of the allowed range in `expected`."""
    with pytest.raises(ParameterError) as info:
        call()
    err = info.value
    assert isinstance(err, SlungError) and isinstance(err, ValueError)
    message = str(err)
    assert name in message, (name, message)
    for fragment in expected:
        assert fragment in message, (fragment, message)
    assert err.parameter is not None and name.split("[")[0] in err.parameter, err.parameter
    return err


# --------------------------------------------------------------------------- the list
CASES = [
    ("negative vehicle mass", lambda: Vehicle(mass=-1.0), "plant.vehicle.mass", "> 0 [kg]"),
    ("zero vehicle mass", lambda: Vehicle(mass=0.0), "plant.vehicle.mass", "> 0"),
    ("negative payload mass", lambda: Payload(mass=-0.5), "plant.payload.mass", "> 0"),
    ("zero cable length", lambda: Payload(length=0.0), "plant.payload.length", "> 0 [m]"),
    ("negative damping", lambda: Payload(damping=-0.1), "plant.payload.damping", ">= 0"),
    (
        "NaN inertia",
        lambda: Vehicle(inertia=(math.nan, 0.02, 0.04)),
        "plant.vehicle.inertia[0] = nan",
        "finite",
        "> 0",
    ),
    (
        "negative inertia",
        lambda: Vehicle(inertia=(0.02, -0.02, 0.04)),
        "plant.vehicle.inertia[1] = -0.02",
        "> 0",
    ),
    (
        "reversed rotor-speed limits",
        lambda: run(plant=Plant(limits=Limits(omega_min=3000.0, omega_max=2000.0))),
        "plant.limits.omega_max",
        "> plant.limits.omega_min = 3000.0",
    ),
    ("tilt limit beyond 90 deg", lambda: Limits(tilt_max=2.0), "plant.limits.tilt_max", "(0, 1.57"),
    ("one rotor", lambda: Vehicle(n_rotors=1), "plant.vehicle.n_rotors", "2..=64"),
    ("65 rotors", lambda: Vehicle(n_rotors=65), "plant.vehicle.n_rotors", "2..=64"),
    ("fractional rotor count", lambda: Vehicle(n_rotors=2.5), "plant.vehicle.n_rotors", "2..=64"),
    ("negative rotor count", lambda: Vehicle(n_rotors=-4), "plant.vehicle.n_rotors", "2..=64"),
    ("zero gravity", lambda: Plant(gravity=0.0), "plant.gravity", "> 0"),
    ("inertia of 2 floats", lambda: Vehicle(inertia=(0.02, 0.02)), "plant.vehicle.inertia", "3"),
    ("inertia of 4 floats", lambda: Vehicle(inertia=(0.02,) * 4), "plant.vehicle.inertia", "3"),
    ("initial euler of 4", lambda: Initial(euler=(0.0, 0.0, 0.0, 0.0)), "initial.euler", "3"),
    ("initial swing of 3", lambda: Initial(swing=(0.0, 0.0, 0.0)), "initial.swing", "2"),
    ("NaN initial euler", lambda: Initial(euler=(0.0, math.nan, 0.0)), "initial.euler", "finite"),
    (
        "schedule rows of the wrong width",
        lambda: run(control=OpenLoop(Schedule([0.0, 1.0], [[0.0] * 12, [0.0] * 11]))),
        "controller.schedule.values[1]",
        "12 values",
    ),
    (
        "disturbance rows of the wrong width",
        lambda: run(disturbance=slung.Disturbance(force=Schedule.constant([1.0, 2.0]))),
        "disturbance.force.values[0]",
        "3 values",
    ),
    (
        "decreasing schedule times",
        lambda: run(control=OpenLoop(Schedule([1.0, 0.5], [[0.0] * 12] * 2))),
        "schedule.times[1]",
        "increasing",
    ),
    (
        "initial actuators of the wrong length",
        lambda: run(initial=Initial(actuators=(0.0,) * 11)),
        "initial.actuators",
        "12 values",
    ),
    (
        "initial rotor speed above the limit",
        lambda: run(initial=Initial(actuators=(0.0,) * 8 + (1e4,) * 4)),
        "initial.actuators[8] = 10000.0",
        "rotor_speed[0]: the actuator limits",
    ),
    (
        "initial swing at the singularity",
        lambda: run(initial=Initial(swing=(0.0, math.pi / 2))),
        "initial.swing[1]",
        "singular at +-pi/2",
    ),
    ("zero dt", lambda: run(settings=Settings(dt=0.0, duration=0.01)), "settings.dt", "> 0"),
    ("negative dt", lambda: run(settings=Settings(dt=-1e-3, duration=0.01)), "settings.dt", "> 0"),
    (
        "control period not a multiple of dt",
        lambda: run(settings=Settings(dt=1e-3, control_period=2.5e-3, duration=0.01)),
        "settings.control_period",
        "whole multiple",
        "settings.dt = 0.001",
    ),
    (
        "control period shorter than dt",
        lambda: run(settings=Settings(dt=1e-3, control_period=5e-4, duration=0.01)),
        "settings.control_period",
        "whole multiple",
    ),
    ("zero log stride", lambda: Settings(log_every=0), "settings.log_every", ">= 1"),
    (
        "negative duration",
        lambda: Settings(duration=-1.0),
        "settings.duration",
        "> 0 [s]",
    ),
    ("gamma = 0", lambda: Controller(gamma=0.0), "controller.gamma", "> 0"),
    ("Q = 0", lambda: Controller(q=(0.0, 0.7, 0.7)), "controller.q[0]", "> 0"),
    ("Q < 0", lambda: Controller(q=(0.6, -0.7, 0.7)), "controller.q[1]", "> 0"),
    (
        "boundary layer 0 with D > 0",
        lambda: Controller(switching_gain=1.0, boundary_layer=0.0),
        "controller.boundary_layer",
        "> 0",
    ),
    ("negative k", lambda: Controller(k=(2.0, -6.0, 50.0)), "controller.k[1]", "> 0"),
    ("NaN k", lambda: Controller(k=(math.nan, 6.0, 50.0)), "controller.k[0] = nan", "finite"),
    ("negative nu", lambda: Controller(nu=(0.1, 0.1, -0.1)), "controller.nu[2]", ">= 0"),
    ("zero v_max", lambda: Controller(v_max=0.0), "controller.v_max", "> 0"),
    (
        "gamma > 1 without allow_unproven",
        lambda: Controller(gamma=1.5),
        "controller.gamma",
        "0 < gamma < 1",
        "allow_unproven",
    ),
    (
        "negative adaptation rate",
        lambda: Controller.adaptive_default(slung.Adaptive(rate=(1.0, -1.0, 1.0))),
        "controller.adaptive.rate[1]",
        ">= 0",
    ),
    ("unknown preset", lambda: Controller.preset("pid"), "preset", "robust", "adaptive", "paper"),
    (
        "tilt=False with the six-channel design",
        lambda: closed_loop(
            plant=Plant(vehicle=Vehicle(tilt=False)),
            controller=Controller(structure="six_channel"),
        ),
        "controller.structure",
        "fixed rotors",
    ),
    (
        "closed loop without a reference",
        lambda: simulate(control=Controller(), settings=Settings(**TINY)),
        "reference",
    ),
    ("mass given as text", lambda: Vehicle(mass="heavy"), "plant.vehicle.mass", "a finite number"),
]


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_bad_input_raises_a_parameter_error_naming_it(case):
    _label, call, name, *expected = case
    expect_parameter_error(call, name, *expected)


def test_error_attributes():
    err = expect_parameter_error(lambda: Vehicle(mass=-2.0), "plant.vehicle.mass")
    assert err.parameter == "plant.vehicle.mass"
    assert err.value == -2.0
    assert err.expected == "a finite number > 0 [kg]"
    assert str(err) == "plant.vehicle.mass = -2.0: expected a finite number > 0 [kg]"


def test_boundary_layer_zero_is_fine_without_switching():
    c = Controller(switching_gain=0.0, boundary_layer=0.0)
    assert c.boundary_layer == 0.0


def test_the_hierarchy():
    for cls in (
        slung.ParameterError,
        slung.SimulationError,
        slung.DivergenceError,
        slung.SwingSingularityError,
        slung.SlackCableError,
        slung.SimulationInterrupted,
    ):
        assert issubclass(cls, SlungError)
    assert issubclass(slung.ParameterError, ValueError)
    assert issubclass(slung.SimulationError, RuntimeError)
    assert issubclass(slung.SlackCableWarning, RuntimeWarning)
    assert issubclass(slung.TheoryWarning, UserWarning)


# --------------------------------------------------------------------------- raw configs
def raw(**blocks):
    blocks.setdefault("settings", dict(TINY))
    return blocks


@pytest.mark.parametrize(
    "config, parameter, message",
    [
        (
            raw(plant={"vehicle": {"mas": 5.0}}),
            "plant.vehicle.mas",
            "unknown key 'plant.vehicle.mas' in [plant.vehicle]: expected one of mass, inertia",
        ),
        (
            raw(plant={"payload": {"mass": 1.0, "lenght": 1.0}}),
            "plant.payload.lenght",
            "unknown key 'plant.payload.lenght'",
        ),
        (raw(settings={"dt": 1e-3, "stride": 2}), "settings.stride", "in [settings]"),
        (raw(initial={"eulr": [0, 0, 0]}), "initial.eulr", "unknown key"),
        (raw(bogus=1), "bogus", "unknown key 'bogus' in the configuration"),
        (raw(controller={"kind": "open_loop", "schedul": {}}), "controller.schedul", "schedule"),
        (
            raw(controller={"kind": "lqr"}),
            "controller.kind",
            "controller.kind = 'lqr': expected one of 'open_loop', 'mssc', 'geometric', 'pid'",
        ),
        (
            raw(plant={"vehicle": {"inertia": [1.0, 2.0]}}),
            "plant.vehicle.inertia",
            "plant.vehicle.inertia = [1.0, 2.0]: expected 3 numbers, each > 0 [kg m^2]",
        ),
        (
            raw(plant={"vehicle": {"mass": "five"}}),
            "plant.vehicle.mass",
            "plant.vehicle.mass = 'five': expected a finite number > 0 [kg]",
        ),
        (
            raw(settings={"stop_on_slack": "false"}),
            "settings.stop_on_slack",
            "settings.stop_on_slack = 'false': expected True or False",
        ),
        (
            raw(controller={"kind": "mssc", "gamma": "x"}),
            "controller.gamma",
            "controller.gamma = 'x': expected a finite number > 0",
        ),
        (
            raw(initial={"position": {3.0: 0, 1.0: 0, 2.0: 0}}),
            "initial.position",
            "initial.position = {3.0: 0, 1.0: 0, 2.0: 0}: expected 3 numbers [m]",
        ),
        (raw(plant={"vehicle": {"mass": b"5"}}), "plant.vehicle.mass", "= b'5': expected"),
        (raw(plant={"vehicle": {"n_rotors": "6"}}), "plant.vehicle.n_rotors", "an integer"),
        (5, "configuration", "configuration = 5: expected a table"),
        (None, "configuration", "configuration = None: expected a table"),
    ],
)
def test_raw_config_errors_name_the_parameter_by_its_path(config, parameter, message):
    with pytest.raises(ParameterError) as info:
        _core.simulate(config)
    assert info.value.parameter == parameter
    assert message in str(info.value), str(info.value)


def test_deep_or_cyclic_input_is_refused_before_conversion():
    deep: dict = {}
    node = deep
    for _ in range(100):
        node["plant"] = {}
        node = node["plant"]
    cyclic: list = []
    cyclic.append(cyclic)
    for config in (deep, {"plant": {"vehicle": {"inertia": cyclic}}}):
        with pytest.raises(ParameterError, match="nested at most 32 levels"):
            _core.simulate(config)


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: _core.plant_derivative({}, np.zeros(5), np.zeros(12)), "state"),
        (lambda: _core.plant_derivative({}, np.zeros(29), np.zeros(5)), "u"),
        (lambda: _core.plant_derivative({}, np.zeros(29), np.zeros(12), [1.0, 2.0]), "force"),
        (
            lambda: _core.plant_derivative({}, np.zeros(29), np.zeros(12), None, [1.0] * 4),
            "torque",
        ),
        (lambda: _core.hover_speed({"vehicle": {"k_f": -1.0}}), "plant.vehicle.k_f"),
        (lambda: _core.hover_speed({"payload": {"mass": -1.0}}), "plant.payload.mass"),
        (lambda: _core.initial_state({}, {"actuators": [0.0]}), "initial.actuators"),
        (lambda: _core.controller_violations({"gamma": math.nan}), "controller.gamma"),
    ],
)
def test_low_level_functions_name_the_bad_argument(call, name):
    expect_parameter_error(call, name)


# --------------------------------------------------------------------------- fuzz
def panic_class():
    """pyo3's PanicException (a BaseException), to make sure it never shows up."""
    try:
        from pyo3_runtime import PanicException  # type: ignore[import-not-found]
    except ImportError:
        return None
    return PanicException


def bad_values(rng: random.Random):
    specials = [
        0.0,
        -0.0,
        -1.0,
        math.nan,
        math.inf,
        -math.inf,
        -1e300,
        -5e-324,
        "1 kg",
        None,
        [1.0],
        {},
        True,
        -(10**30),
    ]
    for _ in range(40):
        specials.append(-rng.uniform(1e-12, 1e6))
        specials.append(rng.choice([math.nan, -math.inf]) * rng.choice([1, -1]))
    return specials


FUZZ_TARGETS = {
    "plant.vehicle.mass": lambda v: Vehicle(mass=v),
    "plant.vehicle.arm_length": lambda v: Vehicle(arm_length=v),
    "plant.vehicle.inertia": lambda v: Vehicle(inertia=(0.02, v, 0.04)),
    "plant.vehicle.k_f": lambda v: Vehicle(k_f=v),
    "plant.vehicle.n_rotors": lambda v: Vehicle(n_rotors=v),
    "plant.payload.length": lambda v: Payload(length=v),
    "plant.payload.mass": lambda v: Payload(mass=v),
    "plant.limits.omega_min": lambda v: Limits(omega_min=v),
    "plant.limits.tilt_max": lambda v: Limits(tilt_max=v),
    "settings.dt": lambda v: run(settings=Settings(dt=v, duration=0.01)),
    "settings.control_period": lambda v: run(settings=Settings(control_period=v, duration=0.01)),
    "settings.log_every": lambda v: run(settings=Settings(log_every=v, duration=0.01)),
    "controller.gamma": lambda v: Controller(gamma=v),
    "controller.q": lambda v: Controller(q=(0.6, v, 0.7)),
    "controller.k": lambda v: Controller(k=(2.0, 6.0, v)),
    "initial.euler": lambda v: Initial(euler=(0.0, v, 0.0)),
}


@pytest.mark.parametrize("name", sorted(FUZZ_TARGETS))
def test_fuzz_bad_values_give_named_parameter_errors(name):
    rng = random.Random(name)
    build = FUZZ_TARGETS[name]
    panic = panic_class()
    # A few of the specials are valid for some parameters (e.g. True is not a number
    # anywhere, but -1.0 is a valid Euler angle): only values that are invalid for the
    # parameter are asserted to fail; every outcome must be a clean one.
    for value in bad_values(rng):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                build(value)
        except ParameterError as err:
            assert name in str(err) or (err.parameter and name in err.parameter), str(err)
            assert re.search(r"expected .+", str(err)), str(err)
        except BaseException as err:  # noqa: BLE001 - anything else is the failure
            if panic is not None:
                assert not isinstance(err, panic), f"{name} = {value!r}: Rust panic: {err}"
            pytest.fail(f"{name} = {value!r}: {type(err).__name__}: {err}")
        else:
            # Any finite number is a valid Euler angle; nothing else is valid anywhere.
            finite = isinstance(value, (int, float)) and not isinstance(value, bool)
            assert name == "initial.euler" and finite and math.isfinite(value), (
                f"{name} = {value!r} was accepted"
            )


def test_fuzz_raw_configs_never_panic():
    """Random garbage in every block of a raw config: a ParameterError or a valid run,
    never a panic or another exception type."""
    rng = random.Random(1234)
    panic = panic_class()
    defaults = _core.defaults()
    junk = [
        -1.0,
        0.0,
        math.nan,
        math.inf,
        1e308,
        -(10**20),
        10**20,
        "x",
        None,
        [],
        [1.0] * 7,
        {"a": 1},
        True,
    ]
    blocks = {
        "plant.vehicle": defaults["plant"]["vehicle"],
        "plant.payload": defaults["plant"]["payload"],
        "plant.limits": defaults["plant"]["limits"],
        "settings": defaults["settings"],
        "initial": defaults["initial"],
    }
    outcomes = {"error": 0, "ran": 0}
    for _ in range(300):
        block = rng.choice(sorted(blocks))
        key = rng.choice(sorted(blocks[block]))
        value = rng.choice(junk)
        section: dict = {key: value}
        if block.startswith("plant."):
            config = raw(plant={block.split(".")[1]: section})
        elif block == "settings":
            config = raw(settings={"duration": 0.005, **section})
        else:
            config = raw(initial=section)
        try:
            result = _core.simulate(config)
        except ParameterError:
            outcomes["error"] += 1
        except BaseException as err:  # noqa: BLE001
            if panic is not None:
                assert not isinstance(err, panic), f"{config}: Rust panic: {err}"
            pytest.fail(f"{config}: {type(err).__name__}: {err}")
        else:
            assert isinstance(result, dict) and "fields" in result
            outcomes["ran"] += 1
    assert outcomes["error"] > 100


def test_fuzz_plant_derivative_never_panics():
    rng = np.random.default_rng(5)
    panic = panic_class()
    for _ in range(200):
        n_state = int(rng.integers(0, 40))
        n_u = int(rng.integers(0, 20))
        state = rng.normal(size=n_state) * rng.choice([1.0, 1e300, np.nan])
        u = rng.normal(size=n_u)
        try:
            dx, extra = _core.plant_derivative({}, state, u)
        except ParameterError as err:
            assert err.parameter in ("state", "u")
        except BaseException as err:  # noqa: BLE001
            if panic is not None:
                assert not isinstance(err, panic), f"Rust panic: {err}"
            pytest.fail(f"{type(err).__name__}: {err}")
        else:
            assert n_state == 29 and n_u == 12 and dx.shape == (29,)
            assert isinstance(extra["tension"], float)
