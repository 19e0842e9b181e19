"""Unfair timing marks and the CPU clock, on synthetic runs with hand-set conditions."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest

from benchsuite.report.command import report_command
from benchsuite.report.dataset import FinalRule, build_dataset
from benchsuite.report.figures import wallclock_figure
from benchsuite.report.loader import load_results
from benchsuite.report.tables import UNFAIR_MARK, efficiency_table
from benchsuite.report.timing import (
    CO_RUNNER_GAP_LIMIT,
    SHARE_RATIO_LIMIT,
    SPLIT,
    CellConditions,
    timing_conditions,
    train_time,
    unfair_reason,
    usual_cpu,
)
from benchsuite.store.results import cpu_kind
from tests.support.standard_results import write_results
from tests.support.synthetic import SyntheticRun, run_dir


def _set_conditions(root: Path, spec: SyntheticRun, **fields: object) -> None:
    path = run_dir(root, spec) / "summary.json"
    path.write_text(json.dumps({**json.loads(path.read_text()), **fields}))


def _grid(root: Path, conditions: dict[str, dict], recorded: bool = True) -> Path:
    """td3, aeap and sac x 2 seeds on Hopper-v5, each algorithm's summaries given ``conditions``;
    ``recorded`` False: runs from before conditions were recorded, but for those given."""
    specs = [
        SyntheticRun(a, "Hopper-v5", s, conditions=recorded)
        for a in ("td3", "aeap", "sac")
        for s in range(2)
    ]
    write_results(root, specs)
    for spec in specs:
        _set_conditions(root, spec, **conditions.get(spec.algo, {}))
    return root


def _verdicts(root: Path) -> dict[str, str | None]:
    data = build_dataset(load_results(root).runs, FinalRule())
    return {m: c.unfair for (_, m), c in timing_conditions(data).items()}


FAIR = {"cpu_share_mean": 0.98, "co_runners_mean": 1.0}


def test_less_cpu_is_marked_only_on_the_disadvantaged_side(tmp_path: Path) -> None:
    starved = {"cpu_share_mean": 0.98 / (SHARE_RATIO_LIMIT + 0.05), "co_runners_mean": 1.0}
    verdicts = _verdicts(_grid(tmp_path, {"td3": starved, "aeap": FAIR, "sac": FAIR}))
    assert verdicts["aeap"] is None and verdicts["sac"] is None
    assert (verdicts["td3"] or "").startswith("less CPU: share 0.75 vs 0.98")


def test_just_within_the_thresholds_is_fair(tmp_path: Path) -> None:
    close = {
        "cpu_share_mean": 0.98 / (SHARE_RATIO_LIMIT - 0.05),
        "co_runners_mean": 1.0 + CO_RUNNER_GAP_LIMIT - 0.1,
    }
    verdicts = _verdicts(_grid(tmp_path, {"td3": close, "aeap": FAIR, "sac": FAIR}))
    assert set(verdicts.values()) == {None}


def test_more_co_runners_is_marked(tmp_path: Path) -> None:
    crowded = {"cpu_share_mean": 0.98, "co_runners_mean": 1.0 + CO_RUNNER_GAP_LIMIT + 0.1}
    verdicts = _verdicts(_grid(tmp_path, {"td3": FAIR, "aeap": crowded, "sac": FAIR}))
    assert verdicts["td3"] is None and verdicts["sac"] is None
    assert verdicts["aeap"] == "more co-runners: 1.6 vs 1.0 (sac)"


def test_runs_without_conditions_are_not_compared(tmp_path: Path) -> None:
    # Only td3's runs have conditions (aeap's and sac's predate them): nothing to compare with.
    starved = {"cpu_share_mean": 0.3, "co_runners_mean": 1.0}
    verdicts = _verdicts(_grid(tmp_path, {"td3": starved}, recorded=False))
    assert set(verdicts.values()) == {None}


def test_unfair_reason_names_both_causes() -> None:
    cell = CellConditions(cpu_share=0.4, cpu_share_std=0.0, co_runners=2.0, exclusive=0, runs=3)
    reason = unfair_reason(cell, (0.9, "sac"), (0.0, "td3"))
    assert reason == "less CPU: share 0.40 vs 0.90 (sac); more co-runners: 2.0 vs 0.0 (td3)"
    assert unfair_reason(cell, (0.45, "sac"), (1.6, "td3")) is None


def _machines(*pairs: tuple[int, str]) -> list[dict]:
    return [{"step": step, "cpu": cpu, "hostname": "h", "cpu_count": 2, "torch_threads": 1}
            for step, cpu in pairs]


def test_runs_on_another_cpu_are_marked_on_either_clock(tmp_path: Path) -> None:
    """aeap's seed 0 was resumed on another CPU model; sac's runs predate the machines record,
    so the CPU that finished them (fingerprint) stands for them."""
    root = _grid(tmp_path / "r", {a: FAIR for a in ("td3", "aeap", "sac")})
    xeon, epyc = "Intel Xeon T", "AMD EPYC T"  # not this machine's name (its fingerprint's)
    for seed in range(2):
        _set_conditions(root, SyntheticRun("td3", "Hopper-v5", seed), machines=_machines((0, xeon)))
        resumed = _machines((0, xeon), (5000, epyc)) if seed == 0 else _machines((0, xeon))
        _set_conditions(root, SyntheticRun("aeap", "Hopper-v5", seed), machines=resumed)
        sac = run_dir(root, SyntheticRun("sac", "Hopper-v5", seed)) / "summary.json"
        old = json.loads(sac.read_text())
        del old["machines"]
        predating = {
            k: v for k, v in old["fingerprint"].items() if k not in ("cpu_kind", "cpu_facts")
        }
        sac.write_text(json.dumps({**old, "fingerprint": {**predating, "cpu": xeon}}))
    reason = f"other CPU: 1 of 2 runs trained on {epyc} (most of the task's runs: {xeon})"
    assert _verdicts(root) == {"td3": None, "aeap": reason, "sac": None}
    for clock in ("wall", "cpu"):  # a CPU-second of another CPU is another unit too
        rows = _efficiency(root, tmp_path / clock, clock=clock)
        assert rows["unfair"].to_dict() == {"td3": 0, "aeap": 1, "sac": 0}
        assert rows.loc["aeap", "unfair_reason"] == reason
        assert rows["cpu_models"].to_dict() == {"td3": xeon, "aeap": f"{xeon}; {epyc}", "sac": xeon}
        notes = (tmp_path / clock / "notes.txt").read_text()
        assert f"CPU models that trained these runs: {epyc}; {xeon}" in notes
    assert _shown_efficiency(root)["aeap †"]["Timing"] == f"unfair: {reason}"


def test_one_cpu_model_marks_nothing_and_a_tie_has_no_usual_model() -> None:
    def cell(*models: tuple[str, ...]) -> CellConditions:
        return CellConditions(cpu_share=1.0, cpu_share_std=0.0, co_runners=0.0, exclusive=0,
                              runs=len(models), run_cpus=models)

    assert usual_cpu([cell(("A",), ("A",)), cell(("A",))]) is None
    assert usual_cpu([cell(("B",)), cell(("A", "B"), ("A",))]) == SPLIT  # A: 2 runs, B: 2 runs
    assert usual_cpu([cell(("B",)), cell(("A",), ("A",)), cell(("C",))]) == "A"
    assert usual_cpu([cell(("B",), ("B",)), cell(("A",))]) == "B"
    assert usual_cpu([cell((), ())]) is None  # nothing known
    split = [cell(("A",), ("A",)), cell(("B",), ("B",)), cell(())]
    reasons = [unfair_reason(c, (1.0, "x"), (0.0, "x"), usual_cpu(split)) for c in split]
    assert reasons[:2] == [
        "other CPU: the task's runs split evenly between CPU models; this cell's trained on A",
        "other CPU: the task's runs split evenly between CPU models; this cell's trained on B",
    ]
    assert reasons[2] is None  # no CPU known: nothing to compare


def _efficiency(root: Path, out: Path, **kwargs: object) -> pd.DataFrame:
    """The efficiency table's tidy CSV, indexed by algorithm."""
    assert report_command(root, fmt="csv", out=out, figures=False, reps=50, **kwargs) == 0
    return pd.read_csv(out / "efficiency.csv").set_index("algorithm")


