"""Turbulence in the loop: gusts reach JSBSim in the right axes, rotational gusts act on the
project's UAV, and the default UAV lands under the paper's preset."""

import math

import numpy as np
import pytest

from autoland.cli import main
from autoland.flight import ApproachStart, FlightModel, Runway, load_profile
from autoland.sim import Scenario, TurbulenceSpec, run


@pytest.mark.slow
def test_recorded_gusts_are_the_wind_jsbsim_flies_in():
    sc = Scenario(start=ApproachStart(distance_m=1500.0), turbulence=TurbulenceSpec("paper"),
                  wind_speed_m_s=3.0, wind_from_deg_true=0.0, seed=4)
    r = run(sc)
    s = r.series
    steady = sc.wind_runway_m_s()
    gust = np.column_stack([s["gust_x_m_s"], s["gust_y_m_s"], s["gust_z_m_s"]])
    wind = np.column_stack([s["wind_x_m_s"], s["wind_y_m_s"], s["wind_z_m_s"]])
    # JSBSim's total wind (read back) = steady wind + the gust we handed it, to rounding of
    # the ft/s conversion: proves the runway→NED→JSBSim axes and signs.
    np.testing.assert_allclose(wind[1:] - steady, gust[1:], atol=1e-6)
    # The gusts are turbulence of the preset's size (σ = 2 m/s, L = 300 m on u, v, w). The
    # field is frozen along the air path, so sample i sits at s_i = ∫ V dt through the air.
    # The estimator is the mean square m = (1/n) Σ g_i² of the zero-mean field (after the
    # onset ramp): E[m] = σ², Var[m] = (2/n²) Σ_ij C(s_i − s_j)², with the Dryden correlations
    # (cosine transforms of the spectra in docs/references.md, "Dryden turbulence"):
    # C_u(ξ) = σ² e^(−ξ/L), C_v(ξ) = C_w(ξ) = σ² e^(−ξ/L) (1 − ξ/2L). The run covers only ~6
    # correlation lengths, so m is far from Gaussian; by Satterthwaite m/σ² ≈ χ²_ν/ν with
    # ν = 2σ⁴/Var[m], and the test takes that law's 99.9 % two-sided interval. u² + v² is
    # invariant under the turbulence→runway rotation (x² + z²) and w² is y², so the pooled
    # u + v + w statistic below does not depend on the air track.
    from scipy.stats import chi2

    from autoland.sim.loop import TURBULENCE_ONSET_S

    t = np.asarray(s["t_s"])
    path = np.concatenate([[0.0], np.cumsum(np.maximum(s["airspeed_m_s"][:-1], 1.0)
                                                * np.diff(t))])
    keep = t > TURBULENCE_ONSET_S
    xi = np.abs(path[keep][:, None] - path[keep][None, :])
    sigma, length, n = 2.0, 300.0, int(keep.sum())
    c_u = sigma**2 * np.exp(-xi / length)
    c_v = c_u * (1.0 - xi / (2.0 * length))
    var_m = {"u": 2.0 * np.sum(c_u**2) / n**2, "vw": 2.0 * np.sum(c_v**2) / n**2}
    mean_sq = np.mean(np.square(gust[keep]), axis=0)
    pooled = mean_sq.sum() / (3 * sigma**2)
    nu = 2.0 * (3 * sigma**2) ** 2 / (var_m["u"] + 2 * var_m["vw"])
    lo, hi = chi2.ppf([5e-4, 1 - 5e-4], nu) / nu
    assert lo < pooled < hi, (pooled, lo, hi, nu)
    # The same interval can exclude a σ off by a factor 2 (a variance ratio of 4 or ¼):
    assert hi < 4.0 and lo > 0.25, (lo, hi)
    nu_w = 2.0 * sigma**4 / var_m["vw"]
    lo_w, hi_w = chi2.ppf([5e-4, 1 - 5e-4], nu_w) / nu_w
    assert lo_w < mean_sq[1] / sigma**2 < hi_w, (mean_sq[1], lo_w, hi_w, nu_w)
    rates = np.column_stack([s["gust_p_rad_s"], s["gust_q_rad_s"], s["gust_r_rad_s"]])
    assert np.all(rates[10:].std(axis=0) > 0)


def test_turbulence_fades_in_from_the_still_air_trim():
    """The start is trimmed in still air: the gust field fades in over TURBULENCE_ONSET_S
    (smoothstep), so the first recorded gust is zero and it grows as the ramp allows; after
    the onset the field is the generator's own (same seed, same stream)."""
    from autoland.sim.loop import TURBULENCE_ONSET_S

    sc = Scenario(start=ApproachStart(distance_m=800.0), turbulence=TurbulenceSpec("paper"),
                  seed=4, max_time_s=8.0)
    s = run(sc).series
    t = np.asarray(s["t_s"])
    gust = np.column_stack([s["gust_x_m_s"], s["gust_y_m_s"], s["gust_z_m_s"]])
    assert np.all(gust[0] == 0.0)
    # before the onset ends the gust is the ramp times a field whose 3-sigma is 6 m/s; a
    # 4.5-sigma bound (9 m/s) cannot be crossed by chance in a few hundred samples
    early = t < TURBULENCE_ONSET_S
    # The ramp is the smoothstep 3f² − 2f³ of the fraction f of the onset time (its docstring).
    f = np.minimum(t[early] / TURBULENCE_ONSET_S, 1.0)
    ramp = f * f * (3.0 - 2.0 * f)
    assert np.all(np.linalg.norm(gust[early], axis=1) <= 9.0 * ramp + 1e-9)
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


@pytest.mark.slow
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


@pytest.mark.slow
def test_fly_cli_with_turbulence(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["fly", "--turbulence", "paper", "--start-distance", "600", "--seed", "3",
              "--out", str(tmp_path / "a"), "--no-plot"])
    import json

    summary = json.loads((tmp_path / "a" / "summary.json").read_text())
    # Exit status 0 for a landing, 1 for a failed one (README): it must agree with the summary.
    assert exc.value.code == (0 if summary["success"] else 1), (exc.value.code, summary["reason"])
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
