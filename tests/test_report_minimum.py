"""The meteorological minimum of a visibility sweep: the Wilson bound and the run count it takes,
the monotone minimum on synthetic tables with known counts, and the report section of a small
real swept campaign."""

import math
import re
import shutil
import subprocess

import pytest
from scipy import stats

from autoland.campaign.config import load_campaign
from autoland.campaign.runner import run_campaign
from autoland.report import write_report
from autoland.report.minimum import (
    minimum_study,
    monotone_minimum,
    runs_needed,
    wilson_lower_zero_failures,
)
from autoland.report.stats import wilson_interval

Z95 = stats.norm.ppf(0.975)


def _table(cells, runs_with_fix=True):
    """Campaign columns from {(visibility, power, illumination): (n, successes)}."""
    cols = {k: [] for k in ("input_visibility_m", "input_beacon_power", "input_illumination",
                            "success", "status", "vision_first_fix_range_m")}
    for (vis, power, light), (n, k) in cells.items():
        for i in range(n):
            cols["input_visibility_m"].append(float(vis))
            cols["input_beacon_power"].append(power)
            cols["input_illumination"].append(light)
            cols["success"].append(i < k)
            cols["status"].append("ok")
            cols["vision_first_fix_range_m"].append(
                0.8 * vis + i if runs_with_fix else math.nan)
    return cols


def _sweep(vis, powers=("fixed", "auto"), lights=("day",)):
    return {"visibility_m": list(vis), "beacon_power": list(powers),
            "illumination": list(lights)}


def _group(study, power, light="day"):
    return next(g for g in study.groups
                if dict(g.group) == {"beacon_power": power, "illumination": light})


# -- the bound ------------------------------------------------------------------------------
def test_wilson_lower_bound_inverts_the_score_test():
    # The Wilson interval is the set of p whose score test accepts p̂: its ends solve
    # (p̂ − p)² = z² p (1 − p) / n. Checked on both ends, away from and at p̂ = 1.
    for k, n in ((3, 10), (50, 100), (399, 400), (381, 381), (2, 2)):
        p_hat = k / n
        for p in wilson_interval(k, n):
            if p in (0.0, 1.0) and abs(p - p_hat) < 1e-12:
                continue  # the clipped end at p̂ = 0 or 1
            assert (p_hat - p) ** 2 == pytest.approx(Z95**2 * p * (1 - p) / n, rel=1e-9)


def test_zero_failure_bound_closed_form():
    # k = n: centre − half of the Wilson formula reduces to n / (n + z²).
    for n in (1, 2, 10, 100, 380, 381, 1000):
        assert wilson_interval(n, n)[0] == pytest.approx(n / (n + Z95**2), rel=1e-12)
        assert wilson_lower_zero_failures(n) == pytest.approx(n / (n + Z95**2), rel=1e-12)


@pytest.mark.parametrize("target,confidence", [(0.99, 0.95), (0.95, 0.95), (0.999, 0.95),
                                               (0.99, 0.90)])
def test_runs_needed_is_the_smallest_n_that_demonstrates_the_target(target, confidence):
    n = runs_needed(target, confidence)
    assert wilson_interval(n, n, confidence)[0] >= target
    assert wilson_interval(n - 1, n - 1, confidence)[0] < target


def test_runs_needed_for_99_percent_at_95_percent():
    # n ≥ z² p / (1 − p) = 1.95996² · 99 = 380.3.
    assert runs_needed(0.99, 0.95) == 381


# -- the minimum ----------------------------------------------------------------------------
def test_monotone_minimum():
    v = [400.0, 600.0, 800.0, 1200.0]
    assert monotone_minimum(v, [True, True, True, True]) == 400.0
    assert monotone_minimum(v, [True, False, True, True]) == 800.0  # a lucky 400 m does not count
    assert monotone_minimum(v, [True, True, True, False]) is None
    assert monotone_minimum(v[::-1], [True, True, False, True]) == 800.0  # any order
    assert monotone_minimum([], []) is None


