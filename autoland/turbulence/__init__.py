"""Turbulence and wind: Dryden / von Kármán gusts, MIL intensity rules, shear, discrete gusts.

Axis convention of every turbulence output (see :mod:`autoland.turbulence.dryden`): ``u``
along the air-relative flight path (forward), ``v`` lateral to the right, ``w`` vertical
positive **down** (MIL convention) [m/s]; ``p, q, r`` the gust-gradient rates about them
[rad/s]. The values are the velocity of the air; rotating them into NED / the runway frame is
the caller's job. Wind vectors from :mod:`autoland.turbulence.wind` are already in local NED.
"""

from autoland.turbulence.dryden import DrydenTurbulence, VonKarmanTurbulence
from autoland.turbulence.mil import (
    mil_low_altitude,
    mil_medium_high_altitude,
    mil_turbulence,
    probability_of_exceedance,
)
from autoland.turbulence.presets import TurbulencePreset, load_turbulence_preset
from autoland.turbulence.wind import (
    OneMinusCosineGust,
    SteadyWind,
    log_wind_shear,
    wind_ned_m_s,
)

__all__ = [
    "DrydenTurbulence",
    "OneMinusCosineGust",
    "SteadyWind",
    "TurbulencePreset",
    "VonKarmanTurbulence",
    "load_turbulence_preset",
    "log_wind_shear",
    "mil_low_altitude",
    "mil_medium_high_altitude",
    "mil_turbulence",
    "probability_of_exceedance",
    "wind_ned_m_s",
]
