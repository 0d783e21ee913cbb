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

__all__ = ["OFFCENTRE", "ModelSpace", "MeshAttributes", "FrameState", "PostState", "model_space",
           "mesh_attributes", "frame_state", "post_state", "object_bounds", "paper_tile", "cache_friendly_order",
           "projection_matrix", "ATTRIBUTE_LOCATIONS", "TEXTURE_UNITS", "POST_TEXTURE_UNITS", "PAPER_TILE"]

#: A mesh whose centre is farther than this many bounding radii from the
#: origin is shifted to the origin in model space (float32 positions would
#: otherwise lose precision); nearer meshes are only scaled, exactly.
OFFCENTRE = 256.0

#: Vertex attribute name → location (pyrender's layout, which ink.vert declares).
ATTRIBUTE_LOCATIONS = {"position": 0, "normal": 1, "tangent": 2, "texcoord_0": 3,
                       "texcoord_1": 4, "color_0": 5}

#: Sampler uniform → texture unit.
TEXTURE_UNITS = {"ramp1": 6, "ramp2": 7}

#: Sampler uniform → texture unit of the post pass (``shaders/post.frag``).
POST_TEXTURE_UNITS = {"ink_buf": 8, "paper_tex": 9, "depth_buf": 10}

#: Side of the procedural paper tile, pixels (the tile repeats across the screen).
PAPER_TILE = 256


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
    f0, f1, f2 = (np.ascontiguousarray(f[:, j]) for j in range(3))
    # centroids one coordinate at a time (contiguous: several times faster than (m, 3) reductions);
    # ((a + b) + c) / 3 is what mean(axis=1) computes, so the codes are the same
    cs = []
    for a in range(3):
        va = np.ascontiguousarray(v[:, a])
        cs.append((np.take(va, f0) + np.take(va, f1) + np.take(va, f2)) / 3.0)
    los = [float(ca.min()) for ca in cs]
    span = max(max(float(ca.max()) - lo for ca, lo in zip(cs, los)), 1e-300)
    q = [np.clip(((ca - lo) / span * 1023.0).astype(np.int64), 0, 1023) for ca, lo in zip(cs, los)]
    del cs
    code = _spread_bits(q[0]) | (_spread_bits(q[1]) << 1) | (_spread_bits(q[2]) << 2)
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
    post = style.has_post
    defines = {m.define: 1, "PASSES": passes, "PERVIEW_CPU": int(style.per_view == "cpu"),
               "SUGGESTIVE": int(bool(style.suggestive)),
               "COMBINE_DARKEN": int(style.combine == "darken"), "POST": int(post)}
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
    if post:  # the ink draw writes ink density (grey); the post pass paints the colours
        ink = np.full(3, float(np.mean(ink)))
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
    if post:
        uniforms["post_depth"] = _post_depth(attrs, cam_m)
    return FrameState(defines=defines, uniforms=uniforms, camera=cam_m, ramps=(r1, r2),
                      paper=np.asarray(r1.paper_rgb, dtype=np.float64))


# ---------------------------------------------------------------------------- the post pass
def _post_depth(attrs: MeshAttributes, cam_m: Camera) -> np.ndarray:
    """``(z0, 1 / (z1 - z0))``: view depth (model units) of the front and back of the bounding
    sphere, so ``z = (depth - z0) / (z1 - z0)`` runs 0 → 1 across it (what the ink draw stores)."""
    sp = attrs.space
    fwd = -np.asarray(cam_m.pose, dtype=np.float64)[:3, 2]
    zc = float(np.dot(sp.point(attrs.center) - np.asarray(cam_m.position, dtype=np.float64), fwd))
    r = sp.length(attrs.radius)
    z0 = max(zc - r, 0.0)
    z1 = max(zc + r, z0 + 1e-6)
    return np.array([z0, 1.0 / (z1 - z0)])


@dataclass(frozen=True, eq=False)
class PostState:
    """One frame's inputs of the screen-space post pass (``shaders/post.vert``, ``post.frag``).

    The ink draw, when its style has a post pass (:attr:`inkedu.InkStyle.has_post`), renders
    into one RGBA8 image instead of the output, ``ink_buf``, packing four things in its
    four bytes (so each tap of the post pass is one read):

    * r: the ink grey ``c8 = round(255 c)`` (paper fraction: 255 paper, 0 ink);
    * the view depth across the bounding sphere, ``z12 = round(4094 z)`` (4095: the
      background, cleared to white): g = ``z12 >> 4``, the high nibble of b = ``z12 & 15``;
    * the view-space unit normal, octahedral (Cigolle et al. 2014), 6 bits a coordinate
      ``(ox, oy)``: the low nibble of b = ``ox >> 2``, a = ``(ox & 3) << 6 | oy``.

    The post pass reads it (and the paper tile) with ``texelFetch`` only, so
    :func:`inkedu.render.post_reference.apply` reproduces it exactly in NumPy.

    Attributes
    ----------
    defines : dict[str, int]
        ``POST_BLEED``, ``POST_LINES`` (the bleed / line code is compiled in only when
        used) and ``POST_DEPTH_OUT`` (copy the depth buffer, for ``return_depth``).
    uniforms : dict[str, float | int | ndarray]
        Every uniform of ``post.frag`` but the samplers (:data:`POST_TEXTURE_UNITS`).
    seed : int
        Seed of the paper tile (:func:`paper_tile`).
    """

    defines: dict
    uniforms: dict
    seed: int


