"""The browser path of :class:`~inkedu.widgets.InkViewer`: the ink shaders in the reader's browser (WebGL2).

The kernel sends, through one anywidget (:class:`InkCanvasGL`, ES module
``static/viewer.js`` inside the package):

* **once per mesh**: the vertex attributes of
  :func:`inkedu.render.program.mesh_attributes` as one binary float32 buffer
  (``vertex_data``, attribute layout in ``scene``) and the triangles as a
  uint32 buffer (``index_data``);
* **when they change**: the shader programs (GLSL ES 3.00 derived from
  ``inkedu/render/shaders`` by :func:`inkedu.render.webgl.to_webgl2`), the
  pass list with each pass's uniforms (:func:`inkedu.render.program.frame_state`
  minus :data:`CAMERA_UNIFORMS`) and the ramp textures (RGB8 bytes);
* **nothing per frame**: orbit, zoom and pan run in JavaScript, which computes
  :data:`CAMERA_UNIFORMS` from the orbit parameters exactly as
  :meth:`FrameState.matrices` does.  The camera comes back to the kernel
  (``camera`` trait: throttled while dragging, and on release) and so does
  the settled canvas (a PNG custom message, for :meth:`InkViewer.screenshot`).

No OpenGL is needed on the server for any of it: the pass-2 gain comes from
:func:`inkedu.shading.gain_for` on the curvature (NumPy).
"""

from __future__ import annotations

import contextlib
import math
import threading
import time
from pathlib import Path

import anywidget
import numpy as np
import traitlets

from ._common import decode_png

#: The ES module the browser runs (shipped as package data; nothing is fetched at run time).
ASSET = Path(__file__).resolve().parent / "static" / "viewer.js"

#: Uniforms the browser computes from its camera (viewer.js ``CAMERA_UNIFORMS``); all others come
#: from :func:`inkedu.render.program.frame_state` and :func:`~inkedu.render.program.post_state`.
CAMERA_UNIFORMS = ("M", "V", "P", "cam_pos", "depth_range", "viewport", "post_depth")

#: ink.vert's ``layout(location = 6) in mat4 inst_m`` (pyrender's instance matrix): the browser
#: gives it the identity as constant attribute values at locations 6..9.
INSTANCE_MATRIX_LOCATION = 6

#: How long :meth:`InkViewer.screenshot` waits for the browser by default, seconds.
SCREENSHOT_TIMEOUT_S = 10.0

#: Bounding radii the orbit target may move from the mesh's centre (pan).
PAN_LIMIT = 2.0


class InkCanvasGL(anywidget.AnyWidget):
    """The browser path's image view: a WebGL2 canvas that runs the ink shaders (DOM class ``inkedu-viewer``).

    Its traits are the protocol described in ``static/viewer.js``; use it
    through :class:`~inkedu.widgets.InkViewer`.
    """

    _esm = ASSET
    width = traitlets.Int(480).tag(sync=True)
    height = traitlets.Int(360).tag(sync=True)
    scene = traitlets.Dict().tag(sync=True)
    vertex_data = traitlets.Bytes(b"").tag(sync=True)
    index_data = traitlets.Bytes(b"").tag(sync=True)
    programs = traitlets.Dict().tag(sync=True)
    passes = traitlets.List().tag(sync=True)
    textures = traitlets.Dict().tag(sync=True)
    screen_textures = traitlets.Dict().tag(sync=True)
    frame = traitlets.Dict().tag(sync=True)
    camera = traitlets.Dict().tag(sync=True)
    push_frames = traitlets.Bool(True).tag(sync=True)


def _jsonable(value):
    """A uniform value as JSON numbers (floats, ints, lists)."""
    if isinstance(value, (bool, np.bool_)):
        return int(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value)
    return [float(x) for x in np.asarray(value, dtype=np.float64).ravel()]


def texture_payload(ramp) -> dict:
    """A ramp as the browser uploads it: RGB8 bytes, row 0 = v 0 (as the offscreen renderer)."""
    return _rgb_payload(ramp.texture_rgb(), f"{ramp.key}-{ramp.filter}", ramp.filter)


def _rgb_payload(rgb, key: str, filt: str) -> dict:
    rgb = np.ascontiguousarray(rgb, dtype=np.uint8)
    h, w = rgb.shape[:2]
    return {"key": key, "width": int(w), "height": int(h), "filter": filt, "data": rgb.tobytes()}


