"""The Python face of slung: parameter objects, simulate(), results, failures, threads."""

from __future__ import annotations

import math
import threading
import warnings

import numpy as np
import pytest

import slung
from slung import (
    Controller,
    Disturbance,
    DivergenceError,
    Initial,
    Limits,
    OpenLoop,
    Payload,
    Plant,
    Schedule,
    Settings,
    SimulationError,
    SimulationInterrupted,
    SlackCableError,
    SlackCableWarning,
    SwingSingularityError,
    Vehicle,
    Waypoints,
    _core,
    simulate,
)

HOVER_RPM = 29_700.0
HOVER = HOVER_RPM * math.pi / 30.0  # rad/s

PLANT_ARRAYS = {
    "time": (),
    "position": (3,),
    "velocity": (3,),
    "euler": (3,),
    "body_rate": (3,),
    "swing": (2,),
    "swing_rate": (2,),
    "payload_position": (3,),
    "tension": (),
}
CLOSED_LOOP_ARRAYS = {
    "reference": (3,),
    "reference_velocity": (3,),
    "reference_acceleration": (3,),
    "swing_feedback": (2,),
    "sliding": (6, 3),
    "z2d": (6,),
    "z3d": (6,),
    "w": (6,),
    "allocation_scale": (3,),
    "adaptive_gain": (6, 3),
    "adaptive_switching_gain": (6,),
}


def short(duration: float = 0.2, **kw) -> Settings:
    return Settings(duration=duration, **kw)


def expected_samples(steps: int, every: int) -> int:
    """Every `every`-th step from 0, plus the last step."""
    return len(range(0, steps + 1, every)) + (steps % every != 0)


def check_shapes(result, n_rotors: int, closed_loop: bool) -> None:
    n = len(result.time)
    widths = dict(PLANT_ARRAYS)
    widths.update(actuators=(3 * n_rotors,), u=(3 * n_rotors,), saturated=(3 * n_rotors,))
    if closed_loop:
        widths.update(CLOSED_LOOP_ARRAYS, u_requested=(3 * n_rotors,))
    assert set(result.arrays) == set(widths)
    for name, tail in widths.items():
        array = getattr(result, name)
        assert isinstance(array, np.ndarray), name
        assert array.shape == (n, *tail), (name, array.shape)
        assert array.dtype == (bool if name == "saturated" else np.float64), name
    assert set(result.arrays) <= set(result.units), set(result.arrays) - set(result.units)
    assert all(isinstance(u, str) and u for u in result.units.values())


# --------------------------------------------------------------------------- parameters
def test_version_is_set():
    assert isinstance(slung.__version__, str)
    assert slung.__version__ == _core.__version__
    assert slung.__version__[0].isdigit() and slung.__version__.count(".") >= 2


def test_vehicle_defaults_are_the_spec_table():
    v = Vehicle()
    assert v.mass == 5.0
    assert v.inertia == pytest.approx((2.07e-2, 2.07e-2, 4.14e-2), rel=1e-15)
    assert v.inertia[2] == pytest.approx(v.inertia[0] + v.inertia[1], rel=1e-15)
    assert v.k_f == 1.52e-6
    assert v.k_c == pytest.approx(0.016 * v.k_f, rel=1e-15)
    assert v.arm_length == 0.25
    assert v.n_rotors == 4
    assert v.drag == 0.25
    assert v.tilt is True


def test_payload_and_limit_defaults_are_the_spec_table():
    p = Payload()
    assert (p.mass, p.length, p.damping) == (1.0, 1.0, 0.1)
    lim = Limits()
    assert lim.tilt_max == pytest.approx(math.pi / 6, rel=1e-15)
    assert lim.tilt_rate_max == 10.0
    assert lim.omega_min == pytest.approx(0.2 * HOVER, rel=1e-12)
    assert lim.omega_max == pytest.approx(1.6 * HOVER, rel=1e-12)
    assert lim.omega_rate_max == 1e5
    assert Plant().gravity == 9.81
    assert slung.params.NOMINAL_HOVER_SPEED == pytest.approx(HOVER, rel=1e-12)


def test_settings_defaults():
    s = Settings()
    assert s.dt == 1e-3 and s.control_period == 1e-3 and s.log_every == 1
    assert s.duration == 20.0 and s.stop_on_slack is False


