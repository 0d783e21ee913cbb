"""Render collections of meshes on dask.distributed: ``inkedu batch``.

Line-drawing datasets are made of thousands of models x views x styles.
:func:`render_collection` renders such a collection in one call, on every
local core by default or on a running Dask cluster, and keeps a manifest so
that an interrupted or partly failed batch is finished by running the same
command again::

    inkedu batch models/ extra/*.obj torus -o drawings --modes radial,mean --views 8

Engine
------
One Dask task per **mesh**: the worker loads the mesh from its path (no mesh
arrays go through the scheduler), computes its curvature once and renders
every image of it (views x modes x styles) with one renderer kept per worker
process, then returns one small row per image (no pixels).  At most
``2 x threads`` tasks are in flight, so memory stays bounded however large
the collection.  Without ``scheduler``/``client`` a
:class:`~dask.distributed.LocalCluster` of worker **processes** is started,
one per core with one thread each; its workers are *spawned* (fresh
interpreters that choose their own GL backend before importing OpenGL),
never forked from a process holding a GL context.  A worker that dies is
replaced by its nanny and Dask runs its task again elsewhere; a task whose
workers keep dying gives error rows.  See ``docs/BATCH.md`` for a cluster
on several machines.

Output
------
``OUTDIR/<mesh>/<style>_<mode>_az<A>_el<E>.png`` (``_d<D>`` is appended
when a view has an explicit camera distance) and ``OUTDIR/manifest.csv``
(or ``manifest.parquet``), one row per image with the columns of
:data:`MANIFEST_COLUMNS`.  Each image equals ``inkedu render MESH --mode M
--azimuth A --elevation E --size N`` byte for byte.

``<mesh>`` is the file stem (or the bundled name).  When several meshes of
one batch share a stem (``a/chair.obj``, ``b/chair.obj``, ``a/chair.ply``),
each of them gets ``<stem>-<8 hex digits>`` instead, the digits from the
hash of its absolute path, so the name does not depend on the order of the
inputs.  A mesh keeps the folder the manifest already gives it, so names
never change between runs of the same ``OUTDIR``.

Resuming
--------
An image is skipped when the manifest has an ``ok`` row for its file with
the same mesh path, mesh content hash (SHA-256 of the file's bytes) and
parameters (style, mode, view, size), and the file exists; everything else
is rendered again (failed rows too); ``force=True`` renders everything.
Images are written to a temporary name in their folder and renamed, so a
file that exists is complete; an image that fails leaves no file.  The manifest is rewritten as a whole
(temporary file + rename) every few seconds and at the end, also after an
error or Ctrl-C; rows of ``OUTDIR`` that are not part of the current batch
are kept.  If the process is killed outright, images rendered after the last
manifest write have no row and are simply rendered again by the next run.
Run one batch per ``OUTDIR`` at a time.

Examples
--------
>>> from inkedu import batch
>>> batch.orbit_views(4)
[(30.0, 20.0), (120.0, 20.0), (210.0, 20.0), (300.0, 20.0)]
>>> batch.image_name("line", "mean", (22.5, -10.0))
'line_mean_az22.5_el-10.png'
>>> rows = batch.render_collection(["torus"], "out/batch", views=2, size=64)  # doctest: +SKIP
>>> [r.status for r in rows]                                                  # doctest: +SKIP
['ok', 'ok']
"""

from __future__ import annotations

import csv
import dataclasses
import hashlib
import importlib.util
import logging
import math
import os
import secrets
import threading
import time
from contextlib import ExitStack
from pathlib import Path

from .errors import InkeduError, ParameterError
from .io import atomic_path, is_partial

__all__ = [
    "MANIFEST_COLUMNS",
    "ManifestRow",
    "BatchResult",
    "render_collection",
    "find_meshes",
    "orbit_views",
    "image_name",
    "read_manifest",
    "local_cluster",
]

#: The manifest's columns, in order (one row per image).
MANIFEST_COLUMNS = ("mesh", "hash", "faces", "style", "mode", "azimuth", "elevation", "distance",
                    "up", "size", "image", "seconds", "status", "error")

#: Default view (azimuth, elevation) in degrees, as ``inkedu render``.
DEFAULT_VIEW = (30.0, 20.0)

_MANIFEST_NAMES = {"csv": "manifest.csv", "parquet": "manifest.parquet"}
_PROGRESS_TOPIC = "inkedu-batch-progress"
_MAX_PIXELS = 8192
_MANIFEST_EVERY_S = 5.0


