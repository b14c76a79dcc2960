"""Detector: no-fix reasons, false-blob rejection, identification on a synthetic approach."""

import dataclasses

import numpy as np
import pytest

from autoland.constellation import Beacon, Constellation, load_constellation
from autoland.frames import CameraMount, CameraPose
from autoland.sensor.approach import GlidePath
from autoland.sensor.atmosphere import AtmosphereOptics
from autoland.sensor.camera import SWIR_640
from autoland.sensor.illumination import Illumination
from autoland.sensor.photomatrix import Distractor, Photomatrix
from autoland.vision.detector import Detector, DetectorConfig

# The test geometry: a camera looking 4° below the nose, which puts the aim point at the image
# centre on the 3° path (the thresholds below were set on it).
GLIDE = GlidePath(mount=CameraMount(position_body_m=(1.0, 0.0, 0.0), pitch_rad=np.radians(-4.0)))

# Lights that are not beacons: runway edge lights (1 % of a beacon), approach lights, apron and
# building floodlights, a sun glint on wet ground (extended, very bright).
EDGE = [Distractor((x, 0.3, z), 0.03, label="edge") for x in range(0, 601, 60) for z in (-15, 15)]
APPROACH = [Distractor((x, 1.0, 0.0), 0.05, label="approach") for x in range(-300, 0, 30)]
GLINT = [Distractor((150, 0, 40), 50.0, size_m=5.0, label="glint")]


def floodlights(scale):
    return [Distractor((200, 8, -150), 2.0 * scale, label="apron"),
            Distractor((350, 8, -150), 2.0 * scale, label="apron"),
            Distractor((500, 12, 160), 1.0 * scale, label="building")]


def approach_poses(d_from=4000.0, d_to=0.0, n=40):
    """A wavy approach: lateral offsets up to 60 m, yaw ±3°, roll ±8°, pitch 0–2°."""
    out = []
    for i, d in enumerate(np.linspace(d_from, d_to, n)):
        lat = 60 * np.sin(i / 7) * min(1.0, d / 1000 + 0.1)
        out.append(GLIDE.camera_pose(d, lateral_m=lat, yaw_deg=3 * np.sin(i / 5),
                                     roll_deg=8 * np.sin(i / 3), pitch_deg=1 + np.cos(i / 4)))
    return out


def correct(det, fr, tol_px=0.5):
    """Every beacon the detector claims is within tol of that beacon's true image."""
    claimed = np.flatnonzero(det.found)
    return all(fr.truth.in_view[j] and np.linalg.norm(det.uv_px[j] - fr.truth.uv_px[j]) < tol_px
               for j in claimed)


def make(cons="paper-3", visibility=8000.0, illumination="day", distractors=(), seed=0, **cam):
    camera = dataclasses.replace(SWIR_640, **cam)
    c = load_constellation(cons) if isinstance(cons, str) else cons
    pm = Photomatrix(camera, AtmosphereOptics(visibility), Illumination.preset(illumination), c,
                     np.random.default_rng(seed), distractors=distractors)
    return pm, Detector(c, camera)


def test_zero_visibility_gives_no_fix_and_a_reason():
    pm, det = make(visibility=0.0)
    pose = GLIDE.camera_pose(1500.0)
    d = det.detect(pm.render(pose, exposure_s=pm.expected_exposure(pose)))
    assert not d.has_fix and "no blob" in d.reason
    assert not d.found.any()


def test_no_beacon_in_view_gives_no_fix():
    pm, det = make()
    pose = GLIDE.camera_pose(1500.0, yaw_deg=90.0)  # looking across the field
    fr = pm.render(pose)
    assert not fr.truth.in_view.any()
    d = det.detect(fr)
    assert not d.has_fix and d.reason
    d = det.detect(pm.render(pose, roi=[[100.0, 100.0]] * 3), predicted_px=np.full((3, 2), 100.0))
    assert not d.has_fix and d.reason


def test_all_saturated_gives_no_fix():
    pm, det = make(illumination="night")
    pose = GLIDE.camera_pose(300.0)
    fr = pm.render(pose, exposure_s=2e-3)  # 300× the automatic exposure
    d = det.detect(fr)
    assert d.found.sum() == 3 and d.saturated.all()
    assert not d.has_fix and "saturated" in d.reason
    # The wing fit still centres saturated images to a fraction of a pixel.
    assert np.max(np.linalg.norm(d.uv_px - fr.truth.uv_px, axis=1)) < 0.3


def test_hot_pixels_are_rejected():
    # A dark frame with many hot pixels (night, beacons out of view) gives no candidate.
    pm, det = make(illumination="night", hot_pixel_fraction=1e-3, hot_pixel_factor=300.0)
    pose = GLIDE.camera_pose(1500.0, yaw_deg=90.0)
    d = det.detect(pm.render(pose, exposure_s=2e-3))
    n_hot = len(pm.hot_pixels_vu)
    assert n_hot > 200 and not d.has_fix
    candidates = [b for b in d.blobs if not b.rejected]
    hot = [b for b in d.blobs if b.rejected.startswith("hot pixel")]
    # Faint hot pixels (≲ 10σ) cannot be told from a faint source by shape (the neighbour test
    # decides between 0 and r₀ × peak against the noise), nor can adjacent hot pairs: allow
    # 1 % of the hot pixels through, and no fix.
    assert len(candidates) <= 0.01 * n_hot
    assert len(hot) >= 0.95 * len(d.blobs)


