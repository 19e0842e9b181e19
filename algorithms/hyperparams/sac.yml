# Per-environment defaults, RL Baselines3 Zoo style: {env id or glob: {config key: value}}.
# Applied on top of the SACConfig defaults (Zoo sac.yml MuJoCo entry), below presets/YAML/--set.
# Zoo sac.yml: Swimmer-v4 is the only tuned MuJoCo entry, with gamma 0.999 (td3.yml: 0.9999).
Swimmer-v*:
  gamma: 0.999

# Fetch (gymnasium-robotics v4, HER): the Zoo's tqc.yml FetchPush/FetchSlide/
# FetchPickAndPlace-v1 block (HerReplayBuffer, strategy future, 4 sampled goals: our HerConfig
# defaults; entropy coefficient auto-tuned as there): net [512, 512, 512], gamma 0.95,
# lr 1e-3, tau 0.05, batch 2048, buffer 1e6.
# learning_starts: that tqc block leaves SB3's default (100); the Zoo's SAC Fetch entries
# (sac.yml and her.yml FetchReach-v1) set 1000 - we follow those: 20 episodes of 50 steps.
Fetch*:
  net_arch: [512, 512, 512]
  gamma: 0.95
  learning_rate: 0.001
  tau: 0.05
  batch_size: 2048
  buffer_size: 1000000
  learning_starts: 1000

# FetchReach has its own Zoo entries, much lighter than the Push/Slide/PickAndPlace block
# above: sac.yml / tqc.yml FetchReach-v1 (batch 256, gamma 0.95, lr 1e-3, learning_starts 1000,
# buffer 1e6, net [64, 64], SB3's default tau 0.005). With the Push block one update costs
# tens of times more. Later in the file than Fetch*, so it wins for FetchReach.
FetchReach-v*:
  net_arch: [64, 64]
  tau: 0.005
  batch_size: 256
