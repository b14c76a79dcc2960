"""Beacon-layout design library: the bounds against the pose solver's Monte Carlo, against
pose.crlb and the centroid bound, degenerate layouts, moving-body tags, coverage maps.

Each test seeds one numpy Generator. Tolerances say where they come from.
"""

import math

import numpy as np
import pytest

from autoland import frames
from autoland.constellation import Beacon, Constellation, load_constellation
from autoland.layout import (
    PixelNoise,
    approach_family,
    coverage_map,
    danger_cylinder,
    default_distances,
    distance_gates,
    evaluate,
    glide_geometry,
    glide_path,
    layout_shape,
    load_path,
    quantity_rows,
)
from autoland.layout.bounds import QUANTITIES, pixel_jacobian
from autoland.layout.noise import CentroidTable
from autoland.pose import crlb, solve_batch
from autoland.sensor.camera import SWIR_640
from autoland.vision import centroid_crlb_px

K = SWIR_640.camera_matrix()
DATA = __import__("pathlib").Path(__file__).resolve().parents[1]


def _layout(positions, name="test", power_w=2.0):
    base = load_constellation("paper-3").beacons[0].properties
    beacons = tuple(Beacon(f"M{i + 1}", np.asarray(p, float), {**base, "power_w": power_w})
                    for i, p in enumerate(positions))
    return Constellation(name, beacons)


def _monte_carlo(ev, index, n, rng, prior=False):
    """Solver RMS of the six landing quantities at pose ``index`` of the nominal path: the
    pixels from frames.project_points at the true body pose (not the library's model), noise
    of each beacon's own σ, one Newton step as in the loop."""
    pb = ev.nominal
    path = pb.path
    body_pos, body_ypr = path.body_position_m[index], path.body_ypr_rad[index]
    pose = frames.camera_pose_from_body(body_pos, body_ypr, ev.mount)
    b = ev.constellation.positions_m
    vis = pb.visibility.visible[index]
    uv, _ = frames.project_points(b[vis], pose, K)
    sigma = pb.visibility.noise_px[index, vis]
    img = uv[None] + rng.standard_normal((n, vis.sum(), 2)) * sigma[None, :, None]
    kwargs = {}
    if prior:
        truth_cam = pb.camera_params[index]
        kwargs = {"prior": truth_cam[None], "steps": 2}
    fix = solve_batch(img, b[vis], K, mount=ev.mount, noise_px=float(sigma.max()), **kwargs)
    assert fix.valid.mean() > 0.99
    est = np.concatenate([fix.body_position_m, fix.body_ypr_rad], axis=1)[fix.valid]
    err = est - np.concatenate([body_pos, body_ypr])
    err[:, 3:] = frames.wrap_angle(err[:, 3:])
    q = err @ quantity_rows(path.reference_slope[index:index + 1])[0].T
    return np.sqrt(np.mean(q**2, axis=0))


# --- the bound is what the solver achieves ----------------------------------------------------


@pytest.mark.slow
def test_bound_matches_solver_monte_carlo_along_the_approach():
    """Default layout (paper-3), 2 km visibility by day, photomatrix noise per beacon: the
    Monte Carlo RMS of range, ΔY, ΔZ, roll, pitch, yaw over the approach is the CRLB."""
    rng = np.random.default_rng(8)
    ev = evaluate("paper-3", atmosphere=2000.0, approach=glide_path(
        distances_m=default_distances(2000.0, 48)))
    n = 1500
    ratios = []
    for i in range(0, 48, 6):                   # 2 km .. 3 m before touchdown
        ratios.append(_monte_carlo(ev, i, n, rng) / ev.nominal.sigma[i])
    ratios = np.array(ratios)
    # Within 10 %: the sampling error of an RMS over N draws is ~1/sqrt(2N) = 1.8 % (N = 1500),
    # so 10 % sits > 5 sigma away for an efficient solver, and one Newton step from the zero
    # approximation is efficient to ~1 % here (docs/pose.md, "Efficiency against the CRLB").
    assert np.all(np.abs(ratios - 1.0) < 0.10), ratios
    # And not loose: the ratios average to one within ~3 sampling sigmas of the mean.
    assert abs(ratios.mean() - 1.0) < 3 * 0.018 / math.sqrt(ratios.size) + 0.01


