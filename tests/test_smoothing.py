"""rtsc's Gaussian curvature smoothing (InkStyle.smooth_radius) beside the 1-ring form."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

import inkedu
from inkedu.curvature import Curvature, compute
from inkedu.curvature.smooth import GAUSSIAN_REACH, gaussian_weight
from inkedu.errors import ParameterError


def test_gaussian_weight_is_rtscs_polynomial():
    d2 = np.array([0.0, 1.0, 4.0, 6.2, 6.25, 9.0])
    w = gaussian_weight(d2)
    np.testing.assert_allclose(w[:4], 1.0 - d2[:4] * (0.32 - d2[:4] * 0.0256))
    assert w[0] == 1.0 and w[4] == 0.0 and w[5] == 0.0
    assert np.all(np.diff(w) <= 0) and np.all(w >= 0)
    np.testing.assert_allclose(w[:4], (1.0 - 0.16 * d2[:4]) ** 2)  # a smooth bump, 0 with zero slope at 2.5 σ


def _noisy_sphere(seed=0, subdivisions=4):
    m = trimesh.creation.icosphere(subdivisions=subdivisions, radius=2.0)
    n = np.asarray(m.vertex_normals)
    e1 = np.cross(n, [0.3, 0.5, 0.8])
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    rng = np.random.default_rng(seed)
    k = 0.5 + 0.2 * rng.normal(size=len(n))
    return m, Curvature.from_arrays(m.vertices, m.faces, n, k + 0.05, k - 0.05, e1,
                                    rng.normal(size=(len(n), 4)), 0.1)


def test_a_uniform_field_is_unchanged_and_noise_is_calmed_more_than_by_one_ring():
    sphere = compute(trimesh.creation.icosphere(4, radius=2.0))
    g = sphere.diffused(0.3)
    np.testing.assert_allclose(g.k_max, sphere.k_max, rtol=1e-3)
    np.testing.assert_allclose(g.mean, sphere.mean, rtol=1e-3)
    m, c = _noisy_sphere()
    edge = float(np.mean(np.linalg.norm(np.diff(m.vertices[m.edges_unique], axis=1)[:, 0], axis=1)))
    ring = c.smoothed(1)
    wide = c.diffused(2.0 * edge)
    assert wide.mean.std() < 0.5 * ring.mean.std() < c.mean.std()
    assert wide.mean.mean() == pytest.approx(c.mean.mean(), rel=0.02)
    assert np.all(wide.k_max >= wide.k_min)
    np.testing.assert_allclose(wide.dir_min, np.cross(wide.normals, wide.dir_max), atol=1e-9)
    assert np.abs(wide.dcurv).mean() < np.abs(ring.dcurv).mean()
    assert c.diffused(2.0 * edge) is wide  # cached
    # a radius below the shortest edge reaches no neighbour: nothing changes
    tiny = c.diffused(0.01 * edge / GAUSSIAN_REACH)
    np.testing.assert_allclose(tiny.k_max, c.k_max, atol=1e-12)
    assert c.diffused(0.0) is c
    for bad in (-1.0, float("nan"), "wide"):
        with pytest.raises(ParameterError):
            c.diffused(bad)


def test_gaussian_smoothing_is_frame_independent_and_deterministic():
    m, c = _noisy_sphere(2, subdivisions=3)
    g = Curvature.from_arrays(m.vertices, m.faces, c.normals, c.k_max, c.k_min, -c.dir_max, -c.dcurv,
                              c.feature_size, point_areas=c.point_areas, dir_min=-c.dir_min)
    a, b = c.diffused(0.4), g.diffused(0.4)
    np.testing.assert_allclose(a.k_max, b.k_max, atol=1e-9)
    cam = np.array([3.0, 4.0, 5.0])
    np.testing.assert_allclose(a.per_view(cam).dwkr, b.per_view(cam).dwkr, atol=1e-9)
    again = Curvature.from_arrays(m.vertices, m.faces, c.normals, c.k_max, c.k_min, c.dir_max, c.dcurv,
                                  c.feature_size, point_areas=c.point_areas).diffused(0.4)
    np.testing.assert_array_equal(again.k_max, a.k_max)
    np.testing.assert_array_equal(again.dcurv, a.dcurv)


def test_for_style_applies_the_gaussian_then_the_rings():
    from inkedu import InkStyle

    m, c = _noisy_sphere(3, subdivisions=3)
    st = InkStyle(smooth_radius=2.0, smooth=1)
    got = c.for_style(st)
    want = c.diffused(2.0 * c.feature_size).smoothed(1)
    np.testing.assert_array_equal(got.k_max, want.k_max)
    assert c.for_style(InkStyle(smooth=0)) is c
    assert InkStyle.field_info("smooth_radius").origin.startswith("rtsc")


@pytest.mark.gl
def test_smooth_radius_calms_a_scans_radial_strokes(r, shared):
    mesh = inkedu.load_mesh(shared / "meshes" / "nefertiti_lowres_70k.obj")
    cam = inkedu.orbit(mesh, 30, 10)
    raw = r.render(mesh, "radial", cam, smooth=0)
    calm = r.render(mesh, "radial", cam, smooth=0, smooth_radius=1.0)
    assert not np.array_equal(raw, calm)
    from scipy import ndimage

    def blobs(img):
        lab, n = ndimage.label(img.mean(axis=2) < 128)
        return n

    assert blobs(calm) < blobs(raw), "fewer separate specks of ink"
    np.testing.assert_array_equal(raw, r.render(mesh, "radial", cam, smooth=0))  # cached entries differ
