"""Automatic exposure: the metering loop converges in a few frames, never saturates a beacon
once converged, and keeps to its bounds."""

import dataclasses

import numpy as np
import pytest

from autoland.constellation import load_constellation
from autoland.sensor.approach import GlidePath
from autoland.sensor.atmosphere import AtmosphereOptics
from autoland.sensor.camera import SWIR_640
from autoland.sensor.exposure import AutoExposure, Metering
from autoland.sensor.illumination import Illumination
from autoland.sensor.photomatrix import Photomatrix
from autoland.vision.detector import Detector

GLIDE = GlidePath()
CONS = load_constellation("paper-3")
FW = SWIR_640.full_well_e


def make(illumination="night", seed=0, power_w=None):
    pm = Photomatrix(SWIR_640, AtmosphereOptics(8000.0), Illumination.preset(illumination),
                     CONS, np.random.default_rng(seed), power_w=power_w)
    return pm, Detector(CONS, SWIR_640)


def fly(pm, det, ae, distances, roi=True, meter_detections=True, yaw_deg=0.0):
    """Frames along the glide path, each at the loop's exposure, each metered.

    The camera sways by up to a metre sideways so that the beacons' images wander over the
    pixel grid (their peak pixel then holds 20-35 % of their light). Returns per frame
    (exposure, frame, detections, ideal exposure).
    """
    out = []
    for i, d in enumerate(distances):
        pose = GLIDE.camera_pose(d, lateral_m=np.sin(1.7 * i), yaw_deg=yaw_deg)
        pred = pm.beacon_signals(pose).uv_px
        t = ae.exposure_s
        fr = pm.render(pose, roi=pred if roi else None, exposure_s=t)
        dets = det.detect(fr, predicted_px=pred if roi else None)
        ae.update(fr, dets if meter_detections else None)
        out.append((t, fr, dets, pm.expected_exposure(pose, peak_fill=ae.target_fill)))
    return out


def beacon_peak_e(fr):
    """Brightest pixel of the frame's windows above the black level [e⁻]."""
    return (float(fr.windows.max()) - fr.offset_dn) * fr.gain_e_per_dn


@pytest.mark.slow
@pytest.mark.parametrize("illumination,distance_m,start_s,roi", [
    ("night", 600.0, SWIR_640.min_exposure_s, True),  # 20× too short
    ("night", 300.0, SWIR_640.exposure_s, True),      # 250× too long: every beacon saturated
    ("day", 2000.0, SWIR_640.exposure_s, False),      # 20× too long: the background saturated
])
def test_converges_in_a_few_frames(illumination, distance_m, start_s, roi):
    # Converged = within 5 % of the exposure the expected scene calls for at the same target:
    # the loop meters the fitted flux (≈ 1/SNR, < 1 % here), takes the largest of each
    # beacon's peak + background where the ideal adds the largest of each (≤ 2 % apart for
    # these three beacons), and the camera moves 0.5 m a frame.
    pm, det = make(illumination)
    ae = AutoExposure(SWIR_640, initial_exposure_s=start_s)
    frames = fly(pm, det, ae, distance_m - 0.5 * np.arange(8), roi=roi)
    ratio = np.array([t / ideal for t, _, _, ideal in frames])
    assert abs(ratio[0] - 1) > 0.5  # it did start far off
    assert np.all(np.abs(ratio[4:] - 1) < 0.05), ratio


@pytest.mark.parametrize("illumination", ["night", "day"])
def test_never_saturates_a_beacon_once_converged(illumination):
    # Three stretches of a tracked approach at 1 m a frame (25 m/s at 25 Hz); the loop keeps
    # its state across the jumps between stretches. From the fifth frame of each stretch no
    # beacon pixel may saturate, and the brightest must use the range the target leaves it:
    # 0.7 of the well at the most concentrating phase, so 0.40-0.70 of it over the phases
    # (peak fractions 0.20-0.35 at σ_psf = 0.6 px), ±5 % for shot noise and range closure.
    pm, det = make(illumination, seed=1)
    ae = AutoExposure(SWIR_640)
    sat_dn = SWIR_640.adc_max_dn - int(np.ceil(2 * SWIR_640.read_noise_e
                                               / SWIR_640.gain_e_per_dn))
    fill = []
    for start in (1500.0, 400.0, 120.0):
        for t, fr, dets, _ in fly(pm, det, ae, start - np.arange(16))[4:]:
            assert dets.found.all() and not dets.saturated.any(), (start, t)
            assert fr.windows.max() < sat_dn
            fill.append(beacon_peak_e(fr) / FW)
    lo = ae.target_fill * SWIR_640.peak_fraction_worst / SWIR_640.peak_fraction_best
    assert 0.95 * lo < min(fill) and max(fill) < 1.05 * ae.target_fill, (min(fill), max(fill))


