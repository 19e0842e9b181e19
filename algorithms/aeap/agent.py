"""The AEAP agent: paper Algorithm 1 on the shared ensemble core (``benchsuite.ensemble``).

Each environment step t (``learn``):

1. interaction: actor i ~ U(S) acts, ``a = clip(mu_i(s) + N(0, sigma), -1, 1)``; store;
2. critic step (``critic_loss``): j ~ U(S), ``a' = clip(mu_j(s') + clip(N(0, 0.2), +-0.5), +-1)``,
   TD3 target from the critic targets;
3. every ``policy_delay`` critic steps (``actor_loss``): k ~ U(S), mu_k alone maximises
   mean Q1(s, mu_k(s)); soft-update the critic targets (and mu_k's target if any);
4. every ``kappa`` steps past ``learning_starts``: the shared :class:`~benchsuite.ensemble.Pruner`.

Composes stable-baselines3 parts (``ReplayBuffer``, ``HerReplayBuffer`` over a one-env
``DummyVecEnv``) without subclassing an SB3 algorithm. Actions live in
[-1, 1] (tanh) inside the agent and the buffer, and are rescaled to the env's bounds only when
sent to the env, as in SB3. See ``docs/aeap.md`` for every departure from the paper.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NamedTuple

import gymnasium as gym
import numpy as np
import torch
from gymnasium import spaces
from stable_baselines3 import HerReplayBuffer
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.vec_env import DummyVecEnv

from algorithms.aeap.config import AEAPConfig
from benchsuite import BuildContext, NonFiniteLossError, UserError
from benchsuite.ensemble import (
    ActorEnsemble,
    EnsembleTracker,
    Pruner,
    PruningRules,
    TwinCritic,
    critic_mse,
    iter_member_parameters,
    make_adam,
    member_optimizers,
    member_seeds,
    redundancy_threshold,
    selection,
    smoothed_target_actions,
    soft_update_,
    td3_target,
)

GOAL_INPUT_KEYS = ("observation", "desired_goal")
"""Dict (goal) observations enter the networks as ``concat(observation, desired_goal)``."""
STATE_FILE = "aeap_agent.pt"


class Batch(NamedTuple):
    """A replay minibatch as the losses use it: float32, observations flattened."""

    obs: torch.Tensor  # [B, O]
    actions: torch.Tensor  # [B, A], in [-1, 1]
    next_obs: torch.Tensor  # [B, O]
    rewards: torch.Tensor  # [B]
    dones: torch.Tensor  # [B], 1 only for true terminations (not time-limit truncations)


def network_input_dim(space: spaces.Space, goal_conditioned: bool) -> int:
    """Width of the network input for ``space``."""
    if goal_conditioned:
        assert isinstance(space, spaces.Dict)
        return sum(int(np.prod(space[k].shape)) for k in GOAL_INPUT_KEYS)
    assert space.shape is not None
    return int(np.prod(space.shape))


class AEAPAgent:
    """Actor Ensemble with Adaptive Pruning (the AEAP paper, Algorithm 1), TD3 base."""

    def __init__(self, config: AEAPConfig, env: gym.Env, ctx: BuildContext) -> None:
        config.validate()
        if not isinstance(env.action_space, spaces.Box):
            raise UserError("aeap needs a Box action space")
        self.config = config
        self.env = env
        self.goal_conditioned = ctx.env_info.goal_conditioned
        self.action_low = env.action_space.low.astype(np.float64)
        self.action_high = env.action_space.high.astype(np.float64)
        self.action_dim = int(env.action_space.shape[0])
        obs_dim = network_input_dim(env.observation_space, self.goal_conditioned)
        seeds = np.random.SeedSequence(ctx.seed).spawn(6)
        torch_seed = member_seeds(ctx.seed, 6)  # the torch seeds of the same six streams

        n, hidden = config.n_actors, list(config.net_arch)
        self.actors = ActorEnsemble(n, obs_dim, self.action_dim, hidden, seed=torch_seed[0])
        # Algorithm 1 has no actor targets; ``target_actors`` adds them, TD3-style.
        self.actor_targets = copy.deepcopy(self.actors) if config.target_actors else None
        self.actor_optimizers = member_optimizers(self.actors, lr=config.learning_rate)
        self.critic = TwinCritic(obs_dim, self.action_dim, hidden, seed=torch_seed[1])
        self.critic_target = copy.deepcopy(self.critic)
        self.critic_optimizer = make_adam(self.critic.parameters(), config.learning_rate)
        for target in (self.actor_targets, self.critic_target):
            if target is not None:
                target.requires_grad_(False)

        self.tracker = EnsembleTracker(n)
        # Distances are measured between actions normalised to [-1, 1], so a_max = 1 here.
        self.zeta = redundancy_threshold(config.c, self.action_dim, a_max=1.0)
        rules = PruningRules(
            config.xi, self.zeta, config.pruning.performance, config.pruning.redundancy
        )
        self.pruner = Pruner(rules, every=config.kappa, start_after=config.learning_starts)

        self.selection_rng = np.random.default_rng(seeds[2])  # actor draws i, j, k
        self.noise_rng = np.random.default_rng(seeds[3])  # warm-up actions, exploration noise
        self.target_noise_gen = torch.Generator().manual_seed(torch_seed[4])
        self.act_rng = np.random.default_rng(seeds[5])  # act(deterministic=False) only

        self._vec_env: DummyVecEnv | None = None
        self.replay_buffer = self._make_buffer()
        self.num_timesteps = 0
        self.n_updates = 0
        self._critic_losses: list[float] = []
        self._actor_losses: list[float] = []
        self._last_obs, _ = env.reset()
        self._probe_obs = self._obs_tensor(self._last_obs)

    # -- plumbing -------------------------------------------------------------------------
    def _make_buffer(self) -> ReplayBuffer:
        cfg = self.config
        obs_space = self.env.observation_space
        if isinstance(obs_space, spaces.Box) and obs_space.dtype != np.float32:
            # The networks read float32: store float32 (half the memory of MuJoCo's float64,
            # and no conversion per sampled batch).
            obs_space = spaces.Box(
                obs_space.low.astype(np.float32),
                obs_space.high.astype(np.float32),
                dtype=np.float32,
            )
        common = dict(
            buffer_size=cfg.buffer_size,
            observation_space=obs_space,
            action_space=self.env.action_space,
            device="cpu",
            n_envs=1,
            handle_timeout_termination=True,
        )
        if not self.goal_conditioned:
            return ReplayBuffer(**common)  # type: ignore[arg-type]
        # HER relabels with env.compute_reward through a VecEnv: wrap the one training env.
        self._vec_env = DummyVecEnv([lambda: self.env])
        return HerReplayBuffer(
            **common,  # type: ignore[arg-type]
            env=self._vec_env,
            n_sampled_goal=cfg.her.n_sampled_goal,
            goal_selection_strategy=cfg.her.goal_selection_strategy,
        )

    def _flat_input(self, obs: Any) -> torch.Tensor:
        """Observation(s) as the float32 network input (goal dicts: observation + goal)."""
        if self.goal_conditioned:
            parts = [torch.as_tensor(obs[k], dtype=torch.float32) for k in GOAL_INPUT_KEYS]
            return torch.cat([p.reshape(p.shape[0], -1) if p.dim() > 1 else p for p in parts], -1)
        return torch.as_tensor(obs, dtype=torch.float32)

    def _obs_tensor(self, obs: Any) -> torch.Tensor:
        """One unbatched observation -> ``[1, O]``."""
        if self.goal_conditioned:
            obs = {k: np.asarray(obs[k]).reshape(1, -1) for k in GOAL_INPUT_KEYS}
            return self._flat_input(obs)
        return self._flat_input(np.asarray(obs).reshape(1, -1))

    def _to_batch(self, samples: Any) -> Batch:
        return Batch(
            obs=self._flat_input(samples.observations),
            actions=samples.actions.float(),
            next_obs=self._flat_input(samples.next_observations),
            rewards=samples.rewards.float().reshape(-1),
            dones=samples.dones.float().reshape(-1),
        )

    def sample_batch(self) -> Batch:
        """A minibatch from the replay buffer (SB3 sampling, global numpy RNG as in SB3)."""
        return self._to_batch(self.replay_buffer.sample(self.config.batch_size))

    def unscale(self, action: np.ndarray) -> np.ndarray:
        """[-1, 1] -> the env's bounds (stable-baselines3's ``unscale_action``)."""
        return self.action_low + 0.5 * (action + 1.0) * (self.action_high - self.action_low)

    # -- losses (public, testable on a fixed batch) ---------------------------------------
    def target_actions(self, next_obs: torch.Tensor, members: int | np.ndarray) -> torch.Tensor:
        """mu_j(s') before smoothing: one member for the batch, or one per sample ``[B]``."""
        source = self.actor_targets if self.actor_targets is not None else self.actors
        if isinstance(members, (int, np.integer)):
            return source.forward_member(next_obs, int(members))  # [B, A]
        chosen = sorted({int(m) for m in members})
        actions = source(next_obs, chosen)  # [U, B, A]
        rows = torch.as_tensor(np.searchsorted(chosen, members))
        return actions[rows, torch.arange(next_obs.shape[0])]  # [B, A]

    def critic_loss(self, batch: Batch, target_members: int | np.ndarray) -> torch.Tensor:
        """Sum over both critics of the MSE to the TD3 target built with actor(s) j."""
        cfg = self.config
        with torch.no_grad():
            next_actions = smoothed_target_actions(
                self.target_actions(batch.next_obs, target_members),
                cfg.target_policy_noise,
                cfg.target_noise_clip,
                self.target_noise_gen,
            )
            target = td3_target(
                self.critic_target,
                batch.next_obs,
                next_actions,
                batch.rewards,
                batch.dones,
                cfg.gamma,
            )
        return critic_mse(self.critic(batch.obs, batch.actions), target)

    def actor_loss(self, batch: Batch, members: Sequence[int]) -> torch.Tensor:
        """``sum_k -mean_B Q1(s, mu_k(s))`` over ``members``: each gets its own DPG gradient."""
        if len(members) == 1:
            actions = self.actors.forward_member(batch.obs, members[0])  # [B, A]
            return -self.critic.q1(batch.obs, actions).mean()
        actions = self.actors(batch.obs, members)  # [E, B, A]
        return -self.critic.q1_many(batch.obs, actions).mean(dim=1).sum()

    # -- the update (Algorithm 1, lines 8-14) ---------------------------------------------
    def train(self, gradient_steps: int) -> None:
        """``gradient_steps`` updates, each on a fresh minibatch."""
        for _ in range(gradient_steps):
            self.update(self.sample_batch())

    def update(self, batch: Batch) -> None:
        """One critic step and, every ``policy_delay`` steps, one actor step, on ``batch``."""
        cfg = self.config
        self.n_updates += 1
        active = self.tracker.active
        # Target actor j (line 9): one draw per update, or one per sample (option).
        if cfg.target_actor_draw == "per_sample":
            j: int | np.ndarray = selection.uniform_per_sample(
                active, batch.obs.shape[0], self.selection_rng
            )
        else:
            j = selection.uniform(active, self.selection_rng)
        critic_loss = self.critic_loss(batch, j)
        self.critic_optimizer.zero_grad(set_to_none=True)
        critic_loss.backward()
        self.critic_optimizer.step()
        self._record_loss(self._critic_losses, critic_loss.item(), "critic_loss")

        if self.n_updates % cfg.policy_delay != 0:
            return
        # Actor k (line 12): one uniform draw, or every active actor (selection study).
        if cfg.update == "one_random":
            members = [selection.uniform(active, self.selection_rng)]
        else:
            members = active
        actor_loss = self.actor_loss(batch, members)
        for k in members:
            self.actor_optimizers[k].zero_grad(set_to_none=True)
        actor_loss.backward()
        for k in members:
            self.actor_optimizers[k].step()
            self.tracker.record_update(k)
        self._record_loss(self._actor_losses, actor_loss.item() / len(members), "actor_loss")

        soft_update_(self.critic.parameters(), self.critic_target.parameters(), cfg.tau)
        if self.actor_targets is not None:
            # Only the updated actors' targets move (an unchanged actor keeps its target).
            soft_update_(
                iter_member_parameters(self.actors, members),
                iter_member_parameters(self.actor_targets, members),
                cfg.tau,
            )

    def _record_loss(self, sink: list[float], value: float, name: str) -> None:
        if not math.isfinite(value):
            raise NonFiniteLossError(f"aeap {name} = {value} at step {self.num_timesteps}")
        sink.append(value)

    # -- the environment loop (Algorithm 1, lines 5-7 and 15-23) --------------------------
    def learn(self, n_steps: int) -> None:
        """``n_steps`` more environment steps, with updates and pruning checks as scheduled."""
        cfg = self.config
        self._critic_losses, self._actor_losses = [], []
        for _ in range(n_steps):
            self._collect_step()
            t = self.num_timesteps
            if t > cfg.learning_starts and t % cfg.train_freq == 0:
                self.train(cfg.gradient_steps)
            if self.pruner.due(t, self.tracker.n_active):
                self.pruner.check(
                    t,
                    self.sample_batch().obs,
                    self.tracker,
                    self.actors,  # online actors mu_i (line 16)
                    self.critic_target.min_q_many,  # min of the target critics (line 17)
                )

    def _select_interaction_actor(self, obs: torch.Tensor) -> int:
        active = self.tracker.active
        if self.config.interaction == "greedy":
            return self._greedy_member(obs, active)
        return selection.uniform(active, self.selection_rng)

    def _greedy_member(self, obs: torch.Tensor, active: Sequence[int]) -> int:
        """The active actor with the highest Q1 at one observation (no critic call for one)."""
        if len(active) == 1:
            return active[0]
        return selection.greedy(active, self._q1_scores(obs, active))

    @torch.no_grad()
    def _q1_scores(self, obs: torch.Tensor, active: Sequence[int]) -> np.ndarray:
        """Q1(s, mu_i(s)) of each active actor at one observation ``[1, O]`` -> ``[E]``."""
        return self.critic.q1_many(obs, self.actors(obs, active))[:, 0].numpy()

    @torch.no_grad()
    def _collect_step(self) -> None:
        cfg = self.config
        if self.num_timesteps < cfg.learning_starts:
            # Uniform random actions during the freeze period, as stable-baselines3.
            action = self.noise_rng.uniform(-1.0, 1.0, self.action_dim)
        else:
            obs = self._obs_tensor(self._last_obs)
            i = self._select_interaction_actor(obs)
            action = self.actors.forward_member(obs, i)[0].numpy().astype(np.float64)
            if cfg.action_noise_std > 0:
                action = action + self.noise_rng.normal(0.0, cfg.action_noise_std, self.action_dim)
            action = np.clip(action, -1.0, 1.0)
            self.tracker.record_interaction(i)
        next_obs, reward, terminated, truncated, _ = self.env.step(self.unscale(action))
        # As SB3: done = terminated or truncated, and a time-limit truncation is flagged so the
        # buffer bootstraps through it; next_obs is the real final observation.
        self.replay_buffer.add(
            _batched(self._last_obs),
            _batched(next_obs),
            action.reshape(1, -1).astype(np.float32),
            np.array([reward], dtype=np.float32),
            np.array([terminated or truncated]),
            [{"TimeLimit.truncated": bool(truncated and not terminated)}],
        )
        self._last_obs = self.env.reset()[0] if (terminated or truncated) else next_obs
        self.num_timesteps += 1

    # -- the harness surface --------------------------------------------------------------
    @torch.no_grad()
    def act(self, obs: Any, deterministic: bool = True) -> np.ndarray:
        """Deterministic: the active actor with the highest Q1 at ``obs`` (the paper does not
        say which actor is evaluated); otherwise a uniform actor plus exploration noise."""
        obs_t = self._obs_tensor(obs)
        active = self.tracker.active
        if deterministic:
            member = self._greedy_member(obs_t, active)
        else:
            member = selection.uniform(active, self.act_rng)
        action = self.actors.forward_member(obs_t, member)[0].numpy().astype(np.float64)
        if not deterministic and self.config.action_noise_std > 0:
            noise = self.act_rng.normal(0.0, self.config.action_noise_std, self.action_dim)
            action = np.clip(action + noise, -1.0, 1.0)
        return self.unscale(action)

    def diagnostics(self) -> dict[str, Any]:
        """Ensemble counts and mask, mean losses over the last ``learn`` call, probe actions."""
        out: dict[str, Any] = self.tracker.metrics()
        out["n_updates"] = self.n_updates
        if self._critic_losses:
            out["losses/critic_loss"] = float(np.mean(self._critic_losses))
        if self._actor_losses:
            out["losses/actor_loss"] = float(np.mean(self._actor_losses))
        if self.config.record_actor_actions:
            out["actor_actions"] = self._probe_actions()
        return out

    @torch.no_grad()
    def _probe_actions(self) -> list[list[float] | None]:
        """Each actor's deterministic action (env units) at the first observation, or None."""
        out: list[list[float] | None] = []
        for m in range(self.tracker.n_members):
            if not self.tracker.is_active(m):
                out.append(None)
                continue
            action = self.actors.forward_member(self._probe_obs, m)[0].numpy().astype(np.float64)
            out.append([float(x) for x in self.unscale(action)])
        return out

    def pop_events(self) -> list[dict[str, Any]]:
        return self.tracker.pop_events()

    @property
    def train_env(self) -> gym.Env:
        return self.env

    def save(self, directory: Path) -> None:
        """Pickle the whole training state: networks, targets, optimizers, active set, counts,
        replay buffer, generators, the training env and the current observation."""
        state = {k: v for k, v in self.__dict__.items() if k != "_vec_env"}
        torch.save(state, Path(directory) / STATE_FILE)

    def load(self, directory: Path) -> None:
        """Restore :meth:`save`'s state in place; the training env becomes the saved one."""
        state = torch.load(Path(directory) / STATE_FILE, weights_only=False)
        self.__dict__.update(state)
        if self.goal_conditioned:
            # HerReplayBuffer drops its env when pickled; hand it the (restored) env again.
            self._vec_env = DummyVecEnv([lambda: self.env])
            self.replay_buffer.set_env(self._vec_env)  # type: ignore[attr-defined]


def _batched(obs: Any) -> Any:
    """One observation with a leading env axis of 1 (dict observations key by key)."""
    if isinstance(obs, dict):
        return {k: np.asarray(v)[None] for k, v in obs.items()}
    return np.asarray(obs)[None]


def build_aeap(config: AEAPConfig, env: gym.Env, ctx: BuildContext) -> AEAPAgent:
    """The builder registered with the plugin."""
    return AEAPAgent(config, env, ctx)
