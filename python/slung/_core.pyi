"""Stub of ``slung._core``, the compiled PyO3 binding of the Rust crate ``slung-core``.

The binding only converts and maps errors; all physics lives in Rust. A run configuration
is a mapping of blocks -- ``plant``, ``settings``, ``initial``, ``disturbance``, ``wind``,
``reference``, ``controller`` -- whose fields, defaults, units and ranges are listed by
:func:`schema` (the paths are those of the scenario files: ``plant.vehicle.mass``,
``controller.adaptive.cap``, ``settings.duration``). The core checks a whole
configuration in one call: an unknown key, a value of the wrong type or out of range
raises :class:`slung.errors.ParameterError` naming the parameter by its path, the value
as given and what is allowed. Plain data only: strings, bytes, sets and other objects are
refused where numbers are expected; input nested deeper than 32 levels is refused.

Plant state layout (``17 + 3n`` values for ``n`` rotors, world frame unless noted):
``[0:3]`` position p [m], ``[3:6]`` velocity v [m/s], ``[6:10]`` attitude quaternion
(w, x, y, z) body to world, ``[10:13]`` body rates omega [rad/s] (body frame),
``[13:15]`` swing angles (theta_x, theta_y) [rad], ``[15:17]`` swing rates [rad/s],
``[17:17+3n]`` actuators (alpha_1..n [rad], beta_1..n [rad], omega_1..n [rad/s]); a cable
that can go slack (``plant.payload.cable = "slack"``) adds ``[17+3n:20+3n]`` the payload's
position [m] and ``[20+3n:23+3n]`` its velocity [m/s] (the free payload's state while
slack; kept equal to the taut description while taut).
"""

import threading
from collections.abc import Callable, Mapping, Sequence
from typing import Any, TypedDict, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "Run",
    "__version__",
    "controller_violations",
    "defaults",
    "dryden_filter",
    "dryden_wind",
    "hover_speed",
    "initial_state",
    "plant_derivative",
    "reference_samples",
    "run_statuses",
    "schema",
    "shaper_impulses",
    "simulate",
    "simulate_batch",
    "validate_config",
    "wind_values",
]

__version__: str
"""The version of the Rust crate (``CARGO_PKG_VERSION``), e.g. ``"0.1.0"``."""

class _Derived(TypedDict):
    """Derived quantities of :func:`plant_derivative` at one state."""

    tension: float
    """Cable tension T = -m r^T (p_L'' + g e3) [N]; negative means a slack cable."""
    force_body: list[float]
    """Rotor force F_b = sum k_f omega_i^2 R_i e3, body frame [N] (3 values)."""
    torque_body: list[float]
    """Rotor torque tau_b, body frame [N m] (3 values)."""
    payload_accel: list[float]
    """Payload acceleration p_L'' [m/s^2], world frame (3 values)."""
    energy: float
    """Total mechanical energy (kinetic + gravitational) of vehicle and payload [J]."""
    rotor_power: float
    """Power of the rotor wrench, (R F_b) . v + tau_b . omega [W]."""

def simulate(
    config: Mapping[str, Any],
    progress: Callable[[int, int], object] | None = None,
) -> dict[str, Any]:
    """Run one simulation, entirely in Rust with the GIL released.

    Args:
        config: the run configuration (see the module docstring and :func:`schema`).
        progress: called as ``progress(done, total)`` (integration steps) about 100 times
            with strictly increasing ``done``, holding the GIL; returning ``False`` stops
            the run as interrupted and it is not called again; an exception it raises
            stops the run and propagates. Ctrl-C stops the run within milliseconds.

    Returns:
        The outcome: ``fields`` (name -> numpy array of shape (N, *field shape); flags as
        booleans), ``schema`` (name -> ``unit``, ``labels``, ``shape``, ``flag``,
        ``description``), ``status`` (``"ok"``, ``"diverged"``, ``"lost"``,
        ``"slack_cable"`` or ``"interrupted"``), ``error`` (the :mod:`slung.errors`
        exception of a failure, not raised, with ``time``, ``state``, ``value``; or
        None), ``keyboard_interrupt`` (Ctrl-C stopped the run), ``slack_time`` (first
        time [s] the tension was negative, or None; a cable that can go slack: the first
        time it did), ``min_tension`` [N], ``steps`` (integration steps taken),
        ``final_state`` (plant then controller states) and ``cable_events`` (a cable that
        can go slack: each time it went slack or taut again, as dicts of ``time`` [s],
        ``taut`` and ``energy_lost`` [J]).

    Raises:
        slung.errors.ParameterError: the configuration is invalid (nothing was run), or
            its whole log would exceed ``settings.max_log_bytes``.
    """

