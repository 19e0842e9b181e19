"""How fast does each algorithm learn the conformance kit's target task, at a reward scale?

``benchsuite.testing.TargetEnv``: observe a target t in [-0.8, 0.8]^2, act, reward
``-scale * ||a - t||``, one-step episodes. Builds each algorithm as the kit's ``learns`` check
does (``TINY_CONFIG``, then ``LEARN_CONFIG``, then ``--set`` values) and prints the mean distance
of its deterministic policy to 64 fixed targets every ``--every`` steps (acting 0 scores
0.53), with the CPU seconds spent. The figures of docs/gamid.md "Reward scale" and
docs/pmoe.md "Small rewards" come from it:

    .venv/bin/python benchmarks/target_task.py --algo gamid,sac --scale 1 --steps 2000
    .venv/bin/python benchmarks/target_task.py --algo pmoe --scale 1 --set batch_size=16 \
        --steps 5000
    .venv/bin/python benchmarks/target_task.py --algo pmoe --scale 1 --set n_experts=1
"""

from __future__ import annotations

import argparse
import time

import torch
import yaml

from benchsuite import registry
from benchsuite.testing import Setup, mean_distance_to_target, target_agent


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--algo", default="td3,sac,aeap,gamid,pmoe,simba")
    parser.add_argument("--scale", type=float, default=10.0, help="reward = -scale * distance")
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--every", type=int, default=500)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--set", action="append", default=[], help="KEY=VALUE config override")
    args = parser.parse_args()
    torch.set_num_threads(1)
    overrides = {}
    for item in args.set:
        key, _, value = item.partition("=")
        overrides[key] = yaml.safe_load(value)
    for name in args.algo.split(","):
        setup = Setup(registry.algorithm(name), "Pendulum-v1", overrides)
        agent = target_agent(setup, reward_scale=args.scale, seed=args.seed)
        curve = [f"0: {mean_distance_to_target(agent):.3f}"]
        start = time.process_time()
        while agent.num_timesteps < args.steps:
            agent.learn(min(args.every, args.steps - agent.num_timesteps))
            curve.append(f"{agent.num_timesteps}: {mean_distance_to_target(agent):.3f}")
        spent = time.process_time() - start
        print(f"{name} (scale {args.scale:g}): {', '.join(curve)}  [{spent:.1f} CPU-s]")


if __name__ == "__main__":
    main()
