"""Scores at equal compute: the paper's Fig. 7 question as a table (``equal_compute``).

Fig. 7 plots each run's final return against its training time: which algorithm is best for a
given compute budget? Final points answer it only at each algorithm's own budget. This table
answers it at common budgets: for each task, each algorithm's score when its training had used
B CPU-seconds.

- Budgets, per task: B = 1x, 2x and 4x (:data:`BUDGET_MULTIPLES`) the training CPU-seconds of
  the task's shortest done run (the cheapest algorithm's cheapest seed, as a rule): 1x is a
  budget every done run reached, so every algorithm is scored there; at 2x and 4x only those
  that trained longer are. A budget no algorithm reached on a task gives no row (a note says
  which).
- A run's score at B (:func:`score_at`): its evaluations as a curve of the scored metric
  against cumulative training CPU-seconds (``time_train_cpu_s`` of each ``metrics.jsonl``
  line: process CPU seconds of all threads while training, evaluation excluded), read at B by
  linear interpolation between the two evaluations around it. Never extrapolated: past a
  run's last evaluation it has *not reached* B; before its first one it has no score yet.
- A cell: mean and population std over the done runs, scored only when every one of them
  has a score at B. A mean over the runs that got there would favour the seeds that ran
  cheaply. Otherwise the cell says how far the runs that fell short got.
- Ranked per (task, budget) row like Table 2: at display precision, only the scored cells with
  the row's most seeds.

Only the CPU clock: CPU-seconds are what the algorithm cost whatever else ran on the machine
(wall-clock seconds also count the waiting of a crowded machine). A CPU-second of another CPU
model is another unit: cells whose runs trained on another CPU than most of the task's runs
are marked ``†``, as in the efficiency table.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from benchsuite.report.dataset import Dataset
from benchsuite.report.loader import Run
from benchsuite.report.stats import rank_marks
from benchsuite.report.tables import (
    DASH,
    UNFAIR_MARK,
    Cell,
    Row,
    Scalar,
    Table,
    decimals,
    fmt_number,
    spread,
)
from benchsuite.report.timing import (
    CellConditions,
    runs_elsewhere,
    timing_conditions,
    usual_cpu,
)
from benchsuite.store.results import Metric

BUDGET_MULTIPLES: tuple[int, ...] = (1, 2, 4)
"""The budgets of a task, as multiples of its shortest done run's training CPU-seconds."""

COLUMNS = [
    "family",
    "task",
    "budget_multiple",
    "budget_cpu_s",
    "base_algorithm",
    "base_seed",
    "algorithm",
    "score",
    "status",
    "mean",
    "std",
    "n",
    "runs",
    "runs_not_reached",
    "runs_before_first_eval",
    "max_cpu_s",
    "other_cpu",
    "rank_mark",
]

SCORED = "scored"
NOT_REACHED = "not reached"
PARTLY_REACHED = "partly reached"
TOO_EARLY = "before first evaluation"
NO_CPU_TIME = "no CPU time"


def score_at(times: np.ndarray, scores: np.ndarray, budget: float) -> float:
    """A run's score when its training had used ``budget`` CPU-seconds.

    times: (n_evals,) cumulative training CPU-seconds at each evaluation, non-decreasing;
    scores: (n_evals,) the evaluation scores. Linear interpolation between the last
    evaluation before ``budget`` and the first at or after it; an evaluation exactly at
    ``budget`` gives its own score. NaN when ``budget`` lies outside [times[0], times[-1]]:
    beyond the last evaluation (not reached; never extrapolated) or before the first.
    """
    if times.size == 0 or not times[0] <= budget <= times[-1]:
        return float("nan")
    after = int(np.searchsorted(times, budget, side="left"))  # first time >= budget
    if times[after] == budget:
        return float(scores[after])
    t0, t1 = times[after - 1], times[after]
    s0, s1 = scores[after - 1], scores[after]
    return float(s0 + (s1 - s0) * (budget - t0) / (t1 - t0))


def cpu_curve(run: Run) -> tuple[np.ndarray, np.ndarray]:
    """(times, scores) of a run's evaluations that recorded both a finite training CPU time
    and a finite score, in step order: each (n,)."""
    times = run.metrics.column(Metric.TIME_TRAIN_CPU_S)
    scores = run.metrics.column(run.score_key)
    keep = np.isfinite(times) & np.isfinite(scores)
    return times[keep], scores[keep]


@dataclass(frozen=True)
class Budgets:
    """A task's budgets: ``multiple x base`` CPU-seconds, ``base`` being the training
    CPU-seconds of its shortest done run (of algorithm ``algorithm``, seed ``seed``)."""

    base: float
    algorithm: str
    seed: int

    def values(self) -> list[tuple[int, float]]:
        """(multiple, CPU-seconds) of each budget, smallest first."""
        return [(m, m * self.base) for m in BUDGET_MULTIPLES]


