"""What every family plugin here shares, written once: its registration and the tail of ``make``.

:func:`family_plugin` registers a family above the generic fallback with the diversity env
options, checked. :func:`prepare` builds an env for a role: a training env gets the diversity
recorders that the options switch on and, for MuJoCo-based families,
:class:`~envs.resumable.ResumableMujoco` so checkpoints pickle its physics state; an evaluation
env stays bare. Every env is reset with ``seed`` and its action space seeded.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import gymnasium as gym

from envs.diversity import DIVERSITY_OPTIONS, add_diversity
from envs.diversity import check_options as check_diversity_options
from envs.gymnasium_generic import seed_env
from envs.options import CheckedEnvPlugin

FAMILY_PRIORITY = 10
"""Family plugins win over the generic Gymnasium fallback (priority 0)."""


def family_plugin(**fields: Any) -> CheckedEnvPlugin:
    """A family's plugin: ``fields`` (name, description, handles, info, make, listed_ids,
    requirement_hint) plus the priority and the checked diversity options every family shares."""
    return CheckedEnvPlugin(
        priority=FAMILY_PRIORITY,
        option_defaults=dict(DIVERSITY_OPTIONS),
        check_options=check_diversity_options,
        **fields,
    )


def prepare(
    build: Callable[[], gym.Env],
    seed: int,
    role: str,
    options: Mapping[str, Any],
    exploration_bins: int,
    resumable: bool,
) -> gym.Env:
    """Build the raw env with ``build()``, wrap it for ``role`` ("train" or "eval"), seed it.

    ``options`` are the resolved (already checked) env options.
    """
    from envs.resumable import ResumableMujoco

    if role not in ("train", "eval"):
        raise ValueError(f"role must be 'train' or 'eval', got {role!r}")
    env = build()
    if role == "train":
        env = add_diversity(env, options, exploration_bins)
        if resumable:
            env = ResumableMujoco(env)
    return seed_env(env, seed)
