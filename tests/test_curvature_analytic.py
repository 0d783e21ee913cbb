"""inkedu.curvature against exact values on the sphere, torus and ellipsoid.

The meshes are generated here: the same lat-long grids (and vertex order)
as the oracle's ``sphere_r2_10k``, ``torus_R3_r1_10k`` and
``ellipsoid_321_10k``, with positions rounded to float32 as there, so the
accuracy the oracle README reports for the reference method applies:

* sphere (R = 2): k1, k2 within 4e-6 of 1/R — k1 being the larger
  magnitude, as the README orders them; the reference's own k2 is off by
  up to 5.2e-6, which bounds the other one;
* torus (R = 3, r = 1): both within 2e-3;
* ellipsoid (3, 2, 1): k1 RMS error 1.4e-2, max 9e-2 (README rounding: we
  allow 1.45e-2 and 9.5e-2); ``D_w k_r`` RMS error 0.14.

Exact values come from the implicit equation ``f(x) = 0`` (outward normal
``∇f/|∇f|``): the shape operator is ``P ∇²f P / |∇f|`` with ``P = I − n nᵀ``
and the normal curvature along a unit tangent ``t`` is ``tᵀ ∇²f t / |∇f|``.
The exact ``D_w k_r`` is a central finite difference of the exact radial
curvature along the (unnormalised) ``w``, with the camera fixed, on points
projected back onto the surface.
"""

from __future__ import annotations

import numpy as np
import pytest

from inkedu import curvature, shapes


# ---------------------------------------------------------------- meshes
def latlong_ellipsoid(a, b, c, nlon=100, nlat=50):
    """Rings ``i = 1 .. nlat-1`` of ``nlon`` vertices, then the two poles."""
    th = np.pi * np.arange(1, nlat) / nlat
    ph = 2 * np.pi * np.arange(nlon) / nlon
    T, Ph = np.meshgrid(th, ph, indexing="ij")
    V = np.stack([a * np.sin(T) * np.cos(Ph), b * np.sin(T) * np.sin(Ph), c * np.cos(T)],
                 -1).reshape(-1, 3)
    V = np.vstack([V, [0, 0, c], [0, 0, -c]])
    n, N = nlon, (nlat - 1) * nlon
    i, j = np.meshgrid(np.arange(nlat - 2), np.arange(nlon), indexing="ij")
    v00 = i * n + j
    v01 = i * n + (j + 1) % n
    v10, v11 = v00 + n, v01 + n
    quads = np.concatenate([np.stack([v00, v10, v11], -1).reshape(-1, 3),
                            np.stack([v00, v11, v01], -1).reshape(-1, 3)])
    jj = np.arange(nlon)
    caps = np.concatenate([np.stack([np.full(n, N), jj, (jj + 1) % n], -1),
                           np.stack([np.full(n, N + 1), N - n + (jj + 1) % n, N - n + jj], -1)])
    return V.astype(np.float32).astype(np.float64), np.concatenate([caps, quads])


def torus_grid(R, r, nu=100, nv=50):
    """The oracle's torus grid: ``inkedu.shapes.torus``, positions rounded to float32."""
    V, F = shapes.torus(R=R, r=r, n_major=nu, n_minor=nv)
    return V.astype(np.float32).astype(np.float64), F


# ---------------------------------------------------------------- exact geometry
class Ellipsoid:
    def __init__(self, a, b, c):
        self.d = np.array([a, b, c], float) ** 2

    def f(self, p):
        return (p**2 / self.d).sum(-1) - 1

    def grad(self, p):
        return 2 * p / self.d

    def hess(self, p):
        return np.broadcast_to(np.diag(2 / self.d), p.shape[:-1] + (3, 3))


class Torus:
    def __init__(self, R, r):
        self.R, self.r = R, r

    def f(self, p):
        q = np.hypot(p[..., 0], p[..., 1])
        return (q - self.R) ** 2 + p[..., 2] ** 2 - self.r**2

    def grad(self, p):
        x, y, z = p[..., 0], p[..., 1], p[..., 2]
        q = np.hypot(x, y)
        g = 2 * (q - self.R) / q
        return np.stack([g * x, g * y, 2 * z], -1)

    def hess(self, p):
        x, y = p[..., 0], p[..., 1]
        q = np.hypot(x, y)
        a = (q - self.R) / q**3
        H = np.zeros(p.shape[:-1] + (3, 3))
        H[..., 0, 0] = 2 * (x * x / q**2 + a * y * y)
        H[..., 1, 1] = 2 * (y * y / q**2 + a * x * x)
        H[..., 0, 1] = H[..., 1, 0] = 2 * (x * y / q**2 - a * x * y)
        H[..., 2, 2] = 2
        return H


