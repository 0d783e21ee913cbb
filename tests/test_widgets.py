"""InkViewer and EulerExplorer driven from Python, the way a browser would drive them.

Every control is set through its ``.value`` (what the frontend's slider does),
drags arrive as jupyter_rfb pointer events through ``handle_event``, and the
image is read back with ``viewer.frame()``.  The throttling test runs the
viewer on a real asyncio loop with a simulated browser that confirms frames.
"""

from __future__ import annotations

import asyncio
import math
import time

import numpy as np
import pytest

import inkedu

pytestmark = pytest.mark.gl

SIZE = 96


@pytest.fixture(scope="module")
def mesh(rock):
    return rock


@pytest.fixture(scope="module")
def renderer(r):
    return r


@pytest.fixture
def viewer(mesh, renderer):
    from inkedu.widgets import InkViewer

    v = InkViewer(mesh, mode="mean", width=SIZE, height=SIZE, renderer=renderer, render="kernel")
    yield v
    v.close()


def _png_size(data: bytes):
    from io import BytesIO

    from PIL import Image

    with Image.open(BytesIO(data)) as im:
        return im.size


def test_viewer_has_discoverable_parts(viewer):
    img = viewer.frame()
    assert img.shape == (SIZE, SIZE, 3) and img.dtype == np.uint8
    assert img.std() > 1.0, "the first frame is blank"
    assert "inkedu-viewer" in viewer.view._dom_classes
    assert "inkedu-stroke-width" in viewer.stroke_width._dom_classes
    assert viewer.stroke_width.description == "stroke width"
    assert list(viewer.mode.options) == list(inkedu.MODES)
    assert set(viewer.filter.options) == {"linear", "nearest"}
    assert viewer.render_count == 1
    assert viewer.ramp_preview.value[:8] == b"\x89PNG\r\n\x1a\n"
    assert "ms" in viewer.fps.value


def test_stroke_width_changes_image_and_state(viewer, renderer, mesh):
    before = viewer.frame().copy()
    preview = viewer.ramp_preview.value
    viewer.stroke_width.value = 0.5
    after = viewer.frame()
    assert not np.array_equal(before, after), "moving stroke width did not change the image"
    # more ink with a wider band
    assert (after < 128).mean() > (before < 128).mean()
    assert viewer.state()["stroke_width"] == pytest.approx(0.5)
    assert viewer.ramp.stroke_width == pytest.approx(0.5)
    assert viewer.ramp_preview.value != preview, "the ramp preview did not follow"
    # the image is what the renderer draws for that state (a render of our own, not the viewer's)
    from inkedu import InkStyle

    style = InkStyle.preset("line").replace(stroke_width=0.5, filter="linear",
                                            gain=renderer.prepare(mesh, "mean"))
    np.testing.assert_array_equal(viewer.image, renderer.render(mesh, mode="mean", camera=viewer.camera,
                                                                style=style))


@pytest.mark.parametrize("control, value", [
    ("softness", 0.8), ("gain", 3.0), ("tones", 3), ("filter", "nearest"),
    ("elevation", -40.0), ("zoom", 1.6),
])
def test_each_control_rerenders(viewer, control, value):
    before = viewer.frame().copy()
    n = viewer.render_count
    getattr(viewer, control).value = value
    after = viewer.frame()
    assert viewer.render_count == n + 1
    assert viewer.state()[control] == value
    assert not np.array_equal(before, after), f"{control} = {value!r} did not change the image"


def test_mode_dropdown_every_mode(viewer):
    seen = {}
    for mode in inkedu.MODES:
        viewer.mode.value = mode
        img = viewer.frame()
        assert viewer.state()["mode"] == mode
        assert mode in viewer.fps.value
        seen[mode] = img.copy()
    distinct = {m.tobytes() for m in seen.values()}
    assert len(distinct) >= len(inkedu.MODES) - 1, "modes look the same"


def test_toon_mode_uses_a_toon_ramp(viewer):
    from inkedu import ToonRamp

    viewer.mode.value = "toon"
    assert isinstance(viewer.ramp, ToonRamp)
    viewer.tones.value = 4
    viewer.filter.value = "nearest"
    img = viewer.frame()
    assert len(np.unique(img[..., 0])) <= 5


