"""Scenarios (docs/spec.md §6), disturbance generators, scenario files, the metrics.json shape."""

from __future__ import annotations

import io
import math
from pathlib import Path

import numpy as np
import pytest

import slung
from slung import ParameterError, Settings
from slung.batch import Job, run_many
from slung.disturbances import DisturbanceSpec, constant, pulses, table
from slung.evaluation import evaluate, json_clean
from slung.metrics import STEP_INFO_KEYS
from slung.report import reproduce
from slung.scenarios import (
    PAPER,
    MetricsSpec,
    load_scenario,
    preset,
    scenario_file,
    scenario_from_dict,
    shipped,
)

M = 5.0  # vehicle mass [kg]


# --------------------------------------------------------------------------- presets


def test_presets_match_spec():
    step = preset("step")
    assert step.reference.positions == ((3.0, 2.0, 1.0),)
    assert step.initial.euler == (0.3, 0.4, 0.5)
    assert step.initial.position == (0.0, 0.0, 0.0)
    assert step.settings.duration == 20.0
    assert not step.random and step.seed is None

    sq = preset("square")
    assert sq.reference.times == (0.0, 4.0, 8.0, 12.0, 16.0)
    # The paper's fourth point (1,0,0) is a typo for a square: (0,1,0).
    assert sq.reference.positions == (
        (0.0, 0.0, 0.0),
        (1.0, 0.0, 0.0),
        (1.0, 1.0, 0.0),
        (0.0, 1.0, 0.0),
        (0.0, 0.0, 0.0),
    )
    assert [(g.start, g.end) for g in sq.legs] == [(0, 4), (4, 8), (8, 12), (12, 16), (16, 20)]
    assert sq.legs[3].origin == (1.0, 1.0, 0.0) and sq.legs[3].target == (0.0, 1.0, 0.0)

    c = preset("constant_disturbance")
    assert c.random and c.seed == 0 and c.disturbance.kind == "constant"
    assert c.disturbance.scale == (0.1, 0.05, 0.025)
    p = preset("intermittent_disturbance")
    assert p.random and p.disturbance.kind == "pulses"
    assert (p.disturbance.rate, p.disturbance.duration, p.disturbance.magnitude) == (
        0.5,
        (0.05, 0.3),
        5.0,
    )
    assert preset("step") is not preset("step")  # fresh objects
    with pytest.raises(ParameterError, match="intermittent_disturbance"):
        preset("nope")


@pytest.mark.parametrize("name", PAPER)
def test_presets_share_the_paper_setup(name):
    """Common to the four (docs/spec.md §6): the specification's plant, the paper's initial
    state, 20 s at 1 ms with control at 1 kHz logged every step, the default bands, both
    controllers without overrides, the paper's amplitude."""
    sc = preset(name)
    assert sc.name == name
    assert sc.description.startswith(f"Paper Simulation {PAPER.index(name) + 1}:")
    assert sc.plant == slung.Plant()
    assert sc.initial == slung.Initial(euler=(0.3, 0.4, 0.5))
    assert sc.settings == Settings(duration=20.0)
    assert (sc.settings.dt, sc.settings.control_period, sc.settings.log_every) == (0.001, 0.001, 1)
    assert sc.metrics == MetricsSpec()
    assert sc.controllers == ("robust", "adaptive")
    assert sc.controller_overrides == {} and sc.adaptive_overrides == {}
    assert sc.amplitude == 1.0
    assert sc.seed == (0 if sc.random else None)
    assert sc.reference.attitudes == ((0.0, 0.0, 0.0),) * len(sc.reference.times)


@pytest.fixture(scope="module")
def preset_runs():
    """Every preset with both controllers, full 20 s (8 runs)."""
    jobs = [Job(preset(n), c, label=f"{n}/{c}") for n in PAPER for c in ("robust", "adaptive")]
    pairs = run_many(jobs)
    return {j.label: (j, r, g) for j, (r, g) in zip(jobs, pairs)}


