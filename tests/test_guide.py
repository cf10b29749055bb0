"""docs/guide.md: every fenced Python block runs, in order, in one namespace, in a temporary
directory (as a reader following the guide would); the MP4 example only where ffmpeg
exists (the guide guards it with ``ffmpeg_available()``)."""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import pytest

GUIDE = Path(__file__).resolve().parent.parent / "docs" / "guide.md"
BLOCK = re.compile(r"^```python\n(.*?)^```$", re.MULTILINE | re.DOTALL)
SECTIONS = (
    "## Simulate and plot",
    "## Scenarios from files",
    "## Batch runs",
    "## Streaming and export",
    "## Sweeps",
    "## Controllers and vehicles",
    "## Smooth and swing-aware references",
    "## Wind and a cable that can go slack",
    "## Gym",
    "## Animation",
    "## Linearise",
)


def blocks() -> list[str]:
    return BLOCK.findall(GUIDE.read_text(encoding="utf-8"))


def test_the_guide_has_its_sections_and_examples():
    text = GUIDE.read_text(encoding="utf-8")
    positions = [text.index(s) for s in SECTIONS]
    assert positions == sorted(positions)
    for start, end in zip(positions, [*positions[1:], len(text)]):
        assert "```python" in text[start:end], text[start : start + 40]


def test_every_python_example_runs(tmp_path, monkeypatch, capsys):
    pytest.importorskip("gymnasium")
    pytest.importorskip("control")
    from slung.animate import ffmpeg_available

    monkeypatch.chdir(tmp_path)
    namespace: dict[str, object] = {"__name__": "guide"}
    code = blocks()
    assert len(code) >= 13
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # gymnasium's checker notes
        for i, source in enumerate(code):
            try:
                exec(compile(source, f"{GUIDE.name}[block {i}]", "exec"), namespace)
            except Exception as exc:  # pragma: no cover - the message names the block
                raise AssertionError(f"guide block {i} failed:\n{source}") from exc
    out = capsys.readouterr().out
    assert "status ok" in out
    written = {p.name for p in tmp_path.iterdir()}
    expected = {"step_states.png", "step_inputs.pdf", "step_both.svg", "hop.toml", "step.gif"}
    expected |= {"hover.h5", "step.npz", "sweep_swing.png"}
    assert expected <= written
    assert ("step.mp4" in written) == ffmpeg_available()
