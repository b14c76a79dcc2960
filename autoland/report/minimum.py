"""The meteorological minimum of a visibility sweep: pure functions, no plotting.

The meteorological minimum of a configuration is the worst visibility in which landing still
works. Measured from a campaign, "works" is a statement with a confidence: the minimum at a
target success rate p* (99 %) and confidence c (95 %) is the lowest swept visibility V such
that the Wilson lower bound of the success rate is at least p* at V *and at every swept
visibility above V* (a minimum is a visibility from which upward every cell passes; a lucky
cell below a failing one does not lower it).

With no failures the Wilson lower bound is n / (n + z²), so demonstrating p* needs
n ≥ z² p* / (1 − p*) landings in a row per cell: 381 for 99 % at 95 % (z = 1.96). A sweep with
fewer runs per cell can show no minimum at that confidence however well it lands; the study
then says so and gives the run count it would need. The point-estimate minimum (the lowest V
from which upward the *observed* rate is ≥ p*) is reported beside it and is not a confidence
statement.

Rows come from a campaign's stored columns: sweep inputs as ``input_<axis>``, ``success``,
``status`` and ``vision_first_fix_range_m`` (the slant range from the runway threshold, the
origin of the runway frame, at the first accepted vision fix; NaN when no fix came).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import stats

from autoland.report.stats import wilson_interval

__all__ = [
    "VISIBILITY_AXIS",
    "RANGE_KEY",
    "VisibilityPoint",
    "GroupMinimum",
    "MinimumStudy",
    "wilson_lower_zero_failures",
    "runs_needed",
    "monotone_minimum",
    "minimum_study",
    "claim_sentences",
    "group_label",
]

VISIBILITY_AXIS = "visibility_m"
RANGE_KEY = "vision_first_fix_range_m"


@dataclass(frozen=True)
class VisibilityPoint:
    """One group's runs at one swept visibility.

    Attributes
    ----------
    visibility_m : float
        meteorological visibility [m]
    n : int
        runs
    successes : int
        runs that landed
    sim_failures : int
        runs that failed to simulate (counted as not landed)
    rate : float
        observed success rate [0..1] (NaN for n = 0)
    lower, upper : float
        Wilson interval of the success rate at the study's confidence [0..1]
    range_n : int
        runs with a vision fix
    range_median_m, range_min_m, range_max_m : float
        slant range from the threshold at the first vision fix over those runs [m]
        (NaN when no run had a fix)
    """

    visibility_m: float
    n: int
    successes: int
    sim_failures: int
    rate: float
    lower: float
    upper: float
    range_n: int
    range_median_m: float
    range_min_m: float
    range_max_m: float


@dataclass(frozen=True)
class GroupMinimum:
    """The meteorological minimum of one group (one value of every sweep axis but visibility).

    Attributes
    ----------
    group : tuple of (axis, value)
        the group's values of the other sweep axes, in sweep order
    label : str
        readable name, e.g. ``"adaptive power, night"``
    points : tuple of VisibilityPoint
        by increasing visibility
    minimum_m : float or None
        lowest visibility from which upward the Wilson lower bound is ≥ the target [m];
        None when the highest swept visibility already fails
    point_minimum_m : float or None
        the same on the observed rate (not a confidence statement) [m]
    runs_per_cell : int
        fewest runs in any of the group's cells
    """

    group: tuple[tuple[str, Any], ...]
    label: str
    points: tuple[VisibilityPoint, ...]
    minimum_m: float | None
    point_minimum_m: float | None
    runs_per_cell: int

    @property
    def sim_failures(self) -> int:
        """Runs of the group that failed to simulate (counted as not landed)."""
        return sum(p.sim_failures for p in self.points)

    @property
    def lowest_swept_m(self) -> float:
        """Lowest swept visibility [m]: a minimum there is only an upper bound ("≤")."""
        return self.points[0].visibility_m if self.points else math.nan

    @property
    def highest_swept_m(self) -> float:
        return self.points[-1].visibility_m if self.points else math.nan


@dataclass(frozen=True)
class MinimumStudy:
    """The meteorological minimum of every group of a visibility sweep.

    Attributes
    ----------
    group_axes : tuple of str
        the sweep axes other than visibility, in sweep order
    groups : tuple of GroupMinimum
        in the sweep's order of the group axes' values
    target : float
        success rate to demonstrate [0..1]
    confidence : float
        confidence of the Wilson bound [0..1]
    runs_needed : int
        runs per cell that demonstrate ``target`` at ``confidence`` with zero failures
    claims : tuple of str
        the measured sentences (see :func:`claim_sentences`)
    """

    group_axes: tuple[str, ...]
    groups: tuple[GroupMinimum, ...]
    target: float
    confidence: float
    runs_needed: int
    claims: tuple[str, ...]

    @property
    def runs_per_cell(self) -> int:
        return min((g.runs_per_cell for g in self.groups), default=0)


def wilson_lower_zero_failures(n: int, confidence: float = 0.95) -> float:
    """Closed form of the Wilson lower bound at n successes out of n: n / (n + z²).

    Parameters
    ----------
    n : int
        runs, all successful
    confidence : float
        two-sided confidence of the interval [0..1]
    """
    if n <= 0:
        return 0.0
    z = float(stats.norm.ppf(0.5 + confidence / 2.0))
    return n / (n + z * z)


def runs_needed(target: float = 0.99, confidence: float = 0.95) -> int:
    """Fewest runs per cell whose Wilson lower bound reaches ``target`` with zero failures.

    Solves n / (n + z²) ≥ target: n = ⌈z² target / (1 − target)⌉ (381 for 99 % at 95 %),
    then checks against :func:`autoland.report.stats.wilson_interval` so that rounding in the
    closed form cannot disagree with the bound the report uses.

    Parameters
    ----------
    target : float
        success rate to demonstrate, 0 < target < 1
    confidence : float
        two-sided confidence of the Wilson interval [0..1]
    """
    if not 0.0 < target < 1.0:
        raise ValueError(f"target {target!r}: expected 0 < target < 1")
    z = float(stats.norm.ppf(0.5 + confidence / 2.0))
    n = max(1, math.ceil(z * z * target / (1.0 - target)))
    while wilson_interval(n, n, confidence)[0] < target:
        n += 1
    while n > 1 and wilson_interval(n - 1, n - 1, confidence)[0] >= target:
        n -= 1
    return n


def monotone_minimum(visibilities_m: Sequence[float], passes: Sequence[bool]) -> float | None:
    """Lowest visibility from which upward every swept visibility passes.

    Parameters
    ----------
    visibilities_m : sequence of float
        swept visibilities [m], any order
    passes : sequence of bool
        whether each visibility passes

    Returns
    -------
    float or None
        the minimum [m]; None when the highest visibility fails (or none is given)
    """
    order = np.argsort(np.asarray(visibilities_m, dtype=float), kind="stable")[::-1]
    best = None
    for i in order:
        if not passes[i]:
            break
        best = float(visibilities_m[i])
    return best


_POWER_WORDS = {"fixed": "fixed power", "auto": "adaptive power"}
_ILLUMINATION_WORDS = {"day": "by day", "night": "by night", "dusk": "at dusk"}


def _value_text(axis: str, value: Any) -> str:
    if axis == "beacon_power":
        if isinstance(value, str):
            return _POWER_WORDS.get(value, f"{value} power")
        return f"{float(value):g} W beacons"
    if axis == "illumination":
        return str(value)
    if isinstance(value, float):
        return f"{axis} {value:g}"
    return f"{axis} {value}"


def group_label(group: Sequence[tuple[str, Any]]) -> str:
    """Readable name of a group, e.g. ``"adaptive power, night"``.

    Parameters
    ----------
    group : sequence of (str, value)
        The group's (axis, value) pairs.

    Returns
    -------
    str
        ``"all runs"`` for an empty group.
    """
    return ", ".join(_value_text(a, v) for a, v in group) or "all runs"


def _as_float(v: Any) -> float:
    try:
        return float(v) if v is not None else math.nan
    except (TypeError, ValueError):
        return math.nan


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return not isinstance(a, bool) and not isinstance(b, bool) and float(a) == float(b)
    return a == b


def minimum_study(
    columns: Mapping[str, Sequence[Any]],
    sweep: Mapping[str, Sequence[Any]],
    target: float = 0.99,
    confidence: float = 0.95,
    outcome: str = "success",
    label_suffix: str = "",
) -> MinimumStudy | None:
    """Group a visibility sweep's rows and find each group's meteorological minimum.

    Parameters
    ----------
    columns : mapping of str to sequence
        the campaign's stored columns, one entry per run: ``input_<axis>`` for every sweep
        axis, ``success``, and optionally ``status`` and ``vision_first_fix_range_m`` [m]
    sweep : mapping of str to list
        the campaign's sweep axes and their values (``campaign.json``'s ``campaign.sweep``)
    target : float
        success rate to demonstrate [0..1]
    confidence : float
        two-sided confidence of the Wilson interval [0..1]
    outcome : str
        the column that counts as a success: ``success`` (landed, came to a stop) or
        ``within_performance`` (landed within every performance criterion)
    label_suffix : str
        appended to every group's label (to tell the two outcomes apart in one table)

    Returns
    -------
    MinimumStudy or None
        None when the campaign does not sweep ``visibility_m``
    """
    if VISIBILITY_AXIS not in sweep or f"input_{VISIBILITY_AXIS}" not in columns:
        return None
    n_rows = len(columns[f"input_{VISIBILITY_AXIS}"])
    vis = np.array([_as_float(v) for v in columns[f"input_{VISIBILITY_AXIS}"]], dtype=float)
    success = np.array([bool(v) for v in columns.get(outcome, [False] * n_rows)])
    status = list(columns.get("status", ["ok"] * n_rows))
    fix_range = np.array(
        [_as_float(v) for v in columns.get(RANGE_KEY, [None] * n_rows)], dtype=float
    )
    group_axes = tuple(a for a in sweep if a != VISIBILITY_AXIS)
    visibilities = sorted({float(v) for v in sweep[VISIBILITY_AXIS]})

    groups = []
    for combo in itertools.product(*(sweep[a] for a in group_axes)):
        key = tuple(zip(group_axes, combo, strict=True))
        member = np.ones(n_rows, dtype=bool)
        for axis, value in key:
            col = columns.get(f"input_{axis}", [None] * n_rows)
            member &= np.array([_same(c, value) for c in col], dtype=bool)
        points = []
        for v in visibilities:
            sel = member & (vis == v)
            n, k = int(sel.sum()), int(success[sel].sum())
            if n == 0:
                continue
            lo, hi = (float(b) for b in wilson_interval(k, n, confidence))
            r = fix_range[sel]
            r = r[np.isfinite(r)]
            points.append(
                VisibilityPoint(
                    visibility_m=v,
                    n=n,
                    successes=k,
                    sim_failures=sum(1 for i in np.flatnonzero(sel) if status[i] == "failed"),
                    rate=k / n,
                    lower=lo,
                    upper=hi,
                    range_n=len(r),
                    range_median_m=float(np.median(r)) if len(r) else math.nan,
                    range_min_m=float(r.min()) if len(r) else math.nan,
                    range_max_m=float(r.max()) if len(r) else math.nan,
                )
            )
        if not points:
            continue
        vv = [p.visibility_m for p in points]
        groups.append(
            GroupMinimum(
                group=key,
                label=group_label(key) + label_suffix,
                points=tuple(points),
                minimum_m=monotone_minimum(vv, [p.lower >= target for p in points]),
                point_minimum_m=monotone_minimum(vv, [p.rate >= target for p in points]),
                runs_per_cell=min(p.n for p in points),
            )
        )
    needed = runs_needed(target, confidence)
    study = MinimumStudy(group_axes, tuple(groups), target, confidence, needed, ())
    return MinimumStudy(
        group_axes, tuple(groups), target, confidence, needed, tuple(claim_sentences(study))
    )


def _m(v: float | None, lowest: float) -> str:
    """A minimum as text; at the lowest swept visibility it is only an upper bound."""
    if v is None:
        return "none"
    return f"≤ {v:.0f} m" if v <= lowest else f"{v:.0f} m"


def _per_cell(n: int) -> str:
    return f"{n} run{'' if n == 1 else 's'} per cell"


def _context(rest: Sequence[tuple[str, Any]]) -> str:
    words = []
    for axis, value in rest:
        if axis == "illumination" and value in _ILLUMINATION_WORDS:
            words.append(_ILLUMINATION_WORDS[value])
        else:
            words.append(f"with {_value_text(axis, value)}")
    return (" " + ", ".join(words)) if words else ""


def _compare(
    fixed: float | None, adaptive: float | None, lowest: float, highest: float, what: str
) -> str | None:
    """The fixed-vs-adaptive comparison of two minima, or None when neither exists."""
    if fixed is None and adaptive is None:
        return None
    if fixed is not None and adaptive is not None:
        if adaptive < fixed:
            return (
                f"adaptive power lowers the {what} from {_m(fixed, lowest)} to "
                f"{_m(adaptive, lowest)}"
            )
        if adaptive > fixed:
            return (
                f"adaptive power raises the {what} from {_m(fixed, lowest)} to "
                f"{_m(adaptive, lowest)}"
            )
        if fixed <= lowest:
            return (
                f"fixed and adaptive power both reach the lowest swept visibility "
                f"({lowest:.0f} m): the sweep does not go low enough to separate their "
                f"{what.replace('minimum', 'minima')}"
            )
        return f"adaptive power leaves the {what} at {_m(fixed, lowest)}"
    if fixed is None:
        return (
            f"adaptive power gives a {what} of {_m(adaptive, lowest)} where fixed power "
            f"has none up to {highest:.0f} m"
        )
    return (
        f"fixed power gives a {what} of {_m(fixed, lowest)} where adaptive power has "
        f"none up to {highest:.0f} m"
    )


def claim_sentences(study: MinimumStudy) -> list[str]:
    """The paper's claim ("adjusting beacon power to air transparency and ground illumination
    lowers the meteorological minimum") as measured sentences, one per combination of the
    other axes, computed from the study (never hard-coded).

    Compares ``beacon_power = "fixed"`` with ``"auto"`` when both are swept; otherwise lists
    each group's minimum.

    Parameters
    ----------
    study : MinimumStudy
        The visibility study of a campaign.

    Returns
    -------
    list of str
    """
    pct = f"{100 * study.target:g} %"
    conf = f"{100 * study.confidence:g} %"
    out = []
    powers = {dict(g.group).get("beacon_power") for g in study.groups}
    if "beacon_power" in study.group_axes and {"fixed", "auto"} <= powers:
        rest_axes = [a for a in study.group_axes if a != "beacon_power"]
        by_rest: dict[tuple, dict[str, GroupMinimum]] = {}
        for g in study.groups:
            d = dict(g.group)
            rest = tuple((a, d[a]) for a in rest_axes)
            by_rest.setdefault(rest, {})[str(d["beacon_power"])] = g
        for rest, pair in by_rest.items():
            if not {"fixed", "auto"} <= set(pair):
                continue
            f, a = pair["fixed"], pair["auto"]
            lowest = min(f.lowest_swept_m, a.lowest_swept_m)
            highest = max(f.highest_swept_m, a.highest_swept_m)
            n = min(f.runs_per_cell, a.runs_per_cell)
            where = _context(rest)
            main = _compare(
                f.minimum_m, a.minimum_m, lowest, highest, f"minimum ({pct} at {conf} confidence)"
            )
            point = _compare(
                f.point_minimum_m, a.point_minimum_m, lowest, highest, "point-estimate minimum"
            )
            if main is not None:
                text = f"{main[0].upper()}{main[1:]}{where} ({_per_cell(n)})."
            else:
                text = (
                    f"Not demonstrated{where} at {_per_cell(n)}: no swept visibility "
                    f"shows {pct} at {conf} confidence for either power setting "
                    f"({study.runs_needed} landings without a failure per cell would)."
                )
            if point is not None:
                text += f" Point estimates (not a confidence statement): {point}."
            else:
                text += (
                    f" Neither setting lands ≥ {pct} of its runs at the highest swept "
                    f"visibility ({highest:.0f} m), even as a point estimate."
                )
            crashed = f.sim_failures + a.sim_failures
            if crashed:
                text += (
                    f" {crashed} run{'s' if crashed > 1 else ''} failed to simulate and "
                    f"count{'' if crashed > 1 else 's'} as not landed."
                )
            out.append(text)
        return out
    for g in study.groups:
        lowest = g.lowest_swept_m
        if g.minimum_m is not None:
            out.append(
                f"{g.label}: minimum {_m(g.minimum_m, lowest)} ({pct} at {conf} "
                f"confidence, {_per_cell(g.runs_per_cell)})."
            )
        else:
            out.append(
                f"{g.label}: no minimum demonstrated at {_per_cell(g.runs_per_cell)} "
                f"({study.runs_needed} needed); point estimate "
                f"{_m(g.point_minimum_m, lowest)}."
            )
    return out
