"""MIL-F-8785C / MIL-HDBK-1797 rules for turbulence intensities σ and scale lengths L.

Heights are above ground level; the standards give the rules in feet, so heights are converted
to feet inside and results are returned in SI (σ [m/s], L [m]) on the (u, v, w) axes.

Low altitude (h < 1000 ft; MIL-F-8785C §3.7.2.1 / Figs. 10–11 as quoted in docs/references.md,
"MIL turbulence intensities and scale lengths"):

- L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2  [ft]
- σ_w = 0.1 W20, σ_u = σ_v = σ_w / (0.177 + 0.000823 h)^0.4

W20 is the mean wind speed at 20 ft; light, moderate and severe turbulence are W20 = 15, 30,
45 kt. The standard defines these axes aligned with the mean wind (u along the horizontal mean
wind, w vertical), not with the flight path. Heights below 10 ft are clamped to 10 ft (our
choice: L_w = h → 0 at the ground would make the w filter degenerate).

Medium/high altitude (h > 2000 ft): isotropic, L = 1750 ft for the Dryden form (2500 ft for the
von Kármán form), σ_u = σ_v = σ_w from the probability-of-exceedance curves of MIL-F-8785C
Figure 7 (tabulated in ``EXCEEDANCE_SIGMA_FT_S``). Between 1000 and 2000 ft σ and L are blended
linearly between the low-altitude values at 1000 ft and the medium/high-altitude values at
2000 ft.

MIL-HDBK-1797 writes the lengths differently: L_w = h/2 and L_v = L_u/2 at low altitude,
L_u = 2L_v = 2L_w = 1750 ft above, and uses 2L_v, 2L_w in its spectra — so the spectra are the
same. ``spec="MIL-HDBK-1797"`` returns lengths in that convention, ready for a
``DrydenTurbulence(spec="MIL-HDBK-1797")``.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

FT_M = 0.3048  #: one foot [m]
KT_M_S = 1852.0 / 3600.0  #: one knot [m/s]

#: The specifications the rules here know.
SPECS = ("MIL-F-8785C", "MIL-HDBK-1797", "von-karman")
#: Severity names and their probability of exceedance (MIL-F-8785C Fig. 7 labels: light 10⁻²,
#: moderate 10⁻³, severe 10⁻⁵).
SEVERITY_PROBABILITY: dict[str, float] = {"light": 1e-2, "moderate": 1e-3, "severe": 1e-5}
#: Wind speed at 20 ft that goes with each severity at low altitude [kt] (MIL-F-8785C).
SEVERITY_W20_KT: dict[str, float] = {"light": 15.0, "moderate": 30.0, "severe": 45.0}

LOW_ALTITUDE_TOP_FT = 1000.0
HIGH_ALTITUDE_BOTTOM_FT = 2000.0
MIN_HEIGHT_FT = 10.0
DRYDEN_HIGH_ALTITUDE_LENGTH_FT = 1750.0
VON_KARMAN_HIGH_ALTITUDE_LENGTH_FT = 2500.0

# Turbulence intensity σ [ft/s] against altitude [ft] for each probability of exceedance:
# the curves of MIL-F-8785C Figure 7 ("turbulence severity and exceedance probability"), as
# digitised in JSBSim's FGWinds.cpp (POE table; its header gives severity index 3 = light,
# 4 = moderate, 6 = severe, which fixes the row order 10⁻¹, 2·10⁻², 10⁻², 10⁻³, 10⁻⁴, 10⁻⁵,
# 10⁻⁶). Read off a figure: treat as ±0.5 ft/s or so.
EXCEEDANCE_ALTITUDES_FT: tuple[float, ...] = (
    500.0, 1750.0, 3750.0, 7500.0, 15000.0, 25000.0, 35000.0, 45000.0, 55000.0, 65000.0,
    75000.0, 80000.0,
)
EXCEEDANCE_SIGMA_FT_S: dict[float, tuple[float, ...]] = {
    1e-1: (3.2, 2.2, 1.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    2e-2: (4.2, 3.6, 3.3, 1.6, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    1e-2: (6.6, 6.9, 7.4, 6.7, 4.6, 2.7, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0),
    1e-3: (8.6, 9.6, 10.6, 10.1, 8.0, 6.6, 5.0, 4.2, 2.7, 0.0, 0.0, 0.0),
    1e-4: (11.8, 13.0, 16.0, 15.1, 11.6, 9.7, 8.1, 8.2, 7.9, 4.9, 3.2, 2.1),
    1e-5: (15.6, 17.6, 23.0, 23.6, 22.1, 20.0, 16.0, 15.1, 12.1, 7.9, 6.2, 5.1),
    1e-6: (18.7, 21.5, 28.4, 30.2, 30.7, 31.0, 25.2, 23.1, 17.5, 10.7, 8.4, 7.2),
}


def _check_spec(spec: str) -> str:
    if spec not in SPECS:
        raise ValueError(f"unknown turbulence spec {spec!r}; accepted: {', '.join(SPECS)}")
    return spec


def _height_ft(height_m: float) -> float:
    h = float(height_m)
    if not math.isfinite(h) or h < 0.0:
        raise ValueError(
            f"height_m must be a finite height above ground >= 0 [m]; got {height_m!r}")
    return max(h / FT_M, MIN_HEIGHT_FT)


def _check_w20(wind_speed_20ft_m_s: float) -> float:
    w = float(wind_speed_20ft_m_s)
    if not math.isfinite(w) or w < 0.0:
        raise ValueError(
            f"wind_speed_20ft_m_s must be a finite speed >= 0 [m/s]; got {wind_speed_20ft_m_s!r}")
    return w


def probability_of_exceedance(severity: str | float) -> float:
    """The exceedance probability for a severity name or a tabulated probability.

    Parameters
    ----------
    severity : str or float
        ``"light"``, ``"moderate"``, ``"severe"`` or one of the probabilities in
        ``EXCEEDANCE_SIGMA_FT_S`` (10⁻¹, 2·10⁻², 10⁻², 10⁻³, 10⁻⁴, 10⁻⁵, 10⁻⁶) [-].

    Returns
    -------
    float
        Probability of exceedance [-].
    """
    if isinstance(severity, str):
        key = severity.strip().lower()
        if key in SEVERITY_PROBABILITY:
            return SEVERITY_PROBABILITY[key]
    elif not isinstance(severity, bool):
        try:
            value = float(severity)
        except (TypeError, ValueError):
            value = math.nan
        for p in EXCEEDANCE_SIGMA_FT_S:
            if math.isclose(value, p, rel_tol=1e-9):
                return p
    accepted = ", ".join(SEVERITY_PROBABILITY) + " or one of " + ", ".join(
        f"{p:g}" for p in EXCEEDANCE_SIGMA_FT_S)
    raise ValueError(f"unknown turbulence severity {severity!r}; accepted: {accepted}")


def mil_low_altitude(height_m: float, wind_speed_20ft_m_s: float,
                     spec: str = "MIL-F-8785C") -> tuple[FloatArray, FloatArray]:
    """Low-altitude (h < 1000 ft) intensities and scale lengths.

    Parameters
    ----------
    height_m : float
        Height above ground, 0 ≤ h ≤ 304.8 m (1000 ft) [m]; below 10 ft it is clamped.
    wind_speed_20ft_m_s : float
        Mean wind speed at 20 ft, W20 [m/s] (light/moderate/severe: 15/30/45 kt).
    spec : str
        ``"MIL-F-8785C"`` or ``"von-karman"`` (L_w = h, L_v = L_u) or ``"MIL-HDBK-1797"``
        (L_w = h/2, L_v = L_u/2).

    Returns
    -------
    sigma_m_s : ndarray (3,)
        σ_u, σ_v, σ_w [m/s].
    length_m : ndarray (3,)
        L_u, L_v, L_w [m] in the convention of ``spec``.
    """
    _check_spec(spec)
    h = _height_ft(height_m)
    if h > LOW_ALTITUDE_TOP_FT * (1.0 + 1e-12):
        raise ValueError(f"height_m must be <= {LOW_ALTITUDE_TOP_FT * FT_M:.1f} m (1000 ft) for "
                         f"the low-altitude rules; got {height_m!r} (use mil_turbulence)")
    h = min(h, LOW_ALTITUDE_TOP_FT)
    w20 = _check_w20(wind_speed_20ft_m_s)
    k = 0.177 + 0.000823 * h
    sigma_w = 0.1 * w20
    sigma_u = sigma_w / k**0.4
    length_u_ft = h / k**1.2
    sigma = np.array([sigma_u, sigma_u, sigma_w])
    if spec == "MIL-HDBK-1797":
        length_ft = np.array([length_u_ft, length_u_ft / 2.0, h / 2.0])
    else:
        length_ft = np.array([length_u_ft, length_u_ft, h])
    return sigma, length_ft * FT_M


def _high_sigma_ft_s(height_ft: float, probability: float) -> float:
    top = EXCEEDANCE_ALTITUDES_FT[-1]
    if height_ft > top * (1.0 + 1e-12):
        raise ValueError(f"height_m must be <= {top * FT_M:.0f} m ({top:.0f} ft), the top of the "
                         f"MIL-F-8785C exceedance curves; got {height_ft * FT_M:.1f} m")
    return float(np.interp(height_ft, EXCEEDANCE_ALTITUDES_FT, EXCEEDANCE_SIGMA_FT_S[probability]))


def _high_lengths_ft(spec: str) -> FloatArray:
    base = (VON_KARMAN_HIGH_ALTITUDE_LENGTH_FT if spec == "von-karman"
            else DRYDEN_HIGH_ALTITUDE_LENGTH_FT)
    if spec == "MIL-HDBK-1797":
        return np.array([base, base / 2.0, base / 2.0])
    return np.array([base, base, base])


def mil_medium_high_altitude(height_m: float, severity: str | float = "light",
                             spec: str = "MIL-F-8785C") -> tuple[FloatArray, FloatArray]:
    """Medium/high-altitude (h > 2000 ft) intensities and scale lengths.

    σ_u = σ_v = σ_w is interpolated linearly in altitude in the exceedance table
    (``EXCEEDANCE_SIGMA_FT_S``, MIL-F-8785C Fig. 7); L = 1750 ft (Dryden) or 2500 ft
    (von Kármán). The function evaluates the table at any height up to 80 000 ft, also below
    2000 ft (used for the blend), but the standard applies it above 2000 ft.

    Parameters
    ----------
    height_m : float
        Height, at most 24 384 m (80 000 ft) [m].
    severity : str or float
        ``"light"`` (10⁻²), ``"moderate"`` (10⁻³), ``"severe"`` (10⁻⁵) or a tabulated
        probability of exceedance [-].
    spec : str
        ``"MIL-F-8785C"``, ``"MIL-HDBK-1797"`` (L_v = L_w = L_u/2) or ``"von-karman"``.

    Returns
    -------
    sigma_m_s : ndarray (3,)
        σ_u, σ_v, σ_w [m/s].
    length_m : ndarray (3,)
        L_u, L_v, L_w [m] in the convention of ``spec``.
    """
    _check_spec(spec)
    h = _height_ft(height_m)
    sigma = _high_sigma_ft_s(h, probability_of_exceedance(severity)) * FT_M
    return np.full(3, sigma), _high_lengths_ft(spec) * FT_M


def mil_turbulence(height_m: float, wind_speed_20ft_m_s: float | None = None,
                   severity: str | float | None = None,
                   spec: str = "MIL-F-8785C") -> tuple[FloatArray, FloatArray]:
    """σ and L at any height: low-altitude rules, the 1000–2000 ft blend, medium/high altitude.

    Parameters
    ----------
    height_m : float
        Height above ground [m].
    wind_speed_20ft_m_s : float, optional
        W20 [m/s]; needed below 2000 ft. If omitted it is taken from ``severity``
        (light/moderate/severe → 15/30/45 kt).
    severity : str or float, optional
        Severity name or probability of exceedance; needed above 1000 ft.
    spec : str
        ``"MIL-F-8785C"``, ``"MIL-HDBK-1797"`` or ``"von-karman"``.

    Returns
    -------
    sigma_m_s : ndarray (3,)
        σ_u, σ_v, σ_w [m/s].
    length_m : ndarray (3,)
        L_u, L_v, L_w [m] in the convention of ``spec``.
    """
    _check_spec(spec)
    h = _height_ft(height_m)
    if wind_speed_20ft_m_s is None and isinstance(severity, str) \
            and severity.strip().lower() in SEVERITY_W20_KT:
        wind_speed_20ft_m_s = SEVERITY_W20_KT[severity.strip().lower()] * KT_M_S
    if h < HIGH_ALTITUDE_BOTTOM_FT and wind_speed_20ft_m_s is None:
        raise ValueError("wind_speed_20ft_m_s is needed below 2000 ft (609.6 m); give it or a "
                         "severity of light, moderate or severe")
    if h > LOW_ALTITUDE_TOP_FT and severity is None:
        raise ValueError("severity is needed above 1000 ft (304.8 m); accepted: light, moderate, "
                         "severe or a probability of exceedance")
    if h <= LOW_ALTITUDE_TOP_FT:
        return mil_low_altitude(h * FT_M, wind_speed_20ft_m_s, spec)
    if h >= HIGH_ALTITUDE_BOTTOM_FT:
        return mil_medium_high_altitude(h * FT_M, severity, spec)
    s_lo, l_lo = mil_low_altitude(LOW_ALTITUDE_TOP_FT * FT_M, wind_speed_20ft_m_s, spec)
    s_hi, l_hi = mil_medium_high_altitude(HIGH_ALTITUDE_BOTTOM_FT * FT_M, severity, spec)
    t = (h - LOW_ALTITUDE_TOP_FT) / (HIGH_ALTITUDE_BOTTOM_FT - LOW_ALTITUDE_TOP_FT)
    return s_lo + t * (s_hi - s_lo), l_lo + t * (l_hi - l_lo)
