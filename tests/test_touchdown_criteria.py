"""Touchdown criteria in two tiers (performance at 95 %, limits at 1e-6) and the tail estimate
of a limit's risk, checked against distributions whose tail is known in closed form."""

import math

import numpy as np
import pytest
from scipy import stats

from autoland.flight import load_profile
from autoland.report.stats import clopper_pearson_upper, gpd_tail_probability, tail_probability
from autoland.sim.criteria import judge, limit_criteria, performance_criteria

UAV = load_profile("autoland-uav")


def _summary(**kw):
    """A landed run inside every criterion of the UAV (values well inside its box)."""
    s = {
        "success": True,
        "reason": "",
        "aim_point_x_m": UAV.approach.aim_point_x_m,
        "touchdown_x_m": UAV.approach.aim_point_x_m + 5.0,
        "touchdown_x_from_aim_m": 5.0,
        "touchdown_z_m": 0.1,
        "touchdown_sink_rate_m_s": 0.4,
        "touchdown_bank_deg": 0.5,
        "touchdown_pitch_deg": 3.0,
        "touchdown_heading_error_deg": 0.3,
        "touchdown_drift_deg": 0.2,
        "go_around_wheel_height_m": math.nan,
        "runway_length_m": 1200.0,
        "runway_width_m": 30.0,
        "runway_heading_deg": 90.0,
        "wind_speed_m_s": 0.0,
        "wind_from_deg_true": 180.0,
    }
    s.update(kw)
    if "touchdown_x_m" in kw:
        s["touchdown_x_from_aim_m"] = kw["touchdown_x_m"] - s["aim_point_x_m"]
    return s


def test_a_good_landing_is_within_performance():
    v = judge(_summary(), UAV)
    assert v.landed and v.within_performance
    assert v.performance_failed == () and v.limit_exceeded == ()


@pytest.mark.parametrize(
    ("change", "criterion"),
    [
        ({"touchdown_x_m": 60.0 + 45.0}, "long"),          # 45 m past the aim, zone is 30 m
        ({"touchdown_x_m": 60.0 - 35.0}, "short"),
        ({"touchdown_z_m": -0.8}, "lateral"),               # box is 0.5 m
        ({"touchdown_sink_rate_m_s": 1.4}, "sink"),          # 1.0 m/s
        ({"touchdown_bank_deg": -4.5}, "bank"),              # 3 deg
        ({"touchdown_heading_error_deg": 3.0}, "crab"),      # 2 deg in calm air
    ],
)
def test_a_landing_outside_the_box_names_the_criterion(change, criterion):
    v = judge(_summary(**change), UAV)
    assert v.landed
    assert not v.within_performance
    assert v.performance_failed == (criterion,)
    assert v.limit_exceeded == ()


def test_crosswind_figures_apply_from_the_profiles_crosswind():
    # 3 deg of crab fails in calm air and passes in a 6 m/s crosswind (5 deg there).
    calm = judge(_summary(touchdown_heading_error_deg=3.0), UAV)
    windy = judge(_summary(touchdown_heading_error_deg=3.0, wind_speed_m_s=6.0), UAV)
    assert "crab" in calm.performance_failed
    assert windy.within_performance
    # A wind along the runway is no crosswind.
    along = judge(_summary(touchdown_heading_error_deg=3.0, wind_speed_m_s=6.0,
                           wind_from_deg_true=90.0), UAV)
    assert "crab" in along.performance_failed


@pytest.mark.parametrize(
    ("change", "limit"),
    [
        ({"touchdown_sink_rate_m_s": 2.5}, "gear-sink"),     # CS 23.473(d): 2.13 m/s
        ({"touchdown_bank_deg": 30.0}, "tip-bank"),          # tip touches at 28.5 deg
        ({"touchdown_pitch_deg": 17.0}, "tail-pitch"),       # bumper touches at 16.2 deg
        ({"touchdown_x_m": 1050.0}, "overrun"),              # 1200 m less 200 m to stop
        ({"touchdown_z_m": 14.8}, "runway-edge"),            # 15 m less half the 0.76 m track
        ({"touchdown_drift_deg": -12.0}, "drift"),
    ],
)
def test_a_limit_exceedance_names_the_limit(change, limit):
    v = judge(_summary(**change), UAV)
    assert limit in v.limit_exceeded
    assert not v.within_performance


