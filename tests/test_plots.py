"""slung.plots: every figure's labels inside its canvas and clear of the other panels, the
bands, markers and limits where the metrics and the plant put them, subscripts, file
formats and resolution; the report embeds its figures (slung.render, slung reproduce)."""

from __future__ import annotations

import io
import math
import re

import numpy as np
import pytest
from PIL import Image

import slung
from slung.batch import Job
from slung.evaluation import evaluate
from slung.output import OutputDir
from slung.plots import DEFAULT_DPI, plot_inputs, plot_states, run_events
from slung.render import render_report
from slung.report import reproduce
from slung.scenarios import preset


@pytest.fixture(scope="module")
def step():
    """The paper's step, 8 s, both controllers: results, the scenario and the markers."""
    sc = preset("step")
    settings = slung.Settings(duration=8.0)
    runs, events = {}, {}
    for c in ("robust", "adaptive"):
        result, generated = sc.run(c, settings=settings)
        runs[c] = result
        events[c] = run_events(evaluate(Job(sc, c, label=c), result, generated))
    return runs, sc, events


@pytest.fixture(scope="module")
def diverged():
    """A run that stops early: its body rate exceeds 0.3 rad/s on its way to (3, 2, 1) m."""
    result, _ = preset("step").run(
        "robust", settings=slung.Settings(duration=3.0, max_body_rate=0.3)
    )
    assert result.status != "ok"
    return result


@pytest.fixture(scope="module")
def figures(step, diverged):
    runs, sc, events = step
    one = {"robust": runs["robust"]}
    return {
        "states, one run": plot_states(one),
        "states, two runs, everything": plot_states(
            runs,
            title="a long title: positions, attitude and payload swing (cf. paper Fig. 2)",
            scenario=sc,
            events=events,
            pulses=[(1.0, 1.2), (3.0, 3.5)],
        ),
        "states, a diverged run": plot_states({"paper": diverged, **one}, title="diverged"),
        "inputs, one run": plot_inputs(one),
        "inputs, two runs": plot_inputs(runs, title="actuators and commanded rates U"),
        "inputs, a diverged run": plot_inputs({"paper": diverged}),
    }


def test_every_label_inside_the_canvas_and_clear_of_other_panels(figures):
    for name, fig in figures.items():
        renderer = fig.canvas.get_renderer()
        fig.canvas.draw()
        tight = fig.get_tightbbox(renderer)  # inches
        w, h = fig.get_size_inches()
        assert tight.x0 >= 0 and tight.y0 >= 0, name
        assert tight.x1 <= w + 1e-9 and tight.y1 <= h + 1e-9, name
        axes = fig.axes
        boxes = [ax.get_window_extent(renderer) for ax in axes]
        for ax in axes:
            labels = [ax.yaxis.label, ax.xaxis.label, *ax.get_yticklabels()]
            labels.append(ax.yaxis.get_offset_text())
            for label in labels:
                if not label.get_text() or not label.get_visible():
                    continue
                box = label.get_window_extent(renderer)
                for other, other_box in zip(axes, boxes):
                    if other is not ax:
                        assert not box.overlaps(other_box), (name, label.get_text())
        legend = fig.legends[0].get_window_extent(renderer)
        assert not any(legend.overlaps(b) for b in boxes), name
        if fig._suptitle is not None:
            assert not legend.overlaps(fig._suptitle.get_window_extent(renderer)), name


def test_labels_are_typeset_with_subscripts(figures):
    states = figures["states, two runs, everything"]
    ylabels = [ax.get_ylabel() for ax in states.axes]
    assert "roll $\\varphi$ [deg]" in ylabels and "yaw $\\psi$ [deg]" in ylabels
    assert "swing $\\theta_x$ [deg]" in ylabels
    inputs = figures["inputs, two runs"]
    ylabels = [ax.get_ylabel() for ax in inputs.axes]
    assert "rotor speed $\\omega_i$ [rad/s]" in ylabels
    assert any("\\dot\\alpha_i" in y for y in ylabels)
    for fig in figures.values():
        for text in fig.findobj(match=lambda a: hasattr(a, "get_text")):
            assert not re.search(r"_ \w", text.get_text()), text.get_text()


