#!/usr/bin/env python3
# Copyright 2026 celestim authors
# SPDX-License-Identifier: MIT
"""CORTO's noise chain and S0 → S1 → S2 post-processing (DataProcessing) with celestim.

CORTO's DataProcessing.add_artificial_noise takes a flat parameter dict (sigma_blur,
motion_length, ..., rad_linewidth); celestim.apply_noise reads that same dict, runs the eight
steps each on the previous one's output (CORTO's port applies the sensor noise to the clean
image instead) and returns what it drew. CORTO's post-processing crops the body's box with a
random padding, resizes it to M × M and moves the centre-of-mass label; celestim.postprocess
does the same with a recorded, invertible Transform. The export mirrors CORTO's T_data.mat
(T_img) and L_data.mat (T_lbl, originalBB, finalBB, delta1234) as one numpy .npz file.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/corto_noise_postproc.py --size 512
"""

import sys

import numpy as np

import celestim
import corto_common as cc
from corto_cloud import cloud_geometry


def corto_noise_dict(rng):
    """A dict in CORTO's own keys (corto-formats §7), its demo values unless said otherwise."""
    return {
        "sigma_blur": 0.5, "motion_length": 1.2, "motion_theta": 30.0,
        "sensor_noise_type": "gaussian", "mean": 0.01, "variance": 1e-4,  # demo mean: 0.1
        "bright": 1.0,
        # CORTO draws its dead pixels in a 2048 × 2048 frame whatever the image size; celestim
        # moves them to the same relative place of the actual image.
        "n_dead_px": 5, "dead_px_x": rng.integers(0, 2048, 5).tolist(),
        "dead_px_y": rng.integers(0, 2048, 5).tolist(),
        # Demo: 2 saturated lines and blooming. Both are off here: a full saturated row is a
        # bigger blob than a small body, and the S0 box is found on the noisy image itself
        # (CORTO's scripts take it from mask_ID_1 instead).
        "n_sat_buckets": 0, "blooms": 0, "blooms_val": 255, "sigma_blooms": 10,
        "rad": 1, "n_rad_strides": 5, "L_min_s": 2, "L_max_s": 20,  # demo: 50 strides
        "I_min_s": 1.0, "I_max_s": 1.0, "rad_linewidth": 1,
    }


def main(argv=None):
    parser = cc.example_parser(__doc__.splitlines()[0], "corto_noise_postproc_out",
                               count_default=4)
    parser.add_argument("--post-size", type=int, default=128, help="S2 side M (CORTO: 128)")
    parser.add_argument("--repeat", type=int, default=1, help="random paddings per image")
    args = parser.parse_args(argv)
    eros_obj = args.shared / "data/eros/eros_64.obj"
    if not eros_obj.is_file():
        return cc.missing(eros_obj, "Eros shape model")

    # S0 images: CORTO's cloud of poses moved out to 50–100 BU (500–1000 km), so that the body
    # is a small part of the frame, the case the S0 → S2 crop is made for.
    rng = np.random.default_rng(args.seed)
    _, geometry = cloud_geometry(args.count, rng)
    near = np.asarray(geometry["camera"]["position"])
    far = near / np.linalg.norm(near, axis=1, keepdims=True) * rng.uniform(50, 100, (len(near), 1))
    geometry["camera"] = {"position": far.tolist(),
                          "orientation": [cc.blender_look_at(c).tolist() for c in far]}
    job = celestim.load_job(cc.corto_scene(args.size), geometry, [cc.eros_body(args.shared)],
                            corto_unit_m=cc.EROS_UNIT_M)
    renderer = celestim.Renderer(cc.with_labels(job, ["l1"]))

    noise = corto_noise_dict(rng)
    cc.write_json(args.out / "noise_corto.json", noise)
    M = args.post_size
    export = {k: [] for k in ("T_img", "T_lbl", "cob_s2", "cob_s0", "range_s2", "phase_rad",
                              "originalBB", "finalBB", "delta1234", "source_sample",
                              "transform_json", "l1_s2_json")}
    rows = []
    for d in ("s0_clean", "s0_noisy", "s2"):
        (args.out / d).mkdir(parents=True, exist_ok=True)
    for i in range(job.num_samples):
        frame = renderer.render(i)
        name = f"{i:06d}.png"
        # Same per-image seed rule as `celestim noise` when the file name is given.
        noisy, record = celestim.apply_noise(frame.image, noise, seed=args.seed, name=name)
        celestim.write_image(str(args.out / "s0_clean" / name), frame.image)
        celestim.write_image(str(args.out / "s0_noisy" / name), noisy)
        for repeat in range(args.repeat):
            s2, t = celestim.postprocess(noisy, size=M, seed=args.seed, sample=i, repeat=repeat)
            j = i * args.repeat + repeat
            celestim.write_image(str(args.out / "s2" / f"{j:06d}.png"), s2)
            box = np.asarray(t.box, dtype=float)                         # Γ: x, y, w, h in S0
            gamma = np.broadcast_to(np.ravel(np.asarray(t.gamma, float)), (2,))  # window side(s)
            alpha = np.asarray(t.alpha, dtype=float)                     # padding left, top
            origin = box[:2] - alpha                                     # window corner in S0
            l1_s2 = celestim.transform_l1(frame.l1, t)
            body = frame.l1["bodies"][0]
            # CORTO's T_lbl is the centre of mass; here the projected centre of figure, moved.
            export["T_lbl"].append(np.asarray(t.s0_to_s2(body["centre_of_figure_px"]), float))
            export["cob_s0"].append(np.asarray(t.cob_s0_px, float))
            export["cob_s2"].append(np.asarray(t.s0_to_s2(t.cob_s0_px), float))
            export["range_s2"].append(t.length_s0_to_s2(body["range_m"]))  # paper's A11
            export["phase_rad"].append(body["phase_angle"]["rad"])
            export["originalBB"].append(box)
            export["finalBB"].append(np.concatenate([origin, gamma]))
            export["delta1234"].append([alpha[0], gamma[0] - box[2] - alpha[0],
                                        alpha[1], gamma[1] - box[3] - alpha[1]])
            export["T_img"].append(s2)
            export["source_sample"].append(i)
            export["transform_json"].append(cc.json_text(t.to_dict()))
            export["l1_s2_json"].append(cc.json_text(l1_s2))
            rows.append([j, i, repeat, " ".join(record.get("applied_steps", [])),
                         "×".join(f"{v:g}" for v in box[2:]), f"{gamma[0]:g}",
                         "{:.1f},{:.1f}".format(*export["cob_s2"][-1])])

    cc.print_table(["S2", "S0", "rep", "noise steps", "Γ w×h", "γ", "CoB S2 px"], rows)
    arrays = {k: np.asarray(v) for k, v in export.items()}  # T_img: N × M × M, as rendered (8 bit)
    np.savez(args.out / "TL_data.npz", **arrays)
    print(f"{len(rows)} S2 samples of {M}² in {args.out / 'TL_data.npz'} "
          f"({', '.join(sorted(arrays))})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
