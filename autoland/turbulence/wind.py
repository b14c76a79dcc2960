"""Steady wind, the MIL-F-8785C logarithmic wind shear, and the discrete 1 − cos gust.

Directions follow the meteorological convention at the edges: a wind is given by the direction
it blows **from**, in degrees true. Inside, vectors are the velocity of the air in local NED
(north, east, down) [m/s], i.e. the direction the air moves **toward** — a wind from 270°
(west) has a positive east component. (JSBSim's ``psiw`` is the direction toward; the flight
model wrapper converts.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from autoland.turbulence.mil import FT_M

FloatArray = NDArray[np.float64]

#: Surface roughness length of the MIL-F-8785C shear law [ft]: terminal phases, other phases.
Z0_TERMINAL_FT = 0.15
Z0_OTHER_FT = 2.0
_AXES = {"u": 0, "v": 1, "w": 2}


def _finite(value: float, name: str, unit: str, minimum: float | None = None,
            strict: bool = False) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        x = math.nan
    ok = math.isfinite(x) and (minimum is None or (x > minimum if strict else x >= minimum))
    if not ok:
        bound = "" if minimum is None else f" {'>' if strict else '>='} {minimum:g}"
        raise ValueError(f"{name} must be a finite number{bound} [{unit}]; got {value!r}")
    return x


def log_wind_shear(speed_20ft_m_s: float, height_m: ArrayLike,
                   terminal: bool = True) -> FloatArray:
    """Mean wind speed at a height by the MIL-F-8785C logarithmic law.

    u(h) = W20 ln(h/z₀) / ln(20/z₀), heights in feet inside, z₀ = 0.15 ft in terminal flight
    phases (take-off, approach, landing) and 2 ft otherwise; zero at and below z₀.

    Parameters
    ----------
    speed_20ft_m_s : float
        Mean wind speed at 20 ft (6.096 m), W20 >= 0 [m/s].
    height_m : array_like
        Height(s) above ground [m].
    terminal : bool
        True for terminal phases (z₀ = 0.15 ft), False otherwise (z₀ = 2 ft).

    Returns
    -------
    ndarray
        Wind speed at each height [m/s], same shape as ``height_m``.
    """
    w20 = _finite(speed_20ft_m_s, "speed_20ft_m_s", "m/s", minimum=0.0)
    h_ft = np.asarray(height_m, dtype=float) / FT_M
    if not np.all(np.isfinite(h_ft)):
        raise ValueError(f"height_m must be finite [m]; got {height_m!r}")
    z0 = Z0_TERMINAL_FT if terminal else Z0_OTHER_FT
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.log(np.maximum(h_ft, z0) / z0) / math.log(20.0 / z0)
    return w20 * np.where(h_ft > z0, ratio, 0.0)


def wind_ned_m_s(speed_m_s: float, from_deg_true: float) -> FloatArray:
    """Velocity of the air in local NED for a wind given the meteorological way.

    The one conversion of a steady wind's speed and direction to a vector: the air moves
    toward the opposite of the direction it blows from.

    Parameters
    ----------
    speed_m_s : float
        Wind speed [m/s].
    from_deg_true : float
        Direction the wind blows from, clockwise from true north [deg].

    Returns
    -------
    ndarray (3,)
        North, east, down components [m/s] (down is 0).
    """
    toward = math.radians(from_deg_true + 180.0)
    return np.array([math.cos(toward), math.sin(toward), 0.0]) * speed_m_s


@dataclass(frozen=True)
class SteadyWind:
    """A steady horizontal wind given the meteorological way.

    Parameters
    ----------
    speed_m_s : float
        Wind speed >= 0 [m/s] (the speed at 20 ft when used with a shear height).
    from_deg_true : float
        Direction the wind blows from, clockwise from true north [deg].
    """

    speed_m_s: float
    from_deg_true: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "speed_m_s",
                           _finite(self.speed_m_s, "speed_m_s", "m/s", minimum=0.0))
        object.__setattr__(self, "from_deg_true",
                           _finite(self.from_deg_true, "from_deg_true", "deg"))

    def ned_m_s(self, height_m: float | None = None, terminal: bool = True) -> FloatArray:
        """Velocity of the air in local NED: where the wind blows toward.

        Parameters
        ----------
        height_m : float, optional
            If given, :attr:`speed_m_s` is taken as W20 and scaled to this height above ground
            by :func:`log_wind_shear` [m].
        terminal : bool
            Shear roughness for terminal phases (see :func:`log_wind_shear`).

        Returns
        -------
        ndarray (3,)
            North, east, down components [m/s] (down is 0).
        """
        speed = self.speed_m_s if height_m is None else float(
            log_wind_shear(self.speed_m_s, height_m, terminal))
        return wind_ned_m_s(speed, self.from_deg_true)


@dataclass(frozen=True)
class OneMinusCosineGust:
    """Discrete gust of MIL-F-8785C §3.7.4 as a function of the distance flown.

    V(x) = 0 before the gust, (V_m/2)(1 − cos(π x'/d_m)) for 0 ≤ x' = x − start ≤ d_m, and
    V_m after it (the ramp holds, as the specification writes it). With ``ramp_down=True`` the
    same formula runs on to x' = 2d_m, back to 0, and stays 0: the full 1 − cos bump.

    Parameters
    ----------
    amplitude_m_s : float
        Gust amplitude V_m [m/s] (sign gives the direction along the axis).
    length_m : float
        Gust length d_m > 0 [m] (the ramp length).
    start_m : float
        Distance flown at which the gust starts [m].
    axis : str
        ``"u"``, ``"v"`` or ``"w"`` (turbulence axes; w positive down).
    ramp_down : bool
        If True, return to zero over a second d_m.
    """

    amplitude_m_s: float
    length_m: float
    start_m: float = 0.0
    axis: str = "w"
    ramp_down: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "amplitude_m_s",
                           _finite(self.amplitude_m_s, "amplitude_m_s", "m/s"))
        object.__setattr__(self, "length_m",
                           _finite(self.length_m, "length_m", "m", minimum=0.0, strict=True))
        object.__setattr__(self, "start_m", _finite(self.start_m, "start_m", "m"))
        if self.axis not in _AXES:
            raise ValueError(f"axis must be one of u, v, w; got {self.axis!r}")

    def velocity_m_s(self, distance_m: ArrayLike) -> FloatArray:
        """Gust speed along :attr:`axis` at the given distance(s) flown.

        Parameters
        ----------
        distance_m : array_like
            Distance flown along the path [m].

        Returns
        -------
        ndarray
            Gust speed [m/s], same shape as ``distance_m``.
        """
        x = np.asarray(distance_m, dtype=float) - self.start_m
        end = 2.0 * self.length_m if self.ramp_down else self.length_m
        shape = 0.5 * (1.0 - np.cos(np.pi * np.clip(x, 0.0, end) / self.length_m))
        if self.ramp_down:
            shape = np.where(x >= end, 0.0, shape)
        return self.amplitude_m_s * np.where(x <= 0.0, 0.0, shape)

    def vector_m_s(self, distance_m: ArrayLike) -> FloatArray:
        """Gust as (u, v, w) vectors at the given distance(s) flown.

        Parameters
        ----------
        distance_m : array_like
            Distance flown along the path [m].

        Returns
        -------
        ndarray (..., 3)
            u, v, w gust components [m/s].
        """
        speed = self.velocity_m_s(distance_m)
        out = np.zeros(np.shape(speed) + (3,))
        out[..., _AXES[self.axis]] = speed
        return out
