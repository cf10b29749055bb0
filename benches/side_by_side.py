"""Side-by-side speed of slung on this machine, in one process.

Measures, each against a baseline run in the same process:

* plant-only RK4 (open loop, hovering at trim, logging every 1000th step), and the same
  with every actuator moving (so the rotor wrench changes at every stage);
* the closed loop (robust FT-MSSC, control at every step) on the paper's step scenario;
* the same closed-loop run in the numpy baseline (``benches/numpy_baseline.py``), the
  code a user would otherwise write, and the ratio Rust / numpy;
* a batch of closed-loop runs on 1 thread and on every core: the scaling;
* the peak memory of a 1-hour simulated run at 1 kHz logging every 100th step (in a
  child process, so that its peak is its own);
* the gymnasium environment (``slung/Delivery-v0`` through ``gymnasium.make`` with its
  default wrappers): env steps of 10 ms (10 RK4 steps) per second, whole episodes with
  their resets, actuator-rate and FT-MSSC set-point actions, best of interleaved repeats,
  in wall-clock and in this process's CPU time (the machine may be shared).

Prints a table, then, as its last line, one JSON object with ``plant_steps_per_s``,
``closed_loop_steps_per_s``, ``numpy_steps_per_s``, ``numpy_ratio``, ``batch_scaling``,
``peak_mem_mb``, ``gym_env_steps_per_s`` and the machine, so that the figures can be tracked
over time.

Run: ``python benches/side_by_side.py`` (``--quick`` for a short smoke run).
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import platform
import resource
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Callable

import slung
from slung import _core
from slung.sim import run_config

HERE = Path(__file__).resolve().parent


def load_baseline() -> Any:
    spec = importlib.util.spec_from_file_location("numpy_baseline", HERE / "numpy_baseline.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["numpy_baseline"] = module
    spec.loader.exec_module(module)
    return module


def best_of(repeats: int, run: Callable[[], Any]) -> float:
    """The shortest of ``repeats`` wall-clock times [s]: the least disturbed one."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return min(times)


def step_config(duration: float, log_every: int) -> dict[str, Any]:
    return run_config(
        control=slung.Controller(),
        reference=slung.Waypoints.hold((3.0, 2.0, 1.0)),
        initial=slung.paper_initial(),
        settings=slung.Settings(duration=duration, log_every=log_every),
    )


def hover_config(duration: float) -> dict[str, Any]:
    return run_config(settings=slung.Settings(duration=duration, log_every=1000))


def moving_config(duration: float) -> dict[str, Any]:
    """Open loop with every actuator moving: tilt and rotor-speed rates that switch sign
    every 0.25 s (small, so the open-loop vehicle stays near hover for a few seconds).
    Unlike the hover run, the rotor wrench changes at every RK4 stage."""
    n = 4
    times, rows = [], []
    for k in range(int(duration / 0.25) + 1):
        sign = (1.0 if k % 2 == 0 else -1.0) * (0.5 if k == 0 else 1.0)
        row = [
            sign * (0.02 if j < 2 * n else 5.0) * (1.0 if j % 3 == 0 else -0.7)
            for j in range(3 * n)
        ]
        times.append(0.25 * k)
        rows.append(row)
    return run_config(
        control=slung.OpenLoop(slung.Schedule(times, rows)),
        settings=slung.Settings(duration=duration, log_every=1000),
    )


