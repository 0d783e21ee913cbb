"""Mesh loading and preparation: the first step of the pipeline.

:func:`load_mesh` turns whatever a user has (a file in any format trimesh
reads, a :class:`trimesh.Trimesh`, or ``(vertices, faces)`` arrays) into a
:class:`trimesh.Trimesh` that the curvature estimator can trust:

* coincident vertices are merged **ignoring texture and normal seams** (an
  OBJ exporter splits a vertex wherever its UV or normal changes, which would
  cut the surface into patches and ruin curvature along the cuts);
* unreferenced vertices are dropped;
* the winding is made consistent and outward (a closed mesh with negative
  volume is inverted), so normals point out and a sphere's curvature is
  positive.

Problems that make a mesh unusable raise :class:`inkedu.MeshError` with a
message that says what to do; problems inkedu can live with (open
boundaries, non-manifold edges, degenerate faces) are kept and reported in a
:class:`MeshReport`, available as ``mesh.metadata["inkedu_report"]``.

Examples
--------
>>> import numpy as np, inkedu
>>> v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
>>> f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
>>> mesh = inkedu.load_mesh((v, f))
>>> print(inkedu.mesh.report(mesh).watertight)
True
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import trimesh

from . import _progress
from ._scale import extent_exponent, half_extent
from .errors import MeshError

__all__ = ["DEGENERATE_AREA", "MERGE_TOLERANCE", "MeshReport", "load_mesh", "mesh_suffixes", "orient_faces",
           "report", "validate_arrays"]

_REPORT_KEY = "inkedu_report"

#: Vertices closer than this fraction of the mesh's largest extent are merged
#: (they round to the same cell of a grid that fine).  Relative, so a mesh
#: merges the same vertices at any scale.
MERGE_TOLERANCE = 1e-8
#: A face whose area is at most this fraction of the largest extent squared
#: is counted as degenerate.
DEGENERATE_AREA = 1e-12
#: faces per block of the area / volume pass (bounded temporaries)
_CHUNK = 1 << 18
#: above this many faces (or a file above ``PROGRESS_MIN_BYTES``) loading shows a bar
PROGRESS_MIN_FACES = 200_000
PROGRESS_MIN_BYTES = 16 << 20

# trimesh mesh formats that hold no triangles (point clouds)
_POINT_FORMATS = frozenset({"xyz"})


def mesh_suffixes() -> frozenset:
    """File suffixes :func:`load_mesh` reads as triangle meshes, lower case with the dot.

    trimesh's mesh loaders (``.obj``, ``.ply``, ``.stl``, ``.off``, ``.glb``,
    ``.gltf``, ...) less point-cloud formats; used to pick mesh files out of a
    folder (``inkedu batch``).  Any file can still be given to
    :func:`load_mesh` by name: trimesh decides from its content.

    Examples
    --------
    >>> from inkedu.mesh import mesh_suffixes
    >>> {".obj", ".ply", ".stl", ".off"} <= mesh_suffixes()
    True
    """
    from trimesh.exchange.load import mesh_formats

    return frozenset("." + f.lower() for f in mesh_formats()
                     if f.isalnum() and f.lower() not in _POINT_FORMATS)


@dataclass(frozen=True)
class MeshReport:
    """What :func:`load_mesh` found and repaired.

    Attributes
    ----------
    source : str
        Where the mesh came from (a path, ``"Trimesh"`` or ``"arrays"``).
    n_vertices, n_faces : int
        Size of the returned mesh.
    input_vertices, input_faces : int
        Size as read, before any repair.
    merged_vertices : int
        Vertices removed by merging coincident positions (texture/normal
        seams of OBJ files, duplicated corners of STL files).
    dropped_unreferenced : int
        Vertices used by no face, removed.
    collapsed_faces : int
        Faces removed because two of their corners merged into one vertex.
    flipped_faces : int
        Faces whose winding was flipped to agree with their neighbours.
    inverted : bool
        True when the whole mesh was turned inside out (it was closed with
        negative volume).
    boundary_edges : int
        Edges used by exactly one face (the mesh has holes or is open).
    nonmanifold_edges : int
        Edges shared by more than two faces.
    degenerate_faces : int
        Faces with (near) zero area; they are kept and contribute nothing.
    duplicate_faces : int
        Faces using the same three vertices as an earlier face.
    bodies : int
        Number of connected components.
    watertight : bool
        Closed and manifold (every edge shared by exactly two faces).
    prepared : bool
        False when ``prepare=False`` kept the input exactly.
    warnings : tuple of str
        Plain-language notes on anything unusual.
    """

    source: str
    n_vertices: int
    n_faces: int
    input_vertices: int
    input_faces: int
    merged_vertices: int = 0
    dropped_unreferenced: int = 0
    collapsed_faces: int = 0
    flipped_faces: int = 0
    inverted: bool = False
    boundary_edges: int = 0
    nonmanifold_edges: int = 0
    degenerate_faces: int = 0
    duplicate_faces: int = 0
    bodies: int = 1
    watertight: bool = False
    prepared: bool = True
    warnings: tuple = field(default_factory=tuple)

    def __str__(self) -> str:
        lines = [
            f"MeshReport for {self.source}",
            f"  {self.n_vertices:,} vertices, {self.n_faces:,} faces "
            f"(read {self.input_vertices:,} vertices, {self.input_faces:,} faces)",
        ]
        if self.prepared:
            lines += [
                f"  merged coincident vertices: {self.merged_vertices:,}",
                f"  dropped unreferenced vertices: {self.dropped_unreferenced:,}",
                f"  removed collapsed faces: {self.collapsed_faces:,}",
                f"  faces re-wound to agree with neighbours: {self.flipped_faces:,}",
                f"  turned inside out (was inverted): {'yes' if self.inverted else 'no'}",
            ]
        else:
            lines.append("  kept exactly as given (prepare=False)")
        lines += [
            f"  watertight: {'yes' if self.watertight else 'no'}"
            f" ({self.boundary_edges:,} boundary edges, "
            f"{self.nonmanifold_edges:,} non-manifold edges)",
            f"  degenerate faces: {self.degenerate_faces:,}, duplicate faces: "
            f"{self.duplicate_faces:,}, connected parts: {self.bodies:,}",
        ]
        lines += [f"  note: {w}" for w in self.warnings]
        return "\n".join(lines)

    def _repr_pretty_(self, p, cycle):  # IPython pretty printer
        p.text(str(self))


def validate_arrays(vertices, faces, *, what: str = "mesh") -> tuple[np.ndarray, np.ndarray]:
    """Check and convert vertex and face arrays.

    Parameters
    ----------
    vertices : (n, 3) array_like of float
        Vertex positions.
    faces : (m, 3) array_like of int
        Triangle vertex indices, each in ``[0, n)``.
    what : str
        Name used in error messages.

    Returns
    -------
    vertices : (n, 3) float64
    faces : (m, 3) int64

    Raises
    ------
    MeshError
        On wrong shapes, non-finite coordinates, empty arrays or indices out
        of range.
    """
    try:
        v = np.asarray(vertices, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise MeshError(f"{what}: vertices must be numbers, an (n, 3) array ({exc})") from None
    try:
        f_raw = np.asarray(faces)
    except (TypeError, ValueError) as exc:  # pragma: no cover - ragged lists
        raise MeshError(f"{what}: faces must be an (m, 3) array of vertex indices ({exc})") from None
    if v.ndim != 2 or v.shape[1] != 3:
        raise MeshError(
            f"{what}: vertices must have shape (n, 3), got {v.shape}; "
            "pass one x, y, z row per vertex"
        )
    if v.shape[0] == 0:
        raise MeshError(f"{what}: the mesh has no vertices; it is empty")
    if f_raw.size == 0:
        raise MeshError(
            f"{what}: the mesh has no faces; a point cloud cannot be rendered "
            "with shading - give triangles (faces)"
        )
    if f_raw.ndim != 2 or f_raw.shape[1] != 3:
        raise MeshError(
            f"{what}: faces must have shape (m, 3) (triangles), got {f_raw.shape}; "
            "triangulate polygons first (trimesh does this when loading files)"
        )
    if not np.issubdtype(f_raw.dtype, np.integer):
        if not np.issubdtype(f_raw.dtype, np.floating) or not np.all(np.isfinite(f_raw)) or np.any(
            f_raw != np.round(f_raw)
        ):
            raise MeshError(f"{what}: faces must hold whole-number vertex indices")
    f = f_raw.astype(np.int64)  # a copy: the mesh never shares the caller's face array
    lo, hi = int(f.min()), int(f.max())
    if lo < 0 or hi >= v.shape[0]:
        raise MeshError(
            f"{what}: face indices must lie in [0, {v.shape[0] - 1}] (there are "
            f"{v.shape[0]} vertices), found {lo}..{hi}"
        )
    with np.errstate(over="ignore", invalid="ignore"):
        total = v.sum()
    if np.isfinite(total):  # one pass in the usual case (a NaN or inf makes the sum non-finite)
        return v, f
    bad = ~np.isfinite(v).all(axis=1)
    if bad.any():
        raise MeshError(
            f"{what}: {int(bad.sum())} vertices have NaN or infinite coordinates "
            f"(first at index {int(np.flatnonzero(bad)[0])}); fix or remove them"
        )
    return v, f


def _read_file(path: Path) -> trimesh.Trimesh:
    if not path.exists():
        raise MeshError(f"mesh file not found: {path}. Check the path (relative paths start at {Path.cwd()})")
    if path.is_dir():
        raise MeshError(f"{path} is a folder, not a mesh file")
    if path.stat().st_size == 0:
        raise MeshError(f"{path} is an empty file")
    try:
        loaded = trimesh.load(str(path), process=False)
    except Exception as exc:  # trimesh raises many kinds for unreadable input
        kind = path.suffix.lower() or "(no extension)"
        supported = ", ".join(sorted(trimesh.available_formats())[:12])
        raise MeshError(
            f"could not read {path} as a mesh ({type(exc).__name__}: {exc}). "
            f"Is it really a {kind} mesh file? trimesh reads e.g. {supported}, ..."
        ) from None
    if isinstance(loaded, trimesh.Scene):
        geoms = [g for g in loaded.dump() if isinstance(g, trimesh.Trimesh) and len(g.faces)]
        if not geoms:
            if any(isinstance(g, trimesh.PointCloud) for g in loaded.geometry.values()):
                raise MeshError(f"{path} holds a point cloud, not a mesh: it has no faces to shade")
            raise MeshError(f"{path} contains no triangles (an empty scene or only lines/points)")
        loaded = trimesh.util.concatenate(geoms) if len(geoms) > 1 else geoms[0]
    if isinstance(loaded, trimesh.PointCloud):
        raise MeshError(f"{path} holds a point cloud, not a mesh: it has no faces to shade")
    if not isinstance(loaded, trimesh.Trimesh):
        raise MeshError(f"{path} holds a {type(loaded).__name__}, not a triangle mesh")
    if len(loaded.faces) == 0:
        raise MeshError(f"{path} contains no triangles (no faces); a point cloud cannot be shaded")
    return loaded


# ---------------------------------------------------------------------------
# the edge table: one sort of the half-edges serves every question below
# ---------------------------------------------------------------------------
def _bits(n: int) -> int:
    """Bits needed for the values 0 .. n-1."""
    return max(1, int(n - 1).bit_length())


def _stable_order(keys) -> np.ndarray:
    """Indices that sort rows by ``keys[0]``, then ``keys[1]``, ... (stable).

    ``keys`` is a list of ``(values, nbits)`` with non-negative integer
    ``values < 2**nbits``.  Least-significant keys first, as many as fit are
    packed with the row index into one int64 and sorted with
    :func:`numpy.sort` (several times faster than :func:`numpy.argsort` on
    the tens of millions of half-edges of a big mesh); the row index in the
    low bits makes each pass stable.
    """
    n = len(keys[0][0])
    ib = _bits(n)
    groups, cur, used = [], [], 0
    for values, nb in reversed(keys):  # least significant first
        if cur and used + nb + ib > 63:
            groups.append(cur)
            cur, used = [], 0
        cur.append((values, nb))
        used += nb
    groups.append(cur)
    order = None
    index = np.arange(n, dtype=np.int64)
    for grp in groups:
        packed = None
        shift = 0
        for values, nb in grp:
            col = values if order is None else np.take(values, order)
            col = col.astype(np.int64)  # a fresh array: shifted and or-ed in place below
            if shift:
                col <<= np.int64(shift)
            packed = col if packed is None else np.bitwise_or(packed, col, out=packed)
            shift += nb
        if shift + ib <= 63:
            packed <<= np.int64(ib)
            packed |= index
            packed.sort()
            packed &= np.int64((1 << ib) - 1)
            p = packed
        else:  # one key wider than a packed sort allows
            p = np.argsort(packed, kind="stable")
        order = p if order is None else np.take(order, p)
    return order


@dataclass
class _Edges:
    """Half-edges ``h = 3 f + c`` (``faces[f, c] -> faces[f, c+1]``), grouped by edge."""

    order: np.ndarray      # half-edges sorted by (low vertex, high vertex)
    starts: np.ndarray     # first position in ``order`` of each edge
    counts: np.ndarray     # half-edges per edge
    forward: np.ndarray    # (3m,) bool: the half-edge runs low -> high
    fa: np.ndarray         # faces joined across manifold edges (exactly two half-edges)
    fb: np.ndarray
    disagree: np.ndarray   # (links,) bool: the two faces walk their edge the same way
    duplicate_faces: int

    @property
    def boundary(self) -> int:
        return int(np.count_nonzero(self.counts == 1))

    @property
    def nonmanifold(self) -> int:
        return int(np.count_nonzero(self.counts > 2))


def _duplicate_count(faces: np.ndarray) -> int:
    """How many faces repeat the vertex set of an earlier face (few faces: any method)."""
    if len(faces) < 2:
        return 0
    fs = np.sort(faces, axis=1)
    order = np.lexsort(fs.T[::-1])
    srt = fs[order]
    return int(np.count_nonzero(np.all(srt[1:] == srt[:-1], axis=1)))


def _edges(faces: np.ndarray, n: int) -> _Edges:
    m = len(faces)
    f = faces.astype(np.int32 if n < 2**31 else np.int64, copy=False)  # half the bytes to move
    a = f.ravel()
    b = np.empty_like(a)  # b[3f + c] = faces[f, c + 1]: two strided copies, no fancy index
    b[:-1] = a[1:]
    b[2::3] = a[0::3]
    lo = np.minimum(a, b)
    hi = np.maximum(a, b)
    forward = a < b
    del a, b
    vb = _bits(n)
    order = _stable_order([(lo, vb), (hi, vb)])
    key = lo.astype(np.int64)
    key *= np.int64(n)
    key += hi
    del lo, hi
    key_s = np.take(key, order)
    del key
    new = np.empty(len(order), dtype=bool)
    new[0] = True
    np.not_equal(key_s[1:], key_s[:-1], out=new[1:])
    del key_s
    starts = np.flatnonzero(new)
    del new
    counts = np.diff(np.append(starts, len(order)))
    pair = starts[counts == 2]
    ha, hb = np.take(order, pair), np.take(order, pair + 1)
    fa, fb = ha // 3, hb // 3
    keep = fa != fb
    ha, hb, fa, fb = ha[keep], hb[keep], fa[keep], fb[keep]
    disagree = np.take(forward, ha) == np.take(forward, hb)  # neighbours agree when they walk it in opposite directions

    # duplicate faces (same vertex set) share every edge: across a manifold edge
    # the two faces then have the same third corner; across a non-manifold edge
    # anything goes.  Only those candidates are compared.
    a = f.ravel()
    third = np.empty_like(a)  # the corner opposite half-edge h: faces[f, c + 2]
    third[1:] = a[:-1]
    third[0::3] = a[2::3]
    same = np.take(third, ha) == np.take(third, hb)
    cand = [fa[same], fb[same]]
    multi = np.flatnonzero(counts > 2)
    if len(multi):
        runs = np.repeat(starts[multi], counts[multi]) + (np.arange(int(counts[multi].sum()))
                                                           - np.repeat(np.cumsum(counts[multi]) - counts[multi],
                                                                       counts[multi]))
        cand.append(np.take(order, runs) // 3)
    cand = np.unique(np.concatenate(cand)) if any(len(c) for c in cand) else np.zeros(0, np.int64)
    duplicate = _duplicate_count(f[cand]) if len(cand) else 0
    if duplicate:  # two copies of a face share all three edges: one link per face pair
        pk = _stable_order([(np.minimum(fa, fb), _bits(m)), (np.maximum(fa, fb), _bits(m))])
        lo_f, hi_f = np.minimum(fa, fb)[pk], np.maximum(fa, fb)[pk]
        first = np.ones(len(pk), dtype=bool)
        first[1:] = (lo_f[1:] != lo_f[:-1]) | (hi_f[1:] != hi_f[:-1])
        sel = np.sort(pk[first])
        fa, fb, disagree = fa[sel], fb[sel], disagree[sel]
    return _Edges(order=order, starts=starts, counts=counts, forward=forward, fa=fa, fb=fb,
                  disagree=disagree, duplicate_faces=duplicate)


def _parts(edges: _Edges, m: int) -> tuple[int, np.ndarray]:
    """Connected parts of the faces across manifold edges: ``(count, labels (m,))``."""
    from scipy import sparse
    from scipy.sparse import csgraph

    if len(edges.fa) == 0:
        return m, np.arange(m)
    g = sparse.coo_matrix((np.ones(len(edges.fa), dtype=np.int8), (edges.fa, edges.fb)),
                          shape=(m, m)).tocsr()
    n_parts, labels = csgraph.connected_components(g, directed=False)
    return int(n_parts), labels


def _face_geometry(vn: np.ndarray, faces: np.ndarray):
    """Twice the area and the signed volume term of each face, in chunks.

    ``vn`` are the normalised vertices (largest extent in [0.5, 1)), so
    nothing overflows at any input scale.
    """
    m = len(faces)
    area2 = np.empty(m)
    vol = np.empty(m)
    centre = vn.mean(axis=0)
    for s in range(0, m, _CHUNK):
        t = np.take(vn, faces[s:s + _CHUNK], axis=0)  # (k, 3, 3)
        c = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
        area2[s:s + _CHUNK] = np.sqrt(np.einsum("ij,ij->i", c, c))
        # (p0-o).((p1-o) x (p2-o)) = (p0-o).((p1-p0) x (p2-p0)): the same cross product
        vol[s:s + _CHUNK] = np.einsum("ij,ij->i", t[:, 0] - centre, c)
    return area2, vol


def _normalised(vertices: np.ndarray) -> np.ndarray:
    """The vertices times a power of two that brings their extent into [0.5, 1) (exact)."""
    return np.ldexp(vertices, -extent_exponent(vertices))


def _describe(vertices, faces, edges=None, geometry=None, parts=None, **known) -> dict:
    faces = np.asarray(faces, dtype=np.int64)
    v = np.asarray(vertices, dtype=np.float64)
    if edges is None:
        edges = _edges(faces, len(v))
    if geometry is None:
        geometry = _face_geometry(_normalised(v), faces)
    if parts is None:
        parts = _parts(edges, len(faces))
    area2 = geometry[0]
    extent = 2.0 * half_extent(_normalised(v))  # in normalised units
    degenerate = int(np.count_nonzero(0.5 * area2 <= DEGENERATE_AREA * extent * extent))
    boundary, nonmanifold = edges.boundary, edges.nonmanifold
    duplicate = edges.duplicate_faces
    info = {
        "n_vertices": len(v),
        "n_faces": len(faces),
        "boundary_edges": boundary,
        "nonmanifold_edges": nonmanifold,
        "degenerate_faces": degenerate,
        "duplicate_faces": duplicate,
        "bodies": parts[0],
        "watertight": bool(boundary == 0 and nonmanifold == 0),
    }
    info.update(known)
    warnings = []
    if boundary:
        warnings.append(f"the mesh is open ({boundary} boundary edges); curvature near holes is less reliable")
    if nonmanifold:
        warnings.append(f"{nonmanifold} edges are shared by more than two faces (non-manifold)")
    if degenerate:
        warnings.append(f"{degenerate} faces have zero area; they are kept but ignored by curvature")
    if duplicate:
        warnings.append(f"{duplicate} faces repeat an earlier face")
    info["warnings"] = tuple(warnings)
    return info


def _flip_parity(edges: _Edges, m: int, labels: np.ndarray) -> np.ndarray:
    """Per face, whether it must flip to agree with the root of its part (int8 0/1).

    A breadth-first spanning forest over the manifold links
    (:func:`scipy.sparse.csgraph.breadth_first_order` from a virtual root
    joined to one face of every part); each face's parity is the XOR of
    "neighbour disagrees" along its tree path, found by pointer jumping in
    ``O(log depth)`` array passes.
    """
    from scipy import sparse
    from scipy.sparse import csgraph

    fa, fb, disagree = edges.fa, edges.fb, edges.disagree
    roots = np.unique(labels, return_index=True)[1]
    rows = np.r_[fa, np.full(len(roots), m)]
    cols = np.r_[fb, roots]
    big = sparse.coo_matrix((np.ones(len(rows), dtype=np.int8), (rows, cols)),
                            shape=(m + 1, m + 1)).tocsr()
    _, pred = csgraph.breadth_first_order(big, m, directed=False, return_predecessors=True)
    pred = pred[:m].astype(np.int64)
    # relation of each face to its tree parent (virtual-root links relate as 0)
    rel_lookup = sparse.coo_matrix((disagree.astype(np.float64) + 1.0, (fa, fb)), shape=(m, m)).tocsr()
    rel_lookup = rel_lookup + rel_lookup.T
    parity = np.zeros(m + 1, dtype=np.int8)
    child = np.flatnonzero(pred < m)
    if len(child):
        parity[child] = (np.asarray(rel_lookup[pred[child], child]).ravel() - 1).astype(np.int8)
    up = np.r_[np.where(pred < m, pred, m), m]
    while True:  # pointer jumping: parity becomes the XOR along the path to the root
        parity ^= parity[up]
        nxt = up[up]
        if np.array_equal(nxt, up):
            break
        up = nxt
    return parity[:m]


def orient_faces(vertices: np.ndarray, faces: np.ndarray, *, _analysis=None) -> tuple[np.ndarray, int, bool]:
    """Make the winding consistent across every edge, and outward on closed parts.

    A vectorised replacement of a face-by-face flood fill.  Faces are
    joined across manifold edges (found by one sort of the half-edges).
    When every pair of neighbours already agrees — the usual case — nothing
    is propagated; otherwise a breadth-first spanning forest gives each face
    its flip parity (pointer jumping, ``O(log depth)`` array passes).
    Within each connected part the orientation held by most of the area
    wins; a closed part with negative signed volume is then turned inside
    out.  Open parts keep the majority orientation of the input (for a
    height field or a scan, the author's winding is the best guess of
    "outside").  Areas and volumes are computed on the vertices scaled by a
    power of two, so any finite coordinates work.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int

    Returns
    -------
    faces : (m, 3) int64
        Re-wound faces (same vertices, same face order).
    flipped : int
        Faces re-wound to agree with their neighbours.
    inverted : bool
        True when a closed part was turned inside out.
    """
    faces = np.array(faces, dtype=np.int64, copy=True)
    m = len(faces)
    vertices = np.asarray(vertices, dtype=np.float64)
    if _analysis is None:
        edges = _edges(faces, len(vertices))
        geometry = _face_geometry(_normalised(vertices), faces)
        parts = _parts(edges, m)
    else:
        edges, geometry, parts = _analysis
    n_parts, labels = parts
    area2, vol = geometry
    if edges.disagree.any():
        parity = _flip_parity(edges, m, labels)
        weight = area2 + 1e-300  # zero-area faces still vote
        flipped_area = np.bincount(labels, weights=weight * parity, minlength=n_parts)
        total_area = np.bincount(labels, weights=weight, minlength=n_parts)
        base = (flipped_area > 0.5 * total_area).astype(np.int8)  # majority orientation per part
        flip = (parity ^ base[labels]).astype(bool)
    else:
        flip = np.zeros(m, dtype=bool)
    flipped = int(np.count_nonzero(flip))
    if flipped:
        faces[flip] = faces[flip][:, ::-1]
        vol = np.where(flip, -vol, vol)  # reversing a face negates its volume term

    # closed parts (no boundary edge) must have positive signed volume
    boundary_faces = edges.order[edges.starts[edges.counts == 1]] // 3
    open_part = np.zeros(n_parts, bool)
    open_part[labels[boundary_faces]] = True
    part_vol = np.bincount(labels, weights=vol, minlength=n_parts)
    invert_part = (~open_part) & (part_vol < 0)
    if invert_part.any():
        sel = invert_part[labels]
        faces[sel] = faces[sel][:, ::-1]
    return faces, flipped, bool(invert_part.any())


def _merge_map(vn: np.ndarray, referenced: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Which referenced vertices coincide (scale-relative), as trimesh's ``merge_vertices``.

    Positions are rounded to a grid of ``MERGE_TOLERANCE`` times the largest
    extent; vertices in the same cell merge into the first of them (input
    order is kept, so a mesh without duplicates is returned unchanged).

    Returns
    -------
    keep : (k,) int
        Old indices of the vertices that stay, in input order.
    new_index : (n,) int
        For every old vertex (referenced or not) its new index (-1: dropped).
    """
    idx = np.flatnonzero(referenced)
    p = vn[idx]
    step = MERGE_TOLERANCE * 2.0 * half_extent(p) if len(p) else 0.0
    n = len(vn)
    new_index = np.full(n, -1, dtype=np.int64)
    if len(idx) == 0:
        return idx, new_index
    if step > 0.0:
        q = np.rint((p - p.min(axis=0)) / step).astype(np.int64)
    else:  # every vertex at one point
        q = np.zeros(p.shape, dtype=np.int64)
    # fast path: equal cells have equal hashes, so distinct sorted hashes prove
    # that nothing merges (the usual case for an indexed file)
    h = q[:, 0] * np.int64(-7046029254386353131)
    h ^= q[:, 1] * np.int64(-4658895280553007687)
    h ^= q[:, 2] * np.int64(1442695040888963407)
    h.sort()
    if not np.any(h[1:] == h[:-1]):
        new_index[idx] = np.arange(len(idx))
        return idx, new_index
    del h
    qb = _bits(int(q.max()) + 1)
    order = _stable_order([(q[:, 0], qb), (q[:, 1], qb), (q[:, 2], qb)])
    qs = q[order]
    new = np.empty(len(order), dtype=bool)
    new[0] = True
    new[1:] = np.any(qs[1:] != qs[:-1], axis=1)
    if new.all():  # nothing coincides
        new_index[idx] = np.arange(len(idx))
        return idx, new_index
    group = np.cumsum(new) - 1
    first = order[new]  # the earliest member of each cell (the sort is stable)
    rep = np.empty(len(idx), dtype=np.int64)
    rep[order] = first[group]  # representative of each referenced vertex (local index)
    keep_local = np.flatnonzero(rep == np.arange(len(idx)))
    local_new = np.full(len(idx), -1, dtype=np.int64)
    local_new[keep_local] = np.arange(len(keep_local))
    new_index[idx] = local_new[rep]
    return idx[keep_local], new_index