def test_fixed_noise_bound_is_pose_crlb_carried_through_the_mount():
    ev = evaluate("runway-5", atmosphere=2000.0, noise=PixelNoise(fixed_px=0.3),
                  approach=glide_path(distances_m=[1500.0, 800.0, 400.0]))
    pb = ev.nominal
    b = ev.constellation.positions_m
    for i in range(3):
        assert pb.visibility.visible[i].all()
        ref = crlb(b, K, pb.camera_params[i, :3], pb.camera_params[i, 3:], 0.3)
        # Same central-difference construction on both sides: agreement to rounding (1e-6).
        np.testing.assert_allclose(pb.covariance_camera[i], ref, rtol=1e-6,
                                   atol=1e-12 * np.abs(ref).max())
        g = pb.path.camera_from_body_jacobian(ev.mount)[i]
        # Body CRLB = G⁻¹ C_cam G⁻ᵀ (G = d camera / d body, invertible through the mount).
        ginv = np.linalg.inv(g)
        np.testing.assert_allclose(pb.covariance_body[i], ginv @ ref @ ginv.T, rtol=1e-5,
                                   atol=1e-10 * np.abs(ref).max())
    # The bound is linear in the pixel noise (Fisher ∝ 1/σ²).
    ev2 = evaluate("runway-5", atmosphere=2000.0, noise=PixelNoise(fixed_px=0.6),
                   approach=glide_path(distances_m=[1500.0, 800.0, 400.0]))
    np.testing.assert_allclose(ev2.nominal.sigma, 2.0 * pb.sigma, rtol=1e-9)


def test_pixel_jacobian_matches_the_projection():
    rng = np.random.default_rng(3)
    b = load_constellation("runway-4").positions_m
    p = np.array([-800.0, 45.0, 3.0, 0.02, -0.05, 0.01])
    jac = pixel_jacobian(p[None], b, K)[0]
    step = rng.normal(size=6) * np.array([1e-3, 1e-3, 1e-3, 1e-7, 1e-7, 1e-7])

    def pixels(q):
        c = frames.CAMFRD_FROM_CAMERA.T @ frames.dcm_from_euler(*q[3:]) @ frames.NED_FROM_RUNWAY
        return frames.project_points(b, frames.CameraPose(q[:3], c), K)[0].ravel()

    # First-order change of the projection: the remainder is second order, ~1e-6 relative.
    np.testing.assert_allclose(jac @ step, pixels(p + step) - pixels(p), rtol=1e-4,
                               atol=1e-9)


def test_pixel_noise_is_the_centroid_crlb_of_the_photomatrix_signal():
    from autoland.sensor import AtmosphereOptics, Illumination, Photomatrix

    const = load_constellation("paper-3")
    ev = evaluate(const, atmosphere=3000.0, approach=glide_path(distances_m=[1800.0, 600.0]))
    pb = ev.nominal
    pm = Photomatrix(SWIR_640, AtmosphereOptics(3000.0), Illumination.preset("day"), const,
                     np.random.default_rng(0))
    for i in range(2):
        pose = frames.CameraPose(pb.camera_params[i, :3],
                                 frames.camera_pose_from_body(pb.path.body_position_m[i],
                                                              pb.path.body_ypr_rad[i],
                                                              ev.mount).camera_from_runway)
        sig = pm.beacon_signals(pose, pm.expected_exposure(pose))
        for j in range(3):
            direct = centroid_crlb_px(float(sig.signal_e[j]), float(sig.background_e[j]),
                                      SWIR_640.read_noise_e, SWIR_640.psf_sigma_px)
            # The library interpolates a log-log table of centroid_crlb_px: 0.5 % (next test).
            assert pb.visibility.noise_px[i, j] == pytest.approx(direct, rel=5e-3)
            assert pb.visibility.snr[i, j] == pytest.approx(sig.snr[j], rel=1e-9)


