"""inkedu.curvature on hostile input: finite results, documented fallbacks, clear errors."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import trimesh
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from inkedu import curvature
from inkedu.curvature.view import NDOTV_EPS
from inkedu.errors import MeshError, ParameterError

FIELDS = ("normals", "point_areas", "k_max", "k_min", "dir_max", "dir_min",
          "mean", "gaussian", "dcurv")


def check_sane(c, cameras=((0.0, 0.0, 10.0), (3.0, -4.0, 1.0))):
    """Every array finite, frames orthonormal, k_max >= k_min, per-view finite."""
    n = len(c.vertices)
    for name in FIELDS:
        a = getattr(c, name)
        assert len(a) == n, name
        assert np.all(np.isfinite(a)), f"{name} has NaN/inf"
        assert not a.flags.writeable, name
    assert np.isfinite(c.feature_size) and c.feature_size > 0
    assert np.all(c.k_max >= c.k_min)
    assert np.all(c.point_areas >= 0)
    np.testing.assert_allclose(np.linalg.norm(c.normals, axis=1), 1.0, atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(c.dir_max, axis=1), 1.0, atol=1e-9)
    np.testing.assert_allclose(np.einsum("ij,ij->i", c.dir_max, c.normals), 0.0, atol=1e-9)
    np.testing.assert_allclose(c.dir_min, np.cross(c.normals, c.dir_max), atol=1e-9)
    np.testing.assert_allclose(c.mean, 0.5 * (c.k_max + c.k_min))
    np.testing.assert_allclose(c.gaussian, c.k_max * c.k_min)
    for cam in cameras:
        v = c.per_view(cam)
        for name in ("ndotv", "kr", "dwkr", "sc_test", "sin2theta"):
            assert np.all(np.isfinite(getattr(v, name))), f"per_view {name} has NaN/inf"
    for mode in ("mean", "gaussian", "max", "min"):
        assert np.all(np.isfinite(c.value(mode)))


def grid(n=6, z=None):
    x, y = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n), indexing="ij")
    V = np.stack([x.ravel(), y.ravel(), np.zeros(n * n) if z is None else z(x, y).ravel()], 1)
    i, j = np.meshgrid(np.arange(n - 1), np.arange(n - 1), indexing="ij")
    a = (i * n + j).ravel()
    F = np.concatenate([np.stack([a, a + n, a + n + 1], 1), np.stack([a, a + n + 1, a + 1], 1)])
    return V, F


# ---------------------------------------------------------------- simple cases
def test_single_triangle():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    c = curvature.compute((V, np.array([[0, 1, 2]])), cache=False)
    check_sane(c)
    assert np.all(c.k_max == 0) and np.all(c.k_min == 0) and np.all(c.dcurv == 0)
    np.testing.assert_allclose(c.normals, [[0, 0, 1]] * 3)
    assert c.point_areas.sum() == pytest.approx(0.5)


def test_flat_grid_is_exactly_flat():
    V, F = grid(9)
    c = curvature.compute((V, F), cache=False)
    check_sane(c)
    assert np.abs(c.k_max).max() == 0 and np.abs(c.k_min).max() == 0
    assert np.abs(c.dcurv).max() == 0
    v = c.per_view((0.3, 0.2, 2.0))
    assert np.abs(v.kr).max() == 0 and np.abs(v.dwkr).max() == 0
    # flat: no curvature sample, the feature size is the cap 5% of the bounding radius
    assert c.feature_size == pytest.approx(0.05 * np.sqrt(2) / 2, rel=1e-9)


def test_open_boundary():
    m = trimesh.creation.icosphere(3, radius=1.0)
    keep = m.triangles_center[:, 2] > 0.1  # a cap, with a boundary loop
    V, F = m.vertices, m.faces[keep]
    c = curvature.compute((V, F), cache=False)
    check_sane(c)
    used = np.unique(F)
    # boundary normals are one-sided, which biases the boundary's 1-ring (as in
    # trimesh2); two rings in, the estimate is unaffected
    near = np.zeros(len(V), bool)
    near[_boundary_vertices(F)] = True
    near[F[near[F].any(axis=1)].ravel()] = True
    interior = np.setdiff1d(used, np.flatnonzero(near))
    assert len(interior) > 50
    assert np.abs(c.mean[interior] - 1.0).max() < 0.05
    # unused vertices are isolated: documented zeros
    unused = np.setdiff1d(np.arange(len(V)), used)
    assert np.all(c.k_max[unused] == 0) and np.all(c.point_areas[unused] == 0)


def _boundary_vertices(F):
    e = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    u, cnt = np.unique(e, axis=0, return_counts=True)
    return np.unique(u[cnt == 1])


def test_isolated_vertices_get_documented_fallback():
    m = trimesh.creation.icosphere(2)
    V = np.vstack([m.vertices, [[5, 5, 5], [6, 6, 6]]])
    c = curvature.compute((V, m.faces), cache=False)
    check_sane(c)
    np.testing.assert_array_equal(c.normals[-2:], [[0, 0, 1], [0, 0, 1]])
    assert np.all(c.k_max[-2:] == 0) and np.all(c.dcurv[-2:] == 0)
    assert np.all(c.point_areas[-2:] == 0)
    np.testing.assert_allclose(c.mean[:-2], 1.0, atol=0.05)


def test_zero_area_and_degenerate_faces():
    m = trimesh.creation.icosphere(2)
    V = np.vstack([m.vertices, [[2, 0, 0], [3, 0, 0], [4, 0, 0], [7, 7, 7]]])
    nv = len(m.vertices)
    F = np.vstack([m.faces,
                   [[nv, nv + 1, nv + 2]],        # collinear
                   [[0, 0, 1]],                   # repeated vertex
                   [[nv + 3, nv + 3, nv + 3]],    # a point
                   [[0, 1, 0]]])
    ref = curvature.compute((m.vertices, m.faces), cache=False)
    c = curvature.compute((V, F), cache=False)
    check_sane(c)
    assert c.n_dropped_faces >= 4
    # the degenerate faces change nothing on the sphere
    np.testing.assert_allclose(c.k_max[:nv], ref.k_max, atol=1e-12)
    np.testing.assert_allclose(c.normals[:nv], ref.normals, atol=1e-12)
    # vertices only on degenerate faces: zero area, zero curvature, fallback normal
    assert np.all(c.point_areas[nv:] == 0) and np.all(c.k_max[nv:] == 0)


def test_near_degenerate_sliver():
    V = np.array([[0, 0, 0], [1, 0, 0], [0.5, 1e-13, 0], [0.5, 0.5, 0.3]], float)
    F = np.array([[0, 1, 2], [0, 3, 1], [1, 3, 2], [2, 3, 0]])
    check_sane(curvature.compute((V, F), cache=False))


def test_duplicate_faces():
    m = trimesh.creation.icosphere(2)
    F = np.vstack([m.faces, m.faces[:50]])
    c = curvature.compute((m.vertices, F), cache=False)
    check_sane(c)
    # a duplicate counts twice in the normal and the fit (as in trimesh2): on this
    # coarse sphere that tilts a few normals and moves their curvature by < 10 %
    np.testing.assert_allclose(c.mean, 1.0, atol=0.1)


def test_duplicate_reversed_faces_cancel_normals():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    F = np.array([[0, 1, 2], [0, 2, 1]])
    c = curvature.compute((V, F), cache=False)
    check_sane(c)
    np.testing.assert_array_equal(c.normals, [[0, 0, 1]] * 3)  # documented fallback


def test_non_manifold_edge():
    V = np.array([[0, 0, 0], [1, 0, 0], [0.5, 1, 0], [0.5, -1, 0], [0.5, 0, 1], [0.5, 0.3, -1]],
                 float)
    F = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4], [1, 0, 5]])  # four faces on edge 0-1
    check_sane(curvature.compute((V, F), cache=False))


def test_non_manifold_vertex_bowtie():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0.2], [0, -1, 0.1]], float)
    F = np.array([[0, 1, 2], [0, 3, 4]])
    check_sane(curvature.compute((V, F), cache=False))


def test_folded_and_flipped_faces():
    m = trimesh.creation.icosphere(2)
    F = m.faces.copy()
    F[::7] = F[::7, ::-1]  # inconsistent winding
    check_sane(curvature.compute((m.vertices, F), cache=False))


def test_huge_and_tiny_coordinates():
    m = trimesh.creation.icosphere(2)
    for s in (1e-6, 1e6):
        c = curvature.compute((m.vertices * s, m.faces), cache=False)
        check_sane(c, cameras=((0, 0, 10 * s), (3 * s, -4 * s, s)))
        np.testing.assert_allclose(c.mean * s, 1.0, atol=0.05)


# ---------------------------------------------------------------- hypothesis
coords = st.floats(-3, 3, allow_nan=False, allow_infinity=False, width=32)


@st.composite
def small_meshes(draw):
    n = draw(st.integers(3, 12))
    pts = draw(st.lists(st.tuples(coords, coords, coords), min_size=n, max_size=n))
    V = np.array(pts, dtype=np.float64)
    if draw(st.booleans()):  # coincident vertices
        V[draw(st.integers(0, n - 1))] = V[0]
    m = draw(st.integers(1, 20))
    F = draw(st.lists(st.tuples(*(st.integers(0, n - 1),) * 3), min_size=m, max_size=m))
    return V, np.array(F, dtype=np.int64)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(small_meshes())
def test_hypothesis_small_meshes_are_finite(mesh):
    check_sane(curvature.compute(mesh, cache=False))


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 3), st.floats(0.0, 0.2), st.integers(0, 2**31 - 1))
def test_hypothesis_noisy_spheres(sub, noise, seed):
    m = trimesh.creation.icosphere(sub + 1)
    rng = np.random.default_rng(seed)
    V = m.vertices * (1 + noise * rng.standard_normal((len(m.vertices), 1)))
    c = curvature.compute((V, m.faces), cache=False)
    check_sane(c, cameras=((0, 0, 5), tuple(rng.normal(size=3) * 4)))
    check_sane(c.smoothed(2))


# ---------------------------------------------------------------- refused input
@pytest.mark.parametrize("bad, words", [
    ((np.zeros((0, 3)), np.zeros((0, 3), int)), "no vertices"),
    ((np.eye(3), np.zeros((0, 3), int)), "no faces"),
    ((np.array([[0, 0, np.nan], [1, 0, 0], [0, 1, 0]]), [[0, 1, 2]]), "NaN"),
    ((np.array([[0, 0, np.inf], [1, 0, 0], [0, 1, 0]]), [[0, 1, 2]]), "NaN or infinite"),
    ((np.eye(3), [[0, 1, 3]]), "face indices"),
    ((np.eye(3), [[0, -1, 2]]), "face indices"),
    ((np.eye(3)[:, :2], [[0, 1, 2]]), "shape (n, 3)"),
    ((np.eye(3), [[0, 1, 2, 0]]), "shape (m, 3)"),
    ((np.eye(3), [[0, 1.5, 2]]), "integer"),
    ((np.eye(3), np.array([[True, False, True]])), "integer"),
    ((np.array([["a", "b", "c"]] * 3), [[0, 1, 2]]), "numbers"),
    ("not a mesh", ""),
    ((np.eye(3),), ""),
])
def test_bad_input_raises_mesh_error(bad, words):
    with pytest.raises(MeshError, match=None) as info:
        curvature.compute(bad, cache=False)
    assert words in str(info.value)
    assert isinstance(info.value, ValueError)


def test_integral_float_faces_accepted():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    c = curvature.compute((V, np.array([[0.0, 1.0, 2.0]])), cache=False)
    assert c.faces.dtype.kind == "i"


# ---------------------------------------------------------------- per-view special cases
def test_view_along_normal_gets_mean_and_zero_dwkr():
    m = trimesh.creation.icosphere(3)
    c = curvature.compute(m)
    i = int(np.argmax(m.vertices[:, 2]))
    cam = c.vertices[i] + 5 * c.normals[i]
    v = c.per_view(cam)
    assert v.sin2theta[i] <= 1e-12
    assert v.kr[i] == pytest.approx(c.mean[i])
    assert v.dwkr[i] == 0.0
    assert v.ndotv[i] == pytest.approx(1.0)


def test_camera_at_a_vertex():
    m = trimesh.creation.icosphere(2)
    c = curvature.compute(m)
    v = c.per_view(c.vertices[3])
    assert v.ndotv[3] == pytest.approx(1.0)
    assert np.all(np.isfinite(v.sc_test))


def test_silhouette_sc_test_is_finite_and_signed():
    V, F = grid(5, z=lambda x, y: 0.3 * x * x)
    c = curvature.compute((V, F), cache=False)
    # camera in the plane z = 0 far along -y: ndotv ~ 0 at the flat edge x = 0
    v = c.per_view((0.0, -1e9, 0.0))
    assert np.all(np.isfinite(v.sc_test))
    small = np.abs(v.ndotv) < NDOTV_EPS
    assert small.any()
    np.testing.assert_allclose(v.sc_test[small],
                               v.dwkr[small] / NDOTV_EPS - v.scthresh, rtol=1e-9, atol=1e-9)
    # away from the contour sc_test divides by n·v itself, keeping its sign (seen from below too)
    for eye in ((0.5, -1.0, 3.0), (0.5, -1.0, -3.0)):
        w = c.per_view(eye)
        big = np.abs(w.ndotv) > 1e-3
        assert big.sum() > 10 and (w.dwkr[big] != 0).any()
        np.testing.assert_allclose(w.sc_test[big], w.dwkr[big] / w.ndotv[big] - w.scthresh, rtol=1e-9,
                                   atol=1e-12)


def test_smoothing_weights_are_point_area_times_normal_agreement():
    """One step of f'(i) = [A_i f(i) + sum_j w_ij f(j)] / [A_i + sum_j w_ij], w_ij = A_j max(n_i.n_j, 0):
    a neighbour whose normal faces away (a fold) does not contribute."""
    from inkedu.curvature.smooth import ring_edges, scalar_smoother

    faces = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 1]])
    normals = np.array([[0, 0, 1.0], [0, 0, 1.0], [0.6, 0, 0.8], [0, 0, -1.0]])
    areas = np.array([1.0, 2.0, 3.0, 4.0])
    S = scalar_smoother(normals, areas, ring_edges(faces, 4)).toarray()
    w = np.array([1.0, 2.0 * 1.0, 3.0 * 0.8, 0.0])  # A_0 itself, then A_j max(n_0.n_j, 0)
    np.testing.assert_allclose(S[0], w / w.sum(), rtol=1e-12)
    np.testing.assert_allclose(S.sum(axis=1), 1.0, rtol=1e-12)


@pytest.mark.parametrize("cam", [(0, 0), (np.nan, 0, 1), "abc", (0, 0, np.inf)])
def test_bad_camera(cam):
    c = curvature.compute(trimesh.creation.icosphere(1))
    with pytest.raises(ParameterError):
        c.per_view(cam)


def test_per_view_smoothing_and_scale_free():
    m = trimesh.creation.icosphere(3)
    c = curvature.compute(m)
    v0 = c.per_view((0, 1, 6))
    v2 = c.per_view((0, 1, 6), smooth=2)
    assert np.all(np.isfinite(v2.dwkr)) and np.all(np.isfinite(v2.sc_test))
    assert np.std(v2.kr) <= np.std(v0.kr) + 1e-12
    np.testing.assert_allclose(v0.scale_free("kr"), v0.kr * c.length)
    np.testing.assert_allclose(v0.scale_free("dwkr"), v0.dwkr * c.length**2)
    with pytest.raises(ParameterError):
        v0.scale_free("nope")
    with pytest.raises(ParameterError):
        c.per_view((0, 1, 6), smooth=-1)


# ---------------------------------------------------------------- API behaviour
def test_immutable():
    c = curvature.compute(trimesh.creation.icosphere(1))
    with pytest.raises(dataclasses.FrozenInstanceError):
        c.k_max = np.zeros(3)
    with pytest.raises(ValueError):
        c.k_max[0] = 1.0
    with pytest.raises(ValueError):
        c.per_view((0, 0, 3)).kr[0] = 1.0


def test_result_does_not_alias_the_mesh():
    m = trimesh.creation.icosphere(2)
    V = np.array(m.vertices)
    c = curvature.compute((V, m.faces), cache=False)
    V[0] = 100.0
    assert np.abs(c.vertices[0]).max() < 2


def test_value_modes_and_scale_free():
    c = curvature.compute(trimesh.creation.icosphere(3, radius=2.0))
    R = c.length  # half the bounding-box diagonal, as the renderer scales
    assert R == pytest.approx(0.5 * np.linalg.norm(np.ptp(c.vertices, axis=0)))
    np.testing.assert_allclose(c.value("mean"), c.mean * R)
    np.testing.assert_allclose(c.value("gaussian"), c.gaussian * R**2)
    np.testing.assert_allclose(c.value("max"), c.k_max * R)
    np.testing.assert_allclose(c.value("min", scale_free=False), c.k_min)
    np.testing.assert_allclose(c.value("k_max"), c.value("max"))
    # scale-free: the same on a sphere of any radius
    c1 = curvature.compute(trimesh.creation.icosphere(3, radius=1.0))
    np.testing.assert_allclose(c1.value("mean"), c.value("mean"), rtol=1e-9)
    with pytest.raises(ParameterError):
        c.value("radial")
    with pytest.raises(ParameterError):
        c.scale_free("nope")


def test_smoothed():
    m = trimesh.creation.icosphere(3)
    rng = np.random.default_rng(0)
    V = m.vertices * (1 + 0.01 * rng.standard_normal((len(m.vertices), 1)))
    c = curvature.compute((V, m.faces), cache=False)
    s = c.smoothed(3)
    check_sane(s)
    assert np.std(s.mean) < 0.5 * np.std(c.mean)
    assert abs(np.mean(s.mean) - np.mean(c.mean)) < 0.05
    assert c.smoothed(0) is c
    # a perfect sphere stays a sphere
    cs = curvature.compute(trimesh.creation.icosphere(3)).smoothed(2)
    np.testing.assert_allclose(cs.mean, 1.0, atol=0.02)


def test_cache_hits_and_invalidation():
    curvature.clear_cache()
    m = trimesh.creation.icosphere(2)
    c1 = curvature.compute(m)
    assert curvature.compute(m) is c1                      # trimesh's own cache
    assert curvature.compute((m.vertices.copy(), m.faces.copy())) is c1  # content-hash LRU
    m.vertices[0] += 0.1                                   # trimesh drops its cache
    c2 = curvature.compute(m)
    assert c2 is not c1
    assert not np.allclose(c2.k_max, c1.k_max)
    assert curvature.compute(m, cache=False) is not c2


def test_cache_is_bounded():
    curvature.clear_cache()
    base = trimesh.creation.icosphere(1)
    for i in range(curvature.CACHE_SIZE + 5):
        curvature.compute((base.vertices * (1 + i), base.faces))
    assert len(curvature._CACHE) == curvature.CACHE_SIZE
    curvature.clear_cache()
    assert len(curvature._CACHE) == 0


def test_progress_bar_runs(capsys):
    c = curvature.compute(trimesh.creation.icosphere(2), cache=False, progress=True)
    check_sane(c)


def test_vertices_and_faces_as_given():
    m = trimesh.creation.icosphere(2)
    perm = np.random.default_rng(3).permutation(len(m.vertices))
    inv = np.argsort(perm)
    V2, F2 = m.vertices[perm], inv[m.faces]
    c, c2 = curvature.compute(m), curvature.compute((V2, F2))
    np.testing.assert_allclose(c2.k_max, c.k_max[perm], atol=1e-12)
    np.testing.assert_array_equal(c2.faces, F2)


# ---------------------------------------------------------------- kernels vs trimesh2's formulas
def _rot_coord_sys(old_u, old_v, new_norm):
    """trimesh2's rot_coord_sys, transcribed (one vector at a time).

    Its float32 test ``ndot <= -1`` is written as ``1 + ndot <= FLIP_EPS``.
    """
    from inkedu.curvature.tensor import FLIP_EPS

    new_u, new_v = old_u.copy(), old_v.copy()
    old_norm = np.cross(old_u, old_v)
    ndot = old_norm @ new_norm
    if 1.0 + ndot <= FLIP_EPS:
        return -new_u, -new_v
    perp_old = new_norm - ndot * old_norm
    dperp = (old_norm + new_norm) / (1 + ndot)
    new_u -= dperp * (new_u @ perp_old)
    new_v -= dperp * (new_v @ perp_old)
    return new_u, new_v


def test_corner_rotations_match_trimesh2_proj_curv():
    """Q from corner_rotations equals rot_coord_sys + the four dots of proj_curv."""
    from inkedu.curvature import frames as Fr
    from inkedu.curvature import tensor as T

    rng = np.random.default_rng(7)
    V = rng.normal(size=(40, 3))
    F = np.array([rng.choice(40, 3, replace=False) for _ in range(30)])
    N = rng.normal(size=(40, 3))
    N /= np.linalg.norm(N, axis=1)[:, None]
    # make some corners exactly flipped: vertex normal = -face normal
    e0 = V[F[:, 2]] - V[F[:, 1]]
    e1 = V[F[:, 0]] - V[F[:, 2]]
    fn = np.cross(e0, e1)
    fn /= np.linalg.norm(fn, axis=1)[:, None]
    N[F[:3, 0]] = -fn[:3]
    (ux, uy, uz), (vx, vy, vz) = Fr.tangent_frames(*N.T)
    fT = F.T.copy()
    E = Fr.face_edges(*Fr.corner_positions(*V.T.copy(), fT))
    ff = T.face_frames(*E)
    u1, v1, u2, v2, _, _ = T.corner_rotations(
        ff, *(a[fT] for a in N.T), ux[fT], uy[fT], uz[fT], (vx, vy, vz), fT)
    U = np.stack([ux, uy, uz], 1)
    W = np.stack([vx, vy, vz], 1)
    t = np.stack(ff.t, 1)
    b = np.stack(ff.b, 1)
    nflip = 0
    for f in range(len(F)):
        for j in range(3):
            vtx = F[f, j]
            ru, rv = _rot_coord_sys(U[vtx], W[vtx], np.cross(t[f], b[f]))
            nflip += np.allclose(N[vtx], -np.cross(t[f], b[f]))
            np.testing.assert_allclose(
                [u1[j, f], v1[j, f], u2[j, f], v2[j, f]],
                [ru @ t[f], ru @ b[f], rv @ t[f], rv @ b[f]], atol=1e-9)
    assert nflip >= 3


def test_face_fits_are_the_least_squares_solutions():
    """The tridiagonal LDL^T solves equal lstsq of the 6x3 (curvature) and 6x4 (dcurv) systems."""
    from inkedu.curvature import derivative as D
    from inkedu.curvature import frames as Fr
    from inkedu.curvature import tensor as T

    rng = np.random.default_rng(11)
    V = rng.normal(size=(30, 3))
    F = np.array([rng.choice(30, 3, replace=False) for _ in range(20)])
    fT = F.T.copy()
    ff = T.face_frames(*Fr.face_edges(*Fr.corner_positions(*V.T.copy(), fT)))
    nt, nb = rng.normal(size=(3, 20)), rng.normal(size=(3, 20))
    (e, f, g), ok = T.fit_face_curvature(ff, nt, nb)
    fc = tuple(rng.normal(size=(3, 20)) for _ in range(3))
    C, ok2 = D.fit_face_dcurv(ff, fc)
    assert ok.all() and ok2.all()
    prev, nxt = [2, 0, 1], [1, 2, 0]
    for i in range(20):
        A, y, A4, y4 = [], [], [], []
        for j in range(3):
            u, v = ff.u[j, i], ff.v[j, i]
            # II (u, v) = dn: rows [u v 0] . (e f g) = dn_t, [0 u v] . (e f g) = dn_b
            A += [[u, v, 0], [0, u, v]]
            y += [nt[prev[j], i] - nt[nxt[j], i], nb[prev[j], i] - nb[nxt[j], i]]
            d = [fc[k][prev[j], i] - fc[k][nxt[j], i] for k in range(3)]
            # C(e_j, ., .) = dII: rows for (k_tt, k_tb, k_bb)
            A4 += [[u, v, 0, 0], [0, u, v, 0], [0, 0, u, v]]
            y4 += d
        x = np.linalg.lstsq(np.array(A), np.array(y), rcond=None)[0]
        np.testing.assert_allclose([e[i], f[i], g[i]], x, rtol=1e-8, atol=1e-10)
        # trimesh2 weights the k_tb row twice (it appears in two tensor entries)
        W = np.diag([1, 2, 1] * 3) ** 0.5
        x4 = np.linalg.lstsq(W @ np.array(A4), W @ np.array(y4), rcond=None)[0]
        np.testing.assert_allclose([c[i] for c in C], x4, rtol=1e-8, atol=1e-10)


# ---------------------------------------------------------------- scale (issue 15)
@pytest.mark.parametrize("s", [1e-140, 1e-30, 1e30, 1e100, 1e150, 3e152])
def test_curvature_is_correct_at_extreme_scales(s):
    import warnings

    m = trimesh.creation.icosphere(3)
    ref = curvature.compute(m, cache=False)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no overflow warning, no silent zeros
        c = curvature.compute((m.vertices * s, m.faces), cache=False)
    check_sane(c, cameras=((0, 0, 10 * s), (3 * s, -4 * s, s)))
    np.testing.assert_allclose(c.k_max * s, ref.k_max, rtol=1e-9)     # k ∝ 1/s
    np.testing.assert_allclose(c.k_min * s, ref.k_min, rtol=1e-9)
    np.testing.assert_allclose(c.point_areas / s / s, ref.point_areas, rtol=1e-9)  # ∝ s²
    np.testing.assert_allclose(c.dcurv * s * s, ref.dcurv, rtol=1e-6, atol=1e-9)  # ∝ 1/s²
    assert c.feature_size / s == pytest.approx(ref.feature_size, rel=1e-12)        # ∝ s
    np.testing.assert_allclose(c.normals, ref.normals, atol=1e-12)


@pytest.mark.parametrize("s", [1e-160, 1e160, 1e300])
def test_curvature_refuses_sizes_a_float64_cannot_hold(s):
    m = trimesh.creation.icosphere(2)
    with pytest.raises(MeshError, match="scale the mesh|Scale the mesh"):
        curvature.compute((m.vertices * s, m.faces), cache=False)


def test_power_of_two_scaling_is_exact_for_ordinary_meshes():
    # an ordinary mesh computes at extent ~1: the result must be bit-for-bit the
    # same as the same mesh scaled by a power of two, scaled back
    m = trimesh.creation.icosphere(3)
    a = curvature.compute(m, cache=False)
    b = curvature.compute((m.vertices * 2.0**40, m.faces), cache=False)
    np.testing.assert_array_equal(b.k_max * 2.0**40, a.k_max)
    np.testing.assert_array_equal(b.dcurv * 2.0**80, a.dcurv)


def test_sliver_faces_never_give_negative_point_areas():
    V = np.zeros((7, 3))
    V[0] = [0, 6.97004093e-26, -8.19619472e-42]
    V[6] = [0, 0, 1]
    c = curvature.compute((V, np.array([[0, 1, 6]])), cache=False)
    assert np.all(c.point_areas >= 0)


def _reference_smoothing(c, iterations):
    """rtsc's 1-ring tensor smoothing written out plainly (all edges at once)."""
    from inkedu.curvature.derivative import project_dcurv, rotate_dcurv
    from inkedu.curvature.tensor import diagonalize

    f = c.faces
    a, b = np.r_[f[:, 0], f[:, 1], f[:, 2]], np.r_[f[:, 1], f[:, 2], f[:, 0]]
    e = {(min(i, j), max(i, j)) for i, j in zip(a.tolist(), b.tolist()) if i != j}
    lo, hi = np.array(sorted(e)).T
    dst, src = np.r_[lo, hi], np.r_[hi, lo]
    n, A, N = len(c), c.point_areas, c.normals
    X, Y, k1, k2, C = c.dir_max, c.dir_min, c.k_max, c.k_min, c.dcurv
    ndot = np.einsum("ij,ij->i", N[dst], N[src])
    w = A[src] * np.maximum(ndot, 0.0)
    wsum = A + np.bincount(dst, w, n)
    den = np.where(1.0 + ndot > 0, 1.0 + ndot, 1.0)
    for _ in range(iterations):
        d = lambda P, Q: np.einsum("ij,ij->i", P[dst], Q[src])  # noqa: E731
        nx_, ny_ = d(N, X) / den, d(N, Y) / den
        u1, v1 = d(X, X) - nx_ * d(X, N), d(X, Y) - ny_ * d(X, N)
        u2, v2 = d(Y, X) - nx_ * d(Y, N), d(Y, Y) - ny_ * d(Y, N)
        K1, K2 = k1[src], k2[src]
        ku = (A * k1 + np.bincount(dst, w * (K1 * u1 * u1 + K2 * v1 * v1), n)) / wsum
        kuv = np.bincount(dst, w * (K1 * u1 * u2 + K2 * v1 * v2), n) / wsum
        kv = (A * k2 + np.bincount(dst, w * (K1 * u2 * u2 + K2 * v2 * v2), n)) / wsum
        dc = project_dcurv(tuple(C[src].T), (u1, v1, u2, v2))
        cd = np.stack([(A * C[:, i] + np.bincount(dst, w * dc[i], n)) / wsum for i in range(4)], 1)
        k1, k2, cs, sn = diagonalize(ku, kuv, kv)
        X, Y = cs[:, None] * X + sn[:, None] * Y, cs[:, None] * Y - sn[:, None] * X
        C = rotate_dcurv(cd, cs, sn)
    return k1, k2, C


def test_blocked_smoothing_matches_the_plain_formula():
    import inkedu
    from inkedu.curvature import smooth

    c = curvature.compute(inkedu.data.load("rock"), cache=False)
    old = smooth.CHUNK
    try:
        smooth.CHUNK = 1000  # many blocks, so block edges are crossed
        s = c.smoothed(2)
    finally:
        smooth.CHUNK = old
    k1, k2, C = _reference_smoothing(c, 2)
    np.testing.assert_allclose(s.k_max, k1, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(s.k_min, k2, rtol=1e-10, atol=1e-10)
    scale = np.abs(C).max()
    np.testing.assert_allclose(s.dcurv[:, [0, 3]] ** 2, C[:, [0, 3]] ** 2, rtol=1e-6, atol=1e-9 * scale**2)
