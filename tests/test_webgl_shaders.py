"""The WebGL2 shader derivation (inkedu.render.webgl) and the browser viewer's data, without a browser.

That the derived shaders *compile* in WebGL2 is ``tests/test_webgl.py``'s job
(headless Chromium); here: what the derivation keeps and changes, what it
refuses, and that the data the browser gets is what the offscreen renderer
uses.
"""

from __future__ import annotations

import re
import tomllib

import numpy as np
import pytest

import inkedu
from inkedu import modes
from inkedu.errors import ParameterError
from inkedu.render import webgl
from inkedu.render.program import ATTRIBUTE_LOCATIONS, frame_state, mesh_attributes
from inkedu.style import InkStyle

ROOT = webgl.SHADER_DIR.parents[2]
ASSET = ROOT / "inkedu" / "widgets" / "static" / "viewer.js"
SHADERS = ("ink.vert", "ink.frag", "outline.vert", "outline.frag")


@pytest.mark.parametrize("name", SHADERS)
def test_derivation_changes_only_the_header(name):
    src = webgl.shader_text(name)
    defines = {"MODE_MEAN": 1, "PASSES": 3, "SUGGESTIVE": 0}
    es = webgl.to_webgl2(src, defines).splitlines()
    body = src.splitlines()[1:]
    head = es[: len(es) - len(body)]
    assert head == ["#version 300 es", "#define MODE_MEAN 1", "#define PASSES 3", "#define SUGGESTIVE 0",
                    *webgl.PRECISION]
    assert es[len(head):] == body, "the shader body must reach the browser unchanged"


def test_defines_are_inserted_as_the_offscreen_renderer_does():
    """One helper for both: the desktop text with defines == the WebGL2 text minus version and precision."""
    from inkedu.render.pyrender_adapter import InkShaderProgram

    d = {"MODE_RADIAL": 1, "PASSES": 3, "PERVIEW_CPU": 0, "SUGGESTIVE": 1, "COMBINE_DARKEN": 0}
    desktop = InkShaderProgram("ink.vert", "ink.frag", d).source("ink.vert")
    assert desktop == webgl.with_defines(webgl.shader_text("ink.vert"), d)
    es = webgl.to_webgl2(webgl.shader_text("ink.vert"), d).splitlines()
    dl = desktop.splitlines()
    assert dl[0] == "#version 330 core" and es[0] == webgl.ES_VERSION
    assert [x for x in es[1:] if x not in webgl.PRECISION] == dl[1:]


@pytest.mark.parametrize("bad, match", [
    ("#version 120\nvoid main() {}", "330"),
    ("void main() {}", "330"),
    ("#version 330 core\nvoid main() { gl_FragColor = vec4(1.0); }", "gl_FragColor"),
    ("#version 330 core\nuniform sampler2D t;\nvoid main() { vec4 c = texture2D(t, vec2(0.0)); }", "texture"),
    ("#version 330 core\nnoperspective out vec3 x;\nvoid main() {}", "noperspective"),
    ("#version 330 core\n#extension GL_ARB_foo : enable\nvoid main() {}", "extension"),
    ("#version 330 core\ndouble x;\nvoid main() {}", "double"),
])
def test_derivation_refuses_what_glsl_es_lacks(bad, match):
    with pytest.raises(ParameterError, match=match):
        webgl.to_webgl2(bad)


def test_comments_may_name_desktop_constructs():
    src = "#version 330 core\n// unlike gl_FragColor and texture2D( in GLSL 1.20\n/* noperspective */\nvoid main() {}\n"
    assert webgl.to_webgl2(src).startswith("#version 300 es\n")


@pytest.mark.parametrize("defines, match", [({"1BAD": 1}, "preprocessor"), ({"X": "a b"}, "not a number")])
def test_bad_defines_are_refused(defines, match):
    with pytest.raises(ParameterError, match=match):
        webgl.to_webgl2(webgl.shader_text("ink.frag"), defines)


