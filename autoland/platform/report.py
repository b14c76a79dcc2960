"""Outputs of ``autoland platform tolerance``: a text table beside seed 001's Table I, and the
tolerance curve plotted."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from autoland.platform.capture import SEED_TABLE_I, ConePlatform, tolerance_curve


def tolerance_table(platform: ConePlatform) -> str:
    """Table I's rows: seed, model and difference [deg], with the platform's figures.

    Parameters
    ----------
    platform : ConePlatform
        The platform and feet.
    """
    errors = np.array([e for e, _ in SEED_TABLE_I])
    seed = np.array([deg for _, deg in SEED_TABLE_I])
    model = np.rad2deg(tolerance_curve(platform, errors))
    lines = [
        "Cone-centring platform: maximum rotation error for an X-and-Y error (seed 001, Table I)",
        f"square {platform.square_side_m * 100:.1f} cm, cone radius "
        f"{platform.cone_radius_m * 100:.1f} cm, depth {platform.cone_depth_m * 100:.1f} cm "
        f"(slope {np.rad2deg(platform.slope_rad):.1f} deg), tip radius "
        f"{platform.foot_tip_radius_m * 1000:.1f} mm, friction {platform.friction:g} "
        f"(angle {np.rad2deg(platform.friction_angle_rad):.1f} deg), capture radius "
        f"{platform.capture_radius_m * 100:.2f} cm",
        f"{'X and Y error [cm]':>18}  {'seed [deg]':>10}  {'model [deg]':>11}  {'diff [deg]':>10}",
    ]
    for e, s, m in zip(errors, seed, model, strict=True):
        lines.append(f"{e * 100:18.0f}  {s:10.1f}  {m:11.2f}  {m - s:+10.2f}")
    lines.append(f"largest |diff|: {np.max(np.abs(model - seed)):.2f} deg")
    return "\n".join(lines)


def write_tolerance(platform: ConePlatform, out_dir: Path) -> tuple[str, list[Path]]:
    """Write ``tolerance.txt`` and ``tolerance.png`` into ``out_dir``.

    Parameters
    ----------
    platform : ConePlatform
        The platform and feet.
    out_dir : Path
        Output directory (created).

    Returns
    -------
    table : str
        The text table.
    paths : list of Path
        The files written.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    table = tolerance_table(platform)
    out_dir.mkdir(parents=True, exist_ok=True)
    txt = out_dir / "tolerance.txt"
    txt.write_text(table + "\n")
    limit = platform.capture_radius_m / np.sqrt(2)
    errors = np.linspace(0.0, limit, 80)
    curve = np.rad2deg(tolerance_curve(platform, errors))
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(errors * 100, curve, label="capture model")
    ax.plot([e * 100 for e, _ in SEED_TABLE_I], [d for _, d in SEED_TABLE_I], "o",
            label="seed 001, Table I")
    ax.set_xlabel("X and Y error [cm]")
    ax.set_ylabel("maximum rotation error [deg]")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    png = out_dir / "tolerance.png"
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return table, [txt, png]
