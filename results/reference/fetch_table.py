"""The FetchReach tables of docs/reproduction.md, remade from committed runs (Markdown).

    .venv/bin/python results/reference/fetch_table.py results/reference/paper_study_fetch
    .venv/bin/python results/reference/fetch_table.py results/reference/gamid_collapse \
        "gamid_collapse: FetchReach-v4"

tests/report/test_reference_study.py checks the doc's tables against the runs independently.
"""
import json
import sys
from pathlib import Path

import numpy as np

from benchsuite.report.dataset import method_label
from benchsuite.report.loader import load_results

root = Path(sys.argv[1]) / "FetchReach-v4"
labels = {run.path.parent: method_label(run, False) for run in load_results(root).runs}
title = sys.argv[2] if len(sys.argv) > 2 else "FetchReach-v4"
columns = ["seeds", "final success rate: mean ± std", "first evaluation at success >= 0.9",
           "CPU-s per run"]
print(f"| {title}, 20k steps | " + " | ".join(columns) + " |")
print("|---|---|---|---|---|")
rows = []
for algo_dir in sorted(root.iterdir()):
    runs = sorted(algo_dir.glob("seed-*"))
    label = labels[algo_dir]  # the report's column label
    finals, firsts, cpus = [], [], []
    for r in runs:
        lines = (r / "metrics.jsonl").read_text().splitlines()
        ev = [json.loads(line) for line in lines if line.strip()]
        finals.append(np.mean([e["eval_success_rate"] for e in ev[-3:]]))
        hit = [e["step"] for e in ev if e["eval_success_rate"] >= 0.9]
        firsts.append(f"{hit[0] // 1000}k" if hit else "never")
        cpus.append(json.loads((r / "summary.json").read_text())["time_train_cpu_s"])
    final = f"{np.mean(finals):.2f} ± {np.std(finals):.2f}"
    cpu = f"{np.mean(cpus):,.0f} ± {np.std(cpus):,.0f}"
    rows.append((np.mean(finals), label, len(runs), final, ", ".join(firsts), cpu))
for _, label, n, fin, first, cpu in sorted(rows, key=lambda r: (-r[0], r[1])):
    print(f"| {label} | {n} | {fin} | {first} | {cpu} |")
