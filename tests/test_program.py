"""inkedu.render.program: model space, the vertex attributes, the per-frame uniforms.

The shader inputs are GL-free numbers, so most of this needs no GL: the model
space is an exact power of two; the uploaded attributes are the mesh (and its
curvature) in model units, reordered but the same triangles; each uniform is
the CPU reference's number (:mod:`inkedu.curvature.view`, :mod:`inkedu.shading`)
converted to model units.  The last test renders: the same shape at extreme
scales gives the same picture, suggestive contours included.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import inkedu
from inkedu import InkStyle, modes
from inkedu.camera import bounding_sphere
from inkedu.curvature import Curvature
from inkedu.render import program


@pytest.mark.parametrize("radius", [3e-21, 1e-3, 0.7, 1.0, 1.5, 2.0, 5.0, 1e4, 7e29])
def test_model_space_scale_is_a_power_of_two_at_most_the_radius(radius):
    pts = np.array([[-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]]) * radius / math.sqrt(3.0)
    sp = program.model_space(pts)
    mantissa, _ = math.frexp(sp.scale)
    assert mantissa == 0.5, f"scale {sp.scale!r} is not a power of two"
    r = bounding_sphere(pts)[1]
    assert sp.scale <= r < 2.0 * sp.scale
    assert sp.shift == (0.0, 0.0, 0.0)
    np.testing.assert_array_equal(sp.point(pts) * sp.scale, pts)  # exact: a power of two


def test_only_a_mesh_far_off_the_origin_is_shifted():
    pts = np.array([[-1.0, -2.0, -0.5], [3.0, 2.0, 0.5]])
    near = program.model_space(pts + 100.0)  # 100 radii away: scaled only
    assert near.shift == (0.0, 0.0, 0.0)
    far_pts = pts + np.array([1e4, -2e4, 5e3])
    far = program.model_space(far_pts)
    center = bounding_sphere(far_pts)[0]
    np.testing.assert_allclose(far.shift, center)
    np.testing.assert_allclose(np.abs(far.point(far_pts)).max(axis=0) * far.scale,
                               np.abs(pts - pts.mean(axis=0)).max(axis=0), rtol=1e-9)
    h = np.column_stack([far.point(far_pts), np.ones(2)]) @ far.matrix.T  # model → world
    np.testing.assert_allclose(h[:, :3], far_pts, rtol=1e-12)


def test_cache_friendly_order_keeps_every_vertex_and_every_triangle_with_its_winding(rock):
    v = np.asarray(rock.vertices)
    f = np.asarray(rock.faces)
    rng = np.random.default_rng(1)
    scatter = rng.permutation(len(v))  # a scan in scattered file order
    inv = np.argsort(scatter)
    v2, f2 = v[scatter], inv[f][rng.permutation(len(f))]
    perm, faces = program.cache_friendly_order(v2, f2)
    assert sorted(perm.tolist()) == list(range(len(v2)))
    back = perm[faces]  # new faces in old vertex numbers
    def canonical(tri):  # the same triangle with the same winding, whatever its first corner
        k = np.argmin(tri, axis=1)
        return np.sort([tuple(np.roll(t, -i)) for t, i in zip(tri, k)], axis=0)
    np.testing.assert_array_equal(canonical(back), canonical(f2))
    # and the order is local: consecutive faces share vertices far more often than the input's
    def reuse(tri):
        return np.mean([len(set(a) & set(b)) > 0 for a, b in zip(tri[:-1], tri[1:])])
    assert reuse(faces) > 0.5 > reuse(f2)


def _scaled(mesh, factor, offset=(0.0, 0.0, 0.0)):
    m = mesh.copy()
    m.apply_scale(factor)
    m.apply_translation(offset)
    return m


@pytest.mark.parametrize("factor,offset", [(1.0, (0.0, 0.0, 0.0)), (3.0, (0.0, 0.0, 0.0)),
                                           (1e-6, (0.0, 0.0, 0.0)), (1.0, (5e3, 0.0, -2e3))])
def test_attributes_are_the_mesh_and_its_curvature_in_model_units(torus, factor, offset):
    from inkedu.curvature import compute

    mesh = _scaled(torus, factor, offset)
    curv = compute(mesh)
    a = program.mesh_attributes(mesh.vertices, mesh.faces, curv)
    s, p = a.space.scale, a.perm
    np.testing.assert_allclose(a.arrays["position"], a.space.point(mesh.vertices)[p], rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(a.arrays["normal"], curv.normals[p], atol=1e-6)
    np.testing.assert_allclose(a.arrays["tangent"][:, :3], curv.dir_max[p], atol=1e-6)
    np.testing.assert_allclose(a.arrays["tangent"][:, 3], curv.k_max[p] * s, rtol=1e-6)
    np.testing.assert_allclose(a.arrays["color_0"][:, 0], curv.k_min[p] * s, rtol=1e-6, atol=1e-6)
    C = np.column_stack([a.arrays["texcoord_0"], a.arrays["texcoord_1"]])
    np.testing.assert_allclose(C, curv.dcurv[p] * s * s, rtol=1e-5, atol=1e-5 * np.abs(C).max())
    assert a.length == pytest.approx(curv.length) and a.feature_size == curv.feature_size


@pytest.mark.parametrize("factor", [1.0, 3.0, 1e-6, 2.0 ** 40])
def test_uniforms_are_the_cpu_references_numbers_in_model_units(torus, factor):
    """value_scale turns the model-space value into the CPU's scale-free value; sc_thresh is
    rtsc's sug_thresh / feature_size² in model units; the light and depth range move with
    the scene into model space."""
    from inkedu.curvature import compute

    mesh = _scaled(torus, factor)
    curv = compute(mesh)
    a = program.mesh_attributes(mesh.vertices, mesh.faces, curv)
    s = a.space.scale
    cam = inkedu.orbit(mesh, 30, 20)
    pv = curv.per_view(cam)
    light = tuple(np.array([5.0, 4.0, 3.0]) * factor)
    for m in modes.curvature_modes():
        st = InkStyle(light=light).for_mode(m.name)
        fs = program.frame_state(a, m.name, st, cam, gain=-0.5)
        u = fs.uniforms
        # value in model units: curvatures k·s, D_w k_r and K (1/length²) times s²
        model_value = {"dwkr": pv.dwkr * s * s, "mean": curv.mean * s, "gaussian": curv.gaussian * s * s,
                       "k_max": curv.k_max * s, "k_min": curv.k_min * s}[m.value]
        world = pv.scale_free("dwkr") if m.value == "dwkr" else curv.value(m.name)
        np.testing.assert_allclose(u["value_scale"] * model_value, world, rtol=1e-9, atol=1e-12)
        assert u["sc_thresh"] == pytest.approx(pv.scthresh * s * s, rel=1e-12)
        assert u["gain"] == -0.5 and (u["dead_zone"], u["fade"]) == (st.dead_zone, st.fade)
        assert fs.defines[m.define] == 1 and fs.defines["PASSES"] == 3
    toon = program.frame_state(a, "toon", InkStyle(light=light, a_g=0.2, a_l=0.3, d_l=0.7, a_m=0.4,
                                                   d_m=0.6), cam)
    np.testing.assert_allclose(toon.uniforms["toon_coef"][:3], [0.2, 0.3, 0.7])
    np.testing.assert_allclose(toon.uniforms["toon_mat"], [0.4, 0.6])
    np.testing.assert_allclose(toon.uniforms["light_pos"] * s, light, rtol=1e-12)
    assert toon.uniforms["light_at_eye"] == 0 and toon.uniforms["value_scale"] == 1.0
    assert program.frame_state(a, "toon", InkStyle(), cam).uniforms["light_at_eye"] == 1
    d = np.linalg.norm(cam.position - a.center)
    np.testing.assert_allclose(toon.uniforms["depth_range"] * s, [d - a.radius, d + a.radius], rtol=1e-12)
    np.testing.assert_allclose(toon.camera.position * s, cam.position, rtol=1e-12)


def test_the_passes_and_blend_defines_follow_the_style(torus):
    a = program.mesh_attributes(torus.vertices, torus.faces)
    cam = inkedu.orbit(torus)
    assert program.frame_state(a, "contour", InkStyle(), cam).defines["PASSES"] == 1
    curv = program.mesh_attributes(torus.vertices, torus.faces, inkedu.curvature.compute(torus))
    for passes, n in (("both", 3), ("pass1", 1), ("pass2", 2)):
        st = InkStyle(passes=passes).for_mode("mean")
        assert program.frame_state(curv, "mean", st, cam).defines["PASSES"] == n
    dark = program.frame_state(curv, "mean", InkStyle(combine="darken").for_mode("mean"), cam)
    mult = program.frame_state(curv, "mean", InkStyle().for_mode("mean"), cam)
    assert (dark.defines["COMBINE_DARKEN"], mult.defines["COMBINE_DARKEN"]) == (1, 0)
    cpu = program.frame_state(curv, "mean", InkStyle(per_view="cpu", suggestive=True).for_mode("mean"), cam)
    assert cpu.defines["PERVIEW_CPU"] == 1 and cpu.defines["SUGGESTIVE"] == 1
    assert mult.defines["PERVIEW_CPU"] == 0 and mult.defines["SUGGESTIVE"] == 0


def test_every_mode_has_its_own_define_and_the_value_power_of_its_units():
    defines = [m.define for m in modes.REGISTRY.values()]
    assert len(set(defines)) == len(defines) and all(d == "MODE_" + n.upper() for n, d in
                                                     zip(modes.NAMES, defines))
    # curvature is 1/length, D_w k_r and Gaussian curvature 1/length²
    assert {m.name: m.value_power for m in modes.REGISTRY.values()} == {
        "toon": 0, "contour": 0, "radial": 2, "mean": 1, "gaussian": 2, "max": 1, "min": 1}
    c = Curvature.from_arrays([[0, 0, 0], [2, 0, 0], [0, 2, 0]], [[0, 1, 2]], np.tile([0, 0, 1.0], (3, 1)),
                              [1.0, 1.0, 1.0], [0.5, 0.5, 0.5], np.tile([1.0, 0, 0], (3, 1)), np.zeros((3, 4)),
                              0.1)
    for m in modes.curvature_modes():
        if not m.view_dependent:  # scale-free: the same for the triangle made 8 times larger
            big = Curvature.from_arrays(c.vertices * 8, c.faces, c.normals, c.k_max / 8, c.k_min / 8,
                                        c.dir_max, c.dcurv / 64, 0.8)
            np.testing.assert_allclose(big.value(m.name), c.value(m.name), rtol=1e-12)


@pytest.mark.gl
@pytest.mark.parametrize("factor", [3 * 2.0 ** -30, 1e-9, 1e18])
def test_the_same_shape_at_any_scale_renders_the_same_picture(r, vase, factor):
    """Radial mode with suggestive contours (the feature size enters only their threshold),
    and mean mode: at 1e-9 or 1e18 times the size the picture is the one at scale 1."""
    big = _scaled(vase, factor)
    for mode, kw in (("radial", {"suggestive": True}), ("mean", {})):
        ref = r.render(vase, mode=mode, camera=inkedu.orbit(vase, 20, 25), **kw)
        img = r.render(big, mode=mode, camera=inkedu.orbit(big, 20, 25), **kw)
        d = np.abs(ref.astype(int) - img.astype(int)).max(axis=2)
        assert (d <= 1).mean() >= 0.995, f"{mode} at scale {factor:g}: {(d > 1).sum()} pixels differ"
        assert (ref < 128).any()
