"""Vision in the loop: the default UAV lands from what its photomatrix sees, GPS-denied, with
GPS spoofed, and through a 2 s loss of the beacons."""

import numpy as np
import pytest

from autoland.flight import ApproachStart
from autoland.sim import Scenario, run
from autoland.sim.vision import VisionConfig


def _fly(navigator="vision-ins", fidelity="analytic", seed=0, **kw):
    vision = VisionConfig(visibility_m=2000.0, fidelity=fidelity, **kw.pop("vision", {}))
    return run(Scenario(start=ApproachStart(distance_m=1500.0), navigator=navigator,
                        vision=vision, seed=seed, **kw))


@pytest.mark.slow
@pytest.mark.parametrize("fidelity", ["analytic", "pixels"])
def test_gps_denied_vision_landing(fidelity):
    r = _fly(fidelity=fidelity)
    s = r.summary
    assert s["success"], s["reason"]
    # Navigation error at the 15 m gate under 0.5 m, the default UAV's touchdown box half width
    # from the centreline (max_abs_z_m in aircraft/profiles/autoland-uav.toml [performance]),
    # which the fixes keep far below (beacons ~500 m ahead: a few cm of fix error); touchdown
    # inside that box.
    assert s["nav_error_at_gate_m"] < 0.5
    assert abs(s["touchdown_z_m"]) < 0.5
    assert s["vision_fixes"] > 0.9 * s["vision_frames"]
    assert s["vision_first_fix_range_m"] > 1000.0
    assert len(r.vision) == s["vision_frames"] and any(f.tracking for f in r.vision)
    assert r.vision.n_fixes == s["vision_fixes"]
    _assert_centroids_are_the_beacon_images(r, fidelity)


def _assert_centroids_are_the_beacon_images(r, fidelity):
    """The recorded centroids are where the beacons image from the truth pose of their frame
    (a frame is taken on a loop tick, so the series has its exact truth). The analytic
    fidelity draws them with the centroid bound (~0.05-0.3 px here), the detector measures
    them near it; 1.5 px is > 5 sigma of either and far below the ~10 px a wrong beacon or a
    frame-time slip at 24 m/s close in would give."""
    from autoland import frames
    from autoland.flight.profile import load_profile
    from autoland.rng import module_rngs, run_seed_sequence
    from autoland.sim.vision import VisionPipeline

    mount = load_profile("autoland-uav").mount
    rngs = module_rngs(run_seed_sequence(0))
    pipe = VisionPipeline(VisionConfig(visibility_m=2000.0, fidelity=fidelity), mount,
                          rngs["sensor"], rngs["vision"])
    ids = pipe.constellation.ids
    ser = r.series
    checked = 0
    for frame in r.vision.frames[::7]:
        if not frame.has_fix:
            continue
        assert len(frame.beacon_ids) == len(frame.u_px) == frame.n_found >= 3
        i = int(np.argmin(np.abs(ser["t_s"] - frame.t_s)))
        assert abs(ser["t_s"][i] - frame.t_s) < 1e-6
        ypr = np.radians([ser["yaw_deg"][i], ser["pitch_deg"][i], ser["roll_deg"][i]])
        pose = frames.camera_pose_from_body([ser["x_m"][i], ser["y_m"][i], ser["z_m"][i]], ypr,
                                            mount)
        uv_true = pipe.camera.project(pipe.beacons_m, pose)[0]
        rows = [ids.index(b) for b in frame.beacon_ids]
        got = frame.uv_px
        assert np.abs(got - uv_true[rows]).max() < 1.5, (frame.t_s, got, uv_true[rows])
        checked += 1
    assert checked > 50
    # The recorded estimation errors are navigation minus truth.
    err = np.column_stack([r.series["nav_err_x_m"], r.series["nav_err_y_m"],
                           r.series["nav_err_z_m"]])
    nav = np.column_stack([r.series["nav_x_m"], r.series["nav_y_m"], r.series["nav_z_m"]])
    truth = np.column_stack([r.series["x_m"], r.series["y_m"], r.series["z_m"]])
    np.testing.assert_allclose(err, nav - truth, atol=1e-9)


