"""inkedu.shading (Eq. (1), value mapping, automatic gain) and the per-view reference.

These are the NumPy references of what the ink shaders compute; the per-view
terms live in :mod:`inkedu.curvature.view` and are reached through
:meth:`inkedu.curvature.Curvature.per_view`.
"""

from __future__ import annotations

import numpy as np
import pytest

from inkedu import modes, shading
from inkedu.curvature import Curvature
from inkedu.curvature.frames import vertex_normals
from inkedu.shading import auto_gain, map_value, toon_intensity

ORACLES = ["sphere_r2_10k", "torus_R3_r1_10k_cam4_-3_8", "ellipsoid_321_10k", "spot_tri_5k", "koala_100k"]


def test_eq1_toon_intensity():
    # C = a_g a_m + a_l a_m + max(L.n, 0) d_l d_m
    c = toon_intensity(np.array([-0.5, 0.0, 0.5, 1.0]), a_g=0.1, a_l=0.2, d_l=0.8, a_m=0.5, d_m=0.75)
    np.testing.assert_allclose(c, [0.15, 0.15, 0.15 + 0.3, 0.15 + 0.6])  # a_m and d_m differ: each term seen
    assert toon_intensity(1.0, a_g=1.0, a_l=1.0, d_l=1.0, a_m=1.0, d_m=1.0) == 1.0  # clamped


@pytest.mark.parametrize("name", ORACLES)
def test_per_view_matches_rtsc_oracle(shared, name):
    d = np.load(shared / "oracle" / f"{name}.npz")
    pv = Curvature.from_trimesh2(d).per_view(d["camera"])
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
    c = Curvature.from_trimesh2(d)
    assert np.all(c.k_max >= c.k_min)
    np.testing.assert_allclose(c.dir_min, np.cross(c.normals, c.dir_max), atol=1e-5)
    assert (d["k1"] < d["k2"]).any()  # the swap was exercised
    np.testing.assert_allclose(c.mean, 0.5 * (d["k1"] + d["k2"]), rtol=1e-6, atol=1e-9)


def test_from_arrays_refuses_bad_fields(tetra):
    from inkedu.errors import MeshError

    v, f = tetra
    n = np.tile([0.0, 0.0, 1.0], (4, 1))
    good = dict(normals=n, k_max=np.ones(4), k_min=np.zeros(4), dir_max=np.tile([1.0, 0, 0], (4, 1)),
                dcurv=np.zeros((4, 4)), feature_size=0.1)
    Curvature.from_arrays(v, f, **good)
    with pytest.raises(MeshError, match="k_min has shape"):
        Curvature.from_arrays(v, f, **{**good, "k_min": np.zeros(3)})
    with pytest.raises(MeshError, match="NaN"):
        Curvature.from_arrays(v, f, **{**good, "k_max": np.array([1, np.nan, 1, 1])})
    with pytest.raises(MeshError, match="feature_size"):
        Curvature.from_arrays(v, f, **{**good, "feature_size": 0.0})


def test_per_view_degenerate_views_never_nan():
    n = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
    e1 = np.array([[1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    p = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 5.0]])
    c = Curvature.from_arrays(p, [[0, 1, 2]], n, [2.0, 1.0, 1.0], [1.0, 1.0, -1.0], e1, np.ones((3, 4)), 0.1)
    pv = c.per_view(np.array([0.0, 0.0, 5.0]))  # the eye sits on vertex 2
    for a in (pv.ndotv, pv.kr, pv.dwkr, pv.sc_test):
        assert np.all(np.isfinite(a))
    assert pv.kr[0] == pytest.approx(1.5)  # view along the normal: mean curvature
    assert pv.dwkr[0] == 0.0


def test_per_view_takes_a_camera():
    import trimesh

    import inkedu
    from inkedu import curvature

    c = curvature.compute(trimesh.creation.icosphere(3))
    cam = inkedu.orbit(c.vertices, 40, 10)
    a, b = c.per_view(cam), c.per_view(cam.position)
    np.testing.assert_array_equal(a.dwkr, b.dwkr)
    np.testing.assert_allclose(a.scale_free("kr"), a.kr * c.length)


