"""Take-off laws: ground roll on the centreline, rotation, lift-off and climb-out.

- Ground roll: full thrust; a heading command from the lateral offset and the lateral velocity
  (bounded) is tracked by the rudder and the nose-wheel steering; wings level on the ailerons
  (the into-wind aileron a crosswind needs comes from the roll loop).
- Rotation at the profile's rotation speed: the pitch command rises at the rotation rate to the
  lift-off attitude, on the elevator's pitch loop.
- Climb-out: full thrust, the lift-off attitude until the climb speed, then pitch for it
  (pitch up when faster; down only below the rotation speed; bounded); wings-level track
  hold along the runway: a vector field on the lateral offset with a small bank limit, the
  yaw damper coordinating.

Gains and speeds come from the airframe profile's ``[takeoff]`` and ``[gains]`` tables.
"""

from __future__ import annotations

import math

from autoland.control.laws import clamp, commanded_roll, wrap
from autoland.control.route import InnerLoops
from autoland.flight.profile import AirframeProfile
from autoland.flight.state import Controls
from autoland.nav.base import NavEstimate


class TakeoffLaw:
    """The continuous channel from brake release to the end of the climb-out.

    Parameters
    ----------
    profile : AirframeProfile
        With a ``[takeoff]`` table.
    loops : InnerLoops
        The inner loops (the route law takes them over at the end of the climb-out).
    centreline_z_m : float
        Lateral position to hold on the runway and in the climb-out [m] (the home point's).
    """

    def __init__(self, profile: AirframeProfile, loops: InnerLoops, centreline_z_m: float = 0.0):
        self.profile = profile
        self.loops = loops
        self.g = loops.g
        self.t = profile.takeoff
        self.z0 = centreline_z_m
        self.pitch_cmd_rad: float | None = None
        self.heading_cmd_rad = 0.0
        self.track_cmd_rad = 0.0
        self.roll_cmd_rad = 0.0
        self.z_integral = 0.0
        self._dt = 0.0

    def ground_roll(self, nav: NavEstimate, dt: float) -> Controls:
        """Brake release to the rotation speed: thrust up, centreline on rudder and nose wheel.

        Parameters
        ----------
        nav : NavEstimate
        dt : float
            Time step [s].
        """
        self.pitch_cmd_rad = None
        self._dt = dt
        rudder, steer = self._centreline(nav)
        aileron = self.loops.aileron(0.0, nav, dt)
        # Differential braking helps the rudder while it has little authority (c172x: JSBSim's
        # shared autopilot system holds its nose-wheel steering command at zero).
        err = wrap(self.heading_cmd_rad - nav.ypr_rad[0])
        lim = self.t["takeoff_diff_brake_max"]
        diff = clamp(self.t["k_takeoff_diff_brake_psi"] * err, -lim, lim)
        return self._out(aileron, 0.0, rudder, steer, nav, dt, diff)

    def rotate(self, nav: NavEstimate, dt: float) -> Controls:
        """From the rotation speed to lift-off: the pitch command rises to the lift-off
        attitude at the rotation rate; the centreline law keeps the wheels on the line.

        Parameters
        ----------
        nav : NavEstimate
        dt : float
            Time step [s].
        """
        t = self.t
        pitch = nav.ypr_rad[1]
        if self.pitch_cmd_rad is None:
            self.pitch_cmd_rad = pitch
            self.loops.pitch_pi.reset(0.0)
        rate = t["rotate_rate_rad_s"]
        self._dt = dt
        self.pitch_cmd_rad = min(self.pitch_cmd_rad + rate * dt, t["rotate_pitch_rad"])
        q_cmd = rate if self.pitch_cmd_rad < t["rotate_pitch_rad"] else 0.0
        elevator = self.loops.elevator(self.pitch_cmd_rad, q_cmd, math.nan, nav, dt)
        rudder, steer = self._centreline(nav)
        aileron = self.loops.aileron(0.0, nav, dt)
        return self._out(aileron, elevator, rudder, steer, nav, dt)

    def climb_out(self, nav: NavEstimate, dt: float) -> Controls:
        """Lift-off to the climb-out height: pitch for the climb speed, track along the runway.

        Parameters
        ----------
        nav : NavEstimate
        dt : float
            Time step [s].
        """
        t, g = self.t, self.g
        v = max(nav.airspeed_m_s, 1.0)
        # Pitch for speed at full thrust: the lift-off attitude while accelerating to the
        # climb speed, pitch up above it; pitch down only below the rotation speed.
        excess = max(v - t["climb_speed_m_s"], 0.0) + min(v - t["rotate_speed_m_s"], 0.0)
        target = clamp(t["rotate_pitch_rad"] + t["k_speed_pitch_rad_per_m_s"] * excess,
                       math.radians(2.0), t["climb_pitch_max_rad"])
        # No step from the rotation's attitude: the command moves at the rotation rate.
        prev = self.pitch_cmd_rad if self.pitch_cmd_rad is not None else nav.ypr_rad[1]
        step = t["rotate_rate_rad_s"] * dt
        self.pitch_cmd_rad = prev + clamp(target - prev, -step, step)
        elevator = self.loops.elevator(self.pitch_cmd_rad, 0.0, math.nan, nav, dt)
        # Wings-level track hold: a vector field on the offset from the runway's centreline.
        dz = nav.position_m[2] - self.z0
        self.track_cmd_rad = -t["climb_out_track_max_rad"] * (2.0 / math.pi) * math.atan(
            t["k_climb_out_z_per_m"] * dz
        )
        self.roll_cmd_rad = commanded_roll(wrap(self.track_cmd_rad - nav.track_rad), v,
                                           g["k_track_per_s"], t["climb_out_roll_limit_rad"])
        aileron = self.loops.aileron(self.roll_cmd_rad, nav, dt)
        rudder = self.loops.coordinated_rudder(nav)
        return self._out(aileron, elevator, rudder, 0.0, nav, dt)

    def _centreline(self, nav: NavEstimate) -> tuple[float, float]:
        """Rudder and nose-wheel steering that hold the centreline (runway heading + a
        bounded correction toward the line) [-]."""
        t = self.t
        dz = nav.position_m[2] - self.z0
        vz = nav.velocity_m_s[2]
        hmax = t["centreline_heading_max_rad"]
        # The integral takes out the standing offset at which the rudder's heading error
        # balances the weathercock moment of a crosswind (or the propeller's yaw).
        self.z_integral = clamp(self.z_integral + t["ki_centreline_rad_per_m_s"] * dz * self._dt,
                                -0.5 * hmax, 0.5 * hmax)
        self.heading_cmd_rad = clamp(-t["k_centreline_rad_per_m"] * dz
                                     - t["k_centreline_vz_rad_per_m_s"] * vz - self.z_integral,
                                     -hmax, hmax)
        err = wrap(self.heading_cmd_rad - nav.ypr_rad[0])
        r = nav.body_rates_rad_s[2]
        rudder = t["k_takeoff_rudder_psi"] * err - t["k_takeoff_rudder_r"] * r
        steer = ((t["k_takeoff_steer_psi"] * err - t["k_takeoff_steer_r"] * r)
                 if nav.weight_on_wheels[0] else 0.0)
        return rudder, steer

    def _out(self, aileron, elevator, rudder, steer, nav, dt, brake_diff=0.0) -> Controls:
        return Controls(
            brake_left=clamp(-brake_diff, 0.0, 1.0),
            brake_right=clamp(brake_diff, 0.0, 1.0),
            aileron_inner=clamp(aileron, -1.0, 1.0),
            aileron_outer=clamp(aileron, -1.0, 1.0),
            elevator=clamp(elevator, -1.0, 1.0),
            rudder=clamp(rudder, -1.0, 1.0),
            throttle=self.loops.throttle(1.0, dt),
            flaps=self.t["flap_setting"],
            steer=clamp(steer, -1.0, 1.0),
        )
