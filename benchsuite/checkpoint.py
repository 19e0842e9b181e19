"""Atomic checkpoints: the agent's full state plus the harness's counters and RNG states.

A checkpoint is a directory written under a temporary name and swapped in by rename, with
``harness.pt`` written last as the completeness marker. The previous checkpoint is kept as
``checkpoint.old`` until the new one is in place, so a crash at any instant leaves one that
loads.
"""

from __future__ import annotations

import os
import random
import shutil
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from benchsuite.plugins import Agent

MARKER = "harness.pt"


@dataclass
class HarnessState:
    """The harness's own counters, saved with each checkpoint."""

    step: int = 0
    time_train_s: float = 0.0
    time_eval_s: float = 0.0
    time_wall_s: float = 0.0
    evals_done: int = 0  # also the number of metrics.jsonl lines (one per evaluation)
    events_lines: int = 0
    last_checkpoint_step: int = 0


def capture_rng() -> dict[str, Any]:
    return {
        "python": random.getstate(),
        "numpy": np.random.get_state(),
        "torch": torch.get_rng_state(),
    }


def restore_rng(state: dict[str, Any]) -> None:
    random.setstate(state["python"])
    np.random.set_state(state["numpy"])
    torch.set_rng_state(state["torch"])


def seed_everything(seed: int) -> None:
    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)


def save(directory: Path, agent: Agent, state: HarnessState) -> None:
    """Write a checkpoint of ``agent`` and ``state`` into ``directory`` atomically."""
    tmp = directory.with_name(f"{directory.name}.tmp-{os.getpid()}")
    old = directory.with_name(f"{directory.name}.old")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    agent.save(tmp)
    torch.save({"harness": asdict(state), "rng": capture_rng()}, tmp / MARKER)
    _fsync_dir(tmp)
    if directory.exists():
        shutil.rmtree(old, ignore_errors=True)
        os.replace(directory, old)
    os.replace(tmp, directory)
    _fsync_dir(directory.parent)
    shutil.rmtree(old, ignore_errors=True)


def latest(directory: Path) -> Path | None:
    """The newest complete checkpoint directory (``checkpoint`` or ``checkpoint.old``)."""
    for candidate in (directory, directory.with_name(f"{directory.name}.old")):
        if (candidate / MARKER).exists():
            return candidate
    return None


def load(directory: Path, agent: Agent) -> HarnessState:
    """Restore ``agent`` and the global RNGs; return the harness counters."""
    blob = torch.load(directory / MARKER, weights_only=False)
    agent.load(directory)
    restore_rng(blob["rng"])
    return HarnessState(**blob["harness"])


def _fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)
