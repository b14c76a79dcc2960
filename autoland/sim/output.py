"""Writing a run to disk: summary.json, the time series (Parquet) and approach.png."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np

from autoland.sim.loop import RunResult
from autoland.sim.recorder import STAGES
from autoland.sim.summary_schema import complete_summary


def _jsonable(value):
    if isinstance(value, (np.floating, float)):
        v = float(value)
        return None if math.isnan(v) else v
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (np.bool_,)):
        return bool(value)
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    return value


def summary_dict(result: RunResult) -> dict:
    """The summary with every key of the run-summary schema, in plain JSON types.

    The keys are those of :data:`autoland.sim.summary_schema.SUMMARY_FIELDS`, as in a
    campaign's store: a key the run did not measure has the schema's default (NaN becomes
    null); ``json`` fields stay structured here (the store holds them as ``<name>_json``).

    Parameters
    ----------
    result : RunResult
        The run.

    Raises
    ------
    KeyError
        For a summary key without a schema entry (an error of the code, as in the store).
    """
    return _jsonable(complete_summary(result.summary))


def _atomic_write(path: Path, data: bytes) -> None:
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def write_run(result: RunResult, out_dir: str | Path, plot: bool = True) -> dict[str, Path]:
    """Write ``summary.json``, ``timeseries.parquet`` and ``approach.png`` into ``out_dir``.

    Parameters
    ----------
    result : RunResult
        The run.
    out_dir : str or pathlib.Path
        Output folder (created).
    plot : bool
        Also ``approach.png``.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = {"summary": out / "summary.json"}
    _atomic_write(paths["summary"], json.dumps(summary_dict(result), indent=2).encode())
    if result.series:
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.table({k: np.asarray(v) for k, v in result.series.items()})
        table = table.replace_schema_metadata(
            {"stages": json.dumps(list(STAGES)), "units": "SI; angles in deg where named _deg"}
        )
        paths["series"] = out / "timeseries.parquet"
        tmp = paths["series"].with_suffix(".parquet.tmp")
        pq.write_table(table, tmp)
        os.replace(tmp, paths["series"])
        if result.detections:
            det = pa.table(result.detections)
            paths["detections"] = out / "detections.parquet"
            tmp = paths["detections"].with_suffix(".parquet.tmp")
            pq.write_table(det, tmp)
            os.replace(tmp, paths["detections"])
        if plot:
            paths["plot"] = out / "approach.png"
            plot_approach(result, paths["plot"])
    return paths


_STAGE_COLOURS = {
    "approach": "#dbe9f6",
    "final": "#e6f2df",
    "landing": "#fde9cf",
    "rollout": "#eeeeee",
    "go-around": "#f8d7da",
}


def plot_approach(result: RunResult, path: str | Path) -> None:
    """Side and top views along the approach: ΔY and ΔZ, stage bands, touchdown point.

    Parameters
    ----------
    result : RunResult
        The run.
    path : str or pathlib.Path
        PNG file to write.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s, m = result.series, result.summary
    x = s["x_m"]
    fig, axes = plt.subplots(3, 1, figsize=(10, 9), sharex=True, constrained_layout=True)
    stage_idx = s["stage"].astype(int)
    for ax in axes:
        start = 0
        for i in range(1, len(x) + 1):
            if i == len(x) or stage_idx[i] != stage_idx[start]:
                ax.axvspan(
                    x[start],
                    x[i - 1],
                    color=_STAGE_COLOURS[STAGES[stage_idx[start]]],
                    lw=0,
                    zorder=0,
                )
                start = i
    td = m.get("touchdown_x_m")
    has_td = td is not None and not math.isnan(td)
    airborne = x <= td if has_td else np.ones_like(x, dtype=bool)
    ax = axes[0]
    ax.plot(x, s["wheel_height_m"], color="k", lw=1.2, label="wheel height")
    ax.plot(
        x, s["wheel_height_m"] - s["dy_m"], color="tab:blue", lw=0.8, ls="--", label="glide path"
    )
    ax.set_ylabel("height above runway [m]")
    ax.set_ylim(bottom=-1)
    ax.legend(loc="upper right")
    ax.set_title(
        f"{m['aircraft']}: {'landed' if m['success'] else m['reason']}"
        f"  (wind {m['wind_speed_m_s']:.1f} m/s from {m['wind_from_deg_true']:.0f}°,"
        f" turbulence {m['turbulence']})"
    )
    ax = axes[1]
    ax.plot(x[airborne], s["dy_m"][airborne], color="tab:blue", lw=1)
    ax.axhline(0, color="0.5", lw=0.5)
    ax.set_ylabel("ΔY (above glide path) [m]")
    ax = axes[2]
    ax.plot(x, s["dz_m"], color="tab:red", lw=1)
    ax.axhline(0, color="0.5", lw=0.5)
    ax.set_ylabel("ΔZ (right of centreline) [m]")
    ax.set_xlabel("distance from threshold X [m]")
    if has_td:
        for ax in axes:
            ax.axvline(td, color="k", lw=0.8, ls=":")
        axes[2].plot([td], [m["touchdown_z_m"]], "kv", label="touchdown")
        axes[2].legend(loc="upper right")
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in _STAGE_COLOURS.values()]
    axes[1].legend(handles, list(_STAGE_COLOURS), loc="upper left", ncol=5, fontsize=8)
    fig.savefig(path, dpi=110)
    plt.close(fig)
