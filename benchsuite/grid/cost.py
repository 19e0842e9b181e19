"""What a grid will cost before it runs: CPU-hours per run and per cell, the grid's wall-clock.

A run's cost has three phases, each priced from measurements, never from numbers in the code:

- the warm-up: ``learning_starts`` steps of uniform-random actions and no updates (a hundredth
  of a learning step's cost, or less);
- the learning phase: the rest of the budget;
- the evaluations: one every ``eval_every`` steps and one at the end, ``eval_episodes``
  episodes each.

The per-step costs of an arm on an environment (:class:`StepCosts`) come from, in this order:

1. runs recorded under the results folder with the same plugin, environment, resolved config
   and env options, trained on a CPU of this kind (``summary.json: machines``, else the
   fingerprint's; :func:`benchsuite.store.results.cpu_kind`: model name, family and model,
   vector ISA, since a model name alone does not tell a Zen 1 from a Zen 5): their
   ``metrics.jsonl`` has the cumulative training CPU seconds at
   every evaluation (:func:`recorded_runs`);
2. else a calibration on this machine (:mod:`benchsuite.grid.calibration`: a few hundred learning
   steps in a subprocess, cached per CPU kind, package versions and config);
3. with calibration off, or failed: the closest recorded runs, same plugin and environment,
   the fewest config keys different, this CPU kind first (:func:`closest_recorded`); the
   source then names what differs.

Ranges: a per-step learning cost's low and high are the :data:`RANGE_PERCENTILES` of the
per-step costs of the source's timed stretches (recorded evaluation intervals, calibration
chunks); a run's range prices its whole learning phase at each. Wall-clock: a run's training
CPU seconds on cores of its own (wall seconds per CPU second as measured, at most 1: a
busy machine's wait is not the grid's), stretched where the workers' threads outnumber the
cores, plus its evaluations; the runs start in the executors' order on the first free worker,
by the live view's own schedule (:func:`benchsuite.grid.eta.grid_progress`), and the live ETAs go
by the same phase costs (:class:`benchsuite.grid.eta.PhaseCosts`) until the runs time their own.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from benchsuite.config import flatten
from benchsuite.grid.eta import (
    PhaseCosts,
    RunProgress,
    config_learning_starts,
    evaluations_between,
    format_duration,
    grid_progress,
)
from benchsuite.grid.step_costs import (  # noqa: F401 (re-exported: the cost model's types)
    RANGE_PERCENTILES,
    CalibrationError,
    Spread,
    StepCosts,
)
from benchsuite.store.results import (
    METRICS_FILE,
    Metric,
    ResultsFileError,
    RunSpec,
    RunState,
    find_run_dirs,
    identity_config,
    read_config,
    read_jsonl,
    read_summary,
)

DAY_S = 86_400.0
"""A grid expected to take longer than this (wall-clock) gets a warning."""

Arm = tuple[str, str]
"""(env id, arm name): a cell of the grid, whose runs differ only in their seed."""


# -- one run and the grid ---------------------------------------------------------------------
def run_cpu_s(spec: RunSpec, costs: StepCosts, from_step: int = 0) -> Spread:
    """CPU seconds ``spec``'s run spends from ``from_step`` to its end: its warm-up steps left,
    its learning steps left (at the low, central and high cost) and its evaluations left."""
    starts = min(config_learning_starts(spec.config), spec.steps)
    warmup = max(0, starts - from_step)
    learning = spec.steps - max(from_step, starts)
    evals = evaluations_between(from_step, spec.steps, spec.eval_every, spec.steps)
    fixed = warmup * costs.warmup_cpu_s + evals * spec.eval_episodes * costs.eval_episode_s
    return costs.learning_cpu_s.map(lambda per_step: fixed + learning * per_step)


def phase_costs(
    spec: RunSpec, costs: StepCosts, which: str = "mid", stretch: float = 1.0
) -> PhaseCosts:
    """Wall seconds per phase of a run of ``spec`` (``which``: the low, mid or high learning
    cost), on cores of its own, ``stretch`` times longer where runs share cores."""
    per_cpu = wall_per_cpu_s(costs, stretch)
    learning = getattr(costs.learning_cpu_s, which)
    return PhaseCosts(
        warmup_s=costs.warmup_cpu_s * per_cpu,
        learning_s=learning * per_cpu,
        eval_s=costs.eval_episode_s * spec.eval_episodes * stretch,
    )


def wall_per_cpu_s(costs: StepCosts, stretch: float = 1.0) -> float:
    """Wall seconds per CPU-second of a run's training: at most 1 on cores of its own (a run
    that waits on nothing else), ``stretch`` times more where runs share cores."""
    return min(1.0, costs.wall_per_cpu) * stretch


def stretch_for(workers: int, threads: int, cores: int | None = None) -> float:
    """How much longer a run takes when ``workers`` runs of ``threads`` threads share
    ``cores`` (default: this machine's): 1 while they fit."""
    cores = cores or os.cpu_count() or 1
    return max(1.0, workers * threads / cores)


@dataclass(frozen=True)
class CellEstimate:
    """One (environment, arm) of the grid: what a run and the cell's runs to do cost."""

    env_id: str
    algo: str
    runs: int
    """Runs of the cell this call would run or resume."""
    per_run_cpu_s: Spread | None
    """A whole run, from step 0 (None: no estimate)."""
    cell_cpu_s: Spread | None
    """What the cell's runs have left, summed."""
    costs: StepCosts | None
    missing: str = ""
    """Why there is no estimate."""


@dataclass(frozen=True)
class GridEstimate:
    cells: list[CellEstimate]
    workers: int
    runs: int
    cpu_s: Spread | None
    """The runs with an estimate, summed."""
    wall_s: Spread | None
    """When the last of them ends, started on ``workers`` in order."""
    unestimated: int = 0
    """Runs left out of the totals: no estimate for their cell."""
    plans: dict[str, PhaseCosts] = field(default_factory=dict)
    """Central phase costs by run id, for the live ETAs."""
    high_wall_s: dict[str, float] = field(default_factory=dict)
    """Wall seconds of each estimated run from its start step, at the high end of its cell's
    range (``--finish-by`` plans with it)."""


def estimate_grid(
    planned: Sequence[tuple[RunSpec, int]],
    costs: Mapping[Arm, StepCosts | str],
    workers: int,
    stretch: float = 1.0,
) -> GridEstimate:
    """The estimate of the runs ``planned`` (each with the step it starts from, in the order
    they start) on ``workers``, from each cell's ``costs`` (or why it has none)."""
    measured = {arm: c for arm, c in costs.items() if isinstance(c, StepCosts)}
    cells: dict[Arm, list[tuple[RunSpec, int]]] = {}
    for spec, step in planned:
        cells.setdefault((spec.env_id, spec.algo), []).append((spec, step))
    rows = []
    for arm, runs in cells.items():
        found = measured.get(arm)
        if found is None:
            missing = str(costs.get(arm, "no estimate"))
            rows.append(CellEstimate(*arm, len(runs), None, None, None, missing))
            continue
        left = _total(run_cpu_s(spec, found, step) for spec, step in runs)
        rows.append(CellEstimate(*arm, len(runs), run_cpu_s(runs[0][0], found), left, found))
    known = [(s, step, measured[(s.env_id, s.algo)]) for s, step in planned
             if (s.env_id, s.algo) in measured]  # fmt: skip
    walls = [_schedule(known, workers, stretch, which) for which in ("low", "mid", "high")]
    return GridEstimate(
        cells=rows,
        workers=workers,
        runs=len(planned),
        cpu_s=_total(run_cpu_s(s, c, step) for s, step, c in known),
        wall_s=Spread(*walls) if known else None,
        unestimated=len(planned) - len(known),
        plans={s.run_id: phase_costs(s, c, "mid", stretch) for s, _, c in known},
        high_wall_s={s.run_id: run_wall_s(s, c, step, stretch) for s, step, c in known},
    )


def run_wall_s(spec: RunSpec, costs: StepCosts, from_step: int, stretch: float = 1.0) -> float:
    """Wall seconds ``spec``'s run takes from ``from_step`` to its end at the high end of its
    costs, on cores of its own, ``stretch`` times longer where runs share cores."""
    return run_cpu_s(spec, costs, from_step).high * wall_per_cpu_s(costs, stretch)


FINISH_BY_MARGIN = 1.25
"""``--finish-by`` starts a run only if this many times its high-end estimate fits: a 300k-step
Walker2d-v5 td3 run took 1.26x the central estimate its 300-step calibration gave (1.15x the
high end; docs/performance.md, "At 300k steps"): a calibration sees neither a grown replay
buffer nor a run's later steady state."""


@dataclass(frozen=True)
class FinishPlan:
    """Which runs of a grid ``--finish-by`` starts: those that, started in order on the
    workers as each frees, end within the time at the high end of their estimate times
    :data:`FINISH_BY_MARGIN`; the rest, each with why, are left for a later call."""

    start: list[RunSpec]
    left: list[tuple[RunSpec, str]]


def finish_plan(
    todo: Sequence[RunSpec], estimate: GridEstimate, workers: int, within_s: float
) -> FinishPlan:
    """Plan ``todo`` (in start order) on ``workers`` slots so that every run started ends within
    ``within_s`` seconds: a run takes the first free slot if its margined high-end time fits
    there, and is left out otherwise (the slot stays free for a shorter run after it); a run
    without an estimate is left out, since nothing says when it would end."""
    free = [0.0] * max(1, workers)
    start: list[RunSpec] = []
    left: list[tuple[RunSpec, str]] = []
    for spec in todo:
        need = estimate.high_wall_s.get(spec.run_id)
        if need is None:
            left.append((spec, "no cost estimate for its cell"))
            continue
        need *= FINISH_BY_MARGIN
        slot = min(range(len(free)), key=free.__getitem__)
        if free[slot] + need > within_s:
            ends = format_duration(free[slot] + need)
            left.append((spec, f"would end {ends} after the start (its high estimate x "
                               f"{FINISH_BY_MARGIN}, from {format_duration(free[slot])})"))
            continue
        free[slot] += need
        start.append(spec)
    return FinishPlan(start, left)


def _total(spreads: Iterable[Spread]) -> Spread | None:
    total = None
    for spread in spreads:
        total = spread if total is None else total + spread
    return total


def _schedule(
    planned: Sequence[tuple[RunSpec, int, StepCosts]], workers: int, stretch: float, which: str
) -> float:
    """Seconds until the last of ``planned`` (run, start step, costs) ends, each run at its
    ``which`` phase costs."""
    progress = [
        RunProgress(
            spec.label,
            (spec.env_id, spec.algo),
            RunState.QUEUED,
            step,
            spec.steps,
            learning_starts=config_learning_starts(spec.config),
            eval_every=spec.eval_every,
            plan=phase_costs(spec, costs, which, stretch),
        )
        for spec, step, costs in planned
    ]
    return float(grid_progress(progress, workers).seconds_left or 0.0)


# -- recorded runs ----------------------------------------------------------------------------
@dataclass(frozen=True)
class Interval:
    """What a recorded run measured between two evaluations (the first: from step 0)."""

    start: int
    end: int
    cpu_s: float
    """Training CPU seconds."""
    wall_s: float
    """Training wall seconds."""
    eval_s: float
    """Seconds of the evaluation at ``end``."""
    cpu: str | None
    """The CPU model that trained it (None: not recorded)."""


@dataclass(frozen=True)
class RecordedRun:
    label: str
    """The run's folder under the results folder searched."""
    plugin: str
    env_id: str
    config: Mapping[str, Any]
    env_options: Mapping[str, Any]
    learning_starts: int
    eval_episodes: int
    intervals: tuple[Interval, ...]


def recorded_runs(root: Path, pairs: set[tuple[str, str]]) -> list[RecordedRun]:
    """The runs under ``root`` of the (plugin, env id) ``pairs`` that recorded an evaluation
    interval with its training CPU seconds, in any state; unreadable runs are left out."""
    envs = {env for _, env in pairs}
    found = []
    for run_dir in find_run_dirs(root) if root.is_dir() else []:
        if run_dir.parent.parent.name not in envs:  # <out>/<experiment>/<env>/<algo>/seed-<n>
            continue
        try:
            config = read_config(run_dir) or {}
            summary = read_summary(run_dir)
        except ResultsFileError:
            continue
        plugin = str(config.get("plugin") or config.get("algo"))
        if (plugin, config.get("env")) not in pairs:
            continue
        intervals = _intervals(run_dir, list(summary.cpu_kinds()) if summary else [])
        if intervals:
            found.append(
                RecordedRun(
                    label=str(run_dir.relative_to(root)),
                    plugin=plugin,
                    env_id=str(config.get("env")),
                    config=config.get("config") or {},
                    env_options=config.get("env_options") or {},
                    learning_starts=config_learning_starts(config.get("config")),
                    eval_episodes=int(config.get("eval_episodes") or 1),
                    intervals=tuple(intervals),
                )
            )
    return found


def _intervals(run_dir: Path, machines: list[tuple[int, str]]) -> list[Interval]:
    """The evaluation intervals of ``run_dir``'s ``metrics.jsonl`` (lines without training CPU
    seconds are passed over), each with the CPU kind that trained it from its start
    (``machines``: ``(from step, kind)``, :meth:`RunSummary.cpu_kinds`)."""

    def cpu_at(step: int) -> str | None:
        earlier = [cpu for start, cpu in machines if start <= step]
        return earlier[-1] if earlier else None

    out, last = [], (0, 0.0, 0.0, 0.0)
    for record in read_jsonl(run_dir / METRICS_FILE):
        try:
            keys = (Metric.STEP, Metric.TIME_TRAIN_CPU_S, Metric.TIME_TRAIN_S, Metric.TIME_EVAL_S)
            step, cpu, wall, evaluation = (float(record[k]) for k in keys)
        except (KeyError, TypeError, ValueError):
            continue
        if step > last[0] and cpu > last[1]:
            start = int(last[0])
            deltas = (cpu - last[1], wall - last[2], evaluation - last[3])
            out.append(Interval(start, int(step), *deltas, cpu_at(start)))
        last = (step, cpu, wall, evaluation)
    return out


@dataclass(frozen=True)
class RecordedMatch:
    """The recorded runs closest to a run, and how they differ from it."""

    runs: list[RecordedRun]
    differs: list[str]
    """Config keys (``env_options.KEY`` for env options) whose values differ."""
    same_cpu: bool
    """Whether some of them trained on a CPU of this kind."""

    @property
    def exact(self) -> bool:
        return not self.differs and self.same_cpu


def _setting(spec: RunSpec, config: Mapping[str, Any], options: Mapping[str, Any]) -> dict:
    flat = flatten(identity_config(config, spec.neutral))
    return flat | {f"env_options.{k}": v for k, v in flatten(options).items()}


def closest_recorded(
    spec: RunSpec, recorded: Sequence[RecordedRun], cpu: str
) -> RecordedMatch | None:
    """The recorded runs of ``spec``'s plugin and environment that share one config, the one
    with the fewest keys different from ``spec``'s, then trained on ``cpu``, then the most
    runs; None if there are none."""
    target = _setting(spec, spec.config, spec.env_options)
    groups: dict[str, list[RecordedRun]] = {}
    for run in recorded:
        if (run.plugin, run.env_id) == (spec.plugin_name, spec.env_id):
            key = repr(sorted(_setting(spec, run.config, run.env_options).items()))
            groups.setdefault(key, []).append(run)
    matches = []
    for runs in groups.values():
        theirs = _setting(spec, runs[0].config, runs[0].env_options)
        differs = sorted(k for k in target.keys() | theirs.keys() if target.get(k) != theirs.get(k))
        same_cpu = any(i.cpu == cpu for r in runs for i in r.intervals)
        matches.append(RecordedMatch(runs, differs, same_cpu))
    matches.sort(key=lambda m: (len(m.differs), not m.same_cpu, -len(m.runs)))
    return matches[0] if matches else None


def costs_from_recorded(match: RecordedMatch, cpu: str) -> StepCosts | None:
    """Per-step costs from the intervals of ``match``'s runs (those trained on ``cpu`` if any
    were): learning intervals (begun at or after their run's ``learning_starts``) give the
    learning cost and its range; warm-up intervals the warm-up cost, else the interval across
    ``learning_starts`` less its learning steps, else the learning cost (an upper bound);
    every evaluation the cost of an episode. None without a learning interval."""
    pairs = [(r, i) for r in match.runs for i in r.intervals if not match.same_cpu or i.cpu == cpu]
    learning = [i for r, i in pairs if i.start >= r.learning_starts]
    if not learning:
        return None
    steps = sum(i.end - i.start for i in learning)
    cpu_s = sum(i.cpu_s for i in learning)
    per_step = Spread.of([i.cpu_s / (i.end - i.start) for i in learning], cpu_s / steps)
    episodes = sum(r.eval_episodes for r, _ in pairs)
    return StepCosts(
        warmup_cpu_s=_recorded_warmup(pairs, per_step.mid),
        learning_cpu_s=per_step,
        eval_episode_s=sum(i.eval_s for _, i in pairs) / episodes,
        wall_per_cpu=sum(i.wall_s for i in learning) / cpu_s,
        source=_describe(match, cpu),
    )


def _recorded_warmup(pairs: Sequence[tuple[RecordedRun, Interval]], learning: float) -> float:
    warmup = [i for r, i in pairs if i.end <= r.learning_starts]
    if warmup:
        return sum(i.cpu_s for i in warmup) / sum(i.end - i.start for i in warmup)
    across = [
        (i.cpu_s - (i.end - r.learning_starts) * learning) / (r.learning_starts - i.start)
        for r, i in pairs
        if i.start < r.learning_starts < i.end
    ]
    positive = [x for x in across if x > 0]
    return float(np.mean(positive)) if positive else learning


def _describe(match: RecordedMatch, cpu: str) -> str:
    experiments = sorted({str(Path(r.label).parent) for r in match.runs})  # without seed-N
    where = "this CPU" if match.same_cpu else _other_cpus(match)
    text = f"{_runs(len(match.runs), 'recorded run')} ({', '.join(experiments)}) on {where}"
    if match.differs:
        shown = ", ".join(match.differs[:4]) + (", ..." if len(match.differs) > 4 else "")
        text += f"; their config differs in {shown}"
    return text


def _other_cpus(match: RecordedMatch) -> str:
    cpus = sorted({i.cpu or "an unrecorded CPU" for r in match.runs for i in r.intervals})
    return f"another CPU ({', '.join(cpus)})"


# -- choosing the source ----------------------------------------------------------------------
Calibrate = Callable[[RunSpec, int, bool, Callable[[str], None]], StepCosts]
"""``(spec, torch threads, refresh, announce) -> StepCosts``; raises :class:`CalibrationError`.
``announce`` is called with a line before a measurement starts (it takes seconds)."""


def step_costs(
    arms: Sequence[RunSpec],
    root: Path,
    calibrate: bool = True,
    recalibrate: bool = False,
    threads: int = 1,
    measure: Calibrate | None = None,
    announce: Callable[[str], None] = lambda line: None,
    cpu: str | None = None,
) -> dict[Arm, StepCosts | str]:
    """Per cell of ``arms`` (one run each), its step costs by the order of the module's
    docstring, or why it has none. ``measure``: the calibration (default
    :func:`benchsuite.grid.calibration.calibrated`); ``cpu``: this machine's CPU kind
    (:func:`benchsuite.run.fingerprint.cpu_kind`)."""
    if measure is None:
        from benchsuite.grid.calibration import calibrated as measure
    if cpu is None:
        from benchsuite.run.fingerprint import cpu_kind

        cpu = cpu_kind()
    recorded = recorded_runs(root, {(s.plugin_name, s.env_id) for s in arms})
    out: dict[Arm, StepCosts | str] = {}
    for spec in arms:
        arm = (spec.env_id, spec.algo)
        match = closest_recorded(spec, recorded, cpu)
        exact = costs_from_recorded(match, cpu) if match and match.exact else None
        if exact is not None and not recalibrate:
            out[arm] = exact
            continue
        reason = "calibration off (--no-calibrate)"
        if calibrate or recalibrate:
            try:
                out[arm] = measure(spec, threads, recalibrate, announce)
                continue
            except CalibrationError as exc:
                reason = f"calibration failed: {exc}"
        nearest = costs_from_recorded(match, cpu) if match else None
        out[arm] = nearest or f"no recorded run of {spec.plugin_name} on {spec.env_id}; {reason}"
    return out


# -- what bench run prints ----------------------------------------------------------------------
@dataclass(frozen=True)
class EstimateOptions:
    """``bench run``'s estimate flags."""

    enabled: bool = True
    calibrate: bool = True
    recalibrate: bool = False
    threads: int | None = None
    """``--threads-per-run`` (None: the executor's default), capped as the executor caps it."""


def estimate_and_print(
    planned: Sequence[tuple[RunSpec, int]],
    workers: int,
    threads: int,
    options: EstimateOptions,
    console: Console,
    err_console: Console,
) -> GridEstimate | None:
    """Estimate the runs ``planned`` (each with the step it starts from, in start order) on
    ``workers`` runs of ``threads`` torch threads, print the estimate, and return it (None when
    the estimate is off)."""
    if not options.enabled or not planned:
        return None
    arms = list({(s.env_id, s.algo): s for s, _ in planned}.values())

    def announce(line: str) -> None:
        err_console.print(line, markup=False, highlight=False)

    found = step_costs(
        arms, planned[0][0].out, options.calibrate, options.recalibrate, threads, None, announce
    )
    estimate = estimate_grid(planned, found, workers, stretch_for(workers, threads))
    console.print(estimate_table(estimate))
    console.print(grid_line(estimate), markup=False, highlight=False)
    warning = day_warning(estimate)
    if warning:
        err_console.print(f"[yellow]warning:[/yellow] {escape(warning)}", highlight=False)
    return estimate


def hours(seconds: float) -> str:
    """CPU-hours to two significant figures or so: ``0.25``, ``2.3``, ``48``."""
    h = seconds / 3600
    return f"{h:,.0f}" if h >= 10 else f"{h:.1f}" if h >= 1 else f"{h:.2f}"


def milliseconds(seconds: float) -> str:
    """Seconds as milliseconds to three significant figures: ``0.123``, ``9.32``, ``2,000``."""
    ms = 1000 * seconds
    return f"{ms:,.0f}" if ms >= 100 else f"{ms:.3g}"


def _hours_range(spread: Spread | None) -> str:
    if spread is None:
        return "-"
    return f"{hours(spread.mid)} ({hours(spread.low)} to {hours(spread.high)})"


def estimate_table(estimate: GridEstimate) -> Table:
    """One row per cell: runs to do, CPU-hours per run and for the cell, the learning step's
    CPU cost, and where the costs come from."""
    table = Table(title="estimated cost (CPU-hours: central value, low to high)")
    for column in ("env", "algo", "runs", "per run", "cell", "CPU-ms/learning step", "from"):
        table.add_column(column, overflow="fold")
    for cell in estimate.cells:
        step = milliseconds(cell.costs.learning_cpu_s.mid) if cell.costs is not None else "-"
        source = cell.costs.source if cell.costs is not None else f"no estimate: {cell.missing}"
        table.add_row(
            cell.env_id,
            cell.algo,
            str(cell.runs),
            _hours_range(cell.per_run_cpu_s),
            _hours_range(cell.cell_cpu_s),
            step,
            source,
        )
    return table


def grid_line(estimate: GridEstimate) -> str:
    """The grid's expected wall-clock and CPU-hours, with their ranges, in one line."""
    left_out = (
        f"; {estimate.unestimated} run(s) without an estimate left out"
        if estimate.unestimated
        else ""
    )
    if estimate.wall_s is None or estimate.cpu_s is None:
        return f"grid: {_runs(estimate.runs)}, no estimate{left_out}"
    wall, cpu = estimate.wall_s, estimate.cpu_s
    return (
        f"grid: {_runs(estimate.runs)} on {estimate.workers} worker(s): about "
        f"{format_duration(wall.mid)} wall-clock ({format_duration(wall.low)} to "
        f"{format_duration(wall.high)}), {hours(cpu.mid)} CPU-hours ({hours(cpu.low)} to "
        f"{hours(cpu.high)}){left_out}"
    )


def _runs(n: int, noun: str = "run") -> str:
    return f"{n} {noun}" + ("" if n == 1 else "s")


def day_warning(estimate: GridEstimate) -> str | None:
    """The plain warning of a grid expected to take more than a day, else None."""
    if estimate.wall_s is None or estimate.wall_s.mid <= DAY_S:
        return None
    return (
        f"this grid is expected to take {format_duration(estimate.wall_s.mid)} of wall-clock "
        f"on {estimate.workers} worker(s), more than a day; fewer --steps or seeds, or more "
        "workers (--workers, --executor ray), shorten it"
    )
