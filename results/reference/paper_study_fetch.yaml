# The goal-task half of the 50k reference study: every algorithm (all declare goal
# support) on FetchReach-v4 with HER, 3 seeds, 20k steps: the Zoo's FetchReach budget
# (n_timesteps 20000). Plain SB3 SAC + HER with these settings (one seed, here) first succeeds
# at 2k-3k steps, in most evaluation episodes from 11k and in all 10 from 14k on. The paper's Fetch rows are Push/Slide/PickAndPlace at
# 1M steps, out of reach on 2 cores. Per-algorithm FetchReach blocks (the Zoo's FetchReach
# entries: batch 256, gamma 0.95, lr 1e-3, learning_starts 1000, nets [64, 64] for sac/pmoe and
# [400, 300] for the TD3-based; not the Push block's batch 2048 and [512]*3) come from each
# plugin's overrides file. Pruning checks every 2k steps (9 after learning starts).
#   bench run results/reference/paper_study_fetch.yaml --out <folder>
experiment: paper_study_fetch
algo: [td3, sac, aeap-conservative, aeap-aggressive, gamid, gamid-pruned, pmoe, pmoe-pruned, simba-table4]
env: [FetchReach-v4]
seeds: 3
steps: 20000
eval_every: 2000
eval_episodes: 10
checkpoint_every: 4000
workers: 2
variants:
  # The pruned arms run the redundancy rule at its default reading, max (docs/reproduction.md,
  # Fig. 8's two readings); their earlier runs under mean are in results/reference/earlier_settings/.
  # SimBa as the AEAP paper ran it: its Table 4 adjustments of SimBa's defaults, the simba
  # plugin's aeap_paper preset (tau 5e-3 -> 1e-3, actor learning rate 1e-4 -> 3e-4, replay
  # ratio 2 -> 1: gradient_steps 1). `bench show simba-table4 --experiment <this file>` prints
  # the resolved config and those three changes. The runs made earlier with SimBa's own
  # defaults (another algorithm than the paper's) are in results/reference/earlier_settings/.
  simba-table4: {algo: simba, preset: aeap_paper}
  aeap-conservative: {algo: aeap, preset: conservative, config: {pruning: {kappa: 2000}}}
  aeap-aggressive: {algo: aeap, preset: aggressive, config: {pruning: {kappa: 2000}}}
config:
  gamid-pruned: {pruning: {kappa: 2000}}
  pmoe-pruned: {pruning: {kappa: 2000}}
