"""Continuous channel: small control-law building blocks (scalar, allocation-free).

They run at controller rate inside the closed loop, so they use plain floats and ``math``:
numpy's per-call overhead on 3-vectors would cost more than the FDM step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from autoland.constants import G0


def clamp(v: float, lo: float, hi: float) -> float:
    """``v`` held inside [lo, hi].

    Parameters
    ----------
    v : float
        Value, in any unit.
    lo, hi : float
        Bounds, in the unit of ``v`` (``lo`` ≤ ``hi``).
    """
    return lo if v < lo else hi if v > hi else v


def wrap(a: float) -> float:
    """Wrap an angle to [−π, π) [rad].

    Parameters
    ----------
    a : float
        Angle [rad].
    """
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(slots=True)
class PI:
    """Proportional–integral term with a clamped integrator (anti-windup).

    Parameters
    ----------
    kp : float
        Proportional gain [output unit per error unit].
    ki : float
        Integral gain [output unit per error unit per s].
    limit : float
        The integrator is held inside ±limit [output unit].
    integral : float
        Initial integrator state [output unit], e.g. the trimmed control.
    """

    kp: float
    ki: float
    limit: float
    integral: float = 0.0

    def update(self, error: float, dt: float, freeze: bool = False) -> float:
        """Integrate ``error`` over ``dt`` and return the PI output.

        Parameters
        ----------
        error : float
            Command minus measurement [error unit].
        dt : float
            Time step [s].
        freeze : bool
            Hold the integrator (the output downstream is saturated).
        """
        if not freeze and self.ki != 0.0:
            self.integral = clamp(self.integral + self.ki * error * dt, -self.limit, self.limit)
        return self.kp * error + self.integral

    def reset(self, integral: float = 0.0) -> None:
        """Set the integrator state.

        Parameters
        ----------
        integral : float
            New integrator state [output unit].
        """
        self.integral = integral


@dataclass(slots=True)
class RateLimiter:
    """Limits how fast a command may change [unit/s].

    Parameters
    ----------
    rate : float
        Largest change per second [unit/s].
    value : float
        Initial output [unit].
    """

    rate: float
    value: float = 0.0

    def update(self, target: float, dt: float) -> float:
        """Move the output toward ``target`` by at most ``rate·dt`` and return it.

        Parameters
        ----------
        target : float
            Wanted output [unit].
        dt : float
            Time step [s].
        """
        step = self.rate * dt
        self.value += clamp(target - self.value, -step, step)
        return self.value


def commanded_roll(
    track_error_rad: float,
    airspeed_m_s: float,
    k_track_per_s: float,
    roll_limit_rad: float,
    g: float = G0,
) -> float:
    """Commanded roll from track error: a coordinated turn at rate k·Δχ [rad].

    tan φ = V χ̇ / g with χ̇ = k_track Δχ.

    Parameters
    ----------
    track_error_rad : float
        Commanded minus actual ground track [rad].
    airspeed_m_s : float
        Airspeed [m/s].
    k_track_per_s : float
        Track-rate gain [1/s].
    roll_limit_rad : float
        Bank limit [rad].
    g : float
        Gravity [m/s²].
    """
    return clamp(
        math.atan(airspeed_m_s * k_track_per_s * track_error_rad / g),
        -roll_limit_rad,
        roll_limit_rad,
    )


def commanded_load_factor(
    gamma_rate_cmd_rad_s: float,
    gamma_rad: float,
    roll_rad: float,
    airspeed_m_s: float,
    g: float = G0,
) -> float:
    """The paper's commanded normal load factor: n = cos γ / cos φ + V γ̇_c / g [-].

    Parameters
    ----------
    gamma_rate_cmd_rad_s : float
        Commanded flight-path rate [rad/s].
    gamma_rad : float
        Flight-path angle [rad].
    roll_rad : float
        Bank [rad] (cos φ is floored at 0.3).
    airspeed_m_s : float
        Airspeed [m/s].
    g : float
        Gravity [m/s²].
    """
    return (
        math.cos(gamma_rad) / max(math.cos(roll_rad), 0.3) + airspeed_m_s * gamma_rate_cmd_rad_s / g
    )


def pitch_rate_for_load_factor(
    n_cmd: float, gamma_rad: float, roll_rad: float, airspeed_m_s: float, g: float = G0
) -> float:
    """Body pitch rate that realises a normal load factor in a banked turn [rad/s].

    q = (g/V)(n − cos γ cos φ): the part of the normal acceleration not spent against gravity
    turns the velocity vector in the aircraft's plane of symmetry.

    Parameters
    ----------
    n_cmd : float
        Commanded normal load factor [-].
    gamma_rad : float
        Flight-path angle [rad].
    roll_rad : float
        Bank [rad].
    airspeed_m_s : float
        Airspeed [m/s] (floored at 1 m/s).
    g : float
        Gravity [m/s²].
    """
    return g / max(airspeed_m_s, 1.0) * (n_cmd - math.cos(gamma_rad) * math.cos(roll_rad))
