"""The ``bench`` command line: run, status, stop, export, list, show, report, evaluate."""

from __future__ import annotations

import math
import os
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
import yaml
from rich.console import Console
from rich.markup import escape
from rich.table import Table
from rich.text import Text

from benchsuite import registry
from benchsuite.config import field_help, parse_assignment, to_dict
from benchsuite.errors import UserError
from benchsuite.store.folders import check_readable, check_writable

if TYPE_CHECKING:
    from benchsuite.grid.executors.base import Executor

app = typer.Typer(
    add_completion=False, no_args_is_help=True, help=__doc__, pretty_exceptions_enable=False
)
LOG_WIDTH = 4096
"""Columns of a console that is not a terminal (a log, a pipe): wide enough that a table row
stays on one line instead of rich's default 80 columns (a run id broken over three lines).
Tables take their natural width; ``COLUMNS`` in the environment still wins."""


def _console(stderr: bool = False) -> Console:
    """A console at the terminal's width, or at :data:`LOG_WIDTH` when it writes elsewhere."""
    made = Console(stderr=stderr)
    if not made.is_terminal and "COLUMNS" not in os.environ:
        made.width = LOG_WIDTH
    return made


console = _console()
err_console = _console(stderr=True)


def _csv(value: str | None) -> list[str] | None:
    from benchsuite.grid.experiment import split_csv

    return None if value is None else split_csv(value)


def _int_csv(value: str | None, flag: str = "--seed-list") -> list[int] | None:
    items = _csv(value)
    if items is None:
        return None
    try:
        return [int(item) for item in items]
    except ValueError:
        raise UserError(f"{flag} expects comma-separated integers, got '{value}'") from None


