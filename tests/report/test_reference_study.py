"""`bench report` on the committed reference studies and the docs' reading of them.

Real harness output from `bench run results/reference/paper_study.yaml` (every algorithm of
the paper on Hopper-v5 and Walker2d-v5 at 50k steps) and `walker2d_300k.yaml` (Walker2d-v5 at
300k steps, 7 seeds), committed run by run as each study advances. Each check recomputes its
expectation from the run files, so the test holds for whatever part of a study is committed:
Table 2 = each done run's last-K evaluation mean (K from the study file's rule),
the paper's columns reached by the variants, prune events per rule = events.jsonl, the CPU
train times = the summaries.
"""

from __future__ import annotations

import re
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import scipy.stats
from typer.testing import CliRunner

from benchsuite import cli
from benchsuite.grid.experiment import build_experiment, expand, load_experiment_file
from benchsuite.grid.ledger import plan
from benchsuite.store.results import (
    EVENTS_FILE,
    METRICS_FILE,
    RunState,
    find_run_dirs,
    read_config,
    read_jsonl,
    read_summary,
)
from tests.support.labels import report_label

REFERENCE = Path(__file__).resolve().parents[2] / "results" / "reference"
STUDY = REFERENCE / "paper_study"
LAST_K = 3


@dataclass(frozen=True)
class Study:
    """A committed MuJoCo study the docs quote: its folder, its final-score rule (the mean of
    the last ``last_k`` evaluations, fixed in its experiment file) and the budget its tables'
    headers name."""

    folder: str
    last_k: int
    budget: str


STUDIES = [Study("paper_study", 3, "50k"), Study("walker2d_300k", 5, "300k")]
MUJOCO = ("Hopper-v5", "Walker2d-v5")


@pytest.fixture(scope="module", params=STUDIES, ids=lambda s: s.folder)
def study(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory):
    """The study, the csv report of its committed runs, and its runs read straight from their
    files; a study with no committed run yet is skipped."""
    spec: Study = request.param
    folder = REFERENCE / spec.folder
    if not folder.is_dir():
        pytest.skip(f"no committed {spec.folder} runs")
    out = tmp_path_factory.mktemp(f"{spec.folder}-report")
    args = ["report", str(folder), "--paper", "--clock", "cpu", "--format", "csv",
            "--no-figures", "--last-k", str(spec.last_k), "--out", str(out)]
    result = CliRunner().invoke(cli.app, args)
    assert result.exit_code == 0, result.output
    assert "warning" not in result.output
    runs: dict[tuple[str, str], list[dict]] = defaultdict(list)
    for run_dir in find_run_dirs(folder):
        config = read_config(run_dir)
        summary = read_summary(run_dir)
        assert summary.status is RunState.DONE  # only finished runs are committed
        assert not (run_dir / "checkpoint").exists()
        metrics = list(read_jsonl(run_dir / METRICS_FILE))
        events = list(read_jsonl(run_dir / EVENTS_FILE)) if (run_dir / EVENTS_FILE).exists() else []
        runs[(config["env"], report_label(config))].append(
            {"config": config, "summary": summary, "metrics": metrics, "events": events}
        )
    assert runs
    return spec, out, runs


def _finals(spec: Study, cell: list[dict]) -> list[float]:
    """Each run's final score: the mean return of its last ``spec.last_k`` evaluations."""
    return [np.mean([m["eval_return_mean"] for m in r["metrics"][-spec.last_k:]]) for r in cell]


def test_table2_holds_each_done_runs_last_k_mean(study) -> None:
    spec, out, runs = study
    table = pd.read_csv(out / "table2.csv").set_index(["task", "algorithm"])
    for (env, label), cell in runs.items():
        finals = _finals(spec, cell)
        row = table.loc[(env, label)]
        assert row["n"] == len(cell)
        assert row["mean"] == pytest.approx(np.mean(finals))
        assert row["std"] == pytest.approx(np.std(finals), abs=1e-9)
        if len(finals) > 1:  # the 95% t-interval of the mean, sample std
            half = scipy.stats.t.ppf(0.975, len(finals) - 1) * np.std(finals, ddof=1)
            half /= np.sqrt(len(finals))
            assert (row["ci_low"], row["ci_high"]) == pytest.approx(
                (np.mean(finals) - half, np.mean(finals) + half))
        else:
            assert np.isnan(row["ci_low"]) and np.isnan(row["ci_high"])


