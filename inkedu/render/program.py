"""What the ink shaders are given: attributes once per mesh, defines and uniforms per frame.

This module is GL-free.  The offscreen renderer (:mod:`.renderer`, through
pyrender) and the browser viewer (WebGL2) both build their draws from it, so
both run the same shader source (``shaders/ink.vert``, ``shaders/ink.frag``)
on the same numbers.

Model space
-----------
The shaders work in a *model space* where the mesh's bounding radius is about
1: positions ``p' = (p - shift) / s`` with ``s`` a **power of two** near the
bounding radius and ``shift`` zero unless the mesh sits far (more than
:data:`OFFCENTRE` radii) from the origin.  Curvatures are stored in model units
(``k·s``, derivative tensor ``C·s²``) and the camera is moved into model space
too.  Scaling by a power of two is exact in floating point, so for a mesh near
the origin every number the shaders see is the world number times an exact
power of two and the picture is bit for bit the one a world-space pipeline
gives; for a mesh at 1e-20 or 1e30 the float32 pipeline still sees numbers
near 1 and renders the same picture as at scale 1.

Attributes (per vertex, float32; the names pyrender gives the locations)
-------------------------------------------------------------------------
===============  ==========  ====================================================
location         name        content
===============  ==========  ====================================================
0                position    ``p'`` (model space)
1                normal      unit normal
2                tangent     ``dir_max.xyz, k_max·s``
3                texcoord_0  ``C0·s², C1·s²`` (derivative tensor)
4                texcoord_1  ``C2·s², C3·s²``
5                color_0     ``k_min·s, 0, 0, 1``
===============  ==========  ====================================================

Vertices and faces are reordered along a Morton curve first
(:func:`cache_friendly_order`) so a software rasteriser's vertex cache works.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import modes as _modes
from ..camera import Camera, bounding_sphere

__all__ = ["OFFCENTRE", "ModelSpace", "MeshAttributes", "FrameState", "model_space",
           "mesh_attributes", "frame_state", "cache_friendly_order", "projection_matrix",
           "ATTRIBUTE_LOCATIONS", "TEXTURE_UNITS"]

#: A mesh whose centre is farther than this many bounding radii from the
#: origin is shifted to the origin in model space (float32 positions would
#: otherwise lose precision); nearer meshes are only scaled, exactly.
OFFCENTRE = 256.0

#: Vertex attribute name → location (pyrender's layout, which ink.vert declares).
ATTRIBUTE_LOCATIONS = {"position": 0, "normal": 1, "tangent": 2, "texcoord_0": 3,
                       "texcoord_1": 4, "color_0": 5}

#: Sampler uniform → texture unit.
TEXTURE_UNITS = {"ramp1": 6, "ramp2": 7}


# ---------------------------------------------------------------------------- model space
@dataclass(frozen=True)
class ModelSpace:
    """World ↔ model coordinates: ``p' = (p - shift) / scale``, ``scale`` a power of two.

    Attributes
    ----------
    shift : (3,) float
    scale : float
    """

    shift: tuple
    scale: float

    @property
    def matrix(self) -> np.ndarray:
        """(4, 4) model → world."""
        m = np.eye(4) * self.scale
        m[3, 3] = 1.0
        m[:3, 3] = self.shift
        return m

    def point(self, p) -> np.ndarray:
        """World points → model points (..., 3)."""
        return (np.asarray(p, dtype=np.float64) - np.asarray(self.shift)) / self.scale

    def length(self, d: float) -> float:
        """A world length in model units."""
        return float(d) / self.scale

    def camera(self, cam: Camera) -> Camera:
        """The same camera in model space (directions and field of view are kept)."""
        return Camera(self.point(cam.position), self.point(cam.target), cam.up, cam.yfov,
                      self.length(cam.znear), self.length(cam.zfar))


def model_space(positions) -> ModelSpace:
    """The :class:`ModelSpace` of a mesh (see the module docstring)."""
    center, radius = bounding_sphere(positions)
    exp = math.frexp(radius)[1] - 1 if radius > 0 else 0  # 2**exp <= radius < 2**(exp + 1)
    scale = math.ldexp(1.0, exp)
    off = float(np.linalg.norm(center / radius)) if radius > 0 else 0.0
    shift = tuple(float(c) for c in center) if off > OFFCENTRE else (0.0, 0.0, 0.0)
    return ModelSpace(shift=shift, scale=scale)


# ---------------------------------------------------------------------------- attributes
def _spread_bits(x):
    x = x & 0x3FF
    x = (x | (x << 16)) & 0x30000FF
    x = (x | (x << 8)) & 0x300F00F
    x = (x | (x << 4)) & 0x30C30C3
    x = (x | (x << 2)) & 0x9249249
    return x


def cache_friendly_order(positions, faces):
    """A vertex and face order with good locality, for upload.

    Faces are sorted along a Morton (Z-order) curve of their centroids and
    vertices renumbered in order of first use. A software rasteriser's
    vertex cache then re-shades far fewer vertices (about 2x faster vertex
    stage on a scan whose file order is scattered). The picture is the same.

    Parameters
    ----------
    positions : (n, 3) float
    faces : (m, 3) int

    Returns
    -------
    perm : (n,) int
        New vertex ``i`` is old vertex ``perm[i]``.
    new_faces : (m, 3) int
        Faces in the new order, indexing new vertices.
    """
    v = np.asarray(positions, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    m, n = len(f), len(v)
    c = np.take(v, f, axis=0).mean(axis=1)
    lo = c.min(axis=0)
    span = max(float(np.ptp(c, axis=0).max()), 1e-300)
    q = np.clip(((c - lo) / span * 1023.0).astype(np.int64), 0, 1023)
    code = _spread_bits(q[:, 0]) | (_spread_bits(q[:, 1]) << 1) | (_spread_bits(q[:, 2]) << 2)
    fb = max(1, (m - 1).bit_length())
    if 30 + fb <= 63:  # a stable argsort of the 30-bit codes, as one sort of (code, index) keys
        key = (code << fb) | np.arange(m, dtype=np.int64)
        key.sort()
        fo = key & ((1 << fb) - 1)
    else:  # pragma: no cover - over 2**33 faces
        fo = np.argsort(code, kind="stable")
    fr = np.take(f, fo, axis=0)
    flat = fr.ravel()
    first = np.full(n, len(flat), dtype=np.int64)  # first use of each vertex; unused ones last
    np.minimum.at(first, flat, np.arange(len(flat), dtype=np.int64))
    vb = max(1, (n - 1).bit_length())
    key = (first << vb) | np.arange(n, dtype=np.int64)
    key.sort()
    perm = key & ((1 << vb) - 1)
    inv = np.empty(n, dtype=np.int64)
    inv[perm] = np.arange(n)
    return perm, np.take(inv, fr)


@dataclass(frozen=True, eq=False)
class MeshAttributes:
    """Everything the ink shaders read per vertex, for one mesh, in upload order.

    Attributes
    ----------
    arrays : dict[str, ndarray]
        Attribute name → (n, k) float32 (see the module docstring).
    indices : (m, 3) uint32
    perm : (n,) int
        Uploaded vertex ``i`` is mesh vertex ``perm[i]``.
    space : ModelSpace
    center, radius
        The mesh's bounding sphere (world).
    length : float
        ``R`` (world), which makes pass-2 values scale-free.
    feature_size : float
        rtsc's feature size (world), for the suggestive-contour threshold.
    curvature : inkedu.curvature.Curvature or None
        The (smoothed) curvature the attributes hold.
    positions, normals : (n, 3) float64
        World positions and normals in mesh order (for the CPU per-view path).
    """

    arrays: dict
    indices: np.ndarray
    perm: np.ndarray
    space: ModelSpace
    center: np.ndarray
    radius: float
    length: float
    feature_size: float
    curvature: object
    positions: np.ndarray
    normals: np.ndarray
    _aux: dict = field(default_factory=dict, repr=False)


def mesh_attributes(positions, faces, curvature=None, normals=None) -> MeshAttributes:
    """Pack a mesh (and its curvature) into the ink shaders' vertex attributes.

    Parameters
    ----------
    positions : (n, 3) float
    faces : (m, 3) int
    curvature : inkedu.curvature.Curvature, optional
        Needed for the modes with a pass 2; its normals are used.
    normals : (n, 3) float, optional
        Without curvature: the normals (default: Max-weighted vertex normals).

    Returns
    -------
    MeshAttributes

    Raises
    ------
    MeshError
        A field has NaN or infinite values.
    """
    from ..curvature import scale_length
    from ..curvature.frames import vertex_normals
    from ..errors import MeshError

    p = np.asarray(positions, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    n = len(p)
    space = model_space(p)
    s = space.scale
    if curvature is not None:
        nrm = np.asarray(curvature.normals, dtype=np.float64)
        tangent = np.column_stack([curvature.dir_max, curvature.k_max * s])
        C = np.asarray(curvature.dcurv) * (s * s)
        color = np.column_stack([curvature.k_min * s, np.zeros(n), np.zeros(n), np.ones(n)])
        fs = float(curvature.feature_size)
        length = float(curvature.length)
    else:
        nrm = np.asarray(vertex_normals(p, f) if normals is None else normals, dtype=np.float64)
        tangent = np.zeros((n, 4))
        tangent[:, 0] = 1.0
        C = np.zeros((n, 4))
        color = np.column_stack([np.zeros((n, 3)), np.ones(n)])
        fs = 1.0
        length = scale_length(p)
    for name, a in (("normals", nrm), ("principal curvature", tangent), ("derivative tensor", C),
                    ("k_min", color)):
        if not np.all(np.isfinite(a)):
            raise MeshError(f"the mesh's {name} have NaN/inf values; clean the mesh with inkedu.load_mesh")
    perm, new_faces = cache_friendly_order(p, f)
    pm = space.point(p) if space.shift != (0.0, 0.0, 0.0) else p / s
    def up(a):  # np.take: several times faster than fancy row indexing
        return np.take(a, perm, axis=0).astype(np.float32)

    arrays = {"position": up(pm), "normal": up(nrm), "tangent": up(tangent),
              "texcoord_0": up(C[:, :2]), "texcoord_1": up(C[:, 2:]), "color_0": up(color)}
    center, radius = bounding_sphere(p)
    return MeshAttributes(arrays=arrays, indices=new_faces.astype(np.uint32), perm=perm, space=space,
                          center=center, radius=radius, length=length, feature_size=fs,
                          curvature=curvature, positions=p, normals=nrm)


def cpu_per_view(attrs: MeshAttributes, camera: Camera, needs_curvature: bool) -> np.ndarray:
    """The per-view buffer of the NumPy path: ``n·v, k_r, D_w k_r, sc_test`` (model units), upload order.

    Computed by :meth:`inkedu.curvature.Curvature.per_view` (the CPU
    reference of the vertex shader) or, without curvature, by
    :func:`inkedu.curvature.view.ndotv`.

    Returns
    -------
    (n, 4) float32
    """
    from ..curvature.view import ndotv

    s = attrs.space.scale
    if needs_curvature:
        pv = attrs.curvature.per_view(camera.position)
        data = np.column_stack([pv.ndotv, pv.kr * s, pv.dwkr * (s * s), pv.sc_test * (s * s)])
    else:
        nd = ndotv(attrs.positions, attrs.normals, camera.position)
        z = np.zeros_like(nd)
        data = np.column_stack([nd, z, z, z])
    data = np.take(data, attrs.perm, axis=0).astype(np.float32)
    np.nan_to_num(data, copy=False, nan=0.0, posinf=3e38, neginf=-3e38)
    return data


# ---------------------------------------------------------------------------- per frame
def projection_matrix(yfov: float, znear: float, zfar: float, aspect: float) -> np.ndarray:
    """The OpenGL perspective matrix (as pyrender's ``PerspectiveCamera`` builds it)."""
    t = np.tan(yfov / 2.0)
    P = np.zeros((4, 4))
    P[0][0] = 1.0 / (aspect * t)
    P[1][1] = 1.0 / t
    P[3][2] = -1.0
    P[2][2] = (zfar + znear) / (znear - zfar)
    P[2][3] = (2 * zfar * znear) / (znear - zfar)
    return P


@dataclass(frozen=True, eq=False)
class FrameState:
    """One frame's shader inputs.

    Attributes
    ----------
    defines : dict[str, int]
        Preprocessor symbols (the shader variant): the mode's ``MODE_*``,
        ``PASSES`` (1, 2 or 3), ``PERVIEW_CPU``, ``SUGGESTIVE``,
        ``COMBINE_DARKEN``.
    uniforms : dict[str, float | int | ndarray]
        Every uniform of ``ink.vert`` / ``ink.frag`` but the camera matrices
        and samplers.
    camera : Camera
        The camera in model space (what ``V``, ``P`` and ``cam_pos`` come from).
    ramps : tuple
        (pass-1 ramp, pass-2 ramp or None).
    paper : (3,) float
        The background colour.
    """

    defines: dict
    uniforms: dict
    camera: Camera
    ramps: tuple
    paper: np.ndarray

    def matrices(self, width: int, height: int) -> dict:
        """``M``, ``V``, ``P`` (row-major float64) and ``cam_pos``, as pyrender sets them."""
        c = self.camera
        return {"M": np.eye(4), "V": np.linalg.inv(c.pose),
                "P": projection_matrix(c.yfov, c.znear, c.zfar, width / height),
                "cam_pos": np.asarray(c.position, dtype=np.float64)}


def frame_state(attrs: MeshAttributes, mode: str, style, camera: Camera, gain: float = 0.0) -> FrameState:
    """The defines and uniforms that draw ``attrs`` in ``mode`` with ``style`` from ``camera``.

    Parameters
    ----------
    attrs : MeshAttributes
    mode : str
    style : inkedu.InkStyle
        Already resolved for the mode (:meth:`inkedu.InkStyle.for_mode`).
    camera : Camera
        World camera.
    gain : float
        Pass 2's gain (the style's number or the automatic one; see
        :func:`inkedu.shading.gain_for`).

    Returns
    -------
    FrameState
    """
    m = _modes.get(mode)
    sp = attrs.space
    s = sp.scale
    r1, r2 = style.ramps(mode)
    if m.needs_curvature:
        passes = {"both": 3, "pass1": 1, "pass2": 2}[style.passes]
    else:
        passes = 1
    defines = {m.define: 1, "PASSES": passes, "PERVIEW_CPU": int(style.per_view == "cpu"),
               "SUGGESTIVE": int(bool(style.suggestive)),
               "COMBINE_DARKEN": int(style.combine == "darken")}
    cam_m = sp.camera(camera)
    d_c = float(np.linalg.norm(camera.position - attrs.center))
    if m.needs_curvature:
        dz, fd = style.dead_zone, style.fade
        vscale = (attrs.length / s) ** m.value_power
    else:
        dz = fd = 0.0
        vscale = 1.0
    fs = attrs.feature_size
    ink = r1.ink_rgb if style.line_color is None else np.asarray(style.line_color)
    uniforms = {
        "value_scale": float(vscale),
        "gain": float(gain),
        "offset": float(style.offset),
        "dead_zone": float(dz),
        "fade": float(fd),
        "sc_thresh": float(0.01 / (fs * fs) * s * s) if m.needs_curvature else 0.0,
        "depth_dilution": float(style.depth_dilution),
        "depth_range": np.array([sp.length(d_c - attrs.radius), sp.length(d_c + attrs.radius)]),
        "toon_coef": np.array([style.a_g, style.a_l, style.d_l, 0.0]),
        "toon_mat": np.array([style.a_m, style.d_m]),
        "light_at_eye": 1 if style.light is None else 0,
        "light_pos": np.zeros(3) if style.light is None else sp.point(style.light),
        "paper": np.asarray(r1.paper_rgb, dtype=np.float64),
        "line_color": np.asarray(ink, dtype=np.float64),
        "line_width": float(style.line_width),
        "min_stroke_px": float(style.min_stroke_px),
    }
    return FrameState(defines=defines, uniforms=uniforms, camera=cam_m, ramps=(r1, r2),
                      paper=np.asarray(r1.paper_rgb, dtype=np.float64))
