"""Optional 1-ring smoothing of curvature, its derivative and per-view fields.

rtsc smooths curvatures (``diffuse_curv``), derivatives (``diffuse_dcurv``)
and scalar fields with a weighted average over a neighbourhood; inkedu
offers the 1-ring version of the same weights, applied ``iterations``
times (more iterations reach further)::

    f'(i) = [A_i f(i) + Σ_j w_ij f(j→i)] / [A_i + Σ_j w_ij],
    w_ij  = A_j · max(n_i · n_j, 0)                  (j a 1-ring neighbour of i)

``A`` is the point area and ``f(j→i)`` the neighbour's value expressed in
vertex ``i``'s frame (tensors are rotated as trimesh2's ``proj_curv`` /
``proj_dcurv`` do; scalars are used as they are).  rtsc additionally
multiplies by a Gaussian of the distance; with a 1-ring stencil that factor
is close to 1 and is omitted.  Vertices with zero total weight keep their
value.
"""

from __future__ import annotations

import numpy as np

from .derivative import project_dcurv, rotate_dcurv
from .tensor import diagonalize

__all__ = ["ring_edges", "smooth_tensors", "scalar_smoother"]


def ring_edges(faces, n):
    """Directed 1-ring edges ``(dst, src)`` of a mesh, each unique pair both ways."""
    f = np.asarray(faces, dtype=np.int64)
    a = np.concatenate([f[:, 0], f[:, 1], f[:, 2]])
    b = np.concatenate([f[:, 1], f[:, 2], f[:, 0]])
    keep = a != b
    lo = np.minimum(a[keep], b[keep])
    hi = np.maximum(a[keep], b[keep])
    key = np.unique(lo * n + hi)
    lo, hi = key // n, key % n
    return np.concatenate([lo, hi]).astype(np.intp), np.concatenate([hi, lo]).astype(np.intp)


def _weights(dst, src, normals, areas):
    ndot = np.einsum("ij,ij->i", normals[dst], normals[src])
    return areas[src] * np.maximum(ndot, 0.0), ndot


def smooth_tensors(normals, areas, dir_max, dir_min, k_max, k_min, dcurv, edges, iterations):
    """Smooth curvature and derivative tensors over the 1-ring.

    Parameters
    ----------
    normals, dir_max, dir_min : (n, 3) float
    areas, k_max, k_min : (n,) float
    dcurv : (n, 4) float, in the ``(dir_max, dir_min)`` frame
    edges : tuple ``(dst, src)`` from :func:`ring_edges`
    iterations : int

    Returns
    -------
    dir_max, dir_min, k_max, k_min, dcurv
        Re-diagonalised; ``dcurv`` in the new principal frame.
    """
    dst, src = edges
    n = len(areas)
    w, ndot = _weights(dst, src, normals, areas)
    wsum = areas + np.bincount(dst, weights=w, minlength=n)
    ok = wsum > 0.0
    inv = np.divide(1.0, wsum, out=np.zeros_like(wsum), where=ok)
    N_d, N_s = normals[dst], normals[src]
    den = 1.0 + ndot
    den = np.where(den > 0.0, den, 1.0)
    for _ in range(int(iterations)):
        X_d, Y_d = dir_max[dst], dir_min[dst]
        X_s, Y_s = dir_max[src], dir_min[src]
        # rotate the receiving frame into the neighbour's tangent plane
        # (trimesh2 rot_coord_sys with old normal n_dst, new normal n_src)
        pn_u = np.einsum("ij,ij->i", X_d, N_s)
        pn_v = np.einsum("ij,ij->i", Y_d, N_s)
        nx_ = np.einsum("ij,ij->i", N_d, X_s) / den
        ny_ = np.einsum("ij,ij->i", N_d, Y_s) / den
        u1 = np.einsum("ij,ij->i", X_d, X_s) - nx_ * pn_u
        v1 = np.einsum("ij,ij->i", X_d, Y_s) - ny_ * pn_u
        u2 = np.einsum("ij,ij->i", Y_d, X_s) - nx_ * pn_v
        v2 = np.einsum("ij,ij->i", Y_d, Y_s) - ny_ * pn_v
        k1, k2 = k_max[src], k_min[src]
        ku = k1 * u1 * u1 + k2 * v1 * v1
        kuv = k1 * u1 * u2 + k2 * v1 * v2
        kv = k1 * u2 * u2 + k2 * v2 * v2
        acc_u = areas * k_max + np.bincount(dst, weights=w * ku, minlength=n)
        acc_uv = np.bincount(dst, weights=w * kuv, minlength=n)
        acc_v = areas * k_min + np.bincount(dst, weights=w * kv, minlength=n)
        dc = project_dcurv(tuple(dcurv[src].T), (u1, v1, u2, v2))
        acc_c = [areas * dcurv[:, i] + np.bincount(dst, weights=w * dc[i], minlength=n)
                 for i in range(4)]
        ku, kuv, kv = acc_u * inv, acc_uv * inv, acc_v * inv
        cd = np.stack([a * inv for a in acc_c], axis=1)
        # vertices with no weight keep their values
        ku[~ok], kuv[~ok], kv[~ok] = k_max[~ok], 0.0, k_min[~ok]
        cd[~ok] = dcurv[~ok]
        k_max, k_min, c, s = diagonalize(ku, kuv, kv)
        new_max = c[:, None] * dir_max + s[:, None] * dir_min
        dir_min = c[:, None] * dir_min - s[:, None] * dir_max
        dir_max = new_max
        dcurv = rotate_dcurv(cd, c, s)
    return dir_max, dir_min, k_max, k_min, dcurv


def scalar_smoother(normals, areas, edges):
    """The row-normalised 1-ring averaging operator as a sparse matrix.

    Returns
    -------
    scipy.sparse.csr_matrix, shape (n, n)
        ``S @ f`` is one smoothing step of a per-vertex scalar ``f``.
    """
    from scipy import sparse

    dst, src = edges
    n = len(areas)
    w, _ = _weights(dst, src, normals, areas)
    rows = np.concatenate([dst, np.arange(n)])
    cols = np.concatenate([src, np.arange(n)])
    vals = np.concatenate([w, areas])
    W = sparse.csr_matrix((vals, (rows, cols)), shape=(n, n))
    wsum = np.asarray(W.sum(axis=1)).ravel()
    empty = ~(wsum > 0.0)
    if empty.any():  # keep the value: identity row
        W = W + sparse.csr_matrix((empty.astype(float), (np.arange(n), np.arange(n))), shape=(n, n))
        wsum = np.where(empty, 1.0, wsum)
    return sparse.diags(1.0 / wsum) @ W
