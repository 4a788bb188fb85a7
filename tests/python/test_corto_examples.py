# Copyright 2026 celestim authors
# SPDX-License-Identifier: MIT
"""Runs each examples/python/corto_*.py main() small and checks the numbers it produced.

The examples need the shape models of ../shared/data (beside the repository): without them the
tests skip, unless CELESTIM_REQUIRE_SHARED=1, which makes that a failure. The closed-loop test
starts the `celestim` executable named by CELESTIM_EXE (ctest sets it).

    PYTHONPATH=build/python /usr/bin/python3 -m pytest tests/python/test_corto_examples.py
"""

import importlib
import json
import os
import sys
from pathlib import Path

import numpy as np
import pytest

import celestim

REPO = Path(__file__).resolve().parents[2]
EXAMPLES = REPO / "examples" / "python"
SHARED = Path(os.environ.get("CELESTIM_SHARED_DIR", REPO.parent / "shared"))


@pytest.fixture(scope="module")
def shared():
    if (SHARED / "data").is_dir():
        return SHARED
    if os.environ.get("CELESTIM_REQUIRE_SHARED") == "1":
        pytest.fail(f"CELESTIM_REQUIRE_SHARED=1 but the shared data folder is missing: {SHARED}")
    pytest.skip(f"no shared data folder at {SHARED}")


def example(name):
    """Imports examples/python/<name>.py (its folder on sys.path for corto_common)."""
    if str(EXAMPLES) not in sys.path:
        sys.path.insert(0, str(EXAMPLES))
    return importlib.import_module(name)


def run(name, out, shared, *options):
    code = example(name).main(["--size", "64", "--out", str(out), "--shared", str(shared),
                               *map(str, options)])
    assert code == 0, f"{name} exited with {code}"
    summary = out / "summary.json"
    return json.loads(summary.read_text()) if summary.is_file() else None


def test_phase_sweep_brightness_falls_with_phase(tmp_path, shared):
    rows = run("corto_phase_sweep", tmp_path, shared, "--count", 3)
    assert [r["phase_commanded_deg"] for r in rows] == [0.0, 90.0, 180.0]
    for r in rows:
        # The L1 phase angle is computed from the imported geometry: exactly what was commanded.
        assert r["phase_l1_deg"] == pytest.approx(r["phase_commanded_deg"], abs=1e-6)
        assert r["range_km"] == pytest.approx(1000.0, rel=1e-12)  # 100 BU × 10 km
    sums = [r["radiance_sum"] for r in rows]
    assert sums[0] > sums[1] > 0
    assert sums[2] <= 1e-9 * sums[0]  # Sun right behind the body: nothing lit in view
    image = celestim.read_image(str(tmp_path / "img" / "000000.png"))
    assert image.shape == (64, 64)
    # Only lit body pixels carry radiance (1 sample per pixel, no PSF); grazing ones may round to 0.
    assert 0 < np.count_nonzero(image) <= rows[0]["lit_pixels"]
    # The CORTO files it wrote are CORTO's: Blender camera quaternion, settings not reproduced.
    geometry = json.loads((tmp_path / "input/geometry/eros_PA.json").read_text())
    assert geometry["camera"]["orientation"][0] == pytest.approx([0.5, 0.5, 0.5, 0.5])
    job = celestim.load_job(tmp_path / "input/scene/eros_scene.json",
                            tmp_path / "input/geometry/eros_PA.json",
                            [tmp_path / "input/body/eros.json"], corto_unit_m=1e4)
    assert job.num_samples == 3
    assert any("viewtransform" in w for w in job.warnings)


