"""Touchdown criteria in the two tiers of autoland certification (AC 120-28D, CS-AWO).

*Performance* criteria (the touchdown box) are to be met in 95 % of landings; *limit*
criteria each at an average risk of at most 1e-6 per landing. Every figure comes from the
airframe profile's ``[performance]`` and ``[limit]`` tables; the runway's length and width
complete the limits that depend on it. One list of :class:`Criterion` serves the per-run
verdict (``summary.json``, the result store) and the report's risk table, so both judge by the
same numbers.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from autoland.flight.profile import AirframeProfile


@dataclass(frozen=True)
class Criterion:
    """One touchdown criterion on one summary value.

    Parameters
    ----------
    name : str
        Short name, as stored in ``performance_failed`` / ``limit_exceeded``.
    label : str
        What it means, for reports.
    key : str
        Summary key of the value judged.
    threshold : float
        The criterion's figure, in the value's unit.
    upper : bool
        Exceeded when the value is above the threshold (else below).
    absolute : bool
        Judge the magnitude of the value.
    unit : str
        Unit of the value and threshold, for reports.
    """

    name: str
    label: str
    key: str
    threshold: float
    upper: bool = True
    absolute: bool = False
    unit: str = ""

    def value(self, summary: Mapping) -> float:
        """The judged value of one run [unit], NaN where the run has none (no touchdown).

        Parameters
        ----------
        summary : mapping
            a run summary
        """
        raw = summary.get(self.key)
        try:
            v = float(raw)
        except (TypeError, ValueError):
            return math.nan
        return abs(v) if self.absolute else v

    def exceeded(self, summary: Mapping) -> bool:
        """The run's value lies beyond the threshold (False where it has no value).

        Parameters
        ----------
        summary : mapping
            a run summary
        """
        v = self.value(summary)
        if math.isnan(v):
            return False
        return v > self.threshold if self.upper else v < self.threshold

    def text(self) -> str:
        """The criterion as a reader states it, e.g. ``|Z| > 0.50 m``."""
        sym = ">" if self.upper else "<"
        lhs = f"|{self.key}|" if self.absolute else self.key
        return f"{lhs} {sym} {self.threshold:g} {self.unit}".strip()


@dataclass(frozen=True)
class EventLimit:
    """A limit that is an event of the run (a strike, a stall), not a value's tail.

    Parameters
    ----------
    name : str
        Short name, as stored in ``limit_exceeded``.
    label : str
        What it means, for reports.
    reasons : tuple of str
        Failure reasons of the run (prefixes) that are this event.
    """

    name: str
    label: str
    reasons: tuple[str, ...]

    def occurred(self, summary: Mapping) -> bool:
        """The run ended in this event.

        Parameters
        ----------
        summary : mapping
            a run summary
        """
        reason = str(summary.get("reason") or "")
        return any(reason.startswith(r) for r in self.reasons)


def crosswind_component_m_s(summary: Mapping) -> float:
    """Steady crosswind component across the runway [m/s] (magnitude) from a run summary.

    Parameters
    ----------
    summary : mapping
        a run summary (``wind_speed_m_s``, ``wind_from_deg_true``, ``runway_heading_deg``)
    """
    speed = float(summary.get("wind_speed_m_s") or 0.0)
    wind_from = summary.get("wind_from_deg_true")
    heading = summary.get("runway_heading_deg")
    if speed == 0.0 or wind_from is None or heading is None:
        return 0.0
    return abs(speed * math.sin(math.radians(float(wind_from) - float(heading))))


def performance_criteria(profile: AirframeProfile, crosswind_m_s: float) -> list[Criterion]:
    """The airframe's performance criteria (95 % of landings).

    Parameters
    ----------
    profile : AirframeProfile
    crosswind_m_s : float
        Steady crosswind component [m/s]; from the profile's ``crosswind_from_m_s`` on, the
        lateral, crab and bank figures are the crosswind ones.
    """
    p = profile.performance
    windy = crosswind_m_s >= p.crosswind_from_m_s
    z_max = p.crosswind_max_abs_z_m if windy else p.max_abs_z_m
    psi_max = p.crosswind_max_heading_error_rad if windy else p.max_heading_error_rad
    bank_max = p.crosswind_max_abs_bank_rad if windy else p.max_abs_bank_rad
    return [
        Criterion("short", "touchdown short of the zone", "touchdown_x_from_aim_m",
                  -p.zone_short_m, upper=False, unit="m"),
        Criterion("long", "touchdown beyond the zone", "touchdown_x_from_aim_m",
                  p.zone_long_m, unit="m"),
        Criterion("lateral", "lateral offset from the centreline", "touchdown_z_m", z_max,
                  absolute=True, unit="m"),
        Criterion("sink", "sink rate", "touchdown_sink_rate_m_s", p.max_sink_rate_m_s,
                  unit="m/s"),
        Criterion("bank", "bank", "touchdown_bank_deg", math.degrees(bank_max),
                  absolute=True, unit="deg"),
        Criterion("crab", "heading off the runway (residual crab)", "touchdown_heading_error_deg",
                  math.degrees(psi_max), absolute=True, unit="deg"),
    ]


def limit_criteria(
    profile: AirframeProfile, runway_length_m: float, runway_width_m: float
) -> list[Criterion]:
    """The airframe's limit criteria on touchdown values (each at risk ≤ 1e-6).

    Parameters
    ----------
    profile : AirframeProfile
    runway_length_m, runway_width_m : float
        The runway landed on [m].
    """
    lim = profile.limit
    return [
        Criterion("undershoot", "touchdown before the threshold", "touchdown_x_m", 0.0,
                  upper=False, unit="m"),
        Criterion("overrun", "touchdown too late to stop on the runway", "touchdown_x_m",
                  runway_length_m - lim.stop_distance_m, unit="m"),
        Criterion("runway-edge", "a main wheel beyond the runway edge", "touchdown_z_m",
                  0.5 * runway_width_m - 0.5 * lim.main_gear_track_m, absolute=True, unit="m"),
        Criterion("gear-sink", "sink beyond the gear's limit descent velocity",
                  "touchdown_sink_rate_m_s", lim.max_sink_rate_m_s, unit="m/s"),
        Criterion("tip-bank", "bank at which a wing tip strikes", "touchdown_bank_deg",
                  math.degrees(lim.max_abs_bank_rad), absolute=True, unit="deg"),
        Criterion("tail-pitch", "pitch at which the tail strikes", "touchdown_pitch_deg",
                  math.degrees(lim.max_pitch_rad), unit="deg"),
        Criterion("drift", "drift beyond the gear's side-load case", "touchdown_drift_deg",
                  math.degrees(lim.max_abs_drift_rad), absolute=True, unit="deg"),
        Criterion("low-go-around", "go-around begun below the minimum height",
                  "go_around_wheel_height_m", lim.min_go_around_height_m, upper=False,
                  unit="m"),
    ]


EVENT_LIMITS = (
    EventLimit("stall", "stall", ("stall",)),
    EventLimit("tail-strike", "tail strike", ("tail strike",)),
    EventLimit("tip-strike", "wing-tip strike", ("wing-tip strike",)),
    EventLimit("nose-first", "nose gear touched first", ("nose gear touched first",)),
    EventLimit("excursion", "left the runway", ("left the runway", "touched down off the runway")),
    EventLimit("ground-contact", "hit the ground without gear contact",
               ("hit the ground without gear contact",)),
)


@dataclass(frozen=True)
class TouchdownVerdict:
    """How one run landed, judged by its airframe's criteria.

    Attributes
    ----------
    landed : bool
        Came to a full stop on the runway.
    within_performance : bool
        Landed, every performance criterion met and no limit exceeded.
    performance_failed : tuple of str
        Names of the performance criteria not met (empty when the run never touched down).
    limit_exceeded : tuple of str
        Names of the limits exceeded, values and events.
    """

    landed: bool
    within_performance: bool
    performance_failed: tuple[str, ...]
    limit_exceeded: tuple[str, ...]


def judge(summary: Mapping, profile: AirframeProfile) -> TouchdownVerdict:
    """The verdict on one run from its summary.

    Parameters
    ----------
    summary : mapping
        The run's summary (``success``, the touchdown values, ``runway_length_m``,
        ``runway_width_m``, the wind).
    profile : AirframeProfile
        The airframe flown.
    """
    landed = bool(summary.get("success"))
    touched = math.isfinite(float(summary.get("touchdown_x_m", math.nan) or math.nan))
    perf = performance_criteria(profile, crosswind_component_m_s(summary))
    failed = tuple(c.name for c in perf if c.exceeded(summary)) if touched else ()
    limits = limit_criteria(
        profile, float(summary["runway_length_m"]), float(summary["runway_width_m"])
    )
    exceeded = [c.name for c in limits if c.exceeded(summary)]
    exceeded += [e.name for e in EVENT_LIMITS if e.occurred(summary) and e.name not in exceeded]
    if str(summary.get("reason") or "").startswith("undershoot") and "undershoot" not in exceeded:
        exceeded.append("undershoot")
    within = landed and touched and not failed and not exceeded
    return TouchdownVerdict(landed, within, failed, tuple(exceeded))