def test_centroid_table_interpolates_the_bound():
    rng = np.random.default_rng(5)
    table = CentroidTable(SWIR_640.read_noise_e, SWIR_640.psf_sigma_px)
    s = 10.0 ** rng.uniform(1.0, 7.0, 40)
    bg = 10.0 ** rng.uniform(-0.5, 5.5, 40)
    got = table(s, bg)
    ref = np.array([centroid_crlb_px(a, c, SWIR_640.read_noise_e, SWIR_640.psf_sigma_px)
                    for a, c in zip(s, bg, strict=True)])
    # Bilinear in log-log on a 0.1 × 0.2 decade grid of a smooth function: < 0.5 %.
    np.testing.assert_allclose(got, ref, rtol=5e-3)


def test_haze_and_distance_widen_the_bounds():
    path = glide_path(distances_m=[2000.0, 1000.0, 300.0])
    worst = [evaluate("paper-3", atmosphere=v, approach=path).nominal.sigma
             for v in (20000.0, 5000.0, 2500.0)]
    # Beer–Lambert and the brighter air light: every bound grows as the visibility falls ...
    assert np.all(worst[0] < worst[1]) and np.all(worst[1] < worst[2])
    # ... and with distance at a fixed visibility.
    assert np.all(np.diff(worst[2], axis=0) < 0)


def test_gates_and_visibility_of_the_default_layout():
    ev = evaluate("paper-3", atmosphere=2000.0)
    assert [g.name for g in ev.gates] == ["100 m", "30 m", "15 m", "touchdown"]
    nom = ev.nominal.path
    for gate, h in zip(ev.gates[:3], (100.0, 30.0, 15.0), strict=True):
        # The gate sits where the nominal path is at that height (linear interpolation
        # between poses ~4 % apart in distance).
        assert np.interp(gate.distance_m, nom.distance_m[::-1], nom.height_m[::-1]) == \
            pytest.approx(h, rel=0.01)
    gb = ev.gate_bounds()
    # Bounds shrink toward touchdown, and the paper-3 layout stays in view to touchdown on
    # the whole family (crab, offsets), with no degeneracy.
    assert gb["100 m"]["dy"] > gb["30 m"]["dy"] > gb["15 m"]["dy"] > gb["touchdown"]["dy"]
    assert ev.flags() == {"collinear": False, "p3p_critical": False, "ill_conditioned": False,
                          "blind": False, "merging": False}
    assert all(v == 1.0 for v in ev.beacon_visible_fraction().values())


def test_field_of_view_limits_visibility():
    # A beacon 200 m abeam the threshold is out of the 21.7 deg field of view close in.
    const = _layout([[300, 0.5, -20], [300, 0.5, 20], [620, 4, 0], [0.0, 0.5, 200.0]])
    ev = evaluate(const, atmosphere=10000.0, approach=glide_path())
    vis = ev.nominal.visibility
    d = ev.nominal.distance_m
    far, near = d > 1500.0, d < 500.0
    assert vis.in_fov[far, 3].all() and not vis.in_fov[near, 3].any()
    assert vis.in_fov[:, :3].all()
    assert ev.nominal.n_visible[near].max() == 3


# --- degenerate layouts ------------------------------------------------------------------------


def test_collinear_layouts_are_flagged():
    line = _layout([[300, 0.5, -20], [300, 0.5, 0], [300, 0.5, 20]], "line")
    ev = evaluate(line, atmosphere=5000.0, approach=glide_path())
    assert ev.flags()["collinear"] and ev.shape.collinearity < 1e-12
    # Rotation about the line is unobservable: no finite bound anywhere.
    assert not np.isfinite(ev.nominal.sigma).any()
    # Nearly collinear (0.2 m of 40 m): flagged, and the roll bound far above a good layout's.
    near = _layout([[300, 0.5, -20], [300, 0.7, 0], [300, 0.5, 20]], "near-line")
    ev_near = evaluate(near, atmosphere=5000.0, approach=glide_path())
    assert ev_near.flags()["collinear"]
    good = evaluate("paper-3", atmosphere=5000.0, approach=glide_path())
    assert not good.flags()["collinear"] and good.shape.collinearity > 0.1
    assert np.all(ev_near.nominal.sigma_of("dy") > 10 * good.nominal.sigma_of("dy"))


