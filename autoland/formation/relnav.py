"""Relative navigation from the camera, first piece: the follower's pose in the leader's frame
from one image of the leader's tags, with no prior.

The landing's zero approximation (:mod:`autoland.pose.zero`) is built for runway beacons
ahead and below; for a constellation on a moving body seen from behind (``leader-5``) the
image-only start is OpenCV's SQPnP (a global solver of the PnP problem for n ≥ 3 points, any
layout), and the project's Newton step (:func:`autoland.pose.solve`) then refines it and gives
the covariance. The tags are in the leader's frame (X forward, Y up, Z right, like the runway
frame), so the pose comes out in that frame: the follower's body position relative to the
leader and its attitude relative to the leader's.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from autoland import frames
from autoland.pose.opencv import solve_cv
from autoland.pose.solver import PoseFix, solve


def leader_relative_fix(
    image_px: ArrayLike,
    tags_m: ArrayLike,
    camera_matrix: ArrayLike,
    mount: frames.CameraMount,
    prior=None,
    noise_px: float = 0.3,
    steps: int = 1,
) -> PoseFix:
    """The follower's body pose in the leader's frame from the image of identified tags.

    Parameters
    ----------
    image_px : array (n, 2)
        Tag image centres, OpenCV pixels [px], rows in the order of ``tags_m``.
    tags_m : array (n, 3)
        Tag positions in the leader's frame [m].
    camera_matrix : array (3, 3)
        Follower camera's K [px].
    mount : CameraMount
        Follower's camera mount.
    prior : optional
        Camera pose to start from (tracking; see :func:`autoland.pose.solve`); None: the
        image-only SQPnP start.
    noise_px : float
        One-sigma centroid noise per axis [px] (covariance and residual test).
    steps : int
        Newton steps after the start [-].

    Returns
    -------
    PoseFix
        In the leader's frame; invalid (with the reason) when SQPnP finds nothing.
    """
    img = np.asarray(image_px, dtype=float)
    tags = np.asarray(tags_m, dtype=float)
    cam = np.asarray(camera_matrix, dtype=float)
    if prior is None and img.shape[0] >= 3 and np.all(np.isfinite(img)):
        start = solve_cv("SQPNP", img, tags, cam)
        if start is not None:
            prior = start
    return solve(img, tags, cam, prior=prior, steps=steps, mount=mount, noise_px=noise_px)
