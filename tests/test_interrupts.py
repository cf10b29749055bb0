"""Ctrl-C (docs/reliability.md): every run, batch and command stops within 0.5 s as
``slung.Interrupted`` (a KeyboardInterrupt outside the SlungError tree) with what it kept.

SIGINT is sent to this process from a timer thread, or to a child process running the
command line. The runs are long enough not to end by themselves within the bar, and short
enough (tens of seconds) that a broken interrupt fails the test instead of hanging it. The
reaction bar is a behaviour check, measured generously from the signal to the exception.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

import slung
from slung import Controller, Settings, Waypoints, _core
from slung.sim import run_config

BAR = 0.5
"""Seconds from SIGINT to the exception (or the command's exit)."""

LONG = Settings(duration=3000.0, log_every=1000)
"""About a minute of closed-loop run on a loaded 2-core machine."""


@pytest.fixture(autouse=True)
def python_handles_ctrl_c() -> Iterator[None]:
    """SIGINT raises KeyboardInterrupt here even if the test runner was started with it
    ignored (a background job of a non-interactive shell)."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


class CtrlC:
    """Sends SIGINT to this process ``after`` seconds; ``at`` is when it did."""

    def __init__(self, after: float) -> None:
        self.at: float | None = None
        self.timer = threading.Timer(after, self._fire)
        self.timer.start()

    def _fire(self) -> None:
        self.at = time.perf_counter()
        os.kill(os.getpid(), signal.SIGINT)

    def reaction(self) -> float:
        """Seconds from the signal to now."""
        assert self.at is not None, "the signal was not sent"
        return time.perf_counter() - self.at


def closed_loop(settings: Settings = LONG, target=(1.0, -0.5, 0.3)) -> dict:
    return dict(control=Controller(), reference=Waypoints.hold(target), settings=settings)


def test_ctrl_c_stops_a_run_fast_as_interrupted_with_its_partial_result():
    ctrl_c = CtrlC(0.3)
    with pytest.raises(KeyboardInterrupt) as info:
        slung.simulate(**closed_loop())
    reaction = ctrl_c.reaction()
    exc = info.value
    assert type(exc) is slung.Interrupted
    assert not isinstance(exc, Exception) and not isinstance(exc, slung.SlungError)
    assert reaction < BAR, f"{reaction:.3f} s"
    assert exc.result.status == "interrupted" and exc.result.steps > 0
    assert 0.0 < exc.result.t[-1] < LONG.duration


def test_ctrl_c_is_not_swallowed_by_except_exception_or_raise_on_failure_false():
    ctrl_c = CtrlC(0.3)
    finished = 0
    with pytest.raises(KeyboardInterrupt):
        for _ in range(10_000):
            try:
                slung.simulate(
                    **closed_loop(Settings(duration=2.0, log_every=100)), raise_on_failure=False
                )
                finished += 1
            except Exception:  # noqa: BLE001 - what a careless loop does
                pass
    assert ctrl_c.reaction() < BAR
    assert finished < 10_000


def test_ctrl_c_stops_a_batch_and_keeps_the_runs_that_completed():
    """The reproducer of the issue (two closed-loop runs of 1000 s, log every 100 steps, two
    threads), with a short third run that completes before the signal."""
    long = closed_loop(Settings(duration=1000.0, log_every=100))
    short = closed_loop(Settings(duration=0.3, log_every=10))
    ctrl_c = CtrlC(1.0)
    with pytest.raises(KeyboardInterrupt) as info:
        slung.simulate_batch([long, short, long], threads=2)
    reaction = ctrl_c.reaction()
    exc = info.value
    assert type(exc) is slung.Interrupted, repr(exc)  # never a PanicException
    assert reaction < BAR, f"{reaction:.3f} s"
    first, kept, last = exc.results
    assert first is None and last is None
    alone = slung.simulate(**short)
    assert kept.status == "ok"
    for name in alone.arrays:
        np.testing.assert_array_equal(kept.arrays[name], alone.arrays[name], err_msg=name)


def test_a_batch_in_another_thread_stops_when_its_event_is_set():
    """Ctrl-C reaches the main thread only; a batch run elsewhere stops on an event."""
    stop = threading.Event()
    outcome: dict = {}

    def work() -> None:
        try:
            slung.simulate_batch([closed_loop()], threads=1, stop=stop)
        except slung.Interrupted as exc:
            outcome["exc"], outcome["at"] = exc, time.perf_counter()

    worker = threading.Thread(target=work)
    worker.start()
    time.sleep(0.3)
    asked = time.perf_counter()
    stop.set()
    worker.join(timeout=60)
    assert not worker.is_alive()
    assert outcome["at"] - asked < BAR
    assert outcome["exc"].results == [None]


def test_ctrl_c_stops_a_run_advanced_from_python():
    run = _core.Run(run_config(**closed_loop()))
    ctrl_c = CtrlC(0.3)
    with pytest.raises(KeyboardInterrupt):
        run.advance(run.steps)
    assert ctrl_c.reaction() < BAR
    assert run.finished and 0 < run.steps_done < run.steps
    assert run.finish()["status"] == "interrupted"


def test_ctrl_c_while_reproduce_draws_stops_its_background_runs(tmp_path, monkeypatch):
    """Ctrl-C while the figures are drawn (the seed runs go on in a background thread,
    which no signal reaches): the background runs stop, nothing is written."""
    from slung import report

    raised: dict = {}

    def interrupted_drawing(*args, **kwargs):
        raised["at"] = time.perf_counter()
        raise KeyboardInterrupt

    monkeypatch.setattr(report, "write_figures", interrupted_drawing)
    out = tmp_path / "rep"
    with pytest.raises(KeyboardInterrupt):
        report.reproduce(out, seeds=20, variants=False, progress=False)
    assert time.perf_counter() - raised["at"] < BAR
    assert [p.name for p in out.iterdir()] == [".slung-output"]


# --------------------------------------------------------------------------- the CLI


def long_scenario(tmp_path: Path) -> Path:
    path = tmp_path / "long.toml"
    path.write_text(
        'name = "long"\n[reference]\ntimes = [0.0]\npositions = [[1.0, 0.0, 0.0]]\n'
        "[settings]\nduration = 1000.0\nlog_every = 100\n"
    )
    return path


def interrupt_command(args: list[str], ready: Path) -> tuple[int, float, str]:
    """Runs ``slung ARGS`` in a child process, sends it SIGINT 0.3 s after ``ready``
    exists (its output directory: checked before any run), and returns its exit status,
    the seconds from the signal to its exit and its stderr."""
    child = subprocess.Popen(
        [sys.executable, "-c", "from slung.cli import console; console()", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    try:
        deadline = time.perf_counter() + 120
        while not ready.exists():
            assert child.poll() is None, child.communicate()
            assert time.perf_counter() < deadline
            time.sleep(0.01)
        time.sleep(0.3)
        sent = time.perf_counter()
        child.send_signal(signal.SIGINT)
        _, err = child.communicate(timeout=60)
        return child.returncode, time.perf_counter() - sent, err
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()


def test_slung_run_exits_130_within_the_bar_and_says_what_it_kept(tmp_path):
    out = tmp_path / "out"
    status, reaction, err = interrupt_command(
        ["run", str(long_scenario(tmp_path)), "--out", str(out)], out / ".slung-output"
    )
    assert status == 130, err
    assert reaction < BAR, f"{reaction:.3f} s"
    assert "Traceback" not in err and "panicked" not in err
    assert err.strip().splitlines() == [
        f"slung run: interrupted; 0 of 2 run(s) had completed; nothing written to {out}"
    ]
    assert [p.name for p in out.iterdir()] == [".slung-output"]


def test_slung_reproduce_exits_130_within_the_bar(tmp_path):
    out = tmp_path / "rep"
    status, reaction, err = interrupt_command(
        ["reproduce", "--out", str(out), "--quiet"], out / ".slung-output"
    )
    assert status == 130, err
    assert reaction < BAR, f"{reaction:.3f} s"
    assert "Traceback" not in err
    assert err.strip().startswith("slung reproduce: interrupted;")
    assert f"nothing written to {out}" in err


@pytest.mark.parametrize("command", ["compare", "sweep"])
def test_slung_compare_and_sweep_exit_130_within_the_bar(tmp_path, command):
    out = tmp_path / command
    args = {
        "compare": ["compare", "--out", str(out), "--quiet"],
        "sweep": [
            "sweep",
            str(long_scenario(tmp_path)),
            "--param",
            "plant.payload.mass=0.5,1.0",
            "--out",
            str(out),
            "--quiet",
        ],
    }[command]
    status, reaction, err = interrupt_command(args, out / ".slung-output")
    assert status == 130, err
    assert reaction < BAR, f"{reaction:.3f} s"
    assert "Traceback" not in err and "panicked" not in err
    assert err.strip().startswith(f"slung {command}: interrupted"), err
    assert [p.name for p in out.iterdir()] == [".slung-output"]
