"""Ground illumination at 1.55 µm: sun elevation, twilight, night, and ground reflectance.

The quantity that matters to the camera is the horizontal spectral irradiance E_h at the
beacon wavelength [W m⁻² nm⁻¹]; a Lambertian ground of reflectance ρ then has spectral
radiance L = ρ E_h / π, and the air light of fog tends to E_h / π (see
:mod:`autoland.sensor.atmosphere`). Through a filter of effective width Δλ this becomes an
in-band radiance L Δλ [W m⁻² sr⁻¹].

Model (sun above the horizon): direct-normal irradiance E_dn = E₀ exp(−τ₀ m(h)) with the
Kasten–Young air mass m(h), E₀ = 0.29 W m⁻² nm⁻¹ (extraterrestrial, near 1550 nm) and a
vertical optical depth τ₀ = 0.10 in the 1.55 µm window, so that E_dn(AM1.5) = 0.25 W m⁻² nm⁻¹,
consistent with ASTM G173 (global tilt ≈ 0.27 W m⁻² nm⁻¹ near 1550 nm; docs/references.md,
"Illumination and reflectance at 1.55 µm"). The horizontal irradiance adds 10 % diffuse sky:
E_h = 1.1 E_dn sin h. Fog is taken to scatter this light without absorbing it (the total
reaching the ground is unchanged), an upper bound on the background that the power law must
overcome.

Twilight (sun below the horizon, down to −18°): E_h = E_sunset 10^(h / 3°) with
E_sunset = 2e-3 W m⁻² nm⁻¹ (≈ 1 % of daylight, the ratio of sunset to daylight illuminance),
falling a decade per 3° of solar depression (civil-twilight illuminance). Night: OH airglow,
E_h = 2e-7 W m⁻² nm⁻¹ (an order-of-magnitude figure: SWIR nightglow ~1e-4 W m⁻² over
1–1.8 µm), orders of magnitude below sunlit ground (docs/references.md, same section).

Reflectance at 1.55 µm (same section): concrete 0.3–0.4, asphalt 0.1–0.2, grass 0.2–0.3,
water < 0.02, snow low (ice absorbs).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

SOLAR_E0_W_M2_NM = 0.29
TAU0_1550 = 0.10
DIFFUSE_FRACTION = 0.10
SUNSET_IRRADIANCE_W_M2_NM = 2e-3
TWILIGHT_DEG_PER_DECADE = 3.0
AIRGLOW_IRRADIANCE_W_M2_NM = 2e-7

REFLECTANCE = {
    "concrete": 0.35,
    "asphalt": 0.15,
    "grass": 0.25,
    "water": 0.02,
    "snow": 0.05,
}


def air_mass(sun_elevation_deg: float) -> float:
    """Kasten–Young (1989) relative optical air mass at a solar elevation h [deg] (> 0).

    Parameters
    ----------
    sun_elevation_deg : float
        Solar elevation [deg].
    """
    zenith = 90.0 - sun_elevation_deg
    return 1.0 / (np.cos(np.radians(zenith)) + 0.50572 * (96.07995 - zenith) ** -1.6364)


def horizontal_irradiance(sun_elevation_deg: float) -> float:
    """Horizontal spectral irradiance near 1550 nm [W m⁻² nm⁻¹] at solar elevation h [deg].

    Parameters
    ----------
    sun_elevation_deg : float
        Solar elevation [deg].
    """
    h = float(sun_elevation_deg)
    if h > 0.0:
        e_dn = SOLAR_E0_W_M2_NM * np.exp(-TAU0_1550 * air_mass(h))
        day = (1.0 + DIFFUSE_FRACTION) * e_dn * np.sin(np.radians(h))
        return float(max(day, SUNSET_IRRADIANCE_W_M2_NM))
    if h > -18.0:
        twilight = SUNSET_IRRADIANCE_W_M2_NM * 10.0 ** (h / TWILIGHT_DEG_PER_DECADE)
        return float(max(twilight, AIRGLOW_IRRADIANCE_W_M2_NM))
    return AIRGLOW_IRRADIANCE_W_M2_NM


@dataclass(frozen=True)
class Illumination:
    """Ambient light on the scene at the beacon wavelength.

    Parameters
    ----------
    name : str
        Label (``day``, ``dusk``, ``night`` or free text).
    irradiance_w_m2_nm : float
        Horizontal spectral irradiance at the ground [W m⁻² nm⁻¹].
    ground_reflectance : float
        Lambertian reflectance of the terrain around the runway [-].
    runway_reflectance : float
        Reflectance of the runway surface [-].
    sun_elevation_deg : float or None
        Solar elevation the irradiance came from [deg], for reports.
    """

    name: str = "day"
    irradiance_w_m2_nm: float = 0.2
    ground_reflectance: float = REFLECTANCE["grass"]
    runway_reflectance: float = REFLECTANCE["concrete"]
    sun_elevation_deg: float | None = None

    def __post_init__(self) -> None:
        if not self.irradiance_w_m2_nm >= 0:
            raise ValueError("irradiance must be >= 0")
        for key in ("ground_reflectance", "runway_reflectance"):
            if not 0.0 <= getattr(self, key) <= 1.0:
                raise ValueError(f"{key} must be in [0, 1]")

    @classmethod
    def from_sun(
        cls,
        sun_elevation_deg: float,
        ground_reflectance: float = REFLECTANCE["grass"],
        runway_reflectance: float = REFLECTANCE["concrete"],
        name: str | None = None,
    ) -> Illumination:
        """Illumination for a solar elevation [deg] (negative: twilight or night).

        Parameters
        ----------
        sun_elevation_deg : float
            Solar elevation [deg] (negative: twilight or night).
        ground_reflectance : float
            Reflectance of the terrain at 1.55 µm [-].
        runway_reflectance : float
            Reflectance of the runway surface [-].
        name : str, optional
            Label (derived from the elevation by default).
        """
        return cls(
            name=name or f"sun {sun_elevation_deg:g} deg",
            irradiance_w_m2_nm=horizontal_irradiance(sun_elevation_deg),
            ground_reflectance=ground_reflectance,
            runway_reflectance=runway_reflectance,
            sun_elevation_deg=float(sun_elevation_deg),
        )

    @classmethod
    def preset(cls, name: str) -> Illumination:
        """``day`` (sun 45°), ``dusk`` (sun −3°) or ``night`` (airglow only).

        Parameters
        ----------
        name : str
            ``day``, ``dusk`` or ``night``.
        """
        elevations = {"day": 45.0, "dusk": -3.0, "night": -30.0}
        if name not in elevations:
            raise ValueError(f"illumination {name!r}: expected one of {sorted(elevations)}")
        return cls.from_sun(elevations[name], name=name)

    def ground_radiance(self, reflectance: float | None = None) -> float:
        """Spectral radiance of Lambertian ground, ρ E_h / π [W m⁻² sr⁻¹ nm⁻¹].

        Parameters
        ----------
        reflectance : float, optional
            Reflectance [-] (the ground's by default).
        """
        rho = self.ground_reflectance if reflectance is None else reflectance
        return rho * self.irradiance_w_m2_nm / np.pi

    def air_light_radiance(self) -> float:
        """Radiance of an optically thick scattering layer, E_h / π [W m⁻² sr⁻¹ nm⁻¹]."""
        return self.irradiance_w_m2_nm / np.pi


ILLUMINATION_PRESETS = ("day", "dusk", "night")