@app.command()
def run(
    experiment_file: Annotated[Path | None, typer.Argument(help="Experiment YAML file")] = None,
    algo: Annotated[str | None, typer.Option(help="Algorithms, comma-separated")] = None,
    env: Annotated[str | None, typer.Option(help="Environment ids, comma-separated")] = None,
    seeds: Annotated[int | None, typer.Option(help="Run seeds 0..N-1")] = None,
    seed_list: Annotated[str | None, typer.Option(help="Explicit seeds, e.g. 3,5")] = None,
    steps: Annotated[int | None, typer.Option(help="Environment steps per run")] = None,
    eval_every: Annotated[int | None, typer.Option(help="Steps between evaluations")] = None,
    eval_episodes: Annotated[int | None, typer.Option(help="Episodes per evaluation")] = None,
    checkpoint_every: Annotated[int | None, typer.Option(help="Steps between checkpoints")] = None,
    keep_checkpoints: Annotated[
        bool | None,
        typer.Option(
            "--keep-checkpoints/--no-keep-checkpoints",
            help="Keep finished runs' training checkpoints (default: only the final policy)",
        ),
    ] = None,
    tensorboard: Annotated[
        bool | None,
        typer.Option(
            "--tensorboard/--no-tensorboard",
            help="Also write each run's metrics as TensorBoard event files in its tb/ folder "
            "(pip install 'benchsuite\\[tensorboard]')",
        ),
    ] = None,
    out: Annotated[str | None, typer.Option(help="Results root (default results/)")] = None,
    experiment: Annotated[str | None, typer.Option(help="Experiment folder name")] = None,
    set_: Annotated[
        list[str] | None,
        typer.Option("--set", help="KEY=VALUE config override (repeatable; algo.KEY for one)"),
    ] = None,
    preset: Annotated[str | None, typer.Option(help="Algorithm preset")] = None,
    workers: Annotated[int | None, typer.Option(help="Parallel runs (default: core count)")] = None,
    exclusive: Annotated[
        bool, typer.Option("--exclusive", help="One run at a time (timings for publication)")
    ] = False,
    pin: Annotated[
        bool, typer.Option(help="Pin each worker to its own cores where they fit (local)")
    ] = True,
    threads_per_run: Annotated[
        int | None,
        typer.Option(help="Torch threads per run (default 1; capped at cores // workers)"),
    ] = None,
    retry_failed: Annotated[bool, typer.Option(help="Re-run runs that failed before")] = False,
    max_retries: Annotated[int, typer.Option(help="Retries of a run failing in this call")] = 0,
    run_timeout: Annotated[
        float | None, typer.Option(help="Kill a run after this many seconds (local)")
    ] = None,
    stop_after: Annotated[
        str | None,
        typer.Option(
            help="Stop the grid gracefully this long after it starts (2h30m, 90m, 45s): the "
            "running runs checkpoint, no new run starts; rerun to resume (a job's walltime)"
        ),
    ] = None,
    finish_by: Annotated[
        str | None,
        typer.Option(
            help="Start only the runs whose cost estimate (its high end x 1.25) says they end "
            "within this long of the start (2h30m, 90m), and stop the grid then as --stop-after "
            "does: no run is left half done when a working session or a job's walltime ends"
        ),
    ] = None,
    executor: Annotated[str, typer.Option(help="local | ray")] = "local",
    ray_address: Annotated[str | None, typer.Option(help="Ray cluster address")] = None,
    ray_cpus_per_run: Annotated[float, typer.Option(help="CPUs per Ray task")] = 1.0,
    dry_run: Annotated[
        bool,
        typer.Option(
            "--dry-run", help="Check everything and list the runs and what each would do; run none"
        ),
    ] = False,
    force: Annotated[
        bool,
        typer.Option(
            "--force",
            help="Run even a budget that never passes learning_starts (nothing would be trained)",
        ),
    ] = False,
    estimate: Annotated[
        bool,
        typer.Option(
            "--estimate/--no-estimate",
            envvar="BENCH_ESTIMATE",
            help="Print each cell's CPU-hours and the grid's wall-clock before it runs "
            "(env BENCH_ESTIMATE=0 turns it off)",
        ),
    ] = True,
    calibrate: Annotated[
        bool,
        typer.Option(
            "--calibrate/--no-calibrate",
            help="Measure a cell's step costs on this machine when no run recorded them here "
            "(seconds per cell, cached); --no-calibrate: from the closest recorded runs only",
        ),
    ] = True,
    recalibrate: Annotated[
        bool, typer.Option("--recalibrate", help="Measure every cell's step costs again")
    ] = False,
) -> None:
    """Run the grid algorithms x environments x seeds; skip finished runs, resume others."""
    from benchsuite.grid.experiment import build_experiment, expand, load_experiment_file

    if executor not in ("local", "ray"):
        raise UserError(f"--executor must be local or ray, got '{executor}'")
    if executor == "ray" and not ray_address:
        raise UserError("--executor ray needs --ray-address HOST:PORT of a running Ray head")
    if max_retries < 0:
        raise UserError(f"--max-retries must be >= 0, got {max_retries}")
    for flag, value, unit in (
        ("--ray-cpus-per-run", ray_cpus_per_run, "CPUs"),
        ("--run-timeout", run_timeout, "seconds"),
    ):
        if value is not None and not (math.isfinite(value) and value > 0):  # nan > 0 is False
            raise UserError(f"{flag} must be a positive number of {unit}, got {value}")
    if threads_per_run is not None and threads_per_run <= 0:
        raise UserError(f"--threads-per-run must be positive, got {threads_per_run}")
    stop_after_s = _duration_option("--stop-after", stop_after)
    finish_by_s = _duration_option("--finish-by", finish_by)
    if finish_by_s is not None and not estimate:
        raise UserError("--finish-by plans with the cost estimate: drop --no-estimate "
                        "(or BENCH_ESTIMATE=0)")
    if finish_by_s is not None:  # the grid stops at the same time, whichever comes first
        stop_after_s = finish_by_s if stop_after_s is None else min(stop_after_s, finish_by_s)
    file_fields = load_experiment_file(experiment_file) if experiment_file else {}
    assignments = dict(parse_assignment(item) for item in set_ or [])
    cli_fields: dict[str, Any] = dict(
        algo=_csv(algo),
        env=_csv(env),
        seeds=seeds,
        seed_list=_int_csv(seed_list),
        steps=steps,
        eval_every=eval_every,
        eval_episodes=eval_episodes,
        checkpoint_every=checkpoint_every,
        keep_checkpoints=keep_checkpoints,
        tensorboard=tensorboard,
        out=out,
        experiment=experiment,
        preset=preset,
        workers=workers,
        exclusive=exclusive or None,
        set=assignments,
    )
    exp = build_experiment(file_fields, cli_fields)
    specs = expand(exp)
    check_writable("--out", Path(exp.out), [spec.run_dir for spec in specs])
    notes = _setup_warnings(specs, force)
    from benchsuite.grid.cost import EstimateOptions

    costing = EstimateOptions(estimate, calibrate, recalibrate, threads_per_run)
    if dry_run:
        workers = 1 if exp.exclusive else exp.workers or os.cpu_count() or 1
        raise typer.Exit(_dry_run(specs, retry_failed, costing, workers, finish_by_s))
    shared: dict[str, Any] = dict(
        max_retries=max_retries, exclusive=exp.exclusive, stop_after_s=stop_after_s, notes=notes
    )
    runner: Executor
    if executor == "ray":
        from benchsuite.grid.executors.ray_executor import RayExecutor, _import_ray

        _import_ray()
        runner = RayExecutor(address=ray_address or "", cpus_per_run=ray_cpus_per_run, **shared)
    else:
        from benchsuite.grid.executors.local import LocalExecutor

        workers = 1 if exp.exclusive else exp.workers or os.cpu_count() or 1
        runner = LocalExecutor(
            workers=min(workers, len(specs)),
            run_timeout_s=run_timeout,
            threads=threads_per_run,
            pin=pin,
            **shared,
        )
    raise typer.Exit(_run_grid(specs, runner, retry_failed, costing, finish_by_s))


