"""The browser viewer (``InkViewer(render="browser")``) in real WebGL2: headless Chromium, SwiftShader.

Two kinds of tests, all marked ``webgl``:

* **bare page** (no JupyterLab; a few seconds): ``inkedu/widgets/static/viewer.js``
  is imported into an empty Chromium page; every WebGL2 shader variant
  :func:`inkedu.render.webgl.to_webgl2` derives is compiled and linked there
  (``gl.compileShader``, info log on failure), and the module's camera
  (``orbitCamera``) is checked against :meth:`FrameState.matrices` for a grid of
  orbit parameters;
* **JupyterLab** (also marked ``browser``): a notebook opened in JupyterLab in
  headless Chromium whose kernel has **no OpenGL** (``__EGL_VENDOR_LIBRARY_DIRS``
  points nowhere, so ``InkRenderer`` raises :class:`BackendError` there): the
  canvas against :class:`InkRenderer`'s image of the same camera and style (made
  in this test process), a drag that changes the view and ``viewer.camera`` in
  the kernel, a ramp slider that changes the canvas with zero kernel renders, a
  ``screenshot()`` equal to the canvas, no JavaScript console errors, a
  100K-triangle mesh that loads within :data:`LOAD_LIMIT_S`; and ``render="auto"``
  falling back to the kernel path in a page without WebGL2.

Figures (agreement, load time) are printed and written to
``artifacts/browser/webgl/report.json``.
"""

from __future__ import annotations

import math
import pickle
import re
import shutil
import tempfile
import time
from pathlib import Path

import nbformat
import numpy as np
import pytest
from browser_support import (
    ARTIFACTS,
    REPO,
    LabNotebook,
    chromium,
    jupyterlab_server,
    require_browser_stack,
    timeout,
    write_report,
)

import inkedu
from inkedu.render.webgl import all_programs, ink_variants, post_variants, webgl2_program

pytestmark = pytest.mark.webgl

ASSET = REPO / "inkedu" / "widgets" / "static" / "viewer.js"
SIZE = 256
#: agreement of the canvas with the kernel's image: share of pixels within TOLERANCE grey levels
MIN_AGREEMENT = 0.97
TOLERANCE = 16
#: the 100K-triangle mesh must be on screen within this many seconds of the cell starting
LOAD_LIMIT_S = 60.0
REPORT = ARTIFACTS / "webgl" / "report.json"
_REPORT: dict = {}

# The kernel of the JupyterLab tests has no OpenGL: libglvnd finds no EGL driver.
NO_GL_CELL = """\
import os
os.environ.pop("PYOPENGL_PLATFORM", None)
os.environ["INKEDU_GL_BACKENDS"] = "egl"
os.environ["__EGL_VENDOR_LIBRARY_DIRS"] = "/nonexistent"   # libglvnd: no EGL driver anywhere
import inkedu
from inkedu.errors import BackendError
try:
    inkedu.InkRenderer(8, 8).close()
    SERVER_GL = True
except BackendError:
    SERVER_GL = False
print("server OpenGL:", SERVER_GL)"""


def _report(**items):
    _REPORT.update(items)
    write_report(REPORT, _REPORT)


def _agreement(a: np.ndarray, b: np.ndarray) -> float:
    assert a.shape == b.shape, (a.shape, b.shape)
    d = np.abs(a.astype(np.int16) - b.astype(np.int16)).max(axis=2)
    return float((d <= TOLERANCE).mean())


def _changed(a: np.ndarray, b: np.ndarray) -> float:
    d = np.abs(a.astype(np.int16) - b.astype(np.int16)).max(axis=2)
    return float((d > 24).mean())


def _console_errors(lines) -> list[str]:
    return [line for line in lines if line.startswith(("error:", "pageerror:"))]


# =========================================================================== bare page
@pytest.fixture(scope="module")
def context():
    """One headless Chromium for the module (Playwright's sync API allows one at a time)."""
    require_browser_stack()
    with chromium() as ctx:
        yield ctx


@pytest.fixture(scope="module")
def bare_page(context):
    page = context.new_page()
    try:
        console = []
        page.on("console", lambda m: console.append(f"{m.type}: {m.text}"))
        page.on("pageerror", lambda e: console.append(f"pageerror: {e}"))
        page.set_content("<canvas id='c' width='64' height='64'></canvas>")
        page.evaluate("""async (src) => {
            const url = URL.createObjectURL(new Blob([src], {type: 'text/javascript'}));
            window.ink = await import(url);
            window.gl = document.getElementById('c').getContext('webgl2');
        }""", ASSET.read_text())
        page.console_lines = console
        yield page
        assert not _console_errors(console), console
    finally:
        page.close()


