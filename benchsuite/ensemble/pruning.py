"""Adaptive dual-criterion pruning (AEAP paper, Algorithm 1 lines 15-23), as one shared component.

Two layers, so the rule is testable on hand-made numbers and any ensemble can compose it:

- :func:`decide` is pure: (Q vector, pairwise distance matrix, active set, rules) -> a
  :class:`PruneDecision` or ``None``;
- :class:`Pruner` measures Q_i and D_ij on a replay batch through two callables the plugin
  supplies (its members' actions, its critic), applies :func:`decide`, removes the member from
  an :class:`~benchsuite.ensemble.diagnostics.EnsembleTracker` and queues the events.

Every check queues one ``"prune_check"`` event (:meth:`CheckFigures.to_event`: what the rules
looked at and what they decided, pruned or not), and a check that removes a member also one
``"prune"`` event (:meth:`PruneDecision.to_event`). The check records say why an ensemble did
*not* shrink: a largest pairwise distance above zeta, a Q shortfall under ``1 - xi``.

The rules, for active set S (at most one removal per check, never the last member):

- performance: if some ``Q_z < max Q - (1 - xi) |max Q|``, remove the lowest-Q member;
- otherwise redundancy: if ``max_{i != j} D_ij < zeta``, remove the lower-Q member of the
  closest pair (smallest D_ij).

Departure from the paper (sign safety): the paper's test is ``Q_z < xi * max Q``. For
``max Q < 0`` (e.g. Fetch, rewards in [-1, 0]) that threshold lies *above* the maximum, so
every member, the best included, would qualify. ``max Q - (1 - xi) |max Q|`` equals
``xi * max Q`` whenever ``max Q >= 0`` and keeps the intended meaning, "more than (1 - xi) of
the best member's magnitude below it", for negative values.

Tie-breaking (the paper does not say): among equal lowest Q the member with the highest
original index goes; the closest pair is the first in (i, j) order among equal distances; in
that pair, equal Q removes the member with the higher index. Lower indices survive ties.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import torch

from benchsuite.ensemble.diagnostics import EnsembleTracker
from benchsuite.ensemble.distances import pairwise_mean_distances

Rule = Literal["performance", "redundancy"]


@dataclass(frozen=True)
class PruningRules:
    """The thresholds and switches of the two rules."""

    xi: float
    """Performance ratio threshold (paper: 0.85)."""
    zeta: float
    """Redundancy distance threshold, see :func:`redundancy_threshold`."""
    performance: bool = True
    redundancy: bool = True


@dataclass(frozen=True)
class PruneDecision:
    """Which member to remove, by which rule, and the figures the rule looked at."""

    member: int
    rule: Rule
    reason: str
    q_values: dict[int, float]
    """Q_i of every member active at the check, by original index."""
    max_distance: float
    min_distance: float
    zeta: float

    def to_event(self, step: int, active_after: Sequence[int]) -> dict[str, Any]:
        """The ``events.jsonl`` record of this decision."""
        return {
            "step": int(step),
            "type": PRUNE_EVENT,
            "actor": int(self.member),
            "rule": self.rule,
            "q_values": {str(m): float(q) for m, q in self.q_values.items()},
            "max_distance": float(self.max_distance),
            "min_distance": float(self.min_distance),
            "zeta": float(self.zeta),
            "active_after": [int(m) for m in active_after],
            "reason": self.reason,
        }


PRUNE_EVENT = "prune"
"""``events.jsonl`` type of a removal."""
CHECK_EVENT = "prune_check"
"""``events.jsonl`` type of a check, whatever it decided."""


@dataclass(frozen=True)
class CheckFigures:
    """The figures one check's rules compared with their thresholds, whatever they decided.

    The performance rule fires when ``min(q_values) < performance_threshold``, the redundancy
    rule when ``max_distance < zeta`` (if switched on).
    """

    active: tuple[int, ...]
    """The members active at the check, by original index."""
    q_values: dict[int, float]
    performance_threshold: float
    """``max Q - (1 - xi) |max Q|`` (:func:`performance_threshold`)."""
    xi: float
    max_distance: float
    min_distance: float
    zeta: float
    performance: bool
    redundancy: bool
    """Whether each rule was switched on."""

    def to_event(self, step: int, decision: PruneDecision | None) -> dict[str, Any]:
        """The ``events.jsonl`` record of this check; ``pruned``/``rule`` null if none fired."""
        return {
            "step": int(step),
            "type": CHECK_EVENT,
            "active": [int(m) for m in self.active],
            "q_values": {str(m): float(q) for m, q in self.q_values.items()},
            "performance_threshold": float(self.performance_threshold),
            "xi": float(self.xi),
            "max_distance": float(self.max_distance),
            "min_distance": float(self.min_distance),
            "zeta": float(self.zeta),
            "rules": {"performance": self.performance, "redundancy": self.redundancy},
            "pruned": None if decision is None else int(decision.member),
            "rule": None if decision is None else decision.rule,
        }


def check_figures(
    q_values: Sequence[float] | np.ndarray,
    distances: np.ndarray,
    active: Sequence[int],
    rules: PruningRules,
) -> CheckFigures:
    """What :func:`decide` compares, for ``len(active) >= 2`` members (shapes as there)."""
    q = np.asarray(q_values, dtype=np.float64)
    max_d, min_d, _ = _pair_stats(np.asarray(distances, dtype=np.float64))
    return CheckFigures(
        active=tuple(int(m) for m in active),
        q_values={int(m): float(v) for m, v in zip(active, q, strict=True)},
        performance_threshold=performance_threshold(float(q.max()), rules.xi),
        xi=rules.xi,
        max_distance=max_d,
        min_distance=min_d,
        zeta=rules.zeta,
        performance=rules.performance,
        redundancy=rules.redundancy,
    )


def redundancy_threshold(c: float, action_dim: int, a_max: float = 1.0) -> float:
    """``zeta = c * sqrt(dim A) * a_max``.

    Use ``a_max = 1`` when distances are measured between actions normalised to [-1, 1] (as
    the TD3-based plugins here do); with raw actions in a symmetric box ``[-a_max, a_max]``
    pass the bound itself. Either way zeta is ``c`` times half the box diagonal.
    """
    return float(c) * math.sqrt(action_dim) * float(a_max)


def performance_threshold(max_q: float, xi: float) -> float:
    """Sign-safe ``xi * max Q``: ``max Q - (1 - xi) |max Q|`` (see the module docstring)."""
    return max_q - (1.0 - xi) * abs(max_q)


def _pair_stats(distances: np.ndarray) -> tuple[float, float, tuple[int, int]]:
    """(max, min, argmin pair (i < j)) of the off-diagonal entries, row-major first on ties."""
    n = distances.shape[0]
    rows, cols = np.triu_indices(n, k=1)
    values = distances[rows, cols]
    best = int(np.argmin(values))  # argmin returns the first minimum: (i, j) order
    return float(values.max()), float(values.min()), (int(rows[best]), int(cols[best]))


def _lower_q(q: np.ndarray, candidates: Sequence[int]) -> int:
    """Position (into ``q``) of the lowest-Q candidate; equal Q picks the last candidate."""
    lowest = min(q[c] for c in candidates)
    return max(c for c in candidates if q[c] == lowest)


def decide(
    q_values: Sequence[float] | np.ndarray,
    distances: np.ndarray,
    active: Sequence[int],
    rules: PruningRules,
) -> PruneDecision | None:
    """Apply the two rules once. ``q_values[e]`` and ``distances[e, f]`` belong to ``active[e]``.

    Shapes: ``q_values [E]``, ``distances [E, E]`` (symmetric; the diagonal is ignored),
    ``E = len(active)``. Returns ``None`` when nothing is removed (always for ``E <= 1``).
    """
    q = np.asarray(q_values, dtype=np.float64)
    d = np.asarray(distances, dtype=np.float64)
    n = len(active)
    if q.shape != (n,) or d.shape != (n, n):
        raise ValueError(f"expected q [{n}] and distances [{n}, {n}], got {q.shape}, {d.shape}")
    if n <= 1:
        return None
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(d[~np.eye(n, dtype=bool)]))):
        raise ValueError(f"non-finite pruning inputs: q={q.tolist()}")
    _, _, (pi, pj) = _pair_stats(d)
    figures = check_figures(q, d, active, rules)
    common = dict(
        q_values=figures.q_values,
        max_distance=figures.max_distance,
        min_distance=figures.min_distance,
        zeta=rules.zeta,
    )
    max_q, max_d, min_d = float(q.max()), figures.max_distance, figures.min_distance
    threshold = figures.performance_threshold
    if rules.performance and bool(np.any(q < threshold)):
        e = _lower_q(q, range(n))
        reason = f"Q={q[e]:.6g} < {threshold:.6g} = max Q {max_q:.6g} - (1 - xi)|max Q|"
        return PruneDecision(int(active[e]), "performance", reason, **common)
    if rules.redundancy and max_d < rules.zeta:
        e = _lower_q(q, (pi, pj))
        reason = (
            f"max distance {max_d:.6g} < zeta {rules.zeta:.6g}; closest pair "
            f"({active[pi]}, {active[pj]}) at {min_d:.6g}, lower Q removed"
        )
        return PruneDecision(int(active[e]), "redundancy", reason, **common)
    return None


ActionsFn = Callable[[torch.Tensor, Sequence[int]], torch.Tensor]
"""``(obs [B, O], members) -> actions [E, B, A]`` of the listed members."""
ValueFn = Callable[[torch.Tensor, torch.Tensor], torch.Tensor]
"""``(obs [B, O], actions [E, B, A]) -> values [E, B]`` (AEAP: min of the target critics)."""


class Pruner:
    """Runs :func:`decide` every ``every`` steps once past ``start_after``, on a replay batch."""

    def __init__(self, rules: PruningRules, every: int, start_after: int) -> None:
        if every < 1:
            raise ValueError(f"pruning period must be >= 1, got {every}")
        self.rules = rules
        self.every = every
        self.start_after = start_after

    def due(self, step: int, n_active: int) -> bool:
        """``step % every == 0``, ``step > start_after`` (no pruning in the freeze period),
        more than one member left, and at least one rule switched on."""
        return (
            step > self.start_after
            and step % self.every == 0
            and n_active > 1
            and (self.rules.performance or self.rules.redundancy)
        )

    @torch.no_grad()
    def measure(
        self, obs: torch.Tensor, members: Sequence[int], actions_fn: ActionsFn, value_fn: ValueFn
    ) -> tuple[np.ndarray, np.ndarray]:
        """(Q_i ``[E]``, D_ij ``[E, E]``) of ``members`` on the batch ``obs``."""
        actions = actions_fn(obs, members)  # [E, B, A]
        q = value_fn(obs, actions).mean(dim=1)  # [E]
        d = pairwise_mean_distances(actions)  # [E, E]
        return q.double().numpy(), d.double().numpy()

    def check(
        self,
        step: int,
        obs: torch.Tensor,
        tracker: EnsembleTracker,
        actions_fn: ActionsFn,
        value_fn: ValueFn,
    ) -> PruneDecision | None:
        """Measure, decide, and apply: deactivate the member in ``tracker``; queue the check's
        event and, if a member went, its prune event."""
        active = tracker.active
        q, d = self.measure(obs, active, actions_fn, value_fn)
        decision = decide(q, d, active, self.rules)
        tracker.add_event(check_figures(q, d, active, self.rules).to_event(step, decision))
        if decision is not None:
            tracker.deactivate(decision.member)
            tracker.add_event(decision.to_event(step, tracker.active))
        return decision
