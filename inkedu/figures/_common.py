"""Shared by the figure modules: constants, argument checks, progress bars."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import modes as _modes
from ..errors import ParameterError

#: The view (azimuth, elevation) in degrees used when none is given.
DEFAULT_VIEW = (30.0, 20.0)

#: Figure file formats :func:`inkedu.figures.save` writes, by suffix.
FIGURE_FORMATS = {".png": "png", ".pdf": "pdf", ".svg": "svg"}

#: Animation formats :func:`inkedu.figures.turntable` writes, by suffix.
ANIMATION_FORMATS = {".gif": "gif", ".mp4": "mp4"}

#: Still-image formats :func:`inkedu.figures.save_image` writes (through Pillow), by suffix.
IMAGE_FORMATS = {
    ".png": "PNG", ".jpg": "JPEG", ".jpeg": "JPEG", ".tif": "TIFF",
    ".tiff": "TIFF", ".bmp": "BMP", ".webp": "WEBP",
}

PAPER = "white"
INK = "#222222"
DEFAULT_DPI = 100.0

#: the renderer's largest viewport
MAX_PIXELS = 8192

#: above this many faces a mesh counts as "big" and gets a progress bar
BIG_MESH_FACES = 100_000


def format_for(path, formats, what) -> str:
    """The format of ``path`` from its suffix (any case), one of ``formats``' values.

    ``formats`` maps lower-case suffixes to formats (:data:`FIGURE_FORMATS`,
    :data:`ANIMATION_FORMATS`, :data:`IMAGE_FORMATS`); ``what`` names the
    file in the message (``"a figure"``).  Other suffixes raise a
    ParameterError that lists the allowed ones.
    """
    suffix = Path(path).suffix
    fmt = formats.get(suffix.lower())
    if fmt is None:
        raise ParameterError(f"cannot write {what} as {suffix or 'a file without suffix'} ({path}); "
                             f"use one of {', '.join(formats)}")
    return fmt


def check_size(size, what="size") -> tuple[int, int]:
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
    if w < 1 or h < 1 or w > MAX_PIXELS or h > MAX_PIXELS:
        raise ParameterError(f"{what} must be between 1 and {MAX_PIXELS} pixels, got {w} x {h}")
    return w, h


def check_count(value, what, *, minimum=1, maximum=None) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise ParameterError(f"{what} must be a whole number, got {value!r}")
    value = int(value)
    if value < minimum or (maximum is not None and value > maximum):
        span = f"at least {minimum}" if maximum is None else f"between {minimum} and {maximum}"
        raise ParameterError(f"{what} must be {span}, got {value}")
    return value


def check_modes(modes) -> list[str]:
    """A list of mode names (a comma-separated string works), each checked by :func:`inkedu.modes.check`."""
    if isinstance(modes, str):
        modes = [m.strip() for m in modes.split(",") if m.strip()]
    modes = list(modes)
    if not modes:
        raise ParameterError("give at least one mode")
    return [_modes.check(m) for m in modes]


def as_uint8_image(img, what="image") -> np.ndarray:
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
# progress
# --------------------------------------------------------------------------
def progress_bar(total, desc, enabled=True, unit="img"):
    """A ``tqdm.auto`` progress bar (a do-nothing object when ``enabled`` is false).

    ``tqdm.auto`` draws a widget in Jupyter and a text bar on a terminal; the
    command line's ``--quiet`` silences every bar (:mod:`inkedu._progress`).
    """
    from .. import _progress

    return _progress.bar(total, desc, progress=None if enabled else False, big=True, unit=unit)


def auto_progress(progress, n_items, meshes) -> bool:
    if progress is not None:
        return bool(progress)
    big = any(len(m.faces) > BIG_MESH_FACES for m, _ in meshes)
    return n_items > 8 or big
