"""Delivery of the paper's step with and without the swing-aware reference, against the bar
of docs/references.md §4.

Runs the shipped scenarios ``step`` (the paper's step reference) and ``step_shaped`` (the
same step along a ZV-shaped, acceleration-limited move) with the robust and the adaptive
FT-MSSC and measures, for each:

* ``delivered_s``: from when every axis stays within 2 % of its step of the target and
  max(|theta_x|, |theta_y|) < 1 deg (:func:`slung.metrics.delivery_time`);
* ``peak_swing_deg``: the largest |theta_x| or |theta_y| over the run;
* ``reference_speed``, ``reference_acceleration``: the largest speed [m/s] and
  acceleration [m/s^2] the reference asks for along its path (logged by the core);
* ``status``.

The bar: ``step_shaped`` with the robust controller delivered by 6.0 s with a peak swing
of at most 9 deg, status ok, within the paper step's limits (1 m/s, 1.5 m/s^2). Prints a
table, then, as its last line, one JSON object with the figures and the bar's verdict.
Simulated figures, not timings: the same on every machine.

Run: ``python benches/delivery.py``.
"""

from __future__ import annotations

import json
import sys
from typing import Any

import numpy as np

from slung.metrics import delivery_time
from slung.scenarios import preset

BAR = {
    "delivered_s": 6.0,
    "peak_swing_deg": 9.0,
    "reference_speed": 1.0,
    "reference_acceleration": 1.5,
}


def measure(name: str, controller: str) -> dict[str, Any]:
    scenario = preset(name)
    result, _ = scenario.run(controller)
    leg = scenario.legs[-1]
    return {
        "status": str(result.status),
        "delivered_s": delivery_time(
            result.t, result.position, result.swing, leg.origin, leg.target
        ),
        "peak_swing_deg": float(np.degrees(np.abs(result.swing)).max()),
        "reference_speed": float(np.linalg.norm(result.reference_velocity, axis=1).max()),
        "reference_acceleration": float(
            np.linalg.norm(result.reference_acceleration, axis=1).max()
        ),
    }


def main(argv: list[str]) -> dict[str, Any]:
    del argv
    figures: dict[str, Any] = {}
    header = ("scenario", "controller", "delivered", "peak", "v_ref", "a_ref")
    print("{:12s} {:10s} {:>9s} {:>6s} {:>6s} {:>6s}  status".format(*header))
    for name in ("step", "step_shaped"):
        for controller in ("robust", "adaptive"):
            f = measure(name, controller)
            figures[f"{name}/{controller}"] = f
            print(
                f"{name:12s} {controller:10s} {f['delivered_s']:9.3f} {f['peak_swing_deg']:6.2f} "
                f"{f['reference_speed']:6.3f} {f['reference_acceleration']:6.3f}  {f['status']}"
            )
    shaped = figures["step_shaped/robust"]
    eps = 1e-9  # the reference's limits are reached to round-off
    figures["bar_met"] = bool(
        shaped["status"] == "ok"
        and shaped["delivered_s"] <= BAR["delivered_s"]
        and shaped["peak_swing_deg"] <= BAR["peak_swing_deg"]
        and shaped["reference_speed"] <= BAR["reference_speed"] + eps
        and shaped["reference_acceleration"] <= BAR["reference_acceleration"] + eps
    )
    figures["margin"] = {
        "delivered_s": BAR["delivered_s"] - shaped["delivered_s"],
        "peak_swing_deg": BAR["peak_swing_deg"] - shaped["peak_swing_deg"],
    }
    print(
        f"bar (step_shaped, robust: delivered <= {BAR['delivered_s']} s, peak <= "
        f"{BAR['peak_swing_deg']} deg): {'met' if figures['bar_met'] else 'NOT met'}, "
        f"{figures['margin']['delivered_s']:.3f} s and {figures['margin']['peak_swing_deg']:.2f} "
        "deg below"
    )
    print(json.dumps(figures))
    return figures


if __name__ == "__main__":
    main(sys.argv[1:])
