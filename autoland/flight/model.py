"""JSBSim wrapper: the only place that knows JSBSim's feet, knots, slugs and property names.

Controls and wind go in (SI, runway frame); a truth :class:`~autoland.flight.state.State`
comes out (SI, runway frame). One ``FGFDMExec`` is created per :class:`FlightModel` and reused
across runs (creating and loading one costs ~10 ms, a reset ~0.1 ms).
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
from dataclasses import dataclass

import jsbsim
import numpy as np

from autoland.data import data_dir
from autoland.flight.profile import AirframeProfile
from autoland.flight.runway import Runway
from autoland.flight.state import CONTACT_NAMES, Controls, State

FT = 0.3048  # m per ft (exact)
KT = 1852.0 / 3600.0  # m/s per knot (exact)
LBF = 4.4482216152605  # N per lbf
SLUG = 14.5939029372  # kg per slug


class TrimError(RuntimeError):
    """JSBSim could not trim the aircraft at the requested condition."""


@dataclass(frozen=True)
class ApproachStart:
    """Initial condition on the approach.

    Parameters
    ----------
    distance_m : float
        Distance before the threshold (X = −distance) [m]; must be positive.
    height_offset_m : float
        Height above (+) or below (−) the glide path at that distance [m].
    lateral_offset_m : float
        Lateral offset Z from the centreline (+ right) [m].
    airspeed_m_s : float or None
        True airspeed [m/s]; None uses the profile's approach speed.
    heading_error_rad : float
        Heading relative to the runway (+ nose right) [rad].
    height_m : float or None
        Absolute height above the runway; overrides the glide path and offset when given [m].
    """

    distance_m: float = 3000.0
    height_offset_m: float = 0.0
    lateral_offset_m: float = 0.0
    airspeed_m_s: float | None = None
    heading_error_rad: float = 0.0
    height_m: float | None = None


# Properties read for every truth state, in the order :meth:`FlightModel.state` unpacks them.
_STATE_READS = (
    "simulation/sim-time-sec",
    "position/lat-geod-deg",
    "position/long-gc-deg",
    "position/geod-alt-ft",
    "position/h-agl-ft",
    "velocities/v-north-fps",
    "velocities/v-east-fps",
    "velocities/v-down-fps",
    "atmosphere/total-wind-north-fps",
    "atmosphere/total-wind-east-fps",
    "atmosphere/total-wind-down-fps",
    "attitude/psi-rad",
    "attitude/theta-rad",
    "attitude/phi-rad",
    "velocities/p-rad_sec",
    "velocities/q-rad_sec",
    "velocities/r-rad_sec",
    "inertia/mass-slugs",
    "forces/fbx-total-lbs",
    "forces/fby-total-lbs",
    "forces/fbz-total-lbs",
    "velocities/vtrue-fps",
    "aero/alpha-rad",
    "aero/beta-rad",
)

# Properties read for every IMU sample, in the order :meth:`FlightModel.inertial_values`
# unpacks them.
_INERTIAL_READS = (
    "inertia/mass-slugs",
    "velocities/p-rad_sec",
    "velocities/q-rad_sec",
    "velocities/r-rad_sec",
    "forces/fbx-total-lbs",
    "forces/fby-total-lbs",
    "forces/fbz-total-lbs",
)


# Control commands ``fcs/NAME-cmd-norm`` every model takes (sections and airbrakes aside).
_COMMANDS = (
    "aileron",
    "elevator",
    "rudder",
    "throttle",
    "flap",
    "left-brake",
    "right-brake",
    "steer",
)


def bundled_models() -> list[str]:
    """Names of the aircraft JSBSim ships."""
    root = os.path.join(jsbsim.get_default_root_dir(), "aircraft")
    return sorted(d for d in os.listdir(root) if os.path.isfile(os.path.join(root, d, f"{d}.xml")))


class FlightModel:
    """A JSBSim aircraft on an approach to a :class:`Runway`.

    Parameters
    ----------
    profile : AirframeProfile
        Which model to load and how its controls are signed.
    runway : Runway
    dt_s : float
        FDM step [s] (default 1/120).
    """

    def __init__(self, profile: AirframeProfile, runway: Runway, dt_s: float = 1.0 / 120.0):
        if not 1e-4 <= dt_s <= 0.05:
            raise ValueError(f"FDM step {dt_s} s: expected 1e-4..0.05 s")
        self.profile = profile
        self.runway = runway
        self.dt_s = dt_s
        self._fdm = self._load(profile)
        self._fdm.set_dt(dt_s)
        self._wow_nodes = self._contact_nodes()
        self._has_sections = profile.signs.aileron_sections
        self._gust_rate_inputs = self._fdm.get_property_manager().hasNode("autoland/gust-p-rad_sec")
        self._steady_wind_ned = np.zeros(3)
        self._cos_sin = (math.cos(runway.heading_rad), math.sin(runway.heading_rad))
        self._cache_nodes()

    # -- set-up -----------------------------------------------------------------------------
    @staticmethod
    def _load(profile: AirframeProfile) -> jsbsim.FGFDMExec:
        with _quiet_stdout():
            return FlightModel._load_quietly(profile)

    @staticmethod
    def _load_quietly(profile: AirframeProfile) -> jsbsim.FGFDMExec:
        fdm = jsbsim.FGFDMExec(None)
        fdm.set_debug_level(0)
        # Some bundled models declare CSV outputs (written to the working directory, at half
        # speed). Pointing the output path at a directory that cannot exist stops the files
        # being created at all; disable_output() below stops the writing.
        fdm.set_output_path(os.path.join(os.devnull, "no-output"))
        if not profile.bundled:
            aircraft_root = data_dir("aircraft")
            fdm.set_aircraft_path(str(aircraft_root))
            engine_dir = aircraft_root / profile.jsbsim_model / "engine"
            if engine_dir.is_dir():
                fdm.set_engine_path(str(engine_dir))
            systems_dir = aircraft_root / profile.jsbsim_model / "systems"
            if systems_dir.is_dir():
                fdm.set_systems_path(str(systems_dir))
        try:
            ok = fdm.load_model(profile.jsbsim_model)
        except Exception as exc:  # JSBSim raises plain RuntimeError/BaseError on bad XML
            raise ValueError(
                f"JSBSim could not load model {profile.jsbsim_model!r}: {exc}"
            ) from exc
        if not ok:
            raise ValueError(f"JSBSim could not load model {profile.jsbsim_model!r}")
        # Some bundled models write CSV files at half speed; nothing here is wanted on disk.
        fdm.disable_output()
        return fdm

    def _contact_nodes(self) -> list:
        """WOW property nodes in CONTACT_NAMES order (BOGEY gear are ``gear/unit[i]``,
        STRUCTURE contacts ``contact/unit[i]``); None where the model has no such contact."""
        pm = self._fdm.get_property_manager()
        nodes = []
        for i in range(len(CONTACT_NAMES)):
            for prefix in ("gear", "contact"):
                name = f"{prefix}/unit[{i}]/WOW"
                if pm.hasNode(name):
                    nodes.append(pm.get_node(name, False))
                    break
            else:
                nodes.append(None)
        return nodes

    def _cache_nodes(self) -> None:
        """Bound getters and setters of the property nodes the per-step path reads and writes.

        A node's ``get_double_value`` costs ~0.08 µs, a string-keyed read ~0.2 µs and a
        string-keyed write ~1 µs (a path lookup each time); both go to the same node, so the
        values are the same. ``fdm[name] = v`` creates a missing node, so the written nodes
        are created here too (``apply`` in :meth:`reset` writes every one of them anyway).
        """
        pm = self._fdm.get_property_manager()

        def reader(name: str):
            node = pm.get_node(name, False)
            if node is None:
                raise ValueError(f"JSBSim model {self.profile.jsbsim_model!r} has no {name}")
            return node.get_double_value

        def writer(name: str):
            return pm.get_node(name, True).set_double_value

        self._state_reads = tuple(reader(n) for n in _STATE_READS)
        self._inertial_reads = tuple(reader(n) for n in _INERTIAL_READS)
        self._read_h_agl_ft = reader("position/h-agl-ft")
        self._read_time_s = reader("simulation/sim-time-sec")
        self._wow_reads = tuple(None if n is None else n.get_double_value for n in self._wow_nodes)
        self._set_gust_ned = tuple(
            writer(f"atmosphere/gust-{d}-fps") for d in ("north", "east", "down")
        )
        self._set_gust_rates = (
            tuple(writer(f"autoland/gust-{a}-rad_sec") for a in "pqr")
            if self._gust_rate_inputs
            else None
        )
        cmd = {name: writer(f"fcs/{name}-cmd-norm") for name in _COMMANDS}
        if self._has_sections:
            cmd["aileron-inner"] = writer("fcs/aileron-inner-cmd-norm")
            cmd["aileron-outer"] = writer("fcs/aileron-outer-cmd-norm")
        if self.profile.signs.airbrakes:
            cmd["speedbrake"] = writer("fcs/speedbrake-cmd-norm")
        self._set_cmd = cmd

    # -- runs -------------------------------------------------------------------------------
    def reset(self, start: ApproachStart, steady_wind_runway_m_s=(0.0, 0.0, 0.0)) -> State:
        """Place the aircraft on the approach, set the steady wind, trim, and return the state.

        Parameters
        ----------
        start : ApproachStart
            Where the approach starts: distance before the aim point, height and lateral
            offsets [m], airspeed [m/s] (its fields).
        steady_wind_runway_m_s : array (3,)
            Steady wind as the runway-frame velocity of the air [m/s].

        Raises
        ------
        ValueError
            For an impossible start.
        TrimError
            If JSBSim cannot trim there.
        """
        ap = self.profile.approach
        if not start.distance_m > 0:
            raise ValueError(f"start distance {start.distance_m} m: expected > 0")
        if start.height_m is not None:
            height = start.height_m
        else:
            height = ap.glide_slope.height_at_m(-start.distance_m)
            height += start.height_offset_m
        if height < 5.0 * ap.gear_height_m + 5.0:
            raise ValueError(f"start height {height:.1f} m above the runway is too low to trim")
        airspeed = start.airspeed_m_s if start.airspeed_m_s is not None else ap.speed_m_s
        if airspeed <= ap.stall_speed_m_s:
            raise ValueError(
                f"start airspeed {airspeed} m/s is below the stall speed {ap.stall_speed_m_s} m/s"
            )
        f = self._fdm
        lat, lon, _ = self.runway.geodetic_from_runway(
            -start.distance_m, height, start.lateral_offset_m
        )
        f["ic/lat-geod-deg"] = lat
        f["ic/long-gc-deg"] = lon
        f["ic/terrain-elevation-ft"] = self.runway.elevation_m / FT
        f["ic/h-agl-ft"] = height / FT
        # The initial velocity is given as a ground velocity in NED, after the wind: the air-
        # relative velocity points along the (crabbed) heading so that the trim needs no
        # sideslip and the ground track runs along the runway, descending on the glide path.
        # (run_ic() takes the wind from the IC and overwrites the atmosphere's, so the wind is
        # given to both.)
        wind_rw = np.asarray(steady_wind_runway_m_s, dtype=float)
        wind_ned = self.runway.ned_from_runway_vector(wind_rw)
        f["ic/vw-mag-fps"] = math.hypot(wind_ned[0], wind_ned[1]) / FT
        f["ic/vw-dir-deg"] = math.degrees(math.atan2(wind_ned[1], wind_ned[0]))  # toward
        crab = math.asin(max(-0.9, min(0.9, -wind_rw[2] / airspeed)))
        heading = self.runway.heading_rad + crab + start.heading_error_rad
        glide = ap.glide_slope
        air_h = airspeed
        for _ in range(3):  # horizontal airspeed so that the total airspeed is as asked
            g_n = air_h * math.cos(heading) + wind_ned[0]
            g_e = air_h * math.sin(heading) + wind_ned[1]
            sink = glide.sink_rate_m_s(math.hypot(g_n, g_e))
            air_h = math.sqrt(max(airspeed**2 - sink**2, 1.0))
        f["ic/psi-true-deg"] = math.degrees(heading)
        f["ic/vn-fps"] = g_n / FT
        f["ic/ve-fps"] = g_e / FT
        f["ic/vd-fps"] = sink / FT
        self.set_gust((0.0, 0.0, 0.0))
        f["atmosphere/turb-type"] = 0  # one source of truth: the project's own turbulence
        self.apply(Controls(flaps=ap.flap_setting))
        f["fcs/flap-pos-norm"] = ap.flap_setting if self._has_prop("fcs/flap-pos-norm") else 0.0
        with _quiet_stdout():
            ok = f.run_ic()
        if not ok:
            raise TrimError("JSBSim rejected the initial condition")
        self.set_steady_wind(steady_wind_runway_m_s)
        f["propulsion/set-running"] = -1
        f["gear/gear-cmd-norm"] = 1.0
        try:
            f["simulation/do_simple_trim"] = 1
        except jsbsim.TrimFailureError as exc:
            raise TrimError(f"trim failed at {airspeed:.1f} m/s, {height:.0f} m: {exc}") from exc
        self.trim_controls = self._read_trim_controls()
        return self.state()

    def reset_on_ground(
        self,
        x_m: float,
        z_m: float,
        flap_setting: float,
        steady_wind_runway_m_s=(0.0, 0.0, 0.0),
        settle_s: float = 2.0,
    ) -> State:
        """Place the aircraft at rest on the runway, lined up with it, motor running.

        The gear is dropped from its static height and the aircraft is held on the brakes for
        ``settle_s`` so that the struts come to rest before the take-off roll.

        Parameters
        ----------
        x_m, z_m : float
            Runway-frame position of the CG over the runway [m].
        flap_setting : float
            Flap command, a fraction of full travel [-].
        steady_wind_runway_m_s : array (3,)
            Steady wind as the runway-frame velocity of the air [m/s].
        settle_s : float
            Time held on the brakes [s].

        Raises
        ------
        ValueError
            For a point off the runway.
        TrimError
            If JSBSim rejects the initial condition.
        """
        if not self.runway.on_runway(x_m, z_m):
            raise ValueError(f"ground start ({x_m:.0f}, {z_m:.0f}) m is off the runway")
        ap = self.profile.approach
        f = self._fdm
        lat, lon, _ = self.runway.geodetic_from_runway(x_m, ap.gear_height_m, z_m)
        f["ic/lat-geod-deg"] = lat
        f["ic/long-gc-deg"] = lon
        f["ic/terrain-elevation-ft"] = self.runway.elevation_m / FT
        f["ic/h-agl-ft"] = ap.gear_height_m / FT
        f["ic/psi-true-deg"] = self.runway.heading_deg
        for name in ("ic/u-fps", "ic/v-fps", "ic/w-fps", "ic/p-rad_sec", "ic/q-rad_sec",
                     "ic/r-rad_sec", "ic/theta-deg", "ic/phi-deg"):
            f[name] = 0.0
        wind_ned = self.runway.ned_from_runway_vector(np.asarray(steady_wind_runway_m_s, float))
        f["ic/vw-mag-fps"] = math.hypot(wind_ned[0], wind_ned[1]) / FT
        f["ic/vw-dir-deg"] = math.degrees(math.atan2(wind_ned[1], wind_ned[0]))
        self.set_gust((0.0, 0.0, 0.0))
        f["atmosphere/turb-type"] = 0
        held = Controls(flaps=flap_setting, brake_left=1.0, brake_right=1.0)
        self.apply(held)
        if self._has_prop("fcs/flap-pos-norm"):
            f["fcs/flap-pos-norm"] = flap_setting
        with _quiet_stdout():
            ok = f.run_ic()
        if not ok:
            raise TrimError("JSBSim rejected the ground initial condition")
        self.set_steady_wind(steady_wind_runway_m_s)
        f["propulsion/set-running"] = -1
        f["gear/gear-cmd-norm"] = 1.0
        self.step(max(int(round(settle_s / self.dt_s)), 1))
        self.trim_controls = Controls(flaps=flap_setting)
        return self.state()

    def _has_prop(self, name: str) -> bool:
        return self._fdm.get_property_manager().hasNode(name)

    def _read_trim_controls(self) -> Controls:
        f, s = self._fdm, self.profile.signs
        elevator = f["fcs/elevator-cmd-norm"]
        if self._has_prop("fcs/pitch-trim-cmd-norm"):
            elevator += f["fcs/pitch-trim-cmd-norm"]
            f["fcs/pitch-trim-cmd-norm"] = 0.0
            f["fcs/elevator-cmd-norm"] = elevator
        return Controls(
            # JSBSim trims the common aileron command, which moves both sections.
            aileron_inner=f["fcs/aileron-cmd-norm"] * s.aileron,
            aileron_outer=f["fcs/aileron-cmd-norm"] * s.aileron,
            elevator=elevator * s.elevator,
            rudder=f["fcs/rudder-cmd-norm"] * s.rudder,
            throttle=f["fcs/throttle-cmd-norm"],
            flaps=self.profile.approach.flap_setting,
        )

    # -- inputs -----------------------------------------------------------------------------
    def set_steady_wind(self, wind_runway_m_s) -> None:
        """Steady wind as a runway-frame velocity of the air [m/s] (where it moves toward).

        Parameters
        ----------
        wind_runway_m_s : array (3,)
            Runway-frame velocity of the air [m/s].
        """
        ned = self.runway.ned_from_runway_vector(np.asarray(wind_runway_m_s, dtype=float))
        self._steady_wind_ned = ned
        f = self._fdm
        f["atmosphere/wind-north-fps"] = ned[0] / FT
        f["atmosphere/wind-east-fps"] = ned[1] / FT
        f["atmosphere/wind-down-fps"] = ned[2] / FT

    def set_gust(self, gust_runway_m_s, gust_rates_rad_s=None) -> None:
        """Gust velocity (runway frame) [m/s] and rotational gust p, q, r (body) [rad/s].

        Linear gusts go through JSBSim's external gust inputs (NED, persistent). Rotational
        gusts need a model whose aerodynamics read ``autoland/gust-{p,q,r}-rad_sec``; for
        other models they are ignored (see :attr:`accepts_rotational_gusts`).

        Parameters
        ----------
        gust_runway_m_s : array (3,)
            Gust velocity in the runway frame [m/s].
        gust_rates_rad_s : array (3,), optional
            Rotational gust p, q, r in the body frame [rad/s].
        """
        c, s = self._cos_sin
        x, y, z = gust_runway_m_s
        set_n, set_e, set_d = self._set_gust_ned
        set_n((x * c - z * s) / FT)
        set_e((x * s + z * c) / FT)
        set_d(-y / FT)
        if gust_rates_rad_s is not None and self._set_gust_rates is not None:
            p, q, r = gust_rates_rad_s
            set_p, set_q, set_r = self._set_gust_rates
            set_p(p)
            set_q(q)
            set_r(r)

    @property
    def accepts_rotational_gusts(self) -> bool:
        return self._gust_rate_inputs

    def apply(self, u: Controls) -> None:
        """Write control inputs (physical signs, see :class:`Controls`) to the model.

        Parameters
        ----------
        u : Controls
            Normalised control inputs in physical signs [-].
        """
        s, cmd = self.profile.signs, self._set_cmd
        if self._has_sections:
            cmd["aileron"](0.0)
            cmd["aileron-inner"](_clip(u.aileron_inner * s.aileron))
            cmd["aileron-outer"](_clip(u.aileron_outer * s.aileron))
        else:
            # One aileron pair: the sections' commands are averaged onto it.
            cmd["aileron"](_clip(0.5 * (u.aileron_inner + u.aileron_outer) * s.aileron))
        cmd["elevator"](_clip(u.elevator * s.elevator))
        cmd["rudder"](_clip(u.rudder * s.rudder))
        cmd["throttle"](min(max(u.throttle, 0.0), 1.0))
        cmd["flap"](min(max(u.flaps, 0.0), 1.0))
        cmd["left-brake"](min(max(u.brake_left, 0.0), 1.0))
        cmd["right-brake"](min(max(u.brake_right, 0.0), 1.0))
        cmd["steer"](_clip(u.steer * s.steer))
        if s.airbrakes:
            cmd["speedbrake"](min(max(u.speedbrake, 0.0), 1.0))

    def step(self, n: int = 1) -> None:
        """Advance the FDM by ``n`` steps of ``dt_s``.

        Parameters
        ----------
        n : int
            Number of FDM steps of ``dt_s`` [-].
        """
        run = self._fdm.run
        for _ in range(n):
            run()

    # -- outputs ----------------------------------------------------------------------------
    def contacts(self) -> tuple[bool, ...]:
        """Weight-on-wheels flags in :data:`CONTACT_NAMES` order."""
        return tuple([g is not None and g() > 0.5 for g in self._wow_reads])

    def inertial_values(self) -> list[float]:
        """What an IMU at the CG senses now: body rates p, q, r [rad/s] and specific force
        [m/s²], body FRD (the cheap per-FDM-step subset of :meth:`state`)."""
        mass, p, q, r, fx, fy, fz = self._inertial_reads
        k_force = FT / mass()  # lbf / slug = ft/s²
        return [p(), q(), r(), fx() * k_force, fy() * k_force, fz() * k_force]

    def height_agl_m(self) -> float:
        return self._read_h_agl_ft() * FT

    @property
    def time_s(self) -> float:
        return self._read_time_s()

    def state(self) -> State:
        """The truth state now (runway frame, SI)."""
        (
            t_s, lat, lon, alt_ft, h_agl_ft, vn, ve, vd, wn, we, wd, psi, theta, phi,
            p, q, r, mass_slug, fx, fy, fz, vtrue_fps, alpha, beta,
        ) = [g() for g in self._state_reads]  # fmt: skip
        rw = self.runway
        x, y, z = rw.runway_from_geodetic(lat, lon, alt_ft * FT)
        # Ground height under the aircraft follows the runway plane exactly for flat terrain;
        # use JSBSim's AGL so that its contact model and ours agree.
        h_agl = h_agl_ft * FT
        c, s = self._cos_sin
        velocity = np.array([(vn * c + ve * s) * FT, -vd * FT, (-vn * s + ve * c) * FT])
        wind = np.array([(wn * c + we * s) * FT, -wd * FT, (-wn * s + we * c) * FT])
        yaw = (psi - rw.heading_rad + math.pi) % (2 * math.pi) - math.pi
        k_force = FT / mass_slug  # lbf / slug = ft/s²
        return State(
            t_s=t_s,
            position_m=np.array([x, y, z]),
            velocity_m_s=velocity,
            ypr_rad=np.array([yaw, theta, phi]),
            body_rates_rad_s=np.array([p, q, r]),
            specific_force_m_s2=np.array([fx * k_force, fy * k_force, fz * k_force]),
            airspeed_m_s=vtrue_fps * FT,
            alpha_rad=alpha,
            beta_rad=beta,
            height_agl_m=h_agl,
            wind_m_s=wind,
            weight_on_wheels=self.contacts(),
        )


@contextlib.contextmanager
def _quiet_stdout():
    """Silence JSBSim's banner and output-file notices, which its C++ core writes straight to
    file descriptors 1 and 2 (Python's sys.stdout redirection cannot catch them)."""
    try:
        sys.stdout.flush()
        sys.stderr.flush()
        saved = (os.dup(1), os.dup(2))
    except (OSError, ValueError):
        yield
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        yield
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        os.close(saved[0])
        os.close(saved[1])
        os.close(devnull)


def _clip(v: float) -> float:
    return -1.0 if v < -1.0 else 1.0 if v > 1.0 else v
