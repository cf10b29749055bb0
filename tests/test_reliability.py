"""What docs/reliability.md promises besides Ctrl-C (tests/test_interrupts.py): bounded
memory, no zero-step runs, bounded pulse generation, checks relative to the reference,
scenario files that cannot hang or exhaust memory, safe output files, exit statuses,
outputs that record every setting, and shipped TOML comments that state the defaults."""

from __future__ import annotations

import dataclasses
import json
import math
import os
import re
import sys
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from matplotlib.figure import Figure

import slung
from slung import Controller, Initial, Plant, Settings, Vehicle, Waypoints, _core
from slung.cli import main
from slung.disturbances import MAX_PULSES, pulses
from slung.scenarios import MAX_SCENARIO_BYTES, Scenario, load_scenario, scenario_file, shipped
from slung.schema import FIELDS

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

HOP = """name = "hop"
[reference]
times = [0.0]
positions = [[0.0, 0.0, 1.0]]
"""


def scenario(tmp_path: Path, text: str, name: str = "s.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


# --------------------------------------------------------------------------- memory


def test_a_run_that_would_not_fit_its_memory_bound_is_refused_before_it_runs():
    big = Plant(vehicle=Vehicle(n_rotors=64))
    for duration in (17_000.0, 1e7):
        t0 = time.perf_counter()
        with pytest.raises(slung.ParameterError) as err:
            slung.simulate(big, settings=Settings(duration=duration))
        assert time.perf_counter() - t0 < 5.0  # refused, not run
        assert err.value.parameter == "settings.max_log_bytes"
        message = str(err.value)
        assert "settings.log_every" in message and "stream" in message and "channels" in message
    # The same run fits with a decimated log, and the bound is a setting.
    ok = slung.simulate(big, settings=Settings(duration=0.02, max_log_bytes=10**6))
    assert ok.status == "ok"
    with pytest.raises(slung.ParameterError, match="max_log_bytes"):
        slung.simulate(big, settings=Settings(duration=0.02, max_log_bytes=10_000))


def test_a_batch_refuses_an_oversized_run_before_any_run():
    fine = {"settings": Settings(duration=0.01)}
    huge = {"plant": Plant(vehicle=Vehicle(n_rotors=64)), "settings": Settings(duration=2e4)}
    with pytest.raises(slung.ParameterError, match=r"^run 1: settings\.max_log_bytes"):
        slung.simulate_batch([fine, huge], threads=2)


def test_the_memory_bound_counts_the_schedules():
    # 1e4 pulses (the quadratic generator of old took minutes): 2e4 schedule rows of 3
    # values and a time, held by the run besides its log.
    generated = pulses(1, mass=5.0, rate=500.0, end=20.0)
    n = len(generated.draws["pulses"])
    assert abs(n - 1e4) < 5 * math.sqrt(1e4)
    checked = _core.validate_config(
        slung.sim.run_config(settings=Settings(duration=0.01), disturbance=generated.disturbance)
    )
    assert checked["memory_bytes"] > 8 * 4 * 2 * n
    with pytest.raises(slung.ParameterError, match="max_log_bytes"):
        slung.simulate(
            settings=Settings(duration=0.01, max_log_bytes=8 * 4 * 2 * n),
            disturbance=generated.disturbance,
        )


# --------------------------------------------------------------------------- pulses


def test_pulse_generation_is_bounded_and_its_sum_is_exact():
    with pytest.raises(slung.ParameterError, match="expected pulses") as err:
        pulses(0, mass=5.0, rate=MAX_PULSES / 20.0 * 1.01, end=20.0)
    assert "rate" in err.value.parameter and "1e+05" in str(err.value)
    # The schedule is the sum of the pulses active at each time (a naive sum checks it).
    rng = np.random.default_rng(3)
    starts = np.sort(rng.uniform(0, 10, 300))
    durations = rng.uniform(0.01, 2.0, 300)
    values = rng.normal(size=(300, 3))
    schedule = slung.Schedule.pulses(starts, durations, values)
    for t in rng.uniform(0, 12, 200):
        active = (starts <= t) & (t < starts + durations)
        np.testing.assert_allclose(schedule.at(t), values[active].sum(axis=0), atol=1e-12)


# --------------------------------------------------------------------------- the run itself


@pytest.mark.parametrize(
    "settings, parameter",
    [
        (dict(duration=5e-4), "settings.duration"),
        (dict(dt=100.0), "settings.duration"),  # a 20 s run of 100 s steps
        (dict(duration=1.0, control_period=2.0), "settings.control_period"),
        (dict(duration=1.0, control_period=1e300), "settings.control_period"),
        (dict(duration=1.0, control_period=0.0015), "settings.control_period"),
    ],
)
def test_runs_shorter_than_a_step_and_bad_control_periods_are_refused(settings, parameter):
    with pytest.raises(slung.ParameterError) as err:
        slung.simulate(settings=Settings(**settings))
    assert err.value.parameter == parameter


@pytest.mark.parametrize(
    "initial, settings, error, state",
    [
        (Initial(body_rate=(0.0, 150.0, 0.0)), Settings(), slung.DivergenceError, "body_rate.y"),
        (Initial(swing=(0.0, 1.0)), Settings(swing_limit=0.5), slung.SwingSingularityError, None),
    ],
)
def test_the_initial_sample_is_checked(initial, settings, error, state):
    with pytest.raises(error) as err:
        slung.simulate(initial=initial, settings=dataclasses.replace(settings, duration=1.0))
    assert err.value.time == 0.0 and len(err.value.result.t) == 1
    if state is not None:
        assert err.value.state == state


def test_a_far_target_is_reachable_and_a_lost_run_says_so():
    far = slung.simulate(
        control=Controller(),
        reference=Waypoints.hold((150.0, 0.0, 0.0)),
        settings=Settings(duration=170.0, log_every=1000),
    )
    assert far.status == "ok" and abs(far.position[-1, 0] - 150.0) < 0.01
    # Blown off its target by a force beyond its authority, inside the 100 m bound.
    with pytest.raises(slung.LostReferenceError) as err:
        slung.simulate(
            Plant(vehicle=Vehicle(drag=10.0)),
            Controller(),
            reference=(0, 0, 0),
            disturbance=slung.Disturbance(force=(60.0, 0.0, 0.0)),
            settings=Settings(duration=40.0, log_every=100),
        )
    assert isinstance(err.value, slung.SimulationError)
    assert err.value.state == "position" and 10.0 < err.value.value < 100.0
    assert err.value.result.status == "lost"
    assert "lost the reference" in str(err.value)


# --------------------------------------------------------------------------- scenario files


def _refused(path: Path | str) -> slung.ParameterError:
    outcome: dict[str, Any] = {}

    def read() -> None:
        try:
            load_scenario(path)
        except slung.ParameterError as err:
            outcome["err"] = err

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    reader.join(timeout=20)
    assert not reader.is_alive(), f"reading {path} hangs"
    err = outcome["err"]
    assert str(path) in str(err) and "\n" not in str(err) and err.file == str(path)
    return err


def test_scenario_files_that_are_not_regular_files_are_refused_without_reading(tmp_path):
    fifo = tmp_path / "fifo.toml"
    os.mkfifo(fifo)
    assert "not a regular file" in str(_refused(fifo))
    assert "not a regular file" in str(_refused("/dev/zero"))
    assert "not a regular file" in str(_refused(tmp_path))


@pytest.mark.parametrize(
    "content, fragment",
    [
        (b"\x89PNG\r\n\x1a\n\x00\x00\xff\xfe", "not UTF-8"),
        (HOP.encode("utf-16"), "not UTF-8"),
        (b"x = " + b"[" * 100_000, "nested too deeply"),
        (b"a = 1\na = 2\n", "not valid TOML"),
        (b" " * (MAX_SCENARIO_BYTES + 1), "larger than 8 MiB"),
    ],
    ids=["binary", "utf-16", "deep", "invalid", "huge"],
)
def test_undecodable_scenario_files_give_a_one_line_error(tmp_path, content, fragment):
    path = tmp_path / "bad.toml"
    path.write_bytes(content)
    assert fragment in str(_refused(path))


def test_nesting_within_toml_but_too_deep_for_the_core_names_the_file(tmp_path):
    path = scenario(tmp_path, HOP + "[settings]\nduration = " + "[" * 40 + "]" * 40 + "\n")
    err = _refused(path)
    assert "nested" in str(err)


def test_cli_errors_are_one_line_with_status_2(tmp_path, capsys):
    (tmp_path / "utf16.toml").write_bytes(HOP.encode("utf-16"))
    a_file = scenario(tmp_path, "", "plain")
    for args in (
        ["run", str(tmp_path / "utf16.toml")],
        ["run", "/dev/zero"],
        ["run", str(scenario(tmp_path, HOP)), "--out", str(a_file)],
        ["run", str(scenario(tmp_path, HOP)), "--out", "bad\0name"],
    ):
        assert main(args) == 2, args
        err = capsys.readouterr().err
        assert re.fullmatch(r"slung run: error: [^\n]+\n", err), err


# --------------------------------------------------------------------------- output files


@pytest.fixture
def no_figures(monkeypatch):
    """Empty one-inch figures (these tests are about the files, not their pictures)."""

    def draw(runs, **kwargs):
        return Figure(figsize=(1, 1))

    monkeypatch.setattr(slung.plots, "plot_states", draw)
    monkeypatch.setattr(slung.plots, "plot_inputs", draw)


def short_file(tmp_path: Path, name: str = "hop", extra: str = "") -> Path:
    return scenario(
        tmp_path,
        f'name = "{name}"\ncontrollers = ["robust"]\n[reference]\ntimes = [0.0]\n'
        "positions = [[0.0, 0.0, 1.0]]\n[settings]\nduration = 0.2\n" + extra,
        "short.toml",
    )


@pytest.mark.parametrize("name", ["../x", "/tmp/evil", "..", "a/b/c"])
def test_names_from_scenario_files_stay_inside_out(tmp_path, name, capsys, no_figures):
    inner = tmp_path / "d" / "inner"
    assert main(["run", str(short_file(tmp_path, name)), "--out", str(inner)]) == 0
    written = {p for p in tmp_path.rglob("*") if p.is_file() and p.suffix in (".png", ".json")}
    assert written and all(p.parent == inner for p in written), written
    assert not Path("/tmp/evil_metrics.json").exists()


def test_run_and_reproduce_refuse_a_users_directory_unless_forced(tmp_path, capsys, no_figures):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "thesis.tex").write_text("keep")
    path = short_file(tmp_path)
    t0 = time.perf_counter()
    assert main(["reproduce", "--out", str(mine)]) == 2  # refused before any run
    assert main(["run", str(path), "--out", str(mine)]) == 2
    assert time.perf_counter() - t0 < 10.0
    assert "--force" in capsys.readouterr().err
    assert [p.name for p in mine.iterdir()] == ["thesis.tex"]
    assert main(["run", str(path), "--out", str(mine), "--force"]) == 0
    assert (mine / "thesis.tex").read_text() == "keep" and (mine / "hop_metrics.json").is_file()


