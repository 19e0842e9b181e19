"""`report_command` over synthetic results: content, every output format, bad input."""

from __future__ import annotations

import base64
import io
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import matplotlib.image
import numpy as np
import pandas as pd
import pytest
from rich.console import Console

from benchsuite.report import report_command
from benchsuite.store.results import read_jsonl
from tests.support.synthetic import SyntheticRun, write_runs

REPS = 200
TABLES = ("table2", "aggregate", "improvement", "efficiency", "equal_compute", "selection",
          "prune_events", "pruning_checks", "not_done", "bandit")


def _run(results: Path, out: Path, **kwargs: object) -> tuple[int, str]:
    console = Console(file=io.StringIO(), width=200)
    status = report_command(results, out=out, console=console, reps=REPS, **kwargs)  # type: ignore[arg-type]
    return status, console.file.getvalue()  # type: ignore[attr-defined]


@pytest.fixture(scope="module")
def html_report(module_results: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The html report with figures, built once for the module."""
    out = tmp_path_factory.mktemp("html")
    status, _ = _run(module_results, out, fmt="html", figures=True)
    assert status == 0
    return out


def _frame(path: Path) -> pd.DataFrame:
    return pd.read_csv(path)


def test_md_report_prints_tables_and_warnings(
    module_results: Path, damaged: dict[str, str], tmp_path: Path
) -> None:
    status, text = _run(module_results, tmp_path / "report", fmt="md", figures=False)
    assert status == 0
    assert "Final performance (Table 2)" in text and "Probability of improvement" in text
    assert "truncated last line" in text and damaged["truncated"] in text
    assert "no summary.json" in text
    assert "18 runs (15 done, 1 failed, 2 unfinished)" in text
    assert {p.name for p in (tmp_path / "report").iterdir()} == {f"{t}.md" for t in TABLES}
    md = (tmp_path / "report" / "table2.md").read_text()
    assert "mean of the last 3 evaluations" in md
    not_done = (tmp_path / "report" / "not_done.md").read_text()
    assert not_done.count("| failed ") == 1 and not_done.count("| unfinished ") == 2


def test_a_run_in_progress_is_listed_as_running(tmp_path: Path) -> None:
    """Mid-grid: of two runs without a summary, the one whose lock a process holds is
    running, the other (killed, say) unfinished."""
    from benchsuite.store.lock import RunLock

    live, dead = write_runs(tmp_path / "results", [
        SyntheticRun("simba", "Hopper-v5", seed, summary=None) for seed in (0, 1)])
    lock = RunLock(live)
    assert lock.acquire()
    try:
        status, _ = _run(tmp_path / "results", tmp_path / "out", fmt="csv", figures=False)
    finally:
        lock.release()
    assert status == 0
    rows = _frame(tmp_path / "out" / "not_done.csv").set_index("seed")
    assert rows.loc[0, "status"] == "running" and rows.loc[1, "status"] == "unfinished"


def test_table2_cells_counts_and_marks(module_results: Path, tmp_path: Path) -> None:
    status, _ = _run(module_results, tmp_path, fmt="md", figures=False)
    assert status == 0
    md = (tmp_path / "table2.md").read_text()
    rows = {line.split(" | ")[0].lstrip("| "): line for line in md.splitlines()}
    # Versions are separate rows, grouped by family; goal task says it is a success rate.
    assert "| **MuJoCo** |" in md and "| **Fetch** |" in md
    assert md.index("**MuJoCo**") < md.index("| Hopper-v4 ") < md.index("**Fetch**")
    v5 = rows["Hopper-v5"].split(" | ")
    assert v5[1].startswith("**") and "(n=3; 1 of 4 failed)**" in v5[1]  # aeap: best
    assert v5[2].startswith("_") and "(n=3; 1 of 4 unfinished)_" in v5[2]  # td3: second
    assert "(n=1; 1 of 2 unfinished)" in rows["FetchPush-v4 (success rate)"]
    assert rows["Bandit1D-v0"].rstrip(" |").endswith("| -")
    assert 2500 < float(v5[1].strip("*").split(" ± ")[0]) < 4000


def test_table2_csv_is_tidy(module_results: Path, tmp_path: Path) -> None:
    status, _ = _run(module_results, tmp_path, fmt="csv", figures=False)
    assert status == 0
    frame = _frame(tmp_path / "table2.csv").set_index(["task", "algorithm"])
    for column in ("mean", "std", "n", "runs", "failed", "unfinished"):
        assert pd.api.types.is_numeric_dtype(frame[column]), column
    aeap, td3 = frame.loc[("Hopper-v5", "aeap")], frame.loc[("Hopper-v5", "td3")]
    assert (aeap["n"], aeap["runs"], aeap["failed"], aeap["unfinished"]) == (3, 4, 1, 0)
    assert (td3["n"], td3["runs"], td3["failed"], td3["unfinished"]) == (3, 4, 0, 1)
    assert (aeap["rank_mark"], td3["rank_mark"]) == ("best", "second")
    assert 2500 < aeap["mean"] < 4000 and aeap["std"] > 0
    assert aeap["family"] == "MuJoCo" and aeap["score"] == "eval_return_mean"
    assert frame.loc[("FetchPush-v4", "aeap"), "score"] == "eval_success_rate"
    assert ("Bandit1D-v0", "td3") not in frame.index  # no runs: no record


def test_final_mode_changes_scores(module_results: Path, tmp_path: Path) -> None:
    scores = {}
    for mode in ("last", "best"):
        status, _ = _run(module_results, tmp_path / mode, fmt="csv", final=mode, figures=False)
        assert status == 0
        frame = _frame(tmp_path / mode / "table2.csv").set_index(["task", "algorithm"])
        scores[mode] = frame.loc[("Hopper-v4", "td3"), "mean"]
        notes = (tmp_path / mode / "notes.txt").read_text()  # CSV has no room for notes
        assert ("the best evaluation" in notes) == (mode == "best")
    runs = [
        [line["eval_return_mean"] for line in read_jsonl(path)]
        for path in sorted(module_results.glob("**/Hopper-v4/td3/seed-*/metrics.jsonl"))
    ]
    assert len(runs) >= 2
    assert scores["last"] == pytest.approx(np.mean([r[-1] for r in runs]))
    assert scores["best"] == pytest.approx(np.mean([max(r) for r in runs]))
    assert scores["best"] > scores["last"]  # the synthetic curves are noisy: best beats last


def test_aggregate_and_improvement(module_results: Path, tmp_path: Path) -> None:
    status, _ = _run(module_results, tmp_path, fmt="csv", figures=False)
    assert status == 0
    agg = _frame(tmp_path / "aggregate.csv").set_index("algorithm")
    assert set(agg.index) == {"aeap", "td3"}
    assert agg.loc["aeap", "tasks"] == 3  # the bandit has no td3 run: left out
    aeap, td3 = agg.loc["aeap"], agg.loc["td3"]
    assert 0.0 <= td3["iqm_ci_low"] <= td3["iqm"] <= td3["iqm_ci_high"] <= 1.0
    assert 0.0 <= td3["mean_ci_low"] <= td3["mean"] <= td3["mean_ci_high"] <= 1.0
    # aeap has one done FetchPush run, so 1 run per task everywhere: no interval to give.
    assert aeap["runs_per_task"] == 1 and np.isnan(aeap["iqm_ci_low"])
    assert 0.0 <= aeap["iqm"] <= 1.0 and np.isnan(aeap["mean_ci_high"])
    # Its IQM over 1 run per task is shown, not ranked against td3's over 2.
    assert pd.isna(aeap["iqm_rank_mark"]) and pd.isna(aeap["mean_rank_mark"])
    assert td3["iqm_rank_mark"] == "best" and td3["mean_rank_mark"] == "best"
    notes = (tmp_path / "notes.txt").read_text()
    assert "Shown but not ranked (fewer runs per task): aeap (1 of 2)." in notes
    # Table 2's note gives the t-interval's width for the seed counts it has (td3: 2 seeds).
    assert "Half-width: with 2 seeds mean ± 8.98 sample std" in notes
    poi = _frame(tmp_path / "improvement.csv")
    assert list(zip(poi["algorithm_a"], poi["algorithm_b"], strict=True)) == [("aeap", "td3")]
    assert poi["ci_low"][0] <= poi["p_improvement"][0] <= poi["ci_high"][0]
    assert poi["p_improvement"][0] > 0.5
    expected = "aeap ahead" if poi["ci_low"][0] > 0.5 else "undecided"
    assert poi["verdict"][0] == expected


def test_an_algorithm_with_no_finished_run_leaves_the_aggregate_to_the_others(
    tmp_path: Path,
) -> None:
    """Mid-study: simba's runs are still going (no summary) on both Hopper tasks. The
    aggregate scores the others on the tasks they share and names simba as left out; it used
    to print no aggregate at all. Once simba's runs are done, it is in."""
    from tests.support.standard_results import standard_specs, write_results

    going = [SyntheticRun("simba", env, seed, level=3200.0, summary=None)
             for env in ("Hopper-v5", "Hopper-v4") for seed in range(2)]
    status, _ = _run(write_results(tmp_path / "results", standard_specs() + going),
                     tmp_path / "out", fmt="csv", figures=False)
    assert status == 0
    agg = _frame(tmp_path / "out" / "aggregate.csv").set_index("algorithm")
    assert set(agg.index) == {"aeap", "td3"} and set(agg["tasks"]) == {3}
    notes = (tmp_path / "out" / "notes.txt").read_text()
    assert "Algorithms left out (no finished run yet): simba." in notes
    done = [SyntheticRun("simba", env, seed, level=3200.0)
            for env in ("Hopper-v5", "Hopper-v4") for seed in range(2)]
    status, _ = _run(write_results(tmp_path / "done", standard_specs() + done),
                     tmp_path / "out-done", fmt="csv", figures=False)
    agg = _frame(tmp_path / "out-done" / "aggregate.csv").set_index("algorithm")
    assert status == 0 and set(agg.index) == {"aeap", "td3", "simba"}
    assert set(agg["tasks"]) == {2}  # simba has no FetchPush run: the two Hopper tasks


def test_one_finished_run_gets_no_interval(tmp_path: Path) -> None:
    """Mid-study: simba has one finished run per task. Its aggregate row has no interval (a
    bootstrap of one run would print a zero-width one), the CSV leaves the bounds empty, and
    the improvement table says what an interval against a single run means."""
    from tests.support.standard_results import standard_specs, write_results

    one = [SyntheticRun("simba", env, 0, level=3200.0) for env in ("Hopper-v5", "Hopper-v4")]
    status, text = _run(write_results(tmp_path / "results", standard_specs() + one),
                        tmp_path / "out", fmt="csv", figures=False)
    assert status == 0
    agg = _frame(tmp_path / "out" / "aggregate.csv").set_index("algorithm")
    assert agg.loc["simba", "runs_per_task"] == 1
    assert np.isnan(agg.loc["simba", "iqm_ci_low"]) and np.isnan(agg.loc["simba", "mean_ci_high"])
    assert not agg.drop(index="simba")[["iqm_ci_low", "iqm_ci_high"]].isna().any().any()
    notes = (tmp_path / "out" / "notes.txt").read_text()
    assert "1 run per task (aeap, simba): such a run adds no spread of its own" in notes
    status, text = _run(tmp_path / "results", tmp_path / "md", fmt="md", figures=False)
    assert status == 0 and "[no CI: 1 run]" in text
    # Its Table 2 and efficiency cells show the one value, not a std of 0 that reads as no
    # spread; the CSV keeps std = 0 beside n = 1.
    lines = (tmp_path / "md" / "table2.md").read_text().splitlines()
    header = _cells(next(line for line in lines if line.startswith("| Task ")))
    row = _cells(next(line for line in lines if line.startswith("| Hopper-v5 ")))
    shown = dict(zip(header, row, strict=True))
    # Shown, not ranked: its 2922 would be second against means of 3 seeds.
    assert re.fullmatch(r"\d+ \(n=1\)", shown["simba"]), shown
    assert re.match(r"\*\*\d+ ± \d+ \(n=3; ", shown["aeap"]), shown
    assert re.match(r"_\d+ ± \d+ \(n=3; ", shown["td3"]), shown
    table2_text = (tmp_path / "md" / "table2.md").read_text()
    assert "Shown but not ranked (fewer seeds): simba on Hopper-v4 (n=1 of 2), " in table2_text
    assert "simba on Hopper-v5 (n=1 of 3)" in table2_text
    lines = (tmp_path / "md" / "efficiency.md").read_text().splitlines()
    header = _cells(next(line for line in lines if line.startswith("| Task ")))
    simba = [dict(zip(header, _cells(line), strict=True)) for line in lines
             if line.startswith("| Hopper") and "| simba |" in line]
    assert simba and all(re.fullmatch(r"[\d.]+", r["Train time per run [s]"]) for r in simba)
    tidy = _frame(tmp_path / "out" / "table2.csv").set_index(["task", "algorithm"])
    assert tidy.loc[("Hopper-v5", "simba"), "n"] == 1
    assert tidy.loc[("Hopper-v5", "simba"), "std"] == 0


def _cells(line: str) -> list[str]:
    return [cell.strip() for cell in line.strip().strip("|").split("|")]


def test_spread_text_shows_one_value_alone() -> None:
    from benchsuite.report.tables import spread, spread_text

    assert spread_text([3.0, 1.0], ".1f") == "2.0 ± 1.0"
    assert spread_text([1234.0], ",.0f") == "1,234"
    assert spread_text([float("nan"), 5.0], ".2f") == "5.00"
    assert spread_text([float("nan")], ".2f") == "-"
    assert spread_text([], ".2f") == "-"
    # The numbers beside the text come from the same finite values (a NaN is no run).
    both = spread([float("nan"), 3.0, 1.0], ".1f")
    assert (both.n, both.mean, both.std, both.value) == (2, 2.0, 1.0, 2.0)
    one = spread([7.0, float("inf")], ".1f")
    assert (one.n, one.mean, one.std, one.text) == (1, 7.0, 0.0, "7.0")
    none = spread([float("nan")], ".1f")
    assert none.n == 0 and none.value is None and np.isnan(none.mean) and np.isnan(none.std)


def test_the_improvement_verdict_reads_the_interval_against_one_half() -> None:
    from benchsuite.report.tables import improvement_verdict

    assert improvement_verdict("aeap", "td3", 0.61, 0.97) == "aeap ahead"
    assert improvement_verdict("aeap", "td3", 0.02, 0.44) == "td3 ahead"
    assert improvement_verdict("aeap", "td3", 0.31, 0.74) == "undecided"
    assert improvement_verdict("aeap", "td3", 0.5, 0.9) == "undecided"  # 0.5 is no difference
    assert improvement_verdict("aeap", "td3", float("nan"), float("nan")) == "undecided"


def test_chosen_pairs_and_unknown_pair(module_results: Path, tmp_path: Path) -> None:
    status, text = _run(
        module_results, tmp_path, fmt="csv", figures=False, pairs=[("td3", "aeap"), ("td3", "nope")]
    )
    assert status == 0
    assert "pair td3:nope skipped" in text
    poi = _frame(tmp_path / "improvement.csv")
    assert list(zip(poi["algorithm_a"], poi["algorithm_b"], strict=True)) == [("td3", "aeap")]
    assert poi["p_improvement"][0] < 0.5


def test_efficiency_and_selection(module_results: Path, tmp_path: Path) -> None:
    _run(module_results, tmp_path, fmt="csv", figures=False)
    eff = _frame(tmp_path / "efficiency.csv").set_index(["task", "algorithm"])
    assert tuple(eff.loc[("Hopper-v5", "aeap"), ["runs_done", "runs"]]) == (3, 4)
    assert eff.loc[("Hopper-v5", "aeap"), "final_active_actors_mean"] == 2.0
    assert eff.loc[("Hopper-v5", "td3"), "final_active_actors_mean"] == 1.0
    assert eff["train_time_s_mean"].gt(0).all() and eff["train_steps_per_s_mean"].gt(0).all()
    sel = _frame(tmp_path / "selection.csv")
    assert set(sel["algorithm"]) == {"aeap"}
    shares = [sel[f"actor_{i}_share"][0] for i in range(3)]
    assert shares == sorted(shares, reverse=True) and sum(shares) == pytest.approx(1.0)


def test_latex_has_the_table_shape(module_results: Path, tmp_path: Path) -> None:
    _run(module_results, tmp_path, fmt="latex", figures=False)
    tex = (tmp_path / "table2.tex").read_text()
    spec = re.search(r"\\begin\{tabular\}\{([lc]+)\}", tex)
    assert spec is not None and len(spec.group(1)) == 3  # Task + aeap + td3
    body = tex.split(r"\hline")[2]  # between the header rule and the closing rule
    rows = [line for line in body.splitlines() if line.endswith(r"\\")]
    cell_rows = [r for r in rows if not r.startswith(r"\multicolumn")]
    assert len(cell_rows) == 4 and all(r.count(" & ") == 2 for r in cell_rows)
    assert r"\textbf{" in tex and r"\underline{" in tex and r"$\pm$" in tex
    assert tex.count(r"\begin{table}") == tex.count(r"\end{table}") == 1


def _figure_names(report: Path) -> set[str]:
    """The figures of the standard results: curves, scatter, active actors, pruning checks,
    selection, bandit, P(X > Y) of the pair; and interval estimates, profiles and IQM along
    training when the aggregate compares two or more algorithms."""
    names = {"learning_curves", "return_vs_wallclock", "active_actors", "pruning_checks",
             "selection_ratios", "bandit_positions", "probability_of_improvement"}
    ns = {"h": "http://www.w3.org/1999/xhtml"}
    rows = ET.parse(report / "aggregate.html").getroot().findall(".//h:tbody/h:tr", ns)
    if len(rows) >= 2:
        names |= {"interval_estimates", "performance_profiles", "sample_efficiency"}
    return names


def test_html_report_is_well_formed_with_embedded_pngs(html_report: Path) -> None:
    root = ET.parse(html_report / "report.html").getroot()
    ns = {"h": "http://www.w3.org/1999/xhtml"}
    assert len(root.findall(".//h:table", ns)) == len(TABLES)
    images = root.findall(".//h:img", ns)
    assert len(images) == len(_figure_names(html_report))
    for img in images:
        src = img.get("src", "")
        assert src.startswith("data:image/png;base64,")
        assert base64.b64decode(src.split(",", 1)[1])[:8] == b"\x89PNG\r\n\x1a\n"
    for table in TABLES:
        ET.parse(html_report / f"{table}.html")


def test_figures_are_png_and_pdf_that_open(html_report: Path) -> None:
    figures = html_report / "figures"
    names = _figure_names(html_report)
    assert {p.stem for p in figures.glob("*.png")} == names
    for name in names:
        image = matplotlib.image.imread(figures / f"{name}.png")
        assert image.ndim == 3 and image.shape[0] > 100 and image.shape[1] > 100
        assert (figures / f"{name}.pdf").read_bytes().startswith(b"%PDF")


def test_single_algorithm_without_ensembles_skips_empty_figures(tmp_path: Path) -> None:
    write_runs(tmp_path / "r", [SyntheticRun("td3", "Hopper-v5", s) for s in range(2)])
    status, _ = _run(tmp_path / "r", tmp_path / "out", fmt="md")
    assert status == 0
    assert {p.stem for p in (tmp_path / "out" / "figures").glob("*.png")} == {
        "learning_curves", "return_vs_wallclock"}
    assert "No ensemble runs" in (tmp_path / "out" / "selection.md").read_text()


@pytest.mark.parametrize("make", ["missing", "empty", "not_results"])
def test_bad_results_folder_exits_2(
    make: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "results"
    if make != "missing":
        folder.mkdir()
    if make == "not_results":
        (folder / "data.csv").write_text("a,b\n1,2\n")
    status, _ = _run(folder, tmp_path / "out", fmt="md")
    assert status == 2
    err = capsys.readouterr().err
    assert "does not exist" in err if make == "missing" else "no runs found" in err
    assert not (tmp_path / "out").exists()


def test_bad_arguments_exit_2(
    module_results: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert _run(module_results, tmp_path / "o", fmt="docx")[0] == 2
    assert _run(module_results, tmp_path / "o", final="median")[0] == 2
    assert _run(module_results, tmp_path / "o", last_k=0)[0] == 2
    assert "unknown format" in capsys.readouterr().err


def test_paper_table_beside_ours_labels_both_budgets(tmp_path: Path) -> None:
    specs = [SyntheticRun(a, "Hopper-v5", s) for a in ("td3", "aeap") for s in range(2)]
    write_runs(tmp_path / "r", specs)
    status, text = _run(tmp_path / "r", tmp_path / "out", fmt="csv", figures=False, paper=True)
    assert status == 0
    by_algo = _frame(tmp_path / "out" / "paper_table2.csv").set_index("algorithm")
    assert set(by_algo.index) == {"td3", "aeap"}
    td3 = by_algo.loc["td3"]
    assert (td3["paper_mean"], td3["paper_std"], td3["paper_steps"]) == (3499, 225, 1_000_000)
    assert by_algo.loc["aeap", "paper_column"] == "AEAP(N=7)"
    assert td3["our_steps_min"] == td3["our_steps_max"] < 1_000_000
    assert td3["ours_n"] == 2 and np.isfinite(td3["ours_mean"])
    md_status, _ = _run(tmp_path / "r", tmp_path / "md", fmt="md", figures=False, paper=True)
    md = (tmp_path / "md" / "paper_table2.md").read_text()
    assert md_status == 0 and "| 3499 ± 225 | TD3 | 1M |" in md
    notes = (tmp_path / "out" / "notes.txt").read_text()
    assert "AEAP paper, Table 2" in notes and "budget 1M steps" in notes


def test_an_algorithm_on_one_task_leaves_the_aggregate_rather_than_narrowing_it(
    tmp_path: Path,
) -> None:
    """A row being rerun (simba: one finished run on Hopper-v5 only) would narrow the pooled
    tasks to one for everybody; the aggregate keeps more (method, task) cells by leaving out
    the methods that miss a task, and names them with their task counts."""
    from tests.support.standard_results import standard_specs, write_results

    partial = [SyntheticRun("simba", "Hopper-v5", seed, level=3200.0) for seed in range(2)]
    status, _ = _run(write_results(tmp_path / "results", standard_specs() + partial),
                     tmp_path / "out", fmt="csv", figures=False)
    assert status == 0
    agg = _frame(tmp_path / "out" / "aggregate.csv").set_index("algorithm")
    tasks = set(_frame(tmp_path / "out" / "table2.csv")["task"])
    assert "simba" not in agg.index and set(agg["tasks"]) == {len(tasks)}
    notes = (tmp_path / "out" / "notes.txt").read_text()
    assert f"simba (1 of {len(tasks)} tasks)" in notes


def test_figure_libraries_are_imported_only_to_draw_figures() -> None:
    """Importing the report loads neither matplotlib nor seaborn and pandas (rliable's
    plot_utils): about a CPU-second of a cold process that draws no figure."""
    code = (
        "import sys; import benchsuite.report; "
        "print(sorted(m for m in ('matplotlib', 'seaborn', 'pandas') if m in sys.modules))"
    )
    found = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert found.stdout.strip() == "[]"
