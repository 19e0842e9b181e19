# The embedded default experiment run by `make demo`: td3 vs sac on Pendulum-v1, 2 seeds.
# Small enough to finish in a few minutes on 2 cores; learning starts early so both learn.
experiment: demo
algo: [td3, sac]
env: [Pendulum-v1]
seeds: 2
steps: 6000
eval_every: 1000
eval_episodes: 5
checkpoint_every: 3000
set:
  learning_starts: 1000
  net_arch: [64, 64]
