"""The Markdown report of ``slung reproduce`` (``report.md``).

:func:`render_report` joins one function per section. Every section reads the
reproduction's documents (``metrics.json``, ``extras.json``: the report shows what they
hold), the claims judged once by :func:`slung.claims.judge`, and the plan that was run
(scenarios, seeds, amplitude) for the numbers in its prose. The paper's numbers come from
:mod:`slung.paper`. The formatting helpers (:func:`fmt_number`, :func:`fmt_time`) are
shared with the console summary.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

from . import paper
from .claims import CONTROLLERS, Claim, Comparison, Context, PresetRun, SwingOutcome
from .evaluation import AXES, LOST_ERROR_M, lookup
from .metrics import STEP_INFO_KEYS
from .paper import PAPER_SIM, PAPER_TABLE2, PAPER_TABLE3
from .scenarios import Scenario
from .schedules import Waypoints

if TYPE_CHECKING:
    from .report import Reproduction

__all__ = ["fmt_number", "fmt_time", "render_report"]

TABLE2_LABELS = {
    "RiseTime": "Rise Time [s]",
    "TransientTime": "Transient Time [s]",
    "SettlingTime": "Settling Time [s]",
    "SettlingMin": "Settling Min",
    "SettlingMax": "Settling Max",
    "Overshoot": "Overshoot [%]",
    "Undershoot": "Undershoot [%]",
    "Peak": "Peak",
    "PeakTime": "Peak Time [s]",
}
SWING_ANGLES = ("theta_x", "theta_y")
_WORDS = {2: "two", 3: "three", 4: "four"}

# --------------------------------------------------------------------------- formatting


def fmt_number(v: Any, digits: int = 3) -> str:
    """A number for a table: 3 significant digits, '—' when undefined."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "—"
    v = float(v)
    if v == 0:
        return "0"
    if abs(v) >= 1e4 or abs(v) < 1e-3:
        return f"{v:.{digits - 1}e}"
    return f"{v:.{digits}g}"


def fmt_time(v: Any) -> str:
    """A time [s]: 'never' when undefined (never settles / never reached)."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "never"
    return f"{float(v):.2f}"


_f, _t = fmt_number, fmt_time


def _pm(mean: Any, std: Any, fmt: Callable[[Any], str] = _f) -> str:
    if mean is None:
        return "—"
    return f"{fmt(mean)} ± {fmt(std)}"


def _pct(v: float) -> str:
    if math.isinf(v):
        return "+∞" if v > 0 else "−∞"
    return "—" if math.isnan(v) else f"{v:+.0f} %"


def _point(p: Iterable[float]) -> str:
    return "(" + ", ".join(f"{v:g}" for v in p) + ")"


def _table(header: Sequence[str], rows: Iterable[Sequence[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def _cell(info: Mapping[str, Any] | None, key: str) -> str:
    """One step_info figure: 'never' for a time never reached, '—' when undefined (rise
    time and percentages in absolute-band mode)."""
    if info is None:
        return "—"
    if info.get("band_mode") == "absolute" and key in ("RiseTime", "Overshoot", "Undershoot"):
        return "—"
    return (_t if key.endswith("Time") else _f)(info.get(key))


# --------------------------------------------------------------------------- what was run


def _names(rep: Reproduction) -> list[str]:
    """The paper's scenarios that were run, in the paper's order."""
    return list(rep.plan.scenarios)


def _duration(rep: Reproduction) -> str:
    """The runs' length: '20 s', or the range if the scenarios differ."""
    lengths = sorted({sc.settings.duration for sc in rep.plan.scenarios.values()})
    if len(lengths) == 1:
        return f"{lengths[0]:g} s"
    return f"{lengths[0]:g}-{lengths[-1]:g} s"


def _columns(rep: Reproduction) -> list[tuple[str, str]]:
    return [(n, c) for n in _names(rep) for c in CONTROLLERS]


def _sims(rep: Reproduction, random: bool) -> str:
    """'Sims 3-4' (or 'Sim 3', 'Sims 1, 3'): the scenarios with (or without) a random
    disturbance."""
    nums = [PAPER_SIM[n] for n, sc in rep.plan.scenarios.items() if sc.random == random]
    if len(nums) == 1:
        return f"Sim {nums[0]}"
    if nums == list(range(nums[0], nums[-1] + 1)):
        return f"Sims {nums[0]}-{nums[-1]}"
    return "Sims " + ", ".join(str(k) for k in nums)