def _prepare(v: np.ndarray, f: np.ndarray, bar) -> tuple[trimesh.Trimesh, dict, tuple]:
    n_in = len(v)
    vn = _normalised(v)
    referenced = np.zeros(n_in, dtype=bool)
    referenced[f.ravel()] = True
    keep, new_index = _merge_map(vn, referenced)
    dropped = int(n_in - np.count_nonzero(referenced))
    merged = int(np.count_nonzero(referenced)) - len(keep)
    if len(keep) != n_in or merged:
        f = new_index[f]
        v, vn = v[keep], vn[keep]
    # faces whose corners merged into one another are no longer triangles
    collapsed = (f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 0] == f[:, 2])
    n_collapsed = int(np.count_nonzero(collapsed))
    if n_collapsed == len(f):
        raise MeshError(
            "no faces are left after cleaning the mesh: every triangle collapsed when "
            "coincident vertices were merged, so it has nothing to render"
        )
    if n_collapsed:
        f = f[~collapsed]
        used = np.zeros(len(v), dtype=bool)
        used[f.ravel()] = True
        if not used.all():
            remap = np.cumsum(used) - 1
            f = remap[f]
            v, vn = v[used], vn[used]
            dropped += int(np.count_nonzero(~used))
    bar.update()
    edges = _edges(f, len(v))
    geometry = _face_geometry(vn, f)
    parts = _parts(edges, len(f))
    bar.update()
    faces, flipped, inverted = orient_faces(v, f, _analysis=(edges, geometry, parts))
    bar.update()
    out = trimesh.Trimesh(vertices=v, faces=faces, process=False)
    # winding does not change edges, areas or parts: the analysis still holds
    analysis = (edges, geometry, parts)
    repairs = {"merged_vertices": merged, "dropped_unreferenced": dropped, "flipped_faces": flipped,
               "inverted": inverted, "collapsed_faces": n_collapsed}
    return out, repairs, analysis


