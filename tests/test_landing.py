"""End-to-end landings under the hierarchical controller with truth navigation.

Each airframe is judged by its own profile's [performance] and [limit] criteria (the verdict
in the summary, from autoland.sim.criteria), so a landing that came to a stop outside its
touchdown box fails these tests.
"""

import math

import numpy as np
import pytest

from autoland.flight import ApproachStart, Runway, load_profile
from autoland.sim import Scenario, run
from autoland.sim.recorder import STAGES

AIRCRAFT = ["autoland-uav", "c172x"]


def _fly(aircraft, wind_speed=0.0, wind_from=None, **kw):
    rw = Runway(heading_deg=90.0)
    sc = Scenario(aircraft=aircraft, runway=rw, start=ApproachStart(distance_m=1500.0),
                  wind_speed_m_s=wind_speed,
                  wind_from_deg_true=180.0 if wind_from is None else wind_from, **kw)
    return run(sc)


@pytest.mark.parametrize("aircraft", AIRCRAFT)
def test_calm_air_landing(aircraft):
    perf = load_profile(aircraft).performance
    s = _fly(aircraft).summary
    assert s["success"], s["reason"]
    assert not s["go_around"]
    assert s["within_performance"], s["performance_failed"]
    assert s["limit_exceeded"] == []
    # In calm air the touchdown lies well inside the box, leaving the turbulence its share:
    # half of the lateral, bank and sink figures, a third of the zone. (The flare law's own
    # sink target is 0.3 m/s for both airframes, a third of the UAV's figure and a fifth of
    # the C172's.)
    assert abs(s["touchdown_z_m"]) <= 0.5 * perf.max_abs_z_m
    assert abs(s["touchdown_x_from_aim_m"]) <= perf.zone_long_m / 3
    assert s["touchdown_sink_rate_m_s"] <= 0.5 * perf.max_sink_rate_m_s
    assert abs(s["touchdown_bank_deg"]) <= 0.5 * math.degrees(perf.max_abs_bank_rad)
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
    s = _fly(aircraft, wind_speed=6.0, wind_from=180.0).summary  # 90° off runway 090
    assert s["success"], s["reason"]
    # The crosswind figures of the profile apply (6 m/s is above its crosswind_from_m_s).
    assert s["within_performance"], s["performance_failed"]
    assert s["limit_exceeded"] == []


@pytest.mark.slow
def test_same_seed_same_run_with_noisy_navigation():
    a = _fly("autoland-uav", navigator="noisy", seed=7)
    b = _fly("autoland-uav", navigator="noisy", seed=7)
    c = _fly("autoland-uav", navigator="noisy", seed=8)
    keys = ["touchdown_x_m", "touchdown_z_m", "touchdown_sink_rate_m_s", "sim_time_s"]
    assert [a.summary[k] for k in keys] == [b.summary[k] for k in keys]
    assert [a.summary[k] for k in keys] != [c.summary[k] for k in keys]
    assert a.success, a.reason


def _decrab_lead_s(summary):
    """Seconds from the decrab's start to main-gear contact, and the decrab's guard."""
    decrab = next(st for st in summary["stages"] if st["phase"] == "decrab")
    contact = next(st for st in summary["stages"] if st["guard"] == "main-gear-contact")
    return contact["t_s"] - decrab["t_s"], decrab["guard"]


def test_decrab_starts_by_the_crab_it_must_kick_out():
    """The UAV's decrab starts when the flare law's time to go falls to a base time plus the
    time to yaw its crab out at the profile's kick rate: a gust-sized crab (2 m/s across, below
    the crosswind threshold, so the calm criteria apply) is kicked out late, and a steady
    crosswind's (6 m/s) early, with its wider roll limit in use."""
    profile = load_profile("autoland-uav")
    g, v = profile.gains, profile.approach.speed_m_s
    assert "decrab_time_s" in g and "flare_roll_limit_crosswind_rad" in g
    lead, kick = {}, {}
    for wind in (2.0, 6.0):
        r = _fly("autoland-uav", wind_speed=wind)
        assert r.summary["within_performance"], (wind, r.summary["performance_failed"])
        lead[wind], guard = _decrab_lead_s(r.summary)
        assert guard.startswith("decrab-time"), guard
        crab = math.atan2(wind, v)
        residual = max(g["decrab_residual_max_rad"], g["decrab_residual_crosswind_fraction"] * crab)
        kick[wind] = crab - residual
        if wind == 6.0:
            # The wing-low bank holding the 6 m/s crosswind's sideslip goes past the calm
            # flare limit, inside the crosswind bank criterion.
            flare = r.series["stage"] == STAGES.index("landing")
            bank = np.abs(np.radians(r.series["roll_deg"][flare]))
            assert bank.max() > g["flare_roll_limit_rad"]
            assert bank.max() <= profile.performance.crosswind_max_abs_bank_rad
    schedule_s = (kick[6.0] - kick[2.0]) / g["decrab_kick_rate_rad_s"]
    # The law's time to go is that of the exponential flare, which the flown flare does not
    # follow exactly (flare_time_factor 0.92, the pitch floor): at least half the schedule's
    # difference must show in the flown leads.
    assert lead[6.0] - lead[2.0] >= 0.5 * schedule_s, (lead, schedule_s)