# --------------------------------------------------------------------------- sections


def _intro(rep: Reproduction) -> list[str]:
    m = rep.metrics
    seeds = rep.plan.seeds
    return [
        "# slung reproduction of the paper's Tables 2-3 and Figures 2-9\n",
        f"slung {m['slung_version']}: {len(rep.plan.jobs)} closed-loop runs of "
        f"{_duration(rep)} in {rep.elapsed:.1f} s wall time. Random scenarios: reference "
        f"run seed {rep.plan.reference_seed} plus {seeds} seeds (1..{seeds}). How each table "
        "maps to the paper, and every interpretation, is in `docs/reproduce.md`. "
        "Machine-readable: `metrics.json` (shape documented there) and `extras.json` "
        "(everything else, including every random draw).\n",
    ]


def _describe(name: str, sc: Scenario) -> str:
    """What one of the paper's scenarios does, in a few words with its numbers."""
    d = sc.disturbance
    if not isinstance(sc.reference, Waypoints):
        return f"({sc.reference.kind} reference)"
    times = sc.reference.times
    if d.kind == "constant":
        terms = ", ".join(f"{s:g}u{i + 1}" for i, s in enumerate(d.scale))
        return f"(force M·D, D = ({terms}) m/s²)"
    if d.kind == "pulses":
        lo, hi = d.duration
        return (
            f"(Poisson pulses, {d.rate:g}/s, U({lo:g}, {hi:g}) s, ±{d.magnitude:g} m/s² per axis)"
        )
    if len(times) == 1:
        return f"to {_point(sc.reference.positions[0])} m"
    gaps = {round(b - a, 9) for a, b in zip(times[1:], times[2:])}
    corners = (
        f"a corner every {gaps.pop():g} s"
        if len(gaps) == 1
        else "corners at t = " + ", ".join(f"{t:g}" for t in times[1:]) + " s"
    )
    if name == "square":
        return f"(unit square, {corners}; the paper's repeated (1,0,0) read as (0,1,0))"
    return f"({len(times)} waypoints, {corners})"


def _scenarios(rep: Reproduction) -> list[str]:
    parts = []
    for name, sc in rep.plan.scenarios.items():
        parts.append(f"Sim {PAPER_SIM[name]} `{name}` {_describe(name, sc)}")
    initial = {(sc.initial.position, sc.initial.euler) for sc in rep.plan.scenarios.values()}
    start = ""
    if len(initial) == 1:
        position, euler = initial.pop()
        where = "the origin" if not any(position) else f"{_point(position)} m"
        start = f" All start at rest at {where}, attitude {_point(euler)} rad."
    return [f"Scenarios (docs/spec.md §6): {'; '.join(parts)}.{start}\n"]


def _comparison_line(claim: Claim, c: Comparison) -> str:
    fmt = _t if claim.figure == "arrival_s" else _f
    basis = f"mean of {c.seeds} seeds" if c.seeds else "reference run"
    head = f"{c.scenario} ({basis}): robust {fmt(c.robust)}, adaptive {fmt(c.adaptive)}"
    if c.outcome == "not compared":
        if claim.figure == "arrival_s":
            return f"{head}: both never arrive, so no comparison"
        return f"{head}: undefined in a run, so no comparison"
    word = "no different" if c.outcome == "same" else c.outcome
    return f"{head} ({_pct(c.change_pct)}): adaptive {word}"


def _swing_line(o: SwingOutcome, context: Context) -> str:
    run = o.run
    band = f"±{context.swing_band_deg:g} deg"
    if o.reference == "arrival":
        where = f"arrival at t = {o.reference_s:.2f} s"
    elif o.reference == "last waypoint":
        where = (
            f"the last waypoint at t = {o.reference_s:g} s (it never arrives within the "
            f"{context.settling_pct:g} % band)"
        )
    else:
        where = f"the end of the last disturbance pulse before it, t = {o.reference_s:.2f} s"
    settle = (
        f"never (in the {context.duration_s:g} s)"
        if math.isnan(run.settled_s)
        else f"from t = {run.settled_s:.2f} s, {o.after_s:+.2f} s after {where}"
    )
    return (
        f"{run.scenario}/{run.controller}: |θ| inside {band} for good {settle}; max |θ| over "
        f"the last 2 s {_f(run.last_2s_max_deg)} deg"
    )


