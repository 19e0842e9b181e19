# Per-environment defaults of gamid and gamid-pruned, RL Baselines3 Zoo style:
# {env id or glob: {config key: value}}, applied on top of the GAMIDConfig defaults, below
# presets/YAML/--set. Every value names its source.
#
# GAMIDConfig defaults (algorithms/gamid/config.py) and where they come from:
#   TD3 keys: Zoo td3.yml MuJoCo entry (net [400, 300], lr 1e-3, batch 256, noise 0.1, ...).
#   n_actors 5: the reference code's MuJoCo blocks (Pi-Star-Lab/gamid-pg, feature/kl_div_loss,
#     hyperparams/gamid.yml: HalfCheetah-v3, Hopper-v3, Walker2d-v3 all n_actors 5).
#   diversity_weight 0.1: the reference's T (temperature_initial = temperature_final = 0.1) in
#     its HalfCheetah-v3 and Hopper-v3 blocks.
#   epsilon 1/(10N): the best of the AEAP paper's Table 1 (1/N, 1/(2N), 1/(10N): presets).
#     Not the reference's MuJoCo epsilons (0 for HalfCheetah/Hopper, 0.05 for Walker2d):
#     epsilon 0 never lets a non-greedy actor act, and the paper we reproduce ran Table 1's.
#     Set them with --set epsilon=0 / --set epsilon=0.05 to run the reference's setting.
# Not taken from the reference: its Hopper-v3 block's SAC rates (lr 3e-4, learning_starts 10;
# "SAC Hyperparams" in its comment) and its Humanoid/Ant/Swimmer T schedules (0.1 -> 0.01,
# temperature_fraction 0.3): GAMID here runs on the TD3 base with a constant T, as the
# reference's own MuJoCo blocks for HalfCheetah, Hopper and Walker2d do.

# Zoo td3.yml: Swimmer's only tuned key (the reference's Swimmer-v3 block has it too).
Swimmer-v*:
  gamma: 0.9999

# n_actors 3: the AEAP paper's Table 1 (a) runs GAMID on Walker2d-v5 with three actors.
# diversity_weight 0.001: the reference's Walker2d-v3 block (temperature 0.001, constant).
Walker2d-v*:
  n_actors: 3
  diversity_weight: 0.001

# n_actors 4: the AEAP paper's Table 1 (b) runs GAMID on Humanoid-v5 with four actors.
Humanoid-v*:
  n_actors: 4

# Fetch (gymnasium-robotics v4, HER): the same block as td3.yml, since GAMID runs on the TD3
# base and the AEAP paper's Table 2 runs every method on Fetch with equal settings.
# Zoo tqc.yml FetchPush/FetchSlide/FetchPickAndPlace-v1 block (HerReplayBuffer, strategy
# future, 4 sampled goals: our HerConfig defaults): net [512, 512, 512], gamma 0.95, lr 1e-3,
# tau 0.05, batch 2048, buffer 1e6. learning_starts 1000: the Zoo's FetchReach-v1 entries
# (sac.yml, her.yml; the TD3 FetchReach-v1 entry of its older her.yml). action_noise_std 0.2:
# the TD3/DDPG HER entries of the Zoo's her.yml and the HER paper.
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
