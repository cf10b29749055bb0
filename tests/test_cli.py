"""The ``slung`` command line: reproduce, run, demo."""

from __future__ import annotations

import io
import json
import shutil

import pytest

import slung.scenarios
from slung.cli import main
from slung.render import render_report
from slung.report import reproduce
from slung.scenarios import PAPER, scenario_file, shipped

FIFTH = """
name = "hop"
description = "A fifth scenario: a 1 m hop up."
[reference]
times = [0.0]
positions = [[0.0, 0.0, 1.0]]
[settings]
duration = 1.0
"""


@pytest.fixture
def five(tmp_path, monkeypatch):
    """The shipped folder with a fifth scenario file, hop.toml, dropped into it (a copy of
    the shipped files in a temporary folder that scenario_dir() points at)."""
    folder = tmp_path / "scenario_files"
    folder.mkdir()
    for name in shipped():
        shutil.copy(scenario_file(name), folder)
    (folder / "hop.toml").write_text(FIFTH)
    monkeypatch.setattr(slung.scenarios, "scenario_dir", lambda: folder)
    return folder


def test_reproduce_writes_report_metrics_and_figures(tmp_path, capsys, five):
    """The paper's four, also with a fifth file in the scenario folder (not run)."""
    out = tmp_path / "rep"
    assert main(["reproduce", "--out", str(out), "--seeds", "2"]) == 0
    summary = capsys.readouterr().out
    assert "reproduce: done in" in summary and "report.md" in summary
    for name in PAPER:
        assert name in summary

    report = (out / "report.md").read_text()
    for heading in (
        "## Which of the paper's claims hold here",
        "## Table 2: step-response characteristics",
        "## Table 3: payload swing [deg]",
        "## Multi-seed summaries (seeds 1..2, mean ± sample std)",
        "## The paper's own controller settings",
    ):
        assert heading in report
    assert "9.85e3" in report and "18.07" in report  # the paper's numbers beside ours

    metrics = json.loads((out / "metrics.json").read_text())
    assert set(metrics) == {"slung_version", "settings", "scenarios"}
    assert list(metrics["scenarios"]) == list(PAPER)  # not the fifth file's
    assert "hop" not in summary and "hop" not in report
    assert metrics["scenarios"]["intermittent_disturbance"]["adaptive"]["seeds"]["n"] == 2
    extras = json.loads((out / "extras.json").read_text())
    assert set(extras["draws"]["intermittent_disturbance"]) == {"0", "1", "2"}

    pngs = sorted(p.name for p in out.glob("*.png"))
    expected = [f"{n}_{kind}.png" for n in PAPER for kind in ("inputs", "states")]
    assert set(expected) <= set(pngs) and "paper_preset_states.png" in pngs
    for p in out.glob("*.png"):
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 20_000


def _short_copy(tmp_path, name, duration=2.0):
    text = scenario_file(name).read_text().replace("duration = 20.0", f"duration = {duration}")
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return path


def test_run_scenario_file(tmp_path, capsys):
    path = _short_copy(tmp_path, "intermittent_disturbance")
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--seed", "3"]) == 0
    text = capsys.readouterr().out
    assert "== robust ==" in text and "== adaptive ==" in text and "seed 3" in text
    assert "status ok" in text
    doc = json.loads((tmp_path / "out" / "intermittent_disturbance_metrics.json").read_text())
    assert set(doc["runs"]) == {"robust", "adaptive"}
    assert doc["runs"]["robust"]["draws"]["seed"] == 3
    assert (tmp_path / "out" / "intermittent_disturbance_states.png").is_file()


def test_run_one_controller(tmp_path, capsys):
    path = _short_copy(tmp_path, "step", 1.0)
    assert main(["run", str(path), "--controller", "robust"]) == 0
    text = capsys.readouterr().out
    assert "== robust ==" in text and "adaptive" not in text.split("==", 1)[1]


def test_run_reports_a_curve_by_its_tracking_error_and_a_step_by_its_delivery(tmp_path, capsys):
    assert main(["run", "quad_circle", "--controller", "robust", "--out", str(tmp_path / "c")]) == 0
    out = capsys.readouterr().out
    rms = [line for line in out.splitlines() if line.startswith("tracking RMS over t >= 5 s")]
    assert len(rms) == 1 and float(rms[0].rsplit(":", 1)[1]) < 0.02
    assert "arrival" not in out and "delivered" not in out
    assert main(["run", "quad_step", "--controller", "pid", "--out", str(tmp_path / "s")]) == 0
    out = capsys.readouterr().out
    assert "delivered [s]: 6.8" in out and "tracking RMS" not in out


def test_run_bad_file_names_file_and_key(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text("[reference]\ntimes = [0.0]\npositions = [[1, 0, 0]]\n[settings]\nstep = 1\n")
    assert main(["run", str(path)]) == 2
    err = capsys.readouterr().err
    assert str(path) in err and "settings.step" in err and "duration" in err


def test_demo(capsys):
    assert main(["demo", "--duration", "1"]) == 0
    text = capsys.readouterr().out
    assert "status ok" in text and "final position" in text


def test_scenarios_lists_shipped_files(capsys):
    assert main(["scenarios"]) == 0
    text = capsys.readouterr().out
    for name in shipped():
        assert f"{name}.toml" in text


def test_usage_errors():
    with pytest.raises(SystemExit):
        main([])
    with pytest.raises(SystemExit):
        main(["reproduce", "--seeds", "0"])


def test_a_fifth_file_is_shipped_listed_and_run_by_name(five, capsys):
    expected = (*PAPER, *sorted({p.stem for p in five.glob("*.toml")} - set(PAPER)))
    assert "hop" in expected and shipped() == expected
    assert main(["scenarios"]) == 0
    listing = capsys.readouterr().out.splitlines()
    assert [line.split()[0] for line in listing] == list(expected)
    assert dict(line.split()[:2] for line in listing)["hop"] == str(five / "hop.toml")

    assert main(["run", "hop", "--controller", "robust"]) == 0
    text = capsys.readouterr().out
    assert text.startswith("hop: A fifth scenario") and "== robust ==" in text
    assert "status ok" in text
    # a path still works, and a shipped name is not needed for it
    assert main(["run", str(five / "hop.toml"), "--controller", "robust"]) == 0
    assert capsys.readouterr().out.startswith("hop: A fifth scenario")


def test_run_unknown_name_lists_the_shipped_ones(five, capsys):
    assert main(["run", "hopp"]) == 2
    err = capsys.readouterr().err
    assert "'hopp'" in err and "step" in err and "hop" in err
    assert main(["run", "nowhere/hop.toml"]) == 2
    assert "nowhere/hop.toml" in capsys.readouterr().err


def test_a_fifth_file_does_not_break_reproduce(five):
    rep = reproduce(
        None,
        seeds=1,
        variants=False,
        figures=False,
        duration=0.5,
        progress=False,
        stream=io.StringIO(),
    )
    assert list(rep.metrics["scenarios"]) == list(PAPER)
    assert list(rep.plan.scenarios) == list(PAPER)
    assert "hop" not in render_report(rep)
