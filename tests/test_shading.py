"""inkedu.shading: Eq. (1), rtsc per-view formulas, value mapping, smoothing.

These are the NumPy references of what the ink shaders compute.
"""

from __future__ import annotations

import numpy as np
import pytest

from inkedu import shading
from inkedu.shading import (CurvatureFields, auto_gain, fields_from_oracle, map_value, per_view,
                            smooth_fields, toon_intensity, vertex_normals)

ORACLES = ["sphere_r2_10k", "torus_R3_r1_10k_cam4_-3_8", "ellipsoid_321_10k", "spot_tri_5k", "koala_100k"]


def test_eq1_toon_intensity():
    # C = a_g a_m + a_l a_m + max(L.n, 0) d_l d_m
    c = toon_intensity(np.array([-0.5, 0.0, 0.5, 1.0]), a_g=0.1, a_l=0.2, d_l=0.8, a_m=0.5, d_m=0.5)
    np.testing.assert_allclose(c, [0.15, 0.15, 0.15 + 0.2, 0.15 + 0.4])
    assert toon_intensity(1.0, a_g=1.0, a_l=1.0, d_l=1.0, a_m=1.0, d_m=1.0) == 1.0  # clamped


@pytest.mark.parametrize("name", ORACLES)
def test_per_view_matches_rtsc_oracle(shared, name):
    d = np.load(shared / "oracle" / f"{name}.npz")
    P, F, f = fields_from_oracle(d)
    pv = f.per_view(d["camera"], P)
    ok = 1.0 - d["ndotv"].astype(float) ** 2 > 1e-3  # kr is ill-conditioned where sin(theta) ~ 0
    np.testing.assert_allclose(pv.ndotv, d["ndotv"], atol=1e-5)
    scale_k = np.abs(d["kr"]).max()
    scale_d = np.abs(d["dwkr"]).max()
    assert np.abs(pv.kr - d["kr"])[ok].max() <= 1e-5 * scale_k + 1e-6
    assert np.abs(pv.dwkr - d["dwkr"])[ok].max() <= 1e-5 * scale_d + 1e-6
    # rtsc thresholds dwkr - scthresh * ndotv; our sc_test is that divided by ndotv
    num = pv.sc_test * pv.ndotv
    front = (d["ndotv"] > 0.05) & ok
    np.testing.assert_allclose(num[front], d["sctest_num"][front], atol=1e-5 * scale_d + 1e-6)


def test_oracle_frame_swap_keeps_the_invariants(shared):
    d = np.load(shared / "oracle" / "spot_tri_5k.npz")
    P, F, f = fields_from_oracle(d)
    assert np.all(f.k_max >= f.k_min)
    np.testing.assert_allclose(f.dir_min, np.cross(f.normals, f.dir_max), atol=1e-5)
    assert (d["k1"] < d["k2"]).any()  # the swap was exercised


def test_per_view_agrees_with_the_curvature_module(shared):
    import inkedu
    from inkedu import curvature

    m = inkedu.load_mesh(shared / "meshes" / "spot_tri_5k.obj")
    c = curvature.compute(m)
    cam = np.asarray(m.vertices).mean(0) + np.array([1.0, 2.0, 3.0])
    ref = c.per_view(cam)
    f = shading.fields_from_curvature(c)
    mine = per_view(m.vertices, f.normals, f.dir_max, f.dir_min, f.k_max, f.k_min, f.dcurv,
                    f.feature_size, cam)
    for k in ("ndotv", "kr", "dwkr", "sc_test"):
        a, b = getattr(mine, k), np.asarray(getattr(ref, k))
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9 * (np.abs(b).max() + 1))


def test_per_view_degenerate_views_never_nan():
    n = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
    e1 = np.array([[1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    e2 = np.cross(n, e1)
    p = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 5.0]])
    C = np.ones((3, 4))
    pv = per_view(p, n, e1, e2, np.array([2.0, 1.0, 1.0]), np.array([1.0, 1.0, -1.0]), C, 0.1,
                  np.array([0.0, 0.0, 5.0]))
    for a in (pv.ndotv, pv.kr, pv.dwkr, pv.sc_test):
        assert np.all(np.isfinite(a))
    assert pv.kr[0] == pytest.approx(1.5)  # view along the normal: mean curvature
    assert pv.dwkr[0] == 0.0


