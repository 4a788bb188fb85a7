# Copyright 2026 celestim authors
# SPDX-License-Identifier: MIT
"""Helpers shared by the corto_*.py examples: CORTO's file layouts, look-at, quaternions, tables.

Nothing here calls celestim: these functions write the files CORTO's own scripts would write
(its scene JSON, its geometry JSON) so that the examples can hand them to celestim.load_job
unchanged. Standard library and numpy only.
"""

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

REPO_DIR = Path(__file__).resolve().parent.parent.parent  # examples/python/ -> repository
DEFAULT_SHARED = REPO_DIR.parent / "shared"               # ../shared beside the repository

# CORTO's Eros tutorial imports the km mesh and calls set_scale(0.1): one Blender unit (BU) is
# then 10 km. celestim takes that scale as corto_unit_m (metres per BU), not from the files.
EROS_UNIT_M = 10_000.0


def example_parser(description, out_default, count_default=None, size_default=512):
    """The options every example takes: --size, --out, --shared (and --count, --seed)."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--size", type=int, default=size_default, help="image side, pixels")
    parser.add_argument("--out", type=Path, default=Path(out_default), help="output folder")
    parser.add_argument("--shared", type=Path, default=DEFAULT_SHARED,
                        help="the shared data folder (holds data/eros/eros_64.obj, ...)")
    if count_default is not None:
        parser.add_argument("--count", type=int, default=count_default, help="number of poses")
    parser.add_argument("--seed", type=int, default=0, help="random seed")
    return parser


def missing(path, what,
            hint="pass --shared DIR, the folder that holds data/ (../shared/data/SOURCES.md)"):
    """Says which needed file is missing and returns the exit code for it."""
    print(f"error: {what} not found: {path}\n({hint})", file=sys.stderr)
    return 2


def json_text(document, indent=None):
    """JSON text of a document that may hold numpy numbers or arrays (as tolist() gives them)."""
    return json.dumps(document, indent=indent,
                      default=lambda o: o.tolist() if hasattr(o, "tolist") else str(o))


def write_json(path, document):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json_text(document, indent=1) + "\n")
    return path


def corto_scene(size, fov_deg=10.0, sun_energy=7.0, film_exposure=1.0, pass_indices=(1,),
                viewtransform="Filmic", diffuse_bounces=None):
    """A CORTO scene JSON (input/<scenario>/scene/*.json) as _State.py / _Camera.py fill it.

    One body gives `body_settings`, several give `body_settings_1 .. _N` (CORTO's binaries).
    celestim reads every key; those it does not reproduce come back as Job.warnings.
    """
    scene = {
        "camera_settings": {
            "fov": fov_deg, "res_x": int(size), "res_y": int(size),
            "film_exposure": film_exposure, "sensor": "BW",
            "K": "np.eye(3,dtype = float)",  # CORTO stores K as Python text and never uses it
            "clip_start": 0.1, "clip_end": 1e4,
            "bit_encoding": "8", "viewtransform": viewtransform,
        },
        "sun_settings": {"angle": 0.53, "energy": sun_energy},
        "rendering_settings": {"engine": "CYCLES", "device": "CPU",
                               "samples": 64, "preview_samples": 4},
    }
    for n, pass_index in enumerate(pass_indices, start=1):
        body = {"pass_index": pass_index}
        if diffuse_bounces is not None:
            body["diffuse_bounces"] = diffuse_bounces
        scene["body_settings" if len(pass_indices) == 1 else f"body_settings_{n}"] = body
    return scene


def corto_geometry(sun_positions, camera_positions, camera_quaternions, bodies):
    """A CORTO geometry JSON: N×3 / N×4 arrays per entity (quaternions [w, x, y, z]).

    `bodies` is a list of (positions, quaternions); one body is written as "body", several as
    "body_1 .. body_N", as scripts/create_json.py does.
    """
    def rows(array):
        return np.asarray(array, dtype=float).tolist()

    geometry = {"sun": {"position": rows(sun_positions)},
                "camera": {"position": rows(camera_positions),
                           "orientation": rows(camera_quaternions)}}
    for n, (positions, quaternions) in enumerate(bodies, start=1):
        key = "body" if len(bodies) == 1 else f"body_{n}"
        geometry[key] = {"position": rows(positions), "orientation": rows(quaternions)}
    return geometry


def eros_body(shared):
    """celestim Body JSON for the Eros tutorial (a CORTO scene has no shape or material block).

    CORTO's tutorial data (433_Eros_512ICQ.obj with a grayscale albedo map) is not public; the
    shared Gaskell 64q model stands in for it. The mesh is in km (scale_to_m 1000). CORTO's
    Principled BSDF has no celestim counterpart: its diffuse lobe is closest to a Lambert
    surface of Eros' albedo.
    """
    return {"name": "eros", "pass_index": 1,
            "shape": {"file": str((Path(shared) / "data/eros/eros_64.obj").resolve()),
                      "scale_to_m": 1000.0},
            "material": {"model": "lambert", "albedo": 0.25}}


def with_labels(job, labels):
    """The job with its scene asking for `labels` (Scene outputs.labels, docs/config.md).

    A CORTO scene has no label list: CORTO chooses its Blender passes in code.
    """
    scene = job.scene
    scene.setdefault("outputs", {})["labels"] = list(labels)
    return job.with_scene(scene)


def quaternion_from_matrix(r):
    """Unit quaternion [w, x, y, z] of a rotation matrix (Shepperd's method, stable)."""
    r = np.asarray(r, dtype=float)
    trace = np.trace(r)
    if trace > 0:
        s = 2.0 * math.sqrt(1.0 + trace)
        q = [0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s]
    else:
        i = int(np.argmax(np.diag(r)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(1.0 + r[i, i] - r[j, j] - r[k, k])
        q = [0.0] * 4
        q[0] = (r[k, j] - r[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (r[j, i] + r[i, j]) / s
        q[1 + k] = (r[k, i] + r[i, k]) / s
    q = np.array(q)
    return q / np.linalg.norm(q) * (1.0 if q[0] >= 0 else -1.0)


def quaternion_about(axis, angle_deg):
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    half = math.radians(angle_deg) / 2.0
    return np.concatenate([[math.cos(half)], math.sin(half) * axis])


def quaternion_multiply(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
                     w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
                     w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


def blender_look_at(camera_position, target=(0.0, 0.0, 0.0), up=(0.0, 0.0, 1.0)):
    """CORTO's look-at (basics_GenerateCloud_input.py) for a Blender camera (−Z boresight, +Y up).

    back = (c − t)/|c − t|, right = up × back, up' = back × right, R = [right up' back];
    singular when the camera is straight above or below the target, as in CORTO.
    """
    back = np.asarray(camera_position, float) - np.asarray(target, float)
    back /= np.linalg.norm(back)
    right = np.cross(up, back)
    right /= np.linalg.norm(right)
    return quaternion_from_matrix(np.column_stack([right, np.cross(back, right), back]))


def print_and_save_summary(summary, out):
    """Prints the rows of `summary` (dicts with the same keys) as a table, writes summary.json."""
    keys = list(summary[0])
    print_table(keys, [[row[k] for k in keys] for row in summary])
    write_json(out / "summary.json", summary)


def print_table(headers, rows):
    """A plain text table: one header line, then one line per row."""
    text = [[h for h in headers]] + [[_cell(v) for v in row] for row in rows]
    widths = [max(len(line[c]) for line in text) for c in range(len(headers))]
    for n, line in enumerate(text):
        print("  ".join(cell.rjust(w) for cell, w in zip(line, widths)))
        if n == 0:
            print("  ".join("-" * w for w in widths))


def _cell(value):
    if isinstance(value, float):
        return f"{value:.4g}" if abs(value) < 1e5 else f"{value:.3e}"
    return str(value)