def test_sun_glint_is_rejected_as_extended():
    # A glint off a puddle (1 m, 20 W/sr in band) near the beacons' line of sight.
    pm, det = make(distractors=[Distractor((250, 0, 10), 20.0, size_m=1.0, label="glint")])
    pose = GLIDE.camera_pose(600.0)
    fr = pm.render(pose, exposure_s=pm.expected_exposure(pose))
    d = det.detect(fr)
    assert d.has_fix and correct(det.detect(fr), fr)
    glint_uv = fr.distractor_uv_px[0]
    near = [b for b in d.blobs if abs(b.peak_u_px - glint_uv[0]) < 4
            and abs(b.peak_v_px - glint_uv[1]) < 4]
    assert near and all(b.rejected for b in near)


@pytest.mark.slow
def test_detection_probability_at_the_acquisition_snr():
    # The power law's SNR of 15 must be detectable: the docstring of autoland.sensor.power
    # argues P > 0.97 for the 5σ threshold at the worst phase; 120 full frames, need ≥ 0.95
    # (binomial 2σ below 0.97 with n = 120 is 0.94).
    cam = dataclasses.replace(SWIR_640, hot_pixel_fraction=0.0)
    cons = Constellation("one", (Beacon("B", np.zeros(3), {"power_w": 1.0}),))
    pm = Photomatrix(cam, AtmosphereOptics(np.inf), Illumination.preset("night"), cons,
                     np.random.default_rng(9))
    lo, hi = 10.0, 1e6
    for _ in range(60):
        r = np.sqrt(lo * hi)
        snr = pm.beacon_signals(CameraPose(np.array([-r, 0.0, 0.0]), np.eye(3))).snr[0]
        lo, hi = (r, hi) if snr > 15.0 else (lo, r)
    rng = np.random.default_rng(10)
    det = Detector(cons, cam, DetectorConfig(min_beacons=1))
    hits = 0
    n = 120
    for _ in range(n):
        dz = rng.uniform(-0.5, 0.5, 2) * r / cam.focal_length_px
        fr = pm.render(CameraPose(np.array([-r, dz[0], dz[1]]), np.eye(3)))
        d = det.detect(fr, predicted_px=fr.truth.uv_px)
        hits += bool(d.found[0])
    assert hits / n >= 0.95


@pytest.mark.slow
@pytest.mark.parametrize("cons", ["paper-3", "runway-5"])
def test_tracking_identification_right_on_every_frame_with_distractors(cons):
    # Tracking with the navigation prediction (truth + 1 px noise) among bright distractors
    # (floodlights as bright as the beacons): the identification must be right on every frame.
    dist = EDGE + APPROACH + GLINT + floodlights(1.0)
    pm, det = make(cons, distractors=dist, seed=1)
    rng = np.random.default_rng(2)
    n_fix = 0
    poses = approach_poses()
    for pose in poses:
        t = pm.expected_exposure(pose)
        fr = pm.render(pose, exposure_s=t)
        pred = fr.truth.uv_px + rng.normal(0, 1.0, fr.truth.uv_px.shape)
        pred[~fr.truth.in_view] = np.nan
        d = det.detect(fr, predicted_px=pred)
        assert correct(d, fr), (pose.position_m, d.uv_px, fr.truth.uv_px)
        n_fix += d.has_fix
    assert n_fix == len(poses)


def test_acquisition_with_modulated_beacons_right_on_every_frame():
    # Beacons blinking at half the frame rate: each on-frame minus the next (off) frame
    # cancels the steady distractors and the background; the aircraft moves 0.5 m between.
    mod = load_constellation("paper-3")
    beacons = tuple(dataclasses.replace(b, properties={**b.properties,
                                                       "modulation_hz": 30.0})
                    for b in mod.beacons)
    cons = dataclasses.replace(mod, beacons=beacons)
    dist = EDGE + APPROACH + GLINT + floodlights(1.0)
    pm, det = make(cons, distractors=dist, seed=3)
    for i, d_m in enumerate(np.linspace(4000.0, 800.0, 12)):
        lat = 40 * np.sin(i)
        pose_on = GLIDE.camera_pose(d_m, lateral_m=lat, roll_deg=5 * np.sin(i))
        pose_off = GLIDE.camera_pose(d_m - 0.5, lateral_m=lat, roll_deg=5 * np.sin(i))
        t = pm.expected_exposure(pose_on)
        on = pm.render(pose_on, exposure_s=t, time_s=2 * i / 60)
        off = pm.render(pose_off, exposure_s=t, time_s=(2 * i + 1) / 60)
        assert on.truth.on.all() and not off.truth.on.any()
        d = det.detect(on, reference=off)
        assert d.has_fix and correct(d, on), (d_m, d.reason)


