"""InkRenderer: the paper's two-pass ink rendering, every mode, offscreen.

One :class:`InkRenderer` owns one pyrender offscreen context (through
:mod:`.pyrender_adapter`) and reuses it across frames and meshes.  What the
paper does with two textured passes, lighting off, happens here in one draw
of one shader pair (``shaders/ink.vert``, ``shaders/ink.frag``):

* **pass 1** — ``L·n`` with the light at the eye (``= n·v``) is the vertical
  coordinate of ink ramp 1; the black band of the ramp draws the silhouettes;
* **pass 2** — a curvature value is made scale-free, mapped by
  ``t = clamp(offset + gain · value)`` (with a dead zone and fade) and looks up
  ramp 2; ``"radial"`` uses ``D_w k_r`` (view-dependent), ``"mean"``,
  ``"gaussian"``, ``"max"``, ``"min"`` a precomputed curvature;
* the two lookups are blended multiplicatively (``combine="multiply"``,
  ink over ink) or by ``min`` (``"darken"``).

The per-view quantities ``n·v``, ``k_r``, ``D_w k_r`` and the suggestive
contour test are computed in the **vertex shader** from attributes uploaded
once per mesh (the paper's future work); no CPU work per frame.  The NumPy
path (``per_view="cpu"``) computes them with :func:`inkedu.shading.per_view`
(or the curvature module's ``per_view``) and uploads them each frame; both
give the same picture.

Examples
--------
>>> import inkedu
>>> mesh = inkedu.data.load("torus")                        # doctest: +SKIP
>>> with inkedu.InkRenderer(256, 256) as r:                 # doctest: +SKIP
...     img = r.render(mesh, mode="mean", camera=inkedu.orbit(mesh, 30, 20))
...     img.shape
(256, 256, 3)
"""

from __future__ import annotations

import functools
import math
import os
import time
from collections import OrderedDict
from dataclasses import dataclass, field

import numpy as np

from ..camera import as_camera, bounding_sphere
from ..errors import BackendError, MeshError, ParameterError
from ..ramp import InkRamp, ToonRamp, _RampBase
from .. import shading

__all__ = ["InkRenderer", "MODES", "PASSES", "COMBINES", "STYLE_DEFAULTS", "default_ramps"]

#: Rendering modes: toon (Eq. 1), contour (pass 1 alone), radial (D_w k_r),
#: and the view-independent curvatures.
MODES = ("toon", "contour", "radial", "mean", "gaussian", "max", "min")
#: What ``passes=`` accepts.
PASSES = ("both", "pass1", "pass2")
#: What ``combine=`` accepts.
COMBINES = ("multiply", "darken")
_CURVATURE_MODES = ("radial", "mean", "gaussian", "max", "min")
_MODE_ID = {m: i for i, m in enumerate(MODES)}

#: Every style keyword of :meth:`InkRenderer.render` and its default.
#: ``None`` means "the mode's default" (see :data:`inkedu.shading.MODE_DEFAULTS`).
STYLE_DEFAULTS = {
    "passes": "both",
    "gain": "auto",
    "offset": 1.0,
    "dead_zone": None,
    "fade": None,
    "percentile": None,
    "smooth": 1,
    "per_view": "gpu",
    "suggestive": False,
    "line_width": 1.5,
    "min_stroke_px": 1.5,
    "outline_px": 0.0,
    "line_color": None,
    "depth_dilution": 0.0,
    "combine": "multiply",
    "ramp2": None,
    "stroke_width": None,
    "softness": None,
    "filter": None,
    "tones": 3,
    "light": None,
    "a_g": 0.1,
    "a_l": 0.0,
    "d_l": 1.0,
    "a_m": 1.0,
    "d_m": 0.9,
    "double_sided": False,
    "curvature": None,
}

_TEX_UNIT_1 = 6
_TEX_UNIT_2 = 7


def default_ramps(mode: str):
    """The (ramp1, ramp2) a mode uses when none is given.

    Pass 1: :class:`InkRamp` (stroke band 0.22, softness 0.12): silhouettes.
    Pass 2: a softer ramp (band 0.12, softness 0.5) so strong features are
    solid ink and moderate ones grey wash. Toon: a 3-tone :class:`ToonRamp`.
    """
    r = _DEFAULT_RAMPS.get(mode)
    if r is None:
        if mode == "toon":
            r = (ToonRamp(3), None)
        else:
            r = (InkRamp(), InkRamp(stroke_width=0.12, softness=0.5))
        _DEFAULT_RAMPS[mode] = r
    return r


_DEFAULT_RAMPS: dict = {}
_TOON_RAMPS: dict = {}
_SHORTCUT_RAMPS: dict = {}


