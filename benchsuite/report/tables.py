"""The report's tables as plain data (no formatting to any output language).

- Table 2: tasks x methods, mean +- std of the final score over seeds, best/second marked;
- aggregate: IQM and mean of min-max normalised scores with bootstrap CIs;
- improvement: probability of improvement between pairs of methods;
- efficiency: training time (wall or CPU), training steps/s, final active actors, the runs'
  conditions (CPU share, co-runners, exclusive) and the mark of unfair timing comparisons;
- selection: per-actor selection ratios of ensembles (the paper's Table 1);
- not done: every failed or unfinished run with the last step it recorded and its cause.

Each table holds two views of the same numbers: display rows of formatted cells (Markdown,
LaTeX, HTML, terminal) and tidy records, one number per column (the CSV format), so that a
researcher's ``pandas.read_csv`` gets numbers, not text such as ``0.70 [0.40, 1.00]``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from itertools import combinations

import numpy as np

from benchsuite.report.dataset import Dataset
from benchsuite.report.loader import Run
from benchsuite.report.stats import (
    Estimate,
    Mark,
    bootstrap_ci,
    improvement_ci,
    mean_std,
    minmax_normalise,
    rank_marks,
    t_half_width,
    t_interval,
    task_ranges,
)
from benchsuite.report.timing import (
    CLOCK_UNIT,
    CO_RUNNER_GAP_LIMIT,
    SHARE_RATIO_LIMIT,
    CellConditions,
    Clock,
    timing_conditions,
    train_sps,
    train_time,
)
from benchsuite.store.results import Metric, RunState

DASH = "-"


@dataclass
class Cell:
    """One table cell: display text, the number behind it (if any) and its mark."""

    text: str
    value: float | None = None
    mark: Mark = None


@dataclass
class Row:
    """A table row; `group` is a section title ("MuJoCo") or "" for ungrouped tables."""

    group: str
    cells: list[Cell]


Scalar = float | int | str | None
"""One tidy value: a number, a label, or None (missing; an empty CSV field)."""


@dataclass
class Table:
    """A titled table; `name` is the output file stem (e.g. "table2").

    `header` and `rows` are the display view. `columns` and `records` are the tidy view: one
    record per (task, algorithm), algorithm, pair or run, each a mapping from some of
    `columns` (snake_case, units in the name where they help) to one value; a mark has its
    own ``*rank_mark`` column. docs/report.md lists every table's columns.
    """

    name: str
    title: str
    header: list[str]
    rows: list[Row] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    columns: list[str] = field(default_factory=list)
    records: list[dict[str, Scalar]] = field(default_factory=list)

    @property
    def grouped(self) -> bool:
        """Whether rows carry section titles."""
        return any(row.group for row in self.rows)


def decimals(x: float, goal: bool = False) -> int:
    """Decimals to show for a score: 2 for success rates and |x| < 10, 1 below 100, else 0."""
    if goal or abs(x) < 10:
        return 2
    return 1 if abs(x) < 100 else 0


def fmt_number(x: float, goal: bool = False, digits: int | None = None) -> str:
    """A score for display with `digits` decimals (default: `decimals(x, goal)`)."""
    if not np.isfinite(x):
        return DASH
    return f"{x:.{decimals(x, goal) if digits is None else digits}f}"


@dataclass(frozen=True)
class Spread:
    """The finite values of a cell: their count, mean and population std (NaNs when none), and
    their display text (:func:`spread`)."""

    n: int
    mean: float
    std: float
    text: str

    @property
    def value(self) -> float | None:
        """The mean, as a cell's sort value; None when no value is finite."""
        return self.mean if self.n else None