# --------------------------------------------------------------------------
# rows
# --------------------------------------------------------------------------
@dataclasses.dataclass
class ManifestRow:
    """One image of a batch: one row of the manifest.

    Attributes
    ----------
    mesh : str
        Absolute path of the mesh file, or the bundled mesh name.
    hash : str
        SHA-256 (hex) of the mesh file's bytes when the batch started; for a
        bundled mesh generated on the fly, of its generator and parameters.
        Empty when the file could not be read.
    faces : int or None
        Triangles of the mesh as rendered (after :func:`inkedu.load_mesh`);
        None when it could not be loaded.
    style, mode : str
    azimuth, elevation : float
        Degrees.
    distance : float or None
        Camera distance; None: framed to the whole mesh (the default).
    up : str
        The model's up axis the views are about (``"y"``, ``"z"``, ... or
        ``"X,Y,Z"``; see :func:`inkedu.camera.up_frame`).
    size : str
        ``"N"`` for N x N pixels, or ``"WxH"``.
    image : str
        The image file, relative to the output folder, ``/``-separated.
    seconds : float or None
        Worker wall time for this image (the mesh load is counted in the
        mesh's first image); None when it never ran.
    status : str
        ``"ok"`` or ``"failed"``.
    error : str
        Why it failed (one line); empty when ok.
    """

    mesh: str
    hash: str
    faces: int | None
    style: str
    mode: str
    azimuth: float
    elevation: float
    distance: float | None
    size: str
    image: str
    seconds: float | None
    status: str
    error: str = ""
    up: str = "y"

    def as_dict(self) -> dict:
        """The row as a ``{column: value}`` dict (columns of :data:`MANIFEST_COLUMNS`)."""
        return dataclasses.asdict(self)

    def _params(self) -> tuple:
        return (self.mesh, self.hash, self.style, self.mode, self.azimuth, self.elevation,
                self.distance, self.up, self.size)


class BatchResult(list):
    """The manifest rows of one batch (a list of :class:`ManifestRow`) and its counts.

    Attributes
    ----------
    rendered : int
        Images rendered now.
    failed : int
        Images that failed now.
    skipped : int
        Images the manifest already had (their rows are in the list, unchanged).
    seconds : float
        Wall time of the rendering (after the cluster was up).
    manifest : pathlib.Path
        The manifest file.
    """

    def __init__(self, rows=(), *, rendered=0, failed=0, skipped=0, seconds=0.0, manifest=None):
        super().__init__(rows)
        self.rendered, self.failed, self.skipped = rendered, failed, skipped
        self.seconds, self.manifest = seconds, manifest

    @property
    def images_per_second(self) -> float:
        """Rendered (and failed) images per second of :attr:`seconds`."""
        n = self.rendered + self.failed
        return n / self.seconds if self.seconds > 0 else 0.0

    def failures(self) -> list[tuple[str, int, str]]:
        """``[(mesh, failed images, first error), ...]``, one entry per mesh."""
        by_mesh: dict[str, list] = {}
        for r in self:
            if r.status != "ok":
                entry = by_mesh.setdefault(r.mesh, [0, r.error])
                entry[0] += 1
        return [(m, n, e) for m, (n, e) in by_mesh.items()]

    def summary(self) -> str:
        """A few lines: counts, speed, and one line per mesh that failed."""
        lines = [f"{len(self)} images: {self.rendered} rendered, {self.failed} failed, "
                 f"{self.skipped} skipped in {self.seconds:.1f} s "
                 f"({self.images_per_second:.1f} images/s)"]
        for mesh, n, err in self.failures():
            lines.append(f"failed: {mesh} ({n} image{'s' if n != 1 else ''}): {err}")
        return "\n".join(lines)


# --------------------------------------------------------------------------
# parameters
# --------------------------------------------------------------------------
def orbit_views(n: int, elevation: float = DEFAULT_VIEW[1], start: float = DEFAULT_VIEW[0]) -> list:
    """``n`` views evenly spaced in azimuth at one elevation.

    Parameters
    ----------
    n : int
        Number of views (``inkedu batch --views N``).
    elevation : float
        Degrees; default the default view's (20).
    start : float
        Azimuth of the first view in degrees; default the default view's
        (30), so ``orbit_views(1)`` is the default view.

    Returns
    -------
    list of (azimuth, elevation)
        Azimuths in ``[0, 360)``.
    """
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ParameterError(f"the number of views must be a positive whole number, got {n!r}")
    return [(float((start + 360.0 * i / n) % 360.0), float(elevation)) for i in range(n)]


def _num(x: float) -> str:
    text = f"{float(x):.4f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def image_name(style: str, mode: str, view) -> str:
    """The file name of one image: ``<style>_<mode>_az<A>_el<E>[_d<D>].png``.

    Parameters
    ----------
    style, mode : str
    view : (azimuth, elevation) or (azimuth, elevation, distance)
        Degrees (numbers are written with at most 4 decimals, no trailing zeros).
    """
    name = f"{style}_{mode}_az{_num(view[0])}_el{_num(view[1])}"
    if len(view) > 2 and view[2] is not None:
        name += f"_d{_num(view[2])}"
    return name + ".png"


