"""The air and the cable (docs/model.md §4, §8): wind models and what a run sees of them,
Dryden turbulence against the model's variance and autocorrelation (statistically and
exactly), the steady-wind hold, the cable that goes slack in ``slack_recovery``, and the
scenario files' ``[wind]`` table."""

from __future__ import annotations

import math

import numpy as np
import pytest

import slung
from slung import _core
from slung.scenarios import load_scenario, preset
from slung.wind import AIRSPEED_FLOOR, SAMPLE_STEP, low_altitude_turbulence

FOOT = 0.3048


def _run(wind, duration=1.0, plant=None, **kwargs):
    return slung.simulate(
        plant or slung.Plant(payload=slung.Payload(drag_area=0.05)),
        slung.Controller(),
        reference=(0, 0, 1),
        settings=slung.Settings(duration=duration),
        wind=wind,
        **kwargs,
    )


# --------------------------------------------------------------------------- wind models


def test_a_run_sees_exactly_the_winds_velocities():
    """Whatever the model, the logged wind is ``Wind.velocities`` at the sample times."""
    for wind in (
        slung.Wind.constant((3.0, -1.0, 0.5)),
        slung.Wind.gust(amplitude=(4.0, 0.0, -1.0), start=0.2, duration=0.5),
        slung.Wind.dryden((5.0, 0.0, 0.0), sigma=(1.5, 1.5, 0.75), seed=4),
    ):
        result = _run(wind)
        assert result.units["wind"] == "m/s" and result.labels["wind"] == ["x", "y", "z"]
        np.testing.assert_array_equal(result.wind, wind.velocities(result.t))
    assert "wind" not in _run(None).arrays


def test_the_gust_is_one_minus_cosine():
    amplitude, start, duration = np.array([4.0, -2.0, 1.0]), 1.0, 0.8
    gust = slung.Wind.gust(amplitude=tuple(amplitude), start=start, duration=duration)
    t = np.array([0.0, 0.99, 1.0, 1.4, 1.8, 1.81, 5.0])
    w = gust.velocities(t)
    np.testing.assert_array_equal(w[[0, 1, 2, 4, 5, 6]], 0.0)
    np.testing.assert_allclose(w[3], amplitude, rtol=1e-15)
    # Between its samples the schedule is linear: within (pi dt / T)^2 / 8 of the shape.
    t = np.linspace(start, start + duration, 1001)
    shape = 0.5 * (1 - np.cos(2 * np.pi * (t - start) / duration))
    error = np.abs(gust.velocities(t) - shape[:, None] * amplitude).max()
    assert error < 1.2 * np.abs(amplitude).max() * (np.pi * SAMPLE_STEP / duration) ** 2 / 2


def test_the_same_seed_gives_the_identical_field_and_a_longer_run_extends_it():
    make = lambda seed: slung.Wind.dryden((5.0, 2.0, 0.0), intensity="severe", seed=seed)  # noqa: E731
    t = np.arange(0.0, 30.0, 0.0137)
    a, b = make(7).velocities(t), make(7).velocities(t)
    np.testing.assert_array_equal(a, b)
    assert np.abs(a - make(8).velocities(t)).max() > 0.5
    # A horizon 10x longer draws the same numbers first: the same field where both run.
    longer = make(7).velocities(np.append(t, 300.0))[:-1]
    np.testing.assert_array_equal(a, longer)
    short = make(7).schedule(30.0)["values"]
    np.testing.assert_array_equal(short, make(7).schedule(300.0)["values"][: len(short)])


