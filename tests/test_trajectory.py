"""Smooth and swing-aware references (docs/references.md): slung.Trajectory and slung.Shaper
checked as the core checks them, used by simulate and by scenario files, the shapers against
python-control's responses of the damped mode, the closed-loop mode identification, the
delivery metric, and the step_shaped scenario against its bar."""

from __future__ import annotations

import importlib.util
import json
import math
import sys
import warnings
from pathlib import Path

import control
import numpy as np
import pytest

import slung
from slung import _core
from slung.metrics import delivery_time
from slung.scenarios import load_scenario, preset, scenario_from_dict, shipped
from slung.schema import default
from slung.shaping import Mode, Shaper, identify_modes, swing_mode
from slung.trajectory import Trajectory

BENCHES = Path(__file__).resolve().parent.parent / "benches"
MODE = Mode(
    default("reference.shaper.frequency@profile"), default("reference.shaper.damping@profile")
)


def _outcome(call) -> str | None:
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            call()
    except slung.ParameterError as err:
        return str(err)
    return None


# --------------------------------------------------------------------------- the classes


def every_kind() -> list[Trajectory]:
    shaper = Shaper.zv(MODE)
    return [
        Trajectory.min_jerk([0, 2, 5], [(0, 0, 0), (1, 1, 0), (2, 0, 1)], yaws=[0, 0.5, 0]),
        Trajectory.min_snap([0, 3], [(0, 0, 0), (1, 0, 0)], shaper=shaper),
        Trajectory.circle((0, 0, 1), 1.5, 8.0, yaw=0.3),
        Trajectory.figure_eight((1, 0, 0), 2.0, 12.0, ramp=2.0),
        Trajectory.profile((0, 0, 0), (3, 2, 1), shaper=Shaper.ei(MODE)),
    ]


@pytest.mark.parametrize("trajectory", every_kind(), ids=lambda t: t.kind)
def test_every_kind_round_trips_and_runs_in_closed_loop(trajectory):
    block = trajectory.to_dict()
    assert Trajectory.from_dict(block) == trajectory
    checked = _core.validate_config({"reference": block})["config"]["reference"]
    assert checked["kind"] == trajectory.kind
    start = trajectory.sample([0.0])["position"][0]
    result = slung.simulate(
        control=slung.Controller(),
        reference=trajectory,
        initial=slung.Initial(position=tuple(start)),
        settings=slung.Settings(duration=1.0),
    )
    assert result.status == "ok"
    # The logged reference is the one the trajectory evaluates to.
    np.testing.assert_array_equal(result.reference, trajectory.sample(result.t)["position"])
    np.testing.assert_array_equal(
        result.reference_acceleration, trajectory.sample(result.t)["acceleration"]
    )


@pytest.mark.parametrize(
    "block",
    [
        {"kind": "circle", "radius": -1.0},
        {"kind": "circle", "period": 0.0},
        {"kind": "circle", "ramp": -0.5},
        {"kind": "circle", "center": [0.0, 1.0]},
        {"kind": "circle", "speed": 1.0},
        {"kind": "min_jerk", "times": [0.0, 1.0, 1.0], "positions": [[0, 0, 0]] * 3},
        {"kind": "min_jerk", "times": [0.0, 1.0], "positions": [[0, 0, 0]]},
        {"kind": "min_snap", "times": [0.0, 1.0], "positions": [[0, 0, 0]] * 2, "yaws": [0.0]},
        {"kind": "profile", "v_max": 0.0},
        {"kind": "profile", "shaper": {"frequency": -2.0}},
        {"kind": "profile", "shaper": {"damping": 1.0}},
        {"kind": "profile", "shaper": {"method": "zvdd"}},
        {"kind": "profile", "shaper": {"method": "ei", "damping": 0.6, "vibration": 0.2}},
    ],
)
def test_python_and_the_core_refuse_the_same_fields_with_the_same_message(block):
    core = _outcome(lambda: _core.validate_config({"reference": block}))

    def python() -> None:
        Trajectory.from_dict(block)

    assert core is not None and "reference." in core.split(":")[0]
    mine = _outcome(python)
    if "method" in block.get("shaper", {}) and block["shaper"]["method"] == "ei":
        # A rule across the shaper's fields: checked by the core when it is used.
        assert mine is None and _outcome(lambda: Shaper(**block["shaper"]).impulses) == (
            core.replace("reference.", "", 1)
        )
    else:
        assert mine == core


def test_simulate_names_a_reference_it_cannot_use():
    with pytest.raises(slung.ParameterError) as err:
        slung.simulate(control=slung.Controller(), reference={"kind": "circle"})
    assert err.value.parameter == "reference" and "slung.Trajectory" in str(err.value)


