"""Feature *lines* on a mesh, for measuring what the ink passes draw.

The paper's pass 2 inks *regions* (where a value is large); the features it
is compared with are *lines*:

* **suggestive contours** (DeCarlo et al. 2003; Fig. 8): zero crossings of the
  radial curvature ``k_r`` where ``D_w k_r / (n·v)`` is above a threshold,
  on the front side — :func:`suggestive_lines`, built on :func:`isolines`;
* **ridges and valleys** (Ohtake, Belyaev & Seidel 2004, as rtsc draws them;
  Fig. 9): lines where the principal curvature of largest magnitude is
  extremal along its own principal direction, i.e. zero crossings of
  ``D_{e1} k1 = C(e1, e1, e1)`` where ``|k1|`` is large — :func:`ridge_lines`.

:func:`line_mask` draws visible segments into a pixel mask (hidden parts
removed with the renderer's depth image) and :func:`near_lines` measures
how much ink lies near the lines.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ParameterError

__all__ = ["Lines", "isolines", "suggestive_lines", "ridge_lines", "line_mask", "near_lines"]


@dataclass(frozen=True, eq=False)
class Lines:
    """Line segments on a mesh.

    Attributes
    ----------
    segments : (k, 2, 3) float
        End points in mesh coordinates.
    strength : (k,) float
        A per-segment magnitude (e.g. ``|k|`` on a ridge), for thresholds.
    kind : str
    """

    segments: np.ndarray
    strength: np.ndarray
    kind: str = "lines"

    def __len__(self):
        return len(self.segments)

    def total_length(self) -> float:
        """Sum of the segment lengths (mesh units)."""
        if len(self.segments) == 0:
            return 0.0
        return float(np.linalg.norm(self.segments[:, 1] - self.segments[:, 0], axis=1).sum())

    def __repr__(self):
        return f"Lines({self.kind}: {len(self)} segments, length {self.total_length():.4g})"


def isolines(mesh, values, test=None) -> Lines:
    """Zero crossings of a per-vertex value: one segment per face it crosses.

    Parameters
    ----------
    mesh : trimesh.Trimesh, (vertices, faces) or inkedu.curvature.Curvature
    values : (n,) float
    test : (n,) float, optional
        Keep a segment only where this value, interpolated to both end
        points, is positive (rtsc's test for suggestive contours).

    Returns
    -------
    Lines
        ``strength`` is the mean of ``test`` at the end points (1 without a test).
    """
    v, f = _mesh_arrays(mesh)
    val = _per_vertex(values, len(v), "values")
    tv = None if test is None else _per_vertex(test, len(v), "test")
    sign = val > 0
    edges = ((0, 1), (1, 2), (2, 0))
    cross = np.stack([sign[f[:, a]] != sign[f[:, b]] for a, b in edges], 1)
    two = cross.sum(1) == 2  # a zero crossing enters and leaves the face
    ff, cc = f[two], cross[two]
    pts, tes = [], []
    for a, b in edges:
        va, vb = val[ff[:, a]], val[ff[:, b]]
        t = np.abs(va) / np.maximum(np.abs(va) + np.abs(vb), 1e-300)
        pts.append(v[ff[:, a]] * (1 - t[:, None]) + v[ff[:, b]] * t[:, None])
        if tv is not None:
            tes.append(tv[ff[:, a]] * (1 - t) + tv[ff[:, b]] * t)
    order = np.argsort(~cc, axis=1, kind="stable")[:, :2]  # the two crossed edges
    rows = np.arange(len(ff))[:, None]
    seg = np.stack(pts, 1)[rows, order] if len(ff) else np.zeros((0, 2, 3))
    strength = np.ones(len(seg))
    if tv is not None and len(ff):
        te = np.stack(tes, 1)[rows, order]
        keep = (te > 0).all(1)
        seg, strength = seg[keep], te[keep].mean(1)
    return Lines(np.asarray(seg, dtype=np.float64).reshape(-1, 2, 3), strength, "isolines")


def suggestive_lines(curv, camera, sug_thresh=None) -> Lines:
    """rtsc's suggestive contours for a view: ``k_r = 0`` where ``D_w k_r / (n·v) >`` threshold.

    Only front-facing parts (``n·v > 0`` at both ends) are kept.  The test
    is :attr:`inkedu.curvature.PerView.sc_test` (``D_w k_r / (n·v) −
    sug_thresh / feature_size²``).
    """
    from .curvature.view import SUG_THRESH

    pv = curv.per_view(camera, SUG_THRESH if sug_thresh is None else sug_thresh)
    test = np.where(pv.ndotv > 0, pv.sc_test, -1.0)
    lines = isolines(curv, pv.kr, test=test)
    return Lines(lines.segments, lines.strength, "suggestive contours")


def ridge_lines(curv, kind="ridges", threshold=None) -> Lines:
    """Ridge or valley lines from the curvature-derivative tensor (Ohtake et al. 2004, as rtsc).

    A **ridge** is where the principal curvature of largest magnitude,
    ``k1 > 0``, has a maximum along its own principal direction ``e1``: its
    derivative ``D_{e1} k1 = C(e1, e1, e1)`` crosses zero, decreasing.  A
    **valley** is the same for ``k1 < 0`` (a minimum).  In inkedu's
    convention (``k_max >= k_min`` by value) a ridge vertex has
    ``k_max >= |k_min|`` and uses ``e1 = dir_max``, ``C(e1,e1,e1) =
    dcurv[:, 0]``; a valley vertex has ``-k_min > |k_max|`` and uses
    ``dir_min`` and ``dcurv[:, 3]``.

    Per face whose three vertices qualify: ``t_i = ±C(e1,e1,e1)_i · e1_i``
    (independent of the arbitrary sign of ``e1``) points where ``|k1|``
    grows; an edge has a zero crossing where the ``t`` of its ends point
    against each other, and it is the right kind of extremum when they point
    toward each other.  The crossing is placed by linear interpolation of
    ``C(e1,e1,e1)``; segments whose ``|k1|`` is at most ``threshold`` at both
    ends are dropped.

    Parameters
    ----------
    curv : inkedu.curvature.Curvature
    kind : {"ridges", "valleys"}
    threshold : float, optional
        Least ``|k1|`` (1/length); default rtsc's ``0.1 / feature_size``.

    Returns
    -------
    Lines
        ``strength`` is ``|k1|`` at the segment's midpoint.
    """
    if kind not in ("ridges", "valleys"):
        raise ParameterError(f"kind must be 'ridges' or 'valleys', got {kind!r}")
    v = np.asarray(curv.vertices, dtype=np.float64)
    f = np.asarray(curv.faces, dtype=np.int64)
    kmax, kmin = np.asarray(curv.k_max), np.asarray(curv.k_min)
    if kind == "ridges":
        k, e, dk, sign = kmax, np.asarray(curv.dir_max), np.asarray(curv.dcurv)[:, 0], 1.0
        ok = (kmax > 0) & (kmax >= np.abs(kmin))
    else:
        k, e, dk, sign = kmin, np.asarray(curv.dir_min), np.asarray(curv.dcurv)[:, 3], -1.0
        ok = (kmin < 0) & (-kmin > np.abs(kmax))
    thr = 0.1 / curv.feature_size if threshold is None else float(threshold)
    faces = f[ok[f].all(1)]
    if len(faces) == 0:
        return Lines(np.zeros((0, 2, 3)), np.zeros(0), kind)
    tvec = sign * dk[:, None] * e  # points where |k1| increases
    edges = ((0, 1), (1, 2), (2, 0))
    z = []
    for a, b in edges:
        ta, tb = tvec[faces[:, a]], tvec[faces[:, b]]
        d = v[faces[:, b]] - v[faces[:, a]]
        cross = np.einsum("ij,ij->i", ta, tb) <= 0
        # the right flavour: |k1| grows from a toward b, or from b toward a (a maximum in between)
        flavour = (np.einsum("ij,ij->i", ta, d) >= 0) | (np.einsum("ij,ij->i", tb, d) <= 0)
        z.append(cross & flavour)
    z = np.stack(z, 1)
    segs, strengths = [], []
    # exactly two crossings: one segment between them
    two = z.sum(1) == 2
    if two.any():
        ff, zz = faces[two], z[two]
        pts, ks = [], []
        for a, b in edges:
            ea, eb = np.abs(dk[ff[:, a]]), np.abs(dk[ff[:, b]])
            t = ea / np.maximum(ea + eb, 1e-300)
            pts.append(v[ff[:, a]] * (1 - t[:, None]) + v[ff[:, b]] * t[:, None])
            ks.append(np.abs(k[ff[:, a]] * (1 - t) + k[ff[:, b]] * t))
        pts, ks = np.stack(pts, 1), np.stack(ks, 1)
        order = np.argsort(~zz, axis=1, kind="stable")[:, :2]
        rows = np.arange(len(ff))[:, None]
        segs.append(pts[rows, order])
        strengths.append(ks[rows, order])
    # three crossings: each to the face centre (as rtsc)
    three = z.sum(1) == 3
    if three.any():
        ff = faces[three]
        centre = v[ff].mean(1)
        kc = np.abs(k[ff].mean(1))
        for a, b in edges:
            ea, eb = np.abs(dk[ff[:, a]]), np.abs(dk[ff[:, b]])
            t = ea / np.maximum(ea + eb, 1e-300)
            p = v[ff[:, a]] * (1 - t[:, None]) + v[ff[:, b]] * t[:, None]
            segs.append(np.stack([p, centre], 1))
            strengths.append(np.stack([np.abs(k[ff[:, a]] * (1 - t) + k[ff[:, b]] * t), kc], 1))
    seg = np.concatenate(segs) if segs else np.zeros((0, 2, 3))
    st = np.concatenate(strengths) if strengths else np.zeros((0, 2))
    keep = (st > thr).any(1)
    return Lines(seg[keep], st[keep].mean(1), kind)


def line_mask(lines, camera, width, height, depth=None, *, tolerance=None) -> np.ndarray:
    """The pixels a set of segments covers, hidden parts removed.

    Parameters
    ----------
    lines : Lines or (k, 2, 3) array
    camera : inkedu.Camera
    width, height : int
    depth : (h, w) float, optional
        The renderer's depth image (``return_depth=True``): a point is drawn
        only where it is not behind the surface (0 = background, drawn).
    tolerance : float, optional
        How far behind the depth image a point may be and still count as
        visible (default 1 % of the depth range).

    Returns
    -------
    (h, w) bool
    """
    from ._raster import project

    seg = np.asarray(getattr(lines, "segments", lines), dtype=np.float64).reshape(-1, 2, 3)
    mask = np.zeros((height, width), bool)
    if len(seg) == 0:
        return mask
    x, y, _, w = project(camera, seg.reshape(-1, 3), width, height)
    x, y, w = x.reshape(-1, 2), y.reshape(-1, 2), w.reshape(-1, 2)
    length = np.hypot(x[:, 1] - x[:, 0], y[:, 1] - y[:, 0])
    n = np.clip(np.ceil(length * 2).astype(int) + 1, 2, 4096)
    k = np.repeat(np.arange(len(seg)), n)
    t = (np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)) / np.repeat(n - 1, n)
    px = x[k, 0] * (1 - t) + x[k, 1] * t
    py = y[k, 0] * (1 - t) + y[k, 1] * t
    pd = w[k, 0] * (1 - t) + w[k, 1] * t
    col, row = np.floor(px).astype(int), np.floor(py).astype(int)
    inside = (col >= 0) & (col < width) & (row >= 0) & (row < height) & (pd > 0)
    col, row, pd = col[inside], row[inside], pd[inside]
    if depth is not None:
        d = np.asarray(depth, dtype=np.float64)
        if d.shape != (height, width):
            raise ParameterError(f"depth must be ({height}, {width}), got {d.shape}")
        dd = d[row, col]
        tol = tolerance if tolerance is not None else 0.01 * float(np.ptp(d[d > 0])) if (d > 0).any() else 0.0
        visible = (dd <= 0) | (pd <= dd + tol)
        col, row = col[visible], row[visible]
    mask[row, col] = True
    return mask


def near_lines(ink, lines, inside=None, radius=2.0) -> dict:
    """How much ink lies near a set of lines, and how much of the lines has ink near it.

    Parameters
    ----------
    ink : (h, w) bool
        Inked pixels (e.g. ``image < 128`` of a pass-2-only render).
    lines : (h, w) bool
        Line pixels (:func:`line_mask`).
    inside : (h, w) bool, optional
        The pixels of the object (default: all).
    radius : float
        Distance in pixels that counts as "near".

    Returns
    -------
    dict
        ``ink_near_lines`` (share of ink pixels within ``radius`` of a line),
        ``lines_near_ink`` (share of line pixels with ink within ``radius``),
        ``area_near_lines`` (share of the object within ``radius`` of a line:
        what ``ink_near_lines`` would be if ink fell anywhere) and
        ``enrichment`` (the first over the third: > 1 means the ink gathers
        at the lines).
    """
    from scipy.ndimage import distance_transform_edt

    ink = np.asarray(ink, bool)
    ln = np.asarray(lines, bool)
    if ink.shape != ln.shape:
        raise ParameterError(f"ink and lines must have the same shape, got {ink.shape} and {ln.shape}")
    inside = np.ones_like(ink) if inside is None else np.asarray(inside, bool)
    ink = ink & inside
    d_line = distance_transform_edt(~ln) if ln.any() else np.full(ink.shape, np.inf)
    d_ink = distance_transform_edt(~ink) if ink.any() else np.full(ink.shape, np.inf)
    near = d_line <= radius

    def share(a, b):
        n = int(b.sum())
        return float((a & b).sum() / n) if n else float("nan")

    ink_near = share(near, ink)
    area = share(near, inside)
    return {"ink_near_lines": ink_near, "lines_near_ink": share(d_ink <= radius, ln & inside),
            "area_near_lines": area,
            "enrichment": ink_near / area if area and area == area else float("nan")}


# ---------------------------------------------------------------------- helpers
def _mesh_arrays(mesh):
    v = getattr(mesh, "vertices", None)
    f = getattr(mesh, "faces", None)
    if v is None:
        v, f = mesh
    return np.asarray(v, dtype=np.float64), np.asarray(f, dtype=np.int64)


def _per_vertex(a, n, name):
    a = np.asarray(a, dtype=np.float64)
    if a.shape != (n,):
        raise ParameterError(f"{name} must have one value per vertex, shape ({n},); got {a.shape}")
    return a