def spread(values: Sequence[float], fmt: str) -> Spread:
    """Count, mean and population std of the finite ``values``, and the text ``mean ± std``,
    each formatted with ``fmt`` (e.g. ``".1f"``, ``",.0f"``); a single value alone, because the
    std of one run is 0 by definition, not a measured spread; DASH when none is finite."""
    finite = np.array([v for v in values if np.isfinite(v)], dtype=float)
    mean, std = mean_std(finite)
    if not finite.size:
        return Spread(0, mean, std, DASH)
    text = format(mean, fmt)
    if finite.size > 1:
        text = f"{text} ± {format(std, fmt)}"
    return Spread(int(finite.size), mean, std, text)


def spread_text(values: Sequence[float], fmt: str) -> str:
    """The text of :func:`spread`: ``mean ± std``, one value alone, or DASH."""
    return spread(values, fmt).text


def _not_done_note(runs: list[Run]) -> str:
    """E.g. "1 of 5 failed", "2 of 5 unfinished", "1 failed + 1 unfinished of 5"; or ""."""
    failed = sum(r.state is RunState.FAILED for r in runs)
    unfinished = sum(r.unfinished for r in runs)
    n = len(runs)
    if failed and unfinished:
        return f"{failed} failed + {unfinished} unfinished of {n}"
    if failed:
        return f"{failed} of {n} failed"
    return f"{unfinished} of {n} unfinished" if unfinished else ""


def _score_cell(data: Dataset, task: str, method: str) -> Cell:
    runs = data.cell(task, method)
    if not runs:
        return Cell(DASH)
    scores = data.done_scores(task, method)
    note = _not_done_note(runs)
    extra = f"; {note}" if note else ""
    if scores.size == 0:
        return Cell(f"{DASH} (n=0{extra})")
    mean = float(scores.mean())
    digits = decimals(mean, data.is_goal(task))
    return Cell(f"{spread_text(scores, f'.{digits}f')} (n={scores.size}{extra})", value=mean)


TABLE2_COLUMNS = [
    "family",
    "task",
    "algorithm",
    "score",
    "mean",
    "std",
    "ci_low",
    "ci_high",
    "n",
    "runs",
    "failed",
    "unfinished",
    "rank_mark",
]


def _score_record(data: Dataset, task: str, method: str, mark: Mark) -> dict[str, Scalar]:
    """The tidy record of one Table 2 cell: its unrounded mean and std, counts and mark."""
    runs = data.cell(task, method)
    scores = data.done_scores(task, method)
    mean, std = mean_std(scores)
    interval = t_interval(scores)
    return {
        "family": data.family(task),
        "task": task,
        "algorithm": method,
        "score": runs[0].score_key,
        "mean": mean,
        "std": std,
        "ci_low": None if interval is None else interval.low,
        "ci_high": None if interval is None else interval.high,
        "n": int(scores.size),
        "runs": len(runs),
        "failed": sum(r.state is RunState.FAILED for r in runs),
        "unfinished": sum(r.unfinished for r in runs),
        "rank_mark": mark,
    }


def _t_widths(data: Dataset) -> str:
    """``". With 3 seeds it is mean ± 2.48 sample std"`` for the seed counts (>= 2) of the
    table's cells, the half-width of the 95% t-interval in sample stds; empty without any."""
    counts = sorted({
        n for task in data.tasks for m in data.methods
        if (n := data.done_scores(task, m).size) >= 2
    })
    widths = [
        f"with {n} seeds mean ± {t_half_width(n):.2f} sample std"
        for n in counts
    ]
    return f". Half-width: {', '.join(widths)}" if widths else ""


