"""The MuJoCo family: ids, metadata, Gymnasium's env checker, wrappers, Zoo overrides."""

from __future__ import annotations

import gymnasium as gym
import pytest
from gymnasium.utils.env_checker import check_env

from benchsuite import UserError, registry
from benchsuite.plugins import find_env_diagnostics
from envs.diversity import ActionPCA, ExplorationCounter
from envs.mujoco import MUJOCO_PLUGIN, TASKS
from envs.resumable import ResumableMujoco

DIVERSITY_ON = {"diversity_pca": True, "diversity_exploration": True}


def _chain(env: gym.Env) -> list[type]:
    kinds = []
    while isinstance(env, gym.Wrapper):
        kinds.append(type(env))
        env = env.env
    return kinds


def test_lists_the_six_tasks_in_v5_and_v4():
    ids = MUJOCO_PLUGIN.listed_ids()
    assert len(ids) == 12
    assert {f"{t}-{v}" for t in TASKS for v in ("v4", "v5")} == set(ids)


@pytest.mark.parametrize("env_id", ["Hopper-v5", "Swimmer-v4", "Reacher-v5"])
def test_registry_picks_the_mujoco_plugin(env_id):
    assert registry.env_plugin_for(env_id).name == "mujoco"


def test_older_versions_and_other_families_are_not_handled():
    assert not MUJOCO_PLUGIN.handles("Hopper-v3")
    assert not MUJOCO_PLUGIN.handles("Pendulum-v1")
    assert not MUJOCO_PLUGIN.handles("NoSuchTask-v5")


@pytest.mark.parametrize("env_id", ["Humanoid-v5", "Humanoid-v4"])
def test_info_carries_family_task_and_version(env_id):
    info = MUJOCO_PLUGIN.info(env_id)
    assert (info.family, info.task, info.version) == ("mujoco", "Humanoid", env_id[-2:])
    assert info.action_kind == "box" and info.action_dim == 17
    assert info.max_episode_steps == 1000 and not info.goal_conditioned


@pytest.mark.parametrize("env_id", ["Hopper-v5", "Hopper-v4"])
def test_env_checker_passes(env_id):
    # Render checks open windows (GLFW), which a headless machine cannot.
    check_env(gym.make(env_id).unwrapped, skip_render_check=True)


def test_env_checker_passes_on_the_wrapped_training_env():
    options = MUJOCO_PLUGIN.resolve_options(DIVERSITY_ON)
    env = MUJOCO_PLUGIN.make("Hopper-v5", 0, "train", options)
    check_env(env, skip_render_check=True)


def test_training_env_gets_recorders_and_resumable_wrapper_eval_env_does_not():
    options = MUJOCO_PLUGIN.resolve_options(DIVERSITY_ON)
    train = MUJOCO_PLUGIN.make("Walker2d-v5", 1, "train", options)
    evaluation = MUJOCO_PLUGIN.make("Walker2d-v5", 2, "eval", options)
    assert _chain(train)[:3] == [ResumableMujoco, ExplorationCounter, ActionPCA]
    assert not {ResumableMujoco, ExplorationCounter, ActionPCA} & set(_chain(evaluation))


def test_recorders_are_off_by_default():
    env = MUJOCO_PLUGIN.make("Hopper-v5", 0, "train", MUJOCO_PLUGIN.resolve_options({}))
    assert _chain(env)[:2] == [ResumableMujoco, gym.wrappers.TimeLimit]
    env.step(env.action_space.sample())
    assert find_env_diagnostics(env) == {}


def test_diagnostics_reach_the_harness_lookup():
    options = MUJOCO_PLUGIN.resolve_options(DIVERSITY_ON)
    env = MUJOCO_PLUGIN.make("Hopper-v5", 0, "train", options)
    for _ in range(20):
        env.step(env.action_space.sample())
    found = find_env_diagnostics(env)
    assert len(found["diversity/pca_explained_variance"]) == 3  # Hopper: 3-D actions
    assert found["diversity/distinct_states"] >= 1


@pytest.mark.parametrize(("env_id", "bins"), [("Humanoid-v5", 50), ("Walker2d-v4", 10)])
def test_exploration_bins_default_per_task_as_in_the_paper(env_id, bins):
    options = MUJOCO_PLUGIN.resolve_options({"diversity_exploration": True})
    env = MUJOCO_PLUGIN.make(env_id, 0, "train", options)
    counter = env.env
    assert isinstance(counter, ExplorationCounter) and len(counter.edges) == bins - 1


def test_exploration_bins_option_overrides_the_task_default():
    options = MUJOCO_PLUGIN.resolve_options({"diversity_exploration": True, "exploration_bins": 7})
    env = MUJOCO_PLUGIN.make("Humanoid-v5", 0, "train", options)
    assert len(env.env.edges) == 6


@pytest.mark.parametrize(
    "options",
    [
        {"diversity_pca": "yes"},
        {"pca_window": 1},
        {"exploration_bins": 1},
        {"exploration_bins": 2.5},
        {"no_such_option": 1},
    ],
)
def test_bad_env_options_are_refused_when_resolved(options):
    with pytest.raises(UserError):
        MUJOCO_PLUGIN.resolve_options(options)


def test_unknown_role_is_an_error():
    with pytest.raises(ValueError, match="role"):
        MUJOCO_PLUGIN.make("Hopper-v5", 0, "test", MUJOCO_PLUGIN.resolve_options({}))


@pytest.mark.parametrize(("algo", "gamma"), [("td3", 0.9999), ("sac", 0.999)])
def test_zoo_swimmer_gamma_applies_to_both_versions(algo, gamma):
    plugin = registry.algorithm(algo)
    for env_id in ("Swimmer-v5", "Swimmer-v4"):
        assert plugin.resolve_config(env_id).gamma == gamma
    assert plugin.resolve_config("Hopper-v5").gamma == 0.99
