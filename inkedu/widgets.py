"""Interactive widgets for the tutorial notebooks: :class:`InkViewer` and friends.

:class:`InkViewer` shows an ink rendering of a mesh that the reader can orbit
by dragging on the image (or with the azimuth / elevation sliders), with a
curvature-mode dropdown, a live ramp editor (stroke width, softness, gain,
nearest / linear filter, grey tones) that previews the ramp texture, and a
frame-rate readout::

    import inkedu
    from inkedu.widgets import InkViewer
    viewer = InkViewer(inkedu.data.load("rock"), mode="mean")
    viewer                      # last expression of a cell: displays it

Every control is a plain attribute, so code (and tests) can drive the viewer
exactly as a mouse does::

    viewer.stroke_width.value = 0.3
    img = viewer.frame()        # renders the pending state, returns (h, w, 3) uint8

How renders are throttled
-------------------------
Moving a slider never renders by itself: every control change only marks the
viewer *dirty* and asks for a draw.  The draw happens later, on the kernel's
event loop, and always renders the **latest** state, so any number of changes
that arrive in between collapse into one render.  Two limits decide when the
draw may happen:

* after a render that took ``T`` ms, the next one waits at least
  ``max(T, 1000 / max_fps)`` ms, so the kernel spends at least half of its time
  reading incoming slider and mouse messages: a storm of slider moves is
  drained, never queued as a backlog of renders;
* jupyter_rfb sends a frame only when the browser has confirmed the previous
  ones (``max_buffered_frames``) and only while the view is visible.

When there is no event loop or no browser (a script, a test, a headless run of
the notebook) nothing renders in the background; :meth:`InkViewer.frame`
renders the pending state on demand.

DOM classes, for browser tests: the image view has ``inkedu-viewer``, the
stroke-width slider ``inkedu-stroke-width``, the whole panel
``inkedu-viewer-panel``.
"""

from __future__ import annotations

import asyncio
import io
import math
import time

import ipywidgets as W
import numpy as np
from jupyter_rfb import RemoteFrameBuffer

__all__ = ["InkViewer", "EulerExplorer", "png_bytes"]

#: degrees of orbit per pixel of mouse drag
DRAG_DEGREES_PER_PIXEL = 0.5


def png_bytes(image) -> bytes:
    """Encode an (h, w), (h, w, 3) or (h, w, 4) array (uint8 or float in [0, 1]) as PNG."""
    from PIL import Image

    arr = np.asarray(image)
    if arr.dtype != np.uint8:
        arr = np.clip(np.rint(arr * 255.0), 0, 255).astype(np.uint8)
    if arr.ndim == 3 and arr.shape[2] == 1:
        arr = arr[:, :, 0]
    buf = io.BytesIO()
    Image.fromarray(arr).save(buf, format="PNG")
    return buf.getvalue()


def _ramp_preview(image, height=24, width=256) -> np.ndarray:
    """Turn a ramp texture into a displayable uint8 strip, ``t = 0`` on the left.

    A 2D :class:`~inkedu.InkRamp` image has ``v = 1`` in its top row and
    ``v = 0`` (the stroke band) in its bottom row; its ``u = 0`` column (the
    one used when no second signal is given) is laid out horizontally.  A 1D
    :class:`~inkedu.ToonRamp` image (one row, dark to light) is stretched.
    """
    arr = np.asarray(image)
    if arr.dtype != np.uint8:
        arr = np.clip(np.rint(arr * 255.0), 0, 255).astype(np.uint8)
    if arr.ndim == 3:
        arr = arr[..., :3].mean(axis=2).astype(np.uint8)
    if arr.ndim == 1:
        arr = arr[None, :]
    row = arr[::-1, 0] if arr.shape[0] > 1 else arr[0]
    cols = np.linspace(0, len(row) - 1, width).round().astype(int)
    return np.repeat(row[cols][None, :], height, axis=0)


def _as_mesh(mesh):
    """A Trimesh from what InkViewer accepts: a Trimesh, a path, a bundled name, (V, F)."""
    import trimesh

    if isinstance(mesh, trimesh.Trimesh):
        return mesh
    from .figures import resolve_mesh

    return resolve_mesh(mesh)[0]


