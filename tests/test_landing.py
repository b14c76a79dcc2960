"""End-to-end landings under the hierarchical controller with truth navigation.

Criteria come from the issue (default UAV) and are scaled per airframe in its profile's
[limits] table, so each airframe is judged against what a good landing means for it.
"""

import math

import pytest

from autoland.flight import ApproachStart, Runway, load_profile
from autoland.sim import Scenario, run

AIRCRAFT = ["autoland-uav", "c172x"]


def _fly(aircraft, wind_speed=0.0, wind_from=None, **kw):
    rw = Runway(heading_deg=90.0)
    sc = Scenario(aircraft=aircraft, runway=rw, start=ApproachStart(distance_m=1500.0),
                  wind_speed_m_s=wind_speed,
                  wind_from_deg_true=180.0 if wind_from is None else wind_from, **kw)
    return run(sc)


@pytest.mark.parametrize("aircraft", AIRCRAFT)
def test_calm_air_landing(aircraft):
    lim = load_profile(aircraft).limits
    s = _fly(aircraft).summary
    assert s["success"], s["reason"]
    assert not s["go_around"]
    assert abs(s["touchdown_z_m"]) <= lim.max_abs_z_m
    assert abs(s["touchdown_x_m"] - s["aim_point_x_m"]) <= lim.max_abs_x_error_m
    assert s["touchdown_sink_rate_m_s"] <= lim.max_sink_rate_m_s
    assert abs(s["touchdown_bank_deg"]) <= math.degrees(lim.max_abs_bank_rad)
    assert abs(s["touchdown_heading_error_deg"]) <= math.degrees(lim.max_heading_error_rad)
    assert s["bounces"] == 0
    # The hierarchy was walked in order, each transition named.
    stages = [st["stage"] for st in s["stages"]]
    assert stages[0] == "approach" and stages[-1] == "rollout"
    assert s["stages"][-1]["phase"] == "stopped"
    assert {"final", "landing"} <= set(stages)
    assert all(st["guard"] for st in s["stages"])
    assert s["stop_x_m"] > s["touchdown_x_m"]


@pytest.mark.parametrize("aircraft", AIRCRAFT)
def test_crosswind_landing_decrabs(aircraft):
    lim = load_profile(aircraft).limits
    s = _fly(aircraft, wind_speed=6.0, wind_from=180.0).summary  # 90° off runway 090
    assert s["success"], s["reason"]
    assert abs(s["touchdown_z_m"]) <= lim.crosswind_max_abs_z_m
    assert abs(s["touchdown_heading_error_deg"]) <= math.degrees(
        lim.crosswind_max_heading_error_rad)
    assert "wing-tip" not in s["reason"]


@pytest.mark.slow
def test_same_seed_same_run_with_noisy_navigation():
    a = _fly("autoland-uav", navigator="noisy", seed=7)
    b = _fly("autoland-uav", navigator="noisy", seed=7)
    c = _fly("autoland-uav", navigator="noisy", seed=8)
    keys = ["touchdown_x_m", "touchdown_z_m", "touchdown_sink_rate_m_s", "sim_time_s"]
    assert [a.summary[k] for k in keys] == [b.summary[k] for k in keys]
    assert [a.summary[k] for k in keys] != [c.summary[k] for k in keys]
    assert a.success, a.reason
