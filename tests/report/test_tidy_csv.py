"""`bench report --format csv` writes tidy data: every table, numbers in number columns; the
other formats keep their formatted cells."""

from __future__ import annotations

import io
from pathlib import Path

import pandas as pd
import pytest
from rich.console import Console

from benchsuite.report import report_command
from benchsuite.report.render import to_csv
from benchsuite.report.tables import Row, Table
from tests.support.standard_results import standard_specs
from tests.support.synthetic import SyntheticRun, write_runs

DEMO = Path(__file__).resolve().parents[2] / "results" / "reference" / "demo"

LABEL_COLUMNS = {
    "rules",  # pruning_checks: the rules switched on
    "reading",  # pruning_checks: the redundancy rule's reading(s) the runs used
    "family",
    "task",
    "algorithm",
    "algorithm_a",
    "algorithm_b",
    "verdict",  # improvement: what the interval decides (A ahead, B ahead, undecided)
    "base_algorithm",  # equal_compute: the algorithm of the task's shortest run
    "score",
    "unfair_reason",
    "cpu_models",  # efficiency: the CPU models of a cell's runs
    "strategy",
    "setting",
    "experiment",
    "algo",
    "status",
    "cause",
    "paper_column",
}
"""The text columns of the tidy tables; every other column must read as numbers."""


def _report(results: Path, out: Path, fmt: str) -> Path:
    console = Console(file=io.StringIO())
    status = report_command(
        results, fmt=fmt, out=out, figures=False, reps=50, paper=True, console=console
    )
    assert status == 0
    return out


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The standard synthetic results plus bandit runs of another size, so that every table
    kind is written (bandit_sensitivity needs bandit runs whose configs differ)."""
    root = tmp_path_factory.mktemp("tidy") / "results"
    bigger = [
        SyntheticRun(
            "aeap-n4", "Bandit1D-v0", s, family="bandit", level=1.0, n_actors=4, bandit_actions=True
        )
        for s in range(2)
    ]
    write_runs(root, [*standard_specs(), *bigger])
    return root


@pytest.mark.parametrize("source", ["synthetic", "demo"])
def test_every_csv_is_tidy(source: str, synthetic: Path, tmp_path: Path) -> None:
    results = synthetic if source == "synthetic" else DEMO
    out = _report(results, tmp_path, "csv")
    written = {p.stem for p in out.glob("*.csv")}
    expected = {p.stem for p in _report(results, tmp_path / "md", "md").glob("*.md")}
    assert written == expected  # every table the report writes gets a tidy CSV
    if source == "synthetic":
        assert {"bandit", "bandit_sensitivity", "paper_table2", "prune_events"} <= written
        assert "pruning_checks" in written
    for name in sorted(written):
        frame = pd.read_csv(out / f"{name}.csv")
        assert len(frame.columns) == len(set(frame.columns)), name
        for column in frame.columns:
            text = column in LABEL_COLUMNS or column.endswith("rank_mark")
            if not text and len(frame):
                assert pd.api.types.is_numeric_dtype(frame[column]), f"{name}.{column}"
        for column in frame.columns.intersection(["task", "algorithm"]):
            assert frame[column].notna().all(), f"{name}.{column}"
        marks = [c for c in frame.columns if c.endswith("rank_mark")]
        for column in marks:
            assert set(frame[column].dropna()) <= {"best", "second"}, f"{name}.{column}"


def test_csv_numbers_are_unrounded_and_marks_stand_apart(synthetic: Path, tmp_path: Path) -> None:
    out = _report(synthetic, tmp_path, "csv")
    table2 = pd.read_csv(out / "table2.csv")
    unrounded = table2["mean"].dropna().map(lambda x: x != round(x, 2))
    assert unrounded.any()  # not the display's rounding
    assert set(table2["rank_mark"].dropna()) == {"best", "second"}
    aggregate = pd.read_csv(out / "aggregate.csv")
    assert not aggregate.map(lambda x: isinstance(x, str) and "[" in x).to_numpy().any()


def test_other_formats_keep_their_formatted_cells(module_results: Path, tmp_path: Path) -> None:
    md = (_report(module_results, tmp_path / "md", "md") / "table2.md").read_text()
    latex = _report(module_results, tmp_path / "tex", "latex")
    tex = (latex / "aggregate.tex").read_text() + (latex / "table2.tex").read_text()
    html = (_report(module_results, tmp_path / "html", "html") / "table2.html").read_text()
    assert "**" in md and " ± " in md and "(n=3; 1 of 4 failed)" in md
    assert r"\textbf{" in tex and r"\underline{" in tex and "] & " in tex  # IQM [95% CI]
    assert "<strong>" in html and "<u>" in html and " ± " in html
    assert "rank_mark" not in md + tex + html


def test_a_table_without_tidy_columns_is_refused() -> None:
    table = Table("t", "T", ["A"], rows=[Row("", [])])
    with pytest.raises(ValueError, match="no tidy columns"):
        to_csv(table)
    table.columns, table.records = ["a", "n"], [{"a": 1.0, "c": 2}]
    with pytest.raises(ValueError, match=r"\['c'\] not in columns"):
        to_csv(table)
    table.records = [{"a": float("nan"), "n": 3}, {"a": 0.1 + 0.2, "n": None}, {}]
    assert to_csv(table) == "a,n\n,3\n0.30000000000000004,\n,\n"  # full precision; NaN empty
