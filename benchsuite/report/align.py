"""Put curves of unequal length or evaluation grids onto one common step grid.

Each curve is linearly interpolated at the grid steps inside its own [first, last] step and
is NaN outside it: a run that stopped early contributes nothing past its last evaluation
(no extrapolation), so band statistics at a step use only the runs that reached it.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

MAX_GRID_POINTS = 200  # enough to draw a smooth curve; keeps plotting cheap


def common_grid(steps: Sequence[np.ndarray], max_points: int = MAX_GRID_POINTS) -> np.ndarray:
    """A step grid covering every curve: shape (n_points,), sorted, float.

    If all curves share one evaluation grid of at most `max_points` steps, it is used as
    is; otherwise `n_points` evenly spaced steps from the earliest first step to the latest
    last step, where `n_points` is the longest curve's length capped at `max_points`.
    Empty curves are ignored; returns an empty grid if all are empty.
    """
    nonempty = [s for s in steps if s.size]
    if not nonempty:
        return np.empty(0)
    first = nonempty[0]
    if first.size <= max_points and all(np.array_equal(first, s) for s in nonempty[1:]):
        return first.astype(float)
    start = min(float(s[0]) for s in nonempty)
    stop = max(float(s[-1]) for s in nonempty)
    n_points = min(max_points, max(s.size for s in nonempty))
    return np.linspace(start, stop, max(n_points, 2))


def interpolate(steps: np.ndarray, values: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """Values of one curve at `grid`, NaN outside [steps[0], steps[-1]].

    steps, values: (n,) with steps ascending; NaN values are dropped first.
    Returns (len(grid),).
    """
    keep = np.isfinite(values) & np.isfinite(steps)
    steps, values = steps[keep], values[keep]
    out = np.full(grid.shape, np.nan)
    if steps.size == 0:
        return out
    inside = (grid >= steps[0]) & (grid <= steps[-1])
    out[inside] = np.interp(grid[inside], steps, values)
    return out


def align(curves: Sequence[tuple[np.ndarray, np.ndarray]], grid: np.ndarray) -> np.ndarray:
    """Stack (steps, values) curves onto `grid`: shape (n_curves, len(grid)), NaN-padded."""
    if not curves:
        return np.empty((0, grid.size))
    return np.stack([interpolate(s, v, grid) for s, v in curves])


def band(aligned: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean, population std and count of runs at each grid step of an (n_curves, n) matrix.

    Steps no run reached get NaN mean and std and count 0.
    """
    count = np.isfinite(aligned).sum(axis=0)
    safe = np.where(np.isfinite(aligned), aligned, 0.0)
    n = np.maximum(count, 1)
    mean = safe.sum(axis=0) / n
    var = (np.where(np.isfinite(aligned), aligned - mean, 0.0) ** 2).sum(axis=0) / n
    missing = count == 0
    return np.where(missing, np.nan, mean), np.where(missing, np.nan, np.sqrt(var)), count
