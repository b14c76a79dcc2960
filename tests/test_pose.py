"""Pose solver: checked against ground truth from frames.py, the CRLB and OpenCV.

Frames come from autoland.pose.envelope, which projects with frames.project_points (not the
solver's model). All randomness is seeded. Tolerances say where they come from.
"""

import numpy as np
import pytest

from autoland import frames
from autoland.constellation import load_constellation
from autoland.pose import REASONS, BatchPoseFix, crlb, model, prior_from_body, solve, solve_batch
from autoland.pose import envelope as env
from autoland.pose import opencv as pcv
from autoland.pose.solver import BEHIND, ILL_CONDITIONED, NAN_INPUT, OK, TOO_FEW
from autoland.sensor.approach import default_mount

MOUNT = default_mount()  # the default airframe's camera mount

K = env.DEFAULT_CAMERA_MATRIX
DEG = np.pi / 180.0


def beacons(name="paper-3"):
    return load_constellation(name).positions_m


def pos_err(params, truth):
    return np.linalg.norm(np.asarray(params)[..., :3] - truth[..., :3], axis=-1)


def att_err(params, truth):
    d = (np.asarray(params)[..., 3:] - truth[..., 3:] + np.pi) % (2 * np.pi) - np.pi
    return np.linalg.norm(d, axis=-1)


@pytest.fixture(scope="module")
def envelope_frames():
    """The documented envelope (50 m .. 4 km, offsets and attitude perturbations)."""
    return env.sample_frames(beacons(), np.random.default_rng(11), per_range=30, mount=MOUNT)


def frames_at(b, range_m, count, seed):
    e = env.Envelope(ranges_m=(range_m,))
    return env.sample_frames(b, np.random.default_rng(seed), per_range=count, envelope=e,
                             mount=MOUNT)


# --- the model is frames.py's -----------------------------------------------------------------


def test_model_matches_frames_projection_and_euler():
    rng = np.random.default_rng(3)
    b = beacons("runway-5")
    for _ in range(20):
        ypr = rng.uniform([-np.pi, -1.2, -np.pi], [np.pi, 1.2, np.pi])
        np.testing.assert_allclose(model.dcm_batch(ypr), frames.dcm_from_euler(*ypr),
                                   atol=1e-15)
        pos = rng.uniform([-3000, 5, -200], [-100, 200, 200])
        c = frames.CAMFRD_FROM_CAMERA.T @ frames.dcm_from_euler(*ypr) @ frames.NED_FROM_RUNWAY
        uv_ref, front = frames.project_points(b, frames.CameraPose(pos, c), K)
        uv, depth = model.project_pixels(np.concatenate([pos, ypr]), b, K)
        assert np.array_equal(depth > 1e-9, front)
        np.testing.assert_allclose(uv[front], uv_ref[front], rtol=0, atol=1e-9)
        np.testing.assert_allclose(model.ypr_from_camera_dcm(c), ypr, atol=1e-12)


def test_opencv_conversion_matches_frames():
    import cv2

    b = beacons("runway-5")
    fs = frames_at(b, 1000.0, 3, seed=4)
    for truth, uv in zip(fs.truth, fs.image_px, strict=True):
        rvec, tvec = pcv.cv_from_pose(truth)
        uv_cv, _ = cv2.projectPoints(b.reshape(-1, 1, 3), rvec, tvec, K, None)
        np.testing.assert_allclose(uv_cv.reshape(-1, 2), uv, atol=1e-8)
        np.testing.assert_allclose(pcv.pose_from_cv(rvec, tvec), truth, atol=1e-8)


# --- the paper's claims (noise-free) --------------------------------------------------------


def test_zero_approximation_within_5_percent_over_envelope(envelope_frames):
    fs = envelope_frames
    fix = solve_batch(fs.image_px, fs.beacons_m, K, steps=0)
    rel = pos_err(fix.zero_position_m, fs.truth) / fs.slant_range_m()
    assert fix.valid.all()
    # The seed paper's figures (docs/references.md, "Seed papers"): "never worse than 5 %",
    # "1..2 %" typically.
    assert rel.max() < 0.05
    assert np.median(rel) < 0.01


