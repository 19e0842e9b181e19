"""What every report figure is drawn with: one colour per algorithm, the panel grid, the legend
outside the axes, and the PNG + PDF files.

Figures are bare `matplotlib.figure.Figure` objects (Agg canvas for PNG, no pyplot global
state), so reports can be built in worker threads or tests without a display. Sizes are set in
inches and fonts in points, so a panel reads the same in every figure: 4.2 x 3.2 inches, a PNG
at 150 dpi (630 x 480 pixels a panel), the PDF as vectors.
"""

from __future__ import annotations

import gc
import math
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.colors import to_hex
from matplotlib.figure import Figure
from matplotlib.font_manager import FontProperties
from matplotlib.textpath import TextToPath

from benchsuite.report.png_pdf import write_png_and_pdf

PNG_DPI = 150
PANEL_INCHES = (4.2, 3.2)
"""Width and height of one subplot, axis labels included."""
MAX_COLUMNS = 4
FONT_PT = 9.0
"""Tick labels, axis labels and legend entries; titles are one size up."""
RC = {
    # A fixed title height skips matplotlib's per-axes title auto-positioning (a costly
    # bounding-box pass).
    "axes.titley": 1.0,
    "font.size": FONT_PT,
    "axes.titlesize": FONT_PT + 1,
    "axes.labelsize": FONT_PT,
    "xtick.labelsize": FONT_PT,
    "ytick.labelsize": FONT_PT,
    "legend.fontsize": FONT_PT,
    "figure.titlesize": FONT_PT + 3,
}
"""matplotlib settings every report figure is drawn under (``matplotlib.rc_context(RC)``)."""

PALETTE = (
    "#0173b2",
    "#de8f05",
    "#029e73",
    "#d55e00",
    "#cc78bc",
    "#ca9161",
    "#56b4e9",
    "#fbafe4",
    "#b5a400",
    "#949494",
)
"""seaborn's colour-blind-safe palette, rliable's default, with two changes: its yellow
darkened (#ece133 is near-invisible as a line on white) and its grey last, since the
per-algorithm panels draw the other algorithms in light grey: up to nine algorithms get no
grey, ten get ten distinct colours."""

CONTEXT_GREY = "0.8"
"""The other algorithms behind one algorithm's panel."""

Colours = Mapping[str, str]
"""Algorithm label -> colour (hex)."""


def algorithm_colours(methods: Sequence[str]) -> dict[str, str]:
    """One colour per algorithm, in the order of ``methods``: made once per report and given to
    every figure, so an algorithm has one colour everywhere. Up to ten algorithms take
    :data:`PALETTE`; more take evenly spaced hues of matplotlib's ``turbo`` map."""
    if len(methods) <= len(PALETTE):
        return dict(zip(methods, PALETTE, strict=False))
    hues = matplotlib.colormaps["turbo"](np.linspace(0.05, 0.95, len(methods)))
    return {m: to_hex(c) for m, c in zip(methods, hues, strict=True)}


@dataclass(frozen=True)
class FigureFile:
    """A written figure: its name, title, caption, the PNG and PDF paths, the table it is
    shown beside in report.html (``beside``, a table name; "" for none) and the PNG's dots per
    inch."""

    name: str
    title: str
    caption: str
    png: Path
    pdf: Path
    beside: str = ""
    dpi: int = PNG_DPI


@dataclass(frozen=True)
class Margins:
    """Space around the panels, in inches: titles above, tick labels left and below."""

    left: float = 0.8
    right: float = 0.25
    top: float = 0.7
    bottom: float = 0.65


def apply_margins(fig: Figure, margins: Margins, wspace: float, hspace: float) -> None:
    """Place the panels ``margins`` inches from the figure's edges."""
    width, height = fig.get_size_inches()
    fig.subplots_adjust(
        left=margins.left / width,
        right=1 - margins.right / width,
        top=1 - margins.top / height,
        bottom=margins.bottom / height,
        wspace=wspace,
        hspace=hspace,
    )


def current_margins(fig: Figure) -> Margins:
    """The figure's margins in inches, as :func:`apply_margins` set them."""
    width, height = fig.get_size_inches()
    pars = fig.subplotpars
    return Margins(
        pars.left * width, (1 - pars.right) * width, (1 - pars.top) * height, pars.bottom * height
    )


