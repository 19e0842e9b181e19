"""The local executor: one spawned process per run, at most ``workers`` at once.

Each run gets its own process, so a crash, a NaN or a kill in one never touches the others;
a process that dies without writing ``summary.json`` is recorded as killed.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import time
from collections.abc import Callable
from typing import Any

from benchsuite.results import SUMMARY_FILE, RunSpec, read_json, write_json


def threads_per_run(workers: int, cores: int | None = None) -> int:
    """Torch intra-op threads per run so that workers x threads <= cores."""
    cores = cores or os.cpu_count() or 1
    return max(1, cores // max(1, workers))


def _child(spec: RunSpec, threads: int) -> None:
    from benchsuite import harness

    harness.execute(spec, threads)


def _record_killed(spec: RunSpec, exitcode: int | None) -> None:
    if read_json(spec.run_dir / SUMMARY_FILE) is not None:
        return
    write_json(
        spec.run_dir / SUMMARY_FILE,
        {
            "run_id": spec.run_id,
            "status": "failed",
            "failure": {"kind": "killed", "message": f"process exited with code {exitcode}"},
        },
    )


def run_local(
    specs: list[RunSpec],
    workers: int,
    on_tick: Callable[[], None] = lambda: None,
    poll_s: float = 0.5,
) -> dict[str, dict[str, Any]]:
    """Run every spec; return ``{run_id: summary}``. ``on_tick`` refreshes a progress view."""
    ctx = mp.get_context("spawn")
    threads = threads_per_run(workers)
    pending = list(specs)
    running: dict[str, tuple[RunSpec, Any]] = {}
    results: dict[str, dict[str, Any]] = {}
    while pending or running:
        while pending and len(running) < workers:
            spec = pending.pop(0)
            proc = ctx.Process(target=_child, args=(spec, threads), name=spec.label)
            proc.start()
            running[spec.run_id] = (spec, proc)
        for run_id, (spec, proc) in list(running.items()):
            if proc.exitcode is None:
                continue
            proc.join()
            if proc.exitcode != 0:
                _record_killed(spec, proc.exitcode)
            results[run_id] = read_json(spec.run_dir / SUMMARY_FILE) or {}
            del running[run_id]
        on_tick()
        if running:
            time.sleep(poll_s)
    on_tick()
    return results
