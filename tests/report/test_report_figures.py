"""The report's figures for people: one colour per algorithm in every
figure, the rliable figures built on the report's own estimates, legends outside the panels at
nine algorithms, 150 dpi PNG beside the PDF, and report.html naming only files that exist."""

from __future__ import annotations

import base64
import gc
import io
import math
import re
import weakref
import xml.etree.ElementTree as ET
from collections import defaultdict
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import matplotlib.image
import numpy as np
import pytest
import scipy.stats
from matplotlib.artist import Artist
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import PathCollection
from matplotlib.colors import to_hex
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Rectangle
from rich.console import Console
from rliable import metrics as rly

from benchsuite.report import aggregate_figures as agg
from benchsuite.report import plotting, report_command
from benchsuite.report.command import build_tables
from benchsuite.report.dataset import Dataset, FinalRule, build_dataset
from benchsuite.report.loader import load_results
from benchsuite.report.plotting import (
    CONTEXT_GREY,
    PALETTE,
    PNG_DPI,
    algorithm_colours,
    collect_figure,
    figure_garbage,
    subplots,
)
from benchsuite.report.tables import UNFAIR_MARK as DAGGER
from benchsuite.report.tables import Table, default_pairs
from benchsuite.store.results import read_jsonl
from tests.support.synthetic import SyntheticRun, write_runs

REPS = 200
NAMES = ("alpha", "bravo", "charlie", "delta", "echo", "foxtrot", "golf", "hotel", "india")
NINE = [f"algo-{name}" for name in NAMES]
AGGREGATE_FIGURES = {
    "interval_estimates",
    "performance_profiles",
    "sample_efficiency",
    "probability_of_improvement",
}


def _specs(algos: list[str], seeds: int = 3) -> list[SyntheticRun]:
    """Each algorithm on two MuJoCo tasks, the odd ones 3-actor ensembles (so that the
    ensemble figures are drawn too), levels spread so the algorithms differ."""
    return [
        SyntheticRun(algo, env, seed, level=1000.0 + 150.0 * i, n_actors=3 if i % 2 else 1)
        for i, algo in enumerate(algos)
        for env in ("Hopper-v5", "Walker2d-v5")
        for seed in range(seeds)
    ]


def _dataset(root: Path) -> Dataset:
    return build_dataset(load_results(root).runs, FinalRule())


def _tables(data: Dataset) -> list[Table]:
    return build_tables(data, default_pairs(data.methods), reps=REPS)


def _report(results: Path, out: Path) -> dict[str, Figure]:
    """``report_command`` in html; every figure it saves, by file stem."""
    figures: dict[str, Figure] = {}
    write = plotting.write_png_and_pdf

    def keep(fig: Figure, png: Path, *args: Any, **kwargs: Any) -> None:
        figures[png.stem] = fig
        write(fig, png, *args, **kwargs)

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(plotting, "write_png_and_pdf", keep)
        status = report_command(results, fmt="html", out=out, reps=REPS,
                                console=Console(file=io.StringIO()))  # fmt: skip
    assert status == 0
    return figures


@pytest.fixture(scope="module")
def nine(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path, dict[str, Figure]]:
    """Nine algorithms on two tasks: results folder, html report folder, the figures."""
    root = tmp_path_factory.mktemp("nine")
    write_runs(root / "results", _specs(NINE))
    return root / "results", root / "report", _report(root / "results", root / "report")