def object_bounds(attrs: MeshAttributes, frame: FrameState, width: int, height: int):
    """The mesh's screen rectangle ``(x0, y0, x1, y1)`` in window pixels (origin bottom left), or None.

    The bounding rectangle of the projected corners of 64 boxes, each around a
    run of vertices in upload (Morton) order: every pixel the ink draw covers
    lies inside, and the runs are compact, so it is nearly the object's own
    rectangle.  None when a corner is behind the camera (then the whole
    screen counts).
    """
    box = attrs._aux.get("boxes")
    if box is None:
        p = attrs.positions[attrs.perm]
        runs = np.array_split(np.arange(len(p)), min(64, len(p)))
        lo = np.array([p[r].min(axis=0) for r in runs])
        hi = np.array([p[r].max(axis=0) for r in runs])
        sel = np.array([[0, 0, 0], [0, 0, 1], [0, 1, 0], [0, 1, 1], [1, 0, 0], [1, 0, 1], [1, 1, 0], [1, 1, 1]])
        box = np.where(sel[None, :, :] == 0, lo[:, None, :], hi[:, None, :]).reshape(-1, 3)
        box = np.column_stack([attrs.space.point(box), np.ones(len(box))])  # model space, homogeneous
        attrs._aux["boxes"] = box
    c = frame.camera
    pose = np.asarray(c.pose, dtype=np.float64)
    view = np.eye(4)
    view[:3, :3] = pose[:3, :3].T  # a camera pose is rigid: its inverse is the transpose
    view[:3, 3] = -pose[:3, :3].T @ pose[:3, 3]
    clip = box @ (projection_matrix(c.yfov, c.znear, c.zfar, width / height) @ view).T
    if np.any(clip[:, 3] <= 1e-9 * max(1.0, float(np.abs(clip[:, 3]).max()))):
        return None
    ndc = clip[:, :2] / clip[:, 3:4]
    px = (ndc * 0.5 + 0.5) * np.array([width, height])
    return (float(px[:, 0].min()), float(px[:, 1].min()), float(px[:, 0].max()), float(px[:, 1].max()))


def post_state(style, *, depth_out: bool = False, bounds=None) -> PostState:
    """The defines and uniforms of the post pass for ``style``.

    Parameters
    ----------
    style : inkedu.InkStyle
    depth_out : bool
        The post pass also writes the ink draw's depth into the output
        framebuffer (``gl_FragDepth``; for depth readback from a multisampled
        output, where a blit cannot put it).
    bounds : (x0, y0, x1, y1), optional
        The object's screen rectangle (:func:`object_bounds`). The post pass
        draws plain paper outside it, grown by the reach of every tap and of
        the outline, without reading the ink (it is blank paper there, so the
        picture is the same; only the cost drops). None: everywhere.

    Returns
    -------
    PostState
    """
    bleed_r = max(1, int(math.floor(style.bleed_px + 0.5)))
    bleed_d = max(1, int(math.floor(style.bleed_px / math.sqrt(2.0) + 0.5)))
    if bounds is None:
        rect = np.array([-1e9, -1e9, 1e9, 1e9])
    else:
        reach = max(bleed_r, bleed_d) + 2 + math.ceil(style.outline_px) + 2
        x0, y0, x1, y1 = bounds
        rect = np.array([math.floor(x0) - reach, math.floor(y0) - reach, math.ceil(x1) + reach,
                         math.ceil(y1) + reach], dtype=np.float64)
    half = math.radians(style.crease_deg) / 2.0
    defines = {"POST_BLEED": int(style.bleed > 0), "POST_LINES": int(style.edge_lines > 0),
               "POST_DEPTH_OUT": int(bool(depth_out))}
    uniforms = {
        "ink_rgb": np.asarray(style.ink, dtype=np.float64),
        "paper_rgb": np.asarray(style.paper, dtype=np.float64),
        "grain": float(style.paper_grain),
        "relief": float(style.paper_relief),
        "bleed": float(style.bleed),
        "bleed_r": bleed_r,
        "bleed_d": bleed_d,
        "edge_dark": float(style.edge_darkening),
        "dry": float(style.dry_brush),
        "dry_th": float(style.dry_threshold),
        "lines": float(style.edge_lines),
        "crease_k": float(1.0 / (2.0 * math.sin(half))),
        "depth_k": float(1.0 / style.depth_step),
        "far_pale": float(style.far_pale),
        "rect": rect,
    }
    return PostState(defines=defines, uniforms=uniforms, seed=int(style.paper_seed))