def table2(data: Dataset) -> Table:
    """Tasks (rows, grouped by family) x methods: mean +- std of done runs' final scores.

    Tidy records: one per (task, method) with runs."""
    table = Table(
        "table2", "Final performance (Table 2)", ["Task", *data.methods], columns=TABLE2_COLUMNS
    )
    unranked: list[str] = []
    for task in data.tasks:
        cells = [_score_cell(data, task, m) for m in data.methods]
        # Rank at display precision, so that cells which read the same share a mark; only
        # the cells with the task's most seeds: a mean of fewer is not ranked against them.
        goal = data.is_goal(task)
        seeds = [data.done_scores(task, m).size for m in data.methods]
        most = max(seeds)
        shown = [
            float("nan") if c.value is None or n < most else float(fmt_number(c.value, goal))
            for c, n in zip(cells, seeds, strict=True)
        ]
        unranked += [
            f"{m} on {task} (n={n} of {most})"
            for m, n, c in zip(data.methods, seeds, cells, strict=True)
            if c.value is not None and n < most
        ]
        _set_marks(cells, shown)
        label = f"{task} (success rate)" if goal else task
        table.rows.append(Row(data.family(task), [Cell(label), *cells]))
        table.records += [
            _score_record(data, task, method, cell.mark)
            for method, cell in zip(data.methods, cells, strict=True)
            if data.cell(task, method)
        ]
    table.notes = [
        data.rule.describe(),
        "Cells: mean ± std (population, ddof=0) over seeds of runs with status done "
        "(a single seed: its score alone, no ± 0); n = seeds counted. Failed or unfinished "
        "runs are counted as 'k of n' but not scored; their curves still appear in the figures.",
        "Goal-conditioned tasks are scored by evaluation success rate in [0, 1], others by "
        "mean evaluation return.",
        "table2.csv also has ci_low and ci_high: the 95% Student-t interval of the mean over "
        "those seeds (sample std, n - 1 degrees of freedom; none for n < 2)"
        f"{_t_widths(data)}; the aggregate table's bootstrap is over tasks too.",
        "Best per task in bold, second best underlined (italic in Markdown); values equal "
        "at the shown precision share a mark. Only the cells with the task's most seeds are "
        "ranked: a mean over fewer seeds is shown, not marked.",
    ]
    if unranked:
        table.notes.append(f"Shown but not ranked (fewer seeds): {', '.join(unranked)}.")
    return table


def _nan(value: float | None) -> float:
    return float("nan") if value is None else value


def _set_marks(cells: Sequence[Cell], values: Sequence[float]) -> None:
    """Mark the best and second-best of ``cells`` by ``values`` (NaN never marked)."""
    for cell, mark in zip(cells, rank_marks(values), strict=True):
        cell.mark = mark


def common_tasks(data: Dataset, methods: Sequence[str]) -> list[str]:
    """Tasks on which every one of `methods` has at least one scored, done run."""
    return [t for t in data.tasks if all(data.done_scores(t, m).size for m in methods)]


def score_matrix(data: Dataset, method: str, tasks: Sequence[str]) -> np.ndarray:
    """(num_runs x num_tasks) final scores, raw, truncated to the smallest seed count.

    rliable's estimators need the same number of runs per task; the first n runs by
    seed are kept, n being the smallest count over `tasks`.
    """
    columns = [data.done_scores(t, method) for t in tasks]
    n = min(c.size for c in columns)
    return np.stack([c[:n] for c in columns], axis=1)


def _ranges(data: Dataset, tasks: Sequence[str]) -> list[tuple[float, float]]:
    pooled = [np.concatenate([data.done_scores(t, m) for m in data.methods]) for t in tasks]
    return task_ranges(pooled)


def _ci_text(est: Estimate) -> str:
    if math.isnan(est.low):  # one run per task: nothing to resample (stats.bootstrap_ci)
        return f"{est.point:.3f} [no CI: 1 run]"
    return f"{est.point:.3f} [{est.low:.3f}, {est.high:.3f}]"


AGGREGATE_COLUMNS = [
    "algorithm",
    *(f"{s}{part}" for s in ("iqm", "mean") for part in ("", "_ci_low", "_ci_high", "_rank_mark")),
    "tasks",
    "runs_per_task",
]


