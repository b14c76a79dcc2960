"""Zero approximation of the camera pose from image geometry alone (first acquisition).

The construction (derived in ``docs/pose.md``) uses three beacons:

1. the *baseline pair* (i, j): the pair whose image angle θ_ij per metre of true separation
   D_ij is largest, i.e. the pair seen least foreshortened (for the runway layouts, the pair
   abeam 300 m, or the threshold pair);
2. the *equal-range assumption*: the camera is taken to be equidistant from i and j, which
   is exact when the baseline is perpendicular to the line of sight to its midpoint and off by
   a factor 1/cos α (α the obliquity) otherwise. Then both ranges are d = D_ij / |u_i − u_j|
   (u the unit bearings), and the midpoint lies at P_m = d (u_i + u_j) / 2;
3. the *lever beacon* k, the one farthest from the pair's midpoint: its range d_k follows from
   |d_k u_k − P_m| = |M_k − M_m|, a quadratic with the two roots
   d_k = u_k·P_m ± sqrt(|M_k − M_m|² − |u_k × P_m|²);
4. for each root, the attitude follows from two vectors known in both frames (TRIAD): the
   lever vector P_k − P_m (taken exactly) and the baseline P_j − P_i (fixing the rotation
   about the lever); the position is then L = M_m − Cᵀ P_m.

No attitude is assumed. The only approximation is step 2; its error enters the range as
about α²/2, and the baseline's wrong depth difference (D_ij sin α, along the line of sight)
hardly matters because TRIAD uses the baseline only for its component across the lever
vector, which runs nearly along the line of sight. It degrades where no pair is seen
square-on (large lateral offsets close in), when the lever beacon, the pair and the camera
come close to one line (near-collinear geometry), and where the image is so small that pixel
noise dominates.

Root choice without a prior: roots with d_k ≤ 0 or with any beacon behind the camera are
dropped, and of the rest the one that puts the camera farthest on the approach side (smallest
runway X) is kept -- the other root places the camera about 2R away behind the constellation,
looking back. Reprojecting the extra beacons (n ≥ 4) is NOT used to choose: the candidates
are approximate, and at long range the wrong root reprojects a near-planar layout as well as
the right one (measured: runway-4 beyond 2 km picked the wrong root ~2 % of the time that
way). The rule is runway-specific; other constellations (drogue, formation leader) need a
prior. A prior (tracking)
bypasses this module altogether.
"""

from __future__ import annotations

from functools import lru_cache
from itertools import combinations

import numpy as np
from numpy.typing import NDArray

from autoland.pose import model

FloatArray = NDArray[np.float64]


@lru_cache(maxsize=64)
def _layout_tables(beacons_key: bytes, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                         np.ndarray]:
    """Pairs (i, j), their separations [m] and the lever beacon k of each pair."""
    beacons = np.frombuffer(beacons_key, dtype=float).reshape(n, 3)
    pairs = np.array(list(combinations(range(n), 2)), dtype=int)
    sep = np.linalg.norm(beacons[pairs[:, 0]] - beacons[pairs[:, 1]], axis=1)
    lever = np.empty(len(pairs), dtype=int)
    for p, (i, j) in enumerate(pairs):
        mid = 0.5 * (beacons[i] + beacons[j])
        dist = np.linalg.norm(beacons - mid, axis=1)
        dist[[i, j]] = -1.0
        lever[p] = int(np.argmax(dist))
    return pairs[:, 0], pairs[:, 1], sep, lever


def layout_is_collinear(beacons_m: FloatArray, tol: float = 1e-9) -> bool:
    """True if the beacons lie on one line (or coincide): no pose can be solved from them.

    Parameters
    ----------
    beacons_m : array (n, 3)
        Beacon positions, runway frame [m].
    tol : float
        Relative tolerance on the second singular value [-].
    """
    b = np.asarray(beacons_m, dtype=float)
    if len(b) < 2:
        return True
    s = np.linalg.svd(b - b.mean(axis=0), compute_uv=False)
    return bool(s[1] <= tol * max(s[0], 1e-300))


def bearings(yz: FloatArray) -> FloatArray:
    """Unit line-of-sight vectors in the camera frame from image (y, z), shape (..., n, 3).

    Parameters
    ----------
    yz : array (..., n, 2)
        Image coordinates in focal-length units [-].
    """
    u = np.concatenate([np.ones(yz.shape[:-1] + (1,)), yz], axis=-1)
    return u / np.linalg.norm(u, axis=-1, keepdims=True)


