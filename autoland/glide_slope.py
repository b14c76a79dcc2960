"""The glide path as a straight line in the runway's vertical plane: one model for every module.

A glide path of angle γ descends toward its origin, the runway-frame X at which it reaches
its origin height h₀. At a horizontal distance d before the origin its height is
h₀ + d tan γ, and at runway X it is h₀ + (X₀ − X) tan γ. A path flown at ground speed V sinks
at V tan γ. The controller measures ΔY against it (origin at the glide-path intercept), the
flight model starts an approach on it (origin at the aim point), the layout's approach path and
the sensor studies fly it (origin at the flare start or the aim point), and the vision
identifier prefers hypotheses near it.

This module depends on nothing else in :mod:`autoland`, so that every layer (pose, sensor,
vision, nav, flight, control, layout, sim) can use it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from numpy.typing import ArrayLike, NDArray


@dataclass(frozen=True)
class GlideSlope:
    """A straight glide path.

    Parameters
    ----------
    angle_rad : float
        Glide-path angle γ below the horizon [rad], in [0, π/4) (0: level).
    origin_x_m : float
        Runway X at which the path reaches ``origin_height_m`` [m].
    origin_height_m : float
        Height of the path at its origin [m] (0: the path meets the reference surface there).
    """

    angle_rad: float
    origin_x_m: float = 0.0
    origin_height_m: float = 0.0
    slope: float = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        # 0 is a level path: the formation trims its aircraft on one (profiles refuse it).
        if not 0.0 <= self.angle_rad < 0.25 * math.pi:
            raise ValueError(f"glide-path angle {self.angle_rad} rad: expected in [0, pi/4)")
        # tan γ, computed once: every height and sink rate below is a multiple of it.
        object.__setattr__(self, "slope", math.tan(self.angle_rad))

    def height_m(self, distance_m: ArrayLike) -> float | NDArray:
        """Height of the path at a horizontal distance before its origin [m].

        Parameters
        ----------
        distance_m : float or array_like
            Horizontal distance before the origin [m] (negative: past it, where the line
            continues below the origin height).
        """
        return self.origin_height_m + distance_m * self.slope

    def height_at_m(self, x_m: ArrayLike) -> float | NDArray:
        """Height of the path at runway X [m].

        Parameters
        ----------
        x_m : float or array_like
            Runway X [m].
        """
        return self.height_m(self.origin_x_m - x_m)

    def deviation_m(self, x_m: ArrayLike, height_m: ArrayLike) -> float | NDArray:
        """Height above the path (the paper's ΔY, + above) of a point [m].

        Parameters
        ----------
        x_m : float or array_like
            Runway X of the point [m].
        height_m : float or array_like
            Height of the point, measured as the origin height is [m].
        """
        return height_m - self.height_at_m(x_m)

    def distance_m(self, height_m: float) -> float:
        """Horizontal distance before the origin at which the path is at ``height_m`` [m].

        Parameters
        ----------
        height_m : float
            Height on the path [m].
        """
        if self.slope == 0.0:
            raise ValueError("a level path has no distance at which it reaches a height")
        return (height_m - self.origin_height_m) / self.slope

    def sink_rate_m_s(self, ground_speed_m_s: ArrayLike) -> float | NDArray:
        """Sink rate of a flight along the path at a ground speed [m/s] (+ down).

        Parameters
        ----------
        ground_speed_m_s : float or array_like
            Horizontal ground speed [m/s].
        """
        return ground_speed_m_s * self.slope

    def through(self, x_m: float, height_m: float) -> GlideSlope:
        """The same angle and origin height, the origin moved along X so that the path passes
        through the point (``x_m``, ``height_m``).

        Parameters
        ----------
        x_m : float
            Runway X of the point [m].
        height_m : float
            Height of the point [m].
        """
        return GlideSlope(self.angle_rad, x_m + self.distance_m(height_m), self.origin_height_m)
