"""A short measurement of one arm on one environment on this machine, for the cost model.

:func:`calibrated` gives the per-step costs (:class:`benchsuite.grid.cost.StepCosts`) of a run's
plugin, resolved config, environment and env options, measured in a subprocess (``python -m
benchsuite.grid.calibration``, so ``bench run``'s own process keeps its threads, imports and
memory) at the torch threads a run gets, and cached on disk.

The measurement (:func:`measure`), in that process:

1. the env and agent are built as a run builds them (the plugins through the registry), with
   ``learning_starts`` set to :data:`WARMUP_STEPS` (at least the batch size): the warm-up is
   priced per step, and its length does not change that price;
2. the warm-up, timed in process CPU seconds;
3. one learning chunk untimed (the first updates allocate and warm caches), then chunks of
   :data:`CHUNK_STEPS`, each timed, up to :data:`LEARNING_STEPS` learning steps, or fewer once
   :data:`MIN_CHUNKS` chunks have taken :data:`BUDGET_CPU_S` CPU seconds (a SimBa step costs
   half a CPU second);
4. the deterministic policy on the evaluation env for :data:`EVAL_STEPS` steps, timed: seconds
   per step, times the env's ``max_episode_steps`` per episode (an upper bound: episodes that
   end early cost less).

The cache: one JSON file per key under ``$XDG_CACHE_HOME/benchsuite/grid/calibration/`` (default
``~/.cache/benchsuite/grid/calibration/``); the key is the CPU model, the package versions, the
Python version, the torch threads, the plugin, environment, env options, resolved config and
this protocol. ``bench run --recalibrate`` measures again and replaces the entry. What the
code does is not in the key (benchsuite's version is): after a change that makes a step cost
more or less, recalibrate.
"""

from __future__ import annotations

import hashlib
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from benchsuite.grid.step_costs import CalibrationError, Spread, StepCosts
from benchsuite.run.fingerprint import package_versions
from benchsuite.store.results import RunSpec, identity_config, read_json, write_json

WARMUP_STEPS = 500
"""Warm-up steps measured (at least the config's batch size)."""
CHUNK_STEPS = 25
"""Learning steps per timed chunk."""
LEARNING_STEPS = 300
"""Learning steps measured at most (the untimed first chunk aside)."""
MIN_CHUNKS = 3
"""Chunks measured at least."""
BUDGET_CPU_S = 20.0
"""CPU seconds of timed learning after which no chunk is added once MIN_CHUNKS are timed."""
EVAL_STEPS = 200
"""Evaluation steps measured."""
TIMEOUT_S = 900.0
"""A calibration taking longer is abandoned (CalibrationError)."""
PROTOCOL = {
    "version": 1,
    "warmup_steps": WARMUP_STEPS,
    "chunk_steps": CHUNK_STEPS,
    "learning_steps": LEARNING_STEPS,
    "min_chunks": MIN_CHUNKS,
    "budget_cpu_s": BUDGET_CPU_S,
    "eval_steps": EVAL_STEPS,
}
"""What a measurement does: part of the cache key."""