def test_one_step_cuts_error_50x_and_two_steps_reach_precision(envelope_frames):
    fs = envelope_frames
    r = fs.slant_range_m()
    e0 = pos_err(solve_batch(fs.image_px, fs.beacons_m, K, steps=0).params, fs.truth)
    f1 = solve_batch(fs.image_px, fs.beacons_m, K, steps=1)
    e1 = pos_err(f1.params, fs.truth)
    e2 = pos_err(solve_batch(fs.image_px, fs.beacons_m, K, steps=2).params, fs.truth)
    assert f1.valid.all()
    # At least 50×: from the zero approximation's worst 0.18 % of range (docs/pose.md) one
    # step then leaves < 4e-5 of range, < 1/25 of the 0.3 px CRLB (> 1e-3 of range here), which
    # adds < 0.1 % to the noisy RMS in quadrature: the one step is enough.
    assert np.min(e0 / e1) >= 50.0
    # Two steps: the quadratic convergence reaches 1e-8 of range, six decades below the
    # 0.3 px CRLB (> 1e-3 of range here); the remaining digits are finite-difference
    # round-off (Jacobian relative error ~1e-8).
    assert np.max(e2 / r) < 1e-8


def test_single_solve_equals_batch(envelope_frames):
    fs = envelope_frames
    sel = slice(0, None, 15)
    img = fs.noisy(0.3, np.random.default_rng(5))[sel]
    batch = solve_batch(img, fs.beacons_m, K)
    assert isinstance(batch, BatchPoseFix) and len(batch) == len(img)
    for i, uv in enumerate(img):
        one = solve(uv, fs.beacons_m, K)
        assert one.reason == batch.reason[i]
        # Same algorithm, different evaluation order of the finite differences: rounding at
        # the 1e-8 relative level of the Jacobian, i.e. < 1e-6 of range in the fix.
        scale = np.linalg.norm(fs.truth[sel][i, :3])
        np.testing.assert_allclose(one.position_m, batch.position_m[i], atol=1e-6 * scale)
        np.testing.assert_allclose(one.ypr_rad, batch.ypr_rad[i], atol=1e-8)
        # Covariances compared on the scale of sqrt(C_ii C_jj) (small off-diagonal terms
        # are differences of large ones): 1e-5, the Jacobian's rounding squared up.
        sd = np.sqrt(np.diag(batch.covariance[i]))
        assert np.max(np.abs(one.covariance - batch.covariance[i]) / np.outer(sd, sd)) < 1e-5


# --- efficiency against the Cramér–Rao bound ------------------------------------------------