def test_map_value_dead_zone_and_fade():
    v = np.array([0.0, -0.1, -0.3, -0.5, -1.0, -2.0, 0.7])
    t = map_value(v, gain=1.0, offset=1.0, dead_zone=0.2, fade=0.0)
    np.testing.assert_allclose(t, [1.0, 1.0, 0.7, 0.5, 0.0, 0.0, 1.0])
    faded = map_value(v, gain=1.0, offset=1.0, dead_zone=0.2, fade=0.4)
    assert faded[2] > t[2] and faded[3] > t[3]  # weak features paler
    assert faded[4] == 0.0  # strong ones keep full ink
    assert np.all(np.diff(faded[:6]) <= 0)
    assert np.all((faded >= 0) & (faded <= 1))


def test_auto_gain_uses_a_robust_percentile():
    rng = np.random.default_rng(0)
    v = rng.normal(size=10000)
    v[:5] = 1e6  # a few wild outliers must not matter
    g = auto_gain(v, sign=+1, percentile=90)
    assert g < 0
    P = np.percentile(np.abs(v[v > 0][5:]), 90)
    assert -1.0 / g == pytest.approx(P, rel=0.02)
    assert auto_gain(v, sign=-1, percentile=90) > 0
    assert auto_gain(np.full(100, 0.5), sign=+1, floor=3.0) == pytest.approx(-1 / 3.0)
    assert np.isfinite(auto_gain(np.zeros(10)))


def test_vertex_normals_match_the_oracle(shared):
    d = np.load(shared / "oracle" / "koala_100k.npz")
    np.testing.assert_allclose(vertex_normals(d["positions"], d["faces"]), d["normals"], atol=1e-5)


def _noisy_sphere_fields(seed=0):
    import trimesh

    m = trimesh.creation.icosphere(subdivisions=3, radius=2.0)
    n = np.asarray(m.vertex_normals)
    e1 = np.cross(n, [0.3, 0.5, 0.8])
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    rng = np.random.default_rng(seed)
    k = 0.5 + 0.2 * rng.normal(size=len(n))
    f = CurvatureFields(normals=n, dir_max=e1, dir_min=np.cross(n, e1), k_max=k + 0.05, k_min=k - 0.05,
                        dcurv=rng.normal(size=(len(n), 4)), feature_size=0.1)
    return m, f


def test_smoothing_reduces_noise_and_keeps_the_mean():
    m, f = _noisy_sphere_fields()
    s = smooth_fields(f, m.faces, iterations=2)
    assert np.all(s.k_max >= s.k_min)
    np.testing.assert_allclose(s.dir_min, np.cross(s.normals, s.dir_max), atol=1e-9)
    assert s.mean.std() < 0.6 * f.mean.std()
    assert s.mean.mean() == pytest.approx(f.mean.mean(), rel=0.02)
    assert np.abs(s.dcurv).mean() < np.abs(f.dcurv).mean()
    assert smooth_fields(f, m.faces, iterations=0) is f


def test_smoothing_is_frame_independent():
    """Rotating every vertex frame by 90 degrees (and the tensors with it) changes nothing."""
    m, f = _noisy_sphere_fields(1)
    # the same tensors in the (dir_min, -dir_max) frame: (C0..C3) -> (C3, -C2, C1, -C0), k swap
    g = CurvatureFields(normals=f.normals, dir_max=f.dir_min, dir_min=-f.dir_max, k_max=f.k_min,
                        k_min=f.k_max, dcurv=np.stack([f.dcurv[:, 3], -f.dcurv[:, 2], f.dcurv[:, 1],
                                                       -f.dcurv[:, 0]], axis=1), feature_size=0.1)
    a = smooth_fields(f, m.faces, 1)
    b = smooth_fields(g, m.faces, 1)
    np.testing.assert_allclose(a.k_max, b.k_max, atol=1e-9)
    np.testing.assert_allclose(a.k_min, b.k_min, atol=1e-9)
    cam = np.array([3.0, 4.0, 5.0])
    pa, pb = a.per_view(cam, m.vertices), b.per_view(cam, m.vertices)
    np.testing.assert_allclose(pa.dwkr, pb.dwkr, atol=1e-9)
    np.testing.assert_allclose(pa.kr, pb.kr, atol=1e-9)


def test_mode_defaults_are_complete():
    for mode in ("radial", "mean", "gaussian", "max", "min"):
        d = shading.MODE_DEFAULTS[mode]
        assert d["sign"] in (-1.0, 1.0) and 0 < d["percentile"] <= 100
        assert shading.VALUE_POWER[mode] in (1, 2)