def test_every_derived_shader_variant_compiles_in_webgl2(bare_page):
    """All modes x passes x overlays x blends (and the outline pass) compile and link in WebGL2."""
    info = bare_page.evaluate("() => { const e = gl.getExtension('WEBGL_debug_renderer_info');"
                              " return [gl.getParameter(gl.VERSION), e ? gl.getParameter(e.UNMASKED_RENDERER_WEBGL)"
                              " : gl.getParameter(gl.RENDERER)]; }")
    assert info[0].startswith("WebGL 2.0"), info
    programs = all_programs()
    results = bare_page.evaluate("""(progs) => progs.map(p => {
        try { const r = ink.compileProgram(gl, p.vertex, p.fragment);
              const names = Object.keys(r.uniforms); gl.deleteProgram(r.program); return {key: p.key, names}; }
        catch (e) { return {key: p.key, error: String(e.message || e)}; } })""", programs)
    failed = [r for r in results if "error" in r]
    assert not failed, f"{len(failed)} of {len(results)} variants failed on {info[1]}:\n" + "\n".join(
        f"{r['key']}: {r['error']}" for r in failed[:5])
    assert len(results) == len(ink_variants()) + 2 + len(post_variants()) == 134
    # the uniforms the program uses are ones the kernel sends or the browser computes
    from inkedu.render.program import POST_TEXTURE_UNITS, TEXTURE_UNITS, post_state
    from inkedu.style import InkStyle
    from inkedu.widgets._browser import CAMERA_UNIFORMS

    state = _frame_state("radial")
    known = (set(state.uniforms) | set(CAMERA_UNIFORMS) | set(TEXTURE_UNITS) | {"outline_px", "line_color"}
             | set(post_state(InkStyle.preset("wash")).uniforms) | set(POST_TEXTURE_UNITS))
    for r in results:
        assert set(r["names"]) <= known, (r["key"], set(r["names"]) - known)
    _report(webgl_renderer=info[1], variants_compiled=len(results))


def test_a_broken_shader_reports_its_info_log(bare_page):
    broken = webgl2_program("ink.vert", "ink.frag", ink_variants()[0])
    broken["fragment"] = broken["fragment"].replace("frag_color = vec4", "frag_color = vec3")
    err = bare_page.evaluate("(p) => { try { ink.compileProgram(gl, p.vertex, p.fragment); return null; }"
                             " catch (e) { return String(e.message); } }", broken)
    assert err and "fragment shader failed to compile" in err and "ERROR" in err.upper(), err


def _frame_state(mode):
    from inkedu.render.program import frame_state, mesh_attributes
    from inkedu.style import InkStyle

    mesh = inkedu.data.load("rock")
    attrs = mesh_attributes(mesh.vertices, mesh.faces, inkedu.curvature.compute(mesh))
    return frame_state(attrs, mode, InkStyle().for_mode(mode), inkedu.orbit(mesh), 1.0)