def _duration_option(flag: str, value: str | None) -> float | None:
    """Seconds of a duration option (``2h30m``, ``90m``, ``45s``, ``3600``); None when not given."""
    from benchsuite.run.stopping import parse_duration

    if value is None:
        return None
    seconds = parse_duration(value)
    if seconds is None:
        raise UserError(
            f"{flag} expects a positive duration such as 2h30m, 90m, 45s or 3600 (seconds), "
            f"got '{value}'"
        )
    return seconds


def _setup_warnings(specs: list, force: bool) -> dict[str, list[str]]:
    """Refuse a budget that never passes learning_starts (unless ``force``); print a warning
    for each shared setting the arms differ in. Returns, per run id, the warnings to record in
    the run's notes."""
    from benchsuite.grid.checks import budget_message, budget_problems, unshared_settings

    warnings = unshared_settings(specs)
    problems = budget_problems(specs)
    if problems and not force:
        raise UserError(budget_message(specs, problems))
    if problems:
        concerned = [s.run_id for s in specs if (s.env_id, s.algo) in problems]
        warnings[budget_message(specs, problems, forced=True)] = concerned
    notes: dict[str, list[str]] = {}
    for line, run_ids in warnings.items():
        err_console.print(f"[yellow]warning:[/yellow] {escape(line)}", highlight=False)
        for run_id in run_ids:
            notes.setdefault(run_id, []).append(line)
    return notes


def _dry_run(
    specs: list, retry_failed: bool, costing: Any, workers: int, finish_by_s: float | None = None
) -> int:
    """List each run of the checked grid with what ``bench run`` would do to it, and what the
    runs it would run or resume cost (``costing``, on ``workers``); write nothing."""
    from benchsuite.grid import ledger
    from benchsuite.grid.executors.base import fair_order
    from benchsuite.store.results import last_recorded_step

    table = Table(title=f"{len(specs)} runs (dry run: nothing is run or written)")
    for column in ("run", "state", "would", "steps", "folder"):
        table.add_column(column, overflow="fold")
    counts = {"run": 0, "resume": 0, "skip": 0}
    todo = []
    for p in ledger.plan(specs):
        state, action, detail = _planned_action(p, retry_failed)
        counts[action] += 1
        todo += [p.spec] if action != "skip" else []
        would = f"{action} ({detail})" if detail else action
        table.add_row(p.spec.label, state, would, f"{p.spec.steps:,}", str(p.spec.run_dir))
    console.print(table)
    console.print(
        f"{len(specs)} runs: {counts['run']} would run, {counts['resume']} resume, "
        f"{counts['skip']} be skipped",
        markup=False,
        highlight=False,
    )
    planned = [(s, last_recorded_step(s.run_dir)) for s in fair_order(todo)]
    concurrent = min(workers, len(todo))
    estimate = _print_estimate(planned, concurrent, costing)
    if finish_by_s is not None and todo:
        _finish_by([s for s, _ in planned], estimate, concurrent, finish_by_s)
    return 0


def _finish_by(todo: list, estimate: Any, concurrent: int, finish_by_s: float) -> list:
    """The runs of ``todo`` that ``--finish-by`` starts (:func:`benchsuite.grid.cost.finish_plan`
    on ``concurrent`` workers); says which it leaves for a later call, and why."""
    from benchsuite.grid.cost import finish_plan
    from benchsuite.grid.eta import format_duration

    if estimate is None:
        return []
    plan = finish_plan(todo, estimate, concurrent, finish_by_s)
    within = format_duration(finish_by_s)
    for spec, why in plan.left:
        err_console.print(f"--finish-by {within}: not starting {spec.label}: {why}",
                          markup=False, highlight=False)
    console.print(f"--finish-by {within}: {len(plan.start)} of {len(todo)} runs fit and start; "
                  f"{len(plan.left)} left for a later call", markup=False, highlight=False)
    return plan.start


