"""The paper's claims judged on hand-made records (slung.claims), table by table."""

from __future__ import annotations

import math

import pytest

from slung.claims import (
    DEAD_BAND_PCT,
    Context,
    ControllerFigures,
    PresetRun,
    ScenarioFigures,
    SwingRun,
    compare,
    comparison_claims,
    paper_settings_claim,
    swing_claim,
)
from slung.render import evidence

NAN = math.nan
INF = math.inf

# --------------------------------------------------------------------------- one comparison

# (robust, adaptive, options, outcome, change [%]); lower is better unless told.
COMPARE = [
    # the 5 % dead band, on either side
    (100.0, 104.9, {}, "same", 4.9),
    (100.0, 95.1, {}, "same", -4.9),
    (100.0, 105.0, {}, "worse", 5.0),  # 5 % itself is outside the band
    (100.0, 95.0, {}, "better", -5.0),
    (100.0, 110.0, {}, "worse", 10.0),
    (100.0, 80.0, {}, "better", -20.0),
    (-2.0, -1.0, {}, "worse", 50.0),  # relative to |robust|
    # equal values
    (3.25, 3.25, {}, "same", 0.0),
    (0.0, 0.0, {}, "same", 0.0),
    # a change from zero is infinite
    (0.0, 1.0, {}, "worse", INF),
    (0.0, -1.0, {}, "better", -INF),
    # higher is better
    (100.0, 110.0, {"lower_is_better": False}, "better", 10.0),
    (100.0, 97.0, {"lower_is_better": False}, "same", -3.0),
    # times never reached
    (NAN, NAN, {"nan_is_never": True}, "not compared", NAN),  # never vs never
    (4.7, NAN, {"nan_is_never": True}, "worse", INF),  # adaptive never arrives
    (NAN, 4.7, {"nan_is_never": True}, "better", -INF),  # robust never arrives
    # undefined figures are not compared
    (NAN, NAN, {}, "not compared", NAN),
    (4.7, NAN, {}, "not compared", NAN),
    (NAN, 4.7, {}, "not compared", NAN),
    # a custom band
    (100.0, 108.0, {"dead_band_pct": 10.0}, "same", 8.0),
]


@pytest.mark.parametrize(("robust", "adaptive", "options", "outcome", "change"), COMPARE)
def test_compare(robust, adaptive, options, outcome, change):
    got_outcome, got_change = compare(robust, adaptive, **options)
    assert got_outcome == outcome
    if math.isnan(change):
        assert math.isnan(got_change)
    else:
        assert got_change == pytest.approx(change)


def test_dead_band_is_five_percent():
    assert DEAD_BAND_PCT == 5.0


# --------------------------------------------------------------------------- comparison claims


def figures(arrival=5.0, undershoot=0.03, swing=14.0, tv=20.0) -> ControllerFigures:
    return ControllerFigures(
        arrival_s=arrival,
        undershoot_pct=undershoot,
        peak_swing_deg=swing,
        control_total_variation=tv,
    )


def scenario(name, robust_arrival, adaptive_arrival, seeds=0) -> ScenarioFigures:
    """A scenario in which only the arrival times differ."""
    return ScenarioFigures(name, figures(robust_arrival), figures(adaptive_arrival), seeds)


# (arrival times per scenario (robust, adaptive), verdict, outcomes)
SETTLING = [
    ([(5.0, 4.0), (6.0, 4.5)], "holds", ["better", "better"]),
    ([(5.0, 6.0), (6.0, 6.1)], "does not hold", ["worse", "same"]),
    ([(5.0, 5.1), (6.0, 5.9)], "does not hold", ["same", "same"]),
    ([(5.0, 4.0), (6.0, 7.0)], "holds in some scenarios only", ["better", "worse"]),
    # never vs never is left out: it is neither a comparison nor one being better
    ([(5.0, 4.0), (NAN, NAN)], "holds", ["better", "not compared"]),
    ([(5.0, 6.0), (NAN, NAN)], "does not hold", ["worse", "not compared"]),
    ([(NAN, NAN), (NAN, NAN)], "not testable here", ["not compared", "not compared"]),
    # one never arrives: the one that arrives is better
    ([(NAN, 5.0)], "holds", ["better"]),
    ([(5.0, NAN)], "does not hold", ["worse"]),
]


@pytest.mark.parametrize(("arrivals", "verdict", "outcomes"), SETTLING)
def test_settling_claim(arrivals, verdict, outcomes):
    scenarios = [scenario(f"s{i}", r, a) for i, (r, a) in enumerate(arrivals)]
    claims = {c.key: c for c in comparison_claims(scenarios, Context())}
    settling = claims["settling"]
    assert settling.verdict == verdict
    assert [c.outcome for c in settling.comparisons] == outcomes
    # the other figures are equal everywhere: no difference, so no claim holds
    for key in ("undershoot", "swing", "chattering"):
        assert claims[key].verdict == "does not hold"
        assert {c.outcome for c in claims[key].comparisons} == {"same"}


