"""A figure written as PNG and PDF from one draw.

``savefig`` draws a figure once per file, and the draw is most of a report's figure cost (tick
and text layout, artists' transforms: Python in matplotlib, the same for either format). Here
the figure is drawn once, at the PNG's dpi, into a renderer that hands every drawing call to
Agg (the PNG) and to matplotlib's PDF renderer, the coordinates scaled from pixels to points.

The PNG holds the pixels ``savefig`` writes (the Agg renderer gets the same calls), its dpi
and its Software entry, encoded by :func:`png_bytes` instead of Pillow. The PDF holds the
same paths, marks and glyphs in the same order; its text positions are laid out with Agg's
hinted font metrics at the PNG's dpi instead of the PDF's unhinted ones, which moves a label
by under a point, a long centred one by up to two (0.7 mm). A figure that uses what this
renderer does not pass on (rasterized artists, agg filters, images, Gouraud shading, TeX
text, a layout engine, a tight bounding box, savefig colours other than the figure's own) is
saved by ``savefig``, once per file.
"""

from __future__ import annotations

import struct
import zlib
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
from matplotlib.backend_bases import GraphicsContextBase
from matplotlib.backends.backend_agg import FigureCanvasAgg, RendererAgg
from matplotlib.backends.backend_pdf import GraphicsContextPdf, PdfFile, RendererPdf
from matplotlib.figure import Figure
from matplotlib.path import Path as MplPath
from matplotlib.transforms import Affine2D, Bbox, Transform, TransformedPath

POINTS_PER_INCH = 72.0
_SOFTWARE = f"Matplotlib version{matplotlib.__version__}, https://matplotlib.org/"
"""The PNG's Software entry, as matplotlib's Agg backend writes it."""


class Unsupported(Exception):
    """The figure drew something :class:`PngPdfRenderer` does not pass on to the PDF."""


class PngPdfRenderer:
    """Agg's renderer (every query: text metrics, dpi, canvas size) whose drawing calls are
    also made on a PDF renderer, pixels scaled to points (``scale`` = 72 / dpi)."""

    _raster_depth = 0
    _rasterizing = False

    def __init__(self, agg: RendererAgg, pdf: RendererPdf, scale: float) -> None:
        self._agg = agg
        self._pdf = pdf
        self._scale = scale
        self._to_points = Affine2D().scale(scale)
        self._clips: dict[int, tuple[Any, Any]] = {}

    def __getattr__(self, name: str) -> Any:
        if name.startswith(("draw_", "start_", "stop_")):  # drawing it does not pass on
            raise Unsupported(name)
        return getattr(self._agg, name)

    def _pdf_gc(self, gc: GraphicsContextBase) -> GraphicsContextPdf:
        """``gc`` for the PDF: the same properties, its clip rectangle and path in points."""
        out = self._pdf.new_gc()
        out.copy_properties(gc)
        out._cliprect = self._in_points(gc._cliprect)
        out._clippath = self._in_points(gc._clippath)
        return out

    def _in_points(self, clip: Any) -> Any:
        """A clip rectangle or path in points, one object per clip object: the PDF renderer
        compares clips by identity and starts a new graphics state at each change, so the
        calls that shared a clip share its scaled copy (the PDF's state changes stay
        savefig's)."""
        if clip is None:
            return None
        found = self._clips.get(id(clip))
        if found is None:
            if isinstance(clip, TransformedPath):
                path, affine = clip.get_transformed_path_and_affine()
                scaled = TransformedPath(path, affine + self._to_points)
            else:
                scaled = Bbox(clip.get_points() * self._scale)
            found = self._clips[id(clip)] = (clip, scaled)  # clip kept: its id stays unique
        return found[1]

    def open_group(self, s: str, gid: str | None = None) -> None:
        self._agg.open_group(s, gid)
        self._pdf.open_group(s, gid)

    def close_group(self, s: str) -> None:
        self._agg.close_group(s)
        self._pdf.close_group(s)

    def draw_path(
        self, gc: GraphicsContextBase, path: MplPath, transform: Transform, rgbFace: Any = None
    ) -> None:
        self._agg.draw_path(gc, path, transform, rgbFace)
        self._pdf.draw_path(self._pdf_gc(gc), path, transform + self._to_points, rgbFace)

    def draw_markers(
        self,
        gc: GraphicsContextBase,
        marker_path: MplPath,
        marker_trans: Transform,
        path: MplPath,
        trans: Transform,
        rgbFace: Any = None,
    ) -> None:
        self._agg.draw_markers(gc, marker_path, marker_trans, path, trans, rgbFace)
        self._pdf.draw_markers(
            self._pdf_gc(gc), marker_path, marker_trans + self._to_points, path,
            trans + self._to_points, rgbFace,
        )  # fmt: skip

    def draw_path_collection(
        self,
        gc: GraphicsContextBase,
        master_transform: Transform,
        paths: Any,
        all_transforms: Any,
        offsets: Any,
        offset_trans: Transform,
        *args: Any,
        **kwargs: Any,
    ) -> None:
        # Each path is drawn at all_transforms[i], then master_transform, then moved to its
        # offset (offset_trans): scaling the last two scales the whole.
        self._agg.draw_path_collection(
            gc, master_transform, paths, all_transforms, offsets, offset_trans, *args, **kwargs
        )
        self._pdf.draw_path_collection(
            self._pdf_gc(gc), master_transform + self._to_points, paths, all_transforms,
            offsets, offset_trans + self._to_points, *args, **kwargs,
        )  # fmt: skip

    def draw_text(
        self,
        gc: GraphicsContextBase,
        x: float,
        y: float,
        s: str,
        prop: Any,
        angle: float,
        ismath: bool | str = False,
        mtext: Any = None,
    ) -> None:
        if ismath == "TeX":
            raise Unsupported("draw_tex")
        self._agg.draw_text(gc, x, y, s, prop, angle, ismath, mtext)
        # Text reaches Agg with y from the top (Agg's flipy); the PDF's y is from the bottom.
        y_points = (self._agg.height - y) * self._scale
        self._pdf.draw_text(
            self._pdf_gc(gc), x * self._scale, y_points, s, prop, angle, ismath, mtext
        )


