run_id: 7650e5313ee55eb2
experiment: walker2d_300k
algo: sac
env: Walker2d-v5
seed: 0
steps: 300000
eval_every: 10000
eval_episodes: 10
checkpoint_every: 20000
keep_checkpoints: false
preset: null
plugin: sac
env_options:
  diversity_pca: false
  diversity_exploration: false
  pca_window: 10000
  exploration_bins: null
  action_histogram: false
  action_histogram_bins: 40
config:
  learning_rate: 0.0003
  buffer_size: 1000000
  learning_starts: 10000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  net_arch:
  - 256
  - 256
  her:
    n_sampled_goal: 4
    goal_selection_strategy: future
  precision: fp32
  ent_coef: null
  ent_coef_init: 1.0
  target_entropy: null
env_info:
  env_id: Walker2d-v5
  family: mujoco
  task: Walker2d
  version: v5
  action_kind: box
  action_dim: 6
  action_low:
  - -1.0
  - -1.0
  - -1.0
  - -1.0
  - -1.0
  - -1.0
  action_high:
  - 1.0
  - 1.0
  - 1.0
  - 1.0
  - 1.0
  - 1.0
  max_episode_steps: 1000
  goal_conditioned: false
  obs_dim: 17
capabilities:
  action_spaces:
  - box
  goal_conditioned: true
  ensemble: false