def test_the_variants_meet_the_papers_aeap_columns(study) -> None:
    _, out, runs = study
    paper = pd.read_csv(out / "paper_table2.csv").set_index(["task", "algorithm"])
    expected = {"aeap[conservative]": "AEAP(N=3)", "aeap[aggressive]": "AEAP(N=7)",
                "td3": "TD3", "sac": "SAC", "gamid": "GAMID", "pmoe": "PMOE", "simba": "SimBa"}
    checked = 0
    for (env, label), cell in runs.items():
        config = cell[0]["config"]
        key = config["plugin"] if config.get("preset") is None else (
            f"{config['plugin']}[{config['preset']}]")
        if key in expected:
            assert paper.loc[(env, label), "paper_column"] == expected[key]
            assert paper.loc[(env, label), "paper_steps"] == 1_000_000
            checked += 1
    assert checked


def test_prune_events_and_cpu_times_are_the_files(study) -> None:
    _, out, runs = study
    prune = pd.read_csv(out / "prune_events.csv").set_index(["task", "algorithm"])
    efficiency = pd.read_csv(out / "efficiency.csv").set_index(["task", "algorithm"])
    for (env, label), cell in runs.items():
        times = [r["summary"].time_train_cpu_s for r in cell]
        assert efficiency.loc[(env, label), "train_time_cpu_s_mean"] == pytest.approx(
            np.mean(times))
        if "pruning" not in cell[0]["config"]["config"]:
            assert (env, label) not in prune.index
            continue
        events = [e for r in cell for e in r["events"] if e.get("type") == "prune"]
        row = prune.loc[(env, label)]
        for rule in ("performance", "redundancy"):
            assert row[rule] == sum(e["rule"] == rule for e in events)
        assert row["total"] == len(events)


def test_pruning_checks_are_the_files(study: tuple[Path, dict]) -> None:
    """Runs made since checks are recorded: pruning_checks.csv counts their records; the
    study's older runs have prune events only and no row."""
    _, out, runs = study
    checks = {
        key: [e for r in cell for e in r["events"] if e.get("type") == "prune_check"]
        for key, cell in runs.items()
    }
    checked = {key: found for key, found in checks.items() if found}
    if not checked:
        assert not (out / "pruning_checks.csv").exists()
        return
    table = pd.read_csv(out / "pruning_checks.csv").set_index(["task", "algorithm"])
    assert set(table.index) == set(checked)
    for key, found in checked.items():
        assert table.loc[key, "checks"] == len(found)
        assert table.loc[key, "prunes"] == sum(e["pruned"] is not None for e in found)
        ratios = [e["max_distance"] / e["zeta"] for e in found]
        assert table.loc[key, "checks_under_zeta"] == sum(r < 1 for r in ratios)


DOC = Path(__file__).resolve().parents[2] / "docs" / "reproduction.md"


def _doc_tables(kind: str, budget: str = "50k") -> dict[tuple[str, str], list[str]]:
    """The rows of docs/reproduction.md's tables whose header reads ``| <task>, <budget>
    steps | <kind> |``, keyed by (task, algorithm label), each its remaining cells."""
    rows: dict[tuple[str, str], list[str]] = {}
    task = None
    suffix = f", {budget} steps"
    for line in DOC.read_text().splitlines():
        cells = [c.strip() for c in line.strip("| ").split("|")] if line.startswith("|") else []
        if len(cells) > 1 and cells[0].endswith(suffix) and cells[1] == kind:
            task = cells[0].removesuffix(suffix)
        elif not cells:
            task = None
        elif task is not None and not set(cells[0]) <= {"-"}:
            label = cells[0].split(" (n=")[0]
            rows[(task, label)] = cells[1:]
    return rows


def _mean_std(values: list[float]) -> str:
    """``mean ± std``; a single run's value alone (its std of 0 would read as no spread)."""
    if len(values) == 1:
        return f"{values[0]:,.0f} (1 run)"
    return f"{np.mean(values):,.0f} ± {np.std(values):,.0f}"