def test_browser_camera_matches_frame_state(bare_page):
    """viewer.js's orbitCamera gives FrameState.matrices' V, P, cam_pos and frame_state's depth_range."""
    from inkedu.render.program import frame_state, mesh_attributes
    from inkedu.style import InkStyle
    from inkedu.widgets import InkViewer
    from inkedu.widgets._browser import scene_payload

    mesh = inkedu.data.load("vase")
    viewer = InkViewer(mesh, mode="contour", width=320, height=200, render="browser")
    try:
        attrs = mesh_attributes(mesh.vertices, mesh.faces)
        scene, _, _ = scene_payload(attrs, "k", viewer._base_distance_world(), viewer._yfov,
                                    {"elevation": (-89, 89), "zoom": (0.4, 2.5)})
        cases = [(az, el, zoom, pan) for az in (-180.0, -37.5, 0.0, 90.0, 179.0)
                 for el in (-89.0, -30.0, 0.0, 15.0, 88.0, 89.0)
                 for zoom, pan in ((1.0, (0.0, 0.0, 0.0)), (0.4, (0.3, -0.2, 0.1)), (2.5, (-1.0, 0.5, 0.0)))]
        js = bare_page.evaluate("([cases, scene, aspect]) => cases.map(([az, el, zoom, pan]) => "
                                "ink.orbitCamera({azimuth: az, elevation: el, zoom, pan}, scene, aspect))",
                                [cases, scene, 320 / 200])
        style = InkStyle.preset("wash").for_mode("contour")  # a post style: post_depth too
        worst = 0.0
        for (az, el, zoom, pan), got in zip(cases, js):
            viewer.azimuth.value, viewer.elevation.value, viewer.zoom.value = az, el, zoom
            viewer.pan = pan
            fs = frame_state(attrs, "contour", style, viewer.camera)
            m = fs.matrices(320, 200)
            for name, want, have in (("V", m["V"], got["V"]), ("P", m["P"], got["P"]),
                                     ("cam_pos", m["cam_pos"], got["position"]),
                                     ("depth_range", fs.uniforms["depth_range"], got["depth_range"]),
                                     ("post_depth", fs.uniforms["post_depth"], got["post_depth"])):
                want = np.asarray(want, dtype=float).ravel()
                have = np.asarray(have, dtype=float)
                err = float(np.max(np.abs(want - have)) / max(1.0, float(np.max(np.abs(want)))))
                worst = max(worst, err)
                assert err < 1e-9, f"{name} differs at az={az} el={el} zoom={zoom} pan={pan}: {want} vs {have}"
    finally:
        viewer.close()
    _report(camera_cases=len(cases), camera_worst_relative_error=worst)


_SCENE_VERT = """#version 330 core
layout(location = 0) in vec3 position;
uniform mat4 M;
uniform mat4 V;
uniform mat4 P;
void main() { gl_Position = P * V * M * vec4(position, 1.0); }
"""
_SCENE_FRAG = """#version 330 core
uniform vec3 tint;
out vec4 frag_color;
void main() { frag_color = vec4(tint, 1.0); }
"""
_POST_VERT = """#version 330 core
layout(location = 0) in vec2 position;
out vec2 uv;
void main() { uv = 0.5 * position + 0.5; gl_Position = vec4(position, 0.0, 1.0); }
"""
_POST_FRAG = """#version 330 core
in vec2 uv;
uniform sampler2D scene;
uniform sampler2D scene_depth;
uniform float strength;
out vec4 frag_color;
void main() {
    vec3 c = texture(scene, uv).rgb;
    float z = texture(scene_depth, uv).r;
    frag_color = z < 1.0 ? vec4(mix(c, 1.0 - c, strength), 1.0) : vec4(0.0, 0.0, 1.0, 1.0);
}
"""


def test_a_full_screen_pass_is_configuration(bare_page):
    """viewer.js runs any pass list: a scene pass into an offscreen target, then a full-screen pass that
    samples its colour and depth ("@scene", "@scene.depth") — the shape of the ink-wash post pass."""
    from inkedu.render.webgl import to_webgl2

    programs = {"scene": {"vertex": to_webgl2(_SCENE_VERT), "fragment": to_webgl2(_SCENE_FRAG)},
                "post": {"vertex": to_webgl2(_POST_VERT), "fragment": to_webgl2(_POST_FRAG)}}
    passes = [
        {"name": "ink", "kind": "mesh", "program": "scene", "output": "scene", "cull": "none",
         "uniforms": {"tint": [0.2, 0.6, 0.8]}, "textures": {}},
        {"name": "post", "kind": "screen", "program": "post", "output": "screen", "uniforms": {"strength": 1.0},
         "textures": {"scene": {"texture": "@scene", "unit": 0}, "scene_depth": {"texture": "@scene.depth",
                                                                                 "unit": 1}}},
    ]
    got = bare_page.evaluate("""([programs, passes]) => {
        const c = document.createElement('canvas'); c.width = 32; c.height = 32;
        const g = new ink.InkGL(c);
        const scene = {key: 't', n_vertices: 3, n_indices: 3, constants: {},
                       attributes: [{name: 'position', location: 0, size: 3, offset: 0}],
                       center: [0, 0, 0], radius: 1, distance0: 3, yfov: 0.5};
        g.setMesh(scene, new Uint8Array(new Float32Array([-0.5, -0.5, 0, 0.5, -0.5, 0, 0, 0.5, 0]).buffer),
                  new Uint8Array(new Uint32Array([0, 1, 2]).buffer));
        const cam = ink.orbitCamera({azimuth: 0, elevation: 0, zoom: 1, pan: [0, 0, 0]}, scene, 1);
        g.draw(passes, programs, cam, [1, 1, 1], 32, 32);
        const px = g.readPixels(32, 32);
        const at = (x, y) => Array.from(px.slice(4 * (y * 32 + x), 4 * (y * 32 + x) + 4));
        const err = g.gl.getError();
        g.dispose();
        return {centre: at(16, 18), corner: at(0, 0), err};
    }""", [programs, passes])
    assert got["err"] == 0, got
    assert got["centre"] == pytest.approx([204, 102, 51, 255], abs=1), got  # 1 - tint, from the target
    assert got["corner"] == [0, 0, 255, 255], got  # depth 1 there: read from the depth target


