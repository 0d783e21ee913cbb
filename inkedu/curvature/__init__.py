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
* :mod:`~inkedu.curvature.smooth` — optional 1-ring smoothing.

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
from dataclasses import dataclass, field

import numpy as np

from ..errors import ParameterError
from . import pipeline
from ._input import as_arrays
from .feature import feature_size_rtsc
from .view import SUG_THRESH, PerView
from .view import per_view as _per_view

__all__ = [
    "Curvature",
    "PerView",
    "compute",
    "clear_cache",
    "CACHE_SIZE",
    "MODES",
    "SUG_THRESH",
]

#: mode names accepted by :meth:`Curvature.value`
MODES = ("mean", "gaussian", "max", "min")
_ALIASES = {"k_max": "max", "k_min": "min", "kmax": "max", "kmin": "min",
            "mean_curvature": "mean", "gauss": "gaussian"}

#: how many results :func:`compute` keeps (least recently used are dropped)
CACHE_SIZE = 8
_CACHE: OrderedDict = OrderedDict()
_LOCK = threading.Lock()
_TRIMESH_KEY = "inkedu_curvature"


def _readonly(a):
    a = np.ascontiguousarray(a)
    a.flags.writeable = False
    return a


@dataclass(frozen=True, eq=False)
class Curvature:
    """Per-vertex curvature of a triangle mesh (immutable).

    Build it with :func:`compute`.  All arrays are float64, read-only, and
    indexed like the mesh's vertices.

    Attributes
    ----------
    vertices : (n, 3) float
        The positions it was computed from.
    faces : (m, 3) int
        The triangles it was computed from.
    normals : (n, 3) float
        Unit vertex normals (Max weights).
    point_areas : (n,) float
        Mixed Voronoi area per vertex.
    k_max, k_min : (n,) float
        Principal curvatures, ``k_max >= k_min``; sphere of radius R: +1/R.
    dir_max, dir_min : (n, 3) float
        Unit principal directions; ``dir_min = normal × dir_max``.
    mean : (n,) float
        ``(k_max + k_min) / 2``.
    gaussian : (n,) float
        ``k_max * k_min``.
    dcurv : (n, 4) float
        Curvature-derivative tensor in the ``(dir_max, dir_min)`` frame
        (see the package docstring).
    feature_size : float
        rtsc's feature size (a length; :mod:`inkedu.curvature.feature`).
    n_dropped_faces : int
        Faces whose fit was degenerate and contributed nothing.
    """

    vertices: np.ndarray
    faces: np.ndarray
    normals: np.ndarray
    point_areas: np.ndarray
    k_max: np.ndarray
    k_min: np.ndarray
    dir_max: np.ndarray
    dir_min: np.ndarray
    mean: np.ndarray
    gaussian: np.ndarray
    dcurv: np.ndarray
    feature_size: float
    n_dropped_faces: int = 0
    _aux: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self):
        for name in ("vertices", "faces", "normals", "point_areas", "k_max", "k_min",
                     "dir_max", "dir_min", "mean", "gaussian", "dcurv"):
            object.__setattr__(self, name, _readonly(getattr(self, name)))

    # ----------------------------------------------------------- basics
    def __len__(self):
        return len(self.k_max)

    def __repr__(self):
        return (f"Curvature(n_vertices={len(self)}, n_faces={len(self.faces)}, "
                f"feature_size={self.feature_size:.6g})")

    def _soa(self):
        """Contiguous component arrays for :func:`inkedu.curvature.view.per_view`."""
        soa = self._aux.get("soa")
        if soa is None:
            c = np.ascontiguousarray
            soa = {}
            for key, arr in (("p", self.vertices), ("n", self.normals),
                             ("x", self.dir_max), ("y", self.dir_min)):
                for i, ax in enumerate("xyz"):
                    soa[key + ax] = c(arr[:, i])
            soa["k1"], soa["k2"] = self.k_max, self.k_min
            for i in range(4):
                soa[f"c{i}"] = c(self.dcurv[:, i])
            self._aux["soa"] = soa
        return soa

    def _edges(self):
        from .smooth import ring_edges

        e = self._aux.get("edges")
        if e is None:
            e = self._aux["edges"] = ring_edges(self.faces, len(self))
        return e

    # ----------------------------------------------------------- per view
    def per_view(self, camera_position, sug_thresh=SUG_THRESH, smooth=0):
        """View-dependent fields for a camera position.

        Parameters
        ----------
        camera_position : (3,) float
            The eye, in mesh coordinates.
        sug_thresh : float, default 0.01
            rtsc's suggestive-contour threshold; the test subtracts
            ``sug_thresh / feature_size²``.
        smooth : int, default 0
            1-ring smoothing iterations applied to ``kr`` and ``dwkr``
            (rtsc's optional smoothing; see :mod:`inkedu.curvature.smooth`)
            before ``sc_test`` is formed.  Off by default.

        Returns
        -------
        PerView
            ``ndotv``, ``kr``, ``dwkr``, ``sc_test``, ``sin2theta``, each
            ``(n,)`` float64.  The formulas and what degenerate views give
            are in :mod:`inkedu.curvature.view`.

        Examples
        --------
        >>> import trimesh
        >>> from inkedu import curvature
        >>> curv = curvature.compute(trimesh.creation.icosphere(3))
        >>> v = curv.per_view((0, 0, 5))
        >>> bool(abs(v.kr - 1.0).max() < 0.05)
        True
        """
        pv = _per_view(self._soa(), camera_position, self.feature_size, sug_thresh)
        smooth = int(smooth)
        if smooth < 0:
            raise ParameterError("smooth must be >= 0")
        if smooth == 0:
            return pv
        S = self._aux.get("smoother")
        if S is None:
            from .smooth import scalar_smoother

            S = self._aux["smoother"] = scalar_smoother(self.normals, self.point_areas,
                                                        self._edges())
        kr, dwkr = np.array(pv.kr), np.array(pv.dwkr)
        for _ in range(smooth):
            kr, dwkr = S @ kr, S @ dwkr
        from .view import NDOTV_EPS

        nd = pv.ndotv
        nv_safe = np.where(nd < 0.0, np.minimum(nd, -NDOTV_EPS), np.maximum(nd, NDOTV_EPS))
        sc = dwkr / nv_safe - pv.sug_thresh / self.feature_size**2
        return PerView(pv.camera_position, pv.ndotv, _readonly(kr), _readonly(dwkr),
                       _readonly(sc), pv.sin2theta, pv.feature_size, pv.sug_thresh)

    # ----------------------------------------------------------- scalars
    def scale_free(self, name):
        """A curvature field made dimensionless with the feature size.

        Parameters
        ----------
        name : {"k_max", "k_min", "mean", "gaussian"}
            Curvatures (1/length) are multiplied by ``feature_size``, the
            Gaussian curvature (1/length²) by ``feature_size²``.

        Returns
        -------
        (n,) float
        """
        fs = self.feature_size
        if name in ("k_max", "k_min", "mean"):
            return getattr(self, name) * fs
        if name == "gaussian":
            return self.gaussian * (fs * fs)
        raise ParameterError(
            f"unknown curvature field {name!r}; use 'k_max', 'k_min', 'mean' or 'gaussian'")

    def value(self, mode, scale_free=True):
        """The per-vertex scalar for a view-independent rendering mode.

        Parameters
        ----------
        mode : {"mean", "gaussian", "max", "min"}
            The paper's §3 modes (``"k_max"``/``"k_min"`` are accepted too).
        scale_free : bool, default True
            Multiply by ``feature_size`` (``feature_size²`` for
            ``"gaussian"``) so that one set of ramp parameters suits any mesh.

        Returns
        -------
        (n,) float
        """
        m = _ALIASES.get(mode, mode)
        field_name = {"mean": "mean", "gaussian": "gaussian", "max": "k_max", "min": "k_min"}.get(m)
        if field_name is None:
            raise ParameterError(f"unknown curvature mode {mode!r}; use one of {MODES}")
        return self.scale_free(field_name) if scale_free else getattr(self, field_name)

    # ----------------------------------------------------------- smoothing
    def smoothed(self, iterations=1):
        """A new :class:`Curvature` with 1-ring smoothed tensors.

        Curvature and derivative tensors are averaged over the 1-ring
        (area and normal weighted, as rtsc's ``diffuse_curv`` /
        ``diffuse_dcurv``), ``iterations`` times, then re-diagonalised;
        normals, areas and the feature size are kept.

        Parameters
        ----------
        iterations : int, default 1

        Returns
        -------
        Curvature
        """
        iterations = int(iterations)
        if iterations < 0:
            raise ParameterError("iterations must be >= 0")
        if iterations == 0:
            return self
        from .smooth import smooth_tensors

        dmax, dmin, kmax, kmin, dc = smooth_tensors(
            self.normals, self.point_areas, self.dir_max, self.dir_min,
            self.k_max, self.k_min, self.dcurv, self._edges(), iterations)
        return Curvature(
            vertices=self.vertices, faces=self.faces, normals=self.normals,
            point_areas=self.point_areas, k_max=kmax, k_min=kmin,
            dir_max=dmax, dir_min=dmin, mean=0.5 * (kmax + kmin), gaussian=kmax * kmin,
            dcurv=dc, feature_size=self.feature_size, n_dropped_faces=self.n_dropped_faces)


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