def test_unknown_shader_names_the_ones_there_are():
    with pytest.raises(ParameterError, match="ink.vert"):
        webgl.shader_text("nope.frag")


def test_variants_cover_every_mode_and_have_distinct_keys():
    variants = webgl.ink_variants()
    defined = {k for v in variants for k in v if k.startswith("MODE_")}
    assert defined == {m.define for m in modes.REGISTRY.values()}
    assert all(v["PERVIEW_CPU"] == 0 for v in variants)
    keys = {webgl.webgl2_program("ink.vert", "ink.frag", v)["key"] for v in variants}
    assert len(keys) == len(variants)
    # every define set the renderer makes (browser form) is one of the variants
    mesh = inkedu.data.load("sphere")
    attrs = mesh_attributes(mesh.vertices, mesh.faces, inkedu.curvature.compute(mesh))
    for mode in modes.NAMES:
        for st in (InkStyle(), InkStyle.preset("paper"), InkStyle(combine="darken", passes="pass1"),
                   InkStyle.preset("wash")):
            fs = frame_state(attrs, mode, st.for_mode(mode), inkedu.orbit(mesh), 1.0)
            assert {**fs.defines, "PERVIEW_CPU": 0} in variants, (mode, fs.defines)


def test_camera_uniforms_are_the_only_camera_dependent_ones():
    """The browser sends frame_state's uniforms once per style change and computes the camera ones
    itself (viewer.js CAMERA_UNIFORMS): no other uniform may depend on the camera."""
    from inkedu.widgets._browser import CAMERA_UNIFORMS

    js = re.search(r"export const CAMERA_UNIFORMS = \[([^\]]*)\]", ASSET.read_text())
    assert js, "viewer.js must declare CAMERA_UNIFORMS"
    assert tuple(re.findall(r'"(\w+)"', js.group(1))) == CAMERA_UNIFORMS
    mesh = inkedu.data.load("rock")
    attrs = mesh_attributes(mesh.vertices, mesh.faces, inkedu.curvature.compute(mesh))
    for mode in modes.NAMES:
        for base in (InkStyle(depth_dilution=0.5), InkStyle.preset("wash")):
            st = base.for_mode(mode)
            a = frame_state(attrs, mode, st, inkedu.orbit(mesh, 10, 5), 1.0).uniforms
            b = frame_state(attrs, mode, st, inkedu.orbit(mesh, 130, -40, distance=7.0), 1.0).uniforms
            assert ("post_depth" in a) == st.has_post
            for k in a:
                if k not in CAMERA_UNIFORMS:
                    np.testing.assert_array_equal(a[k], b[k], err_msg=f"{mode}: uniform {k} depends on the camera")


def test_the_browsers_pass_list_for_a_post_style():
    """With a post pass: the ink (and outline) pass draw into "scene", a screen pass reads it and the paper."""
    from inkedu.render.program import POST_TEXTURE_UNITS, paper_tile, post_state
    from inkedu.widgets._browser import frame_payload

    mesh = inkedu.data.load("rock")
    attrs = mesh_attributes(mesh.vertices, mesh.faces, inkedu.curvature.compute(mesh))
    st = InkStyle.preset("wash").replace(outline_px=1.5).for_mode("mean")
    fs = frame_state(attrs, "mean", st, inkedu.orbit(mesh), 1.0)
    ps = post_state(st)
    programs, passes, textures, screen = frame_payload(fs, st, ps)
    assert [(p["name"], p["kind"], p["output"]) for p in passes] == [
        ("ink", "mesh", "scene"), ("outline", "mesh", "scene"), ("post", "screen", "screen")]
    post = passes[-1]
    assert post["textures"]["ink_buf"] == {"texture": "@scene", "unit": POST_TEXTURE_UNITS["ink_buf"]}
    assert post["textures"]["paper_tex"]["texture"] == "paper"
    assert set(post["uniforms"]) == set(ps.uniforms) and post["uniforms"]["rect"][2] >= 1e9  # everywhere
    assert "#define POST 1" in programs[passes[0]["program"]]["fragment"]
    assert "#define POST 1" in programs[passes[1]["program"]]["vertex"]
    assert "#define POST_DEPTH_OUT 0" in programs[post["program"]]["fragment"]
    assert screen["paper"]["data"] == paper_tile(ps.seed).tobytes()
    assert screen["paper"]["width"] == screen["paper"]["height"] == paper_tile(ps.seed).shape[0]
    # no post pass: straight to the screen, no paper
    line = InkStyle().for_mode("mean")
    _, passes, _, screen = frame_payload(frame_state(attrs, "mean", line, inkedu.orbit(mesh), 1.0), line)
    assert [p["output"] for p in passes] == ["screen"] and screen == {}


