"""Camera pose from the ring + triangle target.

**Circle pose** (seed 001 after Chen et al.): the image of a circle of radius r is an ellipse,
the cone through it xᵀQx = 0 in normalised camera coordinates. With Q's eigenvalues ordered
λ1 ≥ λ2 > 0 > λ3 (Q's sign chosen so) and a = √(λ1 − λ2), b = √(λ2 − λ3), in Q's eigenbasis

    xᵀQx = λ2 |x|² + (a x1 − s b x3)(a x1 + s b x3),   s = ±1,

so on a plane a x1 + s b x3 = D the cone meets the sphere λ2|x|² + D (a x1 − s b x3) = 0, and
the section is a circle: the plane's normal is (a, 0, s b) / √(a² + b²), the two-fold
ambiguity, and D follows from the circle's radius (the sphere's radius and the plane's
distance from its centre). The ambiguity is resolved by the triangle: each candidate plane
places the apex (the ray through its image met with the plane) and so the yaw, and the
candidate whose pose reprojects the three vertices best wins; the other ring's edge (another
circle on the same plane) must agree. This is the seed's estimator: position, roll and pitch
from the largest visible circle, yaw from the triangle's unique vertex.

**Refinement**: the full 6-DOF pose (rotation vector, translation) and one nuisance parameter,
the threshold's edge shift (the contour of a binarised edge lies on the dark side of it by a
fraction of a pixel), are fitted by Gauss–Newton to every edge point of every detected pair:
both edges of each ring and the triangle's outer edges. A point's residual is its distance,
along the image of the edge's normal, from the projection of the model point nearest to its
back-projection on the marker plane. The covariance is s² (JᵀJ)⁻¹ with s² the residual
variance. :mod:`autoland.pose`'s solver works on point correspondences (beacons), not on edges,
so it is not used here; the estimator follows its conventions (a fix with a validity flag and
a reason).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from autoland.marker.detect import Detection
from autoland.marker.target import Target

FloatArray = NDArray[np.float64]

RESIDUAL_GATE_PX = 1.5  # largest RMS edge residual of a valid refined fix [px]


@dataclass
class MarkerFix:
    """A camera pose relative to the target.

    Parameters
    ----------
    r : ndarray (3, 3)
        Camera (OpenCV axes) from marker rotation [-].
    t : ndarray (3,)
        The marker's origin in the camera frame [m].
    valid : bool
        Whether the fix may be used.
    reason : str
        Why not (empty when valid).
    method : str
        ``circle`` (seed's estimator) or ``refined``.
    covariance : ndarray (6, 6) or None
        Of (rotation vector [rad], t [m]), for refined fixes.
    rms_px : float
        RMS edge residual [px] (refined fixes; NaN for circle fixes).
    points : int
        Edge points used.
    """

    r: FloatArray
    t: FloatArray
    valid: bool
    reason: str = ""
    method: str = "circle"
    covariance: FloatArray | None = None
    rms_px: float = float("nan")
    points: int = 0

    @property
    def camera_position_m(self) -> FloatArray:
        """Optical centre in the marker frame [m]."""
        return -self.r.T @ self.t


def ellipse_conic(ellipse: tuple) -> FloatArray:
    """3×3 conic matrix (pixels) of an OpenCV ellipse ((cx, cy), (w, h), angle) [px, deg].

    Parameters
    ----------
    ellipse : tuple
        OpenCV ellipse: centre [px], full axes [px], rotation of the first axis [deg].
    """
    (cx, cy), (w, h), ang = ellipse
    a = np.radians(ang)
    rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    m = rot @ np.diag([4.0 / w ** 2, 4.0 / h ** 2]) @ rot.T
    c = np.array([cx, cy])
    q = np.empty((3, 3))
    q[:2, :2] = m
    q[:2, 2] = q[2, :2] = -m @ c
    q[2, 2] = c @ m @ c - 1.0
    return q


def circle_candidates(conic_px: FloatArray, k: FloatArray, radius_m: float
                      ) -> list[tuple[FloatArray, FloatArray]]:
    """The two (unit normal, centre) of a circle of ``radius_m`` imaged as ``conic_px``.

    Parameters
    ----------
    conic_px : ndarray (3, 3)
        The ellipse's conic in undistorted pixels.
    k : ndarray (3, 3)
        Camera matrix [px].
    radius_m : float
        The circle's radius [m].

    Returns
    -------
    list of (normal, centre)
        In the camera frame (OpenCV axes); the normal points toward the camera [-], the
        centre in front of it [m].
    """
    q = k.T @ conic_px @ k
    lam, vec = np.linalg.eigh(q)
    if np.sum(lam > 0) == 1:
        q, lam = -q, -lam
        lam, vec = np.linalg.eigh(q)
    # eigh sorts ascending: λ3 < 0 < λ2 <= λ1
    l3, l2, l1 = lam
    if not (l3 < 0 < l2):
        return []
    v = np.column_stack([vec[:, 2], vec[:, 1], vec[:, 0]])
    a, b = np.sqrt(l1 - l2), np.sqrt(l2 - l3)
    m = np.hypot(a, b)
    out = []
    for s in (1.0, -1.0):
        n = np.array([a, 0.0, s * b]) / m
        s0_unit = -np.array([a, 0.0, -s * b]) / (2 * l2)   # sphere centre per unit D
        dist_unit = n @ s0_unit - 1.0 / m                    # (n·S0 − δ) per unit D
        k_sq = s0_unit @ s0_unit - dist_unit ** 2
        if not k_sq > 0:
            continue
        for sign in (1.0, -1.0):
            d = sign * radius_m / np.sqrt(k_sq)
            centre = v @ (d * s0_unit - d * dist_unit * n)
            if centre[2] > 0:
                normal = v @ n
                if normal @ centre > 0:
                    normal = -normal
                out.append((normal, centre))
                break
    return out


def _ray_plane(uv_px: FloatArray, k: FloatArray, normal: FloatArray, centre: FloatArray
               ) -> FloatArray:
    rays = np.column_stack([(uv_px[:, 0] - k[0, 2]) / k[0, 0],
                            (uv_px[:, 1] - k[1, 2]) / k[1, 1], np.ones(len(uv_px))])
    s = (normal @ centre) / (rays @ normal)
    return rays * s[:, None]


def _pose_from_plane(normal: FloatArray, centre: FloatArray, apex_px: FloatArray,
                     k: FloatArray) -> tuple[FloatArray, FloatArray]:
    apex = _ray_plane(apex_px[None], k, normal, centre)[0]
    z = normal  # toward the camera: the marker's +z
    y = -(apex - centre)
    y = y - (y @ z) * z
    y /= np.linalg.norm(y)
    x = np.cross(y, z)
    return np.column_stack([x, y, z]), centre.copy()


def _project(r: FloatArray, t: FloatArray, xy_m: FloatArray, k: FloatArray) -> FloatArray:
    p = xy_m @ r[:, :2].T + t
    return np.column_stack([k[0, 0] * p[:, 0] / p[:, 2] + k[0, 2],
                            k[1, 1] * p[:, 1] / p[:, 2] + k[1, 2]])


def circle_pose(det: Detection, target: Target, k: FloatArray) -> MarkerFix:
    """The seed's estimator: the largest visible ring's outer circle, yaw from its apex.

    Parameters
    ----------
    det : Detection
        Detected pairs (undistorted pixels).
    target : Target
        The target.
    k : ndarray (3, 3)
        Camera matrix [px].
    """
    eye = np.eye(3)
    if not det.pairs:
        return MarkerFix(eye, np.zeros(3), False, "no pair detected")
    p = det.pairs[0]
    pair = target.pairs[p.index]
    cands = circle_candidates(ellipse_conic(p.outer_ellipse), k, pair.ring_outer_radius_m)
    if not cands:
        return MarkerFix(eye, np.zeros(3), False, "ellipse is not the image of a circle")
    # the other circles of the same plane: the ring's inner edge, the other pairs' rings
    others = [circle_candidates(ellipse_conic(p.inner_ellipse), k, pair.ring_inner_radius_m)]
    for q in det.pairs[1:]:
        others.append(circle_candidates(ellipse_conic(q.outer_ellipse), k,
                                        target.pairs[q.index].ring_outer_radius_m))
    best = None
    for normal, centre in cands:
        r, t = _pose_from_plane(normal, centre, p.triangle_px[0], k)
        tri = _project(r, t, pair.triangle_vertices_m, k)
        score = float(np.sqrt(np.mean(np.sum((tri - p.triangle_px) ** 2, axis=1))))
        for oc in others:
            if oc:
                score += min(np.degrees(np.arccos(np.clip(normal @ n2, -1, 1)))
                             for n2, _c in oc)
        if best is None or score < best[0]:
            best = (score, r, t)
    return MarkerFix(best[1], best[2], True, "", method="circle")


@dataclass
class _Edges:
    uv: FloatArray          # (n, 2) measured edge points [px]
    kind: NDArray           # 0: circle, 1: triangle
    radius: FloatArray      # circle radius [m] (kind 0)
    outward: FloatArray     # +1: dark inside the circle (outer ring edge), −1: hole edge
    pair: NDArray           # pair index


def _edges(det: Detection, target: Target, max_per_edge: int = 200) -> _Edges:
    uv, kind, radius, outward, pair = [], [], [], [], []

    def take(points: FloatArray) -> FloatArray:
        step = max(1, len(points) // max_per_edge)
        return points[::step]

    for p in det.pairs:
        d = target.pairs[p.index]
        for pts, rad, sgn in ((p.outer_edge_px, d.ring_outer_radius_m, 1.0),
                              (p.inner_edge_px, d.ring_inner_radius_m, -1.0)):
            pts = take(pts)
            uv.append(pts)
            kind.append(np.zeros(len(pts), int))
            radius.append(np.full(len(pts), rad))
            outward.append(np.full(len(pts), sgn))
            pair.append(np.full(len(pts), p.index))
        pts = take(p.triangle_edge_px)
        uv.append(pts)
        kind.append(np.ones(len(pts), int))
        radius.append(np.zeros(len(pts)))
        outward.append(np.ones(len(pts)))
        pair.append(np.full(len(pts), p.index))
    return _Edges(np.concatenate(uv), np.concatenate(kind), np.concatenate(radius),
                  np.concatenate(outward), np.concatenate(pair))


def _residuals(params: FloatArray, edges: _Edges, target: Target, k: FloatArray
               ) -> FloatArray:
    r, _ = cv2.Rodrigues(params[:3])
    t = params[3:6]
    bias = params[6]
    normal = r[:, 2]
    # back-project onto the marker plane, into marker coordinates
    pts_cam = _ray_plane(edges.uv, k, normal, t)
    xy = (pts_cam - t) @ r[:, :2]
    model = np.empty_like(xy)
    direction = np.empty_like(xy)  # dark -> light, in the marker plane
    circ = edges.kind == 0
    rho = np.linalg.norm(xy[circ], axis=1)
    unit = xy[circ] / np.maximum(rho, 1e-12)[:, None]
    model[circ] = unit * edges.radius[circ][:, None]
    direction[circ] = unit * edges.outward[circ][:, None]
    for j, d in enumerate(target.pairs):
        sel = (edges.kind == 1) & (edges.pair == j)
        if not sel.any():
            continue
        n, off = d.triangle_halfplanes
        signed = xy[sel] @ n.T - off  # (m, 3): distance outside each edge line
        e = np.argmax(signed, axis=1)
        model[sel] = xy[sel] - signed[np.arange(len(e)), e][:, None] * n[e]
        direction[sel] = n[e]
    eps = 1e-4
    a = _project(r, t, model, k)
    b = _project(r, t, model + eps * direction, k)
    g = b - a
    g /= np.linalg.norm(g, axis=1)[:, None]
    return np.sum((edges.uv - a) * g, axis=1) + bias


def refine(det: Detection, target: Target, k: FloatArray, start: MarkerFix | None = None,
           iterations: int = 10) -> MarkerFix:
    """Full 6-DOF pose from every edge point of the detected pairs (Gauss–Newton).

    Parameters
    ----------
    det : Detection
        Detected pairs (undistorted pixels).
    target : Target
        The target.
    k : ndarray (3, 3)
        Camera matrix [px].
    start : MarkerFix, optional
        Starting pose (default: :func:`circle_pose`).
    iterations : int
        Most Gauss–Newton steps.
    """
    start = circle_pose(det, target, k) if start is None else start
    if not start.valid:
        return start
    edges = _edges(det, target)
    rvec, _ = cv2.Rodrigues(start.r)
    x = np.r_[rvec.ravel(), start.t, 0.0]
    steps = np.r_[1e-5, 1e-5, 1e-5, 1e-6, 1e-6, 1e-6, 1e-3]
    res = _residuals(x, edges, target, k)
    converged = False
    for _ in range(iterations):
        jac = np.empty((len(res), 7))
        for i in range(7):
            dx = np.zeros(7)
            dx[i] = steps[i] * max(1.0, abs(x[i])) if i >= 3 else steps[i]
            jac[:, i] = (_residuals(x + dx, edges, target, k) - res) / dx[i]
        try:
            delta = np.linalg.lstsq(jac, -res, rcond=None)[0]
        except np.linalg.LinAlgError:
            break
        trial = x + delta
        new = _residuals(trial, edges, target, k)
        if not np.all(np.isfinite(new)):
            break
        if new @ new > res @ res:
            delta *= 0.5
            trial = x + delta
            new = _residuals(trial, edges, target, k)
            if new @ new > res @ res:
                converged = True
                break
        gain = (res @ res - new @ new) / max(res @ res, 1e-30)
        x, res = trial, new
        # converged: steps below 1e-6 rad and 1e-6 m, or the cost no longer falling
        if np.all(np.abs(delta[:6]) < 1e-6) or gain < 1e-6:
            converged = True
            break
    r, _ = cv2.Rodrigues(x[:3])
    t = x[3:6]
    n = len(res)
    s2 = float(res @ res) / max(n - 7, 1)
    cov = None
    try:
        full = s2 * np.linalg.inv(jac.T @ jac)
        cov = full[:6, :6]
    except np.linalg.LinAlgError:
        pass
    rms = float(np.sqrt(np.mean(res ** 2)))
    reason = ""
    if not converged:
        reason = "refinement did not converge"
    elif rms > RESIDUAL_GATE_PX:
        reason = f"edge residual {rms:.2f} px above the {RESIDUAL_GATE_PX} px gate"
    elif t[2] <= 0:
        reason = "target behind the camera"
    elif cov is None or not np.all(np.isfinite(cov)):
        reason = "singular geometry"
    return MarkerFix(r, t, not reason, reason, method="refined", covariance=cov, rms_px=rms,
                     points=n)


def pose_errors(fix: MarkerFix, r_true: FloatArray, t_true: FloatArray) -> dict[str, float]:
    """Errors of a fix against the truth: the target's centre in the camera frame (x right,
    y down, z along the optical axis: the seed's X, Y and Z) [m], and the camera's attitude
    relative to the target as small rotations about its x (pitch), y (roll) and z (yaw)
    axes [deg].

    Parameters
    ----------
    fix : MarkerFix
        The estimate.
    r_true, t_true : ndarray
        The true pose (camera from marker) [-], [m].
    """
    d = fix.t - t_true
    rvec, _ = cv2.Rodrigues(fix.r @ r_true.T)
    ang = np.degrees(rvec.ravel())
    return {"x_m": float(d[0]), "y_m": float(d[1]), "z_m": float(d[2]),
            "roll_deg": float(ang[1]), "pitch_deg": float(ang[0]), "yaw_deg": float(ang[2])}
