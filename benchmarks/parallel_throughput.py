"""Grid throughput of the local executor: 1 worker vs 2 workers on the same grid.

Total training steps per second = (sum of environment steps of all runs) / (wall-clock of
the whole grid, process start-up included). Each configuration runs the same grid of short
td3 runs on Pendulum-v1 into a fresh temporary folder; repeats alternate the configurations
so machine noise hits both alike. Prints each repeat, the medians and their ratio.

    .venv/bin/python benchmarks/parallel_throughput.py [--runs 4] [--steps 3000] [--repeats 3]
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time

from benchsuite.executors.local import LocalExecutor, threads_per_run
from benchsuite.experiment import build_experiment, expand


def grid(out: str, runs: int, steps: int) -> list:
    exp = build_experiment({}, dict(
        algo=["td3"], env=["Pendulum-v1"], seeds=runs, steps=steps, eval_every=steps,
        eval_episodes=2, out=out, set={"learning_starts": 500, "net_arch": [256, 256]},
    ))
    return expand(exp)


def throughput(workers: int, runs: int, steps: int) -> float:
    with tempfile.TemporaryDirectory() as out:
        specs = grid(out, runs, steps)
        start = time.perf_counter()
        outcome = LocalExecutor(workers).run(specs)
        elapsed = time.perf_counter() - start
    assert len(outcome.by_status("done")) == runs, outcome.summaries
    return runs * steps / elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=4)
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    print(f"cores={os.cpu_count()} grid: {args.runs} td3 runs x {args.steps} steps, Pendulum-v1")
    results: dict[int, list[float]] = {1: [], 2: []}
    for r in range(args.repeats):
        for workers in (1, 2):
            sps = throughput(workers, args.runs, args.steps)
            results[workers].append(sps)
            print(f"repeat {r}: workers={workers} threads/run={threads_per_run(workers)} "
                  f"total steps/s={sps:.1f}", flush=True)
    med = {w: statistics.median(v) for w, v in results.items()}
    print(f"median steps/s: 1 worker {med[1]:.1f}, 2 workers {med[2]:.1f}, "
          f"ratio {med[2] / med[1]:.2f}x")


if __name__ == "__main__":
    main()
