"""One random generator per run, split per module.

A run's randomness derives from one ``numpy.random.SeedSequence``; each module gets its own
child stream by a fixed index, so adding draws in one module never shifts another's, and a run
is reproducible from its seed alone whatever the number of workers. Campaign runs use
``SeedSequence(campaign_seed, spawn_key=(run_index,))``.
"""

from __future__ import annotations

import numpy as np

# Fixed order: append new streams at the end, never reorder.
MODULE_STREAMS = ("dispersion", "turbulence", "nav", "sensor", "vision", "faults")


def run_seed_sequence(seed: int, run_index: int | None = None) -> np.random.SeedSequence:
    """Seed sequence of one run: the seed alone, or a campaign seed and the run's index.

    Parameters
    ----------
    seed : int
        The run's seed, or the campaign seed.
    run_index : int, optional
        The run's index in its campaign (the spawn key).
    """
    if seed < 0:
        raise ValueError(f"seed {seed}: expected a non-negative integer")
    if run_index is None:
        return np.random.SeedSequence(seed)
    return np.random.SeedSequence(seed, spawn_key=(run_index,))


def module_rngs(seq: np.random.SeedSequence) -> dict[str, np.random.Generator]:
    """One independent generator per module name in :data:`MODULE_STREAMS`.

    Parameters
    ----------
    seq : numpy.random.SeedSequence
        The run's seed sequence (:func:`run_seed_sequence`).
    """
    return {
        name: np.random.default_rng(
            np.random.SeedSequence(seq.entropy, spawn_key=(*seq.spawn_key, i))
        )
        for i, name in enumerate(MODULE_STREAMS)
    }
