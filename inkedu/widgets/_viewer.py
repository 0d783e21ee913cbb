"""InkViewer: the controls, the state, and the choice between the browser and the kernel path."""

from __future__ import annotations

import ipywidgets as W
import numpy as np

from ._browser import BrowserPath
from ._common import as_mesh, field_control, png_bytes, ramp_preview
from ._kernel import KernelPath

#: What ``InkViewer(render=...)`` accepts.
RENDER_CHOICES = ("auto", "browser", "kernel")


class InkViewer(KernelPath, BrowserPath, W.VBox):
    """An interactive ink rendering of one mesh.

    Parameters
    ----------
    mesh : trimesh.Trimesh, path or bundled name
        The mesh (:func:`inkedu.load_mesh` / :func:`inkedu.data.load` are
        applied to a path or a name such as ``"torus"``).
    mode : str
        One of :data:`inkedu.MODES` (``"radial"``, ``"mean"``, ...).
    style : str, InkStyle or dict, optional
        The starting style (a preset name or an :class:`~inkedu.InkStyle`;
        default ``"line"``); the style menu switches presets.
    width, height : int
        Size of the rendered image in pixels.
    azimuth, elevation : float
        Initial orbit angles in degrees (see :func:`inkedu.orbit`).
    controls : sequence of str or dict, optional
        More :class:`~inkedu.InkStyle` fields to put on controls (a slider,
        checkbox or menu built from the field's range, choices and doc), e.g.
        ``["a_g", "depth_dilution"]``; a dict also gives their starting values.
    renderer : InkRenderer, optional
        Share an existing renderer of the same size for kernel renders; by
        default the viewer opens (and :meth:`close` releases) its own when it
        first needs one.
    max_fps : float
        Upper bound on the kernel path's background render rate.
    render : {"auto", "browser", "kernel"}
        Where the picture is drawn. ``"browser"``: the ink shaders run in the
        reader's browser with WebGL2 (orbit at display rate, no OpenGL and no
        work per frame on the server). ``"kernel"``: :class:`~inkedu.InkRenderer`
        renders on the server and frames are sent as images (jupyter_rfb).
        ``"auto"`` (default): the browser when it has WebGL2, else the kernel,
        with a one-line notice.
    **overrides
        Style fields to change from the start (``stroke_width=0.3``).

    Attributes
    ----------
    view : anywidget or jupyter_rfb widget
        The image (DOM class ``inkedu-viewer``); drag on it to orbit.
    azimuth, elevation, zoom : ipywidgets.FloatSlider
        Orbit controls (degrees, degrees, distance factor; the mouse wheel zooms).
    mode : ipywidgets.Dropdown
        The pass-2 signal.
    style_choice : ipywidgets.Dropdown
        The preset the editor starts from (DOM class ``inkedu-style``).
    stroke_width, softness : ipywidgets.FloatSlider
        Ramp editor: the style's ``stroke_width`` and ``softness`` fields
        (``stroke_width`` has DOM class ``inkedu-stroke-width``).
    gain : ipywidgets.FloatSlider
        Pass-2 gain as a multiple of the style's gain (the automatic gain
        for ``gain="auto"``, :func:`inkedu.shading.gain_for`): 1 = the style's,
        2 = twice as much interior ink.
    filter : ipywidgets.ToggleButtons
        The style's ``filter``: ``"linear"`` (GL_LINEAR) or ``"nearest"`` (GL_NEAREST).
    tones : ipywidgets.IntSlider
        Grey levels: the style's ``ramp_tones`` (0 or 1: continuous), or in
        ``toon`` mode its ``tones`` (toon levels; below 2: 3).
    ramp_preview : ipywidgets.Image
        The current pass-1 ramp texture as an image, updated when it changes.
    fps : ipywidgets.Label
        Readout: render time (kernel path) or the browser's GPU (browser path).
    notice : ipywidgets.HTML
        One line when something needs saying (e.g. the fall-back to the kernel).
    controls : dict[str, ipywidgets.Widget]
        The extra field controls given by ``controls=``.
    render_count : int
        How many renders the *kernel* has done (the browser path does none
        unless :meth:`frame` asks for one).
    camera_syncs : int
        How many camera updates came back from the browser.
    """

    #: the style fields the built-in ramp editor shows
    EDITOR_FIELDS = ("stroke_width", "softness")

    def __init__(
        self,
        mesh,
        mode="radial",
        *,
        style=None,
        width=480,
        height=360,
        azimuth=30.0,
        elevation=15.0,
        controls=None,
        renderer=None,
        max_fps=30.0,
        render="auto",
        **overrides,
    ):
        # state first, so that a failure below leaves an object close() can handle
        self._timer = None
        self._ink_renderer = None
        self._own_renderer = False
        self._closed = False
        self._path = None
        from .. import modes as _modes
        from ..camera import DEFAULT_YFOV
        from ..errors import ParameterError
        from ..style import InkStyle

        if render not in RENDER_CHOICES:
            raise ParameterError(f"render must be one of {', '.join(map(repr, RENDER_CHOICES))}, got {render!r}")
        mode = _modes.check(mode)
        base = InkStyle.coerce(style).replace(**overrides)
        preset = style if isinstance(style, str) else None
        extra = dict.fromkeys(controls) if isinstance(controls, (list, tuple)) else dict(controls or {})
        InkStyle.check_names(extra)
        self.mesh = as_mesh(mesh)
        self.max_fps = float(max_fps)
        self.render_count = 0
        self.camera_syncs = 0
        self._render_choice = render
        self._size = (int(width), int(height))
        self._yfov = DEFAULT_YFOV
        self._base = base
        self._last = None
        self._last_ms = float("nan")
        self._dirty = True
        self._next_allowed = 0.0
        self._drag = None
        self._base_distance = None
        self._pan = (0.0, 0.0, 0.0)
        self._raw_curvature = None
        self._browser_setup()
        if renderer is not None:
            self._ink_renderer = renderer
        elif render == "kernel":
            self._kernel_renderer()  # fail early (and clearly) without server OpenGL

        slider_layout = W.Layout(width="320px")
        style_desc = {"description_width": "90px"}

        def fslider(desc, lo, hi, step, value, cls=None, tooltip=None):
            s = W.FloatSlider(value=value, min=lo, max=hi, step=step, description=desc,
                              continuous_update=True, readout_format=".2f",
                              layout=slider_layout, style=style_desc)
            if tooltip:
                s.tooltip = tooltip
            if cls:
                s.add_class(cls)
            return s

        self.azimuth = fslider("azimuth", -180.0, 180.0, None, float(azimuth), "inkedu-azimuth")
        self.elevation = fslider("elevation", -89.0, 89.0, None, float(elevation), "inkedu-elevation")
        self.zoom = fslider("zoom", 0.4, 2.5, None, 1.0, "inkedu-zoom")
        self.mode = W.Dropdown(options=list(_modes.NAMES), value=mode, description="mode",
                               layout=slider_layout, style=style_desc)
        self.mode.add_class("inkedu-mode")
        names = list(InkStyle.presets())
        self.style_choice = W.Dropdown(options=names + ([] if preset in names else ["(custom)"]),
                                       value=preset if preset in names else "(custom)",
                                       description="style", layout=slider_layout, style=style_desc)
        self.style_choice.add_class("inkedu-style")
        for name in self.EDITOR_FIELDS:
            setattr(self, name, field_control(InkStyle.field_info(name), getattr(base, name),
                                              slider_layout, style_desc))
        self.stroke_width.add_class("inkedu-stroke-width")
        self.softness.add_class("inkedu-softness")
        self.gain = fslider("gain", 0.0, 4.0, 0.05, 1.0, "inkedu-gain",
                            "pass-2 gain as a multiple of the style's (automatic) gain")
        self.filter = W.ToggleButtons(options=list(InkStyle.field_info("filter").choices),
                                      value=base.ramps(mode)[0].filter, description="filter",
                                      style=style_desc)
        self.filter.add_class("inkedu-filter")
        self.tones = W.IntSlider(value=self._tones_of(base, mode), min=0, max=8, description="tones",
                                 layout=slider_layout, style=style_desc)
        self.tones.add_class("inkedu-tones")
        self.controls = {
            name: field_control(InkStyle.field_info(name),
                                getattr(base.for_mode(mode), name) if value is None else value,
                                slider_layout, style_desc)
            for name, value in extra.items()
        }
        self.ramp_preview = W.Image(format="png", layout=W.Layout(width="256px", height="24px"))
        self.ramp_preview.add_class("inkedu-ramp-preview")
        self.fps = W.Label(value="")
        self.fps.add_class("inkedu-fps")
        self.notice = W.HTML(value="", layout=W.Layout(max_width="820px"))
        self.notice.add_class("inkedu-notice")

        for w in self._camera_controls():
            w.observe(self._on_camera_control, names="value")
        for w in self._style_controls():
            w.observe(self._on_change, names="value")
        self.style_choice.observe(self._on_style_choice, names="value")

        self._path = "kernel" if render == "kernel" else "browser"
        self.view = self._make_kernel_view() if self._path == "kernel" else self._make_browser_view()
        self._view_box = W.Box([self.view], layout=W.Layout(flex="0 0 auto"))
        orbit_box = W.VBox([W.HTML("<b>view</b> (or drag on the image)"),
                            self.azimuth, self.elevation, self.zoom, self.mode])
        ramp_box = W.VBox([W.HTML("<b>ink style</b>"), self.style_choice, self.stroke_width,
                           self.softness, self.gain, self.tones, self.filter,
                           W.HBox([W.Label("ramp:"), self.ramp_preview])])
        extra_box = [W.VBox([W.HTML("<b>more fields</b>"), *self.controls.values()])] if self.controls else []
        panel = W.VBox([orbit_box, ramp_box, *extra_box, self.fps])
        super().__init__([W.HBox([self._view_box, panel]), self.notice])
        self.add_class("inkedu-viewer-panel")
        if self._path == "kernel":
            self._render()  # a first frame, so the view and snapshot() have something to show
        else:
            self._push_camera()
            self._push_state()  # the mesh, programs, uniforms and ramps: drawn once the view is shown

    # ------------------------------------------------------------------ state
    @staticmethod
    def _tones_of(style, mode) -> int:
        if mode == "toon":
            return int(style.tones)
        t = style.ramp_tones
        return 0 if t is None else len(t)

    def _camera_controls(self):
        return [self.azimuth, self.elevation, self.zoom]

    def _style_controls(self):
        return [self.mode, self.stroke_width, self.softness, self.gain, self.filter, self.tones,
                *self.controls.values()]

    def _all_controls(self):
        return [*self._camera_controls(), *self._style_controls()]

    @property
    def render_path(self) -> str:
        """Where the picture is drawn now: ``"browser"`` or ``"kernel"``."""
        return self._path

    def _on_style_choice(self, change):
        """A preset picked from the menu: the editor starts from its values."""
        from ..style import InkStyle

        if change["new"] == "(custom)":
            return
        self._base = InkStyle.preset(change["new"])
        with self.hold_trait_notifications():
            for name in self.EDITOR_FIELDS:
                getattr(self, name).value = getattr(self._base, name)
            self.filter.value = self._base.ramps(self.mode.value)[0].filter
            self.tones.value = self._tones_of(self._base, self.mode.value)
            self.gain.value = 1.0
        self._on_change()

    @property
    def ink_style(self):
        """The :class:`~inkedu.InkStyle` the controls describe now (gain as the style says)."""
        changes = {name: getattr(self, name).value for name in self.EDITOR_FIELDS}
        changes["filter"] = self.filter.value
        t = self.tones.value
        if self.mode.value == "toon":
            changes["tones"] = t if t >= 2 else 3
        else:
            changes["ramp_tones"] = t if t >= 2 else None
        changes.update({k: w.value for k, w in self.controls.items()})
        base = self._base
        if base.ramp1 is not None:  # a custom texture: the shape sliders do not apply
            for name in self.EDITOR_FIELDS:
                changes.pop(name)
        return base.replace(**changes)

    @property
    def ramp(self):
        """The pass-1 ramp the editor describes now (a ToonRamp in toon mode)."""
        return self.ink_style.ramps(self.mode.value)[0]

    def _base_distance_world(self) -> float:
        from ..camera import orbit

        if self._base_distance is None:
            cam = orbit(self.mesh, 0.0, 0.0)
            self._base_distance = float(np.linalg.norm(np.subtract(cam.position, cam.target)))
        return self._base_distance

    @property
    def pan(self) -> tuple:
        """How far the orbit target sits from the mesh's centre, in bounding radii (x, y, z).

        Shift-drag (or right-drag, two fingers, shift + arrow keys) in the
        browser view pans; set it to move the target from code.
        """
        return tuple(self._pan)

    @pan.setter
    def pan(self, value):
        from ..errors import ParameterError

        try:
            p = tuple(float(x) for x in value)
        except (TypeError, ValueError):
            p = ()
        if len(p) != 3 or not all(np.isfinite(p)):
            raise ParameterError(f"pan is 3 finite numbers (bounding radii), got {value!r}")
        self._pan = p
        self._on_camera_control()

    @property
    def camera(self):
        """The :class:`inkedu.Camera` the view shows now (orbit sliders, the browser's drags, pan)."""
        from ..camera import Camera, bounding_sphere, clip_planes, orbit

        cam = orbit(self.mesh, azimuth=self.azimuth.value, elevation=self.elevation.value,
                    distance=self._base_distance_world() * self.zoom.value)
        if not any(self._pan):
            return cam
        center, radius = bounding_sphere(self.mesh)
        off = np.asarray(self._pan) * radius
        pos = cam.position + off
        znear, zfar = clip_planes(pos, center, radius)
        return Camera(pos, cam.target + off, cam.up, cam.yfov, znear, zfar)

    def state(self) -> dict:
        """Everything the next render depends on, as plain values."""
        st = {"mode": self.mode.value, "style": self.style_choice.value,
              "azimuth": self.azimuth.value, "elevation": self.elevation.value,
              "zoom": self.zoom.value, "gain": self.gain.value, "filter": self.filter.value,
              "tones": self.tones.value}
        if any(self._pan):
            st["pan"] = self.pan
        st.update({name: getattr(self, name).value for name in self.EDITOR_FIELDS})
        st.update({k: w.value for k, w in self.controls.items()})
        return st

    # ---------------------------------------------------------------- drawing
    def _given_curvature(self):
        return self._raw_curvature

    def _auto_gain(self, mode, style) -> float:
        """The style's pass-2 gain (automatic for ``"auto"``): from the kernel's renderer when it
        has one, else from the curvature in NumPy (the browser path needs no GL)."""
        if self._path == "kernel" and self._ink_renderer is not None:
            return self._ink_renderer.prepare(self.mesh, mode, style, curvature=self._given_curvature())
        return self._browser_gain(mode, style)

    def render_args(self) -> dict:
        """The keyword arguments of the next :meth:`InkRenderer.render` call.

        ``renderer.render(viewer.mesh, **viewer.render_args())`` reproduces the
        viewer's image in a script (and :mod:`inkedu.figures` takes the same
        camera and style): ``mode``, ``camera`` and ``style`` (an
        :class:`~inkedu.InkStyle` whose ``gain`` is the number the slider gives).
        """
        from .. import modes as _modes

        self._check_open()
        st = self.ink_style
        mode = self.mode.value
        if _modes.get(mode).needs_curvature:
            # the slider scales the style's gain (the automatic one for "auto"): 1 = the style's
            g = self._auto_gain(mode, st)
            st = st.replace(gain=self.gain.value * g)
        return {"mode": mode, "camera": self.camera, "style": st}

    def _check_open(self):
        if self._closed:
            from ..errors import BackendError

            raise BackendError("this InkViewer is closed; create a new one")

    def _update_ramp_preview(self, ramp):
        """Re-encode and send the ramp preview only when the ramp image changed."""
        img = np.ascontiguousarray(ramp.image())
        key = (img.shape, hash(img.tobytes()))
        if key != getattr(self, "_preview_key", None):
            self._preview_key = key
            self.ramp_preview.value = png_bytes(ramp_preview(img))

    def frame(self) -> np.ndarray:
        """Render the pending state in the kernel (if anything changed) and return the image.

        On the browser path this is a kernel render too (it needs OpenGL on
        the server; :attr:`render_count` counts it); where the server has no
        OpenGL it returns :meth:`screenshot`, the browser's canvas, instead.

        Returns
        -------
        (height, width, 3) uint8

        Raises
        ------
        BackendError
            After :meth:`close`; on a server without OpenGL when the browser
            cannot send its canvas either.
        """
        from ..errors import BackendError

        self._check_open()
        if self._path == "browser" and self._ink_renderer is None:
            try:
                self._kernel_renderer()
            except BackendError:
                return self.screenshot()
        if self._dirty or self._last is None:
            self._render()
        return self._last

    @property
    def image(self) -> np.ndarray:
        """The current image, same as :meth:`frame`."""
        return self.frame()

    def snapshot(self):
        """A static image of the current view (an IPython display object), from :meth:`frame`."""
        from IPython.display import Image

        return Image(data=png_bytes(self.frame()), format="png")

    def screenshot(self, timeout: float | None = None) -> np.ndarray:
        """What the reader sees: the canvas pixels, sent from the browser to the kernel.

        On the browser path the canvas is read back from WebGL2 (so a server
        without OpenGL can still export the view); on the kernel path it is
        the kernel's current image.

        Parameters
        ----------
        timeout : float, optional
            Seconds to wait for the browser when the view it sent last is not
            the current one (default 10).

        Returns
        -------
        (height, width, 3) uint8

        Raises
        ------
        BackendError
            Closed; no browser shows the viewer, it has no WebGL2, or it did
            not answer within ``timeout``.
        """
        self._check_open()
        if self._path == "kernel":
            return self.frame().copy()
        from . import _browser

        return self._browser_screenshot(float(_browser.SCREENSHOT_TIMEOUT_S if timeout is None else timeout))

    def _on_change(self, change=None):
        self._dirty = True
        if self._path == "kernel":
            self._schedule()
        else:
            self._push_state()

    def _on_camera_control(self, change=None):
        self._dirty = True
        if self._path == "kernel":
            self._schedule()
        else:
            self._push_camera()

    def orbit_to(self, azimuth, elevation):
        """Move the camera (azimuth wraps to [-180, 180), elevation is clamped)."""
        az = (float(azimuth) + 180.0) % 360.0 - 180.0
        el = min(self.elevation.max, max(self.elevation.min, float(elevation)))
        self.azimuth.value = az  # each change only marks the viewer dirty:
        self.elevation.value = el  # both together still give one render

    def _fall_back_to_kernel(self, reason: str):
        """``render="auto"`` and no WebGL2: swap in the kernel path (if the server has OpenGL)."""
        from ..errors import BackendError

        try:
            self._kernel_renderer()
        except BackendError as exc:
            self.notice.value = (f"<b>{_esc(reason)}</b>, and the server has no OpenGL either ({_esc(exc)}): "
                                 "nothing can draw this viewer here.")
            return
        old = self.view
        self._path = "kernel"
        self.view = self._make_kernel_view()
        self._dirty = True
        self._render()
        self._view_box.children = (self.view,)
        old.close()
        self.notice.value = f"{_esc(reason)}; rendering in the kernel instead (OpenGL on the server)."

    def close(self):
        """Close the widgets and release the renderer's OpenGL context (safe to call twice)."""
        self._closed = True
        timer = getattr(self, "_timer", None)
        if timer is not None:
            timer.cancel()
            self._timer = None
        renderer = getattr(self, "_ink_renderer", None)
        if getattr(self, "_own_renderer", False) and renderer is not None:
            renderer.close()
        self._ink_renderer = None
        for waiter in list(getattr(self, "_gl_waiters", {}).values()):
            waiter[0].set()
        parts = ("view", "azimuth", "elevation", "zoom", "mode", "style_choice", "stroke_width",
                 "softness", "gain", "filter", "tones", "ramp_preview", "fps", "notice")
        for w in [getattr(self, n, None) for n in parts] + list(getattr(self, "controls", {}).values()):
            if w is not None:
                w.close()
        super().close()


def _esc(text) -> str:
    import html

    return html.escape(str(text))
