"""Pose solvers side by side on the same frames: autoland.pose vs OpenCV's PnP solvers.

Run:  python benchmarks/bench_pose.py [--quick]
Writes benchmarks/results/pose.txt (the README quotes it).

      python benchmarks/bench_pose.py --mast [--repeats 7]
Appends to benchmarks/results/pose-mast.txt: the speed aim's case, a 4-beacon layout with one
beacon on a mast several metres above the others, spread over 620 m along the runway
("runway-4": M3 on a 4 m mast, and the same with an 8 m mast), f = 1400 px, ranges 300–2500 m;
autoland.pose.solve (no prior) against OpenCV's SQPnP on the same frames. Time per solve in
CPU time (``time.process_time``), the solvers interleaved in each repeat, median over
repeats; SQPnP both as the bare ``cv2.solvePnP`` call and with the conversion to the runway
pose that autoland's fix carries; accuracy as in the main table (RMS error over the CRLB,
wrong-solution rate).

Per layout and range: 5 geometries of the approach envelope × 40 noise draws (0.3 px).
Metrics per solver: RMS position / attitude error over the CRLB of the same frames (correct
solutions only), the wrong-solution rate (no solution, or a position error above 10× the CRLB
position sigma), the time per solve from Python (including the conversion to a runway-frame
pose), and for autoland.pose the batch throughput.

autoland.pose runs without a prior (first acquisition: its own zero approximation). OpenCV
gets the TRUE pose as its prior: to pick among the roots of P3P, AP3P and IPPE and as the
initial guess of ITERATIVE -- its best case. "flat-4" (runway-4 with M3 lowered to the others'
0.5 m, coplanar) is a benchmark-only layout so that IPPE applies.
"""

from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path

import numpy as np

from autoland.constellation import load_constellation
from autoland.pose import crlb, solve, solve_batch
from autoland.pose import envelope as env
from autoland.pose import opencv as pcv
from autoland.sensor.approach import default_mount

NOISE_PX = 0.3
RANGES_M = (200.0, 500.0, 1000.0, 2000.0, 4000.0)
K = env.DEFAULT_CAMERA_MATRIX


def layouts() -> dict[str, np.ndarray]:
    out = {name: load_constellation(name).positions_m for name in ("paper-3", "runway-4",
                                                                     "runway-5")}
    flat = out["runway-4"].copy()
    flat[2, 1] = 0.5
    out["flat-4"] = flat
    return out


def make_frames(b: np.ndarray, geoms: int, draws: int, seed: int):
    rng = np.random.default_rng(seed)
    e = env.Envelope(ranges_m=RANGES_M)
    fs = env.sample_frames(b, rng, per_range=geoms, envelope=e, mount=default_mount())
    truth = np.repeat(fs.truth, draws, axis=0)
    rng_lbl = np.repeat(fs.range_m, draws)
    img = np.repeat(fs.image_px, draws, axis=0)
    img = img + NOISE_PX * rng.standard_normal(img.shape)
    return truth, img, rng_lbl


def errors(params: np.ndarray, truth: np.ndarray):
    ep = np.linalg.norm(params[:, :3] - truth[:, :3], axis=1)
    d = (params[:, 3:] - truth[:, 3:] + np.pi) % (2 * np.pi) - np.pi
    return ep, np.linalg.norm(d, axis=1)


def run_solver(name: str, b, truth, img):
    """(params (m, 6) with NaN rows for failures, seconds per solve)."""
    out = np.full((len(img), 6), np.nan)
    if name.startswith("autoland"):                     # warm-up (lazy imports, caches)
        solve(img[0], b, K)
    else:
        pcv.solve_cv(name.split()[1], img[0], b, K, prior=truth[0])
    t0 = time.perf_counter()
    if name.startswith("autoland"):
        steps = 2 if "2 steps" in name else 1
        for i, uv in enumerate(img):
            fix = solve(uv, b, K, steps=steps)
            if fix.valid:
                out[i] = fix.params
    else:
        method = name.split()[1]
        for i, (uv, t) in enumerate(zip(img, truth, strict=True)):
            sol = pcv.solve_cv(method, uv, b, K, prior=t)
            if sol is not None:
                out[i] = sol
    return out, (time.perf_counter() - t0) / len(img)


MAST_RANGES_M = (300.0, 600.0, 1000.0, 1600.0, 2500.0)
MAST_F_PX = 1400.0