def _print_estimate(planned: list, concurrent: int, costing: Any) -> Any:
    """The cost estimate of ``planned`` (run, step it starts from) on ``concurrent`` workers,
    printed; returns it (None when off: :mod:`benchsuite.grid.cost`)."""
    from benchsuite.grid.cost import estimate_and_print
    from benchsuite.grid.executors.local import threads_per_run

    threads = threads_per_run(concurrent, costing.threads)
    return estimate_and_print(planned, concurrent, threads, costing, console, err_console)


RUNNING_ELSEWHERE = "another process is running it"


def _planned_action(planned: Any, retry_failed: bool) -> tuple[str, str, str]:
    """(state, run | resume | skip, why) of one planned run, as ``bench run`` would treat it."""
    from benchsuite.store.results import RunState, last_recorded_step

    state, run_dir = planned.state, planned.spec.run_dir
    if state is RunState.RUNNING:
        return state.value, "skip", RUNNING_ELSEWHERE
    if state is RunState.INTERRUPTED:
        return state.value, "resume", f"recorded to step {last_recorded_step(run_dir):,}"
    if state is RunState.FAILED:
        return (state.value, "run", "again") if retry_failed else (
            state.value, "skip", "failed; --retry-failed reruns it")
    if state is RunState.DONE:
        return state.value, "skip", "done"
    return state.value, "run", ""


def _run_grid(
    specs: list, runner: Executor, retry_failed: bool, costing: Any,
    finish_by_s: float | None = None,
) -> int:
    """Plan ``specs``, hand what is left to do to ``runner``, say what became of it; the exit
    status: 0 all done (or skipped), 1 a run failed, 130 stopped before the end."""
    from benchsuite.grid import eta, ledger
    from benchsuite.grid.call_log import record_call
    from benchsuite.grid.executors.base import fair_order
    from benchsuite.grid.progress import ProgressView, note_line
    from benchsuite.run.buffer_memory import memory_warning
    from benchsuite.store.results import LOG_FILE, TO_RUN, RunState, last_recorded_step

    planned = ledger.plan(specs)
    todo = [
        p.spec
        for p in planned
        if p.state in TO_RUN or (p.state is RunState.FAILED and retry_failed)
    ]
    done = sum(p.state is RunState.DONE for p in planned)
    failed_skipped = sum(p.state is RunState.FAILED and not retry_failed for p in planned)
    resumed = sum(p.state is RunState.INTERRUPTED for p in planned)
    running = [p.spec for p in planned if p.state is RunState.RUNNING]
    console.print(
        f"{len(specs)} runs: {len(todo)} to run ({resumed} resuming), {done} already done"
        + (f", {failed_skipped} failed before (use --retry-failed)" if failed_skipped else "")
        + (f", {len(running)} running in another process" if running else "")
    )
    for spec in running:
        err_console.print(f"skipped {spec.label}: {RUNNING_ELSEWHERE}")
    if not todo:
        return 0
    concurrent = runner.concurrency(len(todo))
    warning = memory_warning(todo, concurrent)
    if warning:
        err_console.print(f"[yellow]warning:[/yellow] {escape(warning)}", highlight=False)
    todo = fair_order(todo)  # the order the executors start them in, shown as such
    planned = [(s, last_recorded_step(s.run_dir)) for s in todo]
    estimate = _print_estimate(planned, concurrent, costing)
    plans = estimate.plans if estimate is not None else {}
    if finish_by_s is not None:
        todo = _finish_by(todo, estimate, concurrent, finish_by_s)
        if not todo:
            return 0
    record_call(todo, sys.argv[1:], Path.cwd())  # so bench status can say how to resume
    view = ProgressView(todo, console, concurrent, notes_console=err_console, plans=plans)
    with view:
        for run_id, notes in runner.notes.items():  # printed before the start
            view.notes_shown[run_id] = len(notes)
        queues = eta.write_queue(todo, concurrent, view.since, plans)
        try:
            outcome = runner.run(todo, on_tick=view.tick)
        finally:
            for path in queues:
                path.unlink(missing_ok=True)
    if runner.deadline_reached:
        after = eta.format_duration(runner.stop_after_s)
        console.print(f"--stop-after: the grid was stopped after {after}", markup=False)
    for spec in outcome.by_state(RunState.FAILED):
        message = escape(f"{spec.label}: {outcome.summaries[spec.run_id].failure}")
        err_console.print(
            f"[red]failed[/red] {message} (see {spec.run_dir / LOG_FILE})", highlight=False
        )
    for spec in outcome.specs.values():  # the notes the live view had not printed yet
        for note in view.unshown_notes(spec.run_id, outcome.summaries[spec.run_id].notes):
            err_console.print(note_line(spec.label, note), highlight=False)
    for spec in outcome.locked:  # taken by another process since the plan was made
        err_console.print(f"skipped {spec.label}: {RUNNING_ELSEWHERE}")
    n_failed = len(outcome.by_state(RunState.FAILED))
    n_interrupted = len(outcome.by_state(RunState.INTERRUPTED))
    n_not_started = len(outcome.not_started)
    n_stopped = n_interrupted + n_not_started
    console.print(
        f"{len(outcome.by_state(RunState.DONE))} of {len(todo)} runs finished"
        + (f", {n_failed} failed" if n_failed else "")
        + (f", {n_interrupted} interrupted" if n_interrupted else "")
        + (f", {n_not_started} not started" if n_not_started else "")
        + (" (rerun the same command to continue)" if n_stopped else "")
    )
    if n_stopped:
        return 130
    return 1 if n_failed else 0