@pytest.mark.slow
@pytest.mark.parametrize("cons,min_rate", [("paper-3", 0.8), ("runway-5", 0.9)])
def test_geometry_only_acquisition_is_never_wrong(cons, min_rate):
    # Without prediction or modulation the constellation geometry over the approach corridor
    # decides. Among ordinary lights (floodlights a tenth of a beacon) it must never claim a
    # wrong fix; it may decline (ambiguous) on some frames: rate ≥ min_rate (5 beacons give
    # inliers, 3 do not).
    dist = EDGE + APPROACH + GLINT + floodlights(0.15)
    pm, det = make(cons, distractors=dist, seed=4)
    fixes = 0
    poses = approach_poses()
    for pose in poses:
        fr = pm.render(pose, exposure_s=pm.expected_exposure(pose))
        d = det.detect(fr)
        if d.has_fix:
            assert correct(d, fr), (pose.position_m, d.blob_index)
            fixes += 1
        else:
            assert d.reason
    assert fixes / len(poses) >= min_rate


def test_bright_distractors_make_three_beacon_acquisition_decline_not_guess():
    # Floodlights as bright as the beacons: three beacons cannot be told apart by geometry
    # alone; the detector says so instead of guessing.
    pm, det = make("paper-3", distractors=EDGE + APPROACH + floodlights(1.0), seed=5)
    wrong = 0
    for pose in approach_poses(n=15):
        fr = pm.render(pose, exposure_s=pm.expected_exposure(pose))
        d = det.detect(fr)
        wrong += d.has_fix and not correct(d, fr)
    assert wrong == 0


def test_reference_frame_must_match():
    pm, det = make()
    pose = GLIDE.camera_pose(1000.0)
    full = pm.render(pose)
    roi = pm.render(pose, roi=full.truth.uv_px)
    with pytest.raises(ValueError, match="same windows"):
        det.detect(full, reference=roi)


def _frame_fields(fr):
    return dict(gain_e_per_dn=fr.gain_e_per_dn, offset_dn=fr.offset_dn,
                adc_max_dn=fr.adc_max_dn, read_noise_e=fr.read_noise_e)


def test_a_camera_frame_without_simulator_truth_gives_the_same_detections():
    # The detector reads only the pixel windows and the conversion figures: a plain
    # CameraFrame of the same pixels must give exactly what the photomatrix frame gives, for a
    # full frame, tracking windows and a modulated reference.
    from autoland.vision.frame import CameraFrame, ImageFrame

    pm, det = make("paper-3", distractors=EDGE + floodlights(0.15), seed=6)
    pose = GLIDE.camera_pose(1200.0, lateral_m=20.0, roll_deg=3.0)
    full = pm.render(pose, exposure_s=pm.expected_exposure(pose))
    roi = full.truth.uv_px + 0.4
    win = pm.render(pose, roi=roi, exposure_s=pm.expected_exposure(pose))
    ref = pm.render(pose, roi=roi, exposure_s=pm.expected_exposure(pose))
    assert isinstance(full, ImageFrame)
    plain_full = CameraFrame.from_image(full.image, **_frame_fields(full))
    plain_win = CameraFrame(win.windows.copy(), win.origins_px.copy(), **_frame_fields(win))
    plain_ref = CameraFrame(ref.windows.copy(), ref.origins_px.copy(), **_frame_fields(ref))
    pairs = [(det.detect(full), det.detect(plain_full)),
             (det.detect(win, predicted_px=roi), det.detect(plain_win, predicted_px=roi)),
             (det.detect(win, predicted_px=roi, reference=ref),
              det.detect(plain_win, predicted_px=roi, reference=plain_ref))]
    assert pairs[0][0].has_fix and pairs[1][0].has_fix
    for a, b in pairs:
        np.testing.assert_array_equal(a.found, b.found)
        np.testing.assert_array_equal(a.uv_px, b.uv_px)
        assert a.reason == b.reason and repr(a.blobs) == repr(b.blobs)
    # And one pixel changed changes the result: the comparison can fail.
    bumped = plain_full.windows.copy()
    j = int(np.flatnonzero(pairs[0][0].found)[0])
    u, v = np.rint(pairs[0][0].uv_px[j]).astype(int)
    bumped[0, v, u + 1] += 200
    moved = det.detect(CameraFrame(bumped, plain_full.origins_px, **_frame_fields(full)))
    assert not np.array_equal(moved.uv_px[j], pairs[0][0].uv_px[j])


def test_camera_frame_refuses_what_the_detector_cannot_read():
    from autoland.vision.frame import CameraFrame

    with pytest.raises(ValueError, match="uint16"):
        CameraFrame.from_image(np.zeros((4, 4)), 1.0, 10, 4095, 2.0)
    with pytest.raises(ValueError, match="origins_px"):
        CameraFrame(np.zeros((2, 3, 3), np.uint16), np.zeros((1, 2)), 1.0, 10, 4095, 2.0)
    with pytest.raises(ValueError, match="gain"):
        CameraFrame.from_image(np.zeros((4, 4), np.uint16), 0.0, 10, 4095, 2.0)

