# Copyright 2026 celestim authors
# SPDX-License-Identifier: MIT
"""Arrays from Python equal the files of `celestim render` bit for bit, for the same inputs:
the image, the radiance, the electrons, every label map and the L1 record."""
import json

import numpy as np
import pytest

import celestim
from conftest import run_cli


@pytest.fixture(scope="module")
def demo_inputs(tmp_path_factory):
    """The demo's inputs (as `celestim demo` writes them) at 160×120 with every output asked for."""
    folder = tmp_path_factory.mktemp("demo")
    run_cli("demo", "-o", folder / "demo", "--quiet")
    scene = json.loads((folder / "demo" / "scene.json").read_text())
    scene["camera"]["resolution_px"] = [160, 120]
    scene["camera"]["principal_point_px"] = [80.0, 60.0]
    scene["sensor"] = {
        "aperture_diameter_m": 0.02,
        "exposure_s": 0.002,
        "transmission": 0.9,
        "quantum_efficiency": 0.6,
        "wavelength_nm": 550,
        "full_well_e": 20000,
    }
    scene["outputs"] = {
        "image_png": True,
        "radiance_tiff": True,
        "electrons_tiff": True,
        "labels": celestim.label_names(),
    }
    scene["render"]["samples_per_pixel"] = 4
    (folder / "scene.json").write_text(json.dumps(scene))
    return folder


def test_every_output_equals_the_cli_files(demo_inputs):
    folder = demo_inputs
    files = [folder / "scene.json", folder / "demo" / "geometry.json", folder / "demo" / "body.json"]
    run_cli("render", "--scene", files[0], "--geometry", files[1], "--body", files[2],
            "-o", folder / "cli", "--quiet")
    job = celestim.load_job(files[0], files[1], [files[2]])
    frame = celestim.Renderer(job).render(0)

    def same(array, path):
        stored = celestim.read_image(path)
        assert array.dtype == stored.dtype and array.shape == stored.shape, path
        assert np.array_equal(array, stored, equal_nan=True), path

    same(frame.image, folder / "cli" / "img" / "000000.png")
    same(frame.radiance, folder / "cli" / "radiance" / "000000.tiff")
    same(frame.electrons, folder / "cli" / "electrons" / "000000.tiff")
    manifest = json.loads((folder / "cli" / "manifest.jsonl").read_text().splitlines()[0])
    # Every label map the CLI wrote, and no other.
    assert sorted(frame.labels) == sorted(manifest["labels"])
    assert sorted(frame.labels) == sorted(job.label_keys)
    assert len(frame.labels) >= 20
    for key, relative in manifest["labels"].items():
        same(frame.labels[key], folder / "cli" / relative)
    assert frame.l1 == json.loads((folder / "cli" / "l1" / "000000.json").read_text())
    # The body is in view and lit: the comparison is not between two blank images.
    assert frame.stats["hit_pixels"] > 1000
    assert frame.image.max() > 0


def test_arrays_share_the_frames_memory(small_demo_job):
    frame = celestim.Renderer(small_demo_job).render(0)
    a, b = frame.radiance, frame.radiance
    assert np.shares_memory(a, b)  # two views of the one buffer, no copy per access
    assert a.base is not None and not a.flags.owndata


def test_a_dict_sample_renders_as_the_same_sample_by_index(small_demo_job):
    renderer = celestim.Renderer(small_demo_job)
    by_index = renderer.render(0)
    by_dict = renderer.render(small_demo_job.geometry["samples"][0])
    assert np.array_equal(by_index.radiance, by_dict.radiance)
    assert by_index.sample == 0 and by_dict.sample is None


def test_render_job_writes_the_cli_layout_with_progress(tetra_files, tmp_path):
    job = celestim.load_job(tetra_files["scene"], tetra_files["geometry"], [tetra_files["body"]])
    calls = []
    result = celestim.render_job(job, tmp_path / "out", progress=lambda d, t: calls.append((d, t)))
    assert calls == [(1, 2), (2, 2)]
    assert [s["index"] for s in result["samples"]] == [0, 1]
    frame = celestim.Renderer(job).render(1)
    assert np.array_equal(frame.image, celestim.read_image(tmp_path / "out" / "img" / "000001.png"))
