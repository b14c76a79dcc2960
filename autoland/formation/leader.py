"""The leader's own autopilot: its scripted track as roll, path and speed commands."""

from __future__ import annotations

import math

from autoland.constants import G0
from autoland.control.laws import RateLimiter, clamp, commanded_roll, wrap
from autoland.flight.state import State
from autoland.formation.autopilot import Command, track_rad
from autoland.formation.config import LeaderTrack

# Height loop: vertical speed per metre of height error [1/s].
K_HEIGHT_PER_S = 0.4
# Roll-in and roll-out rate of the turn [rad/s] (15 deg/s).
ROLL_RATE_RAD_S = math.radians(15.0)


class LeaderPilot:
    """Flies :class:`LeaderTrack`'s legs in order: straight, turn, straight, height change,
    straight.

    Parameters
    ----------
    track : LeaderTrack
        The script.
    speed_m_s : float
        True airspeed to hold [m/s].
    k_track_per_s : float
        Track-rate gain of the straight legs [1/s].
    roll_limit_rad : float
        Bank limit of the straight legs' track loop [rad].
    """

    def __init__(
        self, track: LeaderTrack, speed_m_s: float, k_track_per_s: float, roll_limit_rad: float
    ):
        self.track = track
        self.speed_m_s = speed_m_s
        self.k_track = k_track_per_s
        self.roll_limit = roll_limit_rad
        self.segment = "straight"
        self.leg = 0
        self._leg_start_s = 0.0
        self._chi_ref = 0.0
        self._h_ref = 0.0
        self._h_target = 0.0
        self._turned = 0.0
        self._last_chi = 0.0
        self._roll = RateLimiter(ROLL_RATE_RAD_S, 0.0)
        self.finished = False

    def start(self, s: State) -> None:
        """Take the start: heading and height to hold.

        Parameters
        ----------
        s : State
            Leader's truth state at the start.
        """
        self._chi_ref = self._last_chi = track_rad(s)
        self._h_ref = self._h_target = float(s.position_m[1])
        self._leg_start_s = s.t_s
        self.leg, self.segment = 0, "straight"
        if self.track.straight_s <= 0.0:
            self._next_leg(s.t_s)

    # Legs: 0 straight, 1 turn, 2 straight, 3 height change, 4 straight; then finished.
    _NAMES = ("straight", "turn", "straight", "height-change", "straight")

    def _next_leg(self, t_s: float) -> None:
        t = self.track
        while True:
            self.leg += 1
            self._leg_start_s = t_s
            if self.leg >= len(self._NAMES):
                self.finished = True
                self.segment = "end"
                return
            self.segment = self._NAMES[self.leg]
            empty = (
                (self.leg == 1 and t.turn_deg <= 0.0)
                or (self.leg == 2 and t.after_turn_s <= 0.0)
                or (self.leg == 3 and t.height_step_m == 0.0)
                or (self.leg == 4 and t.after_step_s <= 0.0)
            )
            if self.leg == 1 and not empty:
                self._turned = 0.0
            if self.leg == 3 and not empty:
                self._h_target = self._h_ref + t.height_step_m
            if not empty:
                return

    def command(self, s: State, dt: float) -> Command:
        """The leader's command for this tick (and the leg it is on, :attr:`segment`).

        Parameters
        ----------
        s : State
            Leader's truth state.
        dt : float
            Controller period [s].
        """
        t = self.track
        chi = track_rad(s)
        self._turned += wrap(chi - self._last_chi) * t.turn_sign
        self._last_chi = chi
        v = max(s.airspeed_m_s, 1.0)
        elapsed = s.t_s - self._leg_start_s
        if self.segment == "turn":
            turn_rad = math.radians(t.turn_deg)
            rate = G0 * math.tan(math.radians(t.bank_deg)) / v
            # Roll out so that the bank is off as the heading change is complete.
            lead = rate * (math.radians(t.bank_deg) / ROLL_RATE_RAD_S) * 0.5
            if self._turned >= turn_rad - lead:
                self._chi_ref = wrap(self._chi_ref + t.turn_sign * turn_rad)
                self._next_leg(s.t_s)
        elif self.segment == "height-change":
            step_s = abs(t.height_step_m) / t.step_rate_m_s
            if elapsed >= step_s + 5.0:
                self._next_leg(s.t_s)
        elif self.segment == "straight":
            legs = {0: t.straight_s, 2: t.after_turn_s, 4: t.after_step_s}
            if elapsed >= legs[self.leg]:
                self._next_leg(s.t_s)
        if self.segment == "turn":
            roll_target = t.turn_sign * math.radians(t.bank_deg)
        else:
            roll_target = commanded_roll(
                wrap(self._chi_ref - chi), v, self.k_track, self.roll_limit
            )
        roll_cmd = self._roll.update(roll_target, dt)
        # Height reference moves at the step rate toward the target.
        dh = self._h_target - self._h_ref
        ramp = clamp(dh, -t.step_rate_m_s * dt, t.step_rate_m_s * dt)
        self._h_ref += ramp
        h_rate_ref = ramp / dt if dt > 0 else 0.0
        vy_cmd = h_rate_ref + K_HEIGHT_PER_S * (self._h_ref - float(s.position_m[1]))
        gamma_cmd = math.asin(clamp(vy_cmd / v, -0.0872, 0.0872))
        return Command(roll_rad=roll_cmd, flight_path_rad=gamma_cmd, speed_m_s=self.speed_m_s)
