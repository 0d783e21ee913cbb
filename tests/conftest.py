"""Shared fixtures: where the reference data lives, small meshes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import inkedu  # noqa: F401  (cheap: the GL backend is chosen when the first renderer is made)
from inkedu.data import shared_dir

ROOT = Path(__file__).resolve().parents[1]
SHARED = shared_dir()


@pytest.fixture(scope="session")
def shared():
    """The ``shared/`` folder beside the checkout; CI always has it."""
    if SHARED is None:
        pytest.skip("../shared (reference meshes and oracle data) is not beside this checkout")
    return SHARED


@pytest.fixture(scope="session")
def tetra():
    """A closed, outward-wound tetrahedron ``(vertices, faces)``."""
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    return v, f


# ---------------------------------------------------------------- renderers and meshes
@pytest.fixture(scope="session")
def renderers():
    """``renderers(width, height=None, antialias=False)``: one InkRenderer per size, opened once."""
    pool = {}

    def get(width, height=None, antialias=False):
        key = (int(width), int(width if height is None else height), bool(antialias))
        r = pool.get(key)
        if r is None or r.closed:
            r = pool[key] = inkedu.InkRenderer(*key)
        return r

    yield get
    for r in pool.values():
        r.close()


@pytest.fixture(scope="module")
def r(renderers, request):
    """A renderer of the test module's ``SIZE`` (pixels, square; 128 if the module has none)."""
    return renderers(getattr(request.module, "SIZE", 128))


@pytest.fixture(scope="session")
def bundled():
    """``bundled(name)``: a bundled mesh, loaded once per session."""
    cache = {}

    def get(name):
        if name not in cache:
            cache[name] = inkedu.data.load(name)
        return cache[name]

    return get


@pytest.fixture(scope="session")
def sphere(bundled):
    return bundled("sphere")


@pytest.fixture(scope="session")
def torus(bundled):
    return bundled("torus")


@pytest.fixture(scope="session")
def vase(bundled):
    """Bundled vase: grooves and bulges, concave and convex."""
    return bundled("vase")


@pytest.fixture(scope="session")
def rock(bundled):
    return bundled("rock")
