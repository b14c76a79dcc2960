"""What the filter navigator is given: typed measurement records (runway frame, SI).

:class:`~autoland.nav.suite.SensorSuite` makes them from the truth; the estimator
(:class:`~autoland.nav.estimator.EkfNavigator`) sees nothing else, so a recorded stream of
them (:class:`Measurements` per controller tick and :class:`VisionFix` in between, in the
order they arrived) replays a run's estimates exactly (:func:`~autoland.nav.estimator.replay`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from autoland.frames import FloatArray
from autoland.nav.sensors import GpsFix


@dataclass(frozen=True, slots=True)
class ImuReading:
    """One IMU reading: averages over an interval ending at the reading.

    Attributes
    ----------
    dt_s : float
        Length of the interval [s] (> 0).
    gyro_rad_s : sequence of 3 float
        Body rates, body FRD [rad/s].
    accel_m_s2 : sequence of 3 float
        Specific force, body FRD [m/s²].
    """

    dt_s: float
    gyro_rad_s: Sequence[float]
    accel_m_s2: Sequence[float]


@dataclass(frozen=True, slots=True)
class GpsEpoch:
    """A GPS epoch: a fix, or None when the receiver has none (jammed).

    Attributes
    ----------
    fix : GpsFix or None
    """

    fix: GpsFix | None


@dataclass(frozen=True, slots=True)
class Alignment:
    """The INS alignment the filter starts from (the first tick only).

    Attributes
    ----------
    gps : GpsEpoch or None
        The GPS epoch at alignment (None without a GPS receiver); with a fix, position and
        velocity are the fix's.
    position_m : ndarray (3,) or None
        Without a GPS fix: the position handed over by the aided INS before the approach [m].
    velocity_m_s : ndarray (3,) or None
        Same for velocity [m/s].
    position_sigma_m : ndarray (3,) or None
        1-σ error of ``position_m`` per runway axis [m].
    velocity_sigma_m_s : float
        1-σ error of ``velocity_m_s`` per axis [m/s].
    c_rb : ndarray (3, 3)
        Levelled attitude with the compass heading, runway ← body FRD [-].
    """

    gps: GpsEpoch | None
    position_m: FloatArray | None
    velocity_m_s: FloatArray | None
    position_sigma_m: FloatArray | None
    velocity_sigma_m_s: float
    c_rb: FloatArray


@dataclass(frozen=True, slots=True)
class Measurements:
    """What the sensors deliver at one controller tick.

    Attributes
    ----------
    t_s : float
        Time of the tick [s].
    imu : tuple of ImuReading
        Readings since the previous tick, in time order.
    alignment : Alignment or None
        At the first tick only.
    gps : GpsEpoch or None
        When a GPS epoch is due.
    baro_m : float or None
        Barometric height when a reading is due [m].
    compass_rad : float or None
        Magnetic heading relative to the runway when a reading is due [rad].
    airspeed_m_s : float
        True airspeed (air data) [m/s]; NaN on a tick earlier than the last.
    radio_altitude_m : float or None
        Radio altimeter height of the CG [m]; None beyond its range.
    weight_on_wheels : tuple of bool
        Squat switches.
    """

    t_s: float
    imu: tuple[ImuReading, ...] = ()
    alignment: Alignment | None = None
    gps: GpsEpoch | None = None
    baro_m: float | None = None
    compass_rad: float | None = None
    airspeed_m_s: float = float("nan")
    radio_altitude_m: float | None = None
    weight_on_wheels: tuple[bool, ...] = ()


@dataclass(frozen=True, slots=True)
class VisionFix:
    """A vision pose fix as handed to the navigator (unvalidated: the navigator refuses a
    malformed one).

    Attributes
    ----------
    t_s : float
        Time of validity (the camera frame's) [s].
    body_position_m : array (3,)
        Body reference point (CG), runway frame [m].
    body_ypr_rad : array (3,)
        Yaw, pitch, roll relative to the runway [rad].
    covariance : array (6, 6)
        Of (X, Y, Z, yaw, pitch, roll) [m², m·rad, rad²].
    """

    t_s: Any
    body_position_m: Any
    body_ypr_rad: Any
    covariance: Any
