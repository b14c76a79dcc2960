"""``autoland run``, ``autoland rerun`` and ``autoland report``."""

from __future__ import annotations

import math
import os
import re
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, TextIO

import click

from autoland.campaign.config import CampaignError, load_campaign
from autoland.campaign.store import ResultStore, StoreError

if TYPE_CHECKING:
    from autoland.campaign.runner import CampaignProgress


def _load(campaign_file: str, runs: int | None):
    try:
        campaign = load_campaign(campaign_file)
        if runs is not None:
            campaign = campaign.with_runs(runs)
    except FileNotFoundError as exc:
        raise click.BadParameter(str(exc), param_hint="CAMPAIGN") from None
    except CampaignError as exc:
        raise click.UsageError(str(exc)) from None
    return campaign


class ProgressPrinter:
    """Campaign progress on stderr: a live line on a terminal; in a log, a line every 10 % of
    the runs or every ``log_every_s``, whichever comes first.

    Parameters
    ----------
    log_every_s : float
        Longest gap between two lines in a log [s] (a long study is never silent longer).
    stream : text stream, optional
        Where to write (``sys.stderr`` at each call by default).
    clock : callable
        Monotonic clock [s].
    """

    def __init__(self, log_every_s: float = 60.0, stream: TextIO | None = None,
                 clock: Callable[[], float] = time.perf_counter) -> None:
        self.log_every_s = log_every_s
        self.stream = stream
        self.clock = clock
        self._last_line_s = -math.inf

    def __call__(self, state: CampaignProgress) -> None:
        """Show ``state``.

        Parameters
        ----------
        state : CampaignProgress
            The campaign's counts so far.
        """
        out = self.stream or sys.stderr
        if out.isatty():
            print("\r" + state.line(), end="", file=out, flush=True)
            return
        now = self.clock()
        if (state.done == state.total or state.done % max(state.total // 10, 1) == 0
                or now - self._last_line_s >= self.log_every_s):
            self._last_line_s = now
            print(state.line(), file=out, flush=True)


@click.command("run")
@click.argument("campaign_file", metavar="CAMPAIGN")
@click.option(
    "--runs",
    type=click.IntRange(min=1),
    default=None,
    help="Runs per sweep cell (overrides the file's `runs`).",
)
@click.option(
    "--workers",
    type=click.IntRange(min=1),
    default=None,
    help="Local worker processes [default: all cores].",
)
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False),
    default=None,
    help="Results directory [default: reports/<campaign name>/].",
)
@click.option(
    "--scheduler", default=None, help="Dask scheduler address, or 'local' for a LocalCluster."
)
@click.option("--no-report", is_flag=True, help="Skip writing the report.")
@click.option("--series-hz", type=click.FloatRange(min=0.1, max=60.0), default=None,
              help="Also keep each run's time series, decimated to this rate, in DIR/series/.")
@click.option(
    "--batch-size",
    type=click.IntRange(min=1),
    default=50,
    hidden=True,
    help="Rows per Parquet part file.",
)
@click.option("--format", "formats", default="html,pdf", show_default=True, help="Report formats.")
def run_cmd(
    campaign_file, runs, workers, out_dir, scheduler, no_report, series_hz, batch_size, formats
):
    """Run CAMPAIGN (a TOML file or a shipped name) and write its report; re-running the same
    command on the same --out resumes where it stopped."""
    from autoland.campaign.runner import run_campaign

    campaign = _load(campaign_file, runs)
    formats = _formats(formats)  # checked before anything runs
    if scheduler is not None:
        check_scheduler(scheduler)
    out = Path(out_dir) if out_dir else Path("reports") / campaign.name
    workers = workers or os.cpu_count() or 1
    where = f"Dask scheduler {scheduler}" if scheduler else f"{workers} local worker(s)"
    click.echo(
        f"{campaign.name}: {campaign.total_runs} runs ({campaign.n_cells} cell(s) × "
        f"{campaign.runs_per_cell}) on {where} → {out}"
    )
    try:
        store = run_campaign(
            campaign,
            out,
            workers=workers,
            scheduler=scheduler,
            batch_size=batch_size,
            progress=ProgressPrinter(),
            series_hz=series_hz,
        )
    except StoreError as exc:
        raise click.UsageError(str(exc)) from None
    if sys.stderr.isatty():
        click.echo("", err=True)
    if store.migrated:
        click.echo(f"  {len(store.migrated)} part(s) written before the fixed run schema "
                   "rewritten with every column (what they did not store is null)")
    table = store.read(columns=["run", "success", "status", "within_performance",
                                "limit_exceeded"])
    n = table.num_rows

    def count(name: str) -> int:
        return sum(bool(v) for v in table.column(name).to_pylist()) if (
            name in table.column_names) else 0

    ok, within, limits = count("success"), count("within_performance"), count("limit_exceeded")
    click.echo(
        f"  {n} runs stored, {ok} landed ({100.0 * ok / max(n, 1):.1f} %), "
        f"{within} within the performance criteria ({100.0 * within / max(n, 1):.1f} %), "
        f"{limits} with a limit exceeded, "
        f"{table.column('status').to_pylist().count('failed') if n else 0} failed to simulate"
    )
    if not no_report:
        from autoland.report import write_report

        paths = write_report([out], out, formats=formats)
        for p in paths:
            click.echo(f"  report: {p}")