def project(surf, p, iterations=6):
    for _ in range(iterations):
        g = surf.grad(p)
        p = p - (surf.f(p) / (g * g).sum(-1))[..., None] * g
    return p


def shape_operator(surf, p):
    g = surf.grad(p)
    ln = np.linalg.norm(g, axis=-1)
    n = g / ln[..., None]
    P = np.eye(3) - n[..., :, None] * n[..., None, :]
    return n, P @ surf.hess(p) @ P / ln[..., None, None]


def principal(surf, p):
    _, S = shape_operator(surf, p)
    tr = np.trace(S, axis1=-2, axis2=-1)
    m2 = 0.5 * (tr**2 - np.trace(S @ S, axis1=-2, axis2=-1))
    disc = np.sqrt(np.maximum((tr / 2) ** 2 - m2, 0))
    return tr / 2 + disc, tr / 2 - disc


def radial(surf, p, cam):
    n, S = shape_operator(surf, p)
    v = cam - p
    v /= np.linalg.norm(v, axis=-1, keepdims=True)
    w = v - (v * n).sum(-1, keepdims=True) * n
    lw = np.linalg.norm(w, axis=-1, keepdims=True)
    wh = w / np.where(lw > 0, lw, 1.0)
    return np.einsum("...i,...ij,...j->...", wh, S, wh), w


def dwkr_exact(surf, p, cam, h=1e-4):
    _, w = radial(surf, p, cam)
    kp, _ = radial(surf, project(surf, p + h * w), cam)
    km, _ = radial(surf, project(surf, p - h * w), cam)
    return (kp - km) / (2 * h)


def _rms(x):
    return float(np.sqrt(np.mean(np.square(x))))


# ---------------------------------------------------------------- tests
def test_sphere():
    V, F = latlong_ellipsoid(2, 2, 2)
    c = curvature.compute((V, F), cache=False)
    big = np.where(np.abs(c.k_max) >= np.abs(c.k_min), c.k_max, c.k_min)
    small = np.where(np.abs(c.k_max) >= np.abs(c.k_min), c.k_min, c.k_max)
    err_big, err_small = np.abs(big - 0.5).max(), np.abs(small - 0.5).max()
    print(f"sphere: |k1 - 1/R| max {err_big:.2e}, |k2 - 1/R| max {err_small:.2e}")
    assert err_big <= 4e-6
    assert err_small <= 5.5e-6
    assert np.abs(c.mean - 0.5).max() <= 5e-6
    assert np.abs(c.gaussian - 0.25).max() <= 5e-6
    n_exact = V / np.linalg.norm(V, axis=1)[:, None]
    assert np.abs(c.normals - n_exact).max() <= 1e-6
    assert abs(c.point_areas.sum() - 4 * np.pi * 4) / (16 * np.pi) < 2e-3  # polyhedral area
    # the derivative tensor vanishes (to discretisation level: 1/R^2 = 0.25)
    assert np.abs(c.dcurv).max() <= 2e-3 * 0.25
    view = c.per_view([0.0, 0.0, 10.0])
    assert np.abs(view.kr - 0.5).max() <= 5e-6
    assert np.abs(view.dwkr).max() <= 2e-3 * 0.25
    assert c.feature_size == pytest.approx(0.01 / 0.5, rel=1e-4)


def test_torus_curvatures():
    surf = Torus(3.0, 1.0)
    V, F = torus_grid(3.0, 1.0)
    c = curvature.compute((V, F), cache=False)
    k1, k2 = principal(surf, project(surf, V))
    e1, e2 = np.abs(c.k_max - k1).max(), np.abs(c.k_min - k2).max()
    print(f"torus: |k_max err| max {e1:.2e}, |k_min err| max {e2:.2e}")
    assert e1 <= 2e-3 and e2 <= 2e-3
    # directions: dir_max follows the tube (meridian), perpendicular to z x p
    around = np.cross([0.0, 0.0, 1.0], V)
    around /= np.linalg.norm(around, axis=1)[:, None]
    assert np.abs(np.einsum("ij,ij->i", c.dir_max, around)).max() < 1e-3


