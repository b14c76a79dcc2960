"""Sub-pixel centres of point-source images, and the bound on how well they can be found.

Three estimators work on background-subtracted pixel windows (pixel (i, j) covers
[i − ½, i + ½] × [j − ½, j + ½], centres at integers, as in :mod:`autoland.sensor.camera`):

``cog``
    Intensity-weighted mean (centre of gravity). Unbiased for a window much wider than the
    PSF; a window of only ±1 px is biased by 0.1–0.4 px when σ_psf ≥ 0.7 px, and any
    window is biased when the PSF is undersampled (σ_psf ≲ 0.3 px) because the pixel grid
    quantises it (docs/references.md, "Centroiding point sources"). The default window is
    ±⌈3σ⌉ px.
``parabola``
    Three-point log-parabola per axis through the peak pixel and its neighbours (the
    Gaussian interpolation); ≤ 0.001 px biased for σ_psf ≥ 0.7 px, biased when undersampled.
``gauss``
    Weighted least-squares fit (Gauss–Newton) of the pixel-integrated Gaussian model
    A·g_u ⊗ g_v + B with the camera's known σ_psf: unbiased at any sampling, because the
    model is the pixel integral itself, and near the Cramér–Rao bound. Saturated pixels are
    left out of the fit, so a saturated image is centred on its unsaturated wings.

:func:`centroid_crlb_px` gives the Cramér–Rao bound of the centre for the same model
(Gaussian noise of variance μ + σ_read²): the "theoretical centroid error". At high SNR with
negligible background it tends to σ_psf' / √N (σ_psf'² = σ_psf² + 1/12 for pixelation), the
photon-limited figure; with background it follows Thompson, Larson & Webb (2002).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import ndtr

from autoland.vision._kernels import gauss_fit

FloatArray = NDArray[np.float64]
CENTROID_METHODS = ("cog", "parabola", "gauss")
_SQRT_2PI = np.sqrt(2.0 * np.pi)


def _profiles(coords: FloatArray, centre: FloatArray, sigma: float):
    """Pixel-integrated 1-D Gaussian profiles (n, m) and their derivative in the centre.

    ``coords`` (n, m) are consecutive pixel centres; the m + 1 pixel edges are shared.
    """
    edges = np.empty((coords.shape[0], coords.shape[1] + 1))
    edges[:, :-1] = coords - 0.5
    edges[:, -1] = coords[:, -1] + 0.5
    t = (edges - centre[:, None]) / sigma
    cdf = ndtr(t)
    pdf = np.exp(-0.5 * t * t)
    g = cdf[:, 1:] - cdf[:, :-1]
    dg = -(pdf[:, 1:] - pdf[:, :-1]) / (_SQRT_2PI * sigma)
    return g, dg


def centroid_cog(windows: ArrayLike, u0: ArrayLike, v0: ArrayLike,
                 valid: ArrayLike | None = None) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Centre of gravity of background-subtracted windows.

    Parameters
    ----------
    windows : array (n, m, m)
        Background-subtracted charge [e⁻].
    u0, v0 : array (n,)
        Column and row of each window's top-left pixel [px].
    valid : array (n, m, m) of bool, optional
        Pixels to use.

    Returns
    -------
    u, v : ndarray (n,)
        Centres [px] (NaN where the summed signal is not positive).
    flux : ndarray (n,)
        Summed signal [e⁻].
    """
    w = np.asarray(windows, dtype=float)
    if valid is not None:
        w = np.where(valid, w, 0.0)
    m = w.shape[-1]
    idx = np.arange(m, dtype=float)
    flux = w.sum(axis=(1, 2))
    with np.errstate(invalid="ignore", divide="ignore"):
        du = np.einsum("nij,j->n", w, idx) / flux
        dv = np.einsum("nij,i->n", w, idx) / flux
    bad = ~(flux > 0)
    du[bad] = np.nan
    dv[bad] = np.nan
    return np.asarray(u0, float) + du, np.asarray(v0, float) + dv, flux


