# Per-environment defaults, RL Baselines3 Zoo style: {env id or glob: {config key: value}}.
# Applied on top of the SACConfig defaults (Zoo sac.yml MuJoCo entry), below presets/YAML/--set.
Swimmer-v*:
  gamma: 0.9999
