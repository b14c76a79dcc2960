"""Benchmark of the navigation filter (run on demand, not by pytest).

    /opt/venv/bin/python benchmarks/bench_nav.py [--quick]

Measures, on the synthetic approach (autoland.nav.synthetic) at the loop's 60 Hz:

* ``update(truth)`` per call for each navigator, averaged over a 40 s approach (so GPS at
  5 Hz, barometer and compass at 10 Hz and the 0.1 s covariance cycle are included in
  proportion), beside ``TruthNavigator.update`` (the floor: building a NavEstimate);
* its parts: IMU reading, mechanisation (predict without the covariance cycle), one
  covariance propagation (flush), GPS epoch, barometer, compass, building the estimate;
* ``add_vision_fix`` (6-D update, 25 Hz) while tracking (after 10 s of fixes), for a fix at
  the filter's time and one 1/60 s ahead (the loop's present order), and
  ``predicted_body_pose``;
* baselines in the same process: filterpy's ``ExtendedKalmanFilter.predict`` with the same
  20-state F and Q (what propagating P every tick through filterpy costs) and
  ``ExtendedKalmanFilter.update`` for the 6-D vision fix (``use_filterpy_update=True``).

Each figure is the median over repeats of the mean per call [µs]. Appends to
``benchmarks/results/nav.txt``.
"""

from __future__ import annotations

import argparse
import copy
import platform
import statistics
import time

import numpy as np
from _results import machine_line, publish

from autoland.constellation import load_constellation
from autoland.nav import Measurements, TruthNavigator, make_navigator
from autoland.nav.synthetic import CrlbVisionSource, SyntheticApproach
from autoland.pose.envelope import DEFAULT_CAMERA_MATRIX

RATE = 60.0


def _states(t_end: float):
    traj = SyntheticApproach.random(np.random.default_rng(1), start_x_m=-1500.0)
    return [traj.state(k / RATE) for k in range(int(t_end * RATE) + 1)]


def _median(fn, repeats: int) -> float:
    out = []
    for _ in range(repeats):
        out.append(fn())
    return statistics.median(out)


def _per_call(fn, n: int) -> float:
    t0 = time.perf_counter()
    for _ in range(n):
        fn()
    return (time.perf_counter() - t0) / n * 1e6


def bench_updates(states, repeats: int) -> list[tuple[str, float]]:
    rows = []

    def loop(make):
        def run():
            nav = make()
            nav.update(states[0])
            t0 = time.perf_counter()
            for s in states[1:]:
                nav.update(s)
            return (time.perf_counter() - t0) / (len(states) - 1) * 1e6
        return run

    rows.append(("TruthNavigator.update (floor)", _median(loop(TruthNavigator), repeats)))
    for name in ("gps-ins", "vision-ins", "vision-gps-ins"):
        rows.append((f"{name}.update, 60 Hz, no vision fixes",
                     _median(loop(lambda name=name: make_navigator(
                         name, np.random.default_rng(2))), repeats)))
    return rows


