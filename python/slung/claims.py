"""Which of the paper's claims hold here: figures in, typed verdicts out.

The paper claims that its adaptive law settles faster, undershoots less, swings less and
chatters less than the robust law (:func:`comparison_claims` compares the two controllers
scenario by scenario), that the swing is suppressed to <= 1 deg within 2 s
(:func:`swing_claim`), and its Table 1 settings stabilise the system
(:func:`paper_settings_claim`). :func:`judge` reads the figures out of a reproduction's
``metrics.json`` and ``extras.json`` documents and makes every claim.

Two figures differing by less than :data:`DEAD_BAND_PCT` are "same". A time that is never
reached (NaN) is later than any other; two runs that both never settle are not compared,
and neither is a figure that is undefined (NaN) in one run. Nothing here words the
evidence: :mod:`slung.render` does.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

from . import paper
from .evaluation import lookup

__all__ = [
    "CONTROLLERS",
    "DEAD_BAND_PCT",
    "Claim",
    "Comparison",
    "Context",
    "ControllerFigures",
    "PresetRun",
    "ScenarioFigures",
    "SwingOutcome",
    "SwingRun",
    "compare",
    "comparison_claims",
    "judge",
    "paper_settings_claim",
    "swing_claim",
]

CONTROLLERS = ("robust", "adaptive")
DEAD_BAND_PCT = 5.0
"""Relative differences [%] smaller than this (either way) count as no difference."""

Outcome = Literal["better", "worse", "same", "not compared"]
"""The adaptive law against the robust one on one figure."""
Verdict = Literal[
    "holds",
    "does not hold",
    "holds in some scenarios only",
    "holds in some runs only",
    "holds for some presets only",
    "not testable here",
]

# --------------------------------------------------------------------------- inputs


@dataclass(frozen=True)
class ControllerFigures:
    """One controller's figures in one scenario, as the comparison claims use them. NaN:
    ``arrival_s`` never reached; any other figure undefined."""

    arrival_s: float
    undershoot_pct: float
    peak_swing_deg: float
    control_total_variation: float


@dataclass(frozen=True)
class ScenarioFigures:
    """Both controllers' figures in one scenario; ``seeds`` is how many seeds they are the
    mean of (0: the reference run)."""

    scenario: str
    robust: ControllerFigures
    adaptive: ControllerFigures
    seeds: int = 0


@dataclass(frozen=True)
class SwingRun:
    """When one reference run's swing settled: ``settled_s`` when both |θx| and |θy| enter
    the swing band for good (NaN: never), ``arrival_s`` when the vehicle arrives at its
    last target (NaN: never), the last waypoint's time, the end times of the disturbance
    pulses, and the largest |θ| over the record's last 2 s [deg]."""

    scenario: str
    controller: str
    settled_s: float
    arrival_s: float
    last_waypoint_s: float
    pulse_ends_s: tuple[float, ...] = ()
    last_2s_max_deg: float = math.nan


@dataclass(frozen=True)
class PresetRun:
    """How one of the paper's own controller presets did on the step. A time of None:
    never happened."""

    preset: str
    status: str
    failure_time_s: float | None = None
    failure_state: str | None = None
    diverged: bool = False
    slack_time_s: float | None = None
    lost_time_s: float | None = None
    swing_over_90_time_s: float | None = None
    saturation_fraction: float = math.nan
    final_error_m: float = math.nan
    peak_swing_deg: float = math.nan

    @property
    def failed(self) -> bool:
        """Whether it diverged, went slack, lost the target or swung past 90 deg."""
        return (
            self.status != "ok"
            or self.diverged
            or self.slack_time_s is not None
            or self.lost_time_s is not None
            or self.swing_over_90_time_s is not None
        )


@dataclass(frozen=True)
class Context:
    """What the claims are measured with: the relative position settling band [%], the
    swing band [deg], the run length [s], and for scenarios with several legs how many of
    them move (their arrival time is the mean over those legs)."""

    settling_pct: float = 2.0
    swing_band_deg: float = 1.0
    duration_s: float = 20.0
    moving_legs: Mapping[str, int] = field(default_factory=dict)


# --------------------------------------------------------------------------- outputs


@dataclass(frozen=True)
class Comparison:
    """The adaptive law against the robust one on one figure of one scenario;
    ``change_pct`` is (adaptive - robust) / |robust| [%] (NaN when not compared, ±inf when
    one run never reaches a time the other does)."""

    scenario: str
    robust: float
    adaptive: float
    outcome: Outcome
    change_pct: float
    seeds: int = 0


@dataclass(frozen=True)
class SwingOutcome:
    """One run against the swing aim: ``after_s`` = ``settled_s`` - ``reference_s`` (NaN:
    never settles), where the reference is the ``"arrival"``, the ``"last waypoint"``
    (the vehicle never arrives) or the end of the last disturbance ``"pulse"`` before the
    swing settled."""

    run: SwingRun
    reference: Literal["arrival", "last waypoint", "pulse"]
    reference_s: float
    after_s: float
    within_aim: bool


