"""slung.gym: the gymnasium environment against gymnasium's checker, determinism, the
action and observation scaling, the physics of simulate, termination and truncation, the
MSSC set-point, the reward's definition and rendering."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

import slung  # noqa: E402
import slung.gym  # noqa: E402,F401
from slung.gym import ENV_ID, RewardWeights  # noqa: E402


def make(**kwargs):
    return gymnasium.make(ENV_ID, **kwargs)


@pytest.mark.parametrize(
    "kwargs", [{}, {"action_mode": "setpoint"}, {"render_mode": "rgb_array"}], ids=str
)
def test_gymnasium_env_checker_passes_without_warnings(kwargs):
    from gymnasium.utils.env_checker import check_env

    env = make(**kwargs)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    assert env.spec.id == ENV_ID


def rollout(env, seed, steps=60):
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed)
    out = [obs]
    rewards = []
    for _ in range(steps):
        action = rng.uniform(-0.05, 0.05, env.action_space.shape).astype(np.float32)
        obs, reward, terminated, truncated, _ = env.step(action)
        out.append(obs)
        rewards.append(reward)
        if terminated or truncated:
            break
    return np.array(out), np.array(rewards)


@pytest.mark.parametrize("mode", ["rates", "setpoint"])
def test_same_seed_same_episode_and_another_seed_another(mode):
    a, ra = rollout(make(action_mode=mode), seed=11)
    b, rb = rollout(make(action_mode=mode), seed=11)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(ra, rb)
    c, _ = rollout(make(action_mode=mode), seed=12)
    assert not np.array_equal(a[0], c[0])


def test_reset_draws_target_and_start_within_their_ranges():
    env = make(target_range=1.5, start_range=0.25, tilt_range=0.1, swing_range=0.05).unwrapped
    for seed in range(20):
        env.reset(seed=seed)
        x = env._x
        assert np.all(np.abs(env.target) <= 1.5)
        assert np.all(np.abs(x[:3]) <= 0.25) and np.all(x[3:6] == 0)
        assert np.all(np.abs(x[13:15]) <= 0.05) and np.all(x[15:17] == 0)
    env.reset(seed=0, options={"target": (1.0, 2.0, 3.0)})
    assert list(env.target) == [1.0, 2.0, 3.0]


def test_observation_round_trip_and_payload_offset():
    env = make().unwrapped
    obs, _ = env.reset(seed=5)
    # Seeded actions (the action space's own generator is not the env's): 0.2 s of random
    # rates at a tenth of their limits moves every state without ending the episode.
    env.action_space.seed(5)
    for _ in range(20):
        obs, _, terminated, truncated, info = env.step(env.action_space.sample() * 0.1)
        assert not (terminated or truncated), info
    assert obs.dtype == np.float32
    state, payload = env.observation_to_state(obs)
    n = len(state)
    scale = env.obs_scale
    np.testing.assert_allclose(state, env._x[:n], rtol=0, atol=1e-6 * scale[:n].max() * 10)
    np.testing.assert_allclose(payload, env._payload, rtol=0, atol=1e-5)
    # The payload hangs a cable length from the vehicle.
    offset = np.asarray(env._payload) - env._x[:3]
    assert np.linalg.norm(offset) == pytest.approx(env.plant.payload.length, rel=1e-12)
    # Scaled: each entry is (value - offset) / scale.
    again = env.observation(env._x, env._payload)
    np.testing.assert_array_equal(again, obs)


@pytest.mark.parametrize("mode", ["rates", "setpoint"])
def test_action_command_round_trip_and_clipping(mode):
    env = make(action_mode=mode).unwrapped
    env.reset(seed=2)
    rng = np.random.default_rng(0)
    action = rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
    command = env.action_to_command(action)
    np.testing.assert_allclose(env.command_to_action(command), action, rtol=1e-6, atol=1e-7)
    beyond = env.action_to_command(np.full(env.action_space.shape, 3.0))
    np.testing.assert_allclose(beyond, env.action_to_command(np.ones(env.action_space.shape)))


def test_rate_action_moves_the_actuators_by_its_fraction_of_the_limits():
    # One env step of constant rates: each actuator moves by action * limit * 10 ms.
    env = make().unwrapped
    env.reset(seed=1)
    limits = env.plant.limits
    before = env._x[17:29].copy()
    action = np.r_[np.full(8, 0.25), np.full(4, -0.5)].astype(np.float32)
    env.step(action)
    moved = env._x[17:29] - before
    np.testing.assert_allclose(moved[:8], 0.25 * limits.tilt_rate_max * 0.01, rtol=1e-9)
    np.testing.assert_allclose(moved[8:], -0.5 * limits.omega_rate_max * 0.01, rtol=1e-9)


def test_env_steps_are_the_simulators_run_bit_for_bit():
    # Zero rates for 0.5 s: the env's state equals slung.simulate's with the same start.
    env = make().unwrapped
    env.reset(seed=9)
    start = env._x.copy()
    for _ in range(50):
        env.step(np.zeros(12, np.float32))
    roll, pitch, yaw = _euler_of(start[6:10])
    result = slung.simulate(
        control=slung.OpenLoop(),
        initial=slung.Initial(
            position=tuple(start[:3]), euler=(roll, pitch, yaw), swing=tuple(start[13:15])
        ),
        settings=slung.Settings(duration=0.5),
    )
    np.testing.assert_allclose(result.final_state, env._x, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(result.payload_position[-1], env._payload, atol=1e-12)


def _euler_of(q):
    from slung.animate import rotation_from_quat

    r = rotation_from_quat(q)
    return np.arctan2(r[2, 1], r[2, 2]), np.arcsin(-r[2, 0]), np.arctan2(r[1, 0], r[0, 0])


def test_truncated_at_the_time_limit_after_its_steps():
    env = make(action_mode="setpoint", time_limit=0.5)
    env.reset(seed=0)
    for k in range(1, 51):
        _, _, terminated, truncated, info = env.step(np.zeros(3, np.float32))
        assert not terminated
        assert truncated == (k == 50)
    assert info == {"time": pytest.approx(0.5), "status": "ok"}


def test_terminated_on_divergence_with_the_penalty():
    env = make(weights=RewardWeights(termination=50.0))
    env.reset(seed=3)
    for _ in range(1000):
        _, reward, terminated, truncated, info = env.step(np.ones(12, np.float32))
        if terminated or truncated:
            break
    assert terminated and not truncated
    assert info["status"] in ("diverged", "slack_cable") and info["time"] < 10
    assert reward <= -50.0


def test_reward_is_the_documented_sum():
    weights = RewardWeights(position=2.0, swing=3.0, effort=0.5, termination=0.0)
    env = make(weights=weights).unwrapped
    env.reset(seed=4)
    action = np.linspace(-0.2, 0.2, 12).astype(np.float32)
    _, reward, *_ = env.step(action)
    x = env._x
    expected = -(
        2.0 * np.linalg.norm(x[:3] - env.target)
        + 3.0 * np.sum(x[13:15] ** 2)
        + 0.5 * np.mean(action.astype(float) ** 2)
    )
    assert reward == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize(
    ("tilt", "controller"),
    [
        (True, None),
        (False, None),
        (False, slung.Geometric()),
        (False, slung.Pid()),
    ],
    ids=["six-channel", "cascaded", "geometric", "pid"],
)
def test_setpoint_action_moves_the_controllers_target(tilt, controller):
    # a = (0.25, 0, 0) asks for target + 0.25 * setpoint_range along x: the law holds it,
    # on either vehicle (every tracking law takes the set-point through Run.set_command).
    env = make(
        action_mode="setpoint",
        time_limit=10.0,
        setpoint_range=2.0,
        plant=slung.Plant(vehicle=slung.Vehicle(tilt=tilt)),
        controller=controller,
    ).unwrapped
    env.reset(seed=3, options={"target": (1.0, -1.0, 0.5)})
    action = np.array([0.25, 0.0, 0.0], np.float32)
    while True:
        *_, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            break
    assert truncated
    np.testing.assert_allclose(env._x[:3], (1.5, -1.0, 0.5), atol=0.02)


def test_render_gives_rgb_frames_that_follow_the_run():
    env = make(render_mode="rgb_array")
    env.reset(seed=0)
    first = env.render()
    for _ in range(30):
        env.step(np.full(12, 0.3, np.float32))
    later = env.render()
    assert first.shape == later.shape == (480, 640, 3) and first.dtype == np.uint8
    assert np.any(first != later)
    assert make().unwrapped.render() is None


def test_bad_options_are_parameter_errors():
    with pytest.raises(slung.ParameterError, match="action_mode"):
        make(action_mode="torques")
    with pytest.raises(slung.ParameterError, match="action_period"):
        make(action_period=0.0105)


def test_a_nan_or_misshapen_action_is_refused():
    env = make().unwrapped
    env.reset(seed=0)
    action = np.zeros(12, np.float32)
    action[3] = np.nan
    with pytest.raises(slung.ParameterError, match=r"command\[3\]"):
        env.step(action)
    with pytest.raises(slung.ParameterError, match="12 values"):
        env.step(np.zeros(3, np.float32))
