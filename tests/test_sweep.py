"""Sweeps: grids in the scenario files' namespace, run locally, on executors and on a dask
cluster, with the same frame everywhere; ``slung sweep``."""

from __future__ import annotations

import concurrent.futures
import dataclasses
import math

import numpy as np
import pytest

import slung
from slung import ParameterError
from slung.batch import Job
from slung.cli import main
from slung.evaluation import evaluate
from slung.scenarios import preset
from slung.sweeps import METRICS, parse_values, sweep, sweep_keys

pd = pytest.importorskip("pandas")

SHORT = {"settings.duration": [1.5]}


def test_start_stop_n_gives_n_points_from_start_to_stop_inclusive():
    values = parse_values("plant.payload.mass", "0.5:2.0:7")
    assert values == [0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0]
    assert parse_values("plant.payload.mass", "2:2:1") == [2.0]
    assert parse_values("plant.payload.length", "0.5,1,1.5") == [0.5, 1.0, 1.5]
    assert parse_values("controller.gamma", "0.8") == [0.8]
    # Integer fields take whole numbers; flags true/false; choices names.
    assert parse_values("settings.log_every", "1:10:4") == [1, 4, 7, 10]
    assert all(type(v) is int for v in parse_values("settings.log_every", "1:10:4"))
    assert parse_values("settings.stop_on_slack", "true,false") == [True, False]
    assert parse_values("controller.mass_model", "total,vehicle") == ["total", "vehicle"]
    for key, bad in (
        ("settings.log_every", "1:2:3"),  # 1.5 is not whole
        ("plant.payload.mass", "a,b"),
        ("plant.payload.mass", "0:1:0"),
        ("plant.payload.mass", "1,,2"),
        ("settings.stop_on_slack", "yes"),
        ("plant.vehicle.inertia", "1,2"),  # a vector field: from Python only
    ):
        with pytest.raises(ParameterError):
            parse_values(key, bad)


def test_the_grid_is_the_product_times_controllers_times_seeds_and_each_row_is_its_run():
    grid = {"plant.payload.mass": [0.5, 1.0], "controller.gamma": [0.7, 0.9], **SHORT}
    frame = sweep("constant_disturbance", grid, seeds=[3, 5], controllers=("robust", "adaptive"))
    assert len(frame) == 2 * 2 * 2 * 2
    assert list(frame.columns) == [*grid, "controller", "seed", "status", *METRICS]
    assert list(frame["seed"]) == [3, 5] * 8
    assert list(frame["controller"][:4]) == ["robust", "robust", "adaptive", "adaptive"]
    assert (frame["status"] == "ok").all()
    # Row 11: mass 1.0, gamma 0.7, adaptive, seed 5 -- measured again here from a run
    # built by hand (the plant's payload and the controller's gamma set directly).
    row = frame.iloc[11]
    assert (row["plant.payload.mass"], row["controller.gamma"]) == (1.0, 0.7)
    assert (row["controller"], row["seed"]) == ("adaptive", 5)
    base = preset("constant_disturbance")
    plant = dataclasses.replace(
        base.plant, payload=dataclasses.replace(base.plant.payload, mass=1.0)
    )
    scenario = base.with_(
        plant=plant,
        settings=dataclasses.replace(base.settings, duration=1.5),
        controller_overrides={"gamma": 0.7},
    )
    result, generated = scenario.run("adaptive", seed=5)
    record = evaluate(Job(scenario, "adaptive", seed=5), result, generated)
    assert row["min_tension_n"] == record.run.min_tension_n
    assert row["peak_swing_deg"] == record.extra.peak_swing_deg
    assert row["control_total_variation"] == record.run.control_total_variation
    # The values of the grid change the runs.
    assert frame["min_tension_n"].nunique() > 4


def test_local_and_a_thread_pool_give_the_same_frame_whatever_the_chunks():
    grid = {"plant.payload.length": [0.8, 1.2], **SHORT}
    local = sweep("constant_disturbance", grid, seeds=3)
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        pooled = sweep("constant_disturbance", grid, seeds=3, executor=pool, chunk_size=4)
    pd.testing.assert_frame_equal(local, pooled, check_exact=True)
    # Different seeds give different runs (the equality above is not trivial).
    assert local["peak_swing_deg"].nunique() == len(local)


