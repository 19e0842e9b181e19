run_id: 4ffc89d267b69c4c
experiment: paper_study_fetch
algo: gamid-pruned
env: FetchReach-v4
seed: 2
steps: 20000
eval_every: 2000
eval_episodes: 10
checkpoint_every: 4000
keep_checkpoints: false
preset: null
plugin: gamid-pruned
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
  - 400
  - 300
  her:
    n_sampled_goal: 4
    goal_selection_strategy: future
  precision: fp32
  action_noise_std: 0.2
  policy_delay: 2
  target_policy_noise: 0.2
  target_noise_clip: 0.5
  n_actors: 5
  epsilon: 0.0
  epsilon_scale: 0.1
  epsilon_final: null
  epsilon_decay_steps: 1000000
  diversity: variational
  diversity_weight: 0.1
  diversity_weight_final: null
  diversity_weight_decay_steps: 300000
  diversity_sigma: null
  target_actors: true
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
