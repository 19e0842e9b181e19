"""What a run ran on: package versions, CPU, threads, git commit. Stored in summary.json."""

from __future__ import annotations

import os
import platform
import subprocess
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any

import psutil
import torch

from benchsuite.nets import gemm
from benchsuite.nets.hardware import cpu_facts
from benchsuite.run import pinning as affinity
from benchsuite.store import results

PACKAGES = (
    "benchsuite",
    "torch",
    "numpy",
    "gymnasium",
    "gymnasium-robotics",
    "mujoco",
    "stable-baselines3",
)


def cpu_model() -> str:
    """The CPU's model name (``/proc/cpuinfo``), else the platform's processor string: the one
    :func:`benchsuite.nets.hardware.cpu_facts` read."""
    return cpu_facts().model_name


def cpu_kind() -> str:
    """This CPU's kind (:func:`benchsuite.store.results.cpu_kind`): what runs, calibrations and
    reports compare timings under."""
    facts = cpu_facts()
    return results.cpu_kind(facts.model_name, facts.family, facts.model, facts.isa)


def native_bf16() -> bool | None:
    """Whether torch's CPU kernels (oneDNN) run bfloat16 natively here (AMX or AVX512-BF16);
    None when torch does not say. Without it, bfloat16 matrix products take a slow path: a
    SimBa update about 44x the CPU time of fp32 (docs/performance.md)."""
    return cpu_facts().native_bf16


def _git_commit() -> str | None:
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True, timeout=5
        )
    except (OSError, subprocess.TimeoutExpired):
        return None
    return out.stdout.strip() or None if out.returncode == 0 else None


CODE_COMMIT = _git_commit()
"""The commit of the code this process imported, read once at import (the start of a run's
process). Read when the summary is written instead, it named whatever the checkout held by
then: a long run whose tree moved on mid-run recorded a commit it never ran."""


def package_versions() -> dict[str, str | None]:
    """Installed version of each of :data:`PACKAGES` (None where absent)."""
    found: dict[str, str | None] = {}
    for name in PACKAGES:
        try:
            found[name] = version(name)
        except PackageNotFoundError:
            found[name] = None
    return found


def fingerprint(pinned_cores: list[int] | None = None) -> dict[str, Any]:
    """The machine and software a run used (call inside the run's own process).

    ``pinned_cores``: the cores the executor pinned the run to (None: not pinned);
    ``cpu_affinity`` is what the process may run on now (None where the platform has no
    affinity call).
    """
    return {
        "versions": package_versions(),
        "python": platform.python_version(),
        "platform": platform.platform(),
        "cpu": cpu_model(),
        "cpu_kind": cpu_kind(),
        "cpu_count": os.cpu_count(),
        "memory_gb": round(psutil.virtual_memory().total / 2**30, 1),
        "torch_threads": torch.get_num_threads(),
        "pinned_cores": pinned_cores,
        "cpu_affinity": affinity.current(),
        "flush_denormal": torch.tensor([1e-40]).item() == 0.0,
        "cpu_facts": cpu_facts().as_record(),
        "gemm_backend": gemm.backend(),
        "cuda": torch.cuda.is_available(),
        "git_commit": CODE_COMMIT,
        "hostname": platform.node(),
    }


def machine(step: int) -> dict[str, Any]:
    """The ``results.Machine`` record of this process, training a run from ``step`` on."""
    return {
        "step": step,
        "cpu": cpu_model(),
        "hostname": platform.node(),
        "cpu_count": os.cpu_count(),
        "torch_threads": torch.get_num_threads(),
        "cpu_kind": cpu_kind(),
    }