def test_never_vs_never_is_worded_as_no_comparison():
    claim = comparison_claims([scenario("square", NAN, NAN)], Context())[0]
    (line,) = evidence(claim, Context())
    assert "no comparison" in line
    for word in ("better", "worse", "no different", "%"):
        assert word not in line


def test_undefined_figure_is_not_compared():
    sc = ScenarioFigures("step", figures(swing=NAN), figures(swing=10.0))
    claim = {c.key: c for c in comparison_claims([sc], Context())}["swing"]
    assert claim.comparisons[0].outcome == "not compared"
    assert claim.verdict == "not testable here"


def test_comparison_evidence_names_basis_and_change():
    sc = scenario("intermittent_disturbance", 7.5, 8.03, seeds=20)
    claim = comparison_claims([sc], Context())[0]
    (line,) = evidence(claim, Context())
    assert line == (
        "intermittent_disturbance (mean of 20 seeds): robust 7.50, adaptive 8.03 (+7 %): "
        "adaptive worse"
    )


def test_measured_text_uses_the_context():
    ctx = Context(settling_pct=5.0, moving_legs={"square": 4, "line": 1})
    settling = comparison_claims([scenario("step", 1.0, 1.0)], ctx)[0]
    assert "inside their 5 % bands; square: mean over its 4 legs" in settling.measured
    assert "line" not in settling.measured


# --------------------------------------------------------------------------- swing aim


def swing(settled, arrival=5.0, last_waypoint=0.0, pulses=()) -> SwingRun:
    return SwingRun("step", "robust", settled, arrival, last_waypoint, tuple(pulses), 0.1)


# (run, within the aim, reference, after [s])
SWING = [
    (swing(6.5), True, "arrival", 1.5),
    (swing(7.0), False, "arrival", 2.0),  # the aim is < 2 s
    (swing(7.5), False, "arrival", 2.5),
    (swing(3.0), True, "arrival", -2.0),  # settled before arrival
    (swing(NAN), False, "arrival", NAN),  # never settles
    (swing(19.0, arrival=NAN, last_waypoint=16.0), False, "last waypoint", 3.0),
    (swing(17.0, arrival=NAN, last_waypoint=16.0), True, "last waypoint", 1.0),
    # the last pulse that ended between arrival and settling
    (swing(14.5, arrival=5.6, pulses=[3.0, 9.0, 14.1, 16.0]), True, "pulse", 0.4),
    (swing(14.5, arrival=5.6, pulses=[3.0, 16.0]), False, "arrival", 8.9),
]


@pytest.mark.parametrize(("run", "within", "reference", "after"), SWING)
def test_swing_outcome(run, within, reference, after):
    (outcome,) = swing_claim([run], Context()).swing
    assert outcome.within_aim is within
    assert outcome.reference == reference
    if math.isnan(after):
        assert math.isnan(outcome.after_s)
    else:
        assert outcome.after_s == pytest.approx(after)


@pytest.mark.parametrize(
    ("settled", "verdict"),
    [
        ([6.0, 6.5], "holds"),
        ([8.0, NAN], "does not hold"),
        ([6.0, NAN], "holds in some runs only"),
    ],
)
def test_swing_verdict(settled, verdict):
    assert swing_claim([swing(s) for s in settled], Context()).verdict == verdict


def test_swing_evidence_uses_band_and_duration():
    ctx = Context(swing_band_deg=2.0, duration_s=6.0)
    claim = swing_claim([swing(NAN)], ctx)
    assert "±2 deg" in claim.measured
    (line,) = evidence(claim, ctx)
    assert "never (in the 6 s)" in line and "±2 deg" in line


# --------------------------------------------------------------------------- paper settings


OK = PresetRun("paper", "ok")
DIVERGED = PresetRun("paper", "diverged", 10.78, "theta_y", diverged=True)
LOST = PresetRun("paper_adaptive", "ok", lost_time_s=2.47)
SWUNG = PresetRun("paper_adaptive", "ok", swing_over_90_time_s=3.0)
SLACK = PresetRun("paper_adaptive", "slack_cable", slack_time_s=1.0)


@pytest.mark.parametrize(
    ("runs", "verdict"),
    [
        ([DIVERGED, LOST], "does not hold"),
        ([SWUNG, SLACK], "does not hold"),
        ([OK, OK], "holds"),
        ([OK, DIVERGED], "holds for some presets only"),
    ],
)
def test_paper_settings_claim(runs, verdict):
    assert paper_settings_claim(runs).verdict == verdict


def test_paper_settings_evidence():
    claim = paper_settings_claim([DIVERGED, OK])
    lines = evidence(claim, Context())
    assert lines[0].startswith("`paper` preset: core status `diverged`, diverged at t = 10.78 s")
    assert "tracks the step" in lines[1]
