#!/usr/bin/env python3
# Copyright 2026 celestim authors
# SPDX-License-Identifier: MIT
"""The Python module's overhead on the demo scene: `celestim.Renderer.render` plus the digital
image, against the C++ benchmark doing the same work (BM_RenderDemoJob of celestim_bench).

    PYTHONPATH=build/python python3 bench/python_bench.py build/bench/celestim_bench [FRAMES]

Prints a table of median milliseconds per frame (C++, Python, the ratio) for every core and for
one thread, and the resident memory after the frames.
"""
import json
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

import celestim


def cpp_median_ms(bench, threads, repetitions):
    with tempfile.TemporaryDirectory() as folder:
        out = pathlib.Path(folder) / "bench.json"
        subprocess.run(
            [bench, f"--benchmark_filter=BM_RenderDemoJob/threads:{threads}/",
             f"--benchmark_repetitions={repetitions}", "--benchmark_report_aggregates_only=true",
             f"--benchmark_out={out}", "--benchmark_out_format=json"],
            check=True, capture_output=True, text=True)
        results = json.loads(out.read_text())["benchmarks"]
    for run in results:
        if run.get("aggregate_name") == "median":
            return run["real_time"]  # milliseconds (the benchmark's unit)
    raise RuntimeError("no median in the benchmark's output")


def python_median_ms(renderer, frames):
    times = []
    for _ in range(frames):
        start = time.perf_counter()
        frame = renderer.render(0)
        image = frame.image  # developed, as the C++ benchmark does
        times.append(1e3 * (time.perf_counter() - start))
        assert image.shape == (1024, 1024)
    return statistics.median(times), statistics.median(
        sorted(times)[len(times) // 4: 3 * len(times) // 4])


def resident_mib():
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return float("nan")


def main():
    bench = sys.argv[1] if len(sys.argv) > 1 else "build/bench/celestim_bench"
    frames = int(sys.argv[2]) if len(sys.argv) > 2 else 30
    job = celestim.demo_job()
    print(f"demo scene 1024x1024, {frames} frames each; median ms per frame (render + image)")
    print(f"{'threads':>8} {'C++ ms':>9} {'Python ms':>10} {'Python/C++':>11}")
    for threads in (0, 1):
        renderer = celestim.Renderer(job, threads=threads)
        renderer.render(0).image  # warm-up: pools, first-touch pages
        cpp = cpp_median_ms(bench, threads, repetitions=max(3, frames // 10))
        py, _ = python_median_ms(renderer, frames if threads == 0 else max(5, frames // 3))
        label = "all" if threads == 0 else "1"
        print(f"{label:>8} {cpp:9.2f} {py:10.2f} {py / cpp:11.3f}")
    print(f"resident memory after the runs: {resident_mib():.0f} MiB")


if __name__ == "__main__":
    main()
