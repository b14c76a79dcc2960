"""Reference frames, rotations and the camera projection: the one place they are defined.

Runway frame OXYZ (the paper's): origin at the runway threshold on the centreline, X along the
centreline in the landing direction, Y up, Z = X × Y (to the right looking down the runway).
An approaching aircraft has X < 0.

Runway-aligned NED frame (N'): x_N' = X, y_N' = Z, z_N' = −Y. Aircraft attitude is the
standard aerospace Z-Y-X Euler sequence (yaw ψ, pitch υ/θ, roll γ/φ) of the body frame
relative to N', so yaw is heading minus runway heading (positive nose right, toward +Z), pitch
is positive nose up and roll positive right wing down.

Body frame: forward-right-down (FRD), as JSBSim's; body rates p, q, r and specific force are
given in it.

Camera frame O'X'Y'Z' (the paper's): X' along the optical axis, Y' up in the image, Z' to the
right in the image (Z' = X' × Y'). Its orientation relative to the body is given as the yaw,
pitch and roll of the camera's forward-right-down triad (X', Z', −Y') relative to the body FRD
triad; a camera looking 5° below the nose has mount pitch −5°.

Pixels follow OpenCV (u right, v down, origin at the top-left pixel's corner convention of
OpenCV's camera matrix): u = c_u + f_u z'/x', v = c_v − f_v y'/x'. The conversion between the
paper's image coordinates (y, z) and pixels is :func:`image_yz_to_pixel` /
:func:`pixel_to_image_yz`, nowhere else.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

# Runway frame -> runway-aligned NED: rows are N' axes written in runway coordinates.
NED_FROM_RUNWAY: FloatArray = np.array(
    [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]]
)
RUNWAY_FROM_NED = NED_FROM_RUNWAY.T

# Camera frame (X' optical axis, Y' up, Z' right) -> camera FRD triad (X', Z', -Y').
CAMFRD_FROM_CAMERA: FloatArray = np.array(
    [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]]
)


def rot_x(angle_rad: float) -> FloatArray:
    """Frame rotation about x (passive): coordinates in the rotated frame = R @ v.

    Parameters
    ----------
    angle_rad : float
        Rotation angle [rad].
    """
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]])


def rot_y(angle_rad: float) -> FloatArray:
    """Frame rotation about y (passive).

    Parameters
    ----------
    angle_rad : float
        Rotation angle [rad].
    """
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


def rot_z(angle_rad: float) -> FloatArray:
    """Frame rotation about z (passive).

    Parameters
    ----------
    angle_rad : float
        Rotation angle [rad].
    """
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    return np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])


def dcm_from_euler(yaw_rad: float, pitch_rad: float, roll_rad: float) -> FloatArray:
    """Direction-cosine matrix of a Z-Y-X Euler sequence: v_child = C @ v_parent.

    Parameters
    ----------
    yaw_rad, pitch_rad, roll_rad : float
        Yaw ψ, pitch θ (the paper's υ), roll φ (the paper's γ) [rad].
    """
    return rot_x(roll_rad) @ rot_y(pitch_rad) @ rot_z(yaw_rad)


def euler_from_dcm(dcm: ArrayLike) -> FloatArray:
    """Inverse of :func:`dcm_from_euler`: (yaw, pitch, roll) [rad] of v_child = C @ v_parent.

    Parameters
    ----------
    dcm : array (3, 3)
        Direction-cosine matrix C of v_child = C @ v_parent [-].
    """
    c = np.asarray(dcm, dtype=float)
    pitch = -np.arcsin(np.clip(c[0, 2], -1.0, 1.0))
    yaw = np.arctan2(c[0, 1], c[0, 0])
    roll = np.arctan2(c[1, 2], c[2, 2])
    return np.array([yaw, pitch, roll])


def body_from_runway(yaw_rad: float, pitch_rad: float, roll_rad: float) -> FloatArray:
    """DCM taking runway-frame vectors to body FRD: v_body = C @ v_runway.

    Parameters
    ----------
    yaw_rad : float
        Yaw ψ [rad].
    pitch_rad : float
        Pitch θ (the paper's υ) [rad].
    roll_rad : float
        Roll φ (the paper's γ) [rad].
    """
    return dcm_from_euler(yaw_rad, pitch_rad, roll_rad) @ NED_FROM_RUNWAY


def runway_from_ned(runway_heading_rad: float) -> FloatArray:
    """DCM taking local true-NED vectors to the runway frame: v_runway = C @ v_ned.

    Parameters
    ----------
    runway_heading_rad : float
        True heading of the landing direction [rad], clockwise from true north.
    """
    return RUNWAY_FROM_NED @ rot_z(runway_heading_rad)


def wrap_angle(angle_rad: ArrayLike) -> FloatArray:
    """Wrap angles to [−π, π) [rad].

    Parameters
    ----------
    angle_rad : array_like
        Angles [rad].
    """
    a = np.asarray(angle_rad, dtype=float)
    return (a + np.pi) % (2.0 * np.pi) - np.pi


@dataclass(frozen=True)
class CameraMount:
    """Where the camera sits on the airframe and where it looks.

    Parameters
    ----------
    position_body_m : tuple of float
        Camera optical centre relative to the body reference point, body FRD [m].
    yaw_rad, pitch_rad, roll_rad : float
        Orientation of the camera's forward-right-down triad relative to body FRD [rad];
        ``pitch_rad = -0.087`` looks 5° below the nose.
    """

    position_body_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    yaw_rad: float = 0.0
    pitch_rad: float = 0.0
    roll_rad: float = 0.0

    def camera_from_body(self) -> FloatArray:
        """DCM taking body FRD vectors to the camera frame (X' axis, Y' up, Z' right)."""
        camfrd_from_body = dcm_from_euler(self.yaw_rad, self.pitch_rad, self.roll_rad)
        return CAMFRD_FROM_CAMERA.T @ camfrd_from_body


@dataclass(frozen=True)
class CameraPose:
    """Camera pose in the runway frame.

    Parameters
    ----------
    position_m : ndarray (3,)
        Optical centre in the runway frame [m].
    camera_from_runway : ndarray (3, 3)
        DCM, v_camera = C @ v_runway.
    """

    position_m: FloatArray
    camera_from_runway: FloatArray = field(repr=False)


def camera_pose_from_body(
    body_position_m: ArrayLike, ypr_rad: ArrayLike, mount: CameraMount
) -> CameraPose:
    """Camera pose from the aircraft's body pose and the camera mount.

    Parameters
    ----------
    body_position_m : array (3,)
        Body reference point in the runway frame [m].
    ypr_rad : array (3,)
        Aircraft yaw, pitch, roll relative to the runway [rad].
    mount : CameraMount
    """
    yaw, pitch, roll = np.asarray(ypr_rad, dtype=float)
    c_br = body_from_runway(yaw, pitch, roll)
    position = np.asarray(body_position_m, dtype=float) + c_br.T @ np.asarray(
        mount.position_body_m, dtype=float
    )
    return CameraPose(position_m=position, camera_from_runway=mount.camera_from_body() @ c_br)


def body_pose_from_camera(pose: CameraPose, mount: CameraMount) -> tuple[FloatArray, FloatArray]:
    """Inverse of :func:`camera_pose_from_body`: (body position [m], yaw/pitch/roll [rad]).

    Parameters
    ----------
    pose : CameraPose
        Camera position [m] and orientation in the runway frame.
    mount : CameraMount
        Camera position in the body frame [m] and its attitude on the body [rad].
    """
    c_br = mount.camera_from_body().T @ pose.camera_from_runway
    ypr = euler_from_dcm(c_br @ RUNWAY_FROM_NED)
    position = pose.position_m - c_br.T @ np.asarray(mount.position_body_m, dtype=float)
    return position, ypr


def image_yz_to_pixel(yz: ArrayLike, camera_matrix: ArrayLike) -> FloatArray:
    """Paper image coordinates (y up, z right, in focal-length units y'/x', z'/x') to pixels.

    Parameters
    ----------
    yz : array (..., 2)
        Normalised image coordinates (y = y'/x', z = z'/x') [-].
    camera_matrix : array (3, 3)
        OpenCV intrinsic matrix K [px].
    """
    k = np.asarray(camera_matrix, dtype=float)
    yz = np.asarray(yz, dtype=float)
    u = k[0, 2] + k[0, 0] * yz[..., 1] + k[0, 1] * (-yz[..., 0])
    v = k[1, 2] - k[1, 1] * yz[..., 0]
    return np.stack([u, v], axis=-1)


def pixel_to_image_yz(uv: ArrayLike, camera_matrix: ArrayLike) -> FloatArray:
    """Inverse of :func:`image_yz_to_pixel`: pixels (u right, v down) to normalised (y, z).

    Parameters
    ----------
    uv : array (..., 2)
        Pixel coordinates, u right, v down [px].
    camera_matrix : array (3, 3)
        Camera intrinsics K [px].
    """
    k = np.asarray(camera_matrix, dtype=float)
    uv = np.asarray(uv, dtype=float)
    y = (k[1, 2] - uv[..., 1]) / k[1, 1]
    z = (uv[..., 0] - k[0, 2] + k[0, 1] * y) / k[0, 0]
    return np.stack([y, z], axis=-1)


def project_points(
    points_runway_m: ArrayLike, pose: CameraPose, camera_matrix: ArrayLike
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """Project runway-frame points to pixels (ideal pinhole, no distortion).

    Parameters
    ----------
    points_runway_m : array (n, 3)
        Points in the runway frame [m].
    pose : CameraPose
        Camera position [m] and orientation in the runway frame.
    camera_matrix : array (3, 3)
        Camera intrinsics K [px].

    Returns
    -------
    uv : ndarray (n, 2)
        Pixel coordinates [px]; NaN for points not in front of the camera.
    in_front : ndarray (n,) of bool
        True where the point has x' > 0.
    """
    p = np.atleast_2d(np.asarray(points_runway_m, dtype=float))
    pc = (p - pose.position_m) @ pose.camera_from_runway.T
    in_front = pc[:, 0] > 1e-9
    with np.errstate(divide="ignore", invalid="ignore"):
        yz = np.where(in_front[:, None], pc[:, 1:3] / pc[:, :1], np.nan)
    return image_yz_to_pixel(yz, camera_matrix), in_front