@dataclass(frozen=True)
class Claim:
    """One of the paper's claims (``text``), what we measure to test it, the verdict and
    its evidence: one of ``comparisons``, ``swing`` or ``presets``."""

    key: str
    text: str
    measured: str
    verdict: Verdict
    figure: str = ""
    """For comparisons: the figure compared (a :class:`ControllerFigures` field)."""
    comparisons: tuple[Comparison, ...] = ()
    swing: tuple[SwingOutcome, ...] = ()
    presets: tuple[PresetRun, ...] = ()


# --------------------------------------------------------------------------- judging


def compare(
    robust: float,
    adaptive: float,
    *,
    lower_is_better: bool = True,
    nan_is_never: bool = False,
    dead_band_pct: float = DEAD_BAND_PCT,
) -> tuple[Outcome, float]:
    """The adaptive figure against the robust one: (outcome, relative change [%]).

    A change smaller than ``dead_band_pct`` either way is "same"; equal values are "same"
    (0 %). With ``nan_is_never`` a NaN is a time never reached: later than any finite time
    (so the run that gets there is better), and two NaNs are "not compared". Without it a
    NaN is an undefined figure, and any NaN is "not compared"."""
    r_nan, a_nan = math.isnan(robust), math.isnan(adaptive)
    if r_nan or a_nan:
        if not nan_is_never or (r_nan and a_nan):
            return "not compared", math.nan
        adaptive_later = a_nan  # the one that never gets there is later
        better = not adaptive_later if lower_is_better else adaptive_later
        return ("better" if better else "worse"), (math.inf if a_nan else -math.inf)
    if adaptive == robust:
        return "same", 0.0
    if robust == 0:
        change = math.copysign(math.inf, adaptive)
    else:
        change = 100.0 * (adaptive - robust) / abs(robust)
    if abs(change) < dead_band_pct:
        return "same", change
    better = change < 0 if lower_is_better else change > 0
    return ("better" if better else "worse"), change


def _verdict(outcomes: Sequence[Outcome]) -> Verdict:
    compared = [o for o in outcomes if o != "not compared"]
    if not compared:
        return "not testable here"
    if all(o == "better" for o in compared):
        return "holds"
    if not any(o == "better" for o in compared):
        return "does not hold"
    return "holds in some scenarios only"


def comparison_claims(figures: Sequence[ScenarioFigures], context: Context) -> list[Claim]:
    """The four claims that the adaptive law does better than the robust one (lower is
    better for every figure), each compared in every scenario of ``figures``."""
    legs = "".join(
        f"; {name}: mean over its {n} legs" for name, n in context.moving_legs.items() if n > 1
    )
    specs = [
        (
            "settling",
            "arrival_s",
            "The adaptive controller reduces the settling time (paper: by "
            f"~{paper.CLAIM_SETTLING_CUT_PCT} %; Abstract, §4, §5).",
            f"arrival time (all three axes inside their {context.settling_pct:g} % bands"
            f"{legs}) [s]",
        ),
        (
            "undershoot",
            "undershoot_pct",
            "The adaptive controller reduces the undershoot (paper: by "
            f"~{paper.CLAIM_UNDERSHOOT_CUT_PCT} %; §4, §5).",
            "largest position undershoot over the moving axes [%]",
        ),
        (
            "swing",
            "peak_swing_deg",
            "The adaptive controller reduces the payload swing (paper Table 3: peak swing "
            f"{paper.CLAIM_SWING_FACTOR} times smaller).",
            "peak swing max(|θx|, |θy|) [deg]",
        ),
        (
            "chattering",
            "control_total_variation",
            'The adaptive controller makes smaller, smoother control adjustments ("helps in '
            'the elimination of chattering", §4).',
            "total variation of U, normalised by the rate limits",
        ),
    ]
    out = []
    for key, figure, text, measured in specs:
        comparisons = []
        for f in figures:
            r, a = getattr(f.robust, figure), getattr(f.adaptive, figure)
            outcome, change = compare(r, a, nan_is_never=figure == "arrival_s")
            comparisons.append(Comparison(f.scenario, r, a, outcome, change, f.seeds))
        verdict = _verdict([c.outcome for c in comparisons])
        out.append(Claim(key, text, measured, verdict, figure, comparisons=tuple(comparisons)))
    return out


def _swing_outcome(run: SwingRun) -> SwingOutcome:
    settled = run.settled_s
    reference: Literal["arrival", "last waypoint", "pulse"] = "arrival"
    t_ref = run.arrival_s
    if math.isnan(t_ref):
        reference, t_ref = "last waypoint", run.last_waypoint_s
    if not math.isnan(settled):
        before = [e for e in run.pulse_ends_s if t_ref < e <= settled]
        if before:
            reference, t_ref = "pulse", max(before)
    after = settled - t_ref if not math.isnan(settled) else math.nan
    within = not math.isnan(after) and after < paper.AIM_SWING_TIME_S
    return SwingOutcome(run, reference, t_ref, after, within)


