"""The AEAP paper's own Table 2, shipped as data, and the table that sets it beside our runs.

The values live in ``data/aeap_paper_table2.yaml`` with their source and budget (1M steps per
run). :func:`paper_comparison_table` prints, per task the paper reports and method we ran, our
mean ± std with our budget next to the paper's with its budget, so a reader never mistakes a
50k-step result for a 1M-step one.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from pathlib import Path

import yaml

from benchsuite.report.dataset import Dataset
from benchsuite.report.stats import mean_std
from benchsuite.report.tables import DASH, Cell, Row, Table, decimals, fmt_number, spread_text

PAPER_TABLE = Path(__file__).parent / "data" / "aeap_paper_table2.yaml"


@dataclass(frozen=True)
class PaperTable:
    source: str
    budget_steps: int
    columns: dict[str, list[str]]
    """Paper column -> our method labels it corresponds to."""
    values: dict[str, dict[str, tuple[float, float]]]
    """Task id -> paper column -> (mean, std)."""

    def entry(self, task: str, *labels: str) -> tuple[str, float, float] | None:
        """(paper column, mean, std) for the first of a method's labels that the paper has on a
        task (the report's label, then what the run really is: ``plugin[preset]``, ``plugin``)."""
        for label in labels:
            for column, ours in self.columns.items():
                if label in ours and column in self.values.get(task, {}):
                    mean, std = self.values[task][column]
                    return column, mean, std
        return None


def _labels(method: str, runs: list) -> list[str]:
    """The names a method goes by: its column label, then each run's ``plugin[preset]``, so an
    experiment file's variant (``aeap-aggressive`` = aeap with preset aggressive) finds the
    paper's column of the configuration it runs. A variant without a preset (say aeap with
    ``n_actors: 3``) is not the plugin's default, so it does not borrow the plugin's column."""
    labels = [method]
    for run in runs:
        if run.plugin is not None and run.preset is not None:
            labels.append(f"{run.plugin}[{run.preset}]")
    return list(dict.fromkeys(labels))


@cache
def load_paper_table(path: Path = PAPER_TABLE) -> PaperTable:
    raw = yaml.safe_load(path.read_text())
    return PaperTable(
        source=str(raw["source"]),
        budget_steps=int(raw["budget_steps"]),
        columns={str(k): [str(m) for m in v] for k, v in raw["columns"].items()},
        values={
            str(task): {str(c): (float(m), float(s)) for c, (m, s) in row.items()}
            for task, row in raw["values"].items()
        },
    )


PAPER_COLUMNS = [
    "family",
    "task",
    "algorithm",
    "ours_mean",
    "ours_std",
    "ours_n",
    "our_steps_min",
    "our_steps_max",
    "paper_mean",
    "paper_std",
    "paper_column",
    "paper_steps",
]
"""The comparison's tidy columns; ``our_steps_*`` bound the budgets of our runs pooled in a
row (equal unless runs of several budgets share a label)."""


def _steps(n: int) -> str:
    return f"{n / 1e6:g}M" if n >= 1_000_000 else f"{n / 1e3:g}k" if n >= 1000 else str(n)


def paper_comparison_table(data: Dataset, paper: PaperTable | None = None) -> Table:
    """Task x method rows: ours (mean ± std, n, budget) beside the paper's (budget 1M)."""
    paper = paper or load_paper_table()
    table = Table(
        "paper_table2",
        "Ours beside the paper's Table 2 (different budgets: read the step columns)",
        ["Task", "Algorithm", "Ours", "Our steps", "Paper", "Paper column", "Paper steps"],
        columns=PAPER_COLUMNS,
    )
    for task in data.tasks:
        goal = data.is_goal(task)
        for method in data.methods:
            runs = data.cell(task, method)
            found = paper.entry(task, *_labels(method, runs))
            if found is None or not runs:
                continue
            column, p_mean, p_std = found
            scores = data.done_scores(task, method)
            mean, std = mean_std(scores)
            if scores.size:
                shown = spread_text(scores, f".{decimals(mean, goal)}f")
                ours = Cell(f"{shown} (n={scores.size})", value=mean)
            else:
                ours = Cell(f"{DASH} (n=0)")
            budgets = sorted({r.steps_budget for r in runs})
            shown_paper = f"{fmt_number(p_mean, goal)} ± {fmt_number(p_std, goal)}"
            table.rows.append(
                Row(
                    data.family(task),
                    [
                        Cell(task),
                        Cell(method),
                        ours,
                        Cell(", ".join(_steps(b) for b in budgets)),
                        Cell(shown_paper, value=p_mean),
                        Cell(column),
                        Cell(_steps(paper.budget_steps)),
                    ],
                )
            )
            table.records.append(
                {
                    "family": data.family(task),
                    "task": task,
                    "algorithm": method,
                    "ours_mean": mean,
                    "ours_std": std,
                    "ours_n": int(scores.size),
                    "our_steps_min": budgets[0],
                    "our_steps_max": budgets[-1],
                    "paper_mean": p_mean,
                    "paper_std": p_std,
                    "paper_column": column,
                    "paper_steps": paper.budget_steps,
                }
            )
    table.notes = [
        f"Paper values: {paper.source} (budget {_steps(paper.budget_steps)} steps per run).",
        "Our values: mean ± std over done seeds by the report's final-score rule, at our own "
        "budget; a shorter budget is expected to score lower, so compare orderings, not levels.",
        data.rule.describe(),
    ]
    if not table.rows:
        table.notes.append("No task and algorithm of these results appears in the paper's Table 2.")
    return table