def _style_names() -> tuple[str, ...]:
    """The style names a batch can render: the built-in :class:`~inkedu.InkStyle` presets.

    Workers are other processes, so presets registered at run time in this one
    (``InkStyle.register``) are not known there.
    """
    from .style import InkStyle

    return InkStyle.presets(registered=False)


def _check_list(values, what, known, default) -> list[str]:
    if values is None:
        return list(default)
    if isinstance(values, str):
        values = [s for s in values.split(",")]
    items = []
    for v in values:
        if not isinstance(v, str) or not v.strip():
            raise ParameterError(f"each {what} is a name, got {v!r}")
        v = v.strip().lower()
        if v not in known:
            raise ParameterError(f"unknown {what} {v!r}; choose from {', '.join(known)}")
        if v not in items:
            items.append(v)
    if not items:
        raise ParameterError(f"give at least one {what}")
    return items


def _check_styles(styles) -> list[str]:
    return _check_list(styles, "style", _style_names(), ("line",))


def _check_modes(modes) -> list[str]:
    from .modes import NAMES

    if isinstance(modes, str) and modes.strip().lower() == "all":
        return list(NAMES)
    return _check_list(modes, "mode", NAMES, ("radial",))


def _up_text(up) -> str:
    """The manifest's text for an up axis (checked): ``"y"``, ``"-z"``, or ``"X,Y,Z"``."""
    from .camera import up_frame

    up_frame(up)  # ParameterError when it is no axis
    if isinstance(up, str):
        return up.strip().lower().lstrip("+")
    return ",".join(_num(float(x)) for x in up)


def _up_value(text: str):
    return text if not any(c.isdigit() for c in text) else tuple(float(x) for x in text.split(","))


def _check_views(views) -> list[tuple]:
    if views is None:
        return [DEFAULT_VIEW]
    if isinstance(views, int) and not isinstance(views, bool):
        return orbit_views(views)
    out = []
    try:
        items = list(views)
    except TypeError:
        raise ParameterError(f"views is a number of views or a list of (azimuth, elevation[, distance]), "
                             f"got {views!r}") from None
    for v in items:
        try:
            vals = tuple(float(x) for x in v)
        except (TypeError, ValueError):
            vals = ()
        if len(vals) not in (2, 3) or not all(math.isfinite(x) for x in vals) \
                or (len(vals) == 3 and vals[2] <= 0):
            raise ParameterError(f"a view is (azimuth, elevation[, distance]) in degrees with a "
                                 f"positive distance, got {v!r}")
        if vals not in out:
            out.append(vals)
    if not out:
        raise ParameterError("give at least one view")
    return out


def _check_size(size) -> tuple[int, int]:
    if isinstance(size, (int,)) and not isinstance(size, bool):
        w = h = size
    elif isinstance(size, (tuple, list)) and len(size) == 2 and all(
            isinstance(s, int) and not isinstance(s, bool) for s in size):
        w, h = size
    else:
        raise ParameterError(f"size is N or (width, height) in pixels, got {size!r}")
    if not (1 <= w <= _MAX_PIXELS and 1 <= h <= _MAX_PIXELS):
        raise ParameterError(f"size must be between 1 and {_MAX_PIXELS} pixels, got {size!r}")
    return int(w), int(h)


def _size_text(wh) -> str:
    return str(wh[0]) if wh[0] == wh[1] else f"{wh[0]}x{wh[1]}"


# --------------------------------------------------------------------------
# inputs
# --------------------------------------------------------------------------
def _has_magic(text: str) -> bool:
    return any(c in text for c in "*?[")


def _walk(folder: Path, suffixes) -> list[Path]:
    found = []
    for root, dirs, files in os.walk(folder):
        dirs[:] = sorted(d for d in dirs if not d.startswith("."))
        found += [Path(root, f) for f in sorted(files)
                  if not f.startswith(".") and Path(f).suffix.lower() in suffixes]
    return found


