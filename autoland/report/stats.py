"""Statistics for accuracy reports: confidence intervals, probability ellipses, tail fits."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats


def wilson_interval(successes: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (good at small n and near 0 or 1).

    Parameters
    ----------
    successes : int
        Successes observed.
    n : int
        Trials.
    confidence : float
        Two-sided confidence of the interval [-].

    Returns
    -------
    (float, float)
        Lower and upper bounds of the proportion [-]; (0, 1) when n is 0.
    """
    if n == 0:
        return (0.0, 1.0)
    z = stats.norm.ppf(0.5 + confidence / 2.0)
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (max(0.0, centre - half), min(1.0, centre + half))


def ellipse(points: np.ndarray, probability: float, n_vertices: int = 100) -> np.ndarray:
    """Vertices of the 2-D Gaussian ellipse holding ``probability`` of the points' fitted
    distribution. The scale is the chi-square quantile with 2 degrees of freedom: a "2σ"
    ellipse holds only 86.5 %, so ellipses are labelled by their probability.

    Parameters
    ----------
    points : ndarray (n, 2)
        The points (any unit; the ellipse is in the same).
    probability : float
        Probability the ellipse holds under the fitted Gaussian [-].
    n_vertices : int
        Vertices of the closed outline.

    Returns
    -------
    ndarray (n_vertices, 2)
        The outline.
    """
    pts = np.asarray(points, dtype=float)
    mean = pts.mean(axis=0)
    cov = np.cov(pts.T)
    scale = math.sqrt(stats.chi2.ppf(probability, df=2))
    vals, vecs = np.linalg.eigh(cov)
    t = np.linspace(0, 2 * math.pi, n_vertices)
    circle = np.stack([np.cos(t), np.sin(t)])
    return (mean[:, None] + vecs @ (np.sqrt(np.maximum(vals, 0))[:, None] * circle) * scale).T


def tail_probability(values: np.ndarray, limit: float, upper: bool = True) -> float:
    """Probability of exceeding ``limit`` from a normal fitted to the values (the Gaussian
    tail extrapolation autoland certification demonstrations use with a few hundred runs).

    Parameters
    ----------
    values : ndarray
        The sample (non-finite values are left out).
    limit : float
        The limit, in the values' unit.
    upper : bool
        Exceeding means above the limit (else below it).

    Returns
    -------
    float
        The probability [-]; NaN with fewer than 3 finite values.
    """
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if len(v) < 3:
        return math.nan
    mu, sd = v.mean(), v.std(ddof=1)
    if sd == 0:
        return 0.0 if (mu <= limit if upper else mu >= limit) else 1.0
    return float(stats.norm.sf((limit - mu) / sd) if upper else stats.norm.cdf((limit - mu) / sd))


def clopper_pearson_upper(failures: int, n: int, confidence: float = 0.95) -> float:
    """One-sided upper confidence bound of a failure probability from ``failures`` in ``n``
    runs (exact binomial; with no failure it is 1 − (1 − confidence)^(1/n), about 3/n).

    Parameters
    ----------
    failures : int
        Failures observed.
    n : int
        Runs.
    confidence : float
        One-sided confidence of the bound [-].

    Returns
    -------
    float
        The bound [-]; 1 with no runs or only failures.
    """
    if n == 0:
        return 1.0
    if failures >= n:
        return 1.0
    return float(stats.beta.ppf(confidence, failures + 1, n - failures))


@dataclass(frozen=True)
class TailEstimate:
    """A limit's probability of exceedance per landing, extrapolated into the tail.

    Attributes
    ----------
    probability : float
        Point estimate per landing.
    upper : float
        One-sided upper confidence bound at ``confidence``.
    confidence : float
        Of the bound.
    method : str
        How it was obtained (``"GPD"``: peaks over threshold; ``"empirical"``: the limit
        lies inside the sample's body, counted directly; ``""``: too few values).
    n_tail : int
        Values above the fit threshold.
    """

    probability: float
    upper: float
    confidence: float
    method: str
    n_tail: int


