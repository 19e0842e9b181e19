"""Runs' timings (wall or CPU seconds) and which timing comparisons are unfair.

Training time is read on one of two clocks: ``wall`` (``time_train_s``, what a user waits)
or ``cpu`` (``time_train_cpu_s``, process CPU seconds while training: what the algorithm
cost, whatever else ran on the machine).

Unfair comparisons are runs that trained under clearly different conditions. A run records
its CPU share and co-runners per evaluation interval and their means in ``summary.json``
(``benchsuite.run.conditions``). On one task, an algorithm's timings are marked unfair when its
done runs, on average,

- got clearly less CPU than the best-served algorithm on that task: the best mean CPU share
  divided by this one's exceeds :data:`SHARE_RATIO_LIMIT`; or
- ran beside clearly more runs of their grid than the least crowded algorithm: the mean
  co-runner count exceeds the lowest by more than :data:`CO_RUNNER_GAP_LIMIT`; or
- trained, all or in part, on another CPU kind than most of the task's runs did (a run's
  ``summary.json: machines``; a run resumed on another machine met two; the kind is the model
  name with family, model and vector ISA, as two CPUs a virtual machine names alike can differ
  2x): on either clock, since a CPU-second of another CPU is another unit. Where two kinds tie
  for the most runs, every cell is marked: neither side is the usual one.

Only the disadvantaged side is marked: its wall-clock is inflated by its conditions, the
other's is not (for the CPU rule: the runs on the task's less usual CPU). Algorithms without
recorded conditions (runs from before they were recorded) are left out of the comparison.
docs/report.md documents the thresholds.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np

from benchsuite.report.dataset import Dataset
from benchsuite.report.loader import Run
from benchsuite.store.results import Metric

SHARE_RATIO_LIMIT = 1.25
"""Best mean CPU share / this algorithm's above which its timings are unfair (a 20 % deficit
of CPU; seed-to-seed noise in CPU share on an undisturbed machine is a few percent)."""
CO_RUNNER_GAP_LIMIT = 0.5
"""Mean co-runners above the task's lowest by more than this mark the timings unfair: half of
its training time beside one more run of the grid."""


Clock = Literal["wall", "cpu"]
TRAIN_TIME_KEY: dict[str, str] = {"wall": Metric.TIME_TRAIN_S, "cpu": Metric.TIME_TRAIN_CPU_S}
"""The metrics.jsonl key (and summary field) of training seconds on each clock."""
CLOCK_UNIT: dict[str, str] = {"wall": "s", "cpu": "CPU-s"}


def train_time(run: Run, clock: Clock = "wall") -> float:
    """Training seconds of a run on ``clock``: its summary's, else its last evaluation's,
    else NaN."""
    summary = run.summary
    if summary is not None:
        value = summary.time_train_s if clock == "wall" else summary.time_train_cpu_s
        if _finite(value):
            return float(value)
    return _last_finite(run, TRAIN_TIME_KEY[clock])


def train_sps(run: Run, clock: Clock = "wall") -> float:
    """Steps done / training seconds on ``clock`` over the whole run (NaN if unknown)."""
    done = run.summary.steps_done if run.summary else None
    steps = float(done) if done is not None else _last_finite(run, Metric.STEP)
    time = train_time(run, clock)
    return steps / time if np.isfinite(steps) and time > 0 else float("nan")


def _finite(value: float | None) -> bool:
    return value is not None and bool(np.isfinite(value))


def _last_finite(run: Run, key: str) -> float:
    column = run.metrics.column(key)
    finite = column[np.isfinite(column)]
    return float(finite[-1]) if finite.size else float("nan")


def cpu_share(run: Run) -> float:
    """A run's mean CPU share while training: summary's, else from its metrics, else NaN."""
    value = run.summary.cpu_share_mean if run.summary else None
    if _finite(value):
        return float(value)
    cpu, wall = _last_finite(run, Metric.TIME_TRAIN_CPU_S), _last_finite(run, Metric.TIME_TRAIN_S)
    return cpu / wall if wall > 0 else float("nan")


def co_runners(run: Run) -> float:
    """A run's mean co-runner count: summary's, else the mean of its intervals, else NaN."""
    value = run.summary.co_runners_mean if run.summary else None
    if _finite(value):
        return float(value)
    column = run.metrics.column(Metric.CO_RUNNERS)
    finite = column[np.isfinite(column)]
    return float(finite.mean()) if finite.size else float("nan")


def cpu_models(run: Run) -> tuple[str, ...]:
    """The CPU kinds that trained ``run`` (:func:`benchsuite.store.results.cpu_kind`: model
    name, family and model, vector ISA where recorded), in the order it met them: its
    summary's machines; for a run finished before those were recorded, the CPU of the process
    that finished it (its fingerprint); none without a summary."""
    if run.summary is None:
        return ()
    return tuple(dict.fromkeys(kind for _, kind in run.summary.cpu_kinds()))


def is_exclusive(run: Run) -> bool:
    """Whether the run was made by an exclusive grid (``bench run --exclusive``)."""
    return bool(run.summary and run.summary.exclusive)


@dataclass(frozen=True)
class CellConditions:
    """The conditions of a (task, algorithm) cell's done runs and the verdict on them."""

    cpu_share: float
    """Mean over runs of each run's mean CPU share (NaN if none recorded)."""
    cpu_share_std: float
    co_runners: float
    """Mean over runs of each run's mean co-runner count (NaN if none recorded)."""
    exclusive: int
    """How many of the runs were exclusive."""
    runs: int
    run_cpus: tuple[tuple[str, ...], ...] = ()
    """Each run's CPU models (:func:`cpu_models`)."""
    unfair: str | None = None
    """Why its timings are not comparable with the others' on the task, or None."""

    @property
    def cpus(self) -> tuple[str, ...]:
        """The CPU models of its runs, each once."""
        return tuple(dict.fromkeys(m for models in self.run_cpus for m in models))


