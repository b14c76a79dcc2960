"""The navigator's compiled kernels against their Python references (run on demand).

    python benchmarks/bench_nav_kernels.py [--repeats 7]

Per call, CPU time (``time.process_time``), the kernel and the reference interleaved in each
repeat so that machine load falls on both alike; the median over repeats of the mean per call
[µs] and the median of the per-repeat ratios:

* IMU read + INS predict: ``Imu.read_values`` then ``ErrorStateEkf.predict`` (without the
  covariance cycle: its interval is set beyond the run) against
  :func:`autoland.nav._kernels.imu_read_predict` on the same truth samples;
* the covariance flush of the 17-state filter: ``ErrorStateEkf.flush`` against
  :func:`autoland.nav._kernels.covariance_flush` on the same accumulated interval.

Appends to ``benchmarks/results/nav-kernels.txt``.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
from _results import machine_line, publish

from autoland.nav import _kernels as K
from autoland.nav import make_navigator
from autoland.nav.synthetic import SyntheticApproach

FDM_HZ = 120.0
N_CALLS = 2400


def _setup():
    traj = SyntheticApproach.random(np.random.default_rng(1), start_x_m=-1500.0)
    nav = make_navigator("vision-ins", np.random.default_rng(2))
    nav.update(traj.state(0.0))
    kf = nav.estimator.filter
    imu = nav.sensors.imu
    truths = [traj.state(k / FDM_HZ) for k in range(N_CALLS + 1)]
    values = [s.body_rates_rad_s.tolist() + s.specific_force_m_s2.tolist() for s in truths]
    return kf, imu, values


def _python_read_predict(kf, imu, values) -> float:
    kf.covariance_interval_s = 1e9
    dt = 1.0 / FDM_HZ
    t0 = time.process_time()
    for k in range(N_CALLS):
        r = imu.read_values(values[k], values[k + 1], dt)
        kf.predict(dt, r[:3], r[3:])
    return (time.process_time() - t0) / N_CALLS * 1e6


def _kernel_read_predict(kf, imu, values) -> float:
    dt = 1.0 / FDM_HZ
    imu_a = K.imu_array(imu, dt)
    ins = K.ins_array(kf)
    truth = np.array([values[k] + values[k + 1] for k in range(N_CALLS)])
    noise = np.random.default_rng(3).standard_normal((N_CALLS, 12))
    reading = np.empty(6)
    K.imu_read_predict(imu_a, truth[0], noise[0], ins, reading, dt)  # compiled before timing
    t0 = time.process_time()
    for k in range(N_CALLS):
        if K.imu_read_predict(imu_a, truth[k], noise[k], ins, reading, dt) > 1e9:
            K.clear_accumulators(ins)
        if k % 64 == 63:
            K.reorthonormalise(ins)
    return (time.process_time() - t0) / N_CALLS * 1e6


def _flush_pair(kf, n: int = 400) -> tuple[float, float]:
    dt = 1.0 / FDM_HZ
    kf.covariance_interval_s = 1e9
    for _ in range(12):
        kf.predict(dt, [0.01, -0.02, 0.005], [0.3, -0.1, -9.7])
    snap = (kf._pend_dt, list(kf._pend_dv), list(kf._pend_c), kf._pend_qa, kf._pend_qg)
    p0 = kf.kf.P.copy()
    ins = K.ins_array(kf)
    out = np.empty_like(p0)
    K.covariance_flush(p0, ins, kf._q_rate, out)
    t0 = time.process_time()
    for _ in range(n):
        kf._pend_dt, kf._pend_dv, kf._pend_c, kf._pend_qa, kf._pend_qg = \
            snap[0], list(snap[1]), list(snap[2]), snap[3], snap[4]
        kf.kf.P = p0
        kf.flush()
    python = (time.process_time() - t0) / n * 1e6
    t0 = time.process_time()
    for _ in range(n):
        K.covariance_flush(p0, ins, kf._q_rate, out)
    return python, (time.process_time() - t0) / n * 1e6


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    rows = []
    for _ in range(args.repeats):
        kf, imu, values = _setup()
        py = _python_read_predict(kf, imu, values)
        kf, imu, values = _setup()
        kern = _kernel_read_predict(kf, imu, values)
        kf, _, _ = _setup()
        f_py, f_k = _flush_pair(kf)
        rows.append((py, kern, f_py, f_k))
    med = [statistics.median(r[i] for r in rows) for i in range(4)]
    text = (
        f"nav kernels ({machine_line()}), CPU time, {args.repeats} interleaved repeats, median\n"
        f"  IMU read + INS predict: Python {med[0]:6.2f} µs, kernel {med[1]:6.2f} µs, "
        f"speed-up {statistics.median(r[0] / r[1] for r in rows):4.1f}x\n"
        f"  covariance flush (17 states): Python {med[2]:6.2f} µs, kernel {med[3]:6.2f} µs, "
        f"speed-up {statistics.median(r[2] / r[3] for r in rows):4.1f}x\n"
    )
    publish("nav-kernels", text)


if __name__ == "__main__":
    main()
