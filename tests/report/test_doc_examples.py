"""docs/report.md's worked examples against `bench report` on the committed runs they quote.

The examples (scores at equal compute, the figures over all tasks) are
`bench report results/reference/earlier_settings/paper_study --clock cpu`: runs at settings no
longer used, kept apart and never rerun (results/reference/earlier_settings/README.md), so the
quoted numbers hold for good unless the report's computation changes; then this test fails and
the page (and `sh docs/figures/report/remake.sh`, the figures) must be redone. Each quoted
number is compared at the precision the page shows. No figures are drawn, no time is measured.
"""

from __future__ import annotations

import re
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from benchsuite import cli

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "report.md"
FOLDER = "results/reference/earlier_settings/paper_study"
COMMAND = f"`bench report {FOLDER} --clock cpu`"
NUM = r"(-?\d+\.\d\d)"
INTERVAL = rf"{NUM} \[{NUM}, {NUM}\]"


def _section(start: str, end: str) -> str:
    """The page's text from the heading ``start`` to the heading ``end``, lines joined."""
    text = DOC.read_text()
    return " ".join(text[text.index(start) : text.index(end)].split())


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The csv report of the committed folder the examples quote (tables only)."""
    out = tmp_path_factory.mktemp("doc-examples")
    args = ["report", str(ROOT / FOLDER), "--clock", "cpu", "--format", "csv", "--no-figures",
            "--out", str(out)]  # fmt: skip
    result = CliRunner().invoke(cli.app, args)
    assert result.exit_code == 0, result.output
    return out


def _shown(*values: float) -> tuple[str, ...]:
    return tuple(f"{v:.2f}" for v in values)


def test_the_figures_examples_quote_the_aggregate_and_improvement_tables(report: Path) -> None:
    """Every ``<algo>'s IQM x [lo, hi]``, ``x [lo, hi] for <algo>`` (the mean) and
    ``P(A > B) = p [lo, hi]`` of the figures' section is the report's record, rounded."""
    section = _section("### Over all tasks", "### Per task")
    assert COMMAND in section and "results/reference/paper_study" not in section
    aggregate = pd.read_csv(report / "aggregate.csv").set_index("algorithm")
    iqms = re.findall(rf"([\w-]+)'s IQM {INTERVAL}", section)
    means = re.findall(rf"{INTERVAL} for ([\w-]+)", section)
    assert len(iqms) >= 2 and means
    for algo, *quoted in iqms:
        row = aggregate.loc[algo]
        assert tuple(quoted) == _shown(row.iqm, row.iqm_ci_low, row.iqm_ci_high), algo
    for *quoted, algo in means:
        row = aggregate.loc[algo]
        assert tuple(quoted) == _shown(row["mean"], row.mean_ci_low, row.mean_ci_high), algo

    improvement = pd.read_csv(report / "improvement.csv").set_index(["algorithm_a", "algorithm_b"])
    pairs = re.findall(rf"P\(([\w-]+) > ([\w-]+)\) = {INTERVAL}", section)
    assert len(pairs) >= 2
    for a, b, *quoted in pairs:
        if (a, b) in improvement.index:
            row = improvement.loc[(a, b)]
            expected = _shown(row.p_improvement, row.ci_low, row.ci_high)
        else:  # P(B > A) = 1 - P(A > B), the interval mirrored
            row = improvement.loc[(b, a)]
            expected = _shown(1 - row.p_improvement, 1 - row.ci_high, 1 - row.ci_low)
        assert tuple(quoted) == expected, (a, b)


def test_the_equal_compute_example_quotes_its_budgets(report: Path) -> None:
    """``<task> (1x: B CPU-s[, <algo> seed s])`` of the equal-compute example is the task's 1x
    budget and the run it is."""
    section = _section("## Scores at equal compute", "## The bandit study")
    assert COMMAND in section
    table = pd.read_csv(report / "equal_compute.csv")
    base = table[table.budget_multiple == 1].groupby("task").first()
    quoted = re.findall(r"([\w-]+-v\d+) \(1x: ([\d,]+) CPU-s(?:, ([\w-]+) seed (\d+))?\)", section)
    assert len(quoted) >= 2
    for task, budget, algo, seed in quoted:
        assert budget == f"{base.loc[task, 'budget_cpu_s']:,.0f}", task
        if algo:
            assert (algo, int(seed)) == (base.loc[task, "base_algorithm"],
                                         base.loc[task, "base_seed"]), task  # fmt: skip
