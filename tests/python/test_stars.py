"""Stars and in-band radiometry from Python: a scene dict with a "stars" block and a sensor band
renders the catalogue's stars, lists them in frame.l1, and their electrons add up in the image."""

import numpy as np

import celestim

# Boresight along +X of ICRS (RA 0°, Dec 0°, in Pisces): the camera's +Z onto the inertial +X.
ORIENTATION = [0.5, -0.5, 0.5, -0.5]  # [w, x, y, z]: camera x → −y, y → −z, z → +x


def star_job():
    scene = {
        "camera": {"resolution_px": [256, 256], "fov_deg": 20},
        "sensor": {"aperture_diameter_m": 0.02, "exposure_s": 0.1, "quantum_efficiency": 0.6,
                   "full_well_e": 1e9, "band": {"edges_nm": [400, 700]}},
        "stars": {"magnitude_limit": 6.5},
        "outputs": {"labels": ["l1"]},
    }
    geometry = {"samples": [{
        "camera": {"position_m": [0, 0, 0], "orientation": ORIENTATION},
        "bodies": [{"position_m": [1e9, 0, 0], "orientation": [1, 0, 0, 0]}],
        "sun": {"direction": [-1, 0, 0]},
    }]}
    bodies = [{"shape": {"sphere": {"radius_m": 1}}, "material": {"model": "lambert", "albedo": 0.3}}]
    return celestim.load_job(scene, geometry, bodies)


def test_stars_render_and_are_listed_with_their_electrons():
    job = star_job()
    assert job.scene["stars"]["magnitude_limit"] == 6.5
    assert "band" in job.scene["sensor"]
    frame = celestim.Renderer(job).render(0)
    stars = frame.l1["stars"]
    assert stars["in_field"] >= 3, stars
    assert np.isfinite(frame.radiance).all()
    listed = sum(s["electrons"] for s in stars["stars"] if not s["occluded"])
    in_image = float(frame.electrons.sum())
    # Stars at the edge lose part of their light: the image holds at most what is listed.
    assert 0.9 * listed < in_image <= 1.0001 * listed
    for s in stars["stars"]:
        assert s["v_mag"] <= 6.5 and s["id"]