def test_the_presets_are_mil_f_8785c_low_altitude():
    # At 1000 ft the low-altitude model meets the isotropic one: L = 1000 ft for all
    # three, sigma_u = sigma_v = sigma_w = 0.1 W20.
    sigma, length = low_altitude_turbulence(1000 * FOOT, "moderate")
    np.testing.assert_allclose(length, [1000 * FOOT] * 3, rtol=1e-12)
    np.testing.assert_allclose(sigma, [0.1 * 30 * 1852 / 3600] * 3, rtol=1e-12)
    # At 10 ft, L_w = h and the horizontal scales and intensities are larger.
    sigma, length = low_altitude_turbulence(10 * FOOT, "light")
    assert length[2] == pytest.approx(10 * FOOT) and length[0] > 7 * length[2]
    assert sigma[2] == pytest.approx(0.1 * 15 * 1852 / 3600) and sigma[0] > 1.9 * sigma[2]
    # Outside 10..1000 ft the altitude is clamped; intensities scale with W20.
    assert low_altitude_turbulence(0.0, "light") == low_altitude_turbulence(10 * FOOT, "light")
    assert low_altitude_turbulence(1e4, "light") == low_altitude_turbulence(1000 * FOOT, "light")
    light, severe = (low_altitude_turbulence(30.0, k)[0] for k in ("light", "severe"))
    np.testing.assert_allclose(np.array(severe) / np.array(light), 3.0)


def test_the_airspeed_is_the_mean_winds_with_a_floor():
    assert slung.Wind.dryden((3.0, 4.0, 0.0)).turbulence()[2] == 5.0
    assert slung.Wind.dryden().turbulence()[2] == AIRSPEED_FLOOR
    assert slung.Wind.dryden((0.1, 0.0, 0.0), airspeed=12.0).turbulence()[2] == 12.0


def test_the_components_lie_along_the_mean_winds_axes():
    """Longitudinal along the mean's horizontal direction, lateral to its left, vertical
    up: with distinct intensities, each axis carries its own."""
    mean = np.array([3.0, 4.0, 1.0])
    sigma = np.array([2.0, 1.0, 0.5])
    wind = slung.Wind.dryden(tuple(mean), sigma=tuple(sigma), length_scale=(5.0, 5.0, 5.0))
    w = wind.schedule(2000.0)["values"] - mean
    along = np.array([0.6, 0.8, 0.0])
    axes = np.array([along, np.cross([0, 0, 1], along), [0, 0, 1]])
    parts = w @ axes.T
    np.testing.assert_allclose(parts.std(axis=0), sigma, rtol=0.05)
    assert abs(np.corrcoef(parts.T)[0, 1]) < 0.05 and abs(np.corrcoef(parts.T)[0, 2]) < 0.05


@pytest.mark.parametrize(
    "make, parameter",
    [
        (lambda: slung.Wind.dryden(sigma=(1, 1, 1), intensity="light"), "wind.intensity"),
        (lambda: slung.Wind.dryden(intensity="gale"), "wind.intensity"),
        (lambda: slung.Wind.dryden(sigma=(1, -1, 1)), "wind.sigma"),
        (lambda: slung.Wind.dryden(length_scale=(1, 0, 1)), "wind.length_scale"),
        (lambda: slung.Wind.dryden(airspeed=0.0), "wind.airspeed"),
        (lambda: slung.Wind.dryden(seed=-1), "wind.seed"),
        (lambda: slung.Wind.constant((1.0, math.nan, 0.0)), "wind.mean"),
        (lambda: slung.Wind.constant((1.0, 2.0)), "wind.mean"),
        (lambda: slung.Wind.gust(amplitude=(1, 0, 0), start=0.0, duration=0.0), "wind.duration"),
    ],
)
def test_bad_wind_parameters_are_named(make, parameter):
    with pytest.raises(slung.ParameterError) as err:
        make()
    assert err.value.parameter == parameter


def test_the_wind_schedule_counts_in_the_memory_bound():
    config = slung.sim.run_config(settings=slung.Settings(duration=20.0))
    still = _core.validate_config(config)["memory_bytes"]
    config["wind"] = slung.Wind.dryden().schedule(20.0)
    rows = len(config["wind"]["times"])
    # The schedule (a time and 3 values per row) and the logged wind (3 values a sample).
    logged = 3 * 20_001
    assert _core.validate_config(config)["memory_bytes"] - still == 8 * (4 * rows + logged)


# --------------------------------------------------------------------------- Dryden statistics


