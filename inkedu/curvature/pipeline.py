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
"""

from __future__ import annotations

import numpy as np

from . import derivative as D
from . import frames as F
from . import tensor as T

__all__ = ["CHUNK", "PROGRESS_MIN_FACES", "run"]

#: faces per block
CHUNK = 1 << 14
#: a progress bar is shown (by default) above this many faces
PROGRESS_MIN_FACES = 200_000


class _NoBar:
    def update(self, n=1):
        pass

    def close(self):
        pass


def _bar(nf, nchunks, progress):
    show = (nf > PROGRESS_MIN_FACES) if progress is None else bool(progress)
    if not show:
        return _NoBar()
    from tqdm.auto import tqdm

    return tqdm(total=3 * nchunks + 1, desc="inkedu curvature", unit="step", leave=False)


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
    px = np.ascontiguousarray(vertices[:, 0])
    py = np.ascontiguousarray(vertices[:, 1])
    pz = np.ascontiguousarray(vertices[:, 2])
    fT_all = np.ascontiguousarray(faces.T)
    bounds = [(s, min(s + CHUNK, nf)) for s in range(0, nf, CHUNK)]
    bar = _bar(nf, len(bounds), progress)
    try:
        # ---- pass 1: normals and areas
        cn = np.empty((3, 3, nf))            # normal contributions, per corner
        corner_area = np.empty((3, nf))
        for s, e in bounds:
            fT = fT_all[:, s:e]
            E = F.face_edges(*F.corner_positions(px, py, pz, fT))
            normal_c, corner_area[:, s:e] = F.normal_and_area_kernel(*E)
            for i, c in enumerate(normal_c):
                cn[i, :, s:e] = c
            bar.update()
        idx = fT_all.ravel()
        nx, ny, nz = F.finish_normals(*(F._scatter(idx, cn[i], nv) for i in range(3)))
        del cn
        pa = F._scatter(idx, corner_area, nv)
        (ux, uy, uz), (vx, vy, vz) = F.tangent_frames(nx, ny, nz)
        inv_pa = np.divide(1.0, pa, out=np.zeros_like(pa), where=pa > 0.0)

        # ---- pass 2: curvature tensors
        kc = np.empty((3, 3, nf))            # weighted (ku, kuv, kv), per corner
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
        k_max, k_min, cphi, sphi = T.diagonalize(*(F._scatter(idx, kc[i], nv) for i in range(3)))
        del kc
        dmax = (cphi * ux + sphi * vx, cphi * uy + sphi * vy, cphi * uz + sphi * vz)
        dmin = (cphi * vx - sphi * ux, cphi * vy - sphi * uy, cphi * vz - sphi * uz)
        bar.update()

        # ---- pass 3: derivative tensors
        cc = np.empty((4, 3, nf))            # weighted dcurv, per corner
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
        cacc = [F._scatter(idx, cc[i], nv) for i in range(4)]
        del cc
    finally:
        bar.close()

    return {
        "normals": np.stack([nx, ny, nz], axis=1),
        "point_areas": pa,
        "k_max": k_max,
        "k_min": k_min,
        "dir_max": np.stack(dmax, axis=1),
        "dir_min": np.stack(dmin, axis=1),
        "dcurv": np.stack(cacc, axis=1),
        "n_dropped_faces": dropped,
    }
