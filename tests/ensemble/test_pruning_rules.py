"""Hand-checkable tests of the pruning rule (``benchsuite.ensemble.pruning``)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from benchsuite.ensemble import (
    EnsembleTracker,
    Pruner,
    PruningRules,
    decide,
    pairwise_mean_distances,
    performance_threshold,
    redundancy_threshold,
)

FAR = 10.0  # a distance above any zeta used here
RULES = PruningRules(xi=0.85, zeta=1.0)


def far_apart(n: int) -> np.ndarray:
    return np.full((n, n), FAR) - FAR * np.eye(n)


def dist(n: int, pairs: dict[tuple[int, int], float], default: float = FAR) -> np.ndarray:
    d = np.full((n, n), default)
    np.fill_diagonal(d, 0.0)
    for (i, j), v in pairs.items():
        d[i, j] = d[j, i] = v
    return d


# -- thresholds ---------------------------------------------------------------------------
def test_zeta_is_c_sqrt_dim_amax():
    assert redundancy_threshold(1.5, 4) == pytest.approx(3.0)
    assert redundancy_threshold(1.0, 9, a_max=2.0) == pytest.approx(6.0)


def test_performance_threshold_equals_paper_rule_for_nonnegative_max():
    for max_q in (0.0, 1.0, 250.0):
        assert performance_threshold(max_q, 0.85) == pytest.approx(0.85 * max_q)


def test_performance_threshold_is_below_max_for_negative_max():
    # Paper form 0.85 * -10 = -8.5 would lie above the max itself.
    assert performance_threshold(-10.0, 0.85) == pytest.approx(-11.5)


# -- performance rule ---------------------------------------------------------------------
def test_performance_removes_lowest_when_below_ratio():
    decision = decide([10.0, 8.0, 9.0], far_apart(3), [0, 1, 2], RULES)
    assert decision is not None
    assert (decision.member, decision.rule) == (1, "performance")
    assert decision.q_values == {0: 10.0, 1: 8.0, 2: 9.0}


def test_performance_keeps_all_within_ratio():
    assert decide([10.0, 9.0, 8.6], far_apart(3), [0, 1, 2], RULES) is None


def test_performance_threshold_is_strict():
    assert decide([10.0, 8.5], far_apart(2), [0, 1], RULES) is None


def test_negative_q_prunes_only_far_below_best():
    # max -10 -> threshold -11.5: -12 goes, -11.4 would stay.
    d = decide([-10.0, -11.0, -12.0], far_apart(3), [0, 1, 2], RULES)
    assert d is not None and (d.member, d.rule) == (2, "performance")
    assert decide([-10.0, -11.0, -11.4], far_apart(3), [0, 1, 2], RULES) is None


def test_negative_q_never_prunes_equal_actors():
    # The paper's literal `Q_z < xi * max Q` would flag every actor here (-5 < -4.25).
    assert decide([-5.0, -5.0, -5.0], far_apart(3), [0, 1, 2], RULES) is None


def test_mixed_sign_q():
    d = decide([2.0, -1.0, 1.8], far_apart(3), [0, 1, 2], RULES)
    assert d is not None and d.member == 1
    # max exactly 0: threshold 0, any negative actor qualifies.
    d = decide([0.0, -0.1], far_apart(2), [0, 1], RULES)
    assert d is not None and d.member == 1


def test_performance_tie_removes_higher_index():
    d = decide([10.0, 5.0, 5.0], far_apart(3), [0, 1, 2], RULES)
    assert d is not None and d.member == 2


# -- redundancy rule ----------------------------------------------------------------------
def test_redundancy_removes_lower_q_of_closest_pair():
    d = dist(3, {(0, 1): 0.5, (0, 2): 0.2, (1, 2): 0.9})
    decision = decide([10.0, 9.5, 9.8], d, [0, 1, 2], RULES)
    assert decision is not None
    assert (decision.member, decision.rule) == (2, "redundancy")  # pair (0, 2), Q 9.8 < 10
    assert decision.max_distance == pytest.approx(0.9)
    assert decision.min_distance == pytest.approx(0.2)
    assert decision.zeta == 1.0


def test_redundancy_needs_every_pair_close():
    d = dist(3, {(0, 1): 0.01, (0, 2): 0.5, (1, 2): 1.0})  # max == zeta: not < zeta
    assert decide([10.0, 9.5, 9.8], d, [0, 1, 2], RULES) is None


def test_redundancy_ties():
    # Two pairs at the same smallest distance: the first in (i, j) order, (0, 1), is used;
    # equal Q inside the pair removes the higher index.
    d = dist(3, {(0, 1): 0.3, (1, 2): 0.3, (0, 2): 0.6})
    decision = decide([9.0, 9.0, 1e-9 + 9.0], d, [0, 1, 2], RULES)
    assert decision is not None and decision.member == 1


def test_performance_takes_precedence_over_redundancy():
    d = dist(3, {(0, 1): 0.1, (0, 2): 0.2, (1, 2): 0.3})
    decision = decide([10.0, 9.9, 1.0], d, [0, 1, 2], RULES)
    assert decision is not None and (decision.member, decision.rule) == (2, "performance")


# -- switches, guards, index mapping ------------------------------------------------------
def test_switches():
    d = dist(3, {(0, 1): 0.1, (0, 2): 0.2, (1, 2): 0.3})
    q = [10.0, 9.9, 1.0]
    no_perf = PruningRules(xi=0.85, zeta=1.0, performance=False)
    decision = decide(q, d, [0, 1, 2], no_perf)
    assert decision is not None and (decision.member, decision.rule) == (1, "redundancy")
    no_red = PruningRules(xi=0.85, zeta=1.0, redundancy=False)
    assert decide([10.0, 9.9, 9.8], d, [0, 1, 2], no_red) is None
    off = PruningRules(xi=0.85, zeta=1.0, performance=False, redundancy=False)
    assert decide(q, d, [0, 1, 2], off) is None


def test_single_actor_is_never_pruned():
    assert decide([-1e9], np.zeros((1, 1)), [4], RULES) is None
    tracker = EnsembleTracker(3)
    tracker.deactivate(0)
    tracker.deactivate(1)
    with pytest.raises(ValueError, match="last"):
        tracker.deactivate(2)


def test_original_indices_are_reported():
    d = decide([10.0, 1.0, 9.0], far_apart(3), [0, 2, 5], RULES)
    assert d is not None and d.member == 2
    assert set(d.q_values) == {0, 2, 5}


def test_non_finite_inputs_are_refused():
    with pytest.raises(ValueError, match="non-finite"):
        decide([1.0, math.nan], far_apart(2), [0, 1], RULES)


# -- the Pruner: measuring and applying ---------------------------------------------------
def constant_actions(table: dict[int, list[float]]):
    """actions_fn returning member m's constant action on every observation."""

    def actions_fn(obs: torch.Tensor, members) -> torch.Tensor:
        rows = [torch.tensor(table[m]).expand(obs.shape[0], -1) for m in members]
        return torch.stack(rows)  # [E, B, A]

    return actions_fn