def scene_payload(attrs, key: str, distance0: float, yfov: float, limits: dict) -> tuple[dict, bytes, bytes]:
    """The mesh part of the protocol: (``scene`` dict, vertex bytes, index bytes).

    Parameters
    ----------
    attrs : inkedu.render.program.MeshAttributes
    key : str
        Names this upload (the browser rebuilds its buffers when it changes).
    distance0 : float
        The orbit distance at zoom 1 (world units).
    yfov : float
        Vertical field of view, radians.
    limits : dict
        ``{"elevation": (lo, hi), "zoom": (lo, hi)}`` (the sliders' ranges).
    """
    from ..render.program import ATTRIBUTE_LOCATIONS

    layout, chunks, offset = [], [], 0
    n = len(attrs.arrays["position"])
    for name, loc in ATTRIBUTE_LOCATIONS.items():
        a = np.ascontiguousarray(attrs.arrays[name], dtype=np.float32)
        if a.shape[0] != n:
            from ..errors import MeshError

            raise MeshError(f"attribute {name} has {a.shape[0]} rows for {n} vertices")
        layout.append({"name": name, "location": int(loc), "size": int(a.shape[1]), "offset": offset})
        chunks.append(a.tobytes())
        offset += a.nbytes
    indices = np.ascontiguousarray(attrs.indices, dtype=np.uint32)
    sp = attrs.space
    constants = {str(INSTANCE_MATRIX_LOCATION + i): [1.0 if j == i else 0.0 for j in range(4)] for i in range(4)}
    scene = {
        "key": key,
        "n_vertices": int(n),
        "n_indices": int(indices.size),
        "triangles": int(len(indices)),
        "attributes": layout,
        "constants": constants,
        "center": [float(x) for x in sp.point(attrs.center)],
        "radius": float(sp.length(attrs.radius)),
        "distance0": float(sp.length(distance0)),
        "yfov": float(yfov),
        "limits": {"elevation": [float(x) for x in limits["elevation"]],
                   "zoom": [float(x) for x in limits["zoom"]], "pan": PAN_LIMIT},
    }
    return scene, b"".join(chunks), indices.tobytes()


def frame_payload(fs, style, post=None) -> tuple[dict, list[dict], dict, dict]:
    """What the browser draws one style with: ``(programs, passes, textures, screen_textures)``.

    Parameters
    ----------
    fs : inkedu.render.program.FrameState
    style : inkedu.InkStyle
        Resolved for the mode.
    post : inkedu.render.program.PostState, optional
        The post pass's inputs when the style has one (``style.has_post``).

    Returns
    -------
    programs : dict
        Key → GLSL ES 3.00 sources (:func:`inkedu.render.webgl.webgl2_program`).
    passes : list of dict
        The ink pass (its uniforms: ``fs.uniforms`` minus :data:`CAMERA_UNIFORMS`), the
        outline pass when ``style.outline_px > 0``, and with a post pass: both draw into the
        offscreen target ``"scene"`` and a full-screen pass (``post.frag``) samples it as
        ``"@scene"``, with the paper tile.
    textures : dict
        The ramps (small; they change with the style).
    screen_textures : dict
        The post pass's paper tile (256² RGB; changes with the paper's seed only).
    """
    from ..render.program import POST_TEXTURE_UNITS, TEXTURE_UNITS, paper_tile
    from ..render.webgl import webgl2_program

    has_post = post is not None
    out = "scene" if has_post else "screen"
    ink = webgl2_program("ink.vert", "ink.frag", {**fs.defines, "PERVIEW_CPU": 0})
    programs = {ink["key"]: {"vertex": ink["vertex"], "fragment": ink["fragment"]}}
    uniforms = {k: _jsonable(v) for k, v in fs.uniforms.items() if k not in CAMERA_UNIFORMS}
    samplers = {name: {"texture": name, "unit": int(unit)} for name, unit in TEXTURE_UNITS.items()}
    passes = [{"name": "ink", "kind": "mesh", "program": ink["key"], "output": out,
               "cull": "none" if style.double_sided else "back", "uniforms": uniforms, "textures": samplers}]
    if style.outline_px > 0:
        hull = webgl2_program("outline.vert", "outline.frag", {"POST": int(has_post)})
        programs[hull["key"]] = {"vertex": hull["vertex"], "fragment": hull["fragment"]}
        passes.append({"name": "outline", "kind": "mesh", "program": hull["key"], "output": out,
                       "cull": "front", "textures": {},
                       "uniforms": {"outline_px": float(style.outline_px),
                                    "line_color": _jsonable(fs.uniforms["line_color"])}})
    r1, r2 = fs.ramps
    textures = {"ramp1": texture_payload(r1), "ramp2": texture_payload(r2 if r2 is not None else r1)}
    screen_textures = {}
    if has_post:
        wash = webgl2_program("post.vert", "post.frag", {**post.defines, "POST_DEPTH_OUT": 0})
        programs[wash["key"]] = {"vertex": wash["vertex"], "fragment": wash["fragment"]}
        passes.append({"name": "post", "kind": "screen", "program": wash["key"], "output": "screen",
                       "uniforms": {k: _jsonable(v) for k, v in post.uniforms.items()},
                       "textures": {"ink_buf": {"texture": "@scene", "unit": POST_TEXTURE_UNITS["ink_buf"]},
                                    "paper_tex": {"texture": "paper", "unit": POST_TEXTURE_UNITS["paper_tex"]}}})
        screen_textures["paper"] = _rgb_payload(paper_tile(post.seed), f"paper-{post.seed}", "nearest")
    return programs, passes, textures, screen_textures


