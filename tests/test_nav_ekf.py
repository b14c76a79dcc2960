"""Error-state EKF pieces: rotations, Jacobians, the transition matrix, the update, the
mechanisation, and the synthetic truth the filter tests fly.

Deterministic checks against finite differences and against filterpy; each tolerance says
where it comes from.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from autoland import frames
from autoland.constants import G0
from autoland.nav import ekf as E
from autoland.nav import make_navigator
from autoland.nav.sensors import Imu, ImuSpec, InertialSensorSpec
from autoland.nav.synthetic import SyntheticApproach

ZERO = InertialSensorSpec(0.0, 0.0, 0.0, 100.0, 0.0)
PERFECT = ImuSpec("perfect", ZERO, ZERO)
NO_NOISE = E.ProcessNoise(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


def test_rotations_agree_with_frames():
    """c_rb_from_ypr is frames.body_from_runway transposed; ypr_from_c_rb inverts it; Exp and
    Log are inverse (round-off only: 1e-12)."""
    rng = np.random.default_rng(0)
    for _ in range(50):
        ypr = rng.uniform([-3, -1.2, -3], [3, 1.2, 3])
        c = E.c_rb_from_ypr(ypr)
        np.testing.assert_allclose(c, frames.body_from_runway(*ypr).T, atol=1e-12)
        np.testing.assert_allclose(E.ypr_from_c_rb(c), ypr, atol=1e-12)
        phi = rng.normal(0, 1, 3)
        phi *= rng.uniform(0, 3) / np.linalg.norm(phi)
        np.testing.assert_allclose(E.log_so3(E.exp_so3(phi)), phi, atol=1e-9)
        np.testing.assert_allclose(E.exp_so3(phi) @ E.exp_so3(-phi), np.eye(3), atol=1e-12)


def test_euler_jacobian_matches_finite_differences():
    """∂ypr/∂δθ against central differences of ypr(Exp(δθ) C) with h = 1e-6 (truncation
    ~h² ≈ 1e-12, round-off ~1e-16/h = 1e-10): 1e-7 is far above both."""
    rng = np.random.default_rng(1)
    for _ in range(30):
        ypr = rng.uniform([-3, -1.2, -3], [3, 1.2, 3])
        c = E.c_rb_from_ypr(ypr)
        num = np.empty((3, 3))
        for j in range(3):
            d = np.zeros(3)
            d[j] = 1e-6
            up = E.ypr_from_c_rb(E.exp_so3(d) @ c)
            dn = E.ypr_from_c_rb(E.exp_so3(-d) @ c)
            num[:, j] = frames.wrap_angle(up - dn) / 2e-6
        np.testing.assert_allclose(E.ypr_jacobian(ypr), num, atol=1e-7)


def _readings(traj, t0, n, dt, rng):
    out, prev = [], traj.state(t0)
    for k in range(1, n + 1):
        s = traj.state(t0 + k * dt)
        w = 0.5 * (prev.body_rates_rad_s + s.body_rates_rad_s) + rng.normal(0, 1e-3, 3)
        f = 0.5 * (prev.specific_force_m_s2 + s.specific_force_m_s2) + rng.normal(0, 1e-2, 3)
        out.append((w, f))
        prev = s
    return out


def test_transition_matrix_is_the_linearised_mechanisation():
    """Φ over one covariance interval (0.1 s) against the Jacobian of the nominal
    mechanisation itself (central differences of the propagated state w.r.t. an injected
    error, h = 1e-5). Φ = I + S + ½S² is second order; the largest neglected term is the
    third-order position ← gyro-bias block, T³|f|/6 = 1.6e-3 at T = 0.1 s, so the bound is
    1.5 × that. A sign error in any block would be off by the block's size (0.1–1)."""
    traj = SyntheticApproach(roll_rad=0.3)
    s0 = traj.state(3.0)
    dt, n_steps = 1.0 / 60.0, 6
    reads = _readings(traj, 3.0, n_steps, dt, np.random.default_rng(2))

    def run(dx=None):
        kf = E.ErrorStateEkf(0.0, s0.position_m, s0.velocity_m_s, E.c_rb_from_ypr(s0.ypr_rad),
                             np.eye(E.N_BASE), NO_NOISE, covariance_interval_s=1e9)
        if dx is not None:
            kf.inject(dx)
        for w, f in reads:
            kf.predict(dt, w, f)
        return kf

    ref = run()
    phi = ref.transition_matrix()

    def diff(kf):
        return np.concatenate([kf.p - ref.p, kf.v - ref.v, E.log_so3(kf.c @ ref.c.T),
                               kf.ba - ref.ba, kf.bg - ref.bg,
                               [kf.b_baro - ref.b_baro, kf.b_mag - ref.b_mag]])

    jac = np.empty((E.N_BASE, E.N_BASE))
    h = 1e-5
    for j in range(E.N_BASE):
        d = np.zeros(E.N_BASE)
        d[j] = h
        jac[:, j] = (diff(run(d)) - diff(run(-d))) / (2 * h)
    t = n_steps * dt
    assert np.abs(jac - phi).max() < 1.5 * t**3 * 9.81 / 6
    # The blocks are really there (not all zero): δv ← δθ is −[f×]T with |f| ≈ g.
    assert np.abs(phi[3:6, 6:9]).max() > 0.5 * 9.81 * t


