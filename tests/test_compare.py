"""``slung compare``: every controller, swing feedback off and on; the table and the ranking
take their numbers from the runs (checked against comparison.json and against the runs
themselves), the files go through OutputDir, the exit status says whether every run ended
ok. On the fixed-rotor step only, to keep it short."""

from __future__ import annotations

import io
import json
import math
import re

import numpy as np
import pytest

import slung.comparison
from slung.cli import main
from slung.comparison import CONTROLLERS, SWING, compare, ranked
from slung.metrics import delivery_time
from slung.scenarios import preset


@pytest.fixture(scope="module")
def quad(tmp_path_factory):
    out = tmp_path_factory.mktemp("compare")
    stream = io.StringIO()
    comparison = compare(out, scenarios=("quad_step",), progress=False, stream=stream)
    return out, comparison, stream.getvalue()


def test_every_controller_runs_with_the_swing_feedback_off_and_on(quad):
    out, comparison, console = quad
    assert [(e.controller, e.swing) for e in comparison.entries] == [
        (c, s) for c in CONTROLLERS for s in SWING
    ]
    for e in comparison.entries:
        assert e.swing_gain == (0.0 if e.swing == "off" else 2.0)
        assert e.figures.kind == "step" and e.figures.status == "ok"
    names = sorted(p.name for p in out.iterdir() if not p.name.startswith("."))
    assert names == [
        "compare_quad_step_swing_off.png",
        "compare_quad_step_swing_on.png",
        "comparison.json",
        "comparison.md",
    ]
    assert "slung compare: 8 runs" in console


def test_the_figures_are_those_of_the_runs(quad):
    _, comparison, _ = quad
    sc = preset("quad_step")
    for e in comparison.entries:
        r = comparison.results[(e.scenario, e.controller, e.swing)]
        deg = np.degrees(np.abs(r.swing)).max(axis=1)
        assert e.figures.peak_swing_deg == deg.max()
        assert e.figures.residual_swing_deg == deg[r.t >= r.t[-1] - 2.0].max()
        expected = delivery_time(r.t, r.position, r.swing, (0.0, 0.0, 0.0), (3.0, 2.0, 1.0))
        assert e.figures.delivered_s == expected or (
            math.isnan(expected) and math.isnan(e.figures.delivered_s)
        )
        assert e.figures.arrival_s <= e.figures.delivered_s or math.isnan(e.figures.delivered_s)
    assert sc.metrics.swing_band_deg == 1.0


def test_the_text_takes_every_number_from_the_runs(quad):
    out, comparison, _ = quad
    text = (out / "comparison.md").read_text()
    doc = json.loads((out / "comparison.json").read_text())
    assert len(doc["runs"]) == 8
    rows = re.findall(r"^\| (\w+) \| (off|on), ([\d.]+) \| (\w+) \| (.*) \|$", text, re.M)
    assert len(rows) == 8
    for (controller, swing, gain, status, rest), run in zip(rows, doc["runs"]):
        assert (controller, swing, float(gain), status) == (
            run["controller"],
            run["swing_feedback"],
            run["swing_gain"],
            run["status"],
        )
        cells = [c.strip() for c in rest.split("|")]
        shown = [run["arrival_s"], run["delivered_s"], run["peak_swing_deg"]]
        for cell, value in zip(cells, shown):
            assert cell == ("never" if value is None else f"{value:.2f}")
        assert cells[3] == f"{run['residual_swing_deg']:.3f}"
        assert cells[4] == f"{run['effort']:.3f}"
        assert cells[5] == f"{run['saturation_pct']:.2f}"
    # The ranking: in order of delivered time, each with its own number.
    for swing in SWING:
        line = next(
            t for t in text.splitlines() if t.startswith(f"- `quad_step`, swing feedback {swing}")
        )
        order = [e.controller for e in ranked(comparison, "quad_step", swing)]
        listed = line.split(": ", 1)[1].split("; least peak swing")[0].split(", ")
        assert [item.split()[0] for item in listed] == order
        for e in ranked(comparison, "quad_step", swing):
            if math.isfinite(e.figures.delivered_s):
                assert f"{e.controller} {e.figures.delivered_s:.2f} s" in line
    assert "fixed rotors" in text and "swing feedback" in text and "k_s = 0" in text


def test_the_command_checks_its_directory_first_and_reports_the_statuses(tmp_path, monkeypatch):
    monkeypatch.setattr(slung.comparison, "SCENARIOS", ("quad_step", "not_shipped"))
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "mine.txt").write_text("keep")
    assert main(["compare", "--out", str(foreign), "--quiet"]) == 2
    assert sorted(p.name for p in foreign.iterdir()) == ["mine.txt"]
    out = tmp_path / "cmp"
    assert main(["compare", "--out", str(out), "--quiet"]) == 0
    assert (out / "comparison.md").is_file()
    assert main(["compare", "--out", str(out), "--quiet"]) == 0  # its own directory again


def test_a_circle_is_a_curve_measured_by_its_tracking_error_and_a_shaped_move_a_step():
    from slung.batch import Job
    from slung.evaluation import compare_figures

    circle, move = preset("quad_circle"), preset("step_shaped")
    assert circle.curve and not move.curve
    for name in ("robust", "geometric"):
        result, _ = circle.run(name)
        f = compare_figures(Job(circle, name, label=name), result)
        assert f.kind == "curve" and math.isnan(f.arrival_s) and math.isnan(f.delivered_s)
        # The swing feedback on the offset beyond the circle's quasi-static one: the vehicle
        # stays on the circle to millimetres (on the plain offset: 6-8 cm).
        assert 0.0 < f.tracking_rms_m < 0.02, (name, f.tracking_rms_m)
    result, _ = move.run("robust")
    f = compare_figures(Job(move, "robust", label="robust"), result)
    assert f.kind == "step" and f.delivered_s < 6.0 and math.isnan(f.tracking_rms_m)
