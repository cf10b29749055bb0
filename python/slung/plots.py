"""Figures of runs, in the layout of the paper's Figures 2-9, ready for a paper.

:func:`plot_states` draws positions, attitude and payload swing against time with several
runs overlaid (robust and adaptive: the paper's Figures 2, 4, 6, 8), with the settling
bands and the arrival / delivered markers of each run; :func:`plot_inputs` the actuator
states and the commanded actuator rates U of every run overlaid, with the actuator limits
drawn (Figures 3, 5, 7, 9: the chattering claims are about U).

:func:`plot_sweep` draws a metric of a sweep (:func:`slung.sweep`) over one or two of its
parameters, as a heat map.

The functions build :class:`matplotlib.figure.Figure` objects directly (the Agg canvas, no
pyplot), so they never change the user's matplotlib backend and work without a display.
Pass ``path`` to save (the format from its suffix: ``.png``, ``.pdf``, ``.svg``; ``dpi``
for PNG, default :data:`DEFAULT_DPI`); the figure is returned either way. The margins are
fixed in inches, so every label stays inside the canvas whatever the figure's width
(tests/test_plots.py checks each figure's tight bounding box).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from .params import Plant
from .result import Result

if TYPE_CHECKING:
    from .evaluation import RunRecord
    from .scenarios import Scenario

__all__ = ["DEFAULT_DPI", "FORMATS", "plot_inputs", "plot_states", "plot_sweep", "run_events"]

DEFAULT_DPI = 200
"""Dots per inch of a saved PNG (vector formats ignore it)."""
FORMATS = ("png", "pdf", "svg")
"""The file formats the figures are written in."""

_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red")
_RUN_STYLES = ("-", "--", "-.", ":")
_ROTOR_STYLES = ("-", "--", "-.", ":", (0, (5, 1, 1, 1, 1, 1)), (0, (1, 1)))
_BAND: dict[str, Any] = {"color": "tab:green", "alpha": 0.13, "lw": 0}
# Margins [in] around the grid of axes: room for the tick and axis labels, the title and
# the figure legend.
_LEFT, _RIGHT, _BOTTOM, _TOP, _TOP_TITLE = 0.8, 0.15, 0.55, 0.55, 0.85
_COLUMN_GAP = 0.85  # [in] between columns: the next column's y label and ticks


def _figure(
    rows: int, cols: int, size: tuple[float, float], title: str, **kw: Any
) -> tuple[Figure, Any]:
    # A fixed layout (constrained layout would double the drawing time), in inches.
    width, height = size
    top = _TOP_TITLE if title else _TOP
    fig = Figure(figsize=size)
    FigureCanvasAgg(fig)
    axes_width = (width - _LEFT - _RIGHT - (cols - 1) * _COLUMN_GAP) / cols
    axes = fig.subplots(
        rows,
        cols,
        squeeze=False,
        gridspec_kw={
            "left": _LEFT / width,
            "right": 1 - _RIGHT / width,
            "bottom": _BOTTOM / height,
            "top": 1 - top / height,
            "hspace": 0.12,
            "wspace": _COLUMN_GAP / axes_width,
        },
        **kw,
    )
    if title:
        fig.suptitle(title, y=1 - 0.12 / height, va="top")
    return fig, axes


def _legend(fig: Figure, handles: list[Any], title: bool) -> None:
    """One legend for the figure, in a row above the axes."""
    height = fig.get_figheight()
    top = (_TOP_TITLE if title else _TOP) / height
    fig.legend(
        handles=handles,
        loc="lower center",
        bbox_to_anchor=(0.5, 1 - top + 0.05 / height),
        ncol=min(len(handles), 7),
        fontsize=8,
        frameon=False,
        handlelength=2.5,
    )


def _decimate(
    t: np.ndarray, y: np.ndarray, max_points: int = 2500
) -> tuple[np.ndarray, np.ndarray]:
    """At most ~``max_points`` points per line, keeping each bucket's min and max so that
    chattering and short pulses stay visible (a figure has far fewer pixels than samples)."""
    n = len(t)
    k = int(np.ceil(2 * n / max_points))
    if k <= 2:
        return t, y
    m = n // k
    tb = t[: m * k].reshape(m, k)
    yb = y[: m * k].reshape(m, k, *y.shape[1:])
    lo, hi = yb.min(axis=1), yb.max(axis=1)
    tt = np.repeat(tb[:, [0, -1]].mean(axis=1), 2)
    yy = np.empty((2 * m, *y.shape[1:]))
    yy[0::2], yy[1::2] = lo, hi
    return np.r_[tt, t[m * k :]], np.concatenate([yy, y[m * k :]])


def _save(fig: Figure, path: str | Path | None, dpi: int) -> None:
    if path is not None:
        fig.savefig(Path(path), dpi=dpi)


def run_events(record: RunRecord) -> dict[str, Any]:
    """The markers of one evaluated run (:func:`slung.evaluation.evaluate`): ``arrival``,
    the absolute time [s] it arrives in each leg that moves (every axis inside its
    settling band for good), and ``delivered``, when it has arrived at the last target
    and the payload's swing stays inside its band (NaN: never)."""
    extra = record.extra
    arrivals = [
        g.start_s + g.arrival_s
        for g in extra.legs
        if g.origin_m != g.target_m and math.isfinite(g.arrival_s)
    ]
    swing = [float(extra.swing_step[k]["SettlingTime"]) for k in ("theta_x", "theta_y")]
    delivered = max([extra.arrival_time_s, *swing])
    return {"arrival": arrivals, "delivered": delivered}


