"""A frozen turbulence field shared by two aircraft flying the same path.

Taylor's frozen-turbulence hypothesis: over the seconds one aircraft trails another the gust
field does not evolve, it is a fixed function of position in the air mass. Both aircraft fly
(nearly) the same path through the air, so the field is kept as one Dryden realisation on a
uniform grid of along-path distance s [m] (s = 0 at the leader's start; the follower, starting
behind, begins at negative s). Each aircraft reads the field at its own s; a follower d metres
behind the leader meets what the leader met d / V seconds earlier. Its lateral and vertical
offset from the leader's path (a metre or two against L = 300 m) is neglected: the gust's
correlation over 1 m is exp(−1/300) ≈ 0.997 on the MIL-F-8785C forms.

The components are on the turbulence axes of the path (u along it, v right, w down), as the
landing loop uses them; each aircraft turns them into the runway frame with its own air track.
"""

from __future__ import annotations

import math

import numpy as np

from autoland.turbulence import DrydenTurbulence

# Grid spacing along the path [m]: the per-FDM-step advance of a 21 m/s aircraft at 120 Hz is
# 0.175 m, and linear interpolation over 0.25 m of a process whose shortest scale is the
# rotational gusts' (~π b / 4 ≈ 2.6 m for a 3.3 m span) errs by < 1 % of its σ.
GRID_SPACING_M = 0.25
_CHUNK = 4096


class FrozenGustField:
    """One Dryden realisation as a function of along-path distance.

    Parameters
    ----------
    turbulence : DrydenTurbulence
        The generator (its σ, L, span and seed); it is advanced in steps of ``spacing_m``.
    s_start_m : float
        Smallest along-path distance the field covers [m] (the follower's start, behind).
    spacing_m : float
        Grid spacing [m].
    """

    def __init__(
        self, turbulence: DrydenTurbulence, s_start_m: float, spacing_m: float = GRID_SPACING_M
    ):
        if not spacing_m > 0:
            raise ValueError(f"grid spacing {spacing_m} m: expected > 0")
        self.turbulence = turbulence
        self.s_start_m = float(s_start_m)
        self.spacing_m = float(spacing_m)
        self._values = np.empty((0, len(turbulence.output_names)))

    @property
    def n_outputs(self) -> int:
        """Components per sample: 3 (u, v, w) or 6 (and p, q, r)."""
        return self._values.shape[1]

    def _extend_to(self, index: int) -> None:
        n = self._values.shape[0]
        if index < n:
            return
        m = max(_CHUNK, index + 1 - n)
        # sample(V, dt, n) advances V·dt per row: one grid spacing per row.
        new = self.turbulence.sample(self.spacing_m, 1.0, m)
        self._values = np.concatenate([self._values, new])

    def at(self, s_m: float) -> np.ndarray:
        """The gust at along-path distance ``s_m``, linearly interpolated.

        Parameters
        ----------
        s_m : float
            Along-path distance [m]; below the field's start it is held at the first sample.

        Returns
        -------
        ndarray (3,) or (6,)
            u, v, w [m/s] (and p, q, r [rad/s]).
        """
        x = max(s_m - self.s_start_m, 0.0) / self.spacing_m
        i = int(math.floor(x))
        self._extend_to(i + 1)
        f = x - i
        v = self._values
        return v[i] + f * (v[i + 1] - v[i])


class PathIndex:
    """Along-path distance of a point near a recorded path (the leader's, in the air mass).

    The leader's positions in the air mass (position minus steady wind × time) are recorded
    with their along-path distance; a point is given the distance of its orthogonal foot on
    that polyline. Behind the first point the path is extended straight back along its first
    direction (the follower starts behind the leader's start).

    Parameters
    ----------
    p0_m : array (3,)
        The path's first point [m].
    direction0 : array (3,)
        Its initial direction (normalised here).
    """

    def __init__(self, p0_m, direction0):
        d = np.asarray(direction0, dtype=float)
        self._d0 = d / np.linalg.norm(d)
        self._p = [np.asarray(p0_m, dtype=float).copy()]
        self._s = [0.0]
        self._hint = 0

    def add(self, p_m, s_m: float) -> None:
        """Append a path point.

        Parameters
        ----------
        p_m : array (3,)
            Position in the air mass [m].
        s_m : float
            Its along-path distance [m] (increasing).
        """
        self._p.append(np.asarray(p_m, dtype=float).copy())
        self._s.append(float(s_m))

    def locate(self, q_m) -> float:
        """Along-path distance of the foot of ``q_m`` on the path [m].

        Parameters
        ----------
        q_m : array (3,)
            Position in the air mass [m].
        """
        q = np.asarray(q_m, dtype=float)
        p, s = self._p, self._s
        along0 = float(np.dot(q - p[0], self._d0))
        if len(p) == 1 or (self._hint == 0 and along0 <= 0.0):
            return along0
        # Search forward from the last segment found: the point moves along the path.
        best_i, best_d2, best_t = self._hint, math.inf, 0.0
        for i in range(max(self._hint - 2, 0), len(p) - 1):
            a, b = p[i], p[i + 1]
            ab = b - a
            L2 = float(np.dot(ab, ab))
            t = 0.0 if L2 == 0 else min(max(float(np.dot(q - a, ab)) / L2, 0.0), 1.0)
            d2 = float(np.sum((a + t * ab - q) ** 2))
            if d2 < best_d2:
                best_i, best_d2, best_t = i, d2, t
            elif d2 > best_d2 + 400.0:  # past the nearest stretch by > 20 m: stop looking
                break
        self._hint = best_i
        if best_i == 0 and best_t == 0.0:
            return along0
        return s[best_i] + best_t * (s[best_i + 1] - s[best_i])
