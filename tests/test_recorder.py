"""The recorder's columns against a row-by-row computation of the same quantities."""

from types import SimpleNamespace

import numpy as np

from autoland.control.controller import Commands, Deviations
from autoland.flight.state import Controls, State
from autoland.nav.base import NavEstimate
from autoland.sim.recorder import STAGES, Recorder

DEG = 180.0 / np.pi


def _reference_row(s, nav, c, d, u, stage, gust, gust_rates) -> dict[str, float]:
    """One tick's values, computed one at a time from the tick's objects."""
    gr = (0.0, 0.0, 0.0) if gust_rates is None else gust_rates
    att_err = (np.remainder(nav.ypr_rad - s.ypr_rad + np.pi, 2 * np.pi) - np.pi) * DEG
    values = [
        s.t_s, *s.position_m, d.dy_m, d.dz_m, d.wheel_height_m, s.height_agl_m,
        *s.velocity_m_s, s.airspeed_m_s, s.alpha_rad * DEG, s.beta_rad * DEG,
        *(s.ypr_rad * DEG), *(s.body_rates_rad_s * DEG), *nav.position_m,
        *(nav.position_m - s.position_m), *att_err, float(nav.valid), nav.integrity_m,
        c.track_rad * DEG, c.flight_path_rad * DEG, c.speed_m_s, c.roll_rad * DEG,
        c.load_factor, c.pitch_rad * DEG, u.aileron_inner, u.aileron_outer, u.elevator,
        u.rudder, u.throttle, u.flaps, u.brake_left, u.steer, u.speedbrake,
        STAGES.index(stage), *gust, *gr, *s.wind_m_s,
    ]  # fmt: skip
    return dict(zip(Recorder.columns, (float(v) for v in values), strict=True))


def test_columns_equal_the_row_by_row_values_to_the_bit():
    rng = np.random.default_rng(7)
    rec = Recorder()
    expected = []
    # One Commands / Deviations object mutated between ticks, as the controller does: the
    # recorder must keep each tick's values, not the object.
    cmd, dev = Commands(), Deviations()
    controller = SimpleNamespace(cmd=cmd, dev=dev, modes=SimpleNamespace(stage=STAGES[0]))
    for i in range(40):
        def v3():
            return rng.normal(0.0, 3.0, 3)

        s = State(t_s=i / 60.0, position_m=v3(), velocity_m_s=v3(), ypr_rad=v3(),
                  body_rates_rad_s=v3(), specific_force_m_s2=v3(),
                  airspeed_m_s=float(rng.uniform(15, 30)), alpha_rad=float(rng.normal()),
                  beta_rad=float(rng.normal()), height_agl_m=float(rng.uniform(0, 100)),
                  wind_m_s=v3(), weight_on_wheels=(False,) * 6)
        nav = NavEstimate(t_s=s.t_s, position_m=v3(), velocity_m_s=v3(), ypr_rad=v3(),
                          body_rates_rad_s=v3(), airspeed_m_s=20.0, height_agl_m=10.0,
                          normal_load_factor=1.0, valid=bool(i % 3), integrity_m=float(i),
                          weight_on_wheels=(False,) * 6)
        for name in ("track_rad", "flight_path_rad", "speed_m_s", "roll_rad", "load_factor",
                     "pitch_rad"):
            setattr(cmd, name, float(rng.normal()))
        dev.dy_m, dev.dz_m, dev.wheel_height_m = (float(x) for x in rng.normal(size=3))
        controller.modes.stage = STAGES[i % len(STAGES)]
        u = Controls(*(float(x) for x in rng.uniform(-1, 1, 10)))
        gust = v3()
        gust_rates = None if i % 2 else v3()
        rec.add(s, nav, controller, u, gust, gust_rates)
        expected.append(_reference_row(s, nav, cmd, dev, u, controller.modes.stage, gust,
                                       gust_rates))
    cols = rec.arrays()
    assert tuple(cols) == Recorder.columns
    for name in Recorder.columns:
        want = np.array([row[name] for row in expected])
        assert cols[name].dtype == np.float64
        assert cols[name].tobytes() == want.tobytes(), name


def test_no_ticks_give_empty_columns():
    cols = Recorder().arrays()
    assert tuple(cols) == Recorder.columns
    assert all(v.shape == (0,) for v in cols.values())
