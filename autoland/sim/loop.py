"""The simulation loop: owns time, steps every module at its fixed rate, judges the landing.

FDM at 120 Hz (turbulence sampled and handed to JSBSim every FDM step), navigation and
controller every ``controller_divisor`` steps. A run that fails (no trim, divergence, NaN, an
exception in a module) is a :class:`RunResult` with a reason, never an exception out of
:func:`run`.
"""

from __future__ import annotations

import math
import time
import traceback
from collections import deque
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from autoland.control.controller import LandingController
from autoland.flight.model import FlightModel, TrimError
from autoland.flight.profile import AirframeProfile, load_profile
from autoland.flight.state import State
from autoland.nav.navigators import make_navigator
from autoland.rng import module_rngs, run_seed_sequence
from autoland.sim.criteria import judge
from autoland.sim.recorder import Recorder
from autoland.sim.scenario import Scenario


class Turbulence(Protocol):
    """What the loop needs of a turbulence model (see :mod:`autoland.turbulence`)."""

    def step(self, airspeed_m_s: float, dt_s: float) -> np.ndarray: ...


@dataclass
class RunResult:
    """Outcome of one run: the flat summary, the time series and the events."""

    summary: dict
    series: dict[str, np.ndarray] = field(default_factory=dict)
    detections: dict[str, list] = field(default_factory=dict)
    """Per camera frame (vision navigators): mode, beacons found, fix, accepted, fix error, and
    the ids and measured centres (u, v) [px] of the beacons the pose was solved from."""

    @property
    def success(self) -> bool:
        return bool(self.summary["success"])

    @property
    def reason(self) -> str:
        return str(self.summary["reason"])


def _flight_model(profile: AirframeProfile, scenario: Scenario) -> FlightModel:
    """A fresh FGFDMExec per run. Reusing one across runs (reset + run_ic) leaves state behind
    (engine, gear and integrator histories) that shifts results by ~1e-4 m, which would break
    "same seed, same run whatever the worker count"; a new one costs ~10 ms per run."""
    return FlightModel(profile, scenario.runway, dt_s=1.0 / scenario.fdm_rate_hz)


def build_turbulence(
    scenario: Scenario,
    profile: AirframeProfile,
    rng: np.random.Generator,
    height_m: float,
    span_m: float | None,
):
    """The run's turbulence model and whether its σ and L follow the height (MIL presets);
    None in calm air."""
    spec = scenario.turbulence
    if not spec.enabled:
        return None, False
    from autoland import turbulence as turb_lib

    if spec.preset is not None:
        preset = turb_lib.load_turbulence_preset(spec.preset)
        turb = preset.build(height_m=height_m, span_m=span_m, seed=rng)
        follows_height = preset.needs_height
    else:
        sigma, length = spec.sigma_m_s, spec.length_m
        turb = turb_lib.DrydenTurbulence(
            sigma_m_s=(sigma,) * 3,
            length_m=(length,) * 3,
            spec="MIL-F-8785C",
            span_m=span_m,
            seed=rng,
        )
        follows_height = False
    # The airspeed changes every step in the loop; re-using the discretisation while the step
    # length V·dt stays within 0.5 % of the one it was made for cuts the cost from ~13 to ~4 µs
    # per step, at the price of stretching the frozen gust field by up to 0.5 % along the path
    # (a 0.5 % shift of the spectrum in frequency, far inside the ±1 dB the library is held to).
    turb.step_length_rtol = 5e-3
    return turb, follows_height


# The start is trimmed in still air, and the gust field is drawn from its stationary law, so
# at t = 0 the aircraft would meet a step of up to 3 sigma that no real approach sees (a 5 m/s
# tailwind step stalled the UAV half a second in). The field fades in over this time instead.
TURBULENCE_ONSET_S = 5.0


def _onset(fraction: float) -> float:
    """Smooth 0 → 1 ramp (smoothstep) over ``fraction`` in [0, 1]."""
    return fraction * fraction * (3.0 - 2.0 * fraction)


def _gust_to_runway(gust: np.ndarray, air_track_rad: float) -> np.ndarray:
    """Turbulence axes (u along the air-relative track, v right, w down) to the runway frame."""
    c, s = math.cos(air_track_rad), math.sin(air_track_rad)
    u, v, w = gust[0], gust[1], gust[2]
    return np.array([u * c - v * s, -w, u * s + v * c])


