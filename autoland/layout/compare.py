"""Layouts side by side: a table of the bounds at the gates (and their ratios to the first
layout), the worst cases and the flags."""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path

from autoland.layout import plots
from autoland.layout.evaluate import LayoutEvaluation

_ROWS = (("range", "σ range [m]", 1.0), ("dy", "σ ΔY [m]", 1.0), ("dz", "σ ΔZ [m]", 1.0),
         ("roll", "σ roll [deg]", 180.0 / math.pi), ("pitch", "σ pitch [deg]", 180.0 / math.pi),
         ("yaw", "σ yaw [deg]", 180.0 / math.pi))


def _cell(v: float) -> str:
    if not math.isfinite(v):
        return "blind" if v > 0 else "–"
    return f"{v:.3g}"


def compare_table(evaluations: Sequence[LayoutEvaluation]) -> str:
    """Markdown: one row per gate and quantity, one column per layout, then the ratio of each
    later layout to the first (below 1: better).

    Parameters
    ----------
    evaluations : sequence of LayoutEvaluation
        The layouts' evaluations (the first is the reference).
    """
    names = [ev.constellation.name for ev in evaluations]
    heads = ["gate", "quantity", *names] + [f"{n} / {names[0]}" for n in names[1:]]
    lines = ["| " + " | ".join(heads) + " |", "|" + "---|" * len(heads)]
    bounds = [ev.gate_bounds() for ev in evaluations]
    worst = [ev.worst() for ev in evaluations]
    gate_names = [g.name for g in evaluations[0].gates]
    for gate in [*gate_names, "worst"]:
        for key, label, scale in _ROWS:
            vals = [(w[key] if gate == "worst" else b.get(gate, {}).get(key, math.nan)) * scale
                    for b, w in zip(bounds, worst, strict=True)]
            ratios = [v / vals[0] if math.isfinite(v) and math.isfinite(vals[0]) and vals[0] > 0
                      else math.nan for v in vals[1:]]
            lines.append("| " + " | ".join([gate, label, *map(_cell, vals),
                                            *(f"{r:.2f}" if math.isfinite(r) else "–"
                                              for r in ratios)]) + " |")
    flags = [", ".join(k for k, v in ev.flags().items() if v) or "none" for ev in evaluations]
    lines.append("| " + " | ".join(["flags", "", *flags, *[""] * (len(names) - 1)]) + " |")
    return "\n".join(lines)


def write_comparison(evaluations: Sequence[LayoutEvaluation], out_dir: str | Path
                     ) -> list[Path]:
    """``compare.md``, ``compare.json`` (each layout's summary) and the comparison plots.

    Parameters
    ----------
    evaluations : sequence of LayoutEvaluation
        The layouts' evaluations (the first is the reference).
    out_dir : str or pathlib.Path
        Output folder (created).
    """

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    ev0 = evaluations[0]
    md = out / "compare.md"
    md.write_text(
        f"# Layouts compared: {', '.join(ev.constellation.name for ev in evaluations)}\n\n"
        f"{ev0.atmosphere.describe()}, {ev0.noise.illumination}; CRLB one sigma, worst over "
        f"{len(ev0.paths)} approach path(s).\n\n{compare_table(evaluations)}\n")
    js = out / "compare.json"
    js.write_text(json.dumps([ev.summary() for ev in evaluations], indent=2) + "\n")
    return [md, js, *plots.write_compare_plots(evaluations, out)]
