"""Filter navigators in closed form over seeded Monte Carlo runs on synthetic truth.

The truth is :class:`autoland.nav.synthetic.SyntheticApproach` (analytic, kinematically
consistent; no JSBSim); vision fixes are drawn from the pose solver's Cramér–Rao covariance at
the true pose for the paper's three beacons (:class:`CrlbVisionSource`), 25 Hz, except where
the real solver is run end to end. Every run derives its generators from
``SeedSequence(seed)``.

Consistency is judged as in Bar-Shalom, Li & Kirubarajan (2001), §5.4: over M independent
runs the average NEES at one time is χ²(M·n)/M when the filter is consistent, and the average
NIS over N (white) innovations is χ²(N·m)/N; bounds are two-sided χ² quantiles at the stated
probability. The NEES is also checked over the whole run: each run's time-averaged NEES is one
independent number (its samples are correlated in time -- a GPS bias is nearly constant over
an approach -- so they are not χ² with K·n degrees of freedom), and the mean of the M of them
must be within a Student-t interval (99.9 %, M − 1 dof, from their own scatter) of n.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
import pytest
from scipy.stats import chi2
from scipy.stats import t as student_t

from autoland import frames
from autoland.constants import G0
from autoland.constellation import load_constellation
from autoland.nav import ekf as E
from autoland.nav import make_navigator
from autoland.nav.base import NAVIGATORS, NoisyTruthNavigator, TruthNavigator
from autoland.nav.sensors import TACTICAL, ImuSpec
from autoland.nav.synthetic import CrlbVisionSource, SyntheticApproach
from autoland.nav.vision import body_fix_from_camera
from autoland.pose import prior_from_body, solve
from autoland.pose.envelope import DEFAULT_CAMERA_MATRIX
from autoland.sensor.approach import default_mount

BEACONS = load_constellation("paper-3").positions_m
RATE = 60.0  # the loop's controller rate [Hz]
VISION_HZ = 25.0
FILTERS = ("gps-ins", "vision-ins", "vision-gps-ins")
# The tactical IMU without scale-factor errors: the filter's error model is then exact (the
# scale factors are carried by a heuristic process-noise inflation, which makes the filter a
# little conservative -- measured vision NIS 5.93 instead of 6 -- and would blur the NIS test).
EXACT_IMU = ImuSpec("tactical, no scale factor", replace(TACTICAL.gyro, scale_factor=0.0),
                    replace(TACTICAL.accel, scale_factor=0.0))
GATE4 = chi2.ppf(0.9999, 3)  # "inside its own covariance": NEES(position) below this


@dataclass
class Flight:
    nav: object
    t: list = field(default_factory=list)
    err: list = field(default_factory=list)      # (15,) pos, vel, att, b_a, b_g
    cov: list = field(default_factory=list)      # (15, 15)
    est: list = field(default_factory=list)      # NavEstimate at the samples
    vision_ok: dict = field(default_factory=dict)


def _vision_ticks(n_ticks: int, gap=None) -> list[int]:
    ks = [k for k in range(1, n_ticks) if int(k * VISION_HZ / RATE) != int((k - 1) * VISION_HZ
                                                                           / RATE)]
    if gap is not None:
        ks = [k for k in ks if not gap[0] <= k / RATE < gap[1]]
    return ks


def fly(name: str, seed: int, t_end: float, *, start_x_m: float = -1500.0, gap=None,
        sample_every: int = 60, traj_kw=None, hook=None, **options) -> Flight:
    """One seeded approach; samples the errors every ``sample_every`` ticks."""
    r_nav, r_traj, r_vis = (np.random.default_rng(s) for s in np.random.SeedSequence(seed)
                            .spawn(3))
    traj = SyntheticApproach.random(r_traj, start_x_m=start_x_m, **(traj_kw or {}))
    nav = make_navigator(name, r_nav, **options)
    n = int(round(t_end * RATE)) + 1
    states = [traj.state(k / RATE) for k in range(n)]
    fixes = {}
    if nav.use_vision:
        ks = _vision_ticks(n, gap)
        p, a, c = CrlbVisionSource(r_vis, BEACONS, DEFAULT_CAMERA_MATRIX).fixes(
            [states[k] for k in ks])
        fixes = {k: (p[i], a[i], c[i]) for i, k in enumerate(ks)}
    out = Flight(nav)
    for k, s in enumerate(states):
        est = nav.update(s)
        if k in fixes:
            out.vision_ok[k] = nav.add_vision_fix(s.t_s, *fixes[k])
        if hook is not None:
            hook(k, s, est, nav)
        if k % sample_every == 0:
            kf = nav.filter
            bias = nav.imu.bias  # (the scale factor's effective bias is zero with EXACT_IMU)
            out.t.append(s.t_s)
            out.err.append(np.concatenate([
                s.position_m - kf.p, s.velocity_m_s - kf.v,
                E.log_so3(E.c_rb_from_ypr(s.ypr_rad) @ kf.c.T),
                bias[3:] - kf.ba, bias[:3] - kf.bg]))
            out.cov.append(kf.P[:15, :15].copy())
            out.est.append(est)
    return out


def _nees(flights, idx):
    e = np.array([[f.err[k][idx] for k in range(len(f.t))] for f in flights])
    p = np.array([[f.cov[k][np.ix_(idx, idx)] for k in range(len(f.t))] for f in flights])
    return np.einsum("rki,rki->rk", e, np.linalg.solve(p, e[..., None])[..., 0])


def _bounds(dof: int, m: int, prob: float):
    lo, hi = chi2.ppf([(1 - prob) / 2, (1 + prob) / 2], dof * m)
    return lo / m, hi / m


def _check_nees(nees: np.ndarray, dof: int) -> None:
    """nees (runs, times): final time in the 99.9 % χ² interval; run-wise time averages'
    mean within the 99.9 % t interval of dof."""
    m = nees.shape[0]
    lo, hi = _bounds(dof, m, 0.999)
    assert lo <= nees[:, -1].mean() <= hi, (nees[:, -1].mean(), lo, hi)
    per_run = nees.mean(axis=1)
    half = student_t.ppf(0.9995, m - 1) * per_run.std(ddof=1) / math.sqrt(m)
    assert abs(per_run.mean() - dof) <= half, (per_run.mean(), dof, half)


M_RUNS = 16
T_RUN = 30.0


@pytest.fixture(scope="module")
def exact_runs():
    """16 runs × 30 s of each filter navigator with the exact-model IMU."""
    return {name: [fly(name, 100 + r, T_RUN, imu=EXACT_IMU, record_innovations=True)
                   for r in range(M_RUNS)] for name in FILTERS}


ALL15 = np.arange(15)
KIN9 = np.arange(9)


@pytest.mark.slow
@pytest.mark.parametrize("name", FILTERS)
def test_nees_inside_chi2_bounds(exact_runs, name):
    """15-state NEES (position, velocity, attitude, both IMU biases) and position-only NEES
    consistent (see the module docstring), and the per-second run-average never beyond the
    99.99 % χ² interval (a short gross inconsistency, e.g. at initialisation, would be)."""
    for idx in (ALL15, np.arange(3)):
        nees = _nees(exact_runs[name], idx)
        _check_nees(nees, len(idx))
        lo, hi = _bounds(len(idx), M_RUNS, 0.9999)
        avg = nees.mean(axis=0)
        assert np.all((avg >= lo) & (avg <= hi)), avg.round(1)


@pytest.mark.slow
@pytest.mark.parametrize("name", FILTERS)
def test_nis_inside_chi2_bounds(exact_runs, name):
    """Average NIS of every kind of update over all runs inside the 99.9 % interval of
    χ²(N·m)/N (N = 2 400 to 12 000 innovations, so the interval is ±3–10 %)."""
    pooled: dict[str, list] = {}
    for f in exact_runs[name]:
        for _, kind, nis, dof, _ok in f.nav.innovations:
            pooled.setdefault(kind, []).append((nis, dof))
    expect = {"gps-ins": {"gps position", "gps velocity", "baro", "compass"},
              "vision-ins": {"vision", "baro", "compass"},
              "vision-gps-ins": {"gps position", "gps velocity", "baro", "compass", "vision"}}
    assert set(pooled) == expect[name]
    for kind, v in pooled.items():
        a = np.array(v)
        dof = int(a[0, 1])
        lo, hi = _bounds(dof, len(a), 0.999)
        assert lo <= a[:, 0].mean() <= hi, (kind, a[:, 0].mean(), lo, hi)


@pytest.mark.slow
def test_no_false_alarms_without_faults(exact_runs):
    """No GPS exclusion and almost no gated-out updates in 48 fault-free runs: the gates
    pass a consistent measurement with P = 0.9999, so ~3 rejections are expected among the
    ~40 000 updates; 20 allows the clustering of a time-correlated excursion."""
    rejected = total = 0
    for name in FILTERS:
        for f in exact_runs[name]:
            assert not f.nav.gps_excluded, f.nav.events
            for key, n in f.nav.stats.items():
                total += n
                rejected += n if key.endswith("rejected") else 0
    assert total > 40000 and rejected <= 20


@pytest.mark.slow
@pytest.mark.parametrize("name, imu", [("vision-gps-ins", "tactical"), ("gps-ins", "mems")])
def test_nees_with_scale_factors(name, imu):
    """With the IMUs' scale-factor errors (not estimated; carried as inflated process noise)
    the kinematic 9-state NEES is still consistent by the same tests."""
    flights = [fly(name, 200 + r, T_RUN, imu=imu) for r in range(M_RUNS)]
    _check_nees(_nees(flights, KIN9), 9)


# --- GPS faults ------------------------------------------------------------------------------


@pytest.mark.slow
def test_gps_jam_dead_reckons_within_its_covariance():
    """gps-ins jammed from t = 10 s (the tactical IMU, with compass and baro): the horizontal
    error and σ grow (measured RMS 1.9 → 14 m, σ 1.7 → 13 m by t = 60 s; asserted ×3 and ×2),
    the position NEES at the end stays inside the 99.9 % interval of χ²(3·16)/16, GPS is lost
    at the jam's start and never used again, and ``valid`` follows the protection levels
    (HAL 40 m is crossed at t ≈ 45–60 s)."""
    jam = {"gps_fault": "jam", "start": {"time_s": 10.0}}
    flights = []
    for r in range(M_RUNS):
        seen = []

        def hook(k, s, est, nav, seen=seen):
            cfg = nav.config
            assert est.valid == (est.hpl_m <= cfg.hal_m and est.vpl_m <= cfg.val_m)
            assert est.integrity_m == max(est.hpl_m, est.vpl_m)
            if k == 10 * 60 + 1:
                seen.append(dict(nav.stats))

        f = fly("gps-ins", 300 + r, 60.0, start_x_m=-1600.0, faults=jam, hook=hook,
                sample_every=600)
        assert (10.0, "GPS lost: no fix") in f.nav.events
        assert seen[0]["gps position accepted"] == f.nav.stats["gps position accepted"]
        flights.append(f)
    i_jam, i_end = 1, -1
    h_err = np.array([[math.hypot(f.err[i][0], f.err[i][2]) for i in (i_jam, i_end)]
                      for f in flights])
    h_sig = np.array([[math.sqrt(f.cov[i][0, 0] + f.cov[i][2, 2]) for i in (i_jam, i_end)]
                      for f in flights])
    rms = np.sqrt((h_err**2).mean(axis=0))
    assert rms[1] > 3.0 * rms[0] and np.all(h_sig[:, 1] > 2.0 * h_sig[:, 0])
    nees = _nees(flights, np.arange(3))[:, i_end].mean()
    lo, hi = _bounds(3, M_RUNS, 0.999)
    assert lo <= nees <= hi
    assert sum(not f.est[-1].valid for f in flights) >= M_RUNS // 2


SPOOF_T = 12.0


def _spoof(direction: str, consistent: bool, seed: int, name: str = "vision-gps-ins"):
    fault = {"gps_fault": "spoof", "start": {"time_s": SPOOF_T}, "rate_m_s": 2.0,
             "direction": direction, "velocity_consistent": consistent}
    worst = [0.0]
    gps_used_after = []

    def hook(k, s, est, nav):
        if s.t_s >= SPOOF_T:
            kf = nav.filter
            e = s.position_m - kf.p
            worst[0] = max(worst[0], float(e @ np.linalg.solve(kf.position_covariance(), e)))
            if nav.gps_excluded and not gps_used_after:
                gps_used_after.append(nav.stats.get("gps position accepted", 0))

    f = fly(name, seed, 25.0, faults=fault, hook=hook, sample_every=10**6)
    return f.nav, worst[0], gps_used_after


@pytest.mark.slow
@pytest.mark.parametrize("direction, consistent, limit_s", [
    ("lateral", False, 3.0), ("along", False, 3.0), ("up", False, 3.0), ("lateral", True, 0.5)])
def test_gps_spoofing_is_detected_and_excluded(direction, consistent, limit_s):
    """A 2 m/s walking offset, with vision fixes present. Position-only spoofing (true
    velocity) shows as a growing mean of the position innovations: the 10-fix (2 s) window
    test at P_fa = 1e-6 fires within 3 s (measured 1.2–2.2 s); a Doppler-consistent spoofer's
    2 m/s velocity step is 20σ of the GPS velocity noise and is caught by the second fix
    (0.5 s allowed; measured 0.2 s). Meanwhile the estimate never leaves its own
    covariance (position NEES below χ²₃(0.9999) = 21.1) and GPS is not used afterwards."""
    for seed in range(400, 406):
        nav, worst, used = _spoof(direction, consistent, seed)
        assert nav.gps_excluded, nav.events
        assert 0.0 < nav.gps_excluded_s - SPOOF_T <= limit_s, nav.events
        assert any("spoofing detected" in text for _, text in nav.events)
        assert worst < GATE4
        assert used and used[0] == nav.stats["gps position accepted"]


# --- vision ----------------------------------------------------------------------------------


@pytest.mark.slow
def test_vision_ins_converges_to_sub_metre_with_the_real_solver():
    """GPS denied, a 20 m / 10 m (horizontal / vertical) 1-σ initial error; beacons projected
    through the default mount (1.5 m lever arm, 4° down), 0.3 px noise, solved by the pose
    solver from the navigator's prediction (from the image alone while the prediction is too
    far off for one Newton step to pass the solver's residual test), covariance carried to
    the body by
    body_fix_from_camera; 25 Hz from X = −900 m. Over the last 5 s (X ≈ −370 … −270 m):
    RMS position error and the filter's σ per axis below 1 m (the brief's requirement;
    measured per-axis RMS ≤ 0.25 m, σ ≤ 0.26 m along the approach, 0.05 m across)."""
    k_cam, mount = DEFAULT_CAMERA_MATRIX, default_mount()
    for seed in (500, 501):
        r_nav, r_traj, r_px = (np.random.default_rng(s) for s in np.random.SeedSequence(seed)
                               .spawn(3))
        traj = SyntheticApproach.random(r_traj, start_x_m=-900.0, roll_rad=math.radians(5.0),
                                        yaw_rad=math.radians(2.0))
        nav = make_navigator("vision-ins", r_nav, initial_position_sigma_m=(20.0, 10.0, 20.0))
        errs, used = [], 0
        for k in range(30 * 60 + 1):
            s = traj.state(k / RATE)
            nav.update(s)
            if k in _VTICKS:
                pose = frames.camera_pose_from_body(s.position_m, s.ypr_rad, mount)
                uv, _ = frames.project_points(BEACONS, pose, k_cam)
                uv = uv + 0.3 * r_px.standard_normal(uv.shape)
                pp, ya, _ = nav.predicted_body_pose(s.t_s)
                fix = solve(uv, BEACONS, k_cam, prior=prior_from_body(pp, ya, mount),
                            mount=mount)
                if not fix.valid:  # prior too far off for one Newton step: image-only start
                    fix = solve(uv, BEACONS, k_cam, mount=mount)
                if fix.valid:
                    used += nav.add_vision_fix(s.t_s, *body_fix_from_camera(
                        fix.position_m, fix.ypr_rad, fix.covariance, mount))
            if s.t_s >= 25.0:
                errs.append(s.position_m - nav.filter.p)
        assert used >= 0.99 * len(_VTICKS)
        assert np.sqrt(np.mean(np.square(errs), axis=0)).max() < 1.0
        assert np.sqrt(np.diag(nav.filter.P)[:3]).max() < 1.0


_VTICKS = set(_vision_ticks(30 * 60 + 1))


def test_a_first_fix_far_more_precise_than_the_prior_is_iterated():
    """The first fix after a compass-only yaw (1.5° 1-σ) with 0.01 px beacons (the loop's
    centroid floor is 0.005 px): the yaw innovation is ~100σ of the fix and one EKF
    linearisation leaves the pose inconsistent (measured: mean pose NEES 42 over 40 runs); the
    iterated update must bring the mean of the posterior pose NEES inside the 99.9 % interval
    of χ²(6·40)/40 (measured 6.06)."""
    nees = []
    for seed in range(40):
        r_nav, r_traj, r_vis = (np.random.default_rng(s) for s in np.random.SeedSequence(
            900 + seed).spawn(3))
        traj = SyntheticApproach.random(r_traj, start_x_m=-1500.0)
        nav = make_navigator("vision-ins", r_nav)
        src = CrlbVisionSource(r_vis, BEACONS, DEFAULT_CAMERA_MATRIX, noise_px=0.01)
        nav.update(traj.state(0.0))
        s = traj.state(1.0 / RATE)
        nav.update(s)
        assert nav.add_vision_fix(s.t_s, *src.fix(s))
        pred, h = nav.predict_measurement("vision")
        e = np.concatenate([s.position_m - pred[:3], frames.wrap_angle(s.ypr_rad - pred[3:])])
        nees.append(e @ np.linalg.solve(h @ nav.filter.P @ h.T, e))
    lo, hi = _bounds(6, 40, 0.999)
    assert lo <= np.mean(nees) <= hi, np.mean(nees)


@pytest.mark.slow
def test_beacons_lost_for_two_seconds_coast_and_reacquire():
    """No fixes for 2 s (t = 20–22 s): vision is declared lost after 0.5 s, every position σ
    grows over the gap (the INS coasting: measured ×1.25 along, ×1.5 across), the error at the
    gap's end is inside the covariance (NEES < χ²₃(0.9999)), the first fix after the gap is
    accepted ("vision reacquired"), and 1 s later σ has shrunk again."""
    for seed in range(600, 605):
        snaps = {}

        def hook(k, s, est, nav, snaps=snaps):
            if k in (20 * 60 - 1, 22 * 60 - 1, 23 * 60):
                kf = nav.filter
                snaps[k] = (np.sqrt(np.diag(kf.P)[:3]), s.position_m - kf.p, kf.P[:3, :3])

        f = fly("vision-ins", seed, 30.0, start_x_m=-900.0, gap=(20.0, 22.0), hook=hook,
                sample_every=10**6)
        s0, s1, s2 = snaps[20 * 60 - 1], snaps[22 * 60 - 1], snaps[23 * 60]
        assert np.all(s1[0] > 1.1 * s0[0])
        assert s1[1] @ np.linalg.solve(s1[2], s1[1]) < GATE4
        assert np.all(s2[0] < s1[0])
        first_after = min(k for k in f.vision_ok if k >= 22 * 60)
        assert f.vision_ok[first_after]
        texts = [(round(t, 2), text) for t, text in f.nav.events]
        assert any(text.startswith("vision lost") and 20.4 < t < 20.6 for t, text in texts)
        assert (round(first_after / RATE, 2), "vision reacquired") in texts


def _settled(name="vision-gps-ins", seed=700, t_end=3.0):
    traj = SyntheticApproach()
    nav = make_navigator(name, np.random.default_rng(seed))
    s = None
    for k in range(int(t_end * RATE) + 1):
        s = traj.state(k / RATE)
        nav.update(s)
    return nav, s, traj


GOOD_COV = np.diag([4.0, 1.0, 1.0, 1e-6, 1e-6, 1e-6])


@pytest.mark.parametrize("args", [
    ("t", [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], GOOD_COV),                       # bad time
    (None, [np.nan, 0.0, 0.0], [0.0, 0.0, 0.0], GOOD_COV),                   # NaN position
    (None, None, [0.0, np.inf, 0.0], GOOD_COV),                              # inf angle
    (None, None, None, np.diag([4.0, 1.0, -1.0, 1e-6, 1e-6, 1e-6])),         # not PSD
    (None, None, None, GOOD_COV + np.triu(np.full((6, 6), 0.5), 1)),          # asymmetric
    (None, None, None, np.ones((6, 6))),                                      # singular
    (None, None, None, np.zeros((6, 6))),                                     # zero
    (None, None, None, np.eye(5)),                                            # wrong shape
    (None, [0.0, 0.0], None, GOOD_COV),                                       # wrong shape
    (None, None, None, "diag"),                                               # not numbers
    (None, None, None, np.full((6, 6), np.nan)),                              # NaN covariance
    (-5.0, None, None, GOOD_COV),                                             # 5 s stale
])
def test_bad_vision_inputs_are_rejected_without_exception(args):
    nav, s, _ = _settled()
    t, p, a, c = args
    t = s.t_s if t is None else (s.t_s + t if isinstance(t, float) else t)
    p = s.position_m if p is None else p
    a = s.ypr_rad if a is None else a
    before = (nav.filter.p, nav.filter.P.copy())
    assert nav.add_vision_fix(t, p, a, c) is False
    np.testing.assert_array_equal(nav.filter.p, before[0])
    np.testing.assert_array_equal(nav.filter.P, before[1])
    assert nav.add_vision_fix(s.t_s, s.position_m, s.ypr_rad, GOOD_COV)  # still works


def test_a_gated_out_fix_far_from_the_prediction():
    """A fix 100 m off (≫ √(χ²₆ gate)·σ) is refused and leaves the filter untouched."""
    nav, s, _ = _settled()
    p_before = nav.filter.p
    assert not nav.add_vision_fix(s.t_s, s.position_m + [100.0, 0, 0], s.ypr_rad, GOOD_COV)
    np.testing.assert_array_equal(nav.filter.p, p_before)
    assert nav.stats["vision rejected"] == 1


def test_persistent_gating_reinitialises_the_pose_from_vision():
    """A filter knocked 200 m off while claiming metres: the first 24 good fixes are gated
    out, the 25th re-initialises position and attitude from the fix (an event), and the
    following fixes are accepted with the error back to the fix's accuracy (2σ of 2 m)."""
    nav, s, traj = _settled("vision-ins")
    nav.filter.p = nav.filter.p + np.array([200.0, 0.0, 0.0])
    results = []
    for _ in range(30):
        s = traj.state(s.t_s + 1.0 / RATE)
        nav.update(s)
        results.append(nav.add_vision_fix(s.t_s, s.position_m, s.ypr_rad, GOOD_COV))
    assert results[:24] == [False] * 24 and all(results[24:])
    assert any("re-initialised" in text for _, text in nav.events)
    assert np.linalg.norm(nav.filter.p - s.position_m) < 4.0


