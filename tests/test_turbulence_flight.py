"""Turbulence in the loop: gusts reach JSBSim in the right axes, rotational gusts act on the
project's UAV, and the default UAV lands under the paper's preset."""

import math

import numpy as np
import pytest

from autoland.cli import main
from autoland.flight import ApproachStart, FlightModel, Runway, load_profile
from autoland.sim import Scenario, TurbulenceSpec, run


def test_recorded_gusts_are_the_wind_jsbsim_flies_in():
    sc = Scenario(start=ApproachStart(distance_m=800.0), turbulence=TurbulenceSpec("paper"),
                  wind_speed_m_s=3.0, wind_from_deg_true=0.0, seed=4)
    r = run(sc)
    s = r.series
    steady = sc.wind_runway_m_s()
    gust = np.column_stack([s["gust_x_m_s"], s["gust_y_m_s"], s["gust_z_m_s"]])
    wind = np.column_stack([s["wind_x_m_s"], s["wind_y_m_s"], s["wind_z_m_s"]])
    # JSBSim's total wind (read back) = steady wind + the gust we handed it, to rounding of
    # the ft/s conversion: proves the runway→NED→JSBSim axes and signs.
    np.testing.assert_allclose(wind[1:] - steady, gust[1:], atol=1e-6)
    # The gusts are turbulence of the preset's size: σ = 2 m/s per axis; over a ~50 s run
    # (~3.5 correlation lengths) a sample σ between 0.5 and 2x the nominal is expected.
    sd = gust[10:].std(axis=0)
    assert np.all((sd > 0.5) & (sd < 4.0)), sd
    rates = np.column_stack([s["gust_p_rad_s"], s["gust_q_rad_s"], s["gust_r_rad_s"]])
    assert np.all(rates[10:].std(axis=0) > 0)


def test_turbulence_fades_in_from_the_still_air_trim():
    """The start is trimmed in still air: the gust field fades in over TURBULENCE_ONSET_S
    (smoothstep), so the first recorded gust is zero and it grows as the ramp allows; after
    the onset the field is the generator's own (same seed, same stream)."""
    from autoland.sim.loop import TURBULENCE_ONSET_S, _onset

    sc = Scenario(start=ApproachStart(distance_m=800.0), turbulence=TurbulenceSpec("paper"),
                  seed=4, max_time_s=8.0)
    s = run(sc).series
    t = np.asarray(s["t_s"])
    gust = np.column_stack([s["gust_x_m_s"], s["gust_y_m_s"], s["gust_z_m_s"]])
    assert np.all(gust[0] == 0.0)
    # before the onset ends the gust is the ramp times a field whose 3-sigma is 6 m/s; a
    # 4.5-sigma bound (9 m/s) cannot be crossed by chance in a few hundred samples
    early = t < TURBULENCE_ONSET_S
    ramp = np.array([_onset(min(x / TURBULENCE_ONSET_S, 1.0)) for x in t[early]])
    assert np.all(np.linalg.norm(gust[early], axis=1) <= 9.0 * ramp + 1e-9)
    assert _onset(0.0) == 0.0 and _onset(1.0) == 1.0 and _onset(0.5) == 0.5
    assert np.linalg.norm(gust[t > TURBULENCE_ONSET_S], axis=1).max() > 0.1


def test_rotational_gust_acts_on_the_uav():
    profile = load_profile("autoland-uav")

    def roll_rate(p_gust):
        m = FlightModel(profile, Runway())
        m.reset(ApproachStart(distance_m=1500.0))
        m.apply(m.trim_controls)
        assert m.accepts_rotational_gusts
        m.set_gust((0.0, 0.0, 0.0), (p_gust, 0.0, 0.0))
        m.step(12)  # 0.1 s
        return m.state().body_rates_rad_s[0]

    # A rolling gust p_g is seen by the wing as a rate −p_g relative to the air: the damping
    # moment pushes the aircraft to follow the gust, so p grows with the sign of p_g.
    assert roll_rate(0.2) > 0.02
    assert roll_rate(-0.2) < -0.02
    assert abs(roll_rate(0.0)) < 0.005


def test_default_uav_lands_under_the_paper_preset():
    outcomes = []
    for seed in range(8):
        s = run(Scenario(start=ApproachStart(distance_m=1500.0),
                         turbulence=TurbulenceSpec("paper"), seed=seed), record=False).summary
        outcomes.append((s["success"], s["reason"]))
    landed = sum(ok for ok, _ in outcomes)
    # σ = 2 m/s with L = 300 m on all axes down to the ground is rough air for a 21 m/s UAV;
    # the 200-run figure-4 campaign lands 96 % (its failures are go-arounds from updrafts in
    # the flare). Every other run must end in a go-around (the safe outcome), never an
    # undershoot, stall or strike.
    assert landed >= 7, outcomes
    assert all(ok or reason.startswith("go-around") for ok, reason in outcomes), outcomes


def test_fly_cli_with_turbulence(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["fly", "--turbulence", "paper", "--start-distance", "600", "--seed", "3",
              "--out", str(tmp_path / "a"), "--no-plot"])
    assert exc.value.code in (0, 1)
    import json

    summary = json.loads((tmp_path / "a" / "summary.json").read_text())
    assert summary["turbulence"] == "paper"
    with pytest.raises(SystemExit) as exc:
        main(["fly", "--sigma", "1.0", "--length", "200", "--start-distance", "600",
              "--out", str(tmp_path / "b"), "--no-plot"])
    assert json.loads((tmp_path / "b" / "summary.json").read_text())["turbulence"].startswith(
        "dryden sigma=1")
    capsys.readouterr()
    with pytest.raises(SystemExit) as exc:
        main(["fly", "--turbulence", "hurricane"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "hurricane" in err and "paper" in err and len(err.strip().splitlines()) == 1
    assert math.isfinite(summary["sim_time_s"])
