"""The curvature-derivative tensor ``C = ∇II`` (trimesh2's ``need_dcurv``).

Third stage of Rusinkiewicz's method (vectorised, float64; conventions in
:mod:`inkedu.curvature.frames` and :mod:`inkedu.curvature.tensor`).

``C`` is the symmetric 3-tensor of derivatives of the second fundamental
form.  In a tangent frame ``(x̂, ŷ)`` it has four independent entries::

    C0 = ∂k_xx/∂x,  C1 = ∂k_xx/∂y = ∂k_xy/∂x,
    C2 = ∂k_xy/∂y = ∂k_yy/∂x,  C3 = ∂k_yy/∂y

and for a tangent vector ``w = (w1, w2)``::

    C(w, w, w) = C0 w1³ + 3 C1 w1² w2 + 3 C2 w1 w2² + C3 w2³

Per face, the vertex tensors (``diag(k_max, k_min)`` in the vertex's
principal frame) are rotated into the face frame (``proj_curv``); the
face's ``C`` is fitted by least squares to their differences along the
three edges (the tridiagonal 4×4 normal equations below); then ``C`` is
rotated into each corner's principal frame (``proj_dcurv``) and added with
weight ``corner area / point area``::

    [ a    c     0     0 ] [C0]   [ Σ u δ0              ]
    [ c   2a+d   2c    0 ] [C1] = [ Σ v δ0 + 2 u δ1     ]    δ = II[prev j] - II[next j]
    [ 0    2c   a+2d   c ] [C2]   [ Σ 2 v δ1 + u δ2     ]    (δ0, δ1, δ2) = (Δk_tt, Δk_tb, Δk_bb)
    [ 0    0     c     d ] [C3]   [ Σ v δ2              ]

The result is in each vertex's ``(dir_max, dir_min)`` frame.
"""

from __future__ import annotations

import numpy as np

from .frames import NEXT, PREV
from .tensor import solve_tridiagonal

__all__ = [
    "principal_rotations",
    "face_curvature_in_face_frame",
    "fit_face_dcurv",
    "project_dcurv",
    "rotate_dcurv",
    "dcurv_cubic",
]


def principal_rotations(Q, cphi, sphi):
    """Compose corner rotations with the vertex's principal-frame angle.

    Parameters
    ----------
    Q : tuple ``(u1, v1, u2, v2)`` of (3, nf) float
        Corner matrices for the initial vertex frame ``(u, v)``.
    cphi, sphi : (3, nf) float
        ``dir_max = cphi u + sphi v`` at each corner's vertex.

    Returns
    -------
    tuple ``(u1, v1, u2, v2)`` of (3, nf) float
        Corner matrices for the frame ``(dir_max, dir_min)``.
    """
    u1, v1, u2, v2 = Q
    return (
        cphi * u1 + sphi * u2,
        cphi * v1 + sphi * v2,
        cphi * u2 - sphi * u1,
        cphi * v2 - sphi * v1,
    )


def face_curvature_in_face_frame(Qp, k1, k2):
    """Each corner's vertex tensor ``diag(k1, k2)`` expressed in the face frame.

    Parameters
    ----------
    Qp : tuple ``(u1, v1, u2, v2)`` of (3, nf) float
        Principal-frame corner matrices (:func:`principal_rotations`).
    k1, k2 : (3, nf) float
        ``k_max``, ``k_min`` at each corner's vertex.

    Returns
    -------
    ktt, ktb, kbb : (3, nf) float
    """
    u1, v1, u2, v2 = Qp
    # trimesh2 proj_curv(pdir1, pdir2, k1, 0, k2, t, b): the face axes t, b
    # rotated into the vertex plane have coordinates (u1, u2) and (v1, v2)
    ktt = k1 * u1 * u1 + k2 * u2 * u2
    ktb = k1 * u1 * v1 + k2 * u2 * v2
    kbb = k1 * v1 * v1 + k2 * v2 * v2
    return ktt, ktb, kbb


def fit_face_dcurv(ff, fcurv):
    """Least-squares derivative tensor of each face, in ``(t, b)``.

    Parameters
    ----------
    ff : inkedu.curvature.tensor.FaceFrames
    fcurv : tuple ``(ktt, ktb, kbb)`` of (3, nf) float

    Returns
    -------
    C : list of four (nf,) float
        Zero on dropped (degenerate) faces.
    ok : (nf,) bool
    """
    u, v = ff.u, ff.v
    d0, d1, d2 = (k[PREV] - k[NEXT] for k in fcurv)
    m0 = np.einsum("ij,ij->j", u, d0)
    m1 = np.einsum("ij,ij->j", v, d0) + 2.0 * np.einsum("ij,ij->j", u, d1)
    m2 = 2.0 * np.einsum("ij,ij->j", v, d1) + np.einsum("ij,ij->j", u, d2)
    m3 = np.einsum("ij,ij->j", v, d2)
    a, c, d = ff.a, ff.c, ff.d
    return solve_tridiagonal(
        [a, 2.0 * a + d, a + 2.0 * d, d], [c, 2.0 * c, c], [m0, m1, m2, m3], ff.ok
    )


def project_dcurv(C, Qp):
    """Rotate face derivative tensors into corner frames ("proj_dcurv").

    Parameters
    ----------
    C : sequence of four (nf,) or (3, nf) float
        Tensor in the old frame.
    Qp : tuple ``(u1, v1, u2, v2)``
        Old-frame coordinates of the new frame's two axes:
        ``new_x = (u1, v1)``, ``new_y = (u2, v2)``.

    Returns
    -------
    list of four arrays
        The tensor in the new frame.
    """
    c0, c1, c2, c3 = C
    u1, v1, u2, v2 = Qp
    # contract C once with each new axis x = (u1, v1), y = (u2, v2): the
    # symmetric 2x2 matrices C(x, ., .) = [[a, b], [b, e]] and C(y, ., .)
    a = c0 * u1 + c1 * v1
    b = c1 * u1 + c2 * v1
    e = c2 * u1 + c3 * v1
    n0 = a * (u1 * u1) + e * (v1 * v1) + 2.0 * b * (u1 * v1)            # C(x,x,x)
    n1 = a * (u1 * u2) + e * (v1 * v2) + b * (u1 * v2 + v1 * u2)        # C(x,x,y)
    n2 = a * (u2 * u2) + e * (v2 * v2) + 2.0 * b * (u2 * v2)            # C(x,y,y)
    a = c0 * u2 + c1 * v2
    b = c1 * u2 + c2 * v2
    e = c2 * u2 + c3 * v2
    n3 = a * (u2 * u2) + e * (v2 * v2) + 2.0 * b * (u2 * v2)            # C(y,y,y)
    return [n0, n1, n2, n3]


def rotate_dcurv(dcurv, cphi, sphi):
    """Express ``(n, 4)`` derivative tensors in a frame turned by ``phi``.

    The new first axis is ``cphi x̂ + sphi ŷ`` (and the second
    ``-sphi x̂ + cphi ŷ``).
    """
    out = project_dcurv(tuple(dcurv.T), (cphi, sphi, -sphi, cphi))
    return np.stack(out, axis=1)


def dcurv_cubic(dcurv, x1, x2):
    """``C(x, x, x)`` for tangent components ``x = (x1, x2)`` in the tensor's frame.

    Parameters
    ----------
    dcurv : (n, 4) float
    x1, x2 : float or (n,) float

    Returns
    -------
    (n,) float
    """
    c0, c1, c2, c3 = dcurv.T
    return x1 * x1 * (x1 * c0 + 3.0 * x2 * c1) + x2 * x2 * (3.0 * x1 * c2 + x2 * c3)