def _field_control(info, value, layout, style):
    """A widget for one InkStyle field, from its metadata (range, step, choices, doc)."""
    desc = info.name.replace("_", " ")
    common = dict(description=desc, layout=layout, style=style)
    if info.kind == "bool":
        w = W.Checkbox(value=bool(value), indent=False, **common)
    elif info.kind == "choice":
        w = W.Dropdown(options=list(info.choices), value=value, **common)
    elif info.kind == "int":
        w = W.IntSlider(value=int(value), min=int(info.low), max=int(min(info.high, 64)),
                        step=int(info.step or 1), continuous_update=True, **common)
    elif info.kind in ("float", "gain"):
        lo, hi = info.slider
        if value is None or isinstance(value, str):
            from .errors import ParameterError

            raise ParameterError(f"{info.name} is {value!r}, no number to start a slider from; "
                                 f"give one: controls={{{info.name!r}: value}}")
        w = W.FloatSlider(value=float(value), min=lo, max=hi, step=info.step or (hi - lo) / 100,
                          continuous_update=True, readout_format=".2f", **common)
    else:
        from .errors import ParameterError

        raise ParameterError(f"{info.name} ({info.kind}) cannot be put on a slider; set it with style=")
    w.tooltip = f"{info.doc} [{info.origin}]"
    return w


class _InkCanvas(RemoteFrameBuffer):
    """The image view: a jupyter_rfb frame buffer that forwards to its viewer."""

    def __init__(self, viewer, **kwargs):
        super().__init__(**kwargs)
        self._viewer = viewer

    def get_frame(self):
        return self._viewer._draw()

    def handle_event(self, event):
        self._viewer._handle_event(event)


