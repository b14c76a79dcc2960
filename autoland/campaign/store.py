"""Campaign results on disk: a Parquet dataset of part files, written only by the driver.

``DIR/runs.parquet/part-NNNNNN.parquet``: one row per run, keyed by ``run``, every part with
the same schema (:func:`row_schema`: the run-summary fields of
:mod:`autoland.sim.summary_schema`, the campaign columns and one ``input_<key>`` column per
scenario key the campaign sets). A part is written to a temporary name and renamed, so a kill
at any moment leaves whole parts only; resuming is ``plan − done`` where done is the set of
``run`` values present. ``DIR/campaign.json`` records the campaign, its digest and the code
version; a directory holding another campaign is refused rather than mixed.

A store written before the fixed schema (each part's schema inferred from its own rows, so
parts lack columns or type them otherwise) is migrated when a campaign resumes over it
(:meth:`ResultStore.migrate`): each such part is rewritten, atomically, with every column of
the schema, a column it lacks as nulls (not the defaults a run that did not measure a field
gets, since nobody knows what those runs measured) and its values cast to their column's kind;
columns the schema does not know are kept after the schema's. :meth:`ResultStore.read`
conforms such parts the same way in memory, so a report reads an unmigrated store too.

One writer at a time: the writer holds an exclusive ``flock`` on ``DIR/.lock`` (the kernel
drops it when the process dies, so a killed run leaves no stale lock). Before anything is
flown or reported, :meth:`ResultStore.check` reads ``campaign.json`` and every part, so a
corrupt or stray file is one error naming it rather than a traceback after the work is done.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import math
import os
import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from autoland import __version__
from autoland.sim.summary_schema import (
    CAMPAIGN_FIELDS,
    SUMMARY_FIELDS,
    arrow_type,
    coerce,
)

# ΔY/ΔZ profiles are resampled on this grid of X (distance from the threshold) [m], so that
# envelopes over runs (the paper's Figure 4) need no per-run time series.
PROFILE_X_M = np.arange(-3000.0, 0.0 + 1e-9, 25.0)

_PART_NAME = re.compile(r"part-\d{6}\.parquet")
_TMP_SUFFIX = ".tmp"

# Lock files this process holds: a forked worker closes its copies (see release_inherited).
_HELD_LOCKS: list[int] = []


class StoreError(RuntimeError):
    """The results directory cannot be used for this campaign (the message names the file)."""


def _oserror(path: Path, exc: OSError) -> StoreError:
    return StoreError(f"{path}: cannot write: {exc.strerror or exc}")


class ResultStore:
    """Append-only store of run rows under ``root``.

    Parameters
    ----------
    root : str or Path
        The results folder.

    Attributes
    ----------
    parts : Path
        ``root/runs.parquet``, the folder of part files.
    columns : dict of str to str or None
        Column -> kind of the rows this store writes (set by :meth:`open_for`).
    migrated : list of Path
        Parts :meth:`migrate` rewrote to the fixed schema.
    """

    def __init__(self, root: str | Path):
        self.root = Path(root)
        self.parts = self.root / "runs.parquet"
        self.columns: dict[str, str] | None = None
        self.migrated: list[Path] = []

    # -- one writer -------------------------------------------------------------------------
    @contextlib.contextmanager
    def lock(self) -> Iterator[None]:
        """Hold the directory for writing: an exclusive ``flock`` on ``DIR/.lock``.

        Raises
        ------
        StoreError
            When another process holds it, or the directory cannot be created or written.
        """
        try:
            self.root.mkdir(parents=True, exist_ok=True)
            fd = os.open(self.root / ".lock", os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as exc:
            raise _oserror(self.root, exc) from None
        try:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "?"
                raise StoreError(
                    f"{self.root} is in use by another autoland run (pid {holder}); wait for it "
                    "to finish or use another --out"
                ) from None
            try:
                os.ftruncate(fd, 0)
                os.pwrite(fd, str(os.getpid()).encode(), 0)
            except OSError as exc:
                raise _oserror(self.root / ".lock", exc) from None
            _HELD_LOCKS.append(fd)
            try:
                yield
            finally:
                if fd in _HELD_LOCKS:
                    _HELD_LOCKS.remove(fd)
        finally:
            os.close(fd)  # closing the last descriptor releases the lock

    # -- integrity --------------------------------------------------------------------------
    def check(self) -> set[int]:
        """Read ``campaign.json`` and every part; the stored run indices.

        Leftover ``*.tmp`` files (a part being written when a writer was killed) are ignored.

        Raises
        ------
        StoreError
            Naming the first file that is not JSON, not a readable part, a part of another
            campaign, a stray file, or a run stored twice.
        """
        import pyarrow.parquet as pq

        digest = None
        if (self.root / "campaign.json").exists():
            digest = self.campaign_meta().get("digest")
        done: set[int] = set()
        if not self.parts.exists():
            return done
        if not self.parts.is_dir():
            raise StoreError(f"{self.parts}: expected a folder of part files")
        for path in sorted(self.parts.iterdir()):
            if path.name.endswith(_TMP_SUFFIX) and path.is_file():
                continue
            if not (_PART_NAME.fullmatch(path.name) and path.is_file()):
                raise StoreError(
                    f"{path}: stray file in a results folder (it holds only "
                    "part-NNNNNN.parquet files); move it away"
                )
            try:
                table = pq.read_table(path, columns=["run"])
                meta = pq.read_schema(path).metadata or {}
            except Exception as exc:  # pyarrow raises several types for a damaged file
                raise StoreError(f"{path}: not a readable Parquet part ({exc})") from None
            part_digest = meta.get(b"campaign_digest", b"").decode(errors="replace")
            if digest is not None and part_digest != digest:
                raise StoreError(
                    f"{path}: a part of another campaign (digest {part_digest!r}, the folder's "
                    f"is {digest!r}); move it away"
                )
            runs = table.column("run").to_pylist()
            twice = done.intersection(runs) or (len(set(runs)) != len(runs))
            if twice:
                raise StoreError(f"{path}: stores a run that another part stores too")
            done.update(runs)
        return done

    # -- campaign identity ------------------------------------------------------------------
    def open_for(self, campaign) -> None:
        """Create the directory for ``campaign`` or check that it holds the same campaign.

        Removes leftover temporary parts (call it holding :meth:`lock`).

        Parameters
        ----------
        campaign : Campaign
            The campaign whose rows this store will write.

        Raises
        ------
        StoreError
            The folder holds another campaign, or cannot be written.
        """
        meta_path = self.root / "campaign.json"
        meta = {
            "name": campaign.name,
            "digest": campaign.digest(),
            "code_version": __version__,
            "runs_per_cell": campaign.runs_per_cell,
            "campaign": campaign.raw,
            "source": str(campaign.source),
        }
        if meta_path.exists():
            old = self.campaign_meta()
            if old.get("digest") != meta["digest"]:
                raise StoreError(
                    f"{self.root} holds results of a different campaign definition "
                    f"({old.get('name')!r}, digest {old.get('digest')}); use another --out"
                )
            meta["runs_per_cell"] = max(campaign.runs_per_cell, old.get("runs_per_cell", 0))
        tmp = meta_path.with_suffix(".json.tmp")
        try:
            self.parts.mkdir(parents=True, exist_ok=True)
            for stale in self.parts.glob(f"*{_TMP_SUFFIX}"):
                stale.unlink()
            tmp.write_text(json.dumps(meta, indent=2, default=str))
            os.replace(tmp, meta_path)
        except OSError as exc:
            raise _oserror(meta_path, exc) from None
        self.columns = stored_columns(campaign.input_kinds())

    def campaign_meta(self) -> dict:
        """The parsed ``campaign.json``.

        Raises
        ------
        StoreError
            When it is missing, unreadable, not JSON or not a campaign record.
        """
        path = self.root / "campaign.json"
        if not path.is_file():
            raise StoreError(f"{self.root} is not a campaign results directory (no campaign.json)")
        try:
            meta = json.loads(path.read_text())
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise StoreError(f"{path}: not a readable campaign record ({exc})") from None
        if not (
            isinstance(meta, dict)
            and isinstance(meta.get("digest"), str)
            and isinstance(meta.get("campaign"), dict)
        ):
            raise StoreError(f"{path}: not a campaign record (expected a JSON object with "
                             "'digest' and 'campaign')")
        return meta

    # -- rows -------------------------------------------------------------------------------
    def done_runs(self) -> set[int]:
        """Run indices already stored (reads only the ``run`` column)."""
        return self.check()

    def _next_part_index(self) -> int:
        indices = [int(p.name[5:11]) for p in self.parts.iterdir() if _PART_NAME.fullmatch(p.name)]
        return max(indices, default=-1) + 1

    def write(self, rows: list[dict[str, Any]], digest: str) -> Path | None:
        """Write one part atomically, every row with every column.

        Parameters
        ----------
        rows : list of dict
            Run rows (run summaries with the campaign columns).
        digest : str
            The campaign's digest, recorded in the part's metadata.

        Returns
        -------
        Path or None
            The part written (None for no rows).

        Raises
        ------
        StoreError
            When the part cannot be written (the parts written before stay).
        ValueError
            For a row with a key that has no column (see :func:`conform`).
        """
        if not rows:
            return None
        if self.columns is None:
            raise RuntimeError("ResultStore.write before open_for")
        import pyarrow as pa

        schema = row_schema_from_columns(self.columns)
        table = pa.Table.from_pylist([conform(r, self.columns) for r in rows], schema=schema)
        table = table.replace_schema_metadata(
            {
                "campaign_digest": digest,
                "code_version": __version__,
                "profile_x_m": json.dumps(PROFILE_X_M.tolist()),
            }
        )
        path = self.parts / f"part-{self._next_part_index():06d}.parquet"
        _write_atomic(table, path)
        return path

    def migrate(self) -> list[Path]:
        """Rewrite every part written before the fixed schema with every column of it.

        A part needs it when it lacks a column of :attr:`columns` or types one otherwise.
        Its rows, run indices and metadata are kept; a missing column is null in its rows
        (call it holding :meth:`lock`, after :meth:`open_for`).

        Returns
        -------
        list of Path
            The parts rewritten (also in :attr:`migrated`).

        Raises
        ------
        StoreError
            Naming the part, when a value cannot be of its column's kind or the part cannot
            be written.
        """
        if self.columns is None:
            raise RuntimeError("ResultStore.migrate before open_for")
        import pyarrow.parquet as pq

        schema = row_schema_from_columns(self.columns)
        done = []
        for path in self._part_paths():
            if _fits(pq.read_schema(path), schema):
                continue
            _write_atomic(_conformed(pq.read_table(path), self.columns, path), path)
            done.append(path)
        self.migrated.extend(done)
        return done

    def _part_paths(self) -> list[Path]:
        return sorted(p for p in self.parts.glob("part-*.parquet") if _PART_NAME.fullmatch(p.name))

    def _read_columns(self, parts: list[Path]) -> dict[str, str]:
        """Column -> kind to read the parts with: :attr:`columns` once :meth:`open_for` set
        them; otherwise the schema's fields, and each ``input_<key>`` a string where any part
        stores it as one, else a float (what the writer makes of a campaign's inputs)."""
        if self.columns is not None:
            return self.columns
        import pyarrow as pa
        import pyarrow.parquet as pq

        inputs: dict[str, str] = {}
        for part in parts:
            for f in pq.read_schema(part):
                if f.name.startswith("input_"):
                    kind = "str" if pa.types.is_string(f.type) else "float"
                    if inputs.get(f.name[6:]) != "str":
                        inputs[f.name[6:]] = kind
        return stored_columns(inputs)

    def write_series(self, run: int, series: dict[str, np.ndarray]) -> Path:
        """Store one run's decimated time series as ``series/run-NNNNNN.parquet`` (atomic).

        Parameters
        ----------
        run : int
            Run index.
        series : dict of str to ndarray
            Column name -> values (equal lengths).

        Returns
        -------
        Path
            The file written.

        Raises
        ------
        StoreError
            When it cannot be written.
        """
        import pyarrow as pa

        folder = self.root / "series"
        path = folder / f"run-{run:06d}.parquet"
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise _oserror(path, exc) from None
        _write_atomic(pa.table({k: np.asarray(v) for k, v in series.items()}), path)
        return path

    def read(self, columns: list[str] | None = None):
        """All rows as a pyarrow Table, sorted by run (duplicates, which the driver never
        writes, would be dropped keeping the first).

        Parameters
        ----------
        columns : list of str, optional
            Only these columns (and ``run``); every column by default.

        Returns
        -------
        pyarrow.Table
        """
        import pyarrow as pa
        import pyarrow.parquet as pq

        if columns is not None and "run" not in columns:
            columns = ["run", *columns]  # the key orders and de-duplicates the rows
        parts = self._part_paths()
        if not parts:
            return pa.table({"run": pa.array([], pa.int64())})
        kinds = self._read_columns(parts)
        if columns is not None:
            kinds = {c: kinds[c] for c in columns if c in kinds}
        tables = []
        for part in parts:
            names = set(pq.read_schema(part).names)
            cols = None if columns is None else [c for c in columns if c in names]
            table = pq.read_table(part, columns=cols)
            if not _fits(table.schema, row_schema_from_columns(kinds)):
                # A part written before the fixed schema: conformed here as migrate() would.
                table = _conformed(table, kinds, part)
            tables.append(table)
        # Columns outside the schema (kept by a migration) come back as nulls where a part
        # lacks them.
        table = pa.concat_tables(tables, promote_options="default")
        order = np.argsort(np.asarray(table.column("run")), kind="stable")
        table = table.take(pa.array(order))
        runs = np.asarray(table.column("run"))
        keep = np.concatenate([[True], runs[1:] != runs[:-1]]) if len(runs) else np.zeros(0, bool)
        return table.filter(pa.array(keep))


def _write_atomic(table, path: Path) -> None:
    """Write ``table`` to ``path`` through a temporary name, so that a kill leaves the old
    file or the new one, never a part of either.

    Raises
    ------
    StoreError
        When it cannot be written (the temporary file removed).
    """
    import pyarrow.parquet as pq

    tmp = path.with_name(path.name + _TMP_SUFFIX)
    try:
        pq.write_table(table, tmp)
        os.replace(tmp, path)
    except OSError as exc:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise _oserror(path, exc) from None


def _fits(stored, schema) -> bool:
    """Whether a part's schema has every column of ``schema`` with its type."""
    names = set(stored.names)
    return all(f.name in names and stored.field(f.name).type == f.type for f in schema)


def _conformed(table, columns: dict[str, str], path: Path):
    """``table`` (a part written before the fixed schema) with every column of ``columns`` in
    order, typed by its kind: a missing column as nulls, a present one cast value by value
    (:func:`coerce`; nulls stay null), then the columns ``columns`` does not know, unchanged;
    the metadata kept."""
    import pyarrow as pa

    arrays, fields = [], []
    n = table.num_rows
    for name, kind in columns.items():
        typ = arrow_type(kind)
        if name not in table.column_names:
            arrays.append(pa.nulls(n, typ))
        elif table.schema.field(name).type == typ:
            arrays.append(table.column(name))
        else:
            try:
                values = [None if v is None else coerce(kind, v)
                          for v in table.column(name).to_pylist()]
                arrays.append(pa.array(values, typ))
            except (TypeError, ValueError, pa.ArrowException) as exc:
                raise StoreError(
                    f"{path}: column {name} cannot be read as {kind} ({exc}); it was not "
                    "written by autoland's result store"
                ) from None
        fields.append(pa.field(name, typ))
    for name in table.column_names:
        if name not in columns:
            arrays.append(table.column(name))
            fields.append(table.schema.field(name))
    return pa.Table.from_arrays(arrays, schema=pa.schema(fields, metadata=table.schema.metadata))


def stored_columns(input_kinds: dict[str, str]) -> dict[str, str]:
    """Column name -> field kind of a campaign's rows (``json`` fields as ``<name>_json``).

    Parameters
    ----------
    input_kinds : dict
        Scenario key -> kind (``float`` or ``str``) of each input the campaign sets.
    """
    cols = {name: f.kind for name, f in CAMPAIGN_FIELDS.items()}
    for name, f in SUMMARY_FIELDS.items():
        cols[f"{name}_json" if f.kind == "json" else name] = f.kind
    for key in sorted(input_kinds):
        cols[f"input_{key}"] = input_kinds[key]
    return cols


def row_schema(input_kinds: dict[str, str]):
    """The pyarrow schema of a campaign's rows (see :func:`stored_columns`).

    Parameters
    ----------
    input_kinds : dict
        Scenario key -> kind (``float`` or ``str``) of each input the campaign sets.

    Returns
    -------
    pyarrow.Schema
    """
    return row_schema_from_columns(stored_columns(input_kinds))


def row_schema_from_columns(columns: dict[str, str]):
    """The pyarrow schema of rows with ``columns`` (name -> field kind).

    Parameters
    ----------
    columns : dict of str to str
        Column name -> field kind (as :func:`stored_columns` gives them).

    Returns
    -------
    pyarrow.Schema
    """
    import pyarrow as pa

    return pa.schema([pa.field(name, arrow_type(kind)) for name, kind in columns.items()])


def conform(row: dict[str, Any], columns: dict[str, str]) -> dict[str, Any]:
    """``row`` with exactly ``columns``: defaults where missing, values coerced to their kind.

    Parameters
    ----------
    row : dict
        A run row.
    columns : dict of str to str
        Column name -> field kind.

    Returns
    -------
    dict

    Raises
    ------
    ValueError
        For a key that has no column (a summary key without a schema entry) or a value that
        cannot be of its column's kind.
    """
    unknown = sorted(set(row) - set(columns))
    if unknown:
        raise ValueError(
            f"run {row.get('run')}: keys without a column in the run schema: {', '.join(unknown)}"
        )
    out = {}
    for name, kind in columns.items():
        if name in row:
            try:
                out[name] = coerce(kind, row[name])
            except (TypeError, ValueError) as exc:
                raise ValueError(f"run {row.get('run')}: column {name!r}: {exc}") from None
        elif name.endswith("_json") and kind == "json":
            out[name] = "[]"
        elif name.startswith("input_"):
            out[name] = math.nan if kind == "float" else None
        else:
            field = CAMPAIGN_FIELDS.get(name) or SUMMARY_FIELDS[name]
            out[name] = field.default()
    return out


def release_inherited() -> None:
    """Close this process's copies of the driver's lock files (called in forked workers), so
    that only the driver holds the results directory."""
    while _HELD_LOCKS:
        with contextlib.suppress(OSError):
            os.close(_HELD_LOCKS.pop())
