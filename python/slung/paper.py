"""What the paper publishes, quoted: its Tables 1-3, its claims and its performance aims.

Nothing here is computed: these are the paper's numbers, as printed (Table 2 as strings,
so that the report shows them exactly as the paper does). ``docs/reproduce.md`` explains
how each maps to what slung measures. The report renders ours beside them
(:mod:`slung.render`) and the claims are judged in :mod:`slung.claims`.
"""

from __future__ import annotations

from .scenarios import PAPER

__all__ = [
    "AIM_SWING_DEG",
    "AIM_SWING_TIME_S",
    "CLAIM_SETTLING_CUT_PCT",
    "CLAIM_SWING_FACTOR",
    "CLAIM_UNDERSHOOT_CUT_PCT",
    "PAPER_SIM",
    "PAPER_TABLE2",
    "PAPER_TABLE3",
    "TABLE1_GAMMA",
    "TABLE1_K",
    "TABLE1_Q",
]

PAPER_SIM: dict[str, int] = {name: i + 1 for i, name in enumerate(PAPER)}
"""The paper's simulation number of each of our scenarios (Sim 1 = ``step``, ...)."""

# Table 2, columns: Sim 1 robust, adaptive, Sim 2 robust, adaptive, ... Sim 4 adaptive.
PAPER_TABLE2: dict[str, tuple[str, ...]] = {
    "RiseTime": ("3.04e-5", "1.84e-5", "0.018", "3.8e-4", "0.0063", "0.056", "0.0033", "0.052"),
    "TransientTime": ("8.23", "9.13", "10.5", "11.72", "8.43", "9.34", "8.31", "9.7"),
    "SettlingTime": ("19.95", "20.00", "19.98", "20.00", "19.89", "19.95", "18.87", "19.86"),
    "SettlingMin": ("-0.11", "-0.06", "-0.04", "-0.03", "-0.11", "-0.07", "-0.11", "-0.07"),
    "SettlingMax": ("0.03", "0.03", "0.04", "0.02", "0.02", "0.01", "0.03", "0.02"),
    "Overshoot": ("9.85e3", "1.46e3", "4.08e3", "7.13e2", "4.76e3", "3.38e3", "9.21e3", "3.97e3"),
    "Undershoot": ("1.25e4", "0.7e3", "4.04e3", "1.02e2", "5.87e3", "3.35e3", "4.15e3", "3.72e3"),
    "Peak": ("0.14", "0.079", "0.04", "0.04", "0.138", "0.07", "0.14", "0.076"),
    "PeakTime": ("0.78", "0.84", "0.75", "0.81", "0.77", "0.83", "0.78", "0.83"),
}

# Table 3 [deg]: (max θx, max θy, mean θx, mean θy, RMS θx, RMS θy).
PAPER_TABLE3: dict[tuple[str, str], tuple[float, ...]] = {
    ("step", "robust"): (18.07, 11.22, 0.092, 2.2, 2.6, 2.9),
    ("step", "adaptive"): (4.63, 3.32, 0.024, 1.2, 1.1, 1.81),
    ("square", "robust"): (10.24, 11.17, 0.049, 3.5, 2.1, 4.8),
    ("square", "adaptive"): (2.67, 3.09, 0.013, 1.3, 0.81, 1.61),
    ("constant_disturbance", "robust"): (12.07, 52.74, 1.1, 6.35, 9.1, 7.17),
    ("constant_disturbance", "adaptive"): (3.25, 15.74, 0.2, 2.04, 1.11, 2.23),
    ("intermittent_disturbance", "robust"): (2.83, 12.07, 0.19, 6.25, 9.1, 7.05),
    ("intermittent_disturbance", "adaptive"): (0.81, 3.41, 0.02, 0.91, 1.12, 5.92),
}

# Table 1's controller settings (the ``paper`` controller preset; tests/test_report.py
# checks that the preset has them).
TABLE1_Q: tuple[tuple[int, int], ...] = ((6, 10), (15, 19), (9, 13))
"""The exponents Q_1..Q_3, as the fractions the paper prints (numerator, denominator)."""
TABLE1_GAMMA = 1.5
"""gamma, outside the theorem's 0 < gamma < 1."""
TABLE1_K: tuple[float, ...] = (2.0, 6.0, 50.0)
"""The gains k_1..k_3 [1/s]."""

CLAIM_SETTLING_CUT_PCT = 20
"""Abstract, §4, §5: the adaptive law cuts the settling time by about this much [%]."""
CLAIM_UNDERSHOOT_CUT_PCT = 30
"""§4, §5: the adaptive law cuts the undershoot by about this much [%]."""
CLAIM_SWING_FACTOR = "3-4"
"""Table 3: the adaptive peak swing is this many times smaller than the robust one."""
AIM_SWING_DEG = 1.0
"""§3's performance aim: the swing is suppressed to at most this [deg] ..."""
AIM_SWING_TIME_S = 2.0
"""... within a finite time shorter than this [s]."""