def task_budgets(runs: dict[str, list[tuple[Run, np.ndarray]]]) -> Budgets | None:
    """The budgets of a task from each algorithm's done runs with their curves' times
    (algorithm -> [(run, times)]); None when no run recorded training CPU time. Of runs
    equally short, the first algorithm's first seed."""
    ends = [(float(t[-1]), m, r.seed) for m, pairs in runs.items() for r, t in pairs if t.size]
    if not ends:
        return None
    base, method, seed = min(ends, key=lambda e: e[0])
    return Budgets(base, method, seed) if base > 0 else None


@dataclass(frozen=True)
class CellAtBudget:
    """One algorithm's done runs on a task, read at one budget."""

    budget: float
    values: list[float]
    """Each run's score at the budget (NaN where it has none), in seed order."""
    ends: list[float]
    """Each run's training CPU-seconds at its last evaluation (NaN: none recorded)."""
    starts: list[float]
    """... at its first evaluation."""

    @property
    def not_reached(self) -> list[float]:
        """The ends of the runs that stopped before the budget."""
        return [e for e in self.ends if np.isfinite(e) and e < self.budget]

    @property
    def too_early(self) -> list[float]:
        """The first evaluation times of the runs first evaluated after the budget."""
        return [s for s in self.starts if np.isfinite(s) and s > self.budget]

    @property
    def status(self) -> str:
        if not any(np.isfinite(e) for e in self.ends):
            return NO_CPU_TIME
        if self.not_reached:
            return NOT_REACHED if len(self.not_reached) == len(self.ends) else PARTLY_REACHED
        if self.too_early:
            return TOO_EARLY
        if not all(np.isfinite(v) for v in self.values):  # a run without CPU times
            return NO_CPU_TIME
        return SCORED


def read_cell(curves: Sequence[tuple[np.ndarray, np.ndarray]], budget: float) -> CellAtBudget:
    """The cell of runs with these curves (:func:`cpu_curve`) at ``budget``."""
    nan = float("nan")
    return CellAtBudget(
        budget=budget,
        values=[score_at(t, s, budget) for t, s in curves],
        ends=[float(t[-1]) if t.size else nan for t, _ in curves],
        starts=[float(t[0]) if t.size else nan for t, _ in curves],
    )


def _cell_text(cell: CellAtBudget, goal: bool) -> tuple[str, float | None]:
    """The display text of a cell and its sort value (the mean, when scored)."""
    status, n = cell.status, len(cell.values)
    if status == SCORED:
        mean = float(np.mean(cell.values))
        digits = decimals(mean, goal)
        return f"{spread(cell.values, f'.{digits}f').text} (n={n})", mean
    if status == NOT_REACHED:
        return f"not reached (max {max(cell.not_reached):,.0f} CPU-s)", None
    if status == PARTLY_REACHED:
        short = cell.not_reached
        return f"not reached by {len(short)} of {n} runs (max {max(short):,.0f} CPU-s)", None
    if status == TOO_EARLY:
        return f"before first evaluation (at {max(cell.too_early):,.0f} CPU-s)", None
    return f"{DASH} (no CPU time recorded)", None


def _other_cpu(cond: CellConditions | None, usual: str | None) -> bool:
    """Whether some run of the cell trained on another CPU model than most of the task's."""
    return cond is not None and bool(runs_elsewhere(cond, usual))


def _budget_label(multiple: int, value: float) -> str:
    return f"{multiple}x: {value:,.0f}"


def equal_compute_table(data: Dataset) -> Table:
    """Per task and budget (rows) x algorithm (columns): the score at equal training CPU time.

    Tidy records: one per (task, budget, algorithm) with done runs, for the budgets shown."""
    header = ["Task", "Budget [CPU-s]", *data.methods]
    table = Table("equal_compute", "Scores at equal compute (Fig. 7)", header, columns=COLUMNS)
    conditions = timing_conditions(data)
    bases, unreached, skipped = [], [], []
    marked: set[tuple[str, str]] = set()
    for task in data.tasks:
        runs = {m: data.done_runs(task, m) for m in data.methods}
        curves = {m: [cpu_curve(r) for r in rs] for m, rs in runs.items() if rs}
        times = {m: [(r, c[0]) for r, c in zip(runs[m], cs, strict=True)]
                 for m, cs in curves.items()}
        budgets = task_budgets(times)
        if budgets is None:
            if curves:
                skipped.append(task)
            continue
        bases.append(f"{task}: {budgets.algorithm} seed {budgets.seed}, "
                     f"{budgets.base:,.0f} CPU-s")
        usual = usual_cpu(c for (t, _), c in conditions.items() if t == task)
        other = {m: _other_cpu(conditions.get((task, m)), usual) for m in curves}
        for multiple, budget in budgets.values():
            read = {m: read_cell(cs, budget) for m, cs in curves.items()}
            if not any(cell.status == SCORED for cell in read.values()):
                unreached.append(f"{task} {multiple}x")
                continue
            marked |= {(task, m) for m, o in other.items() if o}
            row, records = _budget_row(data, task, budgets, multiple, read, other)
            table.rows.append(row)
            table.records += records
    table.notes = _notes(bases, unreached, marked, skipped)
    if not table.rows and not skipped:
        table.notes.append("No done runs: no scores at equal compute.")
    return table