def test_danger_cylinder_makes_the_jacobian_singular():
    b = load_constellation("paper-3").positions_m
    cyl = danger_cylinder(b)
    # The cylinder passes through the three beacons.
    np.testing.assert_allclose(cyl.margin(b), 0.0, atol=1e-12)
    on = cyl.point_on(math.pi, 30.0)                 # above M1/M2's side, 30 m up the axis
    radial = (on - cyl.centre_m) - ((on - cyl.centre_m) @ cyl.axis) * cyl.axis
    radial /= np.linalg.norm(radial)

    def inverse_condition(margin):
        c = on + margin * cyl.radius_m * radial
        look = b.mean(axis=0) - c
        p = np.array([*c, math.atan2(look[2], look[0]),
                      math.atan2(look[1], math.hypot(look[0], look[2])), 0.0])
        jac = pixel_jacobian(p[None], b, K)[0] * np.r_[np.full(3, np.linalg.norm(look)),
                                                        np.ones(3)]
        jac = jac / np.linalg.norm(jac, axis=0)
        s = np.linalg.svd(jac, compute_uv=False)
        return s[-1] / s[0], float(cyl.margin(c))

    r_on, m_on = inverse_condition(0.0)
    assert m_on < 1e-12 and r_on < 1e-9                 # singular on the cylinder
    r3, m3 = inverse_condition(1e-3)
    r4, m4 = inverse_condition(1e-4)
    assert m3 == pytest.approx(1e-3) and m4 == pytest.approx(1e-4)
    # The smallest singular value vanishes linearly in the margin: a tenth of the margin,
    # a tenth of the singular value (to first order; 10 % for the second-order terms).
    assert r3 / r4 == pytest.approx(10.0, rel=0.10)


def test_p3p_critical_configuration_is_flagged():
    # An "arch" across the runway: two 10 m masts 20 m either side and a post on the
    # centreline, all abeam 300 m. Their plane is vertical, so the danger cylinder's axis runs
    # along the runway: a circle of radius 25.8 m centred 26.3 m up, whose top (52.1 m) the
    # glide path passes through.
    arch = _layout([[300, 10.0, -20], [300, 10.0, 20], [300, 0.5, 0]], "arch")
    cyl = danger_cylinder(arch.positions_m)
    top = cyl.centre_m[1] + cyl.radius_m
    assert top == pytest.approx(52.1, abs=0.1)
    ev = evaluate(arch, atmosphere=10000.0, noise=PixelNoise(fixed_px=0.05),
                  approach=glide_path(distances_m=np.linspace(1400.0, 700.0, 141)))
    assert ev.flags()["p3p_critical"] and not ev.flags()["collinear"]
    pb = ev.nominal
    i = int(np.nanargmin(pb.p3p_margin))
    assert pb.path.height_m[i] == pytest.approx(top, abs=0.5)    # 5 m pose spacing, 3 deg
    # Near the cylinder the smallest singular value is proportional to the margin, so the
    # bound goes as 1/margin: σ·margin is constant there (to the first order in the margin:
    # 15 % over margins up to 0.04), and the crossing is the worst pose of the approach.
    sig = pb.sigma_of("dz")
    near = pb.p3p_margin < 0.04
    assert near.sum() >= 6
    product = sig[near] * pb.p3p_margin[near]
    assert np.ptp(product) < 0.15 * product.mean()
    assert int(np.argmax(sig)) == i
    # paper-3 never comes near its cylinder on the approach.
    assert evaluate("paper-3", atmosphere=10000.0).min_p3p_margin > 1.0


# --- moving bodies -----------------------------------------------------------------------------


