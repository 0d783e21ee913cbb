"""The shaders against their CPU references, pixel by pixel, on fields of known values.

``tests/test_render_gpu_cpu.py`` checks that the vertex shader's per-view terms
give the NumPy path's picture; both sides run the shader's own mapping there.
Here every pixel is predicted from outside the renderer instead: the surface
point under each pixel comes from the depth image, the field at that point is
known in closed form (a sphere's normal; a plane carrying curvature fields we
chose, given through ``curvature=Curvature.from_arrays(...)``), and the
expected grey is the CPU formula (:func:`inkedu.shading.toon_intensity`,
:func:`inkedu.shading.map_value`, the rtsc radial terms written with angles)
looked up in the ramp with :meth:`~inkedu.ramp.RampBase.sample`.

The shader evaluates per vertex and the rasteriser interpolates; on these
finely tessellated meshes that differs from the per-pixel prediction by well
under one grey level, so the tolerance is 2 grey levels.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import inkedu
from inkedu import modes
from inkedu.curvature import Curvature
from inkedu.ramp import InkRamp, ToonRamp
from inkedu.shading import map_value, toon_intensity
from inkedu.teaching import euler_kr

pytestmark = pytest.mark.gl

SIZE = 128
TOL = 2.0  # grey levels

#: A ramp whose grey is a known function of t: 255 t, linear (from an image, so no ink-ramp profile).
LINEAR = InkRamp.from_image(np.linspace(255, 0, 256).round().astype(np.uint8)[:, None])


def surface_points(depth, cam):
    """Rows, columns and world points of the pixels that show the mesh (linear depth along -z)."""
    h, w = depth.shape
    ys, xs = np.nonzero(depth > 0)
    z = depth[ys, xs].astype(np.float64)
    t = math.tan(0.5 * cam.yfov)
    x_cam = (2 * (xs + 0.5) / w - 1) * t * (w / h) * z
    y_cam = (1 - 2 * (ys + 0.5) / h) * t * z
    p = np.stack([x_cam, y_cam, -z, np.ones_like(z)], 1) @ np.asarray(cam.pose).T
    return ys, xs, p[:, :3]


def unit(a):
    return a / np.linalg.norm(a, axis=-1, keepdims=True)


def plane(scale=1.0, n=61):
    """A flat (n x n)-vertex square [-scale, scale]^2 at z = 0, facing +z."""
    g = np.linspace(-1.0, 1.0, n)
    X, Y = np.meshgrid(g, g)
    v = np.column_stack([X.ravel(), Y.ravel(), np.zeros(n * n)]) * scale
    idx = np.arange(n * n).reshape(n, n)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, 1:].ravel(), idx[1:, :-1].ravel()
    f = np.concatenate([np.column_stack([a, b, c]), np.column_stack([a, c, d])])
    return v, f


def plane_mesh(v, f):
    import trimesh

    return trimesh.Trimesh(v, f, process=False)


def given_curvature(v, f, k_max, k_min, dir_max, dcurv, feature_size):
    n = len(v)
    return Curvature.from_arrays(v, f, np.tile([0.0, 0.0, 1.0], (n, 1)), np.broadcast_to(k_max, (n,)),
                                 np.broadcast_to(k_min, (n,)), np.broadcast_to(dir_max, (n, 3)),
                                 np.broadcast_to(dcurv, (n, 4)), feature_size)


def assert_matches(got, expected, what):
    d = np.abs(got.astype(float) - expected)
    assert d.size > 3000, f"{what}: only {d.size} pixels show the mesh"
    worst = np.unravel_index(np.argmax(d), d.shape)
    assert d.max() <= TOL, (f"{what}: {int((d > TOL).sum())} of {d.size} pixels differ from the CPU "
                            f"formula by more than {TOL} grey levels (worst {d.max():.1f}: got "
                            f"{got.ravel()[worst]}, expected {expected.ravel()[worst]:.1f})")


# ------------------------------------------------------------------------------ Eq. (1)
EQ1 = dict(a_g=0.1, a_l=0.5, d_l=0.6, a_m=0.4, d_m=0.9)  # every product of Eq. (1) distinct


@pytest.mark.parametrize("light", [None, (-9.0, 4.0, 3.0)], ids=["light_at_eye", "point_light"])
def test_toon_is_eq1_through_the_toon_ramp(r, light):
    """C = a_g a_m + a_l a_m + max(L·n, 0) d_l d_m per pixel, looked up in the ToonRamp.

    The sphere has radius 3 (model space is scaled by 2 there), the light at the
    eye or at a point; on the point light's dark side only the ambient terms remain."""
    sphere = inkedu.data.load("sphere").copy()
    sphere.apply_scale(3.0)
    cam = inkedu.orbit(sphere, 30, 20)
    ramp = ToonRamp(16, filter="linear", dark=0.0)
    img, depth = r.render(sphere, mode="toon", camera=cam, ramp1=ramp, light=light, return_depth=True, **EQ1)
    ys, xs, p = surface_points(depth, cam)
    normal = unit(p)  # a sphere about the origin
    to_light = unit((cam.position if light is None else np.asarray(light)) - p)
    ndotl = (normal * to_light).sum(axis=1)
    keep = np.abs(ndotl) > 0.05  # max(L·n, 0) has a kink on the terminator; interpolation rounds it
    expected = ramp.sample(toon_intensity(ndotl, **EQ1))
    assert_matches(img[ys, xs, 0][keep], expected[keep], f"toon, light {light}")
    if light is not None:
        assert (ndotl < -0.05).mean() > 0.2  # the dark side is in view


