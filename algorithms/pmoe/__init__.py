"""``pmoe`` and ``pmoe-pruned``: Probabilistic Mixture-of-Experts SAC (Ren et al. 2021).

One learner (:class:`PMOELearner`) on the shared off-policy runtime, two plugins: ``pmoe``
(K fixed experts) and ``pmoe-pruned`` (the same learner with the shared pruning component, the
AEAP paper's Fig. 6 and Fig. 14). Per-environment overrides: ``algorithms/hyperparams/pmoe.yml``
(the Zoo's sac.yml entries, as ``sac``, so sac and pmoe run on equal terms). Presets:
``reference`` (the settings of the reference script ``pmoe_sac.py``, ``docs/pmoe.md``); for
``pmoe-pruned`` also ``performance-only`` and ``redundancy-only`` (the paper's pruning
ablation; both rules on is the default, neither is plain ``pmoe``).
"""

from algorithms.off_policy_config import HYPERPARAMS
from algorithms.pmoe.config import PMOEConfig, PMOEPrunedConfig
from algorithms.pmoe.learner import PMOELearner
from benchsuite import AlgorithmPlugin, Capabilities
from benchsuite.offpolicy import PRUNING_ABLATION_PRESETS, offpolicy_builder

build_pmoe = offpolicy_builder(PMOELearner)

REFERENCE_PRESET = {
    # quantumiracle/Popular-RL-Algorithms pmoe_sac.py: K = 2, hidden 512 (critics: 3 layers;
    # its actor trunk has 4, see docs/pmoe.md), batch 300, soft_tau 1e-2, rewards standardised
    # per batch and scaled by 10, updates once the buffer holds more than one batch.
    "n_experts": 2,
    "net_arch": [512, 512, 512],
    "batch_size": 300,
    "tau": 0.01,
    "batch_reward_norm": True,
    "reward_scale": 10.0,
    "learning_starts": 300,
}
_CAPS = Capabilities(action_spaces=("box",), goal_conditioned=True, ensemble=True)

PMOE_PLUGIN = AlgorithmPlugin(
    name="pmoe",
    description="PMOE: SAC with a gated mixture of K tanh-Gaussian experts (Ren et al. 2021)",
    config_cls=PMOEConfig,
    build=build_pmoe,
    capabilities=_CAPS,
    presets={"reference": REFERENCE_PRESET},
    env_overrides_file=HYPERPARAMS / "pmoe.yml",
)

PMOE_PRUNED_PLUGIN = AlgorithmPlugin(
    name="pmoe-pruned",
    description="PMOE with AEAP's adaptive pruning of experts (performance and redundancy)",
    config_cls=PMOEPrunedConfig,
    build=build_pmoe,
    capabilities=_CAPS,
    presets={"reference": REFERENCE_PRESET, **PRUNING_ABLATION_PRESETS},
    env_overrides_file=HYPERPARAMS / "pmoe.yml",
)

__all__ = [
    "PMOE_PLUGIN",
    "PMOE_PRUNED_PLUGIN",
    "PMOEConfig",
    "PMOELearner",
    "PMOEPrunedConfig",
    "build_pmoe",
]
