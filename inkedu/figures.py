"""Paper-style comparison figures: the same mesh in several modes, side by side.

The paper's Figs. 9 and 10 show one model rendered with each pass-2 signal
(mean, Gaussian, max and min principal curvature) next to each other.  This
module makes such figures for any mesh, ready for a report, a slide or a
course sheet:

* :func:`compare` -- a grid, rows = meshes (or views), columns = modes, each
  panel captioned with its mode, the ramp's texture filter and the measured
  frame time (``"radial · linear · 12.3 ms"``);
* :func:`breakdown` -- pass 1 (``n·v``, silhouettes), pass 2 (the curvature
  signal, interior features) and the combined image;
* :func:`ramp_gallery` -- ink ramps next to the images they give;
* :func:`grid` -- the layout engine under all three, usable on any arrays;
* :func:`save` -- PNG, PDF or SVG, chosen by the file suffix;
* :func:`still` and :func:`turntable` -- a single antialiased image, and an
  animation (GIF, or MP4 through ``imageio-ffmpeg``) orbiting the mesh.

Figures are plain :class:`matplotlib.figure.Figure` objects built without
``pyplot``: no global state, no window, they work headless, in scripts and in
notebooks (``display(fig)``).

Pixel-exact layout
------------------
Every panel shows its image **one image pixel per figure pixel** at the
figure's own ``dpi`` (100 unless told), so a PNG saved with the default
``dpi`` has exactly the pixel size given by :func:`pixel_size`, and each
panel is exactly the ``size`` that was asked for.  For a grid of ``rows x
cols`` panels of ``w x h`` pixels the figure is::

    width  = label + cols * w + (cols + 1) * pad
    height = title + rows * (h + caption) + (rows + 1) * pad

where ``pad``, ``caption`` (the caption strip under each panel), ``label``
(the row-label strip, 0 without row labels) and ``title`` (0 without a
title) are given by :func:`layout_metrics`.  Saving with another ``dpi``
scales the whole figure; PDF and SVG embed each panel at its native
resolution.

Antialiasing
------------
Stills for figures are smooth-edged: the renderer is opened with
``antialias=True`` (multisampling), and ``supersample=k`` additionally
renders at ``k`` times the size and averages each ``k x k`` block back down
(an exact box filter).  Captions then report the time of the frame as
rendered (at the supersampled size).

Examples
--------
>>> from inkedu import figures
>>> fig = figures.compare("vase", modes=["radial", "mean", "max"], size=256)  # doctest: +SKIP
>>> figures.save(fig, "vase_modes.pdf")                                    # doctest: +SKIP

Any images can be laid out the same way:

>>> import numpy as np
>>> img = np.full((64, 96, 3), 255, np.uint8)
>>> fig = figures.grid([[img, img]], captions=[["a", "b"]])
>>> figures.pixel_size(fig) == (figures.layout_metrics(64, 96).pad * 3 + 2 * 96,
...     figures.layout_metrics(64, 96).pad * 2 + 64 + figures.layout_metrics(64, 96).caption)
True
"""

from __future__ import annotations

import functools
import math
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from .errors import InkeduError, MeshError, ParameterError

__all__ = [
    "DEFAULT_VIEW",
    "FIGURE_FORMATS",
    "ANIMATION_FORMATS",
    "IMAGE_FORMATS",
    "LayoutMetrics",
    "layout_metrics",
    "grid",
    "pixel_size",
    "to_array",
    "save",
    "resolve_mesh",
    "resolve_meshes",
    "camera_for",
    "view_label",
    "still",
    "save_image",
    "compare",
    "breakdown",
    "ramp_gallery",
    "default_ramps",
    "turntable",
    "turntable_frames",
    "write_animation",
    "progress_bar",
]

#: The view (azimuth, elevation) in degrees used when none is given.
DEFAULT_VIEW = (30.0, 20.0)

#: Figure file formats :func:`save` writes, by suffix.
FIGURE_FORMATS = {".png": "png", ".pdf": "pdf", ".svg": "svg"}

#: Animation formats :func:`turntable` writes, by suffix.
ANIMATION_FORMATS = {".gif": "gif", ".mp4": "mp4"}

#: Still-image formats :func:`save_image` writes (through Pillow), by suffix.
IMAGE_FORMATS = {
    ".png": "PNG", ".jpg": "JPEG", ".jpeg": "JPEG", ".tif": "TIFF",
    ".tiff": "TIFF", ".bmp": "BMP", ".webp": "WEBP",
}

_PAPER = "white"
_INK = "#222222"
_DEFAULT_DPI = 100.0

# the renderer's largest viewport
_MAX_PIXELS = 8192

# above this many faces a mesh counts as "big" and gets a progress bar
_BIG_MESH_FACES = 100_000


# --------------------------------------------------------------------------
# small validators
# --------------------------------------------------------------------------
def _size_pair(size, what="size") -> tuple[int, int]:
    """``size`` -> (width, height) in pixels; an int means a square."""
    if isinstance(size, (bool, np.bool_)):
        raise ParameterError(f"{what} must be a positive number of pixels or (width, height), got {size!r}")
    if isinstance(size, (int, np.integer)):
        w = h = int(size)
    else:
        try:
            w, h = (int(s) for s in size)
        except (TypeError, ValueError):
            raise ParameterError(
                f"{what} must be a positive number of pixels or a (width, height) pair, got {size!r}"
            ) from None
    if w < 1 or h < 1 or w > _MAX_PIXELS or h > _MAX_PIXELS:
        raise ParameterError(f"{what} must be between 1 and {_MAX_PIXELS} pixels, got {w} x {h}")
    return w, h


