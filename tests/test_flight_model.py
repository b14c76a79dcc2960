"""Flight-model boundary: units, frames and wind signs against JSBSim's own outputs."""

import math

import numpy as np
import pytest

from autoland.constants import G0
from autoland.flight import ApproachStart, FlightModel, Runway, load_profile
from autoland.flight.model import FT
from autoland.sim.scenario import Scenario


@pytest.fixture(scope="module")
def c172():
    return FlightModel(load_profile("c172x"), Runway(heading_deg=90.0))


def test_runway_geodetic_round_trip():
    rw = Runway(latitude_deg=52.3, longitude_deg=4.76, elevation_m=-3.0, heading_deg=237.0)
    for p in [(-3000.0, 150.0, 20.0), (500.0, 0.0, -15.0)]:
        lat, lon, alt = rw.geodetic_from_runway(*p)
        np.testing.assert_allclose(rw.runway_from_geodetic(lat, lon, alt), p, atol=1e-6)
    # 1 km along a runway heading north is 1 km of northward travel: ~0.008993° of latitude.
    lat, _, _ = Runway(latitude_deg=0.0, heading_deg=0.0).geodetic_from_runway(1000.0, 0, 0)
    assert lat == pytest.approx(1000.0 / 110574.0, rel=1e-3)  # meridian degree at the equator


def test_meteorological_wind_direction():
    # Runway 090: a wind FROM 270° (west) blows toward the east = along +X (a tailwind).
    sc = Scenario(runway=Runway(heading_deg=90.0), wind_speed_m_s=5.0, wind_from_deg_true=270.0)
    np.testing.assert_allclose(sc.wind_runway_m_s(), [5.0, 0.0, 0.0], atol=1e-12)
    # A wind from 180° (south) on runway 090 comes from the right and blows toward −Z.
    sc = Scenario(runway=Runway(heading_deg=90.0), wind_speed_m_s=5.0, wind_from_deg_true=180.0)
    np.testing.assert_allclose(sc.wind_runway_m_s(), [0.0, 0.0, -5.0], atol=1e-12)


def test_wind_reaches_jsbsim_with_the_right_sign(c172):
    sc = Scenario(runway=c172.runway, wind_speed_m_s=6.0, wind_from_deg_true=180.0)
    state = c172.reset(ApproachStart(distance_m=2000.0), sc.wind_runway_m_s())
    f = c172._fdm
    # JSBSim's NED wind is where the air moves: from the south means toward the north (+N).
    assert f["atmosphere/total-wind-north-fps"] * FT == pytest.approx(6.0, abs=1e-6)
    np.testing.assert_allclose(state.wind_m_s, [0.0, 0.0, -6.0], atol=1e-6)
    # Trimmed crabbed into the wind from the right (nose right, yaw > 0) by asin(6/V), with
    # no sideslip and the ground track along the runway.
    crab = math.degrees(math.asin(6.0 / state.airspeed_m_s))
    assert math.degrees(state.ypr_rad[0]) == pytest.approx(crab, abs=0.1)
    assert abs(math.degrees(state.beta_rad)) < 0.1
    assert abs(state.velocity_m_s[2]) < 0.05
    c172.step(60)
    assert abs(c172.state().velocity_m_s[2]) < 0.2


def test_trimmed_state_in_si_and_runway_frame(c172):
    ap = c172.profile.approach
    state = c172.reset(ApproachStart(distance_m=2000.0, lateral_offset_m=10.0))
    x, y, z = state.position_m
    assert x == pytest.approx(-2000.0, abs=0.5)
    assert z == pytest.approx(10.0, abs=0.5)
    assert y == pytest.approx((2000.0 + ap.aim_point_x_m) * math.tan(ap.glide_path_rad), abs=0.5)
    assert state.height_agl_m == pytest.approx(y, abs=0.05)
    assert state.airspeed_m_s == pytest.approx(ap.speed_m_s, rel=1e-6)
    # Trimmed on a 3° descent: flight-path angle −3° (trim tolerance ~0.01°), wings level.
    assert math.degrees(state.flight_path_rad) == pytest.approx(-3.0, abs=0.05)
    assert abs(state.ypr_rad[2]) < math.radians(1.0)
    # An accelerometer in steady flight reads about (0, 0, −g cos γ) in body axes: the lift
    # and thrust balance gravity. Tolerance 2 %: the thrust/drag axis is tilted by alpha.
    f = state.specific_force_m_s2
    assert np.linalg.norm(f) == pytest.approx(G0, rel=0.02)
    assert f[2] == pytest.approx(-G0 * math.cos(math.radians(3.0)), rel=0.02)


