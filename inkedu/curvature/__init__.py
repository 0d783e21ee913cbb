r"""Curvatures and their derivatives on triangle meshes (Rusinkiewicz 2004).

Pass 2 of the paper needs, per vertex, the principal curvatures and
directions, the mean and Gaussian curvature, and per view the radial
curvature ``k_r`` and its derivative ``D_w k_r``.  This package computes
them exactly as trimesh2 2.12 (the library behind rtsc) does, in vectorised
float64 NumPy, and adds the curvature-derivative tensor no other Python
package offers.

The pipeline, one module per stage:

* :mod:`~inkedu.curvature.frames` — vertex normals (Max weights), corner /
  point areas (mixed Voronoi), per-vertex tangent frames;
* :mod:`~inkedu.curvature.tensor` — per-face second fundamental form by
  least squares, rotated into vertex frames, area-weighted, diagonalised;
* :mod:`~inkedu.curvature.derivative` — the same for the derivative tensor;
* :mod:`~inkedu.curvature.view` — per view ``n·v``, ``k_r``, ``D_w k_r`` and
  the suggestive-contour test (the CPU reference of the vertex shader);
* :mod:`~inkedu.curvature.feature` — rtsc's feature size, deterministic;
* :mod:`~inkedu.curvature.smooth` — optional 1-ring smoothing;
* :class:`Curvature` (in ``_result.py``) — the immutable result, with
  :meth:`~Curvature.per_view`, :meth:`~Curvature.smoothed` and
  :meth:`~Curvature.from_arrays` for curvature you already have.

Conventions
-----------
* Outward normals; curvature is positive where the surface bends away from
  the normal: a sphere of radius ``R`` has ``k_max = k_min = +1/R``.
* ``k_max >= k_min`` (by value, not magnitude — trimesh2 orders by
  magnitude).  ``dir_min = normal × dir_max``; the sign of ``dir_max`` is
  arbitrary, and on umbilics so is its direction.
* ``dcurv`` is the curvature-derivative tensor ``C`` in the ``(dir_max,
  dir_min)`` frame: ``C0 = ∂k_xx/∂x``, ``C1 = ∂k_xx/∂y``, ``C2 = ∂k_yy/∂x``,
  ``C3 = ∂k_yy/∂y`` (``x = dir_max``, ``y = dir_min``), so that
  ``C(w,w,w) = C0 w1³ + 3 C1 w1² w2 + 3 C2 w1 w2² + C3 w2³``.
* Arrays are float64 and read-only.

Fallbacks (never NaN or inf)
----------------------------
* A face whose fit is degenerate (zero area, collinear corners, a
  failed LDLᵀ pivot) contributes nothing, as in trimesh2.
* A vertex with no usable face (isolated, or only zero-area faces) has
  point area 0, curvatures 0 and ``dcurv`` 0; its normal is the
  Max-weighted normal if that is non-zero, else ``(0, 0, 1)``.
* Boundary and non-manifold vertices are treated like any other (the
  estimate just uses the faces that are there).
* ``feature_size``: see :mod:`~inkedu.curvature.feature` (positive always).
* Per-view special cases: see :mod:`~inkedu.curvature.view`.

References
----------
.. [1] S. Rusinkiewicz, "Estimating curvatures and their derivatives on
   triangle meshes", Proc. 3DPVT 2004.
.. [2] D. DeCarlo, A. Finkelstein, S. Rusinkiewicz, A. Santella,
   "Suggestive contours for conveying shape", SIGGRAPH 2003.
.. [3] trimesh2 2.12 (``TriMesh_curvature.cc``, ``TriMesh_normals.cc``,
   ``TriMesh_pointareas.cc``) and rtsc, S. Rusinkiewicz, Princeton.

Examples
--------
>>> import trimesh
>>> from inkedu import curvature
>>> sphere = trimesh.creation.icosphere(subdivisions=4, radius=2.0)
>>> curv = curvature.compute(sphere)
>>> round(float(curv.mean.mean()), 3)
0.5
>>> view = curv.per_view([0.0, 0.0, 10.0])
>>> view.kr.shape == (len(sphere.vertices),)
True
"""

from __future__ import annotations

import hashlib
import threading
from collections import OrderedDict

