"""The reproduction's report (slung.render) and the paper's numbers (slung.paper)."""

from __future__ import annotations

import io
import re
import warnings

import pytest

import slung.report
from slung import Controller, TheoryWarning, paper
from slung.render import render_report
from slung.report import reproduce


@pytest.fixture(scope="module")
def short():
    """A tiny reproduction: 2 s runs, one seed, no variants, no figures; ``report.md``
    rendered from it."""
    rep = reproduce(
        None,
        seeds=1,
        amplitude=3.0,
        variants=False,
        figures=False,
        duration=2.0,
        progress=False,
        stream=io.StringIO(),
    )
    return rep, render_report(rep)


def test_prose_takes_the_run_length_from_what_was_run(short):
    rep, text = short
    intro = next(line for line in text.splitlines() if "closed-loop runs" in line)
    assert f"{len(rep.plan.jobs)} closed-loop runs of 2 s in" in intro
    assert "plus 1 seeds (1..1)" in intro
    table3 = next(line for line in text.splitlines() if line.startswith("Ours: max, mean"))
    assert "over the 2 s " in table3
    assert "never (in the 2 s)" in text  # the swing never settles within 2 s
    assert not re.search(r"\b20 s\b", text), "a run length of 20 s is quoted"
    assert "(seeds 1..1, mean ± sample std)" in text
    assert "constant_disturbance ×3 " in text and "applies 3 times the paper's D" in text


def test_prose_numbers_follow_the_scenarios(short):
    _, text = short
    assert "Sim 1 `step` to (3, 2, 1) m" in text
    assert "a corner every 4 s" in text
    assert "D = (0.1u1, 0.05u2, 0.025u3) m/s²" in text
    assert "Poisson pulses, 0.5/s, U(0.05, 0.3) s, ±5 m/s² per axis" in text
    assert "All start at rest at the origin, attitude (0.3, 0.4, 0.5) rad." in text
    assert "(x: 4-8 s, y: 8-12 s; times from the leg's start); z never moves" in text
    assert "absolute ±2 cm band" in text and "2 % band" in text
    assert "at most M·0.1 m/s² = 0.5 N, next to a weight of ~59 N" in text


def test_sections_and_paper_numbers(short):
    _, text = short
    for heading in (
        "## Which of the paper's claims hold here",
        "## Table 2: step-response characteristics",
        "### Table 2b: step metrics of the swing angles [deg], absolute band ±1 deg",
        "### Sim 2 (`square`) per leg",
        "## Table 3: payload swing [deg]",
        "## Other figures (reference runs)",
        "## Random draws of the seed-0 runs",
        "## The paper's own controller settings",
    ):
        assert heading in text
    assert "## Variations of the adaptive law" not in text  # variants=False
    assert "## Figures" not in text  # figures=False
    assert "9.85e3" in text and "18.07 / " in text  # Tables 2 and 3 beside ours
    assert "(Q = 6/10, 15/19, 9/13, gamma = 1.5, k = 2, 6, 50)" in text
    assert "(the paper reports a 52.74 deg swing here)" in text
    assert "(e.g. 9.13 vs 8.23 s)" in text


def test_every_claim_is_reported_once_with_its_verdict(short):
    rep, text = short
    assert [c.key for c in rep.claims] == [
        "settling",
        "undershoot",
        "swing",
        "chattering",
        "swing_aim",
        "paper_settings",
    ]
    for claim in rep.claims:
        assert text.count(f"- **{claim.verdict.upper()}**: {claim.text}") == 1
        assert f"[{claim.verdict}] {claim.text}" in rep.summary
    assert text.count("Verdict: ") == 1  # the paper preset's, in its own section


def test_claims_are_judged_once(monkeypatch, tmp_path):
    calls = []
    judge = slung.report.judge

    def counting(*args, **kwargs):
        calls.append(1)
        return judge(*args, **kwargs)

    monkeypatch.setattr(slung.report, "judge", counting)
    reproduce(
        tmp_path,
        seeds=1,
        variants=False,
        figures=False,
        duration=0.5,
        progress=False,
        stream=io.StringIO(),
    )
    assert len(calls) == 1
    assert (tmp_path / "report.md").read_text().startswith("# slung reproduction")


def test_table1_is_the_paper_preset():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TheoryWarning)
        ctrl = Controller.preset("paper")
    assert ctrl.q == tuple(a / b for a, b in paper.TABLE1_Q)
    assert ctrl.gamma == paper.TABLE1_GAMMA
    assert ctrl.k == paper.TABLE1_K


def test_paper_tables_cover_the_four_simulations():
    names = ["step", "square", "constant_disturbance", "intermittent_disturbance"]
    assert list(paper.PAPER_SIM) == names
    assert all(len(v) == 2 * len(paper.PAPER_SIM) for v in paper.PAPER_TABLE2.values())
    assert set(paper.PAPER_TABLE3) == {
        (n, c) for n in paper.PAPER_SIM for c in ("robust", "adaptive")
    }
