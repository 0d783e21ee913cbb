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

__all__ = ["CHUNK", "ring_edges", "scalar_smoother", "smooth_tensors"]


#: directed edges per block of :func:`smooth_tensors` (temporaries stay in cache)
CHUNK = 1 << 15


def ring_edges(faces, n):
    """Directed 1-ring edges ``(dst, src)`` of a mesh, each unique pair both ways.

    The first half holds every undirected edge ``(lo, hi)`` once, ordered by
    ``(lo, hi)``, as ``dst = lo, src = hi``; the second half the same edges
    reversed.  Indices are int32 when the mesh has fewer than 2³¹ vertices
    (half the memory of int64 on a big mesh).
    """
    f = np.asarray(faces, dtype=np.int64)
    a = np.concatenate([f[:, 0], f[:, 1], f[:, 2]])
    b = np.concatenate([f[:, 1], f[:, 2], f[:, 0]])
    keep = a != b
    key = np.minimum(a[keep], b[keep]) * n + np.maximum(a[keep], b[keep])
    del a, b, keep
    key.sort()  # numpy's sort (not unique's hash table): fast on tens of millions
    if len(key):
        first = np.empty(len(key), dtype=bool)
        first[0] = True
        np.not_equal(key[1:], key[:-1], out=first[1:])
        key = key[first]
    itype = np.int32 if n < 2**31 else np.intp
    lo, hi = (key // n).astype(itype), (key % n).astype(itype)
    return np.concatenate([lo, hi]), np.concatenate([hi, lo])


def _dot3(A, B):
    """Dot products along the last axis (length 3), in :func:`numpy.einsum`'s order.

    ``(a0 b0 + a2 b2) + a1 b1`` is the order einsum's ``"ij,ij->i"`` sums
    three terms in; keeping it keeps results bit-identical to einsum's.
    """
    return (A[..., 0] * B[..., 0] + A[..., 2] * B[..., 2]) + A[..., 1] * B[..., 1]


def _weights(dst, src, normals, areas):
    ndot = _dot3(np.take(normals, dst, axis=0), np.take(normals, src, axis=0))
    return areas[src] * np.maximum(ndot, 0.0), ndot


def smooth_tensors(normals, areas, dir_max, dir_min, k_max, k_min, dcurv, edges, iterations,
                   progress=None):
    """Smooth curvature and derivative tensors over the 1-ring.

    The edges are processed in blocks of ``CHUNK`` (bounded memory, cache-
    resident temporaries): a block gathers one packed row per receiving and
    per sending vertex (:func:`numpy.take`), forms the nine dot products of
    the two frames at once, and scatter-adds its weighted terms with
    :func:`numpy.add.at` — accumulated in edge order, so the sums are
    exactly those of one :func:`numpy.bincount` over all edges.

    Parameters
    ----------
    normals, dir_max, dir_min : (n, 3) float
    areas, k_max, k_min : (n,) float
    dcurv : (n, 4) float, in the ``(dir_max, dir_min)`` frame
    edges : tuple ``(dst, src)`` from :func:`ring_edges`
    iterations : int
    progress : bool or None
        Show a tqdm bar (None: only for more than 600 000 edges).

    Returns
    -------
    dir_max, dir_min, k_max, k_min, dcurv
        Re-diagonalised; ``dcurv`` in the new principal frame.
    """
    from .. import _progress

    dst, src = edges
    n = len(areas)
    E = len(dst)
    areas = np.asarray(areas, dtype=np.float64)
    normals = np.asarray(normals, dtype=np.float64)
    dir_max = np.asarray(dir_max, dtype=np.float64)
    dir_min = np.asarray(dir_min, dtype=np.float64)
    k_max = np.asarray(k_max, dtype=np.float64)
    k_min = np.asarray(k_min, dtype=np.float64)
    dcurv = np.asarray(dcurv, dtype=np.float64)
    iterations = int(iterations)
    bounds = [(s, min(s + CHUNK, E)) for s in range(0, E, CHUNK)]
    bar = _progress.bar(iterations * len(bounds), "inkedu smoothing", progress=progress,
                        big=E > 600_000)
    inv = ok = None
    try:
        for _ in range(iterations):
            # one packed row per vertex, so a gather fetches a vertex's data at once:
            # frame rows X (dir_max), Y (dir_min), N; then k1, k2, dcurv, area
            table = np.empty((n, 16))
            table[:, 0:3], table[:, 3:6], table[:, 6:9] = dir_max, dir_min, normals
            table[:, 9], table[:, 10], table[:, 11:15], table[:, 15] = k_max, k_min, dcurv, areas
            frames = np.ascontiguousarray(table[:, :9])
            acc = np.zeros((8 if inv is None else 7, n))
            for s, e in bounds:
                d = dst[s:e]
                S = np.take(table, src[s:e], axis=0)                   # (k, 16)
                Md = np.take(frames, d, axis=0).reshape(-1, 3, 1, 3)   # rows X, Y, N
                # R[:, a, b] = (row a of the receiving frame) . (row b of the sending one)
                R = _dot3(Md, S[:, :9].reshape(-1, 1, 3, 3))
                ndot = R[:, 2, 2]
                w = S[:, 15] * np.maximum(ndot, 0.0)
                den = 1.0 + ndot
                den = np.where(den > 0.0, den, 1.0)
                # rotate the receiving frame into the neighbour's tangent plane
                # (trimesh2 rot_coord_sys with old normal n_dst, new normal n_src)
                pn_u, pn_v = R[:, 0, 2], R[:, 1, 2]
                nx_ = R[:, 2, 0] / den
                ny_ = R[:, 2, 1] / den
                u1 = R[:, 0, 0] - nx_ * pn_u
                v1 = R[:, 0, 1] - ny_ * pn_u
                u2 = R[:, 1, 0] - nx_ * pn_v
                v2 = R[:, 1, 1] - ny_ * pn_v
                k1, k2 = S[:, 9], S[:, 10]
                np.add.at(acc[0], d, w * (k1 * u1 * u1 + k2 * v1 * v1))
                np.add.at(acc[1], d, w * (k1 * u1 * u2 + k2 * v1 * v2))
                np.add.at(acc[2], d, w * (k1 * u2 * u2 + k2 * v2 * v2))
                dc = project_dcurv((S[:, 11], S[:, 12], S[:, 13], S[:, 14]), (u1, v1, u2, v2))
                for i in range(4):
                    np.add.at(acc[3 + i], d, w * dc[i])
                if inv is None:  # the weights' sum: the same every iteration
                    np.add.at(acc[7], d, w)
                bar.update()
            del table, frames
            if inv is None:
                wsum = areas + acc[7]
                ok = wsum > 0.0
                inv = np.divide(1.0, wsum, out=np.zeros_like(wsum), where=ok)
            ku = (areas * k_max + acc[0]) * inv
            kuv = acc[1] * inv
            kv = (areas * k_min + acc[2]) * inv
            cd = np.stack([(areas * dcurv[:, i] + acc[3 + i]) * inv for i in range(4)], axis=1)
            del acc
            # vertices with no weight keep their values
            ku[~ok], kuv[~ok], kv[~ok] = k_max[~ok], 0.0, k_min[~ok]
            cd[~ok] = dcurv[~ok]
            k_max, k_min, c, s_ = diagonalize(ku, kuv, kv)
            new_max = c[:, None] * dir_max + s_[:, None] * dir_min
            dir_min = c[:, None] * dir_min - s_[:, None] * dir_max
            dir_max = new_max
            dcurv = rotate_dcurv(cd, c, s_)
    finally:
        bar.close()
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
