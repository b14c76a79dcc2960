"""Coverage maps: the bound over a grid of the approach plane, around a nominal path.

``vertical``: distance to go × height (the vertical plane through the nominal path: X and Z
from the nominal path at each distance, Y the grid's height). ``lateral``: distance to go ×
lateral position (Y from the nominal path, Z the grid's). The attitude at every cell is the
nominal path's at that distance, and the deviations are measured from the nominal path, so
each cell is what the aircraft would know if it were there. Cells with fewer than three
beacons in view are blind (NaN in the map, grey in the plot).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from autoland import frames
from autoland.constellation import Constellation
from autoland.layout.bounds import (
    LABELS,
    QUANTITIES,
    _as_atmosphere,
    _as_constellation,
    bounds_along,
)
from autoland.layout.noise import PixelNoise
from autoland.layout.path import ApproachPath, glide_path
from autoland.sensor.approach import default_mount
from autoland.sensor.atmosphere import AtmosphereOptics
from autoland.sensor.camera import Camera, camera_preset

FloatArray = NDArray[np.float64]
PLANES = ("vertical", "lateral")


@dataclass(eq=False)
class CoverageMap:
    """One quantity's bound over a grid of the approach plane.

    Attributes
    ----------
    plane : str
        ``vertical`` (distance × height) or ``lateral`` (distance × lateral position).
    quantity : str
        One of :data:`autoland.layout.evaluate.QUANTITIES`.
    distance_m : ndarray (nx,)
        Distances to go [m].
    offset_m : ndarray (ny,)
        Heights (vertical) or lateral positions Z (lateral) [m].
    sigma : ndarray (ny, nx)
        Bound [m or rad]; NaN where blind.
    n_visible : ndarray (ny, nx)
        Beacons in view.
    nominal_m : ndarray (nx,)
        The nominal path's height (vertical) or Z (lateral) at each distance [m].
    name : str
        Layout name.
    """

    plane: str
    quantity: str
    distance_m: FloatArray
    offset_m: FloatArray
    sigma: FloatArray
    n_visible: NDArray[np.int64]
    nominal_m: FloatArray
    name: str = ""

    def plot(self, ax=None, vmin: float | None = None, vmax: float | None = None):
        """Heat map (log colour) with the nominal path drawn; returns (ax, image).

        Parameters
        ----------
        ax : matplotlib Axes, optional
            Axes to draw on (a new figure's otherwise).
        vmin : float, optional
            Lower end of the colour scale [m or rad].
        vmax : float, optional
            Upper end of the colour scale [m or rad].
        """
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.colors import LogNorm

        if ax is None:
            _, ax = plt.subplots(figsize=(7, 4))
        data = np.ma.masked_invalid(self.sigma)
        finite = self.sigma[np.isfinite(self.sigma) & (self.sigma > 0)]
        lo = vmin if vmin is not None else (float(finite.min()) if len(finite) else 1e-3)
        hi = vmax if vmax is not None else (float(finite.max()) if len(finite) else 1.0)
        cmap = plt.get_cmap("viridis").with_extremes(bad="0.8")
        im = ax.pcolormesh(self.distance_m, self.offset_m, data, shading="nearest",
                           norm=LogNorm(max(lo, 1e-12), max(hi, lo * 1.01, 1e-12)), cmap=cmap)
        label = "glide path" if self.plane == "vertical" else "nominal track"
        ax.plot(self.distance_m, self.nominal_m, "w-", lw=1.5, label=label)
        ax.plot(self.distance_m, self.nominal_m, "k--", lw=0.8)
        ax.set_xlabel("distance to go [m]")
        ax.set_ylabel("height [m]" if self.plane == "vertical" else "lateral Z [m]")
        unit = "m" if QUANTITIES.index(self.quantity) < 3 else "rad"
        ax.set_title(f"{self.name}: σ {LABELS[self.quantity]} [{unit}] (grey: blind)",
                     fontsize=9)
        ax.invert_xaxis()
        ax.legend(loc="upper right", fontsize=7)
        return ax, im


def coverage_map(
    constellation: Constellation | str,
    plane: str = "vertical",
    quantity: str | None = None,
    *,
    camera: Camera | str = "swir-640",
    mount: frames.CameraMount | None = None,
    nominal: ApproachPath | None = None,
    atmosphere: AtmosphereOptics | float | None = None,
    noise: PixelNoise | None = None,
    distances_m: ArrayLike | None = None,
    offsets_m: ArrayLike | None = None,
) -> CoverageMap:
    """The bound of one quantity over a grid of the approach plane.

    Parameters
    ----------
    constellation : Constellation or preset/file
    plane : {"vertical", "lateral"}
    quantity : str, optional
        ``dy`` for the vertical plane and ``dz`` for the lateral one by default.
    camera, mount, atmosphere, noise
        As for :func:`autoland.layout.evaluate`.
    nominal : ApproachPath, optional
        The nominal path (attitude and the unmapped coordinate); the ``autoland-uav``
        glide path by default.
    distances_m : array, optional
        Grid distances to go [m]; 40 from the path's start to 2 m by default.
    offsets_m : array, optional
        Grid heights or lateral positions [m]; heights 0.5 m .. 1.3 × the path's highest,
        lateral ±100 m by default.
    camera : Camera or str
        The camera, or a preset name (``swir-640``).
    mount : frames.CameraMount, optional
        Camera mount; the default airframe's when omitted.
    atmosphere : AtmosphereOptics or float, optional
        The air, or a Koschmieder visibility [m].
    noise : PixelNoise, optional
        How image-centre noise is derived (photomatrix SNR by default).
    """
    if plane not in PLANES:
        raise ValueError(f"plane {plane!r}: expected one of {PLANES}")
    q = quantity or ("dy" if plane == "vertical" else "dz")
    if q not in QUANTITIES:
        raise ValueError(f"quantity {q!r}: expected one of {QUANTITIES}")
    const = _as_constellation(constellation)
    cam = camera_preset(camera) if isinstance(camera, str) else camera
    nom = nominal or glide_path()
    mnt = mount or nom.mount or default_mount()
    atm = _as_atmosphere(atmosphere)
    nz = noise or PixelNoise()
    start = float(np.max(nom.distance_m))
    d = np.asarray(np.linspace(start, min(2.0, start / 10), 40) if distances_m is None
                   else distances_m, dtype=float)
    pos = np.array([nom.interpolate(nom.body_position_m, x) for x in d])
    ypr = np.array([nom.interpolate(nom.body_ypr_rad, x) for x in d])
    slope = np.array([nom.interpolate(nom.reference_slope, x) for x in d])
    if not np.all(np.isfinite(pos)):
        raise ValueError("distances_m: outside the nominal path")
    col = 1 if plane == "vertical" else 2
    if offsets_m is None:
        offs = (np.linspace(0.5, 1.3 * float(np.max(nom.height_m)), 30) if plane == "vertical"
                else np.linspace(-100.0, 100.0, 31))
    else:
        offs = np.asarray(offsets_m, dtype=float)
    sigma = np.full((len(offs), len(d)), np.nan)
    n_vis = np.zeros((len(offs), len(d)), dtype=np.int64)
    qi = QUANTITIES.index(q)
    for r, off in enumerate(offs):
        p = pos.copy()
        p[:, col] = off
        row = ApproachPath(f"{plane} {off:g}", p, ypr, d, slope, frame=nom.frame,
                           frame_altitude_m=nom.frame_altitude_m)
        pb = bounds_along(row, const, cam, mnt, atm, nz)
        s = pb.sigma[:, qi]
        sigma[r] = np.where(np.isfinite(s), s, np.nan)
        n_vis[r] = pb.n_visible
    return CoverageMap(plane, q, d, offs, sigma, n_vis, pos[:, col], const.name)