def test_map_value_dead_zone_and_fade():
    v = np.array([0.0, -0.1, -0.3, -0.5, -1.0, -2.0, 0.7])
    t = map_value(v, gain=1.0, offset=1.0, dead_zone=0.2, fade=0.0)
    np.testing.assert_allclose(t, [1.0, 1.0, 0.7, 0.5, 0.0, 0.0, 1.0])
    faded = map_value(v, gain=1.0, offset=1.0, dead_zone=0.2, fade=0.4)
    assert faded[2] > t[2] and faded[3] > t[3]  # weak features paler
    assert faded[4] == 0.0  # strong ones keep full ink
    assert np.all(np.diff(faded[:6]) <= 0)
    assert np.all((faded >= 0) & (faded <= 1))
    # the fade is a smoothstep: half way through it, half the ink
    x = map_value(np.array([-0.4]), gain=1.0, offset=0.0, dead_zone=0.2, fade=0.4)
    assert x[0] == pytest.approx(0.5)
    quarter = map_value(np.array([-0.3]), gain=1.0, offset=0.0, dead_zone=0.2, fade=0.4)
    assert quarter[0] == pytest.approx(1 - 0.15625)  # 3y²-2y³ at y = 1/4, not linear (0.25)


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


def test_mode_values_and_gain_for_follow_the_registry():
    import inkedu
    from inkedu import InkStyle, curvature

    c = curvature.compute(inkedu.data.load("ellipsoid"))
    for m in modes.curvature_modes():
        vals = shading.mode_values(c, m.name)
        assert np.all(np.isfinite(vals)) and vals.size > 0
        if not m.view_dependent:
            np.testing.assert_allclose(vals, c.value(m.name))
        g = shading.gain_for(c, m.name, InkStyle())
        assert g * m.mapping.sign < 0  # the inked side maps below the offset
    radial = shading.mode_values(c, "radial")
    assert radial.size > len(c)  # pooled over several views
    assert shading.gain_for(c, "mean", InkStyle(gain=0.25)) == 0.25
    # a higher percentile reaches stronger features: a smaller gain
    lo = shading.gain_for(c, "max", InkStyle(percentile=50))
    hi = shading.gain_for(c, "max", InkStyle(percentile=99, gain_floor=0.0, gain_contrast=0.0))
    assert abs(hi) < abs(lo)


def test_vertex_normals_match_the_oracle(shared):
    d = np.load(shared / "oracle" / "koala_100k.npz")
    np.testing.assert_allclose(vertex_normals(d["positions"], d["faces"]), d["normals"], atol=1e-5)


def _noisy_sphere(seed=0):
    import trimesh

    m = trimesh.creation.icosphere(subdivisions=3, radius=2.0)
    n = np.asarray(m.vertex_normals)
    e1 = np.cross(n, [0.3, 0.5, 0.8])
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    rng = np.random.default_rng(seed)
    k = 0.5 + 0.2 * rng.normal(size=len(n))
    c = Curvature.from_arrays(m.vertices, m.faces, n, k + 0.05, k - 0.05, e1, rng.normal(size=(len(n), 4)), 0.1)
    return m, c


def test_smoothing_reduces_noise_and_keeps_the_mean():
    m, c = _noisy_sphere()
    s = c.smoothed(2)
    assert s.smoothing == 2 and c.smoothed(2) is s  # cached
    assert np.all(s.k_max >= s.k_min)
    np.testing.assert_allclose(s.dir_min, np.cross(s.normals, s.dir_max), atol=1e-9)
    assert s.mean.std() < 0.6 * c.mean.std()
    assert s.mean.mean() == pytest.approx(c.mean.mean(), rel=0.02)
    assert np.abs(s.dcurv).mean() < np.abs(c.dcurv).mean()
    assert c.smoothed(0) is c


