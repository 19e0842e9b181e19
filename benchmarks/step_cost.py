"""Training steps per second past learning starts, for groups of contenders paired in one run.

One process, Hopper-v5, equal networks ([256, 256]) and batch 256. Groups (``--contenders``,
comma-separated; each adds its contenders and the ratios its issue targets):

- ``aeap`` (default): SB3 TD3 vs AEAP N=1 vs AEAP N=7 with pruning off (kappa larger than the
  run) so N=7 is measured before any pruning; targets N=1 / TD3 >= 1.3, N=7 / N=1 >= 0.9;
- ``gamid``: AEAP N=1, GAMID N=5, GAMID N=1, and gamid-pruned (N=5) pruned to one actor during
  the untimed warm-up by the runtime's own pruner; targets GAMID N=5 / AEAP N=1 >= 0.45,
  pruned-to-1 / GAMID N=1 >= 0.9;
- ``simba``: SB3 SAC (the ``sac`` plugin's agent at its Hopper defaults: [256, 256], batch 256,
  1 update per step) vs SimBa-SAC at its defaults (actor 1 x 128, critic 2 x 512 residual
  blocks, batch 256, 2 updates per step) in fp32 and in bf16 autocast; no target (the issue
  asks for the figures). Its own networks, not the equal [256, 256] of the other groups.
- ``bf16``: AEAP N=1, GAMID N=5 and PMOE K=4, each in fp32 and in ``precision: bf16`` (the
  runtime's bfloat16 autocast of the updates; needs a CPU with native bf16); ratios bf16 / fp32;
  ``--net`` sets the width (the runs' default for aeap and gamid is 400,300);
- ``pmoe``: SB3 SAC (the ``sac`` plugin's agent; at Hopper's defaults its networks are the
  [256, 256] of the other groups) vs PMOE K=4 (no pruning); target PMOE K=4 / SB3 SAC >= 0.6.

Each contender is built once and warmed up to ``learning_starts + warmup`` steps untimed; then
the timed windows run in rotation (A, B, C, A, ...) so machine load drifts hit all alike.
Reported: the median steps/s over the windows, the target ratios of those medians, and the same
ratios paired round by round (each round's windows run back to back, so a paired ratio cancels
load that drifts slower than a round): their median and range.

    .venv/bin/python benchmarks/step_cost.py                # 1 torch thread (the default)
    .venv/bin/python benchmarks/step_cost.py --threads 2
    .venv/bin/python benchmarks/step_cost.py --contenders gamid
    .venv/bin/python benchmarks/step_cost.py --contenders simba --warmup 10 --steps 20 \
        --repeats 5                                         # a SimBa step costs ~14 SAC steps
    .venv/bin/python benchmarks/step_cost.py --contenders pmoe
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from collections.abc import Callable
from dataclasses import replace

import gymnasium as gym
import numpy as np
import torch

from benchsuite import BuildContext
from benchsuite.nets import gemm
from benchsuite.nets.hardware import cpu_facts
from benchsuite.run.fingerprint import cpu_model

HIDDEN = [256, 256]
BATCH = 256


def _context(env_id: str, env: gym.Env, seed: int) -> BuildContext:
    from envs.gymnasium_generic import describe

    env.reset(seed=seed)
    return BuildContext(env_info=describe(env_id, env, "mujoco"), seed=seed)


def make_sb3_td3(env_id: str, learning_starts: int, seed: int) -> Callable[[int], None]:
    """The ``td3`` plugin's agent (SB3 TD3 driven in chunks, as every benchsuite run does)."""
    from algorithms.sb3_baselines import TD3Config, build_td3

    env = gym.make(env_id)
    config = TD3Config(net_arch=HIDDEN, batch_size=BATCH, learning_starts=learning_starts)
    return build_td3(config, env, _context(env_id, env, seed)).learn


