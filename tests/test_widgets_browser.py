"""InkViewer's browser path driven from Python: what the kernel sends the browser, and what it does with
what the browser sends back (camera, canvas, status). No browser and no OpenGL needed (except the
fall-back test); the real WebGL2 run is tests/test_webgl.py."""

from __future__ import annotations

import os
import subprocess
import sys
import threading

import numpy as np
import pytest

import inkedu
from inkedu.errors import BackendError, ParameterError
from inkedu.render.program import frame_state
from inkedu.widgets import InkViewer, png_bytes
from inkedu.widgets._browser import CAMERA_UNIFORMS, InkCanvasGL

SIZE = 64


@pytest.fixture
def viewer(rock):
    v = InkViewer(rock, mode="mean", width=SIZE, height=SIZE, render="browser")
    yield v
    v.close()


def _browser_says(v, content, buffers=()):
    v.view._handle_custom_msg(content, list(buffers))


def test_nothing_renders_in_the_kernel(viewer):
    assert viewer.render_path == "browser" and isinstance(viewer.view, InkCanvasGL)
    assert viewer.render_count == 0 and viewer._ink_renderer is None
    assert "inkedu-viewer" in viewer.view._dom_classes
    viewer.stroke_width.value = 0.4
    viewer.gain.value = 2.0
    viewer.azimuth.value = 100.0
    viewer.mode.value = "radial"
    assert viewer.render_count == 0 and viewer._ink_renderer is None


def test_the_browser_gets_the_renderers_inputs(viewer, rock):
    view = viewer.view
    scene = view.scene
    assert scene["triangles"] == len(rock.faces) and len(view.index_data) == 4 * 3 * len(rock.faces)
    assert len(view.vertex_data) == sum(4 * a["size"] * scene["n_vertices"] for a in scene["attributes"])
    (ink,) = [p for p in view.passes if p["name"] == "ink"]
    prog = view.programs[ink["program"]]
    assert prog["vertex"].startswith("#version 300 es") and "#define MODE_MEAN 1" in prog["fragment"]
    args = viewer.render_args()
    st = args["style"].for_mode("mean")
    attrs = viewer._gl_attrs[st.smooth]
    fs = frame_state(attrs, "mean", st, args["camera"], st.gain)
    want = {k for k in fs.uniforms if k not in CAMERA_UNIFORMS}
    assert set(ink["uniforms"]) == want
    assert ink["uniforms"]["gain"] == pytest.approx(fs.uniforms["gain"])
    r1, r2 = fs.ramps
    assert view.textures["ramp1"]["data"] == r1.texture_rgb().tobytes()
    assert view.textures["ramp2"]["data"] == r2.texture_rgb().tobytes()
    assert ink["cull"] == "back" and len(view.passes) == 1


def test_the_gain_comes_from_numpy_as_the_renderer_computes_it(viewer, rock, renderers):
    auto = renderers(SIZE).prepare(rock, "mean")
    assert viewer.render_args()["style"].gain == pytest.approx(auto, rel=1e-12)
    viewer.gain.value = 2.0
    (ink,) = viewer.view.passes
    assert ink["uniforms"]["gain"] == pytest.approx(2.0 * auto, rel=1e-12)


def test_a_ramp_slider_sends_a_texture_and_nothing_else(viewer):
    view = viewer.view
    seq, tex, scene, programs = view.frame["seq"], dict(view.textures), view.scene, view.programs
    viewer.stroke_width.value = 0.45
    assert view.frame["seq"] == seq + 1
    assert view.textures["ramp1"]["key"] != tex["ramp1"]["key"]
    assert view.textures["ramp2"] == tex["ramp2"], "pass 2's ramp did not change"
    assert view.scene is scene and view.programs == programs, "no mesh or program for a ramp change"
    seq = view.frame["seq"]
    viewer.gain.value = 1.5  # a uniform: same textures
    assert view.frame["seq"] == seq + 1 and view.textures["ramp1"]["key"] == viewer.ramp.key + "-linear"


def test_camera_controls_send_only_the_camera(viewer):
    view = viewer.view
    seq = view.frame["seq"]
    viewer.azimuth.value = 77.0
    viewer.zoom.value = 1.3
    assert view.camera == {"azimuth": 77.0, "elevation": 15.0, "zoom": 1.3, "pan": [0.0, 0.0, 0.0],
                           "source": "kernel"}
    assert view.frame["seq"] == seq, "orbiting must not resend uniforms"