def _bands(axes: Any, scenario: Scenario) -> None:
    """The settling band of each position axis in each leg: +-threshold of the leg's step
    around its target for an axis that moves, +-position_band for one that does not (as
    the metrics measure them, docs/reproduce.md); the swing's absolute band."""
    m = scenario.metrics
    for leg in scenario.legs:
        for i in range(3):
            step = leg.target[i] - leg.origin[i]
            half = m.settling_threshold * abs(step) if step != 0 else m.position_band
            axes[i, 0].fill_between(
                [leg.start, leg.end],
                leg.target[i] - half,
                leg.target[i] + half,
                **_BAND,
            )
    end = max(leg.end for leg in scenario.legs)
    for j in range(2):
        axes[j, 2].fill_between([0.0, end], -m.swing_band_deg, m.swing_band_deg, **_BAND)


def _events(axes: Any, events: Mapping[str, Any], color: str) -> None:
    for ax in axes[:, 0]:
        for t in events.get("arrival", ()):
            ax.axvline(t, color=color, lw=0.8, ls=(0, (1, 2)))
            ax.plot([t], [0.93], "v", color=color, ms=6, transform=ax.get_xaxis_transform())
        delivered = events.get("delivered", math.nan)
        if math.isfinite(delivered):
            ax.axvline(delivered, color=color, lw=0.8, ls=(0, (4, 2)))
            ax.plot([delivered], [0.93], "*", color=color, ms=9, transform=ax.get_xaxis_transform())


def plot_states(
    runs: Mapping[str, Result],
    *,
    title: str = "",
    pulses: Sequence[tuple[float, float]] = (),
    scenario: Scenario | None = None,
    events: Mapping[str, Mapping[str, Any]] | None = None,
    path: str | Path | None = None,
    dpi: int = DEFAULT_DPI,
) -> Figure:
    """Positions x, y, z [m] (with the reference), attitude roll, pitch, yaw [deg], swing
    angles theta_x, theta_y [deg] and cable tension [N] against time [s], one line style
    per run (``runs``: label -> Result).

    Args:
        pulses: (start, end) times [s] of disturbance pulses, shaded grey.
        scenario: draws its settling bands (each axis's +-2 % band around each leg's
            target, the swing's +-1 deg; the scenario's ``metrics``).
        events: label -> markers of that run: ``arrival`` (times [s], a dotted line and a
            triangle) and ``delivered`` (a time [s], a dashed line and a star), e.g. from
            :func:`run_events`.
        path, dpi: save the figure there (format from the suffix).
    """
    fig, axes = _figure(3, 3, (13.0, 8.5), title, sharex=True)
    events = events or {}
    handles: list[Any] = []
    for k, (label, res) in enumerate(runs.items()):
        color, ls = _COLORS[k % len(_COLORS)], _RUN_STYLES[k % len(_RUN_STYLES)]
        style: dict[str, Any] = {"color": color, "linestyle": ls}
        t = res.t
        for i in range(3):
            axes[i, 0].plot(*_decimate(t, res.position[:, i]), lw=1.3, **style)
        # A run logged with settings.channels may lack a panel's array: that panel stays empty.
        if "euler" in res.arrays:
            euler = np.degrees(res.euler)
            for i in range(3):
                axes[i, 1].plot(*_decimate(t, euler[:, i]), lw=1.1, **style)
        if "swing" in res.arrays:
            swing = np.degrees(res.swing)
            for j in range(2):
                axes[j, 2].plot(*_decimate(t, swing[:, j]), lw=1.1, **style)
        if "tension" in res.arrays:
            axes[2, 2].plot(*_decimate(t, res.tension), lw=1.0, **style)
        if res.status != "ok" and len(t):
            for ax in axes.flat:
                ax.axvline(float(t[-1]), color=color, lw=0.8, alpha=0.6)
        if label in events:
            _events(axes, events[label], color)
        status = "" if res.status == "ok" else f" ({res.status})"
        handles.append(Line2D([], [], lw=1.3, label=f"{label}{status}", **style))
    longest = max(runs.values(), key=lambda r: len(r.t), default=None)
    if longest is not None and "reference" in longest.arrays:
        for i in range(3):
            axes[i, 0].plot(
                longest.t,
                longest.reference[:, i],
                color="k",
                lw=0.9,
                ls=":",
                drawstyle="steps-post",
            )
        handles.append(Line2D([], [], color="k", lw=0.9, ls=":", label="reference"))
    if scenario is not None:
        _bands(axes, scenario)
        band = f"±{100 * scenario.metrics.settling_threshold:g} % band"
        handles.append(Patch(label=band, **_BAND))
    if any(events.get(label, {}).get("arrival") for label in runs):
        handles.append(Line2D([], [], color="0.3", ls="none", marker="v", label="arrival"))
    if any(math.isfinite(events.get(label, {}).get("delivered", math.nan)) for label in runs):
        handles.append(Line2D([], [], color="0.3", ls="none", marker="*", ms=9, label="delivered"))
    ylabels = (
        ("$x$ [m]", "roll $\\varphi$ [deg]", "swing $\\theta_x$ [deg]"),
        ("$y$ [m]", "pitch $\\theta$ [deg]", "swing $\\theta_y$ [deg]"),
        ("$z$ [m]", "yaw $\\psi$ [deg]", "cable tension $T$ [N]"),
    )
    for (i, j), ax in np.ndenumerate(axes):
        ax.set_ylabel(ylabels[i][j])
        _compact_ticks(ax)
        for n, (a, b) in enumerate(pulses):
            ax.axvspan(a, b, color="0.85", zorder=0)
            if n == 0 and (i, j) == (0, 0):
                handles.append(Patch(color="0.85", label="disturbance pulse"))
        ax.grid(True, alpha=0.3)
    axes[2, 2].axhline(0.0, color="k", lw=0.6)
    for ax in axes[2]:
        ax.set_xlabel("time $t$ [s]")
    _legend(fig, handles, bool(title))
    _save(fig, path, dpi)
    return fig


