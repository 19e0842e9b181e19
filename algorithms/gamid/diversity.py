"""GAMID's diversity terms, as pure functions of the actors' actions on a batch.

Both take the active actors' actions ``mu [E, B, A]`` (with gradients) and return a scalar to
be *minimised* with weight T (``L = (1 - T) * DPG + T * L_div``). Each pair ``(i, j)``,
``i != j``, compares the stopped-gradient action ``sg(mu_i(s))`` with ``mu_j(s)``, so a pair's
gradient moves its second member only (as in the reference code).

- :func:`kernel_diversity` (default): the variational bound on the entropy of the Gaussian
  mixture ``(1/N) sum_i N(mu_i(s), sigma_d^2 I)`` that GAMID (Dey & Sharon, TMLR 2024)
  maximises,
  ``L_div = mean_b log( sum_i sum_{j != i} 1/(N-1) exp(-||sg(mu_i) - mu_j||^2 / (2 sigma_d^2)) )``.
  Minimising it pushes close actors apart; far-apart pairs contribute almost nothing.
- :func:`bounded_kernel_diversity` (``diversity: kernel_bounded``, not in the paper): the same
  kernel *with* the ``j = i`` term, Kolchinsky & Tracey's (2017) pairwise-distance bound on the
  mixture's entropy, ``L_div = mean_b (1/N) sum_i log( (1/N) sum_j exp(-||sg(mu_i) - mu_j||^2 /
  (2 sigma_d^2)) )``. It lies in ``[log(1/N), 0]``, and a pair's push fades as
  ``exp(-d^2 / (2 sigma_d^2))`` once the actors are apart, where the default term pushes the
  closest pair however far apart it is (docs/gamid.md, "Reward scale").
- :func:`reference_diversity`: what the reference code's final commit (Pi-Star-Lab/gamid-pg,
  ``feature/kl_div_loss``) minimises: ``sum_{i != j} mean_b m_ij(b) ||sg(mu_i) - mu_j||``, where
  the mask ``m_ij(b)`` drops every pair that contains sample b's greedy actor. Minimising a
  distance pulls the non-greedy actors towards each other, the opposite of a diversity bonus;
  it is offered so both can be run (``docs/gamid.md``).
"""

from __future__ import annotations

import math

import torch

from benchsuite.ensemble import off_diagonal, pairwise_distances, pairwise_sq_distances


def _anchored_sq_distances(actions: torch.Tensor) -> tuple[int, torch.Tensor]:
    """``(E, D)`` with ``D[i, j, b] = ||sg(mu_i) - mu_j||^2`` ``[E, E, B]``, for E >= 2 actors."""
    n = actions.shape[0]
    if n < 2:
        raise ValueError("a diversity term needs at least two actors")
    return n, pairwise_sq_distances(actions, anchors=actions.detach())


def kernel_diversity(actions: torch.Tensor, sigma: float) -> torch.Tensor:
    """The repulsive GMM-entropy bound over ``actions [E, B, A]`` (E >= 2) -> scalar."""
    n, sq = _anchored_sq_distances(actions)
    rows, cols = off_diagonal(n)
    # log sum_pairs 1/(N-1) exp(-d^2 / (2 sigma^2)), as a logsumexp (no underflow when every
    # pair is far apart).
    logits = sq[rows, cols] / (-2.0 * sigma * sigma) - math.log(n - 1)  # [E(E-1), B]
    return torch.logsumexp(logits, dim=0).mean()


def bounded_kernel_diversity(actions: torch.Tensor, sigma: float) -> torch.Tensor:
    """The pairwise-distance entropy bound with the ``j = i`` term over ``actions [E, B, A]``
    (E >= 2) -> scalar in ``[log(1/E), 0]``."""
    n, sq = _anchored_sq_distances(actions)  # zero diagonal
    # Row i: log (1/N) sum_j exp(-d_ij^2 / (2 sigma^2)); the j = i entry is exp(0) = 1, with no
    # gradient (its anchor is the stopped copy of the same action).
    per_actor = torch.logsumexp(sq / (-2.0 * sigma * sigma), dim=1) - math.log(n)  # [E, B]
    return per_actor.mean()


def reference_diversity(actions: torch.Tensor, greedy: torch.Tensor) -> torch.Tensor:
    """The reference code's masked distance sum over ``actions [E, B, A]`` -> scalar.

    ``greedy [B]``: the position (row of ``actions``) of each sample's greedy actor, the
    argmax of Q1(s, mu_i(s)) in the reference.
    """
    n = actions.shape[0]
    dist = pairwise_distances(actions, anchors=actions.detach())  # [E, E, B]
    rows, cols = off_diagonal(n)
    not_greedy = torch.arange(n).unsqueeze(1) != greedy.unsqueeze(0)  # [E, B]
    keep = (not_greedy[rows] & not_greedy[cols]).to(actions.dtype)  # [E(E-1), B]
    return (keep * dist[rows, cols]).mean(dim=1).sum()


KERNEL_TERMS = {"kernel": kernel_diversity, "kernel_bounded": bounded_kernel_diversity}
"""The ``diversity`` choices that are kernels of width ``diversity_sigma``."""