def make_aeap(
    env_id: str,
    learning_starts: int,
    seed: int,
    n_actors: int,
    torch_adam: bool = False,
    precision: str = "fp32",
) -> Callable[[int], None]:
    from algorithms.aeap import AEAPConfig, build_aeap
    from benchsuite.offpolicy import PruningConfig

    env = gym.make(env_id)
    config = AEAPConfig(
        n_actors=n_actors,
        net_arch=HIDDEN,
        batch_size=BATCH,
        learning_starts=learning_starts,
        pruning=PruningConfig(kappa=10**12),  # no pruning during the measurement
        precision=precision,
    )
    agent = build_aeap(config, env, _context(env_id, env, seed))
    learner = agent.learner
    if torch_adam:  # the optimizer before benchsuite.ensemble.FusedAdam, for an A/B
        lr = config.learning_rate
        learner.critic_optimizer = torch.optim.Adam(learner.critic.parameters(), lr=lr, fused=True)
        learner.actor_optimizers = [
            torch.optim.Adam(learner.actors.member_parameters(m), lr=lr, fused=True)
            for m in range(n_actors)
        ]
    return agent.learn


def make_gamid(
    env_id: str,
    learning_starts: int,
    seed: int,
    n_actors: int,
    prune_to_one: bool = False,
    precision: str = "fp32",
) -> Callable[[int], None]:
    """A ``gamid`` agent; ``prune_to_one``: a ``gamid-pruned`` agent whose pruner (kappa 50,
    zeta huge) removes one actor per check right after learning starts, so that it has one
    actor left before the timed windows (four checks in the 200 warm-up steps)."""
    from algorithms.gamid import GAMIDConfig, GAMIDPrunedConfig, build_gamid
    from benchsuite.offpolicy import PruningConfig

    env = gym.make(env_id)
    common = dict(
        n_actors=n_actors,
        net_arch=HIDDEN,
        batch_size=BATCH,
        learning_starts=learning_starts,
        precision=precision,
    )
    if prune_to_one:
        config: GAMIDConfig = GAMIDPrunedConfig(**common, pruning=PruningConfig(kappa=50, c=1e6))
    else:
        config = GAMIDConfig(**common)
    agent = build_gamid(config, env, _context(env_id, env, seed))

    def learn(n_steps: int) -> None:
        agent.learn(n_steps)
        if prune_to_one and agent.num_timesteps >= learning_starts + 200:
            assert agent.tracker.n_active == 1, "gamid-pruned must be at one actor when timed"

    return learn


def make_sb3_sac(env_id: str, learning_starts: int, seed: int) -> Callable[[int], None]:
    """The ``sac`` plugin's agent at its ``env_id`` defaults (SB3 SAC driven in chunks)."""
    from algorithms.sb3_baselines import SAC_PLUGIN, build_sac

    env = gym.make(env_id)
    config = replace(SAC_PLUGIN.resolve_config(env_id), learning_starts=learning_starts)
    return build_sac(config, env, _context(env_id, env, seed)).learn


def make_simba(
    env_id: str, learning_starts: int, seed: int, precision: str
) -> Callable[[int], None]:
    """The ``simba`` plugin's agent at its ``env_id`` defaults, in ``precision``."""
    from algorithms.simba import SIMBA_PLUGIN, build_simba

    env = gym.make(env_id)
    config = replace(
        SIMBA_PLUGIN.resolve_config(env_id), learning_starts=learning_starts, precision=precision
    )
    return build_simba(config, env, _context(env_id, env, seed)).learn


def make_pmoe(
    env_id: str, learning_starts: int, seed: int, n_experts: int, precision: str = "fp32"
) -> Callable[[int], None]:
    """A ``pmoe`` agent (no pruning: ``pmoe`` has no pruning section)."""
    from algorithms.pmoe import PMOEConfig, build_pmoe

    env = gym.make(env_id)
    config = PMOEConfig(
        n_experts=n_experts,
        net_arch=HIDDEN,
        actor_net_arch=None,
        batch_size=BATCH,
        learning_starts=learning_starts,
        precision=precision,
    )
    return build_pmoe(config, env, _context(env_id, env, seed)).learn


def on_backend(learn: Callable[[int], None], name: str) -> Callable[[int], None]:
    """``learn`` with every native GEMM on ``benchsuite.nets.gemm``'s backend ``name``."""

    def learn_on_backend(n_steps: int) -> None:
        with gemm.using(name):
            learn(n_steps)

    return learn_on_backend


Factory = Callable[[argparse.Namespace], Callable[[int], None]]
Ratio = tuple[str, str, str, float]
"""(label, numerator contender, denominator contender, target)."""