def test_known_counts_give_the_known_minimum_and_claim():
    vis = (200.0, 400.0, 800.0, 1600.0)
    # Wilson lower bounds at n = 400: 400/400 → 0.9905 (pass); 399/400 → 0.986 (fail).
    counts = {
        **{(v, "fixed", "day"): (400, k)
           for v, k in zip(vis, (300, 399, 400, 400), strict=True)},
        **{(v, "auto", "day"): (400, 400) for v in vis},
    }
    study = minimum_study(_table(counts), _sweep(vis))
    assert study.group_axes == ("beacon_power", "illumination")
    fixed, auto = _group(study, "fixed"), _group(study, "auto")
    assert [p.successes for p in fixed.points] == [300, 399, 400, 400]
    # 399/400 is 99.75 % observed (a point-estimate pass) but not 99 % at 95 % confidence.
    assert fixed.minimum_m == 800.0 and fixed.point_minimum_m == 400.0
    assert auto.minimum_m == 200.0 and auto.lowest_swept_m == 200.0
    assert fixed.runs_per_cell == 400 and study.runs_needed == 381
    p = fixed.points[1]
    assert (p.lower, p.upper) == wilson_interval(399, 400)
    assert p.rate == pytest.approx(399 / 400)
    # Acquisition range: 0.8 V + i over i = 0..399.
    assert p.range_n == 400 and p.range_min_m == 320.0 and p.range_max_m == 719.0
    assert p.range_median_m == pytest.approx(519.5)
    (claim,) = study.claims
    # At the lowest swept visibility the minimum is only an upper bound.
    assert claim.startswith("Adaptive power lowers the minimum (99 % at 95 % confidence) "
                            "from 800 m to ≤ 200 m by day (400 runs per cell).")
    assert claim.endswith("Point estimates (not a confidence statement): adaptive power lowers "
                          "the point-estimate minimum from 400 m to ≤ 200 m.")


def test_non_monotone_success_does_not_lower_the_minimum():
    vis = (400.0, 600.0, 800.0, 1200.0)
    fixed_k, auto_k = (400, 390, 400, 400), (400, 400, 400, 398)
    counts = {(v, "fixed", "night"): (400, k) for v, k in zip(vis, fixed_k, strict=True)}
    counts.update({(v, "auto", "night"): (400, k) for v, k in zip(vis, auto_k, strict=True)})
    study = minimum_study(_table(counts), _sweep(vis, lights=("night",)))
    fixed, auto = _group(study, "fixed", "night"), _group(study, "auto", "night")
    assert fixed.points[0].lower >= 0.99 > fixed.points[1].lower
    assert fixed.minimum_m == 800.0 and fixed.point_minimum_m == 800.0
    # 398/400 = 99.5 % observed, but its Wilson bound (0.982) is under 99 %: the highest
    # visibility fails, so there is no minimum at 95 %; the point estimate is 400 m.
    assert auto.minimum_m is None and auto.point_minimum_m == 400.0
    (claim,) = study.claims
    assert "fixed power gives a minimum (99 % at 95 % confidence) of 800 m where adaptive " \
           "power has none up to 1200 m by night" in claim.lower()
    assert "adaptive power lowers the point-estimate minimum from 800 m to ≤ 400 m" in claim


def test_too_few_runs_give_no_minimum_and_the_runs_needed():
    vis = (500.0, 1000.0, 2000.0)
    counts = {(v, p, light): (10, 10 if v > 500 or p == "auto" else 7)
              for v in vis for p in ("fixed", "auto") for light in ("day", "night")}
    study = minimum_study(_table(counts, runs_with_fix=False),
                          _sweep(vis, lights=("day", "night")))
    assert len(study.groups) == 4
    for g in study.groups:
        assert g.minimum_m is None  # 10/10 → Wilson lower bound 0.72
        assert g.points[-1].range_n == 0 and math.isnan(g.points[-1].range_median_m)
    assert _group(study, "fixed").point_minimum_m == 1000.0
    assert _group(study, "auto").point_minimum_m == 500.0
    assert study.runs_needed == 381 and study.runs_per_cell == 10
    assert len(study.claims) == 2
    day, night = study.claims
    assert day.startswith("Not demonstrated by day at 10 runs per cell")
    assert night.startswith("Not demonstrated by night at 10 runs per cell")
    assert "381 landings without a failure per cell" in day
    assert "Point estimates (not a confidence statement): adaptive power lowers the " \
           "point-estimate minimum from 1000 m to ≤ 500 m." in day


