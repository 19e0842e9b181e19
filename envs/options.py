"""An :class:`EnvPlugin` that also checks the *values* of its env options before any run.

The core's :meth:`EnvPlugin.resolve_options` rejects unknown keys; the families here also
reject values of the wrong type (``diversity_pca: "yes"``) at the same moment, so bad input
is refused before the grid starts rather than failing inside each run.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from benchsuite import EnvPlugin


def _accept(options: Mapping[str, Any]) -> None:
    """The default check: every value is fine."""


@dataclass(frozen=True)
class CheckedEnvPlugin(EnvPlugin):
    """An EnvPlugin whose ``check_options`` runs on the resolved options (UserError if bad)."""

    check_options: Callable[[Mapping[str, Any]], None] = _accept

    def resolve_options(self, options: Mapping[str, Any]) -> dict[str, Any]:
        resolved = super().resolve_options(options)
        self.check_options(resolved)
        return resolved
