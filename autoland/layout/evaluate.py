"""How well a beacon layout lets the aircraft know its pose along the approach.

At every pose of the approach (or of each member of a family of approaches):

1. the camera pose from the body pose and the mount (:mod:`autoland.layout.path`);
2. each beacon's visibility (in front, in the field of view, detected) and image-centre noise
   σᵢ from the photomatrix's SNR (:mod:`autoland.layout.noise`);
3. the Jacobian J of the 2n pixel coordinates with respect to the camera's six pose
   parameters, by central differences of the pose solver's own projection model
   (:func:`autoland.pose.model.image_yz`, the same construction as
   :func:`autoland.pose.crlb`), over the visible beacons;
4. the Fisher information F = Jᵀ diag(1/σᵢ²) J, carried to the body pose through the mount,
   F_b = Gᵀ F G with G = ∂(camera)/∂(body), and the Cramér–Rao bound C_b = F_b⁻¹ -- the
   smallest covariance any unbiased pose estimate from that frame can have; with one σ for
   every beacon it is :func:`autoland.pose.crlb` carried through the mount;
5. the bounds of the quantities that matter for landing: range (X), ΔY and ΔZ (the
   deviations from the reference path at the estimated along-track position, so
   δY − (dY/dX) δX and δZ − (dZ/dX) δX, see :mod:`autoland.layout.path`), roll, pitch, yaw;
6. conditioning: the condition number of the column-equilibrated Jacobian in the solver's
   scaled parameters (positions over the distance to the beacons), and, with exactly three
   beacons in view, the margin to the P3P danger cylinder (:mod:`autoland.layout.geometry`).

Fewer than three beacons in view: no fix, the bound is infinite ("blind").
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from autoland import frames
from autoland.constellation import Beacon, Constellation, load_constellation
from autoland.layout.geometry import CRITICAL_MARGIN, LayoutShape, layout_shape, p3p_margin
from autoland.layout.noise import BeaconVisibility, PixelNoise, beacon_visibility
from autoland.layout.path import ApproachPath, approach_family
from autoland.pose import model
from autoland.sensor.atmosphere import AtmosphereOptics
from autoland.sensor.camera import Camera, camera_preset

FloatArray = NDArray[np.float64]

QUANTITIES = ("range", "dy", "dz", "roll", "pitch", "yaw")
UNITS = {"range": "m", "dy": "m", "dz": "m", "roll": "rad", "pitch": "rad", "yaw": "rad"}
LABELS = {"range": "range (X)", "dy": "ΔY", "dz": "ΔZ", "roll": "roll", "pitch": "pitch",
          "yaw": "yaw"}
# Condition number above which the pose solver refuses a fix (autoland.pose.solver).
MAX_CONDITION = 1e7
DEFAULT_GATE_HEIGHTS_M = (100.0, 30.0, 15.0)
# Two beacons imaged closer than this are flagged as merging: 5 px is > 8 σ of the swir-640's
# 0.6 px PSF, so one beacon's light adds < 1e-13 of its peak to the other's centroid window.
MIN_SEPARATION_PX = 5.0
_EPS3 = np.finfo(float).eps ** (1.0 / 3.0)


@dataclass(frozen=True)
class Gate:
    """A point of the approach at which the bounds are reported.

    Parameters
    ----------
    name : str
        Label (``"100 m"``, ``"touchdown"``).
    distance_m : float
        Distance still to go along the nominal path [m].
    """

    name: str
    distance_m: float


def height_gates(path: ApproachPath, heights_m: Sequence[float] = DEFAULT_GATE_HEIGHTS_M,
                 touchdown: bool = True) -> tuple[Gate, ...]:
    """Gates where the (nominal) path descends through the given heights, and touchdown."""
    gates = []
    for h in heights_m:
        d = path.distance_at_height(float(h))
        if math.isfinite(d):
            gates.append(Gate(f"{h:g} m", d))
    if touchdown:
        gates.append(Gate("touchdown", float(np.min(path.distance_m))))
    return tuple(gates)


def distance_gates(distances_m: Sequence[float], end: bool = True,
                   end_name: str = "contact", path: ApproachPath | None = None
                   ) -> tuple[Gate, ...]:
    """Gates at distances to go [m] (relative paths), and the path's end."""
    gates = [Gate(f"{d:g} m to go", float(d)) for d in distances_m]
    if end:
        gates.append(Gate(end_name, 0.0 if path is None else float(np.min(path.distance_m))))
    return tuple(gates)


