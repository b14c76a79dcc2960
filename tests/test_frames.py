"""Frame conventions: checked against hand-worked geometry, not against the code itself."""

import numpy as np
import pytest

from autoland import frames

DEG = np.pi / 180.0


def test_runway_axes_right_handed_and_match_ned():
    # Runway heading 90° true (landing toward east): X = east, Z (right) = south, Y = up.
    c = frames.runway_from_ned(90 * DEG)
    np.testing.assert_allclose(c @ [0, 1, 0], [1, 0, 0], atol=1e-12)  # east -> X
    np.testing.assert_allclose(c @ [-1, 0, 0], [0, 0, 1], atol=1e-12)  # south -> Z (right)
    np.testing.assert_allclose(c @ [0, 0, -1], [0, 1, 0], atol=1e-12)  # up -> Y
    assert np.isclose(np.linalg.det(c), 1.0)
    # The rows of c are the runway axes in NED: X × Y = Z for a right-handed frame, at any
    # heading (here 30°: X = (cos 30°, sin 30°, 0), Z 90° to its right, Y up).
    c = frames.runway_from_ned(30 * DEG)
    np.testing.assert_allclose(np.cross(c[0], c[1]), c[2], atol=1e-12)
    np.testing.assert_allclose(c[0], [np.cos(30 * DEG), np.sin(30 * DEG), 0], atol=1e-12)
    np.testing.assert_allclose(c[2], [-np.sin(30 * DEG), np.cos(30 * DEG), 0], atol=1e-12)


def test_euler_round_trip_and_sign_semantics():
    rng = np.random.default_rng(1)
    for _ in range(50):
        ypr = rng.uniform([-np.pi, -1.4, -np.pi], [np.pi, 1.4, np.pi])
        np.testing.assert_allclose(frames.euler_from_dcm(frames.dcm_from_euler(*ypr)), ypr,
                                   atol=1e-10)
    # Positive yaw of 90° points the nose along runway +Z (to the right).
    c = frames.body_from_runway(90 * DEG, 0.0, 0.0)
    np.testing.assert_allclose(c.T @ [1, 0, 0], [0, 0, 1], atol=1e-12)
    # Positive pitch raises the nose (+Y).
    c = frames.body_from_runway(0.0, 30 * DEG, 0.0)
    nose = c.T @ [1, 0, 0]
    assert nose[1] == pytest.approx(np.sin(30 * DEG))
    # Positive roll lowers the right wing (body +y) toward −Y.
    c = frames.body_from_runway(0.0, 0.0, 20 * DEG)
    right_wing = c.T @ [0, 1, 0]
    assert right_wing[1] == pytest.approx(-np.sin(20 * DEG))


def test_projection_of_point_ahead_right_and_below():
    k = np.array([[1000.0, 0, 320], [0, 1000.0, 256], [0, 0, 1]])
    mount = frames.CameraMount()
    pose = frames.camera_pose_from_body([-100.0, 10.0, 0.0], [0, 0, 0], mount)
    # A point 100 m ahead, 10 m below and 5 m to the right.
    uv, ok = frames.project_points([[0.0, 0.0, 5.0]], pose, k)
    assert ok[0]
    np.testing.assert_allclose(uv[0], [320 + 1000 * 0.05, 256 + 1000 * 0.1])
    # Behind the camera: flagged, NaN pixels.
    uv, ok = frames.project_points([[-200.0, 0.0, 0.0]], pose, k)
    assert not ok[0] and np.all(np.isnan(uv[0]))


def test_pixel_yz_round_trip():
    k = np.array([[900.0, 0.5, 330], [0, 910.0, 250], [0, 0, 1]])
    yz = np.array([[0.01, -0.02], [-0.1, 0.2]])
    np.testing.assert_allclose(frames.pixel_to_image_yz(frames.image_yz_to_pixel(yz, k), k), yz)


def test_camera_mount_pitch_down_and_body_round_trip():
    mount = frames.CameraMount(position_body_m=(1.0, 0.0, 0.2), pitch_rad=-10 * DEG)
    pose = frames.camera_pose_from_body([-500.0, 30.0, 2.0], [3 * DEG, 2 * DEG, -1 * DEG], mount)
    pos, ypr = frames.body_pose_from_camera(pose, mount)
    np.testing.assert_allclose(pos, [-500.0, 30.0, 2.0], atol=1e-9)
    np.testing.assert_allclose(ypr, [3 * DEG, 2 * DEG, -1 * DEG], atol=1e-12)
    # Level aircraft, camera pitched 10° down: the optical axis points 10° below the horizon.
    pose = frames.camera_pose_from_body([0, 0, 0], [0, 0, 0], mount)
    axis = pose.camera_from_runway.T @ [1, 0, 0]
    np.testing.assert_allclose(axis, [np.cos(10 * DEG), -np.sin(10 * DEG), 0], atol=1e-12)
    # Image "up" (Y') stays in the vertical plane, tilted forward.
    up = pose.camera_from_runway.T @ [0, 1, 0]
    np.testing.assert_allclose(up, [np.sin(10 * DEG), np.cos(10 * DEG), 0], atol=1e-12)
