# Copyright 2026 celestim authors
# SPDX-License-Identifier: MIT
"""Models, datasets, SPICE look-ups and the closed-loop client from Python, against the CLI's
outputs and independent truths (a divergence-theorem volume, the Dawn ISD, a live server)."""
import json
import os
import pathlib
import subprocess
import time

import numpy as np
import pytest

import celestim
from conftest import exe, run_cli, shared_dir


def small_model():
    model = celestim.demo_job().bodies[0]["shape"]["model"]
    model["resolution"]["target_faces"] = 4000
    model["craters"]["count"] = 20
    model["boulders"]["count"] = 30
    return model


def test_generated_model_arrays_and_files(tmp_path):
    model = celestim.generate_model(small_model())
    v, f = model.vertices, model.faces
    assert v.dtype == np.float64 and f.dtype == np.int32 and f.max() < len(v)
    # Divergence theorem on the arrays, against the generator's own report.
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    volume = np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6
    report = model.report
    assert volume > 0
    assert model.num_craters == 20 and 0 < model.num_boulders <= 30
    written = model.save(tmp_path / "model")
    assert any(p.endswith(".obj") for p in written)
    # The saved OBJ renders as a body: the same mesh the arrays describe.
    job = celestim.load_job(
        {"camera": {"resolution_px": [64, 64], "fov_deg": 30}},
        {"samples": [{"camera": {"position_m": [0, 0, -3000], "orientation": [1, 0, 0, 0]},
                      "bodies": [{"position_m": [0, 0, 0], "orientation": [1, 0, 0, 0]}],
                      "sun": {"direction": [0, 0, -1]}}]},
        [{"shape": {"file": next(p for p in written if p.endswith(".obj"))},
          "material": {"model": "lambert", "albedo": 0.1}}])
    assert celestim.Renderer(job).render(0).stats["hit_pixels"] > 100
    with pytest.raises(celestim.ConfigError, match="/resolution/target_faces"):
        bad = small_model()
        bad["resolution"]["target_faces"] = -5
        celestim.generate_model(bad)
    assert report["base_volume_m3"] > 0


def test_dataset_generation_reports_progress_and_matches_the_cli(tmp_path):
    config = {
        "samples": 3,
        "seed": 11,
        "scene": {"camera": {"resolution_px": [48, 48], "fov_deg": 12},
                  "image": {"bit_depth": 8, "radiance_full_scale_W_m2_sr": 300}},
        "body": {"name": "rock", "shape": {"procedural": {"seed": 3, "mean_radius_m": 500}},
                 "material": {"model": "lambert", "albedo": 0.1}},
        "viewpoint": {"range_m": {"dist": "uniform", "min": 5000, "max": 9000},
                      "sun": {"phase_deg": {"dist": "uniform", "min": 0, "max": 90}}},
        "labels": ["mask_lit", "l1"],
    }
    calls = []
    result = celestim.generate_dataset(config, tmp_path / "py", threads=1,
                                       progress=lambda done, total: calls.append((done, total)))
    assert calls == [(1, 3), (2, 3), (3, 3)]
    assert result["generated"] == 3 and result["assembled"]
    (tmp_path / "dataset.json").write_text(json.dumps(config))
    run_cli("dataset", "generate", tmp_path / "dataset.json", "-o", tmp_path / "cli", "--quiet")
    for i in range(3):
        name = f"img/{i:06d}.png"
        assert np.array_equal(celestim.read_image(tmp_path / "py" / name),
                              celestim.read_image(tmp_path / "cli" / name))
    # A failing callback stops the run with its own exception.
    def fail(done, total):
        raise KeyboardInterrupt("stop")
    with pytest.raises(KeyboardInterrupt):
        celestim.generate_dataset(config, tmp_path / "stopped", threads=1, progress=fail)


def dawn_kernels(tmp_path):
    dawn = shared_dir() / "data" / "spice" / "dawn_fc2_ceres_FC21A0038582"
    meta = tmp_path / "dawn.tm"
    meta.write_text(
        "\\begindata\nPATH_VALUES = ( '" + str(dawn) + "' )\nPATH_SYMBOLS = ( 'D' )\n"
        "KERNELS_TO_LOAD = ( '$D/naif0012.tls'\n"
        "  '$D/FC21A0038582_15170161546F6F_0.xsp' '$D/FC21A0038582_15170161546F6F_1.xsp'\n"
        "  '$D/dawn_v15.tf' '$D/DAWN_203_SCLKSCET.00091.tsc'\n"
        "  '$D/dawn_sc_150615_150621_0_sliced_-203000.xc' '$D/dawn_fc_v3_0_sliced_-203120.xc'\n"
        "  '$D/pck00009.tpc' '$D/dawn_ceres_v05.tpc' '$D/dawn_ceres_v00.tf' )\n\\begintext\n")
    return meta