def _periodic_blur(a: np.ndarray, sigma: float) -> np.ndarray:
    """Gaussian blur on the torus (FFT), so the result tiles."""
    n = a.shape[0]
    f = np.fft.fftfreq(n)
    g = np.exp(-2.0 * (np.pi * sigma) ** 2 * (f[:, None] ** 2 + f[None, :] ** 2))
    return np.fft.ifft2(np.fft.fft2(a) * g).real


def _standard(a: np.ndarray) -> np.ndarray:
    sd = float(a.std())
    return (a - a.mean()) / (sd if sd > 0 else 1.0)


_TILES: dict = {}


def paper_tile(seed: int = 0, size: int = PAPER_TILE) -> np.ndarray:
    """The procedural rice-paper tile of the post pass: tileable, seeded, deterministic.

    Three channels, each 0..255:

    * r — height ``h``: cloudy floc (blur 9 px) + fine grain (0.7 px) + fibres;
      granulation darkens greys in its valleys;
    * g — fibres: 300 thin, gently curving random walks 5–45 px long (wrapped
      around the tile) over a little grain and floc; the dry brush skips where
      it is high;
    * b — the paper's brightness in light from the upper left (0.5 = mean):
      floc, bright fibres and a faint relief, seen on blank paper too.

    Every field is made on the torus (FFT blur, wrapped fibres), so the tile
    repeats without seams.  The post pass reads it at ``(x mod size, y mod size)``
    of the pixel: the paper is fixed to the screen.

    Parameters
    ----------
    seed : int
    size : int
        Tile side, pixels (8..2048).

    Returns
    -------
    (size, size, 3) uint8
        Row 0 is the bottom row of the screen (OpenGL's ``y = 0``); read-only.
    """
    seed, size = int(seed), int(size)
    if not 8 <= size <= 2048:
        raise ValueError(f"paper tile size must be in 8..2048, got {size}")
    key = (seed, size)
    tile = _TILES.get(key)
    if tile is not None:
        return tile
    rng = np.random.default_rng([seed, 0x1A3C])
    n = size
    floc = _standard(_periodic_blur(rng.standard_normal((n, n)), 9.0 * n / 256))
    grain = _standard(_periodic_blur(rng.standard_normal((n, n)), 0.7))
    grain2 = _standard(_periodic_blur(rng.standard_normal((n, n)), 1.2))
    # fibres: thin, gently curving random walks on the torus
    k = int(round(300 * (n / 256) ** 2))
    fib = np.zeros((n, n))
    x0, y0 = rng.random(k) * n, rng.random(k) * n
    ang0 = rng.random(k) * 2.0 * np.pi
    steps = np.clip(rng.lognormal(np.log(28.0), 0.5, k), 10.0, 90.0).astype(np.int64)  # half-pixel steps
    weight = 0.4 + 0.6 * rng.random(k)
    bend = rng.normal(0.0, 0.012, k)
    for i in range(k):
        a = ang0[i] + np.cumsum(bend[i] + rng.normal(0.0, 0.02, steps[i]))
        x = np.floor(x0[i] + 0.5 * np.cumsum(np.cos(a))).astype(np.int64) % n
        y = np.floor(y0[i] + 0.5 * np.cumsum(np.sin(a))).astype(np.int64) % n
        np.add.at(fib, (y, x), weight[i])
    fib = _periodic_blur(fib, 0.55)
    fib = np.clip(fib / max(float(np.quantile(fib, 0.997)), 1e-9), 0.0, 1.0)
    h = np.clip(0.5 + 0.11 * floc + 0.07 * grain + 0.2 * (fib - fib.mean()), 0.0, 1.0)
    f = np.clip(0.36 + 0.13 * grain2 + 0.10 * floc + 0.45 * fib, 0.0, 1.0)
    # the paper in light from the upper left: cloudy floc, brighter fibres, a faint relief
    dx = 0.5 * (np.roll(h, -1, axis=1) - np.roll(h, 1, axis=1))
    dy = 0.5 * (np.roll(h, -1, axis=0) - np.roll(h, 1, axis=0))
    lit = _standard(0.6 * dx - 0.8 * dy)
    b = np.clip(0.5 + 0.05 * floc + 0.05 * grain + 0.03 * lit + 0.16 * fib, 0.0, 1.0)
    tile = np.round(np.stack([h, f, b], axis=-1) * 255.0).astype(np.uint8)
    tile.setflags(write=False)
    if len(_TILES) > 8:
        _TILES.clear()
    _TILES[key] = tile
    return tile