def _nanmean(values: list[float]) -> float:
    finite = [v for v in values if np.isfinite(v)]
    return float(np.mean(finite)) if finite else float("nan")


def _nanstd(values: list[float]) -> float:
    finite = [v for v in values if np.isfinite(v)]
    return float(np.std(finite)) if finite else float("nan")


def _cell(runs: list[Run]) -> CellConditions:
    shares = [cpu_share(r) for r in runs]
    return CellConditions(
        cpu_share=_nanmean(shares),
        cpu_share_std=_nanstd(shares),
        co_runners=_nanmean([co_runners(r) for r in runs]),
        exclusive=sum(is_exclusive(r) for r in runs),
        runs=len(runs),
        run_cpus=tuple(cpu_models(r) for r in runs),
    )


SPLIT = ""
"""What :func:`usual_cpu` gives when two or more CPU models share the most runs of a task:
no model is the usual one, so every cell with a known CPU is on "another" CPU."""


def usual_cpu(cells: Iterable[CellConditions]) -> str | None:
    """The CPU model that trained most of ``cells``' runs (a run counts once per model it
    met), :data:`SPLIT` when several models tie for the most (no side of such a split is the
    fair one), or None when they all trained on one model (or none is known): then no timing
    is on another CPU."""
    counts = Counter(m for cell in cells for models in cell.run_cpus for m in set(models))
    if len(counts) < 2:
        return None
    (first, most), (_, second) = counts.most_common(2)
    return first if most > second else SPLIT


def runs_elsewhere(cell: CellConditions, usual: str | None) -> list[tuple[str, ...]]:
    """The CPU models of each of ``cell``'s runs that trained, all or in part, on another model
    than ``usual`` (:func:`usual_cpu`): none when ``usual`` is None, every run with a known CPU
    when it is :data:`SPLIT`."""
    if usual is None:
        return []
    return [m for m in cell.run_cpus if m and (usual == SPLIT or set(m) != {usual})]


def unfair_reason(
    cell: CellConditions,
    best_share: tuple[float, str],
    fewest: tuple[float, str],
    usual: str | None = None,
) -> str | None:
    """Why ``cell`` compares unfairly with the best-served (share, method) and the least
    crowded (co-runners, method) cell of its task, or with the CPU model that trained most of
    the task's runs (``usual``, see :func:`usual_cpu`), or None."""
    reasons = []
    elsewhere = runs_elsewhere(cell, usual)
    if elsewhere and usual == SPLIT:
        reasons.append(
            f"other CPU: the task's runs split evenly between CPU models; this cell's "
            f"trained on {', '.join(cell.cpus)}"
        )
    elif elsewhere:
        others = ", ".join(m for m in cell.cpus if m != usual)
        reasons.append(
            f"other CPU: {len(elsewhere)} of {cell.runs} runs trained on {others} "
            f"(most of the task's runs: {usual})"
        )
    share, other = best_share
    if (
        np.isfinite(cell.cpu_share)
        and cell.cpu_share > 0
        and share / cell.cpu_share > (SHARE_RATIO_LIMIT)
    ):
        reasons.append(f"less CPU: share {cell.cpu_share:.2f} vs {share:.2f} ({other})")
    crowd, other = fewest
    if np.isfinite(cell.co_runners) and cell.co_runners - crowd > CO_RUNNER_GAP_LIMIT:
        reasons.append(f"more co-runners: {cell.co_runners:.1f} vs {crowd:.1f} ({other})")
    return "; ".join(reasons) or None


def timing_conditions(data: Dataset) -> dict[tuple[str, str], CellConditions]:
    """Per (task, method) with done runs: their conditions, unfair ones with the reason."""
    found: dict[tuple[str, str], CellConditions] = {}
    for task in data.tasks:
        cells = {}
        for method in data.methods:
            done = data.done_runs(task, method)
            if done:
                cells[method] = _cell(done)
        shares = [(c.cpu_share, m) for m, c in cells.items() if np.isfinite(c.cpu_share)]
        crowds = [(c.co_runners, m) for m, c in cells.items() if np.isfinite(c.co_runners)]
        best_share = max(shares, default=(float("nan"), ""))
        fewest = min(crowds, default=(float("nan"), ""))
        usual = usual_cpu(cells.values())
        for method, cell in cells.items():
            reason = unfair_reason(cell, best_share, fewest, usual)
            found[(task, method)] = replace(cell, unfair=reason)
    return found
