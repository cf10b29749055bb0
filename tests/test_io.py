"""Chosen channels, streaming to HDF5, export (pandas, npz, HDF5) and loading runs back."""

from __future__ import annotations

import json
import math
import sys
import threading
import warnings

import numpy as np
import pytest

import slung
from slung import (
    Controller,
    Disturbance,
    Initial,
    Interrupted,
    ParameterError,
    Schedule,
    Settings,
    SimulationError,
    SimulationInterrupted,
    SlackCableWarning,
    Waypoints,
    _core,
    simulate,
)
from slung.output import OutputError
from slung.sim import run_config

h5py = pytest.importorskip("h5py")
pd = pytest.importorskip("pandas")


def closed_loop(duration: float = 1.5, **settings) -> dict:
    """An adaptive closed-loop run with a force pulse: every kind of log field."""
    return dict(
        control=Controller.adaptive_default(),
        reference=Waypoints.hold((3.0, 2.0, 1.0)),
        initial=Initial(euler=(0.3, 0.4, 0.5)),
        settings=Settings(duration=duration, **settings),
        disturbance=Disturbance(force=Schedule.pulses([0.4], [0.2], [[2.0, -1.0, 0.5]])),
    )


def diverging() -> dict:
    """A run that diverges at about 0.9 s: from 0.8 s a torque beyond what the rotors can
    oppose spins the vehicle past the body-rate bound."""
    run = closed_loop(2.0)
    run["disturbance"] = Disturbance(torque=Schedule([0.0, 0.8], [[0, 0, 0], [40.0, 0, 0]]))
    return run


def assert_same_run(a: slung.Result, b: slung.Result) -> None:
    """Every array (values, dtype, shape), field description and outcome figure equal."""
    assert list(a.arrays) == list(b.arrays)
    for name in a.arrays:
        x, y = np.asarray(a.arrays[name]), np.asarray(b.arrays[name])
        assert x.dtype == y.dtype and x.shape == y.shape, name
        np.testing.assert_array_equal(x, y, err_msg=name)
    assert a.fields == b.fields
    assert a.status == b.status
    assert a.steps == b.steps
    assert a.slack_time == b.slack_time
    assert a.min_tension == b.min_tension
    np.testing.assert_array_equal(a.final_state, b.final_state)
    assert json.dumps(a.failure) == json.dumps(b.failure)  # NaN-safe equality


# --------------------------------------------------------------------------- channels


def test_an_unselected_channel_is_absent_and_costs_no_memory():
    full = simulate(**closed_loop())
    chosen = simulate(**closed_loop(), channels=["swing", "sliding", "saturated"])
    assert list(chosen.arrays) == ["time", "swing", "saturated", "sliding"]
    for name in chosen.arrays:
        np.testing.assert_array_equal(chosen.arrays[name], full.arrays[name])
    np.testing.assert_array_equal(chosen.final_state, full.final_state)
    # The memory bound counts only what is recorded: rows x (1 + 2 + 12 + 18) values.
    rows = len(full.t)

    def memory(channels):
        kw = closed_loop()
        kw["settings"] = Settings(duration=1.5, channels=channels)
        return _core.validate_config(run_config(**kw))["memory_bytes"]

    # (Both also hold the disturbance schedule's few bytes.)
    schedule = memory([]) - rows * 8
    assert memory(["swing", "sliding", "saturated"]) == rows * (1 + 2 + 12 + 18) * 8 + schedule
    full_width = sum(int(np.prod(f["shape"])) for f in full.fields.values())
    assert memory(None) == rows * full_width * 8 + schedule
    assert 0 < schedule < 200
    # And so a run refused for its memory runs once it records less.
    tight = rows * (1 + 2) * 8 + schedule
    with pytest.raises(ParameterError, match="max_log_bytes"):
        simulate(**closed_loop(max_log_bytes=tight))
    assert simulate(**closed_loop(max_log_bytes=tight), channels=["swing"]).swing.shape == (
        rows,
        2,
    )


def test_an_unknown_channel_is_refused_naming_it_and_listing_the_known_ones():
    with pytest.raises(ParameterError) as info:
        simulate(**closed_loop(), channels=["swing", "postion"])
    err = info.value
    assert err.parameter == "settings.channels[1]"
    assert "'postion'" in str(err)
    for known in ("time", "position", "sliding", "adaptive_gain"):
        assert known in err.expected
    with pytest.raises(ParameterError, match="settings.channels"):
        Settings(channels="position")  # a string is not a list of names
    with pytest.raises(ParameterError, match="channels"):
        simulate(**closed_loop(), channels="position")