def test_local_and_a_dask_cluster_of_two_processes_give_the_same_frame_to_the_bit():
    distributed = pytest.importorskip("distributed")
    grid = {"plant.payload.mass": [0.5, 1.0], "settings.max_body_rate": [100.0, 0.5], **SHORT}
    local = sweep("constant_disturbance", grid, seeds=2, controllers=("robust", "adaptive"))
    with (
        distributed.LocalCluster(
            n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        on_client = sweep(
            "constant_disturbance",
            grid,
            seeds=2,
            controllers=("robust", "adaptive"),
            executor=client,
            chunk_size=3,
            threads=1,
        )
        on_executor = sweep(
            "constant_disturbance",
            grid,
            seeds=2,
            controllers=("robust", "adaptive"),
            executor=client.get_executor(),
            chunk_size=5,
        )
        workers = client.run(lambda: __import__("os").getpid())
    assert len(workers) == 2
    for remote in (on_client, on_executor):
        pd.testing.assert_frame_equal(local, remote, check_exact=True)
        numeric = local[list(METRICS)].to_numpy()
        assert numeric.tobytes() == remote[list(METRICS)].to_numpy().tobytes()
    assert set(local["status"]) == {"ok", "diverged"}


def test_a_failed_run_is_a_row_with_its_status_and_the_others_are_kept():
    grid = {"settings.max_body_rate": [100.0, 0.5, 100.0], "settings.duration": [2.0]}
    frame = sweep("step", grid)
    assert list(frame["status"]) == ["ok", "diverged", "ok"]
    failed = frame.iloc[1]
    assert 0.0 < failed["end_time_s"] < 2.0
    assert frame.iloc[0]["end_time_s"] == 2.0
    pd.testing.assert_series_equal(frame.iloc[0], frame.iloc[2], check_names=False)


def test_unknown_paths_and_bad_values_are_refused_before_anything_runs():
    with pytest.raises(ParameterError) as info:
        sweep("step", {"plant.payload.mas": [1.0]})
    assert "plant.payload.mass" in str(info.value) and "did you mean" in str(info.value)
    with pytest.raises(ParameterError) as info:
        sweep("step", {"plant.payload.mass": [1.0, -2.0], **SHORT})
    message = str(info.value)
    assert "plant.payload.mass=-2.0" in message and "> 0 [kg]" in message
    with pytest.raises(ParameterError, match="a list of values"):
        sweep("step", {"plant.payload.mass": 1.0})
    with pytest.raises(ParameterError, match="at least one value"):
        sweep("step", {"plant.payload.mass": []})
    with pytest.raises(ParameterError, match="seeds"):
        sweep("step", SHORT, seeds=0)
    with pytest.raises(ParameterError, match="controllers"):
        sweep("step", SHORT, controllers=("fast",))
    with pytest.raises(ParameterError, match="executor"):
        sweep("step", SHORT, executor=object())
    # The disturbance keys a sweep can set are those of the scenario's kind.
    assert "disturbance.magnitude" in sweep_keys(preset("intermittent_disturbance"))
    assert "disturbance.magnitude" not in sweep_keys(preset("step"))
    assert "settings.channels" not in sweep_keys(preset("step"))


def test_scenario_level_keys_and_files_sweep_too(tmp_path):
    frame = sweep(
        "intermittent_disturbance",
        {"disturbance.magnitude": [0.0, 8.0], "amplitude": [1.0], **SHORT},
        seeds=1,
    )
    calm, strong = frame["tracking_rms_m"]
    assert calm != strong
    path = tmp_path / "hop.toml"
    path.write_text(
        "[reference]\ntimes = [0.0]\npositions = [[0.0, 0.0, 1.0]]\n[settings]\nduration = 1.0\n"
    )
    from_file = sweep(path, {"controller.k": [[2.0, 6.0, 50.0], [3.0, 6.0, 50.0]]})
    assert len(from_file) == 2 and from_file["controller.k"][1] == [3.0, 6.0, 50.0]


def test_every_shipped_scenario_round_trips_through_its_file_data():
    for name in slung.scenarios.shipped():
        scenario = preset(name)
        assert slung.scenarios.scenario_from_dict(scenario.file_data(), name) == scenario


def test_the_sweep_command_writes_the_frame_and_a_heat_map(tmp_path, capsys):
    out = tmp_path / "sw"
    status = main(
        [
            "sweep",
            "step",
            "--param",
            "plant.payload.mass=0.5:1.5:3",
            "--param",
            "plant.payload.length=0.5,1",
            "--param",
            "settings.duration=1",
            "--metric",
            "peak_swing_deg",
            "--out",
            str(out),
            "--quiet",
        ]
    )
    assert status == 0
    frame = pd.read_csv(out / "sweep.csv")
    assert len(frame) == 6 and (frame["status"] == "ok").all()
    assert list(frame["plant.payload.mass"]) == [0.5, 0.5, 1.0, 1.0, 1.5, 1.5]
    if slung._optional.have("pyarrow"):
        parquet = pd.read_parquet(out / "sweep.parquet")
        np.testing.assert_array_equal(parquet["peak_swing_deg"], frame["peak_swing_deg"])
    assert (out / "sweep_peak_swing_deg.png").stat().st_size > 10_000
    assert "6 runs (6 ok)" in capsys.readouterr().out
    # A diverged run makes the exit status 1; bad input 2.
    argv = ["sweep", "step", "--param", "settings.max_body_rate=0.5", "--quiet", "--force"]
    assert main([*argv, "--param", "settings.duration=2", "--out", str(out)]) == 1
    assert main(["sweep", "step", "--param", "plant.payload.mas=1", "--out", str(out)]) == 2
    assert main(["sweep", "step", "--param", "plant.payload.mass", "--out", str(out)]) == 2
    assert main([*argv, "--metric", "speed", "--out", str(out)]) == 2
    assert "did you mean" in capsys.readouterr().err


def test_nan_metrics_are_undefined_not_zero():
    frame = sweep("step", {"settings.duration": [1.0]})
    # One second is too short to settle: the settling time is undefined (NaN), not 0.
    assert math.isnan(frame["settling_s"][0])
    assert math.isnan(frame["slack_time_s"][0])
