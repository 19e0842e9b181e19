"""Statistics on tiny hand-checkable arrays."""

from __future__ import annotations

import numpy as np
import pytest
from rliable import metrics as rly

from benchsuite.report import stats


def test_iqm_of_known_set() -> None:
    # 8 values: the 2 lowest and 2 highest are trimmed, mean(3, 4, 5, 6) = 4.5
    scores = np.array([[1.0, 2.0], [3.0, 4.0], [5.0, 6.0], [7.0, 100.0]])
    assert stats.iqm(scores) == pytest.approx(4.5)


def test_aggregate_mean_is_mean_of_task_means() -> None:
    scores = np.array([[0.0, 1.0], [2.0, 1.0]])  # task means 1 and 1
    assert stats.aggregate_mean(scores) == pytest.approx(1.0)


@pytest.mark.parametrize(("mode", "expected"), [("last", 4.0), ("best", 5.0), ("lastK", 3.5)])
def test_final_score_modes(mode: stats.FinalMode, expected: float) -> None:
    values = np.array([1.0, 5.0, 3.0, np.nan, 4.0])  # the NaN is a missing evaluation
    assert stats.final_score(values, mode, last_k=2) == pytest.approx(expected)


def test_final_score_lastk_with_fewer_evals_uses_all() -> None:
    assert stats.final_score(np.array([2.0, 4.0]), "lastK", last_k=5) == pytest.approx(3.0)


def test_final_score_empty_is_nan_and_bad_mode_raises() -> None:
    assert np.isnan(stats.final_score(np.array([]), "last"))
    with pytest.raises(ValueError, match="unknown final mode"):
        stats.final_score(np.array([1.0]), "median")  # type: ignore[arg-type]


def test_mean_std_is_population_std() -> None:
    assert stats.mean_std(np.array([1.0, 3.0])) == (2.0, 1.0)


def test_bootstrap_ci_brackets_estimate_and_is_deterministic() -> None:
    rng = np.random.default_rng(0)
    scores = rng.normal(size=(5, 3))
    for statistic in ("iqm", "mean"):
        est = stats.bootstrap_ci(scores, statistic, reps=200, seed=1)
        assert est.low <= est.point <= est.high
        assert est.low < est.high
        assert est == stats.bootstrap_ci(scores, statistic, reps=200, seed=1)


def test_bootstrap_ci_of_constant_scores_is_a_point() -> None:
    est = stats.bootstrap_ci(np.full((4, 2), 0.7), "iqm", reps=50)
    assert (est.point, est.low, est.high) == pytest.approx((0.7, 0.7, 0.7))


def test_bootstrap_resamples_within_tasks() -> None:
    # Task 0 always scores 0, task 1 always 1: any stratified resample has mean 0.5 exactly;
    # resampling across tasks would not.
    scores = np.array([[0.0, 1.0], [0.0, 1.0], [0.0, 1.0]])
    est = stats.bootstrap_ci(scores, "mean", reps=100)
    assert (est.low, est.high) == pytest.approx((0.5, 0.5))


@pytest.mark.parametrize("max_elements", [4_000_000, 1_000])  # one chunk; many chunks
def test_bootstrap_cis_equal_one_bootstrap_ci_per_matrix(monkeypatch, max_elements) -> None:
    monkeypatch.setattr(stats, "_MAX_BOOT_ELEMENTS", max_elements)
    scores = np.random.default_rng(3).normal(size=(4, 6, 5))  # 4 matrices of 6 runs x 5 tasks
    for statistic in ("iqm", "mean"):
        together = stats.bootstrap_cis(scores, statistic, reps=300, seed=2)
        assert together == [stats.bootstrap_ci(m, statistic, reps=300, seed=2) for m in scores]
    # The resampling scheme, written out: per chunk, runs drawn with replacement per task.
    rng = np.random.default_rng(2)
    chunks = stats._chunks(300, 30)
    rows = [rng.integers(0, 6, size=(n, 6, 5)) for n in chunks]
    means = np.concatenate([scores[1][r, np.arange(5)].mean(axis=1).mean(axis=1) for r in rows])
    alpha = 100.0 * (1.0 - 0.95) / 2.0  # as stats computes it: 2.4999999999999982
    low, high = np.percentile(means, [alpha, 100.0 - alpha])
    assert stats.bootstrap_cis(scores, "mean", reps=300, seed=2)[1].low == low
    assert stats.bootstrap_cis(scores, "mean", reps=300, seed=2)[1].high == high


def test_bootstrap_cis_of_one_run_per_task_have_no_interval() -> None:
    found = stats.bootstrap_cis(np.array([[[1.0, 2.0]], [[3.0, 5.0]]]), "mean", reps=50)
    assert [e.point for e in found] == [1.5, 4.0]
    assert all(np.isnan(e.low) and np.isnan(e.high) for e in found)


def test_vectorised_batches_match_rliable() -> None:
    rng = np.random.default_rng(2)
    samples = rng.normal(size=(6, 7, 3))  # 6 replications of a 7 runs x 3 tasks matrix
    ys = rng.normal(size=(6, 5, 3))
    ys[0, :, 0] = samples[0, :5, 0]  # some ties
    assert stats._iqm_batch(samples) == pytest.approx([rly.aggregate_iqm(s) for s in samples])
    assert stats._mean_batch(samples) == pytest.approx([rly.aggregate_mean(s) for s in samples])
    expected = [rly.probability_of_improvement(x, y) for x, y in zip(samples, ys, strict=True)]
    assert stats._poi_batch(samples, ys) == pytest.approx(expected)