def test_lean_update_equals_filterpy_update():
    """The lean Joseph-form update and filterpy's ExtendedKalmanFilter.update give the same
    covariance and state (both are the same formula; round-off: 1e-12 relative)."""
    traj = SyntheticApproach()
    outs = []
    for use_fp in (False, True):
        nav = make_navigator("vision-gps-ins", np.random.default_rng(3),
                             use_filterpy_update=use_fp)
        for k in range(0, 121):
            s = traj.state(k / 60.0)
            nav.update(s)
            if k % 3 == 0:
                nav.add_vision_fix(s.t_s, s.position_m + 0.5, s.ypr_rad + 1e-3,
                                   np.diag([4.0, 1.0, 1.0, 1e-6, 1e-6, 1e-6]))
        outs.append((nav.filter.P.copy(), nav.filter.p, nav.filter.c, nav.filter.bg))
    for a, b in zip(outs[0], outs[1], strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-12 * np.abs(b).max())


def _dead_reckon(traj, rate_hz, t_end=40.0):
    s0 = traj.state(0.0)
    kf = E.ErrorStateEkf(0.0, s0.position_m, s0.velocity_m_s, E.c_rb_from_ypr(s0.ypr_rad),
                         np.eye(E.N_BASE), NO_NOISE)
    imu = Imu(np.random.default_rng(0), PERFECT)
    imu.reset(s0)
    n = int(round(t_end * rate_hz))
    for k in range(1, n + 1):
        s = traj.state(k / rate_hz)
        r = imu.read(s, 1.0 / rate_hz)
        kf.predict(1.0 / rate_hz, r[:3], r[3:])
    return np.linalg.norm(s.position_m - kf.p)


def test_mechanisation_is_second_order_accurate():
    """With a perfect IMU the INS follows the synthetic truth: 40 s of the default approach
    at 60 Hz drifts < 1 cm (measured 4 mm), and doubling the rate divides the drift by ~4
    (second order: the trapezoid rules; 3–5 allows for the higher-order remainder)."""
    traj = SyntheticApproach()
    e60, e120 = _dead_reckon(traj, 60.0), _dead_reckon(traj, 120.0)
    assert e60 < 0.01
    assert 3.0 < e60 / e120 < 5.0


def test_imu_sub_stepping_reduces_the_drift():
    """imu_rate_hz = 240 at 60 Hz calls sub-steps with the truth interpolated between calls;
    on a hard-manoeuvring approach (roll ±29° every 4 s) the perfect-IMU drift over 40 s
    drops (measured 0.17 → 0.06 m; asserted: below 0.6 of the 60 Hz figure)."""
    traj = SyntheticApproach(roll_period_s=4.0, roll_rad=0.5, pitch_period_s=3.0)
    errs = []
    for rate in (60.0, 240.0):
        nav = make_navigator("vision-ins", np.random.default_rng(0), imu=PERFECT,
                             imu_rate_hz=rate)
        s0 = traj.state(0.0)
        nav.update(s0)
        kf = nav.filter
        kf.p, kf.v, kf.c = s0.position_m, s0.velocity_m_s, E.c_rb_from_ypr(s0.ypr_rad)
        for k in range(1, 40 * 60 + 1):
            s = traj.state(k / 60.0)
            m = nav.sensors.sense(s)            # the INS alone: the IMU readings only
            nav.estimator.update(replace(m, gps=None, baro_m=None, compass_rad=None))
        errs.append(np.linalg.norm(s.position_m - kf.p))
    assert errs[1] < 0.6 * errs[0]