def _shown_efficiency(root: Path) -> dict[str, dict[str, str]]:
    """The efficiency table's display cells (md, LaTeX, HTML), by algorithm label."""
    table = efficiency_table(build_dataset(load_results(root).runs, FinalRule()))
    return {
        row.cells[1].text: {h: c.text for h, c in zip(table.header, row.cells, strict=True)}
        for row in table.rows
    }


def test_efficiency_table_marks_notes_and_cpu_clock(tmp_path: Path) -> None:
    starved = {"cpu_share_mean": 0.5, "co_runners_mean": 1.0, "time_train_cpu_s": 10.0}
    fair = {**FAIR, "time_train_cpu_s": 20.0, "exclusive": True}
    root = _grid(tmp_path / "r", {"td3": starved, "aeap": fair, "sac": fair})
    rows = _efficiency(root, tmp_path / "wall")
    assert set(rows.index) == {"td3", "aeap", "sac"}
    assert rows["unfair"].to_dict() == {"td3": 1, "aeap": 0, "sac": 0}
    assert rows.loc["td3", "unfair_reason"] == "less CPU: share 0.50 vs 0.98 (sac)"
    assert rows.loc["aeap", "exclusive_runs"] == 2 and rows.loc["td3", "exclusive_runs"] == 0
    assert rows.loc["td3", "cpu_share_mean"] == 0.5 and rows.loc["td3", "cpu_share_std"] == 0
    assert rows.loc["sac", "co_runners_mean"] == 1.0 and "train_time_s_mean" in rows
    notes = (tmp_path / "wall" / "notes.txt").read_text()
    assert f"> {SHARE_RATIO_LIMIT}" in notes and "4 done runs were made by" in notes
    shown = _shown_efficiency(root)  # the display keeps its marks and formatted cells
    assert shown["td3 †"]["Timing"] == "unfair: less CPU: share 0.50 vs 0.98 (sac)"
    assert shown["aeap"]["Timing"] == "exclusive 2 of 2" and shown["sac"]["Co-runners"] == "1.0"
    assert shown["td3 †"]["CPU share"] == "0.50 ± 0.00"

    cpu = _efficiency(root, tmp_path / "cpu", clock="cpu")
    assert cpu.loc["td3", "train_time_cpu_s_mean"] == 10.0
    assert cpu.loc["sac", "train_time_cpu_s_mean"] == 20.0
    assert cpu.loc["sac", "train_steps_per_cpu_s_mean"] == 500.0  # 10,000 steps / 20 CPU-s
    assert cpu.loc["sac", "train_steps_per_cpu_s_std"] == 0.0 and "train_time_s_mean" not in cpu