def _budget_row(
    data: Dataset,
    task: str,
    budgets: Budgets,
    multiple: int,
    read: dict[str, CellAtBudget],
    other: dict[str, bool],
) -> tuple[Row, list[dict[str, Scalar]]]:
    """The display row of one (task, budget) and the tidy records of its cells."""
    goal = data.is_goal(task)
    cells = []
    for method in data.methods:
        if method not in read:
            cells.append(Cell(DASH))
            continue
        text, value = _cell_text(read[method], goal)
        cells.append(Cell(text + (f" {UNFAIR_MARK}" if other[method] else ""), value))
    # As in Table 2: ranked at display precision, only the scored cells with the row's most
    # seeds (a mean over fewer is shown, not marked).
    sizes = [len(read[m].values) if c.value is not None else 0
             for m, c in zip(data.methods, cells, strict=True)]
    most = max(sizes)
    shown = [
        float(fmt_number(c.value, goal)) if c.value is not None and n == most else float("nan")
        for c, n in zip(cells, sizes, strict=True)
    ]
    for cell, mark in zip(cells, rank_marks(shown), strict=True):
        cell.mark = mark
    budget = multiple * budgets.base
    label = Cell(f"{task} (success rate)" if goal else task)
    row = Row(data.family(task), [label, Cell(_budget_label(multiple, budget), budget), *cells])
    records = []
    for method, cell in zip(data.methods, cells, strict=True):
        if method in read:
            record = _record(read[method], data.done_runs(task, method)[0].score_key)
            records.append({
                "family": data.family(task),
                "task": task,
                "budget_multiple": multiple,
                "budget_cpu_s": budget,
                "base_algorithm": budgets.algorithm,
                "base_seed": budgets.seed,
                "algorithm": method,
                **record,
                "other_cpu": int(other[method]),
                "rank_mark": cell.mark,
            })
    return row, records


def _record(cell: CellAtBudget, score_key: str) -> dict[str, Scalar]:
    """A cell's numbers: status, unrounded mean and std (scored cells), counts, max time."""
    scored = cell.status == SCORED
    ends = [e for e in cell.ends if np.isfinite(e)]
    return {
        "score": score_key,
        "status": cell.status,
        "mean": float(np.mean(cell.values)) if scored else None,
        "std": float(np.std(cell.values)) if scored else None,
        "n": len(cell.values) if scored else 0,
        "runs": len(cell.values),
        "runs_not_reached": len(cell.not_reached),
        "runs_before_first_eval": len(cell.too_early),
        "max_cpu_s": max(ends) if ends else None,
    }


def _notes(
    bases: Sequence[str],
    unreached: Sequence[str],
    marked: set[tuple[str, str]],
    skipped: Sequence[str],
) -> list[str]:
    notes = [
        "Which algorithm is best for a given compute budget (the paper's Fig. 7 question): "
        "each algorithm's score when its training had used B CPU-seconds. Per task, B = "
        + ", ".join(f"{m}x" for m in BUDGET_MULTIPLES)
        + " the training CPU-seconds of the task's shortest done run: 1x is a budget every "
        "done run reached.",
        "A run's score at B: its evaluation scores against its cumulative training "
        "CPU-seconds (time_train_cpu_s of each metrics.jsonl line: process CPU seconds of all "
        "threads while training, evaluation excluded), linearly interpolated between the two "
        "evaluations around B. One evaluation's score, not the mean of the last K of Table 2. "
        "Cells: mean ± std (population) over done runs (a single run: its value alone); "
        "n = runs.",
        "Never extrapolated: 'not reached (max X CPU-s)' when the algorithm's runs all ended "
        "before B, X being the most any of them got; 'not reached by k of n runs (max X)' "
        "when some did: a cell is scored only when every done run reached B, since a mean "
        "over the runs that got there would favour the seeds that ran cheaply. 'before first "
        "evaluation' when B falls before a run's first evaluation.",
        "Goal-conditioned tasks are scored by evaluation success rate, others by mean "
        "evaluation return. Best per row in bold, second best underlined (italic in "
        "Markdown), at the shown precision, among the scored cells with the row's most runs.",
        "CPU-seconds, not wall-clock: what an algorithm cost whatever else ran on the machine. "
        "equal_compute.csv: one row per (task, budget, algorithm) with status, the runs that "
        "fell short and max_cpu_s (the most training CPU-seconds of the cell's runs).",
    ]
    if bases:
        notes.append(f"1x, the shortest done run: {'; '.join(bases)}.")
    if unreached:
        notes.append(f"Budgets no algorithm reached (no row): {', '.join(unreached)}.")
    if marked:
        cells = ", ".join(f"{m} on {t}" for t, m in sorted(marked))
        notes.append(
            f"{UNFAIR_MARK} another CPU: some runs of {cells} trained on another CPU model "
            "than most of the task's runs; a CPU-second of another CPU is another unit "
            "(efficiency table)."
        )
    if skipped:
        notes.append(f"No training CPU time recorded (older runs): {', '.join(skipped)}.")
    return notes