import numpy as np

from . import pipeline
from ._input import as_arrays
from ._result import Curvature, scale_length
from .feature import feature_size_rtsc
from .view import SUG_THRESH, PerView

__all__ = [
    "Curvature",
    "PerView",
    "compute",
    "clear_cache",
    "scale_length",
    "CACHE_SIZE",
    "SUG_THRESH",
]

#: how many results :func:`compute` keeps (least recently used are dropped)
CACHE_SIZE = 8
_CACHE: OrderedDict = OrderedDict()
_LOCK = threading.Lock()
_TRIMESH_KEY = "inkedu_curvature"


# ---------------------------------------------------------------- compute
def _key(v, f):
    h = hashlib.blake2b(digest_size=20)
    h.update(np.array(v.shape + f.shape, dtype=np.int64).tobytes())
    h.update(v.tobytes())
    h.update(f.tobytes())
    return h.hexdigest()


def _from_arrays(v, f, progress):
    r = pipeline.run(v, f, progress=progress)
    fs = feature_size_rtsc(r["k_max"], r["k_min"], v)
    return Curvature(
        vertices=v, faces=f, normals=r["normals"], point_areas=r["point_areas"],
        k_max=r["k_max"], k_min=r["k_min"], dir_max=r["dir_max"], dir_min=r["dir_min"],
        mean=0.5 * (r["k_max"] + r["k_min"]), gaussian=r["k_max"] * r["k_min"],
        dcurv=r["dcurv"], feature_size=fs, n_dropped_faces=r["n_dropped_faces"])


def compute(mesh, *, cache=True, progress=None):
    """Curvature, principal frames and derivative tensor of a triangle mesh.

    Rusinkiewicz's (2004) estimator exactly as trimesh2 2.12 implements it,
    in vectorised float64 NumPy.  The mesh's vertices and faces are used as
    given (no merging, no reordering).

    Parameters
    ----------
    mesh : trimesh.Trimesh or (vertices, faces)
        ``vertices (n, 3)`` finite numbers, ``faces (m, 3)`` integer
        indices into them; ``m >= 1``.
    cache : bool, default True
        Reuse the result for the same geometry: stored in a Trimesh's own
        cache (dropped by trimesh when the mesh changes, freed with the
        mesh) and in a small LRU of ``CACHE_SIZE`` results keyed by a hash
        of the vertex and face bytes.
    progress : bool or None
        Show a (notebook-aware) tqdm bar; ``None``: only for meshes above
        200 000 faces.

    Returns
    -------
    Curvature

    Raises
    ------
    inkedu.errors.MeshError
        Not a mesh, wrong shapes, no vertices or faces, NaN/inf
        coordinates, face indices out of range.

    See Also
    --------
    Curvature.per_view : ``n·v``, ``k_r``, ``D_w k_r`` for one camera.

    Examples
    --------
    >>> import numpy as np
    >>> from inkedu import curvature
    >>> v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    >>> c = curvature.compute((v, np.array([[0, 1, 2]])))
    >>> c.k_max.tolist(), c.k_min.tolist()
    ([0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    """
    tm_cache = getattr(mesh, "_cache", None) if cache else None
    if tm_cache is not None:
        try:
            if _TRIMESH_KEY in tm_cache:
                hit = tm_cache[_TRIMESH_KEY]
                if isinstance(hit, Curvature):
                    return hit
        except Exception:  # not trimesh's Cache after all
            tm_cache = None
    v, f = as_arrays(mesh)
    key = _key(v, f) if cache else None
    if cache:
        with _LOCK:
            hit = _CACHE.get(key)
            if hit is not None:
                _CACHE.move_to_end(key)
    if not cache or hit is None:
        hit = _from_arrays(v, f, progress)
        if cache:
            with _LOCK:
                _CACHE[key] = hit
                _CACHE.move_to_end(key)
                while len(_CACHE) > CACHE_SIZE:
                    _CACHE.popitem(last=False)
    if tm_cache is not None:
        try:
            tm_cache[_TRIMESH_KEY] = hit
        except Exception:
            pass
    return hit


def clear_cache():
    """Forget every result :func:`compute` has kept in its LRU."""
    with _LOCK:
        _CACHE.clear()