def cache_dir() -> Path:
    """``$XDG_CACHE_HOME/benchsuite/calibration`` (default ``~/.cache/...``)."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "benchsuite" / "calibration"


def cache_key(spec: RunSpec, threads: int, cpu: str) -> dict[str, Any]:
    """What a calibration of ``spec`` at ``threads`` torch threads on a CPU of kind ``cpu``
    (:func:`benchsuite.run.fingerprint.cpu_kind`) is valid for (as JSON would give it back)."""
    key = {
        "protocol": PROTOCOL,
        "cpu": cpu,
        "versions": package_versions(),
        "python": platform.python_version(),
        "threads": threads,
        "plugin": spec.plugin_name,
        "env": spec.env_id,
        "env_options": dict(spec.env_options),
        "config": identity_config(spec.config, spec.neutral),
    }
    return json.loads(json.dumps(key, sort_keys=True, default=str))


def cache_path(key: Mapping[str, Any]) -> Path:
    digest = hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:24]
    return cache_dir() / f"{digest}.json"


def calibrated(
    spec: RunSpec,
    threads: int = 1,
    refresh: bool = False,
    announce: Callable[[str], None] = lambda line: None,
    run: Callable[[dict[str, Any]], dict[str, Any]] | None = None,
    cpu: str | None = None,
) -> StepCosts:
    """``spec``'s step costs from its cached calibration, or (none cached, or ``refresh``) from
    a new one (``run``: the measurement, default :func:`run_subprocess`), then cached.
    CalibrationError when it cannot measure."""
    if cpu is None:
        from benchsuite.run.fingerprint import cpu_kind

        cpu = cpu_kind()
    key = cache_key(spec, threads, cpu)
    path = cache_path(key)
    cached = None if refresh else _read_cache(path)
    if cached is not None and cached.get("key") == key and "measured" in cached:
        measured, when = cached["measured"], "cached"
    else:
        announce(f"calibrating {spec.algo} on {spec.env_id} (a few hundred learning steps) ...")
        measured, when = (run or run_subprocess)(_request(spec, threads)), "measured now"
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            write_json(path, {"key": key, "measured": measured, "created": time.time()})
        except OSError:
            pass  # an unwritable cache costs the next call a measurement, nothing else
    source = f"calibration on this machine ({cpu}), {_learning_steps(measured)} learning steps"
    return costs_from_measurement(
        measured, spec.env_info.get("max_episode_steps"), f"{source}, {when}"
    )


def _read_cache(path: Path) -> dict[str, Any] | None:
    try:
        return read_json(path)
    except (OSError, UnicodeDecodeError):
        return None


def _learning_steps(measured: Mapping[str, Any]) -> int:
    return sum(int(c["steps"]) for c in measured.get("learning", []))


def costs_from_measurement(
    measured: Mapping[str, Any], max_episode_steps: int | None, source: str
) -> StepCosts:
    """Step costs from a measurement (:func:`measure`'s result); CalibrationError if it holds
    no timed learning chunk."""
    try:
        chunks = [
            (int(c["steps"]), float(c["cpu_s"]), float(c["wall_s"])) for c in measured["learning"]
        ]
        warmup = measured["warmup"]
        evaluation = measured["evaluation"]
        eval_step_s = float(evaluation["wall_s"]) / max(1, int(evaluation["steps"]))
        lengths = [int(n) for n in evaluation.get("episode_steps", [])]
        warmup_steps, warmup_cpu = int(warmup["steps"]), float(warmup["cpu_s"])
    except (KeyError, TypeError, ValueError) as exc:
        raise CalibrationError(f"a measurement without {exc}") from None
    chunks = [c for c in chunks if c[0] > 0 and c[1] > 0]
    if not chunks:
        raise CalibrationError("no learning step was timed")
    steps, cpu = sum(c[0] for c in chunks), sum(c[1] for c in chunks)
    learning = Spread.of([c[1] / c[0] for c in chunks], cpu / steps)
    episode = max_episode_steps or (sum(lengths) / len(lengths) if lengths else EVAL_STEPS)
    return StepCosts(
        warmup_cpu_s=warmup_cpu / warmup_steps if warmup_steps else learning.mid,
        learning_cpu_s=learning,
        eval_episode_s=eval_step_s * episode,
        wall_per_cpu=sum(c[2] for c in chunks) / cpu,
        source=source,
    )


def _request(spec: RunSpec, threads: int) -> dict[str, Any]:
    return {
        "plugin": spec.plugin_name,
        "env_id": spec.env_id,
        "env_options": dict(spec.env_options),
        "env_info": dict(spec.env_info),
        "config": dict(spec.config),
        "seed": spec.seed,
        "threads": threads,
    }


def run_subprocess(request: Mapping[str, Any]) -> dict[str, Any]:
    """:func:`measure` in a new Python process (``python -m benchsuite.grid.calibration``)."""
    try:
        done = subprocess.run(
            [sys.executable, "-m", "benchsuite.grid.calibration"],
            input=json.dumps(request),
            capture_output=True,
            text=True,
            timeout=TIMEOUT_S,
        )
    except subprocess.TimeoutExpired:
        raise CalibrationError(f"no result after {TIMEOUT_S:.0f} s") from None
    lines = [line for line in done.stdout.splitlines() if line.strip()]
    if done.returncode != 0 or not lines:
        errors = [line for line in done.stderr.splitlines() if line.strip()]
        raise CalibrationError(errors[-1] if errors else f"exit status {done.returncode}")
    try:
        return json.loads(lines[-1])
    except json.JSONDecodeError:
        raise CalibrationError(f"unreadable result: {lines[-1][:200]}") from None


def measure(request: Mapping[str, Any]) -> dict[str, Any]:
    """Time the warm-up, learning chunks and evaluation steps of the run ``request`` describes
    (see the module docstring); run in its own process."""
    import torch

    from benchsuite import registry
    from benchsuite.plugins import BuildContext, EnvInfo
    from benchsuite.run.checkpoint import seed_everything
    from benchsuite.run.harness import EVAL_SEED_OFFSET

    torch.set_num_threads(int(request["threads"]))
    torch.set_flush_denormal(True)  # as every run has it (benchsuite.run.harness.execute)
    plugin = registry.algorithm(request["plugin"])
    env_plugin = registry.env_plugin_for(request["env_id"])
    config, warmup = _calibration_config(plugin.config_cls, dict(request["config"]))
    seed, options = int(request["seed"]), dict(request["env_options"])
    seed_everything(seed)
    train_env = env_plugin.make(request["env_id"], seed, "train", options)
    eval_env = env_plugin.make(request["env_id"], seed + EVAL_SEED_OFFSET, "eval", options)
    with tempfile.TemporaryDirectory() as run_dir:
        ctx = BuildContext(
            env_info=EnvInfo(**request["env_info"]), seed=seed, run_dir=Path(run_dir)
        )
        agent = plugin.build(config, train_env, ctx)
        warmup_cpu = _timed(agent.learn, warmup)[0] if warmup else 0.0
        agent.learn(CHUNK_STEPS)  # untimed: the first updates allocate and warm caches
        chunks: list[dict[str, float]] = []
        while _more_chunks(chunks):
            cpu_s, wall_s = _timed(agent.learn, CHUNK_STEPS)
            chunks.append({"steps": CHUNK_STEPS, "cpu_s": cpu_s, "wall_s": wall_s})
        evaluation = _timed_evaluation(agent, eval_env, seed + EVAL_SEED_OFFSET)
    return {
        "warmup": {"steps": warmup, "cpu_s": warmup_cpu},
        "learning": chunks,
        "evaluation": evaluation,
    }


def _calibration_config(config_cls: type, data: dict[str, Any]) -> tuple[Any, int]:
    """The config to measure with and its warm-up steps: ``learning_starts`` set to
    WARMUP_STEPS (at least the batch size) where the config has it and accepts that, else the
    config as it is (its own warm-up then measured whole)."""
    from benchsuite.config import from_dict
    from benchsuite.errors import UserError

    starts, batch = data.get("learning_starts"), data.get("batch_size")
    if not isinstance(starts, int):
        return from_dict(config_cls, data), 0
    warmup = max(WARMUP_STEPS, batch if isinstance(batch, int) else 0)
    try:
        return from_dict(config_cls, {**data, "learning_starts": warmup}), warmup
    except (ValueError, TypeError, UserError):
        return from_dict(config_cls, data), starts


def _more_chunks(chunks: list[dict[str, float]]) -> bool:
    steps = sum(c["steps"] for c in chunks)
    spent = sum(c["cpu_s"] for c in chunks)
    return steps < LEARNING_STEPS and not (len(chunks) >= MIN_CHUNKS and spent >= BUDGET_CPU_S)


def _timed(learn: Callable[[int], None], steps: int) -> tuple[float, float]:
    """(CPU seconds, wall seconds) of ``learn(steps)``."""
    cpu, wall = time.process_time(), time.perf_counter()
    learn(steps)
    return time.process_time() - cpu, time.perf_counter() - wall


def _timed_evaluation(agent: Any, env: Any, seed: int) -> dict[str, Any]:
    """EVAL_STEPS steps of the deterministic policy on ``env``: wall seconds and the lengths
    of the episodes that ended."""
    obs, _ = env.reset(seed=seed)
    lengths, length = [], 0
    start = time.perf_counter()
    for _ in range(EVAL_STEPS):
        obs, _, terminated, truncated, _ = env.step(agent.act(obs, deterministic=True))
        length += 1
        if terminated or truncated:
            lengths.append(length)
            length = 0
            obs, _ = env.reset()
    return {"steps": EVAL_STEPS, "wall_s": time.perf_counter() - start, "episode_steps": lengths}


def main() -> None:
    """``python -m benchsuite.grid.calibration``: a request (JSON) on stdin, the measurement as
    the last line of stdout."""
    request = json.loads(sys.stdin.read())
    print(json.dumps(measure(request)), flush=True)


if __name__ == "__main__":
    main()
