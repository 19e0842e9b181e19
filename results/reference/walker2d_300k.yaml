# Table 2 on Walker2d-v5, where the AEAP paper claims AEAP's largest lead over TD3 (Table 2, 1M
# steps: AEAP 5,209 against TD3 3,998), at 300k steps with the paper's 7 seeds: long enough for
# AEAP's pruning to act (the paper's kappa = 10k gives 29 checks after learning starts) and for
# the ensembles to matter, where the 50k study ends before either (docs/reproduction.md).
# Every choice, fixed before the runs:
# - Walker2d-v5, 300k steps, seeds 0-6 (the paper's count, Section 5.1);
# - learning starts at 10k steps for every arm (the RL Baselines3 Zoo's td3.yml / sac.yml
#   MuJoCo value, which every plugin's defaults use; set here so no arm differs);
# - evaluation every 10k steps, 10 deterministic episodes (30 evaluations a run);
# - the final score of a run: the mean return of its last 5 evaluations (260k to 300k steps):
#   `bench report <folder>/walker2d_300k --final lastK --last-k 5`;
# - arms: td3 and sac (stable-baselines3 with the Zoo's settings, as the paper compared against),
#   aeap-aggressive (N = 7, c = 1.5) and aeap-conservative (N = 3, c = 1.0), both with the paper's
#   pruning period kappa = 10k and the default reading of the redundancy rule, max, the one
#   Fig. 8's runs chose (docs/reproduction.md, "Fig. 8: the two readings of the redundancy
#   rule"); then, as compute
#   allows, gamid and pmoe at their authors' settings with 3 seeds each
#   (`--algo gamid,pmoe --seeds 3`).
# Cost per run, by CPU kind (`bench run <this file> --dry-run` prints it for the machine at hand,
# from a calibration): AMD EPYC Zen 5 (family 26 model 2), measured on seed 0: td3 1.26
# CPU-hours, sac 1.26, aeap-aggressive 0.85, aeap-conservative 0.86 (estimated: gamid 1.3, pmoe
# 5.1); AMD EPYC Zen 1 (family 23 model 1, AVX2), estimated: td3 2.8, sac 2.9, aeap-aggressive
# 3.0, aeap-conservative 2.7. On a Zen 5 two runs fit a 3-hour working session per core; on a
# Zen 1 none does. `--finish-by 2h40m` starts only the runs that end in time. Commit each
# finished run at once (`bench export`); a checkpoint does not outlive the machine.
#   bench run results/reference/walker2d_300k.yaml --algo td3,sac,aeap-aggressive,aeap-conservative --out <folder>
#   bench run results/reference/walker2d_300k.yaml --algo gamid,pmoe --seeds 3 --out <folder>
#   bench report <folder>/walker2d_300k --final lastK --last-k 5 --paper
experiment: walker2d_300k
algo: [td3, sac, aeap-aggressive, aeap-conservative, gamid, pmoe]
env: [Walker2d-v5]
seeds: 7
steps: 300000
eval_every: 10000
eval_episodes: 10
checkpoint_every: 20000
workers: 2
set:
  learning_starts: 10000
variants:
  aeap-aggressive: {algo: aeap, preset: aggressive, config: {pruning: {kappa: 10000}}}
  aeap-conservative: {algo: aeap, preset: conservative, config: {pruning: {kappa: 10000}}}
