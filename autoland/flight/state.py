"""Truth state and control inputs exchanged with the flight model (SI, runway frame)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from autoland.frames import FloatArray

# Contact points in the order every airframe used here declares them (JSBSim gear/unit[i]).
CONTACT_NAMES = ("nose", "left_main", "right_main", "tail", "left_wingtip", "right_wingtip")


@dataclass(frozen=True, slots=True)
class State:
    """Truth state of the aircraft.

    Attributes
    ----------
    t_s : float
        Simulation time [s].
    position_m : ndarray (3,)
        Body reference point (JSBSim's CG) in the runway frame (X along, Y up, Z right) [m].
    velocity_m_s : ndarray (3,)
        Inertial (ground-relative) velocity in the runway frame [m/s].
    ypr_rad : ndarray (3,)
        Yaw (heading minus runway heading), pitch, roll [rad] (see :mod:`autoland.frames`).
    body_rates_rad_s : ndarray (3,)
        p, q, r in body FRD [rad/s].
    specific_force_m_s2 : ndarray (3,)
        Non-gravitational acceleration at the CG in body FRD [m/s²] (what an ideal
        accelerometer reads; about (0, 0, −9.8) in level flight).
    airspeed_m_s : float
        True airspeed [m/s].
    alpha_rad, beta_rad : float
        Angle of attack and sideslip [rad].
    height_agl_m : float
        Height of the CG above the ground [m].
    wind_m_s : ndarray (3,)
        Total wind (steady + gust) at the aircraft in the runway frame [m/s].
    weight_on_wheels : tuple of bool
        Contact flags in :data:`CONTACT_NAMES` order (missing contacts are False).
    """

    t_s: float
    position_m: FloatArray
    velocity_m_s: FloatArray
    ypr_rad: FloatArray
    body_rates_rad_s: FloatArray
    specific_force_m_s2: FloatArray
    airspeed_m_s: float
    alpha_rad: float
    beta_rad: float
    height_agl_m: float
    wind_m_s: FloatArray
    weight_on_wheels: tuple[bool, ...]

    @property
    def ground_speed_m_s(self) -> float:
        v = self.velocity_m_s
        return float(np.hypot(v[0], v[2]))

    @property
    def track_rad(self) -> float:
        """Ground track relative to the runway heading [rad] (positive toward +Z)."""
        return float(np.arctan2(self.velocity_m_s[2], self.velocity_m_s[0]))

    @property
    def flight_path_rad(self) -> float:
        """Inertial flight-path angle [rad] (negative descending)."""
        return float(np.arctan2(self.velocity_m_s[1], self.ground_speed_m_s))

    @property
    def sink_rate_m_s(self) -> float:
        """Descent rate [m/s] (positive down)."""
        return float(-self.velocity_m_s[1])


@dataclass(slots=True)
class Controls:
    """Control inputs, normalised, in physical sign conventions (the flight model maps them).

    Attributes
    ----------
    aileron_inner, aileron_outer : float
        Inner and outer aileron sections, −1..1, positive rolls right.
    elevator : float
        −1..1, positive pitches nose UP (pull).
    rudder : float
        −1..1, positive yaws nose RIGHT.
    throttle : float
        0..1.
    flaps : float
        0..1 of full flap.
    brake_left, brake_right : float
        0..1.
    steer : float
        Nose-wheel steering −1..1, positive turns right.
    speedbrake : float
        Airbrakes 0..1 of full travel (ignored by airframes without them).
    """

    aileron_inner: float = 0.0
    aileron_outer: float = 0.0
    elevator: float = 0.0
    rudder: float = 0.0
    throttle: float = 0.0
    flaps: float = 0.0
    brake_left: float = 0.0
    brake_right: float = 0.0
    steer: float = 0.0
    speedbrake: float = 0.0
