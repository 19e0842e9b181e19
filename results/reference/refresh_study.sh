#!/usr/bin/env bash
# After more of the reference study has finished: bring its done runs into the tree and remake
# what docs/reproduction.md shows of them. Nothing here trains; each step only reads runs.
#
#   results/reference/refresh_study.sh [OUT]    # OUT: where run_study.sh wrote (default
#                                                # /work/reference-study)
#
# 1. `bench export` copies the MuJoCo runs finished since the last call (done runs only,
#    without checkpoints; the runs already committed are skipped, never replaced).
#    (FetchReach is complete: `paper_study_fetch/`, its table from fetch_table.py.)
# 2. study_tables.py rewrites the MuJoCo score and CPU tables and the pooled (aggregate)
#    table between their markers in docs/reproduction.md.
# 3. `bench report --paper --clock cpu` of the MuJoCo runs, its four study figures copied to
#    docs/figures/reproduction/study_*.png.
# The counts and the claims in the prose of docs/reproduction.md and README.md beside this
# script are yours to update; tests/report/test_reference_study.py holds the tables to the runs.
set -euo pipefail
cd "$(dirname "$0")/../.."
OUT=${1:-/work/reference-study}
BENCH=${BENCH:-.venv/bin/bench}
PYTHON=${PYTHON:-.venv/bin/python}
HERE=results/reference
"$BENCH" export "$OUT/paper_study" "$HERE/paper_study"
"$PYTHON" "$HERE/study_tables.py" "$HERE/paper_study" --write docs/reproduction.md
REPORT=$(mktemp -d)
trap 'rm -rf "$REPORT"' EXIT
"$BENCH" report "$HERE/paper_study" --paper --clock cpu --out "$REPORT" > /dev/null
for figure in learning_curves active_actors pruning_checks return_vs_wallclock; do
    cp "$REPORT/figures/$figure.png" "docs/figures/reproduction/study_$figure.png"
done
echo "refreshed: $(find "$HERE/paper_study" -name summary.json | wc -l) MuJoCo runs committed"
