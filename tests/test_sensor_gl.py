"""Rendered (pyrender/EGL) scene path against the analytic path.

Without pyrender or a headless OpenGL driver these tests skip on a bare machine and fail in CI
(tests/conftest.py, ``need``).
"""

import importlib.util
import math
import os

import numpy as np
import pytest

from autoland.constellation import load_constellation
from autoland.frames import CameraMount, project_points
from autoland.sensor import (
    SWIR_640,
    AtmosphereOptics,
    GlidePath,
    Illumination,
    Photomatrix,
)
from autoland.vision import Detector


@pytest.fixture(scope="module")
def renderer(need):
    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    need(importlib.util.find_spec("pyrender") is not None,
         "pyrender is not installed (pip install -e '.[render]')")
    from autoland.sensor.gl import SceneRenderer

    try:
        r = SceneRenderer(SWIR_640, load_constellation())
    except Exception as exc:  # no EGL driver on this machine
        need(False, f"no headless OpenGL: {exc}")
    yield r
    r.close()


# The test geometry: a camera looking 4° below the nose, which puts the aim point at the image
# centre on the 3° path. With the default airframe's 0° mount the beacons sit 115 px below the
# centre, where the renderer's depth test reports the two far ones occluded at 2500 m.
GLIDE = GlidePath(mount=CameraMount(position_body_m=(1.0, 0.0, 0.0), pitch_rad=math.radians(-4.0)))


def photomatrix(visibility=5000.0, seed=0):
    return Photomatrix(SWIR_640, AtmosphereOptics(visibility), Illumination.preset("day"),
                       load_constellation(), np.random.default_rng(seed))


@pytest.mark.slow
def test_gl_camera_matches_the_projection(renderer):
    # The emissive beacon lamps of the visible view sit where frames.project_points puts
    # them (1 px: the lamp is a 0.6 m sphere, rasterised).
    pose = GLIDE.camera_pose(300.0)
    img = renderer.render_visible(pose).astype(float)
    uv, _ = project_points(load_constellation().positions_m, pose, SWIR_640.camera_matrix())
    red = (img[..., 0] > 200) & (img[..., 1] < 120)
    for u, v in uv:
        iu, iv = int(round(u)), int(round(v))
        win = red[iv - 4:iv + 5, iu - 4:iu + 5]
        assert win.any()
        rr, cc = np.nonzero(win)
        assert abs(cc.mean() - 4 - (u - iu)) < 1.0 and abs(rr.mean() - 4 - (v - iv)) < 1.0


def test_gl_background_agrees_with_the_analytic_scene(renderer):
    # Same runway, ground and air light: away from the markings, hangars and ridge the two
    # background maps agree to 1 % (the analytic map is bilinear on an 8 px grid).
    pm = photomatrix()
    pose = GLIDE.camera_pose(1000.0)
    gl = renderer.background_rate(pm, pose)
    ana = pm.background_rate_map(pose)
    assert np.median(gl / ana) == pytest.approx(1.0, abs=0.01)
    assert np.mean(np.abs(gl / ana - 1) < 0.02) > 0.9


@pytest.mark.parametrize("distance", [2500.0, 800.0])
def test_both_paths_agree_on_each_beacon_signal(renderer, distance):
    # Issue: within 5 %. Measured flux (detector fit) averaged over 12 frames per path; the
    # statistical error of the mean at these SNRs is < 1 %.
    pose = GLIDE.camera_pose(distance)
    pm_a, pm_g = photomatrix(seed=1), photomatrix(seed=2)
    t = pm_a.expected_exposure(pose)
    bg = renderer.background_rate(pm_g, pose)
    occ = renderer.occluded(pose)
    assert not occ.any()
    det = Detector(load_constellation(), SWIR_640)
    flux_a, flux_g = [], []
    for _ in range(12):
        fa = pm_a.render(pose, exposure_s=t)
        fg = pm_g.render(pose, exposure_s=t, background_rate_e_s=bg, occluded=occ)
        da = det.detect(fa, predicted_px=fa.truth.uv_px)
        dg = det.detect(fg, predicted_px=fg.truth.uv_px)
        assert da.found.all() and dg.found.all()
        flux_a.append(da.flux_e)
        flux_g.append(dg.flux_e)
    ratio = np.mean(flux_g, axis=0) / np.mean(flux_a, axis=0)
    assert np.all(np.abs(ratio - 1) < 0.05), ratio


def test_hangar_hides_a_beacon(renderer):
    # Low on the left of the field, the hangar at X = 240, Z = −90 stands between the camera
    # and M1 (X = 300, Z = −20).
    from autoland.frames import CameraPose

    target = np.array([300.0, 0.5, -20.0])
    cam_pos = np.array([180.0, 3.0, -160.0])
    fwd = (target - cam_pos) / np.linalg.norm(target - cam_pos)
    right = np.cross(fwd, [0, 1, 0])
    right /= np.linalg.norm(right)
    up = np.cross(right, fwd)
    pose = CameraPose(cam_pos, np.array([fwd, up, right]))
    occ = renderer.occluded(pose)
    assert occ[0]
    pm = photomatrix()
    fr = pm.render(pose, background_rate_e_s=renderer.background_rate(pm, pose), occluded=occ)
    assert fr.truth.signal_e[0] == 0 and not fr.truth.in_view[0]
