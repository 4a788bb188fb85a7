# Copyright 2026 celestim authors
# SPDX-License-Identifier: MIT
"""Every bad input of the CLI's tests raises in Python with the message the CLI prints, as
ValueError (ConfigError naming file, field and value) or FileNotFoundError."""
import json

import pytest

import celestim
from conftest import BODY, GEOMETRY, SCENE, TETRAHEDRON, run_cli

SCENE_TEXT = json.dumps(SCENE)
GEOMETRY_TEXT = json.dumps(GEOMETRY)
BODY_TEXT = json.dumps(BODY)


def edit(text, old, new):
    assert old in text, f"case edit {old!r} does not apply"
    return text.replace(old, new, 1)


# (name, scene, geometry, body, mesh, message) as in the CLI's bad-input tests.
CASES = [
    ("missing_field", '{"image": {}}', GEOMETRY_TEXT, BODY_TEXT, TETRAHEDRON,
     "scene.json: /camera: missing required field"),
    ("wrong_type", edit(SCENE_TEXT, "20", '"20"'), GEOMETRY_TEXT, BODY_TEXT, TETRAHEDRON,
     "scene.json: /camera/fov_deg: expected a number"),
    ("nan", SCENE_TEXT, edit(GEOMETRY_TEXT, "[0, 0, -12]", "[0, NaN, -12]"), BODY_TEXT,
     TETRAHEDRON, "geometry.json: /samples/1/camera/position_m/1"),
    ("zero_norm_quaternion", SCENE_TEXT,
     edit(GEOMETRY_TEXT, '"orientation": [1, 0, 0, 0]}], "sun": {"direction": [0',
          '"orientation": [0, 0, 0, 0]}], "sun": {"direction": [0'), BODY_TEXT, TETRAHEDRON,
     "geometry.json: /samples/0/bodies/0/orientation: quaternion [w, x, y, z] has zero norm"),
    ("unknown_model", SCENE_TEXT, GEOMETRY_TEXT, edit(BODY_TEXT, "lambert", "lambertian"),
     TETRAHEDRON, "body.json: /material/model: unknown reflectance model"),
    ("missing_mesh", SCENE_TEXT, GEOMETRY_TEXT, BODY_TEXT, None,
     "body.json: /shape/file: mesh file not found"),
    ("out_of_range_index", SCENE_TEXT, GEOMETRY_TEXT, BODY_TEXT, TETRAHEDRON + "f 1 2 9\n",
     "mesh.obj: face 4 has vertex index 9 outside [1, 4]"),
    ("nan_vertex", SCENE_TEXT, GEOMETRY_TEXT, BODY_TEXT,
     edit(TETRAHEDRON, "v -1 1 -1", "v -1 nan -1"),
     "mesh.obj: line 3: vertex 2 (1-based 3) has a non-finite coordinate"),
    ("unknown_key", edit(SCENE_TEXT, '"fov_deg"', '"fov_deg": 20, "fovdeg"'), GEOMETRY_TEXT,
     BODY_TEXT, TETRAHEDRON, "scene.json: /camera/fovdeg: unknown field"),
    ("camera_inside_body", SCENE_TEXT,
     edit(GEOMETRY_TEXT, "[0, 0, -12]", "[0, 0, 0.1]"), BODY_TEXT, TETRAHEDRON,
     "geometry.json: sample 1: "),
]


def python_error(folder):
    """What Python raises for the files of `folder`, going as far as the CLI goes."""
    with pytest.raises(celestim.InputError) as caught:
        job = celestim.load_job(folder / "scene.json", folder / "geometry.json",
                                [folder / "body.json"])
        renderer = celestim.Renderer(job)
        for sample in range(job.num_samples):
            renderer.render(sample)
    return caught.value


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_python_raises_the_cli_message(case, tmp_path):
    name, scene, geometry, body, mesh, expected = case
    (tmp_path / "scene.json").write_text(scene)
    (tmp_path / "geometry.json").write_text(geometry)
    (tmp_path / "body.json").write_text(body)
    if mesh is not None:
        (tmp_path / "mesh.obj").write_text(mesh)
    code, cli_output = run_cli("render", "--scene", tmp_path / "scene.json", "--geometry",
                               tmp_path / "geometry.json", "--body", tmp_path / "body.json",
                               "-o", tmp_path / "out", check=False)
    assert code == 2, cli_output
    assert expected in cli_output
    error = python_error(tmp_path)
    assert isinstance(error, ValueError)
    message = str(error)
    assert expected in message
    assert message in cli_output, f"Python: {message}\nCLI: {cli_output}"


def test_config_error_carries_its_parts(tmp_path):
    (tmp_path / "scene.json").write_text(edit(SCENE_TEXT, "20", "-3"))
    with pytest.raises(celestim.ConfigError) as caught:
        celestim.load_job(tmp_path / "scene.json")
    assert caught.value.file == str(tmp_path / "scene.json")
    assert caught.value.json_path == "/camera/fov_deg"
    assert caught.value.value == "-3"


def test_a_missing_file_is_a_file_not_found_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="cannot open file"):
        celestim.load_job(tmp_path / "nowhere.json")
    with pytest.raises(FileNotFoundError, match="image file not found"):
        celestim.read_image(tmp_path / "nowhere.png")
    with pytest.raises(celestim.MissingFileError):
        celestim.load_job(SCENE, GEOMETRY, [tmp_path / "nowhere.obj"])


def test_a_dict_is_checked_as_a_file_is():
    with pytest.raises(celestim.ConfigError, match=r"scene \(dict\): /camera/fovdeg: unknown field"):
        celestim.load_job({"camera": {"resolution_px": [8, 8], "fov_deg": 20, "fovdeg": 1}})
    with pytest.raises(ValueError, match="Out of range float"):
        celestim.load_job({"camera": {"resolution_px": [8, 8], "fov_deg": float("nan")}})


def test_noise_config_errors_match_the_cli(tetra_files, tmp_path):
    folder = tetra_files["dir"]
    run_cli("render", "--scene", tetra_files["scene"], "--geometry", tetra_files["geometry"],
            "--body", tetra_files["body"], "-o", folder / "out", "--quiet")
    (tmp_path / "bad.json").write_text('{"gaussian_blur": {"sigma": 1.0}}')
    code, cli_output = run_cli("noise", folder / "out" / "img", "-c", tmp_path / "bad.json",
                               "-o", tmp_path / "n", check=False)
    assert code == 2
    image = celestim.read_image(folder / "out" / "img" / "000000.png")
    with pytest.raises(celestim.ConfigError) as caught:
        celestim.apply_noise(image, tmp_path / "bad.json")
    assert "/gaussian_blur/sigma" in str(caught.value)
    assert str(caught.value) in cli_output
