"""Linearisation of the plant about an operating point, for linear analysis and design
(python-control's ``StateSpace``, poles, LQR, Bode).

:func:`linearize` differentiates the core's own state derivative
(:func:`slung._core.plant_derivative`) by central differences, so the linear model is the
model that the simulator integrates, drag, hinge damping and actuator gates included.

Coordinates (docs/guide.md, "Linearise"):

- the state is the plant state with the attitude quaternion replaced by a minimal tangent
  coordinate: the body-frame rotation vector delta, q = q0 (x) exp(delta / 2) (3 values
  instead of 4), so that A has no direction along which the unit norm would break; its
  rate is delta' = J_r^-1(delta) omega_b, omega_b = 2 vec(q* (x) q') read from the core's
  q';
- the inputs are the actuator rates U (3n values: alpha, beta, omega rates); the actuators
  themselves are states, so B is zero outside the actuator rows.

Difference step and error bound: coordinate j is perturbed by h_j = eta max(1, |x_j|)
(eta = 6.06e-6 = eps^(1/3), the step that balances the two errors of a central
difference); each entry of A and B then carries a truncation error of at most
h_j^2 / 6 max|d^3 f / dx_j^3| and a rounding error of about eps |f| / h_j, together
~eps^(2/3) ~ 4e-11 relative to the scale of f. Halving eta changes the entries by that
order (tests/test_linearize.py checks it).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _core
from .params import Initial, Plant
from .sim import run_config

__all__ = ["DEFAULT_STEP", "Linearization", "linearize"]

DEFAULT_STEP = float(np.finfo(float).eps ** (1.0 / 3.0))
"""The relative difference step eta (eps^(1/3) = 6.06e-6)."""

_QUAT = slice(6, 10)
_HEAD = 6  # position and velocity come before the quaternion
_TANGENT_LABELS = ["delta_x", "delta_y", "delta_z"]
_PLANT_LABELS = [
    "x",
    "y",
    "z",
    "v_x",
    "v_y",
    "v_z",
    *_TANGENT_LABELS,
    "omega_x",
    "omega_y",
    "omega_z",
    "theta_x",
    "theta_y",
    "theta_x_rate",
    "theta_y_rate",
]


def _quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of quaternions (w, x, y, z)."""
    w1, v1 = a[0], a[1:]
    w2, v2 = b[0], b[1:]
    product: np.ndarray = np.r_[w1 * w2 - v1 @ v2, w1 * v2 + w2 * v1 + np.cross(v1, v2)]
    return product


def _exp(delta: np.ndarray) -> np.ndarray:
    """The unit quaternion of the rotation vector ``delta`` [rad]."""
    angle = float(np.linalg.norm(delta))
    q: np.ndarray
    if angle < 1e-12:
        q = np.r_[1.0, 0.5 * delta]
    else:
        q = np.r_[np.cos(angle / 2), np.sin(angle / 2) * delta / angle]
    return q


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]], dtype=float)


def _jr_inverse(delta: np.ndarray) -> np.ndarray:
    """Inverse right Jacobian of SO(3): delta' = J_r^-1(delta) omega_b."""
    angle = float(np.linalg.norm(delta))
    k = _skew(delta)
    if angle < 1e-4:
        c = 1.0 / 12.0 + angle**2 / 720.0
    else:
        c = 1.0 / angle**2 - (1.0 + np.cos(angle)) / (2.0 * angle * np.sin(angle))
    inverse: np.ndarray = np.eye(3) + 0.5 * k + c * (k @ k)
    return inverse


@dataclass
class Linearization:
    """x' ~ f(x0, u0) + A dx + B du about an operating point, in tangent coordinates.

    Attributes:
        A: (16 + 3n, 16 + 3n) state matrix.
        B: (16 + 3n, 3n) input matrix (inputs: the actuator rates U).
        f0: the state derivative at the operating point, in the same coordinates (zero at
            a trim).
        state: the operating point, the core's 17 + 3n state (with the quaternion).
        u: the actuator rates at the operating point (3n).
        state_labels: names of the 16 + 3n linear states (``delta_x`` ... the rotation
            vector, ``alpha_1`` ... the actuators).
        input_labels: names of the inputs (``alpha_1`` ... their rates).
        step: the relative difference step eta used.
    """

    A: np.ndarray
    B: np.ndarray
    f0: np.ndarray
    state: np.ndarray
    u: np.ndarray
    state_labels: list[str]
    input_labels: list[str]
    step: float

    def to_statespace(self) -> Any:
        """A python-control ``StateSpace`` (C = I: every state an output; D = 0), with
        the states, inputs and outputs named. Needs ``pip install control``."""
        import control  # type: ignore[import-untyped]

        n, m = self.B.shape
        return control.StateSpace(
            self.A,
            self.B,
            np.eye(n),
            np.zeros((n, m)),
            states=self.state_labels,
            inputs=[f"{name}_rate" for name in self.input_labels],
            outputs=self.state_labels,
        )

    def eigenvalues(self) -> np.ndarray:
        """The eigenvalues of A [1/s], sorted by imaginary, then real part."""
        ev = np.linalg.eigvals(self.A)
        return ev[np.lexsort((ev.real, ev.imag))]


