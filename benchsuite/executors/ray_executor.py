"""The Ray executor: the same run function as Ray tasks on an existing cluster.

Results go to ``--out`` as usual, which must be storage shared by every node. Ray is an
optional extra (``pip install 'benchsuite[ray]'``). Ctrl-C asks every running run to
checkpoint and stop through its ``stop.request`` file (visible to remote workers on the
shared storage); a second Ctrl-C cancels the tasks at once.
"""

from __future__ import annotations

import signal
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from benchsuite.errors import UserError
from benchsuite.executors.base import GridOutcome, final_summary, record_dead_run, should_retry
from benchsuite.results import RunSpec
from benchsuite.stopping import request_stop

INSTALL_HINT = "The Ray executor needs Ray: pip install 'benchsuite[ray]' (or pip install ray)"


def _import_ray() -> Any:
    try:
        import ray
    except ImportError:
        raise UserError(INSTALL_HINT) from None
    return ray


def _run_task(spec: RunSpec, threads: int) -> dict[str, Any]:
    from benchsuite import harness

    return harness.execute(spec, threads)


@dataclass
class RayExecutor:
    """Submits one Ray task per run (``cpus_per_run`` CPUs each) and waits for them."""

    address: str
    cpus_per_run: float = 1.0
    max_retries: int = 0
    poll_s: float = 0.5
    stopping: int = 0

    def run(self, specs: list[RunSpec], on_tick: Callable[[], None] = lambda: None) -> GridOutcome:
        ray = _import_ray()
        try:
            ray.init(address=self.address, log_to_driver=False, ignore_reinit_error=True)
        except (ConnectionError, ValueError, RuntimeError) as exc:
            raise UserError(f"Cannot connect to the Ray cluster at {self.address}: {exc}") from exc
        task = ray.remote(num_cpus=self.cpus_per_run, max_retries=0)(_run_task)
        threads = max(1, int(self.cpus_per_run))
        pending = {task.remote(spec, threads): (spec, 0) for spec in specs}
        outcome = GridOutcome()
        previous = signal.signal(signal.SIGINT, lambda *_: self._on_signal(ray, pending))
        try:
            while pending:
                done, _ = ray.wait(list(pending), num_returns=1, timeout=self.poll_s)
                for ref in done:
                    spec, attempt = pending.pop(ref)
                    summary = self._result(ray, ref, spec)
                    if should_retry(summary, attempt, self.max_retries, self.stopping):
                        pending[task.remote(spec, threads)] = (spec, attempt + 1)
                        continue
                    outcome.add(spec, summary)
                on_tick()
        finally:
            signal.signal(signal.SIGINT, previous)
            ray.shutdown()
        on_tick()
        return outcome

    def _on_signal(self, ray: Any, pending: dict) -> None:
        self.stopping += 1
        for ref, (spec, _) in pending.items():
            if self.stopping == 1:
                request_stop(spec.run_dir)
            else:
                ray.cancel(ref, force=True)

    def _result(self, ray: Any, ref: Any, spec: RunSpec) -> dict[str, Any]:
        try:
            return ray.get(ref)
        except ray.exceptions.TaskCancelledError:
            record_dead_run(spec, "interrupted", "cancelled (second Ctrl-C)")
        except ray.exceptions.RayError as exc:
            record_dead_run(spec, "killed", f"Ray task died: {type(exc).__name__}: {exc}")
        return final_summary(spec)