class InkViewer(W.VBox):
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
        Share an existing renderer of the same size; by default the viewer
        opens (and :meth:`close` releases) its own.
    max_fps : float
        Upper bound on the background render rate.
    **overrides
        Style fields to change from the start (``stroke_width=0.3``).

    Attributes
    ----------
    view : jupyter_rfb.RemoteFrameBuffer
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
        for ``gain="auto"``, :meth:`InkRenderer.prepare`): 1 = the style's,
        2 = twice as much interior ink.
    filter : ipywidgets.ToggleButtons
        The style's ``filter``: ``"linear"`` (GL_LINEAR) or ``"nearest"`` (GL_NEAREST).
    tones : ipywidgets.IntSlider
        Grey levels: the style's ``ramp_tones`` (0 or 1: continuous), or in
        ``toon`` mode its ``tones`` (toon levels; below 2: 3).
    ramp_preview : ipywidgets.Image
        The current pass-1 ramp texture as an image, updated when it changes.
    fps : ipywidgets.Label
        Frame-rate readout.
    controls : dict[str, ipywidgets.Widget]
        The extra field controls given by ``controls=``.
    render_count : int
        How many renders the viewer has done (throttling is visible here).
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
        **overrides,
    ):
        # state first, so that a failure below leaves an object close() can handle
        self._timer = None
        self._ink_renderer = None
        self._own_renderer = False
        from . import modes as _modes
        from .render.renderer import InkRenderer
        from .style import InkStyle

        mode = _modes.check(mode)
        base = InkStyle.coerce(style).replace(**overrides)
        preset = style if isinstance(style, str) else None
        extra = dict.fromkeys(controls) if isinstance(controls, (list, tuple)) else dict(controls or {})
        InkStyle.check_names(extra)
        self.mesh = _as_mesh(mesh)
        self.max_fps = float(max_fps)
        self.render_count = 0
        self._base = base
        self._last = None
        self._last_ms = float("nan")
        self._dirty = True
        self._next_allowed = 0.0
        self._drag = None
        self._base_distance = None
        self._own_renderer = renderer is None
        self._ink_renderer = renderer if renderer is not None else InkRenderer(width, height)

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

        self.view = _InkCanvas(self, css_width=f"{width}px", css_height=f"{height}px",
                               resizable=False, cursor="grab")
        self.view.add_class("inkedu-viewer")
        self.azimuth = fslider("azimuth", -180.0, 180.0, 1.0, float(azimuth), "inkedu-azimuth")
        self.elevation = fslider("elevation", -89.0, 89.0, 1.0, float(elevation), "inkedu-elevation")
        self.zoom = fslider("zoom", 0.4, 2.5, 0.05, 1.0, "inkedu-zoom")
        self.mode = W.Dropdown(options=list(_modes.NAMES), value=mode, description="mode",
                               layout=slider_layout, style=style_desc)
        self.mode.add_class("inkedu-mode")
        names = list(InkStyle.presets())
        self.style_choice = W.Dropdown(options=names + ([] if preset in names else ["(custom)"]),
                                       value=preset if preset in names else "(custom)",
                                       description="style", layout=slider_layout, style=style_desc)
        self.style_choice.add_class("inkedu-style")
        for name in self.EDITOR_FIELDS:
            setattr(self, name, _field_control(InkStyle.field_info(name), getattr(base, name),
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
            name: _field_control(InkStyle.field_info(name),
                                 getattr(base.for_mode(mode), name) if value is None else value,
                                 slider_layout, style_desc)
            for name, value in extra.items()
        }
        self.ramp_preview = W.Image(format="png", layout=W.Layout(width="256px", height="24px"))
        self.ramp_preview.add_class("inkedu-ramp-preview")
        self.fps = W.Label(value="")
        self.fps.add_class("inkedu-fps")

        for w in self._all_controls():
            w.observe(self._on_change, names="value")
        self.style_choice.observe(self._on_style_choice, names="value")

        orbit_box = W.VBox([W.HTML("<b>view</b> (or drag on the image)"),
                            self.azimuth, self.elevation, self.zoom, self.mode])
        ramp_box = W.VBox([W.HTML("<b>ink style</b>"), self.style_choice, self.stroke_width,
                           self.softness, self.gain, self.tones, self.filter,
                           W.HBox([W.Label("ramp:"), self.ramp_preview])])
        extra_box = [W.VBox([W.HTML("<b>more fields</b>"), *self.controls.values()])] if self.controls else []
        panel = W.VBox([orbit_box, ramp_box, *extra_box, self.fps])
        super().__init__([W.HBox([self.view, panel])])
        self.add_class("inkedu-viewer-panel")
        self._render()  # a first frame, so the view and snapshot() have something to show

    # ------------------------------------------------------------------ state
    @staticmethod
    def _tones_of(style, mode) -> int:
        if mode == "toon":
            return int(style.tones)
        t = style.ramp_tones
        return 0 if t is None else len(t)

    def _all_controls(self):
        return [self.azimuth, self.elevation, self.zoom, self.mode, self.stroke_width,
                self.softness, self.gain, self.filter, self.tones, *self.controls.values()]

    def _on_style_choice(self, change):
        """A preset picked from the menu: the editor starts from its values."""
        from .style import InkStyle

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

    @property
    def camera(self):
        """The :class:`inkedu.Camera` the orbit controls describe now."""
        from .camera import orbit

        if self._base_distance is None:
            cam = orbit(self.mesh, 0.0, 0.0)
            self._base_distance = float(np.linalg.norm(np.subtract(cam.position, cam.target)))
        return orbit(self.mesh, azimuth=self.azimuth.value, elevation=self.elevation.value,
                     distance=self._base_distance * self.zoom.value)

    def state(self) -> dict:
        """Everything the next render depends on, as plain values."""
        st = {"mode": self.mode.value, "style": self.style_choice.value,
              "azimuth": self.azimuth.value, "elevation": self.elevation.value,
              "zoom": self.zoom.value, "gain": self.gain.value, "filter": self.filter.value,
              "tones": self.tones.value}
        st.update({name: getattr(self, name).value for name in self.EDITOR_FIELDS})
        st.update({k: w.value for k, w in self.controls.items()})
        return st

    # ---------------------------------------------------------------- drawing
    def render_args(self) -> dict:
        """The keyword arguments of the next :meth:`InkRenderer.render` call.

        ``renderer.render(viewer.mesh, **viewer.render_args())`` reproduces the
        viewer's image in a script: ``mode``, ``camera`` and ``style`` (an
        :class:`~inkedu.InkStyle` whose ``gain`` is the number the slider gives).
        """
        from . import modes as _modes

        self._check_open()
        st = self.ink_style
        mode = self.mode.value
        if _modes.get(mode).needs_curvature:
            # the slider scales the style's gain (the automatic one for "auto"): 1 = the style's
            g = self._ink_renderer.prepare(self.mesh, mode, st)
            st = st.replace(gain=self.gain.value * g)
        return {"mode": mode, "camera": self.camera, "style": st}

    def _check_open(self):
        if self._ink_renderer is None:
            from .errors import BackendError

            raise BackendError("this InkViewer is closed; create a new one")

    def _render(self):
        args = self.render_args()
        t0 = time.perf_counter()
        img = self._ink_renderer.render(self.mesh, **args)
        dt = time.perf_counter() - t0
        self._last = np.ascontiguousarray(img)
        self._dirty = False
        self.render_count += 1
        gl_ms = getattr(self._ink_renderer, "last_frame_ms", None)
        self._last_ms = float(gl_ms) if gl_ms is not None else dt * 1000.0
        wait = max(dt, 1.0 / self.max_fps)
        self._next_allowed = time.perf_counter() + wait
        self._update_ramp_preview(args["style"].ramps(args["mode"])[0])
        self._update_fps()
        return self._last

    def _update_ramp_preview(self, ramp):
        """Re-encode and send the ramp preview only when the ramp image changed."""
        img = np.ascontiguousarray(ramp.image())
        key = (img.shape, hash(img.tobytes()))
        if key != getattr(self, "_preview_key", None):
            self._preview_key = key
            self.ramp_preview.value = png_bytes(_ramp_preview(img))

    def _update_fps(self, min_interval_s: float = 0.5):
        """Refresh the frame-rate label. Timing-only changes are sent at most every
        ``min_interval_s`` (each update is a message to the browser, which would
        steal frame time); a change of mode or mesh shows at once."""
        suffix = f" · {len(self.mesh.faces):,} triangles · {self.mode.value}"
        now = time.perf_counter()
        if (suffix == getattr(self, "_fps_suffix", None)
                and now - getattr(self, "_fps_shown_at", -1e9) < min_interval_s):
            return
        self._fps_suffix, self._fps_shown_at = suffix, now
        ms = self._last_ms
        text = f"render {ms:.1f} ms ({1000.0 / ms:.0f} fps possible)" if ms > 0 else "render —"
        shown = self.view.get_stats()  # frames the browser confirmed (jupyter_rfb)
        if shown["confirmed_frames"] > 1:
            text += f" · shown {shown['fps']:.1f} fps"
        self.fps.value = text + suffix

    def _draw(self):
        """Called by jupyter_rfb when the browser is ready for a frame."""
        if self._dirty:
            self._render()
        return self._last

    def frame(self) -> np.ndarray:
        """Render the pending state now (if anything changed) and return the image.

        Returns the (height, width, 3) uint8 array the view shows.

        Raises
        ------
        BackendError
            After :meth:`close`.
        """
        self._check_open()
        if self._dirty:
            self._render()
        return self._last

    @property
    def image(self) -> np.ndarray:
        """The current image, same as :meth:`frame`."""
        return self.frame()

    def snapshot(self):
        """A static image of the current frame (an IPython display object)."""
        from IPython.display import Image

        return Image(data=png_bytes(self.frame()), format="png")

    def _on_change(self, change=None):
        self._dirty = True
        self._schedule()

    def _schedule(self):
        """Coalesce: at most one pending timer; it fires no earlier than allowed."""
        if self._timer is not None:
            return
        try:
            loop = asyncio.get_running_loop()
        except RuntimeError:
            return  # no event loop: frame() renders on demand
        delay = max(0.0, self._next_allowed - time.perf_counter())
        self._timer = loop.call_later(delay, self._tick)

    def _tick(self):
        self._timer = None
        if self._dirty:
            self.view.request_draw()

    # ----------------------------------------------------------------- events
    def _handle_event(self, event):
        kind = event.get("event_type") or event.get("type")
        if kind == "pointer_down":
            self._drag = (event.get("x", 0.0), event.get("y", 0.0),
                          self.azimuth.value, self.elevation.value)
            self.view.cursor = "grabbing"
        elif kind == "pointer_move":
            buttons = tuple(event.get("buttons", ()) or ())
            if self._drag is None and 1 in buttons:
                self._drag = (event.get("x", 0.0), event.get("y", 0.0),
                              self.azimuth.value, self.elevation.value)
            if self._drag is None:
                return
            x0, y0, az0, el0 = self._drag
            dx = event.get("x", x0) - x0
            dy = event.get("y", y0) - y0
            self.orbit_to(az0 - DRAG_DEGREES_PER_PIXEL * dx, el0 + DRAG_DEGREES_PER_PIXEL * dy)
        elif kind in ("pointer_up", "pointer_leave", "close"):
            self._drag = None
            self.view.cursor = "grab"
        elif kind == "wheel":
            dy = float(event.get("dy", 0.0))
            z = self.zoom.value * math.exp(dy * 0.001)
            self.zoom.value = min(self.zoom.max, max(self.zoom.min, z))

    def orbit_to(self, azimuth, elevation):
        """Move the camera (azimuth wraps to [-180, 180), elevation is clamped)."""
        az = (float(azimuth) + 180.0) % 360.0 - 180.0
        el = min(self.elevation.max, max(self.elevation.min, float(elevation)))
        self.azimuth.value = az  # each change only marks the viewer dirty:
        self.elevation.value = el  # both together still give one render

    def close(self):
        """Close the widgets and release the renderer's OpenGL context (safe to call twice)."""
        timer = getattr(self, "_timer", None)
        if timer is not None:
            timer.cancel()
            self._timer = None
        renderer = getattr(self, "_ink_renderer", None)
        if getattr(self, "_own_renderer", False) and renderer is not None:
            renderer.close()
        self._ink_renderer = None
        parts = ("view", "azimuth", "elevation", "zoom", "mode", "style_choice", "stroke_width",
                 "softness", "gain", "filter", "tones", "ramp_preview", "fps")
        for w in [getattr(self, n, None) for n in parts] + list(getattr(self, "controls", {}).values()):
            if w is not None:
                w.close()
        super().close()


class EulerExplorer(W.VBox):
    """Euler's formula ``k_r = k1 cos²φ + k2 sin²φ`` with an angle slider.

    Shows the curve ``k_r(φ)`` for the given principal curvatures, a marker at
    the slider's angle and the value in a label.  ``explorer.phi`` is the
    slider (degrees), ``explorer.kr`` the current value.
    """

    def __init__(self, k1=1.0, k2=-0.5, phi=30.0):
        self.k1, self.k2 = float(k1), float(k2)
        self.phi = W.FloatSlider(value=float(phi), min=0.0, max=180.0, step=1.0,
                                 description="φ (deg)", continuous_update=True)
        self.label = W.Label()
        self.plot = W.Image(format="png")
        self.phi.observe(self._update, names="value")
        super().__init__([self.phi, self.label, self.plot])
        self._update()

    @property
    def kr(self) -> float:
        from .teaching import euler_kr

        return float(euler_kr(self.k1, self.k2, math.radians(self.phi.value)))

    def _update(self, change=None):
        from .teaching import plot_euler

        self.label.value = (f"k1 = {self.k1:+.3f}, k2 = {self.k2:+.3f}, φ = {self.phi.value:.0f}° "
                            f"→ k_r = {self.kr:+.4f}")
        fig = plot_euler(self.k1, self.k2, phi_deg=self.phi.value)
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=80)
        import matplotlib.pyplot as plt

        plt.close(fig)
        self.plot.value = buf.getvalue()
