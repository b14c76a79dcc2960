"""Filter navigators: ``gps-ins``, ``vision-ins`` and ``vision-gps-ins``.

Each builds its sensors (:mod:`autoland.nav.sensors`) from the truth it is handed, runs the
error-state EKF of :mod:`autoland.nav.ekf` and returns a :class:`~autoland.nav.base.NavEstimate`.

Calling pattern (the loop)
--------------------------
``update(truth)`` once per controller tick (60 Hz in the loop) propagates the INS over the
time since the previous call, then applies whichever of GPS (5 Hz), barometer (10 Hz) and
compass (10 Hz) are due. The IMU reads either the inertial truth the loop hands over after
every FDM step (:meth:`FilterNavigator.feed_inertial`: an IMU at the FDM rate, 120 Hz, which
is what the loop does), or, without such samples, one reading per ``1/imu_rate_hz`` (default
60 Hz: one per call; a higher rate sub-steps with the truth interpolated linearly between
calls).
Vision fixes arrive asynchronously through :meth:`FilterNavigator.add_vision_fix` with their
time of validity: a fix up to ``vision_max_latency_s`` older or newer than the filter is used
by extrapolating the predicted measurement with the estimated velocity and body rates, with
the last interval's change of the gyro reading (times the lag) added to the fix's attitude
covariance for the angular acceleration the extrapolation misses. The most accurate order is
``update(truth)`` → ``predicted_body_pose()`` → camera frame → ``add_vision_fix(truth.t_s,
...)`` (lag 0); a second ``update`` with the same truth then returns a fresh estimate that
includes the fix. A fix whose update turns the attitude by more than ``vision_iterate_rad`` is
applied as an iterated EKF update (see :meth:`FilterNavigator._iterate_vision`). The loop may
ask :meth:`FilterNavigator.predicted_body_pose` for the ROI prediction and the pose solver's
zero approximation.

Driving it from the JSBSim loop: pass ``imu_gyro_end_weight = (d − 1)/(2d)`` for a truth read
every d FDM steps (0 when every step is fed, 0.25 for 60 Hz states at 120 Hz; see
:class:`autoland.nav.sensors.Imu`),
and ``gravity_m_s2`` if the runway's local gravity is known (JSBSim's differs from g₀ by a
few mm/s², which the accelerometer-bias states otherwise absorb, as they absorb the Coriolis
acceleration, 2Ω×v ≈ 3 mm/s², that this flat, non-rotating mechanisation leaves out).

Initialisation (first ``update``)
---------------------------------
From the first truth state plus sensor errors, with the initial covariance equal to the
distribution of those errors (so the filter starts consistent):

* navigators with GPS (unless it is jammed at the start): position and velocity are the first
  GPS fix (error = −(GPS bias + noise); its correlation with the GPS-bias states is kept);
* otherwise (``vision-ins``, GPS denied): position truth + N(0, σ²) with σ =
  ``initial_position_sigma_m`` (default: the GPS's bias ⊕ noise, i.e. the INS was GPS-aided
  until just before the approach), velocity truth + N(0, ``initial_velocity_sigma_m_s``²);
* roll and pitch: truth + N(0, ``initial_tilt_sigma_rad``²) (0.1°: levelled by the aided INS);
* yaw: the first compass reading (error = −(compass bias + noise), correlated with the
  compass-bias state);
* IMU, barometer biases: zero, with their turn-on ⊕ in-run σ (the accelerometer's also with
  its scale factor times g).

Integrity and validity
----------------------
Protection levels from the covariance in the way of SBAS precision approach:
HPL = K_H · (semi-major axis of the horizontal (X, Z) 1-σ ellipse), K_H = 6.0;
VPL = K_V · σ_Y, K_V = 5.33. ``integrity_m`` is the larger of the two; ``valid`` is False when
HPL > HAL or VPL > VAL (defaults 40 m and 35 m, the LPV-200 alert limits of ICAO Annex 10) or
the filter is not finite.

Outputs
-------
Position, velocity and attitude are the filter's; body rates are the last gyro reading less
the estimated bias and the normal load factor −(f_z − b_z)/g from the accelerometers (the IMU
is at the CG); airspeed comes from the air-data model; height AGL from the radio altimeter up
to 80 m, blended linearly into the filter's height Y above the threshold between 80 and 100 m
(Y assumes the ground under the approach is level with the threshold, as the runway frame and
the flat terrain of the loop do); the squat switches are passed through.

GPS fault detection
-------------------
Every update is gated: its NIS against the χ² quantile at ``gate_probability`` (0.9999: a
consistent measurement is refused once in 10 000). Each GPS fix's position and velocity
innovations are gated separately (3 dof each, on their blocks of S; what passes is applied as
one update) and pushed into a window of the last ``spoof_window`` fixes (10: 2 s at 5 Hz).
The mean innovation ȳ of a window of N white innovations has covariance ΣS/N², so
T = ȳᵀ (ΣS/N²)⁻¹ ȳ is χ² with 3 dof while GPS agrees with the INS (and vision). GPS is excluded
for the rest of the run -- an event is recorded -- when T exceeds its χ² quantile at
false-alarm probability ``spoof_false_alarm`` (1e-6 per test) for ``spoof_confirm`` (2) fixes
in a row (the innovation-mean test: a slowly walking offset shows as a mean), or when
``gps_reject_limit`` (5) fixes in a row fail the gate (a jump, or a spoofed velocity). Without
GPS and vision the filter dead-reckons on the INS with compass and barometer.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from functools import lru_cache
from typing import Any

import numpy as np
from scipy.linalg.lapack import dpotrf as _dpotrf

from autoland.flight.state import State
from autoland.frames import FloatArray
from autoland.nav import ekf as E
from autoland.nav.base import G0, NavEstimate, Navigator
from autoland.nav.faults import GpsFault, GpsFaultMonitor, parse_gps_fault
from autoland.nav.sensors import (
    AirData,
    AirDataSpec,
    Barometer,
    BaroSpec,
    Compass,
    CompassSpec,
    Gps,
    GpsSpec,
    Imu,
    ImuSpec,
    RadioAltimeter,
    RadioAltimeterSpec,
    imu_spec,
    sensor_rngs,
)

DEG = math.pi / 180.0
_I3 = np.eye(3)


@lru_cache(maxsize=64)
def chi2_quantile(dof: int, probability: float) -> float:
    """χ² quantile: the value a χ²(dof) variable stays below with ``probability`` [-]."""
    from scipy.special import chdtri  # (scipy.stats costs ~0.6 s to import)

    return float(chdtri(dof, 1.0 - probability))


@dataclass(frozen=True)
class NavConfig:
    """Options of the filter navigators (all SI).

    Parameters
    ----------
    imu : str or ImuSpec
        IMU grade (``tactical``, ``mems``) or figures.
    imu_rate_hz : float
        IMU readings per second [Hz]; at least one reading per ``update`` call (the loop
        calls at 60 Hz, so 60 Hz means one per call).
    imu_gyro_end_weight : float
        How the IMU emulation averages the truth's body rates over an interval: the weight
        of the end sample (0.5: trapezoid, for smooth truth; 0.25 for the JSBSim loop, whose
        attitude integration lags its reported rates -- see :class:`autoland.nav.sensors.Imu`)
        [-].
    baro, compass, gps, air_data, radio_altimeter : specs
        Sensor figures (:mod:`autoland.nav.sensors`).
    gate_probability : float
        Probability of the χ² innovation gates (a consistent measurement passes with it) [-].
    hal_m, val_m : float
        Horizontal / vertical alert limits [m]: beyond them the estimate is invalid.
    k_h, k_v : float
        Protection-level multipliers of the horizontal semi-major and vertical sigmas [-].
    spoof_window : int
        GPS fixes in the innovation-mean test window [-].
    spoof_false_alarm : float
        False-alarm probability of one innovation-mean test [-].
    spoof_confirm : int
        Consecutive test exceedances before GPS is excluded [-].
    gps_reject_limit : int
        Consecutive gated-out GPS fixes before GPS is excluded [-].
    vision_max_latency_s : float
        Largest |t_nav − t_fix| of a vision fix that is used [s].
    vision_lost_after_s : float
        No accepted fix for this long records "vision lost" [s].
    vision_iterate_rad : float
        A vision update whose attitude correction exceeds this is iterated (iterated EKF)
        [rad].
    vision_reject_limit : int
        Consecutive gated-out, well-formed vision fixes after which the pose is re-initialised
        from the next one (vision is the trusted reference) [-].
    initial_position_sigma_m : tuple of float or None
        1-σ initial position error per runway axis when not started from a GPS fix [m];
        None: the GPS's bias ⊕ noise.
    initial_velocity_sigma_m_s : float
        Same for velocity [m/s].
    initial_tilt_sigma_rad : float
        1-σ initial roll and pitch error [rad].
    gravity_m_s2 : float
        Gravity used by the mechanisation [m/s²].
    covariance_interval_s : float
        Longest deferral of the covariance propagation [s] (the nominal state is propagated
        at every IMU reading; see :meth:`ErrorStateEkf.predict`).
    use_filterpy_update : bool
        Apply the vector updates through filterpy's ``ExtendedKalmanFilter.update`` (same
        result as the default lean Joseph form, slower; for cross-checks).
    record_innovations : bool
        Keep (t, kind, NIS, dof, accepted) of every update in ``innovations`` (tests).
    """

    imu: str | ImuSpec = "tactical"
    imu_rate_hz: float = 60.0
    imu_gyro_end_weight: float = 0.5
    baro: BaroSpec = BaroSpec()
    compass: CompassSpec = CompassSpec()
    gps: GpsSpec = GpsSpec()
    air_data: AirDataSpec = AirDataSpec()
    radio_altimeter: RadioAltimeterSpec = RadioAltimeterSpec()
    gate_probability: float = 0.9999
    hal_m: float = 40.0
    val_m: float = 35.0
    k_h: float = 6.0
    k_v: float = 5.33
    spoof_window: int = 10
    spoof_false_alarm: float = 1e-6
    spoof_confirm: int = 2
    gps_reject_limit: int = 5
    vision_max_latency_s: float = 0.25
    vision_lost_after_s: float = 0.5
    vision_reject_limit: int = 25
    vision_iterate_rad: float = 1e-3
    initial_position_sigma_m: tuple[float, float, float] | None = None
    initial_velocity_sigma_m_s: float = 0.1
    initial_tilt_sigma_rad: float = 0.1 * DEG
    gravity_m_s2: float = G0
    covariance_interval_s: float = 0.1
    use_filterpy_update: bool = False
    record_innovations: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "imu", imu_spec(self.imu))
        for name in ("imu_rate_hz", "hal_m", "val_m", "k_h", "k_v", "vision_max_latency_s",
                     "vision_lost_after_s", "initial_velocity_sigma_m_s", "gravity_m_s2",
                     "vision_iterate_rad",
                     "covariance_interval_s"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name}: expected a positive number, got {v!r}")
        for name in ("gate_probability", "spoof_false_alarm"):
            v = getattr(self, name)
            if not (isinstance(v, float) and 0.0 < v < 1.0):
                raise ValueError(f"{name}: expected a probability in (0, 1), got {v!r}")
        for name in ("spoof_window", "spoof_confirm", "gps_reject_limit", "vision_reject_limit"):
            v = getattr(self, name)
            if not (isinstance(v, int) and v >= 1):
                raise ValueError(f"{name}: expected an integer ≥ 1, got {v!r}")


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
        """Add one innovation (y [SI], S [SI²]); True if the window is full and T > threshold."""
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
        self.last = _quad3(s_mean, mean) if len(mean) == 3 else float(
            mean @ np.linalg.solve(s_mean, mean))
        return self.last > self.threshold


def _as_config(config: NavConfig | None, overrides: dict[str, Any]) -> NavConfig:
    cfg = config or NavConfig()
    if overrides:
        known = {f.name for f in fields(NavConfig)}
        bad = sorted(set(overrides) - known)
        if bad:
            raise ValueError(f"unknown navigator option {bad[0]!r}; expected faults, config or "
                             f"one of {', '.join(sorted(known))}")
        cfg = replace(cfg, **overrides)
    return cfg


class FilterNavigator(Navigator):
    """INS/EKF navigator (base of the three named ones).

    Parameters
    ----------
    rng : numpy.random.Generator
        The navigation stream; split here into one child per sensor (IMU, barometer, compass,
        GPS, air data, radio altimeter, initial errors), in that fixed order.
    use_gps, use_vision : bool
        Aiding sources.
    faults : GpsFault, dict or None
        GPS fault schedule (:func:`autoland.nav.faults.parse_gps_fault` form).
    config : NavConfig, optional
    **options
        Any :class:`NavConfig` field, overriding ``config``.

    Attributes
    ----------
    events : list of (float, str)
        (time [s], what happened).
    filter : ErrorStateEkf or None
        The filter (None before the first update).
    stats : dict
        Counts of accepted / rejected updates per kind.
    innovations : list
        (t [s], kind, NIS, dof, accepted) when ``record_innovations``.
    """

    wants_inertial = True

    name = "filter"

    def __init__(self, rng: np.random.Generator, *, use_gps: bool, use_vision: bool,
                 faults: GpsFault | dict | None = None, config: NavConfig | None = None,
                 **options: Any):
        self.config = cfg = _as_config(config, options)
        self.use_gps = use_gps
        self.use_vision = use_vision
        r_imu, r_baro, r_mag, r_gps, r_air, r_ra, r_init = sensor_rngs(rng, 7)
        self.imu = Imu(r_imu, cfg.imu, cfg.imu_gyro_end_weight)
        self.baro = Barometer(r_baro, cfg.baro)
        self.compass = Compass(r_mag, cfg.compass)
        self.gps = Gps(r_gps, cfg.gps) if use_gps else None
        self.air_data = AirData(r_air, cfg.air_data)
        self.radio_altimeter = RadioAltimeter(r_ra, cfg.radio_altimeter)
        self._rng_init = r_init
        self.fault = parse_gps_fault(faults)
        self.fault_monitor = GpsFaultMonitor(self.fault if use_gps else None)
        self.events: list[tuple[float, str]] = []
        self.stats: dict[str, int] = {}
        self.innovations: list[tuple[float, str, float, int, bool]] = []
        self.filter: E.ErrorStateEkf | None = None
        self.gps_excluded = False
        self.gps_excluded_s: float | None = None
        self._gps_lost = False
        self._vision_tracking = False
        self._vision_ever = False
        self._vision_last_s = -math.inf
        self._vision_rejects = 0
        self._gps_rejects = 0
        self._spoof_streak = 0
        self._valid = True
        self._last_est: NavEstimate | None = None
        self._truth_prev: State | None = None
        self._inertial: list[tuple[float, list[float]]] = []  # samples since the last update
        p = cfg.gate_probability
        self._gate1 = chi2_quantile(1, p)
        self._gate3 = chi2_quantile(3, p)
        self._gate6 = chi2_quantile(6, p)
        thr = chi2_quantile(3, 1.0 - cfg.spoof_false_alarm)
        self._mean_pos = InnovationMeanTest(cfg.spoof_window, 3, thr)
        self._mean_vel = InnovationMeanTest(cfg.spoof_window, 3, thr)
        self._dt_gps = 1.0 / cfg.gps.rate_hz
        self._dt_baro = 1.0 / cfg.baro.rate_hz
        self._dt_mag = 1.0 / cfg.compass.rate_hz
        self._next_gps = self._next_baro = self._next_mag = -math.inf
        self._r_gps_p = np.diag(np.asarray(cfg.gps.position_noise_m, dtype=float) ** 2)
        self._r_gps_v = np.diag(np.asarray(cfg.gps.velocity_noise_m_s, dtype=float) ** 2)
        n = E.N_WITH_GPS if use_gps else E.N_BASE
        h = np.zeros((6, n))
        h[:3, E.POS] = np.eye(3)
        if use_gps:
            h[:3, E.GPSB] = np.eye(3)
        h[3:, E.VEL] = np.eye(3)
        self._h_gps = h
        self._h_gps_p, self._h_gps_v = h[:3], h[3:]
        self._h_vis = np.zeros((6, n))
        self._h_vis[0:3, E.POS] = np.eye(3)
        self._r_gps = np.zeros((6, 6))
        self._r_gps[:3, :3] = self._r_gps_p
        self._r_gps[3:, 3:] = self._r_gps_v
        self._h_baro = np.zeros(n)
        self._h_baro[[1, E.BARO]] = 1.0
        self._h_mag = np.zeros(n)
        self._h_mag[E.MAG] = 1.0

    # -- bookkeeping --------------------------------------------------------------------------
    def _event(self, t_s: float, text: str) -> None:
        self.events.append((float(t_s), text))

    def _count(self, key: str) -> None:
        self.stats[key] = self.stats.get(key, 0) + 1

    def _record(self, t_s: float, kind: str, nis: float, dof: int, ok: bool) -> None:
        self._count(f"{kind} {'accepted' if ok else 'rejected'}")
        if self.config.record_innovations:
            self.innovations.append((t_s, kind, nis, dof, ok))

    # -- initialisation -----------------------------------------------------------------------
    def _process_noise(self) -> E.ProcessNoise:
        cfg = self.config
        imu: ImuSpec = cfg.imu

        def rw(sigma, tau):
            return math.sqrt(2.0 * sigma * sigma / tau)

        gps_rw = (0.0, 0.0, 0.0)
        if self.use_gps:
            gps_rw = tuple(rw(s, cfg.gps.bias_time_s) for s in cfg.gps.position_bias_m)
        return E.ProcessNoise(
            accel_noise_density=imu.accel.noise_density,
            gyro_noise_density=imu.gyro.noise_density,
            accel_bias_rw=rw(imu.accel.bias_instability, imu.accel.bias_time_s),
            gyro_bias_rw=rw(imu.gyro.bias_instability, imu.gyro.bias_time_s),
            baro_bias_rw=rw(cfg.baro.bias_instability_m, cfg.baro.bias_time_s),
            mag_bias_rw=rw(cfg.compass.bias_instability_rad, cfg.compass.bias_time_s),
            gps_bias_rw=gps_rw,
            accel_scale_factor=imu.accel.scale_factor,
            gyro_scale_factor=imu.gyro.scale_factor,
        )

    def _initialise(self, truth: State) -> None:
        cfg = self.config
        imu: ImuSpec = cfg.imu
        rng = self._rng_init
        n = E.N_WITH_GPS if self.use_gps else E.N_BASE
        p0 = np.zeros((n, n))
        gps_spec = cfg.gps
        bias_var = np.asarray(gps_spec.position_bias_m, dtype=float) ** 2
        noise_var = np.asarray(gps_spec.position_noise_m, dtype=float) ** 2
        fix = None
        if self.use_gps:
            self._next_gps = truth.t_s + self._dt_gps
            fix = self._gps_sample(truth)
            if fix is None:
                self._gps_lost = True
                self._event(truth.t_s, "GPS lost: no fix")
        if fix is not None:
            pos, vel = fix.position_m.copy(), fix.velocity_m_s.copy()
            p0[E.POS, E.POS] = np.diag(bias_var + noise_var)
            p0[E.POS, E.GPSB] = p0[E.GPSB, E.POS] = -np.diag(bias_var)
            p0[E.VEL, E.VEL] = np.diag(np.asarray(gps_spec.velocity_noise_m_s) ** 2)
            how = "first GPS fix"
        else:
            sig_p = (np.sqrt(bias_var + noise_var) if cfg.initial_position_sigma_m is None
                     else np.asarray(cfg.initial_position_sigma_m, dtype=float))
            sig_v = cfg.initial_velocity_sigma_m_s
            pos = truth.position_m + sig_p * rng.standard_normal(3)
            vel = truth.velocity_m_s + sig_v * rng.standard_normal(3)
            p0[E.POS, E.POS] = np.diag(sig_p**2)
            p0[E.VEL, E.VEL] = np.eye(3) * sig_v**2
            how = "truth + N(0, σ²), σ = (" + ", ".join(f"{s:.2g}" for s in sig_p) + ") m"
        if self.use_gps:
            p0[E.GPSB, E.GPSB] = np.diag(bias_var)
        # Attitude: tilt from levelling, yaw from the compass; runway-frame error vector.
        psi_m = self.compass.sample(truth)
        self._next_mag = truth.t_s + self._dt_mag
        c_true = E.c_rb_from_ypr(truth.ypr_rad)
        yaw_true = float(truth.ypr_rad[0])
        d_yaw = (yaw_true - psi_m + math.pi) % (2.0 * math.pi) - math.pi  # truth − estimate
        tilt = cfg.initial_tilt_sigma_rad * rng.standard_normal(2)
        # NED' rotation (tilt about the level axes, yaw about down), as a runway vector.
        err_ned = np.array([tilt[0], tilt[1], d_yaw])
        err_rwy = E.RUNWAY_FROM_NED @ err_ned
        c_est = E.exp_so3(-err_rwy) @ c_true          # C_true = Exp(δθ) Ĉ
        mag = cfg.compass
        bias_var_m = mag.turn_on_bias_rad**2 + mag.bias_instability_rad**2
        att_ned = np.diag([cfg.initial_tilt_sigma_rad**2, cfg.initial_tilt_sigma_rad**2,
                           bias_var_m + mag.noise_rad**2])
        p0[E.ATT, E.ATT] = E.RUNWAY_FROM_NED @ att_ned @ E.NED_FROM_RUNWAY
        # cov(δθ, δb_ψ): δθ_NED,z = −(b + n), δb_ψ = b.
        p0[E.ATT, E.MAG] = p0[E.MAG, E.ATT] = E.RUNWAY_FROM_NED @ np.array([0, 0, -bias_var_m])
        p0[E.MAG, E.MAG] = bias_var_m
        a, g = imu.accel, imu.gyro
        p0[E.BA, E.BA] = np.eye(3) * (a.turn_on_bias**2 + a.bias_instability**2
                                      + (a.scale_factor * cfg.gravity_m_s2) ** 2)
        p0[E.BG, E.BG] = np.eye(3) * (g.turn_on_bias**2 + g.bias_instability**2)
        p0[E.BARO, E.BARO] = cfg.baro.turn_on_bias_m**2 + cfg.baro.bias_instability_m**2
        self.filter = E.ErrorStateEkf(truth.t_s, pos, vel, c_est, p0, self._process_noise(),
                                      cfg.gravity_m_s2, cfg.covariance_interval_s,
                                      cfg.use_filterpy_update)
        self.imu.reset(truth)
        self._truth_prev = truth
        self._next_baro = truth.t_s
        self._event(truth.t_s, f"{self.name} initialised: position from {how}, yaw from the "
                               f"compass, IMU {imu.name}")

    # -- the loop's call ----------------------------------------------------------------------
    def update(self, truth: State) -> NavEstimate:
        """Propagate to ``truth.t_s``, apply the aiding sensors that are due, and return the
        estimate (see the module docstring)."""
        if self.filter is None:
            self._initialise(truth)
        else:
            dt = truth.t_s - self.filter.t_s
            if dt > 0.0:
                self._propagate(truth, dt)
            elif dt < 0.0 and self._last_est is not None:  # an earlier time: nothing new
                return self._last_est
            else:  # the same time again: no propagation or aiding, but a fresh estimate
                est = self._estimate(truth)  # (it includes vision fixes added since)
                self._last_est = est
                return est
        t = truth.t_s
        if self.use_gps and t >= self._next_gps - 1e-9:
            self._next_gps = max(self._next_gps + self._dt_gps, t + 0.5 * self._dt_gps)
            self._gps_epoch(truth)
        if t >= self._next_baro - 1e-9:
            self._next_baro = max(self._next_baro + self._dt_baro, t + 0.5 * self._dt_baro)
            self._baro_update(truth)
        if t >= self._next_mag - 1e-9:
            self._next_mag = max(self._next_mag + self._dt_mag, t + 0.5 * self._dt_mag)
            self._compass_update(truth)
        if self._vision_tracking and t - self._vision_last_s > self.config.vision_lost_after_s:
            self._vision_tracking = False
            self._event(t, f"vision lost: no fix for {self.config.vision_lost_after_s:g} s")
        est = self._estimate(truth)
        self._last_est = est
        return est

    def feed_inertial(self, t_s: float, values: list[float]) -> None:
        if self.filter is not None:
            self._inertial.append((t_s, values))

    def _propagate(self, truth: State, dt: float) -> None:
        kf = self.filter
        samples, self._inertial = self._inertial, []
        if samples and abs(samples[-1][0] - truth.t_s) < 1e-9:
            # One IMU reading per FDM step, from that step's start and end truths.
            prev = self._truth_prev
            t0 = kf.t_s
            start = prev.body_rates_rad_s.tolist() + prev.specific_force_m_s2.tolist()
            for t_k, end in samples:
                h = t_k - t0
                if h > 0.0:
                    r = self.imu.read_values(start, end, h)
                    kf.predict(h, r[:3], r[3:])
                t0, start = t_k, end
            kf.t_s = truth.t_s
            self._truth_prev = truth
            return
        n_sub = max(1, math.ceil(dt * self.config.imu_rate_hz - 1e-6))
        if n_sub == 1:
            r = self.imu.read(truth, dt)
            kf.predict(dt, r[:3], r[3:])
        else:
            prev = self._truth_prev
            w0, f0 = prev.body_rates_rad_s, prev.specific_force_m_s2
            w1, f1 = truth.body_rates_rad_s, truth.specific_force_m_s2
            h = dt / n_sub
            for k in range(n_sub):
                a0, a1 = k / n_sub, (k + 1) / n_sub
                gyro, accel = self.imu.sample_between(
                    w0 + a0 * (w1 - w0), f0 + a0 * (f1 - f0),
                    w0 + a1 * (w1 - w0), f0 + a1 * (f1 - f0), h)
                kf.predict(h, gyro, accel)
            self.imu.reset(truth)
        kf.t_s = truth.t_s  # no round-off drift against the loop's clock
        self._truth_prev = truth

    # -- aiding -------------------------------------------------------------------------------
    def _gps_sample(self, truth: State):
        mon = self.fault_monitor
        if mon.active(truth):
            if mon.jammed:
                return None
            pos_off, vel_off = mon.offsets(truth.t_s)
            return self.gps.sample(truth, pos_off, vel_off)
        return self.gps.sample(truth)

    def _exclude_gps(self, t_s: float, why: str) -> None:
        self.gps_excluded = True
        self.gps_excluded_s = t_s
        self._event(t_s, f"GPS excluded: {why}")

    def _gps_epoch(self, truth: State) -> None:
        if self.gps_excluded:
            return
        t = truth.t_s
        fix = self._gps_sample(truth)
        if fix is None:
            if not self._gps_lost:
                self._gps_lost = True
                self._event(t, "GPS lost: no fix")
            return
        if self._gps_lost:
            self._gps_lost = False
            self._event(t, "GPS fix regained")
        kf = self.filter
        # Position and velocity gated separately on their blocks of S, then applied as one
        # 6-D update (the same as two sequential ones for this linear measurement).
        y = np.concatenate([fix.position_m - self._gps_position_model()[0],
                            fix.velocity_m_s - self._gps_velocity_model()[0]])
        inn = kf.innovation(y, self._h_gps, self._r_gps)
        s_p, s_v = inn.s[:3, :3], inn.s[3:, 3:]
        nis_p, nis_v = _quad3(s_p, y[:3]), _quad3(s_v, y[3:])
        ok_p, ok_v = nis_p <= self._gate3, nis_v <= self._gate3
        if ok_p and ok_v:
            kf.apply(inn)
        elif ok_p:
            kf.update(y[:3], self._h_gps_p, self._r_gps_p, math.inf)
        elif ok_v:
            kf.update(y[3:], self._h_gps_v, self._r_gps_v, math.inf)
        self._record(t, "gps position", nis_p, 3, ok_p)
        self._record(t, "gps velocity", nis_v, 3, ok_v)
        mean_p = self._mean_pos.add(y[:3], s_p)
        mean_v = self._mean_vel.add(y[3:], s_v)
        cfg = self.config
        self._gps_rejects = 0 if (ok_p and ok_v) else self._gps_rejects + 1
        self._spoof_streak = self._spoof_streak + 1 if (mean_p or mean_v) else 0
        if self._spoof_streak >= cfg.spoof_confirm:
            which = self._mean_pos if mean_p else self._mean_vel
            self._exclude_gps(t, f"spoofing detected (innovation-mean test over "
                                 f"{cfg.spoof_window} fixes, T = {which.last:.1f} > "
                                 f"{which.threshold:.1f})")
        elif self._gps_rejects >= cfg.gps_reject_limit:
            self._exclude_gps(t, f"{self._gps_rejects} consecutive fixes failed the χ² gate "
                                 f"(P = {cfg.gate_probability:g})")

    def _baro_update(self, truth: State) -> None:
        kf = self.filter
        z = self.baro.sample(truth)
        pred, h_row = self._baro_model()
        ok, nis, _ = kf.update_scalar(z - pred, h_row, self.config.baro.noise_m**2,
                                      self._gate1)
        self._record(truth.t_s, "baro", nis, 1, ok)

    def _compass_update(self, truth: State) -> None:
        kf = self.filter
        z = self.compass.sample(truth)
        pred, h_row = self._compass_model()
        y = (z - pred + math.pi) % (2.0 * math.pi) - math.pi
        ok, nis, _ = kf.update_scalar(y, h_row, self.config.compass.noise_rad**2,
                                      self._gate1)
        self._record(truth.t_s, "compass", nis, 1, ok)

    # -- measurement models: predicted measurement h(x̂) and ∂h/∂δx ----------------------------
    def _gps_position_model(self) -> tuple[FloatArray, FloatArray]:
        kf = self.filter
        return kf.p + kf.b_gps, self._h_gps_p

    def _gps_velocity_model(self) -> tuple[FloatArray, FloatArray]:
        return self.filter.v, self._h_gps_v

    def _baro_model(self) -> tuple[float, FloatArray]:
        kf = self.filter
        return kf._p[1] + kf.b_baro, self._h_baro

    def _compass_model(self) -> tuple[float, FloatArray]:
        kf = self.filter
        ypr = kf.ypr_rad
        h = self._h_mag
        h[6:9] = E.ypr_jacobian(ypr)[0]
        return float(ypr[0]) + kf.b_mag, h

    def _vision_model(self, lag_s: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Pose at the fix's time t − lag: position p − v·lag, attitude C·Exp(−ω·lag) with
        ω = gyro − b_g (so a gyro-bias error δb_g turns it by C_fix·J_r·δb_g·lag)."""
        kf = self.filter
        h = self._h_vis                       # (reused: filled completely below)
        c = kf.c
        if lag_s:
            phi = kf.body_rates() * (-lag_s)
            c_fix = c @ E.exp_so3(phi)
            ypr_fix = E.ypr_from_c_rb(c_fix)
            jac = E.ypr_jacobian(ypr_fix)
            k = E.skew(phi)
            j_right = _I3 - 0.5 * k + (k @ k) * (1.0 / 6.0)   # SO(3) right Jacobian, O(|φ|³)
            h[0:3, E.VEL] = _I3 * (-lag_s)
            h[3:6, E.BG] = (jac @ c_fix @ j_right) * lag_s
            pos = kf.p - kf.v * lag_s
        else:
            ypr_fix = E.ypr_from_c_rb(c)
            jac = E.ypr_jacobian(ypr_fix)
            h[0:3, E.VEL] = 0.0
            h[3:6, E.BG] = 0.0
            pos = kf.p
        h[3:6, E.ATT] = jac
        return np.concatenate([pos, ypr_fix]), h, jac

    def predict_measurement(self, kind: str, lag_s: float = 0.0
                            ) -> tuple[FloatArray, FloatArray]:
        """Predicted measurement and its Jacobian w.r.t. the error state (what the updates
        use).

        Parameters
        ----------
        kind : str
            ``gps position``, ``gps velocity``, ``baro``, ``compass`` or ``vision``.
        lag_s : float
            Vision: age of the fix [s].

        Returns
        -------
        h : ndarray (m,)
            Predicted measurement [SI].
        jacobian : ndarray (m, n)
            ∂h/∂δx.
        """
        if kind == "gps position" and self.use_gps:
            return self._gps_position_model()
        if kind == "gps velocity":
            return self._gps_velocity_model()
        if kind in ("baro", "compass"):
            pred, row = self._baro_model() if kind == "baro" else self._compass_model()
            return np.array([pred]), row[None, :].copy()
        if kind == "vision":
            pred, h, _ = self._vision_model(lag_s)
            return pred, h
        raise ValueError(f"kind: expected gps position, gps velocity, baro, compass or vision, "
                         f"got {kind!r}")

    # -- vision -------------------------------------------------------------------------------
    def add_vision_fix(self, t_s: float, body_position_m, body_ypr_rad, covariance_6x6) -> bool:
        """Fuse one vision pose fix.

        Parameters
        ----------
        t_s : float
            Time of validity of the fix (the camera frame's time) [s].
        body_position_m : array (3,)
            Aircraft body reference point (CG) in the runway frame [m].
        body_ypr_rad : array (3,)
            Aircraft yaw, pitch, roll relative to the runway [rad].
        covariance_6x6 : array (6, 6)
            Covariance of (X, Y, Z, yaw, pitch, roll) [m², m·rad, rad²], symmetric positive
            definite.

        Returns
        -------
        bool
            True if the fix was used; False if it was malformed (NaN, wrong shape, covariance
            not symmetric positive definite), too old or too new, gated out, or this navigator
            does not use vision. Never raises.
        """
        if not self.use_vision:
            self._count("vision ignored")
            return False
        kf = self.filter
        if kf is None:
            self._count("vision before initialisation")
            return False
        try:
            parsed = _parse_fix(t_s, body_position_m, body_ypr_rad, covariance_6x6)
        except (TypeError, ValueError, OverflowError):
            parsed = None
        if parsed is None:
            self._count("vision malformed")
            return False
        t_fix, z_p, z_ypr, r = parsed
        lag = kf.t_s - t_fix
        if abs(lag) > self.config.vision_max_latency_s:
            self._count("vision stale")
            return False
        # Predicted measurement at the fix's time of validity.
        pred, h, jac = self._vision_model(lag)
        if lag:
            # The attitude extrapolation over the lag assumes the last gyro reading holds;
            # the change of the rate over the last interval bounds what it misses (~0.03°
            # in a 2 rad/s² pitch-up over 1/60 s -- several σ of a close-range fix).
            c_rb = kf.c
            sig = kf.rate_change() * abs(lag)
            m = jac @ (c_rb * sig)                      # J C diag(σ)
            r = r.copy()
            r[3:, 3:] += m @ m.T
        y = np.empty(6)
        y[:3] = z_p - pred[:3]
        y[3:] = (z_ypr - pred[3:] + math.pi) % (2.0 * math.pi) - math.pi
        inn = kf.innovation(y, h, r)
        nis = inn.nis
        ok = nis <= self._gate6
        if ok:
            kf.apply(self._iterate_vision(inn, z_p, z_ypr, lag))
        self._record(t_fix, "vision", nis, 6, ok)
        if not ok:
            self._vision_rejects += 1
            if self._vision_rejects < self.config.vision_reject_limit:
                return False
            self._reset_pose(z_p + kf.v * lag, z_ypr, r, jac, t_fix)
            ok = True
        self._vision_rejects = 0
        self._vision_last_s = max(self._vision_last_s, t_fix)
        if not self._vision_tracking:
            self._vision_tracking = True
            self._event(t_fix, "vision reacquired" if self._vision_ever else "vision acquired")
            self._vision_ever = True
        return ok

    def _iterate_vision(self, inn: E.Innovation, z_p, z_ypr, lag: float) -> E.Innovation:
        """Iterated EKF (Gauss–Newton on the update's MAP problem) when the correction turns
        the attitude by more than ``vision_iterate_rad``: relinearise h at the corrected state,
        keeping the prior covariance, until the correction changes by < 1 % (at most 3 times).

        A first fix after a compass-only yaw (1–2° off) is ~100σ of the fix's 0.01° attitude
        in yaw; one linearisation then leaves the posterior inconsistent (measured on the
        JSBSim loop: pose NEES 19 after the update, 4.2 after one iteration)."""
        kf = self.filter
        n = kf.n
        dx = inn.x[:, :n].T @ inn.y
        if not float(np.linalg.norm(dx[E.ATT])) > self.config.vision_iterate_rad:
            return inn
        for _ in range(3):
            snap = kf.snapshot()
            kf.inject(dx)
            pred, h, _ = self._vision_model(lag)
            kf.restore(snap)
            y = np.empty(6)
            y[:3] = z_p - pred[:3]
            y[3:] = (z_ypr - pred[3:] + math.pi) % (2.0 * math.pi) - math.pi
            inn = kf.innovation(y + h @ dx, h.copy(), inn.r)
            dx_new = inn.x[:, :n].T @ inn.y
            done = np.linalg.norm(dx_new - dx) <= 0.01 * np.linalg.norm(dx_new)
            dx = dx_new
            if done:
                break
        return inn

    def _reset_pose(self, pos, ypr, r, jac, t_s) -> None:
        """Re-initialise position and attitude from a vision fix (after persistent gating)."""
        kf = self.filter
        a = np.linalg.inv(jac)                      # δθ = J⁻¹ δ(ypr)
        t = np.zeros((6, 6))
        t[:3, :3] = np.eye(3)
        t[3:, 3:] = a
        r_x = t @ r @ t.T
        idx = np.r_[0:3, 6:9]
        p = kf.P.copy()
        p[idx, :] = 0.0
        p[:, idx] = 0.0
        p[np.ix_(idx, idx)] = r_x
        kf.P = p
        kf.p = np.array(pos, dtype=float)
        kf.c = E.c_rb_from_ypr(ypr)
        self._event(t_s, f"vision: {self._vision_rejects} consecutive fixes gated out; position "
                         "and attitude re-initialised from the fix")

    def predicted_body_pose(self, t_s: float | None = None, covariance: bool = True
                            ) -> tuple[FloatArray, FloatArray, FloatArray | None]:
        """Predicted body pose and its covariance (ROI prediction, pose-solver prior).

        Parameters
        ----------
        t_s : float, optional
            Time to predict for [s] (e.g. the next camera frame's); default: the filter's time.
        covariance : bool
            Also propagate the pose covariance (a third of the cost); None in its place if not.

        Returns
        -------
        position_m : ndarray (3,)
            Body reference point, runway frame [m].
        ypr_rad : ndarray (3,)
            Yaw, pitch, roll [rad].
        covariance : ndarray (6, 6)
            Of (X, Y, Z, yaw, pitch, roll) [m², m·rad, rad²]; NaN before initialisation.
        """
        kf = self.filter
        if kf is None:
            nan3 = np.full(3, np.nan)
            return nan3, nan3.copy(), np.full((6, 6), np.nan)
        dt = 0.0 if t_s is None else float(t_s) - kf.t_s
        pos = kf.p + kf.v * dt
        c = kf.c @ E.exp_so3(kf.body_rates() * dt) if dt else kf.c
        ypr = E.ypr_from_c_rb(c)
        return pos, ypr, kf.pose_covariance(ypr, dt) if covariance else None

    # -- output -------------------------------------------------------------------------------
    def lateral_protection_level(self) -> float:
        """LPL [m]: K_V · σ_Z, the one-dimensional multiplier (as VPL's) across the runway."""
        return self.config.k_v * math.sqrt(max(self.filter.position_covariance()[2, 2], 0.0))

    def protection_levels(self) -> tuple[float, float]:
        """(HPL, VPL) [m] from the current covariance."""
        (a, _, c), (_, y, _), (_, _, b) = self.filter.position_covariance().tolist()
        lam = 0.5 * (a + b) + math.sqrt(max(0.25 * (a - b) ** 2 + c * c, 0.0))
        cfg = self.config
        return cfg.k_h * math.sqrt(max(lam, 0.0)), cfg.k_v * math.sqrt(max(y, 0.0))

    def _estimate(self, truth: State) -> NavEstimate:
        kf = self.filter
        cfg = self.config
        t = truth.t_s
        hpl, vpl = self.protection_levels()
        px, py, pz = kf._p
        finite = math.isfinite(hpl + vpl + px + py + pz)
        valid = finite and hpl <= cfg.hal_m and vpl <= cfg.val_m
        if valid != self._valid:
            self._valid = valid
            self._event(t, "navigation valid" if valid else
                        f"navigation invalid: HPL {hpl:.1f} m (HAL {cfg.hal_m:g}), "
                        f"VPL {vpl:.1f} m (VAL {cfg.val_m:g})")
        ypr = kf.ypr_rad
        rates = kf.body_rates()
        nz = kf.normal_load_factor(G0)
        y_f = py
        h_ra = self.radio_altimeter.sample(truth)
        if h_ra is None:
            agl = y_f
        else:  # blend into the radio altimeter over the top 20 % of its range
            top = cfg.radio_altimeter.max_range_m
            w = min(max((top - h_ra) / (0.2 * top), 0.0), 1.0)
            agl = w * h_ra + (1.0 - w) * y_f
        return NavEstimate(
            t_s=t,
            position_m=np.array(kf._p),
            velocity_m_s=np.array(kf._v),
            ypr_rad=ypr,
            body_rates_rad_s=rates,
            airspeed_m_s=self.air_data.sample(truth),
            height_agl_m=agl,
            normal_load_factor=nz,
            valid=valid,
            integrity_m=max(hpl, vpl),
            weight_on_wheels=truth.weight_on_wheels,
            hpl_m=hpl,
            vpl_m=vpl,
            lpl_m=self.lateral_protection_level(),
        )


