"""HER relabelling on a hand-made FetchReach episode (stable-baselines3's HerReplayBuffer).

Every sampled transition's reward must equal ``compute_reward`` of the goal it was given:
the original goal for real transitions, a later achieved goal ("future") for relabelled ones.
"""

from __future__ import annotations

import numpy as np
import pytest
from stable_baselines3 import HerReplayBuffer
from stable_baselines3.common.vec_env import DummyVecEnv

from envs.fetch import FETCH_PLUGIN

EPISODE = 10
DESIRED = np.array([1.3, 0.7, 0.5])


def _obs(achieved: np.ndarray) -> dict[str, np.ndarray]:
    """A batch-of-one dict observation with a hand-chosen achieved goal."""
    return {
        "observation": np.zeros((1, 10), np.float32),
        "achieved_goal": achieved[None].astype(np.float32),
        "desired_goal": DESIRED[None].astype(np.float32),
    }


def _threshold_reward(achieved: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """FetchReach's sparse reward written out: 0 within 5 cm of the goal, else -1."""
    return -(np.linalg.norm(achieved - goal, axis=-1) > 0.05).astype(np.float32)


@pytest.fixture(scope="module")
def filled_buffer():
    env = FETCH_PLUGIN.make("FetchReach-v4", 0, "train", FETCH_PLUGIN.resolve_options({}))
    venv = DummyVecEnv([lambda: env])
    buffer = HerReplayBuffer(
        1000, venv.observation_space, venv.action_space, env=venv, n_sampled_goal=4
    )
    # The gripper moves in a straight line towards the goal, 2 cm a step along x, and stops
    # 1.5 cm short of it (no distance falls on the 5 cm threshold): only the last transitions
    # come within 5 cm, so real rewards are mostly -1, and no achieved goal equals the
    # desired one (relabelled goals are recognisable).
    path = [DESIRED - [0.015 + 0.02 * (EPISODE - t), 0.0, 0.0] for t in range(EPISODE + 1)]
    for t in range(EPISODE):
        next_achieved = path[t + 1]
        reward = _threshold_reward(next_achieved, DESIRED)
        done = np.array([t == EPISODE - 1])
        buffer.add(_obs(path[t]), _obs(next_achieved), np.zeros((1, 4)), reward, done, [{}])
    return buffer, venv, np.array(path)


def test_every_sampled_reward_equals_compute_reward_of_its_goal(filled_buffer):
    buffer, venv, _ = filled_buffer
    np.random.seed(0)
    batch = buffer.sample(256)
    achieved_next = batch.next_observations["achieved_goal"].numpy()
    goals = batch.observations["desired_goal"].numpy()
    rewards = batch.rewards.numpy().ravel()
    expected = venv.env_method("compute_reward", achieved_next, goals, [{}] * len(goals))[0]
    np.testing.assert_array_equal(rewards, expected)
    np.testing.assert_array_equal(rewards, _threshold_reward(achieved_next, goals))


def test_relabelled_goals_are_later_achieved_goals_of_the_episode(filled_buffer):
    buffer, _, path = filled_buffer
    np.random.seed(1)
    batch = buffer.sample(512)
    goals = batch.observations["desired_goal"].numpy().astype(np.float64)
    achieved = batch.observations["achieved_goal"].numpy().astype(np.float64)
    relabelled = ~np.all(np.isclose(goals, DESIRED, atol=1e-6), axis=1)
    assert 0.6 < relabelled.mean() < 0.9  # n_sampled_goal=4: 4/5 of the samples
    step_of = lambda x: np.argmin(np.linalg.norm(path[None] - x[:, None], axis=2), axis=1)  # noqa: E731
    assert np.all(step_of(goals[relabelled]) > step_of(achieved[relabelled]))  # "future"
    rewards = batch.rewards.numpy().ravel()
    assert (rewards[relabelled] == 0).any() and (rewards[~relabelled] == -1).any()
