"""Acquisition range and the beacon power control law.

Acquisition range: the largest distance before the aim point, along the glide path, at which
at least ``min_beacons`` beacons are in view with an integrated SNR ≥ ``snr_required`` (the
exposure is the automatic one at each point). The default SNR of 15 puts the peak pixel of a
source at the worst sub-pixel phase 7σ above the background for σ_psf = 0.6 px (peak fraction
0.20 × √NEA 2.4 × 15), so the detector's 5σ threshold is crossed with probability > 0.97; a
test checks this on rendered frames.

Power law: the ground station knows the visibility (transmissometer/RVR) and the ambient
light (a photometer), hence the camera's background, and sets the beacons' power so that the
SNR at the acquisition range meets the threshold. The signal is linear in power P, S = s₁P,
and the integrated SNR is S / √(S + N) with N = NEA (B + D + σ_read² + g²/12), so the required
signal solves S² = k² (S + N):

    S_req = (k² + √(k⁴ + 4 k² N)) / 2,        P_req = S_req / s₁

(the largest over the beacons in view). The power is then clipped to [``min_power_w``,
min(``max_power_w``, P_eye)], with P_eye the power at which the beam's peak radiant intensity
reaches ``eye_safe_intensity_w_sr``. The 10 W/sr default is the guide figure for a diverging
1.4–4 µm source to stay IEC 60825-1 class 1 in docs/references.md, "Eye safety" ("verify
against the standard before relying on it"): it is a placeholder for a proper
accessible-emission-limit analysis, not a safety qualification. ``fixed`` power is the
alternative to compare.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from autoland.sensor.approach import GlidePath
from autoland.sensor.photomatrix import Photomatrix

LIMITS = ("required", "max_power", "eye_safety", "min_power", "unreachable")


def _snr_terms(pm: Photomatrix, distance_m: float, glide: GlidePath,
               exposure_s: float | None = None):
    """Signal per watt s₁ [e⁻/W], noise term N [e⁻²] and visibility per beacon at a point."""
    pose = glide.camera_pose(distance_m)
    t = pm.expected_exposure(pose) if exposure_s is None else exposure_s
    sig = pm.beacon_signals(pose, t)
    cam = pm.camera
    powers = pm.powers_w
    with np.errstate(invalid="ignore", divide="ignore"):
        s1 = np.where(powers > 0, sig.signal_rate_e_s * t / powers, 0.0)
    noise = cam.noise_equivalent_area_px * (
        sig.background_e + cam.read_noise_e**2 + cam.gain_e_per_dn**2 / 12.0)
    return s1, noise, sig.in_view, sig


def required_signal_e(snr: float, noise_e2: np.ndarray) -> np.ndarray:
    """Signal that gives integrated SNR ``snr`` over a noise term N [e⁻²]: solves S² = k²(S+N).

    Parameters
    ----------
    snr : float
        Required integrated SNR k [-].
    noise_e2 : ndarray
        Noise term N [e⁻²].
    """
    k2 = snr * snr
    return 0.5 * (k2 + np.sqrt(k2 * k2 + 4.0 * k2 * np.asarray(noise_e2, dtype=float)))


def acquisition_range(
    pm: Photomatrix,
    glide: GlidePath | None = None,
    snr_required: float = 15.0,
    min_beacons: int = 3,
    max_distance_m: float = 20_000.0,
    min_distance_m: float = 50.0,
) -> float:
    """Farthest distance before the aim point where the camera acquires [m] (0 if nowhere).

    Parameters
    ----------
    pm : Photomatrix
        Camera, atmosphere, illumination and beacons (at their current power).
    glide : GlidePath, optional
        Approach geometry; the default 3° path to X = 60 m.
    snr_required : float
        Integrated SNR each counted beacon needs [-].
    min_beacons : int
        Beacons that must meet it (capped at the constellation size).
    max_distance_m, min_distance_m : float
        Search interval [m].
    """
    glide = glide or GlidePath()
    need = min(min_beacons, len(pm.emitters))

    def ok(d: float) -> bool:
        pose = glide.camera_pose(d)
        sig = pm.beacon_signals(pose, pm.expected_exposure(pose))
        return int(np.sum(sig.in_view & (sig.snr >= snr_required))) >= need

    grid = np.geomspace(min_distance_m, max_distance_m, 60)
    good = [ok(float(d)) for d in grid]
    if not any(good):
        return 0.0
    last = int(np.flatnonzero(good)[-1])
    if last == len(grid) - 1:
        return float(max_distance_m)
    lo, hi = float(grid[last]), float(grid[last + 1])
    for _ in range(30):
        mid = np.sqrt(lo * hi)
        if ok(mid):
            lo = mid
        else:
            hi = mid
        if hi / lo < 1.0005:
            break
    return float(lo)


@dataclass(frozen=True)
class PowerDecision:
    """Outcome of the power law.

    Attributes
    ----------
    power_w : float
        Power to set on every beacon [W].
    required_w : float
        Power that meets the SNR threshold at the acquisition range [W] (inf if no beacon is in
        view there).
    limited_by : str
        One of ``LIMITS``.
    eye_safe_w : float
        Power at which the peak radiant intensity reaches the eye-safety figure [W].
    snr_at_acquisition : ndarray
        Expected SNR of each beacon at the acquisition range with ``power_w`` [-].
    """

    power_w: float
    required_w: float
    limited_by: str
    eye_safe_w: float
    snr_at_acquisition: np.ndarray


@dataclass(frozen=True)
class PowerLaw:
    """Beacon power from visibility and background (see module docstring).

    Parameters
    ----------
    snr_required : float
        Integrated SNR to reach at the acquisition range [-].
    acquisition_range_m : float
        Distance before the aim point where the camera must acquire [m].
    max_power_w : float
        Emitter's largest optical power [W].
    eye_safe_intensity_w_sr : float
        Largest peak radiant intensity allowed [W/sr].
    min_power_w : float
        Smallest power the emitter regulates to [W].
    """

    snr_required: float = 15.0
    acquisition_range_m: float = 3000.0
    max_power_w: float = 10.0
    eye_safe_intensity_w_sr: float = 10.0
    min_power_w: float = 0.05

    def __post_init__(self) -> None:
        for key in ("snr_required", "acquisition_range_m", "max_power_w",
                    "eye_safe_intensity_w_sr", "min_power_w"):
            if not getattr(self, key) > 0:
                raise ValueError(f"{key} must be > 0")

    def eye_safe_power_w(self, pm: Photomatrix) -> float:
        """Power at which the most concentrated beam reaches the eye-safety intensity [W].

        Parameters
        ----------
        pm : Photomatrix
            The photomatrix (camera, atmosphere, illumination, beacons).
        """
        peak = max(e.peak_intensity_per_w for e in pm.emitters)
        return self.eye_safe_intensity_w_sr / peak

    def decide(self, pm: Photomatrix, glide: GlidePath | None = None) -> PowerDecision:
        """Power for the photomatrix's atmosphere and illumination (does not change ``pm``).

        Parameters
        ----------
        pm : Photomatrix
            The photomatrix (camera, atmosphere, illumination, beacons).
        glide : GlidePath, optional
            The approach the acquisition range is measured along (the default glide path).
        """
        glide = glide or GlidePath()
        saved = pm.powers_w
        try:
            pm.set_power(1.0)
            pose = glide.camera_pose(self.acquisition_range_m)
            # The exposure at acquisition is set by the background (the beacons are faint).
            t = pm.expected_exposure(pose, peak_fill=np.inf)
            s1, noise, in_view, _ = _snr_terms(pm, self.acquisition_range_m, glide, t)
            eye = self.eye_safe_power_w(pm)
            cap = min(self.max_power_w, eye)
            usable = in_view & (s1 > 0)
            if not np.any(usable):
                required, power, limit = np.inf, cap, "unreachable"
            else:
                required = float(np.max(required_signal_e(self.snr_required, noise[usable])
                                        / s1[usable]))
                if required > cap:
                    power = cap
                    limit = "max_power" if self.max_power_w <= eye else "eye_safety"
                elif required < self.min_power_w:
                    power, limit = self.min_power_w, "min_power"
                else:
                    power, limit = required, "required"
            signal = s1 * power
            snr = np.where(in_view, signal / np.sqrt(signal + noise), 0.0)
        finally:
            pm.set_power(saved)
        return PowerDecision(float(power), float(required), limit, float(eye), snr)


def meteorological_minimum(
    make_photomatrix,
    required_range_m: float,
    power: float | str = "auto",
    law: PowerLaw | None = None,
    glide: GlidePath | None = None,
    v_min_m: float = 50.0,
    v_max_m: float = 50_000.0,
) -> float:
    """Worst visibility at which the acquisition range still reaches ``required_range_m`` [m].

    Parameters
    ----------
    make_photomatrix : callable
        ``visibility_m -> Photomatrix``.
    required_range_m : float
        Acquisition range needed [m].
    power : float or "auto"
        Fixed beacon power [W], or the power law.
    law : PowerLaw, optional
    glide : GlidePath, optional
    v_min_m, v_max_m : float
        Search interval [m].

    Returns
    -------
    float
        Visibility [m]; ``inf`` if not reached even at ``v_max_m``, ``v_min_m`` if reached
        there.
    """
    law = law or PowerLaw(acquisition_range_m=required_range_m)
    glide = glide or GlidePath()

    def reaches(v: float) -> bool:
        pm = make_photomatrix(v)
        pm.set_power(law.decide(pm, glide).power_w if power == "auto" else float(power))
        # 0.5 % slack: the power law aims at the threshold exactly at the required range.
        return acquisition_range(pm, glide, law.snr_required,
                                 max_distance_m=2 * required_range_m) >= 0.995 * required_range_m

    if not reaches(v_max_m):
        return float("inf")
    if reaches(v_min_m):
        return float(v_min_m)
    lo, hi = v_min_m, v_max_m
    while hi / lo > 1.01:
        mid = np.sqrt(lo * hi)
        if reaches(mid):
            hi = mid
        else:
            lo = mid
    return float(hi)
