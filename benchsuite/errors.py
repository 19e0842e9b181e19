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


class RunWarning(UserWarning):
    """What a plugin warns about while its agent is built, for the run's record: raise it with
    ``warnings.warn(message, benchsuite.RunWarning)`` (e.g. a setting that is slow on this
    machine). The harness adds the message to the run's notes: logged in ``log.txt``, kept in
    ``summary.json: notes`` and printed by ``bench run`` as soon as the run has started."""


def unknown_name_error(kind: str, name: str, known: Iterable[str]) -> UserError:
    """A UserError for an unknown name, listing what exists and the closest match."""
    known = sorted(known)
    close = difflib.get_close_matches(name, known, n=1, cutoff=0.5)
    hint = f" Did you mean '{close[0]}'?" if close else ""
    listing = ", ".join(known) if len(known) <= 40 else ", ".join(known[:40]) + ", ..."
    return UserError(f"Unknown {kind} '{name}'.{hint} Known: {listing}")
