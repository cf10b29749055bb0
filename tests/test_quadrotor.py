"""The ordinary quadrotor and the baselines through the Python API (docs/control.md §12-13):
the FT-MSSC picks the cascade on fixed rotors, slung.Geometric and slung.Pid fly both
vehicles (tilts held at zero), batches agree with single runs, scenario files list the
baselines and their overrides, and the natural mistakes are named errors. The laws' own
properties (hover, linearised stability, error function, thrust vector) are tested in
crates/slung-core/tests/quadrotor.rs."""

from __future__ import annotations

import numpy as np
import pytest

import slung
from slung.scenarios import load_scenario, preset

QUAD = slung.Plant(vehicle=slung.Vehicle(tilt=False))
SHORT = slung.Settings(duration=6.0)


def _fly(plant, control, target=(1.0, -1.0, 0.5), settings=SHORT):
    return slung.simulate(
        plant, control, reference=target, initial=slung.paper_initial(), settings=settings
    )


@pytest.mark.parametrize(
    "control",
    [slung.Controller(), slung.Controller.adaptive_default(), slung.Geometric(), slung.Pid()],
    ids=["robust", "adaptive", "geometric", "pid"],
)
def test_every_controller_flies_fixed_rotors_to_the_target(control):
    r = _fly(QUAD, control)
    assert r.status == "ok"
    np.testing.assert_allclose(r.position[-1], (1.0, -1.0, 0.5), atol=0.05)
    n = r.n_rotors
    assert np.all(r.actuators[:, : 2 * n] == 0.0)  # fixed rotors: tilts pinned


def test_the_mssc_runs_cascaded_on_fixed_rotors_and_on_request():
    quad = _fly(QUAD, slung.Controller(), settings=slung.Settings(duration=0.5))
    assert {"attitude_target", "force_command"} <= set(quad.arrays)
    assert quad.units["force_command"] == "N"
    six = _fly(slung.Plant(), slung.Controller(), settings=slung.Settings(duration=0.5))
    assert "attitude_target" not in six.arrays  # tilting rotors: six channels by default
    cascaded = _fly(
        slung.Plant(), slung.Controller(structure="cascaded"), settings=slung.Settings(duration=3)
    )
    assert "attitude_target" in cascaded.arrays and cascaded.status == "ok"
    n = cascaded.n_rotors
    assert np.all(cascaded.actuators[:, : 2 * n] == 0.0)


@pytest.mark.parametrize("cls", [slung.Geometric, slung.Pid])
def test_the_baselines_hold_the_tilts_at_zero_on_a_tilting_vehicle(cls):
    r = _fly(slung.Plant(), cls())
    assert r.status == "ok"
    assert np.all(r.alpha == 0.0) and np.all(r.beta == 0.0)
    assert r.units["thrust_command"] == "N" and r.labels["rotor_speed_command"][0] == "omega_1"
    # The servo tracks the commanded speeds: at the end within a fraction of a rad/s.
    assert np.abs(r.rotor_speed[-1] - r.rotor_speed_command[-1]).max() < 1.0


def test_the_pid_integrates_its_position_error():
    r = _fly(QUAD, slung.Pid())
    assert r.position_error_integral.shape == (len(r.t), 3)
    assert np.abs(r.position_error_integral[-1]).max() > 0.0
    off = _fly(QUAD, slung.Pid(k_i=0.0))
    assert not np.array_equal(off.position, r.position)


def test_a_batch_gives_what_single_runs_give():
    controls = [slung.Geometric(), slung.Pid(), slung.Controller()]
    settings = slung.Settings(duration=1.0)
    runs = [
        {"plant": QUAD, "control": c, "reference": (1, 0, 0), "settings": settings}
        for c in controls
    ]
    batch = slung.simulate_batch(runs, threads=2)
    for run, got in zip(runs, batch):
        alone = slung.simulate(**run)
        np.testing.assert_array_equal(got.position, alone.position)
        np.testing.assert_array_equal(got.u, alone.u)


def test_natural_mistakes_are_named():
    with pytest.raises(slung.ParameterError, match="plant.vehicle.n_rotors"):
        _fly(slung.Plant(vehicle=slung.Vehicle(n_rotors=3, tilt=False)), slung.Geometric())
    with pytest.raises(slung.ParameterError, match="controller.structure"):
        _fly(QUAD, slung.Controller(structure="six_channel"))
    with pytest.raises(slung.ParameterError, match=r"controller.servo_gain = 0.0"):
        slung.Geometric(servo_gain=0.0)
    with pytest.raises(slung.ParameterError, match="reference"):
        slung.simulate(QUAD, slung.Pid())


def test_the_quad_step_scenario_lists_every_controller():
    sc = preset("quad_step")
    assert sc.controllers == ("robust", "adaptive", "geometric", "pid")
    assert sc.plant.vehicle.tilt is False
    assert isinstance(sc.controller("geometric"), slung.Geometric)
    assert isinstance(sc.controller("pid"), slung.Pid)


def test_scenario_overrides_go_to_the_controllers_that_have_them(tmp_path):
    text = """
controllers = ["robust", "geometric", "pid"]
[reference]
times = [0.0]
positions = [[1.0, 0.0, 0.0]]
[controller]
swing_gain = 0.5
k_x = 10.0
k_v = 4.0
v_max = 0.8
"""
    path = tmp_path / "mixed.toml"
    path.write_text(text)
    sc = load_scenario(path)
    robust, geometric, pid = (sc.controller(c) for c in sc.controllers)
    assert (robust.swing_gain, robust.v_max) == (0.5, 0.8)
    assert (geometric.swing_gain, geometric.k_x, geometric.k_v) == (0.5, 10.0, 4.0)
    assert (pid.swing_gain, pid.k_v, pid.k_p) == (0.5, 4.0, slung.Pid().k_p)
    path.write_text(text.replace("k_x = 10.0", "k_x = -1.0"))
    with pytest.raises(slung.ParameterError, match="controller.k_x = -1.0"):
        load_scenario(path)
    path.write_text(text.replace("k_x = 10.0", "k_xx = 1.0"))
    with pytest.raises(slung.ParameterError, match="k_xx"):
        load_scenario(path)
