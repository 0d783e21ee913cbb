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