@pytest.mark.slow
def test_gps_spoof_is_detected_and_excluded():
    faults = {"gps_fault": "spoof", "start": {"height_m": 60.0}, "rate_m_s": 2.0}
    s = _fly(navigator="vision-gps-ins", nav_options={"faults": faults}).summary
    assert s["success"], s["reason"]
    assert any("GPS excluded" in e for e in s["nav_events"]), s["nav_events"]
    assert s["nav_error_at_gate_m"] < 0.5


@pytest.mark.slow
def test_beacons_lost_for_two_seconds_coasts_and_reacquires():
    s = _fly(vision={"obscured_s": ((30.0, 32.0),)}).summary
    assert s["success"], s["reason"]
    assert not s["go_around"]
    events = " | ".join(s["nav_events"])
    # Lost within 0.5 s of the patch, reacquired within 0.5 s of its end.
    lost = [e for e in s["nav_events"] if "vision lost" in e and 30.0 <= float(e.split()[0]) < 31.0]
    back = [e for e in s["nav_events"] if "reacquired" in e and 32.0 <= float(e.split()[0]) < 32.5]
    assert lost and back, events


@pytest.mark.slow
def test_camera_latency_fixes_are_fused_at_their_time_of_validity():
    """A fix reaches the navigator `latency_s` after its frame; the navigator fuses it at the
    frame's time (it extrapolates over the lag). With 100 ms of latency -- three times the
    default, half the navigator's staleness limit -- the approach must still land with the
    gate navigation error of the zero-latency run's order (a few cm, < 0.5 m: the touchdown
    box's half width, as in test_gps_denied_vision_landing), and the frames logged must carry
    their capture times on the camera's 25 Hz grid, not the delivery times."""
    r = _fly(vision={"latency_s": 0.1})
    s = r.summary
    assert s["success"], s["reason"]
    assert s["nav_error_at_gate_m"] < 0.5
    assert s["vision_fixes"] > 0.9 * s["vision_frames"]
    t = r.vision.times_s()
    frame_index = t * 25.0
    # the loop's 60 Hz tick quantises capture times to within one tick of the 25 Hz grid
    assert np.all(np.abs(frame_index - np.round(frame_index)) * 0.04 < 1.0 / 60.0 + 1e-9)
    assert np.all(np.diff(t) > 0)
    with pytest.raises(ValueError, match="latency"):
        VisionConfig(latency_s=0.5)


@pytest.mark.slow
def test_no_landing_on_dead_reckoning_without_the_beacons():
    """GPS jammed 1000 m out, 400 m visibility by day: the beacons are not acquired before
    the decision height, and ~25 s of INS + compass dead reckoning leaves the navigator
    "valid" by LPV-200's 40 m alert limit but far from landing grade. The approach must end in
    a go-around at the gate on the lateral protection level (the profile's gate_max_lpl_m), not in a
    landing on dead reckoning (before the landing-grade gate, 28 of 40 such runs landed and 11
    more never stopped in the rollout)."""
    from autoland.flight.profile import load_profile

    limit = load_profile("autoland-uav").gains["gate_max_lpl_m"]
    r = run(Scenario(start=ApproachStart(distance_m=1500.0), navigator="vision-gps-ins",
                     vision=VisionConfig(visibility_m=400.0, power="auto"), seed=2,
                     nav_options={"faults": {"gps_fault": "jam",
                                             "start": {"distance_m": 1000.0}}}))
    s = r.summary
    # The beacons give at most a few fixes in the whole approach (two, 330 m out, 100 m
    # before the gate at ~230 m): never enough to make the navigation landing grade.
    assert s["vision_fixes"] <= 5, s["vision_fixes"]
    assert s["go_around"] and "lateral PL" in s["reason"] and "decision height" in s["reason"], s
    assert float(s["reason"].split("lateral PL ")[1].split(" m")[0]) > limit
    # With the beacons in view the same jam lands: vision keeps the protection level at cm.
    r = run(Scenario(start=ApproachStart(distance_m=1500.0), navigator="vision-gps-ins",
                     vision=VisionConfig(visibility_m=2000.0), seed=2,
                     nav_options={"faults": {"gps_fault": "jam",
                                             "start": {"distance_m": 1000.0}}}))
    assert r.success, r.reason