def find_meshes(inputs) -> list[str]:
    """Expand files, folders, globs and bundled names into mesh sources.

    Parameters
    ----------
    inputs : str, os.PathLike or a list of them
        A mesh file (any suffix), a folder (searched recursively for the
        suffixes of :func:`inkedu.mesh.mesh_suffixes`, hidden entries
        skipped), a glob (``models/**/*.obj``; a matched folder is searched
        too), or a bundled mesh name (``"torus"``; an existing file wins).

    Returns
    -------
    list of str
        Absolute paths and bundled names, in the order given (folders and
        globs sorted), each once.

    Raises
    ------
    ParameterError
        When an input matches nothing, or nothing at all was found.

    Examples
    --------
    >>> from inkedu.batch import find_meshes
    >>> find_meshes(["torus", "sphere", "torus"])
    ['torus', 'sphere']
    """
    import glob

    from .data import names
    from .mesh import mesh_suffixes

    if isinstance(inputs, (str, os.PathLike)):
        inputs = [inputs]
    suffixes = mesh_suffixes()
    bundled = set(names())
    out: list[str] = []
    seen: set[str] = set()

    def add(src: str):
        if src not in seen:
            seen.add(src)
            out.append(src)

    for item in inputs:
        text = os.fspath(item)
        p = Path(text).expanduser()
        if p.is_dir():
            matches = _walk(p, suffixes)
        elif p.exists():
            matches = [p]
        elif _has_magic(text):
            matches = []
            for m in sorted(glob.glob(os.path.expanduser(text), recursive=True)):
                mp = Path(m)
                matches += _walk(mp, suffixes) if mp.is_dir() else [mp] if mp.is_file() else []
        elif text in bundled:
            add(text)
            continue
        else:
            raise ParameterError(f"no mesh file, folder or bundled mesh called {text!r} "
                                 f"(bundled: {', '.join(sorted(bundled))})")
        if not matches:
            raise ParameterError(f"{text!r} holds no mesh files "
                                 f"({', '.join(sorted(suffixes))})")
        for m in matches:
            add(os.fspath(m.resolve()))
    if not out:
        raise ParameterError("give at least one mesh file, folder, glob or bundled mesh name")
    return out


def _content_hash(source: str) -> str:
    """SHA-256 of the file's bytes (raises OSError when unreadable)."""
    from . import data

    p = Path(source)
    if not p.is_absolute():  # a bundled name
        bundled = data.path(source)
        if not bundled.exists():
            spec = data.SPECS[source]
            text = f"generated {spec.name} {spec.generator} {sorted(spec.params.items())}"
            return hashlib.sha256(text.encode()).hexdigest()
        p = bundled
    with open(p, "rb") as fh:
        return hashlib.file_digest(fh, "sha256").hexdigest()


def _source_size(source: str) -> int:
    from . import data

    try:
        p = Path(source) if Path(source).is_absolute() else data.path(source)
        return p.stat().st_size
    except OSError:
        return 0


def _folders(sources, taken: dict[str, str]) -> dict[str, str]:
    """Output folder name of each source (see the module docs for the rule)."""
    folders = {s: taken[s] for s in sources if s in taken}
    used = {f.casefold() for f in taken.values()} | {n.casefold() for n in _MANIFEST_NAMES.values()}
    new = [s for s in sources if s not in folders]
    stems: dict[str, list[str]] = {}
    for s in new:
        stems.setdefault(Path(s).stem.casefold(), []).append(s)
    for s in new:
        stem = Path(s).stem
        if len(stems[stem.casefold()]) > 1 or stem.casefold() in used:
            name = f"{stem}-{hashlib.sha256(s.encode()).hexdigest()[:8]}"
        else:
            name = stem
        folders[s] = name
        used.add(name.casefold())
    return folders


# --------------------------------------------------------------------------
# files
# --------------------------------------------------------------------------
def _remove_stale_temporaries(folder: Path) -> None:
    """Delete temporary files an interrupted (killed) run left in ``folder``."""
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return
    for e in entries:
        if is_partial(e.name) and e.is_file(follow_symlinks=False):
            try:
                os.unlink(e.path)
            except OSError:
                pass


def _have_pyarrow() -> bool:
    return importlib.util.find_spec("pyarrow") is not None


def _manifest_format(manifest: str) -> str:
    if manifest not in ("auto", "csv", "parquet"):
        raise ParameterError(f"manifest must be 'auto', 'csv' or 'parquet', got {manifest!r}")
    if manifest == "auto":
        return "parquet" if _have_pyarrow() else "csv"
    if manifest == "parquet" and not _have_pyarrow():
        raise ParameterError("a Parquet manifest needs pyarrow (pip install pyarrow); "
                             "or use the CSV manifest")
    return manifest


def _parse_row(d: dict, where) -> ManifestRow:
    def opt_float(v):
        return None if v in (None, "") else float(v)

    try:
        return ManifestRow(
            mesh=str(d["mesh"]), hash=str(d["hash"] or ""),
            faces=None if d["faces"] in (None, "") else int(d["faces"]),
            style=str(d["style"]), mode=str(d["mode"]), azimuth=float(d["azimuth"]),
            elevation=float(d["elevation"]), distance=opt_float(d["distance"]),
            size=str(d["size"]), image=str(d["image"]), seconds=opt_float(d["seconds"]),
            status=str(d["status"]), error=str(d.get("error") or ""), up=str(d.get("up") or "y"))
    except (KeyError, TypeError, ValueError) as exc:
        raise InkeduError(f"{where} is not an inkedu batch manifest ({type(exc).__name__}: {exc}); "
                          "move it away, or rerun with --force to start a new one") from None


