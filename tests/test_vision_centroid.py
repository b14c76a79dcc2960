"""Sub-pixel centroids: bias and random error against published figures and the Cramér–Rao bound.

Published figures: docs/references.md, "Centroiding point sources".
"""

import dataclasses

import numpy as np
import pytest

from autoland.constellation import Beacon, Constellation
from autoland.frames import CameraPose
from autoland.sensor.atmosphere import AtmosphereOptics
from autoland.sensor.camera import SWIR_640, pixel_integrated_gaussian
from autoland.sensor.illumination import Illumination
from autoland.sensor.photomatrix import Photomatrix
from autoland.vision.centroid import (
    centroid_cog,
    centroid_crlb_px,
    centroid_crlb_px_batch,
    centroid_gauss,
    centroid_parabola,
)
from autoland.vision.detector import Detector, DetectorConfig


def spot(sigma, u, v=3.0, m=7, flux=1e5):
    idx = np.arange(m, dtype=float)
    return flux * np.outer(pixel_integrated_gaussian(idx, v, sigma),
                           pixel_integrated_gaussian(idx, u, sigma))


def worst_bias(method, sigma, half):
    worst = 0.0
    for ph in np.linspace(-0.5, 0.5, 21):
        img = spot(sigma, 3.0 + ph)
        c = 3
        win = img[c - half:c + half + 1, c - half:c + half + 1][None]
        o = c - half
        if method == "cog":
            u = centroid_cog(win, [o], [o])[0][0]
        elif method == "parabola":
            u = centroid_parabola(win, [o], [o])[0][0]
        else:
            u = centroid_gauss(win, [o], [o], sigma, win + 2500.0,
                               init_uv=[[3.0, 3.0]])["u"][0]
        worst = max(worst, abs(u - (3.0 + ph)))
    return worst


def test_centre_of_gravity_bias_as_in_reference():
    # docs/references.md, "Centroiding point sources": 5×5 window, σ 0.25 px → 0.09 px;
    # σ 0.5 → 0.002; 3×3 window biased 0.12–0.37 px for σ ≥ 0.7.
    # Tolerances ±15 % of the quoted figure (the sheet rounds).
    assert worst_bias("cog", 0.25, 2) == pytest.approx(0.09, rel=0.15)
    assert worst_bias("cog", 0.5, 2) < 0.004
    assert 0.10 < worst_bias("cog", 1.0, 1) < 0.37


@pytest.mark.slow
def test_log_parabola_and_fit_bias():
    # docs/references.md (same section): 3-point log-parabola ≤ 0.001 px biased for σ ≥ 0.7
    # (we allow 0.002).
    assert worst_bias("parabola", 0.8, 3) < 0.002
    # The pixel-integrated fit has the model of the data: no bias even when undersampled.
    for s in (0.25, 0.6, 1.2):
        assert worst_bias("gauss", s, 3) < 1e-4


def test_fit_random_error_follows_the_cramer_rao_bound():
    # Monte Carlo of the fit on Poisson + read noise, 400 trials per level: the RMS error is
    # estimated to ±7 % (χ² with 400 dof, 2σ); an efficient estimator sits at the bound, so
    # the stated factor is [0.85, 1.25] (wider above for the low-SNR level).
    rng = np.random.default_rng(11)
    s, bg, read = 0.6, 200.0, 50.0
    for flux in (1000.0, 3000.0, 30000.0):
        err = []
        for _ in range(400):
            u = 3.0 + rng.uniform(-0.5, 0.5)
            mu = spot(s, u, 3.0, flux=flux) + bg
            img = rng.poisson(mu) + read * rng.standard_normal(mu.shape)
            fit = centroid_gauss(img[None], [0.0], [0.0], s, mu[None] + read**2,
                                 init_uv=[[3.0, 3.0]])
            err.append(fit["u"][0] - u)
        rms = np.sqrt(np.mean(np.square(err)))
        crlb = np.mean([centroid_crlb_px(flux, bg, read, s, (p, 0.0))
                        for p in np.linspace(-0.5, 0.5, 11)])
        assert 0.85 < rms / crlb < 1.25, (flux, rms, crlb)


