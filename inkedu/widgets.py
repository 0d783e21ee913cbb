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

_CURVATURE_MODES = ("radial", "mean", "gaussian", "max", "min")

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
    mesh : trimesh.Trimesh
        The mesh (use :func:`inkedu.load_mesh` or :func:`inkedu.data.load`).
    mode : str
        One of :data:`inkedu.MODES` (``"radial"``, ``"mean"``, ...).
    width, height : int
        Size of the rendered image in pixels.
    azimuth, elevation : float
        Initial orbit angles in degrees (see :func:`inkedu.orbit`).
    ramp : InkRamp, optional
        Initial ramp; its stroke width, softness, filter and tones seed the
        ramp editor.
    style : dict, optional
        Extra keyword arguments for :meth:`InkRenderer.render` kept fixed
        (e.g. ``{"passes": 2}``).
    controls : dict, optional
        More style keywords to put on sliders: ``{"a_g": (0, 1, 0.05, 0.2)}``
        maps to a FloatSlider (min, max, step, value) whose value is passed as
        ``a_g=...`` to :meth:`InkRenderer.render`.
    renderer : InkRenderer, optional
        Share an existing renderer of the same size; by default the viewer
        opens (and :meth:`close` releases) its own.
    max_fps : float
        Upper bound on the background render rate.

    Attributes
    ----------
    view : jupyter_rfb.RemoteFrameBuffer
        The image (DOM class ``inkedu-viewer``); drag on it to orbit.
    azimuth, elevation, zoom : ipywidgets.FloatSlider
        Orbit controls (degrees, degrees, distance factor; the mouse wheel zooms).
    mode : ipywidgets.Dropdown
        The pass-2 signal.
    stroke_width, softness : ipywidgets.FloatSlider
        Ramp editor: the ink band's height and the ink-to-paper transition.
        ``stroke_width`` has DOM class ``inkedu-stroke-width``.
    gain : ipywidgets.FloatSlider
        Pass-2 gain as a multiple of the renderer's automatic gain
        (:meth:`InkRenderer.prepare`): 1 = auto, 2 = twice as much interior ink.
    filter : ipywidgets.ToggleButtons
        ``"linear"`` (GL_LINEAR, soft ink) or ``"nearest"`` (GL_NEAREST, hard toon bands).
    tones : ipywidgets.IntSlider
        Number of grey levels the ramp's ink-to-paper transition is quantised
        into (0 or 1: continuous).
    ramp_preview : ipywidgets.Image
        The current ramp texture as an image, updated on every render.
    fps : ipywidgets.Label
        Frame-rate readout.
    controls : dict[str, ipywidgets.FloatSlider]
        Extra style sliders given by ``controls=``.
    render_count : int
        How many renders the viewer has done (throttling is visible here).
    """

    def __init__(
        self,
        mesh,
        mode="radial",
        *,
        width=480,
        height=360,
        azimuth=30.0,
        elevation=15.0,
        ramp=None,
        style=None,
        controls=None,
        renderer=None,
        max_fps=30.0,
    ):
        from .render.renderer import MODES, InkRenderer

        self.mesh = mesh
        self.style = dict(style or {})
        self.max_fps = float(max_fps)
        self.render_count = 0
        self._own_renderer = renderer is None
        self._ink_renderer = renderer if renderer is not None else InkRenderer(width, height)
        self._last = None
        self._last_ms = float("nan")
        self._dirty = True
        self._timer = None
        self._next_allowed = 0.0
        self._drag = None
        self._base_distance = None

        seed = self._ramp_seed(ramp)
        slider_layout = W.Layout(width="320px")
        style_desc = {"description_width": "90px"}

        def fslider(desc, lo, hi, step, value, cls=None):
            s = W.FloatSlider(value=value, min=lo, max=hi, step=step, description=desc,
                              continuous_update=True, readout_format=".2f",
                              layout=slider_layout, style=style_desc)
            if cls:
                s.add_class(cls)
            return s

        self.view = _InkCanvas(self, css_width=f"{width}px", css_height=f"{height}px",
                               resizable=False, cursor="grab")
        self.view.add_class("inkedu-viewer")
        self.azimuth = fslider("azimuth", -180.0, 180.0, 1.0, float(azimuth), "inkedu-azimuth")
        self.elevation = fslider("elevation", -89.0, 89.0, 1.0, float(elevation), "inkedu-elevation")
        self.zoom = fslider("zoom", 0.4, 2.5, 0.05, 1.0, "inkedu-zoom")
        self.mode = W.Dropdown(options=list(MODES), value=mode, description="mode",
                               layout=slider_layout, style=style_desc)
        self.mode.add_class("inkedu-mode")
        self.stroke_width = fslider("stroke width", 0.0, 0.8, 0.01, seed["stroke_width"],
                                    "inkedu-stroke-width")
        self.softness = fslider("softness", 0.0, 1.0, 0.01, seed["softness"], "inkedu-softness")
        self.gain = fslider("gain", 0.0, 4.0, 0.05, float(self.style.pop("gain", 1.0)),
                            "inkedu-gain")
        self.filter = W.ToggleButtons(options=["linear", "nearest"], value=seed["filter"],
                                      description="filter", style=style_desc)
        self.filter.add_class("inkedu-filter")
        self.tones = W.IntSlider(value=seed["tones"], min=0, max=8, description="tones",
                                 layout=slider_layout, style=style_desc)
        self.tones.add_class("inkedu-tones")
        self.controls = {
            name: fslider(name, *spec) for name, spec in (controls or {}).items()
        }
        self.ramp_preview = W.Image(format="png", layout=W.Layout(width="256px", height="24px"))
        self.ramp_preview.add_class("inkedu-ramp-preview")
        self.fps = W.Label(value="")
        self.fps.add_class("inkedu-fps")

        for w in self._all_controls():
            w.observe(self._on_change, names="value")

        orbit_box = W.VBox([W.HTML("<b>view</b> (or drag on the image)"),
                            self.azimuth, self.elevation, self.zoom, self.mode])
        ramp_box = W.VBox([W.HTML("<b>ink ramp</b>"), self.stroke_width, self.softness,
                           self.gain, self.tones, self.filter,
                           W.HBox([W.Label("ramp:"), self.ramp_preview])])
        extra_box = [W.VBox([W.HTML("<b>style</b>"), *self.controls.values()])] if self.controls else []
        panel = W.VBox([orbit_box, ramp_box, *extra_box, self.fps])
        super().__init__([W.HBox([self.view, panel])])
        self.add_class("inkedu-viewer-panel")
        self._render()  # a first frame, so the view and snapshot() have something to show

    # ------------------------------------------------------------------ state
    @staticmethod
    def _ramp_seed(ramp):
        from .ramp import InkRamp

        ramp = ramp if ramp is not None else InkRamp()
        tones = getattr(ramp, "tones", None)
        sw = float(getattr(ramp, "stroke_width", 0.22))
        soft = float(getattr(ramp, "softness", 0.12))
        return {"stroke_width": 0.22 if math.isnan(sw) else sw,
                "softness": 0.12 if math.isnan(soft) else soft,
                "filter": getattr(ramp, "filter", "linear"),
                "tones": len(tones) if tones else 0}

    def _all_controls(self):
        return [self.azimuth, self.elevation, self.zoom, self.mode, self.stroke_width,
                self.softness, self.gain, self.filter, self.tones, *self.controls.values()]

    @property
    def ramp(self):
        """The ramp the editor describes now.

        An :class:`inkedu.InkRamp` (stroke width, softness, tones, filter); in
        ``toon`` mode a :class:`inkedu.ToonRamp` with ``tones`` levels (3 when
        ``tones`` < 2) and the same filter.
        """
        from .ramp import InkRamp, ToonRamp

        tones = self.tones.value
        if self.mode.value == "toon":
            return ToonRamp(tones if tones >= 2 else 3, filter=self.filter.value)
        return InkRamp(stroke_width=self.stroke_width.value, softness=self.softness.value,
                       tones=tones if tones >= 2 else None, filter=self.filter.value)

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
        st = {"mode": self.mode.value, "azimuth": self.azimuth.value,
              "elevation": self.elevation.value, "zoom": self.zoom.value,
              "stroke_width": self.stroke_width.value, "softness": self.softness.value,
              "gain": self.gain.value, "filter": self.filter.value, "tones": self.tones.value}
        st.update({k: s.value for k, s in self.controls.items()})
        return st

    # ---------------------------------------------------------------- drawing
    def render_args(self) -> dict:
        """The keyword arguments of the next :meth:`InkRenderer.render` call.

        ``renderer.render(viewer.mesh, **viewer.render_args())`` reproduces the
        viewer's image in a script.
        """
        kw = {"mode": self.mode.value, "camera": self.camera, "ramp": self.ramp, **self.style}
        kw.update({k: s.value for k, s in self.controls.items()})
        if self.mode.value in _CURVATURE_MODES:
            # the slider scales the renderer's automatic (percentile) gain: 1 = auto
            auto = self._ink_renderer.prepare(self.mesh, self.mode.value, smooth=kw.get("smooth", 1))
            kw["gain"] = self.gain.value * auto
        return kw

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
        self._update_ramp_preview(args["ramp"])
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
        """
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
        """Close the widgets and release the renderer's OpenGL context."""
        if self._timer is not None:
            self._timer.cancel()
            self._timer = None
        if self._own_renderer and self._ink_renderer is not None:
            self._ink_renderer.close()
        self._ink_renderer = None
        for w in [self.view, *self._all_controls(), self.ramp_preview, self.fps]:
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
