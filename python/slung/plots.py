"""Figures of runs, in the layout of the paper's Figures 2-9.

:func:`plot_states` draws positions and swing angles against time with several runs
overlaid (robust and adaptive: the paper's Figures 2, 4, 6, 8), :func:`plot_inputs` the
actuator states, i.e. the control effort (tilt angles and rotor speeds: Figures 3, 5, 7, 9).

:func:`plot_sweep` draws a metric of a sweep (:func:`slung.sweep`) over one or two of its
parameters, as a heat map.

The functions build :class:`matplotlib.figure.Figure` objects directly (the Agg canvas, no
pyplot), so they never change the user's matplotlib backend and work without a display.
Pass ``path`` to save a PNG; the figure is returned either way.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from .result import Result

__all__ = ["plot_inputs", "plot_states", "plot_sweep"]

_STYLES = [
    {"color": "tab:blue", "linestyle": "-"},
    {"color": "tab:orange", "linestyle": "--"},
    {"color": "tab:green", "linestyle": "-."},
    {"color": "tab:red", "linestyle": ":"},
]


def _figure(rows: int, cols: int, size: tuple[float, float], **kw: Any) -> tuple[Figure, Any]:
    # A fixed layout: constrained layout would double the drawing time.
    fig = Figure(figsize=size)
    FigureCanvasAgg(fig)
    axes = fig.subplots(
        rows,
        cols,
        squeeze=False,
        gridspec_kw={
            "left": 0.08,
            "right": 0.98,
            "bottom": 0.07,
            "top": 0.92,
            "hspace": 0.12,
            "wspace": 0.25,
        },
        **kw,
    )
    return fig, axes


def _shade(ax: Any, intervals: Sequence[tuple[float, float]]) -> None:
    for i, (a, b) in enumerate(intervals):
        ax.axvspan(a, b, color="0.85", zorder=0, label="disturbance pulse" if i == 0 else None)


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


def plot_states(
    runs: Mapping[str, Result],
    *,
    title: str = "",
    pulses: Sequence[tuple[float, float]] = (),
    path: str | Path | None = None,
    dpi: int = 110,
) -> Figure:
    """Positions x, y, z [m] (with the reference), swing angles theta_x, theta_y [deg] and
    cable tension [N] against time [s], one line style per run (``runs``: label -> Result).
    ``pulses`` are (start, end) times [s] of disturbance pulses, shaded."""
    fig, axes = _figure(3, 2, (11.0, 8.5), sharex=True)
    for k, (label, res) in enumerate(runs.items()):
        style = _STYLES[k % len(_STYLES)]
        t = res.t
        for i, axis in enumerate("xyz"):
            ax = axes[i, 0]
            ax.plot(*_decimate(t, res.position[:, i]), lw=1.4, label=label, **style)
            ax.set_ylabel(f"{axis} [m]")
        swing = np.degrees(res.swing)
        for j, name in enumerate(("θx", "θy")):
            axes[j, 1].plot(*_decimate(t, swing[:, j]), lw=1.2, label=label, **style)
            axes[j, 1].set_ylabel(f"swing {name} [deg]")
        axes[2, 1].plot(*_decimate(t, res.tension), lw=1.0, label=label, **style)
        axes[2, 1].set_ylabel("cable tension T [N]")
        if res.status != "ok":
            end = float(t[-1])
            for ax in axes.flat:
                ax.axvline(end, color=style["color"], lw=0.8, alpha=0.6)
    longest = max(runs.values(), key=lambda r: len(r.t), default=None)
    if longest is not None and "reference" in longest.arrays:
        for i in range(3):
            axes[i, 0].plot(
                longest.t,
                longest.reference[:, i],
                color="k",
                lw=0.9,
                ls=":",
                label="reference",
                drawstyle="steps-post",
            )
    axes[2, 1].axhline(0.0, color="k", lw=0.6)
    for ax in axes.flat:
        if pulses:
            _shade(ax, pulses)
        ax.grid(True, alpha=0.3)
    for ax in axes[2]:
        ax.set_xlabel("time t [s]")
    axes[0, 0].legend(loc="best", fontsize=8)
    axes[0, 1].legend(loc="best", fontsize=8)
    if title:
        fig.suptitle(title)
    _save(fig, path, dpi)
    return fig


def plot_inputs(
    runs: Mapping[str, Result],
    *,
    title: str = "",
    path: str | Path | None = None,
    dpi: int = 110,
) -> Figure:
    """The control effort of each run (one column per run): tilt angles alpha_i, beta_i
    [deg] and rotor speeds omega_i [rad/s] of every rotor against time [s]. (The control
    input proper is their rate U; the actuator states are what the paper plots.)"""
    n = len(runs)
    fig, axes = _figure(3, n, (5.5 * n + 0.5, 8.0), sharex=True, sharey="row")
    for c, (label, res) in enumerate(runs.items()):
        t = res.t
        rows = (
            (np.degrees(res.alpha), "tilt α_i [deg]"),
            (np.degrees(res.beta), "tilt β_i [deg]"),
            (res.rotor_speed, "rotor speed ω_i [rad/s]"),
        )
        for r, (data, ylabel) in enumerate(rows):
            ax = axes[r, c]
            for i in range(data.shape[1]):
                ax.plot(
                    *_decimate(t, data[:, i]), lw=0.9, color=f"C{i % 10}", label=f"rotor {i + 1}"
                )
            ax.grid(True, alpha=0.3)
            if c == 0:
                ax.set_ylabel(ylabel)
        axes[0, c].set_title(f"{label}" + ("" if res.status == "ok" else f" ({res.status})"))
        axes[2, c].set_xlabel("time t [s]")
    axes[0, n - 1].legend(loc="best", fontsize=8, ncol=2)
    if title:
        fig.suptitle(title)
    _save(fig, path, dpi)
    return fig


def plot_sweep(
    frame: Any,
    metric: str,
    params: Sequence[str],
    *,
    title: str = "",
    path: str | Path | None = None,
    dpi: int = 110,
) -> Figure:
    """``metric`` of a sweep's frame (:func:`slung.sweep`) over its parameters
    ``params`` (the first two; the mean over seeds and any other parameter), one panel
    per controller: a heat map over two parameters, a line over one. Each cell is the
    mean over the runs that ended ok and names how many did not; a cell with no value
    (none ok, or the metric undefined, e.g. never settled) is grey."""
    controllers = list(dict.fromkeys(frame["controller"]))
    two = len(params) >= 2
    fig, axes = _figure(1, len(controllers), (5.6 * len(controllers) + 0.6, 4.6))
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