def test_probability_of_improvement_hand_checked() -> None:
    x = np.array([[2.0], [3.0]])
    y = np.array([[1.0], [2.0]])
    # pairs: 2>1, 2=2 (half), 3>1, 3>2 -> (1 + 0.5 + 1 + 1) / 4
    assert stats.probability_of_improvement(x, y) == pytest.approx(0.875)
    est = stats.improvement_ci(x, y, reps=200)
    assert est.point == pytest.approx(0.875)
    assert est.low <= est.point <= est.high <= 1.0


def test_minmax_normalise_per_task() -> None:
    scores = np.array([[0.0, 10.0], [5.0, 10.0]])
    ranges = stats.task_ranges([np.array([0.0, 5.0, 10.0]), np.array([10.0, 10.0])])
    assert ranges == [(0.0, 10.0), (10.0, 10.0)]
    expected = np.array([[0.0, 0.5], [0.5, 0.5]])  # task 1 has no spread: 0.5
    np.testing.assert_allclose(stats.minmax_normalise(scores, ranges), expected)


@pytest.mark.parametrize(
    ("values", "marks"),
    [
        ([3.0, 1.0, 2.0], ["best", None, "second"]),
        ([3.0, 3.0, 1.0, 2.0], ["best", "best", None, "second"]),
        ([3.0, 2.0, 2.0], ["best", "second", "second"]),
        ([5.0, 5.0], ["best", "best"]),
        ([float("nan"), 2.0, 1.0], [None, "best", "second"]),
        ([], []),
    ],
)
def test_rank_marks_with_ties(values: list[float], marks: list[stats.Mark]) -> None:
    assert stats.rank_marks(values) == marks


def test_bootstrap_interval_agrees_with_rliable_library() -> None:
    """Our vectorised stratified bootstrap vs rliable.library's (arch-based) one."""
    from rliable import library as rly_library

    rng = np.random.default_rng(5)
    scores = rng.normal(size=(10, 4))
    ours = stats.bootstrap_ci(scores, "iqm", reps=4000)
    _, intervals = rly_library.get_interval_estimates(
        {"x": scores}, lambda s: np.array([rly.aggregate_iqm(s)]), reps=4000
    )
    low, high = intervals["x"][:, 0]
    assert ours.low == pytest.approx(low, abs=0.05)
    assert ours.high == pytest.approx(high, abs=0.05)


@pytest.mark.parametrize(
    ("hits", "n", "low", "high"),
    [
        (10, 20, 0.2993, 0.7007),
        (0, 20, 0.0, 0.1611),
        (20, 20, 0.8389, 1.0),
        (3, 10, 0.1078, 0.6032),
    ],
)
def test_wilson_interval_known_values(hits: int, n: int, low: float, high: float) -> None:
    est = stats.wilson_interval(hits, n)
    assert est.point == pytest.approx(hits / n)
    assert (est.low, est.high) == pytest.approx((low, high), abs=1e-4)


def test_wilson_interval_of_no_runs_is_nan() -> None:
    assert np.isnan(stats.wilson_interval(0, 0).point)


def test_t_interval_hand_checked() -> None:
    values = np.array([100.0, 200.0, 300.0])
    est = stats.t_interval(values)
    assert est is not None and est.point == 200.0
    half = 4.302652729911275 * 100.0 / np.sqrt(3)  # t(0.975, 2) * s / sqrt(n), s = 100
    assert (est.low, est.high) == pytest.approx((200.0 - half, 200.0 + half))
    assert stats.t_interval(np.array([5.0])) is None
    two = stats.t_interval(np.array([1.0, 3.0]))
    assert two is not None and two.high - two.low == pytest.approx(2 * 12.706204736 * 1.0)


def test_t_half_width_is_the_intervals_in_sample_stds() -> None:
    """The factor Table 2's note quotes: 2.48 sample stds at 3 seeds, 0.92 at 7 (t(0.975, 6)
    = 2.446912 over sqrt 7), the width t_interval uses."""
    assert stats.t_half_width(3) == pytest.approx(4.302652729911275 / np.sqrt(3))
    assert stats.t_half_width(7) == pytest.approx(2.4469118511449692 / np.sqrt(7))
    values = np.array([3.0, 1.0, 4.0, 1.0, 5.0, 9.0, 2.0])
    est = stats.t_interval(values)
    assert est is not None
    half = stats.t_half_width(7) * values.std(ddof=1)
    assert (est.low, est.high) == pytest.approx((values.mean() - half, values.mean() + half))


def test_one_run_per_task_gives_no_interval_not_a_zero_width_one() -> None:
    """An algorithm with one finished run (SimBa early in the study): the bootstrap over runs
    would return [x, x], a certainty nobody has; the interval is NaN and the table says so."""
    from benchsuite.report.tables import _ci_text

    one = np.array([[0.56]])
    for statistic in ("iqm", "mean"):
        est = stats.bootstrap_ci(one, statistic, reps=50)
        assert est.point == pytest.approx(0.56) and np.isnan(est.low) and np.isnan(est.high)
        assert _ci_text(est) == "0.560 [no CI: 1 run]"
    poi = stats.improvement_ci(np.array([[0.7]]), np.array([[0.2]]), reps=50)
    assert poi.point == 1.0 and np.isnan(poi.low)
    # One run against three still varies with the three: an interval.
    mixed = stats.improvement_ci(np.array([[0.7]]), np.array([[0.2], [0.9], [0.5]]), reps=200)
    assert mixed.low < mixed.high
