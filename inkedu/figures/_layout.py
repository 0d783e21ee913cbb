"""The grid layout engine and figure files: pixel-exact panels, PNG / PDF / SVG."""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ParameterError
from ._common import DEFAULT_DPI, FIGURE_FORMATS, INK, PAPER, as_uint8_image, format_for


@dataclass(frozen=True)
class LayoutMetrics:
    """Pixel sizes of the parts of a :func:`grid` figure.

    Attributes
    ----------
    pad : int
        Gap between panels and around the grid.
    caption : int
        Height of the caption strip under each panel.
    label : int
        Width of the row-label strip at the left (used only with row labels).
    title : int
        Height of the title strip at the top (used only with a title).
    fontsize : float
        Caption font size in points at the figure's dpi.
    """

    pad: int
    caption: int
    label: int
    title: int
    fontsize: float


def layout_metrics(cell_height: int, cell_width: int, dpi: float = DEFAULT_DPI) -> LayoutMetrics:
    """The pixel sizes :func:`grid` uses for cells of ``cell_height x cell_width``.

    Captions scale with the panel so that a 128-pixel thumbnail and a
    1024-pixel still both read well.

    Parameters
    ----------
    cell_height, cell_width : int
        Panel size in pixels.
    dpi : float
        The figure's dots per inch (fonts are sized in points).

    Returns
    -------
    LayoutMetrics
    """
    base = max(min(int(cell_height), int(cell_width)), 1)
    caption = int(min(max(round(0.085 * base), 18), 44))
    pad = int(min(max(round(0.03 * base), 6), 24))
    fontsize_px = 0.5 * caption
    fontsize = fontsize_px * 72.0 / float(dpi)
    return LayoutMetrics(pad=pad, caption=caption, label=caption, title=int(round(caption * 1.4)),
                         fontsize=fontsize)


def grid(images, captions=None, row_labels=None, title=None, *, dpi: float = DEFAULT_DPI,
         fill=None, frame=None):
    """Lay out images in a captioned grid, one image pixel per figure pixel.

    Parameters
    ----------
    images : sequence of sequences of array_like
        ``rows x cols`` images, each ``(h, w)``, ``(h, w, 3)`` or ``(h, w, 4)``,
        uint8 in [0, 255] or float in [0, 1]; ``None`` leaves a cell blank.
        Cells are as large as the largest image; a smaller image is centred.
    captions : sequence of sequences of str, optional
        Same shape as ``images``; shown under each panel.
    row_labels : sequence of str, optional
        One label per row, written vertically in a strip at the left.
    title : str, optional
        A line above the grid.
    dpi : float
        The figure's dpi. Saving at this dpi gives the exact pixel size of
        :func:`pixel_size`.
    fill : sequence of sequences of bool, optional
        Cells whose image is stretched to fill the whole cell (used for ramp
        textures, which are shown larger than they are).
    frame : sequence of sequences of bool, optional
        Cells drawn with a thin grey frame (so white texels stay visible).

    Returns
    -------
    matplotlib.figure.Figure
        White paper background; the layout is in
        ``fig.inkedu_layout`` (a dict: rows, cols, cell, metrics).

    Raises
    ------
    ParameterError
        For ragged or empty input, or captions of the wrong shape.

    Examples
    --------
    >>> import numpy as np
    >>> from inkedu.figures import grid, pixel_size
    >>> fig = grid([[np.zeros((32, 32))]], captions=[["black"]])
    >>> pixel_size(fig)[0]
    44
    """
    from matplotlib.figure import Figure

    rows = [list(r) for r in images] if images is not None else []
    if not rows or not all(rows):
        raise ParameterError("grid() needs at least one row of images")
    ncols = max(len(r) for r in rows)
    nrows = len(rows)
    arrays = []
    for i, r in enumerate(rows):
        arrays.append([None if im is None else as_uint8_image(im, f"image [{i}][{j}]")
                       for j, im in enumerate(r)] + [None] * (ncols - len(r)))
    shapes = [a.shape for r in arrays for a in r if a is not None]
    if not shapes:
        raise ParameterError("grid() got only empty cells")
    cell_h = max(s[0] for s in shapes)
    cell_w = max(s[1] for s in shapes)
    if captions is not None:
        captions = [list(c) for c in captions]
        if len(captions) != nrows or any(len(c) > ncols for c in captions):
            raise ParameterError(f"captions must have the shape of images ({nrows} rows x {ncols} columns)")
    if row_labels is not None:
        row_labels = list(row_labels)
        if len(row_labels) != nrows:
            raise ParameterError(f"row_labels needs one label per row ({nrows}), got {len(row_labels)}")
    m = layout_metrics(cell_h, cell_w, dpi)
    label_w = m.label if row_labels is not None and any(row_labels) else 0
    title_h = m.title if title else 0
    W = label_w + ncols * cell_w + (ncols + 1) * m.pad
    H = title_h + nrows * (cell_h + m.caption) + (nrows + 1) * m.pad
    # the tiny epsilon keeps int(W/dpi*dpi) == W despite rounding
    fig = Figure(figsize=((W + 1e-3) / dpi, (H + 1e-3) / dpi), dpi=dpi, facecolor=PAPER)
    fig.patch.set_facecolor(PAPER)

    def fx(px):
        return px / W

    def fy(px_from_top):
        return 1.0 - px_from_top / H

    for i, r in enumerate(arrays):
        top = title_h + m.pad + i * (cell_h + m.caption + m.pad)
        for j, a in enumerate(r):
            left = label_w + m.pad + j * (cell_w + m.pad)
            if a is not None:
                stretch = bool(fill is not None and i < len(fill) and j < len(fill[i]) and fill[i][j])
                ih, iw = (cell_h, cell_w) if stretch else a.shape[:2]
                x0 = left + (cell_w - iw) // 2
                y0 = top + (cell_h - ih) // 2
                ax = fig.add_axes((fx(x0), fy(y0 + ih), fx(iw), ih / H))
                ax.imshow(a, interpolation="nearest" if stretch else "none",
                          aspect="auto", resample=False)
                framed = bool(frame is not None and i < len(frame) and j < len(frame[i]) and frame[i][j])
                if framed:
                    ax.set_xticks([])
                    ax.set_yticks([])
                    for spine in ax.spines.values():
                        spine.set_edgecolor("#999999")
                        spine.set_linewidth(72.0 / dpi)
                else:
                    ax.set_axis_off()
            if captions is not None and j < len(captions[i]) and captions[i][j]:
                fig.text(fx(left + cell_w / 2), fy(top + cell_h + m.caption / 2), str(captions[i][j]),
                         ha="center", va="center", fontsize=m.fontsize, color=INK)
        if label_w and row_labels[i]:
            fig.text(fx(m.pad / 2 + label_w / 2), fy(top + cell_h / 2), str(row_labels[i]),
                     ha="center", va="center", rotation=90, fontsize=m.fontsize, color=INK)
    if title_h:
        fig.text(0.5, fy(m.pad / 2 + title_h / 2), str(title), ha="center", va="center",
                 fontsize=m.fontsize * 1.25, color=INK)
    fig.inkedu_layout = {"rows": nrows, "cols": ncols, "cell": (cell_h, cell_w), "metrics": m,
                         "pixels": (W, H)}
    # Jupyter shows a pyplot-free Figure through this (pixel-exact, white)
    fig._repr_png_ = functools.partial(_png_bytes, fig)
    return fig


