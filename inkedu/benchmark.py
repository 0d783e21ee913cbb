"""A quick frames-per-second table of the renderer, on the user's machine.

The paper reports 15 frames/s for the view-dependent (radial) mode and
25 frames/s for the view-independent modes on a 100K-triangle model, and
20 frames/s at 150K triangles (Pentium IV, Radeon 7500).  :func:`fps_table`
measures the same thing here: for each mesh and mode it orbits the camera a
few degrees per frame (so the view-dependent work really is redone every
frame, as when a user drags the model) and times whole ``render()`` calls,
read-back included.  ``inkedu bench`` prints the table.

Examples
--------
>>> from inkedu.benchmark import fps_table, format_table
>>> rows = fps_table(meshes=["torus"], modes=["radial", "mean"], size=256, frames=10)  # doctest: +SKIP
>>> print(format_table(rows))                                                        # doctest: +SKIP
"""

from __future__ import annotations

import platform
import statistics
import time

from .errors import ParameterError

__all__ = ["DEFAULT_MESHES", "PAPER_FPS", "fps_table", "format_table", "print_table", "machine_info"]

#: Meshes of the default table: a small one and the paper's 150K-triangle size.
DEFAULT_MESHES = ("torus", "rock", "rock_150k")

#: The paper's reported rates, frames/s, by (mode kind, triangles).
PAPER_FPS = {("view-dependent", 100_000): 15.0, ("view-independent", 100_000): 25.0,
             ("view-independent", 150_000): 20.0}


def fps_table(meshes=DEFAULT_MESHES, modes=None, size=512, frames=30, *, warmup=2, progress=None,
              antialias=False, style=None, **overrides) -> list[dict]:
    """Time the renderer for every mesh x mode.

    Parameters
    ----------
    meshes : sequence of sources
        Paths, bundled names, Trimeshes (see :func:`inkedu.figures.resolve_mesh`).
    modes : sequence of str, optional
        Default: every mode of :data:`inkedu.MODES`.
    size : int or (width, height)
        Viewport in pixels.
    frames : int
        Timed frames per row (after ``warmup`` untimed ones).
    warmup : int
        Untimed frames first (upload, shader compilation, curvature).
    progress : bool, optional
        Progress bar (default: on).
    antialias : bool
        Open the renderer with multisampling.
    style : str, InkStyle or None
        The style of every frame (default ``"line"``).
    **overrides
        :class:`~inkedu.InkStyle` fields to change.

    Returns
    -------
    list of dict
        One dict per (mesh, mode): ``mesh`` (label), ``vertices``,
        ``faces``, ``mode``, ``width``, ``height``, ``frames``, ``ms_median``
        and ``ms_mean`` (wall time of one ``render()`` call, read-back
        included), ``fps`` (``1000 / ms_median``), ``render_ms`` (the
        renderer's own ``last_frame_ms``, median: the ``render()`` call from
        its first line to the read-back pixels, without the caller's overhead).
    """
    from . import modes as _modes
    from .camera import orbit
    from .figures import check_count, check_modes, check_size, progress_bar, resolve_meshes
    from .render.renderer import InkRenderer

    modes = list(_modes.NAMES) if modes is None else check_modes(modes)
    frames = check_count(frames, "frames", maximum=100_000)
    warmup = check_count(warmup, "warmup", minimum=0, maximum=1000)
    w, h = check_size(size)
    resolved = resolve_meshes(meshes, progress=False)
    rows = []
    bar = progress_bar(len(resolved) * len(modes) * (frames + warmup), "bench",
                       True if progress is None else progress, unit="frame")
    try:
        with InkRenderer(w, h, antialias=antialias) as r:
            for mesh, label in resolved:
                for mode in modes:
                    wall, inner = [], []
                    for i in range(warmup + frames):
                        cam = orbit(mesh, azimuth=3.0 * i, elevation=20.0)
                        t0 = time.perf_counter()
                        r.render(mesh, mode=mode, camera=cam, style=style, **overrides)
                        dt = (time.perf_counter() - t0) * 1000.0
                        bar.update(1)
                        if i >= warmup:
                            wall.append(dt)
                            inner.append(float(r.last_frame_ms))
                    med = statistics.median(wall)
                    rows.append({
                        "mesh": label, "vertices": int(len(mesh.vertices)), "faces": int(len(mesh.faces)),
                        "mode": mode, "width": w, "height": h, "frames": frames,
                        "ms_median": med, "ms_mean": statistics.fmean(wall),
                        "fps": 1000.0 / med if med > 0 else float("inf"),
                        "render_ms": statistics.median(inner),
                    })
    finally:
        bar.close()
    return rows


def machine_info() -> str:
    """One line: Python, platform and the GL renderer in use (when known)."""
    parts = [f"Python {platform.python_version()}", platform.machine() or "?"]
    try:
        from .render import backend

        name = backend.current_backend()
        if name:
            ok, detail = backend.probe(name)
            parts.append(f"GL {name}: {detail}" if ok else f"GL {name}")
    except Exception:  # noqa: BLE001 - informational only
        pass
    return " · ".join(parts)


def format_table(rows: list[dict]) -> str:
    """The rows of :func:`fps_table` as an aligned text table.

    Returns
    -------
    str
        Columns: mesh, faces, mode, size, ms/frame (median), fps.
    """
    if not rows:
        raise ParameterError("no benchmark rows to print")
    head = ["mesh", "faces", "mode", "size", "ms/frame", "fps"]
    body = [[str(r["mesh"]), f"{r['faces']:,}", str(r["mode"]), f"{r['width']}x{r['height']}",
             f"{r['ms_median']:.2f}", f"{r['fps']:.1f}"] for r in rows]
    widths = [max(len(head[i]), *(len(b[i]) for b in body)) for i in range(len(head))]
    right = {1, 4, 5}

    def line(cells):
        return "  ".join(c.rjust(widths[i]) if i in right else c.ljust(widths[i])
                         for i, c in enumerate(cells)).rstrip()

    out = [line(head), line(["-" * w for w in widths])]
    out += [line(b) for b in body]
    out.append("paper (2007, Radeon 7500): radial 15 fps at 100K triangles; "
               "mean/gaussian/max/min 25 fps at 100K, 20 fps at 150K")
    return "\n".join(out)


def print_table(rows: list[dict], file=None) -> None:
    """Print :func:`format_table` (and the machine line) to ``file`` (stdout)."""
    import sys

    file = sys.stdout if file is None else file
    print(machine_info(), file=file)
    print(format_table(rows), file=file)
