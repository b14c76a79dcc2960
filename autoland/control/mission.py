"""The mission controller: take-off, route, return home and approach entry, then the landing.

One :class:`~autoland.control.modes.ModeMachine` holds the whole flight: the mission's stages
(``takeoff``, ``route``, ``return``) and, from the final approach fix on, the landing
controller's own (it is handed the same machine). Guards fire here, in :meth:`_update_mode`,
and are logged through :meth:`ModeMachine.transition`:

- ``takeoff/ground-roll/roll`` → ``takeoff/rotation/rotate`` at the rotation speed;
- → ``takeoff/climb-out/lift-off`` when the main wheels have been off the ground for 0.5 s;
- → ``takeoff/climb-out/climb`` at 5 m wheel height (the lift-off's lateral offset is kept);
- → ``route/leg/track`` at the profile's climb-out height;
- ``…/turn`` a lead distance R tan(Δχ/2) before each route point, back to ``…/track`` once the
  ground track is within 5° of the next leg's course;
- ``return/home`` (direct to the approach entry's base point), ``return/approach-entry``
  (base leg, then the intercept leg along the extended centreline to the final approach fix);
- ``approach/localiser/capture`` over the final approach fix: the
  :class:`~autoland.control.controller.LandingController` flies from there.

The approach-entry procedure from any point: a base point abeam the intercept fix on the
side the aircraft comes from, a base leg to the intercept fix (a 90° turn onto the extended
centreline), and an intercept leg long enough to settle on the centreline and the glide
path's height before the final approach fix.
"""

from __future__ import annotations

import math

from autoland.control.controller import Commands, Deviations, LandingController
from autoland.control.laws import wrap
from autoland.control.modes import Mode, ModeMachine
from autoland.control.route import InnerLoops, Leg, RouteLaw, turn_lead_m
from autoland.control.takeoff import TakeoffLaw
from autoland.flight.profile import AirframeProfile
from autoland.flight.runway import Runway
from autoland.flight.state import Controls
from autoland.mission.config import Mission, turn_radius_m
from autoland.nav.base import NavEstimate

TAKEOFF_START = Mode("takeoff", "ground-roll", "roll")
LIFT_OFF_CONFIRM_S = 0.5
CLIMB_PHASE_WHEEL_HEIGHT_M = 5.0
TURN_DONE_RAD = math.radians(5.0)


def approach_entry_legs(
    mission: Mission, profile: AirframeProfile, from_xz: tuple[float, float],
    speed_m_s: float, height_m: float,
) -> list[Leg]:
    """The return home and the approach entry from a point: direct to the base point, the base
    leg to the intercept fix, the intercept leg to the final approach fix.

    Parameters
    ----------
    mission : Mission
    profile : AirframeProfile
    from_xz : tuple of float
        Where the return starts (X, Z) [m].
    speed_m_s : float
        Airspeed on the direct leg [m/s].
    height_m : float
        Height on the direct leg [m].
    """
    ap = profile.approach
    bank = profile.gain("roll_limit_rad")
    r_app = turn_radius_m(ap.speed_m_s + mission.wind_speed_m_s, bank)
    r_dir = turn_radius_m(speed_m_s + mission.wind_speed_m_s, bank)
    x_faf = -mission.faf_distance_m
    # The glide path's height over the final approach fix (the landing law's intercept point
    # is the aim point until the flare is planned).
    h_faf = ap.gear_height_m + (mission.faf_distance_m + ap.aim_point_x_m) * math.tan(
        ap.glide_path_rad)
    x_if = x_faf - max(1500.0, 6.0 * r_app)
    side = 1.0 if from_xz[1] >= 0.0 else -1.0
    base = (x_if, side * max(1000.0, 4.0 * max(r_app, r_dir)))
    flaps = ap.flap_setting
    return [
        Leg(from_xz, base, height_m, speed_m_s, 0.0, "return", "home", "base point"),
        Leg(base, (x_if, 0.0), h_faf, ap.speed_m_s, flaps, "return", "approach-entry",
            "intercept fix"),
        Leg((x_if, 0.0), (x_faf, 0.0), h_faf, ap.speed_m_s, flaps, "return", "approach-entry",
            "final approach fix"),
    ]