@pytest.fixture(scope="module")
def small(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Three algorithms (one axes per figure) on two tasks, 4 seeds."""
    root = tmp_path_factory.mktemp("small") / "results"
    write_runs(root, _specs(["aeap", "sac", "td3"], seeds=4))
    return root


# -- one colour per algorithm ---------------------------------------------------------------


def test_nine_algorithms_get_nine_distinct_colours_none_of_them_the_context_grey() -> None:
    colours = algorithm_colours(NINE)
    assert list(colours) == NINE and len(set(colours.values())) == 9
    assert to_hex(CONTEXT_GREY) not in colours.values()
    assert list(colours.values()) == list(PALETTE[:9])
    many = algorithm_colours([f"a{i}" for i in range(13)])
    assert len(set(many.values())) == 13


def _colours_of(artist: Artist) -> set[str]:
    if isinstance(artist, Line2D):
        return {to_hex(artist.get_color())}
    if isinstance(artist, PathCollection):  # a scatter: filled, or hollow (edge only)
        faces = artist.get_facecolors()
        drawn = faces if len(faces) else artist.get_edgecolors()
        return {to_hex(c, keep_alpha=False) for c in drawn}
    if isinstance(artist, Rectangle):
        return {to_hex(artist.get_facecolor(), keep_alpha=False)}
    return set()


def _labelled(fig: Figure) -> Iterator[tuple[str, Artist]]:
    """(label, artist) of every visible labelled line, scatter and bar of the figure."""
    for ax in fig.axes:
        for artist in [*ax.lines, *ax.collections]:
            label = str(artist.get_label())
            if not label.startswith("_") and artist.get_alpha() != 0:
                yield label, artist
        for container in ax.containers:  # bars: the label is the container's
            for patch in container.patches:
                if patch.get_alpha() != 0:  # rliable's invisible twin bars (Y's labels)
                    yield str(container.get_label()), patch
    for legend in fig.legends:
        for handle, text in zip(legend.legend_handles, legend.get_texts(), strict=True):
            if handle is not None:
                yield text.get_text(), handle


def test_every_figure_draws_each_algorithm_in_its_one_colour(
    nine: tuple[Path, Path, dict[str, Figure]],
) -> None:
    _, _, figures = nine
    colours = algorithm_colours(NINE)
    seen: dict[str, set[str]] = defaultdict(set)
    for name, fig in figures.items():
        for label, artist in _labelled(fig):
            method = label.removesuffix(f" {DAGGER}")
            if method in colours:
                drawn = _colours_of(artist)
                assert drawn <= {colours[method]}, (name, method, drawn)
                seen[method].add(name)
    expected = {"learning_curves", "return_vs_wallclock"} | AGGREGATE_FIGURES
    for method in NINE:
        # P(X > Y) bars take X's colour; the last algorithm is never an X (pairs are sorted).
        wanted = expected - {"probability_of_improvement"} if method == NINE[-1] else expected
        assert wanted <= seen[method], (method, wanted - seen[method])
    ensembles = NINE[1::2]
    for method in ensembles:
        assert {"active_actors", "selection_ratios"} <= seen[method], method


# -- sizes: legends outside, 150 dpi ------------------------------------------------------------


def test_legends_sit_outside_every_panel_and_inside_the_figure(
    nine: tuple[Path, Path, dict[str, Figure]],
) -> None:
    _, _, figures = nine
    for name, fig in figures.items():
        FigureCanvasAgg(fig)
        renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
        whole = fig.bbox
        for legend in fig.legends:
            box = legend.get_window_extent(renderer)
            assert whole.x0 - 1 <= box.x0 and box.x1 <= whole.x1 + 1, name
            assert whole.y0 - 1 <= box.y0 and box.y1 <= whole.y1 + 1, name
            for ax in fig.axes:
                if ax.get_visible():
                    assert not box.overlaps(ax.get_window_extent(renderer)), (name, ax.get_title())
        for ax in fig.axes:
            assert ax.get_legend() is None, name  # no legend inside a panel


def test_pngs_are_150_dpi_and_pdfs_beside_them(nine: tuple[Path, Path, dict[str, Figure]]) -> None:
    _, report, figures = nine
    assert PNG_DPI >= 150
    assert AGGREGATE_FIGURES <= set(figures)
    for name, fig in figures.items():
        image = matplotlib.image.imread(report / "figures" / f"{name}.png")
        width, height = fig.get_size_inches()
        expected = np.array([height, width]) * PNG_DPI  # matplotlib truncates to pixels
        assert (np.abs(np.array(image.shape[:2]) - expected) <= 1).all(), name
        assert (report / "figures" / f"{name}.pdf").read_bytes().startswith(b"%PDF"), name


def test_nine_algorithms_get_a_panel_each_with_the_others_in_grey(
    nine: tuple[Path, Path, dict[str, Figure]],
) -> None:
    _, _, figures = nine
    for name in ("performance_profiles", "sample_efficiency"):
        panels = [ax for ax in figures[name].axes if ax.get_visible()]
        assert [ax.get_title() for ax in panels] == NINE, name
        for ax in panels:
            grey = [ln for ln in ax.lines if ln.get_color() == CONTEXT_GREY]
            assert len(grey) == len(NINE) - 1, (name, ax.get_title())


# -- report.html ----------------------------------------------------------------------------------

XHTML = {"h": "http://www.w3.org/1999/xhtml"}


def test_every_figure_file_the_html_names_exists_and_is_not_empty(
    nine: tuple[Path, Path, dict[str, Figure]],
) -> None:
    _, report, figures = nine
    page = (report / "report.html").read_text()
    named = re.findall(r'(?:href|src)="(?!data:|#)([^"]+)"', page)
    assert named
    for path in named:
        assert (report / path).is_file() and (report / path).stat().st_size > 0, path
    pngs = {p for p in named if p.endswith(".png")}
    assert pngs == {f"figures/{name}.png" for name in figures}
    assert {p for p in named if p.endswith(".pdf")} == {f"figures/{n}.pdf" for n in figures}


def test_each_figure_is_shown_with_its_table_and_is_the_png_it_links(
    nine: tuple[Path, Path, dict[str, Figure]],
) -> None:
    _, report, _ = nine
    root = ET.parse(report / "report.html").getroot()
    beside = {}
    for section in root.iter("{http://www.w3.org/1999/xhtml}section"):
        for figure in section.findall("h:figure", XHTML):
            img = figure.find("h:img", XHTML)
            link = figure.find(".//h:a", XHTML)
            assert img is not None and link is not None
            embedded = base64.b64decode(img.get("src", "").split(",", 1)[1])
            assert embedded == (report / link.get("href", "")).read_bytes()
            beside[Path(link.get("href", "")).stem] = section.get("id")
    assert beside["interval_estimates"] == beside["performance_profiles"] == "t-aggregate"
    assert beside["sample_efficiency"] == "t-aggregate"
    assert beside["probability_of_improvement"] == "t-improvement"
    assert beside["learning_curves"] == "t-table2"
    assert beside["return_vs_wallclock"] == "t-efficiency"


# -- the figures' numbers are the report's estimates ----------------------------------------


def _aggregate(tables: list[Table]) -> Table:
    return next(t for t in tables if t.name == "aggregate")


def test_interval_estimates_draw_the_aggregate_tables_iqm_and_mean(small: Path) -> None:
    data = _dataset(small)
    tables = _tables(data)
    norm = agg.normalised_scores(data)
    assert norm is not None
    aggregate = _aggregate(tables)
    # A doctored table: the figure must show the table's numbers, not a bootstrap of its own.
    for record in aggregate.records:
        record["iqm_ci_low"] = -0.25
    estimates = agg.aggregate_estimates(norm, aggregate, reps=REPS)
    for record in aggregate.records:
        iqm, median, mean, gap = estimates[str(record["algorithm"])]
        assert (iqm.point, iqm.low, iqm.high) == (record["iqm"], -0.25, record["iqm_ci_high"])
        assert (mean.point, mean.low, mean.high) == (
            record["mean"], record["mean_ci_low"], record["mean_ci_high"])
        scores = norm.scores[str(record["algorithm"])]
        assert median.point == pytest.approx(rly.aggregate_median(scores))
        assert gap.point == pytest.approx(rly.aggregate_optimality_gap(scores, 1.0))
        assert (gap.low, gap.high) == pytest.approx((1 - mean.high, 1 - mean.low))
    fig = agg.interval_estimates_figure(estimates, algorithm_colours(data.methods))
    iqm_axes = fig.axes[0]
    bars = {str(c.get_label()): c.patches[0] for c in iqm_axes.containers}
    for method, (iqm, *_) in estimates.items():
        assert bars[method].get_x() == pytest.approx(iqm.low)
        assert bars[method].get_x() + bars[method].get_width() == pytest.approx(iqm.high)
    assert [t.get_text() for t in iqm_axes.get_yticklabels()] == list(estimates)


def test_median_interval_agrees_with_rliable_library() -> None:
    from rliable import library as rly_library

    scores = np.random.default_rng(3).uniform(size=(8, 5))
    ours = agg.median_estimate(scores, reps=4000)
    _, intervals = rly_library.get_interval_estimates(
        {"x": scores}, lambda s: np.array([rly.aggregate_median(s)]), reps=4000
    )
    low, high = intervals["x"][:, 0]
    assert ours.low == pytest.approx(low, abs=0.05)
    assert ours.high == pytest.approx(high, abs=0.05)
    assert math.isnan(agg.median_estimate(scores[:1]).low)  # 1 run per task: no interval


def test_performance_profile_hand_checked() -> None:
    scores = np.array([[0.0, 0.5], [1.0, 0.25]])  # (runs x tasks)
    taus = np.array([0.0, 0.3, 0.5, 1.0])
    profile, low, high = agg.performance_profile(scores, taus, reps=REPS)
    assert profile.tolist() == [0.75, 0.5, 0.25, 0.0]  # fraction of the 4 scores above tau
    assert (low <= profile).all() and (profile <= high).all()
    same = np.array([[0.2, 0.8], [0.2, 0.8]])  # nothing to resample within a task
    profile, low, high = agg.performance_profile(same, taus, reps=REPS)
    assert profile.tolist() == low.tolist() == high.tolist() == [1.0, 0.5, 0.5, 0.0]
    _, low, _ = agg.performance_profile(scores[:1], taus)
    assert np.isnan(low).all()


def test_iqm_curve_is_the_iqm_of_each_evaluation_by_hand(small: Path) -> None:
    """Each point recomputed from metrics.jsonl: the evaluation at that step, normalised by
    the final scores' (mean of the last 3 evaluations) range over every run of the task."""
    data = _dataset(small)
    norm = agg.normalised_scores(data)
    assert norm is not None
    x, by_budget = agg.curve_points(norm)
    assert not by_budget and x.tolist() == [1000.0 * (i + 1) for i in range(10)]
    evals: dict[tuple[str, str], list[list[float]]] = defaultdict(list)
    for path in sorted(small.glob("*/*/*/seed-*/metrics.jsonl")):
        _, env, algo, _ = path.relative_to(small).parts[:4]
        evals[(env, algo)].append([r["eval_return_mean"] for r in read_jsonl(path)])
    bounds = {}
    for env in norm.tasks:
        finals = [np.mean(e[-3:]) for (task, _), runs in evals.items() if task == env for e in runs]
        bounds[env] = (min(finals), max(finals))
    for method in norm.scores:
        curve = agg.iqm_curve(norm, method, x, by_budget, reps=REPS)
        for i in range(x.size):
            values = [(run[i] - bounds[env][0]) / (bounds[env][1] - bounds[env][0])
                      for env in norm.tasks for run in evals[(env, method)]]  # fmt: skip
            assert curve.iqm[i] == pytest.approx(scipy.stats.trim_mean(values, 0.25)), (method, i)
            assert curve.low[i] <= curve.iqm[i] <= curve.high[i]


def test_tasks_with_different_budgets_share_the_fraction_of_the_budget(tmp_path: Path) -> None:
    specs = [SyntheticRun(a, "Hopper-v5", s, n_evals=10) for a in ("td3", "sac") for s in range(3)]
    specs += [SyntheticRun(a, "Walker2d-v5", s, n_evals=4, eval_every=5000)
              for a in ("td3", "sac") for s in range(3)]  # fmt: skip
    write_runs(tmp_path, specs)
    norm = agg.normalised_scores(_dataset(tmp_path))
    assert norm is not None
    x, by_budget = agg.curve_points(norm)
    assert by_budget and x[0] == pytest.approx(0.1) and x[-1] == pytest.approx(1.0)
    curve = agg.iqm_curve(norm, "td3", x, by_budget, reps=REPS)
    assert np.isnan(curve.iqm[0])  # at 10 % Walker2d-v5 (first evaluation at 25 %) has none
    assert np.isfinite(curve.iqm[-1])
    fig = agg.sample_efficiency_figure(norm, algorithm_colours(["sac", "td3"]), reps=REPS)
    assert fig.axes[0].get_xlabel() == "fraction of the step budget"


def test_probability_of_improvement_draws_the_improvement_tables_estimates(small: Path) -> None:
    data = _dataset(small)
    improvement = next(t for t in _tables(data) if t.name == "improvement")
    colours = algorithm_colours(data.methods)
    fig = agg.improvement_figure(improvement, colours)
    assert fig is not None
    ax = fig.axes[0]
    rows = improvement.records
    drawn = [p for c in ax.containers for p in c.patches]
    assert len(drawn) == len(rows) == 3
    for patch, record in zip(drawn, rows, strict=True):
        assert patch.get_x() == pytest.approx(record["ci_low"])
        assert patch.get_x() + patch.get_width() == pytest.approx(record["ci_high"])
        colour = to_hex(patch.get_facecolor(), keep_alpha=False)
        assert colour == colours[str(record["algorithm_a"])]
    ticks = [t.get_text() for t in ax.get_yticklabels()]
    assert ticks == [r["algorithm_a"] for r in rows]
    points = sorted(np.concatenate([c.get_segments() for c in ax.collections])[:, 0, 0])
    assert points == pytest.approx(sorted(r["p_improvement"] for r in rows))


def test_one_algorithm_gets_no_comparison_figures(tmp_path: Path) -> None:
    write_runs(tmp_path / "r", [SyntheticRun("td3", "Hopper-v5", s) for s in range(3)])
    figures = _report(tmp_path / "r", tmp_path / "out")
    assert not AGGREGATE_FIGURES & set(figures)


def test_figures_are_freed_with_the_collector_paused() -> None:
    """Inside figure_garbage no automatic collection runs, and collecting the youngest
    generation after a figure frees it (its artists refer to each other: only the cycle
    collector can); the collector's state is restored on leaving, enabled or not."""
    assert gc.isenabled()
    with figure_garbage():
        assert not gc.isenabled()
        fig, axes = subplots(3, "cycles")
        axes[0].plot([0, 1], [1, 0], label="a")
        fig.savefig(io.BytesIO(), format="png")
        gone = weakref.ref(fig)
        del fig, axes
        assert gone() is not None  # cyclic garbage waits for the collector
        collect_figure()
        assert gone() is None
    assert gc.isenabled()
    gc.disable()
    try:
        with figure_garbage():
            pass
        assert not gc.isenabled()
    finally:
        gc.enable()