def centroid_parabola(windows: ArrayLike, u0: ArrayLike, v0: ArrayLike):
    """Three-point log-parabola centre through the window's central pixel.

    Parameters
    ----------
    windows : array (n, m, m)
        Background-subtracted charge [e⁻], the peak pixel at the centre (m odd).
    u0, v0 : array (n,)
        Column and row of each window's top-left pixel [px].

    Returns
    -------
    u, v : ndarray (n,)
        Centres [px]; NaN where a neighbour is not positive.
    """
    w = np.asarray(windows, dtype=float)
    c = w.shape[-1] // 2
    with np.errstate(invalid="ignore", divide="ignore"):
        lw = np.log(np.where(w > 0, w, np.nan))
        row = lw[:, c, c - 1 : c + 2]
        col = lw[:, c - 1 : c + 2, c]

        def vertex(t):
            den = t[:, 0] - 2 * t[:, 1] + t[:, 2]
            d = 0.5 * (t[:, 0] - t[:, 2]) / den
            return np.where((den < 0) & (np.abs(d) <= 1.0), d, np.nan)

        du, dv = vertex(row), vertex(col)
    return np.asarray(u0, float) + c + du, np.asarray(v0, float) + c + dv


def centroid_gauss(
    windows: ArrayLike,
    u0: ArrayLike,
    v0: ArrayLike,
    sigma_px: float,
    variance: ArrayLike,
    valid: ArrayLike | None = None,
    init_uv: ArrayLike | None = None,
    iterations: int = 8,
    tolerance_px: float = 1e-3,
) -> dict[str, FloatArray]:
    """Fit A·g_u ⊗ g_v + B (pixel-integrated Gaussian, known σ) by weighted Gauss–Newton.

    Parameters
    ----------
    windows : array (n, m, m)
        Charge [e⁻] (background need not be subtracted: B is fitted).
    u0, v0 : array (n,)
        Column and row of each window's top-left pixel [px].
    sigma_px : float
        PSF standard deviation [px].
    variance : array broadcastable to (n, m, m)
        Per-pixel noise variance for the weights [e⁻²].
    valid : array (n, m, m) of bool, optional
        Pixels to fit (exclude saturated and off-sensor pixels).
    init_uv : array (n, 2), optional
        Starting centre [px]; the window centre by default.
    iterations : int
        Most Gauss–Newton steps (each step's shift is limited to 1 px).
    tolerance_px : float
        Stop when no centre moves by more than this [px].

    Returns
    -------
    dict
        ``u``, ``v`` [px], ``amplitude`` (total source charge) [e⁻], ``background`` [e⁻/px],
        ``ok`` (bool: converged to finite values inside the window), ``sigma_u``,
        ``sigma_v`` (formal standard errors [px]).

    Notes
    -----
    The windows are fitted together by a compiled kernel
    (:func:`autoland.vision._kernels.gauss_fit`): every window takes the same number of
    steps, until none moves by more than ``tolerance_px``. Each step solves the 4×4 normal
    equations (scaled to unit diagonal, ridge 10⁻⁹) by Gaussian elimination; a window whose
    step is not finite is marked not ``ok``.
    """
    d = np.ascontiguousarray(windows, dtype=float)
    n, m, _ = d.shape
    u0 = np.ascontiguousarray(np.broadcast_to(np.asarray(u0, dtype=float), (n,)))
    v0 = np.ascontiguousarray(np.broadcast_to(np.asarray(v0, dtype=float), (n,)))
    var = np.ascontiguousarray(np.broadcast_to(np.asarray(variance, dtype=float), d.shape))
    ok_px = (np.ones(d.shape, dtype=bool) if valid is None
             else np.ascontiguousarray(np.broadcast_to(np.asarray(valid, dtype=bool), d.shape)))
    if init_uv is None:
        iu = u0 + (m - 1) / 2.0
        iv = v0 + (m - 1) / 2.0
    else:
        init = np.asarray(init_uv, dtype=float).reshape(n, 2)
        iu, iv = init[:, 0].copy(), init[:, 1].copy()
    u, v, amp, bg, ok, su, sv = gauss_fit(d, var, ok_px, u0, v0, iu, iv, float(sigma_px),
                                          int(iterations), float(tolerance_px))
    return {"u": u, "v": v, "amplitude": amp, "background": bg, "ok": ok,
            "sigma_u": su, "sigma_v": sv}


