"""The vision chain in the loop: frames of the real approach to pose fixes whose covariance
is honest, tracking after acquisition, and no fix (with a reason) when nothing is seen."""

import numpy as np
import pytest

from autoland import frames
from autoland.flight import ApproachStart, FlightModel, Runway, load_profile
from autoland.nav.vision import body_fix_from_camera
from autoland.rng import module_rngs, run_seed_sequence
from autoland.sim.vision import VisionConfig, VisionPipeline

PROFILE = load_profile("autoland-uav")


def _approach(distance_m, visibility_m, seed=2, n=60, fidelity="pixels"):
    m = FlightModel(PROFILE, Runway())
    m.reset(ApproachStart(distance_m=distance_m))
    m.apply(m.trim_controls)
    r = module_rngs(run_seed_sequence(seed))
    vp = VisionPipeline(VisionConfig(visibility_m=visibility_m, fidelity=fidelity),
                        PROFILE.mount, r["sensor"], r["vision"])
    out = []
    for _ in range(n):
        m.step(5)  # 24 Hz frames
        s = m.state()
        out.append((s, vp.process(s, (s.position_m, s.ypr_rad))))
    return vp, out


@pytest.mark.parametrize("fidelity", ["pixels", "analytic"])
@pytest.mark.parametrize("distance_m", [1500.0, 600.0])
def test_fixes_are_consistent_with_their_covariance(distance_m, fidelity):
    vp, out = _approach(distance_m, 2000.0, fidelity=fidelity)
    nees = []
    for s, res in out:
        assert res.has_fix, res.reason
        e = np.concatenate([res.body_position_m - s.position_m,
                            frames.wrap_angle(res.body_ypr_rad - s.ypr_rad)])
        nees.append(e @ np.linalg.solve(res.covariance, e))
    mean = float(np.mean(nees))
    # 6-DOF NEES averages 6 for an exact covariance; over 60 frames its mean has a chi-square
    # scatter of ±3·sqrt(2·6/60) ≈ ±1.3. The covariance must not be optimistic (≤ 7.3); it is
    # knowingly conservative (one noise figure, the faintest beacon's centroid bound, for all
    # beacons), measured at 2.3–2.9, so it must not be more than ~6× conservative (≥ 1).
    assert 1.0 <= mean <= 7.3, mean
    assert out[-1][1].mode == "tracking"


@pytest.mark.parametrize("distance_m", [1500.0, 600.0])
def test_analytic_fidelity_matches_the_pixel_path(distance_m):
    rms = {}
    for fidelity in ("pixels", "analytic"):
        _, out = _approach(distance_m, 2000.0, fidelity=fidelity)
        err = np.array([res.body_position_m - s.position_m for s, res in out])
        rms[fidelity] = np.sqrt((err**2).mean(axis=0))
    # Both are 60-frame samples: the RMS of each axis carries ±9 % (1/sqrt(2·60)) of scatter,
    # and the fits are 0.97–1.04 of the bound the analytic path draws from; 35 % margin.
    np.testing.assert_allclose(rms["analytic"], rms["pixels"], rtol=0.35)


def test_no_fix_with_a_reason_beyond_acquisition_range():
    vp, out = _approach(3500.0, 1000.0, n=5)
    for _, res in out:
        assert not res.has_fix and res.reason and res.mode == "acquisition"
    assert np.isnan(vp.first_fix_range_m)


@pytest.mark.slow
def test_body_covariance_matches_sampled_transform():
    mount = PROFILE.mount
    rng = np.random.default_rng(0)
    pos, ypr = np.array([-800.0, 45.0, 3.0]), np.radians([2.0, -3.0, 4.0])
    # A correlated covariance of the size pose fixes have (0.5–1 m, ~0.1°).
    a = rng.normal(size=(6, 6))
    corr = a @ a.T
    d = 1.0 / np.sqrt(np.diag(corr))
    sigma = np.array([1.0, 0.5, 0.5, 2e-3, 2e-3, 2e-3])
    cov = (corr * np.outer(d, d)) * np.outer(sigma, sigma)
    samples = rng.multivariate_normal(np.concatenate([pos, ypr]), cov, size=20000)
    body = []
    for x in samples:
        pose = frames.CameraPose(x[:3], frames.CAMFRD_FROM_CAMERA.T
                                 @ frames.dcm_from_euler(*x[3:]) @ frames.NED_FROM_RUNWAY)
        p, e = frames.body_pose_from_camera(pose, mount)
        body.append(np.concatenate([p, e]))
    sampled = np.cov(np.array(body).T)
    predicted = body_fix_from_camera(pos, ypr, cov, mount)[2]
    # 20000 samples: relative standard error of a variance ≈ sqrt(2/20000) = 1 %; 5 % margin.
    np.testing.assert_allclose(np.diag(predicted), np.diag(sampled), rtol=0.05)


def test_bad_configuration_is_refused():
    with pytest.raises(ValueError, match="visibility"):
        VisionConfig(visibility_m=0.0)
    with pytest.raises(ValueError, match="illumination"):
        VisionConfig(illumination="noon")


def _body_params(cam, mount):
    pose = frames.CameraPose(cam[:3], frames.CAMFRD_FROM_CAMERA.T
                             @ frames.dcm_from_euler(*cam[3:]) @ frames.NED_FROM_RUNWAY)
    p, e = frames.body_pose_from_camera(pose, mount)
    return np.concatenate([p, e])


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_body_fix_jacobian_matches_central_differences(seed):
    """The analytic Jacobian against central differences of the camera → body map, with a
    long lever arm and a skewed mount so that every block is exercised. Step 1e-6 rad: the
    differences' truncation error is ~h² ≈ 1e-12 and their rounding ~1e-16/h ≈ 1e-10 (times
    the 3 m lever), hence the 1e-8 tolerance."""
    rng = np.random.default_rng(seed)
    mount = frames.CameraMount((2.5, -0.4, 0.8), 0.05, -0.12, 0.03)
    cam = np.concatenate([rng.normal(size=3) * 300.0, rng.normal(size=3) * 0.4])
    jac_num = np.zeros((6, 6))
    for k in range(6):
        h = 1e-6
        plus, minus = cam.copy(), cam.copy()
        plus[k] += h
        minus[k] -= h
        d = _body_params(plus, mount) - _body_params(minus, mount)
        d[3:] = frames.wrap_angle(d[3:])
        jac_num[:, k] = d / (2.0 * h)
    for k in range(6):  # a unit covariance on one parameter reads out J e_k e_kᵀ Jᵀ
        cov = np.zeros((6, 6))
        cov[k, k] = 1.0
        pos, ypr, out = body_fix_from_camera(cam[:3], cam[3:], cov, mount)
        np.testing.assert_allclose(out, np.outer(jac_num[:, k], jac_num[:, k]), atol=1e-8)
    np.testing.assert_allclose(np.concatenate([pos, ypr]), _body_params(cam, mount), atol=1e-12)