def read_manifest(out) -> list[ManifestRow]:
    """The rows of the manifest in output folder ``out`` (``[]`` when there is none).

    Reads ``manifest.parquet`` or ``manifest.csv``, whichever is newer.
    """
    out = Path(out)
    found = [p for p in (out / n for n in _MANIFEST_NAMES.values()) if p.is_file()]
    if not found:
        return []
    path = max(found, key=lambda p: p.stat().st_mtime_ns)
    if path.suffix == ".parquet":
        if not _have_pyarrow():
            raise InkeduError(f"{path} is a Parquet manifest and pyarrow is not installed: "
                              "pip install pyarrow, or move the file away")
        import pyarrow.parquet as pq

        try:
            records = pq.read_table(path).to_pylist()
        except Exception as exc:  # noqa: BLE001 - any unreadable file
            raise InkeduError(f"cannot read {path} ({type(exc).__name__}: {exc}); move it away, "
                              "or rerun with --force to start a new one") from None
    else:
        with open(path, newline="", encoding="utf-8") as fh:
            records = list(csv.DictReader(fh))
    return [_parse_row(r, path) for r in records]


def _csv_cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return repr(v)
    return str(v)


def _write_manifest(out: Path, rows, fmt: str) -> Path:
    path = out / _MANIFEST_NAMES[fmt]
    if fmt == "csv":
        def write(tmp):
            with open(tmp, "w", newline="", encoding="utf-8") as fh:
                w = csv.writer(fh)
                w.writerow(MANIFEST_COLUMNS)
                for r in rows:
                    w.writerow([_csv_cell(getattr(r, c)) for c in MANIFEST_COLUMNS])
    else:
        import pyarrow as pa
        import pyarrow.parquet as pq

        types = {"faces": pa.int64(), "azimuth": pa.float64(), "elevation": pa.float64(),
                 "distance": pa.float64(), "seconds": pa.float64()}
        schema = pa.schema([(c, types.get(c, pa.string())) for c in MANIFEST_COLUMNS])
        table = pa.Table.from_pylist([r.as_dict() for r in rows], schema=schema)

        def write(tmp):
            pq.write_table(table, tmp)
    with atomic_path(path) as tmp:
        write(tmp)
    for other in _MANIFEST_NAMES.values():  # one manifest per folder
        if other != path.name and (out / other).exists():
            (out / other).unlink()
    return path


# --------------------------------------------------------------------------
# the worker side
# --------------------------------------------------------------------------
_renderer_lock = threading.Lock()
_renderers: dict = {}


def _open_renderer(size):
    """This process's renderer for ``size`` (one per worker process, reused).

    The same renderer ``inkedu render`` uses (figures' still renderer,
    antialiased, no supersampling), so images are identical.
    """
    from . import figures

    with _renderer_lock:
        r = _renderers.get(size)
        if r is None:
            for old in _renderers.values():
                old.__exit__(None, None, None)
            _renderers.clear()
            r = _renderers[size] = figures.StillRenderer(size, 1, True).__enter__()
        return r


def _render_image(renderer, mesh, mode, camera, style):
    """The one render call of a batch: an ``(h, w, 3)`` uint8 image."""
    image, _ms = renderer.render(mesh, mode, camera, style)
    return image


def _error_text(exc: BaseException) -> str:
    text = str(exc) if isinstance(exc, InkeduError) else f"{type(exc).__name__}: {exc}"
    return " ".join(text.split()) or type(exc).__name__


def _row(job, img, **kw) -> dict:
    d = dict(mesh=job["source"], hash=job["hash"], faces=None, style=img["style"], mode=img["mode"],
             azimuth=img["azimuth"], elevation=img["elevation"], distance=img["distance"],
             size=_size_text(job["size"]), image=img["image"], seconds=None, status="failed", error="",
             up=job["up"])
    d.update(kw)
    return d


def _report_progress(job) -> None:
    try:
        from distributed import get_worker

        get_worker().log_event(_PROGRESS_TOPIC, {"run": job["run"], "job": job["job"]})
    except (ImportError, ValueError):  # not running on a dask worker
        pass


