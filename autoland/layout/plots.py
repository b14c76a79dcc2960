"""Plots of layout evaluations (matplotlib, Agg): bounds along the approach with the gates
marked, coverage heat maps with the glide path drawn, plan and side views, comparisons side by
side. Degrees only here, at the edge."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from autoland.layout.bounds import QUANTITIES
from autoland.layout.coverage import coverage_map

if TYPE_CHECKING:  # annotations only: evaluate imports this module for LayoutEvaluation.write
    from autoland.layout.evaluate import LayoutEvaluation

_COLOURS = ("C0", "C3", "C2", "C1", "C4", "C5")


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _positive(x: np.ndarray) -> np.ndarray:
    return np.where(np.isfinite(x) & (x > 0), x, np.nan)


def plot_bounds(evaluations: Sequence[LayoutEvaluation], axes=None, styles=("-", "--", ":")):
    """σ of range, ΔY, ΔZ [m] and of roll, pitch, yaw [deg] against distance to go, the
    family's worst as lines (and the nominal path thin) for each evaluation; gates marked.
    Returns the figure.

    Parameters
    ----------
    evaluations : sequence of LayoutEvaluation
        The layouts' evaluations (the first is the reference).
    axes : array of matplotlib Axes, optional
        Six axes to draw on (a new figure's otherwise).
    styles : sequence of str
        Line styles of the successive evaluations.
    """
    plt = _plt()
    if axes is None:
        fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    else:
        fig = axes[0].figure
    for k, ev in enumerate(evaluations):
        env = ev.envelope()
        d = np.maximum(ev.nominal.distance_m, 0.5)
        ls = styles[k % len(styles)]
        for i, q in enumerate(QUANTITIES):
            ax = axes[0] if i < 3 else axes[1]
            scale = 1.0 if i < 3 else 180.0 / math.pi
            label = f"{ev.constellation.name}: {q}" if len(evaluations) > 1 else q
            ax.loglog(d, _positive(env[:, i] * scale), ls, color=_COLOURS[i], label=label)
        blind = ev.nominal.n_visible < 3
        if blind.any():
            axes[0].plot(d[blind], np.full(blind.sum(), axes[0].get_ylim()[1]), "kx", ms=4,
                         label=f"{ev.constellation.name}: blind")
    for ax in axes:
        for gate in evaluations[0].gates:
            ax.axvline(max(gate.distance_m, 0.5), color="0.5", lw=0.8, ls=":")
            ax.text(max(gate.distance_m, 0.5), 0.98, gate.name, rotation=90, va="top",
                    ha="right", fontsize=7, transform=ax.get_xaxis_transform())
        ax.invert_xaxis()
        ax.grid(True, which="both", alpha=0.3)
        ax.set_xlabel("distance to go [m]")
        ax.legend(fontsize=7, ncol=2, loc="lower left")
    axes[0].set_ylabel("CRLB one sigma [m]")
    axes[1].set_ylabel("CRLB one sigma [deg]")
    ev0 = evaluations[0]
    fig.suptitle(f"Pose bounds along the approach (worst of {len(ev0.paths)} paths), "
                 f"{ev0.atmosphere.describe()}, {ev0.noise.illumination}", fontsize=9)
    fig.tight_layout()
    return fig


def plot_visibility(ev: LayoutEvaluation, ax=None):
    """Image-centre noise of each beacon along the nominal path [px] (gaps: not visible).

    Parameters
    ----------
    ev : LayoutEvaluation
        The evaluation.
    ax : matplotlib Axes, optional
        Axes to draw on (a new figure's otherwise).
    """
    plt = _plt()
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 4))
    d = np.maximum(ev.nominal.distance_m, 0.5)
    noise = ev.nominal.visibility.noise_px
    for j, bid in enumerate(ev.constellation.ids):
        ax.loglog(d, _positive(noise[:, j]), label=bid)
    ax.invert_xaxis()
    ax.set_xlabel("distance to go [m]")
    ax.set_ylabel("centroid CRLB [px]")
    ax.set_title(f"{ev.constellation.name}: image-centre noise (nominal path)", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    return ax


def plot_layout(ev: LayoutEvaluation, axes=None, runway_length_m: float = 600.0,
                runway_width_m: float = 30.0):
    """Plan (X, Z) and side (X, Y) views of the beacons, with the runway for runway layouts.

    Parameters
    ----------
    ev : LayoutEvaluation
        The evaluation.
    axes : pair of matplotlib Axes, optional
        Plan and side axes (a new figure's otherwise).
    runway_length_m : float
        Runway length drawn [m].
    runway_width_m : float
        Runway width drawn [m].
    """
    plt = _plt()
    if axes is None:
        _, axes = plt.subplots(2, 1, figsize=(7, 5), height_ratios=(2, 1))
    b = ev.constellation.positions_m
    if ev.constellation.frame == "runway":
        axes[0].add_patch(plt.Rectangle((0, -runway_width_m / 2), runway_length_m,
                                        runway_width_m, color="0.85", label="runway"))
    axes[0].plot(b[:, 0], b[:, 2], "r*", ms=10)
    axes[1].vlines(b[:, 0], 0, b[:, 1], color="0.4")
    axes[1].plot(b[:, 0], b[:, 1], "r*", ms=10)
    for j, bid in enumerate(ev.constellation.ids):
        axes[0].annotate(bid, (b[j, 0], b[j, 2]), textcoords="offset points", xytext=(4, 4),
                         fontsize=8)
        axes[1].annotate(f"{bid} {b[j, 1]:.1f} m", (b[j, 0], b[j, 1]),
                         textcoords="offset points", xytext=(4, 2), fontsize=7)
    axes[0].set_ylabel("Z [m]")
    axes[0].set_title(f"{ev.constellation.name}: plan and side view", fontsize=9)
    axes[1].set_xlabel("X [m]")
    axes[1].set_ylabel("Y [m]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    return axes


def write_evaluation_plots(ev: LayoutEvaluation, out: Path, coverage: bool = True
                           ) -> list[Path]:
    """``bounds.png``, ``visibility.png``, ``layout.png`` and, for runway layouts,
    ``coverage_vertical.png`` / ``coverage_lateral.png``.

    Parameters
    ----------
    ev : LayoutEvaluation
        The evaluation.
    out : pathlib.Path
        Output folder.
    coverage : bool
        Also the coverage heat maps.
    """
    plt = _plt()
    paths = []
    fig = plot_bounds([ev])
    paths.append(out / "bounds.png")
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.2))
    plot_visibility(ev, axes[0])
    axes[1].remove()
    ax_plan = fig.add_subplot(2, 2, 2)
    ax_side = fig.add_subplot(2, 2, 4, sharex=ax_plan)
    plot_layout(ev, (ax_plan, ax_side))
    fig.tight_layout()
    paths.append(out / "layout.png")
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)
    if coverage:
        for plane, cmap in coverage_maps([ev]).items():
            fig, ax = plt.subplots(figsize=(7, 4))
            _, im = cmap[0].plot(ax)
            fig.colorbar(im, ax=ax)
            fig.tight_layout()
            paths.append(out / f"coverage_{plane}.png")
            fig.savefig(paths[-1], dpi=110)
            plt.close(fig)
    return paths


def coverage_maps(evaluations: Sequence[LayoutEvaluation]) -> dict:
    """Vertical (σ ΔY) and lateral (σ ΔZ) coverage maps of each evaluation on its nominal
    path: {plane: [CoverageMap, ...]}.

    Parameters
    ----------
    evaluations : sequence of LayoutEvaluation
        The layouts' evaluations (the first is the reference).
    """
    out: dict[str, list] = {"vertical": [], "lateral": []}
    for ev in evaluations:
        for plane in out:
            out[plane].append(coverage_map(
                ev.constellation, plane, camera=ev.camera, mount=ev.mount,
                nominal=ev.nominal.path, atmosphere=ev.atmosphere, noise=ev.noise))
    return out


def write_compare_plots(evaluations: Sequence[LayoutEvaluation], out: Path) -> list[Path]:
    """``compare_bounds.png`` (all layouts on the same axes), ``compare_coverage.png``
    (coverage maps side by side on one colour scale) and ``compare_layouts.png``.

    Parameters
    ----------
    evaluations : sequence of LayoutEvaluation
        The layouts' evaluations (the first is the reference).
    out : pathlib.Path
        Output folder.
    """
    plt = _plt()
    paths = []
    fig = plot_bounds(evaluations)
    paths.append(out / "compare_bounds.png")
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)
    maps = coverage_maps(evaluations)
    n = len(evaluations)
    fig, axes = plt.subplots(2, n, figsize=(6 * n, 7.5), squeeze=False, layout="constrained")
    for r, plane in enumerate(("vertical", "lateral")):
        vals = np.concatenate([m.sigma[np.isfinite(m.sigma)] for m in maps[plane]])
        vals = vals[vals > 0]
        lo, hi = (float(vals.min()), float(vals.max())) if len(vals) else (1e-3, 1.0)
        for c, cmap in enumerate(maps[plane]):
            _, im = cmap.plot(axes[r, c], vmin=lo, vmax=hi)
        fig.colorbar(im, ax=list(axes[r]))
    paths.append(out / "compare_coverage.png")
    fig.savefig(paths[-1], dpi=100)
    plt.close(fig)
    fig, axes = plt.subplots(2, n, figsize=(6 * n, 5), squeeze=False, height_ratios=(2, 1))
    for c, ev in enumerate(evaluations):
        plot_layout(ev, (axes[0, c], axes[1, c]))
    fig.tight_layout()
    paths.append(out / "compare_layouts.png")
    fig.savefig(paths[-1], dpi=100)
    plt.close(fig)
    return paths
