"""Which runs of a grid are new, finished, failed or interrupted, read from their folders."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from benchsuite.errors import UserError
from benchsuite.results import SUMMARY_FILE, RunSpec, read_config, read_json

NEW, DONE, FAILED, INTERRUPTED = "new", "done", "failed", "interrupted"


@dataclass(frozen=True)
class PlannedRun:
    spec: RunSpec
    state: str
    """NEW, DONE, FAILED or INTERRUPTED (started, never finished: resumable)."""


def state_of(spec: RunSpec) -> str:
    """The ledger state of ``spec``'s folder; UserError if it holds anything else."""
    run_dir: Path = spec.run_dir
    if not run_dir.exists() or not any(run_dir.iterdir()):
        return NEW
    config = read_config(run_dir)
    if config is None or config.get("run_id") != spec.run_id:
        found = "files without config.yaml" if config is None else f"run {config.get('run_id')}"
        raise UserError(
            f"{run_dir} already holds {found}, not run {spec.run_id} (a different config, "
            "budget or evaluation protocol). Refusing to overwrite it: choose another "
            "--experiment or --out, or move that folder away."
        )
    summary = read_json(run_dir / SUMMARY_FILE)
    if summary is None:
        return INTERRUPTED
    return {"done": DONE, "failed": FAILED}.get(summary.get("status"), INTERRUPTED)


def plan(runs: list[RunSpec]) -> list[PlannedRun]:
    """The ledger state of every run (raises before anything is written on a conflict)."""
    return [PlannedRun(spec, state_of(spec)) for spec in runs]
