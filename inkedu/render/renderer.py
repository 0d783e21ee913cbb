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

How it looks is an :class:`inkedu.InkStyle` (a preset name or an object, plus
field overrides): the renderer does what the style's fields say and nothing
else.  The modes are :data:`inkedu.modes.REGISTRY`.  The vertex attributes and
the per-frame uniforms come from :mod:`.program` (GL-free, shared with the
browser viewer).

A style with a post pass (:attr:`inkedu.InkStyle.has_post`, e.g. ``"wash"``)
draws the same ink into an offscreen target (ink grey, depth and normal packed
in one RGBA8 image) and then, in the same frame, ``shaders/post.frag``: paper
grain and light, ink bleeding into the paper (not across a nearer surface),
edge darkening, crease and depth-discontinuity lines, dry brush and far pale
(:func:`.program.post_state` gives its inputs, :mod:`.post_reference` is its
NumPy reference, :meth:`InkRenderer.post_inputs` reads the target back).  A
style without one (``"line"``, ``"paper"``) takes none of this path.

The per-view quantities ``n·v``, ``k_r``, ``D_w k_r`` and the suggestive
contour test are computed in the **vertex shader** from attributes uploaded
once per mesh (the paper's future work); no CPU work per frame.  The NumPy
path (``per_view="cpu"``) computes them with
:meth:`inkedu.curvature.Curvature.per_view` and uploads them each frame; both
give the same picture.

Examples
--------
>>> import inkedu
>>> mesh = inkedu.data.load("torus")                        # doctest: +SKIP
>>> with inkedu.InkRenderer(256, 256) as r:                 # doctest: +SKIP
...     img = r.render(mesh, mode="mean", camera=inkedu.orbit(mesh, 30, 20), style="paper")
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

from .. import modes as _modes
from ..camera import as_camera
from ..errors import BackendError, MeshError, ParameterError
from ..style import InkStyle
from . import program as _program

__all__ = ["InkRenderer", "resolve_style"]


@dataclass
class _Entry:
    """One mesh as uploaded: its shader attributes, the pyrender mesh, cached gains."""

    key: tuple
    attrs: _program.MeshAttributes
    pmesh: object  # pyrender.Mesh
    node: object  # pyrender.Node
    gains: dict = field(default_factory=dict)


def _geom_key(tm) -> tuple:
    try:
        h = hash(tm)
    except Exception:  # pragma: no cover - exotic mesh types
        h = hash((np.asarray(tm.vertices).tobytes(), np.asarray(tm.faces).tobytes()))
    return (id(tm), h, len(tm.vertices), len(tm.faces))


def _holds_context(method):
    """Run an :class:`InkRenderer` method with its GL context bound to the calling
    thread (made current on entry, released on exit; threads take turns)."""

    @functools.wraps(method)
    def wrapper(self, *args, **kwargs):
        with self._session().bound():
            return method(self, *args, **kwargs)

    return wrapper


def resolve_style(mode: str, style=None, overrides=None) -> InkStyle:
    """The :class:`InkStyle` a render uses: ``style`` (name, object, dict or None) with
    ``overrides`` applied, mode defaults filled in (ParameterError on anything invalid)."""
    m = _modes.get(mode)
    st = InkStyle.coerce(style)
    if overrides:
        st = st.replace(**overrides)
    return st.for_mode(m.name)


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
    ...     img = r.render(inkedu.data.load("sphere"), mode="contour", style="line")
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
        self._post_target = None
        self._paper: OrderedDict = OrderedDict()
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
            for tex in list(self._textures.values()) + list(self._paper.values()):
                gl.delete_texture(tex)
            if self._post_target is not None:
                gl.make_current()
                self._post_target.delete()
        except Exception:
            pass  # the context goes next, and its textures with it
        self._post_target = None
        self._paper.clear()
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
        """The GL platform in use (``"egl"``, ``"osmesa"`` or ``"pyglet"``)."""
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

    def _curvature_for(self, tm, given, st):
        """The Curvature pass 2 uses: ``given`` or computed, smoothed as the style says."""
        from ..curvature import Curvature, compute

        if given is not None:
            if not isinstance(given, Curvature):
                raise ParameterError(
                    f"curvature= must be an inkedu.curvature.Curvature, got {type(given).__name__}; "
                    "build one from arrays with Curvature.from_arrays")
            if len(given) != len(tm.vertices):
                raise ParameterError(
                    f"curvature= has {len(given)} vertices but the mesh has {len(tm.vertices)}")
            curv = given
        else:
            curv = compute(tm)
        return curv.for_style(st)

    def _entry(self, tm, need_curv: bool, st, curvature):
        gk = _geom_key(tm)
        ck = id(curvature) if curvature is not None else None
        key = gk + (ck, (st.smooth, st.smooth_radius) if need_curv else None)
        e = self._entries.get(key)
        if e is None and not need_curv:
            for k, cand in self._entries.items():  # any uploaded variant has the normals
                if k[:5] == gk + (ck,):
                    e = cand
                    break
        if e is not None:
            self._entries.move_to_end(e.key)
            return e
        e = self._build_entry(tm, key, need_curv, st, curvature)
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

    def _build_entry(self, tm, key, need_curv, st, curvature):
        pyrender = self._pyrender
        positions = np.asarray(tm.vertices, dtype=np.float64)
        faces = np.asarray(tm.faces, dtype=np.int64)
        if need_curv:
            attrs = _program.mesh_attributes(positions, faces, self._curvature_for(tm, curvature, st))
        else:
            normals = None if curvature is None else curvature.normals
            attrs = _program.mesh_attributes(positions, faces, normals=normals)
        a = attrs.arrays
        mat = pyrender.MetallicRoughnessMaterial(baseColorFactor=[1.0, 1.0, 1.0, 1.0], doubleSided=False)
        prim = pyrender.Primitive(positions=a["position"], normals=a["normal"], tangents=a["tangent"],
                                  texcoord_0=a["texcoord_0"], texcoord_1=a["texcoord_1"],
                                  color_0=a["color_0"], indices=attrs.indices, material=mat)
        pmesh = pyrender.Mesh([prim])
        node = self._scene.add(pmesh)
        pmesh.is_visible = False
        self._session().ensure_in_context(pmesh)
        return _Entry(key=key, attrs=attrs, pmesh=pmesh, node=node)

    @_holds_context
    def prepare(self, mesh, mode: str = "radial", style=None, *, curvature=None, **overrides):
        """Upload a mesh (and compute its curvature) ahead of the first frame.

        Parameters
        ----------
        mesh, mode, style, curvature, **overrides
            As for :meth:`render`.

        Returns
        -------
        float or None
            Pass 2's gain under the style (the automatic one for
            ``gain="auto"``); None for modes without a pass 2.
        """
        m = _modes.get(mode)
        st = resolve_style(mode, style, overrides)
        tm = self._as_trimesh(mesh)
        e = self._entry(tm, m.needs_curvature, st, curvature)
        return self._gain(e, m.name, st) if m.needs_curvature else None

    def _gain(self, e, mode, st) -> float:
        if st.gain != "auto":
            return float(st.gain)
        key = (mode, st.percentile, st.gain_floor, st.gain_contrast)
        g = e.gains.get(key)
        if g is None:
            from ..shading import gain_for

            g = e.gains[key] = gain_for(e.attrs.curvature, mode, st)
        return g

    # ------------------------------------------------------------------ textures
    def _cached_texture(self, cache: OrderedDict, key, limit: int, make) -> int:
        """The texture of ``key`` in ``cache``, made from ``make()`` on a miss (LRU: at most ``limit`` kept)."""
        tex = cache.get(key)
        if tex is None:
            tex = cache[key] = self._session().make_texture(*make())
            while len(cache) > limit:
                _, old = cache.popitem(last=False)
                self._session().delete_texture(old)
        else:
            cache.move_to_end(key)
        return tex

    def _texture(self, ramp):
        return self._cached_texture(self._textures, (ramp.key, ramp.filter), 16,
                                    lambda: (ramp.texture_rgb(), ramp.filter))

    # ------------------------------------------------------------------ render
    @_holds_context
    def render(self, mesh, mode: str = "radial", camera=None, style=None, *, curvature=None,
               return_depth: bool = False, **overrides):
        """Render ``mesh`` in ink.

        Parameters
        ----------
        mesh : trimesh.Trimesh, path or (vertices, faces)
            Paths and arrays go through :func:`inkedu.load_mesh`. Uploaded
            once and cached (by identity and geometry).
        mode : {"toon", "contour", "radial", "mean", "gaussian", "max", "min"}
            See :mod:`inkedu.modes`: ``"toon"``: Eq. (1) into a 1D ramp;
            ``"contour"``: pass 1 alone (``L·n`` into the ink ramp:
            silhouettes); ``"radial"``: pass 1 × pass 2 on ``D_w k_r``
            (view-dependent, computed per vertex on the GPU); ``"mean"``,
            ``"gaussian"``, ``"max"``, ``"min"``: pass 1 × pass 2 on that
            (precomputed) curvature.
        camera : Camera, (4, 4) pose, (3,) position, or None
            None: ``inkedu.orbit(mesh)`` (front view on +z). A position looks
            at the mesh's centre.
        style : str, InkStyle, dict or None
            A preset name (:meth:`InkStyle.presets`: ``"paper"``, ``"line"``,
            ``"wash"``...), an :class:`~inkedu.InkStyle`, or a dict of fields;
            None is ``"line"``.
        curvature : inkedu.curvature.Curvature, optional
            Use this curvature instead of ``inkedu.curvature.compute(mesh)``
            (e.g. reference data, :meth:`Curvature.from_arrays`).
        return_depth : bool
            Also return the linear depth image (0 on the background).
        **overrides
            :class:`~inkedu.InkStyle` fields to change for this frame
            (``stroke_width=0.3``, ``suggestive=True``, ``ramp1=InkRamp(...)``).
            An unknown name raises ParameterError naming the closest fields.

        Returns
        -------
        image : (h, w, 3) uint8
        depth : (h, w) float32
            Only with ``return_depth=True``.

        Raises
        ------
        ParameterError
            Unknown mode, style or field, bad values.
        MeshError
            Unusable mesh.
        BackendError
            GL failure, or the renderer is closed.

        Notes
        -----
        Both passes happen in one draw with two samplers (the paper's two
        textured passes are two texture lookups; one draw halves the
        rasterisation cost). Per frame only uniforms change; the mesh's
        attributes (:mod:`inkedu.render.program`) are uploaded once, in a
        vertex-cache-friendly order.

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
        ...     paper = r.render(mesh, mode="radial", camera=cam, style="paper")
        ...     sil = r.render(mesh, mode="radial", camera=cam, passes="pass1")
        ...     fig8 = r.render(mesh, mode="radial", camera=cam, suggestive=True)
        ...     toon = r.render(mesh, mode="toon", tones=3, light=(5, 5, 5))
        ...     far_pale, depth = r.render(mesh, mode="mean", camera=cam,
        ...                                depth_dilution=1.0, return_depth=True)
        """
        t0 = time.perf_counter()
        m = _modes.get(mode)
        st = resolve_style(mode, style, overrides)
        session = self._session()
        tm = self._as_trimesh(mesh)
        e = self._entry(tm, m.needs_curvature, st, curvature)
        cam = as_camera(camera, e.attrs.positions)
        gain = self._gain(e, m.name, st) if m.needs_curvature else 0.0
        fs = _program.frame_state(e.attrs, m.name, st, cam, gain)
        prog = session.programs.ink_program("ink.vert", "ink.frag", fs.defines)

        # camera (model space)
        cm = fs.camera
        pc = self._pcam
        pc.yfov, pc.znear, pc.zfar = cm.yfov, cm.znear, cm.zfar
        pc.aspectRatio = self.width / self.height
        self._scene.set_pose(self._cam_node, cm.pose)
        self._scene.bg_color = np.append(fs.paper, 1.0)

        for other in self._entries.values():
            other.pmesh.is_visible = other is e
        for pm in self._plain.values():
            pm[0].is_visible = False
        e.pmesh.primitives[0].material.doubleSided = bool(st.double_sided)

        session.make_current()
        r1, r2 = fs.ramps
        tex1 = self._texture(r1)
        tex2 = self._texture(r2 if r2 is not None else r1)
        if st.per_view == "cpu":
            session.set_vertex_buffer(e.pmesh.primitives[0],
                                      _program.cpu_per_view(e.attrs, cam, m.needs_curvature))

        from .pyrender_adapter import gl_errors_as_backend_error

        with gl_errors_as_backend_error("setting shader uniforms"):
            prog.bind()
            for name, unit in _program.TEXTURE_UNITS.items():
                prog.set_uniform(name, unit)
            for name, value in fs.uniforms.items():
                prog.set_uniform(name, value)
            prog.unbind()
            session.bind_texture(_program.TEXTURE_UNITS["ramp1"], tex1)
            session.bind_texture(_program.TEXTURE_UNITS["ramp2"], tex2)

        from pyrender.constants import RenderFlags

        post = None
        if st.outline_px > 0:
            hull = session.programs.ink_program("outline.vert", "outline.frag", {"POST": fs.defines["POST"]})
            V = np.linalg.inv(cm.pose)
            P = pc.get_projection_matrix(width=self.width, height=self.height)
            prim = e.pmesh.primitives[0]
            ink = fs.uniforms["line_color"]

            def post():
                hull.bind()
                hull.set_uniform("M", np.eye(4))
                hull.set_uniform("V", V)
                hull.set_uniform("P", P)
                hull.set_uniform("viewport", np.array([self.width, self.height], dtype=float))
                hull.set_uniform("outline_px", float(st.outline_px))
                hull.set_uniform("line_color", ink)
                if "post_depth" in fs.uniforms:
                    hull.set_uniform("post_depth", fs.uniforms["post_depth"])
                session.draw_back_faces(prim, hull)

        if st.has_post:
            bounds = _program.object_bounds(e.attrs, fs, self.width, self.height)
            color, depth = self._render_post(st, prog, return_depth, post, bounds)
        else:
            color, depth = session.render(self._scene, RenderFlags.FLAT, program=prog, depth=return_depth,
                                          post_draw=post)
        self.last_frame_ms = (time.perf_counter() - t0) * 1000.0
        if return_depth:
            return color, depth * np.float32(e.attrs.space.scale)  # model units → mesh units
        return color

    # ------------------------------------------------------------------ post pass
    def _paper_texture(self, seed: int) -> int:
        return self._cached_texture(self._paper, seed, 4, lambda: (_program.paper_tile(seed), "nearest"))

    def _render_post(self, st, prog, return_depth, post_draw, bounds):
        """The ink draw into an offscreen target, then the post pass (``shaders/post.frag``)."""
        from pyrender.constants import RenderFlags

        from .pyrender_adapter import PostTarget, render_with_post

        session = self._session()
        # depth is blitted into a single-sampled output; a multisampled one needs the shader to write it
        ps = _program.post_state(st, depth_out=return_depth and self.antialias, bounds=bounds)
        post_prog = session.programs.ink_program("post.vert", "post.frag", ps.defines)
        if self._post_target is None:
            self._post_target = PostTarget()
        units = dict(_program.POST_TEXTURE_UNITS)
        if not ps.defines["POST_DEPTH_OUT"]:
            units.pop("depth_buf")
        self._last_post = ps
        u = ps.uniforms
        paper_key = (ps.seed, tuple(u["paper_rgb"]), u["relief"], tuple(sorted(ps.defines.items())))
        return render_with_post(session, self._post_target, self._scene, RenderFlags.FLAT, prog, post_prog,
                                u, units, self._paper_texture(ps.seed), paper_key=paper_key,
                                depth=return_depth, post_draw=post_draw)

    @_holds_context
    def post_inputs(self):
        """The last post-pass frame's inputs: what the ink draw wrote and the post pass read.

        For the NumPy reference (:func:`inkedu.render.post_reference.apply`) and tests.

        Returns
        -------
        dict
            ``ink``: (h, w, 4) uint8, top row first (the packed ink buffer, see
            :class:`inkedu.render.program.PostState`); ``depth``: (h, w) float32
            window depth; ``state``: the frame's
            :class:`~inkedu.render.program.PostState`; ``paper``: the paper tile.

        Raises
        ------
        BackendError
            No frame with a post pass has been rendered.
        """
        if self._post_target is None or self._post_target.fbo is None:
            from ..errors import BackendError as _BE

            raise _BE("no frame with a post pass has been rendered (use a style with one, e.g. 'wash')")
        out = self._post_target.read()
        out["state"] = self._last_post
        out["paper"] = _program.paper_tile(self._last_post.seed)
        return out

    @_holds_context
    def per_view(self, mesh, camera=None, style=None, *, curvature=None, **overrides):
        """The per-view fields this renderer's CPU path uses for ``mesh`` and ``camera``.

        Returns
        -------
        inkedu.curvature.PerView
            From the curvature the renderer uploads (smoothed as the style's
            ``smooth_radius`` and ``smooth`` say).
        """
        st = resolve_style("radial", style, overrides)
        tm = self._as_trimesh(mesh)
        e = self._entry(tm, True, st, curvature)
        cam = as_camera(camera, e.attrs.positions)
        return e.attrs.curvature.per_view(cam)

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
