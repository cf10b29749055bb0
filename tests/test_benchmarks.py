"""The side-by-side benchmark runs and reports its figures (no timing is asserted here:
speed is measured by the benchmark itself, never by a test that could flake)."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

BENCHES = Path(__file__).resolve().parent.parent / "benches"


def test_side_by_side_quick_run_prints_its_json_figures(capsys):
    spec = importlib.util.spec_from_file_location("side_by_side", BENCHES / "side_by_side.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["side_by_side"] = module
    spec.loader.exec_module(module)
    figures = module.main(["--quick"])
    last = capsys.readouterr().out.strip().splitlines()[-1]
    assert json.loads(last) == json.loads(json.dumps(figures))
    for key in (
        "plant_steps_per_s",
        "plant_moving_steps_per_s",
        "closed_loop_steps_per_s",
        "numpy_ratio",
        "batch_scaling",
        "peak_mem_mb",
        "gym_env_steps_per_s",
        "gym_setpoint_env_steps_per_s",
    ):
        assert figures[key] > 0, key
