"""Which runs of a grid are new, finished, failed or interrupted, read from their folders."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from benchsuite.errors import UserError
from benchsuite.results import RunSpec, RunState, ended_state, read_config, read_summary
from benchsuite.stopping import STOP_FILE


@dataclass(frozen=True)
class PlannedRun:
    spec: RunSpec
    state: RunState
    """NEW, DONE, FAILED or INTERRUPTED (started, never finished: resumable)."""


def state_of(spec: RunSpec) -> RunState:
    """The state of ``spec``'s folder; UserError if it holds another run or a malformed file
    (a ResultsFileError naming it: resuming over it could lose a finished run's data)."""
    run_dir: Path = spec.run_dir
    # A folder holding only a stop request is a run that never started (a Ray task still
    # queued when its grid was stopped: stopping.request_stop makes the folder).
    if not run_dir.exists() or not any(p.name != STOP_FILE for p in run_dir.iterdir()):
        return RunState.NEW
    config = read_config(run_dir)
    if config is None or config.get("run_id") != spec.run_id:
        found = "files without config.yaml" if config is None else f"run {config.get('run_id')}"
        raise UserError(
            f"{run_dir} already holds {found}, not run {spec.run_id} (a different config, "
            "budget or evaluation protocol). Refusing to overwrite it: choose another "
            "--experiment or --out, or move that folder away."
        )
    return ended_state(read_summary(run_dir))


def plan(runs: list[RunSpec]) -> list[PlannedRun]:
    """The state of every run (raises before anything is written on a conflict)."""
    return [PlannedRun(spec, state_of(spec)) for spec in runs]
