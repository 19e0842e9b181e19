#!/bin/sh
# Redraws the figures of docs/report.md's "Over all tasks" section from committed runs, which
# do not change (results/reference/earlier_settings/README.md):
#
#   interval_estimates, probability_of_improvement, sample_efficiency and
#   performance_profiles_panels (the report's performance_profiles at seven algorithms):
#     bench report results/reference/earlier_settings/paper_study --clock cpu
#   performance_profiles (up to four algorithms share one axes): the same command on a copy
#     of four of its algorithms, aeap-aggressive, aeap-conservative, pmoe and pmoe-pruned.
#
# Usage, from anywhere: sh docs/figures/report/remake.sh  (BENCH=... names another bench)
set -eu
cd "$(dirname "$0")/../../.."
BENCH=${BENCH:-.venv/bin/bench}
STUDY=results/reference/earlier_settings/paper_study
FIGURES=docs/figures/report
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

"$BENCH" report "$STUDY" --clock cpu --format csv --out "$work/all" >/dev/null
for name in interval_estimates probability_of_improvement sample_efficiency; do
    cp "$work/all/figures/$name.png" "$FIGURES/$name.png"
done
cp "$work/all/figures/performance_profiles.png" "$FIGURES/performance_profiles_panels.png"

for task in Hopper-v5 Walker2d-v5; do
    mkdir -p "$work/four/$task"
    for algo in aeap-aggressive aeap-conservative pmoe pmoe-pruned; do
        cp -R "$STUDY/$task/$algo" "$work/four/$task/"
    done
done
"$BENCH" report "$work/four" --clock cpu --format csv --out "$work/four-report" >/dev/null
cp "$work/four-report/figures/performance_profiles.png" "$FIGURES/performance_profiles.png"
echo "redrew $FIGURES: interval_estimates, performance_profiles, performance_profiles_panels," \
    "probability_of_improvement, sample_efficiency"
