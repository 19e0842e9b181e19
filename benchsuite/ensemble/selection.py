"""Which ensemble member acts, bootstraps or learns: uniform over the active set, or greedy.

Pure functions over the active set (original member indices, ascending). Randomness comes
only from the ``numpy.random.Generator`` passed in, so a seeded caller gets reproducible
selections and a checkpoint of that generator resumes them exactly.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def _check_nonempty(active: Sequence[int]) -> None:
    if len(active) == 0:
        raise ValueError("cannot select from an empty active set")


def uniform(active: Sequence[int], rng: np.random.Generator) -> int:
    """One member drawn uniformly from ``active``."""
    _check_nonempty(active)
    return int(active[int(rng.integers(len(active)))])


def uniform_per_sample(active: Sequence[int], n: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` independent uniform draws from ``active``: int64 array ``[n]`` of member indices."""
    _check_nonempty(active)
    return np.asarray(active, dtype=np.int64)[rng.integers(len(active), size=n)]


def greedy(active: Sequence[int], scores: Sequence[float] | np.ndarray) -> int:
    """The member of ``active`` with the highest score; ``scores[e]`` belongs to ``active[e]``.

    Ties go to the earliest member in ``active`` (the lowest original index).
    """
    _check_nonempty(active)
    scores = np.asarray(scores, dtype=np.float64)
    if scores.shape != (len(active),):
        raise ValueError(f"expected {len(active)} scores, got shape {scores.shape}")
    return int(active[int(np.argmax(scores))])