def _preset_line(r: PresetRun) -> str:
    when = []
    if r.diverged:
        when.append(f"diverged at t = {_t(r.failure_time_s)} s ({r.failure_state})")
    if r.slack_time_s is not None:
        when.append(f"cable slack from t = {_t(r.slack_time_s)} s")
    if r.lost_time_s is not None:
        when.append(f"position error > {LOST_ERROR_M:g} m from t = {_t(r.lost_time_s)} s")
    if r.swing_over_90_time_s is not None:
        when.append(f"swing past 90 deg at t = {_t(r.swing_over_90_time_s)} s")
    return (
        f"`{r.preset}` preset: core status `{r.status}`, "
        + ("; ".join(when) or "tracks the step")
        + f"; final position error {_f(r.final_error_m)} m, saturated "
        f"{_f(100 * r.saturation_fraction)} % of the time, peak swing "
        f"{_f(r.peak_swing_deg)} deg"
    )


def evidence(claim: Claim, context: Context) -> list[str]:
    """One line per scenario, run or preset that a claim was judged on."""
    return [
        *(_comparison_line(claim, c) for c in claim.comparisons),
        *(_swing_line(o, context) for o in claim.swing),
        *(_preset_line(r) for r in claim.presets),
    ]


def statement(claim: Claim) -> str:
    """The claim and, if any, what was measured to test it."""
    return f"{claim.text} Measured: {claim.measured}." if claim.measured else claim.text


def _paper_table2_note() -> list[str]:
    """The paper's own Table 2 against its settling-time claim."""
    sims = range(len(PAPER_SIM))
    keys = ("SettlingTime", "TransientTime")
    longer = all(
        float(PAPER_TABLE2[k][2 * i + 1]) > float(PAPER_TABLE2[k][2 * i])
        for k in keys
        for i in sims
    )
    if not longer:
        return []
    robust, adaptive = PAPER_TABLE2["TransientTime"][:2]
    return [
        "Note: the paper's own Table 2 does not support its settling-time claim either: its "
        "adaptive Settling and Transient Times are longer than the robust ones in all "
        f"{_WORDS.get(len(sims), str(len(sims)))} simulations (e.g. {adaptive} vs {robust} s).\n"
    ]


def _claims(rep: Reproduction) -> list[str]:
    out = ["## Which of the paper's claims hold here\n"]
    for claim in rep.claims:
        out.append(f"- **{claim.verdict.upper()}**: {statement(claim)}")
        out += [f"  - {line}" for line in evidence(claim, rep.plan.context)]
    out.append("")
    return out + _paper_table2_note()


def _legs_note(rep: Reproduction) -> str:
    """How Sim 2's axes are measured: over the first leg in which each moves."""
    sq = rep.plan.scenarios.get("square")
    if sq is None:
        return ""
    moving, still = [], []
    for i, a in enumerate(AXES):
        leg = next((g for g in sq.legs if g.origin[i] != g.target[i]), None)
        if leg is None:
            still.append(a)
        else:
            moving.append(f"{a}: {leg.start:g}-{leg.end:g} s")
    band = f"±{100 * sq.metrics.position_band:g} cm"
    text = (
        f"For Sim {PAPER_SIM['square']} each axis is measured over the first leg in which it "
        f"moves ({', '.join(moving)}; times from the leg's start)"
    )
    if still:
        verb = "never moves" if len(still) == 1 else "never move"
        text += (
            f"; {' and '.join(still)} {verb} and gets an absolute {band} band over the whole "
            "run (its rise time and percentages are undefined: —)"
        )
    return text + ". "