def test_a_scenario_file_chooses_channels_in_its_settings(tmp_path):
    path = tmp_path / "few.toml"
    path.write_text(
        "[reference]\ntimes = [0.0]\npositions = [[1.0, 0.0, 0.0]]\n"
        '[settings]\nduration = 0.5\nchannels = ["position"]\n'
    )
    scenario = slung.scenarios.load_scenario(path)
    assert scenario.settings.channels == ("position",)
    result, _ = scenario.run("robust")
    assert list(result.arrays) == ["time", "position"]
    assert "final position" in result.summary() and "swing" not in result.summary()


# --------------------------------------------------------------------------- streaming


def test_a_streamed_run_equals_the_in_memory_run(tmp_path):
    memory = simulate(**closed_loop(log_every=3))
    path = tmp_path / "run.h5"
    streamed = simulate(**closed_loop(log_every=3), output=path, chunk_steps=250)
    assert streamed.source == path and path.is_file()
    assert isinstance(streamed.arrays["position"], h5py.Dataset)
    assert_same_run(streamed, memory)
    assert streamed.summary() == memory.summary()
    assert not list(tmp_path.glob(".*.tmp")), "no temporary file is left behind"
    streamed.close()


def test_the_file_holds_configuration_units_and_status_as_attributes(tmp_path):
    kw = closed_loop()
    path = tmp_path / "run.h5"
    simulate(**kw, output=path).close()
    config = json.loads(json.dumps(run_config(**kw)))
    with h5py.File(path, "r") as f:
        attrs = f.attrs
        assert attrs["format"] == "slung-run" and attrs["status"] == "ok"
        for block in ("settings", "plant", "controller", "initial", "reference"):
            assert json.loads(attrs[block]) == config[block], block
        units = json.loads(attrs["units"])
        assert units["position"] == "m" and units["swing_rate"] == "rad/s"
        ds = f["sliding"]
        assert ds.shape == (1501, 6, 3) and ds.chunks[1:] == (6, 3) and ds.maxshape[0] is None
        assert list(ds.attrs["labels"])[:2] == ["x_1", "x_2"]
        assert f["saturated"].dtype == bool and bool(f["saturated"].attrs["flag"])
        assert f["tension"].attrs["unit"] == "N"


def test_the_chunk_size_does_not_change_the_files_content(tmp_path):
    def content(chunk: int) -> tuple[dict, dict]:
        path = tmp_path / f"c{chunk}.h5"
        simulate(**closed_loop(0.6, log_every=7), output=path, chunk_steps=chunk).close()
        with h5py.File(path, "r") as f:
            data = {k: f[k][()] for k in f}
            attrs = {k: repr(np.asarray(v).tolist()) for k, v in f.attrs.items()}
        return data, attrs

    first = content(1)
    for chunk in (7, 333, 10**6):
        data, attrs = content(chunk)
        assert attrs == first[1]
        assert data.keys() == first[0].keys()
        for name in data:
            np.testing.assert_array_equal(data[name], first[0][name], err_msg=name)


def test_a_diverged_run_leaves_a_valid_file_holding_what_was_done(tmp_path):
    memory = simulate(**diverging(), raise_on_failure=False)
    assert memory.status == "diverged" and 0.5 < memory.t[-1] < 2.0
    path = tmp_path / "diverged.h5"
    with pytest.raises(SimulationError) as info:
        simulate(**diverging(), output=path, chunk_steps=100)
    assert info.value.result.source == path
    info.value.result.close()
    with slung.load(path) as back:
        assert_same_run(back, memory)
        assert back.failure["state"] == memory.failure["state"]


def test_a_run_stopped_by_its_progress_callback_leaves_a_valid_file(tmp_path):
    full = simulate(**closed_loop(2.0))
    path = tmp_path / "stopped.h5"
    calls = []

    def stop_after_two(done: int, total: int) -> bool:
        calls.append(done)
        return len(calls) < 2

    with pytest.raises(SimulationInterrupted):
        simulate(**closed_loop(2.0), output=path, chunk_steps=300, progress=stop_after_two)
    assert calls == [300, 600]
    with slung.load(path) as back:
        assert back.status == "interrupted" and back.steps == 600
        # What was done is in the file: the samples of steps 0..599 (the run stopped
        # before logging step 600), as the whole run has them.
        assert len(back.t) == 600
        for name in full.arrays:
            np.testing.assert_array_equal(back.arrays[name][:], full.arrays[name][:600])


