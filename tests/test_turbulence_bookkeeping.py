"""The σ/L bookkeeping of the turbulence model against the full rebuild, bit for bit.

:meth:`DrydenTurbulence.set_parameters` (and so ``set_height``) recomputes only what a change
of σ or L touches, with the LAPACK calls of scipy's Lyapunov solver made directly. The
reference here rebuilds the whole model on every call exactly as construction did before that
bookkeeping existed: scipy's ``solve_continuous_lyapunov`` and every index structure made
afresh. Equality is exact (``array_equal``): the two paths perform the same floating-point
operations, so any difference is a bug, not rounding.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg

from autoland.turbulence import DrydenTurbulence, VonKarmanTurbulence, dryden, spectra


def scipy_lyapunov(a, bbt):
    """The library Bartels–Stewart solve, symmetrised as the model uses it."""
    p = scipy.linalg.solve_continuous_lyapunov(a, -bbt)
    return 0.5 * (p + p.T)


def reference_unit_variance(zeros_m, poles_m):
    a, b, c = spectra.cascade(zeros_m, poles_m, 1.0)
    p = scipy_lyapunov(a, np.outer(b, b))
    return a, b, c / math.sqrt(float(c @ p @ c))


def reference_build(self) -> None:
    """The full rebuild: every part of the model computed afresh, with scipy's Lyapunov solver."""
    spec, b = self._spec, self._span
    scale = np.array([1.0, 2.0, 2.0]) if spec == "MIL-HDBK-1797" else np.ones(3)
    l_u, l_v, l_w = self._length * scale
    self._effective_length = np.array([l_u, l_v, l_w])
    if spec == "von-karman":
        channels = [
            reference_unit_variance(tuple(z * l_u for z in spectra.VK_U_ZEROS),
                           tuple(p * l_u for p in spectra.VK_U_POLES)),
            reference_unit_variance(tuple(z * l_v for z in spectra.VK_V_ZEROS),
                           tuple(p * l_v for p in spectra.VK_V_POLES)),
            reference_unit_variance(tuple(z * l_w for z in spectra.VK_V_ZEROS),
                           tuple(p * l_w for p in spectra.VK_V_POLES)),
        ]
    else:
        s3 = math.sqrt(3.0)
        channels = [
            spectra.cascade((), (l_u,), math.sqrt(2.0 * l_u)),
            spectra.cascade((s3 * l_v,), (l_v, l_v), math.sqrt(l_v)),
            spectra.cascade((s3 * l_w,), (l_w, l_w), math.sqrt(l_w)),
        ]
    sizes = [len(ch[1]) for ch in channels]
    n_lin = sum(sizes)
    n = n_lin + (dryden._N_RATE if b is not None else 0)
    n_out = 6 if b is not None else 3
    a = np.zeros((n, n))
    bm = np.zeros((n, 4))
    c = np.zeros((n_out, n))
    groups: list[list[int]] = []
    start = 0
    for k, (ak, bk, ck) in enumerate(channels):
        idx = list(range(start, start + sizes[k]))
        a[np.ix_(idx, idx)] = ak
        bm[idx, k] = bk
        c[k, idx] = self._sigma[k] * ck
        groups.append(idx)
        start += sizes[k]
    if b is not None:
        s_q, s_r = dryden.RATE_SIGNS[spec]
        i_r, i_q, i_p = n_lin, n_lin + 1, n_lin + 2
        for i_state, k_src, tau, sign, row in ((i_r, 1, 3.0 * b / math.pi, s_r, 5),
                                                (i_q, 2, 4.0 * b / math.pi, s_q, 4)):
            src = groups[k_src]
            c_unit = channels[k_src][2]
            a[i_state, src] = c_unit / tau
            a[i_state, i_state] = -1.0 / tau
            sig = self._sigma[k_src]
            c[row, src] = sign * sig * c_unit / tau
            c[row, i_state] = -sign * sig / tau
            groups[k_src] = src + [i_state]
        tau_p = 4.0 * b / math.pi
        a[i_p, i_p] = -1.0 / tau_p
        bm[i_p, 3] = 1.0 / tau_p
        k_p = (self._sigma[2] * math.sqrt(0.8 * math.pi / l_w)
               * (math.pi * l_w / (4.0 * b)) ** (1.0 / 6.0))
        c[3, i_p] = k_p
        groups.append([i_p])
    p = np.zeros((n, n))
    for grp in groups:
        ix = np.ix_(grp, grp)
        bg = bm[grp]
        p[ix] = scipy_lyapunov(a[ix], bg @ bg.T)
    # Balance: scale every state to unit stationary variance (keeps A lower triangular and
    # makes its entries O(1/τ), which is what the Taylor exponential wants).
    d = np.sqrt(np.diag(p))
    a = a * d[None, :] / d[:, None]
    bm = bm / d[:, None]
    c = c * d[None, :]
    p = p / np.outer(d, d)
    chol_p = np.zeros((n, n))
    for grp in groups:
        ix = np.ix_(grp, grp)
        chol_p[ix] = np.linalg.cholesky(p[ix])
    self._a, self._b, self._c, self._p, self._chol_p = a, bm, c, p, chol_p
    self._groups = groups
    self._n_state = n
    self._n_cols = n_lin + dryden._N_RATE
    owner = {i: grp for grp in groups for i in grp}
    self._structure = (list(range(n)),
                       [tuple(j for j in owner[i] if j < i) for i in range(n)],
                       [tuple(j for j in owner[i] if j <= i) for i in range(n)])
    self._mask = np.zeros((n, n), dtype=bool)
    for grp in groups:
        self._mask[np.ix_(grp, grp)] = True
    self._mask &= np.tri(n, dtype=bool)
    self._off_mask = ~self._mask
    self._out_terms = [(tuple(j for j in range(n) if c[o, j] != 0.0),
                        [float(c[o, j]) for j in range(n) if c[o, j] != 0.0])
                       for o in range(n_out)]
    self._kernel, self._coef_index = dryden._make_kernel(n, self._structure,
                                                  [idx for idx, _ in self._out_terms])
    self._out_coef = [v for _, coef in self._out_terms for v in coef]
    self._powers = dryden._matrix_powers(a)
    self._norm_a = float(np.max(np.sum(np.abs(a), axis=0)))
    self._cache = {}
    self._disc = None