def test_bad_clock_is_refused(tmp_path: Path) -> None:
    root = _grid(tmp_path / "r", {})
    assert report_command(root, out=tmp_path / "o", figures=False, clock="gpu") == 2


def test_wallclock_figure_marks_the_unfair_mean(tmp_path: Path) -> None:
    starved = {"cpu_share_mean": 0.5, "co_runners_mean": 1.0}
    root = _grid(tmp_path / "r", {"td3": starved, "aeap": FAIR, "sac": FAIR})
    data = build_dataset(load_results(root).runs, FinalRule())
    fig = wallclock_figure(data, clock="cpu")
    (ax,) = fig.axes
    means = {c.get_label(): c for c in ax.collections if not c.get_label().startswith("_")}
    assert set(means) == {f"td3 {UNFAIR_MARK}", "aeap", "sac"}
    hollow = means[f"td3 {UNFAIR_MARK}"]
    assert hollow.get_facecolor().size == 0  # fc="none": a hollow square
    assert all(means[m].get_facecolor().size > 0 for m in ("aeap", "sac"))
    td3_runs = data.done_runs("Hopper-v5", "td3")
    assert hollow.get_offsets()[0][0] == pytest.approx(
        sum(train_time(r, "cpu") for r in td3_runs) / len(td3_runs)
    )
    assert [t.get_text() for t in ax.texts] == [
        f"{UNFAIR_MARK} unfair timing (1): see the efficiency table"
    ]
    assert ax.get_xlabel() == "training time [CPU-s]"
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert f"td3 {UNFAIR_MARK}" in legend