def load_mesh(source, prepare: bool = True, *, progress=None) -> trimesh.Trimesh:
    """Load and prepare a triangle mesh for ink rendering.

    Parameters
    ----------
    source : str, os.PathLike, trimesh.Trimesh or (vertices, faces)
        A mesh file in any format trimesh reads (OBJ, PLY, STL, OFF, GLB...),
        an existing mesh, or a pair of arrays ``vertices : (n, 3) float`` and
        ``faces : (m, 3) int``.
    prepare : bool, default True
        Merge coincident vertices ignoring texture and normal seams, drop
        unreferenced vertices and make the winding consistent and outward.
        With ``False`` the vertices and faces are kept exactly as given
        (needed to compare with reference data that depends on vertex order);
        only their validity is checked.
    progress : bool or None
        Show a (notebook-aware) progress bar of the steps; None: only for
        meshes above 200 000 faces or files above 16 MiB.

    Returns
    -------
    trimesh.Trimesh
        A new mesh (``process=False``), with a :class:`MeshReport` in
        ``mesh.metadata["inkedu_report"]``.

    Raises
    ------
    MeshError
        Missing file, unreadable or non-mesh file, empty mesh, point cloud,
        NaN/inf coordinates, bad face indices, or no faces left after
        cleaning.

    Notes
    -----
    Any finite coordinates work, from 1e-300 to 1e300: merging is relative
    to the mesh's size (``MERGE_TOLERANCE`` of its largest extent) and
    areas and volumes are computed on the vertices scaled by a power of two
    (exact), so nothing overflows.

    Examples
    --------
    >>> import trimesh, inkedu
    >>> mesh = inkedu.load_mesh(trimesh.creation.icosphere(subdivisions=2))
    >>> len(mesh.faces)
    320
    """
    big = False
    if isinstance(source, (str, os.PathLike)):
        path = Path(source).expanduser()
        try:
            big = path.stat().st_size > PROGRESS_MIN_BYTES
        except OSError:
            pass  # _read_file says what is wrong
    elif isinstance(source, trimesh.Trimesh):
        big = len(source.faces) > PROGRESS_MIN_FACES
    elif isinstance(source, (tuple, list)) and len(source) == 2:
        big = int(np.size(source[1])) > 3 * PROGRESS_MIN_FACES
    bar = _progress.bar(5 if prepare else 3, "inkedu load", progress=progress, big=big)
    try:
        return _load(source, prepare, bar)
    finally:
        bar.close()


