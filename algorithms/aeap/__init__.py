"""``aeap``: Actor Ensemble with Adaptive Pruning (the AEAP paper, Algorithm 1).

Presets: ``conservative`` (N=3, c=1.0) and ``aggressive`` (N=7, c=1.5, also the defaults).
Per-environment Zoo overrides are TD3's (``algorithms/hyperparams/td3.yml``): AEAP runs on the
same TD3 base, so td3 and aeap run on equal terms.
"""

from algorithms.aeap.agent import AEAPAgent, Batch, build_aeap
from algorithms.aeap.config import AEAPConfig, PruningConfig
from algorithms.off_policy_config import HYPERPARAMS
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
    env_overrides_file=HYPERPARAMS / "td3.yml",
)

__all__ = [
    "AEAP_PLUGIN",
    "AEAPAgent",
    "AEAPConfig",
    "Batch",
    "PruningConfig",
    "build_aeap",
]
