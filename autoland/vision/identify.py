"""Which blob is which beacon.

Tracking (predicted positions known): gated nearest-neighbour assignment, solved as a linear
assignment problem (Hungarian) on pixel distance.

Acquisition (no prediction): the constellation's geometry, seen from anywhere in an approach
corridor. Rays to three "basis" beacons are expressed in the tangent plane of their mean
direction (gnomonic coordinates z = (x + i y), x right, y up), which removes where the camera
points; the similarity-invariant shape w = (z_c − z_a) / (z_b − z_a) and the log angular
baseline ℓ = ln |z_b − z_a| then depend only on where the camera is (three numbers for three
numbers), and the rotation arg(z_b − z_a) on its roll about the line of sight. The matcher
tabulates (Re w, Im w, ℓ) over a grid of camera positions covering the corridor (distance,
height within the glide-angle limits, lateral offset within the azimuth limits), and accepts an
ordered triple of blobs when its descriptor lies within the grid's local spacing (plus a
centroid-noise allowance) of a tabulated one and its roll is within limits. With three
beacons any triangle has some pose, so the corridor is what rejects distractors; with more
beacons the others are predicted from the matched grid pose and counted as inliers. Among
accepted hypotheses the one with most beacons wins, then the best fit (shape residual, the
beacons' brightness ratios against their expected ratios, closeness to the nominal glide
path). Two different hypotheses that explain the blobs about equally well are reported as
ambiguous rather than guessed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import combinations, permutations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import linear_sum_assignment
from scipy.spatial import cKDTree

from autoland.constellation import Constellation
from autoland.glide_slope import GlideSlope
from autoland.sensor.radiometry import Emitter
from autoland.vision import _kernels as kern

FloatArray = NDArray[np.float64]
_UP = np.array([0.0, 1.0, 0.0])


@dataclass(frozen=True)
class ApproachCorridor:
    """Where the camera can be when the detector acquires without a prediction.

    Parameters
    ----------
    aim_x_m : float
        Glide-path aim point along the centreline [m].
    max_distance_m : float
        Farthest camera distance before the aim point [m].
    nominal_glide_deg : float
        Nominal glide-path angle, for the preference among hypotheses [deg].
    max_glide_deg : float
        Steepest angle of the camera above the aim point [deg].
    min_height_m : float
        Lowest camera height [m].
    height_margin_m : float
        Height allowed above the steepest glide line (flare, go-around) [m].
    max_lateral_deg : float
        Largest azimuth of the camera off the centreline seen from the aim point [deg].
    lateral_margin_m : float
        Lateral offset allowed beyond that cone (near the aim point) [m].
    max_roll_deg : float
        Largest roll of the camera about the line of sight [deg].
    near_margin_m : float
        Closest approach of the camera to the nearest basis beacon along X [m].
    """

    aim_x_m: float = 60.0
    max_distance_m: float = 12_000.0
    nominal_glide_deg: float = 3.0
    max_glide_deg: float = 8.0
    min_height_m: float = 0.5
    height_margin_m: float = 15.0
    max_lateral_deg: float = 8.0
    lateral_margin_m: float = 30.0
    max_roll_deg: float = 35.0
    near_margin_m: float = 120.0

    @property
    def nominal_glide_slope(self) -> GlideSlope:
        """The nominal glide path of the camera: ``nominal_glide_deg``, down to
        ``min_height_m`` at the aim point."""
        return GlideSlope(math.radians(self.nominal_glide_deg), self.aim_x_m, self.min_height_m)


def _norm(x: FloatArray) -> FloatArray:
    """Euclidean norm over the last axis, kept (as ``np.linalg.norm(x, axis=-1,
    keepdims=True)`` computes it)."""
    return np.sqrt(np.add.reduce(x * x, axis=-1, keepdims=True))


def _cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """a × b over the last axis (the products and differences of ``np.cross``, without its
    generic machinery)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a1 * b2 - a2 * b1
    out[..., 1] = a2 * b0 - a0 * b2
    out[..., 2] = a0 * b1 - a1 * b0
    return out


