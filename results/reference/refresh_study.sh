#!/usr/bin/env bash
# Remake what docs/reproduction.md shows of the committed reference studies (the 50k study and
# Walker2d-v5 at 300k): their tables and figures. Nothing here trains; each step only reads runs.
#
#   results/reference/refresh_study.sh          # tables and figures from the committed runs
#   results/reference/refresh_study.sh OUT      # first bring in the runs finished under OUT
#
# 0. With OUT (the folder run_study.sh or `bench run walker2d_300k.yaml` wrote): `bench export`
#    copies the MuJoCo, FetchReach and 300k runs finished there since the last call (done runs
#    only, without checkpoints; runs already committed are skipped, never replaced).
# 1. study_tables.py rewrites the MuJoCo score, CPU-time, prune, pooled (aggregate) and
#    improvement tables between their markers in docs/reproduction.md (the 300k study's with
#    its own rule: the last 5 evaluations, markers w300k-*); fetch_table.py the FetchReach
#    tables (the study's, the earlier settings' and gamid_collapse's).
# 2. `bench report` of the MuJoCo runs (--paper --clock cpu), of the FetchReach runs and of the
#    300k runs: their figures copied to docs/figures/reproduction/study_*.png, fetch_*.png and
#    w300k_*.png.
# The prose of docs/reproduction.md and the status lines of README.md beside this script are
# yours to update; tests/report/test_reference_study.py holds the tables to the runs.
set -euo pipefail
cd "$(dirname "$0")/../.."
BENCH=${BENCH:-.venv/bin/bench}
PYTHON=${PYTHON:-.venv/bin/python}
HERE=results/reference
DOC=docs/reproduction.md
FIGURES=docs/figures/reproduction
if [ $# -ge 1 ]; then
    for study in paper_study paper_study_fetch walker2d_300k; do
        if [ -d "$1/$study" ]; then "$BENCH" export "$1/$study" "$HERE/$study"; fi
    done
fi
"$PYTHON" "$HERE/study_tables.py" "$HERE/paper_study" --write "$DOC"
if [ -d "$HERE/walker2d_300k" ]; then
    "$PYTHON" "$HERE/study_tables.py" "$HERE/walker2d_300k" --last-k 5 --markers w300k \
        --write "$DOC"
fi
"$PYTHON" "$HERE/fetch_table.py" "$HERE/paper_study_fetch" --write "$DOC"
"$PYTHON" "$HERE/fetch_table.py" "$HERE/earlier_settings/paper_study_fetch" \
    "earlier settings: FetchReach-v4" --write "$DOC"
"$PYTHON" "$HERE/fetch_table.py" "$HERE/gamid_collapse" "gamid_collapse: FetchReach-v4" \
    --write "$DOC"
REPORT=$(mktemp -d)
trap 'rm -rf "$REPORT"' EXIT
"$BENCH" report "$HERE/paper_study" --paper --clock cpu --out "$REPORT/mujoco" > /dev/null
for figure in learning_curves active_actors pruning_checks return_vs_wallclock; do
    cp "$REPORT/mujoco/figures/$figure.png" "$FIGURES/study_$figure.png"
done
"$BENCH" report "$HERE/paper_study_fetch" --out "$REPORT/fetch" > /dev/null
for figure in learning_curves active_actors; do
    cp "$REPORT/fetch/figures/$figure.png" "$FIGURES/fetch_$figure.png"
done
if [ -d "$HERE/walker2d_300k" ]; then
    "$BENCH" report "$HERE/walker2d_300k" --paper --clock cpu --final lastK --last-k 5 \
        --out "$REPORT/w300k" > /dev/null
    for figure in learning_curves active_actors pruning_checks return_vs_wallclock; do
        if [ -f "$REPORT/w300k/figures/$figure.png" ]; then
            cp "$REPORT/w300k/figures/$figure.png" "$FIGURES/w300k_$figure.png"
        fi
    done
fi
echo "refreshed: $(find "$HERE/paper_study" -name summary.json | wc -l) MuJoCo," \
    "$(find "$HERE/paper_study_fetch" -name summary.json | wc -l) FetchReach and" \
    "$(find "$HERE/walker2d_300k" -name summary.json 2>/dev/null | wc -l) 300k runs committed"
