"""Bundled, generated meshes (inkedu.data, inkedu.shapes)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import inkedu
from inkedu import data, shapes
from inkedu.errors import MeshError
from inkedu.mesh import report

ROOT = Path(__file__).resolve().parents[1]


def test_names_and_sizes():
    names = data.names()
    for required in ("sphere", "torus", "ellipsoid", "rock", "mountain", "vase", "rock_150k"):
        assert required in names
    sizes = {n: len(data.load(n).faces) for n in names}
    assert min(sizes.values()) >= 5_000
    assert max(sizes.values()) <= 160_000
    assert 140_000 <= sizes["rock_150k"] <= 160_000
    total = sum(p.stat().st_size for p in (ROOT / "data").glob("*.ply"))
    assert total < 20e6


@pytest.mark.parametrize("name", data.names())
def test_bundled_meshes_are_clean_closed_or_reported(name):
    mesh = data.load(name)
    rep = report(mesh)
    assert np.isfinite(mesh.vertices).all()
    assert rep.degenerate_faces == 0 and rep.duplicate_faces == 0 and rep.nonmanifold_edges == 0
    assert mesh.is_winding_consistent
    if name == "mountain":
        assert rep.boundary_edges > 0  # an open height field, on purpose
        assert mesh.face_normals[:, 1].mean() > 0.5  # facing up
    else:
        assert rep.watertight and mesh.volume > 0, "closed meshes must be wound outward"


def test_files_match_their_generators():
    done = subprocess.run([sys.executable, str(ROOT / "data" / "make_meshes.py"), "--check"],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr


def test_generated_on_the_fly_when_file_is_missing(tmp_path, monkeypatch):
    from_file = data.load("torus")
    monkeypatch.setenv("INKEDU_DATA_DIR", str(tmp_path))
    generated = data.load("torus")
    assert generated is not from_file
    np.testing.assert_array_equal(generated.faces, from_file.faces)
    np.testing.assert_array_equal(generated.vertices, from_file.vertices)


def test_load_is_cached_and_named():
    assert data.load("rock") is data.load("rock")
    assert data.load("rock").metadata["name"] == "rock"


def test_unknown_name():
    with pytest.raises(MeshError, match="no bundled mesh called 'bunny'.*sphere"):
        data.load("bunny")


def test_analytic_meshes_lie_on_their_surfaces():
    s = data.load("sphere").vertices
    np.testing.assert_allclose(np.linalg.norm(s, axis=1), 1.0, atol=1e-6)
    e = data.load("ellipsoid").vertices
    np.testing.assert_allclose(((e / [3.0, 2.0, 1.0]) ** 2).sum(1), 1.0, atol=1e-5)
    t = data.load("torus").vertices
    rho = np.hypot(t[:, 0], t[:, 1])
    np.testing.assert_allclose((rho - 3.0) ** 2 + t[:, 2] ** 2, 1.0, atol=1e-5)


def test_exact_curvature_helpers():
    pts = np.array([[4.0, 0, 0], [2.0, 0, 0], [3.0, 0, 1.0]])
    kmax, kmin = shapes.torus_curvature(pts)
    np.testing.assert_allclose(kmax, [1.0, 1.0, 1.0])
    np.testing.assert_allclose(kmin, [0.25, -0.5, 0.0])  # cos v / (R + r cos v)
    mean, gauss = shapes.ellipsoid_curvature(np.array([[3.0, 0, 0]]))
    # at (a, 0, 0): principal curvatures a/b², a/c²
    np.testing.assert_allclose(gauss, [(3 / 4) * (3 / 1)])
    np.testing.assert_allclose(mean, [0.5 * (3 / 4 + 3 / 1)])


def test_noise_is_deterministic_and_seeded():
    p = np.random.default_rng(1).random((100, 3))
    a = shapes.spectral_noise(p, seed=5)
    np.testing.assert_array_equal(a, shapes.spectral_noise(p, seed=5))
    assert not np.allclose(a, shapes.spectral_noise(p, seed=6))
    assert np.isfinite(a).all() and 0.05 < a.std() < 2


def test_shared_mesh_path(shared):
    assert data.shared_mesh_path("koala_100k.obj").exists()
    assert data.shared_mesh_path("no_such.obj") is None
    assert inkedu.data.shared_dir() == shared
