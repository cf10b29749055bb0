"""The numpy baseline (benches/numpy_baseline.py) agrees with the Rust core.

The baseline is an independent, plain numpy implementation of the same closed loop; it is
the benchmark's reference. Agreement is checked to 1e-8: absolute on positions and angles,
relative on rotor speeds.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

from slung import _core
from slung.control import Controller
from slung.params import Settings, paper_initial
from slung.schedules import Disturbance, Schedule, Waypoints
from slung.sim import run_config

BASELINE = Path(__file__).resolve().parents[1] / "benches" / "numpy_baseline.py"
TOL = 1e-8
N_ROTORS = 4


def load_baseline():
    """Import benches/numpy_baseline.py by path (benches is not a package)."""
    spec = importlib.util.spec_from_file_location("numpy_baseline", BASELINE)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up while it loads
    spec.loader.exec_module(module)
    return module


nb = load_baseline()


def step_config(duration=0.5, control_period=1e-3, disturbance=None, reference=None):
    """The paper's initial condition, a step to (3, 2, 1), the robust controller."""
    return run_config(
        control=Controller(),
        reference=reference or Waypoints.hold((3.0, 2.0, 1.0)),
        initial=paper_initial(),
        settings=Settings(dt=1e-3, duration=duration, control_period=control_period),
        disturbance=disturbance,
    )


def errors(rust: dict[str, np.ndarray], base: dict[str, np.ndarray]) -> dict[str, float]:
    """Largest absolute error on positions and angles, largest relative on rotor speeds."""
    out = {
        name: float(np.abs(base[name] - rust[name]).max())
        for name in ("position", "euler", "swing", "payload_position")
    }
    n = N_ROTORS
    out["tilt"] = float(np.abs(base["actuators"][:, : 2 * n] - rust["actuators"][:, : 2 * n]).max())
    out["rotor_speed_rel"] = float(_speed_error_by_time(rust, base).max())
    return out


def _speed_error_by_time(rust: dict[str, np.ndarray], other: dict[str, np.ndarray]) -> np.ndarray:
    """Largest relative rotor-speed difference at each logged time."""
    n = N_ROTORS
    speed, speed_rust = other["actuators"][:, 2 * n :], rust["actuators"][:, 2 * n :]
    return (np.abs(speed - speed_rust) / speed_rust).max(axis=1)


def compare(config):
    rust = _core.simulate(config)
    assert rust["error"] is None
    base = nb.simulate_baseline(config)
    fields = rust["fields"]
    for name, value in base.items():
        if name in fields:
            assert value.shape == fields[name].shape, name
    for name in ("time", "velocity", "u", "sliding", "w"):
        assert name in base
    np.testing.assert_array_equal(base["time"], fields["time"])
    assert int(base["steps"]) == rust["steps"]
    np.testing.assert_array_equal(base["saturated"], fields["saturated"] > 0.5)
    return fields, base, errors(fields, base)


def test_plant_derivative_matches_rust_pointwise():
    """The right-hand side at random states (some actuators at a limit, so the rate gating
    acts) agrees with the Rust plant to rounding."""
    config = step_config()
    plant = nb.make_plant(config["plant"])
    x0 = _core.initial_state(config["plant"], config["initial"])
    np.testing.assert_array_equal(nb.initial_state(plant, config["initial"]), x0)
    rng = np.random.default_rng(5)
    n = N_ROTORS
    for _ in range(50):
        x = x0.copy()
        x[:17] += 0.5 * rng.normal(size=17)
        x[17 : 17 + 2 * n] = rng.uniform(-0.5, 0.5, 2 * n)
        x[17 + 2 * n :] = rng.uniform(1000.0, 4900.0, n)
        j = rng.integers(3 * n)
        x[17 + j] = plant.upper[j] if rng.random() < 0.5 else plant.lower[j]
        u = 1000.0 * rng.normal(size=3 * n)
        force, torque = rng.normal(size=3), rng.normal(size=3)
        dx, extra = _core.plant_derivative(config["plant"], x, u, list(force), list(torque))
        rates = nb.plant_rates(plant, x, force, torque)
        dx_base = nb.plant_derivative(plant, x, rates, u)
        np.testing.assert_allclose(dx_base, dx, rtol=1e-12, atol=1e-12)
        assert rates.tension == pytest.approx(extra["tension"], rel=1e-12, abs=1e-12)


def test_step_with_control_every_step_agrees():
    _, base, err = compare(step_config())
    assert base["position"].shape == (501, 3)
    assert all(v <= TOL for v in err.values()), err
    # Control at every step: nothing amplifies rounding, agreement is near machine precision.
    assert max(err.values()) < 1e-10, err


@pytest.fixture(scope="module")
def held():
    """Control every 2 ms and scenario 3's kind of constant force, M (0.06, 0.03, 0.015)."""
    force = Schedule.constant([0.3, 0.15, 0.075])
    config = step_config(control_period=2e-3, disturbance=Disturbance(force=force))
    return config, compare(config)[2]


def test_held_control_with_constant_disturbance_agrees(held):
    _, err = held
    assert all(v <= TOL for v in err.values()), err


def test_waypoints_and_disturbance_schedules_agree():
    reference = Waypoints(
        [0.0, 0.15, 0.3], [(0, 0, 0), (1, 0, 0), (1, 1, 0.5)], [(0, 0, 0), (0, 0, 0.2), (0, 0, 0)]
    )
    disturbance = Disturbance(
        force=Schedule.pulses([0.05, 0.2], [0.1, 0.05], [[2.0, -1.0, 0.5], [-3.0, 0.0, 1.0]]),
        torque=Schedule([0.1], [[0.01, -0.02, 0.005]]),
    )
    fields, base, err = compare(step_config(0.4, disturbance=disturbance, reference=reference))
    np.testing.assert_array_equal(base["reference"], fields["reference"])
    assert all(v <= TOL for v in err.values()), err


def test_residual_difference_is_the_loops_own_sensitivity(held):
    """With the input held for 2 ms, the z channel's s3 crosses zero near t = 0.39 s, where
    sig^Q3 has an infinite slope: the sampled loop amplifies a last-bit change ~1e6-fold
    (rotor speeds ~1e-9 relative). The baseline agrees to ~1e-15 until s3 nears zero and
    its difference jumps at the crossing, just where Rust against itself, with the initial
    roll moved by one ulp, jumps too: the residual is round-off amplified there (numpy's
    pow and slung's own differ in the last bit or two, see docs/performance.md), not a
    modelling mismatch, which would grow from the start."""
    config, _ = held
    rust = _core.simulate(config)["fields"]
    time = rust["time"]
    baseline = _speed_error_by_time(rust, nb.simulate_baseline(config))
    config = {**config, "initial": {**config["initial"]}}
    config["initial"]["euler"] = list(config["initial"]["euler"])
    config["initial"]["euler"][0] = float(np.nextafter(config["initial"]["euler"][0], 1.0))
    own = _speed_error_by_time(rust, _core.simulate(config)["fields"])
    crossing = (time >= 0.38) & (time <= 0.40)
    assert baseline[time < 0.3].max() < 1e-13
    assert own.max() > 1e-11  # the amplification is real ...
    for error in (baseline, own):  # ... and both jump where s3 crosses zero
        assert time[np.argmax(error)] == pytest.approx(0.39, abs=0.01)
        assert error[crossing].max() > 100.0 * error[time < 0.3].max()
