"""Filter navigators: ``gps-ins``, ``vision-ins`` and ``vision-gps-ins``.

Each is a :class:`~autoland.nav.suite.SensorSuite` (truth → measurements) feeding an
:class:`~autoland.nav.estimator.EkfNavigator` (measurements → estimate), behind the
:class:`~autoland.nav.base.Navigator` interface the loop calls.

Calling pattern (the loop)
--------------------------
``update(truth)`` once per controller tick (60 Hz in the loop) senses, propagates the INS over
the time since the previous call and applies the aiding measurements that are due; the loop
hands the inertial truth of every FDM step to :meth:`FilterNavigator.feed_inertial`. Vision
fixes arrive asynchronously through :meth:`FilterNavigator.add_vision_fix` with their time of
validity (see :mod:`autoland.nav.fusion`). The most accurate order is ``update(truth)`` →
``predicted_body_pose()`` → camera frame → ``add_vision_fix(truth.t_s, ...)`` (lag 0); a second
``update`` with the same truth then returns a fresh estimate that includes the fix. The loop
may ask :meth:`FilterNavigator.predicted_body_pose` for the ROI prediction and the pose
solver's zero approximation.

Driving it from the JSBSim loop: pass ``imu_gyro_end_weight = (d − 1)/(2d)`` for a truth read
every d FDM steps (0 when every step is fed, 0.25 for 60 Hz states at 120 Hz; see
:class:`autoland.nav.sensors.Imu`), and ``gravity_m_s2`` if the runway's local gravity is known
(JSBSim's differs from g₀ by a few mm/s², which the accelerometer-bias states otherwise absorb,
as they absorb the Coriolis acceleration, 2Ω×v ≈ 3 mm/s², that this flat, non-rotating
mechanisation leaves out).

Every update is gated: its NIS against the χ² quantile at ``gate_probability`` (0.9999: a
consistent measurement is refused once in 10 000); GPS fault detection and exclusion are
:mod:`autoland.nav.integrity`'s.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from autoland.flight.state import State
from autoland.frames import FloatArray
from autoland.nav import ekf as E
from autoland.nav.base import (
    NAVIGATORS,
    NavEstimate,
    Navigator,
    NoisyTruthNavigator,
    TruthNavigator,
)
from autoland.nav.config import NavConfig, as_config
from autoland.nav.estimator import EkfNavigator
from autoland.nav.faults import GpsFault, parse_gps_fault
from autoland.nav.measurements import Measurements, VisionFix
from autoland.nav.sensors import Imu
from autoland.nav.suite import SensorSuite

__all__ = ["FILTER_NAVIGATORS", "FilterNavigator", "GpsInsNavigator", "NavConfig",
           "VisionGpsInsNavigator", "VisionInsNavigator", "make_navigator"]


class FilterNavigator(Navigator):
    """A sensor suite feeding an INS/EKF estimator (base of the three named navigators).

    Parameters
    ----------
    rng : numpy.random.Generator
        The navigation stream (the sensor suite splits it, one child per sensor).
    use_gps, use_vision : bool
        Aiding sources.
    faults : GpsFault, dict or None
        GPS fault schedule (:func:`autoland.nav.faults.parse_gps_fault` form).
    config : NavConfig, optional
    record_measurements : bool
        Keep every tick's :class:`~autoland.nav.measurements.Measurements` and every vision
        fix handed over, in order, in ``measurements`` (for
        :func:`~autoland.nav.estimator.replay`).
    **options
        Any :class:`NavConfig` field, overriding ``config``.

    Attributes
    ----------
    sensors : SensorSuite
    estimator : EkfNavigator
    measurements : list of Measurements or VisionFix
        The recorded stream (empty unless ``record_measurements``).
    """

    wants_inertial = True

    name = "filter"

    def __init__(self, rng: np.random.Generator, *, use_gps: bool, use_vision: bool,
                 faults: GpsFault | dict | None = None, config: NavConfig | None = None,
                 record_measurements: bool = False, **options: Any):
        self.config = cfg = as_config(config, options)
        self.use_gps = use_gps
        self.use_vision = use_vision
        self.fault = parse_gps_fault(faults)
        self.sensors = SensorSuite(rng, cfg, use_gps, self.fault)
        self.estimator = EkfNavigator(cfg, use_gps=use_gps, use_vision=use_vision,
                                      name=self.name)
        self.record_measurements = record_measurements
        self.measurements: list[Measurements | VisionFix] = []

    def update(self, truth: State) -> NavEstimate:
        """Sense at ``truth.t_s`` and return the estimator's estimate (see the module
        docstring).

        Parameters
        ----------
        truth : State
            The true state at this tick.
        """
        m = self.sensors.sense(truth)
        if self.record_measurements:
            self.measurements.append(m)
        return self.estimator.update(m)

    def feed_inertial(self, t_s: float, values: list[float]) -> None:
        """Pass one FDM step's inertial truth to the IMU.

        Parameters
        ----------
        t_s : float
            Time at the end of the step [s].
        values : list of float
            Body rates [rad/s] ×3 and specific force [m/s²] ×3, body FRD.
        """
        self.sensors.feed_inertial(t_s, values)

    def add_vision_fix(self, t_s: float, body_position_m, body_ypr_rad, covariance_6x6) -> bool:
        """Fuse one vision pose fix (:meth:`EkfNavigator.add_vision_fix`, which says when it
        is refused).

        Parameters
        ----------
        t_s : float
            Time of validity of the fix [s].
        body_position_m : array (3,)
            Body reference point, runway frame [m].
        body_ypr_rad : array (3,)
            Yaw, pitch, roll relative to the runway [rad].
        covariance_6x6 : array (6, 6)
            Of (X, Y, Z, yaw, pitch, roll) [m², m·rad, rad²].
        """
        if self.record_measurements:
            self.measurements.append(VisionFix(t_s, body_position_m, body_ypr_rad,
                                               covariance_6x6))
        return self.estimator.add_vision_fix(t_s, body_position_m, body_ypr_rad,
                                             covariance_6x6)

    def predicted_body_pose(self, t_s: float | None = None, covariance: bool = True
                            ) -> tuple[FloatArray, FloatArray, FloatArray | None]:
        """Predicted body pose and covariance (:meth:`EkfNavigator.predicted_body_pose`).

        Parameters
        ----------
        t_s : float, optional
            Time to predict for [s]; default: the filter's time.
        covariance : bool
            Also propagate the pose covariance.
        """
        return self.estimator.predicted_body_pose(t_s, covariance)

    def predict_measurement(self, kind: str, lag_s: float = 0.0
                            ) -> tuple[FloatArray, FloatArray]:
        """Predicted measurement and Jacobian (:meth:`EkfNavigator.predict_measurement`).

        Parameters
        ----------
        kind : str
            ``gps position``, ``gps velocity``, ``baro``, ``compass`` or ``vision``.
        lag_s : float
            Vision: age of the fix [s].
        """
        return self.estimator.predict_measurement(kind, lag_s)

    def protection_levels(self) -> tuple[float, float]:
        """(HPL, VPL) [m] from the current covariance."""
        return self.estimator.protection_levels()

    @property
    def filter(self) -> E.ErrorStateEkf | None:
        """The estimator's filter (None before the first update)."""
        return self.estimator.filter

    @property
    def imu(self) -> Imu:
        """The sensor suite's IMU (its true errors, for tests)."""
        return self.sensors.imu

    @property
    def events(self) -> list[tuple[float, str]]:
        """(time [s], what happened)."""
        return self.estimator.log.events

    @property
    def stats(self) -> dict[str, int]:
        """Counts of accepted / rejected updates per kind."""
        return self.estimator.log.stats

    @property
    def innovations(self) -> list[tuple[float, str, float, int, bool]]:
        """(t [s], kind, NIS, dof, accepted) when ``record_innovations``."""
        return self.estimator.log.innovations

    @property
    def gps_excluded(self) -> bool:
        """GPS is excluded for the rest of the run."""
        return self.estimator.integrity.excluded

    @property
    def gps_excluded_s(self) -> float | None:
        """When GPS was excluded [s]."""
        return self.estimator.integrity.excluded_s