def _table2(rep: Reproduction) -> list[str]:
    cols = _columns(rep)
    head = ["Parameter", ""] + [f"Sim {PAPER_SIM[n]} {c}" for n, c in cols]
    ctx = rep.plan.context
    runs = rep.metrics["scenarios"]
    rows = []
    for key in STEP_INFO_KEYS:
        rows.append([TABLE2_LABELS[key], "paper", *PAPER_TABLE2[key]])
        cells = (
            " / ".join(_cell(lookup(runs, n, c, "position", a), key) for a in AXES) for n, c in cols
        )
        rows.append(["", "ours x / y / z", *cells])
    return [
        "## Table 2: step-response characteristics\n",
        "The paper's numbers (overshoots ~1e4 %, peaks ~0.1, settling min < 0) are step "
        "metrics of a signal that starts and ends near zero; the paper does not say which. "
        "We give the position of each axis against its own step (MATLAB R2021b `stepinfo` "
        f"definitions, {ctx.settling_pct:g} % band; `x / y / z`), and, in Table 2b, the "
        f"swing angles with an absolute ±{ctx.swing_band_deg:g} deg band. "
        + _legs_note(rep)
        + f"{_sims(rep, True)}: the seed-{rep.plan.reference_seed} run (multi-seed below). "
        "'—' = undefined, 'never' = the level is never reached / the signal never settles "
        "in the record.\n",
        _table(head, rows) + "\n",
    ]


def _table2b(rep: Reproduction) -> list[str]:
    cols = _columns(rep)
    head = ["Parameter", ""] + [f"Sim {PAPER_SIM[n]} {c}" for n, c in cols]
    band = f"±{rep.plan.context.swing_band_deg:g} deg"
    scen = rep.extras["scenarios"]
    rows = []
    for key in ("TransientTime", "SettlingTime", "SettlingMin", "SettlingMax", "Peak", "PeakTime"):
        rows.append([TABLE2_LABELS[key], "paper", *PAPER_TABLE2[key]])
        cells = (
            " / ".join(
                _cell(lookup(scen, n, c, "reference", "swing_step", th), key) for th in SWING_ANGLES
            )
            for n, c in cols
        )
        rows.append(["", "ours θx / θy", *cells])
    return [
        f"### Table 2b: step metrics of the swing angles [deg], absolute band {band}\n",
        f"y_init = y_final = 0: Settling (= Transient) Time is when |θ| enters {band} for "
        "good; Peak is max |θ| [deg] and Peak Time when it occurs; Settling Min/Max the "
        "extremes of θ [deg]. Cells: `θx / θy`.\n",
        _table(head, rows) + "\n",
    ]


def _square_legs(rep: Reproduction) -> list[str]:
    sq = rep.plan.scenarios.get("square")
    if sq is None:
        return []
    rows = []
    for c in CONTROLLERS:
        for leg in rep.extras["scenarios"]["square"][c]["reference"]["legs"]:
            rows.append(
                [
                    c,
                    f"{leg['start_s']:g}-{leg['end_s']:g} s",
                    _point(leg["target_m"]),
                    *(_t(leg["position"][a]["SettlingTime"]) for a in AXES),
                    _f(max((leg["position"][a]["Overshoot"] or 0.0) for a in AXES)),
                    _t(leg["arrival_s"]),
                ]
            )
    header = ["controller", "leg", "target [m]"]
    header += [f"{a} settles" for a in AXES] + ["max overshoot [%]", "arrival [s]"]
    pct = 100 * sq.metrics.settling_threshold
    band = 100 * sq.metrics.position_band
    return [
        f"### Sim {PAPER_SIM['square']} (`square`) per leg\n",
        "Settling time of each axis within each leg [s from the leg's start] "
        f"({pct:g} % of the step for a moving axis, ±{band:g} cm for one that should hold), "
        "and the leg's arrival time (all three axes settled).\n",
        _table(header, rows) + "\n",
    ]


