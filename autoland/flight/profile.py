"""Airframe profiles: what the project knows about an airframe beyond its JSBSim model.

A profile is ``aircraft/profiles/<name>.toml``: which JSBSim model it flies (the project's own
in ``aircraft/`` or one bundled with JSBSim), control sign conventions, approach figures, the
camera mount, controller gains and the touchdown criteria scaled to the airframe. Gains live
here, not in code. Values are SI with the unit in the key (``_m``, ``_m_s``, ``_deg``, ...);
degrees are converted to radians on load.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from autoland.data import data_dir, resolve_preset
from autoland.frames import CameraMount
from autoland.glide_slope import GlideSlope


class ProfileError(ValueError):
    """A profile is malformed; the message names the file, the key and what was expected."""


# Gains the landing controller needs from every profile (names after the degree-to-radian
# conversion of the file's ``_deg`` keys); a profile missing one is refused on load.
# Needed only by airframes whose [controls] say airbrakes = true.
AIRBRAKE_GAINS = ("k_airbrake", "airbrake_min_speed_ratio", "k_flare_airbrake_per_rad")

REQUIRED_GAINS = (
    "bounce_height_m",
    "brake",
    "decrab_max_sideslip_rad",
    "derotate_rate_rad_s",
    "flare_pitch_min_rad",
    "flare_floor_fraction",
    "flare_roll_limit_rad",
    "gamma_rate_max_rad_s",
    "gate_max_dy_m",
    "gate_max_dz_m",
    "gate_max_lpl_m",
    "gate_max_sink_m_s",
    "go_around_gamma_rad",
    "gp_capture_m",
    "gp_correction_max_rad",
    "ground_pitch_rad",
    "k_decrab",
    "k_decrab_vz_rad_per_m_s",
    "k_decrab_z_rad_per_m",
    "k_diff_brake_psi",
    "k_gamma_per_s",
    "k_gamma_pitch",
    "k_gamma_pitch_flare",
    "k_gp_rad_per_m",
    "k_loc_per_m",
    "k_p",
    "k_pitch",
    "k_q",
    "k_r",
    "k_r_decrab",
    "k_roll",
    "k_rollout_psi",
    "k_rollout_r",
    "k_rollout_z_rad_per_m",
    "k_speed",
    "k_steer_psi",
    "k_steer_r",
    "k_throttle_gamma",
    "k_track_per_s",
    "ki_gamma_pitch_per_s",
    "ki_loc_per_m_s",
    "ki_pitch",
    "ki_roll",
    "ki_speed",
    "loc_capture_m",
    "loc_track_max_rad",
    "pitch_max_rad",
    "pitch_min_rad",
    "roll_limit_rad",
    "stop_speed_m_s",
    "throttle_rate_per_s",
)


def profile_names() -> list[str]:
    """Names of the shipped profiles (``aircraft/profiles/*.toml``), sorted."""
    return sorted(p.stem for p in (data_dir("aircraft") / "profiles").glob("*.toml"))


@dataclass(frozen=True)
class ApproachFigures:
    """Approach figures of an airframe (the profile's ``[approach]`` table).

    Parameters
    ----------
    speed_m_s : float
        Approach airspeed [m/s].
    glide_path_rad : float
        Glide-path angle below the horizon [rad] (positive).
    aim_point_x_m : float
        Intended touchdown point past the threshold [m].
    flap_setting : float
        Flap command on the approach, as a fraction of full travel [-].
    flare_height_m : float
        Wheel height at which the flare starts [m].
    touchdown_sink_m_s : float
        Sink rate the flare aims for at touchdown [m/s].
    decrab_height_m : float
        Wheel height at which the crab is taken out in a crosswind [m].
    gear_height_m : float
        Height of the CG above the ground when the main wheels touch [m].
    decision_height_m : float
        Height of the decision gate [m].
    stall_speed_m_s : float
        Stall speed in the landing configuration [m/s].
    max_alpha_rad : float
        Angle of attack above which the aircraft counts as stalled [rad].
    """

    speed_m_s: float
    glide_path_rad: float
    aim_point_x_m: float
    flap_setting: float
    flare_height_m: float
    touchdown_sink_m_s: float
    decrab_height_m: float
    gear_height_m: float
    decision_height_m: float
    stall_speed_m_s: float
    max_alpha_rad: float

    @property
    def glide_slope(self) -> GlideSlope:
        """The glide path: angle ``glide_path_rad``, down to height 0 at the aim point."""
        return GlideSlope(self.glide_path_rad, self.aim_point_x_m)


@dataclass(frozen=True)
class ControlSigns:
    """Multipliers mapping physical commands (pull, roll right, nose right) to the model's.

    Parameters
    ----------
    aileron, elevator, rudder, steer : float
        Sign (±1) of the model's aileron, elevator, rudder and nose-wheel steering commands
        for roll right, pull, nose right and steer right [-].
    aileron_sections : bool
        The model has inner and outer aileron sections, commanded separately.
    airbrakes : bool
        The model has airbrakes the controller may use.
    """

    aileron: float = 1.0
    elevator: float = -1.0
    rudder: float = -1.0
    steer: float = 1.0
    aileron_sections: bool = False
    airbrakes: bool = False


@dataclass(frozen=True)
class PerformanceCriteria:
    """Touchdown performance criteria: each to be met in 95 % of landings (the 2σ touchdown
    box of autoland certification, FAA AC 120-28D / CS-AWO; docs/references.md).

    Parameters
    ----------
    zone_short_m : float
        Touchdown no earlier than this before the aim point [m].
    zone_long_m : float
        Touchdown no later than this past the aim point [m].
    max_abs_z_m : float
        Lateral offset of the touchdown from the centreline [m].
    max_sink_rate_m_s : float
        Sink rate at main-gear contact [m/s].
    max_abs_bank_rad : float
        Bank at main-gear contact [rad].
    max_heading_error_rad : float
        Heading off the runway at main-gear contact (residual crab) [rad].
    crosswind_max_abs_z_m : float
        Lateral offset in a steady crosswind of at least ``crosswind_from_m_s`` [m].
    crosswind_max_heading_error_rad : float
        Residual crab in a steady crosswind of at least ``crosswind_from_m_s`` [rad].
    crosswind_max_abs_bank_rad : float
        Bank (the wing-low that holds the sideslip) in such a crosswind [rad].
    crosswind_from_m_s : float
        Steady crosswind component from which the crosswind figures apply [m/s].
    """

    zone_short_m: float
    zone_long_m: float
    max_abs_z_m: float
    max_sink_rate_m_s: float
    max_abs_bank_rad: float
    max_heading_error_rad: float
    crosswind_max_abs_z_m: float
    crosswind_max_heading_error_rad: float
    crosswind_max_abs_bank_rad: float
    crosswind_from_m_s: float


@dataclass(frozen=True)
class LimitCriteria:
    """Touchdown limit criteria: each at an average risk of at most 1e-6 per landing
    (AC 120-28D). Figures of the airframe; the runway's length and width complete them.

    Parameters
    ----------
    max_sink_rate_m_s : float
        Limit descent velocity of the landing gear [m/s].
    max_abs_bank_rad : float
        Bank at which a wing tip (or propeller, or tail) touches with the mains down [rad].
    max_pitch_rad : float
        Pitch at which the tail strikes with the mains down [rad].
    max_abs_drift_rad : float
        Drift at touchdown (heading against the ground track) beyond which the gear's side
        load is not covered [rad].
    main_gear_track_m : float
        Distance between the main wheels [m]; a wheel beyond the runway edge is a limit.
    stop_distance_m : float
        Ground roll from touchdown to a stop, with margin [m]: a touchdown later than the
        runway length less this does not stop on the runway.
    min_go_around_height_m : float
        A go-around begun with the wheels lower than this is a limit (ground contact while
        the aircraft rotates to climb) [m].
    """

    max_sink_rate_m_s: float
    max_abs_bank_rad: float
    max_pitch_rad: float
    max_abs_drift_rad: float
    main_gear_track_m: float
    stop_distance_m: float
    min_go_around_height_m: float


@dataclass(frozen=True)
class AirframeProfile:
    """Everything about an airframe that is not in its JSBSim model.

    Parameters
    ----------
    name : str
        Profile name (``autoland-uav``, ``c172x``).
    jsbsim_model : str
        The JSBSim model it flies.
    bundled : bool
        The model is one of JSBSim's own (else it is loaded from the project's ``aircraft/``).
    description : str
        One line for reports.
    approach : ApproachFigures
        Approach figures.
    signs : ControlSigns
        Control sign conventions of the model.
    performance : PerformanceCriteria
        Touchdown performance criteria.
    limit : LimitCriteria
        Touchdown limit criteria.
    mount : CameraMount
        The camera mount the aircraft carries.
    gains : dict of str to float
        Controller gains (``[gains]``; units in each key's name).
    source : Path, optional
        The file it was loaded from.
    takeoff : dict of str to float
        Take-off figures and gains (``[takeoff]``; units in each key's name, angles in
        radians); empty for a profile that flies approaches only.
    """

    name: str
    jsbsim_model: str
    bundled: bool
    description: str
    approach: ApproachFigures
    signs: ControlSigns
    performance: PerformanceCriteria
    limit: LimitCriteria
    mount: CameraMount
    gains: dict[str, float] = field(default_factory=dict)
    source: Path | None = None
    takeoff: dict[str, float] = field(default_factory=dict)

    def gain(self, key: str) -> float:
        """A controller gain.

        Parameters
        ----------
        key : str
            Its key in ``[gains]``.

        Returns
        -------
        float
            The gain (units as its key says).

        Raises
        ------
        ProfileError
            The profile has no such gain.
        """
        try:
            return self.gains[key]
        except KeyError:
            raise ProfileError(f"{self.source}: [gains] has no {key!r}") from None


def _get(table: dict[str, Any], key: str, path: Path, where: str, kind: type = float) -> Any:
    if key not in table:
        raise ProfileError(f"{path}: missing key {where}.{key}")
    value = table[key]
    if kind is float:
        if (
            isinstance(value, bool)
            or not isinstance(value, (int, float))
            or not math.isfinite(value)
        ):
            raise ProfileError(
                f"{path}: key {where}.{key}: expected a finite number, got {value!r}"
            )
        return float(value)
    if not isinstance(value, kind):
        raise ProfileError(f"{path}: key {where}.{key}: expected {kind.__name__}, got {value!r}")
    return value


def _check_keys(table: dict[str, Any], allowed: set[str], path: Path, where: str) -> None:
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise ProfileError(
            f"{path}: unknown key {where}.{unknown[0]}; accepted: {', '.join(sorted(allowed))}"
        )


_APPROACH_KEYS = {
    "speed_m_s",
    "glide_path_deg",
    "aim_point_x_m",
    "flap_setting",
    "flare_height_m",
    "touchdown_sink_m_s",
    "decrab_height_m",
    "gear_height_m",
    "decision_height_m",
    "stall_speed_m_s",
    "max_alpha_deg",
}
_PERFORMANCE_KEYS = {
    "zone_short_m",
    "zone_long_m",
    "max_abs_z_m",
    "max_sink_rate_m_s",
    "max_abs_bank_deg",
    "max_heading_error_deg",
    "crosswind_max_abs_z_m",
    "crosswind_max_heading_error_deg",
    "crosswind_max_abs_bank_deg",
    "crosswind_from_m_s",
}
_LIMIT_KEYS = {
    "max_sink_rate_m_s",
    "max_abs_bank_deg",
    "max_pitch_deg",
    "max_abs_drift_deg",
    "main_gear_track_m",
    "stop_distance_m",
    "min_go_around_height_m",
}


def _positive(table: dict[str, Any], key: str, path: Path, where: str) -> float:
    value = _get(table, key, path, where)
    if value <= 0.0:
        raise ProfileError(f"{path}: key {where}.{key}: expected a positive number, got {value!r}")
    return value


def _deg_to_rad_key(key: str) -> str:
    return key[: -len("_deg")] + "_rad" if key.endswith("_deg") else key


def _deg_to_rad_value(key: str, value: float) -> float:
    return math.radians(value) if key.endswith("_deg") else value


def load_profile(name_or_path: str | Path) -> AirframeProfile:
    """Load an airframe profile by name (``autoland-uav``, ``c172x``) or path.

    Parameters
    ----------
    name_or_path : str or Path
        A shipped profile's name, or a ``.toml`` file.

    Returns
    -------
    AirframeProfile
        With degrees converted to radians.

    Raises
    ------
    FileNotFoundError
        Unknown name: the message lists the profiles that exist.
    ProfileError
        Unreadable or malformed file.
    """
    if isinstance(name_or_path, str) and not name_or_path.endswith(".toml"):
        candidate = data_dir("aircraft") / "profiles" / f"{name_or_path}.toml"
        if not candidate.is_file():
            raise FileNotFoundError(
                f"unknown aircraft {name_or_path!r}; known: {', '.join(profile_names())}"
            )
        path = candidate
    else:
        path = resolve_preset("aircraft", name_or_path)
    try:
        raw = tomllib.loads(path.read_text())
    except (OSError, UnicodeDecodeError) as exc:
        raise ProfileError(f"{path}: cannot read: {exc}") from exc
    except tomllib.TOMLDecodeError as exc:
        raise ProfileError(f"{path}: not valid TOML: {exc}") from exc
    _check_keys(
        raw,
        {
            "name",
            "jsbsim_model",
            "bundled",
            "description",
            "approach",
            "controls",
            "performance",
            "limit",
            "camera_mount",
            "gains",
            "takeoff",
        },
        path,
        "",
    )
    ap = raw.get("approach", {})
    _check_keys(ap, _APPROACH_KEYS, path, "approach")
    approach = ApproachFigures(
        speed_m_s=_get(ap, "speed_m_s", path, "approach"),
        glide_path_rad=math.radians(_get(ap, "glide_path_deg", path, "approach")),
        aim_point_x_m=_get(ap, "aim_point_x_m", path, "approach"),
        flap_setting=_get(ap, "flap_setting", path, "approach"),
        flare_height_m=_get(ap, "flare_height_m", path, "approach"),
        touchdown_sink_m_s=_get(ap, "touchdown_sink_m_s", path, "approach"),
        decrab_height_m=_get(ap, "decrab_height_m", path, "approach"),
        gear_height_m=_get(ap, "gear_height_m", path, "approach"),
        decision_height_m=_get(ap, "decision_height_m", path, "approach"),
        stall_speed_m_s=_get(ap, "stall_speed_m_s", path, "approach"),
        max_alpha_rad=math.radians(_get(ap, "max_alpha_deg", path, "approach")),
    )
    if approach.speed_m_s <= approach.stall_speed_m_s:
        raise ProfileError(f"{path}: approach.speed_m_s must exceed approach.stall_speed_m_s")
    if not 0.5 <= math.degrees(approach.glide_path_rad) <= 8.0:
        raise ProfileError(f"{path}: approach.glide_path_deg: expected 0.5..8 degrees")
    ct = raw.get("controls", {})
    _check_keys(
        ct,
        {"aileron_sign", "elevator_sign", "rudder_sign", "steer_sign", "aileron_sections",
         "airbrakes"},
        path,
        "controls",
    )
    signs = ControlSigns(
        aileron=float(ct.get("aileron_sign", 1.0)),
        elevator=float(ct.get("elevator_sign", -1.0)),
        rudder=float(ct.get("rudder_sign", -1.0)),
        steer=float(ct.get("steer_sign", 1.0)),
        aileron_sections=bool(ct.get("aileron_sections", False)),
        airbrakes=bool(ct.get("airbrakes", False)),
    )
    pt = raw.get("performance", {})
    _check_keys(pt, _PERFORMANCE_KEYS, path, "performance")
    perf = {k: _positive(pt, k, path, "performance") for k in sorted(_PERFORMANCE_KEYS)}
    performance = PerformanceCriteria(
        **{_deg_to_rad_key(k): _deg_to_rad_value(k, v) for k, v in perf.items()}
    )
    lt = raw.get("limit", {})
    _check_keys(lt, _LIMIT_KEYS, path, "limit")
    lim = {k: _positive(lt, k, path, "limit") for k in sorted(_LIMIT_KEYS)}
    limit = LimitCriteria(**{_deg_to_rad_key(k): _deg_to_rad_value(k, v) for k, v in lim.items()})
    if performance.max_sink_rate_m_s >= limit.max_sink_rate_m_s:
        raise ProfileError(
            f"{path}: performance.max_sink_rate_m_s must be below limit.max_sink_rate_m_s"
        )
    cm = raw.get("camera_mount", {})
    _check_keys(cm, {"position_body_m", "yaw_deg", "pitch_deg", "roll_deg"}, path, "camera_mount")
    pos = cm.get("position_body_m", [0.0, 0.0, 0.0])
    if not (isinstance(pos, list) and len(pos) == 3):
        raise ProfileError(f"{path}: key camera_mount.position_body_m: expected [x, y, z] metres")
    mount = CameraMount(
        position_body_m=tuple(float(v) for v in pos),
        yaw_rad=math.radians(float(cm.get("yaw_deg", 0.0))),
        pitch_rad=math.radians(float(cm.get("pitch_deg", 0.0))),
        roll_rad=math.radians(float(cm.get("roll_deg", 0.0))),
    )
    gains = _float_table(raw.get("gains", {}), path, "gains")
    takeoff = _float_table(raw.get("takeoff", {}), path, "takeoff")
    missing = [k for k in REQUIRED_GAINS if k not in gains]
    if signs.airbrakes:
        missing += [k for k in AIRBRAKE_GAINS if k not in gains]
    if missing:
        raise ProfileError(
            f"{path}: [gains] lacks {', '.join(missing)} (angles are written with _deg)"
        )
    return AirframeProfile(
        name=str(raw.get("name", path.stem)),
        jsbsim_model=_get(raw, "jsbsim_model", path, "", str),
        bundled=bool(raw.get("bundled", False)),
        description=str(raw.get("description", "")),
        approach=approach,
        signs=signs,
        performance=performance,
        limit=limit,
        mount=mount,
        gains=gains,
        source=path,
        takeoff=takeoff,
    )


def _float_table(table: dict[str, Any], path: Path, where: str) -> dict[str, float]:
    """A table of numbers keyed with their units (``[gains]``, ``[takeoff]``); ``_deg`` keys
    become ``_rad`` in radians."""
    out = {}
    for key in table:
        value = _get(table, key, path, where)
        # Angles are written in degrees in the file and used in radians.
        for deg, rad in (
            ("_deg_per_m_s", "_rad_per_m_s"),
            ("_deg_per_m", "_rad_per_m"),
            ("_deg_s", "_rad_s"),
            ("_deg", "_rad"),
        ):
            if key.endswith(deg):
                key, value = key[: -len(deg)] + rad, math.radians(value)
                break
        out[key] = value
    return out