def test_the_browsers_camera_comes_back(viewer, rock):
    view = viewer.view
    cam = {"azimuth": -42.25, "elevation": 33.5, "zoom": 0.8, "pan": [0.1, -0.2, 0.05], "source": "view-1"}
    view.set_state({"camera": cam})  # what an update from the front end does
    assert (viewer.azimuth.value, viewer.elevation.value, viewer.zoom.value) == (-42.25, 33.5, 0.8)
    assert viewer.pan == (0.1, -0.2, 0.05) and viewer.camera_syncs == 1
    assert view.camera["source"] == "view-1", "the kernel must not echo the browser's camera back"
    c = viewer.camera
    ref = inkedu.orbit(rock, -42.25, 33.5, distance=viewer._base_distance_world() * 0.8)
    center, radius = inkedu.camera.bounding_sphere(rock)
    np.testing.assert_allclose(c.position, ref.position + np.array([0.1, -0.2, 0.05]) * radius)
    np.testing.assert_allclose(c.target, center + np.array([0.1, -0.2, 0.05]) * radius)
    assert viewer.state()["pan"] == (0.1, -0.2, 0.05)
    # junk from a browser is ignored, not raised in the kernel
    view.set_state({"camera": {"azimuth": "x", "source": "view-1"}})
    view.set_state({"camera": {"azimuth": float("nan"), "elevation": 0, "zoom": 1, "source": "view-1"}})
    assert viewer.azimuth.value == -42.25 and viewer.camera_syncs == 1


def test_pan_is_validated(viewer):
    with pytest.raises(ParameterError, match="pan"):
        viewer.pan = (1.0, 2.0)
    viewer.pan = (0.5, 0.0, 0.0)
    assert viewer.view.camera["pan"] == [0.5, 0.0, 0.0]


def test_switching_to_a_curvature_mode_uploads_curvature_once(rock):
    v = InkViewer(rock, mode="contour", width=SIZE, height=SIZE, render="browser")
    try:
        k0 = v.view.scene["key"]
        assert k0.endswith(":None")
        v.mode.value = "radial"
        k1 = v.view.scene["key"]
        assert k1 != k0 and "MODE_RADIAL" in next(iter(v.view.programs))
        v.mode.value = "contour"  # the curvature attributes have the normals: no new upload
        assert v.view.scene["key"] == k1
    finally:
        v.close()


def test_outline_and_double_sided_are_passes(rock):
    v = InkViewer(rock, mode="contour", width=SIZE, height=SIZE, render="browser", outline_px=2.0,
                  double_sided=True)
    try:
        ink, hull = v.view.passes
        assert ink["cull"] == "none" and hull["cull"] == "front"
        assert hull["uniforms"] == {"outline_px": 2.0, "line_color": [0.0, 0.0, 0.0]}
        assert v.view.programs[hull["program"]]["vertex"].startswith("#version 300 es")
    finally:
        v.close()


def _png_message(v, pixels, **extra):
    content = {"type": "frame", "id": None, "reason": "settled", "seq": v._gl_seq, "width": SIZE,
               "height": SIZE, "camera": v._camera_state(), **extra}
    return content, [png_bytes(pixels)]


def test_screenshot_uses_the_settled_canvas(viewer):
    img = np.random.default_rng(1).integers(0, 255, (SIZE, SIZE, 3), dtype=np.uint8)
    content, buffers = _png_message(viewer, img)
    threading.Thread(target=_browser_says, args=(viewer, content, buffers)).start()  # a comm thread
    for _ in range(100):
        if viewer._gl_shot is not None:
            break
        threading.Event().wait(0.01)
    np.testing.assert_array_equal(viewer.screenshot(timeout=0.1), img)


def test_screenshot_asks_the_browser_when_the_view_changed(viewer):
    img = np.full((SIZE, SIZE, 3), 200, np.uint8)
    sent = []

    def browser_answers(msg, buffers=None):
        sent.append(msg)
        content, bufs = _png_message(viewer, img, id=msg["id"], reason="request")
        threading.Timer(0.05, _browser_says, args=(viewer, content, bufs)).start()

    viewer.view.send = browser_answers
    np.testing.assert_array_equal(viewer.screenshot(timeout=5), img)
    assert sent and sent[0]["type"] == "screenshot"


def test_screenshot_without_a_browser_says_so(viewer):
    viewer.view.send = lambda *a, **k: None
    with pytest.raises(BackendError, match="did not send its canvas within 0.2 s"):
        viewer.screenshot(timeout=0.2)