@pytest.mark.parametrize("t", [0.0, 7.3, 21.9])
def test_synthetic_truth_is_kinematically_consistent(t):
    """Central differences (h = 1e-3 s; truncation ~h²·|x'''| ≈ 1e-6 relative) of the
    synthetic truth: velocity = ṗ, specific force = C_br (v̇ − g), body rates from
    C_rbᵀ Ċ_rb."""
    traj = SyntheticApproach.random(np.random.default_rng(4))
    h = 1e-3
    sm, s0, sp = traj.state(t - h), traj.state(t), traj.state(t + h)
    np.testing.assert_allclose((sp.position_m - sm.position_m) / (2 * h), s0.velocity_m_s,
                               atol=1e-5)
    acc = (sp.velocity_m_s - sm.velocity_m_s) / (2 * h)
    f = frames.body_from_runway(*s0.ypr_rad) @ (acc - np.array([0.0, -G0, 0.0]))
    np.testing.assert_allclose(f, s0.specific_force_m_s2, atol=1e-5)
    cm, cp = E.c_rb_from_ypr(sm.ypr_rad), E.c_rb_from_ypr(sp.ypr_rad)
    w = E.log_so3(cm.T @ cp) / (2 * h)
    np.testing.assert_allclose(w, s0.body_rates_rad_s, atol=1e-6)
    assert math.isclose(s0.height_agl_m, s0.position_m[1])


@pytest.mark.parametrize("kind, lag", [("gps position", 0.0), ("gps velocity", 0.0),
                                       ("baro", 0.0), ("compass", 0.0), ("vision", 0.0),
                                       ("vision", 0.1)])
def test_measurement_jacobians_match_finite_differences(kind, lag):
    """Every update's Jacobian against central differences of its predicted measurement
    under an injected error (h = 1e-6; the models are smooth, truncation ~h² · O(1) and
    round-off ~1e-16·|h(x)|/h ≈ 1e-7 for positions of ~1 km: 1e-5 absolute bounds both).
    The attitude is steep (yaw 50°, pitch 15°, roll up to 30°) so that the Euler coupling
    terms (tanθ, 1/cosθ) are not negligible."""
    import copy

    traj = SyntheticApproach(yaw0_rad=math.radians(50.0), pitch0_rad=math.radians(15.0),
                             roll_rad=math.radians(30.0))
    nav = make_navigator("vision-gps-ins", np.random.default_rng(5))
    for k in range(31):
        nav.update(traj.state(k / 60.0))
    pred, jac = nav.predict_measurement(kind, lag)
    n = nav.filter.n
    num = np.empty((len(pred), n))
    h = 1e-6
    for j in range(n):
        out = []
        for sgn in (1.0, -1.0):
            other = copy.deepcopy(nav)
            dx = np.zeros(n)
            dx[j] = sgn * h
            other.filter.inject(dx)
            out.append(other.predict_measurement(kind, lag)[0])
        d = out[0] - out[1]
        if kind == "compass":
            d = frames.wrap_angle(d)
        elif kind == "vision":
            d[3:] = frames.wrap_angle(d[3:])
        num[:, j] = d / (2 * h)
    np.testing.assert_allclose(jac, num, atol=1e-5)
    with pytest.raises(ValueError, match="kind"):
        nav.predict_measurement("radar")


def test_process_noise_accumulates_as_random_walks():
    """From P = 0, with only velocity random walk N_a the propagated covariance is the random
    walk's: P_vv = N_a² T, P_pp = N_a² T³/3, P_pv = N_a² T²/2 per axis; with only angle random
    walk N_g and gyro-bias random walk q: P_θθ = N_g² T + q T³/3, P_bb = q T; a barometer
    bias random walk gives q T. The accumulation is exact for P_vv and the bias blocks (1e-9)
    and second order for the integrated terms over 0.1 s covariance steps (relative error
    ~(Δ/T)² ≈ 1e-4 for T = 10 s: 1e-3)."""
    t_end, dt = 10.0, 1.0 / 60.0
    level = [0.0, 0.0, -G0]
    c = E.c_rb_from_ypr(np.zeros(3))

    def run(noise):
        kf = E.ErrorStateEkf(0.0, [0, 0, 0], [20, 0, 0], c, np.zeros((17, 17)), noise)
        for _ in range(int(round(t_end / dt))):
            kf.predict(dt, [0.0, 0.0, 0.0], level)
        return kf.P

    q = 2e-3**2
    p = run(E.ProcessNoise(2e-3, 0.0, 0.0, 0.0, 0.01, 0.0))
    np.testing.assert_allclose(np.diag(p)[3:6], q * t_end, rtol=1e-9)
    np.testing.assert_allclose(np.diag(p)[0:3], q * t_end**3 / 3, rtol=1e-3)
    np.testing.assert_allclose([p[0, 3], p[1, 4], p[2, 5]], q * t_end**2 / 2, rtol=1e-3)
    np.testing.assert_allclose(p[E.BARO, E.BARO], 0.01**2 * t_end, rtol=1e-9)
    p = run(E.ProcessNoise(0.0, 1e-4, 0.0, 3e-6, 0.0, 0.0))
    np.testing.assert_allclose(np.diag(p)[12:15], 3e-6**2 * t_end, rtol=1e-9)
    np.testing.assert_allclose(np.diag(p)[6:9], 1e-8 * t_end + 9e-12 * t_end**3 / 3,
                               rtol=1e-3)
