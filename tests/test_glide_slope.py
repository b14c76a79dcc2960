"""The one glide-path model (`autoland.glide_slope.GlideSlope`) and the modules that fly it.

Expected heights are worked by hand from h = h₀ + d tan γ with tan 3° = 0.0524078 (tables);
the models compute in double precision, so agreement is to 1e-9 m (rounding of a few
operations on numbers of order 100 m) unless a test says otherwise.
"""

import math

import numpy as np
import pytest

from autoland.glide_slope import GlideSlope

TAN_3 = 0.0524078  # tan 3°, 6 significant digits: heights below are good to 1e-7 relative
DISTANCES_M = (0.0, 15.0, 300.0, 1000.0, 2500.0)


def test_line_height_slope_and_sink_rate_by_hand():
    g = GlideSlope(math.radians(3.0), origin_x_m=60.0, origin_height_m=1.5)
    assert g.slope == pytest.approx(TAN_3, rel=1e-6)
    assert g.height_m(0.0) == 1.5 and g.height_at_m(60.0) == 1.5
    # 1000 m before the origin: 1.5 + 52.4078 m; at runway X = -940 m, the same point.
    assert g.height_m(1000.0) == pytest.approx(53.9078, rel=1e-6)
    assert g.height_at_m(-940.0) == pytest.approx(53.9078, rel=1e-6)
    np.testing.assert_allclose(g.height_m(np.array([100.0, 200.0])),
                               [1.5 + 5.24078, 1.5 + 10.48156], rtol=1e-6)
    # 2 m above that point; tan 3° to 6 digits puts the hand figure 2.2e-5 m off over 1 km.
    assert g.deviation_m(-940.0, 55.9078) == pytest.approx(2.0, abs=5e-5)
    assert g.distance_m(53.9078) == pytest.approx(1000.0, rel=1e-6)
    assert g.sink_rate_m_s(20.0) == pytest.approx(20.0 * TAN_3, rel=1e-6)
    # Moving the origin so that the path passes through a point keeps angle and origin height.
    moved = g.through(-200.0, 30.0)
    assert moved.height_at_m(-200.0) == pytest.approx(30.0, abs=1e-9)
    assert (moved.angle_rad, moved.origin_height_m) == (g.angle_rad, 1.5)
    assert moved.origin_x_m == pytest.approx(-200.0 + 28.5 / TAN_3, rel=1e-6)
    for bad in (-0.05, math.radians(45.0)):
        with pytest.raises(ValueError, match="glide-path angle"):
            GlideSlope(bad)
    # A level path (the formation's trim) holds its height and sinks at nothing; it reaches
    # no other height at any distance.
    level = GlideSlope(0.0, 0.0, 120.0)
    assert level.height_at_m(-5000.0) == 120.0 and level.sink_rate_m_s(26.0) == 0.0
    with pytest.raises(ValueError, match="level path"):
        level.distance_m(100.0)


def test_profile_glide_path_reaches_zero_at_the_aim_point():
    from autoland.flight.profile import load_profile

    ap = load_profile("autoland-uav").approach
    g = ap.glide_slope
    assert g.height_at_m(ap.aim_point_x_m) == 0.0
    assert g.slope == pytest.approx(math.tan(ap.glide_path_rad), rel=1e-15)
    # The autoland-uav profile flies 3° to an aim point 60 m past the threshold.
    assert g.height_at_m(-1000.0) == pytest.approx(1060.0 * TAN_3, rel=1e-6)


def test_controller_measures_dy_against_the_profile_glide_path():
    """ΔY at several distances for points a known height above (aim − x) tan 3° plus the gear
    height: the controller reports that height. Far off the centreline (beyond the localiser
    capture), so the glide path keeps its origin at the aim point."""
    from autoland.control.controller import LandingController
    from autoland.flight.profile import load_profile
    from autoland.flight.runway import Runway
    from autoland.flight.state import Controls
    from autoland.nav.base import NavEstimate

    profile = load_profile("autoland-uav")
    ap = profile.approach
    for d in DISTANCES_M[1:]:
        for above in (-3.0, 0.0, 2.5):
            ctrl = LandingController(profile, Runway(), Controls())
            x = ap.aim_point_x_m - d
            y = ap.gear_height_m + d * TAN_3 + above
            nav = NavEstimate(
                t_s=0.0, position_m=np.array([x, y, 200.0]),
                velocity_m_s=np.array([ap.speed_m_s, -ap.speed_m_s * TAN_3, 0.0]),
                ypr_rad=np.zeros(3), body_rates_rad_s=np.zeros(3),
                airspeed_m_s=ap.speed_m_s, height_agl_m=y, normal_load_factor=1.0,
                valid=True, integrity_m=1.0, weight_on_wheels=(False, False, False))
            ctrl.update(nav, 0.02)
            # Tolerance: tan 3° to 6 digits over d ≤ 2500 m is 2e-5 m.
            assert ctrl.dev.dy_m == pytest.approx(above, abs=2e-5 + 1e-7 * d), (d, above)
            assert ctrl.glide_slope.angle_rad == ap.glide_path_rad


def test_sensor_and_layout_paths_descend_along_the_same_line():
    """The sensor studies' camera path and the layout's approach path, on their straight
    parts, rise by tan γ per metre of distance from their own origins (aim point at the
    touchdown height; flare start at the flare height)."""
    from autoland.layout.path import glide_geometry, glide_path
    from autoland.sensor import GlidePath

    sensor = GlidePath(glide_deg=3.0, aim_x_m=60.0, touchdown_height_m=1.0)
    for d in DISTANCES_M:
        assert sensor.height_m(d) == pytest.approx(1.0 + d * TAN_3, rel=1e-6, abs=1e-9)
        assert sensor.body_position(d)[1] == sensor.height_m(d)
    assert sensor.height_m(-50.0) == 1.0  # past the aim point: the touchdown height

    geo = glide_geometry("autoland-uav")
    lf, hf = geo.flare_length_m, geo.flare_height_m
    straight = np.array([d for d in DISTANCES_M if d >= lf])
    assert len(straight) >= 3
    np.testing.assert_allclose(geo.wheel_height_m(straight), hf + (straight - lf) * TAN_3,
                               rtol=1e-6)
    path = glide_path(geo, straight)
    np.testing.assert_allclose(path.body_position_m[:, 1],
                               geo.gear_height_m + hf + (straight - lf) * TAN_3, rtol=1e-6)
    np.testing.assert_allclose(path.reference_slope[:, 0], -TAN_3, rtol=1e-6)
    # Below the flare height the flare law takes over: shallower than the line (which would
    # reach the ground h_f / tan γ past the flare start), down to 0 at the aim point.
    assert geo.wheel_height_m(0.0) == pytest.approx(0.0, abs=1e-9)
    assert geo.wheel_height_m(0.5 * lf) > geo.glide_slope.height_m(-0.5 * lf)


def test_fly_refuses_a_start_below_the_trim_height_with_the_glide_path_height(run_cli):
    """100 m before the threshold the autoland-uav's glide path is (100 + 60) tan 3° = 8.39 m
    up; 5 m below it is under the 7 m (5 gear heights + 5 m) the trim needs, and the message
    states the height: 3.4 m."""
    code, out, err = run_cli(["fly", "--start-distance", "100", "--height-offset", "-5",
                              "--out", "/nonexistent/x"])
    assert code == 2
    assert "puts the aircraft 3.4 m up" in err
    assert len(err.strip().splitlines()) == 1