def swing_claim(runs: Sequence[SwingRun], context: Context) -> Claim:
    """The paper's aim (§3): the swing is suppressed to <= 1 deg within < 2 s, counted
    from the vehicle's arrival at its last target (the last waypoint if it never arrives),
    or from the end of the last disturbance pulse before the swing settled."""
    outcomes = tuple(_swing_outcome(r) for r in runs)
    good = [o.within_aim for o in outcomes]
    verdict: Verdict = (
        "holds" if all(good) else ("does not hold" if not any(good) else "holds in some runs only")
    )
    return Claim(
        "swing_aim",
        f"The swing is suppressed to <= {paper.AIM_SWING_DEG:g} deg within a finite time "
        f"(< {paper.AIM_SWING_TIME_S:g} s; paper §3's aim).",
        f"when both |θx| and |θy| enter ±{context.swing_band_deg:g} deg for good, relative "
        "to the vehicle's arrival at its last target, or to the end of the last disturbance "
        "pulse before it (reference runs)",
        verdict,
        swing=outcomes,
    )


def paper_settings_claim(runs: Sequence[PresetRun]) -> Claim:
    """The paper's Table 1 settings stabilise the system: holds if no preset failed."""
    bad = sum(r.failed for r in runs)
    verdict: Verdict = (
        "does not hold"
        if bad == len(runs)
        else ("holds" if bad == 0 else "holds for some presets only")
    )
    k = ", ".join(f"{v:g}" for v in paper.TABLE1_K)
    return Claim(
        "paper_settings",
        f"The paper's own settings (Table 1: gamma = {paper.TABLE1_GAMMA:g}, k = {k}; no "
        "limits on the virtual controls, no swing feedback) stabilise the system.",
        "",
        verdict,
        presets=tuple(runs),
    )


# --------------------------------------------------------------------------- from documents


def _num(v: Any) -> float:
    return math.nan if v is None else float(v)


def scenario_figures(
    metrics: Mapping[str, Any], extras: Mapping[str, Any], name: str
) -> ScenarioFigures:
    """A scenario's :class:`ScenarioFigures` from the documents: the reference run's, or
    the mean over the seeds for a random scenario."""
    by_controller = {}
    seeds = 0
    for c in CONTROLLERS:
        ex = extras["scenarios"][name][c]
        run = metrics["scenarios"][name][c]
        if "seeds" in ex:
            seeds = int(ex["seeds"]["n"])
            details, tv = (
                ex["seeds"]["mean"],
                lookup(run["seeds"], "mean", "control_total_variation"),
            )
        else:
            details, tv = ex["reference"], run["control_total_variation"]
        by_controller[c] = ControllerFigures(
            arrival_s=_num(details.get("settling_s")),
            undershoot_pct=_num(details.get("undershoot_pct")),
            peak_swing_deg=_num(details.get("peak_swing_deg")),
            control_total_variation=_num(tv),
        )
    return ScenarioFigures(name, by_controller["robust"], by_controller["adaptive"], seeds)


def swing_run(extras: Mapping[str, Any], name: str, controller: str) -> SwingRun:
    """A reference run's :class:`SwingRun` from ``extras.json``."""
    ex = extras["scenarios"][name][controller]["reference"]
    times = [ex["swing_step"][n]["SettlingTime"] for n in ("theta_x", "theta_y")]
    seed = ex["seed"]
    pulses = lookup(extras, "draws", name, str(seed), "pulses") if seed is not None else None
    return SwingRun(
        scenario=name,
        controller=controller,
        settled_s=math.nan if any(v is None for v in times) else max(times),
        arrival_s=_num(ex["arrival_time_s"]),
        last_waypoint_s=float(ex["legs"][-1]["start_s"]),
        pulse_ends_s=tuple(p["start_s"] + p["duration_s"] for p in pulses or ()),
        last_2s_max_deg=_num(max(ex["swing_last_2s_deg"])),
    )


def preset_run(name: str, ex: Mapping[str, Any]) -> PresetRun:
    """A paper preset's :class:`PresetRun` from its ``extras.json`` entry."""
    failure = ex["failure"]
    return PresetRun(
        preset=name,
        status=ex["status"],
        failure_time_s=failure.get("time") if failure else None,
        failure_state=failure.get("state") if failure else None,
        diverged=bool(failure),
        slack_time_s=ex["slack_time_s"],
        lost_time_s=ex["lost_time_s"],
        swing_over_90_time_s=ex["swing_over_90_time_s"],
        saturation_fraction=_num(ex["run"]["saturation_fraction"]),
        final_error_m=_num(ex["final_error_m"]),
        peak_swing_deg=_num(ex["peak_swing_deg"]),
    )


def judge(
    metrics: Mapping[str, Any],
    extras: Mapping[str, Any],
    names: Sequence[str],
    context: Context,
) -> list[Claim]:
    """Every claim, from a reproduction's documents, over the scenarios ``names``: the
    four comparisons, the swing aim, and the paper's own settings."""
    claims = comparison_claims([scenario_figures(metrics, extras, n) for n in names], context)
    claims.append(
        swing_claim([swing_run(extras, n, c) for n in names for c in CONTROLLERS], context)
    )
    claims.append(
        paper_settings_claim([preset_run(c, ex) for c, ex in extras["paper_preset"].items()])
    )
    return claims