def _positive_int(value, what, *, minimum=1, maximum=None) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise ParameterError(f"{what} must be a whole number, got {value!r}")
    value = int(value)
    if value < minimum or (maximum is not None and value > maximum):
        span = f"at least {minimum}" if maximum is None else f"between {minimum} and {maximum}"
        raise ParameterError(f"{what} must be {span}, got {value}")
    return value


#: The renderer's modes as fixed by the contract (used only if the renderer cannot be imported).
_CONTRACT_MODES = ("toon", "contour", "radial", "mean", "gaussian", "max", "min")


def _modes_tuple():
    try:
        from .render.renderer import MODES
    except ImportError:  # the renderer will say what is missing when it is opened
        return _CONTRACT_MODES
    return tuple(MODES)


def _check_modes(modes) -> list[str]:
    if isinstance(modes, str):
        modes = [m.strip() for m in modes.split(",") if m.strip()]
    modes = list(modes)
    if not modes:
        raise ParameterError("give at least one mode")
    known = _modes_tuple()
    for m in modes:
        if m not in known:
            raise ParameterError(f"unknown mode {m!r}; choose from {', '.join(known)}")
    return modes


def _as_uint8_image(img, what="image") -> np.ndarray:
    """Any (h, w), (h, w, 3) or (h, w, 4) array -> (h, w, 3|4) uint8."""
    a = np.asarray(img)
    if a.ndim == 2:
        a = a[:, :, None]
    if a.ndim != 3 or a.shape[2] not in (1, 3, 4) or a.shape[0] < 1 or a.shape[1] < 1:
        raise ParameterError(f"{what} must be an (h, w), (h, w, 3) or (h, w, 4) array, got shape {a.shape}")
    if a.dtype != np.uint8:
        if a.dtype.kind == "b":
            a = a.astype(np.uint8) * 255
        elif a.dtype.kind == "f":
            if not np.all(np.isfinite(a)):
                raise ParameterError(f"{what} holds NaN or infinite values")
            a = np.clip(np.rint(a * 255.0), 0, 255).astype(np.uint8)
        elif a.dtype.kind in "iu":
            a = np.clip(a, 0, 255).astype(np.uint8)
        else:
            raise ParameterError(f"{what} must hold numbers, got dtype {a.dtype}")
    if a.shape[2] == 1:
        a = np.repeat(a, 3, axis=2)
    return a


# --------------------------------------------------------------------------
# layout
# --------------------------------------------------------------------------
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


def layout_metrics(cell_height: int, cell_width: int, dpi: float = _DEFAULT_DPI) -> LayoutMetrics:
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


