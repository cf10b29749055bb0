"""Performance metrics for simulated runs (docs/spec.md §7): step-response figures, swing
statistics, the delivered time and the control effort (docs/control.md §14).

Pure numpy. Every function takes sampled signals (one sample per time in ``t``) and returns
plain floats, so results serialise to JSON directly.

Step-response figures follow MATLAB's ``stepinfo`` as documented from **R2021b** on; see
:func:`step_info` for the exact definitions and where this module departs from MATLAB.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "STEP_INFO_KEYS",
    "control_effort",
    "delivery_time",
    "min_value",
    "saturation_fraction",
    "step_info",
    "swing_stats",
    "total_variation",
    "tracking_rms",
]

STEP_INFO_KEYS = (
    "RiseTime",
    "TransientTime",
    "SettlingTime",
    "SettlingMin",
    "SettlingMax",
    "Overshoot",
    "Undershoot",
    "Peak",
    "PeakTime",
)


# --------------------------------------------------------------------------- validation


def _vector(name: str, x, *, min_len: int = 1) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.ndim != 1:
        raise ValueError(f"{name} must be 1-D, got shape {a.shape}")
    if a.size < min_len:
        raise ValueError(f"{name} must have at least {min_len} samples, got {a.size}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite (no NaN or inf)")
    return a


def _time_and_signal(t, y, y_name: str = "y") -> tuple[np.ndarray, np.ndarray]:
    t = _vector("t", t, min_len=2)
    y = _vector(y_name, y, min_len=2)
    if t.size != y.size:
        raise ValueError(f"t and {y_name} must have the same length, got {t.size} and {y.size}")
    if not np.all(np.diff(t) > 0):
        raise ValueError("t must be strictly increasing")
    return t, y


def _scalar(name: str, x) -> float:
    try:
        v = float(x)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number, got {x!r}") from None
    if not np.isfinite(v):
        raise ValueError(f"{name} must be finite, got {v}")
    return v


# --------------------------------------------------------------------------- step response


def _first_crossing(t: np.ndarray, y: np.ndarray, level: float, sign: float) -> tuple[float, int]:
    """First time ``sign*(y - level) >= 0``, linearly interpolated; also the sample index.

    Returns ``(nan, -1)`` if the level is never reached.
    """
    reached = np.flatnonzero(sign * (y - level) >= 0)
    if reached.size == 0:
        return np.nan, -1
    k = int(reached[0])
    if k == 0:
        return float(t[0]), 0
    t0, t1, y0, y1 = t[k - 1], t[k], y[k - 1], y[k]
    return float(t0 + (t1 - t0) * (level - y0) / (y1 - y0)), k


def _settle_time(t: np.ndarray, y: np.ndarray, y_final: float, tol: float) -> float:
    """First time after which ``|y - y_final| <= tol`` holds for good (MATLAB's rule).

    Let i be the last sample with ``|y - y_final| > tol``. If there is none, the signal is
    settled from the start: ``t[0]``. If it is the last sample, the signal never settles:
    NaN. Otherwise the band edge is crossed between samples i and i+1, and the crossing is
    interpolated linearly, as MATLAB does for continuous-time responses.
    """
    outside = np.flatnonzero(np.abs(y - y_final) > tol)
    if outside.size == 0:
        return float(t[0])
    i = int(outside[-1])
    if i == t.size - 1:
        return np.nan
    edge = y_final + np.sign(y[i] - y_final) * tol
    return float(t[i] + (t[i + 1] - t[i]) * (edge - y[i]) / (y[i + 1] - y[i]))


def step_info(
    t,
    y,
    *,
    y_init=None,
    y_final=None,
    settling_threshold: float = 0.02,
    rise_limits: tuple[float, float] = (0.1, 0.9),
    abs_band=None,
) -> dict:
    """Step-response characteristics of a sampled signal, with MATLAB ``stepinfo`` semantics.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times [s], strictly increasing, N >= 2. Times in the result are values on
        this axis (as in MATLAB), so pass ``t - t_step`` to measure from a step at ``t_step``.
    y : array_like, shape (N,)
        The response [signal units, e.g. m or rad].
    y_init : float, optional
        Value before the step [signal units]. Default ``y[0]`` (MATLAB's default for data
        is 0; this module uses the first sample because simulated signals start at rest).
    y_final : float, optional
        Steady-state (target) value [signal units]. Default ``y[-1]``, as in MATLAB.
    settling_threshold : float
        Fraction ST in (0, 1) defining the relative settling band (MATLAB's
        ``SettlingTimeThreshold``, default 2 %).
    rise_limits : (float, float)
        Fractions (lo, hi), 0 <= lo < hi <= 1, of the way from ``y_init`` to ``y_final``
        that bound the rise time (MATLAB's ``RiseTimeLimits``, default 10 %–90 %).
    abs_band : float, optional
        Absolute settling band [signal units], > 0. Required when ``y_final == y_init``,
        where relative bands are undefined (a signal that should stay put, e.g. a swing
        angle or a hovering axis). When given, TransientTime and SettlingTime both become
        the first time after which ``|y - y_final| <= abs_band`` holds for the rest of the
        record, and the result says ``"band_mode": "absolute"``. (MATLAB's TransientTime,
        a fraction of the peak error, would still be defined; it is replaced so that both
        times mean one thing in this mode.) Pass ``y_final`` explicitly for a signal that
        should return to ``y_init``: the default ``y[-1]`` is never exactly ``y_init``, and
        a tiny ``d`` makes the percentages meaningless.

    Returns
    -------
    dict
        MATLAB's keys, all floats, plus ``"band_mode"`` (``"relative"`` or ``"absolute"``).
        With ``d = y_final - y_init`` and ``ynorm = (y - y_init) / d``:

        - ``RiseTime`` [s]: time from the first reaching of ``y_init + lo*d`` to the first
          reaching of ``y_init + hi*d``; each crossing linearly interpolated between the
          bracketing samples. NaN if ``hi`` is never reached.
        - ``TransientTime`` [s]: first time T with ``|y(t) - y_final| <= ST * emax`` for all
          t >= T, ``emax = max |y - y_final|`` over the record.
        - ``SettlingTime`` [s]: first time T with ``|y(t) - y_final| <= ST * |d|`` for all
          t >= T.
          For both: the time of the band-edge crossing after the last sample outside the
          band, linearly interpolated (``t[0]`` if no sample is outside), and **NaN if the
          last sample is still outside the band** (the signal never settles; MATLAB also
          returns NaN).
        - ``SettlingMin`` / ``SettlingMax`` [signal units]: min / max of y from the first
          sample at which the response has reached ``y_init + hi*d`` ("once the response has
          risen"); NaN if it never does. In absolute mode with ``d == 0``: over the whole
          record.
        - ``Overshoot`` [%]: ``max(0, 100 * max(ynorm - 1))``.
        - ``Undershoot`` [%]: ``max(0, -100 * min(ynorm))``.
        - ``Peak`` [signal units]: ``max |y - y_init|`` (equal to the pre-R2021b "peak
          absolute value of y" when ``y_init = 0``); ``PeakTime`` [s]: the (first) sample
          time at which it occurs. Both on the samples, not interpolated, as in MATLAB,
          whose printed Peak and PeakTime are those of its own step grid.

        When ``d == 0``, RiseTime, Overshoot and Undershoot are NaN (they are fractions of d).

    Notes
    -----
    Release followed: MATLAB R2021b (Control System Toolbox), the first release with
    ``TransientTime`` and the ``y_init`` argument, whose definitions (settling band a
    fraction of ``|y_final - y_init|``, percentages of ``ynorm``) the current documentation
    keeps. One fixed release is needed because the definitions changed: before R2021b,
    MATLAB's ``SettlingTime`` was what is now ``TransientTime`` (2 % of the peak error), so
    older papers' settling times may follow that definition.

    Interpolation: MathWorks' ``lsiminfo`` implementation interpolates the settling-band
    crossing linearly for continuous-time data ("for more accuracy") and uses the first
    sample after the last one outside the band only for discrete-time systems; this module
    always interpolates (simulated signals are samples of continuous ones). For a signal
    inside the band from the start MATLAB returns 0; this module returns ``t[0]``. The rise-time
    crossings are interpolated likewise. python-control's ``step_info`` interpolates
    neither, so its times differ from these by up to one sample interval.

    Negative steps (``y_final < y_init``) are handled through ``ynorm``: the mirrored
    signal gives the same times and percentages.
    """
    t, y = _time_and_signal(t, y)
    yi = float(y[0]) if y_init is None else _scalar("y_init", y_init)
    yf = float(y[-1]) if y_final is None else _scalar("y_final", y_final)
    st = _scalar("settling_threshold", settling_threshold)
    if not 0.0 < st < 1.0:
        raise ValueError(f"settling_threshold must be in (0, 1), got {st}")
    try:
        lo, hi = (float(v) for v in rise_limits)
    except (TypeError, ValueError):
        raise ValueError(f"rise_limits must be a pair of numbers, got {rise_limits!r}") from None
    if not 0.0 <= lo < hi <= 1.0:
        raise ValueError(f"rise_limits must satisfy 0 <= lo < hi <= 1, got {rise_limits!r}")
    d = yf - yi
    if abs_band is not None:
        abs_band = _scalar("abs_band", abs_band)
        if abs_band <= 0.0:
            raise ValueError(f"abs_band must be > 0, got {abs_band}")
    elif d == 0.0:
        raise ValueError(
            "abs_band is required when y_final == y_init (relative bands are undefined)"
        )

    # Peak of |y - y_init| (the first one if several samples tie), on the samples.
    k_peak = int(np.argmax(np.abs(y - yi)))
    out = {
        "RiseTime": np.nan,
        "TransientTime": np.nan,
        "SettlingTime": np.nan,
        "SettlingMin": np.nan,
        "SettlingMax": np.nan,
        "Overshoot": np.nan,
        "Undershoot": np.nan,
        "Peak": float(abs(y[k_peak] - yi)),
        "PeakTime": float(t[k_peak]),
        "band_mode": "relative" if abs_band is None else "absolute",
    }

    if abs_band is None:
        emax = float(np.max(np.abs(y - yf)))
        out["TransientTime"] = _settle_time(t, y, yf, st * emax)
        out["SettlingTime"] = _settle_time(t, y, yf, st * abs(d))
    else:
        out["TransientTime"] = out["SettlingTime"] = _settle_time(t, y, yf, abs_band)

    if d == 0.0:  # absolute mode: nothing to rise towards
        out["SettlingMin"], out["SettlingMax"] = float(y.min()), float(y.max())
        return out

    sign = float(np.sign(d))
    t_lo, _ = _first_crossing(t, y, yi + lo * d, sign)
    t_hi, k_hi = _first_crossing(t, y, yi + hi * d, sign)
    out["RiseTime"] = t_hi - t_lo
    if k_hi >= 0:
        out["SettlingMin"], out["SettlingMax"] = float(y[k_hi:].min()), float(y[k_hi:].max())
    ynorm = (y - yi) / d
    out["Overshoot"] = float(max(0.0, 100.0 * (ynorm.max() - 1.0)))
    out["Undershoot"] = float(max(0.0, -100.0 * ynorm.min()))
    return out


# --------------------------------------------------------------------------- other metrics


def swing_stats(t, theta_x, theta_y, *, t_arrive=None) -> dict:
    """Payload swing statistics (paper Table 3), in degrees.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times [s], strictly increasing.
    theta_x, theta_y : array_like, shape (N,)
        Cable swing angles [rad].
    t_arrive : float, optional
        Time [s] at which the vehicle arrives (e.g. the position settling time).

    Returns
    -------
    dict
        ``"max"``, ``"mean"``, ``"rms"``, ``"residual"``: each a list ``[for θx, for θy]``
        in degrees. max and mean are of ``|θ|``; rms is ``sqrt(mean(θ²))`` over the samples
        (not time-weighted; samples are assumed uniform). ``residual`` is ``max |θ|`` over
        the samples with ``t >= t_arrive``; NaN if ``t_arrive`` is None, NaN or after the
        last sample.
    """
    t, tx = _time_and_signal(t, theta_x, "theta_x")
    _, ty = _time_and_signal(t, theta_y, "theta_y")
    a = np.degrees(np.abs(np.vstack([tx, ty])))  # (2, N), |θ| in degrees
    residual = [np.nan, np.nan]
    if t_arrive is not None:
        ta = float(t_arrive)
        if ta <= t[-1]:
            residual = a[:, t >= ta].max(axis=1).tolist()
    return {
        "max": a.max(axis=1).tolist(),
        "mean": a.mean(axis=1).tolist(),
        "rms": np.sqrt(np.mean(a**2, axis=1)).tolist(),
        "residual": residual,
    }


def tracking_rms(t, y, y_ref) -> float:
    """Root-mean-square tracking error ``sqrt(mean((y - y_ref)²))`` [units of y].

    ``t`` [s] is validated (same length, strictly increasing); the mean is over samples.
    ``y`` and ``y_ref`` have shape (N,) or (N, k); for (N, k) the error is the Euclidean norm
    over the k columns at each sample (e.g. 3-D position error [m]).
    """
    t = _vector("t", t, min_len=2)
    if not np.all(np.diff(t) > 0):
        raise ValueError("t must be strictly increasing")
    y = np.asarray(y, dtype=float)
    r = np.asarray(y_ref, dtype=float)
    if y.shape != r.shape:
        raise ValueError(f"y and y_ref must have the same shape, got {y.shape} and {r.shape}")
    if y.ndim not in (1, 2) or y.shape[0] != t.size:
        raise ValueError(f"y must have shape (N,) or (N, k) with N = len(t) = {t.size}")
    if not (np.all(np.isfinite(y)) and np.all(np.isfinite(r))):
        raise ValueError("y and y_ref must be finite")
    e2 = (y - r) ** 2
    return float(np.sqrt(np.mean(e2 if e2.ndim == 1 else e2.sum(axis=1))))


def total_variation(u) -> float:
    """Total variation ``sum_i sum_j |u[i+1, j] - u[i, j]|`` [units of u].

    A chattering measure for the control input. ``u`` has shape (N,) or (N, k) (k input
    channels, e.g. thrust [N] and torques [N·m]: the sum mixes their units, so compare
    like with like). 0.0 for a single sample.
    """
    u = np.asarray(u, dtype=float)
    if u.ndim not in (1, 2) or u.shape[0] < 1:
        raise ValueError(f"u must have shape (N,) or (N, k) with N >= 1, got {u.shape}")
    if not np.all(np.isfinite(u)):
        raise ValueError("u must be finite")
    return float(np.abs(np.diff(u, axis=0)).sum())


def saturation_fraction(flags) -> float:
    """Fraction of samples (0..1, dimensionless) at which any saturation flag is set.

    ``flags`` has shape (N,) or (N, k) (one column per actuator); nonzero means saturated.
    """
    f = np.asarray(flags)
    if f.ndim not in (1, 2) or f.shape[0] < 1:
        raise ValueError(f"flags must have shape (N,) or (N, k) with N >= 1, got {f.shape}")
    f = f.astype(bool)
    return float(np.mean(f if f.ndim == 1 else f.any(axis=1)))


def min_value(x) -> float:
    """Minimum of a sampled signal [units of x], e.g. the minimum cable tension [N].

    NaN samples are an error (a NaN tension means the run failed; say so upstream).
    """
    x = _vector("x", np.ravel(np.asarray(x, dtype=float)))
    return float(x.min())


def delivery_time(
    t,
    position,
    swing,
    origin,
    target,
    *,
    settling_threshold: float = 0.02,
    position_band: float = 0.02,
    swing_band_deg: float = 1.0,
) -> float:
    """When a delivery is done: the first time [s, on ``t``'s axis] from which, for good,
    every axis of the vehicle is inside its band around ``target`` and the payload is
    still, ``max(|θx|, |θy|) <= swing_band_deg``: arriving is not enough, the payload must
    have stopped swinging too.

    A moving axis (``target != origin``) has the relative band ``settling_threshold *
    |target - origin|`` (step_info's SettlingTime), an axis that does not move the absolute
    ``position_band`` [m]. Each condition's time is the band-edge crossing after its last
    sample outside, linearly interpolated as in :func:`step_info`; the delivery time is the
    latest of them (all hold from then on). NaN if some condition still fails at the last
    sample.

    ``position`` (N, 3) [m], ``swing`` (N, 2) [rad], ``origin`` and ``target`` (3,) [m]:
    where the move starts and ends.
    """
    t = _vector("t", t, min_len=2)
    if not np.all(np.diff(t) > 0):
        raise ValueError("t must be strictly increasing")
    p = np.asarray(position, dtype=float)
    theta = np.asarray(swing, dtype=float)
    if p.shape != (t.size, 3) or theta.shape != (t.size, 2):
        raise ValueError(
            f"position must be (N, 3) and swing (N, 2) with N = {t.size}, "
            f"got {p.shape} and {theta.shape}"
        )
    if not (np.all(np.isfinite(p)) and np.all(np.isfinite(theta))):
        raise ValueError("position and swing must be finite")
    goal = np.asarray(target, dtype=float)
    start = np.asarray(origin, dtype=float)
    times = []
    for axis in range(3):
        step = abs(goal[axis] - start[axis])
        band = settling_threshold * step if step > 0 else position_band
        times.append(_settle_time(t, p[:, axis], float(goal[axis]), band))
    for j in range(2):
        times.append(_settle_time(t, np.degrees(theta[:, j]), 0.0, swing_band_deg))
    return math.nan if any(math.isnan(v) for v in times) else max(times)


def control_effort(u, rate_max) -> float:
    """The actuator effort of a run (dimensionless): ``sqrt(mean_k sum_j (u_kj /
    rate_max_j)^2)``, each actuator's rate as a fraction of its limit, the quantity the
    FT-MSSC's allocation minimises at each sample. Actuators with ``rate_max == 0`` (fixed
    tilts) are left out.

    ``u`` (N, k) [rate units per actuator], ``rate_max`` (k,) [the same units].
    """
    u = np.asarray(u, dtype=float)
    limit = np.asarray(rate_max, dtype=float)
    if u.ndim != 2 or u.shape[0] < 1 or limit.shape != (u.shape[1],):
        raise ValueError(
            f"u must be (N, k) with N >= 1 and rate_max (k,), got {u.shape}, {limit.shape}"
        )
    if not np.all(np.isfinite(u)):
        raise ValueError("u must be finite")
    used = limit > 0
    scaled = u[:, used] / limit[used]
    return float(np.sqrt(np.mean(np.sum(scaled**2, axis=1))))