def zero_approximation(
    yz: FloatArray, beacons_m: FloatArray
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """Closed-form approximate pose from normalised image coordinates, batched.

    Parameters
    ----------
    yz : ndarray (m, n, 2)
        Paper image coordinates (y up, z right) in focal-length units [-], n ≥ 3.
    beacons_m : ndarray (n, 3)
        Beacon positions, runway frame [m].

    Returns
    -------
    params : ndarray (m, 6)
        (X, Y, Z [m], yaw, pitch, roll [rad]) of the camera.
    ok : ndarray (m,) of bool
        False where no root gave a pose with every beacon in front of the camera.
    """
    m, n = yz.shape[:2]
    beacons_m = np.ascontiguousarray(beacons_m, dtype=float)
    ii, jj, sep, lever = _layout_tables(beacons_m.tobytes(), n)
    u = bearings(yz)                                         # (m, n, 3)
    chord = np.linalg.norm(u[:, ii] - u[:, jj], axis=-1)     # 2 sin(θ/2), (m, npairs)
    with np.errstate(divide="ignore", invalid="ignore"):
        best = np.argmax(chord / sep, axis=1)                 # least foreshortened pair
    rows = np.arange(m)
    i, j, k = ii[best], jj[best], lever[best]
    with np.errstate(divide="ignore", invalid="ignore"):
        d = sep[best] / chord[rows, best]                     # equal-range assumption [m]
    p_i = d[:, None] * u[rows, i]
    p_j = d[:, None] * u[rows, j]
    p_mid = 0.5 * (p_i + p_j)
    uk = u[rows, k]
    q = np.linalg.norm(beacons_m[k] - 0.5 * (beacons_m[i] + beacons_m[j]), axis=-1)
    b = np.einsum("ij,ij->i", uk, p_mid)
    perp2 = np.einsum("ij,ij->i", np.cross(uk, p_mid), np.cross(uk, p_mid))
    root = np.sqrt(np.maximum(q * q - perp2, 0.0))
    dk = np.stack([b + root, b - root], axis=1)              # (m, 2)

    p_k = dk[..., None] * uk[:, None]                        # (m, 2, 3)
    mid_r = 0.5 * (beacons_m[i] + beacons_m[j])
    rot = _triad(p_k - p_mid[:, None], (p_j - p_i)[:, None],
                 (beacons_m[k] - mid_r)[:, None], (beacons_m[j] - beacons_m[i])[:, None])
    pos = mid_r[:, None] - np.einsum("...ji,...j->...i", rot, p_mid[:, None])
    params = np.concatenate([pos, model.ypr_from_camera_dcm(rot)], axis=-1)  # (m, 2, 6)
    finite = np.all(np.isfinite(params), axis=-1)
    params = np.where(finite[..., None], params, 0.0)

    # Root choice.
    _, depth = model.image_yz(params, beacons_m)          # (m, 2, n, ...)
    ok = finite & (dk > 0.0) & np.all(depth > 0.0, axis=-1)
    approach = np.where(ok, pos[..., 0], np.inf)            # camera on the approach side
    pick = np.argmin(approach, axis=1)
    return params[rows, pick], ok[rows, pick]


def _triad(a_cam: FloatArray, b_cam: FloatArray, a_rwy: FloatArray,
           b_rwy: FloatArray) -> FloatArray:
    """Rotation C (camera_from_runway) with C a_rwy ∥ a_cam exactly and C b_rwy in the plane
    of (a_cam, b_cam) (TRIAD), batched over leading axes; NaN where a ∥ b."""

    def triad(a: FloatArray, b: FloatArray) -> FloatArray:
        t1 = a / np.linalg.norm(a, axis=-1, keepdims=True)
        t2 = np.cross(a, b)
        t2 = t2 / np.linalg.norm(t2, axis=-1, keepdims=True)
        t3 = np.cross(t1, t2)
        return np.stack([t1, t2, t3], axis=-1)               # columns t1 t2 t3

    with np.errstate(divide="ignore", invalid="ignore"):
        tc = triad(a_cam, b_cam)
        tr = triad(np.broadcast_to(a_rwy, a_cam.shape), np.broadcast_to(b_rwy, b_cam.shape))
    return tc @ np.swapaxes(tr, -1, -2)
