"""``autoland platform``: the cone-centring landing platform."""

from __future__ import annotations

from pathlib import Path

import click

from autoland.cli_types import Ranged

LENGTH_RANGE = (0.0, 1.0, "m")
FRICTION_RANGE = (0.0, 5.0, "(coefficient)")


@click.group(name="platform")
def cli() -> None:
    """Cone-centring landing platform (capture model, tolerance curve)."""


@cli.command("tolerance")
@click.option("--out", "out_dir", type=click.Path(file_okay=False, path_type=Path),
              required=True, help="Output directory (tolerance.txt, tolerance.png).")
@click.option("--side", type=Ranged(LENGTH_RANGE, low_open=True), default=0.20,
              show_default=True, help="Side of the square of cones and feet [m].")
@click.option("--cone-radius", type=Ranged(LENGTH_RANGE, low_open=True), default=0.10,
              show_default=True, help="Cone base radius [m] (at most half the side).")
@click.option("--cone-depth", type=Ranged(LENGTH_RANGE, low_open=True), default=0.07,
              show_default=True, help="Cone depth [m].")
@click.option("--tip-radius", type=Ranged(LENGTH_RANGE, low_open=True), default=0.010,
              show_default=True, help="Foot-tip radius [m].")
@click.option("--friction", type=Ranged(FRICTION_RANGE), default=0.5, show_default=True,
              help="Static friction coefficient, tip on cone [-].")
def tolerance(out_dir: Path, side: float, cone_radius: float, cone_depth: float,
              tip_radius: float, friction: float) -> None:
    """Maximum rotation error against X-and-Y error, beside seed 001's Table I."""
    from autoland.platform.capture import ConePlatform
    from autoland.platform.report import write_tolerance

    try:
        platform = ConePlatform(square_side_m=side, cone_radius_m=cone_radius,
                                cone_depth_m=cone_depth, foot_tip_radius_m=tip_radius,
                                friction=friction)
    except ValueError as exc:
        raise click.UsageError(str(exc)) from None
    try:
        table, paths = write_tolerance(platform, out_dir)
    except OSError as exc:
        raise click.BadParameter(f"cannot write to {out_dir}: {exc}", param_hint="--out") from None
    click.echo(table)
    for p in paths:
        click.echo(f"wrote {p}")
