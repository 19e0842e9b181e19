"""Common step grid: interpolation inside a run, never past its last evaluation."""

from __future__ import annotations

import numpy as np
import pytest

from benchsuite.report.align import align, band, common_grid, interpolate


def test_interpolate_does_not_extrapolate() -> None:
    grid = np.array([0.0, 5.0, 10.0, 15.0])
    out = interpolate(np.array([0.0, 10.0]), np.array([0.0, 1.0]), grid)
    np.testing.assert_allclose(out, [0.0, 0.5, 1.0, np.nan])


def test_interpolate_drops_missing_values() -> None:
    steps = np.array([0.0, 5.0, 10.0])
    out = interpolate(steps, np.array([0.0, np.nan, 2.0]), np.array([5.0]))
    assert out == pytest.approx([1.0])


def test_shared_grid_is_kept() -> None:
    steps = np.array([1000.0, 2000.0, 3000.0])
    np.testing.assert_array_equal(common_grid([steps, steps.copy()]), steps)


def test_unequal_grids_get_an_even_grid_over_the_union() -> None:
    grid = common_grid([np.array([1000.0, 2000.0]), np.array([500.0, 1500.0, 2500.0])])
    assert grid[0] == 500.0 and grid[-1] == 2500.0 and grid.size == 3
    assert common_grid([np.array([])]).size == 0


def test_band_uses_only_runs_that_reached_a_step() -> None:
    grid = np.array([0.0, 10.0, 20.0])
    curves = [(np.array([0.0, 20.0]), np.array([0.0, 2.0])),  # reaches 20
              (np.array([0.0, 10.0]), np.array([2.0, 4.0]))]  # stops at 10
    mean, std, count = band(align(curves, grid))
    np.testing.assert_allclose(mean, [1.0, 2.5, 2.0])
    np.testing.assert_allclose(std, [1.0, 1.5, 0.0])
    np.testing.assert_array_equal(count, [2, 2, 1])


def test_band_of_unreached_step_is_nan() -> None:
    mean, std, count = band(np.array([[np.nan, 1.0]]))
    assert np.isnan(mean[0]) and np.isnan(std[0]) and count[0] == 0
