"""The report's column label of a run, restated from docs/report.md for tests that check the
report against run files (independent of ``benchsuite.report.dataset.method_label``)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any


def report_label(config: Mapping[str, Any]) -> str:
    """``algo``, with ``[preset]`` when a preset ran under the plugin's own name; an
    experiment file's variant (``plugin`` differs from ``algo``) is its name alone."""
    algo, preset = config["algo"], config.get("preset")
    return f"{algo}[{preset}]" if preset and config.get("plugin", algo) == algo else algo
