"""Errors with a meaning for the user: bad input exits with status 2 and writes nothing."""

from __future__ import annotations

import difflib
from collections.abc import Iterable


class UserError(Exception):
    """Bad input from the user (CLI option, YAML file, unfit algorithm/env pair).

    The CLI prints the message and exits with status 2, before any run starts.
    """


class NonFiniteLossError(RuntimeError):
    """A training loss became NaN or infinite; the run is stopped and marked failed."""


def unknown_name_error(kind: str, name: str, known: Iterable[str]) -> UserError:
    """A UserError for an unknown name, listing what exists and the closest match."""
    known = sorted(known)
    close = difflib.get_close_matches(name, known, n=1, cutoff=0.5)
    hint = f" Did you mean '{close[0]}'?" if close else ""
    listing = ", ".join(known) if len(known) <= 40 else ", ".join(known[:40]) + ", ..."
    return UserError(f"Unknown {kind} '{name}'.{hint} Known: {listing}")
