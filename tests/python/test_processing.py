# Copyright 2026 celestim authors
# SPDX-License-Identifier: MIT
"""Noise, sensor, post-processing and validation from Python: equal to the CLI's outputs for the
same inputs, and right against analytic truths (EMVA 1288 moments, the paper's equations)."""
import json

import numpy as np
import pytest

import celestim
from conftest import run_cli


@pytest.fixture
def rendered(tetra_files):
    """The CLI tests' two tetrahedron frames rendered by the CLI with L1 and mask labels."""
    folder = tetra_files["dir"]
    run_cli("render", "--scene", tetra_files["scene"], "--geometry", tetra_files["geometry"],
            "--body", tetra_files["body"], "-o", folder / "out", "--labels",
            "l1,mask_lit,depth_range,normal_camera", "--quiet")
    return folder / "out"


def test_noise_equals_the_cli_output(rendered, tmp_path):
    config = {
        "gaussian_blur": {"sigma_px": 1.0},
        "generic_noise": {"type": "gaussian", "mean": 0.01, "variance": {"dist": "uniform", "min": 1e-5, "max": 1e-4}},
    }
    (tmp_path / "noise.json").write_text(json.dumps(config))
    run_cli("noise", rendered / "img", "-c", tmp_path / "noise.json", "-o", tmp_path / "noisy",
            "--seed", 3, "--quiet")
    for name in ["000000.png", "000001.png"]:
        clean = celestim.read_image(rendered / "img" / name)
        noisy, record = celestim.apply_noise(clean, config, seed=3, name=name)
        assert np.array_equal(noisy, celestim.read_image(tmp_path / "noisy" / name))
        labels = json.loads((tmp_path / "noisy" / name.replace(".png", ".noise.json")).read_text())
        assert record["image_seed"] == labels["image_seed"]
        assert record["sampled"] == labels["sampled"]
        assert record["applied_steps"] == labels["applied_steps"] == ["gaussian_blur", "generic_noise"]
        assert not np.array_equal(noisy, clean)


def test_a_zero_strength_step_is_skipped_and_changes_nothing():
    image = (np.arange(64 * 48, dtype=np.uint16).reshape(48, 64) * 7) % 4096
    noisy, record = celestim.apply_noise(image, {"gaussian_blur": {"sigma_px": 0.0}})
    assert np.array_equal(noisy, image)
    assert record["applied_steps"] == [] and record["skipped_steps"] == ["gaussian_blur"]
    assert not np.shares_memory(noisy, image)  # a result never aliases the caller's array


def test_sensor_moments_follow_emva_1288():
    # μ_y = μ_y,0 + K μ_e, σ²_y = K² (σ_d² + μ_e) + 1/12 (no dark current, no saturation).
    mean_e, gain, read_noise, offset = 1000.0, 0.1, 5.0, 10.0
    electrons = np.full((256, 256), mean_e, dtype=np.float32)
    sensor = {"gain_dn_per_e": gain, "dark_noise_e": read_noise, "dark_offset_dn": offset,
              "bit_depth": 12, "full_well_e": 20000}
    frame = celestim.simulate_sensor(electrons, sensor, frame_seed=5).astype(np.float64)
    expected_var = gain**2 * (read_noise**2 + mean_e) + 1 / 12
    assert frame.mean() == pytest.approx(offset + gain * mean_e, abs=5 * np.sqrt(expected_var / frame.size))
    assert frame.var() == pytest.approx(expected_var, rel=0.03)
    with pytest.raises(celestim.ConfigError, match="/sensor/gain_dn_per_e"):
        celestim.simulate_sensor(electrons, {**sensor, "gain_dn_per_e": -1})


