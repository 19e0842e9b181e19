"""Prune events in the report: the prune_events table and the active-actor figure's markers,
checked against the events.jsonl files of the committed demo runs (real harness output)."""

from __future__ import annotations

import io
import json
import shutil
import typing
from collections import Counter
from pathlib import Path

import pandas as pd
import pytest
from matplotlib.figure import Figure
from rich.console import Console

from benchsuite.ensemble.pruning import CHECK_EVENT, PRUNE_EVENT, Rule
from benchsuite.report import loader, report_command
from benchsuite.report.dataset import Dataset, FinalRule, build_dataset
from benchsuite.report.figures import PRUNE_GID, PRUNE_MARKERS, active_actors_figure
from benchsuite.report.loader import load_results, read_pruning_events
from benchsuite.report.prune_events import RULES, prune_table
from tests.support.synthetic import SyntheticRun, write_runs

DEMO = Path(__file__).resolve().parents[2] / "results" / "reference" / "demo"
PRUNING = ("aeap-aggressive", "aeap-conservative")
"""The demo's algorithms with pruning (AEAP's presets); gamid, td3 and sac have none."""


def _data(root: Path) -> Dataset:
    return build_dataset(load_results(root).runs, FinalRule())


def _file_events(data: Dataset) -> Counter[tuple[str, str, str, int]]:
    """(task, algorithm, rule, step) -> events, read straight from each run's events.jsonl."""
    found: Counter[tuple[str, str, str, int]] = Counter()
    for (task, method), runs in data.cells.items():
        for run in runs:
            for line in (run.path / "events.jsonl").read_text().splitlines():
                event = json.loads(line)
                if event["type"] == "prune":
                    found[(task, method, event["rule"], event["step"])] += 1
    return found


def _drawn_events(fig: Figure) -> Counter[tuple[str, str, str, int]]:
    """(task, algorithm, rule, step) -> events, read back from the figure's prune markers:
    one per marker, or k where the marker carries a "×k" count."""
    drawn: Counter[tuple[str, str, str, int]] = Counter()
    for ax in fig.axes:
        counts = {
            (t.get_gid(), t.xy[0]): int(t.get_text().lstrip("×"))
            for t in ax.texts
            if (t.get_gid() or "").endswith(":count")
        }
        for line in ax.lines:
            gid = line.get_gid() or ""
            if gid.startswith(f"{PRUNE_GID}:"):
                _, method, rule = gid.split(":")
                for step in line.get_xdata():
                    drawn[(ax.get_title(), method, rule, int(step))] += counts.get(
                        (f"{gid}:count", step), 1
                    )
    return drawn


@pytest.fixture
def demo_copy(tmp_path: Path) -> Path:
    """A writable copy of the demo runs."""
    return Path(shutil.copytree(DEMO, tmp_path / "demo"))


def _rewrite_events(run_dir: Path, change: typing.Callable[[list[dict]], list[dict]]) -> None:
    path = run_dir / "events.jsonl"
    events = [json.loads(line) for line in path.read_text().splitlines()]
    path.write_text("".join(json.dumps(e) + "\n" for e in change(events)))


def _first_prune_by_performance(events: list[dict]) -> list[dict]:
    """The first prune event's rule made ``performance`` (its check record left as it is)."""
    first = next(i for i, e in enumerate(events) if e["type"] == "prune")
    return [{**e, "rule": "performance"} if i == first else e for i, e in enumerate(events)]


def test_rules_and_event_types_are_the_pruning_components() -> None:
    assert RULES == typing.get_args(Rule)
    assert (loader.PRUNE_TYPE, loader.CHECK_TYPE) == (PRUNE_EVENT, CHECK_EVENT)


def test_check_records_are_read_and_bad_ones_skipped(tmp_path: Path) -> None:
    check = {"step": 10, "type": "prune_check", "q_values": {"0": 2.0, "1": 1.5}, "xi": 0.5,
             "max_distance": 0.3, "zeta": 0.6, "rules": {"performance": True,
             "redundancy": False}, "pruned": None, "rule": None}
    lines = [
        {**check, "step": 20},
        check,
        {**check, "step": 30, "q_values": {"0": 0.0, "1": -1.0}, "pruned": 1,
         "rule": "performance"},
        {**check, "step": 40, "xi": 1.0},
        {**check, "step": "x"},  # not a number: skipped
        {**check, "q_values": {"0": 1.0}},  # one member: not a check
        {"step": 30, "type": "prune", "actor": 1, "rule": "performance"},
    ]
    (tmp_path / "events.jsonl").write_text("".join(json.dumps(x) + "\n" for x in lines))
    events, checks = loader.read_pruning_events(tmp_path)
    assert [(e.step, e.actor) for e in events] == [(30, 1)]
    assert [c.step for c in checks] == [10, 20, 30, 40]
    first = checks[0]
    assert first.distance_ratio == pytest.approx(0.5) and first.n_active == 2
    assert first.shortfall_ratio == pytest.approx((0.5 / 2.0) / 0.5)
    assert first.rules_on == ("performance",) and first.rule is None
    assert checks[2].shortfall_ratio == float("inf") and checks[2].rule == "performance"
    assert checks[3].shortfall_ratio == float("inf")  # xi = 1: any shortfall fires


