"""A live view of a grid while it runs, read from each run's ``status.json``.

Reading files (not messages from workers) keeps the view the same for every executor.
"""

from __future__ import annotations

from rich.console import Console
from rich.live import Live
from rich.table import Table

from benchsuite.results import STATUS_FILE, RunSpec, read_json


def status_table(specs: list[RunSpec]) -> Table:
    table = Table(title="bench run", expand=False)
    for column in ("run", "state", "steps", "steps/s", "last eval return"):
        table.add_column(column, justify="right" if column != "run" else "left")
    for spec in specs:
        status = read_json(spec.run_dir / STATUS_FILE) or {}
        sps = status.get("sps")
        ret = status.get("eval_return_mean")
        table.add_row(
            spec.label,
            status.get("state", "queued"),
            f"{status.get('step', 0):,}/{spec.steps:,}",
            f"{sps:,.0f}" if isinstance(sps, (int, float)) else "-",
            f"{ret:.2f}" if isinstance(ret, (int, float)) else "-",
        )
    return table


class ProgressView:
    """A rich Live table on a terminal; one line per finished run elsewhere (CI logs)."""

    def __init__(self, specs: list[RunSpec], console: Console) -> None:
        self.specs = specs
        self.console = console
        self.live: Live | None = None
        self.reported: set[str] = set()

    def __enter__(self) -> ProgressView:
        if self.console.is_terminal:
            self.live = Live(status_table(self.specs), console=self.console, auto_refresh=False)
            self.live.__enter__()
        return self

    def tick(self) -> None:
        if self.live is not None:
            self.live.update(status_table(self.specs), refresh=True)
            return
        for spec in self.specs:
            status = read_json(spec.run_dir / STATUS_FILE) or {}
            if spec.run_id in self.reported or status.get("state") not in ("done", "failed"):
                continue
            self.reported.add(spec.run_id)
            ret = status.get("eval_return_mean")
            self.console.print(
                f"{status['state']:>6}  {spec.label}  step {status.get('step')}"
                + (f"  return {ret:.2f}" if isinstance(ret, (int, float)) else "")
            )

    def __exit__(self, *exc: object) -> None:
        if self.live is not None:
            self.live.__exit__(None, None, None)
