"""Radiometry against physics: inverse square, Beer-Lambert, photon counting, noise."""

import dataclasses

import numpy as np
import pytest

from autoland.constellation import Beacon, Constellation
from autoland.frames import CameraPose
from autoland.sensor.atmosphere import AtmosphereOptics
from autoland.sensor.camera import SWIR_640, pixel_integrated_gaussian
from autoland.sensor.illumination import Illumination
from autoland.sensor.photomatrix import Photomatrix
from autoland.sensor.radiometry import Emitter, photon_energy_j
from autoland.sensor.scene import AnalyticScene

# A camera without hot pixels, for photometry.
CAM = dataclasses.replace(SWIR_640, hot_pixel_fraction=0.0)


def one_beacon(pattern="lambertian", **props):
    b = Beacon("B", np.array([0.0, 10.0, 0.0]),
               {"power_w": 1.0, "pattern": pattern, "pointing_deg": [0.0, 0.0], **props})
    return Constellation("one", (b,))


def pose_looking_at(target, distance):
    """Camera on the beacon's axis (toward −X), looking back along +X at the beacon."""
    pos = np.asarray(target, float) + np.array([-distance, 0.0, 0.0])
    # camera frame rows: X' = +X, Y' = +Y (up), Z' = +Z (right)
    return CameraPose(position_m=pos, camera_from_runway=np.eye(3))


def measured_flux(pm, pose, frames=20, half=7):
    """Photometry: window sum minus the mean of its border ring, per second of exposure,
    averaged over frames; each range gets the exposure that fills the peak to half the well,
    so every measurement has ~85 ke⁻ and a statistical error of ~0.5 %.
    """
    t = pm.expected_exposure(pose, peak_fill=0.5)
    vals = []
    for _ in range(frames):
        fr = pm.render(pose, roi=pm.beacon_signals(pose).uv_px, roi_half_px=half, exposure_s=t)
        assert fr.windows.max() < CAM.adc_max_dn  # photometry needs unsaturated pixels
        e = fr.electrons()[0].astype(float)
        ring = np.r_[e[0], e[-1], e[1:-1, 0], e[1:-1, -1]]
        vals.append((e.sum() - ring.mean() * e.size) / t)
    return np.mean(vals), fr.truth.signal_e[0] / t


def test_photon_energy_at_1550nm():
    # docs/references.md, "Sources and filters" (hc/λ from the CODATA constants).
    assert photon_energy_j(1550e-9) == pytest.approx(1.2816e-19, rel=1e-4)


@pytest.mark.slow
@pytest.mark.parametrize("pattern,props", [("lambertian", {}),
                                           ("gaussian", {"half_angle_deg": 20.0}),
                                           ("gaussian", {"half_angle_deg": 5.0})])
def test_beam_patterns_radiate_their_power(pattern, props):
    # ∫ I dΩ over the sphere = P (numerical quadrature, 0.2 % from the grid).
    e = Emitter.from_beacon(one_beacon(pattern, **props).beacons[0])
    th = np.linspace(0, np.pi, 4001)
    ph = np.linspace(0, 2 * np.pi, 721)
    T, P = np.meshgrid(th, ph, indexing="ij")
    ax = e.axis
    # directions about the beam axis
    u = np.cross(ax, [0, 1, 0])
    u /= np.linalg.norm(u)
    w = np.cross(ax, u)
    d = (np.cos(T)[..., None] * ax + (np.sin(T) * np.cos(P))[..., None] * u
         + (np.sin(T) * np.sin(P))[..., None] * w)
    inten = e.intensity_per_w(d.reshape(-1, 3)).reshape(T.shape)
    total = np.trapezoid(np.trapezoid(inten * np.sin(T), ph, axis=1), th)
    assert total == pytest.approx(1.0, rel=2e-3)


def test_narrow_filter_passes_laser_not_led():
    laser = Emitter("L", np.zeros(3), source="laser-diode", spectral_width_m=3e-9)
    led = Emitter("E", np.zeros(3), source="led", spectral_width_m=100e-9)
    assert laser.band_fraction(CAM) == pytest.approx(CAM.filter_peak_transmission, rel=0.01)
    # docs/references.md, "Sources and filters": a 100 nm LED loses ~90 % in a ~10 nm filter.
    assert 0.05 < float(led.band_fraction(CAM)) < 0.15
    # The passband blue-shifts off axis: the laser is cut at large angles of incidence.
    assert float(laser.band_fraction(CAM, np.radians(20))) < 0.5 * float(laser.band_fraction(CAM))


def test_signal_from_first_principles():
    # Independent budget: P I₁ / R² · A · τ · f_band · QE · t / (hc/λ), on axis, no air.
    pm = Photomatrix(CAM, AtmosphereOptics(np.inf), Illumination.preset("night"),
                     one_beacon(), np.random.default_rng(0))
    r = 1000.0
    sig = pm.beacon_signals(pose_looking_at([0, 10, 0], r), exposure_s=1e-3)
    area = np.pi * (CAM.focal_length_m / CAM.f_number) ** 2 / 4
    fb = CAM.filter_peak_transmission * 0.999  # the 3 nm laser sits inside the 12 nm band
    expect = (1.0 / np.pi / r**2 * area * CAM.optics_transmission * fb * CAM.quantum_efficiency
              * 1e-3 / photon_energy_j(1.55e-6))
    assert sig.signal_e[0] == pytest.approx(expect, rel=2e-3)


