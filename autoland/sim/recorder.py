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


_STAGE_INDEX = {stage: float(i) for i, stage in enumerate(STAGES)}


class Recorder:
    """Collects one entry per controller tick (cheap in the loop) and builds the columns once,
    vectorised, at the end.

    An entry keeps the tick's truth state and the estimate's position and attitude arrays by
    reference (the loop makes them fresh every tick and nothing modifies them afterwards) and
    copies the scalars of the controller's commands and deviations and of the controls, which
    the controller reuses. The arithmetic on the arrays at the end is the per-row arithmetic
    of a row-by-row recorder, element for element, so the columns are the same to the bit.
    """

    columns = _COLUMNS

    def __init__(self) -> None:
        self._rows: list[tuple] = []

    def add(self, s, nav, controller, u, gust, gust_rates) -> None:
        """Append one controller tick's entry.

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
        self._rows.append(
            (
                s,
                nav.position_m,
                nav.ypr_rad,
                gust,
                _ZERO3 if gust_rates is None else gust_rates,
                (
                    d.dy_m,
                    d.dz_m,
                    d.wheel_height_m,
                    float(nav.valid),
                    nav.integrity_m,
                    c.track_rad,
                    c.flight_path_rad,
                    c.speed_m_s,
                    c.roll_rad,
                    c.load_factor,
                    c.pitch_rad,
                    u.aileron_inner,
                    u.aileron_outer,
                    u.elevator,
                    u.rudder,
                    u.throttle,
                    u.flaps,
                    u.brake_left,
                    u.steer,
                    u.speedbrake,
                    _STAGE_INDEX[controller.modes.stage],
                ),
            )
        )

    def arrays(self) -> dict[str, np.ndarray]:
        """The columns of :attr:`columns`, one value per tick, in SI with units in the names."""
        if not self._rows:
            return {k: np.zeros(0) for k in _COLUMNS}
        states, nav_pos, nav_ypr, gust, gust_rates, scalars = zip(*self._rows, strict=True)
        pos = np.array([st.position_m for st in states], dtype=float)
        ypr = np.array([st.ypr_rad for st in states], dtype=float)
        nav_pos = np.array(nav_pos, dtype=float)
        k = np.array(scalars, dtype=float)
        ypr_err = np.remainder(np.array(nav_ypr, dtype=float) - ypr + np.pi, 2 * np.pi) - np.pi
        cols: dict[str, np.ndarray] = {
            "t_s": np.array([st.t_s for st in states], dtype=float),
        }
        _put(cols, ("x_m", "y_m", "z_m"), pos)
        _put(cols, ("dy_m", "dz_m", "wheel_height_m"), k[:, 0:3])
        cols["height_agl_m"] = np.array([st.height_agl_m for st in states], dtype=float)
        _put(
            cols,
            ("vx_m_s", "vy_m_s", "vz_m_s"),
            np.array([st.velocity_m_s for st in states], dtype=float),
        )
        cols["airspeed_m_s"] = np.array([st.airspeed_m_s for st in states], dtype=float)
        cols["alpha_deg"] = np.array([st.alpha_rad for st in states], dtype=float) * _DEG
        cols["beta_deg"] = np.array([st.beta_rad for st in states], dtype=float) * _DEG
        _put(cols, ("yaw_deg", "pitch_deg", "roll_deg"), ypr * _DEG)
        _put(
            cols,
            ("p_deg_s", "q_deg_s", "r_deg_s"),
            np.array([st.body_rates_rad_s for st in states], dtype=float) * _DEG,
        )
        _put(cols, ("nav_x_m", "nav_y_m", "nav_z_m"), nav_pos)
        _put(cols, ("nav_err_x_m", "nav_err_y_m", "nav_err_z_m"), nav_pos - pos)
        _put(cols, ("nav_err_yaw_deg", "nav_err_pitch_deg", "nav_err_roll_deg"), ypr_err * _DEG)
        cols["nav_valid"], cols["nav_integrity_m"] = k[:, 3], k[:, 4]
        for i, name in enumerate(("cmd_track_deg", "cmd_flight_path_deg")):
            cols[name] = k[:, 5 + i] * _DEG
        cols["cmd_speed_m_s"] = k[:, 7]
        cols["cmd_roll_deg"] = k[:, 8] * _DEG
        cols["cmd_load_factor"] = k[:, 9]
        cols["cmd_pitch_deg"] = k[:, 10] * _DEG
        _put(
            cols,
            _COLUMNS[_COLUMNS.index("aileron_inner") : _COLUMNS.index("stage") + 1],
            k[:, 11:21],
        )
        _put(cols, ("gust_x_m_s", "gust_y_m_s", "gust_z_m_s"), np.array(gust, dtype=float))
        _put(
            cols,
            ("gust_p_rad_s", "gust_q_rad_s", "gust_r_rad_s"),
            np.array(gust_rates, dtype=float),
        )
        _put(
            cols,
            ("wind_x_m_s", "wind_y_m_s", "wind_z_m_s"),
            np.array([st.wind_m_s for st in states], dtype=float),
        )
        return {name: cols[name] for name in _COLUMNS}


_ZERO3 = (0.0, 0.0, 0.0)


def _put(cols: dict[str, np.ndarray], names, block: np.ndarray) -> None:
    """Store the columns of ``block`` (rows × len(names)) under ``names``."""
    for i, name in enumerate(names):
        cols[name] = block[:, i]