def test_latency_is_compensated():
    """A fix valid 0.2 s before the filter's time (the aircraft moved 4 m since) is used as
    of its own time: the innovation is the fix error, not the 4 m of motion -- with a fix
    exact at its time the estimate stays within its σ of the truth."""
    nav, s, traj = _settled("vision-ins", t_end=5.0)
    s_old = traj.state(s.t_s - 0.2)
    kf = nav.filter
    tight = np.diag([0.01, 0.01, 0.01, 1e-8, 1e-8, 1e-8])
    assert nav.add_vision_fix(s_old.t_s, s_old.position_m, s_old.ypr_rad, tight)
    sig = np.sqrt(np.diag(kf.P)[:3])
    assert np.all(np.abs(kf.p - s.position_m) < 4 * sig + 0.05)


@pytest.mark.slow
def test_fixes_from_the_next_tick_are_extrapolated():
    """The loop hands over a fix for the truth it is about to pass to ``update`` (1/60 s
    ahead of the filter). With precise fixes (0.02 px) and a brisk pitch oscillation (±5°,
    3 s) every such fix is used and the vision NIS stays at or below its χ² mean: the
    extrapolation's unmodelled angular acceleration is covered by the rate-change term added
    to R (conservative here: measured mean NIS 4.75 with it, 5.94 without), so the mean must
    lie between 0.7·6 and the 99.9 % upper bound."""
    nis, used, total = [], 0, 0
    for seed in range(3):
        r_nav, r_traj, r_vis = (np.random.default_rng(s) for s in np.random.SeedSequence(
            seed).spawn(3))
        traj = SyntheticApproach.random(r_traj, start_x_m=-1200.0, pitch_rad=math.radians(5.0),
                                        pitch_period_s=3.0)
        nav = make_navigator("vision-ins", r_nav, record_innovations=True)
        src = CrlbVisionSource(r_vis, BEACONS, DEFAULT_CAMERA_MATRIX, noise_px=0.02)
        nav.update(traj.state(0.0))
        for k in range(1, 20 * 60):
            s = traj.state(k / RATE)
            if k in _VTICKS:
                used += nav.add_vision_fix(s.t_s, *src.fix(s))   # before update(s)
                total += 1
            nav.update(s)
        nis += [v for _, kind, v, _, _ in nav.innovations if kind == "vision"]
    assert used >= 0.999 * total
    _, hi = _bounds(6, len(nis), 0.999)
    assert 0.7 * 6 <= np.mean(nis) <= hi, np.mean(nis)


