"""Per-vertex normals, corner / point areas and tangent frames.

First stage of Rusinkiewicz's method, exactly as trimesh2 2.12 does it
(``TriMesh_normals.cc``, ``TriMesh_pointareas.cc``), in vectorised float64
NumPy.

Array conventions used throughout :mod:`inkedu.curvature`
----------------------------------------------------------
Per-corner quantities are stored *corner-major*: an array of shape
``(3, nf)`` whose row ``j`` belongs to corner ``j`` of every face
(vertex ``faces[:, j]``).  Vectors are kept as separate coordinate arrays
``(x, y, z)`` rather than ``(..., 3)`` stacks: NumPy is fastest on
contiguous one-dimensional data, and every formula below reads like the
C++ it follows.

Edge ``j`` of a face is the edge *opposite* corner ``j``, oriented as in
trimesh2::

    e0 = p2 - p1,   e1 = p0 - p2,   e2 = p1 - p0        (e0 + e1 + e2 = 0)

References
----------
.. [1] N. Max, "Weights for computing vertex normals from facet normals",
   Journal of Graphics Tools 4(2), 1999.
.. [2] M. Meyer, M. Desbrun, P. Schröder, A. Barr, "Discrete
   differential-geometry operators for triangulated 2-manifolds",
   VisMath 2002.
.. [3] S. Rusinkiewicz, "Estimating curvatures and their derivatives on
   triangle meshes", 3DPVT 2004.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "FALLBACK_NORMAL",
    "dot3",
    "scatter_sum",
    "vertex_normals",
    "corner_areas",
    "point_areas",
    "tangent_frames",
]

#: Normal given to vertices whose Max-weighted normal sum is zero (isolated
#: vertices, vertices touching only zero-area faces, or faces that cancel).
FALLBACK_NORMAL = (0.0, 0.0, 1.0)

# previous / next corner, as trimesh2's PREV_MOD3 / NEXT_MOD3
PREV = np.array([2, 0, 1])
NEXT = np.array([1, 2, 0])


# ---------------------------------------------------------------- helpers
def dot3(ax, ay, az, bx, by, bz):
    """Dot products of vectors given as components (arrays of any one shape)."""
    return ax * bx + ay * by + az * bz


def _cross(ax, ay, az, bx, by, bz):
    return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx


def scatter_sum(index, weights, n):
    """Sum ``weights`` into ``n`` bins (a fast ``np.add.at``)."""
    return np.bincount(index, weights=weights.ravel(), minlength=n)


def corner_positions(px, py, pz, fT):
    """Gather corner positions: three ``(3, nf)`` arrays for ``fT = faces.T``."""
    return np.take(px, fT), np.take(py, fT), np.take(pz, fT)


def face_edges(X, Y, Z):
    """Edges opposite each corner, ``e_j = p[prev j] - p[next j]``, each ``(3, nf)``."""
    return X[PREV] - X[NEXT], Y[PREV] - Y[NEXT], Z[PREV] - Z[NEXT]


# ---------------------------------------------------------------- kernels
def normal_and_area_kernel(EX, EY, EZ):
    """Max-weighted normal contributions and mixed Voronoi corner areas.

    Parameters
    ----------
    EX, EY, EZ : (3, nf) float
        Edge vectors (see the module docstring).

    Returns
    -------
    (cx, cy, cz) : tuple of (3, nf) float
        For corner ``j``: the face's cross-product normal divided by the
        product of the squared lengths of the two edges meeting at the
        corner (Max 1999).  Faces with a zero-length edge contribute
        nothing (as in trimesh2).
    corner_areas : (3, nf) float
        trimesh2's mixed Voronoi areas; each face's three corners sum to
        its area.  Acute faces are split by the circumcentre (Voronoi
        areas); where corner ``k`` is obtuse (or right), the two other
        corners ``j`` get ``-area · |e_o|² / (4 e_k · e_o)`` (``o`` the
        third index) and corner ``k`` the rest.  Zero-area faces give 0,
        and so does a corner that rounding on a sliver face made negative.
    """
    L2 = EX * EX + EY * EY + EZ * EZ
    # e0 x e1 (= e2 x e0 = (p0 - p1) x (p1 - p2), trimesh2's face normal)
    nx, ny, nz = _cross(EX[0], EY[0], EZ[0], EX[1], EY[1], EZ[1])
    l0, l1, l2 = L2
    prod = l0 * l1 * l2
    inv = np.divide(1.0, prod, out=np.zeros_like(prod), where=prod > 0.0)
    # corner j meets edges prev(j), next(j): 1 / (L2[prev] L2[next]) = L2[j] / prod
    w = L2 * inv
    normals = (w * nx, w * ny, w * nz)

    area = 0.5 * np.sqrt(nx * nx + ny * ny + nz * nz)
    bcw = L2 * (L2[NEXT] + L2[PREV] - L2)  # barycentric weights of the circumcentre
    bsum = bcw[0] + bcw[1] + bcw[2]
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = 0.5 * area / bsum
        out = (bcw[NEXT] + bcw[PREV]) * scale
        obtuse = (bcw <= 0.0)
        if obtuse.any():
            taken = np.zeros(area.shape, dtype=bool)
            for k in range(3):  # the (at most one) obtuse corner k; priority 0, 1, 2
                sel = np.flatnonzero(obtuse[k] & ~taken)
                if sel.size == 0:
                    continue
                taken[sel] = True
                ek = EX[k, sel], EY[k, sel], EZ[k, sel]
                a = area[sel]
                j1, j2 = NEXT[k], PREV[k]
                # corner j1 gets -0.25 L2[j2] area / (e_k . e_j2), and vice versa
                c1 = -0.25 * L2[j2, sel] * a / dot3(*ek, EX[j2, sel], EY[j2, sel], EZ[j2, sel])
                c2 = -0.25 * L2[j1, sel] * a / dot3(*ek, EX[j1, sel], EY[j1, sel], EZ[j1, sel])
                out[j1, sel] = c1
                out[j2, sel] = c2
                out[k, sel] = a - c1 - c2
    bad = ~np.isfinite(out)
    bad |= ~(area > 0.0)
    bad |= out < 0.0  # rounding on a sliver face can push an obtuse split below zero
    if bad.any():
        out[bad] = 0.0
    return normals, out


def normal_contributions(EX, EY, EZ):
    """Max-weighted normal contributions only (see :func:`normal_and_area_kernel`)."""
    return normal_and_area_kernel(EX, EY, EZ)[0]


def corner_area_kernel(EX, EY, EZ):
    """Mixed Voronoi corner areas only (see :func:`normal_and_area_kernel`)."""
    return normal_and_area_kernel(EX, EY, EZ)[1]


# ---------------------------------------------------------------- public API
def _split(vertices):
    v = np.asarray(vertices, dtype=np.float64)
    return np.ascontiguousarray(v[:, 0]), np.ascontiguousarray(v[:, 1]), np.ascontiguousarray(v[:, 2])


def finish_normals(sx, sy, sz):
    """Normalise summed normals; zero sums get :data:`FALLBACK_NORMAL`.

    Returns
    -------
    nx, ny, nz : (n,) float
    """
    ln = np.sqrt(sx * sx + sy * sy + sz * sz)
    ok = ln > 0.0
    inv = np.divide(1.0, ln, out=np.zeros_like(ln), where=ok)
    nx, ny, nz = sx * inv, sy * inv, sz * inv
    bad = ~ok
    if bad.any():
        nx[bad], ny[bad], nz[bad] = FALLBACK_NORMAL
    return nx, ny, nz


def vertex_normals(vertices, faces):
    """Unit vertex normals with Max's (1999) weights, as trimesh2.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int

    Returns
    -------
    normals : (n, 3) float64
        Over the incident faces, the sum of the face's cross-product
        normal divided by the product of the squared lengths of the two
        edges meeting at the vertex, normalised.  Vertices where that sum
        is zero get :data:`FALLBACK_NORMAL`.

    Examples
    --------
    >>> import numpy as np
    >>> v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    >>> vertex_normals(v, np.array([[0, 1, 2]]))[0]
    array([0., 0., 1.])
    """
    px, py, pz = _split(vertices)
    fT = np.asarray(faces, dtype=np.intp).T
    E = face_edges(*corner_positions(px, py, pz, fT))
    idx = fT.ravel()
    n = len(px)
    s = [scatter_sum(idx, c, n) for c in normal_contributions(*E)]
    return np.stack(finish_normals(*s), axis=1)


def corner_areas(vertices, faces):
    """Mixed Voronoi corner areas, shape ``(m, 3)`` (see :func:`corner_area_kernel`)."""
    px, py, pz = _split(vertices)
    fT = np.asarray(faces, dtype=np.intp).T
    return corner_area_kernel(*face_edges(*corner_positions(px, py, pz, fT))).T.copy()


def point_areas(vertices, faces):
    """Per-vertex area: the sum of its corner areas, shape ``(n,)``.

    Over a closed mesh the point areas sum to the surface area.
    """
    fT = np.asarray(faces, dtype=np.intp).T
    px, py, pz = _split(vertices)
    ca = corner_area_kernel(*face_edges(*corner_positions(px, py, pz, fT)))
    return scatter_sum(fT.ravel(), ca, len(px))


def tangent_frames(nx, ny, nz):
    """An arbitrary right-handed orthonormal tangent frame per vertex.

    Duff et al.'s branchless construction ("Building an orthonormal basis,
    revisited", JCGT 2017): ``u``, ``v`` unit, tangent, with
    ``v = n x u``.  Rusinkiewicz's estimate does not depend on which
    tangent frame a vertex starts with (every projection is a rotation
    within the tangent plane), so this replaces trimesh2's frame built
    from the vertex's last incident edge; results agree to rounding.

    Parameters
    ----------
    nx, ny, nz : (n,) float
        Unit normals.

    Returns
    -------
    (ux, uy, uz), (vx, vy, vz) : tuples of (n,) float
    """
    sign = np.where(nz >= 0.0, 1.0, -1.0)
    a = -1.0 / (sign + nz)
    b = nx * ny * a
    u = (1.0 + sign * nx * nx * a, sign * b, -sign * nx)
    v = (b, sign + ny * ny * a, -ny)
    return u, v