def test_the_final_position_is_the_last_point_or_where_a_curve_is_at_the_end():
    path = Trajectory.min_snap([1, 4], [(0, 0, 0), (2, 1, 0)])
    assert path.final_position(20.0) == (2.0, 1.0, 0.0)
    circle = Trajectory.circle((0, 0, 0), 1.0, 4.0, ramp=0.0)
    # At full speed from t = 0: a quarter lap per second.
    np.testing.assert_allclose(circle.final_position(5.0), (0.0, 1.0, 0.0), atol=1e-12)


# --------------------------------------------------------------------------- shapers


@pytest.mark.parametrize("method", ["zv", "zvd", "ei"])
@pytest.mark.parametrize("damping", [0.0, 0.1, 0.27])
def test_impulses_are_positive_sum_to_one_and_span_whole_half_periods(method, damping):
    shaper = Shaper(method, 2.45, damping)
    imp = shaper.impulses
    assert math.isclose(sum(imp.amplitudes), 1.0, rel_tol=0, abs_tol=1e-15)
    assert all(a > 0 for a in imp.amplitudes) and imp.times[0] == 0.0
    half = shaper.mode.period / 2
    np.testing.assert_allclose(imp.times, [k * half for k in range(len(imp.times))])


def shaped_step_residual(shaper: Shaper, mode: Mode) -> float:
    """The largest deviation from 1, after the last impulse, of the damped mode
    omega^2/(s^2 + 2 zeta omega s + omega^2) driven by the shaped unit step, by
    python-control's (matrix exponential) step response, relative to the unshaped step's
    over the same time after its own start. The grid holds every impulse time."""
    plant = control.tf(
        [mode.frequency**2], [1, 2 * mode.damping * mode.frequency, mode.frequency**2]
    )
    imp = shaper.impulses
    per_half = 1000
    dt = mode.period / 2 / per_half
    span = len(imp.times) * per_half + 3 * 2 * per_half
    step = control.step_response(plant, np.arange(span) * dt).outputs
    last = (len(imp.times) - 1) * per_half
    after = np.arange(last, span)
    total = sum(a * step[after - k * per_half] for k, a in enumerate(imp.amplitudes))
    plain = step[after - last]
    return float(np.abs(total - 1).max() / np.abs(plain - 1).max())


@pytest.mark.parametrize("damping", [0.0, 0.05, 0.27, 0.5])
def test_zv_and_zvd_leave_the_linear_mode_still_to_round_off(damping):
    mode = Mode(2.45, damping)
    for shaper in (Shaper.zv(mode), Shaper.zvd(mode)):
        assert shaped_step_residual(shaper, mode) < 1e-9
        assert shaper.residual(mode) < 1e-12


def test_ei_leaves_exactly_v_and_tolerates_more_frequency_error_than_zvd():
    mode = Mode(2.45, 0.27)
    ei, zvd = Shaper.ei(mode, 0.05), Shaper.zvd(mode)
    assert math.isclose(shaped_step_residual(ei, mode), 0.05, rel_tol=1e-6)
    assert math.isclose(ei.residual(mode), 0.05, rel_tol=1e-9)

    def band(shaper: Shaper) -> float:
        ratios = np.linspace(0.5, 1.5, 2001)
        ok = [shaper.residual(Mode(2.45 * r, 0.27)) <= 0.05 + 1e-12 for r in ratios]
        inside = ratios[np.flatnonzero(ok)]
        return float(inside.max() - inside.min())

    assert band(ei) > 1.2 * band(zvd)


# --------------------------------------------------------------------------- identification


def test_with_the_swing_feedback_off_the_mode_is_the_held_pendulums():
    # A stiff position loop holds the pivot still: the payload swings at sqrt(g/l).
    mode = swing_mode(slung.Controller(swing_gain=0.0))
    assert math.isclose(mode.frequency, math.sqrt(9.81 / 1.0), rel_tol=0.01)
    assert mode.damping < 0.05


def test_the_default_shaper_is_tuned_to_the_default_loops_identified_mode():
    modes = identify_modes()
    assert len(modes) == 2 and modes[0].frequency < modes[1].frequency
    mode = modes[0]
    assert math.isclose(mode.frequency, MODE.frequency, rel_tol=0.005)
    assert abs(mode.damping - MODE.damping) < 0.005
    shipped_shaper = preset("step_shaped").reference.shaper
    assert (shipped_shaper.frequency, shipped_shaper.damping) == (MODE.frequency, MODE.damping)


def test_identification_refuses_bad_arguments():
    with pytest.raises(slung.ParameterError):
        identify_modes(order=1)
    with pytest.raises(slung.ParameterError):
        identify_modes(sample_period=0.0025)


# --------------------------------------------------------------------------- delivery