def _tangent(rays: FloatArray, up: FloatArray) -> tuple[NDArray[np.complex128], FloatArray]:
    """Gnomonic coordinates of rays (..., k, 3) about their mean, with 'up' fixing the axes.

    Returns complex coordinates (..., k) and the tangent frames (..., 3, 3) rows
    (mean, right, up).
    """
    m = rays.sum(axis=-2)
    m = m / _norm(m)
    right = _cross(m, up)
    right = right / _norm(right)
    upv = _cross(right, m)
    dot_m = np.einsum("...kj,...j->...k", rays, m)
    x = np.einsum("...kj,...j->...k", rays, right) / dot_m
    y = np.einsum("...kj,...j->...k", rays, upv) / dot_m
    frames = np.empty(m.shape[:-1] + (3, 3))
    frames[..., 0, :] = m
    frames[..., 1, :] = right
    frames[..., 2, :] = upv
    return x + 1j * y, frames


def _descriptor(z: NDArray[np.complex128]) -> tuple[FloatArray, FloatArray]:
    """(Re w, Im w, ℓ) and base angle of basis tangent coordinates (..., 3)."""
    base = z[..., 1] - z[..., 0]
    w = (z[..., 2] - z[..., 0]) / base
    feat = np.stack([w.real, w.imag, np.log(np.abs(base))], axis=-1)
    return feat, np.angle(base)


@dataclass
class MatchResult:
    """Outcome of identification.

    Attributes
    ----------
    assignment : ndarray (n_beacons,) of int
        Blob index for each beacon, −1 when not identified.
    ambiguous : bool
        Two different hypotheses fit about equally well (acquisition).
    score : float
        Cost of the chosen hypothesis (lower is better) [-].
    reason : str
        Why nothing was identified ('' otherwise).
    """

    assignment: NDArray[np.int64]
    ambiguous: bool = False
    score: float = np.inf
    reason: str = ""


def match_tracking(blob_uv: ArrayLike, predicted_uv: ArrayLike, gate_px: float) -> MatchResult:
    """Assign blobs to beacons by distance to their predicted image positions.

    Parameters
    ----------
    blob_uv : array (m, 2)
        Blob centres [px].
    predicted_uv : array (n, 2)
        Predicted beacon positions [px]; NaN rows are beacons without a prediction.
    gate_px : float
        Largest accepted distance [px].
    """
    b = np.asarray(blob_uv, dtype=float).reshape(-1, 2)
    p = np.asarray(predicted_uv, dtype=float).reshape(-1, 2)
    out = np.full(len(p), -1, dtype=np.int64)
    if not len(b) or not len(p):
        return MatchResult(out, reason="no blobs" if not len(b) else "no predictions")
    dist = np.linalg.norm(p[:, None, :] - b[None, :, :], axis=-1)
    dist = np.where(np.isfinite(dist), dist, np.inf)
    big = 1e6
    cost = np.where(dist <= gate_px, dist, big)
    rows, cols = linear_sum_assignment(cost)
    good = cost[rows, cols] < big
    out[rows[good]] = cols[good]
    score = float(np.sum(cost[rows[good], cols[good]])) if good.any() else np.inf
    return MatchResult(out, score=score, reason="" if good.any() else "no blob within the gate")


