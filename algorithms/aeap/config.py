"""AEAP's typed config: Algorithm 1's hyperparameters plus the TD3 base (Zoo MuJoCo defaults).

TD3 keys carry stable-baselines3's names, so ``--set learning_rate=3e-4`` reads the same for
``td3`` and ``aeap``. Defaults are the paper's aggressive setting (N=7, c=1.5).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from algorithms.off_policy_config import TD3BaseConfig
from benchsuite import UserError, param


@dataclass(frozen=True)
class PruningConfig:
    """Switches of the two pruning rules (the paper's Fig. 9 ablation)."""

    performance: bool = param(True, "Remove the lowest-Q actor when far below the best")
    redundancy: bool = param(True, "Remove the lower-Q actor of the closest pair when all close")


@dataclass(frozen=True)
class AEAPConfig(TD3BaseConfig):
    """AEAP (paper Algorithm 1) on a TD3 base with the Zoo's MuJoCo hyperparameters."""

    # -- AEAP ---------------------------------------------------------------------------
    n_actors: int = param(7, "Initial number of actors N")
    c: float = param(1.5, "Redundancy scale: zeta = c * sqrt(dim A) * a_max (a_max = 1, see docs)")
    xi: float = param(0.85, "Performance ratio threshold")
    kappa: int = param(10_000, "Environment steps between pruning checks")
    target_actors: bool = param(False, "Give each actor a Polyak target (Algorithm 1 has none)")
    target_actor_draw: Literal["per_update", "per_sample"] = param(
        "per_update", "Target actor j: one draw per update, or one per batch sample"
    )
    interaction: Literal["random", "greedy"] = param(
        "random", "Interaction actor: uniform over the active set, or argmax Q1"
    )
    update: Literal["one_random", "all"] = param(
        "one_random", "Actors updated per policy step: one uniform draw, or all active"
    )
    pruning: PruningConfig = param(PruningConfig(), "Pruning rule switches")
    record_actor_actions: bool = param(
        False, "Add each actor's action at the first observation to the diagnostics"
    )
    # The TD3 keys (stable-baselines3 names, Zoo td3.yml MuJoCo defaults) come from
    # TD3BaseConfig; batch_size is also the size of the pruning batch.

    def validate(self) -> None:
        """Raise UserError on values the algorithm cannot run with."""
        checks = [
            (self.n_actors >= 1, "n_actors must be >= 1"),
            (0.0 < self.xi <= 1.0, "xi must be in (0, 1]"),
            (self.c >= 0.0, "c must be >= 0"),
            (self.kappa >= 1, "kappa must be >= 1"),
            (self.batch_size >= 1, "batch_size must be >= 1"),
            (self.train_freq >= 1, "train_freq must be >= 1"),
            (self.gradient_steps >= 0, "gradient_steps must be >= 0"),
            (self.policy_delay >= 1, "policy_delay must be >= 1"),
            (self.learning_starts >= 0, "learning_starts must be >= 0"),
            (self.buffer_size >= 1, "buffer_size must be >= 1"),
            (all(h >= 1 for h in self.net_arch), "net_arch sizes must be >= 1"),
        ]
        for ok, message in checks:
            if not ok:
                raise UserError(f"aeap: {message}")
