"""The paper's Table 2 finds an experiment file's variants by the algorithm they run.

The reference study names its AEAP runs `aeap-conservative` / `aeap-aggressive` (variants of
plugin `aeap` with presets), not `aeap[conservative]`; their rows must still meet the paper's
AEAP(N=3) / AEAP(N=7) columns. Checked on the committed demo runs (real harness output).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from benchsuite.report.dataset import FinalRule, build_dataset, method_label
from benchsuite.report.loader import load_results
from benchsuite.report.paper import PaperTable, paper_comparison_table

DEMO = Path(__file__).resolve().parents[2] / "results" / "reference" / "demo"


def test_variants_meet_the_paper_column_of_their_plugin_and_preset() -> None:
    loaded = load_results(DEMO)
    assert {(r.algo, r.plugin, r.preset) for r in loaded.runs if r.algo.startswith("aeap")} == {
        ("aeap-aggressive", "aeap", "aggressive"),
        ("aeap-conservative", "aeap", "conservative"),
    }
    paper = PaperTable(
        source="test",
        budget_steps=1_000_000,
        columns={
            "TD3": ["td3"],
            "AEAP(N=3)": ["aeap[conservative]"],
            "AEAP(N=7)": ["aeap", "aeap[aggressive]"],
        },
        values={"Pendulum-v1": {"TD3": (-150.0, 5.0), "AEAP(N=3)": (-140.0, 4.0),
                                "AEAP(N=7)": (-145.0, 3.0)}},
    )
    table = paper_comparison_table(build_dataset(loaded.runs, FinalRule("lastK", 3)), paper)
    columns = {row.cells[1].text: row.cells[5].text for row in table.rows}
    assert columns == {
        "aeap-aggressive": "AEAP(N=7)",
        "aeap-conservative": "AEAP(N=3)",
        "td3": "TD3",
    }


def test_a_variant_is_labelled_by_its_name_and_a_plugin_preset_by_plugin_and_preset() -> None:
    """`aeap-aggressive` (a variant: its name stands for plugin aeap, preset aggressive) needs
    no `[aggressive]`; `bench run --algo aeap --preset aggressive` runs under the plugin's name,
    so its label says which preset; a run written before config.yaml named its plugin keeps
    `algo[preset]`, as no variant can be told from it."""
    run = next(r for r in load_results(DEMO).runs if r.algo == "aeap-aggressive")
    assert method_label(run, many_experiments=False) == "aeap-aggressive"
    assert method_label(run, many_experiments=True) == "demo/aeap-aggressive"
    assert method_label(replace(run, algo="aeap"), many_experiments=False) == "aeap[aggressive]"
    unrecorded = replace(run, plugin=None)
    assert method_label(unrecorded, many_experiments=False) == "aeap-aggressive[aggressive]"
    assert method_label(replace(run, preset=None), many_experiments=False) == "aeap-aggressive"


ABLATION = DEMO.parent / "pruning_ablation"


def test_a_variant_without_preset_does_not_borrow_the_default_column() -> None:
    """`aeap-n3-c0.5` (aeap with n_actors 3, no preset) is not the paper's AEAP(N=7), although
    plain `aeap` (whose defaults are the aggressive N=7 setting) is."""
    loaded = load_results(ABLATION)
    assert loaded.runs and all(r.plugin == "aeap" and r.preset is None for r in loaded.runs)
    table = paper_comparison_table(build_dataset(loaded.runs, FinalRule("lastK", 3)))
    assert table.rows == []
