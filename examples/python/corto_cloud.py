#!/usr/bin/env python3
# Copyright 2026 celestim authors
# SPDX-License-Identifier: MIT
"""CORTO's cloud of poses (tutorials/basics_GenerateCloud_input.py, Eros) in celestim.

CORTO samples 5000 cameras around the body: range uniform in [10, 40] BU, azimuth uniform in
[0°, 180°] in the XY plane, elevation uniform in [−30°, 30°], each looking at the origin with Z
up; the Sun at (0, 40e3, 0) BU; the body at the origin with a random yaw. --count sets N
(default 8). One BU is 10 km (the Eros tutorial's set_scale(0.1)).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/corto_cloud.py --size 256 --count 8
"""

import sys

import numpy as np

import celestim
import corto_common as cc


def cloud_geometry(count, rng):
    """The same draws as CORTO's script; returns the commanded ranges (BU) and the geometry."""
    ranges = rng.uniform(10.0, 40.0, count)
    azimuths = np.radians(rng.uniform(0.0, 180.0, count))
    elevations = np.radians(rng.uniform(-30.0, 30.0, count))
    yaws_deg = rng.uniform(0.0, 360.0, count)
    cameras = np.column_stack([ranges * np.cos(elevations) * np.cos(azimuths),
                               ranges * np.cos(elevations) * np.sin(azimuths),
                               ranges * np.sin(elevations)])
    geometry = cc.corto_geometry(
        sun_positions=[[0.0, 40e3, 0.0]] * count,
        camera_positions=cameras,
        camera_quaternions=[cc.blender_look_at(c) for c in cameras],
        bodies=[(np.zeros((count, 3)), [cc.quaternion_about([0, 0, 1], y) for y in yaws_deg])])
    return ranges, geometry


def main(argv=None):
    parser = cc.example_parser(__doc__.splitlines()[0], "corto_cloud_out", count_default=8)
    args = parser.parse_args(argv)
    eros_obj = args.shared / "data/eros/eros_64.obj"
    if not eros_obj.is_file():
        return cc.missing(eros_obj, "Eros shape model")

    inputs = args.out / "input"
    # CORTO's close-range cloud: a 10° camera sees ~1.7 BU (17 km) at 10 BU, so Eros (3.3 BU
    # long after set_scale(0.1)) overfills the frame at the nearest poses, as in CORTO.
    cc.write_json(inputs / "scene/eros_scene.json", cc.corto_scene(args.size))
    ranges_bu, geometry = cloud_geometry(args.count, np.random.default_rng(args.seed))
    cc.write_json(inputs / "geometry/eros_cloud.json", geometry)
    cc.write_json(inputs / "body/eros.json", cc.eros_body(args.shared))

    # The same folder read as CORTO's layout (scene/, geometry/, body/) in one call.
    job = celestim.load_scenario(inputs, corto_unit_m=cc.EROS_UNIT_M)
    # CORTO's Cycles labels: mask_ID_1 (object index) and mask_ID_shadow_1 (lit pixels), depth.
    job = cc.with_labels(job, ["l1", "mask_silhouette", "mask_lit", "depth_range"])
    print(f"{job.num_samples} poses, labels: {', '.join(job.label_keys)}")

    renderer = celestim.Renderer(job)
    summary = []
    (args.out / "img").mkdir(parents=True, exist_ok=True)
    for i in range(job.num_samples):
        frame = renderer.render(i)
        celestim.write_image(str(args.out / f"img/{i:06d}.png"), frame.image)
        body = frame.l1["bodies"][0]
        depth = frame.labels["depth_range"]
        summary.append({
            "sample": i,
            "range_commanded_km": float(ranges_bu[i]) * cc.EROS_UNIT_M / 1e3,
            "range_l1_km": body["range_m"] / 1e3,
            "phase_deg": body["phase_angle"]["deg"],
            "silhouette_px": int(body["pixels_silhouette"]),
            "lit_px": int(body["pixels_lit"]),
            "nearest_surface_km": float(depth[depth > 0].min()) / 1e3 if (depth > 0).any()
            else None,
            "mean_dn": float(frame.image.mean()),
        })

    cc.print_and_save_summary(summary, args.out)
    print(f"images in {args.out / 'img'}; summary in {args.out / 'summary.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
