"""Atmospheric optics at the beacon wavelength: extinction from visibility, rain and snow.

Extinction of fog and haze follows one of four published empirical models, chosen by name:

``kim``
    Kim, McArthur & Korevaar (2001), "Comparison of laser beam propagation at 785 nm and
    1550 nm in fog and haze for optical wireless communications", Proc. SPIE 4214.
``kruse``
    Kruse, McGlauchlin & McQuistan (1962), *Elements of Infrared Technology*, Wiley.
``naboulsi-advection``, ``naboulsi-radiation``
    Al Naboulsi, Sizun & de Fornel (2004), "Fog attenuation prediction for optical and infrared
    waves", Opt. Eng. 43(2); stated for 50 m–1 km visibility.

The Kim and Kruse models scale the 550 nm extinction by a wavelength exponent q(V)::

    σ(λ) = (3.912 / V) (λ / 550 nm)^(−q)

with V the Koschmieder visibility (2 % contrast threshold). A WMO meteorological optical
range (MOR, 5 % threshold) is converted to the equivalent Koschmieder visibility by equating
the 550 nm extinction, σ₅₅₀ = 3.912 / V = ln(1/0.05) / MOR ≈ 2.996 / MOR, and the model is then
evaluated at that V. The Al Naboulsi formulas are applied to the same V. The models differ by
up to 2× near 1 km, so every report names the model (:meth:`AtmosphereOptics.describe`).

Rain (Carbonneau's empirical fit, 1.076 R^0.67 dB/km, R in mm/h) and snow at 1550 nm (wet
3.94 S^0.72, dry 5.58 S^1.38 dB/km, S in mm/h of melted water) add to the fog extinction:
the visibility is taken to describe the aerosol/fog part only.

Path radiance (air light, Koschmieder): a path of length R seen against a source of radiance L₀
has apparent radiance L₀ T + L_∞ (1 − T), T = exp(−σ R). L_∞, the radiance of an infinitely
thick scattering layer, is taken as E_h / π (a white Lambertian diffuser under the horizontal
irradiance E_h): the radiance of a uniform overcast sky that produces E_h, single-scattering
albedo 1 (water droplets absorb ~1 % at 1.55 µm). Figures and publications in
``docs/references.md`` ("Atmosphere at 1.55 µm").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

EXTINCTION_MODELS = ("kim", "kruse", "naboulsi-advection", "naboulsi-radiation")
VISIBILITY_DEFINITIONS = ("koschmieder", "mor")

KOSCHMIEDER_CONSTANT = 3.912  # ln(1/0.02)
MOR_CONSTANT = float(np.log(1.0 / 0.05))  # 2.996
DB_PER_NEPER = 10.0 / np.log(10.0)  # 4.343 dB per unit of optical depth
SNOW_TYPES = ("wet", "dry")


def _q_kim(v_km: FloatArray) -> FloatArray:
    return np.select(
        [v_km > 50.0, v_km > 6.0, v_km > 1.0, v_km > 0.5],
        [1.6, 1.3, 0.16 * v_km + 0.34, v_km - 0.5],
        default=0.0,
    )


def _q_kruse(v_km: FloatArray) -> FloatArray:
    return np.select(
        [v_km > 50.0, v_km > 6.0], [1.6, 1.3], default=0.585 * np.cbrt(np.maximum(v_km, 0.0))
    )


def koschmieder_visibility(visibility_m: ArrayLike, definition: str = "koschmieder") -> FloatArray:
    """Convert a visibility to the Koschmieder (2 %) visibility the models are written in.

    Parameters
    ----------
    visibility_m : array_like
        Visibility [m] by ``definition``.
    definition : {"koschmieder", "mor"}
        2 % contrast (Koschmieder) or 5 % (WMO meteorological optical range).

    Returns
    -------
    ndarray
        Koschmieder visibility [m] with the same 550 nm extinction.
    """
    v = np.asarray(visibility_m, dtype=float)
    if definition == "koschmieder":
        return v
    if definition == "mor":
        return v * KOSCHMIEDER_CONSTANT / MOR_CONSTANT
    raise ValueError(
        f"visibility definition {definition!r}: expected one of {VISIBILITY_DEFINITIONS}")


def fog_extinction(
    visibility_m: ArrayLike,
    wavelength_m: float = 1.55e-6,
    model: str = "kim",
    definition: str = "koschmieder",
) -> FloatArray:
    """Extinction coefficient of fog/haze from visibility.

    Parameters
    ----------
    visibility_m : array_like
        Visibility [m]; 0 gives infinite extinction, ``inf`` gives 0.
    wavelength_m : float
        Wavelength [m].
    model : str
        One of :data:`EXTINCTION_MODELS`.
    definition : {"koschmieder", "mor"}
        What ``visibility_m`` means (2 % or 5 % contrast threshold).

    Returns
    -------
    ndarray
        Extinction coefficient σ [1/m].
    """
    if model not in EXTINCTION_MODELS:
        raise ValueError(f"extinction model {model!r}: expected one of {EXTINCTION_MODELS}")
    v_m = koschmieder_visibility(visibility_m, definition)
    if np.any(v_m < 0) or np.any(np.isnan(v_m)):
        raise ValueError("visibility must be >= 0 m")
    v_km = v_m / 1000.0
    with np.errstate(divide="ignore", invalid="ignore"):
        if model in ("kim", "kruse"):
            q = _q_kim(v_km) if model == "kim" else _q_kruse(v_km)
            ratio = wavelength_m / 550e-9
            sigma_km = KOSCHMIEDER_CONSTANT / v_km * ratio ** (-q)
        else:
            lam_um = wavelength_m * 1e6
            if model == "naboulsi-advection":
                numerator = 0.11478 * lam_um + 3.8367
            else:
                numerator = 0.18126 * lam_um**2 + 0.13709 * lam_um + 3.7502
            sigma_km = numerator / v_km
    sigma_km = np.where(v_km == 0.0, np.inf, sigma_km)
    sigma_km = np.where(np.isinf(v_km), 0.0, sigma_km)
    return np.asarray(sigma_km / 1000.0, dtype=float)


def rain_extinction(rain_mm_h: float) -> float:
    """Rain extinction, 1.076 R^0.67 dB/km (R rain rate [mm/h]); returns σ [1/m].

    Parameters
    ----------
    rain_mm_h : float
        Rain rate [mm/h].
    """
    if rain_mm_h < 0:
        raise ValueError("rain rate must be >= 0 mm/h")
    return 1.076 * rain_mm_h**0.67 / DB_PER_NEPER / 1000.0


def snow_extinction(snow_mm_h: float, snow_type: str = "wet") -> float:
    """Snow extinction at 1550 nm (S melted-water rate [mm/h]); returns σ [1/m].

    Wet snow 3.94 S^0.72 dB/km, dry snow 5.58 S^1.38 dB/km.

    Parameters
    ----------
    snow_mm_h : float
        Melted-water snowfall rate [mm/h].
    snow_type : str
        ``wet`` or ``dry``.
    """
    if snow_mm_h < 0:
        raise ValueError("snow rate must be >= 0 mm/h")
    if snow_type == "wet":
        db_km = 3.94 * snow_mm_h**0.72
    elif snow_type == "dry":
        db_km = 5.58 * snow_mm_h**1.38
    else:
        raise ValueError(f"snow type {snow_type!r}: expected one of {SNOW_TYPES}")
    return db_km / DB_PER_NEPER / 1000.0


def db_per_km(sigma_per_m: ArrayLike) -> FloatArray:
    """Convert an extinction coefficient [1/m] to specific attenuation [dB/km].

    Parameters
    ----------
    sigma_per_m : array_like
        Extinction coefficient [1/m].
    """
    return np.asarray(sigma_per_m, dtype=float) * 1000.0 * DB_PER_NEPER


@dataclass(frozen=True)
class AtmosphereOptics:
    """Optical state of the air between the beacons and the camera.

    Parameters
    ----------
    visibility_m : float
        Meteorological visibility [m] (``inf`` for a vacuum-clear path, 0 for none).
    model : str
        Fog/haze extinction model, one of :data:`EXTINCTION_MODELS`.
    visibility_definition : {"koschmieder", "mor"}
        Contrast threshold behind ``visibility_m``: 2 % (Koschmieder) or 5 % (WMO MOR).
    rain_mm_h : float
        Rain rate [mm/h].
    snow_mm_h : float
        Snowfall rate, melted water [mm/h].
    snow_type : {"wet", "dry"}
    scattering_height_m : float
        Thickness of the scattering layer used for the sky's air light above the horizon [m].
    """

    visibility_m: float = 10_000.0
    model: str = "kim"
    visibility_definition: str = "koschmieder"
    rain_mm_h: float = 0.0
    snow_mm_h: float = 0.0
    snow_type: str = "wet"
    scattering_height_m: float = 1000.0

    def __post_init__(self) -> None:
        if self.model not in EXTINCTION_MODELS:
            raise ValueError(
                f"extinction model {self.model!r}: expected one of {EXTINCTION_MODELS}")
        if self.visibility_definition not in VISIBILITY_DEFINITIONS:
            raise ValueError(
                f"visibility definition {self.visibility_definition!r}: expected one of "
                f"{VISIBILITY_DEFINITIONS}"
            )
        if not self.visibility_m >= 0:
            raise ValueError("visibility must be >= 0 m")
        if self.snow_type not in SNOW_TYPES:
            raise ValueError(f"snow type {self.snow_type!r}: expected one of {SNOW_TYPES}")
        rain_extinction(self.rain_mm_h)
        snow_extinction(self.snow_mm_h, self.snow_type)

    def extinction_per_m(self, wavelength_m: float = 1.55e-6) -> float:
        """Total extinction coefficient (fog/haze + rain + snow) [1/m].

        Parameters
        ----------
        wavelength_m : float
            Wavelength [m].
        """
        fog = float(
            fog_extinction(self.visibility_m, wavelength_m, self.model, self.visibility_definition)
        )
        rain = rain_extinction(self.rain_mm_h)
        return fog + rain + snow_extinction(self.snow_mm_h, self.snow_type)

    def transmittance(self, range_m: ArrayLike, wavelength_m: float = 1.55e-6) -> FloatArray:
        """Beer–Lambert transmittance exp(−σR) over a path of length ``range_m`` [m].

        Parameters
        ----------
        range_m : array_like
            Path length [m].
        wavelength_m : float
            Wavelength [m].
        """
        sigma = self.extinction_per_m(wavelength_m)
        r = np.asarray(range_m, dtype=float)
        if np.isinf(sigma):
            return np.where(r > 0, 0.0, 1.0)
        return np.exp(-sigma * r)

    def model_valid(self) -> bool:
        """Whether the visibility lies in the chosen model's stated range."""
        v = float(koschmieder_visibility(self.visibility_m, self.visibility_definition))
        if self.model.startswith("naboulsi"):
            return 50.0 <= v <= 1000.0
        return True

    def describe(self, wavelength_m: float = 1.55e-6) -> str:
        """One line naming the model, the visibility definition and the result.

        Parameters
        ----------
        wavelength_m : float
            Wavelength [m].
        """
        sigma = self.extinction_per_m(wavelength_m)
        text = (
            f"V={self.visibility_m:g} m ({self.visibility_definition}), model {self.model}: "
            f"{db_per_km(sigma):.3g} dB/km at {wavelength_m * 1e9:.0f} nm"
        )
        if self.rain_mm_h:
            text += f", rain {self.rain_mm_h:g} mm/h"
        if self.snow_mm_h:
            text += f", {self.snow_type} snow {self.snow_mm_h:g} mm/h"
        if not self.model_valid():
            text += " (outside the model's 50 m-1 km range)"
        return text