@dataclass
class _Entry:
    """Everything uploaded or precomputed for one mesh."""

    key: tuple
    tmesh: object
    positions: np.ndarray
    faces: np.ndarray
    fields: shading.CurvatureFields | None
    curv: object  # the curvature module's result (for its per_view), or None
    pmesh: object  # pyrender.Mesh
    node: object  # pyrender.Node
    center: np.ndarray
    radius: float
    scale: float  # bounding-sphere radius R used for scale-free values
    smooth: int
    perm: np.ndarray  # uploaded vertex i is mesh vertex perm[i]
    normals: np.ndarray  # (n, 3), mesh order
    gains: dict = field(default_factory=dict)


def _geom_key(tm) -> tuple:
    try:
        h = hash(tm)
    except Exception:  # pragma: no cover - exotic mesh types
        h = hash((np.asarray(tm.vertices).tobytes(), np.asarray(tm.faces).tobytes()))
    return (id(tm), h, len(tm.vertices), len(tm.faces))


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

    Returns
    -------
    perm : (n,) int
        New vertex ``i`` is old vertex ``perm[i]``.
    new_faces : (m, 3) int
        Faces in the new order, indexing new vertices.
    """
    v = np.asarray(positions, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    c = v[f].mean(axis=1)
    lo = c.min(axis=0)
    span = max(float(np.ptp(c, axis=0).max()), 1e-300)
    q = np.clip(((c - lo) / span * 1023.0).astype(np.int64), 0, 1023)
    code = _spread_bits(q[:, 0]) | (_spread_bits(q[:, 1]) << 1) | (_spread_bits(q[:, 2]) << 2)
    fo = np.argsort(code, kind="stable")
    fr = f[fo]
    flat = fr.ravel()
    uniq, first = np.unique(flat, return_index=True)
    used = uniq[np.argsort(first, kind="stable")]
    unused = np.setdiff1d(np.arange(len(v)), used, assume_unique=True)
    perm = np.concatenate([used, unused])
    inv = np.empty(len(v), dtype=np.int64)
    inv[perm] = np.arange(len(v))
    return perm, inv[fr]


def _holds_context(method):
    """Run an :class:`InkRenderer` method with its GL context bound to the calling
    thread (made current on entry, released on exit; threads take turns)."""

    @functools.wraps(method)
    def wrapper(self, *args, **kwargs):
        with self._session().bound():
            return method(self, *args, **kwargs)

    return wrapper


def _check_choice(name, value, choices):
    if value not in choices:
        raise ParameterError(f"{name} must be one of {', '.join(map(repr, choices))}; got {value!r}")
    return value


def _check_float(name, value, lo=-math.inf, hi=math.inf):
    if isinstance(value, bool):
        raise ParameterError(f"{name} must be a number, got {value!r}")
    try:
        x = float(value)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"{name} must be a number, got {value!r}") from exc
    if not math.isfinite(x) or x < lo or x > hi:
        raise ParameterError(f"{name} must be a finite number in [{lo}, {hi}], got {value!r}")
    return x


class InkRenderer:
    """Offscreen ink-wash renderer (one GL context, reused for every frame and mesh).

    Parameters
    ----------
    width, height : int
        Image size in pixels (1..8192).
    antialias : bool
        4× multisampling (pyrender's offscreen default). Off by default: it is
        about 3× slower on a CPU rasteriser and ink strokes are soft anyway.
    cache_size : int
        How many meshes stay uploaded (least recently used are freed).

    Attributes
    ----------
    last_frame_ms : float
        Wall time of the last :meth:`render` call, milliseconds (including
        readback; NaN before the first frame).
    width, height, antialias

    Raises
    ------
    BackendError
        No offscreen OpenGL, or the context cannot be created.

    Notes
    -----
    Use it as a context manager (or call :meth:`close`) to release the GL
    context deterministically.

    Examples
    --------
    >>> import inkedu
    >>> with inkedu.InkRenderer(128, 128) as r:                  # doctest: +SKIP
    ...     img = r.render(inkedu.data.load("sphere"), mode="contour")
    """

    def __init__(self, width: int = 512, height: int = 512, antialias: bool = False,
                 cache_size: int = 4):
        for name, v in (("width", width), ("height", height)):
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not (1 <= int(v) <= 8192):
                raise ParameterError(f"{name} must be an integer in 1..8192, got {v!r}")
        if isinstance(cache_size, bool) or not isinstance(cache_size, (int, np.integer)) or cache_size < 1:
            raise ParameterError(f"cache_size must be a positive integer, got {cache_size!r}")
        self.width, self.height = int(width), int(height)
        self.antialias = bool(antialias)
        self.cache_size = int(cache_size)
        self.last_frame_ms = float("nan")
        self._entries: OrderedDict = OrderedDict()
        self._plain: OrderedDict = OrderedDict()
        self._textures: OrderedDict = OrderedDict()
        self._loaded: dict = {}
        self._gl = None
        from .pyrender_adapter import GLSession

        self._gl = GLSession(self.width, self.height, self.antialias)
        try:
            import pyrender

            self._pyrender = pyrender
            self._scene = pyrender.Scene(bg_color=[1.0, 1.0, 1.0, 1.0], ambient_light=[0.3, 0.3, 0.3])
            self._pcam = pyrender.PerspectiveCamera(yfov=math.radians(30), znear=0.01, zfar=100.0,
                                                    aspectRatio=self.width / self.height)
            self._cam_node = self._scene.add(self._pcam, pose=np.eye(4))
            self._light_node = self._scene.add(pyrender.DirectionalLight(color=np.ones(3), intensity=3.0),
                                               pose=np.eye(4))
        except Exception as exc:
            self.close()
            raise BackendError(f"cannot set up the pyrender scene: {exc}") from exc

    # ------------------------------------------------------------------ lifecycle
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass

    @property
    def closed(self) -> bool:
        return self._gl is None or self._gl.closed

    def close(self):
        """Release every GL resource and the context (safe to call twice)."""
        gl = getattr(self, "_gl", None)
        if gl is None:
            return
        try:
            for tex in self._textures.values():
                gl.delete_texture(tex)
        except Exception:
            pass  # the context goes next, and its textures with it
        gl.close()
        self._gl = None
        self._entries.clear()
        self._plain.clear()
        self._textures.clear()

    def _session(self):
        if self._gl is None or self._gl.closed:
            raise BackendError("this InkRenderer is closed; create a new one")
        return self._gl

    @property
    def backend(self) -> str:
        """The GL platform in use (``"egl"`` or ``"osmesa"``)."""
        return self._session().backend

    @property
    def gl_renderer(self) -> str:
        """The GL_RENDERER string (e.g. ``llvmpipe (LLVM 15…)`` on a CPU)."""
        return self._session().gl_renderer_name

    # ------------------------------------------------------------------ meshes
    def _as_trimesh(self, mesh):
        import trimesh

        if isinstance(mesh, trimesh.Trimesh):
            tm = mesh
        elif isinstance(mesh, (str, os.PathLike)):
            key = os.fspath(mesh)
            tm = self._loaded.get(key)
            if tm is None:
                from ..mesh import load_mesh

                tm = load_mesh(mesh)
                self._loaded = {key: tm}  # keep the last path only
        elif isinstance(mesh, (tuple, list)) and len(mesh) == 2:
            from ..mesh import load_mesh

            key = ("arrays", id(mesh[0]), id(mesh[1]))
            tm = self._loaded.get(key)
            if tm is None:
                tm = load_mesh(mesh, prepare=False)
                self._loaded = {key: tm}
        else:
            raise MeshError(
                f"cannot render a {type(mesh).__name__}; give a trimesh.Trimesh, a file path "
                "or a (vertices, faces) pair"
            )
        v = np.asarray(tm.vertices)
        f = np.asarray(tm.faces)
        if v.ndim != 2 or v.shape[1] != 3 or len(v) == 0 or f.ndim != 2 or f.shape[1] != 3 or len(f) == 0:
            raise MeshError("the mesh has no triangles to render (need (n,3) vertices and (m,3) faces)")
        if not np.all(np.isfinite(v)):
            raise MeshError("the mesh has NaN or infinite vertex coordinates; clean it with inkedu.load_mesh")
        if f.min() < 0 or f.max() >= len(v):
            raise MeshError("the mesh has face indices outside its vertex list")
        return tm

    def _curvature_for(self, tm, given):
        """(fields, curv_obj) from ``curvature=`` or inkedu.curvature.compute."""
        if given is not None:
            fields = shading.fields_from_curvature(given)
            if len(fields.normals) != len(tm.vertices):
                raise ParameterError(
                    f"curvature= has {len(fields.normals)} vertices but the mesh has {len(tm.vertices)}"
                )
            return fields, (given if hasattr(given, "per_view") and not isinstance(given, shading.CurvatureFields) else None)
        try:
            from ..curvature import compute
        except ImportError as exc:
            raise BackendError(
                "curvature modes need inkedu.curvature.compute, which could not be imported "
                f"({exc}); pass curvature=... explicitly"
            ) from exc
        curv = compute(tm)
        return shading.fields_from_curvature(curv), curv

    def _entry(self, tm, need_curv: bool, smooth: int, curvature):
        gk = _geom_key(tm)
        ck = id(curvature) if curvature is not None else None
        key = gk + (ck, smooth if need_curv else None)
        e = self._entries.get(key)
        if e is None and not need_curv:
            for k, cand in self._entries.items():  # any uploaded variant has the normals
                if k[:5] == gk + (ck,):
                    e = cand
                    break
        if e is not None:
            self._entries.move_to_end(e.key)
            return e
        e = self._build_entry(tm, key, need_curv, smooth, curvature)
        self._entries[key] = e
        while len(self._entries) > self.cache_size:
            _, old = self._entries.popitem(last=False)
            self._drop_entry(old)
        return e

    def _drop_entry(self, e):
        try:
            self._scene.remove_node(e.node)
        except Exception:
            pass
        if self._gl is not None and not self._gl.closed:
            self._gl.forget_mesh(e.pmesh)

    def _build_entry(self, tm, key, need_curv, smooth, curvature):
        pyrender = self._pyrender
        positions = np.asarray(tm.vertices, dtype=np.float64)
        faces = np.asarray(tm.faces, dtype=np.int64)
        n = len(positions)
        fields, curv = None, None
        if need_curv:
            fields, curv = self._curvature_for(tm, curvature)
            if smooth > 0:
                if curv is not None and hasattr(curv, "smoothed"):
                    # the curvature module's own 1-ring tensor smoothing (its per_view follows)
                    curv = curv.smoothed(smooth)
                    fields = shading.fields_from_curvature(curv)
                else:
                    fields = shading.smooth_fields(fields, faces, iterations=smooth)
                    curv = None
            normals = fields.normals
            tangents = np.column_stack([fields.dir_max, fields.k_max])
            C = fields.dcurv
            color = np.column_stack([fields.k_min, np.zeros(n), np.zeros(n), np.ones(n)])
        else:
            if curvature is not None:
                normals = shading.fields_from_curvature(curvature).normals
            else:
                normals = shading.vertex_normals(positions, faces)
            tangents = np.zeros((n, 4))
            tangents[:, 0] = 1.0
            C = np.zeros((n, 4))
            color = np.column_stack([np.zeros((n, 3)), np.ones(n)])
        for name, a in (("normals", normals), ("curvature", tangents), ("dcurv", C), ("k_min", color)):
            if not np.all(np.isfinite(a)):
                raise MeshError(f"the mesh's {name} have NaN/inf values; clean the mesh with inkedu.load_mesh")
        mat = pyrender.MetallicRoughnessMaterial(baseColorFactor=[1.0, 1.0, 1.0, 1.0], doubleSided=False)
        perm, new_faces = cache_friendly_order(positions, faces)
        prim = pyrender.Primitive(
            positions=positions[perm].astype(np.float32),
            normals=normals[perm].astype(np.float32),
            tangents=tangents[perm].astype(np.float32),
            texcoord_0=C[perm, :2].astype(np.float32),
            texcoord_1=C[perm, 2:].astype(np.float32),
            color_0=color[perm].astype(np.float32),
            indices=new_faces.astype(np.uint32),
            material=mat,
        )
        pmesh = pyrender.Mesh([prim])
        node = self._scene.add(pmesh)
        pmesh.is_visible = False
        self._session().ensure_in_context(pmesh)
        center, radius = bounding_sphere(positions)
        return _Entry(key=key, tmesh=tm, positions=positions, faces=faces, fields=fields, curv=curv,
                      pmesh=pmesh, node=node, center=center, radius=radius,
                      scale=shading.scale_length(positions), smooth=smooth, perm=perm,
                      normals=np.asarray(normals, dtype=np.float64))

    @_holds_context
    def prepare(self, mesh, mode: str = "radial", smooth: int = 1, curvature=None):
        """Upload a mesh (and compute its curvature) ahead of the first frame.

        Returns the per-mode automatic gain (None for toon/contour).
        """
        _check_choice("mode", mode, MODES)
        tm = self._as_trimesh(mesh)
        e = self._entry(tm, mode in _CURVATURE_MODES, int(smooth), curvature)
        if mode in _CURVATURE_MODES:
            return self._auto_gain(e, mode, shading.MODE_DEFAULTS[mode]["percentile"])
        return None

    # ------------------------------------------------------------------ gains
    def _mode_values(self, e, mode):
        """Scale-free values a mode maps, over the vertices (radial: over 14 fixed views)."""
        f = e.fields
        p = shading.VALUE_POWER[mode]
        R = e.scale ** p
        if mode == "radial":
            dirs = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
            dirs += [(sx, sy, sz) for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
            vals = []
            for d in dirs:
                d = np.asarray(d, float) / np.linalg.norm(d)
                cam = e.center + 3.0 * e.radius * d
                pv = shading.per_view(e.positions, f.normals, f.dir_max, f.dir_min, f.k_max, f.k_min,
                                      f.dcurv, f.feature_size, cam)
                vals.append(pv.dwkr[pv.ndotv > 0.05])
            return np.concatenate(vals) * R
        v = {"mean": f.mean, "gaussian": f.gaussian, "max": f.k_max, "min": f.k_min}[mode]
        return np.asarray(v) * R

    def _auto_gain(self, e, mode, percentile):
        key = (mode, float(percentile))
        g = e.gains.get(key)
        if g is None:
            d = shading.MODE_DEFAULTS[mode]
            g = shading.auto_gain(self._mode_values(e, mode), sign=d["sign"], percentile=percentile,
                                  floor=d["floor"], contrast=d.get("contrast", 0.0))
            e.gains[key] = g
        return g

    # ------------------------------------------------------------------ textures
    def _texture(self, ramp, filter_override):
        filt = filter_override or ramp.filter
        key = (ramp.key, filt)
        tex = self._textures.get(key)
        if tex is None:
            tex = self._session().make_texture(ramp.texture_rgb(), filt)
            self._textures[key] = tex
            while len(self._textures) > 16:
                _, old = self._textures.popitem(last=False)
                self._session().delete_texture(old)
        else:
            self._textures.move_to_end(key)
        return tex

    # ------------------------------------------------------------------ style
    def _style(self, mode, style):
        unknown = sorted(set(style) - set(STYLE_DEFAULTS))
        if unknown:
            raise ParameterError(
                f"unknown style keyword(s) {', '.join(unknown)}; InkRenderer.render accepts "
                f"{', '.join(sorted(STYLE_DEFAULTS))}"
            )
        s = dict(STYLE_DEFAULTS)
        s.update(style)
        _check_choice("passes", s["passes"], PASSES)
        _check_choice("per_view", s["per_view"], ("gpu", "cpu"))
        _check_choice("combine", s["combine"], COMBINES)
        if s["filter"] is not None:
            _check_choice("filter", s["filter"], ("linear", "nearest"))
        if mode == "contour" and s["passes"] == "pass2":
            raise ParameterError('mode "contour" is pass 1 alone; passes="pass2" needs a curvature mode')
        if mode == "toon" and s["passes"] == "pass2":
            raise ParameterError('mode "toon" has a single pass; use passes="both" or "pass1"')
        if s["gain"] != "auto":
            s["gain"] = _check_float("gain", s["gain"])
        s["offset"] = _check_float("offset", s["offset"], -10.0, 10.0)
        for k in ("dead_zone", "fade"):
            if s[k] is not None:
                s[k] = _check_float(k, s[k], 0.0, 10.0)
        if s["percentile"] is not None:
            s["percentile"] = _check_float("percentile", s["percentile"], 1.0, 100.0)
        sm = s["smooth"]
        if isinstance(sm, bool):
            sm = int(sm)
        if not isinstance(sm, (int, np.integer)) or not (0 <= sm <= 20):
            raise ParameterError(f"smooth is a number of 1-ring smoothing iterations in 0..20, got {s['smooth']!r}")
        s["smooth"] = int(sm)
        s["line_width"] = _check_float("line_width", s["line_width"], 0.0, 50.0)
        s["min_stroke_px"] = _check_float("min_stroke_px", s["min_stroke_px"], 0.0, 50.0)
        s["outline_px"] = _check_float("outline_px", s["outline_px"], 0.0, 50.0)
        s["depth_dilution"] = _check_float("depth_dilution", s["depth_dilution"], 0.0, 1.0)
        for k in ("a_g", "a_l", "d_l", "a_m", "d_m"):
            s[k] = _check_float(k, s[k], 0.0, 10.0)
        t = s["tones"]
        if isinstance(t, bool) or not isinstance(t, (int, np.integer)) or not (2 <= t <= 256):
            raise ParameterError(f"tones (toon levels) must be an integer in 2..256, got {t!r}")
        if s["light"] is not None:
            from ..camera import _vec3

            s["light"] = _vec3(s["light"], "light")
        if s["line_color"] is not None:
            from ..ramp import _grey_or_rgb

            s["line_color"] = _grey_or_rgb(s["line_color"], "line_color")
        for k in ("stroke_width", "softness"):
            if s[k] is not None:
                s[k] = _check_float(k, s[k], 0.0, 1.0)
        return s

    def _ramps(self, mode, ramp, s):
        if ramp is not None and not isinstance(ramp, _RampBase):
            raise ParameterError(f"ramp must be an InkRamp or ToonRamp, got {type(ramp).__name__}")
        if s["ramp2"] is not None and not isinstance(s["ramp2"], _RampBase):
            raise ParameterError(f"ramp2 must be an InkRamp, got {type(s['ramp2']).__name__}")
        d1, d2 = default_ramps(mode)
        if mode == "toon" and ramp is None:
            tk = (s["tones"], s["filter"] or "nearest")
            d1 = _TOON_RAMPS.get(tk)
            if d1 is None:
                d1 = _TOON_RAMPS[tk] = ToonRamp(tk[0], filter=tk[1])
        if ramp is not None and (s["stroke_width"] is not None or s["softness"] is not None):
            raise ParameterError("give either ramp= or stroke_width=/softness=, not both")
        if ramp is None and mode != "toon" and (s["stroke_width"] is not None or s["softness"] is not None):
            key = (d1.stroke_width if s["stroke_width"] is None else s["stroke_width"],
                   d1.softness if s["softness"] is None else s["softness"])
            cached = _SHORTCUT_RAMPS.get(key)
            if cached is None:
                if len(_SHORTCUT_RAMPS) > 32:
                    _SHORTCUT_RAMPS.clear()
                cached = _SHORTCUT_RAMPS[key] = InkRamp(stroke_width=key[0], softness=key[1])
            d1 = cached
        r1 = ramp if ramp is not None else d1
        r2 = s["ramp2"] if s["ramp2"] is not None else (d2 if d2 is not None else r1)
        return r1, r2

    # ------------------------------------------------------------------ render
    @_holds_context
    def render(self, mesh, mode: str = "radial", camera=None, ramp=None, return_depth: bool = False,
               **style):
        """Render ``mesh`` in ink.

        Parameters
        ----------
        mesh : trimesh.Trimesh, path or (vertices, faces)
            Paths and arrays go through :func:`inkedu.load_mesh`. Uploaded
            once and cached (by identity and geometry).
        mode : {"toon", "contour", "radial", "mean", "gaussian", "max", "min"}
            ``"toon"``: Eq. (1) into a 1D ramp; ``"contour"``: pass 1 alone
            (``L·n`` into the ink ramp: silhouettes); ``"radial"``: pass 1 ×
            pass 2 on ``D_w k_r`` (view-dependent, computed per vertex on the
            GPU); ``"mean"``, ``"gaussian"``, ``"max"``, ``"min"``: pass 1 ×
            pass 2 on that (precomputed) curvature.
        camera : Camera, (4, 4) pose, (3,) position, or None
            None: ``inkedu.orbit(mesh)`` (front view on +z). A position looks
            at the mesh's centre.
        ramp : InkRamp or ToonRamp, optional
            Ramp of pass 1 (toon: the 1D ramp). Default: :func:`default_ramps`.
        return_depth : bool
            Also return the linear depth image (0 on the background).

        Other Parameters
        ----------------
        passes : {"both", "pass1", "pass2"}
            Which lookups to show (each pass alone for teaching).
        gain : float or "auto"
            Pass-2 gain in ``t = clamp(offset + gain · value)`` on the
            scale-free value (curvature × R, ``D_w k_r`` and Gaussian × R²,
            R the bounding-sphere radius). ``"auto"``: ``-sign / P`` with P a
            robust percentile of the inked side (see ``percentile``) and the
            mode's sign (:data:`inkedu.shading.MODE_DEFAULTS`).
        offset : float
            Pass-2 offset (default 1: value 0 is paper).
        dead_zone : float, optional
            ``|gain · value|`` at or below which pass 2 leaves the paper white
            (mode default, e.g. 0.35).
        fade : float, optional
            Weak features fade in over ``(dead_zone, dead_zone + fade]``.
        percentile : float, optional
            Percentile (of the inked side's magnitude) that the automatic gain
            maps to solid ink (mode default 95–97).
        smooth : int
            1-ring smoothing iterations of the curvature and derivative tensors
            (hence of ``k_r`` and ``D_w k_r``), once per mesh. 0: raw.
        per_view : {"gpu", "cpu"}
            Where ``n·v``, ``k_r``, ``D_w k_r``, ``sc_test`` are computed:
            vertex shader (default) or NumPy + upload each frame (reference).
        suggestive : bool
            Overlay rtsc's suggestive contours (zero crossings of ``k_r`` with
            ``sc_test > 0``, front-facing) as thin lines (paper's Fig. 8).
        line_width : float
            Width of the suggestive-contour lines, pixels.
        min_stroke_px : float
            Pass 1 keeps at least this many pixels of ink at the silhouette:
            its coordinate ``L·n`` is lowered by that many pixels' worth of its
            screen-space gradient (``fwidth``). The paper's stroke width is in
            ``L·n`` units, so without this, tightly curved silhouettes thin
            below a pixel and break up. 0 = the paper's plain mapping.
        line_color : colour, optional
            Their colour (default: ramp 1's ink).
        depth_dilution : float in [0, 1]
            Feed normalised depth into the ramps' u axis: far strokes paler
            ("far pale, near dark"); 0 = off.
        combine : {"multiply", "darken"}
            Blend of the passes: ``c1 · c2 / paper`` or ``min(c1, c2)``.
        ramp2 : InkRamp, optional
            Ramp of pass 2 (default: a softer ink ramp).
        stroke_width, softness : float, optional
            Shortcut for ``ramp=InkRamp(stroke_width=..., softness=...)``.
        filter : {"linear", "nearest"}, optional
            Override the ramps' texture filter.
        tones : int
            Toon mode: levels of the default :class:`ToonRamp`.
        light : (3,) float, optional
            Toon mode: point-light position (default: at the eye).
        a_g, a_l, d_l, a_m, d_m : float
            Toon mode: Eq. (1)'s coefficients,
            ``C = a_g a_m + a_l a_m + max(L·n, 0) d_l d_m``.
        double_sided : bool
            Draw back faces too (default: culled).
        curvature : object, optional
            Precomputed curvature (an ``inkedu.curvature`` result or a
            :class:`inkedu.shading.CurvatureFields`) instead of ``compute(mesh)``.

        Returns
        -------
        image : (h, w, 3) uint8
        depth : (h, w) float32
            Only with ``return_depth=True``.

        Raises
        ------
        ParameterError
            Unknown mode or style keyword, bad values.
        MeshError
            Unusable mesh.
        BackendError
            GL failure, or the renderer is closed.

        Notes
        -----
        Both passes happen in one draw with two samplers (the paper's two
        textured passes are two texture lookups; one draw halves the
        rasterisation cost). Per frame only uniforms change; the mesh's
        attributes (normal, ``dir_max`` + ``k_max``, ``k_min``, the derivative
        tensor) are uploaded once, in a vertex-cache-friendly order.

        References
        ----------
        The paper (``shared/PAPER.md``): Eq. (1), §2.1 (pass 1), §2.2 (pass 2,
        ``D_w k_r``), §3 (view-independent modes); DeCarlo et al., Suggestive
        Contours for Conveying Shape, SIGGRAPH 2003; Raskar & Cohen, Image
        Precision Silhouette Edges, I3D 1999 (the outline).

        Examples
        --------
        >>> import inkedu
        >>> mesh = inkedu.data.load("vase")                          # doctest: +SKIP
        >>> with inkedu.InkRenderer(256, 256) as r:                  # doctest: +SKIP
        ...     cam = inkedu.orbit(mesh, azimuth=30, elevation=20)
        ...     ink = r.render(mesh, mode="radial", camera=cam)      # pass 1 x pass 2
        ...     sil = r.render(mesh, mode="radial", camera=cam, passes="pass1")
        ...     fig8 = r.render(mesh, mode="radial", camera=cam, suggestive=True)
        ...     toon = r.render(mesh, mode="toon", tones=3, light=(5, 5, 5))
        ...     far_pale, depth = r.render(mesh, mode="mean", camera=cam,
        ...                                depth_dilution=1.0, return_depth=True)
        """
        t0 = time.perf_counter()
        if mode not in MODES:
            raise ParameterError(f"unknown mode {mode!r}; choose one of {', '.join(MODES)}")
        session = self._session()
        s = self._style(mode, style)
        r1, r2 = self._ramps(mode, ramp, s)
        tm = self._as_trimesh(mesh)
        need_curv = mode in _CURVATURE_MODES
        e = self._entry(tm, need_curv, s["smooth"], s["curvature"])
        cam = as_camera(camera, e.positions)

        # passes → shader variant
        if mode == "toon":
            passes = 1
        elif mode == "contour":
            passes = 1
        else:
            passes = {"both": 3, "pass1": 1, "pass2": 2}[s["passes"]]
        cpu = s["per_view"] == "cpu"
        suggestive = bool(s["suggestive"])
        if suggestive and not need_curv:
            raise ParameterError("suggestive=True needs curvature: use a curvature mode such as 'radial'")
        defines = {"MODE": _MODE_ID[mode], "PASSES": passes, "PERVIEW_CPU": int(cpu),
                   "SUGGESTIVE": int(suggestive), "COMBINE": 0 if s["combine"] == "multiply" else 1}
        prog = session.programs.ink_program("ink.vert", "ink.frag", defines)

        # pass-2 mapping
        gain, dz, fd = 0.0, 0.0, 0.0
        vscale = 1.0
        if need_curv:
            md = shading.MODE_DEFAULTS[mode]
            pct = s["percentile"] if s["percentile"] is not None else md["percentile"]
            gain = self._auto_gain(e, mode, pct) if s["gain"] == "auto" else s["gain"]
            dz = md["dead_zone"] if s["dead_zone"] is None else s["dead_zone"]
            fd = md["fade"] if s["fade"] is None else s["fade"]
            vscale = e.scale ** shading.VALUE_POWER[mode]
        fs = e.fields.feature_size if e.fields is not None else 1.0
        sc_thresh = shading.SUG_THRESH / (fs * fs)

        # camera
        pc = self._pcam
        pc.yfov, pc.znear, pc.zfar = cam.yfov, cam.znear, cam.zfar
        pc.aspectRatio = self.width / self.height
        self._scene.set_pose(self._cam_node, cam.pose)
        self._scene.bg_color = np.append(r1.paper_rgb, 1.0)
        d_c = float(np.linalg.norm(cam.position - e.center))

        for other in self._entries.values():
            other.pmesh.is_visible = other is e
        for pm in self._plain.values():
            pm[0].is_visible = False
        e.pmesh.primitives[0].material.doubleSided = bool(s["double_sided"])

        session.make_current()
        tex1 = self._texture(r1, s["filter"])
        tex2 = self._texture(r2, s["filter"])
        if cpu:
            pv = self._cpu_per_view(e, cam.position, need_curv)
            data = np.column_stack([pv.ndotv, pv.kr, pv.dwkr, pv.sc_test])[e.perm].astype(np.float32)
            np.nan_to_num(data, copy=False, nan=0.0, posinf=3e38, neginf=-3e38)
            session.set_vertex_buffer(e.pmesh.primitives[0], data)

        from .pyrender_adapter import gl_errors_as_backend_error

        with gl_errors_as_backend_error("setting shader uniforms"):
            prog.bind()
            prog.set_uniform("ramp1", _TEX_UNIT_1)
            prog.set_uniform("ramp2", _TEX_UNIT_2)
            prog.set_uniform("value_scale", float(vscale))
            prog.set_uniform("gain", float(gain))
            prog.set_uniform("offset", float(s["offset"]))
            prog.set_uniform("dead_zone", float(dz))
            prog.set_uniform("fade", float(fd))
            prog.set_uniform("sc_thresh", float(sc_thresh))
            prog.set_uniform("depth_dilution", float(s["depth_dilution"]))
            prog.set_uniform("depth_range", np.array([d_c - e.radius, d_c + e.radius]))
            prog.set_uniform("toon_coef", np.array([s["a_g"], s["a_l"], s["d_l"], 0.0]))
            prog.set_uniform("toon_mat", np.array([s["a_m"], s["d_m"]]))
            light = s["light"]
            prog.set_uniform("light_at_eye", 1 if light is None else 0)
            prog.set_uniform("light_pos", np.zeros(3) if light is None else light)
            prog.set_uniform("paper", r1.paper_rgb)
            prog.set_uniform("line_color", r1.ink_rgb if s["line_color"] is None else s["line_color"])
            prog.set_uniform("line_width", float(s["line_width"]))
            prog.set_uniform("min_stroke_px", float(s["min_stroke_px"]))
            prog.unbind()
            session.bind_texture(_TEX_UNIT_1, tex1)
            session.bind_texture(_TEX_UNIT_2, tex2)

        from pyrender.constants import RenderFlags

        post = None
        if s["outline_px"] > 0:
            hull = session.programs.ink_program("outline.vert", "outline.frag", {})
            V = np.linalg.inv(cam.pose)
            P = pc.get_projection_matrix(width=self.width, height=self.height)
            ink = r1.ink_rgb if s["line_color"] is None else s["line_color"]
            prim = e.pmesh.primitives[0]

            def post():
                hull.bind()
                hull.set_uniform("M", np.eye(4))
                hull.set_uniform("V", V)
                hull.set_uniform("P", P)
                hull.set_uniform("viewport", np.array([self.width, self.height], dtype=float))
                hull.set_uniform("outline_px", float(s["outline_px"]))
                hull.set_uniform("line_color", ink)
                session.draw_back_faces(prim, hull)

        color, depth = session.render(self._scene, RenderFlags.FLAT, program=prog, depth=return_depth,
                                      post_draw=post)
        self.last_frame_ms = (time.perf_counter() - t0) * 1000.0
        if return_depth:
            return color, depth
        return color

    def _cpu_per_view(self, e, cam_pos, need_curv):
        if not need_curv:
            n = e.normals
            v = cam_pos[None, :] - e.positions
            v /= np.maximum(np.linalg.norm(v, axis=1, keepdims=True), 1e-30)
            ndotv = np.einsum("ij,ij->i", n, v)
            z = np.zeros_like(ndotv)
            return shading.PerView(ndotv, z, z, z)
        if e.curv is not None and hasattr(e.curv, "per_view"):
            return e.curv.per_view(np.asarray(cam_pos, dtype=np.float64))
        f = e.fields
        return shading.per_view(e.positions, f.normals, f.dir_max, f.dir_min, f.k_max, f.k_min,
                                f.dcurv, f.feature_size, cam_pos)

    @_holds_context
    def per_view(self, mesh, camera=None, smooth: int = 1, curvature=None) -> shading.PerView:
        """The NumPy per-view fields this renderer would use for ``mesh`` and ``camera``."""
        tm = self._as_trimesh(mesh)
        e = self._entry(tm, True, int(smooth), curvature)
        cam = as_camera(camera, e.positions)
        return self._cpu_per_view(e, cam.position, True)

    # ------------------------------------------------------------------ plain pyrender
    @_holds_context
    def render_plain(self, mesh, camera=None, return_depth: bool = False):
        """The same mesh through pyrender's default (PBR) shader, for comparison/benchmarks.

        Same context, framebuffer, size and antialiasing as :meth:`render`;
        a directional light at the eye.
        """
        t0 = time.perf_counter()
        session = self._session()
        tm = self._as_trimesh(mesh)
        key = _geom_key(tm)
        pm = self._plain.get(key)
        if pm is None:
            pmesh = self._pyrender.Mesh.from_trimesh(tm, smooth=True)
            node = self._scene.add(pmesh)
            session.ensure_in_context(pmesh)
            pm = (pmesh, node)
            self._plain[key] = pm
            while len(self._plain) > 2:
                _, (om, on) = self._plain.popitem(last=False)
                self._scene.remove_node(on)
                session.forget_mesh(om)
        for other in self._entries.values():
            other.pmesh.is_visible = False
        for other in self._plain.values():
            other[0].is_visible = other is pm
        cam = as_camera(camera, np.asarray(tm.vertices))
        pc = self._pcam
        pc.yfov, pc.znear, pc.zfar = cam.yfov, cam.znear, cam.zfar
        self._scene.set_pose(self._cam_node, cam.pose)
        self._scene.set_pose(self._light_node, cam.pose)
        self._scene.bg_color = np.array([1.0, 1.0, 1.0, 1.0])
        color, depth = session.render(self._scene, 0, program=None, depth=return_depth)
        self.last_frame_ms = (time.perf_counter() - t0) * 1000.0
        return (color, depth) if return_depth else color
