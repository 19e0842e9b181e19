"""`bench report`: tables and figures from a results folder, with honest statistics.

Reads only the files the harness writes (config.yaml, metrics.jsonl, events.jsonl,
summary.json), so it works on runs from any executor and on partial or failed runs.
Modules: loader (read runs), dataset (group them), stats (estimators), align (common step
grid), tables (plain-data tables), render (md/csv/latex/html/rich), figures (matplotlib),
command (the entry point).
"""

from benchsuite.report.command import report_command

__all__ = ["report_command"]