def _dryden_autocorrelation(form: str, sigma: float, lag: np.ndarray, length: float, v: float):
    """The model's R(tau): sigma^2 e^(-V tau / L) (longitudinal), times (1 - V tau / 2L)
    (lateral, vertical)."""
    x = v * lag / length
    return sigma**2 * np.exp(-x) * (1.0 if form == "longitudinal" else 1.0 - x / 2)


@pytest.mark.parametrize("form", ["longitudinal", "transverse"])
def test_the_discrete_filters_have_the_models_variance_and_autocorrelation_exactly(form):
    """Deterministic: the stationary covariance P of the core's discrete filter (solved
    here from its coefficients, P = Phi P Phi^T + G G^T) gives C P C^T = sigma^2 and
    C Phi^k P C^T = R(k h) at every lag; its first state is drawn from that P."""
    for sigma, length, airspeed in [(1.5, 200.0, 10.0), (0.75, 3.048, 5.0), (2.0, 50.0, 1.0)]:
        f = _core.dryden_filter(form, sigma, length, airspeed, SAMPLE_STEP)
        n = f["dim"]
        phi = np.array(f["transition"])[:n, :n]
        gain = np.array(f["noise_gain"])[:n, :n]
        c = np.array(f["output"])[:n]
        q = gain @ gain.T
        p = np.linalg.solve(np.eye(n * n) - np.kron(phi, phi), q.reshape(-1)).reshape(n, n)
        initial = np.array(f["initial_gain"])[:n, :n]
        np.testing.assert_allclose(initial @ initial.T, p, rtol=1e-9)
        lags = np.array([0, 1, 7, 100, round(length / airspeed / SAMPLE_STEP), 5000])
        got = [c @ np.linalg.matrix_power(phi, int(k)) @ p @ c for k in lags]
        want = _dryden_autocorrelation(form, sigma, lags * SAMPLE_STEP, length, airspeed)
        np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-12 * sigma**2)


def test_the_autocorrelations_are_the_fourier_pairs_of_the_mil_f_8785c_spectra():
    """The one-sided PSDs of MIL-F-8785C, integrated against cos(omega tau), give the
    R(tau) the filters reproduce."""
    integrate = pytest.importorskip("scipy.integrate")
    sigma, length, v = 1.3, 40.0, 8.0

    def longitudinal(w):
        return sigma**2 * 2 * length / (math.pi * v) / (1 + (length * w / v) ** 2)

    def transverse(w):
        x = (length * w / v) ** 2
        return sigma**2 * length / (math.pi * v) * (1 + 3 * x) / (1 + x) ** 2

    for form, psd in (("longitudinal", longitudinal), ("transverse", transverse)):
        total = integrate.quad(psd, 0, np.inf)[0]
        assert total == pytest.approx(sigma**2, rel=1e-8)
        for tau in (0.5, 5.0, 12.0):
            r = integrate.quad(psd, 0, np.inf, weight="cos", wvar=tau)[0]
            want = _dryden_autocorrelation(form, sigma, tau, length, v)
            assert r == pytest.approx(want, rel=1e-6)


def test_dryden_variance_and_autocorrelation_over_many_seeds():
    """The bar at a smaller size: the longitudinal component at V = 10 m/s, sigma_u = 1.5
    m/s, L_u = 200 m (and the lateral and vertical ones with their own R), pooled over 16
    seeds x 3600 s (the bar: 50 seeds, 5 % and 15 %; here the tolerances grow with
    sqrt(50/16) to 9 % and 27 %, about 3.4 and 4.4 standard errors). The sample variance
    is biased low by ~2 L/(V T) = 1 % (the sample mean is removed)."""
    v, duration, seeds = 10.0, 3600.0, 16
    sigma = np.array([1.5, 1.2, 0.8])
    length = np.array([200.0, 150.0, 60.0])
    lags = np.round(length / v / SAMPLE_STEP).astype(int)
    variance, correlation = [], []
    for seed in range(seeds):
        wind = slung.Wind.dryden(
            (v, 0.0, 0.0), sigma=tuple(sigma), length_scale=tuple(length), seed=seed
        )
        # The values at the schedule's samples are what a run sees there.
        w = wind.schedule(duration)["values"][:-1] - [v, 0.0, 0.0]
        w -= w.mean(axis=0)
        variance.append(w.var(axis=0))
        correlation.append([np.mean(w[:-k, i] * w[k:, i]) for i, k in enumerate(lags)])
    variance = np.mean(variance, axis=0) / sigma**2 - 1
    expected = np.exp(-1.0) * np.array([1.0, 0.5, 0.5])
    correlation = np.mean(correlation, axis=0) / (sigma**2 * expected) - 1
    print("relative errors: variance", variance, "R(L/V)", correlation)
    assert np.all(np.abs(variance) < 0.09), variance
    assert np.all(np.abs(correlation) < 0.27), correlation