def peak_memory_of_long_run(hours: float) -> float:
    """Peak resident memory [MB] of a child process that runs ``hours`` of simulated time
    at 1 kHz (closed loop, logging every 100th step) and keeps the result."""
    # VmHWM, not ru_maxrss: on Linux a child's ru_maxrss starts from the parent's peak at
    # fork, which would charge this process's own memory to the run.
    code = (
        "import slung\n"
        f"r = slung.simulate(control=slung.Controller(), reference=slung.Waypoints.hold((3, 2, 1)),"
        f" settings=slung.Settings(duration={hours * 3600.0}, log_every=100))\n"
        "assert r.status == 'ok', r.status\n"
        "hwm = [l for l in open('/proc/self/status') if l.startswith('VmHWM')][0]\n"
        "print(hwm.split()[1])\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout
    return int(out.split()[-1]) / 1024.0  # VmHWM is in kB


def gym_env_steps(modes: tuple[str, ...], time_limit: float, repeats: int) -> dict[str, Any]:
    """Env steps per second of whole episodes (reset included) for each action mode,
    interleaved, best of ``repeats``: ``{mode: (wall, cpu)}``."""
    import gymnasium
    import numpy as np

    import slung.gym

    envs = {
        m: gymnasium.make(slung.gym.ENV_ID, action_mode=m, time_limit=time_limit) for m in modes
    }
    best = {m: (0.0, 0.0) for m in modes}
    for _ in range(repeats):
        for mode, env in envs.items():
            action = np.zeros(env.action_space.shape, np.float32)
            wall, cpu = time.perf_counter(), time.process_time()
            env.reset(seed=1)
            steps, done = 0, False
            while not done:
                _, _, terminated, truncated, _ = env.step(action)
                steps += 1
                done = terminated or truncated
            wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
            best[mode] = (max(best[mode][0], steps / wall), max(best[mode][1], steps / cpu))
    return best


def main(argv: list[str] | None = None) -> dict[str, Any]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="short runs (a smoke test)")
    args = parser.parse_args(argv)
    quick = args.quick
    repeats = 2 if quick else 5
    threads = os.cpu_count() or 1

    plant_seconds = 5.0 if quick else 100.0
    plant_cfg = hover_config(plant_seconds)
    plant_steps = round(plant_seconds / 1e-3)
    t_plant = best_of(repeats, lambda: _core.simulate(plant_cfg))
    moving_seconds = 5.0
    moving_cfg = moving_config(moving_seconds)
    moving_steps = round(moving_seconds / 1e-3)
    t_moving = best_of(repeats, lambda: _core.simulate(moving_cfg))

    loop_cfg = step_config(20.0, 100)
    loop_steps = 20_000
    t_loop = best_of(repeats, lambda: _core.simulate(loop_cfg))

    # The same run in both implementations: numpy is slow, so a short one, and Rust
    # repeats it to get a measurable time.
    numpy_seconds = 0.2 if quick else 2.0
    short_cfg = step_config(numpy_seconds, 1)
    short_steps = round(numpy_seconds / 1e-3)
    baseline = load_baseline()
    t_numpy = best_of(1 if quick else 2, lambda: baseline.simulate_baseline(short_cfg))
    inner = 10 if quick else 50
    t_rust_short = best_of(repeats, lambda: [_core.simulate(short_cfg) for _ in range(inner)])
    t_rust_short /= inner

    batch_runs = 4 * threads if quick else 16 * threads
    batch_cfgs = [step_config(20.0, 100) for _ in range(batch_runs)]
    t_batch_1 = best_of(1 if quick else 2, lambda: _core.simulate_batch(batch_cfgs, 1))
    t_batch_n = best_of(1 if quick else 2, lambda: _core.simulate_batch(batch_cfgs, threads))

    peak_mb = peak_memory_of_long_run(0.05 if quick else 1.0)

    gym = gym_env_steps(("rates", "setpoint"), 1.0 if quick else 10.0, repeats)

    figures = {
        "plant_steps_per_s": plant_steps / t_plant,
        "plant_moving_steps_per_s": moving_steps / t_moving,
        "closed_loop_steps_per_s": loop_steps / t_loop,
        "numpy_steps_per_s": short_steps / t_numpy,
        "numpy_ratio": t_numpy / t_rust_short,
        "batch_threads": threads,
        "batch_scaling": t_batch_1 / t_batch_n,
        "batch_runs_per_s": batch_runs / t_batch_n,
        "peak_mem_mb": peak_mb,
        "peak_mem_run_hours": 0.05 if quick else 1.0,
        "gym_env_steps_per_s": gym["rates"][0],
        "gym_env_steps_per_s_cpu": gym["rates"][1],
        "gym_setpoint_env_steps_per_s": gym["setpoint"][0],
        "gym_setpoint_env_steps_per_s_cpu": gym["setpoint"][1],
        "quick": quick,
        "slung_version": slung.__version__,
        "machine": f"{platform.machine()} {platform.processor() or ''}".strip(),
        "cpus": threads,
        "python": platform.python_version(),
        "self_max_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
    }
    rows = [
        ("plant-only RK4, 1 thread (hover)", f"{figures['plant_steps_per_s']:,.0f} steps/s"),
        (
            "plant-only RK4, 1 thread (actuators moving)",
            f"{figures['plant_moving_steps_per_s']:,.0f} steps/s",
        ),
        ("closed loop, control every step", f"{figures['closed_loop_steps_per_s']:,.0f} steps/s"),
        ("numpy baseline, same closed loop", f"{figures['numpy_steps_per_s']:,.0f} steps/s"),
        ("Rust / numpy on the same run", f"{figures['numpy_ratio']:,.0f} x"),
        (
            f"batch of {batch_runs}: {threads} threads / 1 thread",
            f"{figures['batch_scaling']:.2f} x ({figures['batch_runs_per_s']:.1f} runs/s)",
        ),
        (
            f"peak memory, {figures['peak_mem_run_hours']} h at 1 kHz, log every 100th",
            f"{peak_mb:.1f} MB",
        ),
        *(
            (
                f"gym env steps (10 ms), {label} actions, 1 thread",
                f"{gym[mode][0]:,.0f}/s wall, {gym[mode][1]:,.0f}/s CPU (bar: >= 10,000)",
            )
            for mode, label in (("rates", "actuator-rate"), ("setpoint", "FT-MSSC set-point"))
        ),
    ]
    width = max(len(name) for name, _ in rows)
    for name, value in rows:
        print(f"{name:<{width}}  {value}")
    print(json.dumps(figures))
    return figures


if __name__ == "__main__":
    main()