def pixel_jacobian(camera_params: ArrayLike, beacons_m: ArrayLike, camera_matrix: ArrayLike
                   ) -> FloatArray:
    """Jacobian of the beacons' pixel coordinates w.r.t. the camera pose parameters.

    Central differences of :func:`autoland.pose.model.image_yz` with steps ε^(1/3)·scale
    (scale: distance to the beacons' centroid for positions, 1 rad for angles), as
    :func:`autoland.pose.crlb` takes them.

    Parameters
    ----------
    camera_params : array (m, 6)
        (X, Y, Z [m], yaw, pitch, roll [rad]) of the camera.
    beacons_m : array (n, 3)
        Beacon positions [m].
    camera_matrix : array (3, 3)
        Intrinsics K [px].

    Returns
    -------
    ndarray (m, 2n, 6)
        ∂(u₁, v₁, …, u_n, v_n)/∂p [px/m, px/rad]; rows in beacon order.
    """
    p = np.atleast_2d(np.asarray(camera_params, dtype=float))
    b = np.asarray(beacons_m, dtype=float)
    a, _ = model.pixel_affine(np.asarray(camera_matrix, dtype=float))
    dist = np.maximum(np.linalg.norm(b.mean(axis=0) - p[:, :3], axis=1), 1.0)
    h = _EPS3 * np.concatenate([np.repeat(dist[:, None], 3, axis=1), np.ones((len(p), 3))],
                               axis=1)
    idx = np.arange(6)
    plus = np.repeat(p[:, None], 6, axis=1)
    minus = plus.copy()
    plus[:, idx, idx] += h
    minus[:, idx, idx] -= h
    yp, _ = model.image_yz(plus, b)
    ym, _ = model.image_yz(minus, b)
    jac = ((yp - ym) @ a.T).reshape(len(p), 6, -1) / (2.0 * h[:, :, None])
    return np.swapaxes(jac, 1, 2)


def quantity_rows(reference_slope: ArrayLike) -> FloatArray:
    """Linear maps from the body pose error (δX, δY, δZ, δψ, δυ, δγ) to the errors of the
    landing quantities, one (6, 6) per pose, rows in :data:`QUANTITIES` order."""
    s = np.atleast_2d(np.asarray(reference_slope, dtype=float))
    rows = np.zeros((len(s), 6, 6))
    rows[:, 0, 0] = 1.0                      # range: along-track X
    rows[:, 1, 1], rows[:, 1, 0] = 1.0, -s[:, 0]   # ΔY = δY − (dY/dX) δX
    rows[:, 2, 2], rows[:, 2, 0] = 1.0, -s[:, 1]   # ΔZ = δZ − (dZ/dX) δX
    rows[:, 3, 5] = 1.0                      # roll
    rows[:, 4, 4] = 1.0                      # pitch
    rows[:, 5, 3] = 1.0                      # yaw
    return rows


def _inverse_spd(fisher: FloatArray, usable: NDArray[np.bool_]) -> FloatArray:
    """Batched inverse of symmetric positive (semi-)definite matrices after equilibration;
    inf where not usable or numerically singular."""
    out = np.full_like(fisher, np.inf)
    diag = np.einsum("mii->mi", fisher)
    ok = usable & np.all(diag > 0, axis=1)
    if not ok.any():
        return out
    d = 1.0 / np.sqrt(diag[ok])
    fe = fisher[ok] * d[:, :, None] * d[:, None, :]
    w, v = np.linalg.eigh(fe)
    good = w[:, 0] > 1e-15 * w[:, -1]
    with np.errstate(divide="ignore"):
        inv = (v / np.where(good[:, None], w, np.inf)[:, None, :]) @ np.swapaxes(v, 1, 2)
    inv = inv * d[:, :, None] * d[:, None, :]
    inv[~good] = np.inf
    sel = np.flatnonzero(ok)
    out[sel] = inv
    return out


