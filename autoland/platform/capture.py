"""Capture model of the cone-centring platform: does a touchdown at (x, y, ψ) slide home?

The platform (seed 001, section II-B) has four top-down hollow cones whose centres sit at the
corners of a square the size of the vehicle's foot square (20 cm), each of base radius R (at
most half the side, 10 cm) and depth h. The vehicle's four rigid feet end in spherical tips of
radius r. Platform frame: origin at the square's centre, x and y along its sides, z up, the
flat top at z = 0; cone j's inner surface is z = −h (1 − ρ_j / R) for ρ_j ≤ R, with ρ_j the
horizontal distance from its axis.

A vehicle descending vertically with its centre at (x, y) and yaw ψ from a principal heading
puts foot i's tip centre over p_i = (x, y) + R(ψ) f_i, where f_i are the cone centres. The tip
first touches

- the cone's slope when ρ_i + r sin α ≤ R (α = atan(h / R)): the contact normal leans toward
  the axis by α;
- the rim edge when R − r sin α < ρ_i < R + r: the normal runs from the rim point to the tip
  centre and leans toward the axis by β with sin β = (R − ρ_i) / r (away from it when
  ρ_i > R);
- the flat top otherwise.

A foot slides toward its axis when its normal leans toward the axis by more than the friction
angle φ = atan μ (the tangential share of the support force exceeds μ times the normal
share). Hence a foot is captured when α > φ and ρ_i < R − r sin φ, and a touchdown is captured
when every foot is captured by a different cone. The rigid coupling of the four feet is not
resolved beyond that: each foot's push is toward its own axis, and with all four pushed
inward the net force and moment restore the vehicle toward home (the potential — the sum of
the tips' heights — falls monotonically toward it); sticking of a foot whose rigid-body motion
is not downhill is not modelled.

Only the combination R − r sin φ enters the capture region, so Table I constrains the product
r sin φ and not r and μ apart.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

# Seed 001, Table I: maximum rotational error [deg] for an error of 0..6 cm along both X and Y,
# cones of 10 cm radius on a 20 cm square.
SEED_TABLE_I: tuple[tuple[float, float], ...] = (
    (0.00, 40.0), (0.01, 33.0), (0.02, 27.0), (0.03, 22.0),
    (0.04, 15.0), (0.05, 10.0), (0.06, 4.0),
)


@dataclass(frozen=True)
class ConePlatform:
    """Four hollow cones on a square and the vehicle's four rigid feet.

    Parameters
    ----------
    square_side_m : float
        Side of the square of cone centres, equal to the vehicle's foot square [m].
    cone_radius_m : float
        Radius R of each cone's base (its rim at the flat top) [m]; at most half the side.
    cone_depth_m : float
        Depth h of each cone below the flat top [m].
    foot_tip_radius_m : float
        Radius r of each foot's spherical tip [m].
    friction : float
        Static friction coefficient μ between tip and cone [-].
    """

    square_side_m: float = 0.20
    cone_radius_m: float = 0.10
    cone_depth_m: float = 0.07
    foot_tip_radius_m: float = 0.010
    friction: float = 0.5

    def __post_init__(self) -> None:
        for key in ("square_side_m", "cone_radius_m", "cone_depth_m", "foot_tip_radius_m"):
            value = getattr(self, key)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"platform: {key} must be a finite number > 0, got {value!r}")
        if not (np.isfinite(self.friction) and self.friction >= 0):
            raise ValueError(f"platform: friction must be finite and >= 0, got {self.friction!r}")
        if self.cone_radius_m > self.square_side_m / 2 + 1e-12:
            raise ValueError("platform: cone_radius_m must be at most half of square_side_m "
                             f"({self.square_side_m / 2:g} m), got {self.cone_radius_m:g}")
        if self.foot_tip_radius_m >= self.cone_radius_m:
            raise ValueError("platform: foot_tip_radius_m must be less than cone_radius_m")

    @property
    def cone_centres_m(self) -> FloatArray:
        """Cone axes (and foot positions at home) in the platform frame, shape (4, 2) [m]."""
        a = self.square_side_m / 2
        return np.array([[a, a], [-a, a], [-a, -a], [a, -a]])

    @property
    def slope_rad(self) -> float:
        """Slope α = atan(h / R) of the cones' inner surface [rad]."""
        return float(np.arctan2(self.cone_depth_m, self.cone_radius_m))

    @property
    def friction_angle_rad(self) -> float:
        """Friction angle φ = atan μ [rad]."""
        return float(np.arctan(self.friction))

    @property
    def capture_radius_m(self) -> float:
        """Largest distance of a tip centre from its cone axis that still slides home [m]:
        R − r sin φ, or 0 when the slope is no steeper than the friction angle."""
        if self.slope_rad <= self.friction_angle_rad:
            return 0.0
        return self.cone_radius_m - self.foot_tip_radius_m * np.sin(self.friction_angle_rad)

    def foot_positions_m(self, x_m: ArrayLike, y_m: ArrayLike, psi_rad: ArrayLike) -> FloatArray:
        """Tip centres over the platform for touchdowns at (x, y, ψ), shape (..., 4, 2) [m].

        Parameters
        ----------
        x_m, y_m : array_like
            Vehicle centre in the platform frame [m].
        psi_rad : array_like
            Vehicle yaw from a principal heading, counter-clockwise seen from above [rad].
        """
        x, y, psi = np.broadcast_arrays(np.asarray(x_m, float), np.asarray(y_m, float),
                                        np.asarray(psi_rad, float))
        c, s = np.cos(psi)[..., None], np.sin(psi)[..., None]
        f = self.cone_centres_m
        px = x[..., None] + c * f[:, 0] - s * f[:, 1]
        py = y[..., None] + s * f[:, 0] + c * f[:, 1]
        return np.stack([px, py], axis=-1)

    def captures(self, x_m: ArrayLike, y_m: ArrayLike, psi_rad: ArrayLike) -> NDArray[np.bool_]:
        """Whether touchdowns at (x, y, ψ) slide home (scalar inputs give a 0-d array).

        Parameters
        ----------
        x_m, y_m : array_like
            Vehicle centre in the platform frame [m].
        psi_rad : array_like
            Vehicle yaw, from any heading (the nearest principal heading is found) [rad].
        """
        feet = self.foot_positions_m(x_m, y_m, psi_rad)
        d = np.linalg.norm(feet[..., :, None, :] - self.cone_centres_m, axis=-1)
        nearest = np.argmin(d, axis=-1)
        rho = np.min(d, axis=-1)
        inside = np.all(rho < self.capture_radius_m, axis=-1)
        # Four feet in four different cones (two feet in one cone is not a landing).
        distinct = np.all(np.diff(np.sort(nearest, axis=-1), axis=-1) > 0, axis=-1)
        return inside & distinct

    def max_rotation_rad(self, x_m: float, y_m: float, step_rad: float = np.deg2rad(0.25),
                         tol_rad: float = 1e-6) -> float:
        """Largest ψ such that every yaw in [−ψ, ψ] is captured at (x, y) [rad].

        Parameters
        ----------
        x_m, y_m : float
            Vehicle centre in the platform frame [m].
        step_rad : float
            Scan step before the bisection [rad]; the capture region in ψ is an interval about
            0 for the cone geometry, and the scan guards against skipping a gap narrower than
            it.
        tol_rad : float
            Bisection tolerance [rad].
        """
        if not bool(self.captures(x_m, y_m, 0.0)):
            return 0.0
        grid = np.arange(step_rad, np.pi / 4 + step_rad, step_rad)
        ok = self.captures(x_m, y_m, grid) & self.captures(x_m, y_m, -grid)
        if ok.all():
            return float(grid[-1])
        first_bad = int(np.argmin(ok))
        lo = float(grid[first_bad - 1]) if first_bad > 0 else 0.0
        hi = float(grid[first_bad])
        while hi - lo > tol_rad:
            mid = 0.5 * (lo + hi)
            if bool(self.captures(x_m, y_m, mid)) and bool(self.captures(x_m, y_m, -mid)):
                lo = mid
            else:
                hi = mid
        return lo


def tolerance_curve(platform: ConePlatform, errors_m: ArrayLike) -> FloatArray:
    """Maximum rotation error against an error of ``e`` along both X and Y [rad].

    Parameters
    ----------
    platform : ConePlatform
        The platform and feet.
    errors_m : array_like
        Position errors e, applied as (e, e) [m] (Table I's "X and Y axis error").
    """
    errors = np.atleast_1d(np.asarray(errors_m, float))
    return np.array([platform.max_rotation_rad(e, e) for e in errors])


SEED_PLATFORM = ConePlatform()
"""Seed 001's platform: 20 cm square, 10 cm cones. Depth, tip radius and friction are not in
the seed: 7 cm deep cones (slope 35° against a 26.6° friction angle, so the slope slides), a
10 mm tip radius (hemispherical tip of a 20 mm printed foot) and μ = 0.5 (printed plastic on
printed plastic, static)."""
