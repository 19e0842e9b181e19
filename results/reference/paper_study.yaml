# The 50k reference study: every algorithm of the paper's Table 2 on Hopper-v5 and
# Walker2d-v5, 3 seeds, 50k steps each (the paper: 1M steps, 7 seeds; this is what 2 cores
# allow, and `bench run` resumes it where it stopped). Each algorithm at its own defaults and
# Zoo / reference per-environment overrides (`bench show ALGO --env ENV`), with learning
# starting at 5k steps (the Zoo's 10k is a fifth of this budget) and AEAP's pruning check every
# 5k steps (the paper's kappa 10k over 1M steps would allow only 4 checks here).
#   bench run results/reference/paper_study.yaml --out <folder>      # resumes where it stopped
#   bench report <folder>/paper_study --paper
experiment: paper_study
algo: [td3, sac, aeap-conservative, aeap-aggressive, gamid, gamid-pruned, pmoe, pmoe-pruned, simba-table4]
env: [Hopper-v5, Walker2d-v5]
seeds: 3
steps: 50000
eval_every: 5000
eval_episodes: 10
checkpoint_every: 10000
workers: 2
set:
  learning_starts: 5000
variants:
  # The pruned arms run the redundancy rule at its default reading, max (the closest pair's
  # largest per-dimension gap against zeta: the reading Fig. 8's runs chose,
  # docs/reproduction.md). Their earlier runs under the other reading (mean, as Algorithm 1
  # prints it) are in results/reference/earlier_settings/.
  # SimBa as the AEAP paper ran it: its Table 4 adjustments of SimBa's defaults, the simba
  # plugin's aeap_paper preset (tau 5e-3 -> 1e-3, actor learning rate 1e-4 -> 3e-4, replay
  # ratio 2 -> 1: gradient_steps 1). `bench show simba-table4 --experiment <this file>` prints
  # the resolved config and those three changes. The runs made earlier with SimBa's own
  # defaults (another algorithm than the paper's) are in results/reference/earlier_settings/.
  simba-table4: {algo: simba, preset: aeap_paper}
  aeap-conservative: {algo: aeap, preset: conservative, config: {pruning: {kappa: 5000}}}
  aeap-aggressive: {algo: aeap, preset: aggressive, config: {pruning: {kappa: 5000}}}
config:
  gamid-pruned: {pruning: {kappa: 5000}}
  pmoe-pruned: {pruning: {kappa: 5000}}