def test_a_planted_symlink_is_refused_before_any_run(tmp_path, capsys, no_figures):
    out = tmp_path / "out"
    path = short_file(tmp_path)
    assert main(["run", str(path), "--out", str(out)]) == 0
    victim = tmp_path / "victim"
    victim.write_text("precious")
    (out / "hop_metrics.json").unlink()
    os.symlink(victim, out / "hop_metrics.json")
    assert main(["run", str(path), "--out", str(out)]) == 2
    assert "symbolic link" in capsys.readouterr().err
    assert victim.read_text() == "precious"


def test_a_failed_write_leaves_the_previous_outputs_whole(
    tmp_path, monkeypatch, capsys, no_figures
):
    out = tmp_path / "out"
    path = short_file(tmp_path)
    assert main(["run", str(path), "--out", str(out)]) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}

    def disk_full(self, data):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(Path, "write_bytes", disk_full)
    assert main(["run", str(path), "--out", str(out), "--seed", "1"]) == 2
    assert "No space left on device" in capsys.readouterr().err
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before


def test_reproduce_into_a_directory_it_made_and_forced_into_a_users(tmp_path):
    from slung.report import reproduce

    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.md").write_text("keep")
    quick = dict(seeds=1, variants=False, figures=False, duration=0.5, progress=False)
    with pytest.raises(slung.output.OutputError, match="--force"):
        reproduce(mine, **quick)
    rep = reproduce(mine, force=True, stream=open(os.devnull, "w"), **quick)  # noqa: SIM115
    assert (mine / "notes.md").read_text() == "keep"
    assert {p.name for p in rep.files} == {"metrics.json", "extras.json", "report.md"}
    assert not list(mine.glob("*.tmp*"))


