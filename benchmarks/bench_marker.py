"""Ring + triangle target: detection rate over the envelope, false detections on cluttered
target-free frames, and the detector's frame time.

Run:  PYTHONPATH=$PWD python benchmarks/bench_marker.py [--frames N] [--clutter M]
Writes benchmarks/results/marker.txt.

Envelope frames (autoland.marker.study.envelope_frames): heights log-uniform 0.25-3 m, tilt up
to 15° about a random axis, any yaw, noise, half the target in a 50 % shadow, a 0-50 %
lighting gradient. Clutter frames: the cluttered ground alone (8-30 shapes, among them rings,
rings with a disc or a square inside, concentric rings, triangles). The frame time is the
detector's alone (threshold, contours, filters, fits, sub-pixel edges) on 752×480 mono8, the
median and the worst over the envelope frames, beside the seed's 5.5 ms worst case on a
1.86 GHz Core 2 Duo.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _results import machine_line, publish  # noqa: E402

from autoland.marker.detect import detect  # noqa: E402
from autoland.marker.render import BLUEFOX_MLC200W, Conditions, look_down_pose, render  # noqa: E402
from autoland.marker.study import envelope_frames  # noqa: E402
from autoland.marker.target import load_target  # noqa: E402


def main() -> None:
    """Run the benchmark and publish its figures."""
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", type=int, default=2000)
    ap.add_argument("--clutter", type=int, default=10000)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    target = load_target("seed-001")
    cam = BLUEFOX_MLC200W
    missed, times, by_height = [], [], {}
    for k, h, _r, _t, img in envelope_frames(target, args.frames, args.seed):
        t0 = time.perf_counter()
        det = detect(img, target, cam)
        times.append(time.perf_counter() - t0)
        band = f"{h:.2f}"[:3]
        by_height.setdefault(band, [0, 0])
        by_height[band][1] += 1
        if det.found:
            by_height[band][0] += 1
        else:
            missed.append((k, round(h, 2)))
    rng = np.random.default_rng(args.seed + 1)
    false = 0
    for _ in range(args.clutter):
        img = render(None, *look_down_pose(1.0), Conditions(gradient=rng.uniform(0, 0.5)), rng,
                     clutter=int(rng.integers(8, 30)))
        false += detect(img, target, cam).found
    ms = 1000 * np.array(times)
    n = args.frames
    text = (
        f"\n== marker detection ({machine_line()}) ==\n"
        f"envelope frames: {n}, detected {n - len(missed)} ({100 * (1 - len(missed) / n):.2f} %),"
        f" missed {missed[:10]}{' ...' if len(missed) > 10 else ''}\n"
        f"cluttered target-free frames: {args.clutter}, false detections {false}\n"
        f"detector time per frame: median {np.median(ms):.1f} ms, 90th percentile "
        f"{np.percentile(ms, 90):.1f} ms, worst {ms.max():.1f} ms (seed: 5.5 ms worst case)\n"
    )
    publish("marker", text)


if __name__ == "__main__":
    main()
