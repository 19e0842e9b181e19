"""Write synthetic run directories in the harness's results schema.

For tests, the speed benchmark and trying `bench report` without training anything. The
files follow the schema exactly (config.yaml, metrics.jsonl, events.jsonl, summary.json);
damaged runs (failed, truncated last line, no summary) are produced on request.
"""

from __future__ import annotations

import json
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from benchsuite.results import (
    CONFIG_FILE,
    EVENTS_FILE,
    METRICS_FILE,
    Failure,
    FailureKind,
    RunState,
    RunSummary,
    write_summary,
)


@dataclass(frozen=True)
class RunSpec:
    """What to write for one synthetic run."""

    algo: str
    env: str
    seed: int
    family: str = "mujoco"
    goal: bool = False
    n_evals: int = 10
    eval_every: int = 1000
    level: float = 1000.0  # asymptotic return (ignored on goal tasks)
    n_actors: int = 1
    bandit_actions: bool = False
    summary: RunState | None = RunState.DONE  # None: no summary.json (crashed hard)
    truncate_last_line: bool = False
    experiment: str = "default"
    preset: str | None = None


def run_dir(root: Path, spec: RunSpec) -> Path:
    """`<root>/<experiment>/<env>/<algo>/seed-<n>/`."""
    return root / spec.experiment / spec.env / spec.algo / f"seed-{spec.seed}"


def _config(spec: RunSpec) -> dict[str, Any]:
    task, _, version = spec.env.rpartition("-")
    return {
        "run_id": f"{spec.algo}-{spec.env}-{spec.seed}",
        "experiment": spec.experiment,
        "algo": spec.algo,
        "env": spec.env,
        "seed": spec.seed,
        "steps": spec.n_evals * spec.eval_every,
        "eval_every": spec.eval_every,
        "eval_episodes": 10,
        "preset": spec.preset,
        "config": {"n_actors": spec.n_actors, "learning_rate": 3e-4},
        "capabilities": {"ensemble": spec.n_actors > 1},
        "env_info": {
            "family": spec.family,
            "task": task,
            "version": version,
            "goal_conditioned": spec.goal,
            "action_dim": 1 if spec.bandit_actions else 6,
        },
    }


def _mask(spec: RunSpec, i: int) -> list[bool]:
    """The last actor of an ensemble is pruned from evaluation n_evals // 2 on; the others
    stay active. A single actor is never pruned (the tracker refuses the last member)."""
    last = spec.n_actors - 1 if spec.n_actors > 1 else -1
    return [k != last or i < spec.n_evals // 2 for k in range(spec.n_actors)]


def _ensemble_keys(spec: RunSpec, i: int, rng: np.random.Generator) -> dict[str, Any]:
    """Ensemble diagnostics of evaluation i; actor k gets a 2**-k share of interactions."""
    masks = [_mask(spec, j) for j in range(i + 1)]
    weights = np.array([[2.0**-k if m else 0.0 for k, m in enumerate(mask)] for mask in masks])
    counts = np.floor(spec.eval_every * (weights / weights.sum(axis=1, keepdims=True)).sum(axis=0))
    record: dict[str, Any] = {
        "actor_interactions": counts.astype(int).tolist(),
        "actor_updates": (counts.astype(int) // 2).tolist(),
        "active_mask": masks[-1],
    }
    if spec.bandit_actions:
        record["actor_actions"] = [
            [float(np.tanh((k - 1) + 0.1 * i + 0.05 * rng.standard_normal()))] if m else None
            for k, m in enumerate(masks[-1])
        ]
    return record


def _record(spec: RunSpec, i: int, rng: np.random.Generator) -> dict[str, Any]:
    """The metrics.jsonl record of evaluation i (0-based)."""
    step = (i + 1) * spec.eval_every
    progress = 1.0 - np.exp(-3.0 * (i + 1) / spec.n_evals)
    train_time = step / (500.0 + 100.0 * spec.seed)
    record: dict[str, Any] = {
        "step": step,
        "time_train_s": train_time,
        "time_eval_s": 0.1 * (i + 1),
        "time_wall_s": train_time + 0.1 * (i + 1),
        "sps": 500.0 + 100.0 * spec.seed,
        "eval_return_mean": float(spec.level * progress + rng.normal(0, 0.05 * spec.level)),
        "eval_return_std": float(0.1 * spec.level),
        "active_actors": sum(_mask(spec, i)) if spec.n_actors > 1 else 1,
        "unknown_diagnostic": {"ignored": True},
    }
    if spec.goal:
        record["eval_success_rate"] = float(np.clip(progress + rng.normal(0, 0.05), 0, 1))
    if spec.n_actors > 1:
        record |= _ensemble_keys(spec, i, rng)
    return record


def _summary(status: RunState, spec: RunSpec, records: list[dict[str, Any]]) -> RunSummary:
    last = records[-1] if records else {}
    failed = status is RunState.FAILED
    return RunSummary(
        run_id=f"{spec.algo}-{spec.env}-{spec.seed}",
        status=status,
        failure=Failure(FailureKind.NONFINITE, "NaN in critic loss") if failed else None,
        steps_done=last.get("step", 0),
        final_eval_return_mean=last.get("eval_return_mean"),
        best_eval_return_mean=max((r["eval_return_mean"] for r in records), default=None),
        time_train_s=last.get("time_train_s", 0.0),
        time_eval_s=last.get("time_eval_s", 0.0),
        time_total_s=last.get("time_wall_s", 0.0),
        peak_rss_mb=512.0,
        fingerprint={"python": "3.11", "torch": "2.13.0"},
        final_eval_success_rate=last.get("eval_success_rate") if spec.goal else None,
    )


def _events(spec: RunSpec) -> list[dict[str, Any]]:
    events = []
    for i in range(1, spec.n_evals):
        for k, (before, after) in enumerate(zip(_mask(spec, i - 1), _mask(spec, i), strict=True)):
            if before and not after:
                events.append(
                    {
                        "step": (i + 1) * spec.eval_every,
                        "type": "prune",
                        "actor": k,
                        "rule": "redundancy",
                        "q_values": {"0": 1.2, str(k): 0.8},
                        "max_distance": 0.9,
                        "min_distance": 0.1,
                        "zeta": 0.5,
                    }
                )
    return events


def write_run(root: Path, spec: RunSpec) -> Path:
    """Write one run directory; returns its path. A failed run stops at half its evals."""
    path = run_dir(root, spec)
    path.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(zlib.crc32(f"{spec.algo}/{spec.env}/{spec.seed}".encode()))
    status = None if spec.summary is None else RunState(spec.summary)
    n = spec.n_evals // 2 if status is RunState.FAILED else spec.n_evals
    records = [_record(spec, i, rng) for i in range(n)]
    (path / CONFIG_FILE).write_text(yaml.safe_dump(_config(spec), sort_keys=False))
    lines = [json.dumps(r) for r in records]
    if spec.truncate_last_line:
        lines.append(json.dumps(_record(spec, n, rng))[:25])
    ending = "" if spec.truncate_last_line else "\n"
    (path / METRICS_FILE).write_text("\n".join(lines) + ending)
    (path / EVENTS_FILE).write_text("".join(json.dumps(e) + "\n" for e in _events(spec)))
    if status is not None:
        write_summary(path, _summary(status, spec, records))
    return path


def write_runs(root: Path, specs: list[RunSpec]) -> list[Path]:
    """Write many runs under `root`."""
    return [write_run(root, spec) for spec in specs]