def _estimate_record(prefix: str, est: Estimate, mark: Mark) -> dict[str, Scalar]:
    """``prefix``, ``prefix_ci_low``, ``prefix_ci_high``, ``prefix_rank_mark``."""
    return {
        prefix: est.point,
        f"{prefix}_ci_low": est.low,
        f"{prefix}_ci_high": est.high,
        f"{prefix}_rank_mark": mark,
    }


def aggregate_table(data: Dataset, reps: int = 2000, seed: int = 0) -> Table:
    """Per method: IQM and mean of normalised final scores, 95% stratified-bootstrap CIs."""
    header = ["Algorithm", "IQM [95% CI]", "Mean [95% CI]", "Tasks", "Runs per task"]
    table = Table("aggregate", "Aggregate normalised score", header, columns=AGGREGATE_COLUMNS)
    methods = scored_methods(data)
    tasks = common_tasks(data, methods)
    if not methods:
        table.notes.append("No algorithm has a finished run yet: no aggregate.")
        return table
    if not tasks:
        table.notes.append("No task on which every algorithm has a finished run: no aggregate.")
        return table
    ranges = _ranges(data, tasks)
    estimates = []
    for method in methods:
        scores = minmax_normalise(score_matrix(data, method, tasks), ranges)
        iqm_est = bootstrap_ci(scores, "iqm", reps=reps, seed=seed)
        mean_est = bootstrap_ci(scores, "mean", reps=reps, seed=seed)
        estimates.append((method, iqm_est, mean_est, scores.shape[0]))
        row = [
            Cell(method),
            Cell(_ci_text(iqm_est), iqm_est.point),
            Cell(_ci_text(mean_est), mean_est.point),
            Cell(str(len(tasks))),
            Cell(str(scores.shape[0])),
        ]
        table.rows.append(Row("", row))
    # As in Table 2, only the algorithms with the most runs per task are ranked.
    most = max(runs for *_, runs in estimates)
    for col in (1, 2):
        column = [r.cells[col] for r in table.rows]
        values = [_nan(c.value) if runs == most else float("nan")
                  for c, (*_, runs) in zip(column, estimates, strict=True)]
        _set_marks(column, values)
    for row, (method, iqm_est, mean_est, runs) in zip(table.rows, estimates, strict=True):
        table.records.append(
            {
                "algorithm": method,
                **_estimate_record("iqm", iqm_est, row.cells[1].mark),
                **_estimate_record("mean", mean_est, row.cells[2].mark),
                "tasks": len(tasks),
                "runs_per_task": runs,
            }
        )
    table.notes = _aggregate_notes(data, methods, tasks, reps)
    fewer = [f"{method} ({runs} of {most})" for method, *_, runs in estimates if runs < most]
    if fewer:
        table.notes.append(f"Shown but not ranked (fewer runs per task): {', '.join(fewer)}.")
    return table


def scored_methods(data: Dataset) -> list[str]:
    """The methods the aggregate compares, on the tasks :func:`common_tasks` gives them.

    Methods with no finished run yet are left out. Of the rest, either every method is kept
    and the tasks narrow to those they all share, or only the methods with runs on every task
    are kept, on all tasks: whichever keeps more (method, task) cells (a tie keeps every
    method). So a row being rerun on one task of two leaves the aggregate, not the other
    task. The notes name what is left out."""
    tasks = [t for t in data.tasks if any(data.done_scores(t, m).size for m in data.methods)]
    anywhere = [m for m in data.methods if any(data.done_scores(t, m).size for t in tasks)]
    everywhere = [m for m in anywhere if all(data.done_scores(t, m).size for t in tasks)]
    narrowed = len(anywhere) * len(common_tasks(data, anywhere))
    return everywhere if len(everywhere) * len(tasks) > narrowed else anywhere