def test_predicted_body_pose():
    """The prediction for the next camera frame is the estimate carried forward by the
    estimated velocity and rates; its covariance is symmetric positive definite and the
    truth at that time lies inside it (NEES of the 6 pose parameters < χ²₆(0.9999))."""
    nav, s, traj = _settled("vision-ins", t_end=5.0)
    p0, a0, c0 = nav.predicted_body_pose()
    np.testing.assert_allclose(p0, nav.filter.p)
    np.testing.assert_allclose(a0, nav.filter.ypr_rad)
    t1 = s.t_s + 0.04
    p1, a1, c1 = nav.predicted_body_pose(t1)
    np.testing.assert_allclose(p1, p0 + 0.04 * nav.filter.v, atol=1e-12)
    np.testing.assert_allclose(c1, c1.T)
    assert np.all(np.linalg.eigvalsh(c1) > 0)
    truth = traj.state(t1)
    e = np.concatenate([truth.position_m - p1, frames.wrap_angle(truth.ypr_rad - a1)])
    assert e @ np.linalg.solve(c1, e) < chi2.ppf(0.9999, 6)


# --- construction ----------------------------------------------------------------------------


def test_make_navigator_names_options_and_the_unchanged_ones():
    assert NAVIGATORS == ("truth", "noisy", *FILTERS)
    s = SyntheticApproach().state(0.0)
    assert isinstance(make_navigator("truth", np.random.default_rng(0)), TruthNavigator)
    a = make_navigator("noisy", np.random.default_rng(5)).update(s)
    b = NoisyTruthNavigator(np.random.default_rng(5)).update(s)
    np.testing.assert_array_equal(a.position_m, b.position_m)
    assert math.isnan(a.hpl_m)
    make_navigator("truth", np.random.default_rng(0), faults={"gps_fault": "jam",
                                                               "start": {"time_s": 1}})
    with pytest.raises(ValueError, match="unknown navigator"):
        make_navigator("ins", np.random.default_rng(0))
    with pytest.raises(ValueError, match="imu_grade"):
        make_navigator("gps-ins", np.random.default_rng(0), imu_grade="mems")
    with pytest.raises(ValueError, match="start"):
        make_navigator("gps-ins", np.random.default_rng(0), faults={"gps_fault": "jam"})
    with pytest.raises(ValueError, match="hal_m"):
        make_navigator("gps-ins", np.random.default_rng(0), hal_m=-1.0)
    for name in FILTERS:
        nav = make_navigator(name, np.random.default_rng(1))
        assert nav.name == name and nav.events == []
        est = nav.update(s)
        assert est.valid and est.integrity_m > 0 and nav.events[0][0] == 0.0
        assert nav.add_vision_fix(0.0, s.position_m, s.ypr_rad, GOOD_COV) is (name != "gps-ins")