# --------------------------------------------------------------------------- steady wind


def _hold_in_steady_wind(plant, control):
    """20 s holding (0, 0, 1) m in 8 m/s along x: the result, the samples from 15 s on and
    the largest distance from the hold point over them [m]."""
    result = slung.simulate(
        plant,
        control,
        reference=(0.0, 0.0, 1.0),
        settings=slung.Settings(duration=20.0),
        wind=slung.Wind.constant((8.0, 0.0, 0.0)),
    )
    assert result.status == "ok"
    late = result.t >= 15.0
    return result, late, np.linalg.norm(result.position[late] - [0.0, 0.0, 1.0], axis=1).max()


def test_holding_in_a_steady_wind_the_payload_hangs_at_the_drag_angle():
    """The bar: robust controller, swing_gain = 0, holding (0, 0, 1) in 8 m/s along x with
    drag_area = 0.05: from 15 s on within 5 cm of the hold point, the payload at
    atan(F_d / (m g)) from vertical within 3 %."""
    plant = slung.Plant(payload=slung.Payload(drag_area=0.05))
    control = slung.Controller.preset("robust").with_(swing_gain=0.0)
    result, late, error = _hold_in_steady_wind(plant, control)
    cable = result.payload_position[late] - result.position[late]
    angle = np.arccos(-cable[:, 2] / np.linalg.norm(cable, axis=1))
    drag = 0.5 * plant.air_density * plant.payload.drag_area * 8.0**2
    expected = math.atan(drag / (plant.payload.mass * plant.gravity))
    worst = np.abs(angle / expected - 1).max()
    print(f"hold error {error:.2e} m, angle {np.degrees(angle[-1]):.3f} deg, worst {worst:.2%}")
    assert error < 0.05
    assert worst < 0.03
    # Downwind: the payload hangs toward +x.
    assert np.all(cable[:, 0] > 0)


@pytest.mark.parametrize("washout", [0.0, 2.0])
@pytest.mark.parametrize(
    ("tilt", "law"), [(True, "robust"), (False, "robust"), (False, "adaptive")]
)
def test_a_washout_keeps_the_swing_feedback_from_moving_the_vehicle_off_its_point(
    washout, tilt, law
):
    """The same hold with the swing feedback on (k_s = 2/s): the steady drag offset of the
    payload asks the vehicle to move downwind and it settles 18 cm off its point; a 2 s
    washout passes only the offset's changes, and it holds within 5 cm. The same on the
    quadrotor (the cascade; its washout states after the adaptive ones)."""
    plant = slung.Plant(vehicle=slung.Vehicle(tilt=tilt), payload=slung.Payload(drag_area=0.05))
    control = slung.Controller.preset(law).with_(swing_gain=2.0, swing_washout=washout)
    _, _, error = _hold_in_steady_wind(plant, control)
    if washout:
        assert error < 0.05
    else:
        assert 0.10 < error < 0.30


# --------------------------------------------------------------------------- the slack cable


@pytest.fixture(scope="module")
def slack_runs():
    sc = preset("slack_recovery")
    return sc, {name: sc.run(name)[0] for name in sc.controllers}


