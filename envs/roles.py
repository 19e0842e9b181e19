"""What every family's ``make`` does after building the raw env, written once.

A training env gets the diversity recorders that the options switch on and, for MuJoCo-based
families, :class:`~envs.resumable.ResumableMujoco` so checkpoints pickle its physics state;
an evaluation env stays bare. Every env is reset with ``seed`` and its action space seeded.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gymnasium as gym

from benchsuite import EnvInfo
from envs.diversity import add_diversity
from envs.gymnasium_generic import describe


def prepare(
    env: gym.Env,
    seed: int,
    role: str,
    options: Mapping[str, Any],
    exploration_bins: int,
    resumable: bool,
) -> gym.Env:
    """Wrap ``env`` for ``role`` ("train" or "eval"), then seed it."""
    from envs.resumable import ResumableMujoco

    if role not in ("train", "eval"):
        raise ValueError(f"role must be 'train' or 'eval', got {role!r}")
    if role == "train":
        env = add_diversity(env, options, exploration_bins)
        if resumable:
            env = ResumableMujoco(env)
    env.reset(seed=seed)
    env.action_space.seed(seed)
    return env


def describe_and_close(env_id: str, env: gym.Env, family: str) -> EnvInfo:
    """EnvInfo of a freshly built ``env``, which is closed afterwards."""
    try:
        return describe(env_id, env, family)
    finally:
        env.close()
