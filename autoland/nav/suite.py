"""The sensors of the filter navigators: truth in, typed measurements out.

:class:`SensorSuite` owns the IMU, barometer, compass, GPS receiver (with its fault schedule),
air-data sensor and radio altimeter of :mod:`autoland.nav.sensors`, each with its own
generator, and schedules them: at every controller tick :meth:`SensorSuite.sense` returns a
:class:`~autoland.nav.measurements.Measurements` with the IMU readings since the previous tick
and whichever of GPS (5 Hz), barometer (10 Hz) and compass (10 Hz) are due.

The IMU reads either the inertial truth the loop hands over after every FDM step
(:meth:`SensorSuite.feed_inertial`: an IMU at the FDM rate, 120 Hz, which is what the loop
does), or, without such samples, one reading per ``1/imu_rate_hz`` (default 60 Hz: one per
tick; a higher rate sub-steps with the truth interpolated linearly between ticks).

The first tick carries the INS alignment (:class:`~autoland.nav.measurements.Alignment`):

* with a GPS fix (a receiver that is not jammed at the start): the fix;
* otherwise (GPS denied): position truth + N(0, σ²) with σ = ``initial_position_sigma_m``
  (default: the GPS's bias ⊕ noise, i.e. the INS was GPS-aided until just before the
  approach), velocity truth + N(0, ``initial_velocity_sigma_m_s``²);
* attitude: roll and pitch truth + N(0, ``initial_tilt_sigma_rad``²) (0.1°: levelled by the
  aided INS), yaw the first compass reading.
"""

from __future__ import annotations

import math

import numpy as np

from autoland.flight.state import State
from autoland.nav import ekf as E
from autoland.nav.config import NavConfig
from autoland.nav.faults import GpsFault, GpsFaultMonitor
from autoland.nav.measurements import Alignment, GpsEpoch, ImuReading, Measurements
from autoland.nav.sensors import (
    AirData,
    Barometer,
    Compass,
    Gps,
    GpsFix,
    Imu,
    RadioAltimeter,
    sensor_rngs,
)