def test_hover_speed_matches_the_papers_29700_rpm():
    """docs/spec.md §2: 4 k_f w_h^2 = (M+m) g for w_h = 29,700 rpm, within 1e-3."""
    plant = Plant()
    w = plant.hover_speed
    v, p = plant.vehicle, plant.payload
    assert v.n_rotors * v.k_f * w**2 == pytest.approx((v.mass + p.mass) * plant.gravity, 1e-14)
    assert w == pytest.approx(HOVER, rel=1e-3)
    assert 4 * v.k_f * HOVER**2 == pytest.approx((v.mass + p.mass) * plant.gravity, rel=1e-3)


@pytest.mark.parametrize(
    "obj, fragments",
    [
        (Vehicle(), ["Vehicle(", "mass=5.0", "inertia=(0.0207, 0.0207, 0.0414)", "n_rotors=4"]),
        (Payload(), ["Payload(", "mass=1.0", "length=1.0", "damping=0.1"]),
        (Limits(), ["Limits(", "tilt_max=0.5235", "omega_max=4976.28"]),
        (Settings(), ["Settings(", "dt=0.001", "duration=20.0"]),
        (Initial(euler=(0.3, 0.4, 0.5)), ["Initial(", "euler=(0.3, 0.4, 0.5)"]),
        (Plant(), ["Plant(vehicle=Vehicle(", "payload=Payload(", "gravity=9.81"]),
    ],
)
def test_parameter_objects_have_a_readable_repr(obj, fragments):
    text = repr(obj)
    for fragment in fragments:
        assert fragment in text, (fragment, text)
    assert "object at 0x" not in text


def test_docstrings_give_units():
    assert "[kg]" in Vehicle.__doc__ and "[kg m^2]" in Vehicle.__doc__
    assert "[m]" in Payload.__doc__
    assert "[rad/s]" in Limits.__doc__ and "[rad/s^2]" in Limits.__doc__
    assert "[s]" in Settings.__doc__


def test_initial_state_helper_puts_actuators_at_trim():
    x = _core.initial_state({}, Initial(euler=(0.3, 0.4, 0.5), swing=(0.1, -0.2)).to_dict())
    n = 4
    assert x.shape == (17 + 3 * n,)
    np.testing.assert_allclose(x[17 : 17 + 2 * n], 0.0)
    np.testing.assert_allclose(x[17 + 2 * n :], Plant().hover_speed, rtol=1e-15)
    assert np.linalg.norm(x[6:10]) == pytest.approx(1.0, abs=1e-15)
    np.testing.assert_allclose(x[13:15], (0.1, -0.2))


# --------------------------------------------------------------------------- simulate
def test_open_loop_result_has_the_documented_arrays():
    r = simulate(settings=short(0.1))
    assert r.status == "ok"
    assert len(r.time) == 101 and r.steps == 100
    check_shapes(r, 4, closed_loop=False)
    np.testing.assert_allclose(r.time, np.arange(101) * 1e-3, atol=1e-15)
    assert r.t is r.time
    assert r.alpha.shape == r.beta.shape == r.rotor_speed.shape == (101, 4)
    assert "status='ok'" in repr(r) and "position(101, 3)" in repr(r)
    assert "final position" in r.summary()


def test_six_rotor_open_loop_shapes():
    r = simulate(Plant(vehicle=Vehicle(n_rotors=6)), settings=short(0.05))
    check_shapes(r, 6, closed_loop=False)


def test_closed_loop_result_has_the_controller_signals():
    r = simulate(control=Controller(), reference=Waypoints.hold((1.0, 0.0, 0.0)), settings=short())
    assert r.status == "ok"
    check_shapes(r, 4, closed_loop=True)
    np.testing.assert_allclose(r.reference, np.tile([1.0, 0.0, 0.0], (len(r.time), 1)))
    assert np.all(r.adaptive_gain == 0.0)  # robust controller: no adaptive states


def test_adaptive_closed_loop_reports_its_gains():
    r = simulate(
        control=Controller.adaptive_default(),
        reference=Waypoints.hold((1.0, 0.0, 0.0)),
        settings=short(),
    )
    check_shapes(r, 4, closed_loop=True)
    assert r.adaptive_gain[0].max() == 0.0 and r.adaptive_gain[-1].max() > 0.0


