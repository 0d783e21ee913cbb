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

from .errors import MeshError

__all__ = ["MeshReport", "load_mesh", "report", "validate_arrays", "mesh_suffixes"]

_REPORT_KEY = "inkedu_report"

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
    f = f_raw.astype(np.int64)
    if f.min() < 0 or f.max() >= v.shape[0]:
        raise MeshError(
            f"{what}: face indices must lie in [0, {v.shape[0] - 1}] (there are "
            f"{v.shape[0]} vertices), found {f.min()}..{f.max()}"
        )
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


def _edge_stats(faces: np.ndarray) -> tuple[int, int]:
    """Boundary (used once) and non-manifold (used > 2 times) edge counts."""
    if len(faces) == 0:
        return 0, 0
    edges = np.sort(faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    keys = edges[:, 0] * (int(faces.max()) + 1) + edges[:, 1]
    _, counts = np.unique(keys, return_counts=True)
    return int((counts == 1).sum()), int((counts > 2).sum())


def _duplicate_rows(rows: np.ndarray) -> int:
    """How many rows repeat an earlier row (rows sorted within themselves)."""
    order = np.lexsort(rows.T[::-1])
    srt = rows[order]
    return int(np.all(srt[1:] == srt[:-1], axis=1).sum())


def _describe(mesh: trimesh.Trimesh, **known) -> dict:
    faces = np.asarray(mesh.faces)
    boundary, nonmanifold = _edge_stats(faces)
    area = mesh.area_faces
    scale = float(np.max(mesh.extents)) if len(mesh.vertices) else 1.0
    degenerate = int((area <= (1e-12 * max(scale, 1e-300) ** 2)).sum())
    duplicate = _duplicate_rows(np.sort(faces, axis=1))
    try:
        bodies = int(trimesh.graph.connected_components(mesh.face_adjacency, nodes=np.arange(len(faces)),
                                                        min_len=1).__len__())
    except Exception:  # pragma: no cover - scipy missing / odd graph
        bodies = 1
    info = dict(
        n_vertices=int(len(mesh.vertices)),
        n_faces=int(len(faces)),
        boundary_edges=boundary,
        nonmanifold_edges=nonmanifold,
        degenerate_faces=degenerate,
        duplicate_faces=duplicate,
        bodies=bodies,
        watertight=bool(boundary == 0 and nonmanifold == 0),
    )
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


def orient_faces(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, int, bool]:
    """Make the winding consistent across every edge, and outward on closed parts.

    A vectorised replacement of a face-by-face flood fill: faces are joined
    across manifold edges, a breadth-first spanning forest is grown with
    :func:`scipy.sparse.csgraph.breadth_first_order`, and each face's flip
    parity (the XOR of "neighbour disagrees" along its tree path) is found by
    pointer jumping in ``O(log depth)`` array passes.  Within each connected
    part the orientation held by most of the area wins; a closed part with
    negative signed volume is then turned inside out.  Open parts keep the
    majority orientation of the input (for a height field or a scan, the
    author's winding is the best guess of "outside").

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
    from scipy import sparse
    from scipy.sparse import csgraph

    faces = np.array(faces, dtype=np.int64, copy=True)
    m, n = len(faces), len(vertices)
    he = faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    he_face = np.repeat(np.arange(m), 3)
    key = np.minimum(he[:, 0], he[:, 1]) * n + np.maximum(he[:, 0], he[:, 1])
    order = np.argsort(key, kind="stable")
    key_s = key[order]
    starts = np.flatnonzero(np.r_[True, key_s[1:] != key_s[:-1]])
    counts = np.diff(np.r_[starts, len(key_s)])
    pair = starts[counts == 2]  # manifold interior edges: exactly two half-edges
    ha, hb = order[pair], order[pair + 1]
    fa, fb = he_face[ha], he_face[hb]
    keep = fa != fb
    ha, hb, fa, fb = ha[keep], hb[keep], fa[keep], fb[keep]
    # neighbours agree when they walk the shared edge in opposite directions
    disagree = (he[ha, 0] == he[hb, 0]).astype(np.int8)
    # one link per face pair (two faces may share two edges in tiny meshes)
    pk = np.minimum(fa, fb) * m + np.maximum(fa, fb)
    _, first = np.unique(pk, return_index=True)
    fa, fb, disagree = fa[first], fb[first], disagree[first]

    graph = sparse.coo_matrix((np.ones(len(fa)), (fa, fb)), shape=(m, m)).tocsr()
    n_parts, labels = csgraph.connected_components(graph, directed=False)
    # a virtual root (index m) joined to one face of every part: one BFS covers all
    roots = np.unique(labels, return_index=True)[1]
    rows = np.r_[fa, np.full(len(roots), m)]
    cols = np.r_[fb, roots]
    big = sparse.coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(m + 1, m + 1)).tocsr()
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
    parity = parity[:m]
    area = np.linalg.norm(np.cross(vertices[faces[:, 1]] - vertices[faces[:, 0]],
                                   vertices[faces[:, 2]] - vertices[faces[:, 0]]), axis=1)
    area = area + 1e-300  # zero-area faces still vote
    flipped_area = np.bincount(labels, weights=area * parity, minlength=n_parts)
    total_area = np.bincount(labels, weights=area, minlength=n_parts)
    base = (flipped_area > 0.5 * total_area).astype(np.int8)  # majority orientation per part
    flip = parity ^ base[labels]
    flipped = int(flip.sum())
    faces[flip == 1] = faces[flip == 1][:, ::-1]

    # closed parts (no boundary edge) must have positive signed volume
    boundary_faces = he_face[order[starts[counts == 1]]]
    open_part = np.zeros(n_parts, bool)
    open_part[labels[boundary_faces]] = True
    v0, v1, v2 = vertices[faces[:, 0]], vertices[faces[:, 1]], vertices[faces[:, 2]]
    centre = vertices.mean(axis=0)
    vol = np.einsum("ij,ij->i", v0 - centre, np.cross(v1 - centre, v2 - centre))
    part_vol = np.bincount(labels, weights=vol, minlength=n_parts)
    invert_part = (~open_part) & (part_vol < 0)
    if invert_part.any():
        sel = invert_part[labels]
        faces[sel] = faces[sel][:, ::-1]
    return faces, flipped, bool(invert_part.any())


def _prepare(mesh: trimesh.Trimesh) -> tuple[trimesh.Trimesh, dict]:
    n_in = len(mesh.vertices)
    # Merge by position alone: seams in UVs or normals must not split vertices.
    work = trimesh.Trimesh(vertices=np.asarray(mesh.vertices, dtype=np.float64),
                           faces=np.asarray(mesh.faces, dtype=np.int64), process=False)
    work.remove_unreferenced_vertices()
    dropped = n_in - len(work.vertices)
    n_before = len(work.vertices)
    work.merge_vertices(merge_tex=True, merge_norm=True)
    merged = n_before - len(work.vertices)
    # faces whose corners merged into one another are no longer triangles
    f = np.asarray(work.faces)
    collapsed = (f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 0] == f[:, 2])
    if collapsed.all():
        raise MeshError(
            "no faces are left after cleaning the mesh: every triangle collapsed when "
            "coincident vertices were merged, so it has nothing to render"
        )
    if collapsed.any():
        work = trimesh.Trimesh(vertices=work.vertices, faces=f[~collapsed], process=False)
        n_before = len(work.vertices)
        work.remove_unreferenced_vertices()
        dropped += n_before - len(work.vertices)

    faces, flipped, inverted = orient_faces(np.asarray(work.vertices), np.asarray(work.faces))
    work = trimesh.Trimesh(vertices=work.vertices, faces=faces, process=False)
    out = trimesh.Trimesh(vertices=work.vertices, faces=work.faces, process=False)
    return out, dict(merged_vertices=merged, dropped_unreferenced=dropped, flipped_faces=flipped,
                     inverted=inverted, collapsed_faces=int(collapsed.sum()))


def load_mesh(source, prepare: bool = True) -> trimesh.Trimesh:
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

    Examples
    --------
    >>> import trimesh, inkedu
    >>> mesh = inkedu.load_mesh(trimesh.creation.icosphere(subdivisions=2))
    >>> len(mesh.faces)
    320
    """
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
    v, f = validate_arrays(vertices, faces, what=label)
    n_in, m_in = len(v), len(f)
    mesh = trimesh.Trimesh(vertices=v, faces=f, process=False)
    if prepare:
        mesh, repairs = _prepare(mesh)
    else:
        repairs = {}
    info = _describe(mesh, **repairs)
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
    info = _describe(mesh)
    return MeshReport(source="Trimesh", input_vertices=len(mesh.vertices), input_faces=len(mesh.faces),
                      prepared=False, **info)
