"""The MuJoCo tables of docs/reproduction.md, remade from a committed study's runs (Markdown).

    .venv/bin/python results/reference/study_tables.py                  # the 50k study
    .venv/bin/python results/reference/study_tables.py --write docs/reproduction.md
    .venv/bin/python results/reference/study_tables.py results/reference/walker2d_300k \
        --last-k 5 --markers w300k --write docs/reproduction.md

Per task: final scores (ours beside the paper's 1M-step Table 2) and training CPU seconds per
run; over the tasks: the normalised score's IQM and mean with their bootstrap intervals, and
the probability that each AEAP setting beats TD3 and SAC, P(AEAP > B), with its interval; all
read from `bench report RESULTS --paper --clock cpu --final lastK --last-k K --format csv`
(K = the study file's final-score rule: the last 3 evaluations at 50k, the last 5 at 300k).
A table's first header cell names its task and the runs' budget (`Walker2d-v5, 300k steps`).
`--write` replaces each table in the doc between its markers (`<!-- M-scores TASK -->` ...
`<!-- /M-scores -->`, `<!-- M-cpu TASK -->` ... `<!-- /M-cpu -->`, `<!-- M-aggregate MuJoCo
-->` ... `<!-- /M-aggregate -->`, `<!-- M-improvement MuJoCo -->` ... `<!-- /M-improvement
-->`, M the `--markers` prefix, default `study`); a doc without a table's markers keeps its
text and the table is skipped with a message, so a study's first runs need only the markers
of the tables they fill. tests/report/test_reference_study.py checks the doc's tables against
the runs independently of this script.
"""

from __future__ import annotations

import argparse
import io
import re
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
from rich.console import Console

from benchsuite.report import report_command

STUDY = Path(__file__).resolve().parent / "paper_study"


def report_csv(results: Path, out: Path, last_k: int = 3) -> None:
    """`bench report RESULTS --paper --clock cpu --last-k K --format csv --no-figures --out
    OUT`."""
    console = Console(file=io.StringIO())
    status = report_command(results, fmt="csv", out=out, figures=False, console=console,
                            paper=True, clock="cpu", final="lastK", last_k=last_k)
    if status != 0:
        raise SystemExit(f"bench report {results} failed (status {status})")


def _rows(frame: pd.DataFrame, task: str) -> pd.DataFrame:
    return frame[frame.task == task].set_index("algorithm")


def _mean_std(mean: float, std: float, n: float) -> str:
    """``mean ± std`` (population std over seeds); one run's value alone: its std of 0 would
    read as no spread."""
    return f"{mean:,.0f} (1 run)" if int(n) == 1 else f"{mean:,.0f} ± {std:,.0f}"


def budget(csv: Path) -> str:
    """The runs' budget as the tables' headers name it: ``50k`` (the most steps any run
    scored has; a study's runs share one budget)."""
    return f"{int(pd.read_csv(csv / 'paper_table2.csv').our_steps_max.max()) // 1000}k"


def scores_table(csv: Path, task: str) -> str:
    """Final score per algorithm, best mean first, with the paper's value where it has one."""
    ours = _rows(pd.read_csv(csv / "table2.csv"), task).dropna(subset=["mean"])
    paper = _rows(pd.read_csv(csv / "paper_table2.csv"), task)
    lines = [f"| {task}, {budget(csv)} steps | seeds | ours: mean ± std | 95% CI of the mean "
             "| paper (1M steps) |", "|---|---|---|---|---|"]
    for algo, r in ours.sort_values("mean", ascending=False).iterrows():
        ci = "-" if np.isnan(r.ci_low) else f"[{r.ci_low:,.0f}, {r.ci_high:,.0f}]"
        p = paper.loc[algo] if algo in paper.index else None
        cited = p is not None and not np.isnan(p.paper_mean)
        theirs = f"{p.paper_mean:,.0f} ± {p.paper_std:,.0f}" if cited else "(not in Table 2)"
        lines.append(f"| {algo} | {int(r.n)} | {_mean_std(r['mean'], r['std'], r.n)} | {ci} "
                     f"| {theirs} |")
    return "\n".join(lines) + "\n"


