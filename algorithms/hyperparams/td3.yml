# Per-environment defaults, RL Baselines3 Zoo style: {env id or glob: {config key: value}}.
# Applied on top of the TD3Config defaults (Zoo td3.yml MuJoCo entry), below presets/YAML/--set.
Swimmer-v*:
  gamma: 0.9999
