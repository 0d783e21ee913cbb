"""Benchmark: inkedu.curvature.compute against libigl and trimesh, in one run.

Usage::

    .venv/bin/python bench/curvature.py            # full run (a few minutes)
    .venv/bin/python bench/curvature.py --quick    # small repeat counts

Meshes: ``../shared/meshes/koala_100k.obj`` (if present; as the oracle
prepares it: coincident vertices merged, unreferenced ones dropped) and two
generated bumpy tori of 500 000 and 1 000 000 faces (a lat-long torus grid
displaced along its normals by a sum of sinusoids; generated here, never
stored).

Timed, each the median of several runs on the same machine:

* ``inkedu``: ``curvature.compute(mesh, cache=False)`` — normals, point
  areas, curvatures, principal directions *and* the derivative tensor, plus
  the feature size;
* ``igl``: ``igl.principal_curvature(V, F)`` (libigl from PyPI; computes
  less: no derivative tensor);
* ``trimesh``: ``trimesh.curvature.discrete_mean_curvature_measure(mesh,
  vertices, radius)`` with ``radius = 2 × mean edge length`` (mean curvature
  measure only).  It is slow (a ball query per point), so on meshes above
  100K faces it runs on a fixed subsample of 20 000 vertices and the time is
  scaled to all vertices (marked ``*``); its face-adjacency R-tree build is
  included.

Peak memory of ``compute`` at 1M faces: NumPy's peak traced allocation
(tracemalloc) and the peak RSS of a fresh process that only builds the mesh
and runs ``compute``.

Targets (2 cores): 100K faces <= 0.2 s and >= 5x faster than igl; 1M faces
<= 3 s and <= 2 GB peak.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from inkedu import curvature  # noqa: E402
from inkedu.data import shared_dir  # noqa: E402
from inkedu.shapes import uv_grid_faces  # noqa: E402

SHARED = shared_dir() or ROOT.parent / "shared"
KOALA = SHARED / "meshes" / "koala_100k.obj"
TRIMESH_SUBSAMPLE = 20_000


# ---------------------------------------------------------------- meshes
def bumpy_torus(n_faces, R=3.0, r=1.0, amp=0.05):
    """A closed torus grid with ~``n_faces`` faces, displaced along its normals."""
    nv = int(round(np.sqrt(n_faces / 4.0)))
    nu = int(round(n_faces / (2 * nv)))
    u = 2 * np.pi * np.arange(nu) / nu
    v = 2 * np.pi * np.arange(nv) / nv
    U, W = np.meshgrid(u, v, indexing="ij")
    disp = amp * (np.sin(7 * U) * np.cos(5 * W) + 0.5 * np.sin(23 * U + 3 * W)
                  + 0.25 * np.cos(61 * U - 17 * W))
    rr = r + disp
    V = np.stack([(R + rr * np.cos(W)) * np.cos(U), (R + rr * np.cos(W)) * np.sin(U),
                  rr * np.sin(W)], -1).reshape(-1, 3)
    F = uv_grid_faces(nu, nv, wrap_u=True, wrap_v=True)
    return V, F


def load_koala():
    import trimesh

    m = trimesh.load(KOALA, process=False, force="mesh")
    m.merge_vertices(merge_tex=True, merge_norm=True)
    m.remove_unreferenced_vertices()
    return np.asarray(m.vertices, dtype=np.float64), np.asarray(m.faces, dtype=np.int64)


# ---------------------------------------------------------------- timing
def median_time(fn, repeat):
    ts = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return statistics.median(ts)


def time_inkedu(V, F, repeat):
    curvature.compute((V, F), cache=False, progress=False)  # warm-up
    return median_time(lambda: curvature.compute((V, F), cache=False, progress=False), repeat)


def time_igl(V, F, repeat):
    try:
        import igl
    except ImportError:
        return None
    Vc = np.ascontiguousarray(V, dtype=np.float64)
    Fc = np.ascontiguousarray(F, dtype=np.int64)
    return median_time(lambda: igl.principal_curvature(Vc, Fc), repeat)


def time_trimesh(V, F, repeat, subsample):
    try:
        import rtree  # noqa: F401  (trimesh's ball query needs it)
        import trimesh
    except ImportError:
        return None, False
    h = float(np.mean(np.linalg.norm(V[F[:, 1]] - V[F[:, 0]], axis=1)))
    rng = np.random.default_rng(0)
    pts = V if subsample is None or len(V) <= subsample else V[
        rng.choice(len(V), subsample, replace=False)]
    scale = len(V) / len(pts)

    # the face-adjacency R-tree is built once per mesh (not scaled); the ball
    # queries are timed on `pts` and scaled to all vertices
    def build():
        mesh = trimesh.Trimesh(V, F, process=False)
        t = time.perf_counter()
        _ = mesh.face_adjacency_tree
        return mesh, time.perf_counter() - t

    mesh, t_tree = build()
    t_query = median_time(
        lambda: trimesh.curvature.discrete_mean_curvature_measure(mesh, pts, 2.0 * h), repeat)
    return t_tree + t_query * scale, scale > 1.0


def peak_memory(V, F):
    tracemalloc.start()
    curvature.compute((V, F), cache=False, progress=False)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return peak


def peak_rss_fresh(n_faces):
    """Peak RSS (bytes) of a fresh process: build the mesh, compute once."""
    here = str(Path(__file__).resolve().parent)
    code = (
        f"import sys; sys.path.insert(0, {str(ROOT)!r}); sys.path.insert(0, {here!r})\n"
        "def hwm():\n"
        "    for line in open('/proc/self/status'):\n"
        "        if line.startswith('VmHWM:'):\n"
        "            return int(line.split()[1]) * 1024\n"
        "import curvature as b\n"
        "from inkedu import curvature\n"
        f"V, F = b.bumpy_torus({int(n_faces)})\n"
        "r0 = hwm()\n"
        "curvature.compute((V, F), cache=False, progress=False)\n"
        "print(r0, hwm())\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env={**os.environ, "PYTHONPATH": str(ROOT)})
    if out.returncode != 0 or not out.stdout.strip():
        return None, None
    before, after = (int(x) for x in out.stdout.split())
    return before, after


# ---------------------------------------------------------------- main
def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats, skip slow peers")
    ap.add_argument("--repeat", type=int, default=None, help="runs per median for inkedu")
    args = ap.parse_args(argv)
    rep = args.repeat or (3 if args.quick else 7)
    peer_rep_small = 1 if args.quick else 3
    cases = []
    if KOALA.exists():
        cases.append(("koala_100k", load_koala))
    else:
        print(f"({KOALA} not found: skipping the koala)")
    cases.append(("bumpy_torus_500k", lambda: bumpy_torus(500_000)))
    cases.append(("bumpy_torus_1M", lambda: bumpy_torus(1_000_000)))

    print(f"inkedu.curvature benchmark  (python {sys.version.split()[0]}, numpy {np.__version__}, "
          f"{os.cpu_count()} CPUs)")
    rows = []
    t_view = None
    for name, make in cases:
        V, F = make()
        small = len(F) <= 150_000
        t_ink = time_inkedu(V, F, rep)
        t_igl = time_igl(V, F, peer_rep_small if small else 1)
        if args.quick and not small:
            t_tri, extrap = time_trimesh(V, F, 1, 5_000)
        else:
            t_tri, extrap = time_trimesh(V, F, 1, None if small else TRIMESH_SUBSAMPLE)
        rows.append((name, len(V), len(F), t_ink, t_igl, t_tri, extrap))
        if name == "koala_100k":
            c = curvature.compute((V, F))
            cam = V.mean(0) + 3 * np.linalg.norm(V - V.mean(0), axis=1).max() * np.array(
                [0.3, 0.4, 0.866])
            c.per_view(cam)
            t_view = median_time(lambda c=c, cam=cam: c.per_view(cam), 51)
        print(f"  done {name}", flush=True)

    def fmt(t):
        return "n/a" if t is None else f"{t:8.3f}"

    def ratio(t, ref):
        return "n/a" if t is None else f"{t / ref:6.1f}x"

    print()
    print(f"{'mesh':18s} {'verts':>8s} {'faces':>8s} | {'inkedu s':>8s} | {'igl s':>8s} "
          f"{'igl/ink':>8s} | {'trimesh s':>9s} {'tri/ink':>8s}")
    print("-" * 88)
    for name, nv, nf, ti, tg, tt, ex in rows:
        star = "*" if ex else " "
        print(f"{name:18s} {nv:8d} {nf:8d} | {ti:8.3f} | {fmt(tg)} {ratio(tg, ti):>8s} | "
              f"{fmt(tt)}{star} {ratio(tt, ti):>8s}")
    print("-" * 88)
    print(f"inkedu: median of {rep} runs (curvature + derivative tensor + feature size); "
          f"igl: median of {peer_rep_small} (100K) / 1 run;")
    print("trimesh: 1 run, radius 2 x mean edge; * = timed on a vertex subsample, scaled to all.")

    if t_view is not None:
        print(f"\nper_view on koala_100k ({rows[0][1]} vertices): median {t_view * 1e3:.2f} ms of 51")
    V, F = bumpy_torus(1_000_000)
    peak = peak_memory(V, F)
    before, after = peak_rss_fresh(1_000_000)
    print(f"\npeak memory of compute() at 1M faces: {peak / 2**20:.0f} MiB traced (NumPy)", end="")
    if after is not None:
        print(f"; fresh-process peak RSS {after / 2**20:.0f} MiB "
              f"({before / 2**20:.0f} MiB before compute)")
    else:
        print()

    by = {r[0]: r for r in rows}
    print("\ntargets:")
    if "koala_100k" in by:
        _, _, _, ti, tg, _, _ = by["koala_100k"]
        print(f"  100K faces <= 0.2 s: {ti:.3f} s  [{'ok' if ti <= 0.2 else 'MISSED'}]")
        if tg is not None:
            print(f"  >= 5x faster than igl: {tg / ti:.1f}x  [{'ok' if tg / ti >= 5 else 'MISSED'}]")
    ti = by["bumpy_torus_1M"][3]
    print(f"  1M faces <= 3 s: {ti:.3f} s  [{'ok' if ti <= 3 else 'MISSED'}]")
    if t_view is not None:
        print(f"  per_view <= 5 ms for 50K vertices: {t_view * 1e3:.2f} ms  "
              f"[{'ok' if t_view <= 5e-3 else 'MISSED'}]")
    big = max(peak, after or 0)
    print(f"  1M faces <= 2 GB peak: {big / 2**30:.2f} GiB  [{'ok' if big <= 2 * 2**30 else 'MISSED'}]")


if __name__ == "__main__":
    main()