@pytest.mark.parametrize("every", [1, 7, 10, 1000, 5000])
def test_log_every_stride_gives_the_expected_samples(every):
    r = simulate(settings=short(1.0, log_every=every))
    assert r.steps == 1000
    assert len(r.time) == expected_samples(1000, every)
    assert r.time[0] == 0.0 and r.time[-1] == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(np.diff(r.time)[:-1], every * 1e-3, rtol=1e-9)


def test_log_stride_in_closed_loop():
    r = simulate(
        control=Controller(),
        reference=Waypoints.hold((0.5, 0.0, 0.0)),
        settings=short(0.2, log_every=20),
    )
    assert len(r.time) == expected_samples(200, 20) == 11
    check_shapes(r, 4, closed_loop=True)


def test_hover_trim_keeps_the_vehicle_in_place():
    r = simulate(initial=Initial(), settings=short(2.0, log_every=10))
    assert r.status == "ok" and r.slack_time is None
    assert np.abs(r.position).max() < 1e-9
    assert np.abs(r.velocity).max() < 1e-9
    assert np.abs(r.euler).max() < 1e-12 and np.abs(r.body_rate).max() < 1e-12
    assert np.abs(r.swing).max() < 1e-9
    np.testing.assert_allclose(
        r.payload_position, np.tile([0.0, 0.0, -1.0], (len(r.time), 1)), atol=1e-9
    )
    np.testing.assert_allclose(r.tension, 1.0 * 9.81, rtol=1e-12)
    np.testing.assert_allclose(r.rotor_speed, Plant().hover_speed, rtol=1e-15)
    assert not r.saturated.any()


def test_open_loop_schedule_moves_the_actuators():
    n = 4
    rates = np.zeros(3 * n)
    rates[2 * n :] = 100.0  # every rotor speeds up at 100 rad/s^2 from t = 0.1 s
    r = simulate(control=OpenLoop(Schedule([0.1], [rates])), settings=short(0.2))
    w0 = Plant().hover_speed
    np.testing.assert_allclose(r.rotor_speed[r.time <= 0.1], w0, rtol=1e-15)
    np.testing.assert_allclose(r.rotor_speed[-1], w0 + 100.0 * 0.1, rtol=1e-9)
    assert r.velocity[-1, 2] > 0.0  # more thrust: climbing


# --------------------------------------------------------------------------- progress
def test_progress_callable_sees_increasing_done():
    seen: list[tuple[int, int]] = []
    simulate(settings=short(1.0), progress=lambda done, total: seen.append((done, total)))
    assert len(seen) >= 10
    done = [d for d, _ in seen]
    assert all(b > a for a, b in zip(done, done[1:]))
    assert {t for _, t in seen} == {1000}
    assert done[-1] == 1000


def test_progress_returning_false_stops_the_run():
    seen: list[int] = []

    def stop_after_300(done: int, total: int) -> bool:
        seen.append(done)
        return done < 300

    with pytest.raises(SimulationInterrupted) as info:
        simulate(settings=short(1.0), progress=stop_after_300)
    err = info.value
    assert isinstance(err, SimulationError) and isinstance(err, slung.SlungError)
    assert err.time == pytest.approx(0.3)
    assert err.result is not None and err.result.time[-1] < 1.0
    assert seen[-1] == 300  # not called again after it asked to stop
    assert "interrupted" in str(err)


def test_progress_exception_propagates():
    def broken(done: int, total: int) -> bool:
        raise ZeroDivisionError("in the callback")

    with pytest.raises(ZeroDivisionError, match="in the callback"):
        simulate(settings=short(1.0), progress=broken)


def test_progress_true_draws_nothing_when_not_a_terminal(capsys):
    simulate(settings=short(0.05), progress=True)
    assert capsys.readouterr().err == ""


# --------------------------------------------------------------------------- slack cable
def push_down(newtons: float = 200.0) -> Disturbance:
    """A downward push on the vehicle from 0.5 to 0.6 s, far more than the rotors carry:
    the vehicle is pushed down faster than the payload falls."""
    return Disturbance(force=Schedule([0.5, 0.6], [[0.0, 0.0, -newtons], [0.0, 0.0, 0.0]]))