_ADDRESS = re.compile(r"((tcp|tls|ws|wss|ucx)://)?[A-Za-z0-9_.\-\[\]:]+:\d{1,5}")


def check_scheduler(address: str, timeout_s: float = 10.0) -> None:
    """Check ``--scheduler`` before anything is written: ``local``, or the address of a Dask
    scheduler that answers within ``timeout_s`` [s].

    Parameters
    ----------
    address : str
        ``local``, or a scheduler address such as ``tcp://HOST:8786``.
    timeout_s : float
        How long the scheduler has to answer [s].

    Raises
    ------
    click.BadParameter
        For an empty or malformed address, a missing dask, or a scheduler that does not answer.
    """
    if address != "local" and not _ADDRESS.fullmatch(address):
        raise click.BadParameter(
            f"{address!r}: expected local or a scheduler address such as tcp://HOST:8786",
            param_hint="--scheduler",
        )
    try:
        from dask.distributed import Client
    except ImportError:
        raise click.BadParameter(
            "needs dask[distributed]: pip install 'dask[distributed]'", param_hint="--scheduler"
        ) from None
    if address == "local":
        return
    try:
        Client(address, timeout=f"{timeout_s}s").close()
    except Exception as exc:  # dask raises OSError, TimeoutError or its own types
        raise click.BadParameter(
            f"{address}: no Dask scheduler answered within {timeout_s:g} s "
            f"({type(exc).__name__})", param_hint="--scheduler",
        ) from None


def check_writable(folder: Path, hint: str) -> None:
    """Create ``folder`` and write a probe file in it, before any work that writes there.

    Parameters
    ----------
    folder : Path
        The folder.
    hint : str
        The option that named it (``--out``), for the error.

    Raises
    ------
    click.BadParameter
        When it cannot be created or written.
    """
    probe = folder / f".autoland-probe-{os.getpid()}"
    try:
        folder.mkdir(parents=True, exist_ok=True)
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        raise click.BadParameter(
            f"{folder}: cannot write: {exc.strerror or exc}", param_hint=hint
        ) from None


def _formats(text: str) -> tuple[str, ...]:
    formats = tuple(f.strip() for f in text.split(",") if f.strip())
    bad = [f for f in formats if f not in ("html", "pdf")]
    if bad or not formats:
        raise click.BadParameter(f"{text!r}: expected html, pdf or html,pdf", param_hint="--format")
    return formats


@click.command("rerun")
@click.argument("results_dir", type=click.Path(file_okay=False))
@click.argument("run_index", metavar="RUN", type=click.IntRange(min=0))
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False),
    default=None,
    help="Where to write the run [default: DIR/rerun-RUN].",
)
def rerun_cmd(results_dir, run_index, out_dir):
    """Re-fly run RUN of the campaign in DIR from its archived inputs and seed, with the full
    time series and the `autoland fly` plots."""
    from autoland.campaign.config import campaign_from_raw
    from autoland.sim.loop import run

    store = ResultStore(results_dir)
    try:
        meta = store.campaign_meta()
        store.check()
    except StoreError as exc:
        raise click.BadParameter(str(exc), param_hint="DIR") from None
    # Rebuild the campaign from the archived definition, not from a file that may have changed.
    try:
        campaign = campaign_from_raw(meta["campaign"], Path(meta.get("source", results_dir)))
        campaign = campaign.with_runs(int(meta.get("runs_per_cell", campaign.runs_per_cell)))
    except CampaignError as exc:
        raise click.UsageError(f"archived campaign in {results_dir}: {exc}") from None
    if run_index >= campaign.total_runs:
        raise click.BadParameter(
            f"{run_index}: the campaign has runs 0..{campaign.total_runs - 1}", param_hint="RUN"
        )
    out = Path(out_dir) if out_dir else Path(results_dir) / f"rerun-{run_index}"
    check_writable(out, "--out")
    result = run(campaign.scenario(run_index))
    result.write(out)
    status = "LANDED" if result.success else f"FAILED: {result.reason}"
    click.echo(f"run {run_index}: {status} → {out}")


@click.command("report")
@click.argument(
    "results_dirs",
    metavar="DIR [DIR2 ...]",
    nargs=-1,
    required=True,
    type=click.Path(file_okay=False),
)
@click.option("--format", "formats", default="html,pdf", show_default=True)
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False),
    default=None,
    help="Where to write the report [default: the first DIR].",
)
def report_cmd(results_dirs, formats, out_dir):
    """Write report.html and report.pdf for one campaign, or several side by side."""
    from autoland.report import write_report

    for d in results_dirs:
        try:
            store = ResultStore(d)
            store.campaign_meta()
            store.check()
        except StoreError as exc:
            raise click.BadParameter(str(exc), param_hint="DIR") from None
    check_writable(Path(out_dir or results_dirs[0]), "--out")
    paths = write_report(
        [Path(d) for d in results_dirs], Path(out_dir or results_dirs[0]), formats=_formats(formats)
    )
    for p in paths:
        click.echo(f"report: {p}")