@pytest.mark.parametrize("name", PAPER)
@pytest.mark.parametrize("controller", ["robust", "adaptive"])
def test_presets_run_to_completion(preset_runs, name, controller):
    job, result, generated = preset_runs[f"{name}/{controller}"]
    assert result.status == "ok", result.summary()
    assert result.t[-1] == pytest.approx(20.0)
    # The vehicle ends near its last target (the adaptive law leaves a residual oscillation).
    target = np.array(job.scenario.legs[-1].target)
    assert np.linalg.norm(result.position[-1] - target) < 0.1
    rec = evaluate(job, result, generated)
    assert rec.run.status == "ok"
    assert rec.run.min_tension_n > 0


def test_paper_controller_preset_is_reported_as_failing():
    """The paper's Table 1 settings (gamma = 1.5) may diverge or go slack or leave the
    target; whichever happens is reported with its time."""
    sc = preset("step")
    job = Job(sc, "paper", label="paper")
    result, generated = sc.run("paper")
    rec = evaluate(job, result, generated)
    ex = rec.extra
    assert rec.run.status in ("ok", "diverged", "slack_cable")
    if result.status == "diverged":
        assert ex.failure["time"] > 0
    if result.status == "slack_cable":
        assert ex.slack_time_s is not None
    failed = result.status != "ok" or ex.lost_time_s is not None
    assert failed, "the paper preset was expected not to track the step"
    if ex.lost_time_s is not None:
        assert 0 < ex.lost_time_s < 20


# --------------------------------------------------------------------------- disturbances


def test_constant_disturbance_draws_and_bounds():
    g = constant(7, mass=M)
    u = np.array(g.draws["u"])
    assert u.shape == (3,) and np.all((0 <= u) & (u < 1))
    np.testing.assert_allclose(g.draws["accel_m_s2"], np.array([0.1, 0.05, 0.025]) * u)
    np.testing.assert_allclose(g.schedule.at(3.0), M * np.array([0.1, 0.05, 0.025]) * u)
    assert np.all(g.schedule.at(-1.0) == 0)
    # Same draws as numpy's generator with that seed, in the documented order.
    np.testing.assert_array_equal(u, np.random.default_rng(7).random(3))
    # Amplitude scales the force, not the draws.
    g10 = constant(7, mass=M, amplitude=10.0)
    assert g10.draws["u"] == g.draws["u"]
    np.testing.assert_allclose(g10.draws["force_n"], 10 * np.array(g.draws["force_n"]))


def test_pulses_draws_bounds_and_overlap():
    g = pulses(3, mass=M, end=200.0)
    ps = g.draws["pulses"]
    assert len(ps) > 50  # rate 0.5/s over 200 s: ~100 pulses
    for p in ps:
        assert 0 <= p["start_s"] < 200
        assert 0.05 <= p["duration_s"] <= 0.3
        assert all(-5 <= a <= 5 for a in p["accel_m_s2"])
        np.testing.assert_allclose(p["accel_m_s2"], 5 * (2 * np.array(p["u"]) - 1))
        np.testing.assert_allclose(p["force_n"], M * np.array(p["accel_m_s2"]))
    starts = [p["start_s"] for p in ps]
    assert starts == sorted(starts)
    np.testing.assert_allclose(np.diff([0.0, *starts]), [p["gap_s"] for p in ps])
    # The schedule is the sum of the pulses at every time (overlaps add).
    for t in np.linspace(0, 200, 4001):
        expected = sum(
            (
                np.array(p["force_n"])
                for p in ps
                if p["start_s"] <= t < p["start_s"] + p["duration_s"]
            ),
            np.zeros(3),
        )
        np.testing.assert_allclose(g.schedule.at(t), expected, atol=1e-9)
    # Poisson count: mean over seeds close to rate * T.
    counts = [len(pulses(s, mass=M, end=20.0).draws["pulses"]) for s in range(200)]
    assert np.mean(counts) == pytest.approx(10.0, rel=0.1)