def cpu_table(csv: Path, task: str) -> str:
    """Training CPU seconds per run, cheapest first, as a ratio to td3's, and the members left;
    ``†`` after a cell the report marks unfair (its reason in efficiency.csv). A CPU-second of
    another CPU is another unit, so the ratio is given only where the cell's runs trained on
    the CPU model td3's did (``-`` elsewhere), and a task whose runs span CPU models gets a
    column naming each cell's."""
    eff = _rows(pd.read_csv(csv / "efficiency.csv"), task).dropna(
        subset=["train_time_cpu_s_mean"])
    models = eff.cpu_models.fillna("") if "cpu_models" in eff else pd.Series("", eff.index)
    td3 = eff.loc["td3", "train_time_cpu_s_mean"] if "td3" in eff.index else np.nan
    td3_cpu = models.get("td3", "")
    several = len({m for cell in models for m in cell.split("; ") if m}) > 1
    head = f"| {task}, {budget(csv)} steps | CPU-s per run | / td3 | active members at the end |"
    lines = [head + (" CPU |" if several else ""),
             "|---|---|---|---|" + ("---|" if several else "")]
    for algo, r in eff.sort_values("train_time_cpu_s_mean").iterrows():
        spread = _mean_std(r.train_time_cpu_s_mean, r.train_time_cpu_s_std, r.runs_done)
        mark = " †" if r.unfair else ""
        same_cpu = not several or (models[algo] == td3_cpu and "; " not in td3_cpu)
        ratio = _ratio(r.train_time_cpu_s_mean, td3 if same_cpu else np.nan)
        line = (f"| {algo} (n={int(r.runs_done)}){mark} | {spread} | {ratio} "
                f"| {r.final_active_actors_mean:.3g} |")
        lines.append(line + (f" {models[algo] or '-'} |" if several else ""))
    return "\n".join(lines) + "\n"


def _ratio(value: float, td3: float) -> str:
    """``value / td3`` to two decimals; ``-`` while the task has no done td3 run on the same
    CPU model."""
    return "-" if np.isnan(td3) else f"{value / td3:.2f}"


def _interval(low: float, high: float) -> str:
    return "no CI: 1 run" if np.isnan(low) else f"[{low:.2f}, {high:.2f}]"


def aggregate_table(csv: Path) -> str:
    """Normalised final score over the tasks per algorithm, best IQM first: IQM and mean with
    the report's 95% stratified-bootstrap intervals."""
    agg = pd.read_csv(csv / "aggregate.csv").sort_values("iqm", ascending=False)
    lines = [f"| {_tasks(agg.tasks.max())}, {budget(csv)} steps | runs per task | IQM | 95% CI "
             "| mean | 95% CI |",
             "|---|---|---|---|---|---|"]
    for _, r in agg.iterrows():
        lines.append(f"| {r.algorithm} | {int(r.runs_per_task)} | {r.iqm:.2f} "
                     f"| {_interval(r.iqm_ci_low, r.iqm_ci_high)} | {r['mean']:.2f} "
                     f"| {_interval(r.mean_ci_low, r.mean_ci_high)} |")
    return "\n".join(lines) + "\n"


def _tasks(count: float) -> str:
    return "1 task" if int(count) == 1 else f"{int(count)} tasks"


AGAINST = ("td3", "sac", "gamid", "pmoe", "simba-table4")
"""The baselines each AEAP setting is compared with seed by seed: Table 2's other columns
(TD3, SAC, GAMID, PMOE, SimBa as the paper ran it), those with runs."""


