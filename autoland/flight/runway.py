"""The runway: where it is on the Earth and the conversion between geodetic and runway frame.

The runway frame is defined in :mod:`autoland.frames`. Horizontal coordinates come from a local
tangent plane at the threshold using the WGS-84 meridian and prime-vertical radii; the height
is geodetic altitude minus field elevation, so it follows the curved ground JSBSim uses (a flat
tangent plane would put the ground 2 m low at 5 km). Over an approach of a few kilometres the
horizontal error of this approximation is centimetres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from autoland.frames import FloatArray

WGS84_A_M = 6378137.0
WGS84_E2 = 6.69437999014e-3


@dataclass(frozen=True)
class Runway:
    """A runway threshold on the Earth.

    Parameters
    ----------
    latitude_deg, longitude_deg : float
        Geodetic position of the threshold centre [deg].
    elevation_m : float
        Field elevation above the ellipsoid [m].
    heading_deg : float
        True heading of the landing direction [deg], clockwise from north.
    length_m, width_m : float
        Runway length from the threshold and full width [m].
    """

    latitude_deg: float = 45.0
    longitude_deg: float = 5.0
    elevation_m: float = 200.0
    heading_deg: float = 90.0
    length_m: float = 1200.0
    width_m: float = 30.0

    def __post_init__(self) -> None:
        if not -89.0 <= self.latitude_deg <= 89.0:
            raise ValueError(f"runway latitude {self.latitude_deg} deg: expected -89..89")
        if self.length_m <= 0 or self.width_m <= 0:
            raise ValueError("runway length and width must be positive")

    @property
    def heading_rad(self) -> float:
        return math.radians(self.heading_deg)

    def _radii(self) -> tuple[float, float]:
        s = math.sin(math.radians(self.latitude_deg))
        w = math.sqrt(1.0 - WGS84_E2 * s * s)
        meridian = WGS84_A_M * (1.0 - WGS84_E2) / w**3
        prime_vertical = WGS84_A_M / w
        return meridian, prime_vertical

    def runway_from_geodetic(
        self, latitude_deg: float, longitude_deg: float, altitude_m: float
    ) -> tuple[float, float, float]:
        """Runway-frame (X, Y, Z) [m] of a geodetic point (deg, deg, m above ellipsoid).

        Parameters
        ----------
        latitude_deg : float
            Geodetic latitude [deg].
        longitude_deg : float
            Longitude [deg].
        altitude_m : float
            Height above the WGS-84 ellipsoid [m].
        """
        meridian, prime = self._radii()
        north = math.radians(latitude_deg - self.latitude_deg) * meridian
        east = (
            math.radians(longitude_deg - self.longitude_deg)
            * prime
            * math.cos(math.radians(self.latitude_deg))
        )
        c, s = math.cos(self.heading_rad), math.sin(self.heading_rad)
        return (north * c + east * s, altitude_m - self.elevation_m, -north * s + east * c)

    def geodetic_from_runway(
        self, x_m: float, y_m: float, z_m: float
    ) -> tuple[float, float, float]:
        """Inverse of :meth:`runway_from_geodetic`: (latitude deg, longitude deg, altitude m).

        Parameters
        ----------
        x_m : float
            Along the centreline from the threshold [m].
        y_m : float
            Up [m].
        z_m : float
            To the right of the centreline [m].
        """
        meridian, prime = self._radii()
        c, s = math.cos(self.heading_rad), math.sin(self.heading_rad)
        north = x_m * c - z_m * s
        east = x_m * s + z_m * c
        lat = self.latitude_deg + math.degrees(north / meridian)
        lon = self.longitude_deg + math.degrees(
            east / (prime * math.cos(math.radians(self.latitude_deg)))
        )
        return lat, lon, y_m + self.elevation_m

    def ned_from_runway_vector(self, v_runway: FloatArray) -> FloatArray:
        """Rotate a runway-frame vector into local true NED.

        Parameters
        ----------
        v_runway : array (3,)
            Vector in the runway frame (any unit; returned in the same).
        """
        c, s = math.cos(self.heading_rad), math.sin(self.heading_rad)
        x, y, z = v_runway
        return np.array([x * c - z * s, x * s + z * c, -y])

    def runway_from_ned_vector(self, v_ned: FloatArray) -> FloatArray:
        """Rotate a local true-NED vector into the runway frame.

        Parameters
        ----------
        v_ned : array (3,)
            Vector in local true NED (any unit; returned in the same).
        """
        c, s = math.cos(self.heading_rad), math.sin(self.heading_rad)
        n, e, d = v_ned
        return np.array([n * c + e * s, -d, -n * s + e * c])

    def on_runway(self, x_m: float, z_m: float) -> bool:
        """True if (X, Z) lies on the paved surface.

        Parameters
        ----------
        x_m : float
            Along the centreline from the threshold [m].
        z_m : float
            To the right of the centreline [m].
        """
        return 0.0 <= x_m <= self.length_m and abs(z_m) <= 0.5 * self.width_m
