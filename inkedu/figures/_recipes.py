"""The figures: modes side by side, the two passes of a mode, a gallery of ramps."""

from __future__ import annotations

import numpy as np

from .. import modes as _modes
from ..errors import ParameterError
from ..style import InkStyle
from ._captions import PASS_CAPTIONS, SIGNALS, caption, filter_name, fmt_ms
from ._common import DEFAULT_DPI, as_uint8_image, auto_progress, check_modes, check_size, progress_bar
from ._layout import grid
from ._sources import camera_for, resolve_mesh, resolve_meshes, view_label
from ._stills import StillRenderer, warmup_modes


def compare(meshes, modes=None, views=None, style=None,
            size=384, *, supersample=1, antialias=True, title=None, dpi=DEFAULT_DPI,
            progress=None, warmup=True, up="y", styles=None, **overrides):
    """The same mesh(es) in several modes (or styles) side by side (the paper's Figs. 9, 10).

    Parameters
    ----------
    meshes : source or sequence of sources or dict
        A path, a bundled name (``"vase"``), a Trimesh or ``(V, F)``; or a
        list of them; or a ``{label: source}`` dict for custom row labels.
    modes : sequence of str or str, optional
        Columns, from :data:`inkedu.MODES`; a comma-separated string works.
        Default: every mode with a pass 2 (:data:`inkedu.modes.CURVATURE_NAMES`).
    views : sequence of view specs, optional
        Default ``[DEFAULT_VIEW]``. With several meshes *and* several
        views, each mesh gets one row per view.
    style : str, InkStyle, dict or None
        The style of every panel (a preset name or an :class:`~inkedu.InkStyle`;
        None: ``"line"``).
    size : int or (width, height)
        Pixel size of each panel.
    styles : sequence of str, optional
        Preset names for columns (``["paper", "line", "wash"]``): the columns
        are then every style × mode, captioned ``"style · mode · N ms"``, and
        ``style`` is not used.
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
    up : str or (3,) float
        The meshes' up axis (``"y"``, ``"z"``, ...; :func:`inkedu.camera.up_frame`).
        Every panel frames its object tightly (:func:`inkedu.camera.frame`).
    **overrides
        :class:`~inkedu.InkStyle` fields to change (e.g. ``ramp1=InkRamp(...)``).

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
    modes = check_modes(_modes.CURVATURE_NAMES if modes is None else modes)
    w, h = check_size(size)
    if styles is not None:
        if isinstance(styles, str):
            styles = [x.strip() for x in styles.split(",") if x.strip()]
        if not styles or not all(isinstance(x, str) for x in styles):
            raise ParameterError("styles are preset names, e.g. ['paper', 'line', 'wash']")
        for x in styles:
            InkStyle.preset(x)
        columns = [(st, m) for st in styles for m in modes]
    else:
        columns = [(style, m) for m in modes]
    for st, _ in columns:
        InkStyle.coerce(st).replace(**overrides)  # refuse a bad style before loading anything
    views = [None] if views is None else list(views)
    if not views:
        raise ParameterError("give at least one view")
    resolved = resolve_meshes(meshes, progress=progress)
    rows = [(mesh, label, view) for mesh, label in resolved for view in views]
    for mesh, _, view in rows[: len(views)]:
        camera_for(mesh, view, aspect=w / h, up=up)  # validate views before rendering anything
    many_views = len(views) > 1
    images, caps, labels = [], [], []
    total = len(rows) * len(columns)
    bar = progress_bar(total, "rendering", auto_progress(progress, total, resolved))
    try:
        with StillRenderer(size, supersample, antialias) as sr:
            warmed = set()
            for mesh, label, view in rows:
                cam = camera_for(mesh, view, aspect=w / h, up=up)
                if warmup and id(mesh) not in warmed:
                    for st in dict.fromkeys(c[0] for c in columns):
                        for wmode in warmup_modes(modes):
                            sr.render(mesh, wmode, cam, st, **overrides)
                    warmed.add(id(mesh))
                row_imgs, row_caps = [], []
                for st, mode in columns:
                    img, ms = sr.render(mesh, mode, cam, st, **overrides)
                    row_imgs.append(img)
                    if styles is not None:
                        row_caps.append(f"{st} · {mode} · {fmt_ms(ms)}")
                    else:
                        row_caps.append(caption(mode, st, ms, overrides=overrides))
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


def breakdown(mesh, mode="radial", view=None, style=None, size=384, *, supersample=1,
              antialias=True, title=None, dpi=DEFAULT_DPI, warmup=True, up="y", **overrides):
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
    view, style, size, supersample, antialias, title, dpi, warmup, up, **overrides
        As in :func:`compare`.

    Returns
    -------
    matplotlib.figure.Figure
        One row, three panels of ``size`` pixels: pass 1, pass 2, combined.
    """
    mode = check_modes([mode])[0]
    if not _modes.get(mode).needs_curvature:
        raise ParameterError(f"mode {mode!r} has a single pass; breakdown() needs one of "
                             f"{', '.join(_modes.CURVATURE_NAMES)}")
    if "passes" in overrides:
        raise ParameterError("breakdown() sets passes itself; do not pass it")
    m, label = resolve_mesh(mesh)
    w, h = check_size(size)
    cam = camera_for(m, view, aspect=w / h, up=up)
    imgs, caps = [], []
    with StillRenderer(size, supersample, antialias) as sr:
        if warmup:  # each variant once, so no caption pays for one-off work
            for passes in ("pass1", "pass2", "both"):
                sr.render(m, mode, cam, style, passes=passes, **overrides)
        for passes in ("pass1", "pass2", "both"):
            img, ms = sr.render(m, mode, cam, style, passes=passes, **overrides)
            imgs.append(img)
            head = PASS_CAPTIONS[passes].format(signal=SIGNALS.get(mode, mode))
            caps.append(f"{head} · {fmt_ms(ms)}")
    if title is None:
        title = f"{label} · {mode} · {view_label(view)}"
    fig = grid([imgs], [caps], None, title or None, dpi=dpi)
    fig.inkedu_images = [imgs]
    return fig