def test_clamp_camera_wraps_and_limits(bare_page):
    got = bare_page.evaluate("() => ink.clampCamera({azimuth: 190, elevation: 120, zoom: 9, pan: [3, 4, 0]},"
                             " {elevation: [-89, 89], zoom: [0.4, 2.5], pan: 2})")
    assert got["azimuth"] == pytest.approx(-170) and got["elevation"] == 89 and got["zoom"] == 2.5
    assert math.hypot(*got["pan"]) == pytest.approx(2.0)


# =========================================================================== JupyterLab
def _notebook(*cells) -> nbformat.NotebookNode:
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3 (ipykernel)", "language": "python"}
    nb.cells = [nbformat.v4.new_code_cell(c) for c in cells]
    return nb


VIEWER_NB = _notebook(NO_GL_CELL, f"""\
from inkedu.widgets import InkViewer
mesh = inkedu.data.load("rock")
viewer = InkViewer(mesh, mode="mean", width={SIZE}, height={SIZE}, render="browser")
viewer""")

BIG_NB = _notebook(NO_GL_CELL, """\
import time
from inkedu.widgets import InkViewer
path = inkedu.data.shared_mesh_path("koala_100k.obj")
big = inkedu.load_mesh(path) if path else inkedu.data.load("rock_150k")
big_name = path.name if path else "rock_150k (bundled; shared/meshes/koala_100k.obj is absent)"
t0 = time.time()
viewer = InkViewer(big, mode="radial", width=512, height=512, render="browser")
viewer""")

AUTO_NB = _notebook(f"""\
import inkedu
from inkedu.widgets import InkViewer
viewer = InkViewer(inkedu.data.load("rock"), mode="mean", width={SIZE}, height={SIZE})   # render="auto"
viewer""")

#: a page script that takes WebGL2 away (for the fall-back test)
NO_WEBGL2 = """
(() => { const orig = HTMLCanvasElement.prototype.getContext;
  HTMLCanvasElement.prototype.getContext = function (kind, ...rest) {
    return kind === 'webgl2' ? null : orig.call(this, kind, ...rest); }; })();
"""


@pytest.fixture(scope="module")
def lab(context):
    tmp = Path(tempfile.mkdtemp(prefix="inkedu-webgl-nb-"))
    files = {}
    for name, nb in (("webgl_viewer.ipynb", VIEWER_NB), ("webgl_100k.ipynb", BIG_NB),
                     ("webgl_auto.ipynb", AUTO_NB)):
        nbformat.write(nb, tmp / name)
        files[name] = tmp / name
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    try:
        with jupyterlab_server(files, log_dir=ARTIFACTS / "webgl") as server:
            yield server, context
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _open(lab, path, request, init_script=None) -> LabNotebook:
    server, context = lab
    artifacts = ARTIFACTS / "webgl" / re.sub(r"[^\w.-]+", "_", request.node.name)
    shutil.rmtree(artifacts, ignore_errors=True)
    nb = LabNotebook(context, server, path, artifacts)
    if init_script:
        nb.page.add_init_script(init_script)
    try:
        nb.open()
        run = nb.run_all(timeout_s=300)
        assert not run["errors"], run["errors"]
        assert run["done"] == run["code"], run
    except BaseException:
        nb.screenshot("failure-open")
        nb.close()
        raise
    return nb


def _host(nb: LabNotebook):
    return nb.gl_view("inkedu-viewer")


def _stats(nb: LabNotebook) -> dict:
    return nb.gl_stats(_host(nb))


