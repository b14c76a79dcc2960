"""The filter navigators' estimator sees only measurement records: a run's recorded stream,
fed to a fresh estimator (which has no random generator of its own), reproduces the run's
estimates exactly.

The run is driven as the loop drives it, on the analytic truth of
:class:`autoland.nav.synthetic.SyntheticApproach`: the inertial truth of every 120 Hz step
fed, a 60 Hz ``update``, 25 Hz vision fixes (Cramér–Rao draws at the true pose) reaching the
navigator two ticks after their time of validity, and a second ``update`` at the same time
after a fix. The GPS faults make the stream carry jammed epochs and a spoof that is excluded.
"""

from __future__ import annotations

from dataclasses import fields, replace

import numpy as np
import pytest

from autoland.constellation import load_constellation
from autoland.nav import EkfNavigator, Measurements, VisionFix, make_navigator, replay
from autoland.nav.base import NavEstimate
from autoland.nav.synthetic import CrlbVisionSource, SyntheticApproach
from autoland.pose.envelope import DEFAULT_CAMERA_MATRIX

BEACONS = load_constellation("paper-3").positions_m
FDM_HZ, TICK_EVERY, VISION_HZ, LATENCY_TICKS = 120.0, 2, 25.0, 2
T_RUN_S = 20.0

CASES = {
    "gps-ins spoofed": ("gps-ins", {"gps_fault": "spoof", "start": {"time_s": 8.0},
                                    "rate_m_s": 2.0, "direction": "lateral"}),
    "vision-gps-ins jammed": ("vision-gps-ins", {"gps_fault": "jam",
                                                 "start": {"time_s": 6.0}}),
    "vision-ins": ("vision-ins", None),
}


def _recorded_run(name: str, fault, seed: int):
    r_nav, r_traj, r_vis = (np.random.default_rng(s)
                            for s in np.random.SeedSequence(seed).spawn(3))
    traj = SyntheticApproach.random(r_traj, start_x_m=-1500.0)
    nav = make_navigator(name, r_nav, faults=fault, imu_gyro_end_weight=0.5,
                         record_measurements=True)
    n_steps = int(T_RUN_S * FDM_HZ)
    ticks = [traj.state(k / FDM_HZ) for k in range(0, n_steps + 1, TICK_EVERY)]
    frame_ticks = [i for i in range(1, len(ticks))
                   if int(i * VISION_HZ * TICK_EVERY / FDM_HZ)
                   != int((i - 1) * VISION_HZ * TICK_EVERY / FDM_HZ)]
    fixes = {}
    if nav.use_vision:
        p, a, c = CrlbVisionSource(r_vis, BEACONS, DEFAULT_CAMERA_MATRIX).fixes(
            [ticks[i] for i in frame_ticks])
        fixes = {i + LATENCY_TICKS: (ticks[i].t_s, p[j], a[j], c[j])
                 for j, i in enumerate(frame_ticks)}
    estimates = [nav.update(ticks[0])]
    for i in range(1, len(ticks)):
        for k in range(TICK_EVERY, 0, -1):
            s = traj.state(((i * TICK_EVERY) - k + 1) / FDM_HZ)
            nav.feed_inertial(s.t_s, s.body_rates_rad_s.tolist() + s.specific_force_m_s2.tolist())
        estimates.append(nav.update(ticks[i]))
        if i in fixes and nav.add_vision_fix(*fixes[i]):
            estimates.append(nav.update(ticks[i]))
    return nav, estimates


def _assert_same(a: list[NavEstimate], b: list[NavEstimate]) -> None:
    assert len(a) == len(b)
    for k, (x, y) in enumerate(zip(a, b, strict=True)):
        for f in fields(NavEstimate):
            np.testing.assert_array_equal(getattr(x, f.name), getattr(y, f.name),
                                          err_msg=f"estimate {k}, {f.name}")


@pytest.fixture(scope="module", params=sorted(CASES))
def recorded(request):
    name, fault = CASES[request.param]
    return _recorded_run(name, fault, seed=31)


def _fresh(nav) -> EkfNavigator:
    return EkfNavigator(nav.config, use_gps=nav.use_gps, use_vision=nav.use_vision,
                        name=nav.name)


def test_a_recorded_stream_replays_the_run_exactly(recorded):
    nav, estimates = recorded
    again = _fresh(nav)
    _assert_same(replay(again, nav.measurements), estimates)
    assert again.log.events == nav.events
    assert again.log.stats == nav.stats
    np.testing.assert_array_equal(again.filter.P, nav.filter.P)


def test_the_recorded_stream_exercises_what_it_claims(recorded):
    """The replay covers the run's aiding: every tick's IMU readings (two 120 Hz readings a
    tick), GPS epochs with and without a fix or an exclusion, and accepted vision fixes."""
    nav, _ = recorded
    ticks = [m for m in nav.measurements if isinstance(m, Measurements)]
    assert all(len(m.imu) == TICK_EVERY for m in ticks[1:] if m.imu)
    if nav.use_gps:
        assert any(m.gps is not None and m.gps.fix is not None for m in ticks)
        assert nav.gps_excluded or any(m.gps is not None and m.gps.fix is None for m in ticks)
    if nav.use_vision:
        assert any(isinstance(m, VisionFix) for m in nav.measurements)
        assert nav.stats.get("vision accepted", 0) > 0


def test_the_replay_depends_on_the_stream(recorded):
    """The estimator reads nothing but the stream: a stream with one barometer reading
    shifted by 1 m (3σ of its noise) halfway through no longer reproduces the run."""
    nav, estimates = recorded
    stream = list(nav.measurements)
    k = next(i for i in range(len(stream) // 2, len(stream))
             if isinstance(stream[i], Measurements) and stream[i].baro_m is not None)
    stream[k] = replace(stream[k], baro_m=stream[k].baro_m + 1.0)
    replayed = replay(_fresh(nav), stream)
    assert not np.array_equal(replayed[-1].position_m, estimates[-1].position_m)