def _aggregate_notes(
    data: Dataset, methods: Sequence[str], tasks: Sequence[str], reps: int
) -> list[str]:
    notes = [
        data.rule.describe() + " Only done runs are scored.",
        "Scores are min-max normalised per task: 0 = the lowest and 1 = the highest final "
        "score of any run of any algorithm on that task (0.5 if all are equal).",
        "IQM = interquartile (25% trimmed) mean over all runs x tasks; Mean = mean over "
        "tasks of per-task means (rliable). 95% CIs: stratified bootstrap over runs "
        f"within each task, percentile method, {reps} replications.",
        "Runs per task: each algorithm's scores are truncated to its smallest seed count "
        "over the tasks (first seeds kept), as rliable requires equal counts. With 1 run "
        "per task there is no interval (a bootstrap of one run has nothing to resample).",
        f"Tasks used ({len(tasks)}): {', '.join(tasks)}.",
    ]
    left_out = [t for t in data.tasks if t not in tasks]
    if left_out:
        notes.append(
            f"Left out (not every algorithm has a finished run there): {', '.join(left_out)}."
        )
    covered = {m: sum(bool(data.done_scores(t, m).size) for t in data.tasks)
               for m in data.methods if m not in methods}
    unscored = [m for m, n in covered.items() if n == 0]
    partial = [f"{m} ({n} of {len(data.tasks)} tasks)" for m, n in covered.items() if n > 0]
    if unscored:
        notes.append(f"Algorithms left out (no finished run yet): {', '.join(unscored)}.")
    if partial:
        notes.append(
            "Algorithms left out (finished runs on only some tasks; leaving them in would "
            f"narrow the tasks for all): {', '.join(partial)}."
        )
    return notes


def default_pairs(methods: Sequence[str]) -> list[tuple[str, str]]:
    """Every unordered pair of methods, in sorted order."""
    return list(combinations(sorted(methods), 2))


def improvement_verdict(a: str, b: str, low: float, high: float) -> str:
    """What P(A > B)'s 95% interval decides: ``A ahead`` when it lies wholly above 0.5, ``B
    ahead`` when wholly below, else ``undecided`` (also without an interval: 1 run a side)."""
    if math.isnan(low) or math.isnan(high) or low <= 0.5 <= high:
        return "undecided"
    return f"{a} ahead" if low > 0.5 else f"{b} ahead"


def improvement_table(
    data: Dataset, pairs: Sequence[tuple[str, str]], reps: int = 2000, seed: int = 0
) -> Table:
    """Probability of improvement P(A > B) for each pair, on the tasks both have, and what its
    interval decides (:func:`improvement_verdict`)."""
    header = ["A", "B", "P(A > B) [95% CI]", "Verdict", "Tasks"]
    columns = ["algorithm_a", "algorithm_b", "p_improvement", "ci_low", "ci_high", "verdict",
               "tasks"]
    table = Table("improvement", "Probability of improvement", header, columns=columns)
    single: set[str] = set()  # methods with 1 run per task in some pair
    for a, b in pairs:
        record: dict[str, Scalar] = {"algorithm_a": a, "algorithm_b": b}
        tasks = common_tasks(data, [a, b])
        if not tasks:
            table.rows.append(Row("", [Cell(a), Cell(b), Cell(DASH), Cell(DASH), Cell("0")]))
            table.records.append({**record, "tasks": 0})
            continue
        scores_a, scores_b = score_matrix(data, a, tasks), score_matrix(data, b, tasks)
        single |= {m for m, x in ((a, scores_a), (b, scores_b)) if x.shape[0] < 2}
        est = improvement_ci(scores_a, scores_b, reps=reps, seed=seed)
        verdict = improvement_verdict(a, b, est.low, est.high)
        table.rows.append(Row("", [Cell(a), Cell(b), Cell(_ci_text(est), est.point),
                                   Cell(verdict), Cell(str(len(tasks)))]))
        record |= {"p_improvement": est.point, "ci_low": est.low, "ci_high": est.high,
                   "verdict": verdict}
        table.records.append({**record, "tasks": len(tasks)})
    table.notes = [
        "P(A > B): probability that a random run of A beats a random run of B on a task "
        "(ties count 1/2), averaged over the tasks on which both have finished runs "
        "(rliable's probability of improvement). 0.5 = no difference.",
        f"95% CIs: stratified bootstrap, A and B resampled independently, {reps} replications.",
        "Verdict: 'A ahead' when the interval lies wholly above 0.5, 'B ahead' when wholly "
        "below, else 'undecided' (more seeds decide it).",
    ]
    if single:
        table.notes.append(
            f"1 run per task ({', '.join(sorted(single))}): such a run adds no spread of its "
            "own, so an interval against it reflects only the other algorithm's seeds (none "
            "when both have 1 run)."
        )
    return table