def test_instance_matrix_location_is_what_ink_vert_declares():
    from inkedu.widgets._browser import INSTANCE_MATRIX_LOCATION

    decl = re.search(r"layout\(location = (\d+)\) in mat4 inst_m;", webgl.shader_text("ink.vert"))
    assert decl and int(decl.group(1)) == INSTANCE_MATRIX_LOCATION
    for name, loc in ATTRIBUTE_LOCATIONS.items():
        assert re.search(rf"layout\(location = {loc}\) in \w+ {name};", webgl.shader_text("ink.vert")), name


def test_scene_payload_round_trips_the_attributes():
    from inkedu.widgets._browser import scene_payload

    mesh = inkedu.data.load("torus")
    attrs = mesh_attributes(mesh.vertices, mesh.faces, inkedu.curvature.compute(mesh))
    scene, vb, ib = scene_payload(attrs, "k", 5.0, 0.5, {"elevation": (-89, 89), "zoom": (0.4, 2.5)})
    n = scene["n_vertices"]
    assert n == len(mesh.vertices) and scene["triangles"] == len(mesh.faces)
    assert isinstance(vb, bytes) and isinstance(ib, bytes)
    for a in scene["attributes"]:
        got = np.frombuffer(vb, np.float32, count=n * a["size"], offset=a["offset"]).reshape(n, a["size"])
        np.testing.assert_array_equal(got, attrs.arrays[a["name"]])
        assert a["location"] == ATTRIBUTE_LOCATIONS[a["name"]]
    assert sum(4 * a["size"] * n for a in scene["attributes"]) == len(vb)
    np.testing.assert_array_equal(np.frombuffer(ib, np.uint32).reshape(-1, 3), attrs.indices)
    assert scene["radius"] == pytest.approx(attrs.radius / attrs.space.scale)
    assert scene["distance0"] == pytest.approx(5.0 / attrs.space.scale)


def test_the_module_is_self_contained():
    """Offline: the ES module imports nothing and fetches nothing; it ships as package data."""
    text = ASSET.read_text()
    assert "export default" in text
    assert not re.search(r"^\s*import\b|\bimport\s*\(", text, flags=re.MULTILINE), "viewer.js must import nothing"
    assert not re.search(r"\bfetch\s*\(|XMLHttpRequest|https?://|WebSocket\(", text), "viewer.js fetches nothing"
    assert not re.search(r"precision\s+\w+p\s+float|gl_Position\s*=|texture\(", text), "no shader code in JS"
    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text())
    globs = cfg["tool"]["setuptools"]["package-data"]["inkedu.widgets"]
    assert any(ASSET.relative_to(ASSET.parents[1]).match(g) for g in globs), globs
    assert any(d.startswith("anywidget") for d in cfg["project"]["dependencies"])


def test_browser_viewer_status():
    from inkedu.widgets import browser_viewer_status

    ok, msg = browser_viewer_status()
    assert ok, msg
    assert "anywidget" in msg and "viewer.js" in msg
