"""`bench report` on real harness output, checked against the run files themselves.

Two sources of real runs: the committed `results/reference/demo` (AEAP conservative and
aggressive, GAMID, TD3 and SAC on Pendulum, 2 seeds, made by `make demo`'s experiment) and a
tiny grid made here with `bench run` (AEAP pruning at every check, TD3; one seed). Each goes
through the `bench report` CLI; every expectation is recomputed from config.yaml,
metrics.jsonl, events.jsonl and summary.json with the results module's readers, never from
the report's own code. Nothing depends on how fast anything ran: timings are compared with
the summaries that recorded them.
"""

from __future__ import annotations

import re
from collections import Counter, defaultdict
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib.image
import numpy as np
import pandas as pd
import pytest
import yaml
from matplotlib.figure import Figure
from typer.testing import CliRunner

from benchsuite import cli
from benchsuite.report import plotting
from benchsuite.report.figures import PRUNE_GID
from benchsuite.store.results import (
    CONFIG_FILE,
    EVENTS_FILE,
    METRICS_FILE,
    STATUS_FILE,
    SUMMARY_FILE,
    RunState,
    RunSummary,
    find_run_dirs,
    read_config,
    read_json,
    read_jsonl,
    read_summary,
)
from tests.support.cli_output import rich_first_column
from tests.support.labels import report_label
from tests.support.synthetic import SyntheticRun, write_run

DEMO = Path(__file__).resolve().parents[2] / "results" / "reference" / "demo"
TABLES = {
    "table2", "aggregate", "improvement", "efficiency", "equal_compute", "selection",
    "prune_events", "not_done",
}
"""The tables docs/report.md promises for results without bandit runs."""
FIGURES = {"learning_curves", "return_vs_wallclock", "active_actors", "selection_ratios"}
"""The figures it promises for results with ensembles but without bandit runs."""
LAST_K = 3
"""`bench report`'s default final score: the mean of the last 3 evaluations."""

TINY_GRID = {
    "experiment": "tiny",
    "algo": ["aeap-pruning", "td3"],
    "env": ["Pendulum-v1"],
    "seeds": 1,
    "steps": 300,
    "eval_every": 100,
    "eval_episodes": 1,
    "checkpoint_every": 300,
    "set": {"learning_starts": 100, "net_arch": [16, 16], "batch_size": 16, "buffer_size": 1000},
    # zeta = c * sqrt(dim A) = 100 lies above every action distance: each check (t = 200 and
    # 300, every kappa past learning_starts) prunes one actor, 3 -> 1, whatever was learned.
    "variants": {
        "aeap-pruning": {
            "algo": "aeap",
            "preset": "conservative",
            "config": {"pruning": {"kappa": 100, "c": 100.0}},
        }
    },
}


# -- reading the run files directly ------------------------------------------------------


@dataclass
class RealRun:
    """One run folder as its files say, read with the results module's readers."""

    config: dict[str, Any]
    metrics: list[dict[str, Any]]
    events: list[dict[str, Any]]
    """The ``prune`` records of events.jsonl."""
    checks: list[dict[str, Any]]
    """The ``prune_check`` records of events.jsonl (one per pruning check)."""
    summary: RunSummary

    @property
    def label(self) -> str:
        """The report's column for it (docs/report.md): algo, with [preset] when a preset ran
        under the plugin's own name; an experiment file's variant is its name alone."""
        return report_label(self.config)

    @property
    def final(self) -> float:
        return float(np.mean([m["eval_return_mean"] for m in self.metrics][-LAST_K:]))

    @property
    def ensemble(self) -> bool:
        return bool(self.config["capabilities"]["ensemble"])


def read_runs(results: Path) -> dict[str, list[RealRun]]:
    """Every run under ``results``, by report column."""
    runs: dict[str, list[RealRun]] = defaultdict(list)
    for rdir in find_run_dirs(results):
        summary = read_summary(rdir)
        assert summary is not None and summary.status is RunState.DONE, rdir
        run = RealRun(
            config=read_config(rdir) or {},
            metrics=list(read_jsonl(rdir / METRICS_FILE)),
            events=[e for e in read_jsonl(rdir / EVENTS_FILE) if e["type"] == "prune"],
            checks=[e for e in read_jsonl(rdir / EVENTS_FILE) if e["type"] == "prune_check"],
            summary=summary,
        )
        runs[run.label].append(run)
    return dict(runs)


# -- reading the report's output ---------------------------------------------------------