def _energy(plant: slung.Plant, r: slung.Result) -> np.ndarray:
    big_m, m, g = plant.vehicle.mass, plant.payload.mass, plant.gravity
    kinetic = 0.5 * big_m * (r.velocity**2).sum(1) + 0.5 * m * (r.payload_velocity**2).sum(1)
    return kinetic + big_m * g * r.position[:, 2] + m * g * r.payload_position[:, 2]


@pytest.mark.parametrize("controller", ["robust", "adaptive"])
def test_slack_recovery_goes_slack_and_taut_again_with_status_ok(slack_runs, controller):
    sc, runs = slack_runs
    r = runs[controller]
    assert sc.plant.payload.cable == "slack"
    assert r.status == "ok" and r.t[-1] == pytest.approx(10.0)
    taut = r.cable_taut
    slack = np.flatnonzero(~taut)
    assert slack.size > 100, "slack for a while"
    assert taut[: slack[0]].all() and taut[slack[-1] + 1 :].all() and taut[-1]
    kinds = [e.taut for e in r.cable_events]
    assert kinds[0] is False and kinds[-1] is True
    assert r.slack_time == r.cable_events[0].time
    # Each event lies between the samples whose flags change.
    dt = sc.settings.dt
    for e in r.cable_events:
        k = int(math.ceil(e.time / dt - 1e-9))
        assert r.cable_taut[k] == e.taut


@pytest.mark.parametrize("controller", ["geometric", "pid"])
def test_the_baselines_roll_with_the_payload_and_keep_the_cable_taut(slack_runs, controller):
    """docs/model.md §4: holding the tilts at zero, they roll the vehicle to follow the
    payload, which peaks below the horizontal."""
    _sc, runs = slack_runs
    r = runs[controller]
    assert r.status == "ok" and r.cable_taut.all() and not r.cable_events
    assert 0.5 < r.tension.min() and np.degrees(np.abs(r.swing[:, 0]).max()) < 90.0
    assert np.degrees(np.abs(r.euler[:, 0]).max()) > 5.0


@pytest.mark.parametrize("controller", ["robust", "adaptive"])
def test_the_slack_payload_flies_under_gravity_and_drag(slack_runs, controller):
    sc, runs = slack_runs
    r = runs[controller]
    plant, dt = sc.plant, sc.settings.dt
    k = 0.5 * plant.air_density * plant.payload.drag_area
    v = r.payload_velocity
    expected = -k / plant.payload.mass * np.linalg.norm(v, axis=1)[:, None] * v
    expected[:, 2] -= plant.gravity
    slack = ~r.cable_taut
    # Logged, and as the integrated velocity shows it (central differences inside slack
    # stretches: error dt^2/6 |a''| ~ 1e-7 relative here).
    np.testing.assert_allclose(r.payload_acceleration[slack], expected[slack], rtol=1e-12)
    inner = np.flatnonzero(slack[:-2] & slack[1:-1] & slack[2:]) + 1
    difference = (v[inner + 1] - v[inner - 1]) / (2 * dt)
    scale = np.linalg.norm(expected[inner], axis=1)[:, None]
    assert np.all(np.abs(difference - expected[inner]) < 1e-6 * scale)
    # While taut the payload is pulled: its acceleration differs from free flight.
    taut = np.flatnonzero(r.cable_taut)[:50]
    assert np.abs(r.payload_acceleration[taut] - expected[taut]).max() > 1.0


@pytest.mark.parametrize("controller", ["robust", "adaptive"])
def test_the_energy_never_increases_at_a_re_tension(slack_runs, controller):
    """Over the step that holds a re-tension, the energy changes by the work of rotors
    and drags (trapezoid over the step) less the impulse's loss, which it reports."""
    sc, runs = slack_runs
    r, plant, dt = runs[controller], sc.plant, sc.settings.dt
    energy = _energy(plant, r)
    retensions = [e for e in r.cable_events if e.taut]
    assert retensions
    for e in retensions:
        k = int(math.floor(e.time / dt))
        change = energy[k + 1] - energy[k]
        assert e.energy_lost > 0.1
        # The rotors and drag do at most ~60 N x 2 m/s x 1 ms ~ 0.1 J in a step.
        assert change < -e.energy_lost + 0.15, (e, change)
        assert change < 0