class SensorSuite:
    """Truth → measurements for the filter navigators (see the module docstring).

    Parameters
    ----------
    rng : numpy.random.Generator
        The navigation stream; split here into one child per sensor (IMU, barometer, compass,
        GPS, air data, radio altimeter, initial errors), in that fixed order.
    config : NavConfig
        Sensor figures, IMU rate and the alignment's initial errors.
    use_gps : bool
        Whether there is a GPS receiver.
    fault : GpsFault or None
        The GPS fault schedule.
    """

    def __init__(self, rng: np.random.Generator, config: NavConfig, use_gps: bool,
                 fault: GpsFault | None = None):
        self.config = cfg = config
        r_imu, r_baro, r_mag, r_gps, r_air, r_ra, r_init = sensor_rngs(rng, 7)
        self.imu = Imu(r_imu, cfg.imu, cfg.imu_gyro_end_weight)
        self.baro = Barometer(r_baro, cfg.baro)
        self.compass = Compass(r_mag, cfg.compass)
        self.gps = Gps(r_gps, cfg.gps) if use_gps else None
        self.air_data = AirData(r_air, cfg.air_data)
        self.radio_altimeter = RadioAltimeter(r_ra, cfg.radio_altimeter)
        self.fault_monitor = GpsFaultMonitor(fault if use_gps else None)
        self._rng_init = r_init
        self._t: float | None = None
        self._truth_prev: State | None = None
        self._inertial: list[tuple[float, list[float]]] = []  # samples since the last tick
        self._dt_gps = 1.0 / cfg.gps.rate_hz
        self._dt_baro = 1.0 / cfg.baro.rate_hz
        self._dt_mag = 1.0 / cfg.compass.rate_hz
        self._next_gps = self._next_baro = self._next_mag = -math.inf

    def feed_inertial(self, t_s: float, values: list[float]) -> None:
        """Take the inertial truth at the end of one FDM step; the next tick's IMU readings
        are made from these samples. Samples before the first tick are dropped.

        Parameters
        ----------
        t_s : float
            Time at the end of the step [s].
        values : list of float
            Body rates [rad/s] ×3 and specific force [m/s²] ×3, body FRD.
        """
        if self._t is not None:
            self._inertial.append((t_s, values))

    def sense(self, truth: State) -> Measurements:
        """The measurements at ``truth.t_s``: nothing but the time for an earlier time than
        the last tick's, only air data and radio altimeter for the same time again.

        Parameters
        ----------
        truth : State
            The true state at this tick (SI, runway frame).
        """
        t = truth.t_s
        alignment = None
        imu: tuple[ImuReading, ...] = ()
        if self._t is None:
            alignment = self._align(truth)
        else:
            dt = t - self._t
            if dt > 0.0:
                imu = self._imu_readings(truth, dt)
                self._t = t
            elif dt < 0.0:
                return Measurements(t_s=t)
            else:
                return self._outputs(truth)
        gps = baro = mag = None
        if self.gps is not None and t >= self._next_gps - 1e-9:
            self._next_gps = max(self._next_gps + self._dt_gps, t + 0.5 * self._dt_gps)
            gps = GpsEpoch(self._gps_fix(truth))
        if t >= self._next_baro - 1e-9:
            self._next_baro = max(self._next_baro + self._dt_baro, t + 0.5 * self._dt_baro)
            baro = self.baro.sample(truth)
        if t >= self._next_mag - 1e-9:
            self._next_mag = max(self._next_mag + self._dt_mag, t + 0.5 * self._dt_mag)
            mag = self.compass.sample(truth)
        out = self._outputs(truth)
        return Measurements(t, imu, alignment, gps, baro, mag, out.airspeed_m_s,
                            out.radio_altitude_m, out.weight_on_wheels)

    def _outputs(self, truth: State) -> Measurements:
        """The pass-through outputs (radio altimeter, air data, squat switches)."""
        h_ra = self.radio_altimeter.sample(truth)
        return Measurements(truth.t_s, airspeed_m_s=self.air_data.sample(truth),
                            radio_altitude_m=h_ra, weight_on_wheels=truth.weight_on_wheels)

    def _gps_fix(self, truth: State) -> GpsFix | None:
        mon = self.fault_monitor
        if mon.active(truth):
            if mon.jammed:
                return None
            pos_off, vel_off = mon.offsets(truth.t_s)
            return self.gps.sample(truth, pos_off, vel_off)
        return self.gps.sample(truth)

    def _align(self, truth: State) -> Alignment:
        cfg = self.config
        rng = self._rng_init
        t = truth.t_s
        gps = None
        if self.gps is not None:
            self._next_gps = t + self._dt_gps
            gps = GpsEpoch(self._gps_fix(truth))
        pos = vel = sig_p = None
        sig_v = cfg.initial_velocity_sigma_m_s
        if gps is None or gps.fix is None:
            spec = cfg.gps
            bias_var = np.asarray(spec.position_bias_m, dtype=float) ** 2
            noise_var = np.asarray(spec.position_noise_m, dtype=float) ** 2
            sig_p = (np.sqrt(bias_var + noise_var) if cfg.initial_position_sigma_m is None
                     else np.asarray(cfg.initial_position_sigma_m, dtype=float))
            pos = truth.position_m + sig_p * rng.standard_normal(3)
            vel = truth.velocity_m_s + sig_v * rng.standard_normal(3)
        # Attitude: tilt from levelling, yaw from the compass; runway-frame error vector.
        psi_m = self.compass.sample(truth)
        self._next_mag = t + self._dt_mag
        c_true = E.c_rb_from_ypr(truth.ypr_rad)
        yaw_true = float(truth.ypr_rad[0])
        d_yaw = (yaw_true - psi_m + math.pi) % (2.0 * math.pi) - math.pi  # truth − estimate
        tilt = cfg.initial_tilt_sigma_rad * rng.standard_normal(2)
        # NED' rotation (tilt about the level axes, yaw about down), as a runway vector.
        err_ned = np.array([tilt[0], tilt[1], d_yaw])
        err_rwy = E.RUNWAY_FROM_NED @ err_ned
        c_est = E.exp_so3(-err_rwy) @ c_true          # C_true = Exp(δθ) Ĉ
        self.imu.reset(truth)
        self._truth_prev = truth
        self._next_baro = t
        self._t = t
        return Alignment(gps, pos, vel, sig_p, sig_v, c_est)

    def _imu_readings(self, truth: State, dt: float) -> tuple[ImuReading, ...]:
        samples, self._inertial = self._inertial, []
        prev = self._truth_prev
        self._truth_prev = truth
        if samples and abs(samples[-1][0] - truth.t_s) < 1e-9:
            # One IMU reading per FDM step, from that step's start and end truths.
            out = []
            t0 = self._t
            start = prev.body_rates_rad_s.tolist() + prev.specific_force_m_s2.tolist()
            for t_k, end in samples:
                h = t_k - t0
                if h > 0.0:
                    r = self.imu.read_values(start, end, h)
                    out.append(ImuReading(h, r[:3], r[3:]))
                t0, start = t_k, end
            return tuple(out)
        n_sub = max(1, math.ceil(dt * self.config.imu_rate_hz - 1e-6))
        if n_sub == 1:
            r = self.imu.read(truth, dt)
            return (ImuReading(dt, r[:3], r[3:]),)
        w0, f0 = prev.body_rates_rad_s, prev.specific_force_m_s2
        w1, f1 = truth.body_rates_rad_s, truth.specific_force_m_s2
        h = dt / n_sub
        out = []
        for k in range(n_sub):
            a0, a1 = k / n_sub, (k + 1) / n_sub
            gyro, accel = self.imu.sample_between(
                w0 + a0 * (w1 - w0), f0 + a0 * (f1 - f0),
                w0 + a1 * (w1 - w0), f0 + a1 * (f1 - f0), h)
            out.append(ImuReading(h, gyro, accel))
        self.imu.reset(truth)
        return tuple(out)