@pytest.mark.slow
def test_wallclock_figure_is_drawn_with_a_mark(tmp_path: Path) -> None:
    root = _grid(tmp_path / "r", {"td3": {"cpu_share_mean": 0.5}, "aeap": FAIR})
    assert report_command(root, fmt="md", out=tmp_path / "o", reps=50, clock="cpu") == 0
    assert (tmp_path / "o" / "figures" / "return_vs_wallclock.png").stat().st_size > 0


def test_wallclock_figure_turns_log_when_costs_span_a_decade(tmp_path: Path) -> None:
    """SimBa's 3 CPU-hours beside AEAP's 7 CPU-minutes: on a linear axis every other
    algorithm would sit in the first tenth. Beyond a 10x span the axis is logarithmic (and
    labelled so); within it, linear."""
    root = _grid(tmp_path / "r", {"td3": FAIR, "aeap": FAIR, "sac": FAIR})
    data = build_dataset(load_results(root).runs, FinalRule())
    (ax,) = wallclock_figure(data, clock="cpu").axes
    assert ax.get_xscale() == "linear" and ax.get_xlabel() == "training time [CPU-s]"
    runs = data.done_runs("Hopper-v5", "sac")
    cheapest = min(train_time(r, "cpu") for m in data.methods
                   for r in data.done_runs("Hopper-v5", m))
    for spec in (SyntheticRun("sac", "Hopper-v5", s) for s in range(len(runs))):
        _set_conditions(root, spec, time_train_cpu_s=30 * cheapest)
    data = build_dataset(load_results(root).runs, FinalRule())
    (ax,) = wallclock_figure(data, clock="cpu").axes
    assert ax.get_xscale() == "log" and ax.get_xlabel() == "training time [CPU-s, log scale]"


def test_cpus_of_one_model_name_and_another_microarchitecture_are_told_apart(
    tmp_path: Path,
) -> None:
    """Virtual machines name a Zen 1 and a Zen 5 alike ("AMD EPYC"); the recorded kind (family,
    model, vector ISA) tells them apart, so a CPU-second of the one is not taken for the other's."""
    root = _grid(tmp_path / "r", {a: FAIR for a in ("td3", "aeap", "sac")})
    zen5, zen1 = (
        {"step": 0, "cpu": "AMD EPYC", "hostname": "h", "cpu_count": 2, "torch_threads": 1,
         "cpu_kind": cpu_kind("AMD EPYC", family, model, isa)}
        for family, model, isa in ((26, 2, "AVX512"), (23, 1, "AVX2"))
    )
    for seed in range(2):
        for algo in ("td3", "sac"):
            _set_conditions(root, SyntheticRun(algo, "Hopper-v5", seed), machines=[zen5])
        _set_conditions(root, SyntheticRun("aeap", "Hopper-v5", seed), machines=[zen1])
    reason = (
        "other CPU: 2 of 2 runs trained on AMD EPYC (family 23 model 1, AVX2) (most of the task's "
        "runs: AMD EPYC (family 26 model 2, AVX512))"
    )
    assert _verdicts(root) == {"td3": None, "aeap": reason, "sac": None}
