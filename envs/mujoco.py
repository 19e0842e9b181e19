"""MuJoCo locomotion tasks (Gymnasium v5 and v4) as a benchsuite environment family.

The paper's six tasks are listed in both versions; any other Gymnasium MuJoCo id at v4 or v5
(Reacher-v5, ...) is handled too. A report never pools versions of one task: ``EnvInfo``
carries the version. Per-environment hyperparameters (the Zoo's Swimmer gamma) live in each
algorithm's ``hyperparams/<algo>.yml``.

Training envs are wrapped with the diversity recorders their options switch on and, outermost,
:class:`envs.resumable.ResumableMujoco`, so a checkpoint restores the exact physics state.
"""

from __future__ import annotations

import functools
import warnings
from collections.abc import Mapping
from typing import Any

import gymnasium as gym

from benchsuite import EnvInfo, UserError
from envs.diversity import DEFAULT_EXPLORATION_BINS
from envs.gymnasium_generic import describe_and_close, family_of, split_id
from envs.roles import family_plugin, prepare

TASKS = ("HalfCheetah", "Hopper", "Walker2d", "Ant", "Humanoid", "Swimmer")
"""The paper's MuJoCo tasks."""
VERSIONS = ("v5", "v4")
"""Versions handled (v2/v3 need the unmaintained mujoco-py)."""

EXPLORATION_BINS = {"Humanoid": 50, "Walker2d": 10}
"""Bins per dimension of the exploration measure (paper B.4); other tasks get 10."""

INSTALL_HINT = "pip install 'gymnasium[mujoco]'"


def exploration_bins(task: str) -> int:
    """The task's default number of bins for :class:`envs.diversity.ExplorationCounter`."""
    return EXPLORATION_BINS.get(task, DEFAULT_EXPLORATION_BINS)


def handles(env_id: str) -> bool:
    """A registered Gymnasium MuJoCo id at a supported version."""
    _, version = split_id(env_id)
    if version not in VERSIONS or env_id not in gym.registry:
        return False
    return family_of(gym.spec(env_id)) == "mujoco"


def _make_raw(env_id: str) -> gym.Env:
    try:
        with warnings.catch_warnings():
            # v4 is supported deliberately (the paper's baselines use it); skip "out of date".
            warnings.filterwarnings(
                "ignore", message=".*is out of date", category=DeprecationWarning
            )
            return gym.make(env_id)
    except gym.error.DependencyNotInstalled as exc:
        raise UserError(f"'{env_id}' needs MuJoCo: {INSTALL_HINT} ({exc})") from exc


@functools.cache
def info(env_id: str) -> EnvInfo:
    """Metadata of ``env_id`` (built once, cached)."""
    return describe_and_close(env_id, _make_raw(env_id), "mujoco")


def make(env_id: str, seed: int, role: str, options: Mapping[str, Any]) -> gym.Env:
    """Build and seed ``env_id``; training envs get diversity recorders and faithful pickling."""
    task, _ = split_id(env_id)
    build = functools.partial(_make_raw, env_id)
    return prepare(build, seed, role, options, exploration_bins(task), resumable=True)


def listed_ids() -> list[str]:
    """The paper's tasks in every supported version, v5 first."""
    return [f"{task}-{version}" for version in VERSIONS for task in TASKS]


MUJOCO_PLUGIN = family_plugin(
    name="mujoco",
    description="MuJoCo locomotion (Gymnasium v5, v4)",
    handles=handles,
    info=info,
    make=make,
    listed_ids=listed_ids,
    requirement_hint=INSTALL_HINT,
)
