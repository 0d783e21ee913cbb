"""Optional smoothing of curvature, its derivative and per-view fields.

rtsc smooths curvatures (``diffuse_curv``), derivatives (``diffuse_dcurv``)
and scalar fields with a weighted average over a neighbourhood.  inkedu has
one such average (``_diffuse``) over two neighbourhoods: the 1-ring, applied
``iterations`` times (:func:`smooth_tensors`, more iterations reach further),
and rtsc's own Gaussian of radius σ (:func:`gaussian_tensors`, every vertex
within 2.5 σ, one pass)::

    f'(i) = [A_i f(i) + Σ_j w_ij f(j→i)] / [A_i + Σ_j w_ij],
    w_ij  = A_j · max(n_i · n_j, 0)                  (j a 1-ring neighbour of i)

``A`` is the point area and ``f(j→i)`` the neighbour's value expressed in
vertex ``i``'s frame (tensors are rotated as trimesh2's ``proj_curv`` /
``proj_dcurv`` do; scalars are used as they are).  The Gaussian version
multiplies ``w_ij`` by rtsc's Gaussian of the distance
(:func:`gaussian_weight`); with a 1-ring stencil that factor is close to 1
and is omitted.  Vertices with zero total weight keep their value.
"""

from __future__ import annotations

import os

import numpy as np

from .derivative import project_dcurv, rotate_dcurv
from .tensor import diagonalize

__all__ = ["CHUNK", "GAUSSIAN_REACH", "gaussian_tensors", "gaussian_weight", "ring_edges", "scalar_smoother",
           "smooth_tensors"]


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
    dst, src = edges
    E = len(dst)
    bounds = [(s, min(s + CHUNK, E)) for s in range(0, E, CHUNK)]

    def blocks(lo, hi):
        whole = lo == 0 and hi >= len(areas)
        for s, e in bounds:
            d, sr = dst[s:e], src[s:e]
            if not whole:
                keep = (d >= lo) & (d < hi)
                d, sr = d[keep], sr[keep]
            yield d, sr, None

    return _diffuse(normals, areas, dir_max, dir_min, k_max, k_min, dcurv, blocks, int(iterations),
                    len(bounds), progress, E > 600_000, threads=E > _THREADED_PAIRS)


#: rtsc's stand-in for a Gaussian (``diffuse.cc``): ``1 - d²(0.32 - 0.0256 d²) = (1 - 0.16 d²)²``
#: for ``d² = |p_i - p_j|² / σ²`` below 6.25 (2.5 σ), 0 beyond (a smooth, compact bump).
GAUSSIAN_REACH = 2.5
#: receiving vertices per block of :func:`gaussian_tensors` (pairs found with a k-d tree)
GAUSSIAN_BLOCK = 2048


def gaussian_weight(d2):
    """rtsc's Gaussian weight of squared distances in units of σ² (0 at and beyond 2.5 σ)."""
    d2 = np.asarray(d2, dtype=np.float64)
    return np.where(d2 < GAUSSIAN_REACH**2, 1.0 - d2 * (0.32 - d2 * 0.0256), 0.0)


def gaussian_tensors(positions, normals, areas, dir_max, dir_min, k_max, k_min, dcurv, sigma,
                     progress=None):
    """rtsc's ``diffuse_curv`` / ``diffuse_dcurv``: one Gaussian-weighted average of the tensors.

    The same weighted tensor average as :func:`smooth_tensors` (each
    neighbour's tensors rotated into the receiving vertex's frame, weighted by
    ``A_j · max(n_i · n_j, 0)``, the vertex itself by ``A_i``), over every
    vertex within ``2.5 σ`` instead of the 1-ring, each further weighted by
    rtsc's Gaussian :func:`gaussian_weight`.  rtsc reaches those vertices by
    a flood fill across facing neighbours; here they are found by distance
    with a k-d tree (:class:`scipy.spatial.cKDTree`), so two sheets closer
    than ``2.5 σ`` whose normals agree (rare on real meshes) also mix.
    Memory is bounded: the pairs are found and used block by block.

    Parameters
    ----------
    positions : (n, 3) float
    normals, areas, dir_max, dir_min, k_max, k_min, dcurv
        As for :func:`smooth_tensors`.
    sigma : float > 0
        A length (rtsc uses half the feature size).
    progress : bool or None

    Returns
    -------
    dir_max, dir_min, k_max, k_min, dcurv
    """
    from scipy.spatial import cKDTree

    p = np.asarray(positions, dtype=np.float64)
    n = len(p)
    sigma = float(sigma)
    tree = cKDTree(p)
    starts = list(range(0, n, GAUSSIAN_BLOCK))
    reach = GAUSSIAN_REACH * sigma
    itype = np.int32 if n < 2**31 else np.intp

    def blocks(lo, hi):
        for s in starts:
            if s + GAUSSIAN_BLOCK <= lo or s >= hi:
                continue
            s, e = max(s, lo), min(s + GAUSSIAN_BLOCK, n, hi)
            m = cKDTree(p[s:e]).sparse_distance_matrix(tree, reach, output_type="ndarray")
            d = m["i"].astype(itype) + s
            src = m["j"].astype(itype)
            keep = d != src
            d, src, dist = d[keep], src[keep], m["v"][keep]
            order = np.lexsort((src, d))  # a fixed order: the same sums every run
            d, src, g = d[order], src[order], gaussian_weight((dist[order] / sigma) ** 2)
            for a in range(0, len(d), CHUNK):  # cache-sized pieces, as the 1-ring's
                yield d[a:a + CHUNK], src[a:a + CHUNK], g[a:a + CHUNK]

    return _diffuse(normals, areas, dir_max, dir_min, k_max, k_min, dcurv, blocks, 1, len(starts),
                    progress, n > 200_000, threads=n > 20_000)


