"""Tests for slung.metrics: MATLAB stepinfo semantics, python-control agreement, swing stats,
the delivered time and the control effort."""

import math

import numpy as np
import pytest

from slung.metrics import (
    STEP_INFO_KEYS,
    control_effort,
    delivery_time,
    min_value,
    saturation_fraction,
    step_info,
    swing_stats,
    total_variation,
    tracking_rms,
)


@pytest.fixture(scope="module")
def ct():
    return pytest.importorskip("control")


def step_response(ct, num, den, t_end, dt):
    t = np.arange(0.0, t_end + dt / 2, dt)
    return t, np.asarray(ct.step_response(ct.tf(num, den), t).outputs, dtype=float)


# --------------------------------------------------------------------------- MATLAB example

# MATLAB's documented example (R2021b+ doc "Numeric Values of Time-Domain System
# Characteristics"): stepinfo(tf([8 18 32],[1 6 14 24])).
MATLAB = {
    "RiseTime": 0.2087,
    "TransientTime": 3.4972,
    "SettlingTime": 3.4972,
    "SettlingMin": 1.1956,
    "SettlingMax": 1.6871,
    "Overshoot": 26.5302,
    "Undershoot": 0.0,
    "Peak": 1.6871,
    "PeakTime": 0.5987,
}
MATLAB_NUM, MATLAB_DEN = [8, 18, 32], [1, 6, 14, 24]


def test_matlab_example_fine_grid(ct):
    """On a 1e-4 s grid the interpolated times match MATLAB to its printed 4 decimals.

    Tolerances: RiseTime, TransientTime, SettlingTime 1e-4 s (display rounding 5e-5 plus
    interpolation on our grid). MATLAB's Peak, PeakTime and Overshoot are values *at a sample*
    of MATLAB's own step grid (about 0.023 s apart), which falls 0.009 s before the true peak
    at 0.6079 s; a peak sampled on a grid of spacing h is missed by at most h/2 in time and
    c*(h/2)^2 in value (c ~ 2.1 s^-2 here). With h = 0.023 s: PeakTime 0.012 s, Peak 3e-4,
    Overshoot 0.02 percentage points (= 100 * 3e-4 / 4/3).
    """
    t, y = step_response(ct, MATLAB_NUM, MATLAB_DEN, 10.0, 1e-4)
    s = step_info(t, y, y_init=0.0, y_final=4 / 3)
    assert s["band_mode"] == "relative"
    assert s["RiseTime"] == pytest.approx(MATLAB["RiseTime"], abs=1e-4)
    assert s["TransientTime"] == pytest.approx(MATLAB["TransientTime"], abs=1e-4)
    assert s["SettlingTime"] == pytest.approx(MATLAB["SettlingTime"], abs=1e-4)
    assert s["SettlingMin"] == pytest.approx(MATLAB["SettlingMin"], abs=1e-4)
    assert s["Undershoot"] == 0.0
    assert s["Peak"] == pytest.approx(MATLAB["Peak"], abs=3e-4)
    assert s["SettlingMax"] == pytest.approx(MATLAB["SettlingMax"], abs=3e-4)
    assert s["Overshoot"] == pytest.approx(MATLAB["Overshoot"], abs=0.02)
    assert s["PeakTime"] == pytest.approx(MATLAB["PeakTime"], abs=0.012)


def test_matlab_example_on_matlab_like_grid(ct):
    """On a grid through MATLAB's PeakTime sample (h = 0.5987/26 s), every figure matches.

    This also shows that MATLAB interpolates the rise and settling crossings: without
    interpolation (python-control) this coarse grid gives RiseTime 0.2072 and SettlingTime
    3.5001. Tolerance 2e-4 on every figure (display rounding plus the unknown exact grid).
    """
    t = np.arange(0.0, 10.0, 0.5987 / 26)
    y = np.asarray(ct.step_response(ct.tf(MATLAB_NUM, MATLAB_DEN), t).outputs, dtype=float)
    s = step_info(t, y, y_init=0.0, y_final=4 / 3)
    for key in STEP_INFO_KEYS:
        assert s[key] == pytest.approx(MATLAB[key], abs=2e-4), key


