"""Ink wash: graded ink, the screen-space post pass, its NumPy reference, the presets.

Pixel facts (wash has mid-tones and paper, line and paper keep pure white, bleed
widens halos, the far one of two identical objects is paler), determinism, the
GPU post pass against :mod:`inkedu.render.post_reference` on real renders, and
the new style fields.
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

import inkedu
from inkedu import InkStyle
from inkedu.errors import BackendError, ParameterError
from inkedu.ramp import InkRamp
from inkedu.render import post_reference, program
from inkedu.style import FIVE_TONES, POST_FIELDS

pytestmark = pytest.mark.gl

SIZE = 128


def grey(img):
    return np.asarray(img, dtype=np.float64).mean(axis=2)


def render(r, mesh, mode="radial", style="wash", **kw):
    img, depth = r.render(mesh, mode=mode, style=style, return_depth=True, **kw)
    return img, depth > 0


# ------------------------------------------------------------------ pixel facts
def test_wash_has_mid_tones_and_visible_paper(r, vase):
    for mode in ("radial", "mean"):
        wash, depth = r.render(vase, mode=mode, style="wash", return_depth=True)
        line, depth_l = r.render(vase, mode=mode, style="line", return_depth=True)
        np.testing.assert_array_equal(depth, depth_l)  # same geometry, the same depth read back
        mask = depth > 0
        # reading depth back draws the post pass over the whole screen; without, only around
        # the object over a cached paper image: the same picture
        np.testing.assert_array_equal(r.render(vase, mode=mode, style="wash"), wash)
        g, gl_ = grey(wash)[mask], grey(line)[mask]
        mid = ((g >= 64) & (g <= 192)).mean()
        assert mid >= 0.25 and ((gl_ >= 64) & (gl_ <= 192)).mean() < 0.15, (mode, mid)
        tones = np.bincount((g // 32).astype(int), minlength=8) / g.size
        assert (tones >= 0.01).sum() >= 5
        bg = grey(wash)[~mask]
        assert bg.mean() >= 200 and bg.std() >= 2 and bg.max() < 255


def test_line_and_paper_keep_a_pure_white_background_and_skip_the_post_pass(renderers, vase):
    r = renderers(SIZE)
    for name in ("line", "paper"):
        st = InkStyle.preset(name)
        assert not st.has_post and all(getattr(st, f) == 0 for f in POST_FIELDS)
        img, mask = render(r, vase, "radial", name)
        assert (img[~mask] == 255).all()
    assert InkStyle.preset("wash").has_post and InkStyle.preset("xieyi").has_post
    # a renderer that drew post frames draws line frames exactly as a fresh one
    before = r.render(vase, mode="mean", style="line", outline_px=1.5)
    r.render(vase, mode="mean", style="wash", outline_px=1.5)
    after = r.render(vase, mode="mean", style="line", outline_px=1.5)
    np.testing.assert_array_equal(before, after)
    with inkedu.InkRenderer(SIZE, SIZE) as fresh:
        np.testing.assert_array_equal(fresh.render(vase, mode="mean", style="line", outline_px=1.5), after)
        with pytest.raises(BackendError, match="no frame with a post pass"):
            fresh.post_inputs()


def _halo(img, mask):
    """Background pixels visibly inked (grey < 245) and their farthest distance from the object."""
    from scipy import ndimage

    inked = (grey(img) < 245) & ~mask
    dist = ndimage.distance_transform_edt(~mask)
    return int(inked.sum()), float(dist[inked].max()) if inked.any() else 0.0


def test_bleed_widens_stroke_halos(r, sphere):
    plain, mask = render(r, sphere, "contour", "line")
    assert _halo(plain, mask) == (0, 0.0)
    weak = _halo(*render(r, sphere, "contour", "line", bleed=0.4, bleed_px=3.0))
    strong = _halo(*render(r, sphere, "contour", "line", bleed=1.0, bleed_px=3.0))
    wide = _halo(*render(r, sphere, "contour", "line", bleed=1.0, bleed_px=6.0))
    assert 0 < weak[0] < strong[0] < wide[0]
    assert wide[1] >= strong[1] + 2 and strong[1] >= 2


@pytest.fixture(scope="module")
def two_spheres():
    """Two identical spheres, one 4 radii behind the other and to the side."""
    a = trimesh.creation.icosphere(subdivisions=3, radius=1.0)
    b = a.copy()
    a.apply_translation([-1.3, 0.0, 1.5])
    b.apply_translation([1.3, 0.0, -2.5])
    return trimesh.util.concatenate([a, b])


def test_the_far_of_two_identical_objects_is_paler(r, two_spheres):
    cam = inkedu.look_at([0.0, 0.0, 12.0], [0.0, 0.0, -0.5])

    def ink(**kw):
        img, mask = render(r, two_spheres, "contour", camera=cam, **kw)
        dark = 255.0 - grey(img)
        half = dark.shape[1] // 2
        assert mask[:, :half].any() and mask[:, half:].any() and not mask[:, half - 1:half + 1].any()
        # mean ink over each sphere's pixels (the same pattern of n·v, scaled)
        return dark[:, :half][mask[:, :half]].mean(), dark[:, half:][mask[:, half:]].mean()

    near, far = ink()
    assert far < 0.92 * near, (near, far)
    # and it is the depth: without far_pale the far one (smaller, same pixel-wide lines) is not paler
    near0, far0 = ink(far_pale=0.0)
    assert far0 >= near0 and far0 / near0 > far / near + 0.12, (near0, far0, near, far)


def test_wash_on_an_antialiased_renderer_the_cpu_path_and_odd_sizes(renderers, vase, torus):
    r = renderers(SIZE, antialias=True)
    img, mask = render(r, vase)
    g = grey(img)[mask]
    assert ((g >= 64) & (g <= 192)).mean() >= 0.25 and grey(img)[~mask].mean() >= 200
    # the NumPy per-view path feeds the same post pass
    r1 = renderers(SIZE)
    cam = inkedu.orbit(vase, 20, 10)
    gpu = r1.render(vase, mode="radial", camera=cam, style="wash")
    cpu = r1.render(vase, mode="radial", camera=cam, style="wash", per_view="cpu")
    assert (np.abs(gpu.astype(int) - cpu.astype(int)).max(axis=2) <= 2).mean() > 0.99
    # pyrender's own shaders still draw into the output after a post frame
    plain = r1.render_plain(torus)
    assert plain.shape == (SIZE, SIZE, 3) and (plain < 250).any() and (plain[0, 0] > 200).all()
    for w, h in ((1, 1), (3, 2)):
        with inkedu.InkRenderer(w, h) as tiny:
            out = tiny.render(torus, mode="mean", style="wash")
            assert out.shape == (h, w, 3) and np.isfinite(out).all()


# ------------------------------------------------------------------ determinism, reference
def test_same_style_and_seed_give_the_same_bytes(r, vase, rock):
    cam = inkedu.orbit(rock, 40, 25)
    a = r.render(rock, mode="radial", camera=cam, style="xieyi")
    b = r.render(rock, mode="radial", camera=cam, style="xieyi")
    np.testing.assert_array_equal(a, b)
    with inkedu.InkRenderer(SIZE, SIZE) as fresh:
        np.testing.assert_array_equal(fresh.render(rock, mode="radial", camera=cam, style="xieyi"), a)
    other = r.render(rock, mode="radial", camera=cam, style="xieyi", paper_seed=7)
    assert not np.array_equal(other, a)
    np.testing.assert_array_equal(program.paper_tile(7), program.paper_tile(7))
    # the paper is fixed to the screen: a different view keeps the same paper outside the object
    img1, m1 = render(r, vase, "mean", camera=inkedu.orbit(vase, 0, 10))
    img2, m2 = render(r, vase, "mean", camera=inkedu.orbit(vase, 90, 10))
    far = ~(m1 | m2)
    from scipy import ndimage

    far &= ndimage.distance_transform_edt(~(m1 | m2)) > 8  # away from bleed halos
    np.testing.assert_array_equal(img1[far], img2[far])


def test_paper_tile_tiles_and_is_seeded():
    t = program.paper_tile(0)
    assert t.shape == (program.PAPER_TILE, program.PAPER_TILE, 3) and not t.flags.writeable
    t = t.astype(float)
    # no seam: the jump across the wrap is like any other neighbour step
    inner = np.abs(np.diff(t, axis=0)).mean()
    wrap = np.abs(t[0] - t[-1]).mean()
    assert wrap < 1.5 * inner
    assert not np.array_equal(program.paper_tile(1), program.paper_tile(0))
    assert 90 < t[..., 0].mean() < 165 and t[..., 0].std() > 10


CASES = [
    ("vase", "radial", "wash", {}),
    ("rock", "mean", "xieyi", {}),
    ("vase", "contour", "wash", {"outline_px": 1.5, "bleed_px": 6.0}),
    ("rock", "radial", "wash", {"suggestive": True, "paper_seed": 3, "edge_lines": 0.0}),
    ("torus", "toon", "line", {"bleed": 0.7, "far_pale": 0.5, "paper": (0.9, 0.85, 0.7)}),
]


@pytest.mark.parametrize("name, mode, style, kw", CASES, ids=[f"{c[0]}-{c[1]}-{c[2]}" for c in CASES])
def test_gpu_post_pass_agrees_with_the_numpy_reference(renderers, bundled, name, mode, style, kw):
    r = renderers(160, 120)
    mesh = bundled(name)
    img = r.render(mesh, mode=mode, camera=inkedu.orbit(mesh, 30, 20), style=style, **kw)
    b = r.post_inputs()
    assert b["ink"].shape == (120, 160, 4) and b["depth"].shape == (120, 160)
    assert (b["ink"][..., 0] < 255).any() and (b["ink"][..., 1] < 255).any()  # ink and depth were drawn
    ref = post_reference.apply(b["ink"], b["state"], b["paper"])
    diff = np.abs(ref.astype(int) - img.astype(int)).max(axis=2)
    assert (diff <= 2).mean() >= 0.99, f"{(diff <= 2).mean():.4f} within 2 levels, worst {diff.max()}"


def test_gpu_post_pass_agrees_on_a_shared_scan(renderers, shared):
    mesh = inkedu.load_mesh(shared / "meshes" / "hammer_60k.obj")
    r = renderers(192)
    img = r.render(mesh, mode="radial", camera=inkedu.orbit(mesh, 35, 15), style="wash")
    b = r.post_inputs()
    ref = post_reference.apply(b["ink"], b["state"], b["paper"])
    diff = np.abs(ref.astype(int) - img.astype(int)).max(axis=2)
    assert (diff <= 2).mean() >= 0.99


def test_reference_steps_and_decode():
    st = program.post_state(InkStyle.preset("wash"))
    ink = np.full((6, 9, 4), 255, np.uint8)
    ink[2:4, 3:6] = (0, 10, 0x78, 32)  # an ink blot at depth (10·16 + 7) / 4095, facing the eye
    c, z = post_reference.decode(ink)
    assert c[2, 3] == 0 and z[2, 3] == pytest.approx((10 * 16 + 7) / 4095) and z[0, 0] == 1.0
    n = post_reference.normals(ink)[2, 3]  # octahedral (32, 32) of 63: nearly (0, 0, 1)
    assert n[2] > 0.999 and np.linalg.norm(n) == pytest.approx(1.0)
    out, steps = post_reference.apply(ink, st, program.paper_tile(0), return_steps=True)
    assert out.shape == (6, 9, 3) and set(steps) >= {"c0", "bleed", "line", "c"}
    assert steps["bleed"][1, 4] < steps["c0"][1, 4]  # the blot bleeds onto the paper above it
    assert (steps["line"][2:4, 3:6] > 0).any()  # its rim is a depth discontinuity


# ------------------------------------------------------------------ fields, ramps, presets
def test_post_state_follows_the_style():
    st = InkStyle.preset("wash")
    ps = program.post_state(st, depth_out=True)
    assert ps.defines == {"POST_BLEED": 1, "POST_LINES": 1, "POST_DEPTH_OUT": 1}
    assert ps.uniforms["bleed_r"] == 4 and ps.uniforms["bleed_d"] == 3
    assert ps.uniforms["crease_k"] == pytest.approx(1 / (2 * np.sin(np.radians(st.crease_deg) / 2)))
    assert ps.uniforms["depth_k"] == pytest.approx(1 / st.depth_step)
    off = program.post_state(st.replace(bleed=0.0, edge_lines=0.0))
    assert off.defines == {"POST_BLEED": 0, "POST_LINES": 0, "POST_DEPTH_OUT": 0}
    # the ink draw's uniforms carry the depth normalisation only with a post pass
    m = inkedu.data.load("sphere")
    attrs = program.mesh_attributes(np.asarray(m.vertices), np.asarray(m.faces))
    cam = inkedu.orbit(m)
    fs = program.frame_state(attrs, "contour", st.for_mode("contour"), cam)
    z0, k = fs.uniforms["post_depth"]
    assert fs.defines["POST"] == 1 and z0 > 0 and k > 0
    d = np.linalg.norm(cam.position - attrs.center) / attrs.space.scale
    assert z0 == pytest.approx(d - attrs.radius / attrs.space.scale, rel=1e-6)
    plain = program.frame_state(attrs, "contour", InkStyle().for_mode("contour"), cam)
    assert plain.defines["POST"] == 0 and "post_depth" not in plain.uniforms


def test_wash_ramp_has_a_grey_interior():
    base = InkRamp()
    np.testing.assert_array_equal(InkRamp(wash=0.0).texture_rgb(), base.texture_rgb())
    w = InkRamp(wash=0.5, wash_falloff=1.0)
    v = np.array([0.5, 0.75, 0.999])
    g = w.sample(v)
    assert g[0] < g[1] < g[2] and g[0] == pytest.approx(255 * (1 - 0.5 * 0.5), abs=2) and g[2] > 250
    assert int(w.sample(0.05)) == 0  # the stroke band stays ink
    assert np.all(base.sample(v) == 255)
    with pytest.raises(ParameterError, match="wash_falloff"):
        InkRamp(wash_falloff=0.0)
    # layered washes: with tones the wash snaps toward the levels, flat bands instead of a gradient
    smooth = InkRamp(tones=FIVE_TONES, wash=0.5)
    layered = InkRamp(tones=FIVE_TONES, wash=0.5, layers=1.0)
    vv = np.linspace(0.45, 0.95, 60)
    assert len(np.unique(layered.sample(vv).round())) <= 4 < len(np.unique(smooth.sample(vv).round()))
    assert np.all(layered.sample(vv) <= smooth.sample(vv) + 1e-9)  # snapped down: never lighter


def test_five_tones_and_the_new_fields():
    s = InkStyle(ramp_tones="five")
    assert s.ramp_tones == FIVE_TONES and len(FIVE_TONES) == 5
    assert InkStyle.parse_value("ramp_tones", "five") == "five"
    with pytest.raises(ParameterError, match="ramp_tones"):
        InkStyle(ramp_tones="six")
    r1, r2 = InkStyle.preset("wash").ramps("radial")
    levels = np.unique(r2.image())
    assert len(levels) >= 5  # graded: at least the five tones
    assert r1.wash > 0 and r2.wash == 0  # the wash of form is pass 1's (n·v), not pass 2's
    # with a post pass the ramps hold ink density; the post pass paints paper and ink
    assert np.allclose(r1.paper_rgb, 1.0) and np.allclose(r1.ink_rgb, 0.0)
    assert InkStyle.preset("wash").paper != (1.0, 1.0, 1.0)
    for name in POST_FIELDS + ("wash", "wash_falloff", "wash_layers", "bleed_px", "dry_threshold", "crease_deg",
                               "depth_step", "paper_seed"):
        info = InkStyle.field_info(name)
        assert info.group in ("ink wash", "post") and info.default == getattr(InkStyle(), name)
    with pytest.raises(ParameterError, match="paper_seed"):
        InkStyle(paper_seed=-1)
    with pytest.raises(ParameterError, match="custom ramp1"):
        InkStyle(ramp1=InkRamp()).replace(wash=0.3)


def test_presets_document_their_intent():
    for name in ("wash", "xieyi"):
        st = InkStyle.preset(name)
        assert st.has_post and st.far_pale > 0 and st.wash > 0 and st.edge_lines > 0
        assert InkStyle.preset_doc(name)
        assert st.describe(mode="radial").row("far_pale").startswith("far_pale = ")
    assert InkStyle.preset("xieyi").stroke_width > InkStyle.preset("wash").stroke_width
    assert InkStyle.preset("xieyi").dry_brush > InkStyle.preset("wash").dry_brush
    # a style file keeps the five tones and every post field
    st = InkStyle.preset("wash")
    assert InkStyle.from_dict(st.to_dict()) == st


def test_post_shaders_stay_in_the_webgl2_subset():
    src = (program.__file__.rsplit("/", 1)[0] + "/shaders/")
    for name in ("post.vert", "post.frag"):
        text = open(src + name, encoding="utf-8").read()
        code = "\n".join(line.split("//")[0] for line in text.splitlines())
        assert text.startswith("#version 330 core\n")
        for bad in ("double", "round(", "texture(", "sampler2DMS", "dvec", "gl_FragColor", "texelFetchOffset"):
            assert bad not in code, (name, bad)