def test_bands_and_markers_where_the_metrics_put_them(step):
    runs, sc, events = step
    fig = plot_states(runs, scenario=sc, events=events)
    x_axes = fig.axes[0]
    band = next(c for c in x_axes.collections if len(c.get_paths()))
    y = band.get_paths()[0].vertices[:, 1]
    step_x = sc.legs[0].target[0] - sc.legs[0].origin[0]
    assert (y.min(), y.max()) == pytest.approx((3.0 - 0.02 * step_x, 3.0 + 0.02 * step_x))
    for c in runs:
        arrival, delivered = events[c]["arrival"], events[c]["delivered"]
        assert len(arrival) == 1 and 0 < arrival[0] <= delivered < 8.0
        lines = [ln.get_xdata()[0] for ln in x_axes.get_lines() if len(ln.get_xdata()) == 2]
        assert any(math.isclose(v, arrival[0]) for v in lines)
        assert any(math.isclose(v, delivered) for v in lines)
        # At arrival every axis is inside its band for good (the metrics' definition).
        r = runs[c]
        after = r.t >= arrival[0]
        assert np.all(np.abs(r.position[after] - (3.0, 2.0, 1.0)) <= 0.02 * np.r_[3, 2, 1])
        swing = np.degrees(np.abs(r.swing[r.t >= delivered]))
        assert swing.max() <= sc.metrics.swing_band_deg


def test_inputs_overlay_every_run_and_draw_the_limits(step):
    runs, sc, _ = step
    plant = slung.Plant(limits=slung.Limits(tilt_max=0.4))
    fig = plot_inputs(runs, plant=plant)
    assert len(fig.axes) == 6  # one figure layout whatever the number of runs
    alpha, alpha_rate = fig.axes[0], fig.axes[1]
    flat = [ln for ln in alpha.get_lines() if len(set(ln.get_ydata())) == 1]
    assert sorted(ln.get_ydata()[0] for ln in flat) == pytest.approx(
        [-math.degrees(0.4), math.degrees(0.4)]
    )
    assert len(alpha.get_lines()) == 2 * 4 + 2  # runs x rotors + the two limits
    # The right column is U itself (deg/s), not the actuator states.
    shown = [ln for ln in alpha_rate.get_lines() if len(ln.get_xdata()) > 2][0].get_ydata()
    u = np.degrees(runs["robust"].u[:, 0])
    assert np.max(shown) == pytest.approx(u.max()) and np.min(shown) == pytest.approx(u.min())


@pytest.mark.parametrize("fmt, magic", [("png", b"\x89PNG"), ("pdf", b"%PDF"), ("svg", b"<?xml")])
def test_formats_and_dpi_through_the_output_directory(step, tmp_path, fmt, magic):
    runs, _, _ = step
    out = OutputDir(tmp_path).check()
    path = out.save_figure(plot_states(runs), f"states.{fmt}", dpi=DEFAULT_DPI)
    assert path.read_bytes().startswith(magic)
    if fmt == "png":
        with Image.open(path) as png:
            assert png.size == (13 * DEFAULT_DPI, round(8.5 * DEFAULT_DPI))
            assert png.info["dpi"] == pytest.approx((DEFAULT_DPI, DEFAULT_DPI), abs=0.01)
    assert DEFAULT_DPI >= 200


def test_reproduce_embeds_its_figures_and_animations_in_the_format_asked(tmp_path):
    out = tmp_path / "rep"
    reproduce(
        out,
        seeds=1,
        variants=False,
        duration=0.3,
        progress=False,
        stream=io.StringIO(),
        figure_format="svg",
        dpi=120,
        animate=True,
    )
    report = (out / "report.md").read_text()
    embedded = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", report)
    assert "step_states.svg" in embedded and "square_inputs.svg" in embedded
    assert "step.gif" in embedded and "paper_preset_states.svg" in embedded
    for name in embedded:
        assert (out / name).is_file(), name
    assert not list(out.glob("*.png"))
    with Image.open(out / "square.gif") as gif:
        assert gif.n_frames == 9 and gif.size == (1280, 480)  # 0.3 s at 30 fps


def test_a_pdf_report_links_its_figures():
    rep = reproduce(
        None,
        seeds=1,
        variants=False,
        figures=False,
        duration=0.3,
        progress=False,
        stream=io.StringIO(),
    )
    rep.plan.figures, rep.plan.figure_format = True, "pdf"
    report = render_report(rep)
    assert "[step_states.pdf: cf. paper Fig. 2](step_states.pdf)" in report
    assert "![" not in report


def test_bad_format_or_dpi_are_parameter_errors():
    with pytest.raises(slung.ParameterError, match="figure_format"):
        reproduce(None, figure_format="jpg", progress=False, stream=io.StringIO())
    with pytest.raises(slung.ParameterError, match="dpi"):
        reproduce(None, dpi=0, progress=False, stream=io.StringIO())
