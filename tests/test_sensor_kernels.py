"""The compiled kernels of the photomatrix (``autoland.sensor._kernels``) and of the detector
(``autoland.vision._kernels``) against NumPy references.

The kernels do the arithmetic of plain NumPy references in compiled loops; these tests hold
them to it (to rounding where the order of a sum may differ), and check that the random
numbers come from the caller's generator with the statistics the noise model needs.
"""

import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from scipy import ndimage
from scipy.special import ndtr

from autoland import _jit
from autoland.frames import CameraPose, project_points
from autoland.sensor import photomatrix as pmod
from autoland.sensor.camera import SWIR_640, pixel_integrated_gaussian
from autoland.vision import _kernels as vkern
from autoland.vision.centroid import centroid_gauss


def test_normal_cdf_matches_scipy():
    # Both are the cephes algorithm (erf near 0, erfc in the tails); libm's erf/erfc differ
    # from cephes' by a few ulp: 1e-15 absolute, 1e-12 relative down to Φ ≈ 1e-300.
    x = np.linspace(-37.0, 37.0, 20001)
    k = np.array([_jit.ndtr(v) for v in x])
    ref = ndtr(x)
    assert np.max(np.abs(k - ref)) < 1e-15
    tail = ref > 1e-300
    assert np.max(np.abs(k[tail] / ref[tail] - 1)) < 1e-12


def test_uniforms_are_the_generators_float32_stream():
    # Two float32 uniforms per 64-bit word, exactly as Generator.random(dtype=float32) makes
    # them; u1 = 1 - the first half, u2 the second.
    half = 5000
    u1, u2, small, small_log = pmod._uniform_pairs(np.random.default_rng(3), half)
    ref = np.random.default_rng(3).random(2 * half, dtype=np.float32)
    np.testing.assert_array_equal(u1, np.float32(1.0) - ref[:half])
    np.testing.assert_array_equal(u2, ref[half:])
    np.testing.assert_array_equal(small, np.flatnonzero(u1 < np.float32(2.0**-10)))
    assert small_log.shape == small.shape and np.all(small_log < np.log(2.0**-10))


def test_box_muller_normals_have_the_normal_law():
    # 2·10⁶ variates: mean and variance to 5 standard errors, the 4σ and 5σ tail fractions
    # within 5 binomial standard deviations of 2Φ(−k), the largest beyond 5σ (the redrawn
    # small uniforms let it reach past the 5.8σ of a 24-bit uniform).
    rng = np.random.default_rng(7)
    n = 2_000_000
    z = pmod._box_muller(rng, n).astype(float)
    assert abs(z.mean()) < 5 / np.sqrt(n)
    assert abs(z.var() - 1) < 5 * np.sqrt(2 / n)
    for k in (4.0, 5.0):
        p = 2 * ndtr(-k)
        assert abs(np.mean(np.abs(z) > k) - p) < 5 * np.sqrt(p / n) + 1 / n
    # The small-n path (scalar libm in the kernel) and the vectorised one agree to rounding.
    a = pmod._box_muller(np.random.default_rng(1), 9999)
    r, c, s = pmod._normal_pairs(np.random.default_rng(1), 5000)
    b = np.concatenate([r * c, r * s])[:9999]
    np.testing.assert_allclose(a, b, rtol=0, atol=2e-6)


def test_same_seed_same_normals_and_generator_advanced():
    a = np.random.default_rng(5)
    b = np.random.default_rng(5)
    np.testing.assert_array_equal(pmod._box_muller(a, 70000), pmod._box_muller(b, 70000))
    assert a.random() == b.random()


