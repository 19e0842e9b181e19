"""A figure written as PNG and PDF from one draw (benchsuite.report.png_pdf): the PNG has
savefig's pixels, dpi and Software entry, the PDF savefig's drawing operations in the same
order, and figures the one draw does not handle are saved by savefig."""

from __future__ import annotations

import io
import re
import zlib
from pathlib import Path

import matplotlib
import numpy as np
import pytest
from matplotlib.figure import Figure
from PIL import Image

from benchsuite.report.png_pdf import png_bytes, write_png_and_pdf

DPI = 150


def _figure() -> Figure:
    """Two panels with what the report draws: lines with markers, a band, a scatter, bars,
    a log axis with mathtext tick labels, rotated and centred text, a legend outside."""
    fig = Figure(figsize=(7.0, 3.0))
    left, right = fig.subplots(1, 2)
    x = np.linspace(0, 1e5, 40)
    left.plot(x, np.sqrt(x), marker="o", ms=3, label="curve")
    left.fill_between(x, np.sqrt(x) - 20, np.sqrt(x) + 20, alpha=0.2, lw=0)
    left.scatter(x[::5], np.sqrt(x[::5]), s=10, label="points")
    left.set(title="Hopper-v5", xlabel="env steps", ylabel="return")
    right.bar(np.arange(4), [3.0, 2.0, 1.0, 0.5], 0.4, label="bars")
    right.set_yscale("log")
    right.axhline(1.0, ls="--")
    right.annotate("×2", (1, 2), xytext=(3, 0), textcoords="offset points")
    fig.suptitle("Figure")
    fig.supxlabel(r"normalised score $\tau$")
    fig.legend(loc="upper left", bbox_to_anchor=(0.85, 0.9), frameon=False)
    return fig


def _savefig(fig: Figure, png: Path, pdf: Path) -> None:
    fig.savefig(png, dpi=DPI)
    fig.savefig(pdf)


def _same_png(ours: Path, theirs: Path) -> None:
    """The same pixels, dpi and text entries."""
    with Image.open(ours) as a, Image.open(theirs) as b:
        assert (a.mode, a.size, a.info) == (b.mode, b.size, b.info)
        assert np.array_equal(np.asarray(a), np.asarray(b))


def _page_operations(pdf: Path) -> list[bytes]:
    """The page's content stream (the largest stream) as tokens, every number as ``#``."""
    streams = re.findall(rb"stream\r?\n(.*?)endstream", pdf.read_bytes(), re.S)
    page = max((zlib.decompress(s) for s in streams if s[:1] == b"x"), key=len)
    tokens = re.findall(rb"-?\d+\.?\d*|/[^\s/\[\]<>()]+|\((?:\\.|[^\\)])*\)|[A-Za-z*']+", page)
    return [b"#" if re.fullmatch(rb"-?\d+\.?\d*", t) else t for t in tokens]


def _page_numbers(pdf: Path) -> np.ndarray:
    streams = re.findall(rb"stream\r?\n(.*?)endstream", pdf.read_bytes(), re.S)
    page = max((zlib.decompress(s) for s in streams if s[:1] == b"x"), key=len)
    return np.array([float(t) for t in re.findall(rb"(?<![\w/])-?\d+\.?\d*", page)])


