"""RSNorm: running statistics against numpy, the normalisation formula, the wrapper."""

from __future__ import annotations

import pickle

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from envs.rsnorm import RSNormObservation, RunningMeanStd


def test_initial_statistics():
    stats = RunningMeanStd((3,))
    assert np.array_equal(stats.mean, np.zeros(3)) and np.array_equal(stats.var, np.ones(3))
    assert stats.count == pytest.approx(1e-4)


def test_matches_numpy_mean_and_variance_of_the_stream():
    data = np.random.default_rng(0).normal(3.0, 2.0, size=(500, 4))
    stats = RunningMeanStd((4,))
    for row in data:
        stats.update(row)
    assert stats.count == pytest.approx(500 + 1e-4)
    np.testing.assert_allclose(stats.mean, data.mean(axis=0), rtol=1e-5)
    np.testing.assert_allclose(stats.var, data.var(axis=0), rtol=1e-5)


def test_one_observation_follows_the_papers_recursion():
    """Eq. (1): mu_t = mu + delta / t, var_t = (t-1)/t (var + delta^2 / t), t = count."""
    stats = RunningMeanStd((1,))
    mean, var, count = 0.0, 1.0, 1e-4
    for x in (2.0, -1.0, 5.0):
        stats.update(np.array([x]))
        count += 1
        delta = x - mean
        mean, var = mean + delta / count, (count - 1) / count * (var + delta**2 / count)
        assert stats.mean[0] == pytest.approx(mean) and stats.var[0] == pytest.approx(var)


def test_batch_update_equals_sequential_updates():
    data = np.random.default_rng(1).normal(size=(64, 2))
    batched, sequential = RunningMeanStd((2,)), RunningMeanStd((2,))
    batched.update(data[:40])
    batched.update(data[40:])
    for row in data:
        sequential.update(row)
    np.testing.assert_allclose(batched.mean, sequential.mean)
    np.testing.assert_allclose(batched.var, sequential.var)


def test_normalize_formula():
    stats = RunningMeanStd((2,))
    stats.mean, stats.var = np.array([1.0, -2.0]), np.array([4.0, 0.0])
    out = stats.normalize(np.array([3.0, -2.0]))
    np.testing.assert_allclose(out, [2.0 / np.sqrt(4.0 + 1e-8), 0.0])


def test_wrapper_updates_while_training_and_freezes_for_evaluation():
    train = RSNormObservation(gym.make("Pendulum-v1"))
    train.reset(seed=0)
    for _ in range(50):
        train.step(train.action_space.sample())
    assert train.stats.count == pytest.approx(51 + 1e-4)
    frozen = RSNormObservation(gym.make("Pendulum-v1"), update=False, stats=train.stats)
    before = frozen.stats.mean.copy()
    obs, _ = frozen.reset(seed=1)
    raw = frozen.unwrapped._get_obs()
    np.testing.assert_allclose(obs, train.stats.normalize(raw), rtol=1e-6)
    frozen.step(frozen.action_space.sample())
    assert np.array_equal(frozen.stats.mean, before) and train.stats.count == pytest.approx(
        51 + 1e-4
    )


def test_env_checker_passes_on_the_frozen_wrapper():
    # A reset with the same seed must give the same observation: true once frozen.
    check_env(RSNormObservation(gym.make("Pendulum-v1"), update=False), skip_render_check=True)


def test_statistics_pickle_with_the_wrapper():
    env = RSNormObservation(gym.make("Pendulum-v1"))
    env.reset(seed=0)
    env.step(env.action_space.sample())
    copy = pickle.loads(pickle.dumps(env))
    assert np.array_equal(copy.stats.mean, env.stats.mean) and copy.stats.count == env.stats.count


def test_dict_observations_are_refused():
    from envs.fetch import require_robotics

    require_robotics()
    with pytest.raises(TypeError, match="Box"):
        RSNormObservation(gym.make("FetchReach-v4"))
