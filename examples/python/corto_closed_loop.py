#!/usr/bin/env python3
# Copyright 2026 celestim authors
# SPDX-License-Identifier: MIT
"""CORTO's closed loop (tutorials/advanced_CIL_ClosedLoop_remote_Client.py) with celestim.

CORTO's client sends each pose over UDP and reads a PNG back over TCP from Blender. Here the
server is `celestim hil serve` (a subprocess on 127.0.0.1, render-only bench with CORTO's noise
dict), and the client is celestim.HilClient: each request carries a pose, each reply the image,
its L1 labels and timings. The loop is a small GNC: the camera approaches Eros along a straight
line and, after every image, turns its boresight to the centroid of the bright pixels.
(`hil serve --corto` speaks CORTO's own UDP/TCP protocol instead, for CORTO's client unchanged.)

    PYTHONPATH=build/python /usr/bin/python3 examples/python/corto_closed_loop.py --size 256
"""

import math
import os
import signal
import subprocess
import sys
import time

import numpy as np

import celestim
import corto_common as cc

FOV_DEG = 10.0
CORTO_TO_CELESTIM_CAMERA = [0.0, 1.0, 0.0, 0.0]  # half turn about X: Blender → OpenCV axes


def start_server(exe, bench_file, out):
    """Starts `celestim hil serve` on a free loopback port; returns (process, port)."""
    port_file = out / "port.txt"
    port_file.unlink(missing_ok=True)
    with open(out / "server.log", "w") as log:  # the child keeps its own copy of the file
        process = subprocess.Popen([exe, "hil", "serve", "--bench", str(bench_file),
                                    "--listen", "127.0.0.1:0", "--port-file", str(port_file)],
                                   stdout=log, stderr=subprocess.STDOUT)
    deadline = time.monotonic() + 120  # loading the mesh and building the BVH come first
    while time.monotonic() < deadline and process.poll() is None:
        if port_file.is_file() and port_file.read_text().strip():
            return process, int(port_file.read_text().split()[0])
        time.sleep(0.1)
    process.kill()
    process.wait()
    raise RuntimeError(f"hil serve did not start; see {out / 'server.log'}:\n"
                       + (out / "server.log").read_text()[-2000:])


def turn_towards(q_camera, pixel, f_px, c_px):
    """The camera attitude whose +Z boresight passes through `pixel` of the last image."""
    d = np.array([(pixel[0] - c_px) / f_px, (pixel[1] - c_px) / f_px, 1.0])
    d /= np.linalg.norm(d)
    axis = np.array([-d[1], d[0], 0.0])  # z × d, in the camera frame
    if np.linalg.norm(axis) < 1e-15:
        return q_camera
    turn = cc.quaternion_about(axis, math.degrees(math.acos(d[2])))
    return cc.quaternion_multiply(q_camera, turn)


def main(argv=None):
    parser = cc.example_parser(__doc__.splitlines()[0], "corto_closed_loop_out", count_default=8)
    parser.add_argument("--celestim", default=os.environ.get("CELESTIM_EXE",
                        str(cc.REPO_DIR / "build/apps/celestim")), help="celestim executable")
    args = parser.parse_args(argv)
    eros_obj = args.shared / "data/eros/eros_64.obj"
    if not eros_obj.is_file():
        return cc.missing(eros_obj, "Eros shape model")
    if not os.access(args.celestim, os.X_OK):
        return cc.missing(args.celestim, "celestim executable",
                          hint="build it, or give --celestim PATH or CELESTIM_EXE")

    # The bench's scene: CORTO's Eros scene and the Body JSON; poses come from the client, in
    # metres and celestim's camera axes (+Z boresight, +Y down).
    inputs = args.out / "input"
    cc.write_json(inputs / "scene/eros_scene.json", cc.corto_scene(args.size, fov_deg=FOV_DEG))
    cc.write_json(inputs / "body/eros.json", cc.eros_body(args.shared))
    noise = {"sigma_blur": 0.8, "sensor_noise_type": "gaussian", "mean": 0.0, "variance": 1e-4}
    bench_file = cc.write_json(args.out / "bench.json", {
        "scene": {"scene": "input/scene/eros_scene.json", "bodies": ["input/body/eros.json"],
                  "corto_unit_m": cc.EROS_UNIT_M},
        "noise": noise, "output": {"bit_depth": 8}, "seed": args.seed})

    f_px = 0.5 * args.size / math.tan(math.radians(FOV_DEG) / 2)  # CORTO's fov spans the side
    c_px = 0.5 * args.size
    approach = np.array([1.0, 0.3, 0.15]) / np.linalg.norm([1.0, 0.3, 0.15])
    ranges_m = np.geomspace(600e3, 250e3, args.count)
    # Start mis-pointed: looking 25 km above the body (≈ 2.4° off at 600 km).
    q = cc.quaternion_multiply(cc.blender_look_at(ranges_m[0] * approach, target=(0, 0, 25e3)),
                               CORTO_TO_CELESTIM_CAMERA)
    sun_direction = [0.8, -0.55, 0.2]

    process, port = start_server(args.celestim, bench_file, args.out)
    rows, summary = [], []
    try:
        client = celestim.HilClient(host="127.0.0.1", port=port, timeout_s=60)
        client.ping()
        (args.out / "img").mkdir(parents=True, exist_ok=True)
        for step, range_m in enumerate(ranges_m):
            # One Geometry sample (docs/config.md): metres, [w, x, y, z], frame → inertial.
            body_q = cc.quaternion_about([0, 0, 1], 3.0 * step)  # Eros turns 3° per step
            sample = {"camera": {"position_m": (range_m * approach).tolist(),
                                 "orientation": [float(v) for v in q]},
                      "bodies": [{"position_m": [0.0, 0.0, 0.0], "orientation": body_q.tolist()}],
                      "sun": {"direction": sun_direction}}
            reply = client.render(sample, bit_depth=8, labels=True)
            image = np.asarray(reply["image"])
            celestim.write_image(str(args.out / f"img/{step:06d}.png"), image)
            rows_px, cols_px = np.nonzero(image > 20)  # 8 σ above the background noise
            if len(cols_px) == 0:
                raise RuntimeError(f"step {step}: the body left the field of view")
            centroid = (cols_px.mean() + 0.5, rows_px.mean() + 0.5)  # pixel centres at +0.5
            # The L1 truth: the projected centre of figure. Its gap to the centroid is the
            # centroid's phase bias, which a real GNC filter would have to model.
            cof = reply["labels"]["bodies"][0]["centre_of_figure_px"]
            record = {"step": step, "range_km": range_m / 1e3,
                      "centroid_error_px": math.hypot(centroid[0] - c_px, centroid[1] - c_px),
                      "cof_error_px": math.hypot(cof[0] - c_px, cof[1] - c_px),
                      "body_px": int(len(cols_px)),
                      "server_s": (reply.get("timings") or {}).get("server_total")}
            summary.append(record)
            rows.append(list(record.values()))
            q = turn_towards(q, centroid, f_px, c_px)  # the "GNC": point at what was seen
    finally:
        process.send_signal(signal.SIGINT)  # prints its counters and exits
        try:
            process.wait(timeout=20)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()

    cc.print_table(["step", "range km", "centroid err px", "CoF err px", "body px", "server s"],
                   rows)
    cc.write_json(args.out / "summary.json", summary)
    print(f"server log (counters at the end): {args.out / 'server.log'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
