"""Pinning runs to their own cores, where the platform has an affinity call (Linux).

When workers x threads fit in the cores this process may use, worker slot k gets cores
``[k * threads, (k + 1) * threads)`` of that set, so two runs of a grid never share a core
and the kernel does not move them between cores mid-run. The set is ordered least pinned
first (:func:`pinned_counts`: how many other processes are pinned to each core), so a second
``bench run --workers 1`` beside a first takes the core the first left free instead of
piling onto core 0. Where they do not fit, or the platform has no ``sched_setaffinity``
(macOS, Windows), nothing is pinned and the fingerprint says so.
"""

from __future__ import annotations

import os
from collections import Counter
from collections.abc import Iterable, Sequence

import psutil

HAS_AFFINITY = hasattr(os, "sched_setaffinity") and hasattr(os, "sched_getaffinity")


def usable_cores() -> list[int]:
    """The cores this process may run on (its affinity set, else 0..cpu_count-1)."""
    if HAS_AFFINITY:
        return sorted(os.sched_getaffinity(0))
    return list(range(os.cpu_count() or 1))


def _affinities() -> Iterable[list[int]]:
    """The affinity set of every other user-space process that can be read (kernel threads,
    which have no command line, are pinned to their CPU on every core alike and left out)."""
    me = os.getpid()
    for proc in psutil.process_iter(["pid", "cmdline"]):
        try:
            if proc.info["pid"] != me and proc.info["cmdline"]:
                yield proc.cpu_affinity()
        except (psutil.Error, OSError):
            continue


def pinned_counts(cores: Sequence[int], affinities: Iterable[Sequence[int]] | None = None
                  ) -> Counter[int]:  # fmt: skip
    """How many processes are pinned to each of ``cores``: those whose affinity set
    (``affinities``, default every other process's) is a proper subset of ``cores``, such as
    the runs of another ``bench run``."""
    everything = set(cores)
    counts: Counter[int] = Counter()
    for allowed in _affinities() if affinities is None else affinities:
        if set(allowed) < everything:
            counts.update(allowed)  # a proper subset: every core in it is one of ``cores``
    return counts


def core_sets(
    workers: int,
    threads: int,
    cores: Sequence[int] | None = None,
    pinned: Counter[int] | None = None,
) -> list[list[int]]:
    """One core set per worker slot, or ``[]`` when pinning does not apply.

    ``cores`` defaults to :func:`usable_cores`, ordered least pinned first (``pinned``,
    default :func:`pinned_counts`; ties by number). Pinning applies when the platform has an
    affinity call and ``workers * threads <= len(cores)``.
    """
    cores = list(usable_cores() if cores is None else cores)
    if not HAS_AFFINITY or workers * threads > len(cores):
        return []
    if workers * threads < len(cores):  # a choice of cores: the free ones first
        counts = pinned_counts(cores) if pinned is None else pinned
        cores = sorted(cores, key=lambda c: (counts[c], c))
    return [sorted(cores[k * threads : (k + 1) * threads]) for k in range(workers)]


def pin(cores: Sequence[int] | None) -> list[int] | None:
    """Restrict this process to ``cores``; return them, or None if nothing was pinned."""
    if not cores or not HAS_AFFINITY:
        return None
    os.sched_setaffinity(0, cores)
    return sorted(cores)


def current() -> list[int] | None:
    """The cores this process may run on now, or None where the platform cannot say."""
    return sorted(os.sched_getaffinity(0)) if HAS_AFFINITY else None
