"""A campaign's landings against its airframe's criteria: the performance table (each
criterion met in 95 % of landings?) and the risk table (each limit's probability per landing,
extrapolated into the tail two ways, with the confidence statement the runs support).

Both read the criteria from :mod:`autoland.sim.criteria`, the module that judged each run.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from autoland.flight.profile import AirframeProfile, load_profile
from autoland.report.stats import (
    clopper_pearson_upper,
    gpd_tail_probability,
    tail_probability,
    wilson_interval,
)
from autoland.sim.criteria import (
    EVENT_LIMITS,
    TouchdownVerdict,
    crosswind_component_m_s,
    judge,
    limit_criteria,
    performance_criteria,
)

PERFORMANCE_RATE = 0.95
"""Fraction of landings each performance criterion must hold in (AC 120-28D)."""
LIMIT_RISK = 1e-6
"""Average risk per landing each limit may have (AC 120-28D)."""


@dataclass(frozen=True)
class JudgedRuns:
    """The runs of one campaign with their verdicts and the profile that judged them.

    Attributes
    ----------
    rows : sequence of mapping
        One run summary each.
    verdicts : sequence of TouchdownVerdict
        The verdict on each row.
    profile : AirframeProfile
        The airframe of the runs.
    """

    rows: Sequence[Mapping]
    verdicts: Sequence[TouchdownVerdict]
    profile: AirframeProfile

    @property
    def n(self) -> int:
        return len(self.rows)

    def count(self, attr: str) -> int:
        """Runs whose verdict has ``attr`` true (``landed``, ``within_performance``).

        Parameters
        ----------
        attr : str
            A boolean attribute of the verdicts.

        Returns
        -------
        int
        """
        return sum(bool(getattr(v, attr)) for v in self.verdicts)

    def with_limit_exceeded(self) -> int:
        return sum(bool(v.limit_exceeded) for v in self.verdicts)


def _runway(row: Mapping) -> tuple[float, float]:
    length = row.get("runway_length_m")
    width = row.get("runway_width_m")
    # Stores written before the runway was recorded flew the default 1200 m x 30 m runway.
    return (float(length) if length is not None else 1200.0,
            float(width) if width is not None else 30.0)


def judge_runs(rows: Sequence[Mapping], aircraft: str) -> JudgedRuns | None:
    """Judge every row by the criteria of ``aircraft`` (None if its profile is unknown).

    Parameters
    ----------
    rows : sequence of mapping
        Run summaries as stored.
    aircraft : str
        Profile name of the runs.
    """
    try:
        profile = load_profile(aircraft)
    except (FileNotFoundError, ValueError):
        return None
    filled = []
    for row in rows:
        r = dict(row)
        length, width = _runway(r)
        r["runway_length_m"], r["runway_width_m"] = length, width
        if r.get("touchdown_x_from_aim_m") is None and r.get("touchdown_x_m") is not None:
            r["touchdown_x_from_aim_m"] = float(r["touchdown_x_m"]) - float(
                r.get("aim_point_x_m") or profile.approach.aim_point_x_m
            )
        filled.append(r)
    return JudgedRuns(filled, [judge(r, profile) for r in filled], profile)


def performance_rows(runs: JudgedRuns) -> list[tuple[str, ...]]:
    """(criterion, figure, met / touchdowns, rate with Wilson 95 % interval, verdict).

    Parameters
    ----------
    runs : JudgedRuns
        The campaign's runs with their verdicts.

    Returns
    -------
    list of tuple of str
        One row per performance criterion, as text for the report's table; empty when no
        run touched down.
    """
    out = []
    touched = [r for r in runs.rows if _finite(r.get("touchdown_x_m"))]
    if not touched:
        return out
    names = [c.name for c in performance_criteria(runs.profile, 0.0)]
    for name in names:
        met, label, figures = 0, "", set()
        for r in touched:
            crit = next(
                c for c in performance_criteria(runs.profile, crosswind_component_m_s(r))
                if c.name == name
            )
            label = crit.label
            figures.add(f"{crit.threshold:g} {crit.unit}")
            met += not crit.exceeded(r)
        n = len(touched)
        lo, hi = wilson_interval(met, n)
        verdict = (
            "met at 95 % confidence" if lo >= PERFORMANCE_RATE
            else "met (point estimate)" if met / n >= PERFORMANCE_RATE
            else "not met"
        )
        out.append((label, " / ".join(sorted(figures)), f"{met} / {n}",
                    f"{100 * met / n:.1f} % ({100 * lo:.1f}–{100 * hi:.1f} %)", verdict))
    return out


def _finite(v) -> bool:
    try:
        return math.isfinite(float(v))
    except (TypeError, ValueError):
        return False


def _prob(p: float) -> str:
    if math.isnan(p):
        return "–"
    if p < 1e-12:
        return "< 1e-12"
    return f"{p:.1e}"


def limit_rows(runs: JudgedRuns, seed: int = 0) -> list[tuple[str, ...]]:
    """One row per limit: (limit, figure, exceedances / runs judged, Gaussian-tail
    probability, peaks-over-threshold (GPD) probability and its 95 % upper bound, what the
    runs show at 1e-6).

    Value limits are extrapolated on each run's margin to its own limit (runways may differ
    between runs); event limits (a stall, a strike) have only their count, whose exact 95 %
    bound is about 3/n with none observed.

    Parameters
    ----------
    runs : JudgedRuns
        The campaign's runs with their verdicts.
    seed : int
        Seed of the bootstrap of the peaks-over-threshold bound (limit j uses ``seed + j``).

    Returns
    -------
    list of tuple of str
        One row per limit, as text for the report's table.
    """
    out = []
    crit_rows = [limit_criteria(runs.profile, *_runway(r)) for r in runs.rows]
    if not crit_rows:
        return out
    for j, ref in enumerate(crit_rows[0]):
        margins, exceed = [], 0
        for r, crits in zip(runs.rows, crit_rows, strict=True):
            c = crits[j]
            v = c.value(r)
            if math.isnan(v):
                continue
            margins.append(v - c.threshold if c.upper else c.threshold - v)
            exceed += c.exceeded(r)
        m = np.asarray(margins, dtype=float)
        n = len(m)
        if n == 0:
            out.append((ref.label, ref.text(), "0 / 0", "–", "–", "–", "no values"))
            continue
        gauss = tail_probability(m, 0.0, upper=True)
        gpd = gpd_tail_probability(m, 0.0, upper=True, seed=seed + j)
        out.append((
            ref.label,
            ref.text(),
            f"{exceed} / {n}",
            _prob(gauss),
            f"{_prob(gpd.probability)} ({gpd.method or 'too few values'})",
            _prob(gpd.upper),
            _limit_verdict(gauss, gpd.probability, gpd.upper, exceed),
        ))
    for event in EVENT_LIMITS:
        k = sum(event.occurred(r) for r in runs.rows)
        n = runs.n
        bound = clopper_pearson_upper(k, n)
        out.append((event.label, "event", f"{k} / {n}", "–", "–", _prob(bound),
                    f"count only: ≤ {bound:.1e} at 95 % (1e-6 needs an analysis, "
                    f"or {math.ceil(3 / LIMIT_RISK):.0e} runs without one)"
                    if k == 0 else "exceeded in the runs"))
    return out


def _limit_verdict(gauss: float, gpd: float, gpd_upper: float, exceed: int) -> str:
    if exceed:
        return "exceeded in the runs"
    if math.isnan(gpd_upper):
        return "Gaussian only: " + ("≤ 1e-6" if gauss <= LIMIT_RISK else "> 1e-6")
    both = gauss <= LIMIT_RISK and gpd_upper <= LIMIT_RISK
    text = "≤ 1e-6 at 95 % (GPD bound)" if gpd_upper <= LIMIT_RISK else "> 1e-6 by the GPD bound"
    if not math.isnan(gauss) and gpd > 0 and gauss > 0 and abs(math.log10(gauss / gpd)) > 1.0:
        text += "; the two estimates differ by more than a decade"
    elif both:
        text += "; the Gaussian fit agrees"
    return text
