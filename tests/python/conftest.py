# Copyright 2026 celestim authors
# SPDX-License-Identifier: MIT
"""Shared fixtures of the Python tests: the celestim command, the reference data and small jobs.

ctest runs each test file with PYTHONPATH at the build tree's package, CELESTIM_EXE at the
celestim command and CELESTIM_SHARED_DIR at the reference data (tests/CMakeLists.txt).
"""
import json
import os
import pathlib
import subprocess

import pytest

import celestim

SCENE = {"camera": {"resolution_px": [64, 48], "fov_deg": 20}}
GEOMETRY = {
    "samples": [
        {
            "camera": {"position_m": [0, 0, -10], "orientation": [1, 0, 0, 0]},
            "bodies": [{"position_m": [0, 0, 0], "orientation": [1, 0, 0, 0]}],
            "sun": {"direction": [0, 0, -1]},
        },
        {
            "camera": {"position_m": [0, 0, -12], "orientation": [1, 0, 0, 0]},
            "bodies": [{"position_m": [0, 0, 0], "orientation": [1, 0, 0, 0]}],
            "sun": {"direction": [1, 0, -1]},
        },
    ]
}
BODY = {"shape": {"file": "mesh.obj"}, "material": {"model": "lambert", "albedo": 0.5}}
TETRAHEDRON = "v 1 1 1\nv -1 -1 1\nv -1 1 -1\nv 1 -1 -1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"


def exe():
    path = os.environ.get("CELESTIM_EXE")
    if not path or not os.path.exists(path):
        pytest.fail("CELESTIM_EXE must name the celestim command (ctest sets it)")
    return path


def run_cli(*args, cwd=None, check=True):
    """Runs the celestim command; returns (exit code, stdout + stderr)."""
    proc = subprocess.run(
        [exe(), *map(str, args)], cwd=cwd, capture_output=True, text=True, timeout=600
    )
    out = proc.stdout + proc.stderr
    if check and proc.returncode != 0:
        raise AssertionError(f"celestim {' '.join(map(str, args))} exited {proc.returncode}:\n{out}")
    return proc.returncode, out


def shared_dir():
    """The reference data folder, or a skip (a failure when CELESTIM_REQUIRE_SHARED=1)."""
    path = pathlib.Path(os.environ.get("CELESTIM_SHARED_DIR", "../shared"))
    if not (path / "data").is_dir():
        if os.environ.get("CELESTIM_REQUIRE_SHARED") == "1":
            pytest.fail(f"{path}/data is missing and CELESTIM_REQUIRE_SHARED=1")
        pytest.skip(f"{path}/data is absent")
    return path


def write_json(path, value):
    path.write_text(json.dumps(value))
    return path


@pytest.fixture
def tetra_files(tmp_path):
    """The CLI tests' scene, two-sample geometry, body and tetrahedron mesh, as files."""
    (tmp_path / "mesh.obj").write_text(TETRAHEDRON)
    return {
        "scene": write_json(tmp_path / "scene.json", SCENE),
        "geometry": write_json(tmp_path / "geometry.json", GEOMETRY),
        "body": write_json(tmp_path / "body.json", BODY),
        "dir": tmp_path,
    }


@pytest.fixture(scope="session")
def small_demo_job():
    """The demo body at 128² (the same geometry and body as `celestim demo`)."""
    job = celestim.demo_job()
    scene = job.scene
    scene["camera"]["resolution_px"] = [128, 128]
    scene["camera"]["principal_point_px"] = [64.0, 64.0]
    return job.with_scene(scene)