def test_drag_orbits(viewer):
    before = viewer.frame().copy()
    az0, el0 = viewer.azimuth.value, viewer.elevation.value
    viewer.view.handle_event({"event_type": "pointer_down", "x": 40, "y": 40, "button": 1,
                              "buttons": (1,), "modifiers": ()})
    for x in range(40, 81, 4):
        viewer.view.handle_event({"event_type": "pointer_move", "x": x, "y": 30,
                                  "buttons": (1,), "modifiers": ()})
    viewer.view.handle_event({"event_type": "pointer_up", "x": 80, "y": 30, "button": 1,
                              "buttons": (), "modifiers": ()})
    assert viewer.azimuth.value == pytest.approx(az0 - 40 * 0.5)
    assert viewer.elevation.value == pytest.approx(el0 - 10 * 0.5)
    after = viewer.frame()
    assert not np.array_equal(before, after), "dragging did not change the image"
    # moving without a button held after pointer_up does nothing
    viewer.view.handle_event({"event_type": "pointer_move", "x": 0, "y": 0, "buttons": ()})
    assert viewer.azimuth.value == pytest.approx(az0 - 20)


def test_new_style_events_and_clamping(viewer):
    """jupyter_rfb >= 0.5 also sends events keyed by 'type'; elevation is clamped."""
    viewer.view.handle_event({"type": "pointer_down", "x": 0, "y": 0, "buttons": (1,)})
    viewer.view.handle_event({"type": "pointer_move", "x": 0, "y": 10_000, "buttons": (1,)})
    viewer.view.handle_event({"type": "pointer_up", "x": 0, "y": 10_000})
    assert viewer.elevation.value == viewer.elevation.max
    viewer.orbit_to(190, 0)
    assert viewer.azimuth.value == pytest.approx(-170)


def test_wheel_zooms(viewer):
    z0 = viewer.zoom.value
    viewer.view.handle_event({"event_type": "wheel", "x": 10, "y": 10, "dx": 0, "dy": 200})
    assert viewer.zoom.value > z0


def test_storm_without_loop_is_one_render(viewer):
    n = viewer.render_count
    for w in np.linspace(0.05, 0.6, 200):
        viewer.stroke_width.value = float(w)
    assert viewer.render_count == n, "control changes must not render by themselves"
    viewer.frame()
    viewer.frame()
    assert viewer.render_count == n + 1
    assert viewer.ramp.stroke_width == pytest.approx(0.6)


def simulated_browser(view) -> list:
    """Make ``view`` behave as if a browser showed it: visible, confirming every frame it
    receives (what jupyter_rfb's JavaScript does).  Returns the list of frame indices sent."""
    sent = []

    def fake_send(msg, buffers=None):
        sent.append(msg["index"])
        loop = asyncio.get_running_loop()
        loop.call_soon(setattr, view, "_frame_feedback",
                       {"index": msg["index"], "timestamp": msg["timestamp"],
                        "localtime": time.time()})

    view.send = fake_send
    return sent


def test_storm_on_event_loop_is_throttled(viewer, renderer, mesh):
    """A storm of slider messages on a live kernel loop renders a few frames, never a backlog.

    A simulated browser confirms every frame it receives (what jupyter_rfb's
    JS does); the view is visible.  200 slider changes arrive over ~0.4 s.
    """
    view = viewer.view
    sent = simulated_browser(view)
    values = np.linspace(0.05, 0.6, 200)

    async def storm():
        view._has_visible_views = True
        n0 = viewer.render_count
        t0 = time.perf_counter()
        for w in values:
            viewer.stroke_width.value = float(w)
            await asyncio.sleep(0.002)
        storm_s = time.perf_counter() - t0
        # let the viewer catch up: the last state must be drawn soon after
        for _ in range(200):
            await asyncio.sleep(0.01)
            if not viewer._dirty and viewer._timer is None:
                break
        settle_n = viewer.render_count
        await asyncio.sleep(0.2)
        return n0, settle_n, storm_s

    n0, settled, storm_s = asyncio.run(storm())
    renders = settled - n0
    print(f"{len(values)} slider changes in {storm_s:.2f} s -> {renders} renders")
    assert not viewer._dirty, "the last state was never drawn"
    assert viewer.render_count == settled, "renders kept going after the storm"
    assert 1 <= renders <= 0.25 * len(values), f"{renders} renders for {len(values)} changes"
    # at most one render per (frame time or 1/max_fps) during the storm, plus the last one
    assert renders <= storm_s * viewer.max_fps + 2
    assert sent, "no frame reached the (simulated) browser"
    # what is shown is the latest state
    expected = renderer.render(mesh, **viewer.render_args())
    np.testing.assert_array_equal(view._rfb_last_frame, expected)


