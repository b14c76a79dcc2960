"""Turbulence generator: statistics against the analytic spectra, exactness, reproducibility.

Every test is seeded. Statistical tolerances are set from the estimator's own scatter (stated
next to each), at ~4σ or more, so a pass is not luck and a real error of the size tested
(5 % in variance, 1 dB in a spectrum) cannot hide in the noise.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg
from scipy.integrate import quad, quad_vec
from scipy.signal import welch

from autoland.turbulence import DrydenTurbulence, VonKarmanTurbulence
from autoland.turbulence import spectra as sp

V = 60.0  # airspeed [m/s]
DT = 1.0 / 120.0  # the flight loop's step [s]
L = 300.0  # the paper's scale length [m]
SIGMA = 2.0  # the paper's intensity [m/s]
SPAN = 10.0  # wing span for the rate channels [m]
SPECS = ("MIL-F-8785C", "MIL-HDBK-1797", "von-karman")


def _long_series(spec: str, span: float | None, seed: int) -> tuple[np.ndarray, float, float]:
    """A series 16 000 L long, at Δs = 3 m (V = 60 m/s, Δt = 0.05 s).

    The discretisation is exact for any step (tested below), so a coarse step buys many
    correlation lengths cheaply; the 120 Hz step is covered by the spectral test.
    Relative std of a variance estimate over a length T: sqrt((2/T)∫ρ²dξ) = sqrt(2L/T) for u
    (ρ = e^(−ξ/L)) and sqrt(1.25L/T) for v, w (ρ = (1 − ξ/2L)e^(−ξ/L)); for T = 16 000 L that
    is 1.1 % and 0.9 % (the von Kármán forms have ∫ρ² below their integral scale, so no more),
    which puts the 5 % tolerance at 4.5σ or more.
    """
    dt = 0.05
    ds = V * dt
    length = L / 2.0 if spec == "MIL-HDBK-1797" else L
    lengths = (L, length, length)
    n = int(16000 * L / ds)
    turb = DrydenTurbulence((SIGMA, 1.5, 1.0), lengths, spec=spec, span_m=span, seed=seed)
    return turb.sample(V, dt, n), ds, n * ds


@pytest.fixture(scope="module", params=SPECS)
def long_run(request):
    spec = request.param
    y, ds, total = _long_series(spec, SPAN, seed=11)
    turb = DrydenTurbulence((SIGMA, 1.5, 1.0), (L, L, L) if spec != "MIL-HDBK-1797"
                            else (L, L / 2, L / 2), spec=spec, span_m=SPAN)
    return spec, y, ds, total, turb


@pytest.mark.slow
def test_variance_of_every_component_within_5_percent(long_run):
    spec, y, _, _, turb = long_run
    # Linear components: exact σ² is the constructor's σ (tolerance: see _long_series).
    np.testing.assert_allclose(y[:, :3].var(axis=0), np.array([SIGMA, 1.5, 1.0]) ** 2,
                               rtol=0.05)
    # Rates: against the integral of the analytic PSD (quad on the formulas, independent of
    # the state space). Their correlation lengths are ~4b/π ≈ 13 m ≪ L, so the estimate is
    # far tighter than for u, v, w; 5 % is generous.
    omega_max = np.inf
    for k in (3, 4, 5):
        exact = quad(lambda om, k=k: turb.psd([om])[0, k], 0.0, omega_max, limit=400)[0]
        assert y[:, k].var() == pytest.approx(exact, rel=0.05), (spec, "pqr"[k - 3])


def test_axes_are_uncorrelated(long_run):
    spec, y, _, _, turb = long_run
    corr = np.corrcoef(y.T)
    # Std of a sample correlation between independent processes ≈ sqrt(∫ρ_aρ_b dξ / T)
    # ≤ sqrt(L/T) = 0.8 % here: 0.04 is 5σ.
    for a, b in [(0, 1), (0, 2), (1, 2), (3, 0), (3, 1), (3, 2), (3, 4), (3, 5), (4, 5),
                 (4, 0), (4, 1), (5, 0), (5, 2)]:
        assert abs(corr[a, b]) < 0.04, (spec, a, b, corr[a, b])
    # q shares w's noise and r shares v's: their zero-lag covariance is what the state
    # space predicts (the same 5σ bound on the correlation coefficient).
    cov = turb.output_covariance()
    for a, b in [(4, 2), (5, 1)]:
        predicted = cov[a, b] / math.sqrt(cov[a, a] * cov[b, b])
        assert abs(corr[a, b] - predicted) < 0.04, (spec, a, b)


@pytest.mark.slow
def test_autocorrelation_matches_the_scale_length(long_run):
    spec, y, ds, total, turb = long_run
    length = L  # effective length (the 1797 series was built with L/2 and spectra in 2L)

    def rho(x, lag):
        x = x - x.mean()
        return float(np.dot(x[:-lag], x[lag:]) / np.dot(x, x))

    def rho_from_psd(k, xi):
        # ρ(ξ) = ∫₀^∞ Φ(Ω) cos(Ωξ) dΩ / σ² (Wiener–Khinchin), for the von Kármán form.
        num = quad(lambda om: turb.psd([om])[0, k], 0.0, np.inf, weight="cos", wvar=xi)[0]
        return num / turb.output_covariance()[k, k]

    # Estimator std ≲ sqrt(2L/T) ≈ 1.1 %: 0.05 absolute is > 4σ.
    for xi in (0.1 * length, 0.5 * length, length, 2.0 * length):
        lag = int(round(xi / ds))
        x = lag * ds / length
        if spec == "von-karman":
            expected_u, expected_vw = rho_from_psd(0, lag * ds), rho_from_psd(1, lag * ds)
        else:
            # Dryden: u correlation e^(−ξ/L), transverse (1 − ξ/2L) e^(−ξ/L) (zero at 2L).
            expected_u, expected_vw = math.exp(-x), (1.0 - x / 2.0) * math.exp(-x)
        assert rho(y[:, 0], lag) == pytest.approx(expected_u, abs=0.05), (spec, xi)
        assert rho(y[:, 1], lag) == pytest.approx(expected_vw, abs=0.05), (spec, xi)
        assert rho(y[:, 2], lag) == pytest.approx(expected_vw, abs=0.05), (spec, xi)


def test_lag_one_correlation_at_120_hz_is_exp_minus_v_dt_over_l():
    # u⁺ = a u + σ√(1 − a²) n with a = e^(−VΔt/L): the mean squared increment is
    # 2σ²(1 − a). Increments of this AR(1) are nearly independent (lag-1 correlation
    # −(1 − a)/2 ≈ −8e-4), so the relative std of their mean square over N samples is
    # sqrt(2/N) = 0.14 % for N = 10⁶; 1 % is 7σ — and 1 − a itself is 1.7e-3, so a wrong
    # time constant (e.g. L/V or the 1797 length mix-up, a factor 2) shows at once.
    turb = DrydenTurbulence((SIGMA, SIGMA, SIGMA), (L, L, L), seed=5)
    y = turb.sample(V, DT, 1_000_000)
    one_minus_a = 1.0 - math.exp(-V * DT / L)
    msd = np.mean(np.diff(y[:, 0]) ** 2)
    assert msd / (2.0 * SIGMA**2) == pytest.approx(one_minus_a, rel=0.01)


def _band_ratios(x, fs, v, analytic, omega_lo, omega_hi, nperseg, per_decade=5):
    """Welch / analytic, averaged over log-spaced bands between omega_lo and omega_hi."""
    f, pxx = welch(x, fs=fs, nperseg=nperseg, axis=0)
    omega = 2.0 * np.pi * f / v
    edges = np.geomspace(omega_lo, omega_hi, int(round(per_decade * math.log10(
        omega_hi / omega_lo))) + 1)
    ratios = []
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        sel = (omega >= lo) & (omega < hi)
        assert sel.sum() >= 5, "band too narrow for the stated scatter"
        g = analytic(omega[sel]) * 2.0 * np.pi / v  # spatial one-sided → per Hz
        ratios.append(np.mean(pxx[sel] / g, axis=0))
    return np.array(ratios)


@pytest.mark.slow
@pytest.mark.parametrize("spec", SPECS)
def test_welch_psd_within_1_db_low_frequencies(spec):
    # 0.1/L ≤ Ω ≤ 10/L at Δs = L/20 = 15 m (V = 60 m/s, Δt = 0.25 s). Sampling departs from
    # the continuous spectrum by aliasing, ≈ (π²/3)(Ω/Ω_s)² for these Ω⁻² tails: at 10/L that
    # is Ω/Ω_s = 0.08 → 2 % (0.09 dB). Welch: 2¹⁴-sample Hann segments (0.1/L is bin 13),
    # 128 of them (50 % overlap); the narrowest band (1/5 decade) holds ≥ 7 bins, ~5
    # independent, so its relative scatter is ≈ 1/sqrt(0.9·128·5) ≈ 4 % (0.18 dB): 1 dB is
    # ~5σ. The von Kármán target is the exact spectrum (fit error ≤ 0.32 dB included).
    dt = 0.25
    lengths = (L, L / 2, L / 2) if spec == "MIL-HDBK-1797" else (L, L, L)
    turb = DrydenTurbulence((SIGMA, SIGMA, SIGMA), lengths, spec=spec, seed=21)
    nperseg = 2**14
    y = turb.sample(V, dt, nperseg * 129 // 2)
    ratios = _band_ratios(y, 1.0 / dt, V, turb.psd, 0.1 / L, 10.0 / L, nperseg)
    db = 10.0 * np.log10(ratios)
    assert np.all(np.abs(db) < 1.0), (spec, np.round(db, 2))


@pytest.mark.parametrize("spec", SPECS)
def test_welch_psd_within_1_db_at_120_hz_including_rates(spec):
    # 10/L ≤ Ω ≤ Ω_s/10 at the loop's step (Δs = 0.5 m; Ω_s/10 = 1.26 rad/m, i.e. 12 Hz =
    # f_s/10 where aliasing adds ≈ (π²/3)(0.1)² = 3 %, 0.14 dB; beyond it the sampled
    # spectrum rises above the continuous one, as it must). 4096-sample segments (10/L is
    # bin 11), 256 of them; narrowest band ≥ 6 bins: scatter ≈ 3.5 % (0.15 dB), 1 dB ≈ 6σ.
    # Covers u, v, w and the p, q, r gust rates (b = 10 m, whose knees π/4b ≈ 0.08 rad/m
    # lie inside the band).
    lengths = (L, L / 2, L / 2) if spec == "MIL-HDBK-1797" else (L, L, L)
    turb = DrydenTurbulence((SIGMA, SIGMA, SIGMA), lengths, spec=spec, span_m=SPAN, seed=22)
    nperseg = 4096
    y = turb.sample(V, DT, nperseg * 257 // 2)
    omega_s = 2.0 * np.pi / (V * DT)
    ratios = _band_ratios(y, 1.0 / DT, V, turb.psd, 10.0 / L, omega_s / 10.0, nperseg)
    db = 10.0 * np.log10(ratios)
    assert np.all(np.abs(db) < 1.0), (spec, np.round(db, 2))


def test_analytic_psds_integrate_to_the_variance():
    # ∫₀^∞ Φ dΩ = σ² for the spectrum formulas themselves (quad, relative accuracy ~1e-8).
    # Von Kármán: the standard's a = 1.339 rounds Γ(1/3)/(√π Γ(5/6)) = 1.33898, so its
    # spectra integrate to σ² (1 − 1.1e-5); hence 3e-5 there.
    for psd, rel in ((sp.dryden_longitudinal_psd, 1e-6), (sp.dryden_transverse_psd, 1e-6),
                     (sp.von_karman_longitudinal_psd, 3e-5),
                     (sp.von_karman_transverse_psd, 3e-5)):
        total = quad(lambda om, psd=psd: float(psd(om, 1.7, 250.0)), 0, np.inf, limit=400)[0]
        assert total == pytest.approx(1.7**2, rel=rel), psd.__name__
    # Rates: the formulas against the state-space variance (two independent computations).
    for spec in SPECS:
        turb = DrydenTurbulence((1.0, 1.5, 2.0), (200.0, 150.0, 100.0), spec=spec, span_m=8.0)
        cov = turb.output_covariance()
        np.testing.assert_allclose(np.diag(cov)[:3], [1.0, 1.5**2, 4.0], rtol=1e-10)
        # For von Kármán the state space realises the fit, whose Ω⁻² tail under-weights the
        # exact Ω⁻⁵ᐟ³ one far above the band; q and r weight that tail by Ω², so there the
        # realised spectrum is integrated (the exact one gives ~1.4 % more for q here).
        realised = spec == "von-karman"
        for k in (3, 4, 5):
            total = quad(lambda om, k=k, t=turb, r=realised: t.psd([om], realised=r)[0, k],
                         0, np.inf, limit=400)[0]
            assert total == pytest.approx(cov[k, k], rel=1e-6), (spec, k)


def test_dryden_filters_realise_the_analytic_spectra_exactly():
    omega = np.geomspace(1e-5, 1e2, 400)
    for spec in ("MIL-F-8785C", "MIL-HDBK-1797"):
        turb = DrydenTurbulence((1.0, 1.5, 2.0), (200.0, 150.0, 100.0), spec=spec, span_m=8.0)
        np.testing.assert_allclose(turb.psd(omega, realised=True), turb.psd(omega),
                                   rtol=1e-9)


def test_von_karman_fit_error_is_as_documented():
    turb = VonKarmanTurbulence((1.0, 1.0, 1.0), (300.0, 300.0, 300.0))
    z = np.geomspace(*sp.VK_FIT_BAND, 3001)
    err = 10.0 * np.log10(turb.psd(z / 300.0, realised=True) / turb.psd(z / 300.0))
    assert np.max(np.abs(err[:, 0])) <= sp.VK_FIT_MAX_ERROR_DB["u"]
    assert np.max(np.abs(err[:, 1:])) <= sp.VK_FIT_MAX_ERROR_DB["v"]
    assert np.max(np.abs(err[:, 0])) > 0.2  # the stated figure is the real worst, not slack
    # Below the band the error stays at the low-frequency plateau (documented ≤ 0.3 dB).
    low = np.geomspace(1e-5, 1e-2, 50) / 300.0
    err_low = 10.0 * np.log10(turb.psd(low, realised=True) / turb.psd(low))
    assert np.max(np.abs(err_low)) <= 0.3
    # Variance exact (gain fixed by it).
    np.testing.assert_allclose(np.diag(turb.output_covariance()), 1.0, rtol=1e-10)


def test_1797_with_its_lengths_equals_8785c_up_to_the_rate_signs():
    # 1797 writes L_v = L_u/2, L_w = h/2 and spectra in 2L: same velocity spectra, same
    # numbers for the same seed (identical filters), q and r exactly negated (sign choice).
    a = DrydenTurbulence((2.0, 1.5, 1.0), (400.0, 400.0, 60.0), spec="MIL-F-8785C",
                         span_m=SPAN, seed=3)
    b = DrydenTurbulence((2.0, 1.5, 1.0), (400.0, 200.0, 30.0), spec="MIL-HDBK-1797",
                         span_m=SPAN, seed=3)
    omega = np.geomspace(1e-4, 10.0, 200)
    np.testing.assert_allclose(b.psd(omega), a.psd(omega), rtol=1e-12)
    ya, yb = a.sample(V, DT, 5000), b.sample(V, DT, 5000)
    np.testing.assert_array_equal(yb[:, :4], ya[:, :4])
    np.testing.assert_array_equal(yb[:, 4:], -ya[:, 4:])


@pytest.mark.parametrize("spec,sign_q,sign_r", [("MIL-F-8785C", 1, -1),
                                                ("MIL-HDBK-1797", -1, 1),
                                                ("von-karman", 1, -1)])
def test_rate_filters_are_the_gradient_filters_with_the_spec_sign(spec, sign_q, sign_r):
    b = 12.0
    turb = DrydenTurbulence((1.0, 1.0, 1.0), (200.0, 200.0, 80.0), spec=spec, span_m=b)
    omega = np.geomspace(1e-3, 5.0, 50)
    h = turb.frequency_response(omega)
    q_over_w = h[:, 4, 2] / h[:, 2, 2]
    r_over_v = h[:, 5, 1] / h[:, 1, 1]
    np.testing.assert_allclose(q_over_w, sign_q * 1j * omega / (1 + 1j * 4 * b / np.pi * omega),
                               rtol=1e-9)
    np.testing.assert_allclose(r_over_v, sign_r * 1j * omega / (1 + 1j * 3 * b / np.pi * omega),
                               rtol=1e-9)
    # p has its own noise and no others.
    np.testing.assert_allclose(h[:, 3, :3], 0.0, atol=0.0)
    np.testing.assert_allclose(h[:, :3, 3], 0.0, atol=0.0)


@pytest.mark.slow
@pytest.mark.parametrize("spec", SPECS)
@pytest.mark.parametrize("ds", [1e-3, 0.5, 30.0, 2000.0])
def test_discretisation_is_exact(spec, ds):
    # Φ against scipy's expm; G Gᵀ against the process-noise integral ∫₀^Δs e^{Aτ}BBᵀe^{Aᵀτ}dτ
    # computed two independent ways — Van Loan's block exponential where it is numerically
    # sound (‖A‖Δs ≤ 5; beyond, e^{−AΔs} overflows) and adaptive quadrature everywhere —
    # and stationarity Φ P Φᵀ + G Gᵀ = P: tiny steps, the loop's, long ones, ones needing
    # squaring. Tolerances: rounding of ≤ 14×14 products (states have unit variance) and the
    # quadrature's 1e-12.
    turb = DrydenTurbulence((1.0, 1.2, 0.8), (250.0, 250.0, 60.0), spec=spec, span_m=SPAN)
    a, bm, _, p = turb.continuous_model()
    phi, g, _ = turb.discrete_model(ds, 1.0)
    np.testing.assert_allclose(phi, scipy.linalg.expm(a * ds), atol=1e-13)
    bbt = bm @ bm.T
    q_quad = quad_vec(lambda t: scipy.linalg.expm(a * t) @ bbt @ scipy.linalg.expm(a.T * t),
                      0.0, ds, epsabs=1e-13, epsrel=1e-12, limit=2000)[0]
    np.testing.assert_allclose(g @ g.T, q_quad, atol=5e-12)
    n = a.shape[0]
    if np.max(np.sum(np.abs(a), axis=0)) * ds <= 5.0:
        block = np.zeros((2 * n, 2 * n))
        block[:n, :n] = -a
        block[:n, n:] = bbt
        block[n:, n:] = a.T
        e = scipy.linalg.expm(block * ds)
        np.testing.assert_allclose(g @ g.T, e[n:, n:].T @ e[:n, n:], atol=1e-13)
    np.testing.assert_allclose(phi @ p @ phi.T + g @ g.T, p, atol=1e-13)
    assert np.allclose(phi, np.tril(phi)) and np.allclose(g, np.tril(g))


def test_streaming_equals_batch_bit_for_bit():
    for spec in SPECS:
        batch = DrydenTurbulence(spec=spec, span_m=SPAN, seed=7).sample(V, DT, 3000)
        turb = DrydenTurbulence(spec=spec, span_m=SPAN, seed=7)
        stream = np.array([turb.step(V, DT) for _ in range(3000)])
        np.testing.assert_array_equal(stream, batch)
    # Interleaved calls and changes of V and Δt between segments: still identical.
    a = DrydenTurbulence(seed=8, span_m=SPAN)
    parts = [a.sample(V, DT, 1000), np.array([a.step(V, DT) for _ in range(37)]),
             a.sample(45.0, DT, 500), np.array([a.step(52.0, 0.01) for _ in range(5000)])]
    b = DrydenTurbulence(seed=8, span_m=SPAN)
    whole = [b.sample(V, DT, 1037), b.sample(45.0, DT, 500), b.sample(52.0, 0.01, 5000)]
    np.testing.assert_array_equal(np.vstack(parts), np.vstack(whole))


def test_step_with_airspeed_changing_every_step_is_reproducible_and_stationary():
    speeds = 50.0 + 10.0 * np.sin(np.arange(2000) / 50.0)
    runs = []
    for _ in range(2):
        turb = DrydenTurbulence(seed=9, span_m=SPAN)
        runs.append(np.array([turb.step(v, DT) for v in speeds]))
    np.testing.assert_array_equal(runs[0], runs[1])
    # Each of these step lengths keeps P exactly (stationarity identity, tested above for
    # other steps; here for the ones the loop used).
    _, _, _, p = turb.continuous_model()
    for v in speeds[::97]:
        phi, g, _ = turb.discrete_model(v, DT)
        np.testing.assert_allclose(phi @ p @ phi.T + g @ g.T, p, atol=1e-13)


def test_step_length_tolerance_reuses_the_discretisation():
    turb = DrydenTurbulence(seed=1)
    turb.step_length_rtol = 1e-3
    turb.step(60.0, DT)
    disc = turb._disc
    turb.step(60.03, DT)  # 0.05 % change: kept
    assert turb._disc is disc
    turb.step(61.0, DT)  # 1.7 % change: new discretisation
    assert turb._disc is not disc


def test_linear_gusts_do_not_depend_on_the_span():
    # Same noise stream (three columns are reserved for p, q, r either way); only rounding
    # differs. The rate states make ‖AΔs‖ larger, so the exponential takes more squarings
    # (each ~n·ε relative, n ≤ 8): Φ differs by ~1e-14, and the filter state carries that
    # error over its memory of L/Δs = 600 steps (L = 300 m, Δs = 0.5 m) and its σ of up to
    # 2 m/s, ~1e-11 (measured 8e-11). atol 1e-9 is 10× the measured; a real dependence on the
    # span would show at the size of σ (~1 m/s).
    with_rates = DrydenTurbulence(seed=4, span_m=SPAN).sample(V, DT, 5000)
    without = DrydenTurbulence(seed=4).sample(V, DT, 5000)
    np.testing.assert_allclose(with_rates[:, :3], without, rtol=0, atol=1e-9)


def test_same_seed_same_numbers_and_seed_forms():
    a = DrydenTurbulence(seed=123).sample(V, DT, 100)
    np.testing.assert_array_equal(DrydenTurbulence(seed=123).sample(V, DT, 100), a)
    assert not np.allclose(DrydenTurbulence(seed=124).sample(V, DT, 100), a)
    # A Generator or a SeedSequence in the same state gives the same numbers.
    g1 = DrydenTurbulence(seed=np.random.default_rng(99)).sample(V, DT, 100)
    g2 = DrydenTurbulence(seed=np.random.default_rng(99)).sample(V, DT, 100)
    np.testing.assert_array_equal(g1, g2)
    ss = np.random.SeedSequence(5, spawn_key=(3,))
    s1 = DrydenTurbulence(seed=ss).sample(V, DT, 100)
    np.testing.assert_array_equal(DrydenTurbulence(seed=ss).sample(V, DT, 100), s1)


@pytest.mark.slow
def test_reset_replays_and_reseeds():
    rng = np.random.default_rng(42)
    turb = DrydenTurbulence(seed=rng, span_m=SPAN)
    first = turb.sample(V, DT, 500)
    turb.reset()
    np.testing.assert_array_equal(turb.sample(V, DT, 500), first)
    turb.reset(seed=43)
    np.testing.assert_array_equal(turb.sample(V, DT, 500),
                                  DrydenTurbulence(seed=43, span_m=SPAN).sample(V, DT, 500))
    # The process starts stationary: the initial state is a draw of P (no zero start).
    starts = np.array([DrydenTurbulence(seed=s).step(V, DT) for s in range(400)])
    # std of a variance estimate from 400 independent draws: sqrt(2/400) = 7 %; 30 % is 4σ.
    np.testing.assert_allclose(starts.var(axis=0), SIGMA**2, rtol=0.3)


def test_set_parameters_keeps_the_process_continuous_and_rescales():
    turb = DrydenTurbulence((2.0, 2.0, 2.0), (300.0, 300.0, 300.0), seed=2)
    turb.sample(V, DT, 100)
    ref = DrydenTurbulence((2.0, 2.0, 2.0), (300.0, 300.0, 300.0), seed=2)
    ref.sample(V, DT, 100)
    turb.set_parameters(sigma_m_s=(4.0, 4.0, 4.0))  # σ only: outputs exactly scale
    np.testing.assert_allclose(turb.sample(V, DT, 50), 2.0 * ref.sample(V, DT, 50), rtol=1e-12)
    before = turb.step(V, DT)
    turb.set_parameters(length_m=(303.0, 303.0, 303.0))  # 1 % longer: no jump
    after = turb.step(V, DT)
    # One 0.5 m step moves a gust by ~σ√(2Δs/L) ≈ 0.23 m/s at σ = 4; a restart would jump by
    # ~σ.
    assert np.all(np.abs(after - before) < 0.5)
    np.testing.assert_allclose(np.diag(turb.output_covariance())[:3], 16.0, rtol=1e-10)


def test_from_mil_and_set_height():
    turb = DrydenTurbulence.from_mil(60.0, severity="moderate", span_m=SPAN, seed=1)
    turb.sample(V, DT, 10)
    turb.set_height(30.0)
    from autoland.turbulence import mil_turbulence
    sigma, length = mil_turbulence(30.0, severity="moderate")
    np.testing.assert_allclose(turb.sigma_m_s, sigma)
    np.testing.assert_allclose(turb.length_m, length)
    with pytest.raises(ValueError, match="from_mil"):
        DrydenTurbulence().set_height(30.0)
    vk = VonKarmanTurbulence.from_mil(1000.0, severity="light")
    assert vk.spec == "von-karman"
    assert vk.length_m[0] == pytest.approx(2500 * 0.3048)


def test_calm_gives_exact_zeros():
    y = DrydenTurbulence((0.0, 0.0, 0.0), span_m=SPAN).sample(V, DT, 200)
    assert np.all(y == 0.0)


@pytest.mark.parametrize("kwargs,match", [
    ({"sigma_m_s": (-1.0, 2.0, 2.0)}, "sigma_m_s"),
    ({"sigma_m_s": (1.0, 2.0)}, "sigma_m_s"),
    ({"length_m": (300.0, 0.0, 300.0)}, "length_m"),
    ({"length_m": float("nan")}, "length_m"),
    ({"spec": "MIL-F-8785B"}, "MIL-F-8785C, MIL-HDBK-1797, von-karman"),
    ({"span_m": 0.0}, "span_m"),
    ({"span_m": -3.0}, "span_m"),
    ({"seed": -1}, "seed"),
    ({"seed": 1.5}, "seed"),
])
def test_bad_constructor_input_is_a_clear_value_error(kwargs, match):
    with pytest.raises(ValueError, match=match):
        DrydenTurbulence(**kwargs)


@pytest.mark.parametrize("args,match", [
    ((0.0, DT, 10), "airspeed_m_s"), ((-5.0, DT, 10), "airspeed_m_s"),
    ((float("inf"), DT, 10), "airspeed_m_s"), ((V, 0.0, 10), "dt_s"),
    ((V, -0.1, 10), "dt_s"), ((V, DT, 0), "n must be"), ((V, DT, 2.5), "n must be"),
    (("fast", DT, 10), "airspeed_m_s"),
])
def test_bad_call_input_is_a_clear_value_error(args, match):
    turb = DrydenTurbulence()
    with pytest.raises(ValueError, match=match):
        turb.sample(*args)
    if "n must" not in match:
        with pytest.raises(ValueError, match=match):
            turb.step(*args[:2])
