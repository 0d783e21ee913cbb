"""The per-view terms computed in the vertex shader give the NumPy path's picture.

GPU path: n·v, k_r, D_w k_r and sc_test evaluated per vertex in ink.vert from
attributes uploaded once. CPU path: the same quantities from the curvature
module's ``per_view`` (NumPy), uploaded every frame. Same image: at most one
grey level apart on at least 99 % of the pixels.
"""

from __future__ import annotations

import numpy as np
import pytest

import inkedu

pytestmark = pytest.mark.gl

SIZE = 256


def _agree(a, b):
    d = np.abs(a.astype(int) - b.astype(int)).max(axis=2)
    return float((d <= 1).mean())


def _check(r, mesh, cams, mode, **style):
    for cam in cams:
        gpu = r.render(mesh, mode=mode, camera=cam, per_view="gpu", **style)
        cpu = r.render(mesh, mode=mode, camera=cam, per_view="cpu", **style)
        frac = _agree(gpu, cpu)
        assert frac >= 0.99, f"{mode} {style}: only {100 * frac:.2f}% of pixels agree"
        assert (gpu < 128).any()


CASES = [
    ("radial", {}),
    ("radial", {"smooth": 0}),
    ("radial", {"suggestive": True, "smooth": 0}),
    ("radial", {"passes": "pass2", "smooth": 2}),
    ("mean", {}),
    ("gaussian", {}),
    ("contour", {}),
    ("toon", {"filter": "linear"}),
]


@pytest.mark.parametrize("mode,style", CASES)
def test_gpu_and_cpu_per_view_agree_on_a_real_mesh(r, shared, mode, style):
    mesh = inkedu.load_mesh(shared / "meshes" / "spot_tri_5k.obj")
    cams = [inkedu.orbit(mesh, 35, 15), inkedu.orbit(mesh, 200, -20)]
    _check(r, mesh, cams, mode, **style)


@pytest.mark.parametrize("mode,style", CASES[:3])
def test_gpu_and_cpu_per_view_agree_on_a_bundled_mesh(r, mode, style):
    mesh = inkedu.data.load("vase")
    _check(r, mesh, [inkedu.orbit(mesh, 0, 30)], mode, **style)


def test_gpu_matches_the_oracle_fields(r, shared):
    """With trimesh2's own curvature (the oracle) both paths still agree, and
    the radial picture differs from the contour one (pass 2 does something)."""
    import trimesh

    from inkedu.curvature import Curvature

    fields = Curvature.from_trimesh2(shared / "oracle" / "koala_100k.npz")
    mesh = trimesh.Trimesh(fields.vertices, fields.faces, process=False)
    cam = inkedu.orbit(mesh, 30, 15)
    gpu = r.render(mesh, mode="radial", camera=cam, curvature=fields, smooth=0, suggestive=True)
    cpu = r.render(mesh, mode="radial", camera=cam, curvature=fields, smooth=0, suggestive=True,
                   per_view="cpu")
    assert _agree(gpu, cpu) >= 0.99
    contour = r.render(mesh, mode="contour", camera=cam, curvature=fields)
    assert (np.abs(gpu.astype(int) - contour).max(axis=2) > 40).sum() > 200
