# Per-environment defaults of `simba`: {env id or glob: {config key: value}}, applied on top of
# the SimBaConfig defaults (the reference's configs/agent/sac_simba.yaml), below presets, YAML
# files and --set.
#
# Source of every entry: the discount. SimBa's reference (SonyResearch/simba, configs/base.yaml)
# sets it per task with TD-MPC2's heuristic, which the AEAP paper's Table 4 keeps ("Discount:
# Heuristic"):
#   L = max_episode_steps / action_repeat        (action_repeat 1 in gymnasium)
#   gamma = max(min((L/5 - 1) / (L/5), 0.995), 0.95)
# Every other hyperparameter is the same on every task in both sources (Table 4 gives one
# column), so it stays at the SimBaConfig default. Table 4's "minor adjustments" (tau
# 5e-3 -> 1e-3, actor lr 1e-4 -> 3e-4, replay ratio 2 -> 1) are not tied to any task there:
# they are the `aeap_paper` preset, not per-task entries (docs/simba.md).
# Tasks not listed keep the SACBaseConfig gamma 0.99 (the heuristic's value for L = 500).

# MuJoCo locomotion, 1000-step episodes: L/5 = 200 -> 199/200 = 0.995 (the heuristic's cap).
HalfCheetah-v*:
  gamma: 0.995
Hopper-v*:
  gamma: 0.995
Walker2d-v*:
  gamma: 0.995
Ant-v*:
  gamma: 0.995
Humanoid-v*:
  gamma: 0.995
Swimmer-v*:
  gamma: 0.995

# Pendulum-v1, 200-step episodes: L/5 = 40 -> 39/40 = 0.975.
Pendulum-v1:
  gamma: 0.975

# Fetch (gymnasium-robotics v4, HER with our HerConfig defaults: strategy future, 4 goals),
# 50-step episodes: L/5 = 10 -> 9/10 = 0.9, raised to the heuristic's floor 0.95 (which is also
# the Zoo's Fetch discount). The reference has no Fetch settings; the AEAP paper ran SimBa there
# with HER and Table 4's hyperparameters, so the rest stays at the SimBa defaults, but for
# learning_starts: 1000 (20 episodes), as every other algorithm's Fetch block (the Zoo's
# Fetch entries); SimBa's 5000 would leave a 10k-step FetchReach run half its budget.
Fetch*:
  gamma: 0.95
  learning_starts: 1000