def bench_parts(states, repeats: int) -> list[tuple[str, float]]:
    nav = make_navigator("vision-gps-ins", np.random.default_rng(3))
    for s in states[:600]:
        nav.update(s)
    s = states[600]
    kf = nav.filter
    n = 2000
    rows = []
    imu = copy.deepcopy(nav.imu)
    rows.append(("  IMU reading (6 axes)", _median(lambda: _per_call(
        lambda: imu.read(s, 1 / RATE), n), repeats)))
    g, a = [0.001, 0.02, -0.003], [0.3, 0.1, -9.7]
    f2 = copy.deepcopy(kf)
    f2.covariance_interval_s = 1e18

    def mech():
        f2.predict(1 / RATE, g, a)

    rows.append(("  mechanisation (predict, covariance deferred)",
                 _median(lambda: _per_call(mech, n), repeats)))

    def flush_once():
        f3.predict(1 / RATE, g, a)
        f3.flush()

    f3 = copy.deepcopy(kf)
    f3.covariance_interval_s = 1e18
    rows.append(("  predict + covariance propagation (flush), each",
                 _median(lambda: _per_call(flush_once, n), repeats)))
    # The estimator's parts at s.t_s, each with a fresh sensor reading (its cost included).
    sensors = copy.deepcopy(nav.sensors)
    m = Measurements(s.t_s, airspeed_m_s=s.airspeed_m_s, radio_altitude_m=s.height_agl_m,
                     weight_on_wheels=s.weight_on_wheels)
    for label, call in (
            ("  GPS epoch (position + velocity + tests)",
             lambda e: e._gps_update(s.t_s, sensors.gps.sample(s))),
            ("  barometer update", lambda e: e._baro_update(s.t_s, sensors.baro.sample(s))),
            ("  compass update", lambda e: e._compass_update(s.t_s, sensors.compass.sample(s))),
            ("  building the NavEstimate", lambda e: e._estimate(m))):
        other = copy.deepcopy(nav.estimator)
        rows.append((label, _median(lambda other=other, call=call: _per_call(
            lambda: call(other), n // 4), repeats)))
    return rows


def bench_vision(states, repeats: int) -> list[tuple[str, float]]:
    beacons = load_constellation("paper-3").positions_m
    src = CrlbVisionSource(np.random.default_rng(4), beacons, DEFAULT_CAMERA_MATRIX)
    rows = []
    cases = ((False, 0, "add_vision_fix, lag 0 (lean Joseph update)"),
             (False, 1, "add_vision_fix, fix 1/60 s ahead (extrapolated)"),
             (True, 0, "add_vision_fix, lag 0, filterpy EKF.update (baseline)"))
    warm = [k for k in range(1, 600) if int(k * 25 / RATE) != int((k - 1) * 25 / RATE)]
    wp, wy, wc = src.fixes([states[k] for k in warm])
    for use_fp, ahead, label in cases:
        nav = make_navigator("vision-ins", np.random.default_rng(5), use_filterpy_update=use_fp)
        nav.update(states[0])
        i = 0
        for k in range(1, 600):            # 10 s of tracking at 25 Hz first
            nav.update(states[k])
            if i < len(warm) and warm[i] == k:
                nav.add_vision_fix(states[k].t_s, wp[i], wy[i], wc[i])
                i += 1
        s = states[599 + ahead]
        p, y, c = src.fix(s)
        n = 1000

        def one(nav=nav, p=p, y=y, c=c, s=s):
            other = copy.deepcopy(nav)    # the same prior every time
            p0 = other.filter.kf.P.copy()
            snap = other.filter.snapshot()
            t0 = time.perf_counter()
            for _ in range(20):
                other.add_vision_fix(s.t_s, p, y, c)
                other.filter.kf.P = p0.copy()
                other.filter.restore(snap)
            return (time.perf_counter() - t0) / 20 * 1e6

        rows.append((label, _median(lambda one=one, n=n: statistics.mean(
            one() for _ in range(n // 20)), repeats)))
    nav = make_navigator("vision-ins", np.random.default_rng(6))
    for s in states[:600]:
        nav.update(s)
    rows.append(("predicted_body_pose(t + 40 ms)", _median(lambda: _per_call(
        lambda: nav.predicted_body_pose(nav.filter.t_s + 0.04), 2000), repeats)))
    # With vision at 25 Hz, the loop's average per 60 Hz tick.
    fix_ticks = {k: i for i, k in enumerate(
        k for k in range(1, len(states)) if int(k * 25 / RATE) != int((k - 1) * 25 / RATE))}
    ps, ys, cs = src.fixes([states[k] for k in fix_ticks])

    def loop():
        nav = make_navigator("vision-gps-ins", np.random.default_rng(7))
        nav.update(states[0])
        t0 = time.perf_counter()
        for k in range(1, len(states)):
            nav.update(states[k])
            i = fix_ticks.get(k)
            if i is not None:
                nav.add_vision_fix(states[k].t_s, ps[i], ys[i], cs[i])
        return (time.perf_counter() - t0) / (len(states) - 1) * 1e6

    rows.append(("vision-gps-ins per 60 Hz tick, with 25 Hz fixes", _median(loop, repeats)))
    return rows


def bench_filterpy_predict(repeats: int) -> list[tuple[str, float]]:
    from filterpy.kalman import ExtendedKalmanFilter

    ekf = ExtendedKalmanFilter(dim_x=20, dim_z=6)
    ekf.x = np.zeros(20)
    f = np.eye(20)
    f[0:3, 3:6] = np.eye(3) / RATE            # the INS error model's structure, one tick
    f[3:6, 6:9] = [[0, -9.8 / RATE, 0], [9.8 / RATE, 0, 0], [0, 0, 0]]
    f[3:6, 9:12] = f[6:9, 12:15] = -np.eye(3) / RATE
    ekf.F = f
    ekf.Q = np.eye(20) * 1e-9
    ekf.P = np.eye(20)
    return [("filterpy EKF.predict, 20 states (baseline, per tick)",
             _median(lambda: _per_call(ekf.predict, 5000), repeats))]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats")
    args = ap.parse_args()
    repeats = 3 if args.quick else 7
    states = _states(40.0)
    rows = bench_updates(states, repeats)
    rows.append(("parts (vision-gps-ins, per call):", float("nan")))
    rows += bench_parts(states, repeats)
    rows += bench_vision(states, repeats)
    rows += bench_filterpy_predict(repeats)
    lines = [
        "navigation filter benchmark (benchmarks/bench_nav.py)",
        f"{machine_line()}, python {platform.python_version()}, numpy {np.__version__}",
        f"synthetic approach at 60 Hz, 40 s; median of {repeats} repeats of the mean per call",
    ]
    for label, us in rows:
        lines.append(f"  {label:58s}" + ("" if us != us else f"{us:8.1f} us"))
    publish("nav", "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