def reference_set_parameters(self, sigma_m_s=None, length_m=None) -> None:
    """Every change of σ or L is a full rebuild (the state re-coloured when L changes)."""
    sigma = self._sigma if sigma_m_s is None else np.asarray(sigma_m_s, dtype=float)
    length = self._length if length_m is None else np.asarray(length_m, dtype=float)
    same_length = np.array_equal(length, self._length)
    old_chol = self._chol_p
    self._sigma, self._length = sigma, length
    if same_length:
        keep = self._chol_p, self._p, self._cache, self._disc
        reference_build(self)
        self._chol_p, self._p, self._cache, self._disc = keep
        return
    white = scipy.linalg.solve_triangular(old_chol, np.asarray(self._x), lower=True)
    reference_build(self)
    self._x = (self._chol_p @ white).tolist()


class ReferenceDryden(DrydenTurbulence):
    _build = reference_build
    set_parameters = reference_set_parameters


class ReferenceVonKarman(VonKarmanTurbulence):
    _build = reference_build
    set_parameters = reference_set_parameters


def _heights() -> list[float]:
    """A descent through the medium-altitude band (σ only changes), the 1000–2000 ft blend
    and the low-altitude band (σ and L change), level segments (nothing changes) and the
    ground, where the loop clamps the height at 3 m."""
    down = list(np.linspace(760.0, 620.0, 8)) + [620.0] * 3 + list(np.linspace(600.0, 3.0, 60))
    return down + [3.0] * 6 + [40.0, 40.0, 35.5]


def _gusts(turb: DrydenTurbulence, seed: int) -> np.ndarray:
    # Airspeed wandering by more than the step-length tolerance, so discretisations are made
    # and kept across the height changes as in the closed loop.
    rng = np.random.default_rng(seed)
    out = []
    for h in _heights():
        for v in 25.0 + rng.normal(0.0, 0.3, 12):
            out.append(turb.step(v, 1.0 / 120.0))
        turb.set_height(h)
    return np.array(out)


CASES = [
    (DrydenTurbulence, ReferenceDryden, "MIL-F-8785C", 3.0),
    (DrydenTurbulence, ReferenceDryden, "MIL-F-8785C", None),
    (DrydenTurbulence, ReferenceDryden, "MIL-HDBK-1797", 3.0),
    (VonKarmanTurbulence, ReferenceVonKarman, "von-karman", 3.0),
]


@pytest.mark.parametrize(("cls", "ref_cls", "spec", "span"), CASES)
def test_gusts_through_height_changes_equal_the_full_rebuild(cls, ref_cls, spec, span):
    made = []
    for klass in (cls, ref_cls):
        turb = klass.from_mil(780.0, wind_speed_20ft_m_s=7.7, severity="moderate", spec=spec,
                              span_m=span, seed=11)
        turb.step_length_rtol = 5e-3
        made.append(_gusts(turb, seed=5))
    fast, ref = made
    assert fast.shape == ref.shape
    assert np.array_equal(fast, ref)


