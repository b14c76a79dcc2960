"""One run's result: summary, time series, touchdown verdict, event log and vision log.

:func:`autoland.sim.loop.run` returns a :class:`RunResult`; :meth:`RunResult.write` puts it on
disk (``summary.json`` through :mod:`autoland.sim.summary_schema`, ``timeseries.parquet``,
``detections.parquet``, ``approach.png``) and :meth:`RunResult.plot` draws its approach plot.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from types import MappingProxyType
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from autoland.sim.criteria import TouchdownVerdict
from autoland.sim.output import plot_approach, write_parquet, write_summary_json
from autoland.sim.recorder import STAGES
from autoland.sim.summary_schema import SUMMARY_FIELDS, coerce, complete_summary

VISION_COLUMNS = (
    "t_s",
    "tracking",
    "n_found",
    "has_fix",
    "accepted",
    "range_m",
    "fix_err_x_m",
    "fix_err_y_m",
    "fix_err_z_m",
    "reason",
    "beacon_ids",
    "u_px",
    "v_px",
)
"""Columns of ``detections.parquet``, one row per camera frame (:meth:`VisionLog.columns`)."""


@dataclass(frozen=True)
class VisionFrame:
    """One camera frame of a run, as the navigator received it.

    Parameters
    ----------
    t_s : float
        Time of validity of the frame [s].
    tracking : bool
        The pipeline was tracking (else acquiring).
    n_found : int
        Beacons found [-].
    has_fix : bool
        A pose was solved.
    accepted : bool
        The navigator fused the fix.
    range_m : float
        Distance of the truth position from the threshold at the frame [m].
    fix_error_m : tuple of float
        Fix position minus truth, runway axes x, y, z [m] (NaN without a fix).
    reason : str
        Why there is no fix ('' with one).
    beacon_ids : tuple of str
        Ids of the beacons the pose was solved from.
    u_px, v_px : tuple of float
        Their measured centres as the solver received them, column and row [px].
    """

    t_s: float
    tracking: bool
    n_found: int
    has_fix: bool
    accepted: bool
    range_m: float
    fix_error_m: tuple[float, float, float] = (math.nan, math.nan, math.nan)
    reason: str = ""
    beacon_ids: tuple[str, ...] = ()
    u_px: tuple[float, ...] = ()
    v_px: tuple[float, ...] = ()

    @property
    def uv_px(self) -> NDArray[np.float64]:
        """The measured centres as an (n, 2) array of (u, v) [px]."""
        return np.column_stack([self.u_px, self.v_px]).astype(float).reshape(-1, 2)

    def row(self) -> tuple:
        """The frame's values in the order of :data:`VISION_COLUMNS`."""
        return (
            self.t_s,
            self.tracking,
            self.n_found,
            self.has_fix,
            self.accepted,
            self.range_m,
            *self.fix_error_m,
            self.reason,
            list(self.beacon_ids),
            list(self.u_px),
            list(self.v_px),
        )


@dataclass(frozen=True)
class VisionLog:
    """A run's camera frames in time order (empty for a navigator without vision).

    Parameters
    ----------
    frames : tuple of VisionFrame
        The frames, in the order they reached the navigator.
    """

    frames: tuple[VisionFrame, ...] = ()

    def __len__(self) -> int:
        return len(self.frames)

    def __iter__(self) -> Iterator[VisionFrame]:
        return iter(self.frames)

    def __getitem__(self, index: int) -> VisionFrame:
        return self.frames[index]

    @property
    def n_fixes(self) -> int:
        """Frames that gave a pose fix [-]."""
        return sum(1 for f in self.frames if f.has_fix)

    @property
    def has_centroids(self) -> bool:
        """Some frame carries the centres its pose was solved from."""
        return any(f.beacon_ids for f in self.frames)

    @cached_property
    def _t_s(self) -> NDArray[np.float64]:
        return np.array([f.t_s for f in self.frames], dtype=float)

    def times_s(self) -> NDArray[np.float64]:
        """The frames' times of validity [s]."""
        return self._t_s.copy()

    def latest(self, t_s: float) -> VisionFrame | None:
        """The last frame at or before ``t_s`` (1 ns slack), None before the first.

        Parameters
        ----------
        t_s : float
            Time [s].
        """
        i = int(np.searchsorted(self._t_s, t_s + 1e-9)) - 1
        return self.frames[i] if i >= 0 else None

    def columns(self) -> dict[str, list]:
        """The log as columns :data:`VISION_COLUMNS` of plain values (no columns when empty)."""
        if not self.frames:
            return {}
        rows = [f.row() for f in self.frames]
        return {c: [row[i] for row in rows] for i, c in enumerate(VISION_COLUMNS)}


@dataclass(frozen=True)
class Event:
    """One entry of a run's event log.

    Parameters
    ----------
    t_s : float
        Simulation time [s].
    source : str
        ``mode`` (a controller transition) or ``nav`` (a navigator event).
    text : str
        What happened.
    """

    t_s: float
    source: Literal["mode", "nav"]
    text: str


