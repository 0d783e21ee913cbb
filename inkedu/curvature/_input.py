"""Validation of what :func:`inkedu.curvature.compute` is given."""

from __future__ import annotations

import numpy as np

from ..errors import MeshError

__all__ = ["as_arrays"]


def as_arrays(mesh):
    """Return ``(vertices (n,3) float64, faces (m,3) intp)``, checked.

    Parameters
    ----------
    mesh : trimesh.Trimesh, object with ``vertices`` and ``faces``, or a
        ``(vertices, faces)`` pair.

    Raises
    ------
    inkedu.errors.MeshError
        Not a mesh, wrong shapes or dtypes, no vertices or no faces,
        non-finite coordinates, face indices out of range.
    """
    if hasattr(mesh, "vertices") and hasattr(mesh, "faces"):
        vertices, faces = mesh.vertices, mesh.faces
    elif isinstance(mesh, (tuple, list)) and len(mesh) == 2:
        vertices, faces = mesh
    else:
        raise MeshError(
            "curvature.compute needs a trimesh.Trimesh or a (vertices, faces) pair; "
            f"got {type(mesh).__name__}")
    try:
        v = np.asarray(vertices)
        f = np.asarray(faces)
    except Exception as exc:  # ragged lists and the like
        raise MeshError(f"vertices/faces are not arrays: {exc}") from exc
    if v.dtype == object or not (np.issubdtype(v.dtype, np.floating) or np.issubdtype(v.dtype, np.integer)):
        raise MeshError(f"vertices must be numbers, got dtype {v.dtype}")
    if v.ndim != 2 or v.shape[1] != 3:
        raise MeshError(f"vertices must have shape (n, 3), got {v.shape}")
    if len(v) == 0:
        raise MeshError("the mesh is empty: it has no vertices")
    v = np.array(v, dtype=np.float64, order="C", copy=True)  # never a view of the caller's array
    if not np.all(np.isfinite(v)):
        bad = int(np.count_nonzero(~np.isfinite(v).all(axis=1)))
        raise MeshError(
            f"{bad} vertices have NaN or infinite coordinates; remove or repair them first")
    if f.size == 0:
        raise MeshError("the mesh has no faces; curvature needs triangles")
    if f.ndim != 2 or f.shape[1] != 3:
        raise MeshError(f"faces must have shape (m, 3) (triangles), got {f.shape}")
    if np.issubdtype(f.dtype, np.bool_) or not (
            np.issubdtype(f.dtype, np.integer) or np.issubdtype(f.dtype, np.floating)):
        raise MeshError(f"faces must be integer vertex indices, got dtype {f.dtype}")
    if np.issubdtype(f.dtype, np.floating):
        if not np.all(np.isfinite(f)) or np.any(f != np.round(f)):
            raise MeshError("faces must be integer vertex indices, got non-integral values")
    f = np.array(f, dtype=np.intp, order="C", copy=True)
    lo, hi = int(f.min()), int(f.max())
    if lo < 0 or hi >= len(v):
        raise MeshError(
            f"face indices must lie in [0, {len(v) - 1}] for {len(v)} vertices; "
            f"found values from {lo} to {hi}")
    return v, f