# ------------------------------------------------------------------------------ pass 2's mapping
def _kfields(points, scale):
    """k_max and k_min across the plane: linear ramps in x and y (k_max > k_min everywhere)."""
    x, y = points[:, 0] / scale, points[:, 1] / scale
    return (0.6 + 0.4 * x) / scale, (-0.5 + 0.3 * y) / scale


_VALUES = {"mean": lambda k1, k2: 0.5 * (k1 + k2), "gaussian": lambda k1, k2: k1 * k2,
           "max": lambda k1, k2: k1, "min": lambda k1, k2: k2}


@pytest.mark.parametrize("dead_zone,fade", [(0.1, 0.2), (0.15, 0.0)], ids=["fade", "hard_dead_zone"])
@pytest.mark.parametrize("scale", [1.0, 5.0])
@pytest.mark.parametrize("mode", ["mean", "gaussian", "max", "min"])
def test_pass2_coordinate_is_map_value_of_the_scale_free_curvature(r, mode, scale, dead_zone, fade):
    """Pass 2 alone, fixed gain, offset 0.5, a dead zone with a smoothstep fade or a hard one:
    the grey at each pixel is LINEAR.sample(map_value(value · R^p)) for the mode's value there."""
    v, f = plane(scale)
    k1, k2 = _kfields(v, scale)
    curv = given_curvature(v, f, k1, k2, (1.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0), 0.1 * scale)
    m = modes.get(mode)
    R = curv.length ** m.value_power
    assert curv.length == pytest.approx(math.sqrt(2) * scale)  # R is not the model scale: R/s != 1
    gain = 0.45 / float(np.abs(_VALUES[mode](k1, k2) * R).max())
    mapping = dict(gain=gain, offset=0.5, dead_zone=dead_zone, fade=fade)
    cam = inkedu.Camera(np.array([0.3, -0.2, 4.2]) * scale, np.zeros(3), znear=0.1 * scale, zfar=100 * scale)
    img, depth = r.render(plane_mesh(v, f), mode=mode, camera=cam, curvature=curv, smooth=0,
                          passes="pass2", ramp2=LINEAR, return_depth=True, **mapping)
    ys, xs, p = surface_points(depth, cam)
    value = _VALUES[mode](*_kfields(p, scale)) * R
    t = map_value(value, **mapping)
    a = np.abs(gain * value)
    if fade > 0:
        assert ((a > dead_zone) & (a < dead_zone + fade)).mean() > 0.2  # the fade is seen
        assert ((a <= dead_zone) | (a >= dead_zone + fade)).mean() > 0.02  # and what is beside it
        keep = np.ones(a.shape, bool)
    else:  # a step: both sides are seen; pixels beside it mix the two sides of their triangle
        assert (a <= dead_zone).mean() > 0.05 and (a > dead_zone).mean() > 0.05
        keep = np.abs(a - dead_zone) > 0.02
    assert_matches(img[ys, xs, 0][keep], LINEAR.sample(t)[keep], f"{mode} at scale {scale}")


def test_multiply_blend_is_ink_over_ink_on_coloured_paper(r, vase):
    """combine="multiply": c = c1 · c2 / paper per channel (paper stays paper, ink darkens ink)."""
    paper = np.array([0.9, 0.8, 0.6])
    kw = dict(mode="radial", camera=inkedu.orbit(vase, 0, 30), paper=tuple(paper))
    p1, p2, both = (r.render(vase, passes=p, **kw).astype(float) for p in ("pass1", "pass2", "both"))
    expected = p1 * p2 / (255.0 * paper)
    assert (p2 < 0.5 * 255 * paper).any(axis=2).sum() > 50  # pass 2 has ink of its own
    np.testing.assert_allclose(both, expected, atol=2.0)
    assert np.abs(both[0, 0] - np.round(255 * paper)).max() <= 1  # the background is the paper


