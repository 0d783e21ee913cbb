"""Shared helpers of the benchmarks: where the meshes are, how frames are timed."""

from __future__ import annotations

import os
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import inkedu  # noqa: E402  (chooses the GL backend before OpenGL loads)
from inkedu.data import shared_dir  # noqa: E402  (``../shared`` beside the checkout, or None)


def shared_mesh(name: str):
    """Load ``../shared/meshes/NAME`` with inkedu.load_mesh, or None if absent."""
    d = shared_dir()
    if d is None or not (d / "meshes" / name).exists():
        return None
    return inkedu.load_mesh(d / "meshes" / name)


def load_average() -> str:
    try:
        a = os.getloadavg()
        return f"{a[0]:.2f} {a[1]:.2f} {a[2]:.2f}"
    except OSError:  # pragma: no cover
        return "n/a"


def median(xs):
    return statistics.median(xs) if xs else float("nan")


def timed(fn):
    t = time.perf_counter()
    out = fn()
    return (time.perf_counter() - t) * 1000.0, out