def _render_mesh_job(job: dict) -> list[dict]:
    """Render every image of one mesh (a Dask task); one small dict per image.

    ``job`` holds the mesh source (path or bundled name), its hash, the
    absolute output folder, the size and the images to render.  Errors of a
    mesh or an image become ``failed`` rows; nothing but rows is returned.
    """
    from . import figures

    out = Path(job["outdir"])
    t0 = time.perf_counter()
    try:
        mesh, _ = figures.resolve_mesh(job["source"])
        faces = int(len(mesh.faces))
        renderer = _open_renderer(tuple(job["size"]))
    except Exception as exc:  # noqa: BLE001 - every failure becomes rows
        err = _error_text(exc)
        rows = [_row(job, img, error=err) for img in job["images"]]
        for _ in rows:
            _report_progress(job)
        return rows
    rows = []
    cameras: dict = {}
    for img in job["images"]:
        view = (img["azimuth"], img["elevation"]) + (
            () if img["distance"] is None else (img["distance"],))
        try:
            cam = cameras.get(view)
            if cam is None:  # framed as `inkedu render` frames it
                w, h = job["size"]
                cam = cameras[view] = figures.camera_for(mesh, view, aspect=w / h, up=_up_value(job["up"]))
            pixels = _render_image(renderer, mesh, img["mode"], cam, img["style"])
            path = out / img["image"]
            path.parent.mkdir(parents=True, exist_ok=True)
            figures.save_image(pixels, path)  # atomic (inkedu.io)
            status, error = "ok", ""
        except Exception as exc:  # noqa: BLE001
            status, error = "failed", _error_text(exc)
        t1 = time.perf_counter()
        rows.append(_row(job, img, faces=faces, seconds=round(t1 - t0, 6), status=status, error=error))
        t0 = t1
        _report_progress(job)
    return rows


# --------------------------------------------------------------------------
# the cluster
# --------------------------------------------------------------------------
def _cpu_count() -> int:
    from dask.system import CPU_COUNT

    return max(1, int(CPU_COUNT))


def local_cluster(workers: int | None = None, **kwargs):
    """A :class:`~dask.distributed.LocalCluster` set up for rendering.

    Worker processes (one thread each, ``workers`` of them, default one per
    core), spawned rather than forked, with the GL backend chosen here first
    (:func:`inkedu.render.backend.select_backend`, so a missing OpenGL is a
    clear :class:`~inkedu.BackendError` before any worker starts) and passed
    to them in ``PYOPENGL_PLATFORM``; the workers ignore Ctrl-C
    (:func:`dask_setup`: closing them is this process's job); no dashboard.

    Parameters
    ----------
    workers : int, optional
    **kwargs
        More :class:`~dask.distributed.LocalCluster` arguments.
    """
    import dask
    from dask.distributed import LocalCluster

    from .render.backend import select_backend

    if workers is None:
        workers = _cpu_count()
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ParameterError(f"workers must be a positive whole number, got {workers!r}")
    platform = select_backend()
    # Nannies read the start method each time they (re)start a worker: set it for the process.
    if dask.config.get("distributed.worker.multiprocessing-method") != "spawn":
        dask.config.set({"distributed.worker.multiprocessing-method": "spawn"})
    options = dict(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                   dashboard_address=None, silence_logs=logging.ERROR,
                   env={"PYOPENGL_PLATFORM": platform}, preload=[__name__])
    options.update(kwargs)
    return LocalCluster(**options)


def dask_setup(worker) -> None:
    """Dask preload hook of :func:`local_cluster`'s workers: they ignore Ctrl-C.

    A terminal's Ctrl-C reaches every process of the foreground group; the
    process that started the cluster handles it (cancels, writes the
    manifest, closes the cluster), so its workers must not die on their own.
    """
    import signal

    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)


def _connect(scheduler: str):
    from dask.distributed import Client

    try:
        return Client(scheduler, timeout="20s")
    except (OSError, TimeoutError) as exc:
        raise InkeduError(f"cannot connect to the dask scheduler at {scheduler} ({exc}); start one "
                          "with `dask scheduler` and workers with `dask worker ADDRESS` "
                          "(see docs/BATCH.md)") from None
    except (ValueError, TypeError) as exc:
        raise ParameterError(f"bad scheduler address {scheduler!r} ({exc}); "
                             "give tcp://HOST:PORT") from None


class _Progress:
    """Finished images on a bar: per image from worker events, topped up when a task ends."""

    def __init__(self, total, enabled, per_job):
        from .figures import progress_bar

        self.bar = progress_bar(total=total, desc="inkedu batch", enabled=enabled)
        self.per_job = per_job
        self.counted: dict[int, int] = {}
        self.lock = threading.Lock()

    def event(self, job: int):
        with self.lock:
            c = self.counted.get(job, 0)
            if c < self.per_job[job]:
                self.counted[job] = c + 1
                self.bar.update(1)

    def done(self, job: int):
        with self.lock:
            left = self.per_job[job] - self.counted.get(job, 0)
            self.counted[job] = self.per_job[job]
            if left > 0:
                self.bar.update(left)

    def close(self):
        self.bar.close()


