"""The peer: an OpenCV ArUco marker of the same printed size, on the same frames.

The marker (4×4 dictionary, id 0, its black border included) is printed as a square as wide
as the ring target's outer ring (36 cm for seed-001) on a board of the same size and the same
print reflectances, so :func:`autoland.marker.render.render` draws it through the same camera,
poses, noise and lighting. It is detected by ``cv2.aruco.ArucoDetector`` with its default
parameters and sub-pixel corner refinement, and its pose solved by ``cv2.solvePnP`` with
``SOLVEPNP_IPPE_SQUARE`` on its four corners.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import cv2
import numpy as np
from numpy.typing import NDArray

from autoland.marker.pose import MarkerFix
from autoland.marker.target import Target
from autoland.sensor.camera import Camera

FloatArray = NDArray[np.float64]
DICTIONARY = cv2.aruco.DICT_4X4_50


@dataclass(frozen=True)
class ArucoBoard:
    """An ArUco marker on a white board, with :class:`Target`'s rendering interface.

    Parameters
    ----------
    side_m : float
        Printed side of the marker, border included [m].
    board_half_size_m : float
        Half the board's side [m].
    dark_reflectance, light_reflectance : float
        Print reflectances [-].
    marker_id : int
        Marker id in the 4×4 dictionary.
    """

    side_m: float
    board_half_size_m: float
    dark_reflectance: float
    light_reflectance: float
    marker_id: int = 0

    @classmethod
    def like(cls, target: Target) -> ArucoBoard:
        """The peer of ``target``: as wide as its outer ring, same board and print.

        Parameters
        ----------
        target : Target
            The ring target.
        """
        return cls(side_m=2 * target.pairs[0].ring_outer_radius_m,
                   board_half_size_m=target.board_half_size_m,
                   dark_reflectance=target.dark_reflectance,
                   light_reflectance=target.light_reflectance)

    @cached_property
    def cells(self) -> NDArray[np.bool_]:
        """Dark cells, row 0 at the marker's top (+y) [-]."""
        d = cv2.aruco.getPredefinedDictionary(DICTIONARY)
        n = d.markerSize + 2
        img = cv2.aruco.generateImageMarker(d, self.marker_id, n, borderBits=1)
        return img < 128

    @property
    def corners_m(self) -> FloatArray:
        """Corners in the marker frame in ArUco's order (top-left, top-right, bottom-right,
        bottom-left; top is +y), z = 0, shape (4, 3) [m]."""
        a = self.side_m / 2
        return np.array([[-a, a, 0.0], [a, a, 0.0], [a, -a, 0.0], [-a, -a, 0.0]])

    def reflectance(self, xy_m: FloatArray) -> NDArray[np.float32]:
        """Reflectance at marker-plane points (..., 2) [-]; NaN off the board.

        Parameters
        ----------
        xy_m : array (..., 2)
            Points in the marker plane [m].
        """
        x, y = xy_m[..., 0], xy_m[..., 1]
        n = self.cells.shape[0]
        with np.errstate(invalid="ignore"):
            col = np.floor((x + self.side_m / 2) / self.side_m * n)
            row = np.floor((self.side_m / 2 - y) / self.side_m * n)
        inside = (col >= 0) & (col < n) & (row >= 0) & (row < n)
        ci = np.where(inside, col, 0).astype(int)
        ri = np.where(inside, row, 0).astype(int)
        dark = inside & self.cells[ri, ci]
        out = np.where(dark, self.dark_reflectance, self.light_reflectance).astype(np.float32)
        off = ~((np.abs(x) <= self.board_half_size_m) & (np.abs(y) <= self.board_half_size_m))
        out[off] = np.nan
        return out


def aruco_detector() -> cv2.aruco.ArucoDetector:
    """OpenCV's ArUco detector with default parameters and sub-pixel corner refinement."""
    params = cv2.aruco.DetectorParameters()
    params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
    return cv2.aruco.ArucoDetector(cv2.aruco.getPredefinedDictionary(DICTIONARY), params)


def aruco_pose(image: NDArray[np.uint8], board: ArucoBoard, camera: Camera,
               detector: cv2.aruco.ArucoDetector) -> MarkerFix:
    """Detect the board's marker and solve its pose (IPPE square).

    Parameters
    ----------
    image : ndarray (H, W) uint8
        The frame [DN].
    board : ArucoBoard
        The marker.
    camera : Camera
        Intrinsics and distortion.
    detector : cv2.aruco.ArucoDetector
        From :func:`aruco_detector`.
    """
    corners, ids, _rej = detector.detectMarkers(image)
    eye = np.eye(3)
    if ids is None or board.marker_id not in ids.ravel():
        return MarkerFix(eye, np.zeros(3), False, "marker not detected", method="aruco")
    c = corners[int(np.flatnonzero(ids.ravel() == board.marker_id)[0])].reshape(4, 2)
    ok, rvec, tvec = cv2.solvePnP(board.corners_m, c.astype(np.float64), camera.camera_matrix(),
                                  camera.dist_coeffs(), flags=cv2.SOLVEPNP_IPPE_SQUARE)
    if not ok:
        return MarkerFix(eye, np.zeros(3), False, "solvePnP failed", method="aruco")
    r, _ = cv2.Rodrigues(rvec)
    return MarkerFix(r, tvec.ravel(), True, "", method="aruco", points=4)
