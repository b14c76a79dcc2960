"""From a camera pose fix to the body pose fix the navigators take.

The pose solver reports the camera's pose (optical centre, camera-FRD yaw/pitch/roll) and its
covariance; with a mount it also gives the body pose, but the covariance stays the camera's.
:func:`body_fix_from_camera` maps both through the mount -- body position = camera position −
C_rb · lever arm, body attitude = camera attitude composed with the inverse mount rotation --
and carries the covariance through the Jacobian of that map (central differences in the
angles), so that ``navigator.add_vision_fix(t, *body_fix_from_camera(...))`` gets a
consistent covariance.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from autoland import frames
from autoland.frames import FloatArray
from autoland.pose import model

_H_ANGLE = 1e-6  # central-difference step for the angles [rad]: error ~h² ≈ 1e-12 relative


def _body_params(cam_params: FloatArray, mount: frames.CameraMount) -> FloatArray:
    pose = frames.CameraPose(cam_params[:3], model.camera_from_runway(cam_params[3:]))
    pos, ypr = frames.body_pose_from_camera(pose, mount)
    return np.concatenate([pos, ypr])


def body_fix_from_camera(
    camera_position_m: ArrayLike,
    camera_ypr_rad: ArrayLike,
    covariance: ArrayLike,
    mount: frames.CameraMount,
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

    Returns
    -------
    body_position_m : ndarray (3,)
        Body reference point [m].
    body_ypr_rad : ndarray (3,)
        Aircraft yaw, pitch, roll [rad].
    body_covariance : ndarray (6, 6)
        Of the body's (X, Y, Z, yaw, pitch, roll) [m², m·rad, rad²].
    """
    cam = np.concatenate([np.asarray(camera_position_m, float),
                          np.asarray(camera_ypr_rad, float)])
    cov = np.asarray(covariance, dtype=float)
    body = _body_params(cam, mount)
    # The camera position enters linearly and leaves the attitude alone: those columns are
    # exactly (I; 0); only the three angle columns need differences.
    jac = np.zeros((6, 6))
    jac[0, 0] = jac[1, 1] = jac[2, 2] = 1.0
    for k in range(3, 6):
        h = _H_ANGLE
        plus, minus = cam.copy(), cam.copy()
        plus[k] += h
        minus[k] -= h
        d = _body_params(plus, mount) - _body_params(minus, mount)
        d[3:] = frames.wrap_angle(d[3:])
        jac[:, k] = d / (2.0 * h)
    out = jac @ cov @ jac.T
    return body[:3], body[3:], 0.5 * (out + out.T)