def test_ctrl_c_during_a_streamed_run_leaves_a_valid_file_and_raises_interrupted(tmp_path):
    """Ctrl-C arrives while the core is inside a chunk (the binding sees it between its
    10,000-step pieces, stops the run and raises KeyboardInterrupt)."""
    import _thread

    path = tmp_path / "ctrl_c.h5"
    timers = []

    def press_ctrl_c_soon(done: int, total: int) -> bool:
        if not timers:
            timers.append(threading.Timer(0.02, _thread.interrupt_main))
            timers[0].start()
        return True

    settings = {"log_every": 50}
    with pytest.raises(Interrupted) as info:
        simulate(
            **closed_loop(400.0, **settings),
            output=path,
            chunk_steps=20_000,
            progress=press_ctrl_c_soon,
        )
    timers[0].join()
    result = info.value.result
    assert result.status == "interrupted" and result.source == path
    assert 20_000 < result.steps < 400_000
    # Every sample logged before the interruption was written.
    assert len(result.t) == len(range(0, result.steps, 50))
    np.testing.assert_array_equal(result.t[:], np.arange(len(result.t)) * 50 * 1e-3)
    result.close()


def test_an_error_while_writing_still_leaves_a_valid_file(tmp_path):
    path = tmp_path / "broken.h5"

    def broken(done: int, total: int) -> bool:
        raise ZeroDivisionError("in the callback")

    with pytest.raises(ZeroDivisionError):
        simulate(**closed_loop(), output=path, chunk_steps=500, progress=broken)
    with slung.load(path) as back:
        assert back.status == "interrupted" and len(back.t) == 500


def test_a_slack_cable_run_streams_with_its_status_and_time(tmp_path):
    push = Disturbance(force=Schedule([0.5, 0.6], [[0.0, 0.0, -200.0], [0.0, 0.0, 0.0]]))
    with pytest.warns(SlackCableWarning):
        memory = simulate(disturbance=push, settings=Settings(duration=1.0))
    with pytest.warns(SlackCableWarning):
        streamed = simulate(
            disturbance=push, settings=Settings(duration=1.0), output=tmp_path / "s.h5"
        )
    assert streamed.status == "slack_cable" and streamed.slack_time == memory.slack_time
    assert_same_run(streamed, memory)
    streamed.close()


def test_streaming_refuses_bad_outputs_before_running(tmp_path):
    with pytest.raises(ParameterError, match="output"):
        simulate(settings=Settings(duration=0.01), output=tmp_path / "run.txt")
    with pytest.raises(OutputError, match="no such directory"):
        simulate(settings=Settings(duration=0.01), output=tmp_path / "missing" / "run.h5")
    with pytest.raises(ParameterError, match="chunk_steps"):
        simulate(settings=Settings(duration=0.01), output=tmp_path / "r.h5", chunk_steps=0)
    with pytest.raises(ParameterError, match="chunk_steps"):
        simulate(settings=Settings(duration=0.01), chunk_steps=10)
    # An invalid configuration writes nothing.
    with pytest.raises(ParameterError, match="postion"):
        simulate(settings=Settings(duration=0.01), channels=["postion"], output=tmp_path / "r.h5")
    assert not list(tmp_path.iterdir())


def test_summary_reads_only_the_arrays_it_reports_on(tmp_path):
    result = simulate(**closed_loop(), output=tmp_path / "run.h5")
    read = []
    get = result.arrays.__class__.__getitem__

    def spy(self, name):
        read.append(name)
        return get(self, name)

    try:
        result.arrays.__class__.__getitem__ = spy
        text = result.summary()
    finally:
        result.arrays.__class__.__getitem__ = get
    assert set(read) == {"time", "position", "swing", "saturated"}
    assert "peak swing" in text
    result.close()


# --------------------------------------------------------------------------- export


def test_the_dataframe_has_a_column_per_component_with_units():
    result = simulate(**closed_loop(0.3))
    df = result.to_dataframe()
    assert df.index.name == "time"
    np.testing.assert_array_equal(df.index.to_numpy(), result.t)
    for column in ("position_x", "swing_theta_y", "sliding_x_1", "actuators_omega_3", "tension"):
        assert column in df.columns
    width = sum(int(np.prod(f["shape"])) for f in result.fields.values())
    assert df.shape == (len(result.t), width - 1)  # time is the index
    np.testing.assert_array_equal(df["sliding_x_2"], result.sliding[:, 0, 1])
    np.testing.assert_array_equal(df["sliding_y_1"], result.sliding[:, 1, 0])
    np.testing.assert_array_equal(df["actuators_omega_3"], result.rotor_speed[:, 2])
    assert df["saturated_omega_1"].dtype == bool
    units = df.attrs["units"]
    assert units["position_x"] == "m" and units["swing_rate_theta_x"] == "rad/s"
    assert units["time"] == "s" and df.attrs["status"] == "ok"
    some = result.to_dataframe(["swing"])
    assert list(some.columns) == ["swing_theta_x", "swing_theta_y"]
    with pytest.raises(ParameterError, match="names"):
        result.to_dataframe(["nothing"])


