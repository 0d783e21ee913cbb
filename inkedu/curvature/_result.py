"""The :class:`Curvature` record: per-vertex curvature of one mesh, immutable."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import MeshError, ParameterError
from .view import NDOTV_EPS, SUG_THRESH, PerView
from .view import per_view as _per_view

__all__ = ["Curvature", "scale_length"]

_ALIASES = {"k_max": "max", "k_min": "min", "kmax": "max", "kmin": "min",
            "mean_curvature": "mean", "gauss": "gaussian"}
_FIELD_POWER = {"k_max": 1, "k_min": 1, "mean": 1, "gaussian": 2}


def _readonly(a):
    a = np.ascontiguousarray(a)
    a.flags.writeable = False
    return a


def scale_length(positions) -> float:
    """The length ``R`` that makes curvature scale-free: half the bounding-box diagonal.

    Curvature has units 1/length, ``D_w k_r`` and Gaussian curvature
    1/length²; multiplying by ``R`` (``R²``) gives numbers that are the same
    for the same shape at any size (a sphere has ``k R = 1``).  This is the
    length the renderer, :meth:`Curvature.value` and
    :meth:`PerView.scale_free` use.

    Parameters
    ----------
    positions : (n, 3) float

    Returns
    -------
    float
        Positive (at least the smallest positive normal float64).
    """
    p = np.asarray(positions, dtype=np.float64)
    half = 0.5 * p.max(axis=0) - 0.5 * p.min(axis=0)  # == span / 2 exactly, and cannot overflow
    with np.errstate(over="ignore", under="ignore"):
        r = float(np.linalg.norm(half))
    if np.isfinite(r) and r > 1e-150:
        return r
    m = float(np.max(half))  # the plain norm over- or underflows: scale first
    if m == 0.0:
        return float(np.finfo(np.float64).tiny)
    return m * float(np.linalg.norm(half / m))


@dataclass(frozen=True, eq=False)
class Curvature:
    """Per-vertex curvature of a triangle mesh (immutable).

    Build it with :func:`inkedu.curvature.compute`, or from arrays you already
    have (reference data, another estimator) with :meth:`from_arrays`.  All
    arrays are float64, read-only, and indexed like the mesh's vertices.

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
        (see :mod:`inkedu.curvature`).
    feature_size : float
        rtsc's feature size (a length; :mod:`inkedu.curvature.feature`), used
        by the suggestive-contour threshold.
    n_dropped_faces : int
        Faces whose fit was degenerate and contributed nothing.
    smoothing : int
        How many 1-ring smoothing iterations produced it (:meth:`smoothed`).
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
    smoothing: int = 0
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
                f"feature_size={self.feature_size:.6g}, smoothing={self.smoothing})")

    @property
    def length(self) -> float:
        """``R``, the length that makes values scale-free (:func:`scale_length`)."""
        r = self._aux.get("length")
        if r is None:
            r = self._aux["length"] = scale_length(self.vertices)
        return r

    def soa(self) -> dict:
        """Contiguous per-vertex component arrays, the input of :func:`inkedu.curvature.view.per_view`.

        Keys ``px py pz nx ny nz xx xy xz yx yy yz k1 k2 c0 c1 c2 c3`` (position,
        normal, dir_max, dir_min, k_max, k_min, dcurv), each ``(n,)`` float64,
        read-only, built once.
        """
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
    def per_view(self, camera, sug_thresh=SUG_THRESH, smooth=0):
        """View-dependent fields for a camera.

        Parameters
        ----------
        camera : inkedu.Camera or (3,) float
            A camera, or the eye position in mesh coordinates.
        sug_thresh : float, default 0.01
            rtsc's suggestive-contour threshold; the test subtracts
            ``sug_thresh / feature_size²``.
        smooth : int, default 0
            1-ring smoothing iterations applied to ``kr`` and ``dwkr``
            (rtsc's optional per-view smoothing; see
            :mod:`inkedu.curvature.smooth`) before ``sc_test`` is formed.
            The renderer does not use it (it smooths the tensors once per
            mesh instead, :meth:`smoothed`).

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
        position = getattr(camera, "position", camera)
        pv = _per_view(self.soa(), position, self.feature_size, sug_thresh, length=self.length)
        if isinstance(smooth, bool) or not isinstance(smooth, (int, np.integer)) or smooth < 0:
            raise ParameterError(f"smooth must be a whole number >= 0, got {smooth!r}")
        smooth = int(smooth)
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
        nd = pv.ndotv
        nv_safe = np.where(nd < 0.0, np.minimum(nd, -NDOTV_EPS), np.maximum(nd, NDOTV_EPS))
        sc = dwkr / nv_safe - pv.sug_thresh / self.feature_size**2
        return PerView(pv.camera_position, pv.ndotv, _readonly(kr), _readonly(dwkr),
                       _readonly(sc), pv.sin2theta, pv.feature_size, pv.sug_thresh, pv.length)

    # ----------------------------------------------------------- scalars
    def scale_free(self, name):
        """A curvature field made dimensionless with :attr:`length` ``R``.

        Parameters
        ----------
        name : {"k_max", "k_min", "mean", "gaussian"}
            Curvatures (1/length) are multiplied by ``R``, the Gaussian
            curvature (1/length²) by ``R²``.

        Returns
        -------
        (n,) float
        """
        p = _FIELD_POWER.get(name)
        if p is None:
            raise ParameterError(
                f"unknown curvature field {name!r}; use 'k_max', 'k_min', 'mean' or 'gaussian'")
        return getattr(self, name) * self.length ** p

    def value(self, mode, scale_free=True):
        """The per-vertex scalar pass 2 maps in a view-independent mode.

        Parameters
        ----------
        mode : {"mean", "gaussian", "max", "min"}
            The paper's §3 modes (``"k_max"``/``"k_min"`` are accepted too);
            what each mode reads is in :data:`inkedu.modes.REGISTRY`.
        scale_free : bool, default True
            Multiply by ``R`` (``R²`` for ``"gaussian"``, see :attr:`length`)
            as the renderer does, so one set of ramp parameters suits any mesh.

        Returns
        -------
        (n,) float
        """
        from .. import modes

        name = _ALIASES.get(mode, mode)
        m = modes.REGISTRY.get(name) if isinstance(name, str) else None
        if m is None or m.value not in _FIELD_POWER:
            fixed = [n for n, mm in modes.REGISTRY.items() if mm.value in _FIELD_POWER]
            extra = " (radial is view-dependent: use per_view(camera).dwkr)" if name == "radial" else ""
            raise ParameterError(f"unknown curvature mode {mode!r}{extra}; use one of {', '.join(fixed)}")
        return self.scale_free(m.value) if scale_free else getattr(self, m.value)

    # ----------------------------------------------------------- smoothing
    def smoothed(self, iterations=1, progress=None):
        """A new :class:`Curvature` with 1-ring smoothed tensors.

        Curvature and derivative tensors are averaged over the 1-ring
        (area and normal weighted, as rtsc's ``diffuse_curv`` /
        ``diffuse_dcurv``), ``iterations`` times, then re-diagonalised;
        normals, areas and the feature size are kept.  Results are cached
        on this object, so the renderer smooths each mesh once.

        Parameters
        ----------
        iterations : int, default 1
        progress : bool or None
            A progress bar (None: only for big meshes; silenced by the
            command line's ``-q``).

        Returns
        -------
        Curvature
        """
        if isinstance(iterations, bool) or not isinstance(iterations, (int, np.integer)) or iterations < 0:
            raise ParameterError(f"iterations must be a whole number >= 0, got {iterations!r}")
        iterations = int(iterations)
        if iterations == 0:
            return self
        cache = self._aux.setdefault("smoothed", {})
        hit = cache.get(iterations)
        if hit is not None:
            return hit
        from .smooth import smooth_tensors

        tensors = smooth_tensors(
            self.normals, self.point_areas, self.dir_max, self.dir_min,
            self.k_max, self.k_min, self.dcurv, self._edges(), iterations, progress=progress)
        out = cache[iterations] = self._with_tensors(tensors, self.smoothing + iterations)
        return out

    def diffused(self, sigma, progress=None):
        """A new :class:`Curvature` after rtsc's Gaussian smoothing of radius ``sigma``.

        rtsc's ``diffuse_curv`` and ``diffuse_dcurv``: every vertex's tensors
        become the average over the vertices within ``2.5 sigma``, weighted by
        point area, normal agreement and rtsc's Gaussian of the distance
        (:func:`inkedu.curvature.smooth.gaussian_tensors`); then
        re-diagonalised.  rtsc starts at ``sigma = 0.5 * feature_size``.
        Results are cached on this object.

        Parameters
        ----------
        sigma : float
            A length (mesh units); 0 returns this object.
        progress : bool or None

        Returns
        -------
        Curvature
        """
        try:
            sigma = float(sigma)
        except (TypeError, ValueError):
            raise ParameterError(f"sigma must be a length >= 0, got {sigma!r}") from None
        if not (np.isfinite(sigma) and sigma >= 0.0):
            raise ParameterError(f"sigma must be a length >= 0, got {sigma!r}")
        if sigma == 0.0:
            return self
        cache = self._aux.setdefault("diffused", {})
        hit = cache.get(sigma)
        if hit is not None:
            return hit
        from .smooth import gaussian_tensors

        tensors = gaussian_tensors(
            self.vertices, self.normals, self.point_areas, self.dir_max, self.dir_min,
            self.k_max, self.k_min, self.dcurv, sigma, progress=progress)
        out = cache[sigma] = self._with_tensors(tensors, self.smoothing)
        return out

    def _with_tensors(self, tensors, smoothing: int) -> Curvature:
        """The same mesh with new ``(dir_max, dir_min, k_max, k_min, dcurv)``; what only the mesh decides is shared."""
        dmax, dmin, kmax, kmin, dc = tensors
        out = Curvature(
            vertices=self.vertices, faces=self.faces, normals=self.normals,
            point_areas=self.point_areas, k_max=kmax, k_min=kmin,
            dir_max=dmax, dir_min=dmin, mean=0.5 * (kmax + kmin), gaussian=kmax * kmin,
            dcurv=dc, feature_size=self.feature_size, n_dropped_faces=self.n_dropped_faces,
            smoothing=smoothing)
        out._aux["length"] = self.length
        if "edges" in self._aux:
            out._aux["edges"] = self._aux["edges"]
        return out

    def for_style(self, style):
        """The curvature a style draws with: rtsc's Gaussian (``smooth_radius``), then 1-ring (``smooth``).

        Parameters
        ----------
        style : inkedu.InkStyle

        Returns
        -------
        Curvature
        """
        c = self.diffused(style.smooth_radius * self.feature_size) if style.smooth_radius > 0 else self
        return c.smoothed(style.smooth)

    # ----------------------------------------------------------- construction
    @classmethod
    def from_arrays(cls, vertices, faces, normals, k_max, k_min, dir_max, dcurv, feature_size,
                    point_areas=None, dir_min=None):
        """A :class:`Curvature` from arrays you already have.

        For reference data (``shared/oracle``), another estimator's output, or
        hand-made fields in a test.  Where ``k_max < k_min`` at a vertex the
        two are swapped with their frame turned by 90° (``dir_max → dir_min``,
        ``dir_min → -dir_max``) and the derivative tensor re-expressed, so the
        result keeps the convention ``k_max >= k_min``.

        Parameters
        ----------
        vertices : (n, 3) float
        faces : (m, 3) int
        normals, dir_max : (n, 3) float
        k_max, k_min : (n,) float
        dcurv : (n, 4) float
            ``C0..C3`` in the (dir_max, dir_min) frame.
        feature_size : float > 0
        point_areas : (n,) float, optional
            Default: a third of the area of the faces around each vertex.
        dir_min : (n, 3) float, optional
            Default ``normals × dir_max``.

        Returns
        -------
        Curvature

        Raises
        ------
        MeshError
            Wrong shapes, NaN or inf.
        """
        from ._input import as_arrays

        v, f = as_arrays((vertices, faces))
        n = len(v)

        def arr(name, a, tail):
            try:
                a = np.array(a, dtype=np.float64)
            except (TypeError, ValueError):
                raise MeshError(f"{name} must be numbers of shape (n{''.join(', ' + str(t) for t in tail)})") from None
            if a.shape != (n, *tail):
                raise MeshError(f"{name} has shape {a.shape}; expected {(n, *tail)} for {n} vertices")
            if not np.all(np.isfinite(a)):
                raise MeshError(f"{name} has NaN or infinite values")
            return a

        nrm = arr("normals", normals, (3,))
        k1, k2 = arr("k_max", k_max, ()), arr("k_min", k_min, ())
        d1 = arr("dir_max", dir_max, (3,))
        d2 = np.cross(nrm, d1) if dir_min is None else arr("dir_min", dir_min, (3,))
        C = arr("dcurv", dcurv, (4,))
        swap = k1 < k2
        if swap.any():
            d1, d2 = np.where(swap[:, None], d2, d1), np.where(swap[:, None], -d1, d2)
            Cs = np.stack([C[:, 3], -C[:, 2], C[:, 1], -C[:, 0]], axis=1)
            C = np.where(swap[:, None], Cs, C)
            k1, k2 = np.maximum(k1, k2), np.minimum(k1, k2)
        fs = float(feature_size)
        if not (np.isfinite(fs) and fs > 0):
            raise MeshError(f"feature_size must be a positive length, got {feature_size!r}")
        if point_areas is None:
            tri = v[f]
            area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
            pa = np.bincount(f.ravel(), weights=np.repeat(area / 3.0, 3), minlength=n)
        else:
            pa = arr("point_areas", point_areas, ())
        return cls(vertices=v, faces=f, normals=nrm, point_areas=pa, k_max=k1, k_min=k2,
                   dir_max=d1, dir_min=d2, mean=0.5 * (k1 + k2), gaussian=k1 * k2, dcurv=C,
                   feature_size=fs)

    @classmethod
    def from_trimesh2(cls, source):
        """Reference curvature written by trimesh2 (a ``shared/oracle/*.npz`` file).

        trimesh2 orders ``k1, k2`` by magnitude and stores ``dcurv`` in the
        (pdir1, pdir2) frame; :meth:`from_arrays` reorders them by value.

        Parameters
        ----------
        source : path or numpy NpzFile

        Returns
        -------
        Curvature
        """
        d = np.load(source) if not hasattr(source, "files") else source
        return cls.from_arrays(d["positions"], d["faces"], d["normals"], d["k1"], d["k2"], d["pdir1"],
                               d["dcurv"], float(d["feature_size_rtsc"]), point_areas=d["pointareas"],
                               dir_min=d["pdir2"])