def test_the_docs_tables_quote_the_committed_runs(study) -> None:
    """docs/reproduction.md's Table 2 and CPU-time tables of the study's budget hold exactly
    its committed MuJoCo runs: a row per (task, algorithm), its seeds, mean ± std of the final
    scores and of the training CPU seconds. Commit runs and their reading together."""
    spec, _, runs = study
    mujoco = {key: cell for key, cell in runs.items() if key[0] in MUJOCO}
    scores = _doc_tables("seeds", spec.budget)
    cpu = _doc_tables("CPU-s per run", spec.budget)
    assert set(scores) == set(mujoco) and set(cpu) == set(mujoco)
    for key, cell in mujoco.items():
        finals = _finals(spec, cell)
        assert scores[key][:2] == [str(len(cell)), _mean_std(finals)], key
        times = [r["summary"].time_train_cpu_s for r in cell]
        assert cpu[key][0] == _mean_std(times), key


def test_the_docs_cpu_ratios_compare_one_cpu_model(study) -> None:
    """The CPU tables' ``/ td3`` is the cell's mean training CPU seconds over td3's where the
    cell's runs and td3's trained on one CPU model, and ``-`` where they did not (a CPU-second
    of another CPU is another unit): read from the runs' summaries, not from the report."""
    spec, _, runs = study
    cpu = _doc_tables("CPU-s per run", spec.budget)
    checked = 0
    for task in MUJOCO:
        kinds = {label: {kind for r in cell for _, kind in r["summary"].cpu_kinds()}
                 for (env, label), cell in runs.items() if env == task}
        if "td3" not in kinds:
            continue
        several = len(set().union(*kinds.values())) > 1
        td3 = np.mean([r["summary"].time_train_cpu_s for r in runs[(task, "td3")]])
        for label, models in kinds.items():
            ratio = cpu[(task, label)][1]
            if several and (models != kinds["td3"] or len(models) > 1):
                assert ratio == "-", (task, label)
            else:
                mean = np.mean([r["summary"].time_train_cpu_s for r in runs[(task, label)]])
                assert ratio == f"{mean / td3:.2f}", (task, label)
            checked += 1
    assert checked


def test_the_docs_cpu_tables_mark_the_reports_unfair_timings(study) -> None:
    """A CPU-time row ends its label with a dagger exactly when the report marks that cell's
    timing unfair (less CPU, more co-runners, another CPU model); every cell the report rates
    has its row, so a table without a dagger says that no cell is marked."""
    spec, out, _ = study
    efficiency = pd.read_csv(out / "efficiency.csv")
    efficiency = efficiency[efficiency.task.isin(MUJOCO)]
    unfair = {(r.task, r.algorithm) for r in efficiency.itertuples() if r.unfair}
    rows, marked, task = set(), set(), None
    for line in DOC.read_text().splitlines():
        cells = [c.strip() for c in line.strip("| ").split("|")] if line.startswith("|") else []
        if len(cells) > 1 and cells[1] == "CPU-s per run":
            task = cells[0].removesuffix(f", {spec.budget} steps")
            task = task if task != cells[0] else None
        elif not cells:
            task = None
        elif task is not None and not set(cells[0]) <= {"-"}:
            rows.add((task, cells[0].split(" (n=")[0]))
            if cells[0].endswith(" †"):
                marked.add((task, cells[0].split(" (n=")[0]))
    assert rows == {(r.task, r.algorithm) for r in efficiency.itertuples()}
    assert marked == unfair


def _tasks(count: int) -> str:
    return "1 task" if count == 1 else f"{count} tasks"


def _normalised_finals(spec: Study, runs: dict) -> tuple[list[str], dict]:
    """The study's MuJoCo tasks, and per (task, algorithm) its runs' final scores in seed
    order, min-max normalised over every done run on the task."""
    mujoco = {key: cell for key, cell in runs.items() if key[0] in MUJOCO}
    tasks = sorted({task for task, _ in mujoco})
    finals = {key: _finals(spec, sorted(cell, key=lambda r: r["config"]["seed"]))
              for key, cell in mujoco.items()}
    bounds = {task: (min(min(v) for (t, _), v in finals.items() if t == task),
                     max(max(v) for (t, _), v in finals.items() if t == task)) for task in tasks}
    return tasks, {(task, algo): [(x - bounds[task][0]) / (bounds[task][1] - bounds[task][0])
                                  for x in v] for (task, algo), v in finals.items()}


