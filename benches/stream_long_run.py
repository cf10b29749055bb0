"""The streaming bar: one hour at 1 kHz, closed loop (robust FT-MSSC on the paper's step),
every channel at every step, streamed to HDF5.

Checks, each in a fresh child process so that nothing of this one is counted:
- the peak resident memory (VmHWM) of the run and its writing, against the child's
  resident memory once slung, numpy and h5py are imported (the interpreter's own share);
- that the file holds 3,600,001 samples per channel;
- that its first 10 s equal an in-memory run of 10 s bit for bit, channel by channel;
- the speed against an in-memory run of the same loop (every channel, 120 s, best of 3),
  as a ratio (the machine's load moves both).

The file is ~4 GB: the script checks the free space first and deletes the file at the
end (``--keep`` keeps it). Run: ``python benches/stream_long_run.py [--duration S]
[--dir DIR]``; it prints a table and one JSON line.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

RUN = """
import json, sys, time
import h5py, numpy, slung
from slung.scenarios import preset

def hwm_kb():
    return int([l for l in open("/proc/self/status") if l.startswith("VmHWM")][0].split()[1])

def rss_kb():
    return int([l for l in open("/proc/self/status") if l.startswith("VmRSS")][0].split()[1])

duration, path, chunk = float(sys.argv[1]), sys.argv[2], int(sys.argv[3])
scenario = preset("step")
kwargs = scenario.run_kwargs(
    scenario.controller("robust"),
    scenario.generate_disturbance(),
    slung.Settings(duration=duration),
)
before = rss_kb()
t0 = time.perf_counter()
result = slung.simulate(**kwargs, output=path, chunk_steps=chunk)
wall = time.perf_counter() - t0
rows = {name: len(result.arrays[name]) for name in result.arrays}
print(json.dumps({"status": str(result.status), "steps": result.steps, "wall_s": wall,
                  "rss_after_imports_mb": before / 1024, "peak_rss_mb": hwm_kb() / 1024,
                  "rows": rows}))
"""

BASELINE = """
import json, sys, time
import slung
from slung.scenarios import preset

duration = float(sys.argv[1])
scenario = preset("step")
kwargs = scenario.run_kwargs(
    scenario.controller("robust"),
    scenario.generate_disturbance(),
    slung.Settings(duration=duration),
)
best = 0.0
for _ in range(3):
    t0 = time.perf_counter()
    result = slung.simulate(**kwargs)
    best = max(best, result.steps / (time.perf_counter() - t0))
print(json.dumps({"steps_per_s": best}))
"""

COMPARE = """
import json, sys
import numpy, slung
from slung.scenarios import preset

path, seconds = sys.argv[1], float(sys.argv[2])
scenario = preset("step")
kwargs = scenario.run_kwargs(
    scenario.controller("robust"),
    scenario.generate_disturbance(),
    slung.Settings(duration=seconds),
)
memory = slung.simulate(**kwargs)
n = len(memory.t)
differing = []
with slung.load(path) as streamed:
    assert list(streamed.arrays) == list(memory.arrays)
    for name, values in memory.arrays.items():
        head = streamed.arrays[name][:n]
        if head.dtype != values.dtype or not numpy.array_equal(head, values):
            differing.append(name)
print(json.dumps({"compared_samples": n, "channels": len(memory.arrays),
                  "differing": differing}))
"""


def child(code: str, *args: str) -> dict[str, Any]:
    out = subprocess.run(
        [sys.executable, "-c", code, *args], capture_output=True, text=True, check=True
    ).stdout
    return json.loads(out.strip().splitlines()[-1])  # type: ignore[no-any-return]


def main(argv: list[str] | None = None) -> dict[str, Any]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=3600.0, help="simulated time [s]")
    parser.add_argument("--compare", type=float, default=10.0, help="seconds compared")
    parser.add_argument("--chunk", type=int, default=20_000, help="steps per write")
    parser.add_argument("--dir", default=None, help="where to write (default: a temp dir)")
    parser.add_argument("--keep", action="store_true", help="keep the file")
    parser.add_argument(
        "--baseline", type=float, default=120.0, help="seconds of the in-memory baseline run"
    )
    args = parser.parse_args(argv)

    folder = Path(args.dir or tempfile.mkdtemp(prefix="slung-stream-"))
    need = 1.2e3 * args.duration * 1000 * 1.1  # ~1.1 kB per sample, 10 % margin
    free = shutil.disk_usage(folder).free
    if free < need:
        raise SystemExit(f"{folder}: {free / 1e9:.1f} GB free, the file needs {need / 1e9:.1f} GB")
    path = folder / "long_run.h5"
    try:
        run = child(RUN, str(args.duration), str(path), str(args.chunk))
        size = path.stat().st_size
        same = child(COMPARE, str(path), str(min(args.compare, args.duration)))
        baseline = child(BASELINE, str(min(args.baseline, args.duration)))
    finally:
        if not args.keep:
            path.unlink(missing_ok=True)
            if args.dir is None:
                shutil.rmtree(folder, ignore_errors=True)
    samples = set(run["rows"].values())
    expected = round(args.duration * 1000) + 1
    figures = {
        "duration_s": args.duration,
        "steps": run["steps"],
        "status": run["status"],
        "wall_s": round(run["wall_s"], 1),
        "steps_per_s": round(run["steps"] / run["wall_s"]),
        "in_memory_steps_per_s": round(baseline["steps_per_s"]),
        "streamed_over_in_memory_speed": round(
            run["steps"] / run["wall_s"] / baseline["steps_per_s"], 3
        ),
        "file_gb": round(size / 1e9, 3),
        "write_mb_per_s": round(size / 1e6 / run["wall_s"], 1),
        "rss_after_imports_mb": round(run["rss_after_imports_mb"], 1),
        "peak_rss_mb": round(run["peak_rss_mb"], 1),
        "channels": len(run["rows"]),
        "samples_per_channel": sorted(samples),
        "expected_samples": expected,
        "first_s_compared": same["compared_samples"] - 1,
        "first_s_bit_identical": not same["differing"],
        "differing_channels": same["differing"],
    }
    print(f"{'what':<40}{'value':>20}")
    for key, value in figures.items():
        print(f"{key:<40}{value!s:>20}")
    print(
        f"bar: peak RSS < 300 MB: {figures['peak_rss_mb'] < 300}; "
        f"{expected:,} samples per channel: {samples == {expected}}; "
        f"first {same['compared_samples'] - 1} samples bit for bit: {not same['differing']}"
    )
    print(json.dumps(figures))
    return figures


if __name__ == "__main__":
    main()