def _tangent_rate(dx: np.ndarray, q0: np.ndarray, delta: np.ndarray) -> np.ndarray:
    """The core's derivative ``dx`` (with q') in tangent coordinates (with delta')."""
    q = _quat_mul(q0, _exp(delta))
    q_dot = dx[_QUAT]
    conj = np.r_[q[0], -q[1:]]
    omega_b = 2.0 * _quat_mul(conj, q_dot)[1:]
    rate: np.ndarray = np.r_[dx[:_HEAD], _jr_inverse(delta) @ omega_b, dx[_QUAT.stop :]]
    return rate


def linearize(
    plant: Plant | None = None,
    state: np.ndarray | None = None,
    u: np.ndarray | None = None,
    *,
    step: float = DEFAULT_STEP,
) -> Linearization:
    """The plant linearised at ``state`` and actuator rates ``u``.

    Args:
        plant: the plant (default: the specification's).
        state: the core's 17 + 3n state (layout in :mod:`slung._core`; the quaternion is
            normalised); default: the hover trim (at rest at the origin, level, untilted
            rotors at the hover speed of the total mass).
        u: actuator rates (3n; default zero: the actuators held).
        step: the relative difference step eta; coordinate j moves by
            eta max(1, |x_j|). The default eps^(1/3) bounds each entry's error to
            ~4e-11 relative (module docstring).

    Returns:
        A :class:`Linearization` (``A``, ``B``, ``to_statespace()``).
    """
    plant = Plant() if plant is None else plant
    config = plant.to_dict()
    if state is None:
        state = _core.initial_state(config, Initial().to_dict())
    x0 = np.array(state, dtype=float)
    n_act = 3 * plant.vehicle.n_rotors
    u0 = np.zeros(n_act) if u is None else np.array(u, dtype=float)
    x0[_QUAT] /= np.linalg.norm(x0[_QUAT])
    q0 = x0[_QUAT].copy()

    def f(dtangent: np.ndarray, du: np.ndarray) -> np.ndarray:
        """Tangent rate at the point x0 (+) dtangent with rates u0 + du."""
        delta = dtangent[_HEAD : _HEAD + 3]
        x = np.r_[
            x0[:_HEAD] + dtangent[:_HEAD],
            _quat_mul(q0, _exp(delta)),
            x0[_QUAT.stop :] + dtangent[_HEAD + 3 :],
        ]
        dx, _ = _core.plant_derivative(config, x, u0 + du)
        return _tangent_rate(dx, q0, delta)

    n = len(x0) - 1
    scale = np.r_[np.abs(x0[:_HEAD]), np.zeros(3), np.abs(x0[_QUAT.stop :])]
    zero_x, zero_u = np.zeros(n), np.zeros(n_act)
    A = np.empty((n, n))
    for j in range(n):
        h = step * max(1.0, scale[j])
        e = np.zeros(n)
        e[j] = h
        A[:, j] = (f(e, zero_u) - f(-e, zero_u)) / (2 * h)
    B = np.empty((n, n_act))
    for j in range(n_act):
        h = step * max(1.0, abs(u0[j]))
        e = np.zeros(n_act)
        e[j] = h
        B[:, j] = (f(zero_x, e) - f(zero_x, -e)) / (2 * h)
    labels = _core.Run(run_config(plant), keep_log=False).log_schema()["actuators"]["labels"]
    return Linearization(
        A=A,
        B=B,
        f0=f(zero_x, zero_u),
        state=x0,
        u=u0,
        state_labels=[*_PLANT_LABELS, *labels],
        input_labels=list(labels),
        step=step,
    )