def _gauss_fit_reference(d, u0, v0, sigma, var, valid, init, iterations=8, tol=1e-3):
    """The vectorised NumPy Gauss–Newton the kernel replaced (kept here as the reference)."""
    n, m, _ = d.shape
    wts = np.where(valid, 1.0 / var, 0.0)
    idx = np.arange(m, dtype=float)
    u, v = init[:, 0].copy(), init[:, 1].copy()
    xs, ys = u0[:, None] + idx, v0[:, None] + idx

    def profiles(coords, centre):
        edges = np.empty((coords.shape[0], m + 1))
        edges[:, :-1] = coords - 0.5
        edges[:, -1] = coords[:, -1] + 0.5
        t = (edges - centre[:, None]) / sigma
        cdf, pdf = ndtr(t), np.exp(-0.5 * t * t)
        return cdf[:, 1:] - cdf[:, :-1], -(pdf[:, 1:] - pdf[:, :-1]) / (np.sqrt(2 * np.pi)
                                                                        * sigma)

    ok = np.ones(n, dtype=bool)
    gx, _ = profiles(xs, u)
    gy, _ = profiles(ys, v)
    shape = gy[:, :, None] * gx[:, None, :]
    s11 = np.einsum("nij,nij->n", wts, shape * shape)
    s12 = np.einsum("nij,nij->n", wts, shape)
    s22 = wts.sum(axis=(1, 2))
    t1 = np.einsum("nij,nij->n", wts, shape * d)
    t2 = np.einsum("nij,nij->n", wts, d)
    det = s11 * s22 - s12 * s12
    with np.errstate(invalid="ignore", divide="ignore"):
        amp = (t1 * s22 - t2 * s12) / det
        bg = (s11 * t2 - s12 * t1) / det
    ok &= np.isfinite(amp) & np.isfinite(bg)
    amp, bg = np.where(ok, amp, 0.0), np.where(ok, bg, 0.0)
    jac = np.empty((n, 4, m, m))
    for it in range(iterations + 1):
        gx, dgx = profiles(xs, u)
        gy, dgy = profiles(ys, v)
        shape = gy[:, :, None] * gx[:, None, :]
        jac[:, 0] = amp[:, None, None] * gy[:, :, None] * dgx[:, None, :]
        jac[:, 1] = amp[:, None, None] * dgy[:, :, None] * gx[:, None, :]
        jac[:, 2] = shape
        jac[:, 3] = 1.0
        jf = jac.reshape(n, 4, m * m)
        jw = jf * wts.reshape(n, 1, m * m)
        hess = jw @ jf.transpose(0, 2, 1)
        if it == iterations:
            break
        resid = d - (amp[:, None, None] * shape + bg[:, None, None])
        grad = (jw @ resid.reshape(n, m * m, 1))[..., 0]
        scale = np.sqrt(np.abs(np.einsum("nii->ni", hess))) + 1e-150
        hs = hess / (scale[:, :, None] * scale[:, None, :]) + 1e-9 * np.eye(4)
        step = np.linalg.solve(hs, (grad / scale)[..., None])[..., 0] / scale
        bad = ~np.all(np.isfinite(step), axis=1)
        step[bad] = 0.0
        ok &= ~bad
        step[:, :2] = np.clip(step[:, :2], -1.0, 1.0)
        u, v, amp, bg = u + step[:, 0], v + step[:, 1], amp + step[:, 2], bg + step[:, 3]
        if np.max(np.abs(step[:, :2])) < tol:
            break
    scale = np.sqrt(np.abs(np.einsum("nii->ni", hess))) + 1e-150
    hs = hess / (scale[:, :, None] * scale[:, None, :]) + 1e-9 * np.eye(4)
    cov = np.linalg.inv(hs) / (scale[:, :, None] * scale[:, None, :])
    ok &= ((u >= u0 - 0.5) & (u <= u0 + m - 0.5) & (v >= v0 - 0.5) & (v <= v0 + m - 0.5)
           & (amp > 0))
    return (u, v, amp, bg, np.sqrt(np.abs(cov[:, 0, 0])), np.sqrt(np.abs(cov[:, 1, 1]))), ok


@pytest.mark.slow
@pytest.mark.parametrize("sigma", [0.3, 0.6, 1.2])
def test_gauss_fit_kernel_matches_the_numpy_reference(sigma):
    # Noisy spots of random phase, flux 300–3e5 e⁻, some with saturated (masked) cores; the
    # same Gauss–Newton steps, so the same answer to rounding (1e-9 px, 1e-9 relative).
    rng = np.random.default_rng(int(sigma * 10))
    n, m = 40, 9
    idx = np.arange(m, dtype=float)
    true = 4.0 + rng.uniform(-0.5, 0.5, (n, 2))
    flux = np.exp(rng.uniform(np.log(300), np.log(3e5), n))
    mu = (flux[:, None, None] * pixel_integrated_gaussian(idx, true[:, 1:2], sigma)[:, :, None]
          * pixel_integrated_gaussian(idx, true[:, 0:1], sigma)[:, None, :] + 200.0)
    d = rng.poisson(mu) + 50.0 * rng.standard_normal(mu.shape)
    var = mu + 2500.0
    core = (mu - 200.0) > 0.5 * (mu.max(axis=(1, 2), keepdims=True) - 200.0)
    valid = ~(core & (rng.random(n) < 0.3)[:, None, None])
    u0 = rng.integers(0, 600, n).astype(float)
    v0 = rng.integers(0, 500, n).astype(float)
    init = np.column_stack([u0, v0]) + 4.0 + rng.uniform(-0.3, 0.3, (n, 2))
    fit = centroid_gauss(d, u0, v0, sigma, var, valid, init_uv=init)
    ref, ok = _gauss_fit_reference(d, u0, v0, sigma, var, valid, init)
    for key, r in zip(("u", "v", "amplitude", "background", "sigma_u", "sigma_v"), ref,
                      strict=True):
        np.testing.assert_allclose(fit[key], r, rtol=1e-9, atol=1e-9, err_msg=key)
    np.testing.assert_array_equal(fit["ok"], ok)
    assert ok.mean() > 0.8