def test_drogue_tags_with_a_relative_path():
    """Tags on a drogue in its own frame, a receiver's relative approach: the same functions,
    and the bound is again what the solver achieves (Gauss–Newton from the true relative
    pose: the zero approximation's root choice is runway-specific)."""
    rng = np.random.default_rng(17)
    pf = load_path(DATA / "layout-paths" / "drogue-contact.toml")
    assert pf.path.frame == "drogue" and pf.path.mount is not None
    ev = evaluate("drogue-8", approach=pf.path, atmosphere=2000.0,
                  gates=distance_gates(pf.gate_distances_m, path=pf.path))
    assert ev.constellation.frame == "drogue"
    assert ev.nominal.n_visible.min() == 8 and not ev.flags()["blind"]
    gb = ev.gate_bounds()
    assert gb["30 m to go"]["dz"] > gb["10 m to go"]["dz"] > gb["3 m to go"]["dz"]
    for i in (0, 20, 39):
        ratio = _monte_carlo(ev, i, 1500, rng, prior=True) / ev.nominal.sigma[i]
        # Tags at nearly equal range have nearly equal noise, so least squares is the ML
        # estimate; sampling error of the RMS 1.8 % (N = 1500).
        assert np.all(np.abs(ratio - 1.0) < 0.10), (i, ratio)
    # The design point of drogue-8: the same eight tags all on the rim (one plane, seen
    # face-on) leave lateral offset and yaw nearly interchangeable.
    rim = Constellation("rim-8", tuple(
        Beacon(f"T{k}", np.array([0.0, 0.3 * math.cos(a), 0.3 * math.sin(a)]),
               ev.constellation.beacons[0].properties)
        for k, a in enumerate(np.radians(np.arange(0, 360, 45)))), frame="drogue")
    ev_rim = evaluate(rim, approach=pf.path, atmosphere=2000.0)
    assert ev_rim.shape.planarity < 1e-12
    assert ev_rim.max_condition > 10 * ev.max_condition
    assert ev_rim.worst("dz") > 10 * ev.worst("dz")
    with pytest.raises(ValueError, match="frame"):
        evaluate("drogue-8")                           # a drogue layout on a runway approach


def test_leader_tags_with_a_relative_path():
    """Tags on a formation leader (wing tips, fin, tail cone, wing root) and a follower's
    relative approach to a trail position: every tag in view all the way, no flag, bounds
    shrinking toward the end, the bound again what the solver achieves, and the fifth tag's
    depth worth its place."""
    rng = np.random.default_rng(23)
    pf = load_path(DATA / "layout-paths" / "leader-trail.toml")
    ev = evaluate("leader-5", approach=pf.path, atmosphere=2000.0,
                  gates=distance_gates(pf.gate_distances_m, path=pf.path))
    assert ev.constellation.frame == "leader" and pf.path.frame == "leader"
    assert ev.nominal.n_visible.min() == 5 and not any(ev.flags().values()), ev.flags()
    gb = ev.gate_bounds()
    assert gb["50 m to go"]["dy"] > gb["20 m to go"]["dy"] > gb["5 m to go"]["dy"]
    for i in (0, 20, 39):
        ratio = _monte_carlo(ev, i, 1500, rng, prior=True) / ev.nominal.sigma[i]
        # As for the drogue: sampling error of the RMS 1.8 % (N = 1500).
        assert np.all(np.abs(ratio - 1.0) < 0.10), (i, ratio)
    four = Constellation("leader-4", tuple(b for b in ev.constellation.beacons if b.id != "L5"),
                         frame="leader")
    ev4 = evaluate(four, approach=pf.path, atmosphere=2000.0)
    # Measured 1.25x (dY) and 1.23x (dZ) when the layout was made.
    assert ev4.worst("dy") > 1.15 * ev.worst("dy") and ev4.worst("dz") > 1.15 * ev.worst("dz")


def test_path_file_errors_name_file_and_key(tmp_path):
    from autoland.layout import PathError

    f = tmp_path / "p.toml"
    f.write_text('[[waypoint]]\nposition_m = [0, 0]\n[[waypoint]]\nposition_m = [1, 0, 0]\n')
    with pytest.raises(PathError, match=r"p\.toml.*waypoint\[0\]\.position_m"):
        load_path(f)
    f.write_text('speed = 3\n')
    with pytest.raises(PathError, match=r"p\.toml.*'speed'"):
        load_path(f)


# --- paths and coverage ------------------------------------------------------------------------


