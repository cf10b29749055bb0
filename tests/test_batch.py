"""The batch API: many runs across threads in Rust give exactly what each gives alone."""

from __future__ import annotations

import numpy as np
import pytest

import slung
from slung import _core
from slung.progress import ProgressBar
from slung.sim import run_config


def runs(count: int) -> list[dict]:
    """Different closed-loop runs: initial roll, target and a force disturbance vary."""
    out = []
    for i in range(count):
        out.append(
            dict(
                control=slung.Controller() if i % 3 else slung.Controller.adaptive_default(),
                reference=slung.Waypoints.hold((1.0 + 0.2 * i, -0.5, 0.3)),
                initial=slung.Initial(euler=(0.05 * i, -0.1, 0.2)),
                settings=slung.Settings(duration=1.5, log_every=5),
                disturbance=slung.Disturbance(
                    force=slung.Schedule.pulses([0.5], [0.2], [[0.5 * i, -1.0, 0.0]])
                ),
            )
        )
    return out


def test_batch_equals_each_run_alone_bit_for_bit_and_keeps_order():
    specs = runs(7)
    batch = slung.simulate_batch(specs, threads=2, chunk_size=3)
    alone = [slung.simulate(**spec) for spec in specs]
    assert len(batch) == len(alone)
    for b, a in zip(batch, alone):
        assert b.arrays.keys() == a.arrays.keys()
        for name in a.arrays:
            np.testing.assert_array_equal(b.arrays[name], a.arrays[name], err_msg=name)
        assert b.status == a.status == "ok"
    # The runs differ, so equality above is not trivially true of identical inputs.
    assert not np.array_equal(batch[0].position, batch[1].position)


def test_reduce_keeps_only_the_summaries():
    specs = runs(4)
    peaks = slung.simulate_batch(specs, reduce=lambda r: float(np.abs(r.swing).max()))
    alone = [float(np.abs(slung.simulate(**spec).swing).max()) for spec in specs]
    assert peaks == alone


def test_thread_count_does_not_change_results():
    configs = [run_config(**spec) for spec in runs(4)]
    one, _ = _core.simulate_batch(configs, 1)
    two, _ = _core.simulate_batch(configs, 2)
    for a, b in zip(one, two):
        np.testing.assert_array_equal(a["final_state"], b["final_state"])


def test_a_diverging_run_is_returned_with_its_status_not_raised():
    specs = runs(2)
    specs[1]["disturbance"] = slung.Disturbance(torque=slung.Schedule.constant([50.0, 0, 0]))
    specs[1]["control"] = None
    results = slung.simulate_batch(specs)
    assert results[0].status == "ok"
    assert results[1].status == "diverged"
    assert results[1].failure["state"].startswith("body_rate")


def test_a_bad_configuration_names_its_index():
    configs = [run_config(**spec) for spec in runs(3)]
    configs[2]["settings"]["dt"] = -1.0
    with pytest.raises(slung.ParameterError, match=r"^run 2: settings\.dt = -1\.0") as err:
        _core.simulate_batch(configs, 2)
    assert err.value.parameter == "settings.dt"


def test_progress_moves_chunk_by_chunk(monkeypatch):
    seen = []

    class Recorder(ProgressBar):
        def update(self, done: int, total: int) -> bool:
            seen.append((done, total))
            return super().update(done, total)

    monkeypatch.setattr(slung.batch, "ProgressBar", Recorder)
    slung.simulate_batch(runs(5), threads=2, chunk_size=2, progress=True)
    assert seen == [(2, 5), (4, 5), (5, 5)]