def test_overlapping_pulses_add():
    s = slung.Schedule.pulses([1.0, 1.5], [1.0, 1.0], [[1, 0, 0], [0, 2, 0]])
    np.testing.assert_allclose(s.at(1.2), [1, 0, 0])
    np.testing.assert_allclose(s.at(1.7), [1, 2, 0])
    np.testing.assert_allclose(s.at(2.2), [0, 2, 0])
    np.testing.assert_allclose(s.at(2.6), [0, 0, 0])


def test_table_disturbance():
    g = table([1.0, 2.0], [[1.0, 0.0, 0.0], [0.0, 0.0, 0.0]], mass=M)
    np.testing.assert_allclose(g.schedule.at(1.5), [M, 0, 0])
    np.testing.assert_allclose(g.schedule.at(2.5), [0, 0, 0])
    g = table([1.0], [[1.0, 2.0, 3.0]], mass=M, quantity="force", amplitude=2.0)
    np.testing.assert_allclose(g.schedule.at(5.0), [2, 4, 6])
    with pytest.raises(ParameterError, match="times"):
        table([2.0, 1.0], [[0, 0, 0], [0, 0, 0]], mass=M)
    with pytest.raises(ParameterError, match="values"):
        table([1.0], [[0, 0]], mass=M)


@pytest.mark.parametrize("kind", ["constant", "pulses"])
def test_same_seed_same_schedule(kind):
    spec = DisturbanceSpec(kind=kind)
    a = spec.generate(11, mass=M, horizon=20.0)
    b = spec.generate(11, mass=M, horizon=20.0)
    c = spec.generate(12, mass=M, horizon=20.0)
    assert a.schedule == b.schedule and a.draws == b.draws
    assert a.schedule != c.schedule
    with pytest.raises(ParameterError, match="seed"):
        spec.generate(None, mass=M, horizon=20.0)
    with pytest.raises(ParameterError, match="seed"):
        spec.generate(-1, mass=M, horizon=20.0)


def test_same_seed_identical_numbers():
    """Two runs with one seed give bit-identical trajectories and metrics, also when run in
    parallel; another seed gives another run."""
    sc = preset("intermittent_disturbance").with_(settings=Settings(duration=6.0))
    jobs = [Job(sc, "robust", seed=5), Job(sc, "robust", seed=5), Job(sc, "robust", seed=6)]
    seq = run_many(jobs, workers=1)
    par = run_many(jobs, workers=2)
    (r1, g1), (r2, g2), (r3, _g3) = seq
    for name in ("position", "swing", "u", "tension"):
        np.testing.assert_array_equal(r1.arrays[name], r2.arrays[name])
        np.testing.assert_array_equal(r1.arrays[name], par[0][0].arrays[name])
    assert g1.draws == g2.draws
    # NaN (undefined figures) become None, so that == compares like with like.
    first, second = evaluate(jobs[0], r1, g1), evaluate(jobs[1], r2, g2)
    assert json_clean(first.to_dict()) == json_clean(second.to_dict())
    assert not np.array_equal(r1.position, r3.position)


def test_evaluate_square_legs():
    sc = preset("square")
    result, generated = sc.run("robust")
    rec = evaluate(Job(sc, "robust"), result, generated)
    legs = rec.extra.legs
    assert len(legs) == 5
    # x moves in the leg 4-8 s: the run's x figures are that leg's, timed from its start.
    assert rec.run.position["x"] == legs[1].position["x"]
    assert rec.run.position["y"] == legs[2].position["y"]
    assert rec.run.position["x"]["band_mode"] == "relative"
    assert rec.run.position["z"]["band_mode"] == "absolute"  # z never moves
    assert 0 < rec.run.position["x"]["RiseTime"] < 4


# --------------------------------------------------------------------------- scenario files


