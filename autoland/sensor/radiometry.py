"""Beacon emission and the photon budget from the beacon to electrons in the pixels.

Signal of a beacon (first principles)::

    S [e⁻] = P I₁(θ) T(R) / R² · A cos θ_f · τ_optics · f_band · QE · t / (h c / λ)

P the optical power [W], I₁(θ) the radiant intensity per watt in the direction of the camera
[sr⁻¹] (beam pattern), T(R) = exp(−σR) the atmospheric transmittance, R the range [m],
A the entrance-pupil area [m²] foreshortened by the field angle θ_f, τ_optics the lens
transmission, f_band the fraction of the beacon's spectrum passed by the filter (a laser
diode of a few nm passes a 12 nm filter almost whole, a 100 nm LED loses ~90 %), QE, t the
exposure [s]. Photon energy h c / λ = 1.2816e-19 J at 1550 nm.

Background per pixel of a scene of in-band spectral radiance L [W m⁻² sr⁻¹ nm⁻¹]::

    B [e⁻] = L Δλ_eq · A_pix π / (4 N²) · cos⁴ θ_f · τ_optics · QE · t / (h c / λ)

Δλ_eq the filter's equivalent width [nm].
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import ndtr

from autoland.constellation import Beacon
from autoland.sensor.camera import Camera

FloatArray = NDArray[np.float64]

PLANCK_J_S = 6.62607015e-34
LIGHT_SPEED_M_S = 299_792_458.0
SOURCES = ("laser-diode", "led")
PATTERNS = ("lambertian", "gaussian")
DEFAULT_WIDTH_M = {"laser-diode": 3e-9, "led": 100e-9}
FWHM_PER_SIGMA = 2.0 * np.sqrt(2.0 * np.log(2.0))


def photon_energy_j(wavelength_m: float) -> float:
    """Photon energy h c / λ [J].

    Parameters
    ----------
    wavelength_m : float
        Wavelength [m].
    """
    return PLANCK_J_S * LIGHT_SPEED_M_S / wavelength_m


@lru_cache(maxsize=64)
def _gaussian_beam_norm(sigma_rad: float) -> float:
    """∫ exp(−θ²/2s²) dΩ over the sphere [sr], for the peak intensity of a Gaussian beam."""
    theta = np.linspace(0.0, np.pi, 20001)
    f = np.exp(-0.5 * (theta / sigma_rad) ** 2) * np.sin(theta)
    return float(2.0 * np.pi * np.trapezoid(f, theta))


@dataclass(frozen=True)
class Emitter:
    """A beacon as a radiometric source.

    Parameters
    ----------
    id : str
    position_m : ndarray (3,)
        Runway frame [m].
    power_w : float
        Optical power radiated [W].
    wavelength_m : float
        Centre wavelength [m].
    spectral_width_m : float
        Full width at half maximum of the (Gaussian) emission spectrum [m].
    source : {"laser-diode", "led"}
    pattern : {"lambertian", "gaussian"}
        Lambertian: I = P cos θ / π in the forward hemisphere. Gaussian:
        I = I₀ exp(−θ²/2s²) with the half-intensity half-angle ``half_angle_deg``.
    half_angle_deg : float
        Half-angle at half maximum of a Gaussian beam [deg].
    pointing_deg : (float, float)
        Beam axis azimuth and elevation [deg]: azimuth from the runway's −X axis (toward the
        approach), positive toward +Z; elevation above the horizontal.
    modulation_hz : float
        On/off square-wave modulation frequency [Hz]; 0 for always on.
    """

    id: str
    position_m: FloatArray
    power_w: float = 1.0
    wavelength_m: float = 1.55e-6
    spectral_width_m: float = 3e-9
    source: str = "laser-diode"
    pattern: str = "lambertian"
    half_angle_deg: float = 20.0
    pointing_deg: tuple[float, float] = (0.0, 0.0)
    modulation_hz: float = 0.0

    def __post_init__(self) -> None:
        if self.source not in SOURCES:
            raise ValueError(f"beacon {self.id}: source {self.source!r}: expected {SOURCES}")
        if self.pattern not in PATTERNS:
            raise ValueError(f"beacon {self.id}: pattern {self.pattern!r}: expected {PATTERNS}")
        if not self.power_w >= 0:
            raise ValueError(f"beacon {self.id}: power_w must be >= 0")
        if not (self.wavelength_m > 0 and self.spectral_width_m > 0):
            raise ValueError(f"beacon {self.id}: wavelength and spectral width must be > 0")
        if self.pattern == "gaussian" and not 0 < self.half_angle_deg < 90:
            raise ValueError(f"beacon {self.id}: half_angle_deg must be in (0, 90)")

    @classmethod
    def from_beacon(cls, beacon: Beacon, **overrides) -> Emitter:
        """Build from a constellation beacon's optional radiometric fields.

        Parameters
        ----------
        beacon : Beacon
            A constellation beacon.
        **overrides
            Emitter fields to set instead of the beacon's (SI).
        """
        p = dict(beacon.properties)
        source = p.get("source", "laser-diode")
        if source not in SOURCES:
            raise ValueError(f"beacon {beacon.id}: source {source!r}: expected one of {SOURCES}")
        pointing = p.get("pointing_deg", [0.0, 0.0])
        if len(pointing) != 2 or not all(isinstance(v, (int, float)) for v in pointing):
            raise ValueError(f"beacon {beacon.id}: pointing_deg must be [azimuth, elevation]")
        kwargs = dict(
            id=beacon.id,
            position_m=np.asarray(beacon.position_m, dtype=float),
            power_w=float(p.get("power_w", 1.0)),
            wavelength_m=float(p.get("wavelength_m", 1.55e-6)),
            spectral_width_m=float(p.get("spectral_width_m", DEFAULT_WIDTH_M[source])),
            source=source,
            pattern=p.get("pattern", "lambertian"),
            half_angle_deg=float(p.get("half_angle_deg", 20.0)),
            pointing_deg=(float(pointing[0]), float(pointing[1])),
            modulation_hz=float(p.get("modulation_hz", 0.0)),
        )
        kwargs.update(overrides)
        return cls(**kwargs)

    @property
    def axis(self) -> FloatArray:
        """Unit beam axis in the runway frame."""
        az, el = np.radians(self.pointing_deg)
        return np.array([-np.cos(el) * np.cos(az), np.sin(el), np.cos(el) * np.sin(az)])

    @property
    def peak_intensity_per_w(self) -> float:
        """On-axis radiant intensity per watt [sr⁻¹]."""
        if self.pattern == "lambertian":
            return 1.0 / np.pi
        s = np.radians(self.half_angle_deg) / np.sqrt(2.0 * np.log(2.0))
        return 1.0 / _gaussian_beam_norm(float(s))

    def intensity_per_w(self, directions: ArrayLike) -> FloatArray:
        """Radiant intensity per watt toward unit directions (n, 3) in the runway frame [sr⁻¹].

        Parameters
        ----------
        directions : array (n, 3)
            Unit directions, runway frame [-].
        """
        d = np.atleast_2d(np.asarray(directions, dtype=float))
        cos_t = np.clip(d @ self.axis, -1.0, 1.0)
        if self.pattern == "lambertian":
            return np.maximum(cos_t, 0.0) / np.pi
        s = np.radians(self.half_angle_deg) / np.sqrt(2.0 * np.log(2.0))
        theta = np.arccos(cos_t)
        return self.peak_intensity_per_w * np.exp(-0.5 * (theta / s) ** 2)

    def band_fraction(self, camera: Camera, field_angle_rad: ArrayLike = 0.0) -> FloatArray:
        """Fraction of the emitted power transmitted by the camera's filter [-].

        Gaussian emission spectrum against a top-hat passband, which blue-shifts with the
        angle of incidence (the field angle).

        Parameters
        ----------
        camera : Camera
            The camera (its filter).
        field_angle_rad : array_like
            Angle of incidence on the filter [rad].
        """
        lo, hi = camera.filter_band_m(field_angle_rad)
        s = self.spectral_width_m / FWHM_PER_SIGMA
        inside = ndtr((hi - self.wavelength_m) / s) - ndtr((lo - self.wavelength_m) / s)
        return camera.filter_peak_transmission * inside


def electrons_per_joule(camera: Camera, wavelength_m: float) -> float:
    """Detected electrons per joule entering the pupil, τ_optics QE / (h c / λ) [e⁻/J].

    Parameters
    ----------
    camera : Camera
        The camera (optics transmission, QE).
    wavelength_m : float
        Wavelength [m].
    """
    return camera.optics_transmission * camera.quantum_efficiency / photon_energy_j(wavelength_m)


def background_rate_e_s(camera: Camera, radiance_w_m2_sr_nm: ArrayLike, field_angle_rad=0.0):
    """Background photo-electron rate per pixel [e⁻/s] from in-band spectral radiance.

    Parameters
    ----------
    camera : Camera
    radiance_w_m2_sr_nm : array_like
        Scene spectral radiance at the pixel [W m⁻² sr⁻¹ nm⁻¹].
    field_angle_rad : array_like
        Off-axis angle for the cos⁴ fall-off [rad].
    """
    l_band = np.asarray(radiance_w_m2_sr_nm, dtype=float) * camera.filter_equivalent_width_nm
    cos4 = np.cos(np.asarray(field_angle_rad, dtype=float)) ** 4
    return l_band * camera.pixel_etendue_m2_sr * cos4 * electrons_per_joule(
        camera, camera.filter_center_m
    )