def test_the_docs_aggregate_table_is_the_reports(study) -> None:
    """docs/reproduction.md's pooled table: per algorithm the report's IQM and mean with their
    bootstrap intervals (aggregate.csv), and the IQM recomputed here from the run files: each
    task's final scores min-max normalised over every done run on it, an algorithm's runs
    cut to its smallest seed count over the tasks (lowest seeds kept), the 25% trimmed mean of
    runs x tasks."""
    spec, out, runs = study
    tasks, normal = _normalised_finals(spec, runs)
    doc = _doc_tables("runs per task", budget=spec.budget)
    report = pd.read_csv(out / "aggregate.csv").set_index("algorithm")
    # Pooled: the algorithms with runs on every task (one being rerun on a task or two is
    # left out, not the task: the report's scored_methods keeps more cells so here).
    algorithms = sorted({algo for _, algo in normal
                         if all((task, algo) in normal for task in tasks)})
    assert set(doc) == {(_tasks(len(tasks)), algo) for algo in algorithms}
    assert set(report.index) == set(algorithms)
    for algo in algorithms:
        k = min(len(normal[(task, algo)]) for task in tasks)
        normalised = [score for task in tasks for score in normal[(task, algo)][:k]]
        iqm = scipy.stats.trim_mean(normalised, 0.25)
        row, theirs = doc[(_tasks(len(tasks)), algo)], report.loc[algo]
        assert theirs.iqm == pytest.approx(iqm, abs=1e-9), algo
        assert row[:3] == [str(k), f"{iqm:.2f}", (
            "no CI: 1 run" if k == 1 else f"[{theirs.iqm_ci_low:.2f}, {theirs.iqm_ci_high:.2f}]")]
        assert theirs["mean"] == pytest.approx(np.mean(normalised), abs=1e-9), algo
        assert row[3] == f"{np.mean(normalised):.2f}", algo


def test_the_docs_improvement_table_is_the_reports(study) -> None:
    """docs/reproduction.md's table of P(AEAP > B) for B each of Table 2's baselines with runs
    (td3, sac, gamid, pmoe, simba-table4): the report's
    improvement estimates with their intervals, and each point recomputed here from the run
    files: per task the share of (A run, B run) pairs where A's final score is higher (ties
    count half), averaged over the tasks both have."""
    spec, out, runs = study
    finals = {key: _finals(spec, cell) for key, cell in runs.items() if key[0] in MUJOCO}
    report = pd.read_csv(out / "improvement.csv").set_index(["algorithm_a", "algorithm_b"])
    doc = {label: row for (_, label), row in _doc_tables("P(A > B)", spec.budget).items()}
    algorithms = {algo for _, algo in finals}
    expected = {(a, b) for a in algorithms for b in ("td3", "sac", "gamid", "pmoe", "simba-table4")
                if a.startswith("aeap") and b in algorithms
                and any((t, a) in finals and (t, b) in finals for t in MUJOCO)}
    assert set(doc) == {f"{a} > {b}" for a, b in expected}
    for a, b in expected:
        shared = [t for t in MUJOCO if (t, a) in finals and (t, b) in finals]
        p = np.mean([np.mean([(x > y) + 0.5 * (x == y) for x in finals[(t, a)]
                              for y in finals[(t, b)]]) for t in shared])
        theirs = report.loc[(a, b)]
        assert theirs.p_improvement == pytest.approx(p, abs=1e-9), (a, b)
        ci = ("no CI: 1 run" if np.isnan(theirs.ci_low)
              else f"[{theirs.ci_low:.2f}, {theirs.ci_high:.2f}]")
        verdict = ("undecided" if np.isnan(theirs.ci_low) or theirs.ci_low <= 0.5 <= theirs.ci_high
                   else f"{a} ahead" if theirs.ci_low > 0.5 else f"{b} ahead")
        assert doc[f"{a} > {b}"] == [f"{p:.2f}", ci, verdict]


