"""Per-face second fundamental form, vertex accumulation, principal curvatures.

Second stage of Rusinkiewicz's method, as trimesh2 2.12's
``TriMesh::need_curvatures`` (vectorised, float64; conventions in
:mod:`inkedu.curvature.frames`).

The method, per face ``f`` with corners ``p0, p1, p2`` and vertex normals
``n0, n1, n2``:

1. A face frame: ``t = e0 / |e0|``, ``nf = unit(e0 x e1)``, ``b = nf x t``.
2. The second fundamental form ``II = [[e, f], [f, g]]`` in ``(t, b)`` is
   fitted by least squares to ``II · (e_j·t, e_j·b) = ((n[prev j] -
   n[next j])·t, (…)·b)`` for the three edges (six equations, three
   unknowns).  The normal equations are the tridiagonal system ::

       [ a   c    0 ] [e]   [ Σ dn_u u          ]
       [ c  a+d   c ] [f] = [ Σ dn_u v + dn_v u ]    a = Σu², c = Σuv, d = Σv²
       [ 0   c    d ] [g]   [ Σ dn_v v          ]

   solved by LDLᵀ (:func:`solve_tridiagonal`).
3. ``II`` is rotated into each corner's vertex frame ("proj_curv": the
   vertex frame is first turned by the smallest rotation taking the vertex
   normal to ``nf``) and added with weight ``corner area / point area``.
4. Per vertex the 2×2 tensor is diagonalised: ``k_max >= k_min``,
   ``dir_max`` the direction of ``k_max``, ``dir_min = normal x dir_max``.

Per corner the rotation is stored as the 2×2 matrix ``Q = [[u1, v1],
[u2, v2]]``: row 0 holds the face-frame coordinates ``(·t, ·b)`` of the
vertex frame's first axis after rotation into the face plane, row 1 those
of the second axis.  For an ordinary corner ``Q`` is a rotation; where the
vertex normal is opposite the face normal (``1 + n_v·n_f <= FLIP_EPS``)
trimesh2 negates both axes instead, and ``Q`` is a reflection — reproduced
here.  The LDLᵀ solve is the textbook one of trimesh2 2.12 (not the
small-matrix shortcut of 2.13+, whose pivot ``d2`` ignores the off-diagonal
terms); a face is dropped when a pivot is not positive relative to
``PIVOT_RTOL`` (trimesh2: exactly zero).
"""

from __future__ import annotations

import numpy as np

from .frames import NEXT, PREV, dot3

__all__ = [
    "FLIP_EPS",
    "FaceFrames",
    "face_frames",
    "solve_tridiagonal",
    "corner_rotations",
    "fit_face_curvature",
    "project_curvature",
    "diagonalize",
]

#: A corner counts as *flipped* (vertex normal opposite the face normal) when
#: ``1 + n_v · n_f <= FLIP_EPS``.  trimesh2 tests ``n_v · n_f <= -1`` in
#: float32, which holds for ``1 + n_v · n_f`` below about 2⁻²⁴; the minimal
#: rotation between the two normals is undefined (or ill-conditioned) there.
FLIP_EPS = 2.0**-24

#: A face fit is dropped (contributes nothing) when an LDLᵀ pivot is below
#: this fraction of the system's scale: the face is degenerate (zero area,
#: collinear corners).  trimesh2 drops a face when a pivot is exactly zero.
PIVOT_RTOL = 1e-14


class FaceFrames:
    """Per-face frame ``(t, b, nf)`` and edge coordinates ``u, v``.

    Attributes
    ----------
    t, b, n : tuple of three (nf,) float
        Unit face tangent (along ``e0``), bitangent and normal.
    u, v : (3, nf) float
        Coordinates of the three edges in ``(t, b)``.
    a, c, d : (nf,) float
        ``Σ u²``, ``Σ u v``, ``Σ v²`` over the three edges.
    ok : (nf,) bool
        The face is not degenerate.
    """

    __slots__ = ("t", "b", "n", "u", "v", "a", "c", "d", "ok")