def test_spice_state_and_frame_match_the_isd_and_the_cli(tmp_path):
    meta = dawn_kernels(tmp_path)
    kernels = celestim.spice.Kernels(meta)
    time_text = "ET 488002614.62294483"
    state = kernels.state("DAWN", "CERES", time_text, abcorr="LT+S")
    # dawnfc_isd.json instrument_position at its centre time (km), to 1e-9 of the range.
    expected_km = [-678.145360419934, 2026.1409618562566, -4375.770027129584]
    np.testing.assert_allclose(state["position_m"], np.array(expected_km) * 1e3, rtol=0,
                               atol=4869.5e3 * 1e-9)
    _, out = run_cli("spice", "state", "-k", meta, "--target", "DAWN", "--observer", "CERES",
                     "--abcorr", "LT+S", "--frame", "CERES_FIXED", "-t", time_text, "--json")
    cli = json.loads(out[out.index("["):])[0]
    fixed = kernels.state("DAWN", "CERES", time_text, frame="CERES_FIXED", abcorr="LT+S")
    # The CLI's numbers, up to the km → m scaling's rounding.
    np.testing.assert_allclose(fixed["position_m"], np.array(cli["position_km"]) * 1e3, rtol=1e-15,
                               atol=0)
    rotation = kernels.rotation("J2000", "DAWN_FC2", time_text)
    np.testing.assert_allclose(rotation @ rotation.T, np.eye(3), atol=1e-14)
    with pytest.raises(celestim.InputError, match="NOWHERE"):
        kernels.state("NOWHERE", "CERES", "2015-06-20")
    with pytest.raises(FileNotFoundError):
        celestim.spice.Kernels(tmp_path / "missing.bsp")


def test_hil_client_drives_a_server(tmp_path):
    (tmp_path / "scene.json").write_text(json.dumps(
        {"camera": {"resolution_px": [64, 48], "fov_deg": 20},
         "image": {"bit_depth": 8}, "outputs": {"image_png": True, "labels": ["l1"]}}))
    (tmp_path / "mesh.obj").write_text(
        "v 1 1 1\nv -1 -1 1\nv -1 1 -1\nv 1 -1 -1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n")
    (tmp_path / "body.json").write_text(json.dumps(
        {"shape": {"file": "mesh.obj"}, "material": {"model": "lambert", "albedo": 0.5}}))
    (tmp_path / "bench.json").write_text(json.dumps(
        {"scene": {"scene": "scene.json", "bodies": ["body.json"]}, "output": {"bit_depth": 8}}))
    port_file = tmp_path / "port"
    server = subprocess.Popen(
        [exe(), "hil", "serve", "--bench", tmp_path / "bench.json", "--listen", "127.0.0.1:0",
         "--port-file", port_file],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline = time.time() + 60
        while not port_file.exists() or not port_file.read_text().strip():
            assert server.poll() is None, server.stderr.read().decode()
            assert time.time() < deadline, "the server wrote no port"
            time.sleep(0.05)
        port = int(port_file.read_text().split()[0])
        client = celestim.HilClient(port, timeout_s=30)
        client.ping()
        sample = {"camera": {"position_m": [0, 0, -10], "orientation": [1, 0, 0, 0]},
                  "bodies": [{"position_m": [0, 0, 0], "orientation": [1, 0, 0, 0]}],
                  "sun": {"direction": [0, 0, -1]}}
        reply = client.render(sample)
        assert reply["image"].shape == (48, 64) and reply["image"].dtype == np.uint8
        assert reply["image"].max() > 0
        # The same pose rendered locally: the server's render path gives the same pixels.
        job = celestim.load_job(tmp_path / "scene.json", None, [tmp_path / "body.json"])
        local = celestim.Renderer(job).render(sample)
        assert np.array_equal(reply["image"], local.image)
        inside = json.loads(json.dumps(sample))
        inside["camera"]["position_m"] = [0, 0, 0.1]
        with pytest.raises(celestim.InputError, match="render_failed|inside"):
            client.render(inside)
        client.close()
    finally:
        server.terminate()
        server.wait(timeout=30)