def _table3(rep: Reproduction) -> list[str]:
    rows = []
    for n, c in _columns(rep):
        r = rep.metrics["scenarios"][n][c]["swing_deg"]
        e = rep.extras["scenarios"][n][c]["reference"]
        p = PAPER_TABLE3[(n, c)]
        rows.append(
            [
                f"Sim {PAPER_SIM[n]}",
                c,
                *(f"{p[i]:g} / {_f(r['max'][i])}" for i in range(2)),
                *(f"{p[2 + i]:g} / {_f(r['mean'][i])}" for i in range(2)),
                *(_f(e["swing_signed_mean_deg"][i]) for i in range(2)),
                *(f"{p[4 + i]:g} / {_f(r['rms'][i])}" for i in range(2)),
                *(_f(r["residual"][i]) for i in range(2)),
            ]
        )
    header = ["", ""]
    for what in ("Max", "Mean", "signed mean", "RMS", "residual"):
        header += [f"{what} θx", f"{what} θy"]
    step = PAPER_TABLE3[("step", "robust")]
    return [
        "## Table 3: payload swing [deg]\n",
        f"Ours: max, mean and RMS of |θ| over the {_duration(rep)} (docs/spec.md §7), and the "
        "residual swing (max |θ| after the vehicle has arrived at its last target; — if it "
        "never arrives). The paper's 'mean' is far below its RMS "
        f"({step[2]:g} vs {step[4]:g} deg), which suggests a signed mean; we give the "
        f"signed mean too. {_sims(rep, True)}: the seed-{rep.plan.reference_seed} run. Cells: "
        "`paper / ours`.\n",
        _table(header, rows) + "\n",
    ]


def _other_figures(rep: Reproduction) -> list[str]:
    rows = []
    for n, c in _columns(rep):
        r, e = rep.metrics["scenarios"][n][c], rep.extras["scenarios"][n][c]["reference"]
        rows.append(
            [
                f"Sim {PAPER_SIM[n]}",
                c,
                f"`{r['status']}`",
                _t(e["settling_s"]),
                _f(e["tracking_rms_m"]),
                _f(e["final_error_m"]),
                _f(r["min_tension_n"]),
                _f(100 * r["saturation_fraction"]),
                _f(r["control_total_variation"]),
            ]
        )
    header = ["", "", "status", "arrival [s]", "tracking RMS [m]", "final error [m]"]
    header += ["min tension [N]", "saturated [% of samples]", "TV(U) [normalised]"]
    return ["## Other figures (reference runs)\n", _table(header, rows) + "\n"]


def _seed_row(label: str, c: str, run: Mapping[str, Any], extra: Mapping[str, Any]) -> list[str]:
    """One controller's multi-seed figures: mean ± std, with the count of runs that
    define a figure when it is not every ok run."""
    s, es = run["seeds"], extra["seeds"]
    n_ok = es["statuses"]["ok"]

    def count(*path: Any) -> str:
        k = lookup(es["finite"], *path)
        return "" if k is None or int(k) == n_ok else f" ({int(k)}/{n_ok})"

    def stat(doc: Mapping[str, Any], *path: Any, fmt: Callable[[Any], str] = _f) -> str:
        return _pm(lookup(doc, "mean", *path), lookup(doc, "std", *path), fmt)

    return [
        label,
        c,
        f"{n_ok}/{s['n']}",
        stat(es, "settling_s", fmt=_t) + count("settling_s"),
        *(
            stat(s, "position", a, "SettlingTime", fmt=_t) + count("position", a, "SettlingTime")
            for a in AXES
        ),
        stat(es, "undershoot_pct"),
        stat(es, "peak_swing_deg"),
        " / ".join(stat(s, "swing_deg", "rms", i) for i in range(2)),
        " / ".join(stat(s, "swing_deg", "residual", i) for i in range(2)),
        stat(s, "min_tension_n"),
        stat(s, "control_total_variation"),
    ]


def _multi_seed(rep: Reproduction) -> list[str]:
    m, ex = rep.metrics["scenarios"], rep.extras
    seeded = [(n, m[n], ex["scenarios"][n]) for n in _names(rep) if "seeds" in m[n]["robust"]]
    scaled = rep.plan.scaled
    scaled_e = ex["scenarios"].get(scaled.name)
    if scaled_e is not None:
        label = f"{ex['amplitude_scaled']['scenario']} ×{rep.plan.amplitude:g}"
        seeded.append((label, ex["amplitude_scaled"]["metrics"], scaled_e))
    rows = [_seed_row(label, c, mm[c], ee[c]) for label, mm, ee in seeded for c in CONTROLLERS]
    header = ["scenario", "", "ok runs", "arrival [s]"]
    header += [f"{a} settles [s]" for a in AXES]
    header += ["undershoot [%]", "peak swing [deg]", "RMS θx / θy [deg]"]
    header += ["residual θx / θy [deg]", "min tension [N]", "TV(U)"]
    seeds = rep.plan.seeds
    return [
        f"## Multi-seed summaries (seeds 1..{seeds}, mean ± sample std)\n",
        "Over the runs with status ok; a figure undefined in a run (e.g. never settles) is "
        "left out of its mean, and the count of runs where it is defined is given where it "
        "is not all of them.\n",
        _table(header, rows) + "\n",
        *_amplitude_note(rep),
    ]