def test_with_a_rigid_cable_slack_recovery_is_only_flagged():
    sc = preset("slack_recovery")
    rigid = sc.with_(plant=slung.Plant(payload=slung.Payload(drag_area=0.05)))
    result, _ = rigid.run("robust")
    assert result.status == "slack_cable" and not result.cable_events
    assert "cable_taut" not in result.arrays


def test_stop_on_slack_is_refused_with_a_slack_cable():
    with pytest.raises(slung.ParameterError) as err:
        slung.simulate(
            slung.Plant(payload=slung.Payload(cable="slack")),
            settings=slung.Settings(duration=0.01, stop_on_slack=True),
        )
    assert err.value.parameter == "settings.stop_on_slack"


# --------------------------------------------------------------------------- scenarios


def test_gusty_step_is_the_step_in_seeded_dryden_turbulence():
    sc = preset("gusty_step")
    assert sc.wind is not None and sc.wind.kind == "dryden"
    assert sc.wind.mean == (5.0, 0.0, 0.0) and sc.wind.sigma == (1.5, 1.5, 0.75)
    assert sc.random and sc.seed == 0
    assert sc.reference.positions == preset("step").reference.positions
    a, b = sc.generate_disturbance(1), sc.generate_disturbance(2)
    assert a.wind is not None and b.wind is not None
    assert a.wind.seed == 1 and a.draws["wind"]["seed"] == 1
    assert np.abs(a.wind.velocities([3.0]) - b.wind.velocities([3.0])).max() > 0
    result, generated = sc.run("robust", seed=3, settings=slung.Settings(duration=0.5))
    np.testing.assert_array_equal(result.wind, generated.wind.velocities(result.t))


def _scenario(tmp_path, wind: str):
    path = tmp_path / "windy.toml"
    path.write_text("[reference]\ntimes = [0.0]\npositions = [[0.0, 0.0, 0.0]]\n" + wind)
    return path


def test_wind_tables_in_scenario_files(tmp_path):
    sc = load_scenario(_scenario(tmp_path, '[wind]\nkind = "constant"\nmean = [1.0, 2.0, 0.0]\n'))
    assert sc.wind == slung.Wind.constant((1.0, 2.0, 0.0)) and not sc.random
    sc = load_scenario(
        _scenario(tmp_path, '[wind]\nkind = "gust"\namplitude = [3.0, 0.0, 0.0]\nduration = 2.0\n')
    )
    assert sc.wind == slung.Wind.gust(amplitude=(3.0, 0.0, 0.0), start=0.0, duration=2.0)
    sc = load_scenario(_scenario(tmp_path, '[wind]\nkind = "dryden"\nintensity = "light"\n'))
    assert sc.wind == slung.Wind.dryden(intensity="light") and sc.random and sc.seed == 0
    for text, parameter, words in [
        ('[wind]\nkind = "gale"\n', "wind.kind", "dryden"),
        ('[wind]\nkind = "constant"\nsigma = [1.0, 1.0, 1.0]\n', "wind.sigma", "kind"),
        ('[wind]\nkind = "gust"\nduration = 1.0\n', "wind.amplitude", "missing"),
        ('[wind]\nkind = "dryden"\nintensity = "gale"\n', "wind.intensity", "moderate"),
        ('[wind]\nkind = "dryden"\nspeed = 3\n', "wind.speed", "airspeed"),
        ("[wind]\nmean = [1.0, 0.0, 0.0]\n", "wind.kind", "missing"),
        (
            '[wind]\nkind = "dryden"\nintensity = "light"\nsigma = [1.0, 1.0, 1.0]\n',
            "wind.intensity",
            "sigma",
        ),
    ]:
        with pytest.raises(slung.ParameterError) as err:
            load_scenario(_scenario(tmp_path, text))
        assert err.value.parameter == parameter, text
        assert words in str(err.value) and "windy.toml" in str(err.value), str(err.value)