def _frames_at_snr(target_snr, n, seed):
    """ROI frames of one beacon at a chosen integrated SNR (night, read-noise limited)."""
    cam = dataclasses.replace(SWIR_640, hot_pixel_fraction=0.0)
    b = Beacon("B", np.array([0.0, 0.0, 0.0]), {"power_w": 1.0})
    cons = Constellation("one", (b,))
    pm = Photomatrix(cam, AtmosphereOptics(np.inf), Illumination.preset("night"), cons,
                     np.random.default_rng(seed))
    rng = np.random.default_rng(seed + 1)
    # Find the range that gives the SNR at the default exposure (SNR ∝ 1/R² here).
    pose = CameraPose(np.array([-1000.0, 0.0, 0.0]), np.eye(3))
    snr0 = pm.beacon_signals(pose).snr[0]
    lo, hi = 10.0, 1e6
    for _ in range(60):
        r = np.sqrt(lo * hi)
        snr = pm.beacon_signals(CameraPose(np.array([-r, 0.0, 0.0]), np.eye(3))).snr[0]
        lo, hi = (r, hi) if snr > target_snr else (lo, r)
    del snr0
    out = []
    for _ in range(n):
        # random sub-pixel phase: move the camera sideways by up to a pixel
        dz = rng.uniform(-0.5, 0.5, 2) * r / cam.focal_length_px
        pose = CameraPose(np.array([-r, dz[0], dz[1]]), np.eye(3))
        out.append(pm.render(pose, roi=pm.beacon_signals(pose).uv_px))
    return cam, cons, out


def test_detector_centroid_error_at_high_snr():
    # Issue: ≤ 0.05 px at high SNR. At SNR 200 the bound is ~0.005 px.
    cam, cons, frames = _frames_at_snr(200.0, 40, 3)
    det = Detector(cons, cam, DetectorConfig(min_beacons=1))
    errs = []
    for fr in frames:
        d = det.detect(fr, predicted_px=fr.truth.uv_px)
        assert d.found[0]
        errs.append(np.linalg.norm(d.uv_px[0] - fr.truth.uv_px[0]))
    assert max(errs) <= 0.05


@pytest.mark.parametrize("snr", [15.0, 40.0, 120.0])
def test_detector_error_over_snr_within_stated_factor_of_theory(snr):
    # RMS per-axis error / CRLB in [0.8, 1.6]: 150 frames estimate the RMS to ±12 % (2σ);
    # the detector fits with a background it estimated itself (ring median) and, at low SNR,
    # only frames where the beacon was detected count, hence the wider upper bound.
    cam, cons, frames = _frames_at_snr(snr, 150, 5)
    det = Detector(cons, cam, DetectorConfig(min_beacons=1))
    err, bound = [], []
    for fr in frames:
        d = det.detect(fr, predicted_px=fr.truth.uv_px)
        if d.found[0]:
            err.append(d.uv_px[0] - fr.truth.uv_px[0])
            phase = fr.truth.uv_px[0] - np.rint(fr.truth.uv_px[0])
            bound.append(centroid_crlb_px(fr.truth.signal_e[0], fr.truth.background_e[0],
                                          cam.read_noise_e, cam.psf_sigma_px, tuple(phase)))
    assert len(err) >= 0.9 * len(frames)
    rms = np.sqrt(np.mean(np.square(err)))  # over both axes
    ratio = rms / np.sqrt(np.mean(np.square(bound)))
    assert 0.8 < ratio < 1.6, ratio
    # The rule of thumb of docs/references.md ("Centroiding point sources"), √2 σ_psf / SNR
    # for the radial error, within a factor 2.
    radial = np.sqrt(np.mean(np.sum(np.square(err), axis=1)))
    assert 0.5 < radial / (np.sqrt(2) * cam.psf_sigma_px / snr) < 2.0


def test_batched_bound_equals_the_scalar_bound():
    """The batched bound is the same Fisher information summed in another order: equal to
    the scalar function's to rounding, over faint to bright, dark to bright background and
    narrow to wide PSFs."""
    rng = np.random.default_rng(5)
    signal = 10.0 ** rng.uniform(1.0, 6.0, 40)
    background = 10.0 ** rng.uniform(-1.0, 4.0, 40)
    for sigma_px in (0.35, 0.8, 1.6):
        batch = centroid_crlb_px_batch(signal, background, 30.0, sigma_px)
        scalar = [centroid_crlb_px(s, b, 30.0, sigma_px)
                  for s, b in zip(signal, background, strict=True)]
        np.testing.assert_allclose(batch, scalar, rtol=1e-10)
