"""inkedu.curvature against the trimesh2 2.12 / rtsc reference (``../shared/oracle``).

Every oracle file is checked on its own ``positions`` / ``faces``.  For each
field: RMS difference <= 1e-3 x the field's RMS and 99th-percentile
difference <= 1e-2 x the field's RMS (issue 3).

Two documented refinements, both needed because the reference ran in
float32:

* **Fields that vanish analytically.**  On the sphere the derivative tensor
  and ``D_w k_r`` are exactly 0, and on the torus seen along its axis so is
  ``D_w k_r``; the reference's values there are discretisation and float32
  noise (RMS 6e-6 to 6e-4, against curvatures of order 1), so "1e-3 of its
  RMS" would ask to reproduce rounding noise.  The derivative fields
  (``dcurv``, ``dwkr``, the SC numerator) are therefore compared against
  ``max(RMS(field), 1e-2 · RMS(k) / mean edge length)`` — the unit of a
  discrete curvature derivative.  That floor is 3 to 200 times below the
  field's RMS on every other file, so there the plain relative test holds.
* **Folded corners.**  Where a face is almost reversed relative to the
  normal of one of its vertices (``1 + n_v · n_f < 1e-3``), trimesh2's
  frame rotation divides by ``1 + n_v · n_f`` and the float32 result is
  rounding noise at the 1 % level (rounding just the reference's normals to
  float32 moves that vertex's ``k_min`` by 0.3 %).  Such vertices (for the
  derivative fields, their 1-ring) are left out of the RMS / p99
  statistics, must be fewer than 0.5 % of the mesh (one face of
  ``wingnut_6k``; no other file has any), and are reported and bounded
  separately.

Run with ``-s`` to print the measured ratios.
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import pytest

from inkedu import curvature
from inkedu.curvature.derivative import dcurv_cubic

SHARED = Path(__file__).resolve().parents[1].parent / "shared"
ORACLE = SHARED / "oracle"

pytestmark = pytest.mark.skipif(not SHARED.is_dir(), reason=f"{SHARED} is absent")

NAMES = sorted(p.stem for p in ORACLE.glob("*.npz")) if SHARED.is_dir() else ["absent"]

RMS_TOL = 1e-3
P99_TOL = 1e-2
FOLD_EPS = 1e-3
MAX_EXCLUDED_FRACTION = 0.005
EXCLUDED_BOUND = 0.2  # excluded vertices: |diff| <= 0.2 x scale


def test_oracle_folder_is_complete():
    expected = {
        "sphere_r2_10k", "torus_R3_r1_10k", "torus_R3_r1_10k_cam4_-3_8",
        "ellipsoid_321_10k", "spot_tri_5k", "blub_14k", "wingnut_6k",
        "hammer_60k", "nefertiti_lowres_70k", "koala_100k",
    }
    assert expected <= set(NAMES)


@functools.lru_cache(maxsize=2)
def _case(name):
    d = dict(np.load(ORACLE / f"{name}.npz"))
    P = d["positions"].astype(np.float64)
    F = d["faces"].astype(np.int64)
    curv = curvature.compute((P, F), cache=False)
    view = curv.per_view(d["camera"].astype(np.float64), sug_thresh=float(d["sug_thresh"]))
    # folded corners: face nearly reversed relative to a vertex normal
    e0 = P[F[:, 2]] - P[F[:, 1]]
    e1 = P[F[:, 0]] - P[F[:, 2]]
    nf = np.cross(e0, e1)
    nf /= np.maximum(np.linalg.norm(nf, axis=1), 1e-300)[:, None]
    ndot = np.einsum("fkj,fj->fk", curv.normals[F], nf)
    folded_faces = (1.0 + ndot < FOLD_EPS).any(axis=1)
    folded = np.zeros(len(P), dtype=bool)
    folded[F[folded_faces].ravel()] = True
    ring = np.zeros(len(P), dtype=bool)
    ring[F[folded[F].any(axis=1)].ravel()] = True
    return d, curv, view, folded, ring


def _derivative_floor(d):
    """1e-2 x RMS curvature / mean edge length (see the module docstring)."""
    P = d["positions"].astype(np.float64)
    F = d["faces"].astype(np.int64)
    h = float(np.mean(np.linalg.norm(P[F[:, 1]] - P[F[:, 0]], axis=1)))
    k = float(np.sqrt(np.mean(d["k1"].astype(float) ** 2 + d["k2"].astype(float) ** 2)))
    return 1e-2 * k / h


def _compare(name, field, ours, ref, keep, scale=None, report=None, bound_excluded=True):
    ours = np.asarray(ours, dtype=np.float64)
    ref = np.asarray(ref, dtype=np.float64)
    assert ours.shape == ref.shape, field
    assert np.all(np.isfinite(ours)), f"{name}/{field}: non-finite values"
    rms_ref = float(np.sqrt(np.mean(ref[keep] ** 2)))
    scale = rms_ref if scale is None else max(rms_ref, scale)
    assert scale > 0.0
    diff = np.abs(ours - ref)
    if diff.ndim > 1:
        diff = np.sqrt(np.mean(diff**2, axis=tuple(range(1, diff.ndim))))
    d = diff[keep]
    rms = float(np.sqrt(np.mean(d**2))) / scale
    p99 = float(np.percentile(d, 99)) / scale
    worst = float(d.max()) / scale
    excluded = float(diff[~keep].max()) / scale if (~keep).any() else 0.0
    line = (f"{name:32s} {field:12s} rms {rms:.2e}  p99 {p99:.2e}  max {worst:.2e}"
            + (f"  excluded({int((~keep).sum())}) max {excluded:.2e}" if (~keep).any() else ""))
    print(line)
    if report is not None:
        report.append(line)
    assert rms <= RMS_TOL, line
    assert p99 <= P99_TOL, line
    if bound_excluded:
        assert excluded <= EXCLUDED_BOUND, line


@pytest.mark.parametrize("name", NAMES)
def test_excluded_vertices_are_few(name):
    _, _, _, folded, ring = _case(name)
    assert ring.mean() <= MAX_EXCLUDED_FRACTION
    assert folded.sum() <= ring.sum()


@pytest.mark.parametrize("name", NAMES)
def test_curvatures(name):
    d, curv, _, folded, _ = _case(name)
    keep = ~folded
    k1 = d["k1"].astype(np.float64)
    k2 = d["k2"].astype(np.float64)
    _compare(name, "k_max", curv.k_max, np.maximum(k1, k2), keep)
    _compare(name, "k_min", curv.k_min, np.minimum(k1, k2), keep)
    _compare(name, "mean", curv.mean, 0.5 * (k1 + k2), keep)
    _compare(name, "gaussian", curv.gaussian, k1 * k2, keep)
    assert np.all(curv.k_max >= curv.k_min)


@pytest.mark.parametrize("name", NAMES)
def test_normals_and_point_areas(name):
    d, curv, _, _, _ = _case(name)
    keep = np.ones(len(curv), dtype=bool)
    _compare(name, "normals", curv.normals, d["normals"], keep)
    _compare(name, "point_areas", curv.point_areas, d["pointareas"], keep)
    np.testing.assert_allclose(np.linalg.norm(curv.normals, axis=1), 1.0, atol=1e-12)


@pytest.mark.parametrize("name", NAMES)
def test_feature_size(name):
    d, curv, _, _, _ = _case(name)
    ref = float(d["feature_size_rtsc"])
    print(f"{name:32s} feature_size {curv.feature_size:.7g} vs {ref:.7g}")
    assert curv.feature_size == pytest.approx(ref, rel=1e-5)


@pytest.mark.parametrize("name", NAMES)
def test_principal_directions(name):
    d, curv, _, folded, _ = _case(name)
    k1 = d["k1"].astype(np.float64)
    k2 = d["k2"].astype(np.float64)
    ref_max = np.where((k1 >= k2)[:, None], d["pdir1"], d["pdir2"]).astype(np.float64)
    # directions are meaningful where the principal curvatures are apart
    k_scale = float(np.sqrt(np.mean(k1**2 + k2**2)))
    sep = (np.abs(k1 - k2) > 0.05 * k_scale) & ~folded
    # the angle between the lines (sign-free), from |a x b| / |a| (arccos of a
    # float32 dot product near 1 would only measure rounding)
    sin = np.linalg.norm(np.cross(ref_max, curv.dir_max), axis=1) / np.linalg.norm(ref_max, axis=1)
    angle = np.arcsin(np.clip(sin, 0.0, 1.0))
    if sep.any():
        print(f"{name:32s} directions   {int(sep.sum())} vertices, angle p99 "
              f"{np.percentile(angle[sep], 99):.2e} max {angle[sep].max():.2e} rad")
        assert np.percentile(angle[sep], 99) <= 1e-5
        assert angle[sep].max() <= 1e-3
    # frame properties, everywhere
    n = curv.normals
    np.testing.assert_allclose(np.linalg.norm(curv.dir_max, axis=1), 1.0, atol=1e-9)
    np.testing.assert_allclose(np.einsum("ij,ij->i", curv.dir_max, n), 0.0, atol=1e-9)
    np.testing.assert_allclose(curv.dir_min, np.cross(n, curv.dir_max), atol=1e-9)


@pytest.mark.parametrize("name", NAMES)
def test_derivative_tensor_frame_independent(name):
    """C(x, x, x) for four fixed tangent directions (they determine the cubic)."""
    d, curv, _, _, ring = _case(name)
    p1 = d["pdir1"].astype(np.float64)
    p2 = d["pdir2"].astype(np.float64)
    oc = d["dcurv"].astype(np.float64)
    s = 2**-0.5
    ours, ref = [], []
    for a, b in [(1.0, 0.0), (0.0, 1.0), (s, s), (s, -s)]:
        x = a * p1 + b * p2
        ref.append(dcurv_cubic(oc, a, b))
        ours.append(dcurv_cubic(curv.dcurv, np.einsum("ij,ij->i", x, curv.dir_max),
                                np.einsum("ij,ij->i", x, curv.dir_min)))
    _compare(name, "dcurv", np.stack(ours, 1), np.stack(ref, 1), ~ring,
             scale=_derivative_floor(d))


@pytest.mark.parametrize("name", NAMES)
def test_per_view(name):
    d, curv, view, folded, ring = _case(name)
    floor = _derivative_floor(d)
    ndotv = d["ndotv"].astype(np.float64)
    _compare(name, "ndotv", view.ndotv, ndotv, np.ones(len(curv), dtype=bool))
    kr_keep = (1.0 - ndotv**2 > 0.01) & ~folded
    # kr is ill-conditioned where sin^2 theta <= 0.01: not bounded there (issue 3)
    _compare(name, "kr", view.kr, d["kr"], kr_keep, bound_excluded=False)
    _compare(name, "dwkr", view.dwkr, d["dwkr"], ~ring, scale=floor)
    sc_num = view.dwkr - view.scthresh * view.ndotv
    _compare(name, "sctest_num", sc_num, d["sctest_num"], ~ring, scale=floor)
    # our sc_test is the same test divided by ndotv
    ok = np.abs(view.ndotv) > 1e-3
    np.testing.assert_allclose(view.sc_test[ok], sc_num[ok] / view.ndotv[ok], rtol=1e-9, atol=1e-9)
    # sug_thresh / feature_size**2: twice the feature size's relative tolerance
    assert view.scthresh == pytest.approx(float(d["scthresh"]), rel=2.5e-5)
