"""Single stills: one renderer at k times the panel size, reused; images saved with Pillow."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import modes as _modes
from ..errors import ParameterError
from ._common import IMAGE_FORMATS, MAX_PIXELS, as_uint8_image, check_count, check_modes, check_size, format_for
from ._sources import camera_for, resolve_mesh


def warmup_modes(modes) -> list[str]:
    """One mode per kind of one-off work: curvature modes build the curvature
    (and its upload) on first use, toon/contour do not need it."""
    curv = [m for m in modes if _modes.get(m).needs_curvature]
    plain = [m for m in modes if not _modes.get(m).needs_curvature]
    return plain[:1] + curv[:1]


def downsample(img: np.ndarray, k: int) -> np.ndarray:
    """Average each k x k block (exact box filter). (h*k, w*k, c) -> (h, w, c)."""
    if k == 1:
        return img
    h, w = img.shape[0] // k, img.shape[1] // k
    a = img[: h * k, : w * k].astype(np.float32).reshape(h, k, w, k, img.shape[2])
    return np.clip(np.rint(a.mean(axis=(1, 3))), 0, 255).astype(np.uint8)


class StillRenderer:
    """One InkRenderer at ``k`` times the panel size, reused for many panels.

    Parameters
    ----------
    size : int or (width, height)
        Panel size in pixels.
    supersample : int
        Render at ``supersample`` times the size and box-filter down.
    antialias : bool
        Multisampled rendering.
    """

    def __init__(self, size, supersample=1, antialias=True):
        from ..render.renderer import InkRenderer

        self.w, self.h = check_size(size)
        self.k = check_count(supersample, "supersample", maximum=8)
        if max(self.w, self.h) * self.k > MAX_PIXELS:
            raise ParameterError(
                f"size x supersample is {self.w * self.k} x {self.h * self.k} pixels; the renderer "
                f"draws at most {MAX_PIXELS} x {MAX_PIXELS}: lower the size or the supersampling")
        self.r = InkRenderer(self.w * self.k, self.h * self.k, antialias=bool(antialias))

    def __enter__(self):
        self.r.__enter__()
        return self

    def __exit__(self, *exc):
        return self.r.__exit__(*exc)

    def close(self):
        self.r.close()

    def render(self, mesh, mode, camera, style=None, **overrides):
        """(image (h, w, 3) uint8, frame ms) of one panel."""
        img = self.r.render(mesh, mode=mode, camera=camera, style=style, **overrides)
        ms = getattr(self.r, "last_frame_ms", None)
        return downsample(np.asarray(img), self.k), ms


def still(mesh, mode="radial", view=None, *, size=512, style=None, supersample=1, antialias=True,
          warmup=True, up="y", **overrides):
    """Render one antialiased still.

    Parameters
    ----------
    mesh : path, bundled name, trimesh.Trimesh or (vertices, faces)
    mode : str
        One of :data:`inkedu.MODES`.
    view : view spec, optional
        See :func:`camera_for`; default :data:`DEFAULT_VIEW`.  The object is
        framed tightly (:func:`inkedu.camera.frame`).
    size : int or (width, height)
        Output size in pixels.
    style : str, InkStyle, dict or None
        A preset name or an :class:`~inkedu.InkStyle` (None: ``"line"``).
    supersample : int
        Render at ``supersample`` times the size and box-filter down.
    antialias : bool
        Open the renderer with multisampling.
    warmup : bool
        Render once before the timed frame, so the time excludes one-off
        work (curvature, upload, shader compilation).
    up : str or (3,) float
        The model's up axis (``"y"``, ``"z"``, ...; :func:`inkedu.camera.up_frame`).
    **overrides
        :class:`~inkedu.InkStyle` fields to change.

    Returns
    -------
    image : numpy.ndarray
        ``(height, width, 3)`` uint8.
    frame_ms : float
        The renderer's time for the (last) frame.
    """
    mode = check_modes([mode])[0]
    m, _ = resolve_mesh(mesh)
    w, h = check_size(size)
    cam = camera_for(m, view, aspect=w / h, up=up)
    with StillRenderer(size, supersample, antialias) as sr:
        if warmup:
            sr.render(m, mode, cam, style, **overrides)
        return sr.render(m, mode, cam, style, **overrides)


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
    fmt = format_for(path, IMAGE_FORMATS, "an image")
    from ..io import atomic_write

    a = as_uint8_image(image)
    if fmt in ("JPEG", "BMP") and a.shape[2] == 4:
        a = a[:, :, :3]
    with atomic_write(path) as fh:  # complete or untouched, never half a file
        Image.fromarray(a).save(fh, format=fmt)
    return path