# ------------------------------------------------------------------------------ radial: D_w k_r
def radial_terms(points, eye, k1, k2, C, alpha):
    """rtsc's k_r and D_w k_r = sin θ [C(ŵ,ŵ,ŵ) − 2 τ² cot θ], written with the angles θ (view
    to normal) and φ (tangent view direction to dir_max); a plane with normal +z and
    dir_max at angle alpha in the xy plane."""
    view = unit(eye - points)
    e1 = np.array([math.cos(alpha), math.sin(alpha), 0.0])
    e2 = np.array([-math.sin(alpha), math.cos(alpha), 0.0])
    cos_t = view[:, 2]
    sin_t = np.hypot(view @ e1, view @ e2)
    phi = np.arctan2(view @ e2, view @ e1)
    c, s = np.cos(phi), np.sin(phi)
    c_www = c ** 3 * C[0] + 3 * c * c * s * C[1] + 3 * c * s * s * C[2] + s ** 3 * C[3]
    torsion = (k2 - k1) * c * s
    return euler_kr(k1, k2, phi), sin_t * (c_www - 2 * torsion ** 2 * cos_t / sin_t), cos_t


@pytest.mark.parametrize("per_view", ["gpu", "cpu"])
@pytest.mark.parametrize("scale", [1.0, 5.0])
def test_radial_pass2_is_the_rtsc_formula_per_pixel(r, per_view, scale):
    """k1 ≠ k2, every C_i ≠ 0, dir_max turned by 30°, an oblique camera: the grey is
    LINEAR.sample(map_value(D_w k_r · R²)) with D_w k_r from :func:`radial_terms`."""
    v, f = plane(scale)
    k1, k2 = 1.0 / scale, -0.4 / scale
    C = np.array([0.8, -0.5, 0.3, 0.6]) / scale ** 2
    alpha = math.radians(30.0)
    curv = given_curvature(v, f, k1, k2, (math.cos(alpha), math.sin(alpha), 0.0), C, 0.1 * scale)
    cam = inkedu.Camera(np.array([2.5, 1.2, 3.0]) * scale, np.zeros(3), znear=0.1 * scale, zfar=100 * scale)
    R2 = curv.length ** 2
    gain = 0.45 / float(np.abs(radial_terms(v, cam.position, k1, k2, C, alpha)[1] * R2).max())
    mapping = dict(gain=gain, offset=0.5, dead_zone=0.0, fade=0.0)
    img, depth = r.render(plane_mesh(v, f), mode="radial", camera=cam, curvature=curv, smooth=0,
                          passes="pass2", ramp2=LINEAR, per_view=per_view, return_depth=True, **mapping)
    ys, xs, p = surface_points(depth, cam)
    _, dwkr, _ = radial_terms(p, cam.position, k1, k2, C, alpha)
    expected = LINEAR.sample(map_value(dwkr * R2, **mapping))
    assert np.ptp(expected) > 100  # the value varies across the view
    assert_matches(img[ys, xs, 0], expected, f"radial ({per_view}) at scale {scale}")


# ------------------------------------------------------------------------------ suggestive contours
@pytest.mark.parametrize("per_view", ["gpu", "cpu"])
@pytest.mark.parametrize("scale", [1.0, 5.0, 3 * 2.0 ** -20])
def test_suggestive_threshold_is_sug_thresh_over_feature_size_squared(r, per_view, scale):
    """rtsc draws a suggestive contour where k_r crosses zero and D_w k_r / n·v exceeds
    0.01 / feature_size².  On this plane k_r ≈ k_max = 0.8 x / scale² crosses zero along
    x = 0, where D_w k_r / n·v = C0 tan θ = C0 (camera at 45°).  A feature size that puts
    the threshold at 0.6·C0 draws the line there; one that puts it at 1.6·C0 draws none."""
    v, f = plane(scale)
    k1 = 0.8 * v[:, 0] / scale ** 2
    C0 = 1.0 / scale ** 2
    cam = inkedu.Camera(np.array([3.0, 0.0, 3.0]) * scale, np.zeros(3), znear=0.1 * scale, zfar=100 * scale)
    dark = {}
    for fraction in (0.6, 1.6):
        fs = 0.1 / math.sqrt(fraction * C0)  # 0.01 / fs² = fraction · C0
        curv = given_curvature(v, f, k1, k1 - 0.5 / scale, (1.0, 0.0, 0.0), (C0, 0.0, 0.0, 0.0), fs)
        img, depth = r.render(plane_mesh(v, f), mode="radial", camera=cam, curvature=curv, smooth=0,
                              passes="pass1", suggestive=True, per_view=per_view, return_depth=True)
        ys, xs, p = surface_points(depth, cam)
        ink = img[ys, xs, 0] < 128
        dark[fraction] = (ink.sum(), len(np.unique(ys[ink])), len(np.unique(ys)),
                          np.abs(p[ink, 0] / scale).max() if ink.any() else None)
    n_ink, rows_inked, rows, off = dark[0.6]
    assert rows_inked >= 0.8 * rows, f"the line covers {rows_inked} of {rows} rows"
    assert n_ink <= 3 * rows and off < 0.1, "the line is not a thin line along x = 0"
    assert dark[1.6][0] == 0, f"{dark[1.6][0]} suggestive-contour pixels above the threshold"