def test_screenshot_when_messages_arrive_only_between_cells(viewer):
    """A front end without kernel subshells delivers the browser's messages on the cell's own thread:
    waiting would block them, so screenshot() says what to do instead of hanging."""
    _browser_says(viewer, {"type": "status", "webgl2": True, "renderer": "test"})  # on this thread
    viewer.stroke_width.value = 0.3
    with pytest.raises(BackendError, match="new cell"):
        viewer.screenshot(timeout=5)


def test_no_webgl2_with_render_browser_says_what_to_do(viewer):
    _browser_says(viewer, {"type": "status", "webgl2": False, "reason": "no context"})
    assert viewer.render_path == "browser"
    assert "WebGL2 is not available" in viewer.notice.value and "render='kernel'" in viewer.notice.value
    with pytest.raises(BackendError, match="no WebGL2"):
        viewer.screenshot(timeout=0.1)


def test_a_shader_error_in_the_browser_is_shown(viewer):
    _browser_says(viewer, {"type": "error", "message": "fragment shader failed to compile: <bad>"})
    assert "failed to compile" in viewer.notice.value and "&lt;bad&gt;" in viewer.notice.value
    assert viewer.browser_error.startswith("fragment shader")


@pytest.mark.gl
def test_auto_falls_back_to_the_kernel_in_one_line(rock, renderers):
    from inkedu.widgets._kernel import InkCanvasRFB

    v = InkViewer(rock, mode="mean", width=SIZE, height=SIZE, renderer=renderers(SIZE))
    try:
        assert v.render_path == "browser" and v.render_count == 0
        gl_view = v.view
        _browser_says(v, {"type": "status", "webgl2": False, "reason": "no context"})
        assert v.render_path == "kernel" and isinstance(v.view, InkCanvasRFB)
        assert v._view_box.children == (v.view,) and gl_view.comm is None  # the WebGL view is closed
        assert v.render_count == 1 and v.frame().std() > 1
        assert "rendering in the kernel" in v.notice.value and "\n" not in v.notice.value
        n = v.render_count
        v.stroke_width.value = 0.4
        v.frame()
        assert v.render_count == n + 1
        np.testing.assert_array_equal(v.screenshot(), v.frame())
    finally:
        v.close()


@pytest.mark.gl
def test_frame_renders_the_browsers_view_in_the_kernel(viewer, rock, renderers):
    viewer.view.set_state({"camera": {"azimuth": 10.5, "elevation": -20.0, "zoom": 1.2, "pan": [0.2, 0, 0],
                                      "source": "view-1"}})
    img = viewer.frame()
    assert viewer.render_count == 1
    args = viewer.render_args()
    np.testing.assert_array_equal(img, renderers(SIZE).render(rock, **args))
    # inkedu.figures takes the same camera and style
    from inkedu import figures

    still, _ = figures.still(rock, args["mode"], viewer.camera, size=SIZE, style=args["style"], antialias=False,
                             warmup=False)
    np.testing.assert_array_equal(still, img)


def test_the_browser_path_needs_no_opengl(tmp_path):
    """In a process where OpenGL cannot start: the browser viewer builds, follows its controls, and
    frame() says the browser has not sent a canvas (rather than failing on OpenGL)."""
    code = """
import inkedu
from inkedu.errors import BackendError
from inkedu.widgets import InkViewer
try:
    inkedu.InkRenderer(8, 8)
    raise SystemExit("OpenGL should be unavailable here")
except BackendError:
    pass
v = InkViewer("rock", mode="radial", width=32, height=32)
assert v.render_path == "browser" and v.render_count == 0
v.stroke_width.value = 0.4
v.mode.value = "max"
args = v.render_args()
assert isinstance(args["style"].gain, float)
v.view.send = lambda *a, **k: None
import inkedu.widgets._browser as B
B.SCREENSHOT_TIMEOUT_S = 0.2
try:
    v.frame()
except BackendError as exc:
    assert "did not send its canvas" in str(exc), exc
else:
    raise SystemExit("frame() without OpenGL and without a browser must raise")
print("ok", v.view.frame["seq"], len(v.view.vertex_data))
"""
    env = {**os.environ, "INKEDU_GL_BACKENDS": "egl", "__EGL_VENDOR_LIBRARY_DIRS": str(tmp_path / "none")}
    env.pop("PYOPENGL_PLATFORM", None)
    res = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stdout + res.stderr
    assert res.stdout.startswith("ok ")


def test_render_choice_is_checked(rock):
    with pytest.raises(ParameterError, match="render must be one of"):
        InkViewer(rock, render="gpu")