def md_rows(path: Path) -> list[dict[str, str]]:
    """The data rows of a Markdown table file: header -> cell, marks and group rows removed."""
    lines = [line for line in path.read_text().splitlines() if line.startswith("|")]
    header, *body = [[c.strip() for c in line.strip("|").split("|")] for line in lines]
    rows = []
    for cells in body:
        if set(cells[0]) <= {"-"} or not any(cells[1:]):  # the rule, a group title
            continue
        unmarked = [re.sub(r"^(\*\*|_)(.*)\1$", r"\2", c) for c in cells]  # best, second
        rows.append(dict(zip(header, unmarked, strict=True)))
    return rows


NUMBER = r"(-?\d+(?:\.(\d+))?)"


def mean_and_std(cell: str) -> tuple[float, float | None, float]:
    """(mean, std, half a unit of the last digit shown) of a "mean ± std ..." cell; std None
    for a cell that shows a value alone ("-1694 (n=1)")."""
    match = re.match(rf"{NUMBER}(?: ± {NUMBER})?", cell)
    assert match is not None, cell
    digits = len(match.group(4) or match.group(2) or "")
    std = None if match.group(3) is None else float(match.group(3))
    return float(match.group(1)), std, 0.5 * 10.0**-digits


def assert_shown(cell: str, values: list[float]) -> None:
    """``cell`` shows mean ± population std of ``values`` to its printed precision, or the one
    value alone when there is one (a single run's std of 0 is no measured spread)."""
    mean, std, tolerance = mean_and_std(cell)
    assert abs(mean - np.mean(values)) <= tolerance + 1e-9, (cell, values)
    if len(values) == 1:
        assert std is None, (cell, values)
    else:
        assert std is not None and abs(std - np.std(values)) <= tolerance + 1e-9, (cell, values)


# -- the report, made through the CLI ----------------------------------------------------


@dataclass
class Report:
    results: Path
    out: Path
    output: str
    figures: dict[str, Figure]
    """Each figure as drawn, by file stem (captured where plotting.save writes it)."""

    @property
    def runs(self) -> dict[str, list[RealRun]]:
        return read_runs(self.results)


def bench(*args: str) -> str:
    """``bench ARGS``; returns its output, failing the test on a non-zero exit."""
    result = CliRunner().invoke(cli.app, list(args))
    assert result.exit_code == 0, f"bench {' '.join(args)}: {result.output}{result.exception!r}"
    return result.output


def report_on(results: Path, out: Path) -> Report:
    """`bench report RESULTS --out OUT`, keeping every matplotlib figure it saves."""
    figures: dict[str, Figure] = {}
    write = plotting.write_png_and_pdf

    def keep(fig: Figure, png: Path, *args: Any, **kwargs: Any) -> None:
        figures[png.stem] = fig
        write(fig, png, *args, **kwargs)

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(plotting, "write_png_and_pdf", keep)
        output = bench("report", str(results), "--out", str(out))
    return Report(results, out, output, figures)


def tiny_grid(root: Path) -> Path:
    """Run TINY_GRID with `bench run`; return the results folder."""
    experiment = root / "tiny.yaml"
    experiment.write_text(yaml.safe_dump(TINY_GRID, sort_keys=False))
    bench("run", str(experiment), "--out", str(root / "results"))
    return root / "results"