def _condition(jac: FloatArray, visible: NDArray[np.bool_], dist: FloatArray) -> FloatArray:
    """Condition number of the column-equilibrated Jacobian in scaled parameters, over the
    visible beacons' rows (inf with fewer than three)."""
    rows = np.repeat(visible, 2, axis=1)[:, :, None]
    js = np.where(rows, jac, 0.0) * np.concatenate(
        [np.repeat(dist[:, None], 3, axis=1), np.ones((len(dist), 3))], axis=1)[:, None, :]
    norms = np.linalg.norm(js, axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        js = js / np.where(norms > 0, norms, np.inf)[:, None, :]
        s = np.linalg.svd(js, compute_uv=False)
        cond = s[:, 0] / s[:, -1]
    cond = np.where(np.isfinite(cond), cond, np.inf)
    return np.where(visible.sum(axis=1) >= 3, cond, np.inf)


@dataclass(eq=False)
class PathBounds:
    """The bounds along one approach path; arrays per pose (m,).

    Attributes
    ----------
    path : ApproachPath
    visibility : BeaconVisibility
    n_visible : ndarray (m,) of int
    sigma : ndarray (m, 6)
        One-sigma bounds of :data:`QUANTITIES` [m, m, m, rad, rad, rad]; inf where blind.
    covariance_body : ndarray (m, 6, 6)
        CRLB of the body (X, Y, Z, yaw, pitch, roll) [m², m·rad, rad²].
    covariance_camera : ndarray (m, 6, 6)
        CRLB of the camera pose parameters [m², m·rad, rad²].
    condition : ndarray (m,)
        Condition number of the column-equilibrated scaled Jacobian [-].
    p3p_margin : ndarray (m,)
        Danger-cylinder margin with exactly three beacons in view, NaN otherwise [-].
    camera_params : ndarray (m, 6)
    min_separation_px : ndarray (m,)
        Smallest image distance between two visible beacons [px] (inf with fewer than two).
    """

    path: ApproachPath
    visibility: BeaconVisibility
    n_visible: NDArray[np.int64]
    sigma: FloatArray
    covariance_body: FloatArray
    covariance_camera: FloatArray
    condition: FloatArray
    p3p_margin: FloatArray
    camera_params: FloatArray
    min_separation_px: FloatArray

    @property
    def distance_m(self) -> FloatArray:
        return self.path.distance_m

    def sigma_of(self, quantity: str) -> FloatArray:
        """The bound of one quantity along the path [m or rad]."""
        return self.sigma[:, QUANTITIES.index(quantity)]

    def at(self, distance_m: float) -> FloatArray:
        """The six bounds interpolated at a distance to go (6,) [m, rad]."""
        return self.path.interpolate(self.sigma, distance_m)


def bounds_along(
    path: ApproachPath,
    constellation: Constellation,
    camera: Camera,
    mount: frames.CameraMount,
    atmosphere: AtmosphereOptics,
    noise: PixelNoise,
) -> PathBounds:
    """The bounds along one path (see the module docstring); the building block of
    :func:`evaluate`.

    Parameters
    ----------
    path : ApproachPath
        Body poses in the constellation's frame.
    constellation : Constellation
    camera : Camera
    mount : frames.CameraMount
    atmosphere : AtmosphereOptics
    noise : PixelNoise

    Returns
    -------
    PathBounds
    """
    beacons = constellation.positions_m
    k = camera.camera_matrix()
    cam = path.camera_params(mount)
    g = path.camera_from_body_jacobian(mount)
    vis = beacon_visibility(constellation, camera, cam, atmosphere, noise,
                            path.frame_altitude_m)
    jac = pixel_jacobian(cam, beacons, k)                          # (m, 2n, 6)
    weight = np.repeat(1.0 / vis.noise_px**2, 2, axis=1)           # 0 where not visible
    fisher = np.einsum("mki,mk,mkj->mij", jac, weight, jac)
    n_vis = vis.visible.sum(axis=1)
    usable = n_vis >= 3
    cov_cam = _inverse_spd(fisher, usable)
    fisher_body = np.swapaxes(g, 1, 2) @ fisher @ g
    cov_body = _inverse_spd(fisher_body, usable)
    rows = quantity_rows(path.reference_slope)
    with np.errstate(invalid="ignore"):
        var = np.einsum("mqi,mij,mqj->mq", rows, np.where(np.isinf(cov_body), 0.0, cov_body),
                        rows)
    sigma = np.sqrt(np.maximum(var, 0.0))
    blind = ~np.all(np.isfinite(cov_body), axis=(1, 2))
    sigma[blind] = np.inf
    dist = np.maximum(np.linalg.norm(beacons.mean(axis=0) - cam[:, :3], axis=1), 1.0)
    cond = _condition(jac, vis.visible, dist)
    margin = p3p_margin(beacons, vis.visible, cam[:, :3])
    return PathBounds(path, vis, n_vis, sigma, cov_body, cov_cam, cond, margin, cam,
                      _min_separation(vis))


def _min_separation(vis: BeaconVisibility) -> FloatArray:
    """Smallest pairwise image distance of the visible beacons at each pose [px]."""
    uv = np.where(vis.visible[..., None], vis.uv_px, np.nan)
    d = np.linalg.norm(uv[:, :, None, :] - uv[:, None, :, :], axis=-1)
    n = uv.shape[1]
    d[:, np.arange(n), np.arange(n)] = np.nan
    d = np.where(np.isnan(d), np.inf, d)
    return d.min(axis=(1, 2)) if n > 1 else np.full(len(uv), np.inf)


def _as_constellation(value) -> Constellation:
    if isinstance(value, Constellation):
        return value
    if isinstance(value, (str, Path)):
        return load_constellation(value)
    b = np.asarray(value, dtype=float)
    if b.ndim != 2 or b.shape[1] != 3:
        raise ValueError("constellation: expected a Constellation, a preset/file or (n, 3) "
                         "positions [m]")
    return Constellation("positions", tuple(Beacon(f"B{i + 1}", b[i]) for i in range(len(b))))


def _as_atmosphere(value) -> AtmosphereOptics:
    if value is None:
        return AtmosphereOptics()
    if isinstance(value, AtmosphereOptics):
        return value
    return AtmosphereOptics(float(value))


@lru_cache(maxsize=1)
def default_mount() -> frames.CameraMount:
    """The camera mount of the default airframe profile (``autoland-uav``)."""
    from autoland.flight.profile import load_profile

    return load_profile("autoland-uav").mount


@dataclass(eq=False)
class LayoutEvaluation:
    """Bounds of one layout along an approach family, with its flags.

    Attributes
    ----------
    constellation : Constellation
    camera : Camera
    mount : frames.CameraMount
    atmosphere : AtmosphereOptics
    noise : PixelNoise
    paths : list of PathBounds
        The first is the nominal approach (gates are placed on it).
    gates : tuple of Gate
    shape : LayoutShape
        Collinearity / planarity of the beacons.
    critical_margin : float
        Danger-cylinder margin below which the layout is flagged [-].
    """

    constellation: Constellation
    camera: Camera
    mount: frames.CameraMount
    atmosphere: AtmosphereOptics
    noise: PixelNoise
    paths: list[PathBounds]
    gates: tuple[Gate, ...]
    shape: LayoutShape
    critical_margin: float = CRITICAL_MARGIN
    extras: dict = field(default_factory=dict)

    @property
    def nominal(self) -> PathBounds:
        return self.paths[0]

    def envelope(self) -> FloatArray:
        """Worst bound over the family at each pose of the nominal path (m, 6) [m, rad];
        other members are interpolated at the nominal distances."""
        nom = self.nominal
        out = nom.sigma.copy()
        for pb in self.paths[1:]:
            if len(pb.distance_m) == len(nom.distance_m) and np.allclose(pb.distance_m,
                                                                          nom.distance_m):
                other = pb.sigma
            else:
                other = np.array([pb.at(d) for d in nom.distance_m])
            out = np.fmax(out, other)
        return out

    def worst(self, quantity: str | None = None) -> float | dict[str, float]:
        """Worst-case bound over all poses of all paths [m or rad] (inf if blind anywhere);
        all six as a dict without ``quantity``."""
        allv = np.concatenate([pb.sigma for pb in self.paths])
        worst = {q: float(np.max(allv[:, i])) for i, q in enumerate(QUANTITIES)}
        return worst if quantity is None else worst[quantity]

    def gate_bounds(self) -> dict[str, dict[str, float]]:
        """Worst bound over the family at each gate: {gate: {quantity: σ}} [m, rad]."""
        out = {}
        for gate in self.gates:
            vals = np.array([pb.at(gate.distance_m) for pb in self.paths])
            vals = np.where(np.isnan(vals), -np.inf, vals)
            worst = np.max(vals, axis=0)
            out[gate.name] = {q: float(worst[i]) if np.isfinite(worst[i]) or worst[i] > 0
                              else math.nan for i, q in enumerate(QUANTITIES)}
        return out

    @property
    def min_p3p_margin(self) -> float:
        """Smallest danger-cylinder margin met (NaN if never exactly three in view)."""
        vals = np.concatenate([pb.p3p_margin for pb in self.paths])
        return float(np.nanmin(vals)) if np.any(np.isfinite(vals)) else math.nan

    @property
    def max_condition(self) -> float:
        """Largest condition number met where a fix is possible [-]."""
        vals = np.concatenate([pb.condition[pb.n_visible >= 3] for pb in self.paths])
        return float(np.max(vals)) if len(vals) else math.inf

    @property
    def min_separation_px(self) -> float:
        """Smallest image distance between two visible beacons met [px]."""
        return float(min(np.min(pb.min_separation_px) for pb in self.paths))

    @property
    def blind_fraction(self) -> float:
        """Fraction of the poses with fewer than three beacons in view [-]."""
        n = np.concatenate([pb.n_visible for pb in self.paths])
        return float(np.mean(n < 3))

    def flags(self) -> dict[str, bool]:
        """``collinear`` (beacons nearly on one line), ``p3p_critical`` (a three-beacon pose
        within the critical margin of the danger cylinder), ``ill_conditioned`` (a pose the
        solver would refuse, condition > 1e7), ``blind`` (fewer than three beacons in view
        somewhere), ``merging`` (two visible beacons imaged closer than 5 px)."""
        margin = self.min_p3p_margin
        return {
            "collinear": self.shape.collinear,
            "p3p_critical": bool(math.isfinite(margin) and margin < self.critical_margin),
            "ill_conditioned": bool(self.max_condition > MAX_CONDITION),
            "blind": bool(self.blind_fraction > 0.0),
            "merging": bool(self.min_separation_px < MIN_SEPARATION_PX),
        }

    def beacon_visible_fraction(self) -> dict[str, float]:
        """Fraction of the poses (all paths) in which each beacon gives a centre."""
        vis = np.concatenate([pb.visibility.visible for pb in self.paths])
        return {bid: float(vis[:, j].mean()) for j, bid in enumerate(self.constellation.ids)}

    def summary(self) -> dict:
        """JSON-ready summary (SI units; angles in rad, with _deg copies)."""
        def clean(v: float):
            return v if math.isfinite(v) else (None if math.isnan(v) else "inf")

        gates = {}
        for name, vals in self.gate_bounds().items():
            gates[name] = {f"{q}_{UNITS[q]}": clean(v) for q, v in vals.items()}
            for q in ("roll", "pitch", "yaw"):
                gates[name][f"{q}_deg"] = clean(math.degrees(vals[q]))
        worst = self.worst()
        return {
            "constellation": self.constellation.name,
            "constellation_file": str(self.constellation.source or ""),
            "frame": self.constellation.frame,
            "n_beacons": len(self.constellation),
            "beacons_m": self.constellation.positions_m.tolist(),
            "camera": self.camera.name,
            "atmosphere": self.atmosphere.describe(),
            "visibility_m": self.atmosphere.visibility_m,
            "illumination": self.noise.illumination,
            "power": self.noise.power,
            "detection_snr": self.noise.detection_snr,
            "paths": [pb.path.name for pb in self.paths],
            "poses_per_path": len(self.nominal.distance_m),
            "start_distance_m": float(np.max(self.nominal.distance_m)),
            "gates": {g.name: g.distance_m for g in self.gates},
            "bounds_at_gates": gates,
            "worst": {f"{q}_{UNITS[q]}": clean(v) for q, v in worst.items()},
            "flags": self.flags(),
            "collinearity": self.shape.collinearity,
            "planarity": self.shape.planarity,
            "min_p3p_margin": clean(self.min_p3p_margin),
            "max_condition": clean(self.max_condition),
            "min_separation_px": clean(self.min_separation_px),
            "blind_fraction": self.blind_fraction,
            "beacon_visible_fraction": self.beacon_visible_fraction(),
            **self.extras,
        }

    def table(self) -> str:
        """Markdown table of the bounds at the gates (worst over the family)."""
        heads = ["gate", "distance to go [m]", "σ range [m]", "σ ΔY [m]", "σ ΔZ [m]",
                 "σ roll [deg]", "σ pitch [deg]", "σ yaw [deg]"]
        lines = ["| " + " | ".join(heads) + " |", "|" + "---|" * len(heads)]
        gb = self.gate_bounds()
        for gate in self.gates:
            v = gb[gate.name]
            cells = [gate.name, f"{gate.distance_m:.0f}"]
            cells += [_fmt(v[q]) for q in ("range", "dy", "dz")]
            cells += [_fmt(math.degrees(v[q])) for q in ("roll", "pitch", "yaw")]
            lines.append("| " + " | ".join(cells) + " |")
        return "\n".join(lines)

    def write(self, out_dir: str | Path, coverage: bool = True) -> list[Path]:
        """Write ``summary.json``, ``gates.md``, ``bounds.csv`` and the plots (with the
        coverage heat maps unless ``coverage`` is False) to ``out_dir``."""
        from autoland.layout import plots

        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        paths = [out / "summary.json", out / "gates.md", out / "bounds.csv"]
        paths[0].write_text(json.dumps(self.summary(), indent=2) + "\n")
        flags = ", ".join(k for k, v in self.flags().items() if v) or "none"
        paths[1].write_text(
            f"# Layout {self.constellation.name}: CRLB at the gates\n\n"
            f"{self.atmosphere.describe()}, {self.noise.illumination}; worst over "
            f"{len(self.paths)} approach path(s). Flags: {flags}.\n\n{self.table()}\n")
        paths[2].write_text(self.csv())
        paths += plots.write_evaluation_plots(self, out, coverage=coverage)
        return paths

    def csv(self) -> str:
        """Bounds along every path, one row per pose (SI; angles in rad)."""
        cols = ["path", "distance_m", "x_m", "height_m", "z_m", "n_visible", "condition",
                "p3p_margin"] + [f"sigma_{q}_{UNITS[q]}" for q in QUANTITIES]
        lines = [",".join(cols)]
        for pb in self.paths:
            p = pb.path
            for i in range(len(p)):
                vals = [p.name, p.distance_m[i], *p.body_position_m[i, [0, 1, 2]],
                        int(pb.n_visible[i]), pb.condition[i], pb.p3p_margin[i],
                        *pb.sigma[i]]
                lines.append(",".join(str(v) if isinstance(v, (str, int)) else f"{v:.6g}"
                                      for v in vals))
        return "\n".join(lines) + "\n"


def _fmt(v: float) -> str:
    if not math.isfinite(v):
        return "blind" if v > 0 else "–"
    return f"{v:.3g}"


def evaluate(
    constellation: Constellation | str | Path | ArrayLike = "paper-3",
    camera: Camera | str = "swir-640",
    mount: frames.CameraMount | None = None,
    approach: ApproachPath | Sequence[ApproachPath] | None = None,
    atmosphere: AtmosphereOptics | float | None = None,
    noise: PixelNoise | None = None,
    *,
    gates: Sequence[Gate] | None = None,
    critical_margin: float = CRITICAL_MARGIN,
) -> LayoutEvaluation:
    """Cramér–Rao bounds of the landing quantities along an approach, with visibility,
    conditioning and the P3P margin.

    Parameters
    ----------
    constellation : Constellation, preset name, file or array (n, 3)
        The beacons (runway frame) or tags (a moving body's frame) [m].
    camera : Camera or str
        Camera or preset name (``swir-640``).
    mount : frames.CameraMount, optional
        Camera mount; by default the path's own (relative-path files) or the
        ``autoland-uav`` profile's.
    approach : ApproachPath or sequence of them, optional
        The approach or a family (the first is the nominal); by default
        :func:`autoland.layout.path.approach_family` of the ``autoland-uav`` profile from
        2 km. Every path's ``frame`` must match the constellation's.
    atmosphere : AtmosphereOptics or float, optional
        Optics of the air, or a visibility [m]; by default the sensor's (10 km, Kim).
    noise : PixelNoise, optional
        Pixel-noise model; by default the photomatrix by day at the constellation's powers.
    gates : sequence of Gate, optional
        Where to report; by default 100, 30, 15 m height and touchdown on the nominal path.
    critical_margin : float
        Danger-cylinder margin that flags a three-beacon pose [-].

    Returns
    -------
    LayoutEvaluation
    """
    const = _as_constellation(constellation)
    cam = camera_preset(camera) if isinstance(camera, str) else camera
    paths = approach_family() if approach is None else (
        [approach] if isinstance(approach, ApproachPath) else list(approach))
    if not paths:
        raise ValueError("approach: expected at least one path")
    for p in paths:
        if p.frame != const.frame:
            raise ValueError(f"path {p.name!r} is in frame {p.frame!r} but constellation "
                             f"{const.name!r} is in frame {const.frame!r}")
    atm = _as_atmosphere(atmosphere)
    nz = noise or PixelNoise()
    results = []
    for p in paths:
        mnt = mount or p.mount or default_mount()
        results.append(bounds_along(p, const, cam, mnt, atm, nz))
    if gates is None:
        gates = (height_gates(paths[0]) if const.frame == "runway"
                 else distance_gates((), path=paths[0]))
    return LayoutEvaluation(const, cam, mount or paths[0].mount or default_mount(), atm, nz,
                            results, tuple(gates), layout_shape(const.positions_m),
                            critical_margin)
