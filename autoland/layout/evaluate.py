"""A beacon layout's evaluation along an approach family: :class:`LayoutEvaluation` (bounds at
the gates, flags, tables, ``write()`` with its plots) and :func:`evaluate`. The bounds at each
pose are computed by :mod:`autoland.layout.bounds`.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from autoland import frames
from autoland.constellation import Constellation
from autoland.layout import plots
from autoland.layout.bounds import (
    MAX_CONDITION,
    MIN_SEPARATION_PX,
    QUANTITIES,
    UNITS,
    Gate,
    PathBounds,
    _as_atmosphere,
    _as_constellation,
    bounds_along,
    distance_gates,
    height_gates,
)
from autoland.layout.geometry import CRITICAL_MARGIN, LayoutShape, layout_shape
from autoland.layout.noise import PixelNoise
from autoland.layout.path import ApproachPath, approach_family
from autoland.sensor.approach import default_mount
from autoland.sensor.atmosphere import AtmosphereOptics
from autoland.sensor.camera import Camera, camera_preset

FloatArray = NDArray[np.float64]


@dataclass(eq=False)
class LayoutEvaluation:
    """Bounds of one layout along an approach family, with its flags.

    Parameters
    ----------
    extras : dict
        Free-form figures carried into the summary (for example the optimiser's).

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
        all six as a dict without ``quantity``.

        Parameters
        ----------
        quantity : str, optional
            One of :data:`QUANTITIES`.
        """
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
        coverage heat maps unless ``coverage`` is False) to ``out_dir``.

        Parameters
        ----------
        out_dir : str or pathlib.Path
            Output folder (created).
        coverage : bool
            Also the coverage heat maps (runway layouts).
        """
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