def _compact_ticks(ax: Any) -> None:
    """Tick labels of at most 4 digits (a power of ten above the axis beyond), so that a
    y label never runs into the next panel."""
    ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 4), useMathText=True)


def _limit(ax: Any, values: Sequence[float]) -> None:
    for v in values:
        ax.axhline(v, color="k", lw=0.9, ls=(0, (6, 3)))


def plot_inputs(
    runs: Mapping[str, Result],
    *,
    title: str = "",
    plant: Plant | None = None,
    path: str | Path | None = None,
    dpi: int = DEFAULT_DPI,
) -> Figure:
    """The actuators of every run overlaid (run: colour; rotor i: line style): tilt angles
    alpha_i, beta_i [deg] and rotor speeds omega_i [rad/s] (left), and the commanded rates
    U that drive them (right: tilt rates [deg/s], rotor accelerations [rad/s^2]), against
    time [s], with the limits of ``plant`` (default: the default plant's) as dashed lines.
    """
    plant = Plant() if plant is None else plant
    lim = plant.limits
    fig, axes = _figure(3, 2, (12.0, 8.5), title, sharex=True)
    handles: list[Any] = []
    n = 0
    for k, (label, res) in enumerate(runs.items()):
        color = _COLORS[k % len(_COLORS)]
        n = res.n_rotors
        t = res.t
        act = res.arrays["actuators"]
        u = res.arrays["u"]
        states = (np.degrees(act[:, :n]), np.degrees(act[:, n : 2 * n]), act[:, 2 * n :])
        rates = (np.degrees(u[:, :n]), np.degrees(u[:, n : 2 * n]), u[:, 2 * n :])
        for r in range(3):
            for i in range(n):
                ls = _ROTOR_STYLES[i % len(_ROTOR_STYLES)]
                axes[r, 0].plot(*_decimate(t, states[r][:, i]), lw=0.9, color=color, ls=ls)
                axes[r, 1].plot(*_decimate(t, rates[r][:, i]), lw=0.7, color=color, ls=ls)
        status = "" if res.status == "ok" else f" ({res.status})"
        handles.append(Patch(color=color, label=f"{label}{status}"))
    handles += [
        Line2D([], [], color="0.3", lw=0.9, ls=_ROTOR_STYLES[i % len(_ROTOR_STYLES)])
        for i in range(n)
    ]
    for i, h in enumerate(handles[len(runs) :]):
        h.set_label(f"rotor {i + 1}")
    handles.append(Line2D([], [], color="k", lw=0.9, ls=(0, (6, 3)), label="limit"))
    tilt, tilt_rate = math.degrees(lim.tilt_max), math.degrees(lim.tilt_rate_max)
    for r in range(2):
        _limit(axes[r, 0], (-tilt, tilt))
        _limit(axes[r, 1], (-tilt_rate, tilt_rate))
    _limit(axes[2, 0], (lim.omega_min, lim.omega_max))
    _limit(axes[2, 1], (-lim.omega_rate_max, lim.omega_rate_max))
    ylabels = (
        ("tilt $\\alpha_i$ [deg]", "$U$: tilt rate $\\dot\\alpha_i$ [deg/s]"),
        ("tilt $\\beta_i$ [deg]", "$U$: tilt rate $\\dot\\beta_i$ [deg/s]"),
        ("rotor speed $\\omega_i$ [rad/s]", "$U$: rotor accel. $\\dot\\omega_i$ [rad/s$^2$]"),
    )
    for (r, c), ax in np.ndenumerate(axes):
        ax.set_ylabel(ylabels[r][c])
        ax.grid(True, alpha=0.3)
        _compact_ticks(ax)
    for ax in axes[2]:
        ax.set_xlabel("time $t$ [s]")
    _legend(fig, handles, bool(title))
    _save(fig, path, dpi)
    return fig