# --------------------------------------------------------------------------- exit statuses


@pytest.mark.parametrize(
    "extra, status",
    [
        ("", 0),
        ("max_body_rate = 0.1\n", 1),  # the paper's initial attitude turns faster: diverged
        ("[initial]\nswing = [1.2, 0.0]\nswing_rate = [3.0, 0.0]\n", 1),  # slack cable
    ],
    ids=["ok", "diverged", "slack"],
)
def test_slung_run_exit_status_says_whether_every_run_was_ok(tmp_path, extra, status, capsys):
    assert main(["run", str(short_file(tmp_path, extra=extra))]) == status


def test_the_exit_statuses_are_in_help(capsys):
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    text = capsys.readouterr().out
    for line in ("0    every run ended ok", "1    a run diverged", "2    bad input", "130"):
        assert line in text


# --------------------------------------------------------------------------- records


def test_slung_run_records_every_setting_it_used(tmp_path, capsys, no_figures):
    path = short_file(tmp_path, extra="[plant.payload]\nmass = 0.5\n")
    out = tmp_path / "out"
    assert main(["run", str(path), "--controller", "adaptive", "--out", str(out)]) == 0
    doc = json.loads((out / "hop_metrics.json").read_text())
    assert doc["slung_version"] == slung.__version__
    assert doc["scenario"]["controllers"] == ["adaptive"] and list(doc["runs"]) == ["adaptive"]
    assert doc["scenario"]["plant"]["payload"]["mass"] == 0.5
    as_json = json.loads(json.dumps(Controller.preset("adaptive").to_dict()))
    assert doc["controllers"]["adaptive"] == as_json
    assert doc["scenario"]["settings"] == Settings(duration=0.2).to_dict()