def test_smoothing_is_frame_independent():
    """Turning every vertex frame by 180 degrees (and the odd tensor C with it) changes nothing."""
    m, c = _noisy_sphere(1)
    g = Curvature.from_arrays(m.vertices, m.faces, c.normals, c.k_max, c.k_min, -c.dir_max, -c.dcurv,
                              c.feature_size, point_areas=c.point_areas, dir_min=-c.dir_min)
    a, b = c.smoothed(1), g.smoothed(1)
    np.testing.assert_allclose(a.k_max, b.k_max, atol=1e-9)
    np.testing.assert_allclose(a.k_min, b.k_min, atol=1e-9)
    cam = np.array([3.0, 4.0, 5.0])
    pa, pb = a.per_view(cam), b.per_view(cam)
    np.testing.assert_allclose(pa.dwkr, pb.dwkr, atol=1e-9)
    np.testing.assert_allclose(pa.kr, pb.kr, atol=1e-9)


#: The percentile each mode's automatic gain sends to solid ink in the ``line`` preset
#: (tuned with bench/look.py; inkedu.modes holds them).  A deliberate retune changes
#: this table, as it changes tests/data/golden_line.json.
LINE_PERCENTILES = {"radial": 60.0, "mean": 80.0, "gaussian": 80.0, "max": 92.0, "min": 80.0}


@pytest.mark.parametrize("name", ["vase", "rock"])
def test_automatic_gain_inks_the_strongest_share_the_percentile_says(name):
    """gain = -sign / P with P the p-th percentile of the inked side: exactly (100 - p) % of the
    inked side's values reach solid ink (|gain · value| >= 1), for the line preset's p and for
    others.  On these meshes neither the floor nor the contrast bound bites."""
    import inkedu
    from inkedu import InkStyle, curvature

    c = curvature.compute(inkedu.data.load(name)).smoothed(1)
    for mode, p in LINE_PERCENTILES.items():
        m = modes.get(mode)
        assert InkStyle().for_mode(mode).percentile == p
        values = shading.mode_values(c, mode)
        side = values[values * m.mapping.sign > 0]
        for percentile in (None, 30.0, 97.0):
            style = InkStyle() if percentile is None else InkStyle(percentile=percentile, gain_floor=0.0,
                                                                   gain_contrast=0.0)
            g = shading.gain_for(c, mode, style)
            solid = float((g * side <= -1.0).mean())  # x = gain · value: inked side below 0
            want = 1.0 - (p if percentile is None else percentile) / 100.0
            assert solid == pytest.approx(want, abs=2.0 / side.size + 1e-9), (mode, percentile)
            # and the inked side is the one the mode's sign names: solid ink maps to t = 0
            assert map_value(side[np.argmax(np.abs(side))], g, offset=1.0) == 0.0


#: Which side of each mode's value is ink: the paper's Fig. 9 features are ridges and
#: valleys.  Curvature is positive where the surface bends away from its outward normal
#: (a sphere has k R = 1), so max (ridges) inks k_max > 0; min (valleys) k_min < 0; mean
#: the concave H < 0; gaussian the saddles K < 0; radial D_w k_r > 0 (DeCarlo et al.'s
#: suggestive-contour side).
INKED_SIDE = {"radial": +1, "mean": -1, "gaussian": -1, "max": +1, "min": -1}


def test_each_mode_inks_the_side_its_features_are_on(vase):
    from inkedu import InkStyle, curvature

    c = curvature.compute(vase).smoothed(1)
    for mode, sign in INKED_SIDE.items():
        st = InkStyle().for_mode(mode)
        values = shading.mode_values(c, mode)
        t = map_value(values, shading.gain_for(c, mode, st), st.offset, st.dead_zone, st.fade)
        assert (values * sign > 0).any() and (values * sign < 0).any(), mode  # the vase has both sides
        assert np.all(t[values * sign <= 0] == 1.0), f"{mode}: the other side is inked"
        strong = values * sign >= np.percentile(values * sign, 99)
        assert np.all(t[strong] < 0.5), f"{mode}: its strongest features are not inked"
