"""Turntables: a full turn of the camera, written as GIF (Pillow) or MP4 (imageio-ffmpeg)."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import numpy as np

from ..errors import ParameterError
from ._common import (
    ANIMATION_FORMATS,
    DEFAULT_VIEW,
    as_uint8_image,
    check_count,
    check_modes,
    check_size,
    format_for,
    progress_bar,
)
from ._sources import resolve_mesh
from ._stills import StillRenderer


def animation_format(path) -> str:
    """The animation format for ``path``'s suffix (ParameterError for others, or MP4 without ffmpeg)."""
    fmt = format_for(path, ANIMATION_FORMATS, "an animation")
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
                     start_azimuth=0.0, distance=None, style=None, supersample=1, antialias=True,
                     progress=None, up="y", **overrides):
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
        Camera distance; default: the orbit's framing (the bounding sphere fits
        at every azimuth, so the object does not jump).
    up : str or (3,) float
        The axis the turn is about (``"y"``, ``"z"``, ...; :func:`inkedu.camera.up_frame`).
    style, supersample, antialias, **overrides
        As in :func:`compare`.
    progress : bool, optional
        Show a progress bar (default: yes).

    Yields
    ------
    numpy.ndarray
        ``(height, width, 3)`` uint8, ``frames`` of them.
    """
    from ..camera import orbit

    mode = check_modes([mode])[0]
    frames = check_count(frames, "frames", maximum=10_000)
    m, _ = resolve_mesh(mesh)
    w, h = check_size(size)
    bar = progress_bar(frames, "turntable", True if progress is None else progress, unit="frame")
    try:
        with StillRenderer(size, supersample, antialias) as sr:
            for i in range(frames):
                az = float(start_azimuth) + 360.0 * i / frames
                cam = orbit(m, azimuth=az, elevation=float(elevation), distance=distance, up=up,
                            aspect=w / h)
                img, _ = sr.render(m, mode, cam, style, **overrides)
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
    fmt = animation_format(path)
    try:
        fps = float(fps)
    except (TypeError, ValueError):
        raise ParameterError(f"fps must be a number, got {fps!r}") from None
    if not (0 < fps <= 1000):
        raise ParameterError(f"fps must be between 0 and 1000, got {fps}")
    from ..io import atomic_path, atomic_write

    path = Path(path)
    n = 0
    shape = None
    if fmt == "gif":
        from PIL import Image

        pics = []
        for f in frames:
            a = as_uint8_image(f, "frame")[:, :, :3]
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
                a = as_uint8_image(f, "frame")[:, :, :3]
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
              start_azimuth=0.0, distance=None, style=None, supersample=1, antialias=True,
              progress=None, up="y", **overrides) -> Path:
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
    size, elevation, start_azimuth, distance, style, supersample, antialias, progress, up, **overrides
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
    animation_format(path)  # refuse a bad suffix before rendering anything
    mode = check_modes([mode])[0]
    frames = check_count(frames, "frames", maximum=10_000)
    gen = turntable_frames(mesh, mode, frames, size=size, elevation=elevation,
                           start_azimuth=start_azimuth, distance=distance, style=style,
                           supersample=supersample, antialias=antialias, progress=progress,
                           up=up, **overrides)
    write_animation(path, gen, fps)
    return Path(path)


def count_pdf_pages(data: bytes) -> int:
    """Pages in a PDF's bytes (for tests and reports)."""
    import re

    return len(re.findall(rb"/Type\s*/Page(?![a-zA-Z])", data))
