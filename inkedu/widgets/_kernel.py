"""The kernel path of :class:`~inkedu.widgets.InkViewer`: OpenGL on the server, frames over jupyter_rfb.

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
"""

from __future__ import annotations

import asyncio
import math
import time

import numpy as np
from jupyter_rfb import RemoteFrameBuffer

from ._common import DRAG_DEGREES_PER_PIXEL


class InkCanvasRFB(RemoteFrameBuffer):
    """The kernel path's image view: a jupyter_rfb frame buffer that forwards to its viewer."""

    def __init__(self, viewer, **kwargs):
        super().__init__(**kwargs)
        self._viewer = viewer

    def get_frame(self):
        return self._viewer._draw()

    def handle_event(self, event):
        self._viewer._handle_event(event)


class KernelPath:
    """Mixin of :class:`InkViewer`: render with :class:`~inkedu.InkRenderer` in the kernel."""

    def _kernel_renderer(self):
        """The viewer's InkRenderer (made on first use: the browser path needs none)."""
        self._check_open()
        if self._ink_renderer is None:
            from ..render.renderer import InkRenderer

            self._ink_renderer = InkRenderer(self._size[0], self._size[1])
            self._own_renderer = True
        return self._ink_renderer

    def _make_kernel_view(self):
        w, h = self._size
        view = InkCanvasRFB(self, css_width=f"{w}px", css_height=f"{h}px", resizable=False, cursor="grab")
        view.add_class("inkedu-viewer")
        return view

    def _render(self):
        args = self.render_args()
        renderer = self._kernel_renderer()
        t0 = time.perf_counter()
        img = renderer.render(self.mesh, curvature=self._given_curvature(), **args)
        dt = time.perf_counter() - t0
        self._last = np.ascontiguousarray(img)
        self._dirty = False
        self.render_count += 1
        gl_ms = getattr(renderer, "last_frame_ms", None)
        self._last_ms = float(gl_ms) if gl_ms is not None else dt * 1000.0
        wait = max(dt, 1.0 / self.max_fps)
        self._next_allowed = time.perf_counter() + wait
        self._update_ramp_preview(args["style"].ramps(args["mode"])[0])
        if self._path == "kernel":
            self._update_fps()
        return self._last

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
        if self._dirty and self._path == "kernel":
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