def subplots(
    n: int,
    title: str,
    columns: int = MAX_COLUMNS,
    panel: tuple[float, float] = PANEL_INCHES,
    sharey: bool = False,
) -> tuple[Figure, list[Axes]]:
    """A figure with n panels in a grid at most ``columns`` wide; the cells after the last
    panel empty (with ``sharey``, hidden axes: matplotlib's shared grid hides the inner
    panels' y tick labels).

    Margins are fixed in inches instead of a layout engine: constrained layout doubles the
    drawing time, which dominates the report's runtime. Unshared panels are made one by one,
    none for the empty cells: an axes costs as much to make hidden as shown.
    """
    ncols = min(columns, max(1, n))
    nrows = max(1, math.ceil(n / ncols))
    margins = Margins()
    width = panel[0] * ncols + margins.left + margins.right
    height = panel[1] * nrows + margins.top + margins.bottom
    fig = Figure(figsize=(width, height))
    apply_margins(fig, margins, wspace=0.35, hspace=0.55)
    if sharey:
        axes = list(fig.subplots(nrows, ncols, squeeze=False, sharey=True).ravel())
        for ax in axes[n:]:
            ax.set_visible(False)
    else:
        grid = fig.add_gridspec(nrows, ncols)
        axes = [fig.add_subplot(grid[i // ncols, i % ncols]) for i in range(n)]
    for ax in axes[:n]:
        ax.locator_params(nbins=5)  # fewer ticks: tick creation is most of the draw time
    fig.suptitle(title)
    return fig, axes[:n]


def text_inches(text: str, size: float = FONT_PT) -> float:
    """The width of ``text`` in inches at ``size`` points (no renderer needed; 10 % slack for
    the hinting of the PNG)."""
    width, _, _ = TextToPath().get_text_width_height_descent(
        text, FontProperties(size=size), ismath=False
    )
    return 1.1 * width / 72


LEGEND_ROW_INCHES = 0.24
"""Height of one legend entry."""
_LEGEND_HANDLE_INCHES = 0.55
"""Handle, the gaps beside it and the column gap, per legend column."""
MAX_LEGEND_ROWS = 16
"""More entries than this wrap into another legend column."""


def labelled_artists(axes: Sequence[Axes], extra: Sequence[Artist] = ()) -> dict[str, Artist]:
    """Every labelled artist of ``axes`` once (the first with each label), then ``extra``
    (labelled stand-ins drawn in no axes, e.g. the prune-rule markers)."""
    found: dict[str, Artist] = {}
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            found.setdefault(label, handle)
    for artist in extra:
        found.setdefault(str(artist.get_label()), artist)
    return found


def legend_outside(fig: Figure, entries: Mapping[str, Artist], title: str | None = None) -> None:
    """One legend to the right of every panel, its top level with the panels' top.

    The figure is widened by the legend's width (measured from its longest label), and made
    taller if the entries need more height than the panels, so no entry covers a curve and
    none is cut off, at nine algorithms as at two.
    """
    if not entries:
        return
    labels = list(entries)
    ncols = math.ceil(len(labels) / MAX_LEGEND_ROWS)
    rows = math.ceil(len(labels) / ncols)
    longest = max(text_inches(label) for label in [*labels, title or ""])
    legend_width = ncols * (longest + _LEGEND_HANDLE_INCHES) + 0.2
    margins = current_margins(fig)
    pars = fig.subplotpars
    width, height = fig.get_size_inches()
    needed = (rows + (1 if title else 0)) * LEGEND_ROW_INCHES + 0.3
    panels_height = (pars.top - pars.bottom) * height
    fig.set_size_inches(width + legend_width, height + max(0.0, needed - panels_height))
    grown = Margins(margins.left, margins.right + legend_width, margins.top, margins.bottom)
    apply_margins(fig, grown, wspace=pars.wspace, hspace=pars.hspace)
    new_width, new_height = fig.get_size_inches()
    fig.legend(
        [entries[x] for x in labels],
        labels,
        loc="upper left",
        bbox_to_anchor=(1 - (legend_width + margins.right - 0.15) / new_width,
                        1 - margins.top / new_height),
        ncols=ncols,
        title=title,
        frameon=False,
        alignment="left",
    )


def save(
    fig: Figure, out_dir: Path, name: str, title: str, caption: str, beside: str = ""
) -> FigureFile:
    """Write ``fig`` as ``<name>.png`` (:data:`PNG_DPI`) and ``<name>.pdf`` into ``out_dir``,
    from one draw (:func:`~benchsuite.report.png_pdf.write_png_and_pdf`)."""
    png, pdf = out_dir / f"{name}.png", out_dir / f"{name}.pdf"
    write_png_and_pdf(fig, png, pdf, PNG_DPI)
    return FigureFile(name, title, caption, png, pdf, beside)


@contextmanager
def figure_garbage() -> Iterator[None]:
    """Pause the automatic garbage collection while figures are drawn; the drawing code
    calls :func:`collect_figure` after each figure.

    A figure is cyclic garbage once saved (the figure, its axes and their artists refer to
    each other), so only the cycle collector frees it. Its automatic passes, set off by the
    figures' own allocations, scan every live object of the process each time they reach the
    oldest generation (some 300,000 with torch, scipy and matplotlib imported: 0.2 to 0.5
    CPU-s a pass, three a report of 500 runs). With them paused, everything a figure made
    stays in the youngest generation, where collecting that generation alone frees it.
    """
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def collect_figure() -> None:
    """Free the figures drawn since the last call (inside :func:`figure_garbage`)."""
    gc.collect(0)