def efficiency(b, range_m, draws, seed, noise=0.3):
    """RMS error / CRLB (position, attitude) over `draws` noisy copies of 4 geometries."""
    rng = np.random.default_rng(seed)
    fs = frames_at(b, range_m, 4, seed)
    truth = np.repeat(fs.truth, draws // 4, axis=0)
    img = np.repeat(fs.image_px, draws // 4, axis=0)
    img = img + noise * rng.standard_normal(img.shape)
    fix = solve_batch(img, b, K, noise_px=noise)
    bound = crlb(b, K, truth[:, :3], truth[:, 3:], noise)
    tp = np.trace(bound[:, :3, :3], axis1=1, axis2=2)
    ta = np.trace(bound[:, 3:, 3:], axis1=1, axis2=2)
    assert fix.valid.mean() > 0.99
    ok = fix.valid
    rp = np.sqrt(np.mean(pos_err(fix.params[ok], truth[ok]) ** 2 / tp[ok]))
    ra = np.sqrt(np.mean(att_err(fix.params[ok], truth[ok]) ** 2 / ta[ok]))
    return rp, ra


# Sampling error of an RMS ratio from N draws is ≈ 1/sqrt(2N) for the dominant direction:
# 4000 draws -> 1.1 %, so the 1.05 limit sits ~4.5 sigma above an efficient 1.00 and the
# 1.10 limit ~9 sigma. The limits: an efficient estimator (1.00, which Gauss–Newton from the
# zero approximation reaches to ~1 %: docs/pose.md, "Efficiency against the CRLB") plus that
# sampling margin; with three beacons the six equations have no redundancy, so the fix follows
# every pixel error through the equations' curvature, and the margin is doubled.
@pytest.mark.parametrize("range_m", [200.0, 700.0, 1500.0])
def test_three_beacons_reach_crlb(range_m):
    rp, ra = efficiency(beacons("paper-3"), range_m, 4000, seed=int(range_m))
    assert rp <= 1.10 and ra <= 1.10          # ≤ 1.1 × CRLB with three beacons (above)


@pytest.mark.parametrize("layout,range_m", [("runway-4", 400.0), ("runway-4", 1500.0),
                                            ("runway-5", 400.0), ("runway-5", 1500.0)])
def test_four_and_five_beacons_reach_crlb(layout, range_m):
    rp, ra = efficiency(beacons(layout), range_m, 4000, seed=int(range_m) + len(layout))
    assert rp <= 1.05 and ra <= 1.05          # ≤ 1.05 × CRLB with four or more (above)


@pytest.mark.parametrize("layout", ["paper-3", "runway-5"])
def test_no_worse_than_opencv_best_on_same_frames(layout):
    b = beacons(layout)
    rng = np.random.default_rng(21)
    fs = frames_at(b, 1000.0, 5, seed=22)
    truth = np.repeat(fs.truth, 60, axis=0)
    img = np.repeat(fs.image_px, 60, axis=0) + 0.3 * rng.standard_normal((300, len(b), 2))
    ours = pos_err(solve_batch(img, b, K).params, truth)
    best = np.inf
    for method in pcv.METHODS:
        if not pcv.applicable(method, b):
            continue
        # OpenCV gets the true pose as its prior (root choice / initial guess): its best case.
        sols = [pcv.solve_cv(method, uv, b, K, prior=t) for uv, t in zip(img, truth,
                                                                         strict=True)]
        if any(s is None for s in sols):
            continue
        best = min(best, np.sqrt(np.mean(pos_err(np.array(sols), truth) ** 2)))
    assert np.isfinite(best)
    # Same frames, so the comparison is paired: an ML solver and the best OpenCV one differ
    # by much less than the sampling error. 1 % covers one Newton step vs a converged LM.
    assert np.sqrt(np.mean(ours**2)) <= 1.01 * best


def test_crlb_matches_independent_jacobian():
    b = beacons("runway-4")
    fs = frames_at(b, 800.0, 1, seed=7)
    truth = fs.truth[0]
    sigma = 0.3

    def pixels(p):
        c = frames.CAMFRD_FROM_CAMERA.T @ frames.dcm_from_euler(*p[3:]) @ frames.NED_FROM_RUNWAY
        return frames.project_points(b, frames.CameraPose(p[:3], c), K)[0].ravel()

    steps = np.array([1e-3, 1e-3, 1e-3, 1e-7, 1e-7, 1e-7])
    jac = np.stack([(pixels(truth + s * e) - pixels(truth - s * e)) / (2 * s)
                    for s, e in zip(steps, np.eye(6), strict=True)], axis=1)
    ref = sigma**2 * np.linalg.inv(jac.T @ jac)
    got = crlb(b, K, truth[:3], truth[3:], sigma)
    # Central differences on both sides: agreement to ~1e-5 relative on the diagonal.
    np.testing.assert_allclose(np.diag(got), np.diag(ref), rtol=1e-5)
    np.testing.assert_allclose(crlb(b, K, truth[:3], truth[3:], 2 * sigma), 4 * got, rtol=1e-12)


def test_covariance_matches_crlb_at_the_fix():
    b = beacons("paper-3")
    fs = frames_at(b, 700.0, 1, seed=8)
    fix = solve(fs.image_px[0], b, K, noise_px=0.3)
    bound = crlb(b, K, fs.truth[0, :3], fs.truth[0, 3:], 0.3)
    # Jacobian at the start of the (converged) step vs at the truth: ~0.1 % apart.
    np.testing.assert_allclose(np.diag(fix.covariance), np.diag(bound), rtol=1e-2)


# --- tracking, mount, distortion -------------------------------------------------------------


def test_prior_serves_as_zero_approximation():
    b = beacons("paper-3")
    fs = frames_at(b, 1500.0, 3, seed=9)
    for truth, uv in zip(fs.truth, fs.image_px, strict=True):
        prior = truth + np.r_[0.01 * np.linalg.norm(truth[:3]) * np.array([1, -1, 1]) / 3**0.5,
                              0.2 * DEG, -0.2 * DEG, 0.3 * DEG]
        fix = solve(uv, b, K, prior=(prior[:3], prior[3:]), steps=2)
        assert fix.valid
        np.testing.assert_allclose(fix.zero_position_m, prior[:3])
        assert pos_err(fix.params, truth) < 1e-6 * np.linalg.norm(truth[:3])


def test_mount_gives_body_pose_and_body_prior():
    b = beacons("runway-5")
    fs = frames_at(b, 600.0, 2, seed=10)
    for k in range(len(fs)):
        fix = solve(fs.image_px[k], b, K, mount=MOUNT, steps=2)
        assert fix.valid
        np.testing.assert_allclose(fix.body_position_m, fs.body_position_m[k], atol=1e-5)
        np.testing.assert_allclose(fix.body_ypr_rad, fs.body_ypr_rad[k], atol=1e-9)
        prior = prior_from_body(fs.body_position_m[k], fs.body_ypr_rad[k], MOUNT)
        np.testing.assert_allclose(np.concatenate(prior), fs.truth[k], atol=1e-9)
    batch = solve_batch(fs.image_px, b, K, mount=MOUNT, steps=2)
    np.testing.assert_allclose(batch.body_position_m, fs.body_position_m, atol=1e-5)


def test_distortion_is_undistorted_first():
    import cv2

    b = beacons("runway-5")
    fs = frames_at(b, 800.0, 2, seed=12)
    dist = np.array([-0.2, 0.05, 0.001, -0.001, 0.0])
    for truth in fs.truth:
        rvec, tvec = pcv.cv_from_pose(truth)
        uv, _ = cv2.projectPoints(b.reshape(-1, 1, 3), rvec, tvec, K, dist)
        fix = solve(uv.reshape(-1, 2), b, K, dist_coeffs=dist, steps=2)
        plain = solve(uv.reshape(-1, 2), b, K, steps=2)
        assert fix.valid
        # Undistortion iterated to 1e-12: the fix is as exact as without distortion.
        assert pos_err(fix.params, truth) < 1e-6 * np.linalg.norm(truth[:3])
        assert pos_err(plain.params, truth) > 1e3 * pos_err(fix.params, truth)


# --- degenerate input: invalid with a reason, never an exception ----------------------------


def test_too_few_beacons():
    b = beacons("paper-3")
    fs = frames_at(b, 500.0, 1, seed=13)
    fix = solve(fs.image_px[0][:2], b[:2], K)
    assert not fix.valid and fix.reason == TOO_FEW and np.all(np.isnan(fix.position_m))
    assert solve_batch(fs.image_px[:, :2], b[:2], K).reason[0] == TOO_FEW


def test_nan_pixels():
    b = beacons("runway-4")
    fs = frames_at(b, 500.0, 3, seed=14)
    img = fs.image_px.copy()
    img[1, 2, 0] = np.nan
    fix = solve(img[1], b, K)
    assert not fix.valid and fix.reason == NAN_INPUT
    batch = solve_batch(img, b, K)
    assert list(batch.valid) == [True, False, True] and batch.reason[1] == NAN_INPUT
    assert solve(img[0], b, K, prior=np.full(6, np.nan)).reason == NAN_INPUT


def test_collinear_beacons():
    line = np.array([[0.0, 0.5, 0.0], [300.0, 0.5, 0.0], [620.0, 0.5, 0.0], [900, 0.5, 0.0]])
    pose = frames.camera_pose_from_body([-1000.0, 60.0, 30.0], [0, 0, 0], MOUNT)
    uv, _ = frames.project_points(line, pose, K)
    for n in (3, 4):
        fix = solve(uv[:n], line[:n], K)
        assert not fix.valid and fix.reason == ILL_CONDITIONED
        assert solve_batch(uv[None, :n], line[:n], K).reason[0] == ILL_CONDITIONED
    # Nearly collinear (1 mm off the line over 900 m): refused by the condition test.
    bent = line.copy()
    bent[2, 2] = 1e-3
    uv, _ = frames.project_points(bent, pose, K)
    fix = solve(uv[:3], bent[:3], K)
    assert not fix.valid and fix.reason in REASONS and fix.reason != OK


def behind_frame(b, seed):
    """Pixels of a pose with the last beacon behind the camera, projected through the centre
    (the collinearity equations hold with a negative depth)."""
    fs = frames_at(b, 700.0, 1, seed)
    truth = fs.truth[0].copy()
    truth[0] = b[-1, 0] + 50.0                 # camera past the last beacon, looking ahead
    truth[3] = 0.0
    yz, depth = model.image_yz(truth, b)
    assert depth[-1] < 0 < depth[:-1].min()
    return truth, frames.image_yz_to_pixel(yz, K)


def test_beacon_behind_camera():
    b = np.array([[300.0, 0.5, -20.0], [300.0, 0.5, 20.0], [620.0, 4.0, 0.0],
                  [900.0, 0.5, -20.0], [200.0, 8.0, 0.0]])
    truth, uv = behind_frame(b, seed=15)
    # Tracking: the prior is the truth, so the collinearity equations are satisfied exactly,
    # with beacon 5 behind the camera.
    fix = solve(uv, b, K, prior=truth)
    assert not fix.valid and fix.reason == BEHIND
    assert solve_batch(uv[None], b, K, prior=truth).reason[0] == BEHIND
    # First acquisition: no pose with every beacon in front explains the image.
    fix = solve(uv, b, K)
    assert not fix.valid and fix.reason != OK


def test_wrong_shapes_raise_value_error():
    b = beacons("paper-3")
    with pytest.raises(ValueError, match="image_px"):
        solve(np.zeros((3, 3)), b, K)
    with pytest.raises(ValueError, match="beacons_m"):
        solve(np.zeros((3, 2)), b[:2], K)
    with pytest.raises(ValueError, match="steps"):
        solve(np.zeros((3, 2)), b, K, steps=-1)


def test_no_silent_wrong_root_at_long_range():
    # Near-planar 4-beacon layout at 3 km: the second root (behind the beacons, looking back)
    # reprojects as well as the right one; the approach-side rule must still pick the right
    # one. "Wrong" = position error above 10x the CRLB sigma (a 10-sigma event if efficient).
    b = beacons("runway-4")
    rng = np.random.default_rng(23)
    fs = frames_at(b, 3000.0, 20, seed=24)
    truth = np.repeat(fs.truth, 50, axis=0)
    img = np.repeat(fs.image_px, 50, axis=0)
    img = img + 0.3 * rng.standard_normal(img.shape)
    fix = solve_batch(img, b, K)
    sp = np.sqrt(np.trace(crlb(b, K, truth[:, :3], truth[:, 3:], 0.3)[:, :3, :3],
                          axis1=1, axis2=2))
    wrong = fix.valid & (pos_err(fix.params, truth) > 10 * sp)
    assert wrong.sum() == 0


# --- the lean one-frame path (autoland/pose/_single.py) -------------------------------------


@pytest.mark.parametrize("layout", ["paper-3", "runway-4"])
def test_single_solve_equals_batch_through_damped_steps(layout, monkeypatch):
    # Poor priors (60 % of range, 0.15 rad per axis): some Gauss–Newton steps raise the cost
    # and are retried with Levenberg–Marquardt damping; the one-frame path must follow the
    # batched core through them.
    from autoland.pose import _single

    damped = []
    original = _single.damped_step
    monkeypatch.setattr(_single, "damped_step", lambda *a: damped.append(1) or original(*a))
    b = beacons(layout)
    fs = env.sample_frames(b, np.random.default_rng(41), per_range=4, mount=MOUNT)
    rng = np.random.default_rng(42)
    img = fs.noisy(0.3, rng)
    r = fs.slant_range_m()
    prior = fs.truth.copy()
    prior[:, :3] += 0.6 * r[:, None] * rng.standard_normal((len(r), 3)) / 3**0.5
    prior[:, 3:] += 0.15 * rng.standard_normal((len(r), 3))
    batch = solve_batch(img, b, K, prior=prior, steps=4)
    for i, (uv, p) in enumerate(zip(img, prior, strict=True)):
        one = solve(uv, b, K, prior=p, steps=4)
        assert one.reason == batch.reason[i]
        if one.valid:
            # as in test_single_solve_equals_batch: < 1e-6 of range
            np.testing.assert_allclose(one.position_m, batch.position_m[i], atol=1e-6 * r[i])
    assert damped                                     # the damping path was exercised


def test_single_solve_fields(envelope_frames):
    import inspect
    from dataclasses import FrozenInstanceError, fields, replace

    from autoland.pose import PoseFix
    from autoland.pose.solver import _pose_fix

    assert list(inspect.signature(_pose_fix).parameters) == [f.name for f in fields(PoseFix)]
    fs = envelope_frames
    for k in (0, len(fs) // 2, len(fs) - 1):
        for steps in (0, 1, 2):
            fix = solve(fs.image_px[k], fs.beacons_m, K, steps=steps)
            assert isinstance(fix, PoseFix) and fix.valid
            # The same object as the dataclass constructor builds, and still frozen.
            ref = PoseFix(**{f.name: getattr(fix, f.name) for f in fields(PoseFix)})
            assert vars(ref).keys() == vars(fix).keys()
            for f in fields(PoseFix):
                a, b_ = getattr(fix, f.name), getattr(ref, f.name)
                assert a is b_
            with pytest.raises(FrozenInstanceError):
                fix.reason = "x"
            assert replace(fix, reason="x").reason == "x" and "PoseFix(" in repr(fix)
            for name, shape in (("position_m", (3,)), ("ypr_rad", (3,)),
                                ("zero_position_m", (3,)), ("zero_ypr_rad", (3,)),
                                ("covariance", (6, 6)), ("camera_from_runway", (3, 3))):
                arr = getattr(fix, name)
                assert arr.shape == shape and arr.dtype == np.float64
                assert arr.flags.c_contiguous
            assert type(fix.chi2) is float and type(fix.residual_px) is float
            assert type(fix.condition) is float and type(fix.steps) is int
            # camera_from_runway is the DCM of the (wrapped) angles of the fix.
            np.testing.assert_allclose(fix.camera_from_runway,
                                       model.camera_from_runway(fix.ypr_rad), atol=1e-12)
            np.testing.assert_allclose(fix.covariance, fix.covariance.T, rtol=1e-6,
                                       atol=1e-12 * np.abs(fix.covariance).max())
            if steps == 0:                            # no step: the fix is the start
                np.testing.assert_array_equal(fix.params, np.concatenate(
                    [fix.zero_position_m, fix.zero_ypr_rad]))


def test_single_path_scalars_are_python_floats(envelope_frames):
    # Arithmetic on numpy scalars is several times slower than on floats: the scalar parts of
    # the one-frame path must not pick them up (from the cached tables or the zero
    # approximation).
    from autoland.pose import _single
    from autoland.pose.solver import _calibration

    fs = envelope_frames
    ctx = _single.context_for(np.ascontiguousarray(fs.beacons_m), K, _calibration)
    p = _single.zero_approximation_one(fs.image_px[3].tolist(), ctx)
    assert all(type(v) is float for v in p)
    cost, dmin, dcm = _single.trial(ctx, p, fs.image_px[3].tolist())
    assert type(cost) is float and type(dmin) is float and all(type(v) is float for v in dcm)
    for _, _, _, sep, q, mid, tr in ctx.lay.pairs:
        assert type(sep) is float and type(q) is float
        assert all(type(v) is float for v in mid + sum(tr, ()))
    assert all(type(v) is float for v in ctx.lay.centroid + sum(ctx.lay.beacons_ned, ()))