def test_shipped_scenarios_are_the_folder():
    """Every file in slung/scenario_files/ is a shipped scenario named after it, the
    paper's four first; preset() reads the file."""
    folder = Path(slung.scenarios.__file__).with_name("scenario_files")
    assert slung.scenarios.scenario_dir() == folder
    names = shipped()
    assert names[:4] == PAPER
    assert set(names) == {p.stem for p in folder.glob("*.toml")}
    for name in names:
        path = scenario_file(name)
        assert path == folder / f"{name}.toml" and path.is_file()
        assert load_scenario(path) == preset(name)
        assert preset(name).name == name
    with pytest.raises(ParameterError, match="step, square"):
        scenario_file("nope")


def _write(tmp_path: Path, text: str, name: str = "bad.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


BASE = """
name = "mine"
[reference]
times = [0.0]
positions = [[1.0, 0.0, 0.0]]
"""


def _error(tmp_path: Path, text: str) -> ParameterError:
    path = _write(tmp_path, text)
    with pytest.raises(ParameterError) as info:
        load_scenario(path)
    assert str(path) in str(info.value), info.value
    return info.value


def test_minimal_file_takes_defaults(tmp_path):
    sc = load_scenario(_write(tmp_path, BASE, "mine.toml"))
    assert sc.name == "mine" and sc.initial.euler == (0.3, 0.4, 0.5)
    assert sc.settings.duration == 20.0 and sc.controllers == ("robust", "adaptive")
    assert sc.reference.attitudes == ((0.0, 0.0, 0.0),)


def test_file_error_unknown_key(tmp_path):
    err = _error(tmp_path, BASE + "\n[settings]\ndurration = 5.0\n")
    msg = str(err)
    assert "durration" in msg and "[settings]" in msg
    assert "duration" in msg and "dt" in msg  # the allowed keys
    assert err.parameter == "settings.durration"

    err = _error(tmp_path, 'colour = "red"\n' + BASE)
    assert "colour" in str(err) and "controllers" in str(err)

    err = _error(tmp_path, BASE + "\n[weather]\nspeed = 3\n")
    assert "weather" in str(err) and "disturbance" in str(err) and "wind" in str(err)


def test_file_error_wrong_type(tmp_path):
    err = _error(tmp_path, BASE + '\n[settings]\nduration = "long"\n')
    assert "settings.duration" in str(err) and "number > 0" in str(err)
    err = _error(tmp_path, BASE + "\n[initial]\nposition = [0.0, 0.0]\n")
    assert "initial.position" in str(err) and "3 numbers" in str(err)
    err = _error(tmp_path, "seed = 1.5\n" + BASE)
    assert "seed" in str(err) and "integer" in str(err)
    err = _error(tmp_path, BASE + "\n[settings]\nlog_every = true\n")
    assert "log_every" in str(err)


def test_file_error_out_of_range(tmp_path):
    err = _error(tmp_path, BASE + "\n[settings]\nduration = -1.0\n")
    assert "settings.duration" in str(err) and "> 0" in str(err)
    err = _error(tmp_path, BASE + '\n[disturbance]\nkind = "pulses"\nduration = [0.3, 0.1]\n')
    assert "disturbance.duration" in str(err) and "lo <= hi" in str(err)
    err = _error(tmp_path, BASE + "\n[plant.payload]\nmass = 0\n")
    assert "plant.payload.mass" in str(err) and "> 0" in str(err)
    err = _error(tmp_path, BASE + "\n[settings]\ncontrol_period = 0.0015\n")
    assert "control_period" in str(err) and "multiple" in str(err)
    err = _error(tmp_path, "amplitude = -2.0\n" + BASE)
    assert "amplitude" in str(err) and ">= 0" in str(err)


def test_file_error_allowed_values(tmp_path):
    err = _error(tmp_path, BASE + '\n[disturbance]\nkind = "wind"\n')
    for kind in ("none", "constant", "pulses", "table"):
        assert kind in str(err)
    err = _error(tmp_path, 'controllers = ["fuzzy"]\n' + BASE)
    assert "robust" in str(err) and "adaptive" in str(err) and "paper" in str(err)
    err = _error(tmp_path, BASE + '\n[disturbance]\nkind = "constant"\nrate = 1.0\n')
    assert "disturbance.rate" in str(err) and "scale" in str(err)  # keys of kind constant
    err = _error(tmp_path, BASE + '\n[controller.adaptive]\ntarget = "everything"\n')
    assert "finite_time_gain" in str(err) and "switching_gain" in str(err)


def test_file_error_structure(tmp_path):
    err = _error(tmp_path, 'name = "x"\n')
    assert "reference" in str(err)
    err = _error(tmp_path, BASE.replace("times = [0.0]", "times = [0.0, 1.0]"))
    assert "reference.positions" in str(err) and "2 rows" in str(err)
    err = _error(tmp_path, "this is = not toml [")
    assert "TOML" in str(err)
    with pytest.raises(ParameterError, match="missing.toml"):
        load_scenario(tmp_path / "missing.toml")


def test_file_overrides(tmp_path):
    text = (
        BASE
        + """
[controller]
swing_gain = 0.0
[controller.adaptive]
leakage = 0.1
[plant.payload]
mass = 0.5
[disturbance]
kind = "table"
times = [1.0, 1.2]
values = [[2.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
"""
    )
    sc = load_scenario(_write(tmp_path, text, "ok.toml"))
    assert sc.controller("robust").swing_gain == 0.0
    assert sc.controller("adaptive").adaptive.leakage == 0.1
    assert sc.plant.payload.mass == 0.5
    g = sc.generate_disturbance()
    np.testing.assert_allclose(g.schedule.at(1.1), [2 * sc.plant.vehicle.mass, 0, 0])


def test_scenario_from_dict_names_source():
    with pytest.raises(ParameterError, match="<mine>"):
        scenario_from_dict({"reference": {"times": "x"}}, "<mine>")


# --------------------------------------------------------------------------- metrics.json shape

RUN_KEYS = {
    "status",
    "seed",
    "position",
    "swing_deg",
    "min_tension_n",
    "saturation_fraction",
    "control_total_variation",
}


def _is_num(v) -> bool:
    return v is None or (
        isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
    )


def _check_stepinfo(info, where, problems, numeric_only=False):
    keys = set(STEP_INFO_KEYS) | (set() if numeric_only else {"band_mode"})
    if not isinstance(info, dict) or set(info) != keys:
        problems.append(f"{where}: keys {sorted(info) if isinstance(info, dict) else info}")
        return
    for k in STEP_INFO_KEYS:
        if not _is_num(info[k]):
            problems.append(f"{where}.{k} = {info[k]!r} is not a number or null")
    if not numeric_only and info["band_mode"] not in ("relative", "absolute"):
        problems.append(f"{where}.band_mode = {info['band_mode']!r}")


def _check_figures(run, where, problems, numeric_only=False):
    """The parts of RUN that are figures (shared by RUN and seeds.mean / seeds.std)."""
    if set(run.get("position", {})) != {"x", "y", "z"}:
        problems.append(f"{where}.position: keys {sorted(run.get('position', {}))}")
    for a, info in run.get("position", {}).items():
        _check_stepinfo(info, f"{where}.position.{a}", problems, numeric_only)
    sw = run.get("swing_deg")
    if not isinstance(sw, dict) or set(sw) != {"max", "mean", "rms", "residual"}:
        problems.append(f"{where}.swing_deg: {sw!r}")
    else:
        for k, v in sw.items():
            if not (isinstance(v, list) and len(v) == 2 and all(_is_num(x) for x in v)):
                problems.append(f"{where}.swing_deg.{k} = {v!r}: expected [θx, θy]")
    for k in ("min_tension_n", "saturation_fraction", "control_total_variation"):
        if not _is_num(run.get(k, "missing")):
            problems.append(f"{where}.{k} = {run.get(k, 'missing')!r}")


def validate_metrics(doc) -> list[str]:
    """Problems with ``doc`` against the shape in docs/reproduce.md (empty: valid)."""
    problems: list[str] = []
    if set(doc) != {"slung_version", "settings", "scenarios"}:
        return [f"top-level keys {sorted(doc)}"]
    if not isinstance(doc["slung_version"], str):
        problems.append("slung_version is not a string")
    if not isinstance(doc["settings"], dict):
        problems.append("settings is not an object")
    if set(doc["scenarios"]) != set(PAPER):
        problems.append(f"scenarios: {sorted(doc['scenarios'])}")
    for name, runs in doc["scenarios"].items():
        random = name in ("constant_disturbance", "intermittent_disturbance")
        if set(runs) != {"robust", "adaptive"}:
            problems.append(f"{name}: controllers {sorted(runs)}")
            continue
        for c, run in runs.items():
            where = f"{name}.{c}"
            expected = RUN_KEYS | ({"seeds"} if random else set())
            if set(run) != expected:
                problems.append(f"{where}: keys {sorted(run)}, expected {sorted(expected)}")
                continue
            if run["status"] not in ("ok", "diverged", "slack_cable"):
                problems.append(f"{where}.status = {run['status']!r}")
            if random:
                if not (isinstance(run["seed"], int) and not isinstance(run["seed"], bool)):
                    problems.append(f"{where}.seed = {run['seed']!r}: expected an integer")
            elif run["seed"] is not None:
                problems.append(f"{where}.seed = {run['seed']!r}: expected null")
            _check_figures(run, where, problems)
            sf = run["saturation_fraction"]
            if sf is not None and not 0 <= sf <= 1:
                problems.append(f"{where}.saturation_fraction = {sf}")
            if random:
                s = run["seeds"]
                if not isinstance(s, dict) or set(s) != {"n", "mean", "std"}:
                    problems.append(f"{where}.seeds: {s!r}")
                    continue
                if not (isinstance(s["n"], int) and s["n"] >= 1):
                    problems.append(f"{where}.seeds.n = {s['n']!r}")
                for k in ("mean", "std"):
                    _check_figures(s[k], f"{where}.seeds.{k}", problems, numeric_only=True)
                    extra = set(s[k]) - {
                        "position",
                        "swing_deg",
                        "min_tension_n",
                        "saturation_fraction",
                        "control_total_variation",
                    }
                    if extra:
                        problems.append(f"{where}.seeds.{k}: unexpected keys {sorted(extra)}")
    return problems


def _small_reproduction(**options):
    """A short reproduction: 2 seeds, 6 s runs, no variants and no figures."""
    return reproduce(
        None,
        seeds=2,
        variants=False,
        figures=False,
        duration=6.0,
        progress=False,
        stream=io.StringIO(),
        **options,
    )


@pytest.fixture(scope="module")
def small_reproduction():
    return _small_reproduction()


def test_metrics_json_shape(small_reproduction):
    doc = small_reproduction.metrics
    assert validate_metrics(doc) == []
    assert doc["scenarios"]["intermittent_disturbance"]["robust"]["seeds"]["n"] == 2
    assert doc["scenarios"]["intermittent_disturbance"]["robust"]["seed"] == 0
    assert doc["settings"]["seed_list"] == [1, 2]


def test_validator_catches_problems(small_reproduction):
    import copy

    doc = copy.deepcopy(small_reproduction.metrics)
    del doc["scenarios"]["step"]["robust"]["swing_deg"]
    doc["scenarios"]["square"]["adaptive"]["status"] = "fine"
    doc["scenarios"]["constant_disturbance"]["robust"]["seeds"]["n"] = 0
    problems = validate_metrics(doc)
    assert any("step.robust" in p for p in problems)
    assert any("square.adaptive.status" in p for p in problems)
    assert any("seeds.n" in p for p in problems)


def test_reproduce_is_deterministic(small_reproduction):
    again = _small_reproduction(workers=1)
    assert again.metrics == small_reproduction.metrics
    assert again.extras["draws"] == small_reproduction.extras["draws"]
