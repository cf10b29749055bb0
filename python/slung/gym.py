"""A gymnasium environment: bring the vehicle and its slung payload to a target.

``import slung.gym`` registers :data:`ENV_ID` (``"slung/Delivery-v0"``)::

    import gymnasium, slung.gym
    env = gymnasium.make("slung/Delivery-v0")          # actuator-rate actions
    env = gymnasium.make("slung/Delivery-v0", action_mode="setpoint")  # FT-MSSC set-point

Needs ``pip install "slung[gym]"``. Everything the environment does is documented on
:class:`DeliveryEnv`; the decisions behind it are in docs/guide.md ("Gym").

Each env step moves the core's steppable run (:class:`slung._core.Run`) on by
``action_period / dt`` RK4 steps with the GIL released; nothing is re-simulated, and the
run logs only its first and last samples (the state is read directly).
"""

from __future__ import annotations

import collections
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from . import _core
from .animate import Scene, VehiclePose, rotation_from_quat
from .control import FEEDBACK, Controller, Feedback, OpenLoop
from .errors import parameter_error
from .params import Initial, Plant, Settings
from .schedules import Waypoints
from .sim import run_config

__all__ = ["ENV_ID", "DeliveryEnv", "RewardWeights"]

ENV_ID = "slung/Delivery-v0"
"""The registered id of :class:`DeliveryEnv`."""