def test_slack_cable_is_flagged_and_warned():
    with pytest.warns(SlackCableWarning, match="slack at t = 0.5"):
        r = simulate(disturbance=push_down(), settings=short(1.0))
    assert r.status == "slack_cable"
    assert r.slack_time == pytest.approx(0.5)
    assert r.min_tension < 0.0
    assert r.tension[r.time < 0.5].min() > 0.0
    assert r.tension[(r.time >= 0.5) & (r.time < 0.6)].max() < 0.0
    assert r.time[-1] == pytest.approx(1.0)  # flagged, not stopped
    assert "slack" in r.summary()


def test_a_taut_run_does_not_warn():
    with warnings.catch_warnings():
        warnings.simplefilter("error", SlackCableWarning)
        r = simulate(disturbance=push_down(20.0), settings=short(1.0))
    assert r.status == "ok" and r.slack_time is None and r.min_tension > 0.0


def test_stop_on_slack_raises_with_time_and_result():
    with pytest.raises(SlackCableError) as info:
        simulate(disturbance=push_down(), settings=short(1.0, stop_on_slack=True))
    err = info.value
    assert err.time == pytest.approx(0.5)
    assert err.state == "tension" and err.value < 0.0
    assert err.result.status == "slack_cable"
    assert err.result.time[-1] == pytest.approx(0.5)
    assert err.result.tension[-1] < 0.0
    assert "t = 0.5000 s" in str(err)


# --------------------------------------------------------------------------- divergence
def spin_up() -> Disturbance:
    """A 10 N m roll torque: the body rate passes the 100 rad/s bound in ~0.2 s."""
    return Disturbance(torque=Schedule.constant([10.0, 0.0, 0.0]))


def test_divergence_raises_with_time_state_and_partial_result():
    with pytest.raises(DivergenceError) as info:
        simulate(disturbance=spin_up(), settings=short(2.0))
    err = info.value
    assert isinstance(err, SimulationError)
    assert 0.1 < err.time < 0.3
    assert err.state == "body_rate.x"
    assert abs(err.value) > Settings().max_body_rate
    r = err.result
    assert r.status == "diverged"
    assert 0 < len(r.time) < 2001
    assert r.time[-1] <= err.time
    check_shapes(r, 4, closed_loop=False)
    assert "body_rate.x" in str(err) and "t = 0." in str(err)


def test_swing_singularity_raises():
    with pytest.raises(SwingSingularityError) as info:
        simulate(initial=Initial(swing_rate=(0.0, 10.0)), settings=short(2.0))
    err = info.value
    assert err.state == "theta_y"
    assert abs(err.value) > math.radians(89.0)
    assert 0.0 < err.time < 2.0
    assert err.result.status == "diverged"
    assert np.abs(err.result.swing[:, 1]).max() < math.pi / 2
    assert "90 deg" in str(err)


def test_raise_on_failure_false_returns_the_partial_result():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SlackCableWarning)
        r = simulate(disturbance=spin_up(), settings=short(2.0), raise_on_failure=False)
    assert r.status == "diverged"
    assert r.failure is not None and r.failure["kind"] == "DivergenceError"
    assert r.failure["state"] == "body_rate.x" and 0.1 < r.failure["time"] < 0.3
    assert r.time[-1] < 0.3
    assert "failure:" in r.summary()


# --------------------------------------------------------------------------- GIL
def test_the_gil_is_released_during_simulate():
    """A Python thread runs while the Rust loop runs.

    The progress callback is a builtin (``dict.__setitem__``): calling it runs no Python
    bytecode, so the main thread never offers the GIL to other threads during the run
    except where the core releases it. The counting thread records how many progress
    calls it has seen; if the GIL were held for the whole run it could only ever see 0
    (before) or all of them (after), never a number in between.
    """
    calls: dict[int, int] = {}
    seen: set[int] = set()
    stop = threading.Event()
    counts = [0]

    def watch() -> None:
        while not stop.is_set():
            seen.add(len(calls))
            counts[0] += 1

    config = {
        "controller": {"kind": "open_loop"},
        "settings": {"duration": 20.0, "dt": 1e-4, "control_period": 1e-4, "log_every": 10**6},
    }
    watcher = threading.Thread(target=watch, daemon=True)
    watcher.start()
    try:
        raw = _core.simulate(config, calls.__setitem__)
    finally:
        stop.set()
        watcher.join()
    assert raw["steps"] == 200_000 and raw["error"] is None
    final = len(calls)
    assert final >= 50
    between = {n for n in seen if 0 < n < final}
    assert between, f"the watcher only saw {sorted(seen)} of {final} progress calls"
    assert counts[0] > 0