def gallery_ramps() -> dict:
    """A small gallery of ramps: the default, hard-edged, thin, thick, soft, toned, wash tones, toon.

    ``"wash tones"`` is the ``wash`` preset's pass-1 ramp: the five ink tones
    (焦浓重淡清) in the stroke's transition and the light wash of form above it.

    Returns
    -------
    dict[str, InkRamp or ToonRamp]
        Label -> ramp, in display order.
    """
    from ..ramp import InkRamp, ToonRamp

    return {
        "default": InkRamp(),
        "nearest": InkRamp(filter="nearest"),
        "thin stroke": InkRamp(stroke_width=0.08, softness=0.08),
        "thick stroke": InkRamp(stroke_width=0.35),
        "soft wash": InkRamp(stroke_width=0.1, softness=0.6),
        "4 grey tones": InkRamp(tones=4),
        "wash tones": InkStyle.preset("wash").ramps("contour")[0],
        "toon, 3 tones": ToonRamp(3),
    }


def _ramp_image(ramp) -> np.ndarray:
    img = ramp.image() if callable(getattr(ramp, "image", None)) else None
    if img is None:
        raise ParameterError(f"a ramp needs an .image() method (an InkRamp or ToonRamp), got "
                             f"{type(ramp).__name__}")
    return as_uint8_image(img, "ramp image")


def ramp_gallery(mesh="vase", ramps=None, mode="mean", view=None, size=256, *, both_passes=True,
                 style=None, supersample=1, antialias=True, title=None, dpi=DEFAULT_DPI, progress=None,
                 warmup=True, up="y", **overrides):
    """Ramps next to the images they give: one row per ramp, texture then image.

    Parameters
    ----------
    mesh : source
        See :func:`resolve_mesh`.
    ramps : dict[str, ramp] or sequence of ramps, optional
        :class:`~inkedu.ramp.InkRamp` or :class:`~inkedu.ramp.ToonRamp`
        objects; default :func:`gallery_ramps`. A ToonRamp is rendered in
        ``"toon"`` mode (Eq. (1) into its 1D ramp), every other ramp in
        ``mode``.
    mode : str
        The mode the ink ramps are rendered with.
    both_passes : bool
        Use the ramp for pass 2 too (``ramp2=``), so the whole image follows
        the texture shown. False: pass 2 keeps the style's own ramp and only
        the silhouettes change.
    style, view, size, supersample, antialias, title, dpi, progress, warmup, up, **overrides
        As in :func:`compare`; each ramp is set as the style's ``ramp1``.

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
    from ..ramp import ToonRamp

    mode = check_modes([mode])[0]
    base = InkStyle.coerce(style).replace(**overrides)
    if ramps is None:
        ramps = gallery_ramps()
    if not isinstance(ramps, dict):
        ramps = {f"ramp {i + 1}": r for i, r in enumerate(ramps)}
    if not ramps:
        raise ParameterError("give at least one ramp")
    textures = {name: _ramp_image(r) for name, r in ramps.items()}
    m, label = resolve_mesh(mesh)
    w, h = check_size(size)
    cam = camera_for(m, view, aspect=w / h, up=up)
    tex_row, tex_caps, img_row, img_caps = [], [], [], []
    bar = progress_bar(len(ramps), "ramps", progress if progress is not None else len(ramps) > 8)
    try:
        with StillRenderer(size, supersample, antialias) as sr:
            if warmup:
                sr.render(m, mode, cam, base)
            for name, rmp in ramps.items():
                if isinstance(rmp, ToonRamp):
                    mode_r = "toon"
                    st = base.replace(ramp1=rmp)
                else:
                    mode_r = mode
                    both = both_passes and _modes.get(mode_r).needs_curvature
                    st = base.replace(ramp1=rmp, **({"ramp2": rmp} if both else {}))
                img, ms = sr.render(m, mode_r, cam, st)
                tex_row.append(textures[name])
                tex_caps.append(f"{name} · {filter_name(mode_r, st)}")
                img_row.append(img)
                img_caps.append(caption(mode_r, st, ms))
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
