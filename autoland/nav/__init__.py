"""Navigation: what the controller believes about the aircraft.

The loop hands each navigator the truth :class:`~autoland.flight.State` at controller rate
and gets a :class:`NavEstimate` back. ``truth`` and ``noisy`` are idealised; ``gps-ins``,
``vision-ins`` and ``vision-gps-ins`` (:mod:`autoland.nav.navigators`) are a sensor suite
(:mod:`autoland.nav.suite`: IMU, barometer, compass, GPS with jamming and spoofing faults of
:mod:`autoland.nav.faults`) that turns the truth into measurement records
(:mod:`autoland.nav.measurements`), and an estimator that sees only those and the vision pose
fixes (:mod:`autoland.nav.estimator`: the error-state EKF of :mod:`autoland.nav.ekf`, GPS
integrity of :mod:`autoland.nav.integrity`, vision fusion of :mod:`autoland.nav.fusion`).
:mod:`autoland.nav.synthetic` makes consistent truth without JSBSim for tests and benchmarks.
"""

from autoland.nav.base import (
    NAVIGATORS,
    NavEstimate,
    Navigator,
    NoisyTruthNavigator,
    TruthNavigator,
)
from autoland.nav.config import NavConfig
from autoland.nav.estimator import EkfNavigator, replay
from autoland.nav.faults import FaultStart, GpsFault, parse_gps_fault
from autoland.nav.measurements import Measurements, VisionFix
from autoland.nav.navigators import (
    FilterNavigator,
    GpsInsNavigator,
    VisionGpsInsNavigator,
    VisionInsNavigator,
    make_navigator,
)
from autoland.nav.suite import SensorSuite
from autoland.nav.vision import body_fix_from_camera

__all__ = [
    "NAVIGATORS",
    "EkfNavigator",
    "FaultStart",
    "FilterNavigator",
    "GpsFault",
    "GpsInsNavigator",
    "Measurements",
    "NavConfig",
    "NavEstimate",
    "Navigator",
    "NoisyTruthNavigator",
    "SensorSuite",
    "TruthNavigator",
    "VisionGpsInsNavigator",
    "VisionFix",
    "VisionInsNavigator",
    "body_fix_from_camera",
    "make_navigator",
    "parse_gps_fault",
    "replay",
]
