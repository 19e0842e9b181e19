"""Prune events (each run's ``events.jsonl``, read by the loader) counted per rule (paper Fig. 9).

The shared pruning component (:mod:`benchsuite.ensemble.pruning`) writes one ``"type":
"prune"`` record per removed member, with the ``step`` of the check and the ``rule`` that
fired (``performance`` or ``redundancy``). Two outputs use them:

- the ``prune_events`` table: per task and algorithm with pruning, the events per rule, their
  total, how many runs pruned at all and the mean step of a run's first prune: which rule
  fires more, and how early;
- the ``active_actors`` figure (``figures.py``) marks each event on its algorithm's lane.

Every run of a cell counts, done or not: what a run pruned before it failed did happen, as its
active-actor curve (drawn for every run) shows. An algorithm *has pruning* when a run's config
has a ``pruning`` section (the off-policy runtime's pruning hook) or a run recorded a prune
event (a plugin pruning its own way); the others (fixed-size ensembles, single actors) are
absent from the table. A rule name other than the two known ones (a third-party plugin's own)
gets its own column rather than being dropped.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from benchsuite.report.dataset import Dataset
from benchsuite.report.loader import PruneEvent, Run
from benchsuite.report.tables import Cell, Row, Scalar, Table, spread

RULES: tuple[str, ...] = ("performance", "redundancy")
"""The shared pruning component's rules (``benchsuite.ensemble.pruning.Rule``), in display
order. Spelled out, not imported: that module needs torch, which the report never loads; a
test keeps the two equal."""


def has_pruning(run: Run) -> bool:
    """Whether the run's config has a ``pruning`` section (the runtime's pruning hook)."""
    return isinstance(run.algo_config.get("pruning"), dict)


@dataclass(frozen=True)
class CellPrunes:
    """The prune events of one (task, algorithm) cell, per run in seed order."""

    task: str
    method: str
    runs: list[Run]
    events: list[list[PruneEvent]]

    @property
    def all_events(self) -> list[PruneEvent]:
        return [e for run_events in self.events for e in run_events]

    def first_steps(self) -> list[int]:
        """The step of each pruned run's first prune event."""
        return [run_events[0].step for run_events in self.events if run_events]


def pruning_cells(data: Dataset) -> list[CellPrunes]:
    """Every (task, algorithm) cell with pruning (see the module docstring), in table order."""
    found = []
    for task in data.tasks:
        for method in data.methods:
            runs = data.cell(task, method)
            events = [r.prune_events for r in runs]
            if any(events) or any(has_pruning(r) for r in runs):
                found.append(CellPrunes(task, method, runs, events))
    return found


def rules_seen(cells: Sequence[CellPrunes]) -> list[str]:
    """The known rules, then any other rule name found in the events (sorted)."""
    other = {e.rule for c in cells for e in c.all_events} - set(RULES)
    return [*RULES, *sorted(other)]


def prune_table(data: Dataset) -> Table:
    """Per task and algorithm with pruning: prune events per rule, total, runs, first prune."""
    cells = pruning_cells(data)
    rules = rules_seen(cells)
    header = ["Task", "Algorithm", "Runs", "Runs pruned", *(r.capitalize() for r in rules)]
    header += ["Total", "First prune step"]
    columns = ["family", "task", "algorithm", "runs", "runs_pruned", *rules, "total"]
    columns += ["first_prune_step_mean", "first_prune_step_std"]
    table = Table("prune_events", "Prune events per rule (Fig. 9)", header, columns=columns)
    for cell in cells:
        counts = Counter(e.rule for e in cell.all_events)
        first = np.array(cell.first_steps(), dtype=float)
        first_prune = spread(first, ",.0f")
        numbers = [len(cell.runs), first.size, *(counts[r] for r in rules), counts.total()]
        row = [Cell(cell.task), Cell(cell.method), *(Cell(str(n), float(n)) for n in numbers)]
        row.append(Cell(first_prune.text, first_prune.value))
        table.rows.append(Row(data.family(cell.task), row))
        record: dict[str, Scalar] = {"family": data.family(cell.task), "task": cell.task}
        record |= {"algorithm": cell.method, "runs": len(cell.runs), "runs_pruned": first.size}
        record |= {rule: counts[rule] for rule in rules} | {"total": counts.total()}
        record |= {"first_prune_step_mean": first_prune.mean}
        record |= {"first_prune_step_std": first_prune.std}
        table.records.append(record)
    table.notes = _notes(cells)
    return table


def _notes(cells: Sequence[CellPrunes]) -> list[str]:
    notes = [
        "Prune events in events.jsonl of every run of the algorithm on the task (done, "
        "failed and unfinished alike), per rule: performance (a member's Q far below the "
        "best) and redundancy (all members' actions within zeta of each other). Runs pruned: "
        "runs with at least one event. First prune step: the step of each pruned run's first "
        "event, mean ± std over the pruned runs.",
        "Algorithms without pruning (no pruning section in their config and no prune event: "
        "fixed-size ensembles, single actors) are not listed.",
    ]
    if not cells:
        notes.append("No algorithm with pruning in these runs.")
    elif not any(c.all_events for c in cells):
        notes.append("No prune events in these runs: no rule fired.")
    return notes