def centroid_crlb_px(
    signal_e: float,
    background_e: float,
    read_noise_e: float,
    sigma_px: float,
    phase_px: tuple[float, float] = (0.0, 0.0),
    half_px: int | None = None,
) -> float:
    """Cramér–Rao bound of one coordinate of a point source's centre [px].

    Model: pixel-integrated Gaussian of total charge S on a flat background B per pixel,
    unknowns (u, v, S, B), Gaussian noise of variance μ_i + σ_read² per pixel.

    Parameters
    ----------
    signal_e : float
        Source charge S [e⁻].
    background_e : float
        Background + dark charge per pixel B [e⁻].
    read_noise_e : float
        Read noise [e⁻].
    sigma_px : float
        PSF standard deviation [px].
    phase_px : (float, float)
        Sub-pixel offset of the centre from a pixel centre [px].
    half_px : int, optional
        Half size of the pixel window the information is summed over [px].

    Returns
    -------
    float
        Standard deviation bound of the u coordinate [px].
    """
    r = half_px if half_px is not None else _default_half_px(sigma_px)
    idx = np.arange(-r, r + 1, dtype=float)
    gx, dgx = _profiles(idx[None], np.array([phase_px[0]]), sigma_px)
    gy, dgy = _profiles(idx[None], np.array([phase_px[1]]), sigma_px)
    gx, dgx, gy, dgy = gx[0], dgx[0], gy[0], dgy[0]
    shape = gy[:, None] * gx[None, :]
    mu = signal_e * shape + background_e
    var = mu + read_noise_e**2
    jac = np.stack([signal_e * gy[:, None] * dgx[None, :], signal_e * dgy[:, None] * gx[None, :],
                    shape, np.ones_like(shape)])
    fisher = np.einsum("pij,qij,ij->pq", jac, jac, 1.0 / var)
    return float(np.sqrt(np.linalg.inv(fisher)[0, 0]))


def _default_half_px(sigma_px: float) -> int:
    return int(np.ceil(4 * sigma_px)) + 2


@lru_cache(maxsize=16)
def _centred_design(sigma_px: float, half_px: int) -> tuple[FloatArray, FloatArray]:
    """For a source centred on a pixel: its pixel shape (m, m) and the outer products of the
    Fisher information's unit derivatives (∂/∂u, ∂/∂v per unit charge, ∂/∂S, ∂/∂B), flattened
    to (16, m·m)."""
    idx = np.arange(-half_px, half_px + 1, dtype=float)
    g, dg = _profiles(idx[None], np.zeros(1), sigma_px)
    g, dg = g[0], dg[0]
    shape = g[:, None] * g[None, :]
    unit = np.stack([g[:, None] * dg[None, :], dg[:, None] * g[None, :], shape,
                     np.ones_like(shape)])
    return shape, np.einsum("pij,qij->pqij", unit, unit).reshape(16, -1)


def centroid_crlb_px_batch(
    signal_e: ArrayLike, background_e: ArrayLike, read_noise_e: float, sigma_px: float
) -> FloatArray:
    """:func:`centroid_crlb_px` for many sources centred on pixels, in one array operation.

    Parameters
    ----------
    signal_e, background_e : array (n,)
        Source charge S and background + dark charge per pixel B of each source [e⁻].
    read_noise_e, sigma_px : float
        Read noise [e⁻] and PSF standard deviation [px].

    Returns
    -------
    ndarray (n,)
        Standard deviation bound of the u coordinate [px], equal to the scalar function's.
    """
    s = np.atleast_1d(np.asarray(signal_e, dtype=float))
    b = np.broadcast_to(np.asarray(background_e, dtype=float), s.shape)
    shape, products = _centred_design(float(sigma_px), _default_half_px(sigma_px))
    inv_var = 1.0 / (s[:, None] * shape.ravel() + b[:, None] + read_noise_e**2)
    fisher = (inv_var @ products.T).reshape(s.size, 4, 4)
    # The centre derivatives carry the charge: ∂μ/∂u = S · (unit derivative).
    scale = np.ones((s.size, 4))
    scale[:, :2] = s[:, None]
    fisher *= scale[:, :, None] * scale[:, None, :]
    return np.sqrt(np.linalg.inv(fisher)[:, 0, 0])