class _Judge:
    """Watches contacts and attitude for touchdown and failure events."""

    def __init__(self, profile: AirframeProfile, scenario: Scenario):
        self.profile = profile
        self.runway = scenario.runway
        self.failure = ""
        self.touchdown: dict | None = None
        self.bounces = 0
        self._airborne_since: float | None = None
        self._bounce_airborne = False
        self._stalled_since: float | None = None

    @staticmethod
    def _touchdown_record(s: State) -> dict:
        x, _, z = s.position_m
        return {
            "t_s": s.t_s,
            "x_m": x,
            "z_m": z,
            "sink_rate_m_s": s.sink_rate_m_s,
            "airspeed_m_s": s.airspeed_m_s,
            "bank_rad": s.ypr_rad[2],
            "pitch_rad": s.ypr_rad[1],
            "heading_error_rad": s.ypr_rad[0],
            "sideslip_rad": s.beta_rad,
            # Heading against the ground track: what loads the gear sideways.
            "drift_rad": math.remainder(
                s.ypr_rad[0] - math.atan2(s.velocity_m_s[2], s.velocity_m_s[0]), 2 * math.pi
            ),
        }

    def check_air(self, s: State) -> None:
        """Stall: angle of attack above the profile's limit, or airspeed below 0.95 of the
        stall speed, held for 0.5 s while airborne. A gust spikes alpha for a fraction of a
        second without the wing stalling (the lift lags; dynamic stall), so an instant over
        the limit is not a stall."""
        if self.failure or self.touchdown is not None:
            return
        ap = self.profile.approach
        stalled = s.alpha_rad > ap.max_alpha_rad or s.airspeed_m_s < 0.95 * ap.stall_speed_m_s
        if stalled and s.height_agl_m > ap.gear_height_m + 0.3:
            if self._stalled_since is None:
                self._stalled_since = s.t_s
            elif s.t_s - self._stalled_since >= 0.5:
                self.failure = "stall"
        else:
            self._stalled_since = None

    def check(self, s: State) -> None:
        if self.failure:
            return
        wow = s.weight_on_wheels
        x, _, z = s.position_m
        if self.touchdown is None:
            if any(wow) and not self.runway.on_runway(x, z):
                # Whatever touched, it touched outside the paved surface.
                self.failure = "undershoot" if x < 0 else "touched down off the runway"
                self.touchdown = self._touchdown_record(s)
            elif wow[0] and not (wow[1] or wow[2]):
                self.failure = "nose gear touched first"
            elif wow[3]:
                self.failure = "tail strike"
            elif wow[4] or wow[5]:
                self.failure = "wing-tip strike"
            elif wow[1] or wow[2]:
                self.touchdown = self._touchdown_record(s)
            return
        if wow[3]:
            self.failure = "tail strike"
        elif wow[4] or wow[5]:
            self.failure = "wing-tip strike"
        elif not self.runway.on_runway(x, z):
            self.failure = "left the runway"
        airborne = not any(wow[:3])
        if airborne and self._airborne_since is None:
            self._airborne_since = s.t_s
        elif not airborne:
            if self._airborne_since is not None and s.t_s - self._airborne_since > 0.1:
                self.bounces += 1
            self._airborne_since = None


def run(
    scenario: Scenario, record: bool = True, progress=None, wall_limit_s: float | None = None
) -> RunResult:
    """Fly one scenario to a full stop, a go-around, a failure or the time limit.

    Parameters
    ----------
    scenario : Scenario
    record : bool
        Keep the time series (controller rate).
    progress : callable or None
        Called as ``progress(sim_time_s, stage)`` about once per simulated second.
    wall_limit_s : float or None
        Give up (a recorded failure) after this much wall time [s].
    """
    wall0 = time.perf_counter()
    profile = load_profile(scenario.aircraft)
    base = {
        "success": False,
        "reason": "",
        "aircraft": profile.name,
        "runway_heading_deg": scenario.runway.heading_deg,
        "aim_point_x_m": profile.approach.aim_point_x_m,
        "seed": scenario.seed,
        "navigator": scenario.navigator,
        "turbulence": scenario.turbulence.label(),
        "wind_speed_m_s": scenario.wind_speed_m_s,
        "wind_from_deg_true": scenario.wind_from_deg_true,
        "runway_length_m": scenario.runway.length_m,
        "runway_width_m": scenario.runway.width_m,
    }
    try:
        return _run(scenario, profile, base, record, progress, wall0, wall_limit_s)
    except TrimError as exc:
        return _failed(base, f"trim failed: {exc}", wall0)
    except Exception as exc:  # a crashed module is a recorded failure, not a crashed campaign
        tb = traceback.format_exception_only(type(exc), exc)[-1].strip()
        return _failed(base, f"exception: {tb}", wall0)


