"""Time-series recorder: one row per controller tick, columns in SI with units in the names."""

from __future__ import annotations

import numpy as np

from autoland.control.modes import MODES

STAGES = tuple(MODES)

_COLUMNS = (
    "t_s",
    "x_m",
    "y_m",
    "z_m",
    "dy_m",
    "dz_m",
    "wheel_height_m",
    "height_agl_m",
    "vx_m_s",
    "vy_m_s",
    "vz_m_s",
    "airspeed_m_s",
    "alpha_deg",
    "beta_deg",
    "yaw_deg",
    "pitch_deg",
    "roll_deg",
    "p_deg_s",
    "q_deg_s",
    "r_deg_s",
    "nav_x_m",
    "nav_y_m",
    "nav_z_m",
    "nav_err_x_m",
    "nav_err_y_m",
    "nav_err_z_m",
    "nav_err_yaw_deg",
    "nav_err_pitch_deg",
    "nav_err_roll_deg",
    "nav_valid",
    "nav_integrity_m",
    "cmd_track_deg",
    "cmd_flight_path_deg",
    "cmd_speed_m_s",
    "cmd_roll_deg",
    "cmd_load_factor",
    "cmd_pitch_deg",
    "aileron_inner",
    "aileron_outer",
    "elevator",
    "rudder",
    "throttle",
    "flaps",
    "brake",
    "steer",
    "speedbrake",
    "stage",
    "gust_x_m_s",
    "gust_y_m_s",
    "gust_z_m_s",
    "gust_p_rad_s",
    "gust_q_rad_s",
    "gust_r_rad_s",
    "wind_x_m_s",
    "wind_y_m_s",
    "wind_z_m_s",
)

_DEG = 180.0 / np.pi


class Recorder:
    """Collects rows as tuples (cheap in the loop) and turns them into arrays at the end."""

    columns = _COLUMNS

    def __init__(self) -> None:
        self._rows: list[tuple] = []

    def add(self, s, nav, controller, u, gust, gust_rates) -> None:
        """Append one controller tick's row.

        Parameters
        ----------
        s : State
            Truth state.
        nav : autoland.nav.base.NavEstimate
            The navigator's estimate.
        controller : LandingController
            The controller (its commands and deviations).
        u : Controls
            The controls applied [-].
        gust : array (3,)
            Gust velocity, runway frame [m/s].
        gust_rates : array (3,), optional
            Rotational gust p, q, r [rad/s].
        """
        c, d = controller.cmd, controller.dev
        gr = gust_rates if gust_rates is not None else (0.0, 0.0, 0.0)
        self._rows.append(
            (
                s.t_s,
                *s.position_m,
                d.dy_m,
                d.dz_m,
                d.wheel_height_m,
                s.height_agl_m,
                *s.velocity_m_s,
                s.airspeed_m_s,
                s.alpha_rad * _DEG,
                s.beta_rad * _DEG,
                *(s.ypr_rad * _DEG),
                *(s.body_rates_rad_s * _DEG),
                *nav.position_m,
                *(nav.position_m - s.position_m),
                *(np.remainder(nav.ypr_rad - s.ypr_rad + np.pi, 2 * np.pi) - np.pi) * _DEG,
                float(nav.valid),
                nav.integrity_m,
                c.track_rad * _DEG,
                c.flight_path_rad * _DEG,
                c.speed_m_s,
                c.roll_rad * _DEG,
                c.load_factor,
                c.pitch_rad * _DEG,
                u.aileron_inner,
                u.aileron_outer,
                u.elevator,
                u.rudder,
                u.throttle,
                u.flaps,
                u.brake_left,
                u.steer,
                u.speedbrake,
                STAGES.index(controller.modes.stage),
                *gust,
                *gr,
                *s.wind_m_s,
            )
        )

    def arrays(self) -> dict[str, np.ndarray]:
        if not self._rows:
            return {k: np.zeros(0) for k in _COLUMNS}
        data = np.array(self._rows, dtype=float)
        return {k: data[:, i] for i, k in enumerate(_COLUMNS)}