class GpsInsNavigator(FilterNavigator):
    """GPS + IMU + barometer + compass (vision fixes are not used).

    Parameters
    ----------
    rng : numpy.random.Generator
        The navigation stream.
    **options
        As :class:`FilterNavigator` (``faults``, ``config``, ``record_measurements``, any
        :class:`NavConfig` field).
    """

    name = "gps-ins"

    def __init__(self, rng: np.random.Generator, **options: Any):
        super().__init__(rng, use_gps=True, use_vision=False, **options)


class VisionInsNavigator(FilterNavigator):
    """GPS-denied: IMU + barometer + compass + vision fixes.

    Parameters
    ----------
    rng : numpy.random.Generator
        The navigation stream.
    **options
        As :class:`FilterNavigator` (``faults``, ``config``, ``record_measurements``, any
        :class:`NavConfig` field).
    """

    name = "vision-ins"

    def __init__(self, rng: np.random.Generator, **options: Any):
        super().__init__(rng, use_gps=False, use_vision=True, **options)


class VisionGpsInsNavigator(FilterNavigator):
    """All sources: GPS + IMU + barometer + compass + vision fixes.

    Parameters
    ----------
    rng : numpy.random.Generator
        The navigation stream.
    **options
        As :class:`FilterNavigator` (``faults``, ``config``, ``record_measurements``, any
        :class:`NavConfig` field).
    """

    name = "vision-gps-ins"

    def __init__(self, rng: np.random.Generator, **options: Any):
        super().__init__(rng, use_gps=True, use_vision=True, **options)