def _failed(base: dict, reason: str, wall0: float) -> RunResult:
    summary = dict(base)
    summary.update(_EMPTY_METRICS)
    summary.update(reason=reason, wall_time_s=time.perf_counter() - wall0)
    return RunResult(summary=summary)


def _add_verdict(summary: dict, profile: AirframeProfile) -> None:
    """The landing judged by the airframe's performance and limit criteria."""
    verdict = judge(summary, profile)
    summary.update(
        landed=verdict.landed,
        within_performance=verdict.within_performance,
        performance_failed=list(verdict.performance_failed),
        limit_exceeded=list(verdict.limit_exceeded),
    )


_EMPTY_METRICS = {
    "touchdown_x_m": math.nan,
    "touchdown_z_m": math.nan,
    "touchdown_sink_rate_m_s": math.nan,
    "touchdown_airspeed_m_s": math.nan,
    "touchdown_bank_deg": math.nan,
    "touchdown_pitch_deg": math.nan,
    "touchdown_heading_error_deg": math.nan,
    "touchdown_sideslip_deg": math.nan,
    "touchdown_drift_deg": math.nan,
    "touchdown_x_from_aim_m": math.nan,
    "go_around_wheel_height_m": math.nan,
    "landed": False,
    "within_performance": False,
    "performance_failed": [],
    "limit_exceeded": [],
    "gate_height_m": math.nan,
    "gate_dy_m": math.nan,
    "gate_dz_m": math.nan,
    "max_abs_dy_m": math.nan,
    "max_abs_dz_m": math.nan,
    "stop_x_m": math.nan,
    "go_around": False,
    "bounces": 0,
    "sim_time_s": 0.0,
    "wall_time_s": 0.0,
    "stages": [],
}


