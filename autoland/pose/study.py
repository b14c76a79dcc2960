"""The paper's claims, measured: zero-approximation error, convergence, efficiency vs the CRLB.

For each range of the approach envelope (:mod:`autoland.pose.envelope`) the study draws
frames (height on and off the glide path, lateral offsets, yaw/pitch/roll perturbations) and
reports

- the zero approximation's position error in % of range (median, 95th percentile, max) and
  its worst attitude error;
- the error after one and after two noiseless Newton steps, and the reduction factor of the
  first step (min and median of e0/e1);
- with i.i.d. Gaussian pixel noise, the RMS position and attitude errors after one and two
  steps divided by the Cramér–Rao bound of the same frames (1.00 = efficient), and after one
  step from a deliberately poor 5 % start (the tracking case with a bad prediction).

"Range" is the camera's distance from the runway-frame origin (the threshold) [m].
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from autoland import frames
from autoland.pose import envelope as env_mod
from autoland.pose.solver import crlb, solve_batch

DEG = np.pi / 180.0
COLUMNS = (
    ("range_m", "range [m]", "{:.0f}"),
    ("frames", "frames", "{:d}"),
    ("zero_med_pct", "zero med [%]", "{:.3f}"),
    ("zero_p95_pct", "zero p95 [%]", "{:.3f}"),
    ("zero_max_pct", "zero max [%]", "{:.3f}"),
    ("zero_att_max_deg", "zero att max [deg]", "{:.3f}"),
    ("step1_max_pct", "1 step max [%]", "{:.2e}"),
    ("factor_min", "e0/e1 min", "{:.0f}"),
    ("factor_med", "e0/e1 med", "{:.0f}"),
    ("step2_max_pct", "2 steps max [%]", "{:.1e}"),
    ("crlb_pos_m", "CRLB pos [m]", "{:.3g}"),
    ("ratio_pos_1", "RMS/CRLB pos 1 step", "{:.3f}"),
    ("ratio_att_1", "RMS/CRLB att 1 step", "{:.3f}"),
    ("ratio_pos_2", "RMS/CRLB pos 2 steps", "{:.3f}"),
    ("ratio_pos_5pct", "RMS/CRLB pos 1 step, 5% start", "{:.2f}"),
    ("invalid_pct", "invalid [%]", "{:.1f}"),
)


@dataclass
class StudyResult:
    """Rows of the study table (one dict per range) and the settings used.

    Parameters
    ----------
    rows : list of dict
        One row per range (errors against the CRLB).
    layout : str
        Constellation name.
    noise_px : float
        Pixel noise σ [px].
    n_beacons : int
        Beacons in the layout [-].
    """

    rows: list[dict]
    layout: str
    noise_px: float
    n_beacons: int

    def table(self) -> str:
        """Fixed-width text table."""
        heads = [h for _, h, _ in COLUMNS]
        cells = [[fmt.format(row[key]) for key, _, fmt in COLUMNS] for row in self.rows]
        widths = [max(len(h), *(len(c[i]) for c in cells)) for i, h in enumerate(heads)]
        lines = ["  ".join(h.rjust(w) for h, w in zip(heads, widths, strict=True))]
        lines += ["  ".join(c.rjust(w) for c, w in zip(cr, widths, strict=True)) for cr in cells]
        return "\n".join(lines)

    def csv(self) -> str:
        keys = [k for k, _, _ in COLUMNS]
        out = [",".join(keys)]
        out += [",".join(str(row[k]) for k in keys) for row in self.rows]
        return "\n".join(out)


def _pos_err(params: np.ndarray, truth: np.ndarray) -> np.ndarray:
    return np.linalg.norm(params[..., :3] - truth[..., :3], axis=-1)


def _att_err(params: np.ndarray, truth: np.ndarray) -> np.ndarray:
    d = (params[..., 3:] - truth[..., 3:] + np.pi) % (2 * np.pi) - np.pi
    return np.linalg.norm(d, axis=-1)


def run_study(
    beacons_m: np.ndarray,
    noise_px: float = 0.3,
    per_range: int = 100,
    trials: int = 20,
    seed: int = 0,
    envelope: env_mod.Envelope | None = None,
    layout_name: str = "",
    *,
    mount: frames.CameraMount,
) -> StudyResult:
    """Run the sweep.

    Parameters
    ----------
    beacons_m : ndarray (n, 3)
        Beacon positions, runway frame [m].
    noise_px : float
        Pixel noise, one sigma per axis [px].
    per_range : int
        Frames per range [-].
    trials : int
        Noise draws per frame [-].
    seed : int
        Seed of the numpy Generator.
    envelope : Envelope, optional
        Approach envelope (ranges, offsets, attitude perturbations).
    layout_name : str
        Label for the output.
    mount : frames.CameraMount
        Camera mount of the airframe (its profile's).
    """
    rng = np.random.default_rng(seed)
    env = envelope or env_mod.Envelope()
    beacons_m = np.asarray(beacons_m, dtype=float)
    fs = env_mod.sample_frames(beacons_m, rng, per_range=per_range, envelope=env, mount=mount)
    k = fs.camera_matrix
    rows = []
    for rng_x in env.ranges_m:
        sel = fs.range_m == rng_x
        m = int(sel.sum())
        if m == 0:
            continue
        truth, img = fs.truth[sel], fs.image_px[sel]
        rr = np.linalg.norm(truth[:, :3], axis=1)
        b0 = solve_batch(img, beacons_m, k, steps=0, noise_px=noise_px)
        b1 = solve_batch(img, beacons_m, k, steps=1, noise_px=noise_px)
        b2 = solve_batch(img, beacons_m, k, steps=2, noise_px=noise_px)
        e0 = _pos_err(b0.params, truth)
        e1 = _pos_err(b1.params, truth)
        e2 = _pos_err(b2.params, truth)
        factor = e0 / np.maximum(e1, 1e-300)
        bound = crlb(beacons_m, k, truth[:, :3], truth[:, 3:], noise_px)
        tr_pos = np.trace(bound[:, :3, :3], axis1=1, axis2=2)
        tr_att = np.trace(bound[:, 3:, 3:], axis1=1, axis2=2)

        # Noise trials: every frame `trials` times.
        t_truth = np.repeat(truth, trials, axis=0)
        t_img = np.repeat(img, trials, axis=0)
        t_img = t_img + noise_px * rng.standard_normal(t_img.shape)
        t_pos, t_att = np.repeat(tr_pos, trials), np.repeat(tr_att, trials)
        n1 = solve_batch(t_img, beacons_m, k, steps=1, noise_px=noise_px)
        n2 = solve_batch(t_img, beacons_m, k, steps=2, noise_px=noise_px)
        # A poor prediction: 5 % of range off in a random direction, 0.5° per axis.
        t_rr = np.linalg.norm(t_truth[:, :3], axis=1)
        dirs = rng.standard_normal((len(t_truth), 3))
        dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
        prior = t_truth.copy()
        prior[:, :3] += 0.05 * t_rr[:, None] * dirs
        prior[:, 3:] += 0.5 * DEG * rng.choice([-1.0, 1.0], size=(len(t_truth), 3))
        n5 = solve_batch(t_img, beacons_m, k, prior=prior, steps=1, noise_px=noise_px)

        def ratio(fix, tr, err, t_truth=t_truth):
            ok = fix.valid
            if not ok.any():
                return float("nan")
            return float(np.sqrt(np.mean(err(fix.params[ok], t_truth[ok]) ** 2 / tr[ok])))

        invalid = 1.0 - np.mean(np.concatenate([b1.valid, n1.valid]))
        rows.append({
            "range_m": float(np.median(rr)),
            "frames": m,
            "zero_med_pct": float(np.median(e0 / rr) * 100),
            "zero_p95_pct": float(np.percentile(e0 / rr, 95) * 100),
            "zero_max_pct": float(np.max(e0 / rr) * 100),
            "zero_att_max_deg": float(np.max(_att_err(b0.params, truth)) / DEG),
            "step1_max_pct": float(np.max(e1 / rr) * 100),
            "factor_min": float(np.min(factor)),
            "factor_med": float(np.median(factor)),
            "step2_max_pct": float(np.max(e2 / rr) * 100),
            "crlb_pos_m": float(np.median(np.sqrt(tr_pos))),
            "ratio_pos_1": ratio(n1, t_pos, _pos_err),
            "ratio_att_1": ratio(n1, t_att, _att_err),
            "ratio_pos_2": ratio(n2, t_pos, _pos_err),
            "ratio_pos_5pct": ratio(n5, t_pos, _pos_err),
            "invalid_pct": float(invalid * 100),
        })
    return StudyResult(rows=rows, layout=layout_name, noise_px=noise_px,
                       n_beacons=len(beacons_m))


def write_outputs(result: StudyResult, out_dir: Path) -> list[Path]:
    """Write ``pose_study.txt``, ``pose_study.csv`` and two PNG plots into ``out_dir``.

    Parameters
    ----------
    result : StudyResult
        The study.
    out_dir : pathlib.Path
        Output folder (created).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir.mkdir(parents=True, exist_ok=True)
    header = (f"Pose study: layout {result.layout} ({result.n_beacons} beacons), pixel noise "
              f"{result.noise_px:g} px; range = distance from the threshold\n")
    paths = [out_dir / "pose_study.txt", out_dir / "pose_study.csv"]
    paths[0].write_text(header + result.table() + "\n")
    paths[1].write_text(result.csv() + "\n")
    rows = result.rows
    r = np.array([row["range_m"] for row in rows])

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for key, label in (("zero_med_pct", "zero approx., median"),
                       ("zero_p95_pct", "zero approx., 95th pct"),
                       ("zero_max_pct", "zero approx., max"),
                       ("step1_max_pct", "after 1 step, max"),
                       ("step2_max_pct", "after 2 steps, max")):
        ax.loglog(r, np.maximum([row[key] for row in rows], 1e-14), "o-", label=label)
    ax.axhline(5.0, color="k", ls=":", lw=1, label="paper: never worse than 5 %")
    ax.set_xlabel("range from threshold [m]")
    ax.set_ylabel("position error [% of range], noise-free")
    ax.set_title(f"Zero approximation and Newton steps ({result.layout})")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    paths.append(out_dir / "pose_convergence.png")
    fig.savefig(paths[-1], dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for key, label in (("ratio_pos_1", "position, 1 step"), ("ratio_att_1", "attitude, 1 step"),
                       ("ratio_pos_2", "position, 2 steps"),
                       ("ratio_pos_5pct", "position, 1 step from a 5 % start")):
        ax.semilogx(r, [row[key] for row in rows], "o-", label=label)
    ax.axhline(1.0, color="k", lw=1)
    ax.set_xlabel("range from threshold [m]")
    ax.set_ylabel("RMS error / CRLB")
    ax.set_title(f"Efficiency at {result.noise_px:g} px noise ({result.layout})")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    paths.append(out_dir / "pose_efficiency.png")
    fig.savefig(paths[-1], dpi=120)
    plt.close(fig)
    return paths