def _one_draw_possible(fig: Figure) -> bool:
    """Whether ``savefig`` would draw ``fig`` as it is, with nothing before the draw: no
    layout engine, no tight bounding box, the figure's own face and edge colours."""
    rc = matplotlib.rcParams
    return (
        fig.get_layout_engine() is None
        and rc["savefig.bbox"] is None
        and all(rc[f"savefig.{c}"] == "auto" for c in ("facecolor", "edgecolor"))
    )


def write_png_and_pdf(fig: Figure, png: Path, pdf: Path, dpi: float) -> None:
    """Write ``fig`` as ``png`` at ``dpi`` and as ``pdf``, from one draw where the figure
    allows it (module doc), else by ``savefig`` for each file.

    The one draw uses matplotlib's renderers below ``savefig`` (``RendererPdf``, ``PdfFile``),
    which a matplotlib release may change: any error in it falls back to ``savefig``, which
    rewrites both files, so a report is never lost to it, only slower."""
    if _one_draw_possible(fig):
        try:
            _one_draw(fig, png, pdf, dpi)
            return
        except Exception:  # noqa: BLE001 - Unsupported, or renderer internals that moved
            pass
    fig.savefig(png, dpi=dpi, pil_kwargs={"compress_level": 1})
    fig.savefig(pdf)


def _one_draw(fig: Figure, png: Path, pdf: Path, dpi: float) -> None:
    """One draw into :class:`PngPdfRenderer`; then the PNG of Agg's pixels."""
    canvas_before, dpi_before = fig.canvas, fig.dpi
    canvas = FigureCanvasAgg(fig)
    canvas._is_saving = True  # as savefig's: animated artists are drawn too
    fig.dpi = dpi
    file = PdfFile(pdf)
    try:
        width, height = fig.get_size_inches()
        file.newPage(width, height)
        # image_dpi as savefig's PDF has it (the figure's dpi); only images use it.
        vector = RendererPdf(file, dpi_before, height, width)
        fig.draw(PngPdfRenderer(canvas.get_renderer(), vector, POINTS_PER_INCH / dpi))
        vector.finalize()
        file.finalize()
        png.write_bytes(png_bytes(np.asarray(canvas.buffer_rgba()), dpi))
    finally:
        file.close()
        fig.dpi = dpi_before
        fig.set_canvas(canvas_before)


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def png_bytes(rgba: np.ndarray, dpi: float) -> bytes:
    """A PNG of ``rgba`` (height x width x 4, uint8): rows unfiltered, deflated at level 1,
    ``dpi`` as Pillow writes it (pixels per metre, rounded) and matplotlib's Software entry.

    Pillow picks a filter for every row, which on a figure (mostly flat white) costs more
    than the compression and makes larger files: 0.23 against 0.09 CPU-s and 867 against
    760 kB for the report's learning curves (2854 x 1642 pixels).
    """
    height, width, channels = rgba.shape
    rows = np.zeros((height, 1 + width * channels), np.uint8)  # [H, filter byte + pixels]
    rows[:, 1:] = rgba.reshape(height, -1)
    per_metre = round(dpi / 0.0254)
    header = struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0)  # 8-bit RGBA
    return b"".join([
        b"\x89PNG\r\n\x1a\n",
        _chunk(b"IHDR", header),
        _chunk(b"pHYs", struct.pack(">IIB", per_metre, per_metre, 1)),
        _chunk(b"tEXt", b"Software\0" + _SOFTWARE.encode("latin-1")),
        _chunk(b"IDAT", zlib.compress(rows.tobytes(), 1)),
        _chunk(b"IEND", b""),
    ])  # fmt: skip