@contextlib.contextmanager
def _flag(obj, name):
    setattr(obj, name, True)
    try:
        yield
    finally:
        setattr(obj, name, False)


class _Shot:
    """A canvas the browser sent: pixels and what they show."""

    def __init__(self, content, pixels):
        self.seq = content.get("seq")
        self.camera = content.get("camera") or {}
        self.reason = content.get("reason")
        self.pixels = pixels
        self.received = time.monotonic()


class BrowserPath:
    """Mixin of :class:`InkViewer`: draw in the browser with WebGL2."""

    # ------------------------------------------------------------------ set-up
    def _make_browser_view(self):
        w, h = self._size
        # a fixed size: in a flex row (the viewer's HBox) the canvas must not shrink under the panel
        view = InkCanvasGL(width=int(w), height=int(h),
                           layout={"width": f"{int(w)}px", "min_width": f"{int(w)}px", "flex": "0 0 auto"})
        view.add_class("inkedu-viewer")
        view.on_msg(self._on_browser_msg)
        view.observe(self._on_browser_camera, names="camera")
        return view

    def _browser_setup(self):
        self._gl_lock = threading.RLock()
        self._gl_seq = 0
        self._gl_sent = None  # what the browser was last sent (to skip identical pushes)
        self._gl_scene_key = None
        self._gl_attrs = {}  # smooth (or None) -> MeshAttributes
        self._gl_status = None
        self._gl_shot = None
        self._gl_waiters = {}
        self._gl_request = 0
        self._gl_msg_threads = set()
        self._gl_camera_from_browser = False
        self.browser_error = None

    # ------------------------------------------------------------------ the mesh in the browser
    def _curvature(self):
        """The mesh's (unsmoothed) curvature, computed once (NumPy; no GL)."""
        if self._raw_curvature is None:
            from ..curvature import compute

            self._raw_curvature = compute(self.mesh)
        return self._raw_curvature

    def _browser_attrs(self, needs_curvature: bool, smooth: int):
        """The MeshAttributes the browser draws (curvature ones once a curvature mode was asked for)."""
        from ..render.program import mesh_attributes

        if needs_curvature:
            key = int(smooth)
            if key not in self._gl_attrs:
                curv = self._curvature().smoothed(key)
                self._gl_attrs = {key: mesh_attributes(self.mesh.vertices, self.mesh.faces, curv)}
            return key, self._gl_attrs[key]
        if self._gl_attrs:  # any uploaded variant has the normals (as the offscreen renderer does)
            key = next(iter(self._gl_attrs))
            return key, self._gl_attrs[key]
        self._gl_attrs = {None: mesh_attributes(self.mesh.vertices, self.mesh.faces)}
        return None, self._gl_attrs[None]

    def _browser_gain(self, mode, style) -> float:
        """Pass 2's automatic (or the style's) gain from the curvature, in NumPy (no GL)."""
        from ..shading import gain_for

        cache = self.__dict__.setdefault("_gain_cache", {})
        st = style.for_mode(mode)
        if st.gain != "auto":
            return float(st.gain)
        key = (mode, st.smooth, st.percentile, st.gain_floor, st.gain_contrast)
        if key not in cache:
            cache[key] = gain_for(self._curvature().smoothed(st.smooth), mode, st)
        return cache[key]

    def _push_state(self):
        """Send the browser what changed (programs, passes, uniforms, textures; the mesh when new)."""
        if self._path != "browser" or self._closed:
            return
        from .. import modes as _modes
        from ..render.program import frame_state, post_state

        with self._gl_lock:
            args = self.render_args()
            mode = args["mode"]
            m = _modes.get(mode)
            st = args["style"].for_mode(mode)
            smooth_key, attrs = self._browser_attrs(m.needs_curvature, st.smooth)
            gain = float(st.gain) if m.needs_curvature else 0.0
            fs = frame_state(attrs, mode, st, args["camera"], gain)
            # the post pass everywhere (bounds=None): its object rectangle only saves work, and it
            # depends on the camera, which the kernel does not follow frame by frame
            post = post_state(st) if st.has_post else None
            programs, passes, textures, screen_textures = frame_payload(fs, st, post)
            clear = [float(x) for x in fs.paper]
            scene_key = f"{id(self.mesh)}:{smooth_key}"
            view = self.view
            sent = (scene_key, tuple(programs), passes, tuple(t["key"] for t in textures.values()),
                    tuple(t["key"] for t in screen_textures.values()), clear)
            if sent != self._gl_sent:
                self._gl_seq += 1
                with view.hold_sync():
                    if scene_key != self._gl_scene_key:
                        scene, vb, ib = scene_payload(
                            attrs, scene_key, self._base_distance_world(), self._yfov,
                            {"elevation": (self.elevation.min, self.elevation.max),
                             "zoom": (self.zoom.min, self.zoom.max)})
                        view.scene = scene
                        view.vertex_data = vb
                        view.index_data = ib
                        self._gl_scene_key = scene_key
                    view.programs = programs
                    view.passes = passes
                    view.textures = textures
                    if screen_textures.keys() != view.screen_textures.keys() or any(
                            t["key"] != view.screen_textures[k]["key"] for k, t in screen_textures.items()):
                        view.screen_textures = screen_textures
                    view.frame = {"seq": self._gl_seq, "clear": clear}
                self._gl_sent = sent
            self._update_ramp_preview(fs.ramps[0])
            self._update_browser_label()

    def _camera_state(self) -> dict:
        return {"azimuth": float(self.azimuth.value), "elevation": float(self.elevation.value),
                "zoom": float(self.zoom.value), "pan": [float(x) for x in self._pan]}

    def _push_camera(self):
        if self._path != "browser" or self._closed or self._gl_camera_from_browser:
            return
        self.view.camera = {**self._camera_state(), "source": "kernel"}

    def _update_browser_label(self):
        st = self._gl_status or {}
        if st.get("webgl2"):
            where = f"drawn in the browser: WebGL2 · {st.get('renderer', '?')}"
        elif st:
            where = "no WebGL2 in this browser"
        else:
            where = "drawn in the browser (WebGL2), once the view is shown"
        self.fps.value = f"{where} · {len(self.mesh.faces):,} triangles · {self.mode.value}"

    # ------------------------------------------------------------------ messages from the browser
    def _on_browser_camera(self, change):
        new = change["new"] or {}
        if new.get("source") in (None, "kernel") or self._closed:
            return
        try:
            az, el, zoom = float(new["azimuth"]), float(new["elevation"]), float(new["zoom"])
            pan = [float(x) for x in new.get("pan") or (0.0, 0.0, 0.0)]
        except (KeyError, TypeError, ValueError):
            return  # not a camera: ignore rather than break the kernel
        if not all(map(math.isfinite, (az, el, zoom, *pan))) or len(pan) != 3:
            return
        with self._gl_lock, _flag(self, "_gl_camera_from_browser"):
            with self.hold_trait_notifications():
                self._pan = tuple(pan)
                self.orbit_to(az, el)
                self.zoom.value = min(self.zoom.max, max(self.zoom.min, zoom))
            self._dirty = True
        self.camera_syncs += 1

    def _on_browser_msg(self, widget, content, buffers):
        self._gl_msg_threads.add(threading.get_ident())
        if not isinstance(content, dict):
            return
        kind = content.get("type")
        if kind == "status":
            self._on_browser_status(content)
        elif kind == "frame":
            shot = None
            if buffers and not content.get("error"):
                try:
                    shot = _Shot(content, decode_png(buffers[0]))
                except Exception as exc:  # a broken image must not break the kernel
                    self.browser_error = f"could not decode the canvas the browser sent: {exc}"
            elif content.get("error"):
                self.browser_error = str(content["error"])
            if shot is not None:
                self._gl_shot = shot
            waiter = self._gl_waiters.get(content.get("id"))
            if waiter is not None:
                waiter[1] = shot
                waiter[0].set()
        elif kind == "error":
            self.browser_error = str(content.get("message", ""))[:2000]
            self.notice.value = f"<span style='color:#a33'>browser viewer: {_html(self.browser_error)}</span>"

    def _on_browser_status(self, content):
        first = self._gl_status is None
        if first or content.get("webgl2"):
            self._gl_status = dict(content)
        if content.get("webgl2"):
            self._update_browser_label()
            return
        if not first:
            return
        reason = content.get("reason") or "no WebGL2 context"
        if self._render_choice == "auto":
            self._fall_back_to_kernel(f"WebGL2 is not available in this browser ({reason})")
        else:
            self.notice.value = (f"<b>WebGL2 is not available in this browser</b> ({_html(reason)}); "
                                 "use <code>InkViewer(..., render='kernel')</code> (or <code>'auto'</code>).")
            self._update_browser_label()

    # ------------------------------------------------------------------ pixels back to the kernel
    def _browser_screenshot(self, timeout: float) -> np.ndarray:
        shot = self._gl_shot
        if shot is not None and self._shows_current_state(shot):
            return shot.pixels.copy()
        from ..errors import BackendError

        if self._gl_status is not None and not self._gl_status.get("webgl2"):
            raise BackendError("this browser has no WebGL2, so there is no canvas to read")
        if threading.get_ident() in self._gl_msg_threads:
            # the browser's answers are handled by this very thread: waiting here would only block them
            raise BackendError(
                "the browser's canvas for the current view has not arrived yet, and this front end delivers "
                "widget messages only between cells; call viewer.screenshot() again in a new cell "
                "(the view is sent once it has been still for half a second)")
        with self._gl_lock:
            self._gl_request += 1
            rid = self._gl_request
            waiter = self._gl_waiters[rid] = [threading.Event(), None]
        try:
            self.view.send({"type": "screenshot", "id": rid})
            if not waiter[0].wait(timeout):
                raise BackendError(
                    f"the browser did not send its canvas within {timeout:g} s. Is the viewer displayed in a "
                    "browser with WebGL2? (JupyterLab 4.4+ delivers widget messages while a cell runs; in "
                    "other front ends call viewer.screenshot() in a cell of its own once the view is shown.)")
        finally:
            self._gl_waiters.pop(rid, None)
        if waiter[1] is None:
            raise BackendError(f"the browser could not read its canvas: {self.browser_error or 'no image'}")
        return waiter[1].pixels.copy()

    def _shows_current_state(self, shot) -> bool:
        if shot.seq != self._gl_seq:
            return False
        cam = self._camera_state()
        got = shot.camera
        try:
            same = all(abs(float(got[k]) - cam[k]) <= 1e-9 * max(1.0, abs(cam[k]))
                       for k in ("azimuth", "elevation", "zoom"))
            same = same and np.allclose(got.get("pan", (0, 0, 0)), cam["pan"], atol=1e-12)
        except (KeyError, TypeError, ValueError):
            return False
        return bool(same)


