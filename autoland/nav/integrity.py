"""GPS integrity: the χ² gates, the innovation-mean test for a slowly walking spoof, GPS
exclusion, and the protection levels.

Each GPS fix's position and velocity innovations are gated separately (3 dof each, on their
blocks of S) at ``gate_probability`` and pushed into a window of the last ``spoof_window``
fixes. The mean innovation ȳ of a window of N white innovations has covariance ΣS/N², so
T = ȳᵀ (ΣS/N²)⁻¹ ȳ is χ² with 3 dof while GPS agrees with the INS (and vision). GPS is excluded
for the rest of the run when T exceeds its χ² quantile at false-alarm probability
``spoof_false_alarm`` for ``spoof_confirm`` fixes in a row (a slowly walking offset shows as
a mean), or when ``gps_reject_limit`` fixes in a row fail the gate (a jump, or a spoofed
velocity).

Protection levels from the covariance in the way of SBAS precision approach:
HPL = K_H · (semi-major axis of the horizontal (X, Z) 1-σ ellipse), VPL = K_V · σ_Y, and the
lateral LPL = K_V · σ_Z across the runway.
"""

from __future__ import annotations

import math

import numpy as np

from autoland.chi2 import chi2_quantile
from autoland.frames import FloatArray
from autoland.nav.config import NavConfig
from autoland.nav.log import NavLog


class InnovationMeanTest:
    """Windowed innovation-mean test: T = ȳᵀ (ΣS/N²)⁻¹ ȳ over the last N innovations.

    Parameters
    ----------
    window : int
        N [-].
    dof : int
        Innovation dimension [-].
    threshold : float
        χ²(dof) quantile to exceed [-].
    """

    def __init__(self, window: int, dof: int, threshold: float):
        self.window = window
        self.threshold = threshold
        self._y = np.zeros((window, dof))
        self._s = np.zeros((window, dof, dof))
        self._ys = np.zeros(dof)
        self._ss = np.zeros((dof, dof))
        self._k = 0
        self.last = math.nan

    def add(self, y: FloatArray, s: FloatArray) -> bool:
        """Add one innovation; True if the window is full and T > threshold.

        Parameters
        ----------
        y : ndarray (dof,)
            Innovation [SI].
        s : ndarray (dof, dof)
            Its covariance [SI²].
        """
        i = self._k % self.window
        self._ys += y - self._y[i]
        self._ss += s - self._s[i]
        self._y[i] = y
        self._s[i] = s
        self._k += 1
        if self._k < self.window:
            return False
        n = self.window
        # Running sums (re-summed every window to shed round-off).
        if self._k % self.window == 0:
            self._ys = self._y.sum(axis=0)
            self._ss = self._s.sum(axis=0)
        mean = self._ys / n
        s_mean = self._ss / (n * n)
        self.last = quad3(s_mean, mean) if len(mean) == 3 else float(
            mean @ np.linalg.solve(s_mean, mean))
        return self.last > self.threshold


