"""Adaptive sampling from Python: render.error_target in a scene dict refines the limb and the
terminator only, and Frame.stats says how many pixels it refined."""

import numpy as np

import celestim


def sphere_job(render):
    scene = {"camera": {"resolution_px": [96, 96], "fov_deg": 30}, "sun": {"irradiance_W_m2": 1000},
             "render": render}
    geometry = {"samples": [{
        "camera": {"position_m": [0, 0, -5], "orientation": [1, 0, 0, 0]},
        "bodies": [{"position_m": [0, 0, 0], "orientation": [1, 0, 0, 0]}],
        "sun": {"direction": [0.8660254, 0, -0.5]},
    }]}
    bodies = [{"shape": {"sphere": {"radius_m": 1}}, "material": {"model": "lambert", "albedo": 0.3}}]
    return celestim.load_job(scene, geometry, bodies)


def test_error_target_refines_a_few_pixels_and_matches_uniform_sampling():
    adaptive = celestim.Renderer(sphere_job({"error_target": {"relative": 0.05}})).render(0)
    uniform = celestim.Renderer(sphere_job({"samples_per_pixel": 64})).render(0)
    stats = adaptive.stats
    assert 0 < stats["refined_pixels"] < stats["hit_pixels"] / 2
    assert stats["primary_rays"] < uniform.stats["primary_rays"] / 4
    difference = np.abs(adaptive.radiance - uniform.radiance)
    assert difference.mean() < 0.01 * uniform.radiance.max()
