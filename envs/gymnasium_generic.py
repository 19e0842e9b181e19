"""Any registered Gymnasium id as a benchsuite environment (the lowest-priority fallback).

Family plugins (MuJoCo, Fetch, the bandit) register with a higher priority and add their own
metadata and wrappers; this one makes ``bench run --env Pendulum-v1`` work for any id.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Mapping
from typing import Any

import gymnasium as gym
from gymnasium import spaces

from benchsuite.plugins import EnvInfo, EnvPlugin

_VERSION = re.compile(r"^(?P<task>.+)-(?P<version>v\d+)$")


def split_id(env_id: str) -> tuple[str, str]:
    """``"Hopper-v5"`` -> ``("Hopper", "v5")``; an id without a version gets ``""``."""
    match = _VERSION.match(env_id)
    return (match["task"], match["version"]) if match else (env_id, "")


def family_of(spec: gym.envs.registration.EnvSpec) -> str:
    """Guess the family from where the environment's class lives."""
    entry = str(spec.entry_point)
    if "gymnasium.envs.mujoco" in entry:
        return "mujoco"
    if "gymnasium_robotics" in entry and "fetch" in entry.lower():
        return "fetch"
    if "classic_control" in entry or "box2d" in entry:
        return "classic"
    return "other"


def is_goal_space(space: spaces.Space) -> bool:
    """A goal-conditioned (HER-ready) observation space."""
    return isinstance(space, spaces.Dict) and {
        "observation",
        "achieved_goal",
        "desired_goal",
    } <= set(space.spaces)


def describe(env_id: str, env: gym.Env, family: str) -> EnvInfo:
    """EnvInfo from a constructed environment."""
    task, version = split_id(env_id)
    action_space = env.action_space
    if isinstance(action_space, spaces.Box):
        kind, dim = "box", int(action_space.shape[0])
        low, high = tuple(map(float, action_space.low)), tuple(map(float, action_space.high))
    elif isinstance(action_space, spaces.Discrete):
        kind, dim, low, high = "discrete", 1, (0.0,), (float(action_space.n - 1),)
    else:
        kind, dim, low, high = type(action_space).__name__.lower(), 0, (), ()
    return EnvInfo(
        env_id=env_id,
        family=family,
        task=task,
        version=version,
        action_kind=kind,
        action_dim=dim,
        action_low=low,
        action_high=high,
        max_episode_steps=env.spec.max_episode_steps if env.spec else None,
        goal_conditioned=is_goal_space(env.observation_space),
        obs_dim=int(spaces.flatdim(env.observation_space)),
    )


def _registered(env_id: str) -> bool:
    return env_id in gym.registry


def describe_and_close(env_id: str, env: gym.Env, family: str) -> EnvInfo:
    """EnvInfo of a freshly built ``env``, which is closed afterwards."""
    try:
        return describe(env_id, env, family)
    finally:
        env.close()


def seed_env(env: gym.Env, seed: int) -> gym.Env:
    """Reset ``env`` with ``seed`` and seed its action space; returns ``env``."""
    env.reset(seed=seed)
    env.action_space.seed(seed)
    return env


@functools.cache
def _info(env_id: str) -> EnvInfo:
    return describe_and_close(env_id, gym.make(env_id), family_of(gym.spec(env_id)))


def make(env_id: str, seed: int, role: str, options: Mapping[str, Any] | None = None) -> gym.Env:
    """Build and seed ``env_id`` (reset with ``seed``; action space seeded too)."""
    return seed_env(gym.make(env_id), seed)


def _listed() -> list[str]:
    return ["Pendulum-v1", "MountainCarContinuous-v0", "CartPole-v1"]


GYMNASIUM_PLUGIN = EnvPlugin(
    name="gymnasium",
    description="Any registered Gymnasium id (fallback)",
    handles=_registered,
    info=_info,
    make=make,
    listed_ids=_listed,
    priority=0,
)