def test_reproduce_records_every_controller_and_scenario_it_ran():
    from slung.report import _settings_document, make_plan

    plan = make_plan(seeds=2, duration=1.0)
    doc = _settings_document(plan)
    assert set(doc["controllers"]) == {"robust", "adaptive", "paper", "paper_adaptive"}
    assert len(doc["variants"]) == 3
    assert set(doc["runs"]) == {*plan.scenarios, plan.scaled.name}
    assert doc["runs"]["constant_disturbance_scaled"]["amplitude"] == plan.amplitude
    assert doc["runs"]["step"]["plant"] == Plant().to_dict()


# --------------------------------------------------------------------------- shipped comments


def commented_defaults(path: Path) -> list[tuple[str, str, Any]]:
    """``(table, key, value)`` of every ``# key = value`` line of a scenario file, under
    the table (or commented table header) it follows; values that are not TOML (``[...]``)
    are left out."""
    table, out = "", []
    for line in path.read_text().splitlines():
        header = re.fullmatch(r"#?\s*\[([a-z_.]+)\]\s*(#.*)?", line.strip())
        if header:
            table = header.group(1)
            continue
        assignment = re.fullmatch(r"#\s*([a-z_]+)\s*=\s*(.+)", line.strip())
        if assignment:
            try:
                value = tomllib.loads(f"v = {assignment.group(2)}")["v"]
            except tomllib.TOMLDecodeError:
                continue
            out.append((table, assignment.group(1), value))
    return out


def test_shipped_toml_comments_state_the_defaults():
    scenario_defaults = {f.name: f.default for f in dataclasses.fields(Scenario)}
    checked = 0
    for name in shipped():
        for table, key, value in commented_defaults(scenario_file(name)):
            if table in ("disturbance", "wind"):
                continue  # examples of a generator's keys, not defaults
            if table == "":
                default = 0 if key == "seed" else scenario_defaults[key]
            else:
                kind = "@mssc" if table.startswith("controller") else ""
                default = FIELDS[f"{table}.{key}{kind}"]["default"]
            assert value == default, f"{name}.toml [{table}] {key} = {value!r}: {default!r}"
            checked += 1
    assert checked >= 12


def test_readme_prints_the_summary():
    readme = (Path(__file__).parents[1] / "README.md").read_text()
    assert "print(result.summary())" in readme
    assert not re.search(r"(?<!print\()result\.summary\(\)(?!\))", readme)