# --------------------------------------------------------------------------- python-control

SYSTEMS = {
    "first_order": ([1.0], [1.0, 1.0], 12.0),
    "underdamped": ([4.0], [1.0, 1.2, 4.0], 20.0),  # wn = 2, zeta = 0.3
    "nonminimum_phase": ([-1.0, 1.0], [1.0, 1.0, 1.0], 30.0),  # undershoot
}
DT = 1e-3


@pytest.mark.parametrize("name", SYSTEMS)
@pytest.mark.parametrize("gain", [1.0, -2.5])
def test_agrees_with_python_control(ct, name, gain):
    """Every key both define agrees: values exactly, times within one sample (DT).

    python-control takes the first sample past each rise level and the first sample after
    the last one outside the band; this module interpolates, so times differ by < DT.
    """
    num, den, t_end = SYSTEMS[name]
    t, y = step_response(ct, num, den, t_end, DT)
    y = gain * y
    ref = ct.step_info(y, t)  # python-control: y_init = 0, y_final = y[-1]
    s = step_info(t, y, y_init=0.0)
    for key in ("RiseTime", "SettlingTime"):
        assert abs(s[key] - ref[key]) < DT, key
    assert s["SettlingTime"] <= ref["SettlingTime"]
    for key in ("SettlingMin", "SettlingMax", "Overshoot", "Undershoot", "Peak", "PeakTime"):
        assert s[key] == pytest.approx(ref[key], rel=1e-9, abs=1e-12), key
    if name == "nonminimum_phase":
        assert s["Undershoot"] > 20.0
    if name == "underdamped":  # closed form 100 exp(-zeta pi / sqrt(1 - zeta^2)) for y_final = gain
        exact = step_info(t, y, y_init=0.0, y_final=gain)["Overshoot"]
        assert exact == pytest.approx(100 * math.exp(-0.3 * math.pi / math.sqrt(0.91)), abs=1e-4)


def test_first_order_closed_form():
    """1 - exp(-t): RiseTime ln(9), SettlingTime ln(50), no overshoot; TransientTime = same."""
    t = np.linspace(0.0, 20.0, 200001)
    y = 1.0 - np.exp(-t)
    s = step_info(t, y, y_final=1.0)
    assert s["RiseTime"] == pytest.approx(math.log(9.0), abs=1e-6)
    assert s["SettlingTime"] == pytest.approx(math.log(50.0), abs=1e-6)
    assert s["TransientTime"] == pytest.approx(math.log(50.0), abs=1e-6)  # emax = 1 = |d|
    assert s["Overshoot"] == 0.0 and s["Undershoot"] == 0.0
    assert s["Peak"] == pytest.approx(1.0 - math.exp(-20.0))


# --------------------------------------------------------------------------- negative steps


def test_negative_step_mirrors_positive(ct):
    """A step from 5 down to 5 - 2*g gives the same times and percentages as 0 -> g."""
    t, y = step_response(ct, [-1.0, 1.0], [1.0, 1.0, 1.0], 30.0, DT)  # overshoot and undershoot
    up = step_info(t, y, y_init=0.0, y_final=1.0)
    down = step_info(t, 5.0 - 2.0 * y, y_init=5.0, y_final=3.0)
    for key in ("RiseTime", "TransientTime", "SettlingTime", "Overshoot", "Undershoot", "PeakTime"):
        assert down[key] == pytest.approx(up[key], rel=1e-9), key
    assert down["Peak"] == pytest.approx(2.0 * up["Peak"])
    assert down["SettlingMin"] == pytest.approx(5.0 - 2.0 * up["SettlingMax"])
    assert down["SettlingMax"] == pytest.approx(5.0 - 2.0 * up["SettlingMin"])
    assert up["Overshoot"] > 0.0 and up["Undershoot"] > 0.0


def test_defaults_are_first_and_last_sample():
    t = np.linspace(0.0, 10.0, 1001)
    y = 2.0 + 3.0 * (1.0 - np.exp(-t))
    assert step_info(t, y) == step_info(t, y, y_init=y[0], y_final=y[-1])


# --------------------------------------------------------------------------- never settles