def test_failed_simulations_count_as_not_landed_and_are_said():
    vis = (500.0, 1000.0)
    counts = {(v, p, "day"): (2, 2) for v in vis for p in ("fixed", "auto")}
    cols = _table(counts)
    last = len(cols["status"]) - 1  # run of (1000 m, auto)
    cols["status"][last], cols["success"][last] = "failed", False
    study = minimum_study(cols, _sweep(vis))
    auto = _group(study, "auto")
    assert auto.points[-1].successes == 1 and auto.points[-1].sim_failures == 1
    assert auto.point_minimum_m is None
    assert "1 run failed to simulate and counts as not landed" in study.claims[0]


def test_no_visibility_axis_no_study():
    assert minimum_study({"input_wind_speed_m_s": [0.0], "success": [True]},
                         {"wind_speed_m_s": [0.0]}) is None


def test_other_group_axes_are_listed_per_group():
    cols = {"input_visibility_m": [400.0, 800.0, 400.0, 800.0],
            "input_wind_speed_m_s": [0.0, 0.0, 6.0, 6.0],
            "success": [True, True, False, True]}
    study = minimum_study(cols, {"wind_speed_m_s": [0.0, 6.0], "visibility_m": [400.0, 800.0]})
    assert [g.label for g in study.groups] == ["wind_speed_m_s 0", "wind_speed_m_s 6"]
    assert [g.point_minimum_m for g in study.groups] == [400.0, 800.0]
    assert study.claims[0].startswith("wind_speed_m_s 0: no minimum demonstrated at 1 run per cell")


# -- the report of a real swept campaign ----------------------------------------------------
CAMPAIGN = """
name = "vis-mini"
runs = 1
seed = 4
wall_limit_s = 120
[scenario]
aircraft = "autoland-uav"
navigator = "vision-ins"
vision_fidelity = "analytic"
illumination = "night"
start_distance_m = 600.0
[sweep]
visibility_m = [400.0, 3000.0]
beacon_power = ["fixed", "auto"]
"""


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("vis")
    (tmp / "vis.toml").write_text(CAMPAIGN)
    out = tmp / "out"
    run_campaign(load_campaign(tmp / "vis.toml"), out, workers=1)
    return write_report([out], out), out


@pytest.mark.slow
def test_report_of_a_visibility_sweep_has_the_minimum_section(swept):
    _, out = swept
    html = (out / "report.html").read_text()
    assert "<h3 id=\"minimum-1\">Meteorological minimum</h3>" in html
    section = html.split("Meteorological minimum</h3>")[1].split("<h3>")[0]
    # Both figures, embedded and decodable PNGs.
    imgs = re.findall(r'<img alt="([^"]+)" src="data:image/png;base64,([^"]+)"', section)
    assert [t for t, _ in imgs] == ["vis-mini: success rate against visibility",
                                    "vis-mini: acquisition range against visibility"]
    import base64

    for _, b64 in imgs:
        assert base64.b64decode(b64)[:8] == b"\x89PNG\r\n\x1a\n"
    # The table: one row per power setting and outcome (landed; within the performance
    # criteria); 1 run per cell cannot demonstrate 99 %.
    assert "fixed power" in section and "adaptive power" in section
    assert section.count("<td>381</td>") == 4
    assert section.count("(within performance criteria)") >= 2
    assert "Not demonstrated at 1 run per cell" in section
    assert "slant range from the runway threshold" in section.lower()


@pytest.mark.slow
def test_pdf_of_a_visibility_sweep_carries_the_section(swept, need):
    pdftotext = shutil.which("pdftotext")
    need(pdftotext is not None, "pdftotext is not installed")
    _, out = swept
    text = subprocess.run([pdftotext, str(out / "report.pdf"), "-"], capture_output=True,
                          text=True, check=True, timeout=60).stdout
    assert "Meteorological minimum" in text
    assert "381" in text