@app.command()
def status(
    results: Annotated[Path, typer.Argument(help="Results folder")] = Path("results"),
    state: Annotated[
        str | None,
        typer.Option(
            help="List only runs in these states, comma-separated (done, running, interrupted, "
            "failed, queued); the counts still cover every run"
        ),
    ] = None,
) -> None:
    """Every run under RESULTS by state: done, running, interrupted, failed (with cause),
    progress bars and ETAs, and the runs queued by a live ``bench run``."""
    from benchsuite.grid import eta
    from benchsuite.grid.progress import grid_line
    from benchsuite.grid.status import LISTED, collect, counts
    from benchsuite.store.results import RunState

    shown = set(LISTED)
    if state is not None:
        asked = _csv(state) or []
        unknown = sorted(set(asked) - {s.value for s in LISTED})
        valid = ", ".join(s.value for s in LISTED)
        if unknown or not asked:
            problem = f"unknown state(s) {unknown}" if unknown else "no state named"
            raise UserError(f"--state {state!r}: {problem}; valid: {valid}")
        shown = {RunState(a) for a in asked}
    check_readable("results folder", results)
    states = collect(results)
    if not states:
        raise UserError(f"No runs under {results} (no config.yaml found)")
    queues = eta.read_queues(results)
    # A run a live grid holds has its queue entry's phase costs (bench run's estimate).
    queued = {d.resolve(): p for q in queues for d, p in zip(q.dirs, q.progress, strict=True)}
    progress = [
        replace(eta.run_progress(s.run_dir), plan=queued[s.run_dir.resolve()].plan)
        if s.run_dir.resolve() in queued
        else eta.run_progress(s.run_dir)
        for s in states
    ]
    known = [*progress, *(p for q in queues for p in q.progress)]  # rates to estimate from
    only = "" if state is None else f" (only {', '.join(s.value for s in LISTED if s in shown)})"
    table = Table(title=f"runs under {results}{only}")
    # On a narrow terminal the run's label folds onto more lines rather than losing its end
    # (which names the algorithm and seed); the short columns keep their width.
    table.add_column("run", overflow="fold", min_width=16)
    for column in ("state", "progress", "steps", "ETA"):
        table.add_column(column, no_wrap=True)
    table.add_column("cause", overflow="fold")
    for s, p in zip(states, progress, strict=True):
        if s.state not in shown:
            continue
        running = s.state is RunState.RUNNING
        left = eta.format_duration(eta.seconds_left(p, known)) if running else ""
        bar = Text(eta.text_bar(s.step / s.steps if s.steps else 0.0, width=10))
        table.add_row(s.label, s.state.value, bar, f"{s.step:,}/{s.steps:,}", left, s.cause)
    listed = {s.run_dir.resolve() for s in states}
    for queue in queues:
        ends = eta.finish_times(queue.progress, queue.workers)
        for p, folder, end in zip(queue.progress, queue.dirs, ends, strict=True):
            queued = p.state is RunState.QUEUED and RunState.QUEUED in shown
            if queued and folder.resolve() not in listed:
                bar = Text(eta.text_bar(p.fraction, width=10))
                steps, left = f"{p.step:,}/{p.steps:,}", eta.format_duration(end)
                table.add_row(p.label, RunState.QUEUED.value, bar, steps, left)
    console.print(table)
    console.print(", ".join(f"{n} {state}" for state, n in counts(states).items()))
    held = {d.resolve() for q in queues for d in q.dirs}  # a live grid will resume these
    _print_resume_calls([s for s in states if s.run_dir.resolve() not in held])
    for queue in queues:
        grid = eta.grid_progress(queue.progress, queue.workers)
        several = sum(q.folder == queue.folder for q in queues) > 1
        name = f"{queue.folder} (bench run {queue.pid})" if several else f"{queue.folder}"
        line = f"{name}: {grid_line(grid, queue.workers)}"
        console.print(line, markup=False, highlight=False)


