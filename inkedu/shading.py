"""The numbers between curvature and ink: Eq. (1), per-view terms, value → texture coordinate.

This module is the NumPy reference of everything the ink shaders compute, so
each formula has one readable source that the GLSL is tested against:

* :func:`toon_intensity` — the paper's Eq. (1),
  ``C_i = a_g a_m + a_l a_m + max(L·n, 0) d_l d_m``.
* :func:`per_view` — rtsc's per-view quantities from per-vertex normals,
  principal directions and curvatures and the derivative tensor: ``n·v``,
  the radial curvature ``k_r``, its derivative ``D_w k_r`` and the suggestive
  contour test (formulas in ``shared/oracle/README.md``).  The vertex shader
  ``shaders/ink.vert`` implements exactly these lines.
* :func:`map_value` — pass 2's texture coordinate
  ``t = clamp(offset + gain · value)`` on a **scale-free** value, with a dead
  zone (weak values leave the paper white) and a fade (weak features pale
  gradually instead of popping).
* :func:`auto_gain` — a gain from a robust percentile, so that the strongest
  few per cent of a mesh's features reach the ink band whatever the mesh.
* :func:`smooth_fields` — optional 1-ring smoothing of the curvature tensor
  and of the derivative tensor (hence of ``k_r`` and ``D_w k_r``), done once
  per mesh, which turns the speckle of noisy scans into strokes.

Scale-free values
-----------------
Curvature has units 1/length, ``D_w k_r`` and Gaussian curvature
1/length².  Multiplying by the mesh's bounding-sphere radius ``R`` (to the
matching power, :data:`VALUE_POWER`) makes the numbers the same for the same
shape at any size: a sphere has ``k R = 1`` everywhere.

Examples
--------
>>> import numpy as np
>>> from inkedu.shading import toon_intensity, map_value
>>> float(toon_intensity(1.0, a_g=0.1, a_l=0.0, d_l=1.0, a_m=1.0, d_m=0.9))
1.0
>>> map_value(np.array([0.0, -0.5, -2.0]), gain=1.0, offset=1.0, dead_zone=0.1, fade=0.0).tolist()
[1.0, 0.5, 0.0]
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import MeshError

__all__ = [
    "SUG_THRESH",
    "VALUE_POWER",
    "MODE_DEFAULTS",
    "PerView",
    "CurvatureFields",
    "toon_intensity",
    "per_view",
    "map_value",
    "auto_gain",
    "scale_length",
    "smooth_fields",
    "fields_from_curvature",
    "fields_from_oracle",
    "vertex_adjacency",
]

#: rtsc's suggestive-contour threshold (``sug_thresh``); the test is
#: ``D_w k_r / (n·v) > SUG_THRESH / feature_size²``.
SUG_THRESH = 0.01

#: Power of length that makes each pass-2 value scale-free.
VALUE_POWER = {"radial": 2, "mean": 1, "gaussian": 2, "max": 1, "min": 1}

#: Per-mode defaults of the pass-2 mapping ``t = clamp(offset + gain·value)``.
#:
#: ``sign`` picks which side of the value is inked: +1 inks positive values,
#: -1 negative ones (the automatic gain is ``-sign / P``, ``P`` a robust
#: percentile of the inked side's magnitude, so that ``t = 1 - |value|/P`` on
#: the inked side and paper on the other):
#:
#: - radial: ink where ``D_w k_r`` is **positive**: the surface is about to
#:   turn away from the viewer, where suggestive contours live (DeCarlo 2003);
#: - mean: ink the concave side (``H < 0``): valleys and creases;
#: - gaussian: ink saddles (``K < 0``): necks, folds, where shapes meet;
#: - max: ink strongly convex ridges (large ``k_max``);
#: - min: ink valleys (very negative ``k_min``).
#:
#: ``percentile`` is the robust percentile (of the inked side's magnitude) that
#: maps to solid ink. Curvature of real scans is heavy-tailed (a few noisy
#: vertices carry huge values), so a high percentile would ink only specks;
#: 60–92 reaches the real features. It was chosen with ``bench/look.py``; ``dead_zone``, ``fade`` are in units of the normalised value
#: ``|gain·value|`` (see :func:`map_value`); ``floor`` is the least scale-free
#: magnitude ``P`` may take, so that a uniformly curved shape (a sphere, k R = 1)
#: does not count as a feature; ``contrast`` makes ``P`` at least that many
#: times the median inked magnitude, so a surface whose curvature hardly varies
#: (a torus tube in "max" mode) is not a feature either (see :func:`auto_gain`).
MODE_DEFAULTS = {
    "radial": dict(sign=+1.0, percentile=60.0, dead_zone=0.35, fade=0.5, floor=4.0, contrast=0.0),
    "mean": dict(sign=-1.0, percentile=80.0, dead_zone=0.30, fade=0.5, floor=3.0, contrast=2.0),
    "gaussian": dict(sign=-1.0, percentile=80.0, dead_zone=0.30, fade=0.5, floor=9.0, contrast=2.0),
    "max": dict(sign=+1.0, percentile=92.0, dead_zone=0.30, fade=0.5, floor=3.0, contrast=2.0),
    "min": dict(sign=-1.0, percentile=80.0, dead_zone=0.30, fade=0.5, floor=3.0, contrast=2.0),
}


@dataclass(frozen=True)
class PerView:
    """Per-vertex view-dependent quantities for one camera position.

    Attributes
    ----------
    ndotv : (n,) float
        ``n · v``, v the unit vector from the vertex toward the camera (the
        paper's ``L·n`` with the light at the eye).
    kr : (n,) float
        Radial curvature ``(k_max u² + k_min s²) / (u² + s²)`` (paper's Eq. (2)).
    dwkr : (n,) float
        ``D_w k_r = C(w,w,w)/(u²+s²) − 2 (n·v) tr²`` (rtsc's normalisation).
    sc_test : (n,) float
        ``D_w k_r / (n·v) − sug_thresh / feature_size²``; suggestive contours
        are zero crossings of ``kr`` where this is positive.
    """

    ndotv: np.ndarray
    kr: np.ndarray
    dwkr: np.ndarray
    sc_test: np.ndarray


@dataclass
class CurvatureFields:
    """What the renderer uploads per vertex (a light stand-in for ``curvature.Curvature``).

    Attributes
    ----------
    normals, dir_max, dir_min : (n, 3) float
        Unit normal and principal directions, ``dir_min = normal × dir_max``.
    k_max, k_min : (n,) float
        Principal curvatures, ``k_max >= k_min``, sphere of radius R → +1/R.
    dcurv : (n, 4) float
        Derivative tensor (C0, C1, C2, C3) in the (dir_max, dir_min) frame.
    feature_size : float
        rtsc's feature size (a length), for the suggestive-contour threshold.
    """

    normals: np.ndarray
    dir_max: np.ndarray
    dir_min: np.ndarray
    k_max: np.ndarray
    k_min: np.ndarray
    dcurv: np.ndarray
    feature_size: float
    point_areas: np.ndarray | None = None
    extra: dict = field(default_factory=dict)

    @property
    def mean(self) -> np.ndarray:
        return 0.5 * (self.k_max + self.k_min)

    @property
    def gaussian(self) -> np.ndarray:
        return self.k_max * self.k_min

    def per_view(self, camera_position, positions) -> PerView:
        """:func:`per_view` on these fields (positions are needed for v)."""
        return per_view(positions, self.normals, self.dir_max, self.dir_min, self.k_max,
                        self.k_min, self.dcurv, self.feature_size, camera_position)


# --------------------------------------------------------------------------------------
# Eq. (1)
# --------------------------------------------------------------------------------------

def toon_intensity(ndotl, a_g=0.1, a_l=0.0, d_l=1.0, a_m=1.0, d_m=0.9):
    """The paper's Eq. (1): ``C = a_g a_m + a_l a_m + max(L·n, 0) d_l d_m``.

    Parameters
    ----------
    ndotl : array_like
        ``L·n`` per vertex (cosine between the unit light vector and normal).
    a_g : float
        Global ambient coefficient.
    a_l, d_l : float
        Ambient and diffuse coefficients of the light.
    a_m, d_m : float
        Ambient and diffuse coefficients of the material.

    Returns
    -------
    ndarray
        ``C``, clamped to [0, 1]: the toon ramp's texture coordinate.
    """
    ndotl = np.asarray(ndotl, dtype=float)
    c = a_g * a_m + a_l * a_m + np.maximum(ndotl, 0.0) * d_l * d_m
    return np.clip(c, 0.0, 1.0)


# --------------------------------------------------------------------------------------
# per-view terms (rtsc compute_perview) — mirrored line by line in ink.vert
# --------------------------------------------------------------------------------------

_EPS_W2 = 1e-12
_EPS_NDOTV = 1e-6


def per_view(positions, normals, dir_max, dir_min, k_max, k_min, dcurv, feature_size,
             camera_position, sug_thresh: float = SUG_THRESH) -> PerView:
    """rtsc's per-view quantities for every vertex (the CPU reference of ``ink.vert``).

    Parameters
    ----------
    positions, normals, dir_max, dir_min : (n, 3) float
    k_max, k_min : (n,) float
    dcurv : (n, 4) float
        ``C0..C3`` in the (dir_max, dir_min) frame.
    feature_size : float
    camera_position : (3,) float
    sug_thresh : float

    Returns
    -------
    PerView
        With ``u = v·dir_max``, ``s = v·dir_min``, ``w2 = u² + s²``:
        ``kr = (k_max u² + k_min s²)/w2``,
        ``C(w,w,w) = u²(u C0 + 3 s C1) + s²(3 u C2 + s C3)``,
        ``tr = (k_min − k_max) u s / w2``,
        ``dwkr = C(w,w,w)/w2 − 2 ndotv tr²``,
        ``sc_test = dwkr/ndotv − sug_thresh/feature_size²``.
        Where ``w2 <= 1e-12`` (view along the normal, ``w`` undefined)
        ``kr`` is the mean curvature and ``dwkr`` is 0, as in
        :mod:`inkedu.curvature.view`; ``ndotv`` in the division is kept at
        least 1e-6 in magnitude. No NaN is produced from finite input.

    References
    ----------
    DeCarlo et al., Suggestive Contours for Conveying Shape, SIGGRAPH 2003;
    Rusinkiewicz, Estimating Curvatures and Their Derivatives on Triangle
    Meshes, 3DPVT 2004 (rtsc's ``compute_perview``).
    """
    p = np.asarray(positions, dtype=np.float64)
    v = np.asarray(camera_position, dtype=np.float64)[None, :] - p
    v /= np.maximum(np.linalg.norm(v, axis=1, keepdims=True), 1e-30)
    n = np.asarray(normals, dtype=np.float64)
    ndotv = np.einsum("ij,ij->i", n, v)
    u = np.einsum("ij,ij->i", np.asarray(dir_max, dtype=np.float64), v)
    s = np.einsum("ij,ij->i", np.asarray(dir_min, dtype=np.float64), v)
    k1 = np.asarray(k_max, dtype=np.float64)
    k2 = np.asarray(k_min, dtype=np.float64)
    C = np.asarray(dcurv, dtype=np.float64)
    u2, s2 = u * u, s * s
    w2raw = u2 + s2
    ok = w2raw > _EPS_W2
    w2 = np.where(ok, w2raw, 1.0)
    kr = np.where(ok, (k1 * u2 + k2 * s2) / w2, 0.5 * (k1 + k2))
    cwww = u2 * (u * C[:, 0] + 3.0 * s * C[:, 1]) + s2 * (3.0 * u * C[:, 2] + s * C[:, 3])
    tr = (k2 - k1) * u * s / w2
    dwkr = np.where(ok, cwww / w2 - 2.0 * ndotv * tr * tr, 0.0)
    nv = np.where(ndotv >= 0, np.maximum(ndotv, _EPS_NDOTV), np.minimum(ndotv, -_EPS_NDOTV))
    fs = float(feature_size)
    sc = dwkr / nv - sug_thresh / (fs * fs)
    return PerView(ndotv=ndotv, kr=kr, dwkr=dwkr, sc_test=sc)


# --------------------------------------------------------------------------------------
# value → texture coordinate
# --------------------------------------------------------------------------------------

def map_value(value, gain: float, offset: float = 1.0, dead_zone: float = 0.0,
              fade: float = 0.0) -> np.ndarray:
    """Pass 2's vertical texture coordinate from a scale-free value.

    ``x = gain · value``; ``t = clamp(offset + x, 0, 1)``; then, with
    ``a = |x|`` (how strong the feature is, in ramp units):

    * ``a <= dead_zone`` → ``t = 1`` (paper): weak values leave no ink;
    * between ``dead_zone`` and ``dead_zone + fade`` the ink fades in
      (``t = mix(1, t, smoothstep(dead_zone, dead_zone + fade, a))``);
    * above, ``t`` as mapped.

    With the defaults ``offset = 1`` and a negative ``x`` on the inked side,
    ``x = -1`` reaches ``t = 0`` (solid ink) and ``x >= 0`` stays paper.

    Parameters
    ----------
    value : array_like
        Scale-free value per vertex.
    gain, offset : float
    dead_zone, fade : float >= 0
        In units of ``|gain · value|``.

    Returns
    -------
    ndarray in [0, 1]
        Identical (to float rounding) to what ``ink.vert`` computes.
    """
    x = float(gain) * np.asarray(value, dtype=np.float64)
    t = np.clip(float(offset) + x, 0.0, 1.0)
    a = np.abs(x)
    dz, fd = float(dead_zone), float(fade)
    if fd > 0:
        y = np.clip((a - dz) / fd, 0.0, 1.0)
        w = y * y * (3.0 - 2.0 * y)
    else:
        w = (a > dz).astype(np.float64)
    return 1.0 + (t - 1.0) * w


def auto_gain(values, sign: float = 1.0, percentile: float = 95.0, floor: float = 0.0,
              contrast: float = 0.0) -> float:
    """A gain that sends the ``percentile``-th strongest inked value to solid ink.

    Parameters
    ----------
    values : array_like
        Scale-free values (e.g. over the front-facing vertices of a few views).
    sign : {+1, -1}
        +1 inks positive values (gain negative: ``t = 1 - value/P``), -1 inks
        negative ones.
    percentile : float in (0, 100)
    floor : float >= 0
        Smallest allowed ``P``; keeps uniform curvature from becoming ink.
    contrast : float >= 0
        ``P`` is at least ``contrast`` times the median inked magnitude.
        Features are values that stand out from the rest: on a surface whose
        curvature hardly varies (the tube of a torus in "max" mode) nothing
        stands out, so it stays paper instead of going solid black.  On
        real meshes the view-independent modes' percentiles are 2-9 times
        their median, so ``contrast=2`` (their default in
        :data:`MODE_DEFAULTS`) hardly bites; radial mode does not use it.

    Returns
    -------
    float
        ``-sign / max(P, floor, contrast·median)``, ``P`` the percentile of
        ``|values|`` on the inked side (1 if that side is empty).

    Examples
    --------
    >>> import numpy as np
    >>> auto_gain(np.array([-3.0, 1.0, 2.0, 4.0]), sign=+1, percentile=50)
    -0.5
    >>> auto_gain(np.full(50, 6.0), sign=+1, percentile=90, contrast=2.0)  # uniform: P = 2 x 6
    -0.08333333333333333
    """
    v = np.asarray(values, dtype=np.float64).ravel()
    v = v[np.isfinite(v)]
    side = v[v * sign > 0]
    if side.size == 0:
        P = 1.0
    else:
        mag = np.abs(side)
        P = max(float(np.percentile(mag, percentile)), float(contrast) * float(np.median(mag)))
    P = max(P, float(floor), 1e-12)
    return -float(sign) / P


def scale_length(positions) -> float:
    """The bounding-sphere radius used to make curvature scale-free (half the box diagonal)."""
    p = np.asarray(positions, dtype=np.float64)
    return max(0.5 * float(np.linalg.norm(p.max(axis=0) - p.min(axis=0))), 1e-12)


# --------------------------------------------------------------------------------------
# smoothing (once per mesh)
# --------------------------------------------------------------------------------------

def vertex_adjacency(faces, n_vertices: int):
    """Sparse (n, n) 0/1 matrix of the 1-ring, including each vertex itself."""
    import scipy.sparse as sp

    f = np.asarray(faces, dtype=np.int64)
    i = np.concatenate([f[:, 0], f[:, 1], f[:, 2], f[:, 1], f[:, 2], f[:, 0], np.arange(n_vertices)])
    j = np.concatenate([f[:, 1], f[:, 2], f[:, 0], f[:, 0], f[:, 1], f[:, 2], np.arange(n_vertices)])
    A = sp.coo_matrix((np.ones(len(i)), (i, j)), shape=(n_vertices, n_vertices)).tocsr()
    A.data[:] = 1.0
    return A


def smooth_fields(fields: CurvatureFields, faces, iterations: int = 1, weights=None) -> CurvatureFields:
    """1-ring smoothing of the curvature tensor and the derivative tensor.

    Each vertex's second fundamental form ``II = k_max e1 e1ᵀ + k_min e2 e2ᵀ``
    and derivative tensor ``C`` (both embedded in 3D) are averaged over its
    1-ring (weighted by ``weights``, default point areas if known), projected
    back onto the vertex's tangent plane and re-diagonalised. Because the
    per-view ``k_r`` and ``D_w k_r`` are computed from these tensors, this is
    1-ring smoothing of ``k_r`` and ``D_w k_r`` that costs nothing per frame.

    Parameters
    ----------
    fields : CurvatureFields
    faces : (m, 3) int
    iterations : int >= 0
    weights : (n,) float, optional

    Returns
    -------
    CurvatureFields
        New fields (the input is not modified); normals are kept.
    """
    it = int(iterations)
    if it <= 0:
        return fields
    n = np.asarray(fields.normals, dtype=np.float64)
    nv = len(n)
    A = vertex_adjacency(faces, nv)
    if weights is None:
        weights = fields.point_areas if fields.point_areas is not None else np.ones(nv)
    w = np.asarray(weights, dtype=np.float64)
    w = np.where(np.isfinite(w) & (w > 0), w, 0.0) + 1e-30
    W = A.multiply(w[None, :]).tocsr()
    norm = np.asarray(W.sum(axis=1)).ravel()
    W = (W.multiply(1.0 / norm[:, None])).tocsr()

    e1 = np.asarray(fields.dir_max, dtype=np.float64)
    e2 = np.cross(n, e1)
    k1 = np.asarray(fields.k_max, dtype=np.float64)
    k2 = np.asarray(fields.k_min, dtype=np.float64)
    C = np.asarray(fields.dcurv, dtype=np.float64)
    for _ in range(it):
        # 3D tensors: II (n,3,3) as 6 unique entries, C (n,3,3,3) as 10 unique entries
        II = k1[:, None, None] * e1[:, :, None] * e1[:, None, :] + k2[:, None, None] * e2[:, :, None] * e2[:, None, :]
        T = (C[:, 0, None, None, None] * np.einsum("ni,nj,nk->nijk", e1, e1, e1)
             + C[:, 1, None, None, None] * (np.einsum("ni,nj,nk->nijk", e1, e1, e2)
                                             + np.einsum("ni,nj,nk->nijk", e1, e2, e1)
                                             + np.einsum("ni,nj,nk->nijk", e2, e1, e1))
             + C[:, 2, None, None, None] * (np.einsum("ni,nj,nk->nijk", e1, e2, e2)
                                             + np.einsum("ni,nj,nk->nijk", e2, e1, e2)
                                             + np.einsum("ni,nj,nk->nijk", e2, e2, e1))
             + C[:, 3, None, None, None] * np.einsum("ni,nj,nk->nijk", e2, e2, e2))
        IIs = (W @ II.reshape(nv, 9)).reshape(nv, 3, 3)
        Ts = (W @ T.reshape(nv, 27)).reshape(nv, 3, 3, 3)
        # project II onto the (e1, e2) frame of each vertex and re-diagonalise
        a = np.einsum("ni,nij,nj->n", e1, IIs, e1)
        b = np.einsum("ni,nij,nj->n", e1, IIs, e2)
        c = np.einsum("ni,nij,nj->n", e2, IIs, e2)
        half = 0.5 * (a - c)
        rad = np.sqrt(half * half + b * b)
        k1 = 0.5 * (a + c) + rad
        k2 = 0.5 * (a + c) - rad
        theta = 0.5 * np.arctan2(2.0 * b, a - c)
        ct, st = np.cos(theta)[:, None], np.sin(theta)[:, None]
        ne1 = ct * e1 + st * e2
        ne1 /= np.maximum(np.linalg.norm(ne1, axis=1, keepdims=True), 1e-30)
        e1 = ne1
        e2 = np.cross(n, e1)
        C = np.stack([
            np.einsum("nijk,ni,nj,nk->n", Ts, e1, e1, e1),
            np.einsum("nijk,ni,nj,nk->n", Ts, e1, e1, e2),
            np.einsum("nijk,ni,nj,nk->n", Ts, e1, e2, e2),
            np.einsum("nijk,ni,nj,nk->n", Ts, e2, e2, e2),
        ], axis=1)
    return CurvatureFields(normals=n, dir_max=e1, dir_min=e2, k_max=k1, k_min=k2, dcurv=C,
                           feature_size=fields.feature_size, point_areas=fields.point_areas,
                           extra=dict(fields.extra, smoothed=it))


# --------------------------------------------------------------------------------------
# adapters from curvature results
# --------------------------------------------------------------------------------------

def _arr(obj, name, shape_tail, n=None):
    if not hasattr(obj, name):
        raise MeshError(f"curvature result has no field {name!r}")
    a = np.asarray(getattr(obj, name), dtype=np.float64)
    if a.shape[1:] != shape_tail or (n is not None and a.shape[0] != n):
        raise MeshError(f"curvature field {name!r} has shape {a.shape}, expected (n,{','.join(map(str, shape_tail))})")
    return a


def fields_from_curvature(curv) -> CurvatureFields:
    """Pull the renderer's fields out of an ``inkedu.curvature`` result (or any
    object with the same attributes); non-finite entries become 0 (and are
    reported in ``extra['nonfinite']``).
    """
    if isinstance(curv, CurvatureFields) and curv.extra.get("checked"):
        return curv
    nrm = _arr(curv, "normals", (3,))
    n = len(nrm)
    f = CurvatureFields(
        normals=nrm,
        dir_max=_arr(curv, "dir_max", (3,), n),
        dir_min=_arr(curv, "dir_min", (3,), n),
        k_max=_arr(curv, "k_max", (), n),
        k_min=_arr(curv, "k_min", (), n),
        dcurv=_arr(curv, "dcurv", (4,), n),
        feature_size=float(getattr(curv, "feature_size", 0.0) or 0.0),
        point_areas=np.asarray(curv.point_areas, dtype=np.float64) if getattr(curv, "point_areas", None) is not None else None,
    )
    for name in ("normals", "dir_max", "dir_min", "k_max", "k_min", "dcurv"):
        setattr(f, name, np.array(getattr(f, name), dtype=np.float64, copy=True))
    bad = 0
    for name in ("normals", "dir_max", "dir_min", "k_max", "k_min", "dcurv"):
        a = getattr(f, name)
        m = ~np.isfinite(a)
        if m.any():
            bad += int(m.sum())
            a[m] = 0.0
    f.extra["nonfinite"] = bad
    f.extra["checked"] = True
    if not (np.isfinite(f.feature_size) and f.feature_size > 0):
        f.feature_size = 1.0
    return f


def fields_from_oracle(npz) -> tuple[np.ndarray, np.ndarray, CurvatureFields]:
    """Renderer fields from a ``shared/oracle/*.npz`` file (trimesh2 reference data).

    The oracle orders ``k1, k2`` by magnitude and stores ``dcurv`` in the
    (pdir1, pdir2) frame; where ``k1 < k2`` the frame is rotated by 90°
    (``dir_max = pdir2``, ``dir_min = normal × dir_max = -pdir1``) and the
    tensor components follow: ``(C0, C1, C2, C3) → (C3, -C2, C1, -C0)``.

    Returns
    -------
    positions : (n, 3) float, faces : (m, 3) int, fields : CurvatureFields
    """
    d = np.load(npz) if not hasattr(npz, "files") else npz
    n = d["normals"].astype(np.float64)
    k1, k2 = d["k1"].astype(np.float64), d["k2"].astype(np.float64)
    p1, p2 = d["pdir1"].astype(np.float64), d["pdir2"].astype(np.float64)
    C = d["dcurv"].astype(np.float64)
    swap = k1 < k2
    dmax = np.where(swap[:, None], p2, p1)
    dmin = np.where(swap[:, None], -p1, p2)
    Cs = np.stack([C[:, 3], -C[:, 2], C[:, 1], -C[:, 0]], axis=1)
    C = np.where(swap[:, None], Cs, C)
    fields = CurvatureFields(normals=n, dir_max=dmax, dir_min=dmin, k_max=np.maximum(k1, k2),
                             k_min=np.minimum(k1, k2), dcurv=C,
                             feature_size=float(d["feature_size_rtsc"]),
                             point_areas=d["pointareas"].astype(np.float64))
    return d["positions"].astype(np.float64), d["faces"].astype(np.int64), fields


def vertex_normals(vertices, faces) -> np.ndarray:
    """Unit vertex normals with Max's (1999) weights, as trimesh2/rtsc compute them.

    The one implementation lives in :func:`inkedu.curvature.frames.vertex_normals`;
    this name is kept for the renderer's no-curvature modes (toon, contour).

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int

    Returns
    -------
    (n, 3) float64
    """
    from .curvature.frames import vertex_normals as _vertex_normals

    return _vertex_normals(vertices, faces)
