"""The chunked, vectorised driver behind :func:`inkedu.curvature.compute`.

Three passes over the faces, each in blocks of ``CHUNK`` faces (bounded
temporaries, a progress bar that moves), with per-vertex work between
them:

1. normals (Max weights) and corner / point areas;
2. per-face curvature fit, projected into vertex frames, accumulated;
   then per-vertex diagonalisation;
3. per-face derivative fit, projected into principal frames, accumulated.

Accumulation uses :func:`numpy.bincount` (a fast scatter-add).  No Python
loop runs over faces or vertices; the only loops are over chunks.

Scale: the passes run on the vertices multiplied by a power of two that
brings the mesh's extent near 1 (exact, see :mod:`inkedu._scale`), and the
results are scaled back (curvature ``∝ 1/s``, point areas ``∝ s²``,
derivatives ``∝ 1/s²``).  A mesh of ordinary size gets bit-for-bit the
unscaled result; a mesh at 1e-140 or 1e140 no longer under- or overflows.
Outside ``EXTENT_RANGE`` the point areas or derivatives themselves do not
fit a float64, and :func:`run` refuses with a :class:`~inkedu.MeshError`.
"""

from __future__ import annotations

import numpy as np

from .. import _progress
from .._scale import extent_exponent, half_extent
from ..errors import MeshError
from . import derivative as D
from . import frames as F
from . import tensor as T

__all__ = ["CHUNK", "EXTENT_RANGE", "PROGRESS_MIN_FACES", "run"]

#: faces per block
CHUNK = 1 << 14
#: a progress bar is shown (by default) above this many faces
PROGRESS_MIN_FACES = 200_000
#: largest mesh extents whose point areas (``∝ s²``) and curvature
#: derivatives (``∝ 1/s²``) still fit a float64
EXTENT_RANGE = (1e-150, 1e153)


def _bar(nf, nchunks, progress):
    return _progress.bar(3 * nchunks + 1, "inkedu curvature", progress=progress,
                         big=nf > PROGRESS_MIN_FACES)


def _exponent(vertices) -> int:
    """The power of two the passes divide the vertices by (see the module docstring)."""
    extent = 2.0 * half_extent(vertices)
    lo, hi = EXTENT_RANGE
    if extent > 0.0 and not (lo <= extent <= hi):
        raise MeshError(
            f"the mesh's largest extent is {extent:.3g}: curvature (point areas grow as its "
            f"square, derivatives shrink as its inverse square) only fits a float64 for sizes "
            f"between {lo:g} and {hi:g}. Scale the mesh first (e.g. mesh.apply_scale"
            f"({1.0 / extent:.0e})); the pictures do not depend on the scale")
    return extent_exponent(vertices) if extent > 0.0 else 0


