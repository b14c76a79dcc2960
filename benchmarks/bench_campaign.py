"""Campaign throughput: runs per minute of the figure-4 campaign on 1 and 2 local workers.

    python benchmarks/bench_campaign.py [--runs 24] [--repeats 1]

Each configuration runs the same first N runs of campaigns/figure4.toml into a fresh
directory (no report), timed end to end in wall time (process start-up, flying, Parquet
writes: the scaling is a wall-time figure); the scaling is the 2-worker rate over the
1-worker rate. With several repeats the two configurations alternate (1, 2, then 2, 1, ...) so
that a change in the machine's load falls on both, and the medians are reported with the
per-repeat scalings and the 1-minute load average around the measurement (on a shared machine
other users' processes take cores from the 2-worker case first). Figures are appended to
benchmarks/results/campaign.txt.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

from _results import machine_line, publish

import autoland
from autoland.campaign.config import load_campaign
from autoland.campaign.runner import run_campaign


def rate(runs: int, workers: int) -> float:
    campaign = load_campaign("figure4").with_runs(runs)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        run_campaign(campaign, Path(tmp) / "out", workers=workers)
        wall = time.perf_counter() - t0
    return 60.0 * runs / wall


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=24)
    ap.add_argument("--repeats", type=int, default=1)
    args = ap.parse_args()
    load = [os.getloadavg()[0]]
    ones, twos = [], []
    for i in range(args.repeats):
        for workers in (1, 2) if i % 2 == 0 else (2, 1):
            (ones if workers == 1 else twos).append(rate(args.runs, workers))
        load.append(os.getloadavg()[0])
    one, two = statistics.median(ones), statistics.median(twos)
    scalings = ", ".join(f"{b / a:.2f}" for a, b in zip(ones, twos, strict=True))
    text = (
        f"campaign benchmark ({machine_line()}): figure4, {args.runs} runs, autoland from "
        f"{autoland.__path__[0]}, wall time, "
        f"{args.repeats} alternating repeats, median; 1-min load average "
        f"{min(load):.1f}-{max(load):.1f}\n"
        f"  1 worker : {one:7.1f} runs/min\n"
        f"  2 workers: {two:7.1f} runs/min (scaling {two / one:.2f}x; per repeat {scalings})\n"
    )
    publish("campaign", text)


if __name__ == "__main__":
    main()