def _print_resume_calls(states: list) -> None:
    """The recorded ``bench run`` calls that resume the interrupted runs and retry the failed
    ones of ``states`` (:mod:`benchsuite.grid.call_log`), one line per call. The caller leaves out
    the runs a live ``bench run`` has queued: it will resume them itself."""
    from benchsuite.grid.call_log import resume_calls
    from benchsuite.store.results import RunState

    for state, verb, extra in (
        (RunState.INTERRUPTED, "resume", ()),
        (RunState.FAILED, "retry", ("--retry-failed",)),
    ):
        runs = [(s.run_dir, s.run_id) for s in states if s.state is state]
        for call, dirs in resume_calls(runs).items():
            flags = [f for f in extra if f not in call.argv]
            console.print(
                f"to {verb} {len(dirs)} {state.value} run(s): {call.shell(flags)}",
                markup=False,
                highlight=False,
                soft_wrap=True,
            )


@app.command()
def stop(
    results: Annotated[Path, typer.Argument(help="Results folder")] = Path("results"),
    algo: Annotated[str | None, typer.Option(help="Only these algorithms, comma-separated")] = None,
    env: Annotated[str | None, typer.Option(help="Only these env ids, comma-separated")] = None,
    seed: Annotated[str | None, typer.Option(help="Only these seeds, comma-separated")] = None,
    wait: Annotated[
        bool, typer.Option(help="Return once the runs have checkpointed and stopped")
    ] = False,
) -> None:
    """Ask the runs running under RESULTS (from any shell, any machine sharing the folder) to
    checkpoint at their next chunk end and stop; their ``bench run`` starts no new run. The
    same ``bench run`` resumes them. Exits 1 when no running run matched."""
    from benchsuite.grid.status import run_state
    from benchsuite.run.stopping import stop_running_runs
    from benchsuite.store.lock import is_locked

    check_readable("results folder", results)
    seeds = _int_csv(seed, "--seed")
    asked = stop_running_runs(results, _csv(algo), _csv(env), seeds)
    if not asked:
        console.print(f"No running run under {results} matches: nothing to stop",
                      markup=False, highlight=False)
        raise typer.Exit(1)
    lines = [f"asked {len(asked)} running run(s) to checkpoint and stop at their next chunk "
             "end (at most 1,000 steps); their bench run starts no new run:"]
    lines += [f"  {run_state(d).label}" for d in asked]
    console.print("\n".join(lines), markup=False, highlight=False)
    if not wait:
        return
    while any(is_locked(d) for d in asked):
        time.sleep(1.0)
    for d in asked:
        row = run_state(d)
        console.print(f"  {row.label}: {row.state.value} at step {row.step:,}",
                      markup=False, highlight=False)


@app.command()
def export(
    results: Annotated[Path, typer.Argument(help="Results folder to export from")],
    dest: Annotated[Path, typer.Argument(help="Folder to copy the done runs into")],
    policy: Annotated[bool, typer.Option(help="Also copy each run's final policy/")] = False,
    tensorboard: Annotated[bool, typer.Option(help="Also copy each run's tb/ events")] = False,
) -> None:
    """Copy the done runs under RESULTS to DEST (same relative paths) without checkpoints,
    locks or live status: what a report reads, to commit or share. Nothing is overwritten."""
    from benchsuite.store.export import export_runs

    check_readable("results folder", results)
    check_writable("DEST", dest)
    outcome = export_runs(results, dest, policy=policy, tensorboard=tensorboard)
    lines = [f"exported {len(outcome.copied)} done run(s) to {dest}; "
             f"{len(outcome.already_there)} already there"]
    if outcome.not_done:
        lines.append(f"{len(outcome.not_done)} not done, not exported:")
        lines += [f"  {rel} ({state})" for rel, state in outcome.not_done]
    console.print("\n".join(lines), markup=False, highlight=False)


