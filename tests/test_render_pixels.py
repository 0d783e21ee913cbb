"""InkRenderer on pixels: what every mode of the paper must look like."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from scipy import ndimage

import inkedu
from inkedu.errors import BackendError, MeshError, ParameterError
from inkedu.modes import NAMES as MODES
from inkedu.ramp import InkRamp, ToonRamp
from inkedu.render.renderer import InkRenderer

pytestmark = pytest.mark.gl

SIZE = 192
DARK = 128


def grey(img):
    return img.astype(float).mean(axis=2)


def silhouette(mask):
    return mask & ~ndimage.binary_erosion(mask, border_value=0)


def test_modes_tuple():
    assert MODES == ("toon", "contour", "radial", "mean", "gaussian", "max", "min")
    assert inkedu.MODES is MODES and inkedu.InkRenderer is InkRenderer
    assert inkedu.modes.CURVATURE_NAMES == MODES[2:]


@pytest.mark.parametrize("mode", MODES)
def test_every_mode_renders_with_silhouettes_and_paper_background(r, torus, mode):
    cam = inkedu.orbit(torus, 20, 35)
    img, depth = r.render(torus, mode=mode, camera=cam, return_depth=True)
    assert img.shape == (SIZE, SIZE, 3) and img.dtype == np.uint8
    mask = depth > 0
    assert 0.1 < mask.mean() < 0.9
    assert np.all(img[~mask] == 255)  # white paper outside
    if mode != "toon":
        sil = silhouette(mask)
        assert (grey(img)[sil] < DARK).mean() >= 0.95
    assert np.isfinite(r.last_frame_ms) and r.last_frame_ms > 0


def test_silhouette_pixels_are_dark_along_the_mask_boundary(r, sphere):
    img, depth = r.render(sphere, mode="contour", return_depth=True)
    mask = depth > 0
    sil = silhouette(mask)
    g = grey(img)
    assert (g[sil] < DARK).mean() >= 0.99
    # and the middle of the sphere (facing us) is paper
    c = SIZE // 2
    assert np.all(g[c - 10:c + 10, c - 10:c + 10] == 255)


def _stroke_pixels(img, depth):
    mask = depth > 0
    return int(((grey(img) < DARK) & mask).sum())


def test_stroke_width_in_pixels_grows_with_stroke_width(r, sphere):
    counts = []
    for sw in (0.1, 0.25, 0.4, 0.6):
        img, depth = r.render(sphere, mode="contour", stroke_width=sw, softness=0.05, min_stroke_px=0,
                              return_depth=True)
        counts.append(_stroke_pixels(img, depth))
    assert all(b > a for a, b in zip(counts, counts[1:])), counts
    # on a sphere the band n.v < w is a ring of relative width 1 - sqrt(1 - w^2)
    img, depth = r.render(sphere, mode="contour", stroke_width=0.6, softness=0.0, min_stroke_px=0,
                          return_depth=True)
    row = grey(img)[SIZE // 2]
    inside = np.flatnonzero(depth[SIZE // 2] > 0)
    radius_px = (inside[-1] - inside[0] + 1) / 2
    dark_left = np.flatnonzero(row[inside[0]:SIZE // 2] < DARK)
    width = dark_left[-1] + 1
    expected = radius_px * (1 - math.sqrt(1 - 0.6 ** 2))
    assert width == pytest.approx(expected, abs=2.5)


def test_min_stroke_px_keeps_thin_silhouettes_inked(r, torus):
    cam = inkedu.orbit(torus, 0, 5)
    kw = dict(mode="contour", camera=cam, stroke_width=0.02, softness=0.0, return_depth=True)
    thin, d = r.render(torus, min_stroke_px=0, **kw)
    kept, _ = r.render(torus, min_stroke_px=2, **kw)
    sil = silhouette(d > 0)
    assert (grey(kept)[sil] < DARK).mean() > (grey(thin)[sil] < DARK).mean()
    assert (grey(kept)[sil] < DARK).mean() >= 0.95


def test_sphere_in_mean_mode_has_a_uniform_interior(r, sphere):
    img, depth = r.render(sphere, mode="mean", return_depth=True)
    mask = depth > 0
    interior = ndimage.binary_erosion(mask, iterations=SIZE // 8)
    g = grey(img)[interior]
    assert interior.sum() > 500
    assert g.std() < 0.5 and g.min() >= 250
    p2 = grey(r.render(sphere, mode="mean", passes="pass2"))[interior]
    assert p2.std() < 0.5


def test_uniform_curvature_is_not_a_feature(r, torus):
    """The torus tube has k_max = 1/r everywhere: nothing stands out, so "max" mode
    leaves the interior paper (contrast bound of the automatic gain), while
    "gaussian" inks the saddle-shaped inner half (K < 0) and not the outer one."""
    cam = inkedu.orbit(torus, azimuth=20, elevation=35)
    img, depth = r.render(torus, mode="max", camera=cam, return_depth=True)
    interior = ndimage.binary_erosion(depth > 0, iterations=6)
    assert (grey(img)[interior] < 128).mean() < 0.02
    g, depth = r.render(torus, mode="gaussian", camera=cam, passes="pass2", return_depth=True)
    pts = _surface_points(depth, cam)
    rho = np.hypot(pts[:, 0], pts[:, 1])
    dark = grey(g)[depth > 0] < 128
    assert dark[rho < 2.6].mean() > 0.15 and dark[rho > 3.4].mean() < 0.01


def _surface_points(depth, cam):
    """World positions of the pixels with depth > 0 (linear depth along -z)."""
    h, w = depth.shape
    ys, xs = np.nonzero(depth > 0)
    z = depth[ys, xs]
    t = np.tan(0.5 * cam.yfov)
    x_cam = (2 * (xs + 0.5) / w - 1) * t * (w / h) * z
    y_cam = (1 - 2 * (ys + 0.5) / h) * t * z
    p = np.stack([x_cam, y_cam, -z, np.ones_like(z)], 1) @ np.asarray(cam.pose).T
    return p[:, :3]


def test_toon_nearest_gives_at_most_n_tones_and_linear_more(r, sphere):
    for n in (2, 3, 5):
        img, depth = r.render(sphere, mode="toon", tones=n, filter="nearest", return_depth=True)
        tones = np.unique(grey(img)[depth > 0])
        assert 2 <= len(tones) <= n
        lin, _ = r.render(sphere, mode="toon", tones=n, filter="linear", return_depth=True)
        assert len(np.unique(grey(lin)[depth > 0])) > n
    ramp = ToonRamp([0.2, 0.6, 1.0], filter="nearest")
    img, depth = r.render(sphere, mode="toon", ramp1=ramp, return_depth=True)
    assert set(np.unique(grey(img)[depth > 0])) <= {51.0, 153.0, 255.0}


def test_toon_eq1_coefficients_and_light_placement(r, sphere):
    base = r.render(sphere, mode="toon", filter="linear")
    # more ambient (a_g a_m) lifts the dark side
    lifted = r.render(sphere, mode="toon", filter="linear", a_g=0.6)
    assert grey(lifted).mean() > grey(base).mean()
    # a light from the right darkens the left half
    side = r.render(sphere, mode="toon", filter="linear", light=(10.0, 0.0, 0.0))
    g = grey(side)
    c = SIZE // 2
    assert g[c, c + 40] > g[c, c - 40]
    # light at the eye: brightest in the middle
    g0 = grey(base)
    assert g0[c, c] >= g0[c, c + 50] and g0[c, c] >= g0[c, c - 50]


def test_nearest_contour_is_two_tone_and_linear_is_soft(r, sphere):
    hard = r.render(sphere, mode="contour", ramp1=InkRamp(stroke_width=0.3, softness=0.0, pale=0.0,
                                                         filter="nearest"), min_stroke_px=0)
    assert set(np.unique(grey(hard))) <= {0.0, 255.0}
    soft = r.render(sphere, mode="contour", ramp1=InkRamp(stroke_width=0.3, softness=0.3))
    assert len(np.unique(grey(soft))) > 10


def test_radial_differs_from_contour_on_a_mesh_with_concavities(r, vase):
    cam = inkedu.orbit(vase, 0, 30)
    contour = r.render(vase, mode="contour", camera=cam)
    radial = r.render(vase, mode="radial", camera=cam)
    diff = np.abs(grey(radial) - grey(contour))
    assert (diff > 30).sum() > 100
    # pass 2 only ever adds ink (multiplicative blend)
    assert np.all(grey(radial) <= grey(contour) + 1)


def test_background_is_the_paper_colour(r, torus):
    paper = (0.93, 0.88, 0.76)
    ramp = InkRamp(paper=paper)
    for mode in ("contour", "radial", "mean"):
        img, depth = r.render(torus, mode=mode, ramp1=ramp, ramp2=InkRamp(paper=paper), return_depth=True)
        bg = img[depth == 0]
        expected = np.round(np.array(paper) * 255)
        assert np.abs(bg - expected).max() <= 1
    img, depth = r.render(torus, mode="toon", ramp1=ToonRamp(3, paper=paper), return_depth=True)
    assert np.abs(img[depth == 0] - np.round(np.array(paper) * 255)).max() <= 1


def test_each_pass_alone(r, vase):
    cam = inkedu.orbit(vase, 0, 30)
    both = grey(r.render(vase, mode="radial", camera=cam))
    p1 = grey(r.render(vase, mode="radial", camera=cam, passes="pass1"))
    p2 = grey(r.render(vase, mode="radial", camera=cam, passes="pass2"))
    contour = grey(r.render(vase, mode="contour", camera=cam))
    np.testing.assert_array_equal(p1, contour)
    # multiply: both = p1 * p2 / paper
    np.testing.assert_allclose(both, p1 * p2 / 255.0, atol=2.0)
    dark = grey(r.render(vase, mode="radial", camera=cam, combine="darken"))
    np.testing.assert_allclose(dark, np.minimum(p1, p2), atol=1.0)
    assert (p2 < DARK).sum() > 0 and (p2 < DARK).sum() < (p1 < 250).sum() * 10


def test_gain_offset_dead_zone_change_pass2(r, vase):
    cam = inkedu.orbit(vase, 0, 40)
    auto = grey(r.render(vase, mode="mean", camera=cam, passes="pass2"))
    strong = grey(r.render(vase, mode="mean", camera=cam, passes="pass2", percentile=20))
    assert (strong < DARK).sum() > (auto < DARK).sum()
    nothing = grey(r.render(vase, mode="mean", camera=cam, passes="pass2", dead_zone=10.0))
    assert np.all(nothing == 255)
    g0 = grey(r.render(vase, mode="mean", camera=cam, passes="pass2", gain=0.0))
    assert np.all(g0 == 255)
    lower = grey(r.render(vase, mode="mean", camera=cam, passes="pass2", offset=0.6, dead_zone=0.0, fade=0.0))
    base = grey(r.render(vase, mode="mean", camera=cam, passes="pass2", offset=1.0, dead_zone=0.0, fade=0.0))
    # a lower offset moves every value toward the ink end of the ramp
    assert (lower < DARK).sum() > (base < DARK).sum() and np.all(lower <= base + 1)


def test_suggestive_overlay_draws_thin_lines(r, vase):
    cam = inkedu.orbit(vase, 0, 30)
    base = grey(r.render(vase, mode="radial", camera=cam, passes="pass1"))
    sug = grey(r.render(vase, mode="radial", camera=cam, passes="pass1", suggestive=True, line_width=1.0))
    added = (sug < DARK) & ~(base < DARK)
    assert added.sum() > 20
    # thin: eroding the added pixels by one pixel leaves almost nothing
    assert ndimage.binary_erosion(added).sum() < 0.2 * added.sum()
    wider = grey(r.render(vase, mode="radial", camera=cam, passes="pass1", suggestive=True, line_width=4.0))
    assert (wider < DARK).sum() > (sug < DARK).sum()


def test_depth_dilution_makes_far_strokes_paler(r, torus):
    cam = inkedu.orbit(torus, 0, 30)
    ramp = InkRamp(stroke_width=0.3, softness=0.0, pale=0.8)
    flat = grey(r.render(torus, mode="contour", camera=cam, ramp1=ramp))
    img, depth = r.render(torus, mode="contour", camera=cam, ramp1=ramp, depth_dilution=1.0,
                          return_depth=True)
    g = grey(img)
    obj = depth > 0
    near = obj & (depth < np.percentile(depth[obj], 30))
    far = obj & (depth > np.percentile(depth[obj], 70))
    assert flat[far].min() == 0  # without dilution far strokes are black
    assert g[far].min() > g[near].min() + 20
    assert g[far].min() > 60


def test_camera_forms_agree(r, torus):
    cam = inkedu.orbit(torus, 30, 20)
    a = r.render(torus, mode="contour", camera=cam)
    b = r.render(torus, mode="contour", camera=cam.pose)
    c = r.render(torus, mode="contour", camera=cam.position)
    np.testing.assert_array_equal(a, c)
    assert (np.abs(grey(a) - grey(b)) > 1).mean() < 0.01
    d = r.render(torus, mode="contour")  # default: orbit(mesh)
    np.testing.assert_array_equal(d, r.render(torus, mode="contour", camera=inkedu.orbit(torus)))


def test_meshes_as_paths_and_arrays(r, tmp_path):
    import trimesh

    m = trimesh.creation.icosphere(subdivisions=3)
    p = tmp_path / "ball.ply"
    m.export(p)
    a = r.render(m, mode="contour")
    b = r.render(str(p), mode="contour")
    c = r.render((np.asarray(m.vertices), np.asarray(m.faces)), mode="contour")
    assert (np.abs(grey(a) - grey(b)) > 1).mean() < 0.01
    np.testing.assert_array_equal(a, c)


def test_bad_parameters_raise_parameter_error(r, sphere):
    with pytest.raises(ParameterError, match="unknown mode"):
        r.render(sphere, mode="watercolour")
    with pytest.raises(ParameterError, match="stroke_widht"):
        r.render(sphere, mode="contour", stroke_widht=0.3)
    for kw in (dict(passes="pass3"), dict(per_view="tpu"), dict(combine="screen"), dict(gain="big"),
               dict(dead_zone=-1), dict(smooth=-1), dict(depth_dilution=2.0), dict(tones=1),
               dict(filter="cubic"), dict(light=(1, 2)), dict(offset=float("nan"))):
        with pytest.raises(ParameterError):
            r.render(sphere, mode="radial", **kw)
    with pytest.raises(ParameterError):
        r.render(sphere, mode="contour", passes="pass2")
    with pytest.raises(ParameterError):
        r.render(sphere, mode="contour", suggestive=True)
    with pytest.raises(ParameterError):
        r.render(sphere, mode="contour", ramp1="black")
    with pytest.raises(ParameterError):
        r.render(sphere, mode="contour", camera="front")
    with pytest.raises(ParameterError):
        InkRenderer(0, 10)


def test_bad_meshes_raise_mesh_error(r):
    import trimesh

    v = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    with pytest.raises(MeshError):
        r.render(trimesh.Trimesh(v, np.zeros((0, 3), int), process=False), mode="contour")
    bad = v.copy()
    bad[1, 0] = np.nan
    with pytest.raises(MeshError):
        r.render(trimesh.Trimesh(bad, [[0, 1, 2]], process=False), mode="contour")
    with pytest.raises(MeshError):
        r.render(42, mode="contour")
    with pytest.raises(MeshError):
        r.render("/no/such/mesh.obj", mode="contour")


def test_no_nan_reaches_the_image_from_bad_curvature(r, sphere):
    """Curvature with NaN/inf is refused with a clear MeshError, on either per-view path."""
    import dataclasses

    from inkedu.curvature import Curvature, compute

    good = compute(sphere)
    k = good.k_max.copy()
    k[::7] = np.nan
    C = good.dcurv.copy()
    C[::5] = np.inf
    with pytest.raises(MeshError, match="NaN"):
        Curvature.from_arrays(good.vertices, good.faces, good.normals, k, good.k_min, good.dir_max,
                              good.dcurv, good.feature_size)
    for bad in (dataclasses.replace(good, k_max=k), dataclasses.replace(good, dcurv=C)):
        for pv in ("gpu", "cpu"):
            with pytest.raises(MeshError, match="NaN/inf"):
                r.render(sphere, mode="radial", curvature=bad, per_view=pv, suggestive=True, smooth=0)
    img = r.render(sphere, mode="radial", curvature=good, suggestive=True, smooth=0)
    assert grey(img)[SIZE // 2, SIZE // 2] == 255  # a sphere: silhouette ink, paper inside


def test_gpu_path_does_no_per_frame_cpu_work(r, torus, monkeypatch):
    from inkedu.render import program

    cam0 = inkedu.orbit(torus, 0, 30)
    r.render(torus, mode="radial", camera=cam0)  # upload + auto gain once
    import pyrender

    calls = {"per_view": 0, "upload": 0}

    def no_per_view(*a, **k):
        calls["per_view"] += 1
        raise AssertionError("per-view work on the CPU")

    orig_add = pyrender.Primitive._add_to_context

    def count_add(self):
        calls["upload"] += 1
        return orig_add(self)

    monkeypatch.setattr(program, "cpu_per_view", no_per_view)
    monkeypatch.setattr(pyrender.Primitive, "_add_to_context", count_add)
    from inkedu import curvature

    monkeypatch.setattr(curvature.Curvature, "per_view", no_per_view)
    imgs = [r.render(torus, mode="radial", camera=inkedu.orbit(torus, az, 30), suggestive=True)
            for az in (0, 40, 80)]
    for mode in ("mean", "gaussian", "max", "min", "contour", "toon"):
        r.render(torus, mode=mode, camera=inkedu.orbit(torus, 10, 30))
    assert calls == {"per_view": 0, "upload": 0}
    assert not np.array_equal(imgs[0], imgs[1])


def test_closed_renderer_raises_backend_error(sphere):
    ren = InkRenderer(32, 32)
    ren.render(sphere, mode="contour")
    ren.close()
    ren.close()
    with pytest.raises(BackendError, match="closed"):
        ren.render(sphere, mode="contour")


def test_antialias_renderer(sphere):
    with InkRenderer(64, 64, antialias=True) as ren:
        img = ren.render(sphere, mode="contour", ramp1=InkRamp(stroke_width=0.3, softness=0.0,
                                                               filter="nearest", pale=0.0), min_stroke_px=0)
    # MSAA gives intermediate tones along the sphere's outline
    assert len(np.unique(grey(img))) > 2


def _rss_mb():
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2 ** 20


@pytest.mark.skipif(not os.path.exists("/proc/self/statm"), reason="needs /proc")
def test_200_create_render_close_cycles_neither_leak_nor_crash(sphere):
    def cycle():
        with InkRenderer(48, 48) as ren:
            img = ren.render(sphere, mode="radial")
        return img

    ref = cycle()
    for _ in range(20):
        cycle()
    before = _rss_mb()
    for _ in range(180):
        assert np.array_equal(cycle(), ref)
    grown = _rss_mb() - before
    assert grown < 40, f"resident memory grew by {grown:.1f} MB over 180 cycles"


def test_outline_inks_crease_silhouettes(r):
    import trimesh

    box = trimesh.creation.box(extents=(1.0, 0.6, 0.8))
    box.unmerge_vertices()  # a hard-edged part: every face has its own vertices and normal
    cam = inkedu.orbit(box, 30, 25)
    plain, d = r.render(box, mode="contour", camera=cam, return_depth=True)
    sil = silhouette(d > 0)
    # a box folds away at its edges: L.n never reaches 0 on the front faces
    assert (grey(plain)[sil] < DARK).mean() < 0.5
    out, d2 = r.render(box, mode="contour", camera=cam, outline_px=2.0, return_depth=True)
    sil2 = silhouette(d2 > 0)
    assert (grey(out)[sil2] < DARK).mean() >= 0.95
    assert (d2 > 0).sum() > (d > 0).sum()  # the outline lies just outside the old rim
    inner = ndimage.binary_erosion(d > 0, iterations=4)  # and only there: the faces are as they were
    assert inner.sum() > 500
    np.testing.assert_array_equal(out[inner], plain[inner])


def test_meshes_are_uploaded_once_and_the_cache_is_bounded(sphere, torus):
    import trimesh

    with InkRenderer(32, 32, cache_size=2) as ren:
        ren.render(sphere, mode="radial")
        ren.render(sphere, mode="mean")
        ren.render(sphere, mode="contour")  # reuses the curvature upload
        assert len(ren._entries) == 1
        ren.render(sphere, mode="radial", smooth=0)  # other smoothing, other attributes
        assert len(ren._entries) == 2
        ren.render(torus, mode="radial")
        assert len(ren._entries) == 2  # least recently used dropped
        m = trimesh.creation.icosphere(subdivisions=2)
        a = ren.render(m, mode="contour")
        m.vertices = m.vertices * np.array([1.6, 1.0, 1.0])  # changed geometry -> new upload
        b = ren.render(m, mode="contour", camera=inkedu.orbit(m))
        assert not np.array_equal(a, b)
