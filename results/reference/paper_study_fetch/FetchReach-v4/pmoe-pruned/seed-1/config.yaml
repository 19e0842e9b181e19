run_id: aec46b4bd3721657
experiment: paper_study_fetch
algo: pmoe-pruned
env: FetchReach-v4
seed: 1
steps: 20000
eval_every: 2000
eval_episodes: 10
checkpoint_every: 4000
keep_checkpoints: false
preset: null
plugin: pmoe-pruned
env_options:
  diversity_pca: false
  diversity_exploration: false
  pca_window: 10000
  exploration_bins: null
  action_histogram: false
  action_histogram_bins: 40
config:
  learning_rate: 0.001
  buffer_size: 1000000
  learning_starts: 1000
  batch_size: 256
  tau: 0.005
  gamma: 0.95
  train_freq: 1
  gradient_steps: 1
  net_arch:
  - 64
  - 64
  her:
    n_sampled_goal: 4
    goal_selection_strategy: future
  precision: fp32
  ent_coef: null
  ent_coef_init: 1.0
  target_entropy: null
  actor_net_arch: null
  n_experts: 4
  gate_loss_coef: 1.0
  head_init: 0.003
  batch_reward_norm: false
  reward_scale: 10.0
  pruning:
    xi: 0.85
    c: 1.5
    kappa: 2000
    performance: true
    redundancy: true
    distance: max
    smooth_noise: 0.0
    smooth_clip: 0.5
    observe_only: false
env_info:
  env_id: FetchReach-v4
  family: fetch
  task: FetchReach
  version: v4
  action_kind: box
  action_dim: 4
  action_low:
  - -1.0
  - -1.0
  - -1.0
  - -1.0
  action_high:
  - 1.0
  - 1.0
  - 1.0
  - 1.0
  max_episode_steps: 50
  goal_conditioned: true
  obs_dim: 16
capabilities:
  action_spaces:
  - box
  goal_conditioned: true
  ensemble: true