def test_never_settles_gives_nan():
    """Sustained oscillation: last sample outside both bands -> NaN (MATLAB's behaviour)."""
    t = np.linspace(0.0, 10.0, 1001)
    y = 1.0 + 0.5 * np.cos(2 * np.pi * t)  # y[-1] = 1.5
    s = step_info(t, y, y_init=0.0, y_final=1.0)
    assert math.isnan(s["SettlingTime"]) and math.isnan(s["TransientTime"])
    assert s["Overshoot"] == pytest.approx(50.0)


def test_never_rises_gives_nan():
    """A ramp that stops at half the target: no RiseTime, SettlingMin/Max, SettlingTime."""
    t = np.linspace(0.0, 10.0, 101)
    s = step_info(t, 0.05 * t, y_init=0.0, y_final=1.0)
    for key in ("RiseTime", "SettlingTime", "SettlingMin", "SettlingMax"):
        assert math.isnan(s[key]), key
    assert s["Undershoot"] == 0.0 and s["Overshoot"] == 0.0


def test_settled_from_the_start():
    """Pure gain: every sample is already in the band -> settled at t[0], RiseTime 0."""
    t = np.linspace(1.0, 2.0, 11)
    s = step_info(t, np.ones_like(t), y_init=0.0)
    assert s["SettlingTime"] == 1.0 and s["TransientTime"] == 1.0 and s["RiseTime"] == 0.0


def test_settling_crossing_is_interpolated():
    """Last outside sample at t=1 (error 0.1), next at t=2 (error 0): band 0.02 is at t=1.8."""
    t = np.array([0.0, 1.0, 2.0, 3.0])
    y = np.array([0.0, 1.1, 1.0, 1.0])
    s = step_info(t, y, y_final=1.0)
    assert s["SettlingTime"] == pytest.approx(1.8)
    assert s["RiseTime"] == pytest.approx((0.9 - 0.1) / 1.1)


# --------------------------------------------------------------------------- absolute band


def test_absolute_band_when_final_equals_initial():
    """A swing-like signal that returns to 0: settles (|y| <= band) after a known time."""
    t = np.linspace(0.0, 10.0, 100001)
    y = 0.3 * np.exp(-t) * np.sin(2 * np.pi * t)
    s = step_info(t, y, y_init=0.0, y_final=0.0, abs_band=0.01)
    assert s["band_mode"] == "absolute"
    for key in ("RiseTime", "Overshoot", "Undershoot"):
        assert math.isnan(s[key]), key
    # the last time |y| = 0.01 lies where the envelope 0.3*exp(-t) is just above 0.01
    inside = np.abs(y) <= 0.01
    last_out = np.flatnonzero(~inside)[-1]
    assert t[last_out] <= s["SettlingTime"] <= t[last_out + 1]
    assert s["SettlingTime"] == s["TransientTime"]
    assert s["SettlingTime"] < math.log(0.3 / 0.01)
    assert s["SettlingMax"] == pytest.approx(y.max()) and s["SettlingMin"] == pytest.approx(y.min())
    assert s["Peak"] == pytest.approx(np.abs(y).max())
    assert s["PeakTime"] == pytest.approx(t[np.argmax(np.abs(y))])


def test_absolute_band_with_a_real_step():
    """abs_band with y_final != y_init: band is absolute, relative figures still defined."""
    t = np.linspace(0.0, 20.0, 200001)
    y = 1.0 - np.exp(-t)
    s = step_info(t, y, y_final=1.0, abs_band=0.05)
    assert s["band_mode"] == "absolute"
    assert s["SettlingTime"] == pytest.approx(math.log(20.0), abs=1e-6)
    assert s["RiseTime"] == pytest.approx(math.log(9.0), abs=1e-6)


def test_absolute_band_never_settles():
    t = np.linspace(0.0, 1.0, 11)
    s = step_info(t, 0.1 * np.ones_like(t), y_init=0.0, y_final=0.0, abs_band=0.05)
    assert math.isnan(s["SettlingTime"])


