"""The look, measured: ink, not noise (the metrics of bench/look.py on real scans)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

import inkedu

pytestmark = pytest.mark.gl

BENCH = Path(__file__).resolve().parents[1] / "bench"


@pytest.fixture(scope="module")
def look():
    sys.path.insert(0, str(BENCH))
    try:
        spec = importlib.util.spec_from_file_location("inkedu_bench_look", BENCH / "look.py")
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
    finally:
        sys.path.remove(str(BENCH))
    return mod


SIZE = 512


@pytest.mark.parametrize("name,az", [("spot_tri_5k.obj", 35), ("koala_100k.obj", 155),
                                     ("nefertiti_lowres_70k.obj", 35)])
def test_default_look_meets_the_goals(look, r, shared, name, az):
    mesh = inkedu.load_mesh(shared / "meshes" / name)
    cam = inkedu.orbit(mesh, az, 15)
    contour, _ = look.measure(r, mesh, "contour", cam)
    radial, _ = look.measure(r, mesh, "radial", cam)
    assert contour["contour"] >= 0.95
    assert radial["contour"] >= 0.95
    assert radial["speckle"] <= 0.05
    assert radial["sc2px"] >= 0.70
    assert radial["ink"] <= 0.5  # the rest of the surface is mostly paper


def test_metrics_detect_bad_looks(look, r, shared):
    """The metrics can fail: no contour stroke, raw noisy mapping, no pass 2."""
    mesh = inkedu.load_mesh(shared / "meshes" / "nefertiti_lowres_70k.obj")
    cam = inkedu.orbit(mesh, 35, 15)
    thin, _ = look.measure(r, mesh, "contour", cam, stroke_width=0.02, softness=0.0, min_stroke_px=0)
    assert thin["contour"] < 0.9
    noisy, _ = look.measure(r, mesh, "gaussian", cam, smooth=0, dead_zone=0.0, fade=0.0, percentile=30,
                            gain="auto")
    base, _ = look.measure(r, mesh, "gaussian", cam)
    assert noisy["speckle"] > base["speckle"]
    p1, _ = look.measure(r, mesh, "radial", cam, passes="pass1", min_stroke_px=0, stroke_width=0.05)
    assert p1["sc2px"] < 0.7
