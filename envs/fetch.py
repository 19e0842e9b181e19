"""Fetch robotics tasks (gymnasium-robotics, v4) as a goal-conditioned environment family.

Observations are dicts (``observation``, ``achieved_goal``, ``desired_goal``) end to end;
``EnvInfo.goal_conditioned`` is true, so ``bench run`` refuses algorithms that do not declare
goal support, and those that do use stable-baselines3's ``HerReplayBuffer``. The harness
records ``info["is_success"]`` at the end of each evaluation episode as the success rate.
Per-environment hyperparameters (the Zoo's HER settings) are the ``Fetch*`` blocks of each
algorithm's ``hyperparams/<algo>.yml``.

gymnasium-robotics is imported lazily: :func:`handles` recognises Fetch ids without it, so a
missing package gives a message naming it instead of "unknown environment".
"""

from __future__ import annotations

import contextlib
import functools
import io
import re
from collections.abc import Mapping
from types import ModuleType
from typing import Any

import gymnasium as gym

from benchsuite import EnvInfo, UserError
from envs.diversity import DEFAULT_EXPLORATION_BINS
from envs.gymnasium_generic import describe_and_close
from envs.roles import family_plugin, prepare

TASKS = ("FetchPush", "FetchSlide", "FetchPickAndPlace", "FetchReach")
"""The paper's Fetch tasks, plus FetchReach for quick checks."""
VERSION = "v4"
INSTALL_HINT = "pip install gymnasium-robotics"

_FETCH_ID = re.compile(r"^Fetch[A-Za-z]+-v\d+$")


def require_robotics() -> ModuleType:
    """Import gymnasium-robotics and register its envs (UserError naming it if missing)."""
    try:
        # Its import prints an unrelated notice about the Adroit tasks to stderr; hide it.
        with contextlib.redirect_stderr(io.StringIO()):
            import gymnasium_robotics
    except ImportError as exc:
        raise UserError(
            f"Fetch tasks need the gymnasium-robotics package; install gymnasium-robotics: "
            f"{INSTALL_HINT} ({exc})"
        ) from exc
    gym.register_envs(gymnasium_robotics)
    return gymnasium_robotics


def handles(env_id: str) -> bool:
    """A Fetch id (``Fetch<Task>-v<n>``), recognised without importing gymnasium-robotics."""
    return bool(_FETCH_ID.match(env_id))


def _make_raw(env_id: str) -> gym.Env:
    require_robotics()
    try:
        return gym.make(env_id)
    except gym.error.Error as exc:
        if env_id in gym.registry:
            raise
        known = ", ".join(k for k in gym.registry if handles(k))
        raise UserError(f"Unknown Fetch environment '{env_id}'. Known: {known}") from exc


def info(env_id: str) -> EnvInfo:
    """Metadata of ``env_id`` (UserError if gymnasium-robotics is missing)."""
    require_robotics()
    return _cached_info(env_id)


@functools.cache
def _cached_info(env_id: str) -> EnvInfo:
    return describe_and_close(env_id, _make_raw(env_id), "fetch")


def make(env_id: str, seed: int, role: str, options: Mapping[str, Any]) -> gym.Env:
    """Build and seed ``env_id``; training envs get diversity recorders and faithful pickling."""
    build = functools.partial(_make_raw, env_id)
    return prepare(build, seed, role, options, DEFAULT_EXPLORATION_BINS, resumable=True)


def listed_ids() -> list[str]:
    return [f"{task}-{VERSION}" for task in TASKS]


FETCH_PLUGIN = family_plugin(
    name="fetch",
    description="Fetch robotics, goal-conditioned (gymnasium-robotics v4, HER)",
    handles=handles,
    info=info,
    make=make,
    listed_ids=listed_ids,
    requirement_hint=INSTALL_HINT,
)