def _amplitude_note(rep: Reproduction) -> list[str]:
    """How large the paper's constant disturbance is, and what the scaled row is."""
    name = rep.extras["amplitude_scaled"]["scenario"]
    sc = rep.plan.scenarios.get(name)
    if sc is None or sc.disturbance.kind != "constant":
        return []
    plant = sc.plant
    bound = max(sc.disturbance.scale) * sc.amplitude
    weight = (plant.vehicle.mass + plant.payload.mass) * plant.gravity
    paper_peak = max(PAPER_TABLE3[(name, "robust")][:2])  # the paper's Sim 3 peak swing
    amp = f"{rep.plan.amplitude:g}"
    return [
        f"At the paper's amplitude the constant force is at most M·{bound:g} m/s² = "
        f"{plant.vehicle.mass * bound:g} N, next to a weight of ~{weight:.0f} N: it changes "
        f"almost nothing (the paper reports a {paper_peak:g} deg swing here). The ×{amp} row "
        f"applies {amp} times the paper's D (reference run seed {sc.seed} plus the same "
        "seeds).\n"
    ]


def _draws(rep: Reproduction) -> list[str]:
    out = [f"## Random draws of the seed-{rep.plan.reference_seed} runs\n"]
    for name, sc in rep.plan.scenarios.items():
        if not sc.random:
            continue
        d = rep.extras["draws"].get(name, {}).get(str(sc.seed), {})
        where = f"Sim {PAPER_SIM[name]} (seed {sc.seed})"
        if d and "pulses" in d:
            out.append(f"{where}: {len(d['pulses'])} pulses.\n")
            rows = [
                [
                    str(i + 1),
                    f"{p['start_s']:.4f}",
                    f"{p['duration_s']:.4f}",
                    ", ".join(f"{v:.4f}" for v in p["u"]),
                    ", ".join(f"{v:+.3f}" for v in p["accel_m_s2"]),
                    ", ".join(f"{v:+.2f}" for v in p["force_n"]),
                ]
                for i, p in enumerate(d["pulses"])
            ]
            header = ["#", "start [s]", "duration [s]", "u", "D [m/s²]", "force [N]"]
            out.append(_table(header, rows) + "\n")
        elif d:

            def vec(key: str, d: Mapping[str, Any] = d) -> str:
                return "(" + ", ".join(f"{v:.6f}" for v in d[key]) + ")"

            out.append(
                f"{where}: u = {vec('u')}, D = {vec('accel_m_s2')} m/s², "
                f"force = {vec('force_n')} N.\n"
            )
    out.append("Every other seed's draws are in `extras.json` under `draws`.\n")
    return out


def _paper_preset(rep: Reproduction) -> list[str]:
    q = ", ".join(f"{a}/{b}" for a, b in paper.TABLE1_Q)
    k = ", ".join(f"{v:g}" for v in paper.TABLE1_K)
    gamma = f"{paper.TABLE1_GAMMA:g}"
    out = [
        "## The paper's own controller settings\n",
        f"Presets `paper` and `paper_adaptive`: Table 1 exactly (Q = {q}, gamma = {gamma}, "
        f"k = {k}), without the specification's limits on the virtual controls or the swing "
        f"feedback, on Sim {PAPER_SIM['step']}. gamma = {gamma} breaks the theorem's "
        "0 < gamma < 1. Figure: `paper_preset_states.png`.\n",
    ]
    for claim in rep.claims:
        if claim.key == "paper_settings":
            out += [f"- {line}" for line in evidence(claim, rep.plan.context)]
            out.append(f"\nVerdict: {claim.verdict}.\n")
    return out


