"""Where the meshes and cameras of a figure come from: paths, bundled names, view specs."""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InkeduError, MeshError, ParameterError
from ._common import DEFAULT_VIEW, progress_bar


def _bundled_names() -> list[str]:
    try:
        from .. import data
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
    from ..mesh import load_mesh

    if isinstance(source, (str, os.PathLike)):
        text = os.fspath(source)
        p = Path(text).expanduser()
        if p.is_file():
            return load_mesh(p, prepare=prepare), p.stem
        names = _bundled_names()
        if text in names:
            from .. import data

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


def camera_for(mesh, view=None, *, aspect: float = 1.0, up="y", fit: str = "tight"):
    """A camera for ``mesh`` from a view spec.

    Parameters
    ----------
    mesh : trimesh.Trimesh
    view : None, (azimuth, elevation), (azimuth, elevation, distance), dict or Camera
        Degrees; a dict holds ``azimuth``, ``elevation`` and optionally
        ``distance``; a :class:`inkedu.camera.Camera` is used as is.
        ``None`` means :data:`DEFAULT_VIEW`.
    aspect : float
        Panel width / height (for the tight fit).
    up : str or (3,) float
        The model's up axis (:func:`inkedu.camera.up_frame`): ``"y"``, ``"z"``, ...
    fit : {"tight", "sphere"}
        ``"tight"`` (stills): the object spans :data:`inkedu.camera.FRAME_FILL`
        of the panel in its tighter direction (:func:`inkedu.camera.frame`);
        ``"sphere"`` (turntables): the bounding sphere fits, for every azimuth
        (:func:`inkedu.camera.orbit`).  A view with a distance is an orbit at
        that distance either way.

    Returns
    -------
    inkedu.camera.Camera
    """
    from ..camera import frame, orbit

    if fit not in ("tight", "sphere"):
        raise ParameterError(f"fit must be 'tight' or 'sphere', got {fit!r}")
    if view is None:
        view = DEFAULT_VIEW
    if hasattr(view, "pose") and hasattr(view, "position"):
        return view
    if isinstance(view, dict):
        unknown = set(view) - {"azimuth", "elevation", "distance"}
        if unknown:
            raise ParameterError(f"a view dict takes azimuth, elevation, distance; got {sorted(unknown)}")
        view = (view.get("azimuth", 0.0), view.get("elevation", 0.0)) + (
            (view["distance"],) if view.get("distance") is not None else ())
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
        return orbit(mesh, azimuth=vals[0], elevation=vals[1], distance=vals[2], up=up)
    if fit == "sphere":
        return orbit(mesh, azimuth=vals[0], elevation=vals[1], up=up, aspect=aspect)
    return frame(mesh, vals[0], vals[1], aspect=aspect, up=up)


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
