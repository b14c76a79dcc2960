"""χ² quantiles for the consistency gates of the navigation filter and the pose solver."""

from __future__ import annotations

from functools import lru_cache


@lru_cache(maxsize=64)
def chi2_quantile(dof: int, probability: float) -> float:
    """The value a χ²(``dof``) variable stays below with ``probability``.

    Parameters
    ----------
    dof : int
        Degrees of freedom [-].
    probability : float
        Probability in (0, 1) [-].

    Returns
    -------
    float
        The quantile [-].
    """
    from scipy.special import chdtri  # (scipy.stats costs ~0.6 s to import)

    return float(chdtri(dof, 1.0 - probability))
