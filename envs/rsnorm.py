"""RSNorm: running-statistics observation normalisation (SimBa, Lee et al. 2025; paper B.4).

:class:`RunningMeanStd` keeps a per-dimension running mean and variance, starting from mean 0,
variance 1 and a pseudo-count of 1e-4, and merges each batch with the parallel-variance
formula (Chan et al.). For one observation at a time this is the paper's Eq. (1):
``mu_t = mu_{t-1} + delta / t`` and ``var_t = (t-1)/t * (var_{t-1} + delta^2 / t)``, up to
the 1e-4 pseudo-count. :meth:`RunningMeanStd.normalize` is Eq. (2):
``(x - mean) / sqrt(var + 1e-8)``.

:class:`RSNormObservation` applies it to a Box-observation env. With ``update=True`` every
observation (from ``reset`` and ``step``) first updates the statistics and is then
normalised with them; ``update=False`` freezes them (evaluation). An evaluation env can share
the training env's statistics by passing ``stats=train_wrapper.stats``.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

EPSILON = 1e-8
"""Added to the variance before the square root in :meth:`RunningMeanStd.normalize`."""


class RunningMeanStd:
    """Per-dimension running mean and variance of a stream of vectors of ``shape``."""

    def __init__(self, shape: tuple[int, ...], initial_count: float = 1e-4) -> None:
        self.mean = np.zeros(shape, dtype=np.float64)
        self.var = np.ones(shape, dtype=np.float64)
        self.count = float(initial_count)

    def update(self, batch: np.ndarray) -> None:
        """Merge a batch ``[n, *shape]`` (or one vector of ``shape``) into the statistics."""
        batch = np.asarray(batch, dtype=np.float64)
        if batch.shape == self.mean.shape:
            batch = batch[None]
        n = batch.shape[0]
        if n == 0:
            return
        batch_mean = batch.mean(axis=0)
        batch_var = batch.var(axis=0)
        total = self.count + n
        delta = batch_mean - self.mean
        # Parallel variance: combine the two sums of squared deviations (M2) and the shift.
        m2 = self.var * self.count + batch_var * n + delta**2 * self.count * n / total
        self.mean = self.mean + delta * n / total
        self.var = m2 / total
        self.count = total

    def normalize(self, x: np.ndarray) -> np.ndarray:
        """``(x - mean) / sqrt(var + 1e-8)`` with the current statistics (float64)."""
        return (np.asarray(x, dtype=np.float64) - self.mean) / np.sqrt(self.var + EPSILON)


class RSNormObservation(gym.ObservationWrapper, gym.utils.RecordConstructorArgs):
    """Normalise Box observations with running statistics (frozen when ``update=False``).

    The observation space becomes an unbounded float32 Box of the same shape. Dict
    observations are refused: normalising goals would break ``compute_reward`` (HER).
    """

    def __init__(
        self, env: gym.Env, update: bool = True, stats: RunningMeanStd | None = None
    ) -> None:
        gym.utils.RecordConstructorArgs.__init__(self, update=update, stats=stats)
        gym.ObservationWrapper.__init__(self, env)
        space = env.observation_space
        if not isinstance(space, spaces.Box):
            raise TypeError(f"RSNormObservation needs a Box observation space, got {space}")
        self.update = update
        self.stats = stats if stats is not None else RunningMeanStd(space.shape)
        if self.stats.mean.shape != space.shape:
            raise ValueError(f"stats of shape {self.stats.mean.shape} for space {space.shape}")
        self.observation_space = spaces.Box(-np.inf, np.inf, space.shape, np.float32)

    def observation(self, observation: Any) -> np.ndarray:
        if self.update:
            self.stats.update(observation)
        return self.stats.normalize(observation).astype(np.float32)
