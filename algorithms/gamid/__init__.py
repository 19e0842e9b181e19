"""``gamid`` and ``gamid-pruned``: GAMID's fixed-size actor ensemble, and GAMID with pruning.

One learner (:class:`GAMIDLearner`) on the shared off-policy runtime, two plugins: ``gamid``
(the fixed-size ensemble the AEAP paper compares against, Table 2 and Fig. 7) and
``gamid-pruned`` (the same learner with the shared pruning section, Fig. 6 and Fig. 14; the
runtime prunes it). Presets: the AEAP paper's Table 1 epsilons. Per-environment defaults, each
with its source: ``algorithms/hyperparams/gamid.yml``.
"""

from algorithms.gamid.config import GAMIDConfig, GAMIDPrunedConfig
from algorithms.gamid.learner import GAMIDLearner
from algorithms.off_policy_config import HYPERPARAMS
from benchsuite import AlgorithmPlugin, Capabilities
from benchsuite.offpolicy import PRUNING_ABLATION_PRESETS, offpolicy_builder

build_gamid = offpolicy_builder(GAMIDLearner)

CAPABILITIES = Capabilities(action_spaces=("box",), goal_conditioned=True, ensemble=True)
EPSILON_PRESETS = {
    # The AEAP paper's Table 1: epsilon = 1/N, 1/(2N), 1/(10N) (the default).
    "eps-1/N": {"epsilon": None, "epsilon_scale": 1.0},
    "eps-1/2N": {"epsilon": None, "epsilon_scale": 0.5},
    "eps-1/10N": {"epsilon": None, "epsilon_scale": 0.1},
}

GAMID_PLUGIN = AlgorithmPlugin(
    name="gamid",
    description="GAMID: actor ensemble, epsilon-greedy by the critic, diversity-regularised",
    config_cls=GAMIDConfig,
    build=build_gamid,
    capabilities=CAPABILITIES,
    presets=EPSILON_PRESETS,
    env_overrides_file=HYPERPARAMS / "gamid.yml",
)

GAMID_PRUNED_PLUGIN = AlgorithmPlugin(
    name="gamid-pruned",
    description="GAMID with AEAP's adaptive pruning (performance and redundancy rules)",
    config_cls=GAMIDPrunedConfig,
    build=build_gamid,
    capabilities=CAPABILITIES,
    presets={**EPSILON_PRESETS, **PRUNING_ABLATION_PRESETS},
    env_overrides_file=HYPERPARAMS / "gamid.yml",
)

__all__ = [
    "GAMID_PLUGIN",
    "GAMID_PRUNED_PLUGIN",
    "GAMIDConfig",
    "GAMIDLearner",
    "GAMIDPrunedConfig",
    "build_gamid",
]