def test_the_docs_prune_tables_are_the_event_files(study) -> None:
    """docs/reproduction.md's prune tables (Fig. 9) of the study's budget: a row per pruned
    (task, algorithm) with its runs, the prune events of each rule in events.jsonl, the mean
    step of each run's first prune and the members active at the last evaluation."""
    spec, _, runs = study
    doc = _doc_tables("runs", spec.budget)
    pruned = {key: cell for key, cell in runs.items()
              if key[0] in MUJOCO and "pruning" in cell[0]["config"]["config"]}
    assert set(doc) == set(pruned)
    for key, cell in pruned.items():
        events = [[e for e in r["events"] if e.get("type") == "prune"] for r in cell]
        counts = [str(sum(e["rule"] == rule for run in events for e in run))
                  for rule in ("performance", "redundancy")]
        firsts = [run[0]["step"] for run in events if run]
        first = f"{np.mean(firsts):,.0f}" if firsts else "-"
        left = [r["metrics"][-1]["active_actors"] for r in cell]
        if len(cell) == 1 or len(set(left)) == 1:
            members = f"{left[0]:.0f}" + ("" if len(cell) == 1 else " (every run)")
        else:
            members = f"{np.mean(left):.1f} ± {np.std(left):.1f}"
        assert doc[key] == [str(len(cell)), *counts, first, members], key


def test_the_docs_figures_exist() -> None:
    links = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", DOC.read_text())
    assert links
    for link in links:
        assert (DOC.parent / link).is_file(), link


BANDIT = REFERENCE / "bandit_selection"


@pytest.mark.skipif(not BANDIT.is_dir(), reason="no committed bandit study")
def test_the_committed_bandit_study_gives_the_docs_replicate(tmp_path: Path) -> None:
    """`bench report` on the committed bandit runs: each strategy's count on the global
    optimum is its runs' last evaluations over 0.5, and the doc's replicate table says so."""
    args = ["report", str(BANDIT), "--format", "csv", "--no-figures", "--out", str(tmp_path)]
    result = CliRunner().invoke(cli.app, args)
    assert result.exit_code == 0, result.output
    table = pd.read_csv(tmp_path / "bandit.csv").set_index("algorithm")
    doc = DOC.read_text()
    for algo, row in table.iterrows():
        finals = [
            list(read_jsonl(d / METRICS_FILE))[-1]["eval_return_mean"]
            for d in find_run_dirs(BANDIT / "Bandit1D-v0" / algo)
        ]
        assert (row["runs"], row["on_global_runs"]) == (len(finals), sum(f > 0.5 for f in finals))
        share = f"{row['on_global_runs']}/{row['runs']} = {row['on_global_share']:.0%}"
        ci = f"[{row['on_global_ci_low']:.0%}, {row['on_global_ci_high']:.0%}]".replace("%", "")
        assert f"| {share} | {ci}% |" in doc, (algo, share, ci)


FETCH_TABLES = {  # committed FetchReach experiment -> the task cell of its table's header
    "paper_study_fetch": "FetchReach-v4",
    "earlier_settings/paper_study_fetch": "earlier settings: FetchReach-v4",
    "gamid_collapse": "gamid_collapse: FetchReach-v4",
}