def _variants(rep: Reproduction) -> list[str]:
    ex, m = rep.extras, rep.metrics["scenarios"]
    if not ex["variants"]:
        return []
    rows = []
    for n in _names(rep):
        entries = [(c, ex["scenarios"][n][c]["reference"], m[n][c]) for c in CONTROLLERS]
        entries += [(v, e, e["run"]) for v, e in ex["variants"][n].items()]
        for v, e, r in entries:
            rows.append(
                [
                    f"Sim {PAPER_SIM[n]}",
                    v,
                    f"`{e['status']}`",
                    _t(e["settling_s"]),
                    _f(e["undershoot_pct"]),
                    _f(e["peak_swing_deg"]),
                    " / ".join(_f(x) for x in r["swing_deg"]["residual"]),
                    _f(r["control_total_variation"]),
                ]
            )
    header = ["", "controller", "status", "arrival [s]", "undershoot [%]", "peak swing [deg]"]
    header += ["residual θx / θy [deg]", "TV(U)"]
    return [
        "## Variations of the adaptive law (reference runs)\n",
        "docs/spec.md §5: where the adaptation acts. `adaptive` is the paper's law on the "
        "finite-time gains with the specification's `sqrt(1+λ²) − 1`; the others adapt the "
        "switching gain D (learning the disturbance bound), both, or use the paper's "
        "`sqrt(1+λ²)` form. Same defaults otherwise; none tuned to a scenario.\n",
        _table(header, rows) + "\n",
    ]


def _embed(file: str, caption: str, figure_format: str) -> str:
    """A figure in the report: embedded (PNG, SVG, GIF), or linked (PDF, which Markdown
    viewers do not show inline)."""
    if figure_format == "pdf":
        return f"[{caption}]({file})"
    return f"![{caption}]({file})"


def _figures(rep: Reproduction) -> list[str]:
    if not rep.plan.figures:
        return []
    ext = rep.plan.figure_format
    rows, shown = [], []
    for n in _names(rep):
        k = PAPER_SIM[n]
        states = (
            f"Fig. {2 * k}",
            f"{n}_states.{ext}",
            "positions x, y, z [m] with the reference and the settling bands; attitude "
            "[deg]; swing θx, θy [deg]; cable tension [N]; robust and adaptive overlaid, "
            "arrival (▼) and delivered (★) marked",
        )
        inputs = (
            f"Fig. {2 * k + 1}",
            f"{n}_inputs.{ext}",
            "tilt angles α_i, β_i [deg], rotor speeds ω_i [rad/s] and the commanded rates "
            "U, robust and adaptive overlaid, limits dashed",
        )
        rows += [[paper, f"`{file}`", content] for paper, file, content in (states, inputs)]
        shown.append(f"### Sim {k}: `{n}`\n")
        shown += [
            _embed(file, f"{file}: cf. paper {paper}", ext) + "\n"
            for paper, file, _ in (states, inputs)
        ]
        if rep.plan.animate:
            rows.append(["—", f"`{n}.gif`", "animation: vehicle, cable, payload, reference"])
            shown.append(_embed(f"{n}.gif", f"{n}: animation", "gif") + "\n")
    preset = f"paper_preset_states.{ext}"
    rows.append(["—", f"`{preset}`", f"the paper's Table 1 settings on Sim {PAPER_SIM['step']}"])
    shown += [
        "### The paper's own controller settings\n",
        _embed(preset, f"{preset}: the paper's Table 1 settings", ext) + "\n",
    ]
    return ["## Figures\n", _table(["paper", "file", "content"], rows) + "\n", *shown]


SECTIONS: tuple[Callable[[Reproduction], list[str]], ...] = (
    _intro,
    _scenarios,
    _claims,
    _table2,
    _table2b,
    _square_legs,
    _table3,
    _other_figures,
    _multi_seed,
    _draws,
    _paper_preset,
    _variants,
    _figures,
)
"""The report's sections, in order; each gives its paragraphs."""


def render_report(rep: Reproduction) -> str:
    """The Markdown report of a reproduction."""
    return "\n".join(line for section in SECTIONS for line in section(rep))