def run(vertices, faces, progress=None):
    """Compute every per-vertex array of a :class:`~inkedu.curvature.Curvature`.

    Parameters
    ----------
    vertices : (n, 3) float64, C-contiguous
    faces : (m, 3) intp, validated (indices in range)
    progress : bool or None
        Show a tqdm bar (None: only above ``PROGRESS_MIN_FACES`` faces).

    Returns
    -------
    dict
        ``normals (n,3)``, ``point_areas (n,)``, ``k_max``, ``k_min``,
        ``dir_max``, ``dir_min (n,3)``, ``dcurv (n,4)``, and diagnostics
        ``n_dropped_faces`` (faces whose fit failed).
    """
    nv = len(vertices)
    nf = len(faces)
    p2 = _exponent(vertices)
    if p2:
        vertices = np.ldexp(vertices, -p2)  # exact; scaled back below
    px = np.ascontiguousarray(vertices[:, 0])
    py = np.ascontiguousarray(vertices[:, 1])
    pz = np.ascontiguousarray(vertices[:, 2])
    fT_all = np.ascontiguousarray(faces.T)
    bounds = [(s, min(s + CHUNK, nf)) for s in range(0, nf, CHUNK)]
    bar = _bar(nf, len(bounds), progress)
    try:
        # one buffer for the per-corner terms of all three passes: fresh pages of a
        # big array cost as much as filling them (page faults), so they are reused
        buf = np.empty((4, 3, nf))
        # ---- pass 1: normals and areas
        cn = buf[:3]                         # normal contributions, per corner
        corner_area = np.empty((3, nf))
        for s, e in bounds:
            fT = fT_all[:, s:e]
            E = F.face_edges(*F.corner_positions(px, py, pz, fT))
            normal_c, corner_area[:, s:e] = F.normal_and_area_kernel(*E)
            for i, c in enumerate(normal_c):
                cn[i, :, s:e] = c
            bar.update()
        idx = fT_all.ravel()
        nx, ny, nz = F.finish_normals(*(F.scatter_sum(idx, cn[i], nv) for i in range(3)))
        del cn
        pa = F.scatter_sum(idx, corner_area, nv)
        (ux, uy, uz), (vx, vy, vz) = F.tangent_frames(nx, ny, nz)
        inv_pa = np.divide(1.0, pa, out=np.zeros_like(pa), where=pa > 0.0)

        # ---- pass 2: curvature tensors
        kc = buf[:3]                         # weighted (ku, kuv, kv), per corner
        saved = []
        dropped = 0
        for s, e in bounds:
            fT = fT_all[:, s:e]
            E = F.face_edges(*F.corner_positions(px, py, pz, fT))
            ff = T.face_frames(*E)
            u1, v1, u2, v2, nt, nb = T.corner_rotations(
                ff, np.take(nx, fT), np.take(ny, fT), np.take(nz, fT),
                np.take(ux, fT), np.take(uy, fT), np.take(uz, fT), (vx, vy, vz), fT)
            efg, ok = T.fit_face_curvature(ff, nt, nb)
            wt = corner_area[:, s:e] * np.take(inv_pa, fT)
            if not ok.all():
                dropped += int(np.count_nonzero(~ok))
                wt[:, ~ok] = 0.0
            for i, k in enumerate(T.project_curvature(efg, (u1, v1, u2, v2))):
                np.multiply(k, wt, out=kc[i, :, s:e])
            # keep what pass 3 needs (cheap to keep, costly to redo)
            saved.append((ff, (u1, v1, u2, v2), wt))
            bar.update()
        k_max, k_min, cphi, sphi = T.diagonalize(*(F.scatter_sum(idx, kc[i], nv) for i in range(3)))
        del kc
        dmax = (cphi * ux + sphi * vx, cphi * uy + sphi * vy, cphi * uz + sphi * vz)
        dmin = (cphi * vx - sphi * ux, cphi * vy - sphi * uy, cphi * vz - sphi * uz)
        bar.update()

        # ---- pass 3: derivative tensors
        cc = buf                             # weighted dcurv, per corner
        for (s, e), (ff, Q, wt) in zip(bounds, saved):
            fT = fT_all[:, s:e]
            Qp = D.principal_rotations(Q, np.take(cphi, fT), np.take(sphi, fT))
            fcurv = D.face_curvature_in_face_frame(Qp, np.take(k_max, fT), np.take(k_min, fT))
            C, ok = D.fit_face_dcurv(ff, fcurv)
            w = wt if ok.all() else np.where(ok, wt, 0.0)
            for i, c in enumerate(D.project_dcurv(C, Qp)):
                np.multiply(c, w, out=cc[i, :, s:e])
            bar.update()
        saved.clear()
        cacc = [F.scatter_sum(idx, cc[i], nv) for i in range(4)]
        del cc, buf
    finally:
        bar.close()

    dcurv = np.stack(cacc, axis=1)
    if p2:  # back to the caller's units: k ∝ 1/s, areas ∝ s², dcurv ∝ 1/s²
        k_max, k_min = np.ldexp(k_max, -p2), np.ldexp(k_min, -p2)
        pa = np.ldexp(pa, 2 * p2)
        dcurv = np.ldexp(dcurv, -2 * p2)
    return {
        "normals": np.stack([nx, ny, nz], axis=1),
        "point_areas": pa,
        "k_max": k_max,
        "k_min": k_min,
        "dir_max": np.stack(dmax, axis=1),
        "dir_min": np.stack(dmin, axis=1),
        "dcurv": dcurv,
        "n_dropped_faces": dropped,
    }