def _quad3(s: FloatArray, y: FloatArray) -> float:
    """yᵀ S⁻¹ y for a symmetric 3×3 S (adjugate, in floats; inf if S is singular)."""
    (a, b, c), (_, d, e), (_, _, f) = s.tolist()
    x, u, w = y.tolist()
    ca, cb, cc = d * f - e * e, c * e - b * f, b * e - c * d
    det = a * ca + b * cb + c * cc
    if not det > 0.0:
        return math.inf
    cd, ce, cf = a * f - c * c, b * c - a * e, a * d - b * b
    return (ca * x * x + cd * u * u + cf * w * w
            + 2.0 * (cb * x * u + cc * x * w + ce * u * w)) / det


def _parse_fix(t_s, position, ypr, cov):
    """Validated (t, position (3,), ypr (3,), covariance (6, 6)) or None."""
    t = float(t_s)
    p = np.asarray(position, dtype=float)
    a = np.asarray(ypr, dtype=float)
    r = np.asarray(cov, dtype=float)
    if p.shape != (3,) or a.shape != (3,) or r.shape != (6, 6):
        return None
    # One finiteness test: a NaN or ±inf anywhere makes the sum non-finite.
    if not math.isfinite(t + float(p.sum()) + float(a.sum()) + float(np.abs(r).sum())):
        return None
    if np.abs(r - r.T).max() > 1e-9 * np.abs(r).max():
        return None
    r = 0.5 * (r + r.T)
    if _dpotrf(r)[1] != 0:  # Cholesky fails unless positive definite
        return None
    return t, p, a, r


class GpsInsNavigator(FilterNavigator):
    """GPS + IMU + barometer + compass (vision fixes are not used)."""

    name = "gps-ins"

    def __init__(self, rng: np.random.Generator, **options: Any):
        super().__init__(rng, use_gps=True, use_vision=False, **options)


class VisionInsNavigator(FilterNavigator):
    """GPS-denied: IMU + barometer + compass + vision fixes."""

    name = "vision-ins"

    def __init__(self, rng: np.random.Generator, **options: Any):
        super().__init__(rng, use_gps=False, use_vision=True, **options)


class VisionGpsInsNavigator(FilterNavigator):
    """All sources: GPS + IMU + barometer + compass + vision fixes."""

    name = "vision-gps-ins"

    def __init__(self, rng: np.random.Generator, **options: Any):
        super().__init__(rng, use_gps=True, use_vision=True, **options)


FILTER_NAVIGATORS = {
    "gps-ins": GpsInsNavigator,
    "vision-ins": VisionInsNavigator,
    "vision-gps-ins": VisionGpsInsNavigator,
}