def _saved_by_savefig(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """The suffixes of the files savefig writes from now on."""
    calls: list[str] = []
    savefig = Figure.savefig

    def counted(fig: Figure, fname: Path, **kwargs: object) -> None:
        calls.append(Path(fname).suffix)
        savefig(fig, fname, **kwargs)

    monkeypatch.setattr(Figure, "savefig", counted)
    return calls


def test_the_png_has_savefigs_pixels_dpi_and_software_entry(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    _savefig(_figure(), tmp_path / "a.png", tmp_path / "a.pdf")
    calls = _saved_by_savefig(monkeypatch)
    write_png_and_pdf(_figure(), tmp_path / "b.png", tmp_path / "b.pdf", DPI)
    assert calls == []  # one draw, no savefig
    _same_png(tmp_path / "b.png", tmp_path / "a.png")


def test_png_bytes_decode_to_the_pixels_given() -> None:
    rng = np.random.default_rng(0)
    rgba = rng.integers(0, 256, (5, 7, 4), dtype=np.uint8)
    with Image.open(io.BytesIO(png_bytes(rgba, 300))) as image:
        assert image.mode == "RGBA"
        assert np.array_equal(np.asarray(image), rgba)
        assert round(image.info["dpi"][0]) == 300


def test_the_pdf_draws_what_savefigs_draws_in_the_same_order(tmp_path: Path) -> None:
    """The same operations, paths and glyphs; a number differs by under 2.5 points (the text
    positions, laid out with the PNG's hinted font metrics)."""
    _savefig(_figure(), tmp_path / "a.png", tmp_path / "a.pdf")
    write_png_and_pdf(_figure(), tmp_path / "b.png", tmp_path / "b.pdf", DPI)
    assert _page_operations(tmp_path / "b.pdf") == _page_operations(tmp_path / "a.pdf")
    theirs, ours = _page_numbers(tmp_path / "a.pdf"), _page_numbers(tmp_path / "b.pdf")
    assert np.abs(ours - theirs).max() < 2.5


def test_the_figure_keeps_its_dpi_and_canvas(tmp_path: Path) -> None:
    fig = _figure()
    canvas, dpi = fig.canvas, fig.dpi
    write_png_and_pdf(fig, tmp_path / "b.png", tmp_path / "b.pdf", DPI)
    assert (fig.canvas, fig.dpi) == (canvas, dpi)


def _rasterized() -> Figure:
    fig = _figure()
    fig.axes[0].plot([0, 1e5], [0, 300], rasterized=True)
    return fig


def _image() -> Figure:
    fig = _figure()
    fig.axes[0].imshow(np.eye(4), extent=(0, 1e5, 0, 300), aspect="auto")
    return fig


@pytest.mark.parametrize("make", [_rasterized, _image], ids=["rasterized", "image"])
def test_what_one_draw_does_not_handle_is_saved_by_savefig(
    make: object, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A rasterized artist or an image: both files as savefig writes them (the PNG's pixels,
    the PDF's operations)."""
    assert callable(make)
    _savefig(make(), tmp_path / "a.png", tmp_path / "a.pdf")
    calls = _saved_by_savefig(monkeypatch)
    write_png_and_pdf(make(), tmp_path / "b.png", tmp_path / "b.pdf", DPI)
    assert calls == [".png", ".pdf"]
    _same_png(tmp_path / "b.png", tmp_path / "a.png")
    assert _page_operations(tmp_path / "b.pdf") == _page_operations(tmp_path / "a.pdf")


def test_savefig_colours_of_their_own_are_left_to_savefig(tmp_path: Path) -> None:
    with matplotlib.rc_context({"savefig.facecolor": "0.9"}):
        _savefig(_figure(), tmp_path / "a.png", tmp_path / "a.pdf")
        write_png_and_pdf(_figure(), tmp_path / "b.png", tmp_path / "b.pdf", DPI)
    _same_png(tmp_path / "b.png", tmp_path / "a.png")


def test_renderer_internals_that_moved_fall_back_to_savefig(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A matplotlib release whose PDF renderer takes other arguments: the report still writes
    both files, as savefig writes them (the figure keeps its dpi and canvas)."""
    from benchsuite.report import png_pdf

    def moved(*args: object, **kwargs: object) -> None:
        raise TypeError("RendererPdf.__init__() takes 4 positional arguments")

    _savefig(_figure(), tmp_path / "a.png", tmp_path / "a.pdf")
    monkeypatch.setattr(png_pdf, "RendererPdf", moved)
    calls = _saved_by_savefig(monkeypatch)
    fig = _figure()
    canvas, dpi = fig.canvas, fig.dpi
    write_png_and_pdf(fig, tmp_path / "b.png", tmp_path / "b.pdf", DPI)
    assert calls == [".png", ".pdf"] and (fig.canvas, fig.dpi) == (canvas, dpi)
    _same_png(tmp_path / "b.png", tmp_path / "a.png")
    assert _page_operations(tmp_path / "b.pdf") == _page_operations(tmp_path / "a.pdf")