def _wait_drawn(nb: LabNotebook, what: str, cond, timeout_s: float = 60.0) -> dict:
    return nb.wait_gl(_host(nb), what, cond, timeout_s)


def _grab(nb: LabNotebook, save: str | None = None) -> np.ndarray:
    img = nb.gl_grab(_host(nb))
    if save:
        from PIL import Image

        Image.fromarray(img).save(nb.artifacts / f"{save}.png")
    return img


def _kernel_seq(nb: LabNotebook) -> int:
    return nb.kernel_json("viewer._gl_seq")


@pytest.fixture(scope="module")
def viewer_nb(lab, request):
    nb = _open(lab, "webgl_viewer.ipynb", request)
    try:
        seq = _kernel_seq(nb)
        _wait_drawn(nb, "first frame", lambda s: s["frames"] >= 1 and s["seqDrawn"] >= seq)
        yield nb
    finally:
        nb.screenshot("end")
        nb.close()
        lab[0].shutdown_kernels()


def _reference(lab, nb: LabNotebook, name="args.pkl") -> np.ndarray:
    """InkRenderer's image (in this process, with OpenGL) of the kernel's render_args()."""
    nb.kernel_exec(f"import pickle; pickle.dump(viewer.render_args(), open({name!r}, 'wb'))")
    args = pickle.loads((lab[0].root / name).read_bytes())
    with inkedu.InkRenderer(SIZE, SIZE) as r:
        return r.render(inkedu.data.load("rock"), **args)


@pytest.mark.browser
def test_kernel_has_no_opengl(viewer_nb):
    """The browser path needs no OpenGL on the server: this kernel has none, and never made a renderer."""
    assert viewer_nb.kernel_json("SERVER_GL") is False
    assert viewer_nb.kernel_json("[viewer.render_path, viewer.render_count, viewer._ink_renderer is None]") == [
        "browser", 0, True]


@pytest.mark.browser
def test_canvas_matches_the_kernel_render(lab, viewer_nb):
    """At least 97 % of the canvas's pixels within 16 grey levels of InkRenderer's image, same camera and style."""
    nb = viewer_nb
    canvas = _grab(nb)
    ref = _reference(lab, nb)
    share = _agreement(canvas, ref)
    from PIL import Image

    Image.fromarray(canvas).save(nb.artifacts / "canvas.png")
    Image.fromarray(ref).save(nb.artifacts / "kernel.png")
    exact = float((canvas == ref).all(axis=2).mean())
    print(f"\n[webgl] canvas vs InkRenderer, rock, mean, {SIZE}²: {share:.2%} of pixels within {TOLERANCE} "
          f"levels ({exact:.2%} identical)")
    _report(agreement_initial=share, identical_initial=exact)
    assert canvas.std() > 5, "the canvas is blank"
    assert share >= MIN_AGREEMENT, f"only {share:.2%} of pixels within {TOLERANCE} grey levels"


@pytest.mark.browser
def test_screenshot_returns_the_canvas(lab, viewer_nb):
    nb = viewer_nb
    nb.kernel_exec("from PIL import Image; Image.fromarray(viewer.screenshot()).save('shot.png')")
    from PIL import Image

    shot = np.asarray(Image.open(lab[0].root / "shot.png").convert("RGB"))
    np.testing.assert_array_equal(shot, _grab(nb))
    # a server without OpenGL: frame() and snapshot() give the browser's pixels too
    assert nb.kernel_json("viewer.frame().shape") == [SIZE, SIZE, 3]
    assert nb.kernel_json("viewer.render_count") == 0


