"""From a camera pose fix to the body pose fix the navigators take.

The pose solver reports the camera's pose (optical centre, camera-FRD yaw/pitch/roll) and its
covariance; with a mount it also gives the body pose, but the covariance stays the camera's.
:func:`body_fix_from_camera` maps both through the mount -- body position = camera position −
C_rb · lever arm, body attitude = camera attitude composed with the inverse mount rotation --
and carries the covariance through the Jacobian of that map, so that
``navigator.add_vision_fix(t, *body_fix_from_camera(...))`` gets a consistent covariance.

The Jacobian is analytic. A small change of the camera's Euler angles δa_c turns the camera
(and so the rigidly mounted body) by δα = E(a_c) δa_c in runway NED, E being the map from
Z-Y-X Euler rates to the parent-frame rotation vector; the body angles then change by
E(a_b)⁻¹ δα, and the body point, hanging at the lever arm w (NED) from the camera, by
R_rn [w]× δα. ``tests/test_sim_vision.py`` holds it to central differences of the map itself.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from autoland import frames
from autoland.frames import FloatArray
from autoland.pose import model


def euler_rate_matrix(ypr_rad: ArrayLike) -> FloatArray:
    """E with ω_parent = E · (ψ̇, θ̇, φ̇) for the Z-Y-X sequence of :func:`frames.dcm_from_euler`.

    Singular at pitch ±90°, where yaw and roll are not separate angles.

    Parameters
    ----------
    ypr_rad : array_like (3,)
        Yaw, pitch, roll [rad] (roll does not enter).

    Returns
    -------
    ndarray (3, 3)
    """
    yaw, pitch, _ = (float(a) for a in ypr_rad)
    cy, sy, cp, sp = math.cos(yaw), math.sin(yaw), math.cos(pitch), math.sin(pitch)
    return np.array([[0.0, -sy, cy * cp], [0.0, cy, sy * cp], [1.0, 0.0, -sp]])


def _skew(w: FloatArray) -> FloatArray:
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def body_fix_from_camera(
    camera_position_m: ArrayLike,
    camera_ypr_rad: ArrayLike,
    covariance: ArrayLike,
    mount: frames.CameraMount,
    body_pose: tuple[ArrayLike, ArrayLike] | None = None,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Body pose and its covariance from a camera pose and its covariance.

    Parameters
    ----------
    camera_position_m : array (3,)
        Optical centre, runway frame [m] (``PoseFix.position_m``).
    camera_ypr_rad : array (3,)
        Camera-FRD yaw, pitch, roll relative to runway NED [rad] (``PoseFix.ypr_rad``).
    covariance : array (6, 6)
        Of the camera's (X, Y, Z, yaw, pitch, roll) [m², m·rad, rad²] (``PoseFix.covariance``).
    mount : frames.CameraMount
    body_pose : (position (3,), ypr (3,)), optional
        The body pose of this camera pose if already known (the solver's
        ``PoseFix.body_position_m``, ``body_ypr_rad``), to save recomputing it.

    Returns
    -------
    body_position_m : ndarray (3,)
        Body reference point [m].
    body_ypr_rad : ndarray (3,)
        Aircraft yaw, pitch, roll [rad].
    body_covariance : ndarray (6, 6)
        Of the body's (X, Y, Z, yaw, pitch, roll) [m², m·rad, rad²].
    """
    camera_ypr = np.asarray(camera_ypr_rad, dtype=float)
    if body_pose is None:
        pose = frames.CameraPose(np.asarray(camera_position_m, dtype=float),
                                 model.camera_from_runway(camera_ypr))
        body_position, body_ypr = frames.body_pose_from_camera(pose, mount)
    else:
        body_position = np.asarray(body_pose[0], dtype=float)
        body_ypr = np.asarray(body_pose[1], dtype=float)
    cov = np.asarray(covariance, dtype=float)
    # Lever arm in runway NED: the body's NED-from-body DCM applied to the body-frame lever.
    lever_ned = frames.dcm_from_euler(*body_ypr).T @ np.asarray(mount.position_body_m, float)
    e_cam = euler_rate_matrix(camera_ypr)
    # The camera position enters linearly and leaves the attitude alone: columns (I; 0).
    jac = np.zeros((6, 6))
    jac[0, 0] = jac[1, 1] = jac[2, 2] = 1.0
    jac[3:, 3:] = np.linalg.solve(euler_rate_matrix(body_ypr), e_cam)
    jac[:3, 3:] = frames.RUNWAY_FROM_NED @ _skew(lever_ned) @ e_cam
    out = jac @ cov @ jac.T
    return body_position, body_ypr, 0.5 * (out + out.T)
