"""Layout library: the bound against the pose solver's Monte Carlo along the approach, and
what an evaluation costs.

Run:  /opt/venv/bin/python benchmarks/bench_layout.py [--quick]
Writes benchmarks/results/layout.txt (docs/layout.md quotes it).

Per layout (paper-3, and optimised-3 when it exists) at 2 km visibility by day, on the nominal
approach: at 12 poses from 2 km to touchdown, N noisy frames (each beacon's own centroid
CRLB from the photomatrix's SNR) solved by one Newton step from the zero approximation; the
RMS error of range, ΔY, ΔZ, roll, pitch, yaw over the CRLB. Then the time of one evaluation
of the default 7-path family (48 poses each) and of the optimiser's design family (24), and
the per-pose time, medians of repeated runs.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _results import machine_line, publish  # noqa: E402

from autoland import frames  # noqa: E402
from autoland.layout import (  # noqa: E402
    QUANTITIES,
    approach_family,
    default_distances,
    design_family,
    evaluate,
    glide_path,
    quantity_rows,
)
from autoland.pose import solve_batch  # noqa: E402
from autoland.sensor.camera import SWIR_640  # noqa: E402

K = SWIR_640.camera_matrix()
ROOT = Path(__file__).resolve().parents[1]


def ratios(layout: str, n: int, rng: np.random.Generator) -> list[tuple[float, np.ndarray]]:
    ev = evaluate(layout, atmosphere=2000.0,
                  approach=glide_path(distances_m=default_distances(2000.0, 48)))
    pb = ev.nominal
    b = ev.constellation.positions_m
    out = []
    for i in range(0, 48, 4):
        path = pb.path
        pose = frames.camera_pose_from_body(path.body_position_m[i], path.body_ypr_rad[i],
                                            ev.mount)
        uv, _ = frames.project_points(b, pose, K)
        s = pb.visibility.noise_px[i]
        img = uv[None] + rng.standard_normal((n, len(b), 2)) * s[None, :, None]
        fix = solve_batch(img, b, K, mount=ev.mount, noise_px=float(s.max()))
        est = np.concatenate([fix.body_position_m, fix.body_ypr_rad], axis=1)[fix.valid]
        err = est - np.concatenate([path.body_position_m[i], path.body_ypr_rad[i]])
        err[:, 3:] = frames.wrap_angle(err[:, 3:])
        q = err @ quantity_rows(path.reference_slope[i:i + 1])[0].T
        out.append((float(path.distance_m[i]), np.sqrt(np.mean(q**2, axis=0)) / pb.sigma[i]))
    return out


def timing(layout: str, family, repeats: int) -> float:
    evaluate(layout, approach=family, atmosphere=2000.0)          # caches the path geometry
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        evaluate(layout, approach=family, atmosphere=2000.0)
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    n = 1000 if args.quick else 4000
    rng = np.random.default_rng(2024)
    layouts = ["paper-3"] + (["optimised-3"] if (ROOT / "beacons" / "optimised-3.toml")
                             .is_file() else [])
    lines = [f"\n## bench_layout ({machine_line()}), N = {n} frames per pose\n",
             "RMS error / CRLB along the nominal approach, 2 km visibility, day "
             f"(sampling error of each ratio ~{1 / np.sqrt(2 * n):.1%})\n"]
    for layout in layouts:
        lines.append(f"{layout}:\n  distance [m]  " + "  ".join(f"{q:>6}" for q in QUANTITIES)
                     + "\n")
        rows = ratios(layout, n, rng)
        for d, r in rows:
            lines.append(f"  {d:12.1f}  " + "  ".join(f"{v:6.3f}" for v in r) + "\n")
        allr = np.array([r for _, r in rows])
        lines.append(f"  range of the ratios: {allr.min():.3f} .. {allr.max():.3f}\n")
    repeats = 3 if args.quick else 7
    full = approach_family()
    design = design_family()
    t_full = timing("paper-3", full, repeats)
    t_design = timing("paper-3", design, repeats)
    poses_full = sum(len(p) for p in full)
    poses_design = sum(len(p) for p in design)
    lines.append(f"evaluate, 7 paths x 48 poses: {t_full * 1e3:.0f} ms "
                 f"({t_full / poses_full * 1e6:.0f} us/pose); design family 7 x 24: "
                 f"{t_design * 1e3:.0f} ms ({t_design / poses_design * 1e6:.0f} us/pose)\n")
    publish("layout", "".join(lines))


if __name__ == "__main__":
    main()