def _run_jobs(client, jobs, on_rows, progress):
    """Submit ``jobs`` (at most 2 per worker thread in flight) and hand each result to ``on_rows``."""
    from dask.distributed import as_completed

    run = jobs[0]["run"]
    bar = _Progress(sum(len(j["images"]) for j in jobs), progress,
                    {j["job"]: len(j["images"]) for j in jobs})

    def on_event(event):
        msg = event[1]
        if isinstance(msg, dict) and msg.get("run") == run:
            bar.event(msg["job"])

    subscribed = False
    try:
        client.subscribe_topic(_PROGRESS_TOPIC, on_event)
        subscribed = True
    except Exception:  # noqa: BLE001 - the bar then moves per mesh
        pass
    threads = sum(client.nthreads().values()) if hasattr(client, "nthreads") else 1
    limit = max(2, 2 * threads)
    todo = iter(jobs)
    pending: dict = {}
    ac = as_completed()

    def submit_next() -> bool:
        job = next(todo, None)
        if job is None:
            return False
        fut = client.submit(_render_mesh_job, job, key=f"inkedu-batch-{run}-{job['job']}", pure=False)
        pending[fut.key] = (fut, job)
        ac.add(fut)
        return True

    try:
        for _ in range(limit):
            if not submit_next():
                break
        for fut in ac:
            _, job = pending.pop(fut.key)
            try:
                rows = fut.result()
            except Exception as exc:  # noqa: BLE001 - the task never finished
                from distributed import KilledWorker

                if isinstance(exc, KilledWorker):
                    err = ("not rendered: the worker rendering this mesh died (killed, out of "
                           f"memory or crashed) on every try ({exc})")
                else:
                    err = f"not rendered: {_error_text(exc)}"
                rows = [_row(job, img, error=err) for img in job["images"]]
            fut.release()
            bar.done(job["job"])
            on_rows(rows)
            submit_next()
    finally:
        if pending:  # interrupted or failed: stop what is queued or running
            try:
                client.cancel([f for f, _ in pending.values()])
            except Exception:  # noqa: BLE001 - the client may be gone
                pass
            pending.clear()
        ac.clear()
        bar.close()
        if subscribed:
            try:
                client.unsubscribe_topic(_PROGRESS_TOPIC)
            except Exception:  # noqa: BLE001 - the client may be gone
                pass


# --------------------------------------------------------------------------
# the batch
# --------------------------------------------------------------------------
def _matches(old: ManifestRow | None, new: ManifestRow, out: Path) -> bool:
    return (old is not None and old.status == "ok" and old._params() == new._params()
            and (out / old.image).is_file())