def improvement_table(csv: Path) -> str:
    """P(A > B) with its 95% stratified-bootstrap interval for each AEAP setting A against
    each baseline of `AGAINST` with runs, and the report's verdict on it (A ahead, B ahead,
    undecided): the report's improvement table; the pairs the report has (an arm without runs
    yet has none)."""
    pairs = pd.read_csv(csv / "improvement.csv").dropna(subset=["p_improvement"])
    pairs = pairs[pairs.algorithm_a.str.startswith("aeap") & pairs.algorithm_b.isin(AGAINST)]
    tasks = int(pairs.tasks.max()) if len(pairs) else 0
    lines = [f"| {_tasks(tasks)}, {budget(csv)} steps | P(A > B) | 95% CI | verdict |",
             "|---|---|---|---|"]
    for r in pairs.sort_values(["algorithm_a", "algorithm_b"]).itertuples():
        lines.append(f"| {r.algorithm_a} > {r.algorithm_b} | {r.p_improvement:.2f} "
                     f"| {_interval(r.ci_low, r.ci_high)} | {r.verdict} |")
    return "\n".join(lines) + "\n"


def prunes_table(csv: Path, task: str) -> str:
    """Per pruned algorithm on the task (Fig. 9): its runs, the prune events by rule, the mean
    step of a run's first prune, and the members left at the end (mean ± std over runs)."""
    prunes = _rows(pd.read_csv(csv / "prune_events.csv"), task)
    eff = _rows(pd.read_csv(csv / "efficiency.csv"), task)
    lines = [f"| {task}, {budget(csv)} steps | runs | performance prunes | redundancy prunes "
             "| first prune (mean step) | active members at the end |", "|---|---|---|---|---|---|"]
    for algo, r in prunes.sort_index().iterrows():
        first = "-" if np.isnan(r.first_prune_step_mean) else f"{r.first_prune_step_mean:,.0f}"
        left = eff.loc[algo]
        members = _members(left.final_active_actors_mean, left.final_active_actors_std, r.runs)
        lines.append(f"| {algo} | {int(r.runs)} | {int(r.performance)} | {int(r.redundancy)} "
                     f"| {first} | {members} |")
    return "\n".join(lines) + "\n"


def _members(mean: float, std: float, n: float) -> str:
    """Active members left: one decimal where runs differ, the count alone where one run (or
    every run) ends with the same."""
    if int(n) == 1 or std == 0:
        return f"{mean:.0f}" if int(n) == 1 else f"{mean:.0f} (every run)"
    return f"{mean:.1f} ± {std:.1f}"


def splice(doc: str, marker: str, task: str, table: str) -> str | None:
    """``doc`` with the table between ``<!-- MARKER TASK -->`` and its end marker replaced;
    ``None`` where the doc has no such markers."""
    pattern = re.compile(
        rf"(<!-- {marker} {re.escape(task)} -->\n).*?(<!-- /{marker} -->\n)", re.S)
    if not pattern.search(doc):
        return None
    return pattern.sub(lambda m: m.group(1) + table + m.group(2), doc, count=1)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("results", nargs="?", type=Path, default=STUDY)
    parser.add_argument("--last-k", type=int, default=3,
                        help="a run's final score: the mean of its last K evaluations")
    parser.add_argument("--markers", default="study", help="the tables' marker prefix")
    parser.add_argument("--write", type=Path, help="splice the tables into this Markdown file")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        csv = Path(tmp)
        report_csv(args.results, csv, last_k=args.last_k)
        tasks = sorted(set(pd.read_csv(csv / "table2.csv").task))
        tables = {(kind, task): make(csv, task) for task in tasks
                  for kind, make in (("scores", scores_table), ("cpu", cpu_table),
                                     ("prunes", prunes_table))}
        tables["aggregate", "MuJoCo"] = aggregate_table(csv)
        tables["improvement", "MuJoCo"] = improvement_table(csv)
    if args.write is None:
        print("\n".join(tables.values()))
        return
    doc = args.write.read_text()
    for (kind, task), table in tables.items():
        table = table if table.count("\n") > 2 else ""  # no rows yet: the markers stay empty
        marker = f"{args.markers}-{kind}"
        spliced = splice(doc, marker, task, table)
        if spliced is None:
            print(f"skipped: no <!-- {marker} {task} --> ... <!-- /{marker} --> in {args.write}")
        else:
            doc = spliced
    args.write.write_text(doc)


if __name__ == "__main__":
    main()