#: above this many vertex pairs the average runs on several threads (NumPy releases the GIL)
_THREADED_PAIRS = 400_000


def _thread_count() -> int:
    return max(1, min(os.cpu_count() or 1, 4))


def _diffuse(normals, areas, dir_max, dir_min, k_max, k_min, dcurv, blocks, iterations, nblocks,
             progress, big, threads=False):
    """The weighted tensor average shared by :func:`smooth_tensors` and :func:`gaussian_tensors`.

    ``blocks(lo, hi)`` yields ``(dst, src, g)`` for the pairs whose receiving
    vertex is in ``[lo, hi)``, in one fixed order: receiving and sending
    vertices of a block and an extra weight per pair (None: 1).  With
    ``threads``, ranges of receiving vertices are summed on up to four threads;
    every vertex still gets its terms in the same order, so the result is the
    same bit for bit on any number of cores.
    """
    from concurrent.futures import ThreadPoolExecutor

    from .. import _progress

    n = len(areas)
    areas = np.asarray(areas, dtype=np.float64)
    normals = np.asarray(normals, dtype=np.float64)
    dir_max = np.asarray(dir_max, dtype=np.float64)
    dir_min = np.asarray(dir_min, dtype=np.float64)
    k_max = np.asarray(k_max, dtype=np.float64)
    k_min = np.asarray(k_min, dtype=np.float64)
    dcurv = np.asarray(dcurv, dtype=np.float64)
    nt = _thread_count() if threads else 1
    cuts = [n * i // nt for i in range(nt + 1)]
    bar = _progress.bar(iterations * nblocks * nt, "inkedu smoothing", progress=progress, big=big)
    inv = ok = None

    def accumulate(table, frames, lo, hi, rows):
        """The weighted sums (``rows`` of them) for receiving vertices ``lo..hi-1``."""
        acc = np.zeros((rows, hi - lo))
        for d, src, g in blocks(lo, hi):
            S = np.take(table, src, axis=0)                        # (k, 16)
            Md = np.take(frames, d, axis=0).reshape(-1, 3, 1, 3)   # rows X, Y, N
            # R[:, a, b] = (row a of the receiving frame) . (row b of the sending one)
            R = _dot3(Md, S[:, :9].reshape(-1, 1, 3, 3))
            ndot = R[:, 2, 2]
            w = S[:, 15] * np.maximum(ndot, 0.0)
            if g is not None:
                w = w * g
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
            dl = d - lo if lo else d
            np.add.at(acc[0], dl, w * (k1 * u1 * u1 + k2 * v1 * v1))
            np.add.at(acc[1], dl, w * (k1 * u1 * u2 + k2 * v1 * v2))
            np.add.at(acc[2], dl, w * (k1 * u2 * u2 + k2 * v2 * v2))
            dc = project_dcurv((S[:, 11], S[:, 12], S[:, 13], S[:, 14]), (u1, v1, u2, v2))
            for i in range(4):
                np.add.at(acc[3 + i], dl, w * dc[i])
            if rows == 8:  # the weights' sum: the same every iteration
                np.add.at(acc[7], dl, w)
            bar.update()
        return acc

    try:
        for _ in range(iterations):
            # one packed row per vertex, so a gather fetches a vertex's data at once:
            # frame rows X (dir_max), Y (dir_min), N; then k1, k2, dcurv, area
            table = np.empty((n, 16))
            table[:, 0:3], table[:, 3:6], table[:, 6:9] = dir_max, dir_min, normals
            table[:, 9], table[:, 10], table[:, 11:15], table[:, 15] = k_max, k_min, dcurv, areas
            frames = np.ascontiguousarray(table[:, :9])
            rows = 8 if inv is None else 7
            if nt == 1:
                acc = accumulate(table, frames, 0, n, rows)
            else:
                with ThreadPoolExecutor(nt) as ex:
                    parts = list(ex.map(accumulate, [table] * nt, [frames] * nt, cuts[:-1], cuts[1:],
                                        [rows] * nt))
                acc = np.concatenate(parts, axis=1)
                del parts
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