def simulate_batch(
    configs: Sequence[Mapping[str, Any]],
    threads: int = 0,
    stop: threading.Event | None = None,
) -> tuple[list[dict[str, Any] | None], bool]:
    """Run many configurations (each as for :func:`simulate`) across ``threads`` worker
    threads (0: one per core), entirely in Rust with the GIL released. Every 20 ms the
    calling thread looks for Ctrl-C (which only the main thread receives) and at
    ``stop.is_set()`` (set by another thread to stop the batch as Ctrl-C would).

    Returns:
        The outcome of each configuration, in order, each exactly what :func:`simulate`
        returns for it alone (None for a run Ctrl-C kept from starting), and whether
        Ctrl-C (or ``stop``) stopped the batch (running runs then end as interrupted,
        with ``keyboard_interrupt`` set; runs that had completed are whole).

    Raises:
        slung.errors.ParameterError: a configuration is invalid; the message starts with
            ``run i:`` (nothing was run).
    """

def run_statuses() -> list[str]:
    """The names of the run statuses, in the core's order."""

def validate_config(config: Mapping[str, Any], source: str | None = None) -> dict[str, Any]:
    """Check a whole run configuration as :func:`simulate` would, without running it.

    Returns:
        ``config`` (the configuration with every default filled in), ``memory_bytes``
        (what the run would hold with its whole log kept) and ``theory_violations`` (the
        stability theorem's conditions an FT-MSSC configuration breaks).

    Raises:
        slung.errors.ParameterError: as :func:`simulate`; ``source`` (a scenario file) is
            named in front of the message and set as the error's ``file``.
    """

def defaults() -> dict[str, Any]:
    """The default parameters of every configuration block, as plain dicts: ``plant``
    (``vehicle``, ``payload``, ``limits``, ``gravity`` [m/s^2], ``air_density``
    [kg/m^3]), ``settings``, ``initial``, ``controller`` (the FT-MSSC's fields),
    ``adaptive``, ``geometric`` and ``pid`` (the baselines' fields) and
    ``nominal_hover_speed`` (the paper's 29,700 rpm in rad/s)."""

def schema() -> list[dict[str, Any]]:
    """Every field of the run configuration, depth first: ``path``, ``kind``, ``min``,
    ``max``, ``min_open``, ``max_open`` (numbers), ``count``, ``non_empty``,
    ``integer_bounds``, ``choices``, ``unit``, ``doc``, ``default``, ``expected`` (the
    words of the error message), ``expected_each`` (for each number of a vector) and
    ``when`` (the ``kind`` path and value a field of a tagged block belongs to)."""

def controller_violations(controller: Mapping[str, Any]) -> list[str]:
    """Check an FT-MSSC configuration (the ``controller`` block's fields, without
    ``kind``); returns the conditions of the stability theorem it breaks (empty when
    none). Raises ``ParameterError`` for invalid values, and for broken conditions unless
    ``allow_unproven`` is set."""

def hover_speed(plant: Mapping[str, Any]) -> float:
    """The rotor speed [rad/s] at which n untilted rotors carry the total weight:
    ``n k_f omega^2 = (M + m) g``. Raises ``ParameterError`` for an invalid plant."""

def initial_state(plant: Mapping[str, Any], initial: Mapping[str, Any]) -> npt.NDArray[np.float64]:
    """The plant state vector (``17 + 3n`` values, layout in the module docstring) of an
    initial-state description (``position`` [m], ``velocity`` [m/s], ``euler`` [rad],
    ``body_rate`` [rad/s], ``swing`` [rad], ``swing_rate`` [rad/s], ``actuators``: 3n
    values or None for zero tilt at hover trim). Raises ``ParameterError``."""

def plant_derivative(
    plant: Mapping[str, Any],
    state: npt.NDArray[np.float64],
    u: npt.NDArray[np.float64],
    force: Sequence[float] | npt.NDArray[np.float64] | None = None,
    torque: Sequence[float] | npt.NDArray[np.float64] | None = None,
    wind: Sequence[float] | npt.NDArray[np.float64] | None = None,
) -> tuple[npt.NDArray[np.float64], _Derived]:
    """The plant dynamics at one state (with a taut cable).

    Args:
        plant: the plant description.
        state: the state, a contiguous 1-D float64 array of ``17 + 3n`` values (layout in
            the module docstring); other dtypes or shapes raise TypeError.
        u: actuator rates, a contiguous 1-D float64 array of 3n values (rad/s, rad/s,
            rad/s^2); an actuator at a state limit does not move further past it.
        force: disturbance force on the vehicle, world frame [N] (3 values; default 0).
        torque: disturbance torque on the vehicle, body frame [N m] (3 values; default 0).
        wind: air velocity, world frame [m/s] (3 values; default 0): the vehicle's and
            the payload's drag act on their velocities relative to it.

    Returns:
        The state derivative (same layout and length as ``state``) and the derived
        quantities (cable tension, rotor wrench, payload acceleration, energy, power).

    Raises:
        slung.errors.ParameterError: invalid plant, or an argument of the wrong length.
    """

