# Copyright 2026 celestim authors
# SPDX-License-Identifier: MIT
"""The module in a long-running program: no memory growth over 1000 renders, the GIL released
during a render, and two Python threads rendering on one Renderer at once."""
import threading
import time

import celestim
from conftest import GEOMETRY, SCENE, TETRAHEDRON


def resident_kib():
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise AssertionError("no VmRSS in /proc/self/status")


def test_no_memory_growth_over_1000_renders(tmp_path):
    (tmp_path / "mesh.obj").write_text(TETRAHEDRON)
    scene = {**SCENE, "outputs": {"image_png": True, "labels": ["l1", "mask_lit", "depth_range"]}}
    body = {"shape": {"file": str(tmp_path / "mesh.obj")}, "material": {"model": "lambert", "albedo": 0.5}}
    renderer = celestim.Renderer(celestim.load_job(scene, GEOMETRY, [body]), threads=1)

    def render_and_touch_everything(n):
        for i in range(n):
            frame = renderer.render(i % 2)
            assert frame.image.shape == (48, 64)
            assert len(frame.labels) == 2 and frame.l1["sample"] == i % 2
            _ = frame.radiance.sum(), frame.stats

    render_and_touch_everything(100)  # pools and caches reach their working size
    before = resident_kib()
    render_and_touch_everything(1000)
    growth_kib = resident_kib() - before
    assert growth_kib < 10 * 1024, f"resident memory grew by {growth_kib} KiB over 1000 renders"


def slow_demo():
    job = celestim.demo_job()
    scene = job.scene
    scene["render"]["samples_per_pixel"] = 9  # a few hundred milliseconds
    return job.with_scene(scene)


def test_the_gil_is_released_while_rendering():
    renderer = celestim.Renderer(slow_demo(), threads=1)
    done = threading.Event()
    seconds = []

    def render():
        seconds.append(renderer.render(0).stats["seconds"])
        done.set()

    worker = threading.Thread(target=render)
    worker.start()
    # This thread keeps running Python while the render runs: with the GIL held by the render,
    # it would stall for the whole render.
    longest_gap, last = 0.0, time.perf_counter()
    while not done.is_set():
        now = time.perf_counter()
        longest_gap, last = max(longest_gap, now - last), now
        sum(range(200))
    worker.join()
    assert seconds[0] > 0.1
    assert longest_gap < 0.5 * seconds[0], (longest_gap, seconds[0])


def test_two_threads_rendering_at_once_both_progress():
    renderer = celestim.Renderer(slow_demo(), threads=1)
    spans = {0: [], 1: []}

    def work(who):
        for _ in range(3):
            start = time.perf_counter()
            renderer.render(0)
            spans[who].append((start, time.perf_counter()))

    threads = [threading.Thread(target=work, args=(w,)) for w in (0, 1)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    # Each thread finished a frame while the other was still rendering: they overlapped.
    assert spans[0][0][1] < spans[1][-1][1] and spans[1][0][1] < spans[0][-1][1]
    overlap = min(spans[0][-1][1], spans[1][-1][1]) - max(spans[0][0][0], spans[1][0][0])
    assert overlap > 0.5 * (spans[0][0][1] - spans[0][0][0])
    # The images of concurrent renders are those of a render alone.
    assert (renderer.render(0).radiance == celestim.Renderer(slow_demo(), threads=1).render(0).radiance).all()