def test_meters_the_frame_without_detections():
    # Tracking windows metered by themselves (no detector): from 250× too long it must be out
    # of saturation within three frames, and it stays there; reading the peak pixel as if it
    # were at the worst phase makes it conservative: between 0.5 and 1.05 of the ideal.
    pm, det = make("night", seed=2)
    ae = AutoExposure(SWIR_640)
    frames = fly(pm, det, ae, 300.0 - 0.5 * np.arange(10), meter_detections=False)
    for t, fr, dets, ideal in frames[3:]:
        assert not dets.saturated.any() and fr.windows.max() < SWIR_640.adc_max_dn
        assert 0.5 < t / ideal < 1.05, t / ideal
    assert ae.last.source == "frame"


def test_respects_its_bounds():
    # The camera's shortest exposure is a floor even when a beacon would want less.
    pm, det = make("night", power_w=1000.0)
    ae = AutoExposure(SWIR_640, min_exposure_s=2e-5)
    frames = fly(pm, det, ae, 300.0 - np.arange(5))
    assert frames[-1][3] < 2e-5 and ae.exposure_s == 2e-5
    assert all(t >= 2e-5 for t, *_ in frames)
    # Nothing in view: it opens up by ×8 a frame to the longest exposure and stays there.
    pm, det = make("night")
    ae = AutoExposure(SWIR_640, initial_exposure_s=1e-5)
    frames = fly(pm, det, ae, 1500.0 - np.arange(6), roi=False, yaw_deg=90.0)
    assert [t for t, *_ in frames[:3]] == pytest.approx([1e-5, 8e-5, 6.4e-4])
    assert all(t == SWIR_640.exposure_s for t, *_ in frames[3:])
    # A lower ceiling holds against a faint beacon that would want more.
    pm, det = make("night")
    ae = AutoExposure(SWIR_640, max_exposure_s=3e-5, initial_exposure_s=1e-5)
    frames = fly(pm, det, ae, 2500.0 - np.arange(4))
    assert frames[-1][3] > 3e-5 and ae.exposure_s == 3e-5


def test_control_law_and_validation():
    ae = AutoExposure(SWIR_640, initial_exposure_s=1e-4)
    # Linear sensor: a peak at 35 % of the well doubles the exposure to reach 70 %.
    m = Metering(1e-4, 0.35 * FW, 0.01 * FW, False, "beacons", 3)
    assert ae.next_exposure(m) == pytest.approx(2e-4)
    # The background bound, the saturation cut and the bounds.
    assert ae.next_exposure(Metering(1e-4, 0.1 * FW, 0.25 * FW, False, "beacons", 3)) == (
        pytest.approx(2e-4))
    assert ae.next_exposure(Metering(1e-4, 0.8 * FW, 0.0, True, "beacons", 3)) <= 0.5e-4
    assert ae.next_exposure(Metering(1e-4, float("nan"), 0.0, False, "none")) == (
        pytest.approx(8e-4))
    assert ae.next_exposure(Metering(1e-3, float("nan"), 0.0, False, "none")) == (
        SWIR_640.exposure_s)
    for bad in ({"target_fill": 1.2}, {"min_exposure_s": 1e-2}, {"max_increase": 0.5}):
        with pytest.raises(ValueError):
            AutoExposure(SWIR_640, **bad)


def test_metering_loop_starts_at_the_cameras_exposure():
    cam = dataclasses.replace(SWIR_640, exposure_s=1e-3)
    assert AutoExposure(cam).exposure_s == 1e-3
