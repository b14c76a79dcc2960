"""numba compilation shared by the compiled kernels of :mod:`autoland.sensor` and
:mod:`autoland.vision`, and the scalar helpers both inline.

Compilation happens on first use and is cached on disk (``cache=True``) in ``__pycache__``
beside the module that defines a kernel, or in numba's user-wide cache directory where that one
is read-only; when no cache directory is writable at all the kernels compile in memory in each
process. Without numba the same functions run as plain Python: correct, but some thousand times
slower, and a warning says so.
"""

from __future__ import annotations

import math
import warnings

try:  # pragma: no cover - exercised by the environment, not by a test
    import numba
except ImportError:  # pragma: no cover
    numba = None
    warnings.warn("numba is not installed: the photomatrix and detector kernels run as plain "
                  "Python (very slow); pip install numba", RuntimeWarning, stacklevel=2)

HAVE_NUMBA = numba is not None
SQRT1_2 = 0.7071067811865476
SQRT_2PI = 2.5066282746310002


def jit(fn=None, **options):
    """``numba.njit`` with an on-disk cache when a cache directory can be written, and IEEE
    division (x / 0 gives ±inf or NaN, as in NumPy, instead of raising).

    Parameters
    ----------
    fn : callable, optional
        The function to compile; without it, a decorator taking the function.
    **options
        Further ``numba.njit`` options (e.g. ``fastmath``, ``inline``).

    Returns
    -------
    callable
        The compiled function (the function itself without numba).
    """
    if fn is None:
        return lambda f: jit(f, **options)
    if numba is None:  # pragma: no cover
        return fn
    options = {"nogil": True, "error_model": "numpy", **options}
    try:
        return numba.njit(cache=True, **options)(fn)
    except RuntimeError:  # "cannot cache function ...: no locator available"
        return numba.njit(cache=False, **options)(fn)


def inline(fn):
    """A helper kernel inlined into its callers (no call, no reference counting per call).

    Parameters
    ----------
    fn : callable
        The helper to compile.

    Returns
    -------
    callable
        The compiled helper.
    """
    return jit(fn, inline="always")


@inline
def ndtr(a):
    """Standard normal CDF Φ(a) (the cephes/scipy ``ndtr`` algorithm on libm erf/erfc).

    Parameters
    ----------
    a : float
        Argument [-].

    Returns
    -------
    float
        Φ(a) [-].
    """
    x = a * SQRT1_2
    z = abs(x)
    if z < SQRT1_2:
        return 0.5 + 0.5 * math.erf(x)
    y = 0.5 * math.erfc(z)
    return 1.0 - y if x > 0.0 else y