def test_inverse_square_in_clear_air_measured_on_frames():
    # Measured by photometry on rendered frames. The statistical error of each measurement
    # (20 frames, ~85 ke⁻, 750 e⁻ of read noise per window) is ~0.5 %, ~0.7 % on the ratio of
    # two: the 2 % tolerance is ~3 sigma of it.
    pm = Photomatrix(CAM, AtmosphereOptics(np.inf), Illumination.preset("night"),
                     one_beacon(), np.random.default_rng(1))
    r0 = 300.0
    f0, s0 = measured_flux(pm, pose_looking_at([0, 10, 0], r0))
    for r in (600.0, 1200.0, 2400.0):
        f, s = measured_flux(pm, pose_looking_at([0, 10, 0], r))
        assert f / f0 == pytest.approx((r0 / r) ** 2, rel=0.02)
        assert s / s0 == pytest.approx((r0 / r) ** 2, rel=1e-9)


def test_beer_lambert_attenuation_measured_on_frames():
    # exp(−σR) within 2 %, photometry on frames at 1 km through V = 3 km haze: the ratio of two
    # measurements as in the 1/R² test above (~0.7 % statistical error), 2 % ~3 sigma of it.
    r = 1000.0
    pose = pose_looking_at([0, 10, 0], r)
    clear = Photomatrix(CAM, AtmosphereOptics(np.inf), Illumination.preset("night"),
                        one_beacon(), np.random.default_rng(2))
    hazy = Photomatrix(CAM, AtmosphereOptics(3000.0, model="kim"), Illumination.preset("night"),
                       one_beacon(), np.random.default_rng(3))
    f_clear, _ = measured_flux(clear, pose)
    f_hazy, _ = measured_flux(hazy, pose)
    sigma = hazy.atmosphere.extinction_per_m()
    assert f_hazy / f_clear == pytest.approx(np.exp(-sigma * r), rel=0.02)


def test_pixel_integrated_psf_conserves_the_signal():
    x = np.arange(-10, 11, dtype=float)
    for s in (0.25, 0.6, 1.5):
        g = pixel_integrated_gaussian(x, 0.37, s)
        assert g.sum() == pytest.approx(1.0, abs=1e-9)
    # Integration differs from sampling at pixel centres when the PSF is undersampled.
    s = 0.25
    sampled = np.exp(-0.5 * (x / s) ** 2) / (np.sqrt(2 * np.pi) * s)
    assert pixel_integrated_gaussian(x, 0.0, s)[10] < 0.7 * sampled[10]


def test_flat_field_noise_is_shot_plus_read():
    # Uniform background, no beacon: variance = mean + σ_read² + g²/12. The sample variance of
    # 13 440 pixels is good to √(2/N) = 1.2 %; 3 % is 2.5 of those.
    pm = Photomatrix(CAM, AtmosphereOptics(5000.0), Illumination.preset("day"),
                     one_beacon(), np.random.default_rng(4), scene=AnalyticScene())
    down = CameraPose(position_m=np.array([-500.0, 100.0, 0.0]),
                      camera_from_runway=np.array([[0, -1.0, 0], [1.0, 0, 0], [0, 0, 1.0]]))
    fr = pm.render(down, exposure_s=2e-5)
    e = fr.electrons()[0].astype(float)
    patch = e[200:312, 260:380]  # looking straight down: uniform grass
    expected_var = patch.mean() + CAM.read_noise_e**2 + CAM.gain_e_per_dn**2 / 12
    assert patch.var() == pytest.approx(expected_var, rel=0.03)
    bg = pm.background_rate_map(down)[200:312, 260:380].mean() * 2e-5
    dark = CAM.dark_current_at_temperature_e_s * 2e-5
    assert patch.mean() == pytest.approx(bg + dark, rel=0.01)


def test_fog_air_light_replaces_the_ground_by_day():
    # In dense fog the ground vanishes behind the air light L∞ = E/π (Koschmieder).
    ill = Illumination.preset("day")
    scene = AnalyticScene()
    d = np.array([[np.cos(0.3), -np.sin(0.3), 0.0]])
    thick = scene.radiance([-2000.0, 100.0, 0.0], d, AtmosphereOptics(50.0), ill)[0]
    clear = scene.radiance([-2000.0, 100.0, 0.0], d, AtmosphereOptics(np.inf), ill)[0]
    assert thick == pytest.approx(ill.air_light_radiance(), rel=1e-6)
    assert clear == pytest.approx(ill.ground_radiance(), rel=1e-6)


def test_saturation_and_quantisation():
    pm = Photomatrix(CAM, AtmosphereOptics(np.inf), Illumination.preset("night"),
                     one_beacon(), np.random.default_rng(5))
    fr = pm.render(pose_looking_at([0, 10, 0], 50.0), exposure_s=2e-3)
    assert fr.windows.max() == CAM.adc_max_dn
    assert fr.windows.dtype == np.uint16
    assert fr.truth.signal_e[0] > 100 * CAM.full_well_e


def test_same_seed_same_frame_and_generator_required():
    def frame(seed):
        pm = Photomatrix(CAM, AtmosphereOptics(3000.0), Illumination.preset("day"),
                         one_beacon(), np.random.default_rng(seed))
        return pm.render(pose_looking_at([0, 10, 0], 800.0)).windows

    assert np.array_equal(frame(7), frame(7))
    assert not np.array_equal(frame(7), frame(8))
    with pytest.raises(TypeError):
        Photomatrix(CAM, AtmosphereOptics(), Illumination(), one_beacon(), 42)


def test_modulated_beacon_alternates():
    cons = one_beacon(modulation_hz=CAM.frame_rate_hz / 2)
    pm = Photomatrix(CAM, AtmosphereOptics(np.inf), Illumination.preset("night"), cons,
                     np.random.default_rng(6))
    pose = pose_looking_at([0, 10, 0], 500.0)
    on = [pm.render(pose, roi=[[319.5, 255.5]]).truth.on[0] for _ in range(4)]
    assert on == [True, False, True, False]