def test_impossible_starts_are_clear_errors(c172):
    with pytest.raises(ValueError, match="start distance"):
        c172.reset(ApproachStart(distance_m=-5.0))
    with pytest.raises(ValueError, match="stall"):
        c172.reset(ApproachStart(distance_m=2000.0, airspeed_m_s=10.0))
    with pytest.raises(ValueError, match="too low"):
        c172.reset(ApproachStart(distance_m=2000.0, height_m=2.0))


def test_cached_property_nodes_read_and_write_what_string_access_does(c172):
    # The per-step path goes through cached property nodes; string-keyed access to the same
    # properties is the reference. Exact equality: both reach the same node's double.
    from autoland.flight.state import Controls

    state0 = c172.reset(ApproachStart(distance_m=1500.0), (2.0, 0.5, -3.0))
    c172.apply(Controls(aileron_inner=0.2, aileron_outer=0.1, elevator=-0.3, rudder=0.4,
                        throttle=0.6, flaps=0.5, brake_left=0.1, brake_right=0.2, steer=-0.5))
    c172.set_gust((1.5, -0.7, 2.5), (0.01, -0.02, 0.03))
    c172.step(30)
    f, sg = c172._fdm, c172.profile.signs
    c, s = math.cos(c172.runway.heading_rad), math.sin(c172.runway.heading_rad)
    assert f["atmosphere/gust-north-fps"] == (1.5 * c - 2.5 * s) / FT
    assert f["atmosphere/gust-east-fps"] == (1.5 * s + 2.5 * c) / FT
    assert f["atmosphere/gust-down-fps"] == 0.7 / FT
    assert f["fcs/elevator-cmd-norm"] == -0.3 * sg.elevator
    assert f["fcs/rudder-cmd-norm"] == 0.4 * sg.rudder
    assert f["fcs/throttle-cmd-norm"] == 0.6
    assert f["fcs/right-brake-cmd-norm"] == 0.2
    st = c172.state()
    assert st.t_s == f["simulation/sim-time-sec"] == c172.time_s > state0.t_s
    assert st.height_agl_m == f["position/h-agl-ft"] * FT == c172.height_agl_m()
    assert st.airspeed_m_s == f["velocities/vtrue-fps"] * FT
    assert (st.alpha_rad, st.beta_rad) == (f["aero/alpha-rad"], f["aero/beta-rad"])
    assert st.ypr_rad[1:].tolist() == [f["attitude/theta-rad"], f["attitude/phi-rad"]]
    k = FT / f["inertia/mass-slugs"]
    imu = [f["velocities/p-rad_sec"], f["velocities/q-rad_sec"], f["velocities/r-rad_sec"],
           f["forces/fbx-total-lbs"] * k, f["forces/fby-total-lbs"] * k,
           f["forces/fbz-total-lbs"] * k]
    assert c172.inertial_values() == imu
    assert st.body_rates_rad_s.tolist() + st.specific_force_m_s2.tolist() == imu
    x, y, z = c172.runway.runway_from_geodetic(
        f["position/lat-geod-deg"], f["position/long-gc-deg"], f["position/geod-alt-ft"] * FT
    )
    assert st.position_m.tolist() == [x, y, z]
    vn, ve, vd = (f[f"velocities/v-{a}-fps"] for a in ("north", "east", "down"))
    assert st.velocity_m_s.tolist() == [(vn * c + ve * s) * FT, -vd * FT, (-vn * s + ve * c) * FT]