def face_frames(EX, EY, EZ):
    """Build :class:`FaceFrames` from the ``(3, nf)`` edge arrays."""
    ff = FaceFrames()
    e0 = EX[0], EY[0], EZ[0]
    e1 = EX[1], EY[1], EZ[1]
    l0 = np.sqrt(dot3(*e0, *e0))
    nx = e0[1] * e1[2] - e0[2] * e1[1]
    ny = e0[2] * e1[0] - e0[0] * e1[2]
    nz = e0[0] * e1[1] - e0[1] * e1[0]
    ln = np.sqrt(nx * nx + ny * ny + nz * nz)
    ok = (l0 > 0.0) & (ln > 0.0)
    il0 = np.divide(1.0, l0, out=np.zeros_like(l0), where=ok)
    iln = np.divide(1.0, ln, out=np.zeros_like(ln), where=ok)
    t = (e0[0] * il0, e0[1] * il0, e0[2] * il0)
    n = (nx * iln, ny * iln, nz * iln)
    b = (n[1] * t[2] - n[2] * t[1], n[2] * t[0] - n[0] * t[2], n[0] * t[1] - n[1] * t[0])
    u = EX * t[0] + EY * t[1] + EZ * t[2]
    v = EX * b[0] + EY * b[1] + EZ * b[2]
    ff.t, ff.b, ff.n, ff.u, ff.v = t, b, n, u, v
    ff.a = np.einsum("ij,ij->j", u, u)
    ff.c = np.einsum("ij,ij->j", u, v)
    ff.d = np.einsum("ij,ij->j", v, v)
    ff.ok = ok
    return ff


def solve_tridiagonal(diag, off, rhs, ok):
    """Batched LDLᵀ solve of symmetric tridiagonal systems.

    Parameters
    ----------
    diag : list of k (nf,) float
        Diagonal entries.
    off : list of k-1 (nf,) float
        Sub/super-diagonal entries.
    rhs : list of k (nf,) float
        Right-hand sides.
    ok : (nf,) bool
        Systems to solve; the others (and any whose pivot is below
        ``PIVOT_RTOL`` times the largest diagonal entry, or whose solution
        is not finite) return zeros and ``ok`` False.

    Returns
    -------
    x : list of k (nf,) float
    ok : (nf,) bool
    """
    k = len(diag)
    scale = np.maximum.reduce([np.abs(dd) for dd in diag])
    tol = PIVOT_RTOL * scale
    ok = ok.copy()
    piv = [None] * k
    low = [None] * k
    y = [None] * k
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        piv[0] = diag[0]
        y[0] = rhs[0]
        ok &= piv[0] > tol
        for i in range(1, k):
            low[i] = off[i - 1] / piv[i - 1]
            piv[i] = diag[i] - low[i] * off[i - 1]
            y[i] = rhs[i] - low[i] * y[i - 1]
            ok &= piv[i] > tol
        x = [None] * k
        x[k - 1] = y[k - 1] / piv[k - 1]
        for i in range(k - 2, -1, -1):
            x[i] = y[i] / piv[i] - low[i + 1] * x[i + 1]
        for xi in x:
            ok &= np.isfinite(xi)
    for xi in x:
        xi[~ok] = 0.0
    return x, ok