def test_keys_are_matlabs():
    t = np.linspace(0.0, 1.0, 11)
    s = step_info(t, t)
    assert tuple(s) == STEP_INFO_KEYS + ("band_mode",)
    assert all(isinstance(s[k], float) for k in STEP_INFO_KEYS)


# --------------------------------------------------------------------------- validation

T4 = np.array([0.0, 1.0, 2.0, 3.0])
Y4 = np.array([0.0, 0.5, 1.0, 1.0])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"t": T4[:3]}, "same length"),
        ({"t": T4.reshape(2, 2), "y": Y4.reshape(2, 2)}, "t must be 1-D"),
        ({"y": Y4.reshape(4, 1)}, "y must be 1-D"),
        ({"t": [0.0], "y": [1.0]}, "at least 2"),
        ({"t": [0.0, 1.0, 1.0, 2.0]}, "t must be strictly increasing"),
        ({"t": [0.0, 2.0, 1.0, 3.0]}, "t must be strictly increasing"),
        ({"y": [0.0, np.nan, 1.0, 1.0]}, "y must be finite"),
        ({"t": [0.0, 1.0, np.inf, 3.0]}, "t must be finite"),
        ({"y_final": np.nan}, "y_final must be finite"),
        ({"y_init": "a"}, "y_init must be a real number"),
        ({"y_init": 1.0}, "abs_band is required"),
        ({"abs_band": 0.0}, "abs_band must be > 0"),
        ({"settling_threshold": 0.0}, "settling_threshold"),
        ({"settling_threshold": 1.5}, "settling_threshold"),
        ({"rise_limits": (0.9, 0.1)}, "rise_limits"),
        ({"rise_limits": (0.1,)}, "rise_limits"),
    ],
)
def test_step_info_validation(kwargs, match):
    args = {"t": T4, "y": Y4, **kwargs}
    with pytest.raises(ValueError, match=match):
        step_info(args.pop("t"), args.pop("y"), **args)


# --------------------------------------------------------------------------- swing and others


def test_swing_stats_hand_computed():
    t = np.array([0.0, 1.0, 2.0, 3.0])
    tx = np.radians([0.0, 10.0, -20.0, 5.0])
    ty = np.radians([1.0, -1.0, 1.0, -1.0])
    s = swing_stats(t, tx, ty, t_arrive=1.5)
    assert s["max"] == pytest.approx([20.0, 1.0])
    assert s["mean"] == pytest.approx([8.75, 1.0])
    assert s["rms"] == pytest.approx([math.sqrt(131.25), 1.0])
    assert s["residual"] == pytest.approx([20.0, 1.0])
    assert swing_stats(t, tx, ty, t_arrive=2.5)["residual"] == pytest.approx([5.0, 1.0])
    assert swing_stats(t, tx, ty, t_arrive=2.0)["residual"] == pytest.approx([20.0, 1.0])
    for t_arrive in (None, 3.5, float("nan")):
        r = swing_stats(t, tx, ty, t_arrive=t_arrive)["residual"]
        assert all(math.isnan(v) for v in r)


def test_swing_stats_validation():
    with pytest.raises(ValueError, match="theta_y"):
        swing_stats([0.0, 1.0], [0.0, 0.1], [0.0])
    with pytest.raises(ValueError, match="theta_x must be finite"):
        swing_stats([0.0, 1.0], [0.0, np.nan], [0.0, 0.0])


def test_tracking_rms():
    t = np.array([0.0, 1.0, 2.0])
    assert tracking_rms(t, [1.0, 2.0, 3.0], [1.0, 1.0, 1.0]) == pytest.approx(math.sqrt(5 / 3))
    y = np.array([[3.0, 4.0], [0.0, 0.0], [0.0, 0.0]])
    assert tracking_rms(t, y, np.zeros_like(y)) == pytest.approx(math.sqrt(25 / 3))
    with pytest.raises(ValueError, match="same shape"):
        tracking_rms(t, [1.0, 2.0, 3.0], [1.0, 2.0])
    with pytest.raises(ValueError, match="N = len"):
        tracking_rms(t[:2], [1.0, 2.0, 3.0], [1.0, 2.0, 3.0])