def grid(images, captions=None, row_labels=None, title=None, *, dpi: float = _DEFAULT_DPI,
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
        arrays.append([None if im is None else _as_uint8_image(im, f"image [{i}][{j}]")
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
    fig = Figure(figsize=((W + 1e-3) / dpi, (H + 1e-3) / dpi), dpi=dpi, facecolor=_PAPER)
    fig.patch.set_facecolor(_PAPER)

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
                         ha="center", va="center", fontsize=m.fontsize, color=_INK)
        if label_w and row_labels[i]:
            fig.text(fx(m.pad / 2 + label_w / 2), fy(top + cell_h / 2), str(row_labels[i]),
                     ha="center", va="center", rotation=90, fontsize=m.fontsize, color=_INK)
    if title_h:
        fig.text(0.5, fy(m.pad / 2 + title_h / 2), str(title), ha="center", va="center",
                 fontsize=m.fontsize * 1.25, color=_INK)
    fig.inkedu_layout = {"rows": nrows, "cols": ncols, "cell": (cell_h, cell_w), "metrics": m,
                         "pixels": (W, H)}
    # Jupyter shows a pyplot-free Figure through this (pixel-exact, white)
    fig._repr_png_ = functools.partial(_png_bytes, fig)
    return fig


def _png_bytes(fig, dpi=None) -> bytes:
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=fig.dpi if dpi is None else dpi, facecolor=_PAPER)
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


def _figure_format(path) -> str:
    suffix = Path(path).suffix.lower()
    if suffix not in FIGURE_FORMATS:
        raise ParameterError(
            f"cannot save a figure as {suffix or 'a file without suffix'!s} ({path}); "
            f"use one of {', '.join(FIGURE_FORMATS)}"
        )
    return FIGURE_FORMATS[suffix]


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
    fmt = _figure_format(path)
    if dpi is None:
        dpi = fig.dpi
    try:
        dpi = float(dpi)
    except (TypeError, ValueError):
        raise ParameterError(f"dpi must be a number, got {dpi!r}") from None
    if not (dpi > 0 and math.isfinite(dpi)):
        raise ParameterError(f"dpi must be positive, got {dpi}")
    from .io import atomic_write

    path = Path(path)
    meta = {"Software": "inkedu"} if fmt == "png" else {"Creator": "inkedu"}
    if metadata:
        meta.update(metadata)
    with atomic_write(path) as fh:  # complete or untouched, never half a file
        fig.savefig(fh, format=fmt, dpi=dpi, facecolor=_PAPER, edgecolor=_PAPER,
                    transparent=False, metadata=meta)
    return path


# --------------------------------------------------------------------------
# meshes, views, ramps
# --------------------------------------------------------------------------
def _bundled_names() -> list[str]:
    try:
        from . import data
    except ImportError:  # pragma: no cover - data module not installed
        return []
    try:
        return list(data.names())
    except InkeduError:
        return []


def resolve_mesh(source, *, prepare: bool = True):
    """A mesh and a short label from a path, a bundled name, a Trimesh or arrays.

    Parameters
    ----------
    source : str, os.PathLike, trimesh.Trimesh or (vertices, faces)
        A path or a bundled name (:func:`inkedu.data.names`); an existing
        file wins over a bundled mesh of the same name.
    prepare : bool
        Passed to :func:`inkedu.load_mesh`.

    Returns
    -------
    mesh : trimesh.Trimesh
    label : str
        The bundled name, the file stem, or ``"mesh"``.

    Raises
    ------
    MeshError
        When ``source`` is neither a readable mesh file nor a bundled name.
    """
    from .mesh import load_mesh

    if isinstance(source, (str, os.PathLike)):
        text = os.fspath(source)
        p = Path(text).expanduser()
        if p.is_file():
            return load_mesh(p, prepare=prepare), p.stem
        names = _bundled_names()
        if text in names:
            from . import data

            return data.load(text), text
        if p.exists():  # a folder or a special file: load_mesh says what is wrong
            return load_mesh(p, prepare=prepare), p.stem
        hint = f"; bundled meshes: {', '.join(names)}" if names else ""
        raise MeshError(f"no mesh file {text!r} and no bundled mesh of that name{hint}")
    import trimesh

    if isinstance(source, trimesh.Trimesh):
        label = str(source.metadata.get("name") or source.metadata.get("file_name") or "mesh")
        if "inkedu_report" in source.metadata:
            return source, Path(label).stem or label
        return load_mesh(source, prepare=prepare), Path(label).stem or label
    return load_mesh(source, prepare=prepare), "mesh"


def _is_single_source(obj) -> bool:
    import trimesh

    if isinstance(obj, (str, os.PathLike, trimesh.Trimesh)):
        return True
    if isinstance(obj, tuple) and len(obj) == 2 and all(isinstance(x, np.ndarray) for x in obj):
        return True
    return False


def resolve_meshes(meshes, *, progress=None) -> list[tuple[Any, str]]:
    """[(mesh, label), ...] from one source, a list of sources or a {label: source} dict.

    See :func:`resolve_mesh` for what a source may be.
    """
    if isinstance(meshes, dict):
        items = list(meshes.items())
        labelled = True
    elif _is_single_source(meshes):
        items = [(None, meshes)]
        labelled = False
    else:
        try:
            items = [(None, m) for m in meshes]
        except TypeError:
            raise MeshError(f"cannot use {type(meshes).__name__} as a mesh or list of meshes") from None
        labelled = False
    if not items:
        raise ParameterError("give at least one mesh")
    out = []
    bar = progress_bar(total=len(items), desc="loading meshes",
                       enabled=progress if progress is not None else len(items) > 3)
    try:
        for label, src in items:
            mesh, auto = resolve_mesh(src)
            out.append((mesh, str(label) if labelled else auto))
            bar.update(1)
    finally:
        bar.close()
    return out


def camera_for(mesh, view=None):
    """A camera for ``mesh`` from a view spec.

    Parameters
    ----------
    mesh : trimesh.Trimesh
    view : None, (azimuth, elevation), (azimuth, elevation, distance), dict or Camera
        Degrees; a dict holds ``azimuth``, ``elevation`` and optionally
        ``distance``; a :class:`inkedu.camera.Camera` is used as is.
        ``None`` means :data:`DEFAULT_VIEW`.

    Returns
    -------
    inkedu.camera.Camera
    """
    from .camera import orbit

    if view is None:
        view = DEFAULT_VIEW
    if hasattr(view, "pose") and hasattr(view, "position"):
        return view
    if isinstance(view, dict):
        unknown = set(view) - {"azimuth", "elevation", "distance"}
        if unknown:
            raise ParameterError(f"a view dict takes azimuth, elevation, distance; got {sorted(unknown)}")
        return orbit(mesh, **view)
    try:
        vals = [float(v) for v in view]
    except (TypeError, ValueError):
        raise ParameterError(
            f"a view is (azimuth, elevation[, distance]) in degrees, a dict or a Camera; got {view!r}"
        ) from None
    if len(vals) not in (2, 3) or not all(math.isfinite(v) for v in vals):
        raise ParameterError(f"a view is (azimuth, elevation[, distance]) of finite numbers, got {view!r}")
    if len(vals) == 3:
        if vals[2] <= 0:
            raise ParameterError(f"the view distance must be positive, got {vals[2]}")
        return orbit(mesh, azimuth=vals[0], elevation=vals[1], distance=vals[2])
    return orbit(mesh, azimuth=vals[0], elevation=vals[1])


def view_label(view) -> str:
    """``"az 30° · el 20°"`` for a view spec (see :func:`camera_for`)."""
    if view is None:
        view = DEFAULT_VIEW
    if isinstance(view, dict):
        view = (view.get("azimuth", 0.0), view.get("elevation", 0.0))
    if hasattr(view, "position"):
        return "camera"
    try:
        az, el = float(view[0]), float(view[1])
    except (TypeError, ValueError, IndexError):
        return str(view)
    return f"az {az:g}° · el {el:g}°"


def _filter_name(ramp, mode, style=None) -> str:
    """The texture filter used for ``mode`` (for captions).

    The style keyword ``filter`` overrides the ramp's own filter; without a
    ramp the renderer's default ramp for the mode decides.
    """
    if style and style.get("filter"):
        return str(style["filter"])
    if ramp is not None:
        f = getattr(ramp, "filter", None)
        return str(f) if f else "custom"
    try:
        from .render.renderer import default_ramps

        return str(default_ramps(mode)[0].filter)
    except Exception:  # noqa: BLE001 - only a caption
        return "nearest" if mode == "toon" else "linear"


def _fmt_ms(ms) -> str:
    if ms is None or not np.isfinite(ms):
        return "– ms"
    if ms >= 100:
        return f"{ms:.0f} ms"
    return f"{ms:.1f} ms"


def caption(mode, ramp=None, ms=None, extra=None, style=None) -> str:
    """``"radial · linear · 12.3 ms"``: mode, texture filter, frame time.

    Parameters
    ----------
    mode : str
    ramp : InkRamp or ToonRamp, optional
        The ramp given to the renderer (None: the mode's default).
    ms : float, optional
        Frame time in milliseconds.
    extra : str, optional
        Inserted after the mode.
    style : dict, optional
        Style keywords (a ``filter`` there overrides the ramp's).
    """
    parts = [str(mode), _filter_name(ramp, mode, style), _fmt_ms(ms)]
    if extra:
        parts.insert(1, str(extra))
    return " · ".join(parts)


# --------------------------------------------------------------------------
# progress
# --------------------------------------------------------------------------
class _NoBar:
    def update(self, n=1):
        pass

    def set_postfix_str(self, s):
        pass

    def close(self):
        pass


def progress_bar(total, desc, enabled=True, unit="img"):
    """A ``tqdm.auto`` progress bar (a do-nothing object when ``enabled`` is false).

    ``tqdm.auto`` draws a widget in Jupyter and a text bar on a terminal.
    """
    if not enabled:
        return _NoBar()
    from tqdm.auto import tqdm

    return tqdm(total=total, desc=desc, unit=unit, leave=False, dynamic_ncols=True)


def _auto_progress(progress, n_items, meshes) -> bool:
    if progress is not None:
        return bool(progress)
    big = any(len(m.faces) > _BIG_MESH_FACES for m, _ in meshes)
    return n_items > 8 or big


# --------------------------------------------------------------------------
# rendering stills
# --------------------------------------------------------------------------
_CURVATURE_MODES = ("radial", "mean", "gaussian", "max", "min")


def _warmup_modes(modes) -> list[str]:
    """One mode per kind of one-off work: curvature modes build the curvature
    (and its upload) on first use, toon/contour do not need it."""
    curv = [m for m in modes if m in _CURVATURE_MODES]
    plain = [m for m in modes if m not in _CURVATURE_MODES]
    return plain[:1] + curv[:1]


def _downsample(img: np.ndarray, k: int) -> np.ndarray:
    """Average each k x k block (exact box filter). (h*k, w*k, c) -> (h, w, c)."""
    if k == 1:
        return img
    h, w = img.shape[0] // k, img.shape[1] // k
    a = img[: h * k, : w * k].astype(np.float32).reshape(h, k, w, k, img.shape[2])
    return np.clip(np.rint(a.mean(axis=(1, 3))), 0, 255).astype(np.uint8)


class _StillRenderer:
    """One InkRenderer at ``k`` times the panel size, reused for many panels."""

    def __init__(self, size, supersample=1, antialias=True):
        from .render.renderer import InkRenderer

        self.w, self.h = _size_pair(size)
        self.k = _positive_int(supersample, "supersample", maximum=8)
        if max(self.w, self.h) * self.k > _MAX_PIXELS:
            raise ParameterError(
                f"size x supersample is {self.w * self.k} x {self.h * self.k} pixels; the renderer "
                f"draws at most {_MAX_PIXELS} x {_MAX_PIXELS}: lower the size or the supersampling")
        self.r = InkRenderer(self.w * self.k, self.h * self.k, antialias=bool(antialias))

    def __enter__(self):
        self.r.__enter__()
        return self

    def __exit__(self, *exc):
        return self.r.__exit__(*exc)

    def render(self, mesh, mode, camera, ramp=None, **style):
        img = self.r.render(mesh, mode=mode, camera=camera, ramp=ramp, **style)
        ms = getattr(self.r, "last_frame_ms", None)
        img = np.asarray(img)
        if img.ndim == 3 and img.shape[2] == 4:
            img = img[:, :, :3]
        return _downsample(img, self.k), ms


def still(mesh, mode="radial", view=None, *, size=512, ramp=None, supersample=1, antialias=True,
          warmup=True, **style):
    """Render one antialiased still.

    Parameters
    ----------
    mesh : path, bundled name, trimesh.Trimesh or (vertices, faces)
    mode : str
        One of :data:`inkedu.MODES`.
    view : view spec, optional
        See :func:`camera_for`; default :data:`DEFAULT_VIEW`.
    size : int or (width, height)
        Output size in pixels.
    ramp : InkRamp, optional
        Default: the renderer's default ramp for ``mode``.
    supersample : int
        Render at ``supersample`` times the size and box-filter down.
    antialias : bool
        Open the renderer with multisampling.
    warmup : bool
        Render once before the timed frame, so the time excludes one-off
        work (curvature, upload, shader compilation).
    **style
        Style keywords of :meth:`inkedu.InkRenderer.render`.

    Returns
    -------
    image : numpy.ndarray
        ``(height, width, 3)`` uint8.
    frame_ms : float
        The renderer's time for the (last) frame.
    """
    mode = _check_modes([mode])[0]
    m, _ = resolve_mesh(mesh)
    cam = camera_for(m, view)
    with _StillRenderer(size, supersample, antialias) as sr:
        if warmup:
            sr.render(m, mode, cam, ramp, **style)
        return sr.render(m, mode, cam, ramp, **style)


def save_image(image, path) -> Path:
    """Write an image array with Pillow; the format follows the suffix.

    Parameters
    ----------
    image : array_like
        ``(h, w)``, ``(h, w, 3)`` or ``(h, w, 4)``.
    path : str or os.PathLike
        ``.png``, ``.jpg``/``.jpeg``, ``.tif``/``.tiff``, ``.bmp`` or ``.webp``.
        Written atomically (:mod:`inkedu.io`): an interrupted or failed save
        leaves an existing file as it was.

    Returns
    -------
    pathlib.Path
    """
    from PIL import Image

    path = Path(path)
    fmt = IMAGE_FORMATS.get(path.suffix.lower())
    if fmt is None:
        raise ParameterError(
            f"cannot save an image as {path.suffix or 'a file without suffix'} ({path}); "
            f"use one of {', '.join(IMAGE_FORMATS)}"
        )
    from .io import atomic_write

    a = _as_uint8_image(image)
    if fmt in ("JPEG", "BMP") and a.shape[2] == 4:
        a = a[:, :, :3]
    with atomic_write(path) as fh:  # complete or untouched, never half a file
        Image.fromarray(a).save(fh, format=fmt)
    return path


# --------------------------------------------------------------------------
# the figures
# --------------------------------------------------------------------------
def compare(meshes, modes=("radial", "mean", "gaussian", "max", "min"), views=None, ramp=None,
            size=384, *, supersample=1, antialias=True, title=None, dpi=_DEFAULT_DPI,
            progress=None, warmup=True, **style):
    """The same mesh(es) in several modes side by side (the paper's Figs. 9, 10).

    Parameters
    ----------
    meshes : source or sequence of sources or dict
        A path, a bundled name (``"vase"``), a Trimesh or ``(V, F)``; or a
        list of them; or a ``{label: source}`` dict for custom row labels.
    modes : sequence of str or str
        Columns, from :data:`inkedu.MODES`; a comma-separated string works.
    views : sequence of view specs, optional
        Default ``[DEFAULT_VIEW]``. With several meshes *and* several
        views, each mesh gets one row per view.
    ramp : InkRamp, optional
        Used for every panel; default: the renderer's default per mode.
    size : int or (width, height)
        Pixel size of each panel.
    supersample : int
        Render at ``supersample`` times ``size`` and box-filter down.
    antialias : bool
        Multisampled rendering.
    title : str, optional
        A line above the grid.
    dpi : float
        Figure dpi (see :func:`pixel_size`).
    progress : bool, optional
        Show a progress bar; default: only for long work (more than 8
        panels, or a mesh above 100K faces).
    warmup : bool
        Render each mesh once untimed first, so captions show steady-state
        frame times.
    **style
        Style keywords of :meth:`inkedu.InkRenderer.render`.

    Returns
    -------
    matplotlib.figure.Figure
        ``rows x len(modes)`` panels of ``size`` pixels, captioned
        ``"mode · filter · N ms"``; the rendered arrays are kept in
        ``fig.inkedu_images`` (rows x cols list of ``(h, w, 3)`` uint8).

    Raises
    ------
    ParameterError
        Unknown mode, bad size or view.
    MeshError
        A mesh cannot be read.
    BackendError
        No offscreen OpenGL.

    Examples
    --------
    >>> from inkedu.figures import compare, save
    >>> fig = compare(["vase", "rock"], modes="radial,mean,max", size=256)  # doctest: +SKIP
    >>> save(fig, "fig9.png")                                              # doctest: +SKIP
    """
    modes = _check_modes(modes)
    _size_pair(size)
    views = [None] if views is None else list(views)
    if not views:
        raise ParameterError("give at least one view")
    resolved = resolve_meshes(meshes, progress=progress)
    rows = [(mesh, label, view) for mesh, label in resolved for view in views]
    for mesh, _, view in rows[: len(views)]:
        camera_for(mesh, view)  # validate views before rendering anything
    many_views = len(views) > 1
    images, caps, labels = [], [], []
    total = len(rows) * len(modes)
    bar = progress_bar(total, "rendering", _auto_progress(progress, total, resolved))
    try:
        with _StillRenderer(size, supersample, antialias) as sr:
            warmed = set()
            for mesh, label, view in rows:
                cam = camera_for(mesh, view)
                if warmup and id(mesh) not in warmed:
                    for wmode in _warmup_modes(modes):
                        sr.render(mesh, wmode, cam, ramp, **style)
                    warmed.add(id(mesh))
                row_imgs, row_caps = [], []
                for mode in modes:
                    img, ms = sr.render(mesh, mode, cam, ramp, **style)
                    row_imgs.append(img)
                    row_caps.append(caption(mode, ramp, ms, style=style))
                    bar.update(1)
                images.append(row_imgs)
                caps.append(row_caps)
                labels.append(f"{label} · {view_label(view)}" if many_views else label)
    finally:
        bar.close()
    show_labels = len(rows) > 1 or len(resolved) > 1 or isinstance(meshes, dict)
    fig = grid(images, caps, labels if show_labels else None, title, dpi=dpi)
    fig.inkedu_images = images
    return fig


_PASS_CAPTIONS = {
    "pass1": "pass 1 · n·v (silhouettes)",
    "pass2": "pass 2 · {signal}",
    "both": "combined",
}
_SIGNALS = {
    "radial": "D_w k_r", "mean": "mean curvature", "gaussian": "Gaussian curvature",
    "max": "max principal k1", "min": "min principal k2", "toon": "L·n", "contour": "n·v",
}


def breakdown(mesh, mode="radial", view=None, ramp=None, size=384, *, supersample=1,
              antialias=True, title=None, dpi=_DEFAULT_DPI, warmup=True, **style):
    """Pass 1, pass 2 and the combined image of one mode, side by side.

    Pass 1 maps ``n·v`` into the ink ramp and draws silhouettes (paper §2.1,
    Fig. 5); pass 2 maps the mode's curvature signal and draws interior
    features (§2.2, §3); the final image multiplies the two.

    Parameters
    ----------
    mesh : source
        See :func:`resolve_mesh`.
    mode : str
        A two-pass mode: ``radial``, ``mean``, ``gaussian``, ``max``, ``min``.
    view, ramp, size, supersample, antialias, title, dpi, warmup, **style
        As in :func:`compare`.

    Returns
    -------
    matplotlib.figure.Figure
        One row, three panels of ``size`` pixels: pass 1, pass 2, combined.
    """
    mode = _check_modes([mode])[0]
    if mode in ("toon", "contour"):
        raise ParameterError(f"mode {mode!r} has a single pass; breakdown() needs radial, mean, "
                             "gaussian, max or min")
    if "passes" in style:
        raise ParameterError("breakdown() sets passes itself; do not pass it")
    m, label = resolve_mesh(mesh)
    cam = camera_for(m, view)
    imgs, caps = [], []
    with _StillRenderer(size, supersample, antialias) as sr:
        if warmup:  # each variant once, so no caption pays for one-off work
            for passes in ("pass1", "pass2", "both"):
                sr.render(m, mode, cam, ramp, passes=passes, **style)
        for passes in ("pass1", "pass2", "both"):
            img, ms = sr.render(m, mode, cam, ramp, passes=passes, **style)
            imgs.append(img)
            head = _PASS_CAPTIONS[passes].format(signal=_SIGNALS.get(mode, mode))
            caps.append(f"{head} · {_fmt_ms(ms)}")
    if title is None:
        title = f"{label} · {mode} · {view_label(view)}"
    fig = grid([imgs], [caps], None, title or None, dpi=dpi)
    fig.inkedu_images = [imgs]
    return fig


def default_ramps() -> dict:
    """A small gallery of ramps: the default, hard-edged, thin, thick, soft, toned, toon.

    Returns
    -------
    dict[str, InkRamp or ToonRamp]
        Label -> ramp, in display order.
    """
    from .ramp import InkRamp, ToonRamp

    return {
        "default": InkRamp(),
        "nearest": InkRamp(filter="nearest"),
        "thin stroke": InkRamp(stroke_width=0.08, softness=0.08),
        "thick stroke": InkRamp(stroke_width=0.35),
        "soft wash": InkRamp(stroke_width=0.1, softness=0.6),
        "4 grey tones": InkRamp(tones=4),
        "toon, 3 tones": ToonRamp(3),
    }


def _ramp_image(ramp) -> np.ndarray:
    img = ramp.image() if callable(getattr(ramp, "image", None)) else None
    if img is None:
        raise ParameterError(f"a ramp needs an .image() method (an InkRamp or ToonRamp), got "
                             f"{type(ramp).__name__}")
    return _as_uint8_image(img, "ramp image")


def ramp_gallery(mesh="vase", ramps=None, mode="mean", view=None, size=256, *, both_passes=True,
                 supersample=1, antialias=True, title=None, dpi=_DEFAULT_DPI, progress=None,
                 warmup=True, **style):
    """Ramps next to the images they give: one row per ramp, texture then image.

    Parameters
    ----------
    mesh : source
        See :func:`resolve_mesh`.
    ramps : dict[str, ramp] or sequence of ramps, optional
        :class:`~inkedu.ramp.InkRamp` or :class:`~inkedu.ramp.ToonRamp`
        objects; default :func:`default_ramps`. A ToonRamp is rendered in
        ``"toon"`` mode (Eq. (1) into its 1D ramp), every other ramp in
        ``mode``.
    mode : str
        The mode the ink ramps are rendered with.
    both_passes : bool
        Use the ramp for pass 2 too (``ramp2=``), so the whole image follows
        the texture shown. False: pass 2 keeps the renderer's softer default
        and only the silhouettes change.
    view, size, supersample, antialias, title, dpi, progress, warmup, **style
        As in :func:`compare`.

    Returns
    -------
    matplotlib.figure.Figure
        Two rows of ``len(ramps)`` panels of ``size`` pixels: the ramp
        textures (framed) above the images they give. A texture is
        stretched to the panel with nearest-neighbour sampling (so a
        ``nearest`` or toned ramp shows its steps); an InkRamp is drawn with
        ``v = 1`` (paper) at the top and the stroke band (``v = 0``) at the
        bottom, ``u`` from left to right; a ToonRamp dark to light from left
        to right. ``fig.inkedu_images`` holds the rendered images
        (one row).

    Examples
    --------
    >>> from inkedu.figures import ramp_gallery, save
    >>> save(ramp_gallery("vase", size=192), "ramps.png")   # doctest: +SKIP
    """
    from .ramp import ToonRamp

    mode = _check_modes([mode])[0]
    if ramps is None:
        ramps = default_ramps()
    if not isinstance(ramps, dict):
        ramps = {f"ramp {i + 1}": r for i, r in enumerate(ramps)}
    if not ramps:
        raise ParameterError("give at least one ramp")
    textures = {name: _ramp_image(r) for name, r in ramps.items()}
    m, label = resolve_mesh(mesh)
    cam = camera_for(m, view)
    tex_row, tex_caps, img_row, img_caps = [], [], [], []
    bar = progress_bar(len(ramps), "ramps", progress if progress is not None else len(ramps) > 8)
    try:
        with _StillRenderer(size, supersample, antialias) as sr:
            if warmup:
                sr.render(m, mode, cam, None, **style)
            for name, rmp in ramps.items():
                kw = dict(style)
                if isinstance(rmp, ToonRamp):
                    mode_r = "toon"
                    kw.pop("ramp2", None)
                else:
                    mode_r = mode
                    if both_passes and mode_r not in ("toon", "contour"):
                        kw.setdefault("ramp2", rmp)
                img, ms = sr.render(m, mode_r, cam, rmp, **kw)
                tex_row.append(textures[name])
                tex_caps.append(f"{name} · {_filter_name(rmp, mode_r, style)}")
                img_row.append(img)
                img_caps.append(caption(mode_r, rmp, ms, style=style))
                bar.update(1)
    finally:
        bar.close()
    if title is None:
        title = f"ink ramps · {label} · {mode}"
    n = len(img_row)
    fig = grid([tex_row, img_row], [tex_caps, img_caps], ["ramp", "image"], title or None, dpi=dpi,
               fill=[[True] * n, [False] * n], frame=[[True] * n, [False] * n])
    fig.inkedu_images = [img_row]
    return fig


# --------------------------------------------------------------------------
# turntables
# --------------------------------------------------------------------------
def _animation_format(path) -> str:
    suffix = Path(path).suffix.lower()
    if suffix not in ANIMATION_FORMATS:
        raise ParameterError(
            f"cannot write an animation as {suffix or 'a file without suffix'} ({path}); "
            f"use {' or '.join(ANIMATION_FORMATS)}"
        )
    fmt = ANIMATION_FORMATS[suffix]
    if fmt == "mp4":
        _require_ffmpeg()
    return fmt


def _require_ffmpeg():
    try:
        import imageio_ffmpeg  # noqa: F401
    except ImportError:
        raise ParameterError(
            "writing .mp4 needs the imageio-ffmpeg package: pip install imageio-ffmpeg "
            "(or write a .gif instead)"
        ) from None


def turntable_frames(mesh, mode="mean", frames=72, *, size=512, elevation=DEFAULT_VIEW[1],
                     start_azimuth=0.0, distance=None, ramp=None, supersample=1, antialias=True,
                     progress=None, **style):
    """Yield the frames of a full turn about the vertical axis.

    Parameters
    ----------
    mesh : source
        See :func:`resolve_mesh`.
    mode : str
    frames : int
        Number of frames for 360 degrees (the last frame is not the first).
    size : int or (width, height)
    elevation, start_azimuth : float
        Degrees.
    distance : float, optional
        Camera distance; default: the orbit's framing.
    ramp, supersample, antialias, **style
        As in :func:`compare`.
    progress : bool, optional
        Show a progress bar (default: yes).

    Yields
    ------
    numpy.ndarray
        ``(height, width, 3)`` uint8, ``frames`` of them.
    """
    from .camera import orbit

    mode = _check_modes([mode])[0]
    frames = _positive_int(frames, "frames", maximum=10_000)
    m, _ = resolve_mesh(mesh)
    bar = progress_bar(frames, "turntable", True if progress is None else progress, unit="frame")
    try:
        with _StillRenderer(size, supersample, antialias) as sr:
            for i in range(frames):
                az = float(start_azimuth) + 360.0 * i / frames
                cam = orbit(m, azimuth=az, elevation=float(elevation), distance=distance)
                img, _ = sr.render(m, mode, cam, ramp, **style)
                bar.update(1)
                yield img
    finally:
        bar.close()


def write_animation(path, frames: Iterable, fps: float = 24.0) -> int:
    """Write frames as a looping GIF (Pillow) or an MP4 (imageio-ffmpeg, H.264).

    Parameters
    ----------
    path : str or os.PathLike
        ``.gif`` or ``.mp4``.
    frames : iterable of array_like
        ``(h, w, 3)`` uint8 frames, all the same size. MP4 frames are
        padded with paper white to even sizes (H.264 needs them).
    fps : float
        Frames per second. GIF stores delays in 1/100 s, so its rate is
        rounded to that.

    The file is written atomically (:mod:`inkedu.io`): until the last frame
    is in, ``path`` is untouched, and an interrupted or failed write leaves
    no partial file behind.

    Returns
    -------
    int
        Number of frames written. Note that Pillow merges *identical*
        consecutive GIF frames into one longer frame (the animation looks the
        same; a sphere's turntable becomes a still).

    Raises
    ------
    ParameterError
        For another suffix, a bad fps, frames of different sizes, or MP4
        without imageio-ffmpeg.
    """
    fmt = _animation_format(path)
    try:
        fps = float(fps)
    except (TypeError, ValueError):
        raise ParameterError(f"fps must be a number, got {fps!r}") from None
    if not (0 < fps <= 1000):
        raise ParameterError(f"fps must be between 0 and 1000, got {fps}")
    from .io import atomic_path, atomic_write

    path = Path(path)
    n = 0
    shape = None
    if fmt == "gif":
        from PIL import Image

        pics = []
        for f in frames:
            a = _as_uint8_image(f, "frame")[:, :, :3]
            if shape is None:
                shape = a.shape
            elif a.shape != shape:
                raise ParameterError(f"all frames must have the same size; got {a.shape} after {shape}")
            grey = bool(np.array_equal(a[:, :, 0], a[:, :, 1]) and np.array_equal(a[:, :, 0], a[:, :, 2]))
            pics.append(Image.fromarray(a[:, :, 0]) if grey else Image.fromarray(a))
            n += 1
        if not pics:
            raise ParameterError("no frames to write")
        duration = max(int(round(1000.0 / fps / 10.0)) * 10, 10)
        with atomic_write(path) as fh:
            pics[0].save(fh, format="GIF", save_all=True, append_images=pics[1:], duration=duration,
                         loop=0, optimize=False)
        return n
    import imageio.v2 as iio

    with atomic_path(path) as tmp:  # ffmpeg needs a file name (and picks the container by suffix)
        writer = None
        try:
            for f in frames:
                a = _as_uint8_image(f, "frame")[:, :, :3]
                if shape is None:
                    shape = a.shape
                    writer = iio.get_writer(tmp, format="FFMPEG", mode="I", fps=fps, codec="libx264",
                                            quality=8, pixelformat="yuv420p", macro_block_size=1,
                                            ffmpeg_log_level="error")
                elif a.shape != shape:
                    raise ParameterError(f"all frames must have the same size; got {a.shape} after {shape}")
                ph, pw = a.shape[0] % 2, a.shape[1] % 2
                if ph or pw:
                    a = np.pad(a, ((0, ph), (0, pw), (0, 0)), constant_values=255)
                writer.append_data(a)
                n += 1
        finally:
            if writer is not None:
                writer.close()
        if n == 0:
            raise ParameterError("no frames to write")
    return n


def turntable(mesh, path, mode="mean", frames=72, *, fps=24.0, size=512, elevation=DEFAULT_VIEW[1],
              start_azimuth=0.0, distance=None, ramp=None, supersample=1, antialias=True,
              progress=None, **style) -> Path:
    """Render a full turn of ``mesh`` and write it as GIF or MP4.

    Parameters
    ----------
    mesh : source
        See :func:`resolve_mesh`.
    path : str or os.PathLike
        ``.gif`` or ``.mp4`` (MP4 needs ``pip install imageio-ffmpeg``).
    mode : str
    frames : int
        Frames for one full turn.
    fps : float
    size, elevation, start_azimuth, distance, ramp, supersample, antialias, progress, **style
        See :func:`turntable_frames`.

    Returns
    -------
    pathlib.Path
        The file written.

    Examples
    --------
    >>> from inkedu.figures import turntable
    >>> turntable("torus", "spin.gif", mode="mean", frames=36, size=256)  # doctest: +SKIP
    PosixPath('spin.gif')
    """
    _animation_format(path)  # refuse a bad suffix before rendering anything
    mode = _check_modes([mode])[0]
    frames = _positive_int(frames, "frames", maximum=10_000)
    gen = turntable_frames(mesh, mode, frames, size=size, elevation=elevation,
                           start_azimuth=start_azimuth, distance=distance, ramp=ramp,
                           supersample=supersample, antialias=antialias, progress=progress, **style)
    write_animation(path, gen, fps)
    return Path(path)


def _count_pdf_pages(data: bytes) -> int:  # used by tests and the CLI's report
    return len(re.findall(rb"/Type\s*/Page(?![a-zA-Z])", data))