def mast_layouts() -> dict[str, np.ndarray]:
    b = load_constellation("runway-4").positions_m
    tall = b.copy()
    tall[2, 1] = 8.0
    return {"runway-4 (4 m mast)": b, "runway-4, 8 m mast": tall}


def _cpu_per_solve(fn, items) -> float:
    t0 = time.process_time()
    for it in items:
        fn(it)
    return (time.process_time() - t0) / len(items)


def mast_comparison(repeats: int, per_range: int, draws: int) -> str:
    """The speed aim's layout: autoland.pose vs SQPnP, time ratio and accuracy (CPU time)."""
    import statistics

    import cv2

    k = np.array([[MAST_F_PX, 0.0, 320.0], [0.0, MAST_F_PX, 256.0], [0.0, 0.0, 1.0]])
    lines = [f"pose solve vs OpenCV SQPnP ({platform.machine()}, "
             f"{time.strftime('%Y-%m-%d %H:%M')}; opencv {cv2.__version__}): f = "
             f"{MAST_F_PX:g} px, 640x512, noise {NOISE_PX} px, ranges {MAST_RANGES_M} m, "
             f"{per_range} geometries x {draws} draws per range, CPU time, {repeats} "
             "interleaved repeats, median"]
    for lname, b in mast_layouts().items():
        rng = np.random.default_rng(20261221)
        fs = env.sample_frames(b, rng, per_range=per_range,
                               envelope=env.Envelope(ranges_m=MAST_RANGES_M),
                               camera_matrix=k, mount=default_mount())
        truth = np.repeat(fs.truth, draws, axis=0)
        rlbl = np.repeat(fs.range_m, draws)
        img = np.repeat(fs.image_px, draws, axis=0)
        img = img + NOISE_PX * rng.standard_normal(img.shape)
        obj = np.ascontiguousarray(b, dtype=float).reshape(-1, 1, 3)
        imgs_cv = [np.ascontiguousarray(uv).reshape(-1, 1, 2) for uv in img]

        def ours(uv, b=b, k=k):
            return solve(uv, b, k)

        def sqpnp_bare(uv, obj=obj, k=k):
            return cv2.solvePnP(obj, uv, k, None, flags=cv2.SOLVEPNP_SQPNP)

        def sqpnp_pose(uv, b=b, k=k):
            return pcv.solve_cv("SQPNP", uv, b, k)

        ours(img[0])
        sqpnp_bare(imgs_cv[0])
        sqpnp_pose(img[0])
        rows = []
        for _ in range(repeats):
            rows.append((_cpu_per_solve(ours, img), _cpu_per_solve(sqpnp_bare, imgs_cv),
                         _cpu_per_solve(sqpnp_pose, img)))
        t_ours, t_bare, t_pose = (statistics.median(r[i] for r in rows) for i in range(3))
        r_bare = statistics.median(r[0] / r[1] for r in rows)
        r_pose = statistics.median(r[0] / r[2] for r in rows)
        bound = crlb(b, k, truth[:, :3], truth[:, 3:], NOISE_PX)
        sp = np.sqrt(np.trace(bound[:, :3, :3], axis1=1, axis2=2))
        sa = np.sqrt(np.trace(bound[:, 3:, 3:], axis1=1, axis2=2))
        acc = []
        for name, fn in (("autoland", ours), ("SQPnP", sqpnp_pose)):
            params = np.full((len(img), 6), np.nan)
            for i, uv in enumerate(img):
                if name == "autoland":
                    fix = fn(uv)
                    if fix.valid:
                        params[i] = fix.params
                else:
                    sol = fn(uv)
                    if sol is not None:
                        params[i] = sol
            ep, ea = errors(params, truth)
            wrong = ~(ep <= 10.0 * sp)
            cells = [np.sqrt(np.mean(ep[(rlbl == r) & ~wrong] ** 2
                                     / sp[(rlbl == r) & ~wrong] ** 2))
                     for r in MAST_RANGES_M]
            att = np.sqrt(np.mean(ea[~wrong] ** 2 / sa[~wrong] ** 2))
            acc.append(f"    {name:9s} pos RMS/CRLB " + " ".join(f"{c:5.3f}" for c in cells)
                       + f"; att {att:5.3f}; wrong {100 * wrong.mean():4.1f} %")
        lines += [f"  {lname}: {len(img)} frames",
                  f"    time per solve: autoland {t_ours * 1e6:6.1f} us, SQPnP call "
                  f"{t_bare * 1e6:6.1f} us, SQPnP + runway pose {t_pose * 1e6:6.1f} us; "
                  f"autoland / SQPnP call {r_bare:4.2f}, autoland / (SQPnP + pose) "
                  f"{r_pose:4.2f}", *acc]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer frames (smoke run)")
    ap.add_argument("--mast", action="store_true",
                    help="only the mast-layout comparison with SQPnP (pose-mast.txt)")
    ap.add_argument("--repeats", type=int, default=7, help="repeats of --mast's timing")
    ap.add_argument("--out", type=Path,
                    default=Path(__file__).resolve().parent / "results" / "pose.txt")
    args = ap.parse_args(argv)
    if args.mast:
        from _results import publish

        per_range, draws = (4, 5) if args.quick else (20, 10)
        publish("pose-mast", mast_comparison(args.repeats, per_range, draws))
        return 0
    geoms, draws = (2, 10) if args.quick else (5, 40)
    lines = [
        "Pose solvers on the same frames (benchmarks/bench_pose.py)",
        f"camera 640x512, f = {K[0, 0]:.1f} px; pixel noise {NOISE_PX} px; "
        f"{geoms} geometries x {draws} noise draws per range; ranges {RANGES_M} m",
        "ratio = RMS error / CRLB of the same frames (correct solutions only); wrong = no "
        "solution or position error > 10x the CRLB sigma",
        "autoland: no prior (own zero approximation). OpenCV: TRUE pose as prior (root choice, "
        "ITERATIVE's guess).",
        f"python {platform.python_version()}, numpy {np.__version__}, "
        f"opencv {__import__('cv2').__version__}, {platform.machine()}",
        "",
    ]
    for lname, b in layouts().items():
        truth, img, rlbl = make_frames(b, geoms, draws, seed=len(lname) * 7 + len(b))
        bound = crlb(b, K, truth[:, :3], truth[:, 3:], NOISE_PX)
        sp = np.sqrt(np.trace(bound[:, :3, :3], axis1=1, axis2=2))
        sa = np.sqrt(np.trace(bound[:, 3:, 3:], axis1=1, axis2=2))
        names = ["autoland 1 step", "autoland 2 steps"] + [
            f"opencv {m}" for m in pcv.METHODS if pcv.applicable(m, b)]
        head = (f"{'solver':18s}" + "".join(f"{f'pos@{r:.0f}':>10s}" for r in RANGES_M)
                + f"{'att (all)':>10s}{'wrong %':>9s}{'us/solve':>10s}")
        lines += [f"== {lname} ({len(b)} beacons"
                  f"{', coplanar' if pcv.is_coplanar(b) else ''}); CRLB pos sigma "
                  + ", ".join(f"{np.median(sp[rlbl == r]):.3g} m @ {r:.0f}" for r in RANGES_M),
                  head]
        for name in names:
            params, dt = run_solver(name, b, truth, img)
            ep, ea = errors(params, truth)
            wrong = ~(ep <= 10.0 * sp)
            cells = []
            for r in RANGES_M:
                s = (rlbl == r) & ~wrong
                cells.append(np.sqrt(np.mean(ep[s] ** 2 / sp[s] ** 2)) if s.any() else np.nan)
            ok = ~wrong
            att = np.sqrt(np.mean(ea[ok] ** 2 / sa[ok] ** 2)) if ok.any() else np.nan
            lines.append(f"{name:18s}" + "".join(f"{c:10.3f}" for c in cells)
                         + f"{att:10.3f}{100 * wrong.mean():9.1f}{dt * 1e6:10.1f}")
            print(lines[-1], file=sys.stderr)
        # Batch throughput of autoland.pose on these frames (repeated to ~10k frames).
        reps = max(1, 10000 // len(img))
        big = np.tile(img, (reps, 1, 1))
        solve_batch(big[:10], b, K)
        t0 = time.perf_counter()
        fix = solve_batch(big, b, K)
        dt = time.perf_counter() - t0
        lines.append(f"{'autoland batch':18s} {len(big)} frames in {dt * 1e3:.0f} ms: "
                     f"{dt / len(big) * 1e6:.1f} us/frame ({len(big) / dt:,.0f} frames/s), "
                     f"valid {100 * fix.valid.mean():.1f} %")
        lines.append("")
    text = "\n".join(lines) + "\n"
    args.out.parent.mkdir(parents=True, exist_ok=True)
    tmp = args.out.with_suffix(".tmp")
    tmp.write_text(text)
    tmp.replace(args.out)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
