"""The FetchReach tables of docs/reproduction.md, remade from committed runs (Markdown).

    cd results/reference
    ../../.venv/bin/python fetch_table.py paper_study_fetch                # print the table
    ../../.venv/bin/python fetch_table.py paper_study_fetch --write ../../docs/reproduction.md
    ../../.venv/bin/python fetch_table.py earlier_settings/paper_study_fetch \
        "earlier settings: FetchReach-v4" --write ../../docs/reproduction.md
    ../../.venv/bin/python fetch_table.py gamid_collapse "gamid_collapse: FetchReach-v4" \
        --write ../../docs/reproduction.md

One row per algorithm folder under ``RESULTS/FetchReach-v4`` (the report's label), best final
success rate first: seeds, the final success rate (mean of each run's last 3 evaluations; mean
± std over the seeds), each seed's first evaluation at success >= 0.9, and the training CPU
seconds per run; where the rows' runs trained on more than one CPU model, a last column names
each row's (a CPU-second of another CPU is another unit). TITLE (default ``FetchReach-v4``)
heads the table's first column. ``--write`` replaces the table between
``<!-- fetch-table TITLE -->`` and ``<!-- /fetch-table -->`` in the doc.
tests/report/test_reference_study.py checks the doc's tables against the runs independently of
this script.
"""

from __future__ import annotations

import argparse
import json
import re
from pathlib import Path

import numpy as np

from benchsuite.report.dataset import method_label
from benchsuite.report.loader import load_results
from benchsuite.store.results import read_summary

TASK = "FetchReach-v4"
COLUMNS = ["seeds", "final success rate: mean ± std", "first evaluation at success >= 0.9",
           "CPU-s per run"]


def _mean_std(values: list[float], digits: str) -> str:
    """``mean ± std`` (population std); one run's value alone, as study_tables.py writes it."""
    if len(values) == 1:
        return f"{values[0]:{digits}} (1 run)"
    return f"{np.mean(values):{digits}} ± {np.std(values):{digits}}"


def table(results: Path, title: str) -> str:
    """The Markdown table of the runs under ``results/FetchReach-v4``."""
    root = results / TASK
    labels = {run.path.parent: method_label(run, False) for run in load_results(root).runs}
    rows = []
    for algo_dir in sorted(p for p in root.iterdir() if p.is_dir()):
        runs = sorted(algo_dir.glob("seed-*"))
        finals, firsts, cpus, kinds = [], [], [], {}
        for run in runs:
            summary = read_summary(run)
            kinds |= {kind: None for _, kind in summary.cpu_kinds()}
            lines = (run / "metrics.jsonl").read_text().splitlines()
            evals = [json.loads(line) for line in lines if line.strip()]
            finals.append(float(np.mean([e["eval_success_rate"] for e in evals[-3:]])))
            hit = [e["step"] for e in evals if e["eval_success_rate"] >= 0.9]
            firsts.append(f"{hit[0] // 1000}k" if hit else "never")
            cpus.append(summary.time_train_cpu_s)
        final = f"{np.mean(finals):.2f} ± {np.std(finals):.2f}"
        cells = [str(len(runs)), final, ", ".join(firsts), _mean_std(cpus, ",.0f")]
        rows.append((-np.mean(finals), labels[algo_dir], cells, "; ".join(kinds)))
    several = len({k for *_, cpu in rows for k in cpu.split("; ") if k}) > 1
    columns = COLUMNS + (["CPU"] if several else [])
    lines = [f"| {title}, 20k steps | " + " | ".join(columns) + " |",
             "|---" * (len(columns) + 1) + "|"]
    lines += [f"| {label} | " + " | ".join(cells + ([cpu or "-"] if several else [])) + " |"
              for _, label, cells, cpu in sorted(rows)]
    return "\n".join(lines) + "\n"


def splice(doc: str, title: str, text: str) -> str:
    """``doc`` with the table between ``<!-- fetch-table TITLE -->`` and its end replaced."""
    pattern = re.compile(
        rf"(<!-- fetch-table {re.escape(title)} -->\n).*?(<!-- /fetch-table -->\n)", re.S)
    if not pattern.search(doc):
        raise SystemExit(f"no <!-- fetch-table {title} --> ... <!-- /fetch-table --> in the doc")
    return pattern.sub(lambda m: m.group(1) + text + m.group(2), doc, count=1)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("results", type=Path, help="a results folder holding FetchReach-v4/")
    parser.add_argument("title", nargs="?", default=TASK, help="the table's first header cell")
    parser.add_argument("--write", type=Path, help="splice the table into this Markdown file")
    args = parser.parse_args()
    text = table(args.results, args.title)
    if args.write is None:
        print(text, end="")
        return
    args.write.write_text(splice(args.write.read_text(), args.title, text))


if __name__ == "__main__":
    main()