@app.command("list")
def list_() -> None:
    """Registered algorithms (presets, capabilities) and environments."""
    table = Table(title="Algorithms")
    for column in ("name", "description", "presets", "actions", "goal/HER", "ensemble"):
        table.add_column(column)
    for name, plugin in registry.algorithms().items():
        caps = plugin.capabilities
        table.add_row(
            name,
            plugin.description,
            ", ".join(plugin.presets) or "-",
            ",".join(caps.action_spaces),
            "yes" if caps.goal_conditioned else "no",
            "yes" if caps.ensemble else "no",
        )
    console.print(table)
    envs = Table(title="Environments")
    for column in ("id", "family", "version", "plugin"):
        envs.add_column(column)
    for plugin in registry.env_plugins():
        for env_id in plugin.listed_ids():
            task_family, version = _family_and_version(plugin, env_id)
            envs.add_row(env_id, task_family, version, plugin.name)
    console.print(envs)
    console.print(
        "An environment runs with an algorithm whose actions column names its action space "
        "(box: continuous). Any other registered Gymnasium id works too (generic adapter) on "
        "the same terms; bench run refuses the rest (exit 2): CartPole-v1 (discrete) with a "
        "box-only algorithm.",
        markup=False,
        highlight=False,
    )
    for name, reason in registry.BROKEN.items():
        err_console.print(
            f"[yellow]plugin {name} failed to load:[/yellow] {reason}", highlight=False
        )


def _family_and_version(plugin: Any, env_id: str) -> tuple[str, str]:
    try:
        info = plugin.info(env_id)
    except Exception as exc:  # noqa: BLE001 - a missing optional dependency must not hide the list
        hint = plugin.requirement_hint or type(exc).__name__
        return f"unavailable ({hint})", "-"
    return info.family, info.version or "-"


@app.command()
def show(
    algo: Annotated[str, typer.Argument(help="Algorithm name, or a variant of --experiment")],
    env: Annotated[str | None, typer.Option(help="Resolve for this environment id")] = None,
    preset: Annotated[str | None, typer.Option(help="Apply this preset")] = None,
    experiment: Annotated[
        Path | None,
        typer.Option(help="Resolve ALGO as this experiment file's runs get it (its variants)"),
    ] = None,
) -> None:
    """Print the resolved default config of ALGO as YAML (with each key's help)."""
    if experiment is not None:
        _show_variant(algo, experiment, env, preset)
        return
    plugin = registry.algorithm(algo)
    config = plugin.resolve_config(env or "", preset) if env or preset else plugin.config_cls()
    _print_config(plugin, to_dict(config))


def _print_config(plugin: Any, config: dict[str, Any], header: list[str] | None = None) -> None:
    """The config as YAML after the plugin's line, its presets and ``header``; each key's help."""
    helps = field_help(plugin.config_cls)
    text = yaml.safe_dump(config, sort_keys=False)
    console.print(f"# {plugin.name}: {plugin.description}", markup=False, highlight=False)
    if plugin.presets:
        console.print(f"# presets: {', '.join(plugin.presets)}", markup=False, highlight=False)
    for line in header or []:
        console.print(f"# {line}", markup=False, highlight=False)
    console.print(text, markup=False, highlight=False)
    console.print("# keys:", markup=False, highlight=False)
    for key, help_text in helps.items():
        console.print(f"#   {key}: {help_text}", markup=False, highlight=False)


def _show_variant(name: str, path: Path, env: str | None, preset: str | None) -> None:
    """``bench show NAME --experiment FILE``: the config a run of variant NAME gets (the first
    environment of the file unless ``--env``), and what its preset and variant block change
    against the plugin's defaults for that environment."""
    from benchsuite.grid.experiment import build_experiment, expand, load_experiment_file

    if preset is not None:
        raise UserError("--preset and --experiment: the experiment's variant names its preset")
    fields = load_experiment_file(path)
    cli = {"algo": [name], "env": [env] if env else None}
    runs = expand(build_experiment(fields, cli))
    if not runs:
        raise UserError(f"{path}: no run of '{name}'")
    run = runs[0]
    plugin = registry.algorithm(run.plugin)
    defaults = to_dict(plugin.resolve_config(run.env_id, None))
    changed = [
        f"  {key}: {defaults_value} -> {value}"
        for key, (defaults_value, value) in _differences(defaults, run.config).items()
    ]
    header = [
        f"variant {name} of {path} on {run.env_id}: plugin {run.plugin}, preset {run.preset}",
        "changed from the plugin's defaults for this environment:" if changed else "no change",
        *changed,
    ]
    _print_config(plugin, run.config, header)


def _differences(before: dict[str, Any], after: dict[str, Any], prefix: str = "") -> dict:
    """``{dotted key: (before, after)}`` of the keys whose values differ (nested sections)."""
    out: dict[str, tuple[Any, Any]] = {}
    for key, value in after.items():
        old = before.get(key)
        if isinstance(value, dict) and isinstance(old, dict):
            out |= _differences(old, value, f"{prefix}{key}.")
        elif value != old:
            out[f"{prefix}{key}"] = (old, value)
    return out