def test_same_seed_same_run():
    a = fly("vision-gps-ins", 42, 3.0, sample_every=30)
    b = fly("vision-gps-ins", 42, 3.0, sample_every=30)
    np.testing.assert_array_equal(np.array(a.err), np.array(b.err))


def test_estimate_outputs_come_from_the_sensors():
    """Body rates are gyro − bias estimate, the load factor −f_z/g from the accelerometers,
    airspeed from the air-data model and height AGL from the radio altimeter below 80 m
    (blended over 80–100 m, filter height above): all within their sensors' 5σ of truth."""
    nav, s, traj = _settled("gps-ins", t_end=2.0)
    est = nav.update(traj.state(s.t_s + 1 / RATE))
    truth = traj.state(s.t_s + 1 / RATE)
    sig_w = TACTICAL.gyro.noise_density * math.sqrt(RATE)
    assert np.all(np.abs(est.body_rates_rad_s - truth.body_rates_rad_s) < 5 * sig_w + 0.01)
    nz_true = -truth.specific_force_m_s2[2] / G0
    assert abs(est.normal_load_factor - nz_true) < 0.01
    assert abs(est.airspeed_m_s - truth.airspeed_m_s) < 5 * math.hypot(0.3, 0.3)
    low = SyntheticApproach(start_x_m=-600.0)  # ~31 m high
    nav2 = make_navigator("gps-ins", np.random.default_rng(3))
    for k in range(61):
        t = low.state(k / RATE)
        est = nav2.update(t)
    assert abs(est.height_agl_m - t.height_agl_m) < 5 * 0.01 * t.height_agl_m