@pytest.fixture(scope="module")
def tiny_results(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tiny_grid(tmp_path_factory.mktemp("tiny"))


@pytest.fixture(
    scope="module", params=["demo", pytest.param("tiny", marks=pytest.mark.slow)]
)
def report(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Report:
    """The report of the committed demo runs, or of the tiny grid run here."""
    results = DEMO if request.param == "demo" else request.getfixturevalue("tiny_results")
    return report_on(results, tmp_path_factory.mktemp(f"report-{request.param}"))


# -- the checks, on both sources ---------------------------------------------------------


def test_every_promised_table_and_figure_is_written(report: Report) -> None:
    assert "warning" not in report.output
    written = {p.stem for p in report.out.glob("*.md")}
    assert TABLES <= written, TABLES - written
    for name in FIGURES:
        png, pdf = report.out / "figures" / f"{name}.png", report.out / "figures" / f"{name}.pdf"
        image = matplotlib.image.imread(png)
        assert image.ndim == 3 and min(image.shape[:2]) > 100, name
        assert pdf.read_bytes().startswith(b"%PDF"), name
    n = sum(len(runs) for runs in report.runs.values())
    assert f"{n} runs ({n} done, 0 failed, 0 unfinished)" in report.output


def test_final_scores_are_those_of_the_metrics_files(report: Report) -> None:
    (row,) = md_rows(report.out / "table2.md")  # one task: Pendulum-v1
    assert row["Task"] == "Pendulum-v1"
    runs = report.runs
    assert set(row) - {"Task"} == set(runs)
    for label, cell_runs in runs.items():
        assert_shown(row[label], [r.final for r in cell_runs])
        assert f"(n={len(cell_runs)})" in row[label]


def test_ensembles_get_active_actor_curves_that_follow_their_prune_events(
    report: Report,
) -> None:
    (ax,) = report.figures["active_actors"].axes[:1]
    curves = {line.get_label(): line for line in ax.get_lines()}
    runs = report.runs
    ensembles = {label for label, cell in runs.items() if cell[0].ensemble}
    assert ensembles and ensembles <= set(curves)
    assert not (set(runs) - ensembles) & set(curves)  # no curve for a single actor
    pruned = 0
    for label in ensembles:
        expected = []
        for run in runs[label]:
            # The actors left at each evaluation, from events.jsonl and the configured size.
            n_actors = run.config["config"]["n_actors"]
            left = [n_actors - sum(e["step"] <= m["step"] for e in run.events) for m in run.metrics]
            assert left == [m["active_actors"] for m in run.metrics]
            expected.append(left)
            pruned += len(run.events)
        steps = [m["step"] for m in runs[label][0].metrics]
        np.testing.assert_array_equal(curves[label].get_xdata(), steps)
        np.testing.assert_allclose(curves[label].get_ydata(), np.mean(expected, axis=0))
    assert pruned > 0  # AEAP pruned in both sources


def test_prune_events_of_the_files_are_counted_and_marked_per_rule(report: Report) -> None:
    runs = report.runs
    rows = {r["Algorithm"]: r for r in md_rows(report.out / "prune_events.md")}
    pruning = {label for label, cell in runs.items() if "pruning" in cell[0].config["config"]}
    assert set(rows) == pruning and pruning  # AEAP's presets; not gamid, td3, sac
    marked = set()
    for label in pruning:
        events = [e for run in runs[label] for e in run.events if e["type"] == "prune"]
        by_rule = Counter(e["rule"] for e in events)
        row = rows[label]
        assert int(row["Runs"]) == len(runs[label])
        assert int(row["Runs pruned"]) == sum(any(r.events) for r in runs[label])
        assert int(row["Performance"]) == by_rule["performance"]
        assert int(row["Redundancy"]) == by_rule["redundancy"]
        assert int(row["Total"]) == len(events) > 0
        marked |= {(label, e["rule"], e["step"]) for e in events}
    # Fig. 8: a marker per (algorithm, rule, step) with events, in the active-actor figure.
    (ax,) = report.figures["active_actors"].axes[:1]
    drawn = {
        (*line.get_gid().split(":")[1:], int(step))
        for line in ax.get_lines()
        if (line.get_gid() or "").startswith(f"{PRUNE_GID}:")
        for step in line.get_xdata()
    }
    assert drawn == marked


def test_efficiency_table_and_wallclock_figure_hold_the_recorded_times(report: Report) -> None:
    rows = {r["Algorithm"].removesuffix(" †"): r for r in md_rows(report.out / "efficiency.md")}
    runs = report.runs
    assert set(rows) == set(runs)
    points = []
    for label, cell in runs.items():
        row = rows[label]
        assert row["Runs done"] == f"{len(cell)} of {len(cell)}"
        assert_shown(row["Train time per run [s]"], [r.summary.time_train_s for r in cell])
        assert_shown(row["Final active actors"], [r.metrics[-1]["active_actors"] for r in cell])
        points += [(r.summary.time_train_s, r.final) for r in cell]
    # Fig. 7: one small dot per run at (training wall-clock, final score), plus one per mean.
    (ax,) = report.figures["return_vs_wallclock"].axes[:1]
    drawn = np.concatenate([c.get_offsets() for c in ax.collections])
    for point in points:
        assert np.isclose(drawn, point).all(axis=1).any(), point


# -- the synthetic runs against real ones ------------------------------------------------


def _keys(records: Iterable[dict[str, Any]]) -> set[str]:
    """Every key of any of ``records``."""
    return set().union(*(set(r) for r in records))


@pytest.mark.slow
def test_pruning_checks_table_is_the_check_records(report: Report, tmp_path: Path) -> None:
    """Each cell of pruning_checks.csv recomputed from the prune_check records of its runs;
    runs made before checks were recorded (the demo's) get no table and no figure."""
    checked = {label: cell for label, cell in report.runs.items() if cell[0].checks}
    if not checked:
        assert not (report.out / "pruning_checks.md").exists()
        assert "pruning_checks" not in report.figures
        return
    bench("report", str(report.results), "--format", "csv", "--no-figures", "--out", str(tmp_path))
    table = pd.read_csv(tmp_path / "pruning_checks.csv").set_index("algorithm")
    assert set(table.index) == set(checked)  # the pruning AEAP presets
    for label, cell in checked.items():
        checks = [c for run in cell for c in run.checks]
        row = table.loc[label]
        assert row["runs"] == len(cell) and row["checks"] == len(checks)
        assert row["prunes"] == sum(c["pruned"] is not None for c in checks)
        assert row["prunes"] == sum(len(run.events) for run in cell)
        ratios = [c["max_distance"] / c["zeta"] for c in checks]
        assert row["distance_ratio_median"] == pytest.approx(np.median(ratios))
        assert row["distance_ratio_max"] == pytest.approx(max(ratios))
        assert row["checks_under_zeta"] == sum(r < 1 for r in ratios)
        shortfalls = [
            (max(q) - min(q)) / abs(max(q)) / (1 - c["xi"])
            for c in checks
            for q in [list(c["q_values"].values())]
        ]
        assert row["shortfall_ratio_max"] == pytest.approx(max(shortfalls))
        assert row["checks_over_shortfall"] == sum(r > 1 for r in shortfalls)
    figure = report.figures["pruning_checks"]
    lines = {line.get_label() for ax in figure.axes for line in ax.get_lines()}
    assert set(checked) <= lines


def test_synthetic_runs_have_the_real_runs_files_and_keys(
    tiny_results: Path, tmp_path: Path
) -> None:
    """tests/support/synthetic.py writes what the harness writes (here: a real AEAP and TD3
    run); fails when the harness's schema changes and the synthetic writer does not."""
    for algo, n_actors in (("aeap-pruning", 3), ("td3", 1)):
        real = tiny_results / "tiny" / "Pendulum-v1" / algo / "seed-0"
        fake = write_run(
            tmp_path, SyntheticRun(algo, "Pendulum-v1", 0, family="classic", n_actors=n_actors)
        )
        for name in (CONFIG_FILE, METRICS_FILE, EVENTS_FILE, SUMMARY_FILE, STATUS_FILE):
            assert (fake / name).is_file() and (real / name).is_file(), name
        real_config, fake_config = read_config(real) or {}, read_config(fake) or {}
        assert set(fake_config) == set(real_config)
        for section in ("env_info", "capabilities"):
            assert set(fake_config[section]) == set(real_config[section]), section
        for name in (SUMMARY_FILE, STATUS_FILE):
            assert set(read_json(fake / name) or {}) == set(read_json(real / name) or {}), name
        made_up = {"unknown_diagnostic"}  # the loader must ignore what it does not know
        fake_metrics = _keys(read_jsonl(fake / METRICS_FILE)) - made_up
        assert fake_metrics <= _keys(read_jsonl(real / METRICS_FILE))
        fake_events = list(read_jsonl(fake / EVENTS_FILE))
        real_events = list(read_jsonl(real / EVENTS_FILE))
        assert bool(fake_events) == bool(real_events) == (n_actors > 1)
        assert _keys(fake_events) == _keys(real_events)


def test_terminal_tables_fold_long_labels_at_80_columns(tmp_path: Path) -> None:
    """The tables `bench report` prints keep every algorithm label whole on an 80-column
    terminal (folded onto more lines), never cut to "aeap-conserv…"."""
    import io

    from rich.console import Console

    from benchsuite.report import report_command

    out = io.StringIO()
    console = Console(file=out, width=80, color_system=None)
    assert report_command(DEMO, out=tmp_path, console=console, figures=False, reps=50) == 0
    text = out.getvalue()
    assert "…" not in text
    assert max(map(len, text.splitlines())) <= 80
    # The aggregate table's first column, its lines joined, lists the labels in full.
    aggregate = text.split("Aggregate normalised score", 1)[1].split("└", 1)[0]
    assert rich_first_column(aggregate) == "".join(
        ["aeap-aggressive", "aeap-conservative", "gamid", "sac", "td3"]
    )
