# Per-environment defaults for aeap, RL Baselines3 Zoo style: {env id or glob: {config key: value}}.
# Applied on top of the AEAPConfig defaults (TD3 base: Zoo td3.yml MuJoCo entry), below
# presets/YAML/--set. The TD3 base follows td3.yml here, so td3 and aeap run on equal terms.
Swimmer-v*:
  gamma: 0.9999

# Fetch (HER, dict observations): the Zoo's Fetch settings (tqc.yml FetchPush/Slide/PickAndPlace
# block): net [512, 512, 512], gamma 0.95, lr 1e-3, tau 0.05, batch 2048, buffer 1e6.
# learning_starts 1000 and exploration noise 0.2 as in td3.yml (from the Zoo's HER entries for
# TD3/DDPG and SAC FetchReach; see the reasoning there).
Fetch*:
  net_arch: [512, 512, 512]
  gamma: 0.95
  learning_rate: 0.001
  tau: 0.05
  batch_size: 2048
  buffer_size: 1000000
  learning_starts: 1000
  action_noise_std: 0.2
