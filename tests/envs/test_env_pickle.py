"""Training envs pickle faithfully: physics, goal, RNGs, TimeLimit count and recorder stats."""

from __future__ import annotations

import pickle

import gymnasium as gym
import numpy as np
import pytest

from benchsuite.plugins import find_env_diagnostics
from envs.bandit import BANDIT_PLUGIN
from envs.fetch import FETCH_PLUGIN
from envs.mujoco import MUJOCO_PLUGIN

DIVERSITY_ON = {"diversity_pca": True, "diversity_exploration": True, "pca_window": 64}

CASES = [
    (MUJOCO_PLUGIN, "Hopper-v5"),
    (MUJOCO_PLUGIN, "Ant-v5"),  # its reward reads body positions one substep old
    (MUJOCO_PLUGIN, "Humanoid-v4"),
    (FETCH_PLUGIN, "FetchPush-v4"),  # goal and object position are sampled per episode
    (BANDIT_PLUGIN, "Bandit1D-v0"),
]


def _same(a, b) -> bool:
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)
    return np.array_equal(a, b)


def _advance(env: gym.Env, rng: np.random.Generator, steps: int) -> None:
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(rng.uniform(-1, 1, env.action_space.shape))
        if terminated or truncated:
            env.reset()


def _lockstep(env_a: gym.Env, env_b: gym.Env, rng: np.random.Generator, steps: int) -> None:
    """Step both with the same actions (resetting both, unseeded, at episode ends)."""
    for _ in range(steps):
        action = rng.uniform(-1, 1, env_a.action_space.shape)
        out_a, out_b = env_a.step(action), env_b.step(action)
        assert _same(out_a[0], out_b[0])
        assert out_a[1:4] == out_b[1:4]
        if out_a[2] or out_a[3]:
            assert _same(env_a.reset()[0], env_b.reset()[0])


@pytest.mark.parametrize(("plugin", "env_id"), CASES, ids=[c[1] for c in CASES])
def test_unpickled_training_env_continues_identically(plugin, env_id):
    env = plugin.make(env_id, 3, "train", plugin.resolve_options(DIVERSITY_ON))
    rng = np.random.default_rng(0)
    _advance(env, rng, 37)
    copy = pickle.loads(pickle.dumps(env))
    assert find_env_diagnostics(copy) == find_env_diagnostics(env)
    _lockstep(env, copy, rng, 80)  # crosses Fetch's 50-step episode end
    assert find_env_diagnostics(copy) == find_env_diagnostics(env)


def test_episode_count_and_rng_survive_pickling():
    env = MUJOCO_PLUGIN.make("Hopper-v5", 0, "train", MUJOCO_PLUGIN.resolve_options({}))
    for _ in range(5):
        env.step(np.zeros(3))
    copy = pickle.loads(pickle.dumps(env))
    time_limit = copy.get_wrapper_attr("_elapsed_steps")
    assert time_limit == 5
    assert copy.unwrapped.data.time == env.unwrapped.data.time > 0
    assert _same(copy.reset()[0], env.reset()[0])  # same np_random draw of the reset noise


def test_without_the_wrapper_gymnasium_loses_the_state():
    """Why the wrapper exists: EzPickle rebuilds a fresh simulator."""
    env = gym.make("Hopper-v5")
    env.reset(seed=0)
    for _ in range(5):
        env.step(np.zeros(3))
    assert pickle.loads(pickle.dumps(env)).unwrapped.data.time == 0.0


def test_sb3_model_with_the_training_env_resumes_identically(tmp_path):
    """The checkpoint path itself: torch.save of a TD3 model holding the training env."""
    import torch
    from stable_baselines3 import TD3

    env = MUJOCO_PLUGIN.make("Hopper-v5", 0, "train", MUJOCO_PLUGIN.resolve_options({}))
    model = TD3(
        "MlpPolicy",
        env,
        buffer_size=1000,
        learning_starts=500,
        seed=0,
        policy_kwargs={"net_arch": [8]},
    )
    model.learn(30)
    torch.save(model, tmp_path / "model.pt")
    restored = torch.load(tmp_path / "model.pt", weights_only=False)
    model.learn(40, reset_num_timesteps=False)
    restored.learn(40, reset_num_timesteps=False)
    assert np.array_equal(model._last_obs, restored._last_obs)
    assert restored.num_timesteps == model.num_timesteps == 70