class _TimedRenderer:
    """A stand-in InkRenderer (``render``, ``prepare``, ``last_frame_ms``) whose every frame
    takes ``frame_s`` seconds; it records when each render started and ended."""

    def __init__(self, width, height, frame_s):
        self.width, self.height, self.frame_s = width, height, frame_s
        self.last_frame_ms = float("nan")
        self.spans = []

    def prepare(self, mesh, mode="radial", style=None, **overrides):
        return -1.0

    def render(self, mesh, mode="radial", camera=None, style=None, **overrides):
        t0 = time.perf_counter()
        time.sleep(self.frame_s)
        t1 = time.perf_counter()
        self.spans.append((t0, t1))
        self.last_frame_ms = (t1 - t0) * 1000.0
        return np.full((self.height, self.width, 3), 255, np.uint8)


@pytest.mark.parametrize("frame_s,max_fps", [(0.08, 1000.0), (0.001, 10.0)],
                         ids=["slow_render", "fps_cap"])
def test_next_render_waits_max_of_render_time_and_frame_interval(mesh, frame_s, max_fps):
    """After a render that took T, the next one starts at least max(T, 1/max_fps) later.

    A slider storm (a change every 5 ms for 1 s) on a real asyncio loop, a simulated
    browser, and a stand-in renderer that records its frames: a slow renderer
    (T = 80 ms, max_fps high) must leave T between frames, a fast one the 1/max_fps."""
    from inkedu.widgets import InkViewer

    stand_in = _TimedRenderer(SIZE, SIZE, frame_s)
    v = InkViewer(mesh, mode="mean", width=SIZE, height=SIZE, renderer=stand_in, max_fps=max_fps,
                  render="kernel")
    try:
        simulated_browser(v.view)

        async def storm():
            v.view._has_visible_views = True
            for w in np.linspace(0.05, 0.6, 200):
                v.stroke_width.value = float(w)
                await asyncio.sleep(0.005)
            await asyncio.sleep(2 * max(frame_s, 1.0 / max_fps) + 0.2)  # the last state is drawn

        asyncio.run(storm())
        spans = stand_in.spans
        assert len(spans) >= 4, f"only {len(spans)} renders during a 1 s storm"
        gaps = [b[0] - a[1] for a, b in zip(spans, spans[1:])]
        wait = max(frame_s, 1.0 / max_fps)
        assert min(gaps) >= 0.9 * wait, (f"a render started {1000 * min(gaps):.1f} ms after the previous "
                                         f"one ended; the viewer must wait {1000 * wait:.0f} ms")
        n = len(spans)
        v.frame()
        assert len(stand_in.spans) == n and v.render_count == n, "the last state was never drawn"
    finally:
        v.close()


def test_gain_scales_the_automatic_gain(viewer, renderer, mesh):
    auto = renderer.prepare(mesh, "mean")
    viewer.gain.value = 2.0
    assert viewer.render_args()["style"].gain == pytest.approx(2.0 * auto)
    viewer.mode.value = "contour"
    assert viewer.render_args()["style"].gain == "auto"  # no pass 2: the style's own


def test_extra_style_controls(mesh, renderer):
    from inkedu.widgets import InkViewer

    v = InkViewer(mesh, mode="toon", width=SIZE, height=SIZE, renderer=renderer,
                  controls=["a_g"])
    try:
        before = v.frame().copy()
        v.controls["a_g"].value = 0.6
        after = v.frame()
        assert v.state()["a_g"] == pytest.approx(0.6)
        assert after.mean() > before.mean(), "more ambient light should brighten the toon image"
    finally:
        v.close()