@pytest.mark.browser
def test_drag_orbits_in_the_browser_and_syncs_the_camera(lab, viewer_nb):
    nb = viewer_nb
    before = _grab(nb)
    az0, el0, syncs0 = nb.kernel_json("[viewer.azimuth.value, viewer.elevation.value, viewer.camera_syncs]")
    canvas = _host(nb).locator("canvas")
    frames0 = _stats(nb)["frames"]
    nb.drag(canvas, dx=60, dy=20, duration_s=0.8)
    st = _wait_drawn(nb, "frames while dragging", lambda s: s["frames"] > frames0 + 2)
    js = st["camera"]
    assert js["azimuth"] == pytest.approx(az0 - 0.5 * 60, abs=1.0)
    assert js["elevation"] == pytest.approx(el0 + 0.5 * 20, abs=1.0)
    deadline = time.monotonic() + timeout(20)
    while time.monotonic() < deadline:
        az, el, syncs = nb.kernel_json("[viewer.azimuth.value, viewer.elevation.value, viewer.camera_syncs]")
        if az == js["azimuth"] and el == js["elevation"]:
            break
        time.sleep(0.2)
    assert (az, el) == (js["azimuth"], js["elevation"]), "viewer.camera did not follow the drag"
    assert 1 <= syncs - syncs0 <= 12, f"{syncs - syncs0} camera messages for one drag (throttled: a few)"
    after = _grab(nb, "canvas-dragged")
    assert _changed(before, after) > 0.01, "the drag did not change the canvas"
    # the kernel reproduces the dragged view
    share = _agreement(after, _reference(lab, nb, "args-drag.pkl"))
    _report(agreement_after_drag=share, camera_syncs_per_drag=syncs - syncs0)
    assert share >= MIN_AGREEMENT, share
    # pan (shift-drag): the kernel's camera (target moved) still reproduces the view
    nb.page.keyboard.down("Shift")
    try:
        nb.drag(canvas, dx=-40, dy=25, duration_s=0.5)
    finally:
        nb.page.keyboard.up("Shift")
    deadline = time.monotonic() + timeout(20)
    while time.monotonic() < deadline and not any(nb.kernel_json("viewer.pan")):
        time.sleep(0.2)
    pan = nb.kernel_json("viewer.pan")
    assert any(pan), "shift-drag did not pan"
    _wait_drawn(nb, "the panned view", lambda s: s["camera"]["pan"] == pan)
    panned = _grab(nb, "canvas-panned")
    assert _changed(after, panned) > 0.01, "the pan did not change the canvas"
    share = _agreement(panned, _reference(lab, nb, "args-pan.pkl"))
    _report(agreement_after_pan=share, pan=pan)
    assert share >= MIN_AGREEMENT, share
    assert nb.kernel_json("viewer.render_count") == 0


@pytest.mark.browser
def test_ramp_slider_changes_the_canvas_with_zero_kernel_renders(lab, viewer_nb):
    nb = viewer_nb
    before = _grab(nb)
    seq0 = _kernel_seq(nb)
    slider = nb.widget("inkedu-stroke-width")
    b, a = nb.move_slider(slider)
    assert a != b
    time.sleep(0.5)  # the slider sends several values on the way: let the last one arrive
    seq = _kernel_seq(nb)
    assert seq > seq0, "the slider did not reach the kernel"
    _wait_drawn(nb, "the new ramp", lambda s: s["seqDrawn"] >= seq)
    after = _grab(nb)
    changed = _changed(before, after)
    renders = nb.kernel_json("viewer.render_count")
    _report(ramp_slider_changed=changed, ramp_slider_kernel_renders=renders)
    assert changed > 0.002, "moving the stroke width did not change the canvas"
    assert renders == 0, f"{renders} kernel renders"
    share = _agreement(after, _reference(lab, nb, "args-ramp.pkl"))
    assert share >= MIN_AGREEMENT, share


@pytest.mark.browser
def test_the_ink_wash_post_pass_runs_in_the_browser(lab, viewer_nb):
    """style "wash": the ink draw into an offscreen target, then post.frag (paper, bleed, edges, dry brush)
    as a full-screen pass; the canvas against InkRenderer's image (which draws the same two passes)."""
    nb = viewer_nb
    before = _grab(nb)
    nb.kernel_exec("viewer.style_choice.value = 'wash'")
    seq = _kernel_seq(nb)
    names = [p["name"] for p in nb.kernel_json("viewer.view.passes")]
    assert names == ["ink", "post"], names
    _wait_drawn(nb, "the wash", lambda s: s["seqDrawn"] >= seq)
    washed = _grab(nb, "canvas-wash")
    assert _changed(before, washed) > 0.01, "the wash style did not change the canvas"
    ref = _reference(lab, nb, "args-wash.pkl")
    from PIL import Image

    Image.fromarray(ref).save(nb.artifacts / "kernel-wash.png")
    share = _agreement(washed, ref)
    print(f"\n[webgl] canvas vs InkRenderer with the post pass (wash): {share:.2%} within {TOLERANCE} levels")
    _report(agreement_wash=share)
    assert share >= MIN_AGREEMENT, share
    assert nb.kernel_json("viewer.render_count") == 0
    nb.kernel_exec("viewer.style_choice.value = 'line'")
    seq = _kernel_seq(nb)
    _wait_drawn(nb, "back to line", lambda s: s["seqDrawn"] >= seq)