@pytest.mark.parametrize("experiment", list(FETCH_TABLES))
def test_the_docs_fetch_tables_quote_the_committed_runs(tmp_path: Path, experiment: str) -> None:
    """`bench report` reads the committed FetchReach runs without a warning, scores them by
    success rate, and docs/reproduction.md's table of that experiment holds exactly those runs:
    seeds, the last-3 success rate (mean ± std), the first evaluation at 0.9 or more, CPU s."""
    folder = REFERENCE / experiment
    if not folder.is_dir():
        pytest.skip(f"no committed {experiment} runs")
    args = ["report", str(folder), "--format", "csv", "--no-figures", "--out", str(tmp_path)]
    result = CliRunner().invoke(cli.app, args)
    assert result.exit_code == 0 and "warning" not in result.output, result.output
    table2 = pd.read_csv(tmp_path / "table2.csv").set_index("algorithm")
    assert set(table2["score"]) == {"eval_success_rate"}
    doc = {
        label: row for (task, label), row in _doc_tables("seeds", "20k").items()
        if task == FETCH_TABLES[experiment]
    }
    cells: dict[str, list[dict]] = defaultdict(list)
    for run_dir in find_run_dirs(folder):
        summary = read_summary(run_dir)
        assert summary.status is RunState.DONE and not (run_dir / "checkpoint").exists()
        metrics = list(read_jsonl(run_dir / METRICS_FILE))
        cells[report_label(read_config(run_dir))].append({"summary": summary, "metrics": metrics})
    assert set(doc) == set(cells) == set(table2.index)
    for label, runs in cells.items():
        finals = [np.mean([m["eval_success_rate"] for m in r["metrics"][-LAST_K:]]) for r in runs]
        firsts = [
            next((f"{m['step'] // 1000}k" for m in r["metrics"] if m["eval_success_rate"] >= 0.9),
                 "never")
            for r in runs
        ]
        cpu = [r["summary"].time_train_cpu_s for r in runs]
        assert doc[label][:4] == [
            str(len(runs)),
            f"{np.mean(finals):.2f} ± {np.std(finals):.2f}",
            ", ".join(firsts),
            _mean_std(cpu),
        ], label
        assert table2.loc[label, "mean"] == pytest.approx(np.mean(finals))
    # A table whose runs trained on several CPU models names each row's (CPU-seconds of two
    # models are two units); one on a single model has no such column.
    kinds = {label: list(dict.fromkeys(k for r in runs for _, k in r["summary"].cpu_kinds()))
             for label, runs in cells.items()}
    if len({k for ks in kinds.values() for k in ks}) > 1:
        assert {label: row[4] for label, row in doc.items()} == {
            label: "; ".join(ks) or "-" for label, ks in kinds.items()}
    else:
        assert all(len(row) == 4 for row in doc.values())


def test_the_docs_exploration_table_is_the_reports(tmp_path: Path) -> None:
    """docs/reproduction.md quotes the exploration table that `bench report` makes of the
    committed exploration_study runs, row for row (the report's table is itself checked
    against metrics.jsonl on real runs in tests/report/test_exploration.py)."""
    folder = REFERENCE / "exploration_study"
    if not folder.is_dir():
        pytest.skip("no committed exploration_study runs")
    args = ["report", str(folder), "--no-figures", "--out", str(tmp_path)]
    result = CliRunner().invoke(cli.app, args)
    assert result.exit_code == 0 and "warning" not in result.output, result.output
    rows = [line for line in (tmp_path / "exploration.md").read_text().splitlines()
            if line.startswith("| Walker2d-v5 |")]
    runs = defaultdict(int)
    for run_dir in find_run_dirs(folder):
        runs[report_label(read_config(run_dir))] += 1
    assert sorted(row.split(" | ")[1] for row in rows) == sorted(runs)
    doc = DOC.read_text().splitlines()
    for row in rows:
        assert row in doc, row
        assert row.split(" | ")[2] == str(runs[row.split(" | ")[1]]), row


EXPERIMENT_FILES = sorted(REFERENCE.glob("*.yaml")) + sorted(
    (REFERENCE.parents[1] / "benchsuite" / "experiments").glob("*.yaml")
)


@pytest.mark.parametrize("path", EXPERIMENT_FILES, ids=lambda p: p.name)
def test_rerunning_an_experiment_file_skips_its_committed_runs(path: Path) -> None:
    """Each committed experiment file still plans exactly the runs committed beside it: with
    ``--out results/reference`` `bench run` would find every committed run done (same run id:
    same config, budget and protocol) and would only add the missing ones. A change of a
    default that alters a committed run's config fails here, before a user's rerun of the
    study refuses the folder."""
    experiment = build_experiment(load_experiment_file(path), {"out": str(REFERENCE)})
    planned = plan(expand(experiment))  # raises on a folder holding another run
    committed = set(find_run_dirs(REFERENCE / experiment.experiment))
    done = {p.spec.run_dir for p in planned if p.state is RunState.DONE}
    assert committed == done
    assert all(p.state in (RunState.DONE, RunState.NEW) for p in planned)