def test_glide_path_follows_the_profile():
    g = glide_geometry("autoland-uav")
    path = glide_path(g)
    d, h = path.distance_m, path.height_m
    straight = d > g.flare_length_m
    # Straight part: gear height + flare height + (d − flare length) tan γ.
    np.testing.assert_allclose(
        h[straight], g.gear_height_m + g.flare_height_m
        + (d[straight] - g.flare_length_m) * math.tan(g.glide_rad), rtol=1e-12)
    # Touchdown at the aim point with the wheels on the ground, at the touchdown pitch.
    assert path.body_position_m[-1, 0] == pytest.approx(g.aim_x_m)
    assert h[-1] == pytest.approx(g.gear_height_m, abs=1e-9)
    assert path.body_ypr_rad[-1, 1] == pytest.approx(g.touchdown_pitch_rad)
    # Crab members take the crab out by touchdown.
    fam = approach_family(g)
    crab = [p for p in fam if p.name == "crab right"][0]
    assert crab.body_ypr_rad[0, 0] == pytest.approx(math.radians(5.0))
    assert crab.body_ypr_rad[-1, 0] == pytest.approx(0.0, abs=1e-12)
    # Attitude excursions (gusts) are optional members with a constant offset, kept when the
    # path is rebuilt at other distances.
    from autoland.layout import Corridor

    gusty = approach_family(g, corridor=Corridor(pitch_deg=4.0, roll_deg=5.0))
    assert [p.name for p in gusty][-4:] == ["nose up", "nose down", "roll right", "roll left"]
    down = gusty[-3].resampled(7)
    np.testing.assert_allclose(down.body_ypr_rad[:, 1] - glide_path(g, down.distance_m)
                               .body_ypr_rad[:, 1], math.radians(-4.0), atol=1e-12)


def test_coverage_map_draws_the_bound_over_the_plane():
    d = np.array([1800.0, 1000.0, 300.0, 50.0])
    nominal = glide_path(distances_m=d)
    on = evaluate("paper-3", atmosphere=2000.0, approach=nominal)
    h_gp = float(nominal.height_m[2])                  # the glide path at 300 m to go
    cmap = coverage_map("paper-3", "vertical", atmosphere=2000.0, distances_m=d,
                        nominal=nominal, offsets_m=np.array([5.0, h_gp, 100.0, 300.0]))
    assert cmap.sigma.shape == (4, 4) and cmap.quantity == "dy"
    np.testing.assert_allclose(cmap.nominal_m, nominal.height_m, rtol=1e-12)
    # The cell on the glide path is the path's own bound (same pose, same computation).
    assert cmap.sigma[1, 2] == pytest.approx(on.nominal.sigma_of("dy")[2], rel=1e-9)
    # 300 m up at 50 m to go the beacons are below the field of view: blind.
    assert np.isnan(cmap.sigma[3, 3]) and cmap.n_visible[3, 3] < 3
    lat = coverage_map("paper-3", "lateral", atmosphere=2000.0, distances_m=d,
                       nominal=nominal, offsets_m=np.array([-80.0, 0.0, 80.0]))
    # Symmetric layout: the lateral map is symmetric about the centreline (to rounding).
    np.testing.assert_allclose(np.nan_to_num(lat.sigma[0]), np.nan_to_num(lat.sigma[2]),
                               rtol=1e-6)
    assert lat.sigma[1] == pytest.approx(on.nominal.sigma_of("dz"), rel=1e-9)


def test_layout_shape_figures():
    s = layout_shape([[0, 0, 0], [10, 0, 0], [0, 5, 0]])
    assert s.planarity == pytest.approx(0.0, abs=1e-12) and not s.collinear
    assert layout_shape([[0, 0, 0], [1, 1, 1], [2, 2, 2]]).collinear


def test_quantities_and_rows():
    assert QUANTITIES == ("range", "dy", "dz", "roll", "pitch", "yaw")
    rows = quantity_rows([[-math.tan(math.radians(3.0)), 0.0]])[0]
    # ΔY error = δY + tan γ δX (the controller's dy = (y − gear) − (x_int − x) tan γ).
    np.testing.assert_allclose(rows[1], [math.tan(math.radians(3.0)), 1, 0, 0, 0, 0])