def _final_actors(run: Run) -> float:
    column = run.metrics.column(Metric.ACTIVE_ACTORS)
    finite = column[np.isfinite(column)]
    return float(finite[-1]) if finite.size else float("nan")


UNFAIR_MARK = "†"
"""Appended to an algorithm whose timings on a task were measured under unfair conditions."""


def _conditions_cells(cond: CellConditions | None) -> list[Cell]:
    """CPU share, co-runners and the timing verdict of a cell (dashes without records)."""
    if cond is None:
        return [Cell(DASH), Cell(DASH), Cell("")]
    share = DASH
    if np.isfinite(cond.cpu_share):
        share = f"{cond.cpu_share:.2f} ± {cond.cpu_share_std:.2f}"
    crowd = f"{cond.co_runners:.1f}" if np.isfinite(cond.co_runners) else DASH
    verdict = [f"unfair: {cond.unfair}"] if cond.unfair else []
    if cond.exclusive:
        verdict.append(f"exclusive {cond.exclusive} of {cond.runs}")
    return [
        Cell(share, None if share == DASH else cond.cpu_share),
        Cell(crowd, None if crowd == DASH else cond.co_runners),
        Cell("; ".join(verdict)),
    ]


CSV_CLOCK_UNIT: dict[str, str] = {"wall": "s", "cpu": "cpu_s"}
"""The unit of a clock in tidy column names (``train_time_cpu_s_mean``)."""


def _measured_names(clock: Clock) -> tuple[str, str, str]:
    """Tidy names of the efficiency table's per-run measures, units from the clock."""
    unit = CSV_CLOCK_UNIT[clock]
    return f"train_time_{unit}", f"train_steps_per_{unit}", "final_active_actors"


def efficiency_columns(clock: Clock = "wall") -> list[str]:
    """The efficiency table's tidy columns: each measure's mean and std over done runs."""
    return [
        "family",
        "task",
        "algorithm",
        "runs",
        "runs_done",
        *(f"{name}_{stat}" for name in _measured_names(clock) for stat in ("mean", "std")),
        "cpu_share_mean",
        "cpu_share_std",
        "co_runners_mean",
        "unfair",
        "unfair_reason",
        "exclusive_runs",
        "cpu_models",
    ]


def _conditions_record(cond: CellConditions | None) -> dict[str, Scalar]:
    if cond is None:
        return {"unfair": 0}
    return {
        "cpu_share_mean": cond.cpu_share,
        "cpu_share_std": cond.cpu_share_std,
        "co_runners_mean": cond.co_runners,
        "unfair": int(cond.unfair is not None),
        "unfair_reason": cond.unfair,
        "exclusive_runs": cond.exclusive,
        "cpu_models": "; ".join(cond.cpus) or None,
    }