def test_table_counts_equal_the_events_in_the_files(tmp_path: Path) -> None:
    console = Console(file=io.StringIO())
    assert (
        report_command(DEMO, fmt="csv", out=tmp_path, figures=False, reps=50, console=console) == 0
    )
    table = pd.read_csv(tmp_path / "prune_events.csv").set_index(["task", "algorithm"])
    events = _file_events(_data(DEMO))
    assert set(table.index) == {("Pendulum-v1", m) for m in PRUNING}  # no gamid, td3, sac
    for (task, method), row in table.iterrows():
        per_rule = {
            r: sum(n for (t, m, rr, _), n in events.items() if (t, m, rr) == (task, method, r))
            for r in RULES
        }
        assert {r: row[r] for r in RULES} == per_rule
        assert row["total"] == sum(per_rule.values()) > 0
        assert row["runs"] == row["runs_pruned"] == 2
    aggressive = table.loc[("Pendulum-v1", PRUNING[0])]
    assert (aggressive["redundancy"], aggressive["performance"]) == (12, 0)  # 7 actors -> 1
    assert aggressive["first_prune_step_mean"] == 2000 and aggressive["first_prune_step_std"] == 0


def test_first_prune_step_and_both_rules(demo_copy: Path) -> None:
    seed0 = demo_copy / "Pendulum-v1" / "aeap-conservative" / "seed-0"
    _rewrite_events(seed0, _first_prune_by_performance)
    _rewrite_events(
        seed0.parent / "seed-1", lambda ev: [{**e, "step": e["step"] + 500} for e in ev]
    )
    table = prune_table(_data(demo_copy))
    rows = {r["algorithm"]: r for r in table.records}
    conservative = rows[PRUNING[1]]
    assert (conservative["performance"], conservative["redundancy"]) == (1, 3)
    assert conservative["first_prune_step_mean"] == 2250  # 2000 and 2500
    assert conservative["first_prune_step_std"] == 250


def test_figure_marks_every_event_with_its_rule_and_algorithm(demo_copy: Path) -> None:
    run = demo_copy / "Pendulum-v1" / "aeap-conservative" / "seed-0"
    _rewrite_events(run, _first_prune_by_performance)
    data = _data(demo_copy)
    fig = active_actors_figure(data)
    assert fig is not None
    assert _drawn_events(fig) == _file_events(data)
    (ax,) = fig.axes
    curves = {line.get_label(): line for line in ax.lines}
    markers = {line.get_gid(): line for line in ax.lines if line.get_gid()}
    assert set(markers) == {
        f"{PRUNE_GID}:{PRUNING[0]}:redundancy",
        f"{PRUNE_GID}:{PRUNING[1]}:redundancy",
        f"{PRUNE_GID}:{PRUNING[1]}:performance",
    }
    for gid, line in markers.items():
        _, method, rule = gid.split(":")
        assert line.get_marker() == PRUNE_MARKERS[rule]
        assert line.get_markerfacecolor() == curves[method].get_color()
    shapes = {gid.rsplit(":", 1)[1]: line.get_marker() for gid, line in markers.items()}
    assert shapes["performance"] != shapes["redundancy"]
    # One lane per algorithm, one row per rule: no marker hides another.
    heights = {gid: line.get_ydata()[0] for gid, line in markers.items()}
    assert len(set(heights.values())) == 3
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert {"prune: performance", "prune: redundancy", *PRUNING, "gamid"} == set(legend)


def test_no_pruning_and_no_prune_events_are_said(demo_copy: Path, tmp_path: Path) -> None:
    write_runs(tmp_path / "fixed", [SyntheticRun("td3", "Hopper-v5", 0)])
    none = prune_table(_data(tmp_path / "fixed"))
    assert not none.rows and "No algorithm with pruning in these runs." in none.notes
    for run in demo_copy.glob("Pendulum-v1/aeap-*/seed-*"):
        _rewrite_events(run, lambda ev: [])
    quiet = prune_table(_data(demo_copy))
    assert [r["total"] for r in quiet.records] == [0, 0]  # pruning configured, never fired
    assert "No prune events in these runs: no rule fired." in quiet.notes
    fig = active_actors_figure(_data(demo_copy))
    assert fig is not None and not fig.axes[0].texts
    assert not any((line.get_gid() or "").startswith(PRUNE_GID) for line in fig.axes[0].lines)


def test_reading_skips_other_records_and_a_torn_line(tmp_path: Path) -> None:
    lines = [
        {"step": 10, "type": "note"},
        {"step": 30, "type": "prune", "actor": 2, "rule": "redundancy"},
        {"step": 20, "type": "prune", "actor": 1, "rule": "performance"},
        {"type": "prune", "rule": "performance"},  # no step
    ]
    text = "".join(json.dumps(line) + "\n" for line in lines) + '{"step": 40, "type": "pr'
    (tmp_path / "events.jsonl").write_text(text)
    events, _ = read_pruning_events(tmp_path)
    assert [(e.step, e.rule, e.actor) for e in events] == [
        (20, "performance", 1),
        (30, "redundancy", 2),
    ]
    assert read_pruning_events(tmp_path / "absent") == ([], [])
