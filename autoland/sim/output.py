"""The files of a run: its summary as JSON, tables as Parquet, the approach plot as PNG.

:meth:`autoland.sim.result.RunResult.write` composes them.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from autoland.sim.recorder import STAGES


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


def summary_json(summary: Mapping[str, Any]) -> dict[str, Any]:
    """A run summary in plain JSON types: NaN as None, numpy scalars as Python ones.

    Parameters
    ----------
    summary : mapping
        A run summary (:attr:`autoland.sim.result.RunResult.summary`).
    """
    return _jsonable(dict(summary))


def _atomic_write(path: Path, data: bytes) -> None:
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def write_summary_json(summary: Mapping[str, Any], path: str | Path) -> None:
    """Write ``summary`` as indented JSON (:func:`summary_json`), whole or not at all.

    Parameters
    ----------
    summary : mapping
        A run summary.
    path : str or pathlib.Path
        The file.
    """
    _atomic_write(Path(path), json.dumps(summary_json(summary), indent=2).encode())


def write_parquet(
    columns: Mapping[str, Any], path: str | Path, metadata: Mapping[str, Any] | None = None
) -> None:
    """Write equal-length columns as one Parquet table, whole or not at all.

    Parameters
    ----------
    columns : mapping of str to array or list
        The table's columns, in order.
    path : str or pathlib.Path
        The file.
    metadata : mapping, optional
        Schema metadata; a value that is not a string is stored as its JSON.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.table(dict(columns))
    if metadata:
        table = table.replace_schema_metadata(
            {k: v if isinstance(v, str) else json.dumps(v) for k, v in metadata.items()}
        )
    path = Path(path)
    tmp = path.with_suffix(path.suffix + ".tmp")
    pq.write_table(table, tmp)
    os.replace(tmp, path)


_STAGE_COLOURS = {
    "approach": "#dbe9f6",
    "final": "#e6f2df",
    "landing": "#fde9cf",
    "rollout": "#eeeeee",
    "go-around": "#f8d7da",
    "takeoff": "#efe3f7",
    "route": "#fff8d6",
    "return": "#d9f2f0",
}


def plot_approach(
    series: Mapping[str, NDArray[np.float64]], summary: Mapping[str, Any], path: str | Path
) -> None:
    """Side and top views along the approach: ΔY and ΔZ, stage bands, touchdown point.

    Parameters
    ----------
    series : mapping of str to array
        The run's time series (``x_m``, ``stage``, ``wheel_height_m``, ``dy_m``, ``dz_m``).
    summary : mapping
        The run's summary (the title's values, the touchdown point).
    path : str or pathlib.Path
        PNG file to write.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s, m = series, summary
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
    # The stages this run passed through, in the hierarchy's order.
    present = [st for st in _STAGE_COLOURS if STAGES.index(st) in set(stage_idx.tolist())]
    handles = [plt.Rectangle((0, 0), 1, 1, color=_STAGE_COLOURS[st]) for st in present]
    axes[1].legend(handles, present, loc="upper left", ncol=5, fontsize=8)
    fig.savefig(path, dpi=110)
    plt.close(fig)