def render_collection(inputs, out, *, modes=("radial",), styles=("line",), views=None, size=512,
                      up="y", workers=None, scheduler=None, client=None, force=False, progress=None,
                      manifest="auto") -> BatchResult:
    """Render meshes x views x modes x styles to PNG files, in parallel, resumably.

    Parameters
    ----------
    inputs : str, os.PathLike or a list of them
        Mesh files, folders (recursive), globs or bundled names; see
        :func:`find_meshes`.
    out : str or os.PathLike
        Output folder (created): ``OUT/<mesh>/<style>_<mode>_az<A>_el<E>.png``
        and ``OUT/manifest.csv`` (or ``.parquet``).
    modes : sequence of str or "all"
        Modes of :data:`inkedu.MODES`; default ``("radial",)``.
    styles : sequence of str
        :class:`~inkedu.InkStyle` preset names (built-in ones:
        ``InkStyle.presets(registered=False)``); default ``("line",)``.
    views : int, sequence of (azimuth, elevation[, distance]) or None
        An int N means :func:`orbit_views` ``(N)``; None the default view
        (30, 20).  Degrees.
    size : int or (width, height)
        Image size in pixels.
    up : str or (3,) float
        The meshes' up axis (``"y"``, ``"z"``, ...; :func:`inkedu.camera.up_frame`).
        Each image is framed as ``inkedu render`` frames it (tightly).
    workers : int, optional
        Worker processes of the local cluster (default: one per core).
        Only without ``scheduler`` and ``client``.
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:port``) to use
        instead of a local cluster.  Its workers need inkedu, OpenGL
        libraries, and the meshes and ``out`` at the same paths.
    client : dask.distributed.Client, optional
        An existing client to use (it is left open).
    force : bool
        Render every image again, even those the manifest has.
    progress : bool, optional
        A progress bar over finished images (default: on).
    manifest : {"auto", "csv", "parquet"}
        Manifest format; ``"auto"`` is Parquet when pyarrow is installed,
        else CSV.

    Returns
    -------
    BatchResult
        The rows of this batch's images (a list of :class:`ManifestRow`, in
        input order), with counts and :meth:`BatchResult.summary`.

    Raises
    ------
    ParameterError
        Bad arguments, or an input that matches no mesh.
    BackendError
        No offscreen OpenGL for the local cluster.
    KeyboardInterrupt
        After the futures are cancelled, the local cluster closed and the
        manifest written.

    Notes
    -----
    A mesh that cannot be read or rendered gives ``failed`` rows, and the
    batch goes on; see the module docs for naming, resuming and the manifest.
    """
    modes = _check_modes(modes)
    styles = _check_styles(styles)
    views = _check_views(views)
    wh = _check_size(size)
    up_text = _up_text(up)
    fmt = _manifest_format(manifest)
    if client is not None and scheduler is not None:
        raise ParameterError("give either a client or a scheduler address, not both")
    if workers is not None and (client is not None or scheduler is not None):
        raise ParameterError("workers sets the size of the local cluster; it cannot be used "
                             "with a scheduler address or a client")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or workers < 1):
        raise ParameterError(f"workers must be a positive whole number, got {workers!r}")
    sources = find_meshes(inputs)
    out = Path(out).expanduser().resolve()
    if out.exists() and not out.is_dir():
        raise ParameterError(f"the output {out} is a file; give a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InkeduError(f"cannot create the output folder {out}: {exc.strerror or exc}") from None
    try:
        old_rows = read_manifest(out)
    except InkeduError:
        if not force:
            raise
        old_rows = []
    old = {r.image: r for r in old_rows}

    taken: dict[str, str] = {}
    for r in old_rows:
        taken.setdefault(r.mesh, r.image.split("/", 1)[0])
    folders = _folders(sources, taken)

    run = secrets.token_hex(6)
    planned: list[ManifestRow] = []
    final: dict[str, ManifestRow] = {}
    jobs: list[dict] = []
    failed_now = skipped = 0
    for source in sources:
        try:
            digest, err = _content_hash(source), ""
        except OSError as exc:
            digest, err = "", f"cannot read the mesh file: {exc.strerror or exc}"
        images = []
        for style in styles:
            for mode in modes:
                for view in views:
                    dist = view[2] if len(view) > 2 else None
                    row = ManifestRow(mesh=source, hash=digest, faces=None, style=style, mode=mode,
                                      azimuth=view[0], elevation=view[1], distance=dist, up=up_text,
                                      size=_size_text(wh),
                                      image=f"{folders[source]}/{image_name(style, mode, view)}",
                                      seconds=None, status="failed", error=err)
                    planned.append(row)
                    if err:
                        final[row.image] = row
                        failed_now += 1
                        (out / row.image).unlink(missing_ok=True)
                    elif not force and _matches(old.get(row.image), row, out):
                        final[row.image] = old[row.image]
                        skipped += 1
                    else:
                        images.append(dict(style=style, mode=mode, azimuth=row.azimuth,
                                           elevation=row.elevation, distance=dist, image=row.image))
        if images:
            jobs.append(dict(run=run, job=len(jobs), source=source, hash=digest, outdir=os.fspath(out),
                             size=wh, up=up_text, images=images, bytes=_source_size(source)))
    jobs.sort(key=lambda j: -j["bytes"])  # biggest first: better balance at the end

    state = {"rendered": 0, "failed": failed_now, "dirty": failed_now > 0, "last": time.monotonic(),
             "write_s": 0.0}

    def manifest_rows():
        mine = [final.get(r.image, old.get(r.image)) for r in planned]
        mine_keys = {r.image for r in planned}
        return [r for r in mine if r is not None] + [r for r in old_rows if r.image not in mine_keys]

    def write_manifest():
        t = time.perf_counter()
        path = _write_manifest(out, manifest_rows(), fmt)
        state["write_s"] = time.perf_counter() - t
        state["last"], state["dirty"] = time.monotonic(), False
        return path

    def on_rows(rows):
        for d in rows:
            row = ManifestRow(**d)
            final[row.image] = row
            state["rendered" if row.status == "ok" else "failed"] += 1
            if row.status != "ok":  # no stale image of older parameters beside a failed row
                (out / row.image).unlink(missing_ok=True)
        state["dirty"] = True
        if time.monotonic() - state["last"] > max(_MANIFEST_EVERY_S, 20 * state["write_s"]):
            write_manifest()

    manifest_path = out / _MANIFEST_NAMES[fmt]
    t_render = 0.0
    try:
        for f in {folders[j["source"]] for j in jobs}:
            _remove_stale_temporaries(out / f)
        if jobs:
            with ExitStack() as stack:
                if client is None:
                    if scheduler is not None:
                        client = stack.enter_context(_connect(scheduler))
                    else:
                        from dask.distributed import Client

                        cluster = stack.enter_context(local_cluster(workers))
                        client = stack.enter_context(Client(cluster))
                t0 = time.perf_counter()
                try:
                    _run_jobs(client, jobs, on_rows, True if progress is None else bool(progress))
                finally:
                    t_render = time.perf_counter() - t0
    finally:
        if state["dirty"] or (not manifest_path.exists() and manifest_rows()):
            manifest_path = write_manifest()
    rows = [final.get(r.image) or r for r in planned]
    return BatchResult(rows, rendered=state["rendered"], failed=state["failed"], skipped=skipped,
                       seconds=t_render, manifest=manifest_path)