@pytest.mark.parametrize("suffix", [".npz", ".h5"])
def test_save_and_load_round_trip_exactly(tmp_path, suffix):
    for kw in (closed_loop(0.5, log_every=4), diverging()):
        result = simulate(**kw, raise_on_failure=False)
        path = result.save(tmp_path / f"run{suffix}")
        with slung.load(path) as back:
            assert_same_run(back, result)
            assert back.config == json.loads(json.dumps(result.config))
            if result.error is not None:
                assert type(back.error) is type(result.error)
                assert str(back.error) == str(result.error)


def test_a_file_backed_result_saves_to_the_other_format(tmp_path):
    streamed = simulate(**closed_loop(0.5), output=tmp_path / "run.h5")
    streamed.save(tmp_path / "copy.npz")
    streamed.save(tmp_path / "copy.h5")
    with slung.load(tmp_path / "copy.npz") as a, slung.load(tmp_path / "copy.h5") as b:
        assert_same_run(a, streamed)
        assert_same_run(b, streamed)
    memory = streamed.in_memory()
    streamed.close()
    assert isinstance(memory.position, np.ndarray) and memory.source is None


def test_load_refuses_what_is_not_a_run(tmp_path):
    with pytest.raises(ParameterError, match="ending in"):
        slung.load(tmp_path / "run.csv")
    with h5py.File(tmp_path / "other.h5", "w") as f:
        f["x"] = [1.0]
    with pytest.raises(ParameterError, match="slung run file"):
        slung.load(tmp_path / "other.h5")
    np.savez(tmp_path / "other.npz", x=np.zeros(3))
    with pytest.raises(ParameterError, match="slung run file"):
        slung.load(tmp_path / "other.npz")
    with pytest.raises(OSError):
        slung.load(tmp_path / "missing.h5")


def test_without_the_io_extra_the_error_says_what_to_install(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "h5py", None)
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(ImportError, match=r"slung\[io\]"):
        simulate(settings=Settings(duration=0.01), output=tmp_path / "r.h5")
    with pytest.raises(slung.SlungError, match=r"slung\[io\]"):
        simulate(settings=Settings(duration=0.01)).to_dataframe()
    assert not list(tmp_path.iterdir())
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        simulate(settings=Settings(duration=0.01)).save(tmp_path / "r.npz")  # numpy only
    assert math.isfinite(slung.load(tmp_path / "r.npz").min_tension)


# --------------------------------------------------------------------------- commands


HOP = """
name = "hop"
[reference]
times = [0.0]
positions = [[0.0, 0.0, 1.0]]
[settings]
duration = 1.0
"""


def test_slung_run_output_streams_each_run_to_its_file(tmp_path, capsys):
    from slung.cli import main

    scenario = tmp_path / "hop.toml"
    scenario.write_text(HOP)
    out = tmp_path / "logs"
    assert main(["run", str(scenario), "--output", str(out)]) == 0
    printed = capsys.readouterr().out
    for controller in ("robust", "adaptive"):
        path = out / f"hop_{controller}.h5"
        assert f"wrote {path}" in printed
        memory, _ = slung.scenarios.load_scenario(scenario).run(controller)
        with slung.load(path) as back:
            assert_same_run(back, memory)
            assert json.loads(h5py.File(path, "r").attrs["settings"])["duration"] == 1.0
    assert "arrival [s]" in printed or "arrival: never" in printed
    # The directory is checked like every output directory: not a foreign non-empty one.
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("mine")
    assert main(["run", str(scenario), "--output", str(foreign)]) == 2


def test_slung_reproduce_logs_saves_the_reference_runs(tmp_path, monkeypatch):
    import types

    import slung.report
    from slung.cli import main

    result = simulate(**closed_loop(0.2))
    fake = types.SimpleNamespace(
        results={"step": {"robust": result, "adaptive": result}}, failed=[]
    )
    monkeypatch.setattr(slung.report, "reproduce", lambda *a, **k: fake)
    assert main(["reproduce", "--out", str(tmp_path / "rep"), "--logs", "--quiet"]) == 0
    for controller in ("robust", "adaptive"):
        with slung.load(tmp_path / "rep" / "logs" / f"step_{controller}.h5") as back:
            assert_same_run(back, result)