_VERDICT_KEYS = ("landed", "within_performance", "performance_failed", "limit_exceeded")


def _typed(summary: Mapping[str, Any]) -> dict[str, Any]:
    """Every schema key, each value of its field's kind (``json`` fields as they are)."""
    full = complete_summary(dict(summary))
    return {
        k: v if SUMMARY_FIELDS[k].kind == "json" else coerce(SUMMARY_FIELDS[k].kind, v)
        for k, v in full.items()
    }


def _read_only(a: NDArray) -> NDArray:
    view = np.asarray(a).view()
    view.flags.writeable = False
    return view


@dataclass(frozen=True)
class RunResult:
    """Outcome of one run.

    Parameters
    ----------
    summary : mapping
        The run's summary; held with every key of
        :data:`~autoland.sim.summary_schema.SUMMARY_FIELDS`, each of its field's kind (the
        schema's default where the run did not measure it), read-only.
    verdict : TouchdownVerdict, optional
        The landing judged by the airframe's criteria; its values are the summary's
        ``landed``, ``within_performance``, ``performance_failed`` and ``limit_exceeded``.
        None: read from those summary values.
    series : mapping of str to array
        Time series, one value per controller tick (:data:`autoland.sim.recorder.Recorder`
        columns, SI, angles in deg where named ``_deg``), read-only; empty when not recorded.
    events : tuple of Event
        Controller transitions and navigator events, in time order.
    vision : VisionLog
        The camera frames (vision navigators).

    Raises
    ------
    KeyError
        For a summary key without a schema entry (an error of the code).
    """

    summary: Mapping[str, Any]
    verdict: TouchdownVerdict | None = None
    series: Mapping[str, NDArray[np.float64]] = field(default_factory=dict)
    events: tuple[Event, ...] = ()
    vision: VisionLog = field(default_factory=VisionLog)

    def __post_init__(self) -> None:
        summary = _typed(self.summary)
        verdict = self.verdict
        if verdict is None:
            verdict = TouchdownVerdict(
                summary["landed"],
                summary["within_performance"],
                tuple(summary["performance_failed"]),
                tuple(summary["limit_exceeded"]),
            )
        else:
            summary.update(
                landed=verdict.landed,
                within_performance=verdict.within_performance,
                performance_failed=list(verdict.performance_failed),
                limit_exceeded=list(verdict.limit_exceeded),
            )
        object.__setattr__(self, "summary", MappingProxyType(summary))
        object.__setattr__(self, "verdict", verdict)
        series = {k: _read_only(v) for k, v in self.series.items()}
        object.__setattr__(self, "series", MappingProxyType(series))
        object.__setattr__(self, "events", tuple(self.events))

    def __reduce__(self):
        # The read-only mapping views do not pickle; their contents do.
        return (
            RunResult,
            (dict(self.summary), self.verdict, dict(self.series), self.events, self.vision),
        )

    @property
    def success(self) -> bool:
        """Came to a full stop on the runway."""
        return bool(self.summary["success"])

    @property
    def reason(self) -> str:
        """Why the run did not succeed ('' when it did)."""
        return str(self.summary["reason"])

    def write(self, directory: str | Path, plot: bool = True) -> dict[str, Path]:
        """Write the run into ``directory`` (created).

        ``summary.json`` (every schema key, NaN as null); with a time series also
        ``timeseries.parquet`` (one row per controller tick; the stage names and units in the
        schema metadata), ``detections.parquet`` (the vision log, :data:`VISION_COLUMNS`) for
        a vision run and ``approach.png`` (:meth:`plot`). Each file is written whole or not at
        all.

        Parameters
        ----------
        directory : str or pathlib.Path
            Output folder.
        plot : bool
            Also ``approach.png``.

        Returns
        -------
        dict of str to pathlib.Path
            The files written, under ``summary``, ``series``, ``detections`` and ``plot``.
        """
        out = Path(directory)
        out.mkdir(parents=True, exist_ok=True)
        paths = {"summary": out / "summary.json"}
        write_summary_json(self.summary, paths["summary"])
        if not self.series:
            return paths
        paths["series"] = out / "timeseries.parquet"
        write_parquet(
            {k: np.asarray(v) for k, v in self.series.items()},
            paths["series"],
            {"stages": list(STAGES), "units": "SI; angles in deg where named _deg"},
        )
        if len(self.vision):
            paths["detections"] = out / "detections.parquet"
            write_parquet(self.vision.columns(), paths["detections"])
        if plot:
            paths["plot"] = out / "approach.png"
            self.plot(paths["plot"])
        return paths

    def plot(self, path: str | Path) -> None:
        """Side and top views along the approach: ΔY and ΔZ, stage bands, touchdown point.

        Parameters
        ----------
        path : str or pathlib.Path
            PNG file to write.
        """
        plot_approach(self.series, self.summary, path)


__all__ = ["Event", "RunResult", "VISION_COLUMNS", "VisionFrame", "VisionLog"]