ACTION_MODES = ("rates", "setpoint")
OBS_LIMIT = 1e4
"""Every observation lies in [-OBS_LIMIT, OBS_LIMIT] (only a diverging state reaches it)."""


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the per-step reward

    ``r = -(position e + swing |theta|^2 + effort |a|^2 / dim(a)) - termination``

    with e = |p - p*| [m] the vehicle's distance from the target, theta the swing
    angles [rad] and a the normalised action; ``termination`` is charged once, on the
    step at which the episode terminates (a divergence or a slack cable), so that ending
    an episode early never pays.

    Attributes:
        position: per metre of distance [1/m].
        swing: per rad^2 of swing [1/rad^2].
        effort: per unit of mean squared normalised action.
        termination: the penalty of a terminated episode.
    """

    position: float = 1.0
    swing: float = 1.0
    effort: float = 0.01
    termination: float = 100.0


class DeliveryEnv(gymnasium.Env[np.ndarray, np.ndarray]):
    """The vehicle starts near the origin and must bring itself and its payload to a
    random target, and hold it there with the payload still.

    **Episode.** :meth:`reset` draws, from the environment's generator (seeded by
    ``reset(seed=...)``), in this order: the target, uniform in ``[-target_range,
    target_range]^3`` [m]; the start position, uniform in ``[-start_range,
    start_range]^3`` [m]; the start attitude (roll, pitch, yaw), each uniform in
    ``[-tilt_range, tilt_range]`` [rad]; the swing angles, each uniform in
    ``[-swing_range, swing_range]`` [rad]. The vehicle starts at rest with the payload's
    swing rates zero and the actuators at hover trim. ``reset(options={"target": (x, y,
    z)})`` fixes the target instead. An env step is ``action_period`` (default 10 ms) of
    RK4 steps of ``dt`` (default 1 ms). The episode *terminates* when the run diverges
    (a state non-finite or out of bounds, the swing singularity) or the cable goes slack
    (the rigid-cable model then no longer holds), and is *truncated* at ``time_limit``
    (default 10 s).

    **Action** (float32 in [-1, 1], clipped):

    - ``action_mode="rates"``: the 3n actuator rates U (alpha, beta, omega rates of each
      rotor) as fractions of their limits (``plant.limits.tilt_rate_max``,
      ``omega_rate_max``), held for the env step (the open loop);
    - ``action_mode="setpoint"``: a position set-point of a tracking controller
      (``controller``: the FT-MSSC, default the robust preset, or a baseline,
      :class:`slung.Geometric` or :class:`slung.Pid`; on either vehicle) relative to the
      target, ``p_set = p* + setpoint_range a`` [m] (a = 0 asks the controller for the
      target itself).

    **Observation** (float32, 20 + 3n values): the plant state with the position taken
    from the target and the payload offset appended, each scaled (``(z - offset) /
    scale``, :attr:`obs_offset`, :attr:`obs_scale`): position error p - p* [/2 m],
    velocity [/2 m/s], attitude quaternion (w, x, y, z) [1], body rates [/2 rad/s],
    swing angles [/0.5 rad], swing rates [/2 rad/s], tilts alpha, beta [/tilt_max],
    rotor speeds (omega - omega_hover) [/(omega_max - omega_min) / 2], payload offset
    p_L - p [/cable length]. Values are clipped to +-:data:`OBS_LIMIT` and a NaN (a
    diverged state) is reported as 0.
    :meth:`observation_to_state` inverts it.

    **Reward**: :class:`RewardWeights` (``weights``).

    **Render**: ``render_mode="rgb_array"`` returns the frame of the animation code
    (:class:`slung.animate.Scene`): vehicle, cable, payload, target and the last 2 s of
    trail.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 100}

    def __init__(
        self,
        render_mode: str | None = None,
        *,
        action_mode: str = "rates",
        plant: Plant | None = None,
        controller: Feedback | None = None,
        time_limit: float = 10.0,
        action_period: float = 0.01,
        dt: float = 1e-3,
        target_range: float = 2.0,
        start_range: float = 0.5,
        tilt_range: float = 0.2,
        swing_range: float = 0.1,
        setpoint_range: float = 2.0,
        weights: RewardWeights | None = None,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise parameter_error("render_mode", render_mode, "None or 'rgb_array'")
        if action_mode not in ACTION_MODES:
            raise parameter_error("action_mode", action_mode, "'rates' or 'setpoint'")
        steps = action_period / dt
        if not (np.isfinite(steps) and steps >= 1 and abs(steps - round(steps)) < 1e-9):
            raise parameter_error(
                "action_period", action_period, f"a whole multiple (>= 1) of dt = {dt:g} s"
            )
        for name, value in (
            ("target_range", target_range),
            ("start_range", start_range),
            ("tilt_range", tilt_range),
            ("swing_range", swing_range),
            ("setpoint_range", setpoint_range),
        ):
            if not (np.isfinite(value) and value >= 0):
                raise parameter_error(name, value, "a finite number >= 0")
        self.render_mode = render_mode
        self.action_mode = action_mode
        self.plant = Plant() if plant is None else plant
        if controller is not None and not isinstance(controller, FEEDBACK):
            raise parameter_error(
                "controller", controller, "a slung.Controller, slung.Geometric or slung.Pid"
            )
        self.controller: Feedback = Controller() if controller is None else controller
        self.weights = RewardWeights() if weights is None else weights
        self.ranges = {
            "target": target_range,
            "start": start_range,
            "tilt": tilt_range,
            "swing": swing_range,
        }
        self.steps_per_action = int(round(steps))
        self._total_steps = 0  # the run's (set at reset)
        self.action_period = action_period
        self.settings = Settings(
            dt=dt,
            duration=time_limit,
            control_period=dt,
            log_every=max(1, int(round(time_limit / dt))),  # first and last samples only
            stop_on_slack=True,
        )
        n = self.plant.vehicle.n_rotors
        limits = self.plant.limits
        hover = self.plant.hover_speed
        self._n_state = 17 + 3 * n
        if action_mode == "rates":
            rate_max = [limits.tilt_rate_max] * (2 * n) + [limits.omega_rate_max] * n
            self.action_scale = np.array(rate_max)
        else:
            self.action_scale = np.full(3, float(setpoint_range))
        self.action_space = spaces.Box(-1.0, 1.0, shape=self.action_scale.shape, dtype=np.float32)
        speed_span = (limits.omega_max - limits.omega_min) / 2
        self.obs_scale = np.r_[
            [2.0] * 3,
            [2.0] * 3,
            [1.0] * 4,
            [2.0] * 3,
            [0.5] * 2,
            [2.0] * 2,
            [limits.tilt_max] * (2 * n),
            [speed_span] * n,
            [self.plant.payload.length] * 3,
        ]
        self.obs_offset = np.zeros_like(self.obs_scale)
        self.obs_offset[17 + 2 * n : 17 + 3 * n] = hover
        self._offset = self.obs_offset.copy()  # and the target, in the position entries
        self.observation_space = spaces.Box(
            -OBS_LIMIT, OBS_LIMIT, shape=self.obs_scale.shape, dtype=np.float32
        )
        self._inv_scale = 1.0 / self.obs_scale
        self._z = np.zeros_like(self.obs_scale)
        # The action's scale and shift as Python floats, for the step (see step).
        self._scale: list[float] = self.action_scale.tolist()
        self._shift: list[float] = [0.0] * len(self._scale)
        self._run: Any = None
        self._x = np.zeros(self._n_state)
        self._payload: Sequence[float] = [0.0, 0.0, 0.0]
        self.target = np.zeros(3)
        self._time = 0.0
        self._trail: collections.deque[tuple[np.ndarray, np.ndarray]] = collections.deque(
            maxlen=max(1, int(round(2.0 / action_period)))
        )
        self._scene: Scene | None = None

    # ------------------------------------------------------------------ scaling

    def observation(self, state: np.ndarray, payload: Sequence[float]) -> np.ndarray:
        """The observation of the plant ``state`` (17 + 3n) with the payload at
        ``payload`` [m] (float32; clipped to +-:data:`OBS_LIMIT`, NaN reported as 0)."""
        obs = self._observe(state, payload)
        np.minimum(obs, OBS_LIMIT, out=obs)
        np.maximum(obs, -OBS_LIMIT, out=obs)
        clean: np.ndarray = np.nan_to_num(obs, copy=False, nan=0.0)
        return clean

    def _observe(self, state: np.ndarray, payload: Sequence[float]) -> np.ndarray:
        """The observation, unclipped; leaves the unscaled offsets in ``self._z`` (the
        reward reads them). A state inside the run's bounds needs no clipping."""
        z = self._z
        n = self._n_state
        z[:n] = state[:n]
        z[n:] = payload
        z[n:] -= state[:3]
        z -= self._offset
        obs: np.ndarray = np.multiply(z, self._inv_scale, dtype=np.float32)
        return obs

    def observation_to_state(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The plant state (17 + 3n) and the payload position [m] an observation
        stands for (the inverse of :meth:`observation`, to float32 precision)."""
        z: np.ndarray = np.asarray(obs, dtype=float) * self.obs_scale + self._offset
        state = z[: self._n_state].copy()
        payload: np.ndarray = z[self._n_state :] + state[:3]
        return state, payload

    def action_to_command(self, action: np.ndarray) -> np.ndarray:
        """The command an action gives the run: actuator rates [rad/s, rad/s, rad/s^2]
        or a position set-point [m] (the action clipped to [-1, 1])."""
        command: np.ndarray = np.clip(np.asarray(action, dtype=float), -1.0, 1.0)
        command *= self.action_scale
        if self.action_mode == "setpoint":
            command += self.target
        return command

    def command_to_action(self, command: np.ndarray) -> np.ndarray:
        """The action that gives ``command`` (the inverse of :meth:`action_to_command`
        inside the limits)."""
        action: np.ndarray = np.asarray(command, dtype=float) / self.action_scale
        if self.action_mode == "setpoint":
            action -= self.target / self.action_scale
        return action.astype(np.float32)

    # ------------------------------------------------------------------ episode

    def _config(self, target: np.ndarray, rng: np.random.Generator) -> dict[str, Any]:
        r = self.ranges
        position = rng.uniform(-r["start"], r["start"], 3)
        euler = rng.uniform(-r["tilt"], r["tilt"], 3)
        swing = rng.uniform(-r["swing"], r["swing"], 2)
        initial = Initial(position=tuple(position), euler=tuple(euler), swing=tuple(swing))  # type: ignore[arg-type]
        if self.action_mode == "rates":
            return run_config(self.plant, OpenLoop(), initial=initial, settings=self.settings)
        return run_config(
            self.plant,
            self.controller,
            reference=Waypoints.hold(tuple(target)),
            initial=initial,
            settings=self.settings,
        )

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        rng = self.np_random
        r = self.ranges["target"]
        target = rng.uniform(-r, r, 3)
        if options and "target" in options:
            target = np.asarray(options["target"], dtype=float).reshape(3)
        self.target = target
        self._offset[:3] = target
        if self.action_mode == "setpoint":
            self._shift = target.tolist()
        self._run = _core.Run(self._config(target, rng), keep_log=False)
        self._total_steps = self._run.steps
        self._x = self._run.state
        self._payload = self._run.payload_position
        self._time = 0.0
        self._trail.clear()
        if self.render_mode is not None:
            self._trail.append((self._x[:3].copy(), np.asarray(self._payload)))
        return self.observation(self._x, self._payload), {"time": 0.0, "status": "ok"}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        # Small numpy arrays cost a microsecond per operation: the step keeps to a few of
        # them (the observation), and to Python floats for the action and the reward
        # (docs/guide.md, "Gym": speed).
        run = self._run
        if run is None:
            raise RuntimeError("DeliveryEnv.step: call reset() first (the episode has ended)")
        values = action.tolist() if isinstance(action, np.ndarray) else list(action)
        if len(values) != len(self._scale):
            raise parameter_error("action", action, f"{len(self._scale)} values in [-1, 1]")
        # Clipped to [-1, 1]; a NaN stays NaN, and the core refuses it.
        a = [1.0 if v > 1.0 else -1.0 if v < -1.0 else float(v) for v in values]
        run.set_command([v * s + c for v, s, c in zip(a, self._scale, self._shift)])
        finished = run.advance(self.steps_per_action)
        if not finished and run.steps_done == self._total_steps:
            finished = run.advance(1)  # logs the last sample and ends the run at the limit
        time = run.time
        x = run.state
        payload = run.payload_position
        self._x, self._payload, self._time = x, payload, time
        if self.render_mode is not None:
            self._trail.append((x[:3].copy(), np.asarray(payload)))
        obs = self._observe(x, payload)
        e0, e1, e2 = self._z[:3].tolist()
        s0, s1 = self._z[13:15].tolist()
        w = self.weights
        reward = -(
            w.position * math.sqrt(e0 * e0 + e1 * e1 + e2 * e2)
            + w.swing * (s0 * s0 + s1 * s1)
            + w.effort * sum(v * v for v in a) / len(a)
        )
        if not finished:
            return obs, reward, False, False, {"time": time, "status": "ok"}
        status = run.finish()["status"]
        self._run = None
        terminated = status != "ok"
        if terminated:
            obs = self.observation(x, payload)
            reward = (reward if math.isfinite(reward) else 0.0) - w.termination
        return obs, reward, terminated, not terminated, {"time": time, "status": status}

    # ------------------------------------------------------------------ render

    def render(self) -> np.ndarray | None:  # type: ignore[override]
        """The current frame, (480, 640, 3) uint8 (``render_mode="rgb_array"``)."""
        if self.render_mode is None:
            return None
        if self._scene is None:
            reach = max(self.ranges["target"], self.ranges["start"]) + self.plant.payload.length
            self._scene = Scene(
                bounds=((-reach,) * 3, (reach,) * 3),
                arm_length=self.plant.vehicle.arm_length,
                n_rotors=self.plant.vehicle.n_rotors,
            )
        n = self.plant.vehicle.n_rotors
        x = self._x
        trail = np.array([p for p, _ in self._trail]) if self._trail else None
        payload_trail = np.array([q for _, q in self._trail]) if self._trail else None
        self._scene.draw(
            [
                VehiclePose(
                    t=self._time,
                    position=x[:3],
                    rotation=rotation_from_quat(x[6:10]),
                    alpha=x[17 : 17 + n],
                    beta=x[17 + n : 17 + 2 * n],
                    payload=np.asarray(self._payload),
                    reference=self.target,
                    trail=payload_trail,
                    vehicle_trail=trail,
                )
            ]
        )
        return self._scene.rgb()

    def close(self) -> None:
        if self._run is not None:
            self._run.interrupt()
            self._run = None
        self._scene = None


if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="slung.gym:DeliveryEnv")