def _load(source, prepare, bar) -> trimesh.Trimesh:
    if isinstance(source, (str, os.PathLike)):
        path = Path(source).expanduser()
        loaded = _read_file(path)
        label = str(path)
        vertices, faces = loaded.vertices, loaded.faces
    elif isinstance(source, trimesh.Trimesh):
        label = "Trimesh"
        vertices, faces = source.vertices, source.faces
    elif isinstance(source, trimesh.PointCloud):
        raise MeshError("a trimesh.PointCloud has no faces; inkedu renders triangle meshes")
    elif isinstance(source, trimesh.Scene):
        geoms = [g for g in source.dump() if isinstance(g, trimesh.Trimesh) and len(g.faces)]
        if not geoms:
            raise MeshError("the trimesh.Scene holds no triangle meshes")
        label = "Scene"
        merged = trimesh.util.concatenate(geoms) if len(geoms) > 1 else geoms[0]
        vertices, faces = merged.vertices, merged.faces
    elif isinstance(source, (tuple, list)) and len(source) == 2:
        label = "arrays"
        vertices, faces = source
    else:
        raise MeshError(
            f"cannot make a mesh from a {type(source).__name__}; give a file path, "
            "a trimesh.Trimesh or a (vertices, faces) pair"
        )
    bar.update()
    v, f = validate_arrays(vertices, faces, what=label)
    n_in, m_in = len(v), len(f)
    bar.update()
    if prepare:
        mesh, repairs, analysis = _prepare(v, f, bar)
    else:
        mesh = trimesh.Trimesh(vertices=v, faces=f, process=False)
        repairs, analysis = {}, ()
    info = _describe(mesh.vertices, mesh.faces, *analysis, **repairs)
    bar.update()
    rep = MeshReport(source=label, input_vertices=n_in, input_faces=m_in, prepared=prepare, **info)
    mesh.metadata[_REPORT_KEY] = rep
    return mesh


def report(mesh: trimesh.Trimesh) -> MeshReport:
    """The :class:`MeshReport` of ``mesh`` (computed now if it has none).

    Parameters
    ----------
    mesh : trimesh.Trimesh

    Returns
    -------
    MeshReport
    """
    rep = getattr(mesh, "metadata", {}).get(_REPORT_KEY)
    if isinstance(rep, MeshReport):
        return rep
    if not isinstance(mesh, trimesh.Trimesh):
        raise MeshError(f"report() needs a trimesh.Trimesh, got {type(mesh).__name__}")
    v, f = validate_arrays(mesh.vertices, mesh.faces, what="Trimesh")
    info = _describe(v, f)
    return MeshReport(source="Trimesh", input_vertices=len(mesh.vertices), input_faces=len(mesh.faces),
                      prepared=False, **info)
