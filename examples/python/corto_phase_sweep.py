#!/usr/bin/env python3
# Copyright 2026 celestim authors
# SPDX-License-Identifier: MIT
"""CORTO's phase-angle sweep (tutorials/basics_GeneratePA_input.py + the Eros tutorial) in celestim.

CORTO writes a geometry JSON of 60 poses: the camera fixed at (100, 0, 0) BU with
q = (0.5, 0.5, 0.5, 0.5), looking at the body at the origin with Z up, and the Sun turned about
the body from phase 0° to 180° at 1e5 BU. The Eros mesh (km) is scaled with set_scale(0.1), so
one BU is 10 km. This script writes the same two CORTO files, loads them with celestim.load_job
(corto_unit_m = 10 000 m per BU), renders every pose and prints per-frame statistics.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/corto_phase_sweep.py --size 256
"""

import math
import sys

import numpy as np

import celestim
import corto_common as cc


def phase_sweep_geometry(count):
    """basics_GeneratePA_input.py: camera still, the Sun turned away from the view direction."""
    phases_deg = np.linspace(0.0, 180.0, count)
    camera = np.array([100.0, 0.0, 0.0])
    camera_q = cc.blender_look_at(camera)  # = (0.5, 0.5, 0.5, 0.5), as CORTO hard-codes it
    # CORTO's basis: view = body → camera, u = view × z (here −y, the image's left); the Sun
    # at cos g · view + sin g · u, 1000 camera distances away.
    view = camera / np.linalg.norm(camera)
    u = np.cross(view, [0.0, 0.0, 1.0])
    u /= np.linalg.norm(u)
    sun = [1e3 * np.linalg.norm(camera) * (math.cos(math.radians(g)) * view
                                           + math.sin(math.radians(g)) * u)
           for g in phases_deg]
    geometry = cc.corto_geometry(
        sun_positions=sun,
        camera_positions=[camera] * count,
        camera_quaternions=[camera_q] * count,
        # The body stays at the origin, unrotated. CORTO's Blender OBJ importer would also turn
        # the mesh +90° about X (Y-up to Z-up); celestim reads the OBJ as stored (docs/config.md).
        bodies=[([[0.0, 0.0, 0.0]] * count, [[1.0, 0.0, 0.0, 0.0]] * count)])
    return phases_deg, geometry


def main(argv=None):
    parser = cc.example_parser(__doc__.splitlines()[0], "corto_phase_sweep_out", count_default=60)
    args = parser.parse_args(argv)
    eros_obj = args.shared / "data/eros/eros_64.obj"
    if not eros_obj.is_file():
        return cc.missing(eros_obj, "Eros shape model")

    # CORTO's input/<scenario>/ layout: scene/, geometry/, body/. celestim.load_scenario(folder)
    # reads the same folder; here the three files are named explicitly.
    inputs = args.out / "input"
    scene_file = cc.write_json(inputs / "scene/eros_scene.json", cc.corto_scene(args.size))
    phases_deg, geometry = phase_sweep_geometry(args.count)
    geometry_file = cc.write_json(inputs / "geometry/eros_PA.json", geometry)
    body_file = cc.write_json(inputs / "body/eros.json", cc.eros_body(args.shared))

    job = celestim.load_job(scene_file, geometry_file, [body_file], corto_unit_m=cc.EROS_UNIT_M)
    for warning in job.warnings:  # CORTO settings celestim does not reproduce, said once
        print("note:", warning)
    # CORTO's L1 labels are implicit in its geometry; celestim computes them per image ("l1").
    job = cc.with_labels(job, ["l1"])

    renderer = celestim.Renderer(job)
    rows, summary = [], []  # printed table, summary.json
    (args.out / "img").mkdir(parents=True, exist_ok=True)
    for i in range(job.num_samples):
        frame = renderer.render(i)
        celestim.write_image(str(args.out / f"img/{i:06d}.png"), frame.image)
        body = frame.l1["bodies"][0]
        record = {
            "sample": i,
            "phase_commanded_deg": float(phases_deg[i]),
            "phase_l1_deg": body["phase_angle"]["deg"],
            "range_km": body["range_m"] / 1e3,
            "lit_pixels": int(body["pixels_lit"]),
            "radiance_sum": float(np.sum(frame.radiance, dtype=np.float64)),
            "max_dn": int(frame.image.max()),
            "seconds": frame.stats.get("seconds"),
        }
        summary.append(record)
        rows.append(list(record.values()))

    cc.print_table(["sample", "phase cmd °", "phase L1 °", "range km", "lit px",
                    "Σ radiance", "max DN", "s"], rows)
    cc.write_json(args.out / "summary.json", summary)
    print(f"{len(rows)} images in {args.out / 'img'}; summary in {args.out / 'summary.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
