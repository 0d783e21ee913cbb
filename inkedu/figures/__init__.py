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

Every function takes ``style=`` (a preset name or an :class:`inkedu.InkStyle`)
and :class:`~inkedu.InkStyle` field overrides as keywords, exactly like
:meth:`inkedu.InkRenderer.render`.

The package is split along the seams of the work: ``_layout`` (the grid and
figure files), ``_sources`` (meshes and views), ``_captions``, ``_stills``
(one renderer reused, images), ``_recipes`` (compare, breakdown, ramp gallery)
and ``_animation`` (turntables).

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

from ._animation import animation_format, count_pdf_pages, turntable, turntable_frames, write_animation
from ._captions import caption, filter_name
from ._common import (
                      ANIMATION_FORMATS,
                      DEFAULT_VIEW,
                      FIGURE_FORMATS,
                      IMAGE_FORMATS,
                      check_count,
                      check_modes,
                      check_size,
                      format_for,
                      progress_bar,
)
from ._layout import LayoutMetrics, figure_format, grid, layout_metrics, pixel_size, save, to_array
from ._recipes import breakdown, compare, gallery_ramps, ramp_gallery
from ._sources import camera_for, resolve_mesh, resolve_meshes, view_label
from ._stills import StillRenderer, save_image, still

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
    "figure_format",
    "format_for",
    "resolve_mesh",
    "resolve_meshes",
    "camera_for",
    "view_label",
    "caption",
    "filter_name",
    "still",
    "StillRenderer",
    "save_image",
    "compare",
    "breakdown",
    "ramp_gallery",
    "gallery_ramps",
    "turntable",
    "turntable_frames",
    "write_animation",
    "animation_format",
    "progress_bar",
    "check_size",
    "check_count",
    "check_modes",
    "count_pdf_pages",
]