@app.command()
def report(
    results: Annotated[Path, typer.Argument(help="Results folder")] = Path("results"),
    format: Annotated[str, typer.Option(help="md | csv | latex | html")] = "md",  # noqa: A002
    final: Annotated[str, typer.Option(help="last | best | lastK")] = "lastK",
    last_k: Annotated[int, typer.Option(help="K for --final lastK")] = 3,
    out: Annotated[Path | None, typer.Option(help="Output folder")] = None,
    pair: Annotated[list[str] | None, typer.Option(help="A:B probability of improvement")] = None,
    figures: Annotated[bool, typer.Option(help="Draw figures")] = True,
    paper: Annotated[
        bool, typer.Option(help="Add the AEAP paper's Table 2 (1M steps) beside ours")
    ] = False,
    clock: Annotated[
        str, typer.Option(help="Training time in wall | cpu seconds (efficiency, Fig. 7)")
    ] = "wall",
) -> None:
    """Tables and figures from a results folder."""
    from benchsuite.report.command import report_command

    # --format, --final, --last-k and --clock are checked by report_command (exit 2).
    pairs = []
    for item in pair or []:
        a, sep, b = item.partition(":")
        if not sep or not a or not b:
            raise UserError(f"--pair expects A:B, got '{item}'")
        pairs.append((a, b))
    code = report_command(
        results,
        fmt=format,
        final=final,
        last_k=last_k,
        out=out,
        pairs=pairs or None,
        figures=figures,
        console=console,
        paper=paper,
        clock=clock,
    )
    raise typer.Exit(code)


@app.command()
def evaluate(
    run_dir: Annotated[Path, typer.Argument(help="One run's folder (holding config.yaml)")],
    episodes: Annotated[
        int | None, typer.Option(help="Episodes (default: the run's eval_episodes)")
    ] = None,
    first_seed: Annotated[
        int | None,
        typer.Option(
            help="Reset seed of the first episode, episode k gets first+k (default: those of "
            "the last evaluation the loaded weights had)"
        ),
    ] = None,
    checkpoint: Annotated[
        bool,
        typer.Option(
            "--checkpoint", help="Load the run's last training checkpoint, not its final policy"
        ),
    ] = False,
    video: Annotated[
        Path | None,
        typer.Option(
            help="Write one episode as a video (.gif, or .mp4 with imageio-ffmpeg); MuJoCo "
            "tasks, rendering off-screen with MUJOCO_GL=egl or osmesa"
        ),
    ] = None,
    json_: Annotated[
        bool, typer.Option("--json", help="Print the result as one JSON object")
    ] = False,
) -> None:
    """Evaluate a run's trained policy again: rebuild its agent from config.yaml, load its
    final policy (or --checkpoint its last checkpoint) and run deterministic episodes with the
    run's evaluation protocol; print return (and success rate on goal tasks)."""
    import json

    from benchsuite.run.evaluate import evaluate_run

    done = evaluate_run(run_dir, episodes, first_seed, checkpoint, video)
    for note in done.notes:
        err_console.print(f"[yellow]note:[/yellow] {escape(note)}", highlight=False)
    if json_:
        console.print(json.dumps(done.to_json()), markup=False, highlight=False, soft_wrap=True)
        return
    returns = done.result.returns
    metrics = done.result.metrics()
    last = done.first_seed + done.episodes - 1
    lines = [
        f"{done.run}: {done.source}, trained {done.step:,} steps ({run_dir})",
        f"{done.episodes} deterministic episodes, evaluation seeds {done.first_seed}..{last}",
        f"return {metrics['eval_return_mean']:.4f} ± {metrics['eval_return_std']:.4f} "
        f"(min {min(returns):.4f}, max {max(returns):.4f})",
    ]
    if done.result.successes is not None:
        lines.append(f"success rate {metrics['eval_success_rate']:.4f}")
    recorded = done.recorded
    if recorded is not None:
        value = recorded.get("eval_return_mean")
        same = "the same" if value == metrics["eval_return_mean"] else (
            f"differs by {metrics['eval_return_mean'] - (value or float('nan')):.3g}")
        lines.append(f"the run recorded {value:.4f} for these episodes at step "
                     f"{recorded.get('step', 0):,}: {same}")
    if video is not None:
        lines.append(f"video of the episode with seed {done.first_seed}: {video}")
    console.print("\n".join(lines), markup=False, highlight=False)


def main() -> None:
    """Console-script entry point: UserError -> message on stderr, exit status 2."""
    try:
        app()
    except UserError as exc:
        err_console.print(f"[bold red]error:[/bold red] {escape(str(exc))}", highlight=False)
        sys.exit(2)
