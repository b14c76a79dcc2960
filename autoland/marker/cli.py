"""``autoland marker``: the ring + triangle landing target (check, render, detect, study)."""

from __future__ import annotations

from pathlib import Path

import click

from autoland.cli_types import SEED, Ranged

HEIGHT_RANGE = (0.05, 20.0, "m")
TILT_RANGE = (0.0, 60.0, "deg")
ANGLE_RANGE = (-360.0, 360.0, "deg")
FRACTION_RANGE = (0.0, 1.0, "(fraction)")


def _target(value: str, option: str):
    from autoland.marker.target import TargetError, load_target

    try:
        return load_target(value)
    except TargetError as exc:
        raise click.BadParameter(str(exc), param_hint=option) from None


@click.group(name="marker")
def cli() -> None:
    """Ring + triangle landing target (seed 001): check, render, detect, study."""


@cli.command("check")
@click.argument("target", metavar="TARGET")
def check(target: str) -> None:
    """Validate a target file (or preset name): one line when valid, exit 2 when not."""
    t = _target(target, "TARGET")
    sizes = ", ".join(f"{p.ring_outer_radius_m * 200:.1f} cm" for p in t.pairs)
    click.echo(f"{target}: ok ({len(t.pairs)} pairs, ring diameters {sizes}, contrast "
               f"{t.contrast:.2f})")


@cli.command("render")
@click.option("--target", "target_name", default="seed-001", show_default=True,
              help="Target preset name or TOML file.")
@click.option("--height", type=Ranged(HEIGHT_RANGE), default=1.0, show_default=True,
              help="Camera height above the target [m].")
@click.option("--tilt", type=Ranged(TILT_RANGE), default=0.0, show_default=True,
              help="Optical axis from the nadir [deg].")
@click.option("--yaw", type=Ranged(ANGLE_RANGE), default=0.0, show_default=True,
              help="Camera yaw about the vertical [deg].")
@click.option("--shadow", type=Ranged(FRACTION_RANGE), default=0.0, show_default=True,
              help="Shadow depth over half the target (0: none, 0.5: half the light) [-].")
@click.option("--gradient", type=Ranged(FRACTION_RANGE), default=0.0, show_default=True,
              help="Illumination fall across the image [-].")
@click.option("--seed", type=SEED, default=0, show_default=True, help="Random seed.")
@click.option("--out", "out_path", type=click.Path(dir_okay=False, path_type=Path),
              required=True, help="Output PNG (the frame, with the detection drawn beside).")
def render_cmd(target_name: str, height: float, tilt: float, yaw: float, shadow: float,
               gradient: float, seed: int, out_path: Path) -> None:
    """Render one frame of the target, run the detector on it, write both side by side."""
    import cv2
    import numpy as np

    from autoland.marker.detect import detect
    from autoland.marker.render import BLUEFOX_MLC200W, Conditions, look_down_pose, render

    target = _target(target_name, "--target")
    rng = np.random.default_rng(seed)
    r, t = look_down_pose(height, tilt, 30.0, yaw)
    frame = render(target, r, t, Conditions(shadow_depth=1.0 - shadow, gradient=gradient,
                                            shadow_angle_deg=60.0), rng)
    det = detect(frame, target, BLUEFOX_MLC200W)
    shown = cv2.cvtColor(frame, cv2.COLOR_GRAY2BGR)
    for p in det.pairs:
        for ell in (p.outer_ellipse, p.inner_ellipse):
            cv2.ellipse(shown, ell, (0, 0, 255), 1)
        cv2.polylines(shown, [p.triangle_px.astype(np.int32)], True, (0, 200, 0), 1)
        cv2.circle(shown, tuple(int(c) for c in p.triangle_px[0]), 4, (255, 0, 0), -1)
    try:
        out_path.parent.mkdir(parents=True, exist_ok=True)
        if not cv2.imwrite(str(out_path), np.hstack([cv2.cvtColor(frame, cv2.COLOR_GRAY2BGR),
                                                     shown])):
            raise OSError("the image could not be encoded (use a .png name)")
    except OSError as exc:
        raise click.BadParameter(f"cannot write {out_path}: {exc}", param_hint="--out") from None
    found = ", ".join(f"pair {p.index} ({p.size_px:.0f} px)" for p in det.pairs) or "nothing"
    click.echo(f"detected: {found}")
    click.echo(f"wrote {out_path}")


@cli.command("study")
@click.option("--target", "target_name", default="seed-001", show_default=True,
              help="Target preset name or TOML file.")
@click.option("--frames", type=click.IntRange(min=1, max=100000), default=20,
              show_default=True, help="Frames per height (each error-source run).")
@click.option("--seed", type=SEED, default=0, show_default=True, help="Random seed.")
@click.option("--out", "out_dir", type=click.Path(file_okay=False, path_type=Path),
              required=True, help="Output directory (study.txt).")
def study_cmd(target_name: str, frames: int, seed: int, out_dir: Path) -> None:
    """Seed 001's Tables II and III side by side: the seed's pipeline and the refined one
    under stated error models, and which source dominates."""
    from autoland.marker import study

    target = _target(target_name, "--target")
    full = study.accuracy_study(target, frames, seed)
    single = {s: study.accuracy_study(target, frames, seed + 1 + i, sources=(s,))
              for i, s in enumerate(study.SOURCES)}
    text = study.study_table(full, single)
    try:
        paths = study.write_study(text, out_dir)
    except OSError as exc:
        raise click.BadParameter(f"cannot write to {out_dir}: {exc}", param_hint="--out") from None
    click.echo(text)
    for p in paths:
        click.echo(f"wrote {p}")


@cli.command("peer")
@click.option("--target", "target_name", default="seed-001", show_default=True,
              help="Target preset name or TOML file.")
@click.option("--frames", type=click.IntRange(min=1, max=100000), default=20,
              show_default=True, help="Frames per height.")
@click.option("--seed", type=SEED, default=0, show_default=True, help="Random seed.")
@click.option("--out", "out_dir", type=click.Path(file_okay=False, path_type=Path),
              required=True, help="Output directory (peer.txt).")
def peer_cmd(target_name: str, frames: int, seed: int, out_dir: Path) -> None:
    """The ring target against an ArUco marker of the same printed size on the same frames:
    detection by height, pose errors, time per frame."""
    from autoland.marker import study

    target = _target(target_name, "--target")
    res = study.peer_study(target, frames, seed)
    text = study.peer_table(res, target)
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        (out_dir / "peer.txt").write_text(text + "\n")
    except OSError as exc:
        raise click.BadParameter(f"cannot write to {out_dir}: {exc}", param_hint="--out") from None
    click.echo(text)
    click.echo(f"wrote {out_dir / 'peer.txt'}")