def test_direct_lapack_lyapunov_is_scipys_bit_for_bit():
    turb = DrydenTurbulence.from_mil(50.0, severity="severe", span_m=2.5, seed=0)
    vk = VonKarmanTurbulence.from_mil(50.0, severity="severe", span_m=2.5, seed=0)
    checked = 0
    for h in (4.0, 37.0, 150.0, 300.0, 450.0, 900.0):
        for model in (turb, vk):
            model.set_height(h)
            # The unbalanced per-group problems the model solves: A and BBᵀ in the balanced
            # coordinates scaled back (any stable lower-triangular A serves the purpose).
            for grp in model._groups:
                ix = np.ix_(grp, grp)
                a = model._a[ix] * (1.0 + 0.1 * h)
                bg = model._b[grp]
                bbt = bg @ bg.T
                assert np.array_equal(dryden._lyapunov(a, bbt), scipy_lyapunov(a, bbt))
                checked += 1
    assert checked == 6 * (4 + 4)
    # The 1×1 groups (u, and p with rates) over a wide range of poles and gains.
    rng = np.random.default_rng(4)
    for a11, b1 in zip(-(10.0 ** rng.uniform(-4, 2, 500)), 10.0 ** rng.uniform(-4, 2, 500),
                       strict=True):
        a, bbt = np.array([[a11]]), np.array([[b1 * b1]])
        assert np.array_equal(dryden._lyapunov(a, bbt), scipy_lyapunov(a, bbt))


def test_unchanged_and_sigma_only_changes_do_not_rebuild(monkeypatch):
    turb = DrydenTurbulence.from_mil(700.0, severity="moderate", span_m=3.0, seed=3)
    turb.step(25.0, 1.0 / 120.0)
    disc = turb._disc
    builds = []
    real_build = DrydenTurbulence._build
    monkeypatch.setattr(DrydenTurbulence, "_build",
                        lambda self: (builds.append(1), real_build(self))[1])
    turb.set_height(700.0)  # same σ and L
    turb.set_height(650.0)  # medium altitude: σ from the table, L fixed
    assert builds == []
    assert turb._disc is disc
    turb.set_height(100.0)  # low altitude: L changes
    assert builds == [1]


def _count_discretisations(turb: DrydenTurbulence, speeds) -> tuple[int, list[float]]:
    made, lengths = [], []
    original = turb._discretisation

    def counting(ds):
        if ds not in turb._cache:
            made.append(ds)
        return original(ds)

    turb._discretisation = counting
    for v in speeds:
        turb.step(v, 1.0 / 120.0)
        lengths.append(turb._disc.ds)
    del turb._discretisation
    return len(made), lengths


def test_step_length_grid_makes_each_grid_length_once():
    # An airspeed jittering by ±1 % about a slow drift, as in the loop's turbulence.
    rng = np.random.default_rng(2)
    speeds = 25.0 + np.linspace(0.0, -2.0, 6000) + rng.normal(0.0, 0.25, 6000)
    band = DrydenTurbulence.from_mil(60.0, wind_speed_20ft_m_s=7.7, span_m=3.0, seed=1)
    band.step_length_rtol = 5e-3
    grid = DrydenTurbulence.from_mil(60.0, wind_speed_20ft_m_s=7.7, span_m=3.0, seed=1)
    grid.step_length_grid = 5e-3
    n_band, _ = _count_discretisations(band, speeds)
    n_grid, lengths = _count_discretisations(grid, speeds)
    true = speeds / 120.0
    # Each step advances a grid length within a factor (1 + g)^±½ of V·dt (plus rounding).
    assert np.all(np.abs(np.log(np.array(lengths) / true)) <= 0.5 * math.log1p(5e-3) + 1e-12)
    cells = len(set(lengths))
    # Grid lengths recur and are found in the cache (32 entries, least recently used out,
    # more than the ±3 σ jitter spans): each is made once, against one discretisation per
    # band crossing without the grid.
    assert n_grid == cells
    assert n_band > 10 * n_grid
    # Default (0): nothing snapped, the step-length band as before.
    assert DrydenTurbulence().step_length_grid == 0.0


def test_step_length_grid_keeps_the_process_stationary():
    # Every snapped step is an exact discretisation of its own length: P is preserved.
    turb = DrydenTurbulence(seed=3, span_m=3.0)
    turb.step_length_grid = 5e-3
    _, _, _, p = turb.continuous_model()
    for v in (20.0, 24.9, 25.0, 25.1, 31.0):
        turb.step(v, 1.0 / 120.0)
        phi, g = turb._disc.phi, turb._disc.g
        np.testing.assert_allclose(phi @ p @ phi.T + g @ g.T, p, atol=1e-13)
