"""The bars of the fixed-rotor scenarios, measured (docs/control.md §12-14).

- ``quad_step``: every controller listed in the file ends (last 2 s) within 2 % of the
  target on each axis, with status ok and a peak swing (the largest of |θx| and |θy| over
  the run) of at most 25 deg;
- ``quad_circle``: ``geometric`` and ``robust`` track with a position RMS error below
  0.10 m over t >= 5 s.

Prints each measured figure beside its bar and ends with one JSON line of them all; the
exit status is 0 when every bar is measured and met, 1 otherwise (a scenario that cannot
be loaded, e.g. a reference kind this build lacks, is reported as not measured).

Run: ``python benches/bars.py``.
"""

from __future__ import annotations

import json
import sys
from typing import Any

import numpy as np

from slung.errors import ParameterError
from slung.metrics import tracking_rms
from slung.scenarios import preset

STEP_BAR_PCT = 2.0
SWING_BAR_DEG = 25.0
RMS_BAR_M = 0.10
CIRCLE_FROM_S = 5.0


def quad_step() -> dict[str, Any]:
    sc = preset("quad_step")
    target = np.asarray(sc.legs[-1].target)
    out = {}
    for name in sc.controllers:
        r, _ = sc.run(name)
        last = r.t >= r.t[-1] - 2.0
        error = np.abs(r.position[last] - target).max(axis=0) / np.abs(target)
        peak = float(np.degrees(np.abs(r.swing)).max())
        ok = r.status == "ok" and error.max() <= STEP_BAR_PCT / 100 and peak <= SWING_BAR_DEG
        out[name] = {
            "status": str(r.status),
            "last_2s_error_pct": (100 * error).tolist(),
            "peak_swing_deg": peak,
            "met": bool(ok),
        }
        print(
            f"quad_step {name:<10} status {r.status}, last 2 s error x, y, z "
            f"{', '.join(f'{100 * e:.3f}' for e in error)} % (bar {STEP_BAR_PCT:g} %), "
            f"peak swing {peak:.2f} deg (bar {SWING_BAR_DEG:g}): {'met' if ok else 'NOT met'}"
        )
    return out


def quad_circle() -> dict[str, Any]:
    try:
        sc = preset("quad_circle")
    except ParameterError as exc:
        print(f"quad_circle: not measured: {exc}")
        return {"measured": False, "reason": str(exc)}
    out: dict[str, Any] = {"measured": True}
    for name in ("geometric", "robust"):
        r, _ = sc.run(name)
        sel = r.t >= CIRCLE_FROM_S
        rms = tracking_rms(r.t[sel], r.position[sel], r.reference[sel])
        ok = r.status == "ok" and rms < RMS_BAR_M
        out[name] = {"status": str(r.status), "rms_m": rms, "met": bool(ok)}
        print(
            f"quad_circle {name:<10} status {r.status}, position RMS over t >= "
            f"{CIRCLE_FROM_S:g} s {rms:.4f} m (bar < {RMS_BAR_M:g} m): "
            f"{'met' if ok else 'NOT met'}"
        )
    return out


def main() -> int:
    figures = {"quad_step": quad_step(), "quad_circle": quad_circle()}
    print(json.dumps(figures))
    step_met = all(v["met"] for v in figures["quad_step"].values())
    circle = figures["quad_circle"]
    circle_met = circle["measured"] and all(
        v["met"] for k, v in circle.items() if isinstance(v, dict)
    )
    return 0 if step_met and circle_met else 1


if __name__ == "__main__":
    sys.exit(main())