def test_labels_are_the_8_connected_components_in_order_of_first_pixel():
    rng = np.random.default_rng(0)
    k, h, w = 3, 40, 50
    mask = rng.random((k, h, w)) < 0.15
    flat = np.flatnonzero(mask)
    comp, nc = vkern.label_components(flat, h, w)
    for i in range(k):
        lab, n = ndimage.label(mask[i], structure=np.ones((3, 3)))
        sel = flat // (h * w) == i
        mine = comp[sel]
        theirs = lab.reshape(-1)[flat[sel] % (h * w)]
        # the same partition ...
        pairs = set(zip(mine.tolist(), theirs.tolist(), strict=True))
        assert len(pairs) == n == len(set(mine.tolist()))
    # ... numbered by first pixel
    first = [flat[np.flatnonzero(comp == c)[0]] for c in range(nc)]
    assert first == sorted(first)


@pytest.mark.parametrize("diff", [False, True])
def test_full_frame_threshold_is_the_float32_map(diff):
    # The pixels above level + k σ(level), computed per pixel in float32 as the NumPy map was.
    rng = np.random.default_rng(1)
    n = 100_003
    level = rng.integers(300, 9000, n).astype(np.uint16)
    win = (level + rng.normal(0, 40, n)).clip(0, 16383).astype(np.uint16)
    ref = (level + rng.normal(0, 40, n)).clip(0, 16383).astype(np.uint16)
    model = np.array([256, 0.27, 0.75, 0.1, 1.3], dtype=np.float32)
    k = np.float32(0.1 + 5 * 1.3)
    lv = level.astype(np.float32)
    sd = np.sqrt(np.maximum((lv - model[0]) * model[1] + model[2], model[2]))
    thr = sd * k + lv
    data = win.astype(np.float32)
    if diff:
        data = data - ref.astype(np.float32) + lv
    expect = np.flatnonzero(data > thr)
    got = vkern.threshold_full(win, ref, diff, level, model, k, 10**6, np.empty(n, np.uint8))
    np.testing.assert_array_equal(got, expect)
    assert expect.size > 10
    capped = vkern.threshold_full(win, ref, diff, level, model, k, 7, np.empty(n, np.uint8))
    np.testing.assert_array_equal(capped, expect[:7])


def test_projection_kernel_matches_frames_and_the_lens_model():
    cam = SWIR_640
    rng = np.random.default_rng(2)
    for _ in range(50):
        a = rng.normal(0, 0.2, 3)
        c, s = np.cos(a), np.sin(a)
        rot = (np.array([[c[0], -s[0], 0], [s[0], c[0], 0], [0, 0, 1]])
               @ np.array([[1, 0, 0], [0, c[1], -s[1]], [0, s[1], c[1]]]))
        pose = CameraPose(rng.normal(0, 50, 3) + [-800, 40, 0], rot)
        pts = rng.normal(0, 200, (6, 3)) + [200, 0, 0]
        uv, ideal, front = cam.project(pts, pose)
        ref_ideal, ref_front = project_points(pts, pose, cam.camera_matrix())
        np.testing.assert_array_equal(front, ref_front)
        np.testing.assert_allclose(ideal, ref_ideal, rtol=0, atol=1e-9)
        np.testing.assert_allclose(uv, cam.distort(ref_ideal), rtol=0, atol=1e-9)


NO_CACHE = """
class NoLocator:
    @classmethod
    def from_function(cls, py_func, py_file):
        return None
"""


@pytest.mark.slow
def test_kernels_work_where_no_cache_can_be_written(tmp_path):
    # A read-only install with no writable user cache: numba finds no cache locator; the
    # kernels must compile in memory instead of failing at import.
    (tmp_path / "nolocator.py").write_text(NO_CACHE)
    code = textwrap.dedent("""
        import numpy as np
        from autoland.sensor import _kernels as k
        from autoland.vision import _kernels as vk
        o = k.roi_origins(np.array([[10.0, 20.0], [np.nan, 1e9]]), 7, 640, 512)
        assert o.tolist() == [[3, 13], [0, 497]], o
        idx = vk.threshold_windows(np.array([1, 9, 2, 8], np.uint16), np.zeros(4, np.uint16),
                                   False, np.zeros(2, np.float32),
                                   np.array([5, 5], np.float32), 2, 10)
        assert idx.tolist() == [1, 3], idx
        print("ok")
    """)
    env = {**os.environ, "NUMBA_CACHE_LOCATOR_CLASSES": "nolocator.NoLocator",
           "PYTHONPATH": os.pathsep.join([str(tmp_path), os.environ.get("PYTHONPATH", "")])}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0 and "ok" in out.stdout, out.stderr