@pytest.mark.parametrize("cam", [(4.0, -3.0, 8.0), (10.0, 2.0, 1.0)])
def test_torus_radial_and_derivative(cam):
    surf = Torus(3.0, 1.0)
    cam = np.array(cam)
    V, F = torus_grid(3.0, 1.0)
    c = curvature.compute((V, F))
    view = c.per_view(cam)
    p = project(surf, V)
    kr, w = radial(surf, p, cam)
    s2 = (w * w).sum(-1)
    # kr's direction error grows like 1/sin(theta): 2e-3 (the k bound) plus the direction error
    assert np.abs(view.kr - kr)[s2 > 0.1].max() <= 2.5e-3
    assert np.abs(view.kr - kr)[s2 > 0.01].max() <= 5e-3
    ok = s2 > 1e-6
    exact = dwkr_exact(surf, p[ok], cam)
    err = _rms(view.dwkr[ok] - exact)
    corr = np.corrcoef(view.dwkr[ok], exact)[0, 1]
    print(f"torus cam {cam}: dwkr RMS err {err:.2e} (field RMS {_rms(exact):.2e}), corr {corr:.6f}")
    assert err <= 1e-2 * _rms(exact)
    assert corr > 0.9999


def test_ellipsoid():
    surf = Ellipsoid(3.0, 2.0, 1.0)
    cam = np.array([0.0, 0.0, 10.0])
    V, F = latlong_ellipsoid(3, 2, 1)
    c = curvature.compute((V, F), cache=False)
    p = project(surf, V)
    k1, k2 = principal(surf, p)
    big = np.where(np.abs(k1) >= np.abs(k2), k1, k2)
    ours = np.where(np.abs(c.k_max) >= np.abs(c.k_min), c.k_max, c.k_min)
    rms, mx = _rms(ours - big), np.abs(ours - big).max()
    print(f"ellipsoid: k1 RMS err {rms:.3e}, max {mx:.3e}")
    assert rms <= 1.45e-2
    assert mx <= 9.5e-2
    assert np.all(c.k_min > 0)  # convex
    view = c.per_view(cam)
    _, w = radial(surf, p, cam)
    ok = (w * w).sum(-1) > 1e-6
    exact = dwkr_exact(surf, p[ok], cam)
    err = _rms(view.dwkr[ok] - exact)
    corr = np.corrcoef(view.dwkr[ok], exact)[0, 1]
    print(f"ellipsoid: dwkr RMS err {err:.3f} (field RMS {_rms(exact):.3f}), corr {corr:.5f}")
    assert err <= 0.14
    assert corr > 0.99


def test_scale_and_rotation_covariance():
    """Scaling by s divides curvature by s; a rigid motion changes nothing."""
    V, F = torus_grid(3.0, 1.0, 60, 30)
    c = curvature.compute((V, F), cache=False)
    rng = np.random.default_rng(1)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    if np.linalg.det(Q) < 0:
        Q[:, 0] *= -1
    s = 2.5
    c2 = curvature.compute((s * V @ Q.T + [1.0, -2.0, 3.0], F), cache=False)
    np.testing.assert_allclose(c2.k_max, c.k_max / s, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(c2.k_min, c.k_min / s, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(c2.normals, c.normals @ Q.T, atol=1e-9)
    assert c2.feature_size == pytest.approx(s * c.feature_size, rel=1e-9)
    # scale-free values: the same after scaling and moving (R is half the axis-aligned
    # box diagonal, so a rotation may change it; the automatic gain does not care)
    c3 = curvature.compute((s * V + [1.0, -2.0, 3.0], F), cache=False)
    np.testing.assert_allclose(c3.scale_free("mean"), c.scale_free("mean"), rtol=1e-9, atol=1e-12)
    # the derivative tensor in a frame-independent form: C(x,x,x), x = dir_max
    np.testing.assert_allclose(np.abs(c2.dcurv[:, 0]), np.abs(c.dcurv[:, 0]) / s**2,
                               rtol=1e-6, atol=1e-9)