def test_delivery_needs_every_axis_in_its_band_and_the_payload_still():
    t = np.linspace(0, 10, 1001)
    position = np.zeros((t.size, 3))
    position[:, 0] = np.where(t < 4, 0.0, 2.0 - 0.03)  # 1.5 % short of a 2 m step from 4 s
    position[:, 1] = np.where(t < 5, 0.05, 0.01)  # a still axis: within 2 cm from 5 s
    swing = np.zeros((t.size, 2))
    swing[:, 1] = np.where(t < 6, math.radians(1.5), math.radians(0.5))
    args = ((0, 0, 0), (2, 0, 0))
    # The swing's band-edge crossing, between the samples at 5.99 s and 6 s.
    assert delivery_time(t, position, swing, *args) == pytest.approx(5.995)
    swing[-1, 0] = math.radians(1.5)  # not yet still at the end
    assert math.isnan(delivery_time(t, position, swing, *args))
    with pytest.raises(ValueError):
        delivery_time(t, position[:, :2], swing, *args)


# --------------------------------------------------------------------------- scenario files


def test_scenario_files_take_every_reference_kind(tmp_path):
    file = tmp_path / "circle.toml"
    file.write_text(
        'name = "circle"\ncontrollers = ["robust"]\n'
        '[reference]\nkind = "circle"\ncenter = [0.0, 0.0, 1.0]\nradius = 1.0\n'
        "period = 8.0\nyaw = 0.2\nramp = 3.0\n"
        "[initial]\nposition = [1.0, 0.0, 1.0]\neuler = [0.0, 0.0, 0.2]\n"
        "[settings]\nduration = 2.0\n"
    )
    sc = load_scenario(file)
    assert isinstance(sc.reference, Trajectory) and sc.reference.kind == "circle"
    assert sc.reference.fields["ramp"] == 3.0 and sc.reference.fields["phase"] == 0.0
    assert sc.legs[0].target == pytest.approx(sc.reference.final_position(2.0))
    result, _ = sc.run("robust")
    assert result.status == "ok"
    shaped = scenario_from_dict(
        {
            "reference": {
                "kind": "min_jerk",
                "times": [0.0, 3.0],
                "positions": [[0, 0, 0], [1, 0, 0]],
                "shaper": {"method": "zvd"},
            }
        }
    )
    assert shaped.reference.shaper == Shaper("zvd")
    assert shaped.legs[0].target == (1.0, 0.0, 0.0)
    bad = _outcome(lambda: scenario_from_dict({"reference": {"kind": "circle", "radius": 0}}, "f"))
    assert bad is not None and bad.startswith("f: reference.radius = 0")
    missing = _outcome(lambda: scenario_from_dict({"reference": {"kind": "min_snap"}}, "f"))
    assert missing is not None and "missing key reference.times" in missing


def test_step_shaped_is_the_papers_step_and_is_shipped():
    assert "step_shaped" in shipped()
    shaped, step = preset("step_shaped"), preset("step")
    ref = shaped.reference
    assert ref.kind == "profile" and ref.shaper is not None and ref.shaper.method == "zv"
    assert ref.fields["target"] == step.reference.positions[0]
    assert ref.fields["start"] == step.initial.position
    assert (shaped.initial, shaped.settings, shaped.plant) == (
        step.initial,
        step.settings,
        step.plant,
    )
    assert shaped.controller("robust") == step.controller("robust")
    assert (ref.fields["v_max"], ref.fields["a_max"]) == (
        slung.Controller().v_max,
        slung.Controller().a_max,
    )
    for name in ("robust", "adaptive"):
        result, _ = shaped.run(name, settings=slung.Settings(duration=8.0))
        assert result.status == "ok"


def test_step_shaped_meets_its_bar():
    """The bar of docs/references.md §4, measured by the benchmark-style check."""
    spec = importlib.util.spec_from_file_location("delivery", BENCHES / "delivery.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["delivery"] = module
    spec.loader.exec_module(module)
    figures = module.main([])
    assert figures["bar_met"], json.dumps(figures)
    # The paper's step reference, for comparison: the bar is beyond it.
    assert figures["step/robust"]["delivered_s"] > 6.0


def test_swing_aware_shapes_a_move_for_the_loops_identified_mode():
    control = slung.Controller(swing_gain=1.0)
    tr = Trajectory.swing_aware((0, 0, 0), (1, 0, 0), control, method="zvd", a_max=1.0)
    mode = swing_mode(control)
    assert tr.kind == "profile" and tr.fields["a_max"] == 1.0
    assert tr.shaper == Shaper("zvd", mode.frequency, mode.damping)
    # Usable wherever waypoints are: a batch runs it as simulate does.
    runs = [{"control": control, "reference": tr, "settings": slung.Settings(duration=0.5)}]
    (batched,) = slung.simulate_batch(runs)
    alone = slung.simulate(**runs[0])
    np.testing.assert_array_equal(batched.position, alone.position)