def _png_bytes(fig, dpi=None) -> bytes:
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=fig.dpi if dpi is None else dpi, facecolor=PAPER)
    return buf.getvalue()


def pixel_size(fig, dpi: float | None = None) -> tuple[int, int]:
    """(width, height) in pixels of ``fig`` saved as PNG at ``dpi``.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    dpi : float, optional
        Default: the figure's own dpi.

    Returns
    -------
    (int, int)
    """
    dpi = fig.dpi if dpi is None else float(dpi)
    w, h = fig.get_size_inches()
    return int(w * dpi), int(h * dpi)


def to_array(fig, dpi: float | None = None) -> np.ndarray:
    """Rasterise ``fig`` with Agg.

    Returns
    -------
    numpy.ndarray
        ``(h, w, 3)`` uint8, ``(w, h) == pixel_size(fig, dpi)``.
    """
    import io

    from PIL import Image

    with Image.open(io.BytesIO(_png_bytes(fig, dpi))) as im:
        return np.asarray(im.convert("RGB"))


def figure_format(path) -> str:
    return format_for(path, FIGURE_FORMATS, "a figure")


def save(fig, path, dpi: float | None = None, *, metadata: dict | None = None) -> Path:
    """Write a figure as PNG, PDF or SVG, chosen by the suffix of ``path``.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        Typically from :func:`compare`, :func:`breakdown` or :func:`ramp_gallery`.
    path : str or os.PathLike
        Ends in ``.png``, ``.pdf`` or ``.svg``. An existing file is replaced
        atomically (:mod:`inkedu.io`): an interrupted or failed save leaves
        it as it was.
    dpi : float, optional
        Dots per inch. Default: the figure's own dpi, which keeps panels at
        one image pixel per figure pixel (see :func:`pixel_size`).
    metadata : dict, optional
        Passed to matplotlib (e.g. ``{"Title": ...}``).

    Returns
    -------
    pathlib.Path
        The file written.

    Raises
    ------
    ParameterError
        For another suffix, or a non-positive dpi.
    OSError
        When the file cannot be written (missing folder, no permission).

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> from inkedu.figures import grid, save
    >>> fig = grid([[np.ones((8, 8))]])
    >>> out = save(fig, os.path.join(tempfile.mkdtemp(), "tiny.svg"))
    >>> out.suffix
    '.svg'
    """
    fmt = figure_format(path)
    if dpi is None:
        dpi = fig.dpi
    try:
        dpi = float(dpi)
    except (TypeError, ValueError):
        raise ParameterError(f"dpi must be a number, got {dpi!r}") from None
    if not (dpi > 0 and math.isfinite(dpi)):
        raise ParameterError(f"dpi must be positive, got {dpi}")
    from ..io import atomic_write

    path = Path(path)
    meta = {"Software": "inkedu"} if fmt == "png" else {"Creator": "inkedu"}
    if metadata:
        meta.update(metadata)
    with atomic_write(path) as fh:  # complete or untouched, never half a file
        fig.savefig(fh, format=fmt, dpi=dpi, facecolor=PAPER, edgecolor=PAPER,
                    transparent=False, metadata=meta)
    return path
