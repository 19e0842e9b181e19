"""GAMID's typed configs: the TD3 base (Zoo MuJoCo defaults) plus GAMID's own keys.

``GAMIDConfig`` is the fixed-size ensemble (Dey & Sharon, TMLR 2024, as the AEAP paper runs
it); ``GAMIDPrunedConfig`` adds the shared ``pruning`` section, which is all the runtime needs
to prune it (AEAP paper, Section 4.3). Where a default comes from is said in each help text
and in ``docs/gamid.md``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from benchsuite import param
from benchsuite.offpolicy import PruningConfig, TD3BaseConfig


@dataclass(frozen=True)
class GAMIDConfig(TD3BaseConfig):
    """GAMID on a TD3 base with the Zoo's MuJoCo hyperparameters (``TD3BaseConfig``)."""

    n_actors: int = param(5, "Number of actors N (the reference's MuJoCo blocks: 5)", ge=1)
    epsilon: float | None = param(
        None, "Probability of a uniform random actor; null = epsilon_scale / N", ge=0, le=1
    )
    epsilon_scale: float = param(
        0.1,
        "epsilon = epsilon_scale / N (N = active actors) when epsilon is null; the AEAP "
        "paper's Table 1 runs 1, 0.5 and 0.1 (1/N, 1/(2N), 1/(10N)), best at 0.1",
        ge=0,
        le=1,
    )
    epsilon_final: float | None = param(
        None, "Linear schedule: epsilon reaches this value at epsilon_decay_steps; null = none",
        ge=0,
        le=1,
    )
    epsilon_decay_steps: int = param(
        1_000_000, "Environment steps over which epsilon moves linearly to epsilon_final", ge=1
    )
    diversity: Literal["kernel", "kernel_bounded", "reference"] = param(
        "kernel",
        "Diversity term: kernel = the repulsive GMM-entropy bound (pushes actors apart); "
        "kernel_bounded = the same kernel with the j = i term (bounded: the push fades as "
        "actors separate; not in the paper); "
        "reference = the reference code's masked distance sum (pulls non-greedy actors together)",
    )
    diversity_weight: float = param(
        0.1, "T in L = (1 - T) * DPG + T * L_div (the reference's MuJoCo value)", ge=0, le=1
    )
    diversity_sigma: float | None = param(
        None, "Kernel width sigma_d of the kernel term; null = action_noise_std", gt=0
    )
    target_actors: bool = param(
        True, "Polyak target actors for the critic target, as TD3 and the reference code"
    )


@dataclass(frozen=True)
class GAMIDPrunedConfig(GAMIDConfig):
    """GAMID with the shared pruning component (the AEAP paper's Fig. 6 and Fig. 14)."""

    pruning: PruningConfig = param(PruningConfig(), "Adaptive pruning (xi, c, kappa, rules)")