def test_postprocess_equals_the_cli_dataset(rendered, tmp_path):
    run_cli("postproc", rendered, "-o", tmp_path / "pp", "--size", 32, "--repeat", 2, "--seed", 4,
            "--quiet")
    for sample in range(2):
        image = celestim.read_image(rendered / "img" / f"{sample:06d}.png")
        l1 = json.loads((rendered / "l1" / f"{sample:06d}.json").read_text())
        labels = {key: celestim.read_image(rendered / "labels" / key / f"{sample:06d}.{ext}")
                  for key, ext in [("depth_range", "tiff"), ("normal_camera", "tiff")]}
        for repeat in range(2):
            j = 2 * sample + repeat
            s2, transform = celestim.postprocess(image, size=32, seed=4, sample=sample,
                                                 repeat=repeat)
            assert np.array_equal(s2, celestim.read_image(tmp_path / "pp" / "img" / f"{j:06d}.png"))
            record = json.loads((tmp_path / "pp" / "transform" / f"{j:06d}.json").read_text())
            assert transform.to_dict() == record
            assert celestim.Transform.from_dict(record).to_dict() == record
            assert celestim.transform_l1(l1, transform) == json.loads(
                (tmp_path / "pp" / "l1_s2" / f"{j:06d}.json").read_text())
            moved = celestim.postprocess_labels(labels, transform)
            for key, ext in [("depth_range", "tiff"), ("normal_camera", "tiff")]:
                stored = celestim.read_image(tmp_path / "pp" / "labels" / key / f"{j:06d}.{ext}")
                assert np.array_equal(moved[key], stored), key


def test_transform_points_follow_appendix_a(rendered):
    image = celestim.read_image(rendered / "img" / "000000.png")
    _, t = celestim.postprocess(image, size=(40, 30), seed=1, padding="uniform")
    u, v, _, _ = t.box
    alpha_u, alpha_v = t.alpha
    assert t.scale == pytest.approx(40 / t.gamma[0]) and t.gamma[0] * 30 == t.gamma[1] * 40
    p0 = np.array([u + 3.25, v + 1.5])
    expected = (p0 - [u, v] + [alpha_u, alpha_v]) * t.scale  # A1, A2 then A8, A9
    np.testing.assert_allclose(t.s0_to_s2(p0), expected, rtol=0, atol=1e-12)
    np.testing.assert_allclose(t.s2_to_s0(t.s0_to_s2(p0)), p0, rtol=0, atol=1e-12)
    assert t.length_s0_to_s2(10.0) == pytest.approx(10.0 * t.scale)  # A11
    np.testing.assert_allclose(t.position_s2_to_s0(t.position_s0_to_s2([1.0, 2.0, 3.0])), [1, 2, 3])


def test_detection_on_another_image_of_the_view(rendered):
    image = celestim.read_image(rendered / "img" / "000000.png")
    mask = celestim.read_image(rendered / "labels" / "mask_lit" / "tetrahedron" / "000000.png") \
        if (rendered / "labels" / "mask_lit" / "tetrahedron").is_dir() else None
    if mask is None:  # the body's folder is named after it
        folder = next((rendered / "labels" / "mask_lit").iterdir())
        mask = celestim.read_image(folder / "000000.png")
    _, on_image = celestim.postprocess(image, size=32)
    _, on_mask = celestim.postprocess(image, size=32, detect_on=mask)
    # The lit mask holds exactly the lit pixels, so both find the same box.
    assert on_mask.box == on_image.box
    with pytest.raises(celestim.InputError, match="one view"):
        celestim.postprocess(image, size=32, detect_on=mask[:-1])


def test_metrics_against_the_papers_equations():
    rng = np.random.default_rng(7)
    template = rng.random((40, 50))
    assert celestim.ssim(template, template) == 1.0
    assert celestim.ssim(template, 1 - template) < 0
    a, b = rng.random((32, 32)), rng.random((32, 32))
    assert celestim.ssim(a, b) == celestim.ssim(b, a)
    # eq. 2 with a constant difference δ over d pixels: sqrt(δ²) / d.
    assert celestim.nrmse(template, template + 0.1) == pytest.approx(0.1 / template.size, rel=1e-9)
    image = rng.random((80, 90))
    match = celestim.match_ncc(image, image[9:39, 17:47].copy())
    assert match["offset"] == (17, 9) and match["peak"] == pytest.approx(1.0, abs=1e-9)
    noise = rng.normal(0.5, 0.01, (200, 200))
    assert celestim.noise_sigma(noise) == pytest.approx(0.01, rel=0.05)


def test_validation_ranks_the_true_template_first(rendered, tmp_path):
    real = celestim.read_image(rendered / "img" / "000000.png")
    other = celestim.read_image(rendered / "img" / "000001.png")
    report = celestim.validate(real, [other, real], report_dir=tmp_path / "report", top_m=2,
                               top_l=2)
    assert report["templates"][1]["ncc_peak"] == pytest.approx(1.0, abs=1e-9)
    assert report["best"][0]["id"] == "template_1"
    assert (tmp_path / "report" / "mosaic.png").is_file()
