"""Degenerate layouts: collinear beacons and the P3P danger cylinder.

Collinearity. With the beacons' centred positions' singular values s₁ ≥ s₂ ≥ s₃, the layout
spans a line when s₂ ≪ s₁: the rotation about that line is then unobservable and the pose
Jacobian singular (the solver refuses s₂ ≤ 1e-9 s₁ outright). :func:`layout_shape` reports
s₂/s₁ (collinearity) and s₃/s₁ (planarity, harmless for ≥ 4 beacons).

Danger cylinder. Three beacons P₁, P₂, P₃ and the camera centre C: the Jacobian of the P3P
equations (three distances from three bearings) is singular when C lies on the right circular
cylinder through the three points whose axis is perpendicular to their plane (Thompson 1966,
"Space resection: failure cases", Photogramm. Rec. 5(27); Wolfe et al. 1991, IEEE PAMI 13(1)).
Near it the three-beacon pose is ill-conditioned and two solutions merge. The margin is the
camera's distance from the cylinder surface relative to the radius, |ρ − r| / r, with ρ the
camera's distance from the axis and r the circumradius of the triangle; the pose CRLB grows as
the margin shrinks (``tests/test_layout.py`` checks that the normalised Jacobian's smallest
singular value goes to zero with it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

# s₂/s₁ below this flags a (nearly) collinear layout: the lateral extent is under 1 % of the
# length, and the roll about the line is then determined ~100× worse than the other angles.
COLLINEAR_RATIO = 0.01
# Margin to the danger cylinder below which a three-beacon pose is flagged: within 10 % of the
# radius the smallest normalised singular value has fallen to about a tenth of its value far
# from the cylinder (it vanishes linearly in the margin).
CRITICAL_MARGIN = 0.1


@dataclass(frozen=True)
class LayoutShape:
    """Singular-value figures of a layout's centred positions.

    Attributes
    ----------
    singular_values_m : ndarray (3,)
        s₁ ≥ s₂ ≥ s₃ of the centred positions [m].
    collinearity : float
        s₂ / s₁ [-]; 0 for beacons on one line.
    planarity : float
        s₃ / s₁ [-]; 0 for coplanar beacons.
    collinear : bool
        collinearity < :data:`COLLINEAR_RATIO`.
    """

    singular_values_m: FloatArray
    collinearity: float
    planarity: float
    collinear: bool


def layout_shape(beacons_m: ArrayLike, collinear_ratio: float = COLLINEAR_RATIO) -> LayoutShape:
    """Collinearity and planarity of a layout (``beacons_m`` (n, 3) [m]).

    Parameters
    ----------
    beacons_m : array (n, 3)
        Beacon positions [m].
    collinear_ratio : float
        Second over largest singular value of the centred positions below which the
        layout counts as collinear [-].
    """
    b = np.asarray(beacons_m, dtype=float)
    if b.ndim != 2 or b.shape[1] != 3 or len(b) < 1:
        raise ValueError("beacons_m: expected shape (n, 3)")
    s = np.linalg.svd(b - b.mean(axis=0), compute_uv=False)
    s = np.concatenate([s, np.zeros(3 - len(s))])
    top = max(float(s[0]), 1e-300)
    col = float(s[1] / top) if len(b) > 1 else 0.0
    return LayoutShape(s, col, float(s[2] / top), bool(col < collinear_ratio))


@dataclass(frozen=True)
class DangerCylinder:
    """The P3P danger cylinder of three points.

    Attributes
    ----------
    centre_m : ndarray (3,)
        Circumcentre of the triangle [m].
    axis : ndarray (3,)
        Unit normal of the triangle's plane (the cylinder's axis direction).
    radius_m : float
        Circumradius [m] (inf for collinear points).
    """

    centre_m: FloatArray
    axis: FloatArray
    radius_m: float

    def margin(self, points_m: ArrayLike) -> FloatArray:
        """|ρ − r| / r for points (..., 3) [m]: 0 on the cylinder [-].

        Parameters
        ----------
        points_m : array (..., 3)
            Camera positions [m].
        """
        p = np.asarray(points_m, dtype=float)
        if not np.isfinite(self.radius_m):
            return np.full(p.shape[:-1], np.inf)
        w = p - self.centre_m
        along = w @ self.axis
        rho = np.linalg.norm(w - along[..., None] * self.axis, axis=-1)
        return np.abs(rho - self.radius_m) / self.radius_m

    def point_on(self, azimuth_rad: float, height_m: float) -> FloatArray:
        """A point on the cylinder at an azimuth about the axis and a height along it [m].

        Parameters
        ----------
        azimuth_rad : float
            Azimuth about the cylinder's axis [rad].
        height_m : float
            Position along the axis [m].
        """
        a = self.axis
        helper = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        e1 = np.cross(a, helper)
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(a, e1)
        return (self.centre_m + self.radius_m * (np.cos(azimuth_rad) * e1
                                                 + np.sin(azimuth_rad) * e2) + height_m * a)


def danger_cylinder(triple_m: ArrayLike) -> DangerCylinder:
    """The danger cylinder of three points (3, 3) [m].

    Parameters
    ----------
    triple_m : array (3, 3)
        The three beacon positions [m].
    """
    p = np.asarray(triple_m, dtype=float)
    if p.shape != (3, 3):
        raise ValueError("triple_m: expected shape (3, 3)")
    a, b = p[0] - p[2], p[1] - p[2]
    axb = np.cross(a, b)
    n2 = float(axb @ axb)
    scale = max(float(a @ a), float(b @ b), 1e-300)
    if n2 <= 1e-18 * scale * scale:
        return DangerCylinder(p.mean(axis=0), np.array([0.0, 1.0, 0.0]), float("inf"))
    centre = p[2] + np.cross((a @ a) * b - (b @ b) * a, axb) / (2.0 * n2)
    return DangerCylinder(centre, axb / np.sqrt(n2), float(np.linalg.norm(centre - p[2])))


def p3p_margin(beacons_m: ArrayLike, visible: ArrayLike, camera_m: ArrayLike) -> FloatArray:
    """Danger-cylinder margin where exactly three beacons are visible, NaN elsewhere.

    Parameters
    ----------
    beacons_m : array (n, 3)
        Beacon positions [m].
    visible : array (m, n) of bool
        Which beacons give a centre at each pose.
    camera_m : array (m, 3)
        Camera centres [m].
    """
    b = np.asarray(beacons_m, dtype=float)
    vis = np.asarray(visible, dtype=bool)
    cam = np.asarray(camera_m, dtype=float)
    out = np.full(len(cam), np.nan)
    three = np.flatnonzero(vis.sum(axis=1) == 3)
    cache: dict[tuple[int, ...], DangerCylinder] = {}
    for i in three:
        key = tuple(np.flatnonzero(vis[i]).tolist())
        cyl = cache.get(key)
        if cyl is None:
            cyl = cache[key] = danger_cylinder(b[list(key)])
        out[i] = float(cyl.margin(cam[i]))
    return out