def test_inertial_feed_at_the_fdm_rate_sees_what_a_tick_rate_read_aliases():
    """The loop feeds the IMU every 120 Hz FDM step (`feed_inertial`), not only at the 60 Hz
    controller ticks. A vibration at the 60 Hz Nyquist frequency of the ticks (gear chatter:
    +a, -a on alternate FDM steps) averages to zero over each step pair, but read at the ticks
    alone it is always +a: a bias a that the INS integrates into velocity at a m/s² per second
    (this stopped a vision-INS rollout from ever seeing the aircraft stop). Over 10 s of
    dead reckoning on an 0.5 m/s² chatter the tick-only filter must be off by metres per
    second (a t = 5 m/s), while the fed one must match the same filter without chatter (same
    seed, so the same IMU noise and initial errors) to within the chatter's own velocity
    ripple, a/(2 x 120 Hz) = 2 mm/s, with margin: 1 cm/s."""
    traj = SyntheticApproach(start_x_m=-1500.0)

    def final_velocity_error(chatter: float, feed: bool) -> float:
        # (the synthetic truth is smooth: the trapezoid, end weight 0.5, integrates it)
        nav = make_navigator("vision-ins", np.random.default_rng(3), imu_gyro_end_weight=0.5)
        assert nav.wants_inertial

        def truth(k):  # the truth at the end of the k-th 120 Hz FDM step
            s = traj.state(k / 120.0)
            f = s.specific_force_m_s2.copy()
            f[0] += chatter * (-1.0) ** k
            return replace(s, specific_force_m_s2=f)

        nav.update(truth(0))
        for k in range(1, 1201):
            s = truth(k)
            if feed:
                values = s.body_rates_rad_s.tolist() + s.specific_force_m_s2.tolist()
                nav.feed_inertial(s.t_s, values)
            if k % 2 == 0:
                est = nav.update(s)
        return est.velocity_m_s - s.velocity_m_s

    baseline = final_velocity_error(0.0, True)
    fed = final_velocity_error(0.5, True)
    tick_only = final_velocity_error(0.5, False)
    assert np.linalg.norm(tick_only - baseline) > 2.0, (tick_only, baseline)
    assert np.linalg.norm(fed - baseline) < 0.01, (fed, baseline)
