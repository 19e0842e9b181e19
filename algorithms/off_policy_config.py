"""Config fields shared by the built-in off-policy algorithms, written once.

Keys carry stable-baselines3's names, so ``--set learning_rate=3e-4`` reads the same for every
algorithm. ``TD3BaseConfig`` holds the shared TD3 base (td3, aeap and later ensembles on it)
with the RL Baselines3 Zoo's td3.yml MuJoCo defaults; SAC-based configs start from
``OffPolicyConfig`` and set their own defaults.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from benchsuite import param

HYPERPARAMS = Path(__file__).parent / "hyperparams"
"""Per-environment Zoo overrides, one YAML file per TD3 or SAC base (``td3.yml``, ``sac.yml``)."""


@dataclass(frozen=True)
class HerConfig:
    """Hindsight Experience Replay, used automatically on goal-conditioned tasks."""

    n_sampled_goal: int = param(4, "Virtual goals sampled per real transition")
    goal_selection_strategy: Literal["future", "final", "episode"] = param(
        "future", "Where relabelled goals come from"
    )


@dataclass(frozen=True)
class OffPolicyConfig:
    """Replay, schedule and network keys of every off-policy algorithm."""

    learning_rate: float = param(1e-3, "Adam learning rate")
    buffer_size: int = param(1_000_000, "Replay buffer capacity (transitions)")
    learning_starts: int = param(10_000, "Uniform-random steps before learning starts")
    batch_size: int = param(256, "Minibatch size")
    tau: float = param(0.005, "Polyak coefficient of the target networks")
    gamma: float = param(0.99, "Discount factor")
    train_freq: int = param(1, "Environment steps between updates")
    gradient_steps: int = param(1, "Gradient steps per update")
    net_arch: list[int] = param([400, 300], "Hidden layer sizes of actor(s) and critics")
    her: HerConfig = param(HerConfig(), "HER settings (goal-conditioned tasks only)")


@dataclass(frozen=True)
class TD3BaseConfig(OffPolicyConfig):
    """The TD3 base: Zoo td3.yml MuJoCo defaults (net [400, 300], lr 1e-3, noise 0.1)."""

    action_noise_std: float = param(0.1, "Gaussian exploration noise std (in [-1, 1] units)")
    policy_delay: int = param(2, "Critic updates per actor update")
    target_policy_noise: float = param(0.2, "Target policy smoothing noise std")
    target_noise_clip: float = param(0.5, "Clip of the target policy noise")