class ConstellationMatcher:
    """Acquisition-mode identification from constellation geometry (see module docstring).

    Parameters
    ----------
    constellation : Constellation
        Runway-frame beacons (their radiometric fields give the expected brightness ratios).
    corridor : ApproachCorridor
    n_distance, n_height, n_lateral : int
        Grid resolution over the corridor.
    """

    def __init__(
        self,
        constellation: Constellation,
        corridor: ApproachCorridor | None = None,
        n_distance: int = 90,
        n_height: int = 12,
        n_lateral: int = 15,
    ) -> None:
        self.constellation = constellation
        self.corridor = corridor or ApproachCorridor()
        self.positions = np.ascontiguousarray(constellation.positions_m, dtype=float)
        n = len(self.positions)
        if n < 3:
            raise ValueError("acquisition needs at least three beacons")
        self.emitters = [Emitter.from_beacon(b) for b in constellation.beacons]
        # The emitters' beam patterns as arrays (Emitter.intensity_per_w, vectorised).
        self._power = np.array([e.power_w for e in self.emitters])
        self._axis = np.array([e.axis for e in self.emitters])
        self._gaussian = np.array([e.pattern != "lambertian" for e in self.emitters])
        self._peak = np.array([e.peak_intensity_per_w for e in self.emitters])
        self._beam_s = np.array([np.radians(e.half_angle_deg) / np.sqrt(2.0 * np.log(2.0))
                                 for e in self.emitters])
        self._perms: dict[int, NDArray[np.int64]] = {}
        self._pairs: dict[int, tuple[NDArray[np.int64], NDArray[np.int64]]] = {}
        # Basis triples: those that stay in view longest (largest mean X) first, then those
        # with the widest triangle seen from the nominal approach.
        triples = list(combinations(range(n), 3))
        cx = self.positions[:, 0]

        def area(t):
            p = self.positions[list(t)]
            return np.linalg.norm(np.cross(p[1] - p[0], p[2] - p[0]))

        triples.sort(key=lambda t: (-np.mean(cx[list(t)]), -area(t)))
        self.basis = [t for t in triples if area(t) > 1.0][:4]
        self._tables = [self._build(t, n_distance, n_height, n_lateral) for t in self.basis]

    def _grid(self, basis: tuple[int, int, int], nd: int, nh: int, nl: int) -> FloatArray:
        c = self.corridor
        x_near = float(np.min(self.positions[list(basis), 0]))
        x_max = x_near - c.near_margin_m
        x_min = c.aim_x_m - c.max_distance_m
        s = np.geomspace(c.near_margin_m, x_near - x_min, nd)
        xs = x_near - s
        xs = xs[xs <= x_max + 1e-9]
        hs = np.linspace(0.0, 1.0, nh)
        ls = np.linspace(-1.0, 1.0, nl)
        xg, hg, lg = np.meshgrid(xs, hs, ls, indexing="ij")
        before = np.maximum(c.aim_x_m - xg, 0.0)
        h_max = np.tan(np.radians(c.max_glide_deg)) * before + c.height_margin_m
        height = c.min_height_m + hg**2 * (h_max - c.min_height_m)  # dense near the ground
        z_max = np.tan(np.radians(c.max_lateral_deg)) * before + c.lateral_margin_m
        return np.stack([xg, height, lg * z_max], axis=-1)

    def _build(self, basis, nd, nh, nl) -> dict:
        grid = self._grid(basis, nd, nh, nl)  # (nx, nh, nl, 3)
        shape = grid.shape[:-1]
        cams = grid.reshape(-1, 3)
        rel = self.positions[None, :, :] - cams[:, None, :]
        rng = np.linalg.norm(rel, axis=-1)
        rays = rel / rng[..., None]
        up = np.array([0.0, 1.0, 0.0])
        zb, frames = _tangent(rays[:, list(basis), :], up)
        feat, angle = _descriptor(zb)
        # Tangent coordinates of every beacon in the basis frame (for inlier prediction).
        dot_m = np.einsum("gkj,gj->gk", rays, frames[:, 0])
        z_all = (np.einsum("gkj,gj->gk", rays, frames[:, 1])
                 + 1j * np.einsum("gkj,gj->gk", rays, frames[:, 2])) / dot_m
        # Expected relative brightness (beam pattern and 1/R², atmosphere left out).
        inten = np.stack([e.power_w * e.intensity_per_w(-rays[:, j]) for j, e in
                          enumerate(self.emitters)], axis=1)
        log_b = np.log(np.maximum(inten, 1e-30) / rng**2)
        # Local grid spacing in descriptor space: half the largest jump to a grid neighbour.
        f = feat.reshape(*shape, 3)
        spacing = np.zeros(shape)
        for axis in range(3):
            d = np.linalg.norm(np.diff(f, axis=axis), axis=-1)
            pad_lo = [(0, 0)] * 3
            pad_hi = [(0, 0)] * 3
            pad_lo[axis] = (1, 0)
            pad_hi[axis] = (0, 1)
            spacing = np.maximum(spacing, np.pad(d, pad_lo, constant_values=0))
            spacing = np.maximum(spacing, np.pad(d, pad_hi, constant_values=0))
        # A point inside a grid cell is within half a cell diagonal of a node.
        tol = 0.5 * np.sqrt(3.0) * spacing.reshape(-1)
        ok = np.all(np.isfinite(feat), axis=1) & (dot_m[:, list(basis)].min(axis=1) > 0)
        return dict(
            basis=basis, tree=cKDTree(feat[ok]), feat=feat[ok], angle=angle[ok], tol=tol[ok],
            z_all=z_all[ok], log_b=log_b[ok], cams=cams[ok],
            visible=(dot_m[ok] > 0),
        )

    def _describe(self, cams: FloatArray, basis) -> tuple[FloatArray, FloatArray, NDArray]:
        """Descriptor (H, 3), base angle (H,) and basis-frame coordinates of all beacons (NaN
        for those behind), from camera positions (H, 3) (compiled:
        :func:`autoland.vision._kernels.describe_cameras`)."""
        return kern.describe_cameras(np.ascontiguousarray(cams, dtype=float), self.positions,
                                     np.asarray(basis, dtype=np.int64))

    def _refine(self, cams: FloatArray, target: FloatArray, basis, iterations: int = 4):
        """Newton on the camera position so that its descriptor equals ``target`` (H, 3).

        Finite-difference Jacobian (step 10⁻⁴ of the distance to the basis centroid), steps
        limited to 0.3 of that distance, the height kept ≥ 0.05 m, until no hypothesis moves
        by more than 10⁻⁷ of its distance (compiled:
        :func:`autoland.vision._kernels.refine_cameras`).
        """
        return kern.refine_cameras(np.ascontiguousarray(cams, dtype=float),
                                   np.ascontiguousarray(target, dtype=float), self.positions,
                                   np.asarray(basis, dtype=np.int64), int(iterations))

    def _in_corridor(self, cams: FloatArray, basis) -> NDArray[np.bool_]:
        c = self.corridor
        x_near = float(np.min(self.positions[list(basis), 0]))
        x, y, z = cams[:, 0], cams[:, 1], cams[:, 2]
        before = np.maximum(c.aim_x_m - x, 0.0)
        h_max = np.tan(np.radians(c.max_glide_deg)) * before + c.height_margin_m
        z_max = np.tan(np.radians(c.max_lateral_deg)) * before + c.lateral_margin_m
        return ((x <= x_near - 0.8 * c.near_margin_m) & (x >= c.aim_x_m - 1.05 * c.max_distance_m)
                & (y >= 0.5 * c.min_height_m) & (y <= 1.1 * h_max) & (np.abs(z) <= 1.1 * z_max))

    def match(
        self,
        rays_camera: ArrayLike,
        flux_e: ArrayLike,
        camera_project,
        centroid_sigma_px: float = 0.3,
        focal_px: float = 1000.0,
        image_size_px: tuple[int, int] = (640, 512),
        brightness_tolerance: float = 1.5,
        max_extinction_per_m: float = 0.01,
        max_optical_depth: float = 10.0,
        brightness_preference: float = 1.0,
        ambiguity_margin: float = 1.5,
        max_cost: float = 3.0,
    ) -> MatchResult:
        """Identify beacons among blobs without a predicted pose.

        Parameters
        ----------
        rays_camera : array (m, 3)
            Unit rays of the blob centres in the camera frame (X' optical axis, Y' up,
            Z' right), lens distortion removed.
        flux_e : array (m,)
            Blob fluxes [e⁻].
        camera_project : callable
            Maps camera-frame rays (k, 3) to ideal pixel coordinates (k, 2) [px].
        centroid_sigma_px : float
            Centroid uncertainty allowed in the shape and inlier tests [px].
        focal_px : float
            Focal length [px] (converts the tangent plane to pixels).
        image_size_px : (int, int)
            Sensor width and height [px], to tell which predicted beacons should be seen.
        brightness_tolerance : float
            Factor within which a blob's flux ratio may differ from the ratio expected at the
            hypothesised pose (beam pattern and 1/R²) before it is penalised [-].
        max_extinction_per_m : float
            Largest extinction allowed for: beacons at different ranges R_j may differ by a
            further factor exp(σ |R_i − R_j|) in their ratio, σ = min(σ_max, τ_max / R_near)
            (0.01 /m ≈ 400 m visibility, Kim) [1/m].
        max_optical_depth : float
            τ_max: a beacon seen through more than this optical depth (43 dB for 10) is too
            faint to detect, which bounds σ along the path to the nearer beacon [-].
        brightness_preference : float
            Weight of the mean log ratio of the brightest candidate's flux to the matched
            blobs' fluxes: the power law makes the beacons the brightest in-band point
            sources, so among hypotheses that fit equally the brighter wins [-].
        ambiguity_margin : float
            Cost difference below which two different hypotheses are ambiguous [-].
        max_cost : float
            Hypotheses costing more are not accepted even when alone (three dim specks of
            unequal brightness fit some pose, but not as beacons) [-].

        Notes
        -----
        Each ordered triple of blobs whose descriptor is near the tabulated corridor starts a
        Newton solve for the camera position that reproduces it exactly; the hypothesis
        stands if that position lies in the corridor and the roll is within limits. The other
        beacons are predicted from that position and matched within a 3σ + 1 px gate. Cost:
        inlier residuals (χ²/2), 3 × brightness-ratio excess, the brightness preference, the
        glide-path prior, +4 per beacon
        predicted on the sensor but not found, −4 per extra beacon found.
        """
        rays = np.asarray(rays_camera, dtype=float).reshape(-1, 3)
        flux = np.maximum(np.asarray(flux_e, dtype=float).reshape(-1), 1e-9)
        n = len(self.positions)
        m = len(rays)
        empty = np.full(n, -1, dtype=np.int64)
        if m < 3:
            return MatchResult(empty, reason=f"{m} blob(s): at least 3 needed to acquire")
        perms = self._perms.get(m)
        if perms is None:
            perms = self._perms[m] = np.array(list(permutations(range(m), 3)), dtype=np.int64)
        zc, frames, feat, angle = kern.tangent_triples(np.ascontiguousarray(rays), perms)
        base_px = np.exp(feat[:, 2]) * focal_px
        noise = 3.0 * np.sqrt(2.0) * centroid_sigma_px / base_px
        log_f = np.log(flux)
        blob_px = camera_project(rays)
        max_roll = np.radians(self.corridor.max_roll_deg)
        width, height = image_size_px
        scored: dict[tuple, float] = {}
        for table in self._tables:
            basis = table["basis"]
            dist, node = table["tree"].query(feat, k=1, distance_upper_bound=2.0)
            near = np.isfinite(dist)
            g = np.minimum(node, len(table["tol"]) - 1)
            near &= dist <= 3.0 * table["tol"][g] + noise * np.sqrt(3.0)
            idx = np.flatnonzero(near)
            if not idx.size:
                continue
            cams, f_ref, ang_ref, z_all = self._refine(table["cams"][g[idx]], feat[idx], basis)
            resid = np.linalg.norm(f_ref - feat[idx], axis=1)
            roll = np.angle(np.exp(1j * (angle[idx] - ang_ref)))
            keep = ((resid <= noise[idx]) & (np.abs(roll) <= max_roll)
                    & self._in_corridor(cams, basis))
            others = [j for j in range(n) if j not in basis]
            for h in np.flatnonzero(keep):
                p = idx[h]
                assign = np.full(n, -1, dtype=np.int64)
                assign[list(basis)] = perms[p]
                cost = 0.0
                zt = z_all[h]
                missed = 0
                if others:
                    za_t, zb_t = zt[basis[0]], zt[basis[1]]
                    scale_rot = (zc[p, 1] - zc[p, 0]) / (zb_t - za_t)
                    pred_z = zc[p, 0] + scale_rot * (zt[others] - za_t)
                    fr = frames[p]
                    pred_rays = (fr[0] + pred_z.real[:, None] * fr[1]
                                 + pred_z.imag[:, None] * fr[2])
                    pred_px = camera_project(pred_rays)
                    on_sensor = ((pred_px[:, 0] >= 0) & (pred_px[:, 0] < width)
                                 & (pred_px[:, 1] >= 0) & (pred_px[:, 1] < height))
                    used = set(perms[p].tolist())
                    free = [i for i in range(m) if i not in used]
                    sigma_pred = 3.0 * centroid_sigma_px * (1.0 + np.abs(scale_rot) * np.abs(
                        zt[others] - za_t) / np.abs(zb_t - za_t))
                    gate = sigma_pred + 1.0
                    if free:
                        d = np.linalg.norm(pred_px[:, None, :] - blob_px[None, free, :], axis=-1)
                        d = np.where(np.isfinite(d), d, np.inf)
                        cst = np.where(d <= gate[:, None], d, 1e6)
                        r_, c_ = linear_sum_assignment(cst)
                        for rr, cc in zip(r_, c_, strict=True):
                            if cst[rr, cc] < 1e6:
                                assign[others[rr]] = free[cc]
                                cost += 0.5 * (d[rr, cc] / (sigma_pred[rr] / 3.0)) ** 2 - 4.0
                    found_o = np.array([assign[j] >= 0 for j in others])
                    missed = int(np.sum(on_sensor & ~found_o))
                found = assign >= 0
                rel = cams[h] - self.positions[found]
                rng_j = _norm(rel)[:, 0]
                inten = self._intensity(found, rel / rng_j[:, None])
                lb = np.log(np.maximum(inten, 1e-30) / rng_j**2)
                lf = log_f[assign[found]]
                iu, ju = self._pair_indices(len(lf))
                delta = (lf[iu] - lf[ju]) - (lb[iu] - lb[ju])
                sigma_ext = np.minimum(max_extinction_per_m, max_optical_depth
                                       / np.minimum(rng_j[iu], rng_j[ju]))
                tol = np.log(brightness_tolerance) + sigma_ext * np.abs(rng_j[iu] - rng_j[ju])
                cost += 3.0 * float(np.sum(np.maximum(np.abs(delta) - tol, 0)))
                # Beacons are meant to be the brightest in-band point sources.
                cost += brightness_preference * float(np.mean(log_f.max() - lf))
                cost += 4.0 * missed + float(self._prior(cams[h:h + 1])[0])
                key = tuple(assign.tolist())
                scored[key] = min(cost, scored.get(key, np.inf))
        if not scored:
            return MatchResult(empty, reason="no arrangement of blobs matches the constellation "
                                             "from the approach corridor")
        ranked = sorted(scored.items(), key=lambda kv: kv[1])
        best_key, best_cost = ranked[0]
        if best_cost > max_cost:
            return MatchResult(empty, score=best_cost,
                               reason="no arrangement of blobs is consistent with the beacons "
                                      f"(best cost {best_cost:.1f})")
        ambiguous = any(cost - best_cost < ambiguity_margin and not self._compatible(best_key, k)
                        for k, cost in ranked[1:])
        return MatchResult(np.array(best_key, dtype=np.int64), ambiguous=ambiguous,
                           score=best_cost,
                           reason="ambiguous identification" if ambiguous else "")

    def _intensity(self, beacons: NDArray[np.bool_], directions: FloatArray) -> FloatArray:
        """Radiant intensity [W/sr] of the selected beacons toward unit directions (k, 3)."""
        cos_t = np.clip(np.add.reduce(directions * self._axis[beacons], axis=1), -1.0, 1.0)
        lamb = np.maximum(cos_t, 0.0) / np.pi
        gauss = self._gaussian[beacons]
        if gauss.any():
            theta = np.arccos(cos_t)
            lamb = np.where(gauss, self._peak[beacons]
                            * np.exp(-0.5 * (theta / self._beam_s[beacons]) ** 2), lamb)
        return self._power[beacons] * lamb

    def _pair_indices(self, k: int) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        """``np.triu_indices(k, 1)``, cached."""
        pairs = self._pairs.get(k)
        if pairs is None:
            pairs = self._pairs[k] = np.triu_indices(k, 1)
        return pairs

    def _prior(self, cams: FloatArray) -> FloatArray:
        """Preference for the nominal glide path: squared height and lateral deviations over
        the corridor's half-widths at that distance [-]."""
        c = self.corridor
        before = np.maximum(c.aim_x_m - cams[:, 0], 0.0)
        nominal = c.nominal_glide_slope.height_m(before)
        h_half = np.tan(np.radians(c.max_glide_deg)) * before + c.height_margin_m
        z_half = np.tan(np.radians(c.max_lateral_deg)) * before + c.lateral_margin_m
        return ((cams[:, 1] - nominal) / h_half) ** 2 + (cams[:, 2] / z_half) ** 2

    @staticmethod
    def _compatible(a: tuple, b: tuple) -> bool:
        """Two assignments agree on every beacon both identify."""
        return all(x == y or x < 0 or y < 0 for x, y in zip(a, b, strict=True))