def efficiency_table(data: Dataset, clock: Clock = "wall") -> Table:
    """Per task and method: training time per run on ``clock``, steps/s, final active
    actors, the runs' conditions; algorithms with unfair timings marked."""
    unit = CLOCK_UNIT[clock]
    header = [
        "Task",
        "Algorithm",
        "Runs done",
        f"Train time per run [{unit}]",
        f"Train steps/{unit}",
        "Final active actors",
        "CPU share",
        "Co-runners",
        "Timing",
    ]
    table = Table("efficiency", "Efficiency", header, columns=efficiency_columns(clock))
    conditions = timing_conditions(data)
    for task in data.tasks:
        for method in data.methods:
            runs = data.cell(task, method)
            if not runs:
                continue
            done = data.done_runs(task, method)
            cond = conditions.get((task, method))
            mark = f" {UNFAIR_MARK}" if cond and cond.unfair else ""
            cells = [Cell(task), Cell(method + mark), Cell(f"{len(done)} of {len(runs)}")]
            record: dict[str, Scalar] = {
                "family": data.family(task),
                "task": task,
                "algorithm": method,
                "runs": len(runs),
                "runs_done": len(done),
            }
            measured = (
                ([train_time(r, clock) for r in done], 1),
                ([train_sps(r, clock) for r in done], 1),
                ([_final_actors(r) for r in done], 2),
            )
            for name, (values, digits) in zip(_measured_names(clock), measured, strict=True):
                measure = spread(values, f".{digits}f")
                cells.append(Cell(measure.text, measure.value))
                record |= {f"{name}_mean": measure.mean, f"{name}_std": measure.std}
            cells += _conditions_cells(cond)
            table.rows.append(Row(data.family(task), cells))
            table.records.append(record | _conditions_record(cond))
    table.notes = _efficiency_notes(clock, conditions)
    return table


def _efficiency_notes(clock: Clock, conditions: dict[tuple[str, str], CellConditions]) -> list:
    time_key = Metric.TIME_TRAIN_S if clock == "wall" else Metric.TIME_TRAIN_CPU_S
    notes = [
        "Mean ± std over done runs (one run: its value alone). "
        f"Train time excludes evaluation ({time_key}"
        + (", process CPU seconds of all threads" if clock == "cpu" else ", wall-clock")
        + f"); train steps/{CLOCK_UNIT[clock]} = steps done / train time over the whole run.",
        "CPU share: process CPU seconds / wall seconds while training (about 1 for a "
        "one-thread run with a core to itself). Co-runners: mean number of other runs of "
        "the experiment running on the same host.",
        f"{UNFAIR_MARK} unfair timing: on this task the algorithm's runs got less CPU (the "
        f"best-served algorithm's mean CPU share / this one's > {SHARE_RATIO_LIMIT}) or ran "
        f"beside more runs (mean co-runners above the lowest by > {CO_RUNNER_GAP_LIMIT}); "
        "its wall-clock is inflated by its conditions, not only by its algorithm. Rerun "
        "with `bench run --exclusive`, or compare with `bench report --clock cpu`. Also "
        "marked on either clock: runs that trained (all or in part) on another CPU model "
        "than most of the task's runs; a CPU-second of another CPU is another unit.",
    ]
    models = sorted({m for c in conditions.values() for m in c.cpus})
    if len(models) > 1:
        notes.append(f"CPU models that trained these runs: {'; '.join(models)} "
                     "(efficiency.csv: cpu_models per cell).")
    exclusive = sum(c.exclusive for c in conditions.values())
    if exclusive:
        notes.append(
            f"Exclusive: {exclusive} done runs were made by `bench run --exclusive` "
            "(one run of the grid at a time)."
        )
    return notes


def selection_ratios(run: Run) -> np.ndarray | None:
    """A run's final per-actor share of environment interactions, sorted descending.

    Returns (n_actors,) summing to 1, or None if the run recorded no interactions.
    Sorted so that index 0 is the most selected actor, as in the paper's Table 1.
    """
    counts = run.metrics.last_list("actor_interactions")
    if not counts:
        return None
    values = np.array(counts, dtype=float)
    total = values.sum()
    return np.sort(values / total)[::-1] if total > 0 else None