def test_viewer_owns_and_releases_its_renderer(mesh):
    from inkedu.widgets import InkViewer

    v = InkViewer(mesh, width=48, height=32)
    assert v.frame().shape == (32, 48, 3)
    v.close()
    assert v._ink_renderer is None


def test_euler_explorer():
    from inkedu.teaching import euler_kr
    from inkedu.widgets import EulerExplorer

    e = EulerExplorer(k1=1.0, k2=-0.5, phi=0.0)
    assert e.kr == pytest.approx(1.0)
    plot0 = e.plot.value
    e.phi.value = 90.0
    assert e.kr == pytest.approx(-0.5)
    e.phi.value = 35.0
    assert e.kr == pytest.approx(euler_kr(1.0, -0.5, math.radians(35.0)))
    assert e.plot.value != plot0 and _png_size(e.plot.value)[0] > 100
    assert "k_r" in e.label.value


def test_orbiting_does_not_resend_the_ramp_preview(viewer):
    viewer.frame()
    preview = viewer.ramp_preview.value
    viewer.azimuth.value = viewer.azimuth.value + 25
    viewer.frame()
    assert viewer.ramp_preview.value is preview  # same ramp: nothing re-encoded or sent
    viewer.stroke_width.value = min(viewer.stroke_width.max, viewer.stroke_width.value + 0.2)
    viewer.frame()
    assert viewer.ramp_preview.value != preview


def test_a_failed_viewer_raises_one_clear_error_and_nothing_else(mesh):
    """No 'Exception ignored in Widget.__del__' after a bad argument (JupyterLab showed one)."""
    import gc
    import sys

    from inkedu.errors import ParameterError
    from inkedu.widgets import InkViewer

    seen = []
    old = sys.unraisablehook
    sys.unraisablehook = lambda u: seen.append(u)
    try:
        for kw, match in (({"mode": "watercolour"}, "unknown mode"), ({"stroke_widht": 0.3}, "stroke_width"),
                          ({"style": "nope"}, "unknown style preset"), ({"controls": ["zz"]}, "zz")):
            with pytest.raises(ParameterError, match=match):
                InkViewer(mesh, width=32, height=32, **kw)
            gc.collect()
    finally:
        sys.unraisablehook = old
    assert not seen, [str(u.exc_value) for u in seen]


def test_viewer_takes_a_bundled_name_and_refuses_frames_after_close():
    from inkedu.errors import BackendError
    from inkedu.widgets import InkViewer

    v = InkViewer("torus", mode="contour", width=40, height=32)
    assert len(v.mesh.faces) == 10000 and v.frame().shape == (32, 40, 3)
    v.close()
    v.close()
    with pytest.raises(BackendError, match="closed"):
        v.frame()


def test_style_menu_and_field_controls_come_from_the_style(mesh, renderer):
    from inkedu import InkStyle
    from inkedu.widgets import InkViewer

    v = InkViewer(mesh, mode="mean", style="paper", width=SIZE, height=SIZE, renderer=renderer,
                  controls=["depth_dilution", "suggestive", "combine"])
    try:
        assert v.style_choice.value == "paper" and set(v.style_choice.options) >= set(InkStyle.presets())
        info = InkStyle.field_info("depth_dilution")
        w = v.controls["depth_dilution"]
        assert (w.min, w.max) == info.slider and info.doc in w.tooltip
        assert v.controls["combine"].options == info.choices or tuple(v.controls["combine"].options) == \
            InkStyle.field_info("combine").choices
        assert v.ink_style.gain == InkStyle.preset("paper").gain
        paper_img = v.frame().copy()
        v.style_choice.value = "line"
        line_img = v.frame()
        assert v.stroke_width.value == InkStyle.preset("line").stroke_width
        assert not np.array_equal(paper_img, line_img)
        np.testing.assert_array_equal(line_img, renderer.render(mesh, **v.render_args()))
    finally:
        v.close()