def test_total_variation():
    assert total_variation([0.0, 1.0, 0.0, 1.0]) == 3.0
    assert total_variation([[0.0, 0.0], [1.0, -2.0], [0.0, -2.0]]) == 4.0
    assert total_variation([[5.0, 6.0]]) == 0.0
    with pytest.raises(ValueError, match="u must be finite"):
        total_variation([0.0, np.nan])


def test_saturation_fraction():
    assert saturation_fraction([0, 1, 1, 0]) == 0.5
    assert (
        saturation_fraction([[False, False], [True, False], [False, True], [False, False]]) == 0.5
    )
    assert saturation_fraction(np.zeros((3, 4))) == 0.0
    with pytest.raises(ValueError, match="flags"):
        saturation_fraction(np.zeros((2, 2, 2)))


def test_min_value():
    assert min_value([3.0, 1.5, 2.0]) == 1.5
    with pytest.raises(ValueError, match="x must be finite"):
        min_value([1.0, np.nan])


# --------------------------------------------------------------------------- delivery, effort


def _delivery(t):
    """x steps 0 -> 3 m as 3 (1 - e^-t); y, z stay at 1 m and 0 (y wobbles by 1 cm);
    theta_x = 5 deg e^(-t/2), theta_y = -3 deg e^(-t/4)."""
    position = np.stack([3 * (1 - np.exp(-t)), 1 + 0.01 * np.sin(t), 0 * t], axis=1)
    swing = np.radians(np.stack([5 * np.exp(-t / 2), -3 * np.exp(-t / 4)], axis=1))
    return position, swing


def test_delivery_time_is_the_last_condition_to_hold_for_good():
    t = np.linspace(0.0, 10.0, 100_001)
    position, swing = _delivery(t)
    move = ((0.0, 1.0, 0.0), (3.0, 1.0, 0.0))
    kw = {"position_band": 0.02, "swing_band_deg": 1.0}
    # x within 2 % of its 3 m step from ln 50; y inside its 2 cm band throughout; theta_x
    # below 1 deg from 2 ln 5, theta_y from 4 ln 3: the delivery is done at 4 ln 3.
    assert delivery_time(t, position, swing, *move, **kw) == pytest.approx(
        4 * math.log(3), abs=1e-7
    )
    # A tighter swing band: theta_y below 0.5 deg from 4 ln 6.
    tight = {**kw, "swing_band_deg": 0.5}
    assert delivery_time(t, position, swing, *move, **tight) == pytest.approx(
        4 * math.log(6), abs=1e-7
    )
    # A still swing: the position decides, at ln 50 (step_info's SettlingTime).
    still = np.zeros_like(swing)
    x_settles = step_info(t, position[:, 0], y_init=0.0, y_final=3.0)["SettlingTime"]
    got = delivery_time(t, position, still, *move, **kw)
    assert got == pytest.approx(math.log(50), abs=1e-7) and got == x_settles
    # A y band narrower than its 1 cm wobble, or a swing that never settles: never.
    narrow = {**kw, "position_band": 0.005}
    assert math.isnan(delivery_time(t, position, swing, *move, **narrow))
    assert math.isnan(delivery_time(t, position, swing + 0.1, *move, **kw))


def test_delivery_time_validation():
    t = np.linspace(0.0, 1.0, 11)
    position, swing = _delivery(t)
    with pytest.raises(ValueError, match="position must be"):
        delivery_time(t, position[:, :2], swing, (0, 1, 0), (3, 1, 0))
    with pytest.raises(ValueError, match="finite"):
        delivery_time(t, position * np.nan, swing, (0, 1, 0), (3, 1, 0))


def test_control_effort_is_the_rms_of_rates_relative_to_their_limits():
    u = np.array([[5.0, 5e4, 7.0], [0.0, -1e5, 7.0]])
    limits = np.array([10.0, 1e5, 0.0])  # the third actuator is fixed: left out
    expected = math.sqrt(((0.5**2 + 0.5**2) + (0.0 + 1.0)) / 2)
    assert control_effort(u, limits) == pytest.approx(expected, rel=1e-15)
    assert control_effort(np.zeros((3, 3)), limits) == 0.0
    with pytest.raises(ValueError):
        control_effort(u, limits[:2])