def mean_selection(runs: Sequence[Run]) -> np.ndarray | None:
    """Mean over runs of sorted selection ratios, zero-padded to the largest ensemble."""
    ratios = [r for r in (selection_ratios(run) for run in runs) if r is not None]
    if not ratios:
        return None
    width = max(r.size for r in ratios)
    return np.stack([np.pad(r, (0, width - r.size)) for r in ratios]).mean(axis=0)


def selection_table(data: Dataset) -> Table:
    """Per task and ensemble method: mean selection ratio of actor 0..N-1 and final score."""
    found: list[tuple[str, str, np.ndarray]] = []
    for task in data.tasks:
        for method in data.methods:
            ratios = mean_selection(data.done_runs(task, method))
            if ratios is not None:
                found.append((task, method, ratios))
    width = max((r.size for _, _, r in found), default=0)
    header = ["Task", "Algorithm", *(f"Actor {i}" for i in range(width)), "R"]
    shares = [f"actor_{i}_share" for i in range(width)]
    columns = ["family", "task", "algorithm", *shares, "final_score_mean"]
    table = Table("selection", "Actor selection ratios (Table 1)", header, columns=columns)
    for task, method, ratios in found:
        cells = [Cell(task), Cell(method)]
        cells += [Cell(f"{100 * r:.2f}%", float(r)) for r in ratios]
        cells += [Cell(DASH)] * (width - ratios.size)
        score = data.done_scores(task, method)
        mean = float(score.mean()) if score.size else float("nan")
        cells.append(Cell(fmt_number(mean, data.is_goal(task)), mean))
        table.rows.append(Row(data.family(task), cells))
        table.records.append(
            {
                "family": data.family(task),
                "task": task,
                "algorithm": method,
                **{name: float(r) for name, r in zip(shares, ratios, strict=False)},
                "final_score_mean": mean,
            }
        )
    table.notes = [
        "Share of environment interactions per actor at the end of each done run "
        "(actor_interactions), actors sorted by share so Actor 0 is the most selected, "
        "then averaged over seeds. R = mean final score. " + data.rule.describe(),
    ]
    if not found:
        table.notes.append("No ensemble runs with actor_interactions found.")
    return table


def not_done_table(data: Dataset) -> Table:
    """Every run that is not done: its status, the last step it recorded, and the cause."""
    columns = [
        "experiment",
        "task",
        "algo",
        "seed",
        "status",
        "steps_recorded",
        "steps_budget",
        "cause",
    ]
    header = ["Run", "Status", "Steps recorded", "Cause"]
    table = Table("not_done", "Runs not done", header, columns=columns)
    for run in data.runs:
        if run.state is RunState.DONE:
            continue
        label = f"{run.env}/{run.algo}/seed-{run.seed}"
        steps = f"{run.last_step:,} of {run.steps_budget:,}"
        status = _not_done_status(run)
        cells = [Cell(label), Cell(status), Cell(steps, float(run.last_step))]
        table.rows.append(Row("", [*cells, Cell(run.failure or DASH)]))
        table.records.append(
            {
                "experiment": run.experiment,
                "task": run.env,
                "algo": run.algo,
                "seed": run.seed,
                "status": status,
                "steps_recorded": run.last_step,
                "steps_budget": run.steps_budget,
                "cause": run.failure,
            }
        )
    table.notes = (
        [
            "Steps recorded: the step of the run's last evaluation line.",
            "Status running: a process holds the run's lock as the report reads it (a live "
            "run); unfinished: interrupted or killed, no process running it (`bench run` "
            "resumes it).",
        ]
        if table.rows
        else ["Every run is done."]
    )
    return table


def _not_done_status(run: Run) -> str:
    """The state :func:`~benchsuite.store.results.current_state` gave the run as the report
    read it (failed, or running: a live process held its lock), interrupted shown as
    unfinished."""
    return "unfinished" if run.state is RunState.INTERRUPTED else run.state.value