def corner_rotations(ff, NX, NY, NZ, UX, UY, UZ, v_frame, fT):
    """The per-corner matrix ``Q`` from vertex frames to the face frame.

    Parameters
    ----------
    ff : FaceFrames
    NX, NY, NZ : (3, nf) float
        Vertex normals at the corners.
    UX, UY, UZ : (3, nf) float
        The first axis ``u`` of the vertex tangent frames, at the corners.
    v_frame : tuple of three (n,) float
        The second axis ``v = n x u`` per *vertex* (gathered only where a
        corner is flipped).
    fT : (3, nf) int
        ``faces.T`` of this block.

    Returns
    -------
    u1, v1, u2, v2 : (3, nf) float
        See the module docstring.  Equal to trimesh2's ``rot_coord_sys``
        followed by the four dot products in ``proj_curv``; with the
        simplifications ``u·n = 0`` and ``v = n x u`` (so ``u2 = -v1``,
        ``v2 = u1`` except on flipped corners).
    """
    t, b, n = ff.t, ff.b, ff.n
    tmp = np.empty_like(NX)

    def dot(X, Y, Z, a):
        out = X * a[0]
        out += np.multiply(Y, a[1], out=tmp)
        out += np.multiply(Z, a[2], out=tmp)
        return out

    nt, nb, nn = dot(NX, NY, NZ, t), dot(NX, NY, NZ, b), dot(NX, NY, NZ, n)
    ut, ub, un = dot(UX, UY, UZ, t), dot(UX, UY, UZ, b), dot(UX, UY, UZ, n)
    den = 1.0 + nn
    flip = ~(den > FLIP_EPS)  # vertex normal opposite the face normal
    any_flip = bool(flip.any())
    if any_flip:
        sel = np.nonzero(flip)
        flipped_ut, flipped_ub = ut[sel], ub[sel]
        den = np.where(flip, 1.0, den)
    r = np.divide(un, den, out=un)
    u1 = np.subtract(ut, np.multiply(nt, r, out=tmp), out=ut)
    v1 = np.subtract(ub, np.multiply(nb, r, out=tmp), out=ub)
    u2 = -v1
    v2 = u1.copy()
    if any_flip:
        # trimesh2: both axes negated, no rotation
        u1[sel] = -flipped_ut
        v1[sel] = -flipped_ub
        vv = [c[fT[sel]] for c in v_frame]
        tt = [c[sel[1]] for c in t]
        bb = [c[sel[1]] for c in b]
        u2[sel] = -dot3(*vv, *tt)
        v2[sel] = -dot3(*vv, *bb)
    return u1, v1, u2, v2, nt, nb


def fit_face_curvature(ff, nt, nb):
    """Least-squares second fundamental form of each face, in ``(t, b)``.

    Parameters
    ----------
    ff : FaceFrames
    nt, nb : (3, nf) float
        The corner vertex normals dotted with ``t`` and ``b``.

    Returns
    -------
    (e, f, g) : tuple of (nf,) float
        Zero on dropped (degenerate) faces.
    ok : (nf,) bool
    """
    u, v = ff.u, ff.v
    dnu = nt[PREV] - nt[NEXT]
    dnv = nb[PREV] - nb[NEXT]
    m0 = np.einsum("ij,ij->j", dnu, u)
    m1 = np.einsum("ij,ij->j", dnu, v) + np.einsum("ij,ij->j", dnv, u)
    m2 = np.einsum("ij,ij->j", dnv, v)
    a, c, d = ff.a, ff.c, ff.d
    return solve_tridiagonal([a, a + d, d], [c, c], [m0, m1, m2], ff.ok)


def project_curvature(efg, Q):
    """Rotate face tensors into each corner's vertex frame ("proj_curv").

    Parameters
    ----------
    efg : tuple of (nf,) float
        Face tensor in ``(t, b)``.
    Q : tuple ``(u1, v1, u2, v2)`` of (3, nf) float

    Returns
    -------
    ku, kuv, kv : (3, nf) float
    """
    e, f, g = efg
    u1, v1, u2, v2 = Q
    ku = e * u1 * u1 + f * (2.0 * u1 * v1) + g * v1 * v1
    kuv = e * u1 * u2 + f * (u1 * v2 + u2 * v1) + g * v1 * v2
    kv = e * u2 * u2 + f * (2.0 * u2 * v2) + g * v2 * v2
    return ku, kuv, kv


def diagonalize(ku, kuv, kv):
    """Eigen-decomposition of per-vertex 2×2 symmetric tensors.

    Parameters
    ----------
    ku, kuv, kv : (n,) float
        Tensor entries in a vertex frame ``(u, v)``.

    Returns
    -------
    k_max, k_min : (n,) float
        ``k_max >= k_min``.
    cphi, sphi : (n,) float
        ``dir_max = cphi u + sphi v`` (the angle ``phi = ½ atan2(2 kuv,
        ku - kv)``); an umbilic (``kuv = 0``, ``ku = kv``) gets ``phi = 0``.
    """
    half_sum = 0.5 * (ku + kv)
    half_diff = 0.5 * (ku - kv)
    r = np.hypot(half_diff, kuv)
    phi = 0.5 * np.arctan2(kuv, half_diff)
    return half_sum + r, half_sum - r, np.cos(phi), np.sin(phi)