FILTER_NAVIGATORS = {
    "gps-ins": GpsInsNavigator,
    "vision-ins": VisionInsNavigator,
    "vision-gps-ins": VisionGpsInsNavigator,
}


def make_navigator(name: str, rng: np.random.Generator, **options) -> Navigator:
    """Build a navigator by name.

    Parameters
    ----------
    name : str
        One of :data:`~autoland.nav.base.NAVIGATORS`: ``truth``, ``noisy``, or the filter
        navigators ``gps-ins`` (GPS + IMU + barometer + compass), ``vision-ins`` (GPS-denied:
        IMU + barometer + compass + vision fixes) and ``vision-gps-ins`` (all).
    rng : numpy.random.Generator
        The navigation module's generator (split from the run's).
    **options
        Filter navigators: ``faults`` (a GPS fault: :class:`autoland.nav.faults.GpsFault` or
        its dict form, e.g. ``{"gps_fault": "spoof", "start": {"height_m": 100},
        "rate_m_s": 2.0}``), ``config`` (:class:`NavConfig`), ``record_measurements`` and any
        ``NavConfig`` field (e.g. ``imu="mems"``, ``hal_m=40.0``). ``truth`` and ``noisy``
        accept ``faults`` and ignore it (they have no GPS); other options are an error.

    Raises
    ------
    ValueError
        Unknown name or option.
    """
    if name in ("truth", "noisy"):
        extra = sorted(set(options) - {"faults"})
        if extra:
            raise ValueError(f"navigator {name!r} takes no option {extra[0]!r}")
        return TruthNavigator() if name == "truth" else NoisyTruthNavigator(rng)
    cls = FILTER_NAVIGATORS.get(name)
    if cls is None:
        raise ValueError(f"unknown navigator {name!r}; expected one of {', '.join(NAVIGATORS)}")
    return cls(rng, **options)