def _html(text) -> str:
    import html

    return html.escape(str(text))


def browser_viewer_status() -> tuple[bool, str]:
    """Whether the browser viewer (``InkViewer(render="browser")``) can be used here, and why.

    Checks what the server side needs: anywidget importable, the ES module
    shipped in the package, and the WebGL2 shaders derived from the GLSL
    sources.  Whether the *reader's* browser has WebGL2 only the browser can
    say (``render="auto"`` falls back to the kernel path when it has not).

    Returns
    -------
    ok : bool
    message : str
        One line, e.g. for ``inkedu doctor``.
    """
    try:
        import anywidget as _aw
    except ImportError as exc:  # pragma: no cover - anywidget is a dependency
        return False, f"anywidget is not importable ({exc}); pip install anywidget"
    version = getattr(_aw, "__version__", "?")
    if not ASSET.is_file():
        return False, f"the viewer's ES module is missing ({ASSET}); reinstall inkedu"
    text = ASSET.read_text(encoding="utf-8")
    if "export default" not in text:
        return False, f"{ASSET} is not the viewer's ES module (no default export); reinstall inkedu"
    try:
        from ..render.webgl import all_programs

        n = len(all_programs())
    except Exception as exc:
        return False, f"the WebGL2 shaders cannot be derived: {exc}"
    return True, (f"browser viewer ready: anywidget {version}, {ASSET.name} ({len(text) // 1024} KB), "
                  f"{n} WebGL2 shader variants derived from inkedu/render/shaders "
                  "(the reader's browser needs WebGL2)")