def dryden_wind(
    noise: npt.NDArray[np.float64],
    mean: Sequence[float],
    sigma: Sequence[float],
    length_scale: Sequence[float],
    airspeed: float,
    step: float,
) -> npt.NDArray[np.float64]:
    """Dryden turbulence about the wind ``mean`` [m/s] (world frame): intensities
    ``sigma`` (u, v, w) [m/s], length scales ``length_scale`` [m], frozen-turbulence
    airspeed ``airspeed`` [m/s], one sample every ``step`` [s]. ``noise``: a contiguous
    (N, 5) float64 array of standard normal draws, one row per sample (u, v, v, w, w; row
    0 draws the filters' stationary first states). Returns (N, 3) wind velocities [m/s]:
    longitudinal along the mean's horizontal direction, lateral to its left, vertical up."""

def dryden_filter(
    form: str, sigma: float, length: float, airspeed: float, step: float
) -> dict[str, Any]:
    """The exact discrete filter of one Dryden component (``form``: ``"longitudinal"``
    or ``"transverse"``): ``dim`` (states used), ``transition``, ``noise_gain``,
    ``initial_gain`` (2x2 lists) and ``output`` (2 values) of
    ``s[k+1] = transition s[k] + noise_gain n[k]``, ``y[k] = output . s[k]``,
    ``s[0] = initial_gain n[0]``, n standard normal."""

def wind_values(wind: Mapping[str, Any], t: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """The wind schedule ``wind`` (a run configuration's ``wind`` block: ``times`` [s],
    ``values`` rows (x, y, z) [m/s]; linear in between, held at the ends) at the times
    ``t`` (a contiguous 1-D float64 array) [s], as (N, 3) [m/s]: the values a run sees.
    Raises ``ParameterError`` for an invalid schedule."""

def shaper_impulses(shaper: Mapping[str, Any]) -> tuple[list[float], list[float]]:
    """The impulses of an input shaper (a ``shaper`` table: ``method``, ``frequency``
    [rad/s], ``damping``, ``vibration``): their times [s] (the first 0) and amplitudes
    (positive, summing to 1). Raises ``ParameterError`` for an invalid table."""

def reference_samples(
    reference: Mapping[str, Any], times: npt.NDArray[np.float64]
) -> dict[str, npt.NDArray[np.float64]]:
    """A reference (a ``reference`` block with its ``kind``) evaluated at ``times`` [s]
    (a contiguous 1-D float64 array): ``position`` [m], ``velocity`` [m/s],
    ``acceleration`` [m/s^2], ``jerk`` [m/s^3], ``snap`` [m/s^4] (N, 3) and ``yaw``
    [rad], ``yaw_rate`` [rad/s], ``yaw_acceleration`` [rad/s^2] (N,). Raises
    ``ParameterError`` for an invalid block."""

@final
class Run:
    """A run advanced step by step: ``advance(n)`` (GIL released), ``take_log()`` for
    the rows logged since the last call, ``finish()`` for the outcome."""

    def __new__(cls, config: Mapping[str, Any], keep_log: bool = True) -> Run:
        """Check ``config`` (as :func:`simulate` does) and build the run. With
        ``keep_log`` the whole log must fit ``settings.max_log_bytes`` and is reserved."""

    def advance(self, steps: int) -> bool:
        """Take up to ``steps`` integration steps with the GIL released; returns whether
        the run has finished. Ctrl-C ends the run as interrupted and raises
        KeyboardInterrupt."""

    def take_log(self) -> dict[str, npt.NDArray[Any]]:
        """The rows logged since the last call, as arrays by field name."""

    def log_schema(self) -> dict[str, dict[str, Any]]:
        """The fields the run records: ``unit``, ``labels``, ``shape``, ``flag``,
        ``description``."""

    def set_command(self, command: Sequence[float]) -> None:
        """Replace the controller's command from the next sample on: the open loop's 3n
        actuator rates (clipped to the rate limits), or a tracking law's position set-point
        (x, y, z) [m], which replaces the reference's position (its attitude still
        applies). A wrong length or a non-finite value raises ``ParameterError``."""

    def interrupt(self) -> None:
        """End the run as interrupted at the current time."""

    def finish(self) -> dict[str, Any]:
        """The outcome (as :func:`simulate` returns it) with the rows not yet taken; the
        run cannot be used afterwards."""

    @property
    def time(self) -> float:
        """Simulated time reached [s]."""

    @property
    def steps_done(self) -> int:
        """Integration steps taken."""

    @property
    def steps(self) -> int:
        """Integration steps of the whole run."""

    @property
    def finished(self) -> bool:
        """Whether the run has ended (completed, failed or interrupted)."""

    @property
    def payload_position(self) -> list[float]:
        """The payload position (x, y, z) [m], world frame, at the current state."""

    @property
    def state(self) -> npt.NDArray[np.float64]:
        """The current state (plant, then controller states)."""
