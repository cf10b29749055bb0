"""slung.linearize: the pendulum pair of the linearised plant against its closed form, the
difference step, the tangent coordinate away from hover, and python-control."""

from __future__ import annotations

import numpy as np
import pytest

import slung
from slung import _core
from slung.linearize import _exp, _quat_mul, _tangent_rate, linearize


def pendulum_pairs(lin):
    ev = lin.eigenvalues()
    return ev[np.abs(ev.imag) > 0.5]


@pytest.mark.parametrize(
    "vehicle_mass, payload_mass, length",
    [(5.0, 1.0, 1.0), (2.0, 1.5, 0.5)],
)
def test_hover_pendulum_pairs_match_the_free_vehicle_closed_form(
    vehicle_mass, payload_mass, length
):
    # A force-driven pivot (the vehicle free, its thrust fixed): the relative mode of the
    # two masses on the cable swings at sqrt((M + m) g / (M l)), once about each axis.
    plant = slung.Plant(
        vehicle=slung.Vehicle(mass=vehicle_mass),
        payload=slung.Payload(mass=payload_mass, length=length),
    )
    omega = np.sqrt((vehicle_mass + payload_mass) * plant.gravity / (vehicle_mass * length))
    pairs = pendulum_pairs(linearize(plant))
    assert len(pairs) == 4  # two conjugate pairs: theta_x and theta_y
    assert np.all(np.abs(np.abs(pairs.imag) / omega - 1) < 0.01), (pairs, omega)
    assert np.all(pairs.real < 0)  # hinge damping and drag


def test_defaults_give_3431_rad_per_s():
    pairs = pendulum_pairs(linearize())
    assert np.allclose(np.abs(pairs.imag), 3.431, rtol=0.01)


def test_hover_is_a_trim_and_b_drives_only_the_actuators():
    lin = linearize()
    assert np.abs(lin.f0).max() < 1e-12
    n_act = lin.B.shape[1]
    assert np.allclose(lin.B[-n_act:], np.eye(n_act), rtol=0, atol=1e-9)
    assert np.abs(lin.B[:-n_act]).max() < 1e-9


def test_thrust_column_against_the_closed_form():
    # A faster rotor i lifts vehicle and payload together (cable straight down):
    # d v_z' / d omega_i = 2 k_f omega_0 / (M + m).
    plant = slung.Plant()
    lin = linearize(plant)
    omega0 = plant.hover_speed
    total = plant.vehicle.mass + plant.payload.mass
    expected = 2 * plant.vehicle.k_f * omega0 / total
    z_rate = lin.state_labels.index("v_z")
    for i in range(plant.vehicle.n_rotors):
        column = lin.state_labels.index(f"omega_{i + 1}")
        assert lin.A[z_rate, column] == pytest.approx(expected, rel=1e-7)


def test_stable_under_halving_the_difference_step():
    lin, half = linearize(), linearize(step=linearize().step / 2)
    scale = np.abs(lin.A).max()
    assert np.abs(half.A - lin.A).max() < 1e-8 * scale
    assert np.abs(half.B - lin.B).max() < 1e-8


def test_first_order_model_away_from_hover_with_a_turning_body():
    # Tumbling, swinging, tilted rotors: the tangent coordinate (delta' = J_r^-1 omega)
    # matters once omega != 0. The linear model predicts the core's derivative at a nearby
    # point with an error of second order in the offset.
    plant = slung.Plant()
    initial = slung.Initial(
        velocity=(0.5, -0.3, 0.2),
        euler=(0.2, -0.1, 0.4),
        body_rate=(0.6, -0.4, 0.9),
        swing=(0.15, -0.2),
        swing_rate=(0.3, 0.1),
        actuators=(0.05, -0.02, 0.03, 0.01, -0.04, 0.02, 0.0, 0.06, 3000, 3150, 3080, 3200),
    )
    x0 = _core.initial_state(plant.to_dict(), initial.to_dict())
    u0 = np.linspace(-1.0, 1.0, 12)
    lin = linearize(plant, x0, u0)
    rng = np.random.default_rng(4)
    direction = rng.standard_normal(lin.A.shape[0])
    direction[-4:] *= 100.0  # rotor speeds on their own scale
    # The rotation vector's kinematics (Bortz's equation to first order):
    # delta' = omega + delta x omega / 2 + ..., so d delta'/d delta = -[omega]x / 2 and
    # d delta'/d omega = I.
    omega = x0[10:13]
    skew = np.array([[0, -omega[2], omega[1]], [omega[2], 0, -omega[0]], [-omega[1], omega[0], 0]])
    assert np.allclose(lin.A[6:9, 6:9], -0.5 * skew, atol=1e-8)
    assert np.allclose(lin.A[6:9, 9:12], np.eye(3), atol=1e-8)
    errors = []
    for size in (1e-3, 5e-4):
        d = size * direction
        delta = d[6:9]
        x = np.r_[x0[:6] + d[:6], _quat_mul(x0[6:10], _exp(delta)), x0[10:] + d[9:]]
        dx, _ = _core.plant_derivative(plant.to_dict(), x, u0)
        errors.append(np.abs(_tangent_rate(dx, x0[6:10], delta) - lin.f0 - lin.A @ d).max())
    assert errors[1] < 0.3 * errors[0]  # second order: a quarter when the offset halves


def test_to_statespace_is_a_python_control_system_with_the_same_poles():
    control = pytest.importorskip("control")
    lin = linearize()
    sys = lin.to_statespace()
    assert isinstance(sys, control.StateSpace)
    assert sys.nstates == lin.A.shape[0] and sys.ninputs == lin.B.shape[1]
    assert sys.state_labels[6:9] == ["delta_x", "delta_y", "delta_z"]
    poles = np.sort_complex(sys.poles())
    assert np.allclose(poles, np.sort_complex(np.linalg.eigvals(lin.A)))