def _run(
    scenario: Scenario,
    profile: AirframeProfile,
    base: dict,
    record: bool,
    progress,
    wall0: float,
    wall_limit_s: float | None = None,
) -> RunResult:
    rngs = module_rngs(run_seed_sequence(scenario.seed, scenario.run_index))
    model = _flight_model(profile, scenario)
    wind = scenario.wind_runway_m_s()
    state = model.reset(scenario.start, wind)
    nav_options = dict(scenario.nav_options)
    if scenario.navigator not in ("truth", "noisy"):
        # The IMU reads the inertial truth of every FDM step (120 Hz). JSBSim advances the
        # attitude with each step's starting rate, so over one step the rate that integrates
        # to the attitude change is the start's: end weight (d − 1)/(2d) = 0 for d = 1 (for a
        # truth read every d steps it is (d − 1)/(2d), fitted 0.250 for d = 2 on a closed-loop
        # approach by the navigation tests' author).
        nav_options.setdefault("imu_gyro_end_weight", 0.0)
    nav = make_navigator(scenario.navigator, rngs["nav"], **nav_options)
    feed_inertial = nav.feed_inertial if nav.wants_inertial else None
    vision = None
    if scenario.navigator.startswith("vision"):
        from autoland.sim.vision import VisionPipeline

        vision = VisionPipeline(scenario.vision, profile.mount, rngs["sensor"], rngs["vision"])
    frames_log: list[tuple] = []
    in_flight: deque = deque()  # camera frames taken whose fixes have not reached nav yet
    gate_nav_error = math.nan
    # Navigation error (estimate − truth, runway axes) when the wheels first come down through
    # this height on the approach: the vision issue's accuracy gate.
    nav_check_height_m = 30.0
    nav_error_check = np.full(3, math.nan)
    controller = LandingController(profile, scenario.runway, model.trim_controls)
    controller.modes.start(state.t_s)
    turb, turb_follows_height = build_turbulence(
        scenario, profile, rngs["turbulence"], state.height_agl_m, profile.gains.get("span_m")
    )
    next_height_update = state.t_s + 1.0
    t_start_s = state.t_s
    judge = _Judge(profile, scenario)
    recorder = Recorder() if record else None
    dt = model.dt_s
    divisor = scenario.controller_divisor
    dt_ctrl = dt * divisor
    gust = np.zeros(3)
    gust_rates = None
    max_dy = max_dz = 0.0
    next_progress = 1.0
    air_track = 0.0
    airspeed = state.airspeed_m_s
    reason = ""
    touchdown_watch_m = profile.approach.gear_height_m + 3.0

    while True:
        nav_est = nav.update(state)
        # Camera frame after the IMU update, so that the prediction (ROI windows, the
        # solver's zero approximation) and the fix are at the same time; a second update then
        # gives the controller the estimate with the fix in it.
        if vision is not None:
            if vision.due(state.t_s):
                predicted = nav.predicted_body_pose(state.t_s, covariance=False)
                res = vision.process(state, None if predicted is None else predicted[:2])
                # The fix reaches the navigator `latency_s` after its time of validity.
                in_flight.append((state.t_s, res, state.position_m.copy()))
            fused = False
            while in_flight and in_flight[0][0] + vision.config.latency_s <= state.t_s + 1e-9:
                t_frame, res, truth_position_m = in_flight.popleft()
                accepted = False
                if res.has_fix:
                    accepted = nav.add_vision_fix(
                        t_frame, res.body_position_m, res.body_ypr_rad, res.covariance
                    )
                    fused = fused or accepted
                err = (
                    (res.body_position_m - truth_position_m) if res.has_fix else (math.nan,) * 3
                )
                frames_log.append(
                    (
                        t_frame,
                        res.mode == "tracking",
                        res.n_found,
                        res.has_fix,
                        accepted,
                        float(np.linalg.norm(truth_position_m)),
                        *err,
                        res.reason,
                        list(res.beacon_ids),
                        [] if res.uv_px is None else res.uv_px[:, 0].tolist(),
                        [] if res.uv_px is None else res.uv_px[:, 1].tolist(),
                    )
                )
            if fused:
                nav_est = nav.update(state)
        u = controller.update(nav_est, dt_ctrl)
        if controller.gate and math.isnan(gate_nav_error):
            gate_nav_error = float(np.linalg.norm(nav_est.position_m - state.position_m))
        if (
            math.isnan(nav_error_check[0])
            and controller.dev.wheel_height_m <= nav_check_height_m
            and controller.modes.stage in ("approach", "final")
        ):
            nav_error_check = np.asarray(nav_est.position_m - state.position_m, dtype=float)
        model.apply(u)
        dev = controller.dev
        stage = controller.modes.stage
        if judge.touchdown is None and dev.wheel_height_m < 100.0 and stage != "go-around":
            max_dy = max(max_dy, abs(dev.dy_m))
            max_dz = max(max_dz, abs(dev.dz_m))
        if recorder is not None:
            recorder.add(state, nav_est, controller, u, gust, gust_rates)
        for _ in range(divisor):
            if turb is not None:
                g = turb.step(max(airspeed, 1.0), dt)
                t_since_start = model.time_s - t_start_s
                if t_since_start < TURBULENCE_ONSET_S:
                    g = g * _onset(t_since_start / TURBULENCE_ONSET_S)
                gust = _gust_to_runway(g, air_track)
                gust_rates = g[3:6] if g.shape[0] >= 6 else None
                model.set_gust(gust, gust_rates)
            model.step()
            if feed_inertial is not None:
                feed_inertial(model.time_s, model.inertial_values())
            # Before touchdown, contacts are watched every FDM step near the ground (which
            # gear touched first is decided within 8 ms); the full state is read only when
            # something touches. After touchdown the controller rate is enough.
            if (
                judge.touchdown is None
                and model.height_agl_m() < touchdown_watch_m
                and any(model.contacts())
            ):
                judge.check(model.state())
                if judge.failure:
                    break
        state = model.state()
        if judge.touchdown is not None and not judge.failure:
            judge.check(state)
        judge.check_air(state)
        airspeed = state.airspeed_m_s
        if turb_follows_height and state.t_s >= next_height_update:
            # MIL low-altitude σ and L follow the height; ~0.4 ms a call, so once a second.
            turb.set_height(max(state.height_agl_m, 3.0))
            next_height_update += 1.0
        rel = state.velocity_m_s - state.wind_m_s
        air_track = math.atan2(rel[2], rel[0])
        if progress is not None and state.t_s >= next_progress:
            progress(state.t_s, stage)
            next_progress += 1.0
        if not np.all(np.isfinite(state.position_m)) or not math.isfinite(airspeed):
            reason = "numerical divergence (NaN state)"
            break
        if judge.failure:
            reason = judge.failure
            break
        mode = controller.modes.mode
        if mode.phase == "stopped":
            break
        if stage == "go-around":
            t_ga = controller.modes.entered("go-around")
            if state.t_s - t_ga > 20.0 or state.height_agl_m > 120.0:
                reason = "go-around: " + controller.go_around_reason
                break
        if state.height_agl_m < 0.5 * profile.approach.gear_height_m and judge.touchdown is None:
            reason = "hit the ground without gear contact"
            break
        if wall_limit_s is not None and time.perf_counter() - wall0 > wall_limit_s:
            reason = f"wall-time limit {wall_limit_s:.0f} s reached in {mode}"
            break
        if state.t_s > scenario.max_time_s:
            reason = f"time limit {scenario.max_time_s:.0f} s reached in {mode}"
            break

    summary = dict(base)
    summary.update(_EMPTY_METRICS)
    td = judge.touchdown
    if td is not None:
        summary.update(
            touchdown_x_m=td["x_m"],
            touchdown_z_m=td["z_m"],
            touchdown_sink_rate_m_s=td["sink_rate_m_s"],
            touchdown_airspeed_m_s=td["airspeed_m_s"],
            touchdown_bank_deg=math.degrees(td["bank_rad"]),
            touchdown_pitch_deg=math.degrees(td["pitch_rad"]),
            touchdown_heading_error_deg=math.degrees(td["heading_error_rad"]),
            touchdown_sideslip_deg=math.degrees(td["sideslip_rad"]),
            touchdown_drift_deg=math.degrees(td["drift_rad"]),
            touchdown_x_from_aim_m=td["x_m"] - profile.approach.aim_point_x_m,
        )
    summary["nav_error_at_gate_m"] = gate_nav_error
    summary["nav_error_30m_x_m"] = float(nav_error_check[0])
    summary["nav_error_30m_y_m"] = float(nav_error_check[1])
    summary["nav_error_30m_z_m"] = float(nav_error_check[2])
    summary["nav_events"] = [f"{t:.2f} s: {text}" for t, text in getattr(nav, "events", [])]
    if vision is not None:
        n_fix = sum(1 for f in frames_log if f[3])
        summary.update(
            vision_frames=len(frames_log),
            vision_fixes=n_fix,
            vision_first_fix_range_m=vision.first_fix_range_m,
        )
    if controller.gate:
        summary.update(
            gate_height_m=controller.gate["height_m"],
            gate_dy_m=controller.gate["dy_m"],
            gate_dz_m=controller.gate["dz_m"],
        )
    summary.update(
        max_abs_dy_m=max_dy,
        max_abs_dz_m=max_dz,
        stop_x_m=float(state.position_m[0])
        if controller.modes.mode.phase == "stopped"
        else math.nan,
        go_around=controller.modes.stage == "go-around",
        go_around_wheel_height_m=controller.go_around_wheel_height_m,
        bounces=judge.bounces,
        sim_time_s=state.t_s,
        stages=[
            {
                "t_s": tr.t_s,
                "stage": tr.mode.stage,
                "section": tr.mode.section,
                "phase": tr.mode.phase,
                "guard": tr.guard,
            }
            for tr in controller.modes.log
        ],
    )
    if not reason and controller.modes.mode.phase != "stopped":
        reason = "did not stop"
    summary["success"] = reason == ""
    summary["reason"] = reason
    _add_verdict(summary, profile)
    summary["wall_time_s"] = time.perf_counter() - wall0
    detections = {}
    if frames_log:
        cols = (
            "t_s",
            "tracking",
            "n_found",
            "has_fix",
            "accepted",
            "range_m",
            "fix_err_x_m",
            "fix_err_y_m",
            "fix_err_z_m",
            "reason",
            "beacon_ids",
            "u_px",
            "v_px",
        )
        detections = {c: [row[i] for row in frames_log] for i, c in enumerate(cols)}
    return RunResult(
        summary=summary,
        series=recorder.arrays() if recorder is not None else {},
        detections=detections,
    )
