# Per-environment defaults, RL Baselines3 Zoo style: {env id or glob: {config key: value}}.
# Applied on top of the TD3Config defaults (Zoo td3.yml MuJoCo entry), below presets/YAML/--set.
# Zoo td3.yml: Swimmer-v4 is the only tuned MuJoCo entry (gamma 0.9999).
Swimmer-v*:
  gamma: 0.9999

# Fetch (gymnasium-robotics v4, HER). The Zoo has no td3.yml Fetch entry; its Fetch settings
# are tqc.yml's FetchPush/FetchSlide/FetchPickAndPlace-v1 block (with HerReplayBuffer,
# strategy future, 4 sampled goals: our HerConfig defaults): net [512, 512, 512], gamma 0.95,
# lr 1e-3, tau 0.05, batch 2048, buffer 1e6.
# learning_starts: that tqc block leaves SB3's default (100); the Zoo's SAC FetchReach-v1
# entries (sac.yml, her.yml) and the TD3 FetchReach-v1 entry of its older her.yml set 1000.
# We follow those: 20 episodes of 50 steps before learning.
# Exploration noise: TD3 has none unless set; the TD3/DDPG HER entries of the Zoo's her.yml
# (parking-v0 "TD3 hyperparams, her paper"; FetchReach-v1, FetchPush-v1 ddpg) use normal
# noise of std 0.2, as the HER paper does.
Fetch*:
  net_arch: [512, 512, 512]
  gamma: 0.95
  learning_rate: 0.001
  tau: 0.05
  batch_size: 2048
  buffer_size: 1000000
  learning_starts: 1000
  action_noise_std: 0.2

# FetchReach has its own Zoo entries, much lighter than the Push/Slide/PickAndPlace block
# above: the TD3 FetchReach-v1 entry of the Zoo's older her.yml (batch 256, gamma 0.95, lr 1e-3,
# learning_starts 1000, buffer 1e6, SB3's default TD3 network [400, 300] and tau 0.005). With
# the Push block, one update costs 15x more (a FetchReach-v4 TD3 update took 0.23 CPU-s at
# batch 2048, [512]*3, against 0.016 with this entry). Later in the file than Fetch*, so it wins for FetchReach.
FetchReach-v*:
  net_arch: [400, 300]
  tau: 0.005
  batch_size: 256