class GpsIntegrity:
    """Gates each GPS fix and decides when GPS is excluded (see the module docstring).

    Parameters
    ----------
    config : NavConfig
    log : NavLog
        Where the gated updates and the events (lost, regained, excluded) go.

    Attributes
    ----------
    excluded : bool
        GPS is excluded for the rest of the run.
    excluded_s : float or None
        When it was excluded [s].
    """

    def __init__(self, config: NavConfig, log: NavLog):
        self.config = config
        self.log = log
        self.gate = chi2_quantile(3, config.gate_probability)
        thr = chi2_quantile(3, 1.0 - config.spoof_false_alarm)
        self.mean_position = InnovationMeanTest(config.spoof_window, 3, thr)
        self.mean_velocity = InnovationMeanTest(config.spoof_window, 3, thr)
        self.excluded = False
        self.excluded_s: float | None = None
        self.lost = False
        self._rejects = 0
        self._spoof_streak = 0

    def usable(self, t_s: float, has_fix: bool) -> bool:
        """Whether a GPS epoch is to be used: not excluded and with a fix (records GPS lost
        and regained).

        Parameters
        ----------
        t_s : float
            Time of the epoch [s].
        has_fix : bool
            The receiver delivered a fix.
        """
        if self.excluded:
            return False
        if not has_fix:
            if not self.lost:
                self.lost = True
                self.log.event(t_s, "GPS lost: no fix")
            return False
        if self.lost:
            self.lost = False
            self.log.event(t_s, "GPS fix regained")
        return True

    def check(self, t_s: float, y: FloatArray, s_position: FloatArray, s_velocity: FloatArray
              ) -> tuple[bool, bool]:
        """Gate one fix's position and velocity innovations and run the exclusion tests.

        Parameters
        ----------
        t_s : float
            Time of the fix [s].
        y : ndarray (6,)
            Position [m] and velocity [m/s] innovations.
        s_position, s_velocity : ndarray (3, 3)
            Their blocks of the innovation covariance [m², m²/s²].

        Returns
        -------
        position_ok, velocity_ok : bool
            Whether each passed its gate.
        """
        nis_p, nis_v = quad3(s_position, y[:3]), quad3(s_velocity, y[3:])
        ok_p, ok_v = nis_p <= self.gate, nis_v <= self.gate
        self.log.update(t_s, "gps position", nis_p, 3, ok_p)
        self.log.update(t_s, "gps velocity", nis_v, 3, ok_v)
        mean_p = self.mean_position.add(y[:3], s_position)
        mean_v = self.mean_velocity.add(y[3:], s_velocity)
        cfg = self.config
        self._rejects = 0 if (ok_p and ok_v) else self._rejects + 1
        self._spoof_streak = self._spoof_streak + 1 if (mean_p or mean_v) else 0
        if self._spoof_streak >= cfg.spoof_confirm:
            which = self.mean_position if mean_p else self.mean_velocity
            self._exclude(t_s, f"spoofing detected (innovation-mean test over "
                               f"{cfg.spoof_window} fixes, T = {which.last:.1f} > "
                               f"{which.threshold:.1f})")
        elif self._rejects >= cfg.gps_reject_limit:
            self._exclude(t_s, f"{self._rejects} consecutive fixes failed the χ² gate "
                               f"(P = {cfg.gate_probability:g})")
        return ok_p, ok_v

    def _exclude(self, t_s: float, why: str) -> None:
        self.excluded = True
        self.excluded_s = t_s
        self.log.event(t_s, f"GPS excluded: {why}")


def protection_levels(position_covariance: FloatArray, k_h: float, k_v: float
                      ) -> tuple[float, float]:
    """(HPL, VPL) [m] of a runway-frame position covariance (the horizontal plane is X, Z).

    Parameters
    ----------
    position_covariance : ndarray (3, 3)
        Position covariance [m²].
    k_h, k_v : float
        Multipliers of the horizontal semi-major and the vertical sigma [-].
    """
    (a, _, c), (_, y, _), (_, _, b) = position_covariance.tolist()
    lam = 0.5 * (a + b) + math.sqrt(max(0.25 * (a - b) ** 2 + c * c, 0.0))
    return k_h * math.sqrt(max(lam, 0.0)), k_v * math.sqrt(max(y, 0.0))


def lateral_protection_level(position_covariance: FloatArray, k_v: float) -> float:
    """LPL [m]: ``k_v`` times σ_Z, the one-dimensional multiplier across the runway.

    Parameters
    ----------
    position_covariance : ndarray (3, 3)
        Runway-frame position covariance [m²].
    k_v : float
        Multiplier [-].
    """
    return k_v * math.sqrt(max(position_covariance[2, 2], 0.0))


def quad3(s: FloatArray, y: FloatArray) -> float:
    """yᵀ S⁻¹ y for a symmetric 3×3 S (adjugate, in floats; inf if S is singular).

    Parameters
    ----------
    s : ndarray (3, 3)
        Symmetric matrix [SI²].
    y : ndarray (3,)
        Vector [SI].
    """
    (a, b, c), (_, d, e), (_, _, f) = s.tolist()
    x, u, w = y.tolist()
    ca, cb, cc = d * f - e * e, c * e - b * f, b * e - c * d
    det = a * ca + b * cb + c * cc
    if not det > 0.0:
        return math.inf
    cd, ce, cf = a * f - c * c, b * c - a * e, a * d - b * b
    return (ca * x * x + cd * u * u + cf * w * w
            + 2.0 * (cb * x * u + cc * x * w + ce * u * w)) / det