@pytest.mark.browser
def test_keys_and_wheel_move_the_camera(viewer_nb):
    nb = viewer_nb
    host = _host(nb)
    canvas = host.locator("canvas")
    c0 = _stats(nb)["camera"]
    canvas.focus()
    nb.page.keyboard.press("ArrowLeft")
    nb.page.keyboard.press("ArrowUp")
    st = _wait_drawn(nb, "the keys' orbit", lambda s: s["camera"]["elevation"] != c0["elevation"])
    assert st["camera"]["azimuth"] == pytest.approx(c0["azimuth"] - 5)
    assert st["camera"]["elevation"] == pytest.approx(min(89, c0["elevation"] + 5))
    box = canvas.bounding_box()
    nb.page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    nb.page.mouse.wheel(0, 300)
    st = _wait_drawn(nb, "the wheel's zoom", lambda s: s["camera"]["zoom"] > c0["zoom"])
    assert st["camera"]["zoom"] == pytest.approx(c0["zoom"] * math.exp(0.3), rel=0.05)
    deadline = time.monotonic() + timeout(20)
    while time.monotonic() < deadline and nb.kernel_json("viewer.zoom.value") != st["camera"]["zoom"]:
        time.sleep(0.2)
    assert nb.kernel_json("[viewer.azimuth.value, viewer.elevation.value, viewer.zoom.value]") == [
        st["camera"]["azimuth"], st["camera"]["elevation"], st["camera"]["zoom"]]
    nb.page.keyboard.press("0")  # back home
    _wait_drawn(nb, "the reset", lambda s: s["camera"]["zoom"] == 1 and not any(s["camera"]["pan"]))


@pytest.mark.browser
def test_no_javascript_console_errors(viewer_nb):
    """After loading, drawing, dragging, panning, sliders and screenshots: no error in the console."""
    errors = _console_errors(viewer_nb.console)
    assert not errors, "JavaScript console errors:\n" + "\n".join(errors[-40:])
    assert _stats(viewer_nb)["error"] is None


@pytest.mark.browser
def test_100k_mesh_loads(lab, request):
    nb = _open(lab, "webgl_100k.ipynb", request)
    try:
        info = nb.kernel_json("[t0, len(big.faces), big_name, viewer._gl_seq]")
        t0, faces, name, seq = info
        st = _wait_drawn(nb, "the 100K mesh", lambda s: s["frames"] >= 1 and s["seqDrawn"] >= seq,
                         timeout_s=LOAD_LIMIT_S * 2)
        load_s = st["firstDrawEpochMs"] / 1000.0 - t0
        img = _grab(nb)
        renderer = _host(nb).evaluate("el => el.inkeduView.info().renderer")
        print(f"\n[webgl] {name}: {faces:,} triangles on screen {load_s:.1f} s after the cell started "
              f"(viewer + curvature + upload + first draw; {renderer})")
        _report(big_mesh=name, big_faces=faces, big_load_s=load_s)
        assert faces >= 99_000
        assert img.std() > 5, "blank canvas"
        assert load_s < LOAD_LIMIT_S, f"{load_s:.1f} s to load {faces} triangles"
        assert not _console_errors(nb.console), nb.console[-40:]
    finally:
        nb.close()
        lab[0].shutdown_kernels()


@pytest.mark.browser
def test_auto_falls_back_to_the_kernel_without_webgl2(lab, request):
    nb = _open(lab, "webgl_auto.ipynb", request, init_script=NO_WEBGL2)
    try:
        notice = nb.widget("inkedu-notice")
        deadline = time.monotonic() + timeout(60)
        while time.monotonic() < deadline and "kernel" not in notice.inner_text():
            time.sleep(0.2)
        text = notice.inner_text()
        assert "WebGL2 is not available" in text and "rendering in the kernel" in text, text
        assert len(text.strip().splitlines()) == 1, text
        assert nb.kernel_json("viewer.render_path") == "kernel"
        img = nb.viewer_image("inkedu-viewer")
        frame = nb.settled_frame(img)
        assert frame.pixels.std() > 5, "the kernel path shows a blank image"
        assert nb.kernel_json("viewer.render_count") >= 1
    finally:
        nb.close()
        lab[0].shutdown_kernels()