def q_from_first_coordinate(obs: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
    return actions[..., 0] * 10.0  # [E, B]


def test_pairwise_mean_distances():
    a = torch.tensor([[[0.0, 0.0], [0.0, 0.0]], [[3.0, 4.0], [0.0, 1.0]]])  # [2, 2, 2]
    d = pairwise_mean_distances(a)
    assert d[0, 1].item() == pytest.approx((5.0 + 1.0) / 2)
    assert d[0, 0].item() == 0.0 and d[1, 0].item() == d[0, 1].item()


def test_pruner_removes_one_member_per_check_and_records_event():
    tracker = EnsembleTracker(4)
    # Q = 10 * first coordinate: 10, 2, 1, 9.5 -> members 1 and 2 are both below 8.5.
    table = {0: [1.0, 0.0], 1: [0.2, 0.0], 2: [0.1, 0.0], 3: [0.95, 0.0]}
    pruner = Pruner(PruningRules(xi=0.85, zeta=0.01), every=5, start_after=100)
    obs = torch.zeros(8, 3)
    decision = pruner.check(105, obs, tracker, constant_actions(table), q_from_first_coordinate)
    assert decision is not None and decision.member == 2
    assert tracker.active == [0, 1, 3]
    check, event = tracker.pop_events()
    assert check["type"] == "prune_check" and check["step"] == 105
    assert check["active"] == [0, 1, 2, 3]
    assert (check["pruned"], check["rule"]) == (2, "performance")
    assert check["performance_threshold"] == pytest.approx(8.5) and check["xi"] == 0.85
    assert check["rules"] == {"performance": True, "redundancy": True}
    assert event["step"] == 105 and event["type"] == "prune" and event["actor"] == 2
    assert event["rule"] == "performance" and event["active_after"] == [0, 1, 3]
    assert event["q_values"] == pytest.approx({"0": 10.0, "1": 2.0, "2": 1.0, "3": 9.5})
    assert event["max_distance"] == pytest.approx(0.9)
    assert event["min_distance"] == pytest.approx(0.05)
    assert event["zeta"] == 0.01
    assert {k: check[k] for k in ("q_values", "max_distance", "min_distance", "zeta")} == {
        k: event[k] for k in ("q_values", "max_distance", "min_distance", "zeta")
    }
    # The next check removes the next one, member 1.
    pruner.check(110, obs, tracker, constant_actions(table), q_from_first_coordinate)
    assert tracker.active == [0, 3]


def test_a_check_that_prunes_nothing_records_why():
    """Both rules miss: the check event holds the figures that missed their thresholds."""
    tracker = EnsembleTracker(3)
    # Q 10, 9, 9.5: the 10% shortfall is under 1 - xi = 15%; the largest distance 1.0 > zeta 0.6.
    table = {0: [1.0, 0.0], 1: [0.9, 0.8], 2: [0.95, -0.2]}
    pruner = Pruner(PruningRules(xi=0.85, zeta=0.6), every=5, start_after=0)
    decision = pruner.check(5, torch.zeros(4, 3), tracker, constant_actions(table),
                            q_from_first_coordinate)
    assert decision is None and tracker.active == [0, 1, 2]
    (check,) = tracker.pop_events()
    assert check["type"] == "prune_check" and check["pruned"] is None and check["rule"] is None
    assert min(check["q_values"].values()) >= check["performance_threshold"] == pytest.approx(8.5)
    assert check["max_distance"] == pytest.approx(math.hypot(0.05, 1.0))
    assert check["max_distance"] >= check["zeta"] == 0.6
    assert check["min_distance"] == pytest.approx(math.hypot(0.05, 0.2))


def test_pruner_schedule():
    pruner = Pruner(PruningRules(xi=0.85, zeta=1.0), every=10, start_after=20)
    assert not pruner.due(20, 3)  # freeze period (t must exceed learning_starts)
    assert not pruner.due(25, 3)
    assert pruner.due(30, 3)
    assert not pruner.due(30, 1)
    off = Pruner(PruningRules(0.85, 1.0, performance=False, redundancy=False), 10, 0)
    assert not off.due(30, 3)
