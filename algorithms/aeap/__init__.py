"""``aeap``: Actor Ensemble with Adaptive Pruning (the AEAP paper, Algorithm 1).

Presets: ``conservative`` (N=3, c=1.0) and ``aggressive`` (N=7, c=1.5, also the defaults).
Per-environment Zoo overrides live in ``algorithms/hyperparams/aeap.yml``.
"""

from pathlib import Path

from algorithms.aeap.agent import AEAPAgent, Batch, build_aeap
from algorithms.aeap.config import AEAPConfig, PruningConfig
from benchsuite import AlgorithmPlugin, Capabilities

AEAP_PLUGIN = AlgorithmPlugin(
    name="aeap",
    description="AEAP: actor ensemble with dual-randomized selection and adaptive pruning",
    config_cls=AEAPConfig,
    build=build_aeap,
    capabilities=Capabilities(action_spaces=("box",), goal_conditioned=True, ensemble=True),
    presets={
        "conservative": {"n_actors": 3, "c": 1.0},
        "aggressive": {"n_actors": 7, "c": 1.5},
    },
    env_overrides_file=Path(__file__).parent.parent / "hyperparams" / "aeap.yml",
)

__all__ = [
    "AEAP_PLUGIN",
    "AEAPAgent",
    "AEAPConfig",
    "Batch",
    "PruningConfig",
    "build_aeap",
]