def aeap_group() -> tuple[dict[str, Factory], list[Ratio]]:
    contenders: dict[str, Factory] = {
        "SB3 TD3": lambda a: make_sb3_td3(a.env, a.learning_starts, a.seed),
        "AEAP N=1": lambda a: make_aeap(a.env, a.learning_starts, a.seed, 1),
        "AEAP N=7": lambda a: make_aeap(a.env, a.learning_starts, a.seed, 7),
    }
    ratios = [("N=1 / TD3", "AEAP N=1", "SB3 TD3", 1.3), ("N=7 / N=1", "AEAP N=7", "AEAP N=1", 0.9)]
    return contenders, ratios


def gamid_group() -> tuple[dict[str, Factory], list[Ratio]]:
    contenders: dict[str, Factory] = {
        "AEAP N=1": lambda a: make_aeap(a.env, a.learning_starts, a.seed, 1),
        "GAMID N=5": lambda a: make_gamid(a.env, a.learning_starts, a.seed, 5),
        "GAMID N=1": lambda a: make_gamid(a.env, a.learning_starts, a.seed, 1),
        "gamid-pruned 5->1": lambda a: make_gamid(
            a.env, a.learning_starts, a.seed, 5, prune_to_one=True
        ),
    }
    ratios = [
        ("GAMID N=5 / AEAP N=1", "GAMID N=5", "AEAP N=1", 0.45),
        ("gamid-pruned at 1 / GAMID N=1", "gamid-pruned 5->1", "GAMID N=1", 0.9),
    ]
    return contenders, ratios


def simba_group() -> tuple[dict[str, Factory], list[Ratio]]:
    contenders: dict[str, Factory] = {
        "SB3 SAC": lambda a: make_sb3_sac(a.env, a.learning_starts, a.seed),
        "SimBa fp32": lambda a: make_simba(a.env, a.learning_starts, a.seed, "fp32"),
        "SimBa bf16": lambda a: make_simba(a.env, a.learning_starts, a.seed, "bf16"),
    }
    ratios = [
        ("SimBa fp32 / SB3 SAC", "SimBa fp32", "SB3 SAC", 0.0),
        ("SimBa bf16 / SimBa fp32", "SimBa bf16", "SimBa fp32", 0.0),
    ]
    return contenders, ratios


def pmoe_group() -> tuple[dict[str, Factory], list[Ratio]]:
    contenders: dict[str, Factory] = {
        "SB3 SAC": lambda a: make_sb3_sac(a.env, a.learning_starts, a.seed),
        "PMOE K=4": lambda a: make_pmoe(a.env, a.learning_starts, a.seed, 4),
    }
    return contenders, [("PMOE K=4 / SB3 SAC", "PMOE K=4", "SB3 SAC", 0.6)]


def bf16_group() -> tuple[dict[str, Factory], list[Ratio]]:
    contenders: dict[str, Factory] = {}
    ratios: list[Ratio] = []
    for label, make in (
        ("AEAP N=1", lambda a, p: make_aeap(a.env, a.learning_starts, a.seed, 1, precision=p)),
        ("GAMID N=5", lambda a, p: make_gamid(a.env, a.learning_starts, a.seed, 5, precision=p)),
        ("PMOE K=4", lambda a, p: make_pmoe(a.env, a.learning_starts, a.seed, 4, precision=p)),
    ):
        for precision in ("fp32", "bf16"):
            contenders[f"{label} {precision}"] = lambda a, m=make, p=precision: m(a, p)
        ratios.append((f"{label} bf16 / fp32", f"{label} bf16", f"{label} fp32", 0.0))
    return contenders, ratios