def test_events_and_low_go_arounds_are_limits():
    stall = judge(_summary(success=False, reason="stall", touchdown_x_m=math.nan), UAV)
    assert stall.limit_exceeded == ("stall",) and not stall.landed
    strike = judge(_summary(success=False, reason="wing-tip strike"), UAV)
    assert "tip-strike" in strike.limit_exceeded
    low = judge(_summary(success=False, reason="go-around: balloon", touchdown_x_m=math.nan,
                         go_around_wheel_height_m=0.6), UAV)
    high = judge(_summary(success=False, reason="go-around: dZ", touchdown_x_m=math.nan,
                          go_around_wheel_height_m=15.0), UAV)
    assert low.limit_exceeded == ("low-go-around",)
    assert high.limit_exceeded == () and not high.landed
    # A run that never touched down fails no performance criterion: it is simply not landed.
    assert high.performance_failed == ()


def test_limits_follow_the_runway():
    names = {c.name: c for c in limit_criteria(UAV, 800.0, 20.0)}
    assert names["overrun"].threshold == pytest.approx(800.0 - UAV.limit.stop_distance_m)
    assert names["runway-edge"].threshold == pytest.approx(10.0 - 0.38)
    # Every performance figure lies inside its limit (the box is inside the envelope).
    perf = {c.name: c for c in performance_criteria(UAV, 0.0)}
    lim = {c.name: c for c in limit_criteria(UAV, 1200.0, 30.0)}
    assert perf["sink"].threshold < lim["gear-sink"].threshold
    assert perf["bank"].threshold < lim["tip-bank"].threshold


def test_clopper_pearson_upper_bound_with_no_failure_is_the_rule_of_three():
    # Exact: 1 − 0.05^(1/n); the rule of three (3/n) approximates it to within 2 % at n = 381.
    assert clopper_pearson_upper(0, 381) == pytest.approx(1 - 0.05 ** (1 / 381), rel=1e-9)
    assert clopper_pearson_upper(0, 381) == pytest.approx(3 / 381, rel=0.02)


def test_tail_estimate_covers_an_exponential_tail():
    # Exponential(1): P(X > 12) = e^-12 = 6.1e-6, the order of a limit's 1e-6. The GPD's
    # shape there is 0, its fit unbiased; the 95 % bound must hold the exact value in at least
    # 17 of 20 seeded samples of 381 (binomial(20, 0.95): P(fewer than 17) = 1.6 %), and the
    # point estimates' median must lie within half a decade (their scatter at 76 excesses
    # extrapolated 10 scale lengths is about a decade either way).
    rng = np.random.default_rng(11)
    exact = math.exp(-12.0)
    covered, log_ratio = 0, []
    for i in range(20):
        est = gpd_tail_probability(rng.exponential(1.0, 381), 12.0, seed=i, n_boot=200)
        assert est.method == "GPD"
        covered += exact <= est.upper
        log_ratio.append(math.log10(est.probability / exact))
    assert covered >= 17
    assert abs(np.median(log_ratio)) < 0.5


def test_tail_estimate_follows_a_heavy_tail_where_a_gaussian_fit_does_not():
    # Student t, 3 degrees of freedom: P(X > 15) = 3.2e-4 in closed form. A Gaussian fitted
    # to 381 values puts it some 15 decades too low; the peaks-over-threshold fit must stay
    # within 1.5 decades in median (threshold bias at the sample's 80th percentile leaves it
    # about half a decade low).
    rng = np.random.default_rng(12)
    exact = stats.t.sf(15.0, 3)
    gpd, gauss = [], []
    for i in range(12):
        x = rng.standard_t(3, 381)
        gpd.append(math.log10(gpd_tail_probability(x, 15.0, seed=i, n_boot=50).probability / exact))
        gauss.append(math.log10(max(tail_probability(x, 15.0), 1e-300) / exact))
    assert abs(np.median(gpd)) < 1.5
    assert np.median(gauss) < -5.0


def test_tail_estimate_inside_the_sample_counts_directly():
    x = np.linspace(0.0, 1.0, 381)
    est = gpd_tail_probability(x, 0.5)
    assert est.method == "empirical"
    assert est.probability == pytest.approx(190 / 381)
    lower = gpd_tail_probability(-x, -0.5, upper=False)
    assert lower.probability == pytest.approx(est.probability)