def _gpd_pwm(excess: np.ndarray) -> tuple[float, float]:
    """Shape ξ and scale σ of a generalised Pareto distribution fitted to threshold
    excesses by probability-weighted moments (Hosking & Wallis 1987; docs/references.md):
    closed form, robust at a few dozen excesses, valid for ξ < 0.5."""
    y = np.sort(excess)
    k = len(y)
    b0 = y.mean()
    b1 = float(np.sum(y * np.arange(k)) / (k * (k - 1)))  # E[Y F(Y)], unbiased
    denom = 2.0 * b1 - b0  # a0 − 2 a1 with a1 = E[Y (1 − F(Y))] = b0 − b1
    if denom <= 0.0:
        return 0.499, b0 * 0.5
    xi = 2.0 - b0 / denom
    sigma = 2.0 * b0 * (b0 - b1) / denom
    if xi < 0.0:
        # A bounded tail (ξ < 0) would put the risk beyond its end point at exactly zero; a
        # certification estimate does not extrapolate lighter than exponential, so the
        # exponential tail with the sample's mean excess stands in (conservative).
        return 0.0, b0
    return min(xi, 0.499), sigma


def _gpd_sf(y: float, xi: float, sigma: float) -> float:
    """Survival function of the generalised Pareto distribution at excess ``y`` ≥ 0."""
    if abs(xi) < 1e-9:
        return math.exp(-y / sigma)
    base = 1.0 + xi * y / sigma
    if base <= 0.0:
        return 0.0  # beyond the upper end point of a bounded (ξ < 0) tail
    return base ** (-1.0 / xi)


def _gpd_exceedance(v: np.ndarray, limit: float, tail_fraction: float) -> tuple[float, int]:
    n = len(v)
    u = float(np.quantile(v, 1.0 - tail_fraction))
    excess = v[v > u] - u
    k = len(excess)
    if k < 10 or np.ptp(excess) == 0.0:
        return math.nan, k
    xi, sigma = _gpd_pwm(excess)
    if sigma <= 0.0:
        return math.nan, k
    return (k / n) * _gpd_sf(limit - u, xi, sigma), k


def gpd_tail_probability(
    values: np.ndarray,
    limit: float,
    upper: bool = True,
    tail_fraction: float = 0.2,
    confidence: float = 0.95,
    n_boot: int = 400,
    seed: int = 0,
) -> TailEstimate:
    """Probability of exceeding ``limit`` by peaks over threshold: a generalised Pareto
    distribution fitted to the values beyond their ``1 − tail_fraction`` quantile, with a
    bootstrap upper bound. Unlike a Gaussian fit it follows the tail the data have (heavy,
    exponential or bounded), which is what a 1e-6 extrapolation depends on.

    Parameters
    ----------
    values : ndarray
        One value per landing [the limit's unit]; non-finite values are ignored.
    limit : float
        The limit [same unit].
    upper : bool
        Exceedance is a value above the limit (else below).
    tail_fraction : float
        Fraction of the values used for the fit (the threshold's exceedance rate).
    confidence : float
        Of the upper bound.
    n_boot : int
        Bootstrap resamples for the bound.
    seed : int
        Of the bootstrap's generator (the report is reproducible).
    """
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if not upper:
        v, limit = -v, -limit
    n = len(v)
    if n < 20:
        return TailEstimate(math.nan, math.nan, confidence, "", 0)
    u = float(np.quantile(v, 1.0 - tail_fraction))
    if limit <= u:
        # Inside the sample's body: no extrapolation is needed.
        k = int(np.sum(v > limit))
        return TailEstimate(k / n, clopper_pearson_upper(k, n, confidence), confidence,
                            "empirical", int(np.sum(v > u)))
    p, k = _gpd_exceedance(v, limit, tail_fraction)
    if math.isnan(p):
        return TailEstimate(math.nan, math.nan, confidence, "", k)
    rng = np.random.default_rng(seed)
    boots = np.array(
        [_gpd_exceedance(v[rng.integers(0, n, n)], limit, tail_fraction)[0] for _ in range(n_boot)]
    )
    boots = boots[np.isfinite(boots)]
    bound = float(np.quantile(boots, confidence)) if len(boots) else math.nan
    return TailEstimate(p, max(bound, p), confidence, "GPD", k)
