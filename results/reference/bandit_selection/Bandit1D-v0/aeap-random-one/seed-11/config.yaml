run_id: 28b405087c7c96a5
experiment: bandit_selection
algo: aeap-random-one
env: Bandit1D-v0
seed: 11
steps: 3000
eval_every: 100
eval_episodes: 1
checkpoint_every: 1000
keep_checkpoints: false
preset: null
plugin: aeap
env_options:
  diversity_pca: false
  diversity_exploration: false
  pca_window: 10000
  exploration_bins: null
  action_histogram: true
  action_histogram_bins: 40
config:
  learning_rate: 0.001
  buffer_size: 10000
  learning_starts: 100
  batch_size: 32
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  net_arch:
  - 64
  - 64
  her:
    n_sampled_goal: 4
    goal_selection_strategy: future
  action_noise_std: 0.1
  policy_delay: 1
  target_policy_noise: 0.2
  target_noise_clip: 0.5
  n_actors: 4
  actor_init_spread: 0.0
  pruning:
    xi: 0.85
    c: 1.5
    kappa: 1000
    performance: false
    redundancy: false
  target_actors: false
  target_actor_draw: per_update
  interaction: random
  update: one_random
  record_actor_actions: true
env_info:
  env_id: Bandit1D-v0
  family: bandit
  task: Bandit1D
  version: v0
  action_kind: box
  action_dim: 1
  action_low:
  - -1.0
  action_high:
  - 1.0
  max_episode_steps: 1
  goal_conditioned: false
  obs_dim: 1
capabilities:
  action_spaces:
  - box
  goal_conditioned: true
  ensemble: true
