"""Statistics for the report: pure functions over numpy arrays.

Shape conventions follow rliable: a score matrix is `(num_runs x num_tasks)`, where
`scores[n, m]` is the final score of run `n` on task `m`. Point estimates use rliable's own
`aggregate_iqm`, `aggregate_mean` and `probability_of_improvement`, so the numbers mean
exactly what they mean in rliable. The stratified bootstrap is implemented here, vectorised,
with the same resampling scheme as `rliable.library.StratifiedBootstrap` (runs resampled with
replacement independently within each task; tasks fixed) and percentile intervals (rliable's
default), because a Python loop over thousands of replications is too slow for a 5 s report.
(`rliable.library` itself imports: pyproject pins pandas<3, against which arch 7 imports;
a test checks these intervals against `rliable.library.get_interval_estimates`.)
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.stats
from rliable import metrics as rly_metrics

FinalMode = Literal["last", "best", "lastK"]
Mark = Literal["best", "second"] | None

_MAX_BOOT_ELEMENTS = 4_000_000  # caps the memory of one vectorised bootstrap chunk


@dataclass(frozen=True)
class Estimate:
    """A point estimate with a (lower, upper) confidence interval."""

    point: float
    low: float
    high: float


def final_score(values: np.ndarray, mode: FinalMode = "lastK", last_k: int = 3) -> float:
    """The final score of one run from its evaluation curve.

    values: (n_evals,) scores in step order; NaN entries (missing) are ignored.
    mode: "last" = the last evaluation; "best" = the maximum over all evaluations;
    "lastK" = the mean of the last `last_k` evaluations (of all of them if fewer).
    Returns NaN when there is no finite value.
    """
    finite = values[np.isfinite(values)]
    if finite.size == 0:
        return float("nan")
    if mode == "last":
        return float(finite[-1])
    if mode == "best":
        return float(finite.max())
    if mode == "lastK":
        if last_k < 1:
            raise ValueError(f"last_k must be >= 1, got {last_k}")
        return float(finite[-last_k:].mean())
    raise ValueError(f"unknown final mode {mode!r}; expected last, best or lastK")


def mean_std(values: np.ndarray) -> tuple[float, float]:
    """Mean and population standard deviation (ddof=0) of (n,) values; NaNs if n == 0."""
    if values.size == 0:
        return float("nan"), float("nan")
    return float(values.mean()), float(values.std())


def t_interval(values: np.ndarray, size: float = 0.95) -> Estimate | None:
    """Student-t interval of the mean of (n,) values (sample std, ddof=1); None if n < 2.

    For one task's few seeds (3 to 10): a percentile bootstrap of so few values is much too
    narrow (it never reaches past the extreme seeds), the t-interval widens as n shrinks.
    """
    n = values.size
    if n < 2:
        return None
    mean = float(values.mean())
    half = t_half_width(n, size) * float(values.std(ddof=1))
    return Estimate(mean, mean - half, mean + half)


def t_half_width(n: int, size: float = 0.95) -> float:
    """The half-width of :func:`t_interval` over n >= 2 values, in sample stds:
    ``t_{n-1}(0.5 + size / 2) / sqrt(n)`` (2.48 for 3 seeds, 0.92 for 7)."""
    return float(scipy.stats.t.ppf(0.5 + size / 2, n - 1) / math.sqrt(n))


def iqm(scores: np.ndarray) -> float:
    """Interquartile mean (25% trimmed mean) over all entries of a (num_runs x num_tasks) matrix."""
    return float(rly_metrics.aggregate_iqm(scores))


def aggregate_mean(scores: np.ndarray) -> float:
    """Mean over tasks of per-task mean scores; scores: (num_runs x num_tasks)."""
    return float(rly_metrics.aggregate_mean(scores))


def probability_of_improvement(scores_x: np.ndarray, scores_y: np.ndarray) -> float:
    """P(X > Y) averaged over tasks, ties counting one half (rliable's definition).

    scores_x: (num_runs_x x num_tasks); scores_y: (num_runs_y x num_tasks).
    """
    return float(rly_metrics.probability_of_improvement(scores_x, scores_y))


def _iqm_batch(samples: np.ndarray) -> np.ndarray:
    """IQM of each (num_runs x num_tasks) slice of samples: (reps, num_runs, num_tasks)."""
    flat = np.sort(samples.reshape(samples.shape[0], -1), axis=1)
    n = flat.shape[1]
    cut = int(0.25 * n)  # scipy.stats.trim_mean's rule: floor(proportion * n) from each end
    return flat[:, cut : n - cut].mean(axis=1)


def _mean_batch(samples: np.ndarray) -> np.ndarray:
    """Aggregate mean of each slice of samples: (reps, num_runs, num_tasks)."""
    return samples.mean(axis=1).mean(axis=1)


def _poi_batch(xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """Probability of improvement per replication; xs: (reps, nx, T), ys: (reps, ny, T)."""
    diff = xs[:, :, None, :] - ys[:, None, :, :]  # [R, nx, ny, T]
    per_task = (diff > 0).mean(axis=(1, 2)) + 0.5 * (diff == 0).mean(axis=(1, 2))  # [R, T]
    return per_task.mean(axis=1)


def _resample_indices(runs: int, tasks: int, reps: int, rng: np.random.Generator) -> np.ndarray:
    """Flat indices into a (runs x tasks) matrix that make a stratified resample of it:
    (reps, runs, tasks), runs drawn within each task (``np.take(scores, indices)``)."""
    rows = rng.integers(0, runs, size=(reps, runs, tasks))
    return rows * tasks + np.arange(tasks)


def _resample(scores: np.ndarray, reps: int, rng: np.random.Generator) -> np.ndarray:
    """Stratified resample: (reps, num_runs, num_tasks), runs drawn within each task."""
    return np.take(scores, _resample_indices(*scores.shape, reps, rng))


def _chunks(reps: int, elements_per_rep: int) -> list[int]:
    size = max(1, _MAX_BOOT_ELEMENTS // max(1, elements_per_rep))
    return [min(size, reps - start) for start in range(0, reps, size)]


def _percentile_ci(samples: np.ndarray, size: float) -> tuple[float, float]:
    alpha = 100.0 * (1.0 - size) / 2.0
    low, high = np.percentile(samples, [alpha, 100.0 - alpha])
    return float(low), float(high)


def bootstrap_ci(
    scores: np.ndarray,
    statistic: Literal["iqm", "mean"],
    reps: int = 2000,
    size: float = 0.95,
    seed: int = 0,
) -> Estimate:
    """Stratified-bootstrap percentile CI for IQM or aggregate mean.

    scores: (num_runs x num_tasks) with num_runs >= 1. Deterministic for a given seed. With
    one run per task a bootstrap over runs has nothing to resample: the interval is NaN (no
    interval), never the zero-width one the resampling would return.
    """
    if scores.ndim != 2 or scores.size == 0:
        raise ValueError(f"scores must be a non-empty (runs x tasks) matrix, got {scores.shape}")
    return bootstrap_cis(scores[np.newaxis], statistic, reps, size, seed)[0]


def bootstrap_cis(
    scores: np.ndarray,
    statistic: Literal["iqm", "mean"],
    reps: int = 2000,
    size: float = 0.95,
    seed: int = 0,
) -> list[Estimate]:
    """:func:`bootstrap_ci` of each matrix ``scores[i]``; scores: (n x num_runs x num_tasks).

    The same estimates as n calls of :func:`bootstrap_ci`: calls with one seed on matrices of
    one shape draw the same resamples, so they are drawn once here and every matrix is read
    through them (the IQM along training bootstraps 20 matrices per algorithm).
    """
    point_fn: Callable[[np.ndarray], float] = iqm if statistic == "iqm" else aggregate_mean
    n, runs, tasks = scores.shape
    if runs < 2:
        return [Estimate(point_fn(m), math.nan, math.nan) for m in scores]
    batch_fn = _iqm_batch if statistic == "iqm" else _mean_batch
    rng = np.random.default_rng(seed)
    parts: list[list[np.ndarray]] = [[] for _ in range(n)]
    for chunk in _chunks(reps, runs * tasks):
        indices = _resample_indices(runs, tasks, chunk, rng)
        for part, matrix in zip(parts, scores, strict=True):
            part.append(batch_fn(np.take(matrix, indices)))
    return [
        Estimate(point_fn(m), *_percentile_ci(np.concatenate(p), size))
        for m, p in zip(scores, parts, strict=True)
    ]


def improvement_ci(
    scores_x: np.ndarray,
    scores_y: np.ndarray,
    reps: int = 2000,
    size: float = 0.95,
    seed: int = 0,
) -> Estimate:
    """Probability of improvement of X over Y with a stratified-bootstrap percentile CI.

    scores_x: (num_runs_x x num_tasks); scores_y: (num_runs_y x num_tasks), same tasks in
    the same column order. X and Y are resampled independently (as rliable's
    StratifiedIndependentBootstrap does). With one run per task on both sides there is
    nothing to resample: the interval is NaN.
    """
    if scores_x.shape[1] != scores_y.shape[1]:
        raise ValueError(f"task counts differ: {scores_x.shape} vs {scores_y.shape}")
    if scores_x.shape[0] < 2 and scores_y.shape[0] < 2:
        return Estimate(probability_of_improvement(scores_x, scores_y), math.nan, math.nan)
    rng = np.random.default_rng(seed)
    per_rep = scores_x.shape[0] * scores_y.shape[0] * scores_x.shape[1]
    parts = [
        _poi_batch(_resample(scores_x, n, rng), _resample(scores_y, n, rng))
        for n in _chunks(reps, per_rep)
    ]
    point = probability_of_improvement(scores_x, scores_y)
    return Estimate(point, *_percentile_ci(np.concatenate(parts), size))


def task_ranges(per_task_scores: Sequence[np.ndarray]) -> list[tuple[float, float]]:
    """(min, max) of each task's scores, pooled over every algorithm's runs on that task.

    per_task_scores: one (n,) array per task holding all algorithms' final scores.
    """
    return [(float(np.min(s)), float(np.max(s))) for s in per_task_scores]


def minmax_normalise(scores: np.ndarray, ranges: Sequence[tuple[float, float]]) -> np.ndarray:
    """Min-max normalise each column of a (num_runs x num_tasks) matrix to [0, 1].

    Column m maps ranges[m] = (lo, hi) to (0, 1): the worst run of any algorithm on that
    task scores 0, the best scores 1. A task where every run scored the same (hi == lo)
    carries no information to separate algorithms, and maps to 0.5.
    """
    lo = np.array([r[0] for r in ranges], dtype=float)
    hi = np.array([r[1] for r in ranges], dtype=float)
    span = hi - lo
    safe = np.where(span > 0, span, 1.0)
    return np.where(span > 0, (scores - lo) / safe, 0.5)


def rank_marks(values: Sequence[float]) -> list[Mark]:
    """Mark the best and second-best of `values` (higher is better), ties sharing a mark.

    Dense ranking: every value equal to the maximum is "best"; every value equal to the
    largest value strictly below the maximum is "second". NaN is never marked. A single
    distinct value gets only "best".
    """
    finite = sorted({v for v in values if np.isfinite(v)}, reverse=True)
    best = finite[0] if finite else None
    second = finite[1] if len(finite) > 1 else None
    marks: list[Mark] = []
    for v in values:
        if best is not None and v == best:
            marks.append("best")
        elif second is not None and v == second:
            marks.append("second")
        else:
            marks.append(None)
    return marks


def wilson_interval(successes: int, n: int, z: float = 1.959964) -> Estimate:
    """The share ``successes / n`` with its Wilson score interval (95% for the default z).

    Wilson rather than the normal approximation: it stays inside [0, 1] and keeps a useful
    width at 0 or n successes, the usual case for a share over 10-20 seeds. n = 0 gives NaNs.
    """
    if n <= 0:
        return Estimate(float("nan"), float("nan"), float("nan"))
    p = successes / n
    denominator = 1 + z**2 / n
    centre = (p + z**2 / (2 * n)) / denominator
    half = z * np.sqrt(p * (1 - p) / n + z**2 / (4 * n**2)) / denominator
    return Estimate(p, float(max(0.0, centre - half)), float(min(1.0, centre + half)))