GROUPS = {
    "aeap": aeap_group,
    "gamid": gamid_group,
    "simba": simba_group,
    "pmoe": pmoe_group,
    "bf16": bf16_group,
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="Hopper-v5")
    parser.add_argument("--threads", type=int, default=1, help="torch intra-op threads")
    parser.add_argument("--learning-starts", type=int, default=1000)
    parser.add_argument("--warmup", type=int, default=200, help="untimed steps past starts")
    parser.add_argument("--steps", type=int, default=600, help="steps per timed window")
    parser.add_argument("--repeats", type=int, default=9, help="timed windows per contender")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--net",
        default="256,256",
        help="hidden sizes of every native contender's actors and critics (and SB3's)",
    )
    parser.add_argument(
        "--contenders",
        default="aeap",
        help=f"comma-separated groups of contenders: {', '.join(GROUPS)}",
    )
    parser.add_argument(
        "--no-flush-denormal",
        action="store_true",
        help="keep subnormal floats (the harness flushes them for every run alike)",
    )
    parser.add_argument(
        "--with-gemm",
        choices=["mkl", "onednn"],
        help="add a contender: AEAP N=1 with every native GEMM on this backend of "
        "benchsuite.nets.gemm, beside the backend this CPU chose",
    )
    parser.add_argument(
        "--with-mkl-gemm",
        dest="with_gemm",
        action="store_const",
        const="mkl",
        help="the same as --with-gemm mkl",
    )
    parser.add_argument(
        "--with-torch-adam",
        action="store_true",
        help="add a fourth contender: AEAP N=1 stepping torch.optim.Adam(fused=True)",
    )
    args = parser.parse_args()

    global HIDDEN
    HIDDEN = [int(width) for width in args.net.split(",")]
    torch.set_num_threads(args.threads)
    # As benchsuite.run.harness does for every run: the same setting for every contender.
    torch.set_flush_denormal(not args.no_flush_denormal)
    print(f"# flush denormals: {not args.no_flush_denormal} (all contenders alike)")
    torch.manual_seed(args.seed)
    np.random.seed(args.seed)
    factories: dict[str, Factory] = {}
    ratios: list[Ratio] = []
    for group in args.contenders.split(","):
        if group not in GROUPS:
            parser.error(f"unknown contender group {group!r}; known: {', '.join(GROUPS)}")
        group_factories, group_ratios = GROUPS[group]()
        factories.update(group_factories)  # a contender in two groups is built once
        ratios.extend(group_ratios)
    if args.with_gemm:
        other = f"AEAP N=1 {args.with_gemm} GEMMs"
        factories[other] = lambda a: on_backend(
            make_aeap(a.env, a.learning_starts, a.seed, 1), a.with_gemm
        )
        ratios.append((f"N=1 / N=1 on {args.with_gemm} GEMMs", "AEAP N=1", other, 0.0))
    if args.with_torch_adam:
        factories["AEAP N=1 torch.optim.Adam"] = lambda a: make_aeap(
            a.env, a.learning_starts, a.seed, 1, torch_adam=True
        )
        ratios.append(
            ("FusedAdam / torch.optim.Adam", "AEAP N=1", "AEAP N=1 torch.optim.Adam", 0.0)
        )
    contenders = {name: make(args) for name, make in factories.items()}
    for learn in contenders.values():
        learn(args.learning_starts + args.warmup)
    wall: dict[str, list[float]] = {name: [] for name in contenders}
    cpu: dict[str, list[float]] = {name: [] for name in contenders}
    for _ in range(args.repeats):
        for name, learn in contenders.items():
            start, start_cpu = time.perf_counter(), time.process_time()
            learn(args.steps)
            wall[name].append(args.steps / (time.perf_counter() - start))
            cpu[name].append(args.steps / (time.process_time() - start_cpu))

    print(
        f"# {args.env}, groups {args.contenders}, net {HIDDEN} (the simba group: each at its "
        f"defaults), batch {BATCH}, torch threads {args.threads}, "
        f"{args.repeats} windows of {args.steps} steps"
    )
    facts = cpu_facts()
    print(
        f"# CPU: {cpu_model()} ({os.cpu_count()} cores; {facts.vendor} family {facts.family} "
        f"model {facts.model}, L2 {facts.l2_bytes} B), torch {torch.__version__}, native GEMMs "
        f"on {gemm.backend()}"
    )
    print(f"# load average at end: {os.getloadavg()[0]:.2f}")
    print_table("wall-clock steps/s", wall, ratios)
    print_table("steps per process CPU-second (less sensitive to other load)", cpu, ratios)


def print_table(title: str, rates: dict[str, list[float]], ratios: list[Ratio]) -> None:
    median = {name: statistics.median(r) for name, r in rates.items()}
    print(f"\n{title}\n| contender | median | windows |\n|---|---|---|")
    for name, r in rates.items():
        print(f"| {name} | {median[name]:.3g} | {', '.join(f'{x:.3g}' for x in r)} |")
    for label, num, den, target in ratios:
        paired = [a / b for a, b in zip(rates[num], rates[den], strict=True)]
        wanted = f" (target >= {target})" if target else ""
        print(
            f"{label}: ratio of medians {median[num] / median[den]:.3g}{wanted}; paired by "
            f"round: median {statistics.median(paired):.3g} "
            f"(range {min(paired):.3g} to {max(paired):.3g})"
        )


if __name__ == "__main__":
    main()