class MissionController:
    """Flies a :class:`~autoland.mission.config.Mission` from brake release to a full stop.

    Parameters
    ----------
    profile : AirframeProfile
        With a ``[takeoff]`` table.
    runway : Runway
        The home runway.
    mission : Mission
    """

    def __init__(self, profile: AirframeProfile, runway: Runway, mission: Mission):
        self.profile = profile
        self.runway = runway
        self.mission = mission
        self.modes = ModeMachine(mode=TAKEOFF_START)
        self.loops = InnerLoops(profile, 0.0, 0.0, 0.0)
        self.takeoff = TakeoffLaw(profile, self.loops, mission.home_z_m)
        self.route: RouteLaw | None = None
        self.landing: LandingController | None = None
        self.legs: list[Leg] = []
        self.leg_index = 0
        self._cmd = Commands()
        self._dev = Deviations()
        self._airborne_since: float | None = None
        self._last = Controls()
        #: Truth-free record of the take-off: lift-off time [s] and the lateral offset the
        #: navigator gave at lift-off [m].
        self.liftoff_t_s: float | None = None
        self.leg_switches: list[tuple[float, int]] = []

    # -- what the loop and the recorder read (the landing controller's, once it flies) ------
    @property
    def cmd(self) -> Commands:
        return self.landing.cmd if self.landing is not None else self._cmd

    @property
    def dev(self) -> Deviations:
        return self.landing.dev if self.landing is not None else self._dev

    @property
    def gate(self) -> dict:
        return self.landing.gate if self.landing is not None else {}

    @property
    def go_around_reason(self) -> str:
        return self.landing.go_around_reason if self.landing is not None else ""

    @property
    def go_around_wheel_height_m(self) -> float:
        return self.landing.go_around_wheel_height_m if self.landing is not None else math.nan

    @property
    def touchdown_t_s(self) -> float | None:
        return self.landing.touchdown_t_s if self.landing is not None else None

    @property
    def active_leg(self) -> Leg | None:
        """The leg being flown, None on the take-off and the approach."""
        if self.landing is not None or not self.legs:
            return None
        return self.legs[self.leg_index]

    # -- discrete channel -------------------------------------------------------------------
    def _plan(self, nav: NavEstimate) -> None:
        """The route's legs from where the climb-out ends, then the return and entry."""
        m = self.mission
        here = (float(nav.position_m[0]), float(nav.position_m[2]))
        legs, prev = [], here
        for i, w in enumerate(m.waypoints):
            legs.append(Leg(prev, (w.x_m, w.z_m), w.height_m, w.speed_m_s, 0.0, "route", "leg",
                            f"waypoint {i}"))
            prev = (w.x_m, w.z_m)
        last = m.waypoints[-1]
        legs += approach_entry_legs(m, self.profile, prev, last.speed_m_s, last.height_m)
        self.legs = legs
        self.leg_index = 0

    def _update_mode(self, nav: NavEstimate) -> None:
        m, t, to = self.modes, nav.t_s, self.profile.takeoff
        wow = nav.weight_on_wheels
        main = wow[1] or wow[2]
        stage = m.stage
        h = nav.height_agl_m - self.profile.approach.gear_height_m
        if stage == "takeoff":
            if m.mode.section == "ground-roll" and nav.airspeed_m_s >= to["rotate_speed_m_s"]:
                m.transition(t, "takeoff", "rotation", "rotate",
                             f"rotation speed {to['rotate_speed_m_s']:.1f} m/s")
            elif m.mode.section == "rotation":
                if main or wow[0]:
                    self._airborne_since = None
                elif self._airborne_since is None:
                    self._airborne_since = t
                elif t - self._airborne_since >= LIFT_OFF_CONFIRM_S:
                    self.liftoff_t_s = self._airborne_since
                    m.transition(t, "takeoff", "climb-out", "lift-off",
                                 f"main gear off the ground {LIFT_OFF_CONFIRM_S:.1f} s")
            elif m.mode.phase == "lift-off" and h >= CLIMB_PHASE_WHEEL_HEIGHT_M:
                m.transition(t, "takeoff", "climb-out", "climb",
                             f"wheel height {CLIMB_PHASE_WHEEL_HEIGHT_M:.0f} m")
            elif m.mode.phase == "climb" and h >= to["climb_out_height_m"]:
                self._plan(nav)
                self.route = RouteLaw(self.profile, self.loops, nav.ypr_rad[1])
                leg = self.legs[0]
                m.transition(t, leg.stage, leg.section, "track",
                             f"climb-out height {to['climb_out_height_m']:.0f} m")
            return
        if stage in ("route", "return"):
            self._sequence(nav)

    def _sequence(self, nav: NavEstimate) -> None:
        """Leg switching with turn anticipation, and the hand-over at the final approach fix."""
        m, t = self.modes, nav.t_s
        leg = self.legs[self.leg_index]
        x, z = float(nav.position_m[0]), float(nav.position_m[2])
        to_go, _ = leg.geometry(x, z)
        last = self.leg_index == len(self.legs) - 1
        if last:
            if to_go <= 0.0:
                self._hand_over(nav)
            return
        nxt = self.legs[self.leg_index + 1]
        turn = wrap(nxt.course_rad - leg.course_rad)
        vg = max(nav.ground_speed_m_s, 1.0)
        # The arc's lead, plus the ground covered while the bank builds up.
        lead = turn_lead_m(vg, self.profile.gain("roll_limit_rad"), turn) + vg * (
            self.profile.takeoff["route_roll_in_s"])
        if to_go <= lead:
            self.leg_index += 1
            self.leg_switches.append((t, self.leg_index))
            m.transition(t, nxt.stage, nxt.section, "turn",
                         f"{leg.label}: turn of {math.degrees(turn):.0f} deg, lead {lead:.0f} m")
        elif m.mode.phase == "turn" and abs(wrap(nav.track_rad - leg.course_rad)) < TURN_DONE_RAD:
            m.transition(t, leg.stage, leg.section, "track", f"on course to {leg.label}")

    def _hand_over(self, nav: NavEstimate) -> None:
        """Over the final approach fix: the landing controller takes the same mode machine and
        the inner loops' integrator states as its trim."""
        last = self._last
        trim = Controls(
            aileron_inner=self.loops.roll_pi.integral,
            aileron_outer=self.loops.roll_pi.integral,
            elevator=self.loops.pitch_pi.integral,
            rudder=0.0,
            throttle=last.throttle,
            flaps=last.flaps,
        )
        self.landing = LandingController(self.profile, self.runway, trim)
        self.landing.modes = self.modes
        self.modes.transition(nav.t_s, "approach", "localiser", "capture",
                              f"final approach fix X = {-self.mission.faf_distance_m:.0f} m")

    # -- continuous channel -----------------------------------------------------------------
    def update(self, nav: NavEstimate, dt: float) -> Controls:
        """One controller tick: mode logic, then the laws of the mode. Returns the inputs.

        Parameters
        ----------
        nav : NavEstimate
            The navigator's estimate this tick.
        dt : float
            Controller time step [s].
        """
        if self.landing is None:
            self._update_mode(nav)
        if self.landing is not None:
            u = self.landing.update(nav, dt)
        else:
            u = self._mission_laws(nav, dt)
        self._last = u
        return u

    def _mission_laws(self, nav: NavEstimate, dt: float) -> Controls:
        mode = self.modes.mode
        self._dev.wheel_height_m = nav.height_agl_m - self.profile.approach.gear_height_m
        self._dev.dy_m = 0.0
        self._dev.dz_m = 0.0
        c = self._cmd
        if mode.stage == "takeoff":
            if mode.section == "ground-roll":
                u = self.takeoff.ground_roll(nav, dt)
            elif mode.section == "rotation":
                u = self.takeoff.rotate(nav, dt)
            else:
                u = self.takeoff.climb_out(nav, dt)
            c.heading_rad = self.takeoff.heading_cmd_rad
            c.track_rad = self.takeoff.track_cmd_rad
            c.roll_rad = self.takeoff.roll_cmd_rad
            c.pitch_rad = self.takeoff.pitch_cmd_rad or 0.0
            c.speed_m_s = self.profile.takeoff["climb_speed_m_s"]
            return u
        assert self.route is not None
        u = self.route.update(nav, self.legs[self.leg_index], dt)
        rc = self.route.cmd
        c.track_rad, c.flight_path_rad, c.speed_m_s = rc.track_rad, rc.flight_path_rad, rc.speed_m_s
        c.roll_rad, c.load_factor, c.pitch_rad = rc.roll_rad, rc.load_factor, rc.pitch_rad
        return u