def plot_sweep(
    frame: Any,
    metric: str,
    params: Sequence[str],
    *,
    title: str = "",
    path: str | Path | None = None,
    dpi: int = DEFAULT_DPI,
) -> Figure:
    """``metric`` of a sweep's frame (:func:`slung.sweep`) over its parameters
    ``params`` (the first two; the mean over seeds and any other parameter), one panel
    per controller: a heat map over two parameters, a line over one. Each cell is the
    mean over the runs that ended ok and names how many did not; a cell with no value
    (none ok, or the metric undefined, e.g. never settled) is grey."""
    controllers = list(dict.fromkeys(frame["controller"]))
    two = len(params) >= 2
    fig, axes = _figure(1, len(controllers), (5.6 * len(controllers) + 0.6, 4.6), "")
    axes[0, 0].get_gridspec().update(bottom=0.14, top=0.84, wspace=0.35)
    for ax, controller in zip(axes[0], controllers):
        runs = frame[frame["controller"] == controller]
        ok = runs[runs["status"] == "ok"]
        keys = list(params[:2]) if two else [params[0]]
        mean = ok.groupby(keys)[metric].mean()
        failed = (runs["status"] != "ok").groupby([runs[k] for k in keys]).sum()
        if not two:
            xs = list(dict.fromkeys(runs[params[0]]))
            ax.plot(xs, [mean.get(x, np.nan) for x in xs], "o-")
            for x in xs:
                if failed.get(x, 0):
                    ax.annotate(f"{failed[x]} failed", (x, 0), xycoords=("data", "axes fraction"))
            ax.set_xlabel(params[0])
            ax.set_ylabel(metric)
            ax.grid(True, alpha=0.3)
        else:
            xs = list(dict.fromkeys(runs[params[0]]))
            ys = list(dict.fromkeys(runs[params[1]]))
            grid = np.array([[mean.get((x, y), np.nan) for x in xs] for y in ys], dtype=float)
            cmap = matplotlib.colormaps["viridis"].with_extremes(bad="0.8")
            image = ax.imshow(np.ma.masked_invalid(grid), origin="lower", aspect="auto", cmap=cmap)
            fig.colorbar(image, ax=ax, label=metric)
            for i, y in enumerate(ys):
                for j, x in enumerate(xs):
                    text = "" if np.isnan(grid[i, j]) else f"{grid[i, j]:.3g}"
                    if failed.get((x, y), 0):
                        text += f"\n{failed[(x, y)]} failed"
                    dark = np.isnan(grid[i, j]) or image.norm(grid[i, j]) < 0.6
                    ax.text(
                        j, i, text, ha="center", va="center", fontsize=7, color="w" if dark else "k"
                    )
            ax.set_xticks(
                range(len(xs)), [f"{x:g}" if isinstance(x, float) else str(x) for x in xs]
            )
            ax.set_yticks(
                range(len(ys)), [f"{y:g}" if isinstance(y, float) else str(y) for y in ys]
            )
            ax.set_xlabel(params[0])
            ax.set_ylabel(params[1])
        ax.set_title(str(controller))
    over = ", ".join(["seeds", *params[2 if two else 1 :]])
    fig.suptitle(f"{title or metric}\n(mean over {over}; runs that ended ok)", fontsize=10)
    _save(fig, path, dpi)
    return fig
