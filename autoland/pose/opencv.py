"""OpenCV's PnP solvers on the same frames as :func:`autoland.pose.solve`, for comparison.

OpenCV's camera frame is x right, y down, z forward; the paper's camera frame (frames.py) is
X' forward, Y' up, Z' right, with the same pixels (u = c_u + f z'/x' = c_u + f x_cv/z_cv,
v = c_v − f y'/x' = c_v + f y_cv/z_cv). Hence X' = z_cv, Y' = −y_cv, Z' = x_cv, i.e.
``camera_from_runway = CAMERA_FROM_CV @ R_cv`` and the optical centre is −R_cvᵀ t.
``tests/test_pose.py`` checks this against :func:`frames.project_points`.

Root choice for the multi-solution methods (P3P, AP3P, IPPE) is by a prior: the root whose
camera position is nearest to the prior's.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from autoland.pose import model

FloatArray = NDArray[np.float64]

CAMERA_FROM_CV: FloatArray = np.array([[0.0, 0.0, 1.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]])
METHODS = ("P3P", "AP3P", "SQPNP", "ITERATIVE", "EPNP", "IPPE")


def is_coplanar(beacons_m: FloatArray, tol_m: float = 1e-6) -> bool:
    """True if the beacons lie in one plane (within ``tol_m`` [m]).

    Parameters
    ----------
    beacons_m : array (n, 3)
        Beacon positions, runway frame [m].
    tol_m : float
        Largest distance from the best-fit plane [m].
    """
    b = np.asarray(beacons_m, dtype=float)
    s = np.linalg.svd(b - b.mean(axis=0), compute_uv=False)
    return bool(s[-1] <= tol_m * np.sqrt(len(b)))


def applicable(method: str, beacons_m: FloatArray) -> bool:
    """Whether OpenCV accepts this method for the layout (n and coplanarity).

    Parameters
    ----------
    method : str
        OpenCV method name (:data:`METHODS`).
    beacons_m : array (n, 3)
        Beacon positions, runway frame [m].
    """
    n = len(beacons_m)
    if method in ("P3P", "AP3P", "SQPNP", "ITERATIVE"):
        return n >= 3
    if method == "EPNP":
        return n >= 4
    if method == "IPPE":
        return n >= 4 and is_coplanar(beacons_m)
    raise ValueError(f"unknown method {method!r}; expected one of {METHODS}")


def pose_from_cv(rvec: FloatArray, tvec: FloatArray) -> FloatArray:
    """OpenCV (rvec, tvec) → (X, Y, Z [m], yaw, pitch, roll [rad]) of the camera.

    Parameters
    ----------
    rvec : array (3,)
        OpenCV rotation vector [rad].
    tvec : array (3,)
        OpenCV translation [m].
    """
    import cv2

    r_cv, _ = cv2.Rodrigues(np.asarray(rvec, dtype=float).reshape(3, 1))
    c = CAMERA_FROM_CV @ r_cv
    pos = -r_cv.T @ np.asarray(tvec, dtype=float).reshape(3)
    return np.concatenate([pos, model.ypr_from_camera_dcm(c)])


def cv_from_pose(params: FloatArray) -> tuple[FloatArray, FloatArray]:
    """(X, Y, Z, yaw, pitch, roll) → OpenCV (rvec, tvec).

    Parameters
    ----------
    params : array (6,)
        Camera X, Y, Z [m] and yaw, pitch, roll [rad].
    """
    import cv2

    c = model.camera_from_runway(np.asarray(params[3:], dtype=float))
    r_cv = CAMERA_FROM_CV.T @ c
    rvec, _ = cv2.Rodrigues(r_cv)
    return rvec, -r_cv @ np.asarray(params[:3], dtype=float)


def solve_cv(method: str, image_px: FloatArray, beacons_m: FloatArray,
             camera_matrix: FloatArray, prior: FloatArray | None = None) -> FloatArray | None:
    """Pose by an OpenCV solver, or None if it fails or returns nothing.

    Parameters
    ----------
    method : str
        One of :data:`METHODS`.
    image_px : ndarray (n, 2)
        Pixels [px].
    beacons_m : ndarray (n, 3)
        Runway frame [m].
    camera_matrix : ndarray (3, 3)
        K [px].
    prior : ndarray (6,), optional
        Camera pose used to pick among roots (P3P, AP3P, IPPE) and as the initial guess of
        ITERATIVE [m, rad]. P3P and AP3P use the first three beacons only.

    Returns
    -------
    ndarray (6,) or None
        (X, Y, Z [m], yaw, pitch, roll [rad]).
    """
    import cv2

    obj = np.ascontiguousarray(beacons_m, dtype=float).reshape(-1, 1, 3)
    img = np.ascontiguousarray(image_px, dtype=float).reshape(-1, 1, 2)
    flag = getattr(cv2, f"SOLVEPNP_{method}")
    try:
        if method in ("P3P", "AP3P"):
            count, rvecs, tvecs = cv2.solveP3P(obj[:3], img[:3], camera_matrix, None, flags=flag)
        elif method == "IPPE":
            count, rvecs, tvecs, _ = cv2.solvePnPGeneric(obj, img, camera_matrix, None,
                                                         flags=flag)
        elif method == "ITERATIVE":
            if prior is None:
                ok, rvec, tvec = cv2.solvePnP(obj, img, camera_matrix, None, flags=flag)
            else:
                r0, t0 = cv_from_pose(prior)
                ok, rvec, tvec = cv2.solvePnP(obj, img, camera_matrix, None, r0.copy(),
                                              t0.reshape(3, 1).copy(),
                                              useExtrinsicGuess=True, flags=flag)
            count, rvecs, tvecs = (1, [rvec], [tvec]) if ok else (0, [], [])
        else:
            ok, rvec, tvec = cv2.solvePnP(obj, img, camera_matrix, None, flags=flag)
            count, rvecs, tvecs = (1, [rvec], [tvec]) if ok else (0, [], [])
    except cv2.error:
        return None
    if not count:
        return None
    poses = [pose_from_cv(rvecs[k], tvecs[k]) for k in range(int(count))]
    poses = [p for p in poses if np.all(np.isfinite(p))]
    if not poses:
        return None
    if prior is None or len(poses) == 1:
        return poses[0]
    d = [np.linalg.norm(p[:3] - np.asarray(prior[:3])) for p in poses]
    return poses[int(np.argmin(d))]