def test_cloud_poses_see_the_body_at_the_commanded_range(tmp_path, shared):
    rows = run("corto_cloud", tmp_path, shared, "--count", 3, "--seed", 4)
    assert len(rows) == 3
    for r in rows:
        assert 100.0 <= r["range_commanded_km"] <= 400.0  # [10, 40] BU
        assert r["range_l1_km"] == pytest.approx(r["range_commanded_km"], rel=1e-9)
        assert r["silhouette_px"] >= r["lit_px"] > 0
        assert r["phase_deg"] <= 90.0 + 1e-9  # azimuth in [0°, 180°], Sun along +y
        assert 0 < r["nearest_surface_km"] < r["range_l1_km"]
    assert celestim.read_image(str(tmp_path / "img" / "000002.png")).shape == (64, 64)


def test_binary_masks_hold_both_bodies(tmp_path, shared):
    rows = run("corto_binary", tmp_path, shared, "--count", 3)
    assert [r["orbit_deg"] for r in rows] == pytest.approx([0.0, 120.0, 240.0])
    first = rows[0]
    assert first["didymos_px"] > first["dimorphos_px"] > 0  # the moon beside the primary
    assert first["dimorphos_cof_visible"]
    instance = celestim.read_image(str(tmp_path / "instance_000000.png"))
    assert instance.shape == (64, 64)
    # Pass indices from CORTO's body_settings_1/_2, as the Body dicts set none.
    assert set(np.unique(instance).tolist()) == {0, 1, 2}


def test_noise_postproc_exports_s2_samples_and_labels(tmp_path, shared):
    run("corto_noise_postproc", tmp_path, shared, "--count", 3, "--post-size", 32,
        "--repeat", 2)
    data = np.load(tmp_path / "TL_data.npz")
    for key in ("T_img", "T_lbl", "cob_s2", "cob_s0", "originalBB", "finalBB", "delta1234",
                "transform_json", "l1_s2_json"):
        assert key in data, key
    assert data["T_img"].shape == (6, 32, 32) and data["T_img"].dtype == np.uint8
    assert all(img.max() > 0 for img in data["T_img"])
    cob = data["cob_s2"]
    assert np.all((cob >= 0) & (cob <= 32)), cob  # the CoB label lies inside the S2 image
    box, window, delta = data["originalBB"], data["finalBB"], data["delta1234"]
    assert np.all(delta >= 0)
    np.testing.assert_allclose(delta[:, 0] + delta[:, 1] + box[:, 2], window[:, 2])
    np.testing.assert_allclose(delta[:, 2] + delta[:, 3] + box[:, 3], window[:, 3])
    for k in range(len(cob)):  # the saved Transform carries the label back to S0
        t = celestim.Transform.from_dict(json.loads(str(data["transform_json"][k])))
        np.testing.assert_allclose(t.s2_to_s0(cob[k]), data["cob_s0"][k], atol=1e-6)
    clean = celestim.read_image(str(tmp_path / "s0_clean" / "000000.png"))
    noisy = celestim.read_image(str(tmp_path / "s0_noisy" / "000000.png"))
    assert clean.shape == noisy.shape == (64, 64) and not np.array_equal(clean, noisy)


def test_closed_loop_centres_the_body(tmp_path, shared):
    exe = os.environ.get("CELESTIM_EXE")
    if not exe:
        pytest.fail("CELESTIM_EXE must name the celestim executable (ctest sets it)")
    rows = run("corto_closed_loop", tmp_path, shared, "--count", 4, "--celestim", exe)
    assert len(rows) == 4
    assert rows[0]["centroid_error_px"] > 5  # started ≈ 2.4° (15 px) off
    assert rows[-1]["centroid_error_px"] < 2
    assert rows[-1]["body_px"] > rows[0]["body_px"]  # closer
    assert celestim.read_image(str(tmp_path / "img" / "000003.png")).shape == (64, 64)


@pytest.mark.parametrize("name", ["corto_phase_sweep", "corto_cloud", "corto_binary",
                                  "corto_noise_postproc", "corto_closed_loop"])
def test_missing_data_is_a_clear_error(tmp_path, name, capsys):
    code = example(name).main(["--size", "64", "--out", str(tmp_path / "out"),
                               "--shared", str(tmp_path / "no-shared")])
    assert code != 0
    assert "not found" in capsys.readouterr().err
