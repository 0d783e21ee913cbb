"""Interactive widgets for the tutorial notebooks: :class:`InkViewer` and friends.

:class:`InkViewer` shows an ink rendering of a mesh that the reader can orbit
by dragging on the image (or with the azimuth / elevation sliders), with a
curvature-mode dropdown, a live ramp editor (stroke width, softness, gain,
nearest / linear filter, grey tones) that previews the ramp texture, and a
readout::

    import inkedu
    from inkedu.widgets import InkViewer
    viewer = InkViewer(inkedu.data.load("rock"), mode="mean")
    viewer                      # last expression of a cell: displays it

Two paths draw the picture (``render=``):

``"browser"``
    The ink shaders run in the reader's browser with WebGL2 (an anywidget,
    ES module shipped in the package, nothing fetched at run time).  The
    mesh's attributes go to the browser once as binary buffers, ramps as
    small textures when they change, style fields as uniforms; orbit, zoom
    and pan (mouse, touch, keys) run at display rate with no kernel message
    per frame.  The camera comes back to the kernel (``viewer.camera``);
    :meth:`InkViewer.screenshot` returns the canvas.  No OpenGL is needed
    on the server.  See :mod:`inkedu.widgets._browser`.
``"kernel"``
    :class:`~inkedu.InkRenderer` renders on the server and the frames go to
    the browser as images (jupyter_rfb), throttled; see
    :mod:`inkedu.widgets._kernel`.
``"auto"`` (default)
    The browser when it has WebGL2, else the kernel (a one-line notice says so).

Every control is a plain attribute, so code (and tests) can drive the viewer
exactly as a mouse does::

    viewer.stroke_width.value = 0.3
    img = viewer.frame()        # renders the pending state in the kernel, (h, w, 3) uint8
    shown = viewer.screenshot() # what the browser shows

DOM classes, for browser tests: the image view has ``inkedu-viewer``, the
stroke-width slider ``inkedu-stroke-width``, the whole panel
``inkedu-viewer-panel``; the browser view exposes ``el.inkeduView`` (stats,
camera, grab) for tests and benchmarks.

:func:`browser_viewer_status` says whether the browser path can be used
(for ``inkedu doctor``).
"""

from __future__ import annotations

from ._browser import InkCanvasGL, browser_viewer_status
from ._common import DRAG_DEGREES_PER_PIXEL, png_bytes
from ._euler import EulerExplorer
from ._viewer import RENDER_CHOICES, InkViewer

__all__ = ["InkViewer", "EulerExplorer", "png_bytes", "browser_viewer_status", "RENDER_CHOICES",
           "InkCanvasGL", "DRAG_DEGREES_PER_PIXEL"]
