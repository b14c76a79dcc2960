"""The ``autoland`` command line.

Each feature module owns its sub-commands in ``autoland/<module>/cli.py`` as a click object
named ``cli``; this file only lists them and imports one when it is used, so start-up stays
fast and a broken optional module cannot take the whole CLI down.

Bad input exits with status 2 and one line (``click.UsageError`` / ``click.BadParameter``);
nothing a user can type should end in a traceback.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys

import click

# command name -> (module path, attribute): the click command object in that module.
_SUBCOMMANDS: dict[str, tuple[str, str]] = {
    "fly": ("autoland.sim.cli", "cli"),
    "run": ("autoland.campaign.cli", "run_cmd"),
    "rerun": ("autoland.campaign.cli", "rerun_cmd"),
    "report": ("autoland.campaign.cli", "report_cmd"),
    "turbulence": ("autoland.turbulence.cli", "cli"),
    "pose": ("autoland.pose.cli", "cli"),
    "layout": ("autoland.layout.cli", "cli"),
    "sensor": ("autoland.sensor.cli", "cli"),
    "platform": ("autoland.platform.cli", "cli"),
    "marker": ("autoland.marker.cli", "cli"),
}


class _LazyGroup(click.Group):
    def list_commands(self, ctx: click.Context) -> list[str]:
        names = []
        for name, (module, _attr) in _SUBCOMMANDS.items():
            try:
                found = importlib.util.find_spec(module) is not None
            except ModuleNotFoundError:
                found = False
            if found:
                names.append(name)
        return sorted(names + list(self.commands))

    def get_command(self, ctx: click.Context, name: str) -> click.Command | None:
        if name in self.commands:
            return self.commands[name]
        if name not in _SUBCOMMANDS:
            return None
        module_name, attr = _SUBCOMMANDS[name]
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:
            if exc.name and module_name.startswith(exc.name):
                return None
            raise
        command = getattr(module, attr)
        command.name = name
        return command


@click.group(cls=_LazyGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="autoland")
def cli() -> None:
    """autoland: fixed-wing autoland and vision-approach simulator."""


@cli.command("check")
@click.argument("files", metavar="FILE...", nargs=-1, required=True)
@click.option("--kind", type=click.Choice(["campaign", "profile", "constellation", "turbulence",
                                           "layout-area", "layout-path"]),
              default=None, help="Kind of every FILE [default: from its folder or its keys].")
def check_cmd(files, kind) -> None:
    """Validate campaign, profile, constellation, turbulence preset and layout files without
    running anything: a line per valid file, exit 2 at the first invalid one."""
    from autoland.check import CheckError, check_file

    for file in files:
        try:
            what = check_file(file, kind)
        except CheckError as exc:
            raise click.UsageError(str(exc)) from None
        click.echo(f"{file}: ok ({what})")


def main(argv: list[str] | None = None) -> None:
    """Console-script entry point: bad input is one line on stderr and exit status 2.

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments without the program name (default: ``sys.argv[1:]``).
    """
    try:
        rv = cli.main(args=argv, prog_name="autoland", standalone_mode=False)
    except click.UsageError as exc:
        name = exc.ctx.command_path if exc.ctx is not None else "autoland"
        click.echo(f"{name}: error: {exc.format_message()}", err=True)
        sys.exit(2)
    except click.ClickException as exc:
        click.echo(f"autoland: error: {exc.format_message()}", err=True)
        sys.exit(exc.exit_code)
    except (click.Abort, KeyboardInterrupt):
        click.echo("interrupted", err=True)
        sys.exit(130)
    sys.exit(rv if isinstance(rv, int) else 0)


if __name__ == "__main__":
    main()
