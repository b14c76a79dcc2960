"""``autoland pose``: pose-solver studies."""

from __future__ import annotations

from pathlib import Path

import click

from autoland.cli_types import SEED, Ranged

NOISE_RANGE = (0.0, 100.0, "px (one sigma per axis)")
MAX_RANGE = (50.0, 20000.0, "m")


@click.group(name="pose")
def cli() -> None:
    """Pose solver studies (zero approximation + Newton–Raphson)."""


@cli.command("study")
@click.option("--layout", default="paper-3", show_default=True,
              help="Beacon layout: preset name (beacons/NAME.toml) or a TOML file path.")
@click.option("--noise-px", type=Ranged(NOISE_RANGE, low_open=True), default=0.3,
              show_default=True, help="Pixel noise, one sigma per axis [px].")
@click.option("--out", "out_dir", type=click.Path(file_okay=False, path_type=Path),
              required=True, help="Output directory (table, CSV, plots).")
@click.option("--per-range", type=click.IntRange(min=1, max=100000), default=100, show_default=True,
              help="Frames per range.")
@click.option("--trials", type=click.IntRange(min=1, max=100000), default=20, show_default=True,
              help="Noise draws per frame.")
@click.option("--max-range", type=Ranged(MAX_RANGE), default=4000.0,
              show_default=True, help="Acquisition range [m]: the sweep runs 50 m to this.")
@click.option("--seed", type=SEED, default=0, show_default=True, help="Random seed.")
@click.option("--aircraft", default="autoland-uav", show_default=True,
              help="Airframe profile whose camera mount the frames are taken with.")
def study(layout: str, noise_px: float, out_dir: Path, per_range: int, trials: int,
          max_range: float, seed: int, aircraft: str) -> None:
    """Sweep the approach envelope; write the zero-approximation / convergence / CRLB table."""
    from autoland.cli_types import usable_constellation
    from autoland.flight.profile import ProfileError, load_profile
    from autoland.pose import envelope
    from autoland.pose import study as study_mod

    const = usable_constellation(layout, "--layout")
    try:
        mount = load_profile(aircraft).mount
    except (FileNotFoundError, ProfileError) as exc:
        raise click.BadParameter(str(exc), param_hint="--aircraft") from None
    ranges = tuple(r for r in envelope.DEFAULT_RANGES_M if r < max_range) + (max_range,)
    env = envelope.Envelope(ranges_m=ranges)
    result = study_mod.run_study(const.positions_m, noise_px=noise_px, per_range=per_range,
                                 trials=trials, seed=seed, envelope=env,
                                 layout_name=const.name, mount=mount)
    if not result.rows:
        raise click.UsageError("no frame of the envelope had every beacon in the image")
    try:
        paths = study_mod.write_outputs(result, out_dir)
    except OSError as exc:
        raise click.BadParameter(f"cannot write to {out_dir}: {exc}",
                                 param_hint="--out") from None
    click.echo(result.table())
    for p in paths:
        click.echo(f"wrote {p}")
