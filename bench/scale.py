"""Benchmark: big meshes — time and peak memory of each step, 1M / 2M / 5M faces.

Usage::

    .venv/bin/python bench/scale.py                    # 1M, 2M, 5M faces (a few minutes)
    .venv/bin/python bench/scale.py --sizes 2e5,5e5    # quick
    .venv/bin/python bench/scale.py --shuffle          # vertices and faces in random order

Meshes: bumpy tori (``inkedu.shapes.torus`` grids, displaced by a sinusoid and
a little noise), ``4 n²`` faces, written as binary PLY into a temporary folder
by a separate process (generated here, never stored).  ``--shuffle`` permutes
vertices and faces randomly, the worst case for memory locality (a mesh
exported in scattered order).

Steps, each timed in a **fresh process per size** (so one size's memory
does not count against the next):

* ``load``: ``inkedu.load_mesh(path)`` — read, merge, orient, report;
* ``curvature``: ``inkedu.curvature.compute(mesh)``;
* ``smoothing``: ``curv.smoothed(1)`` (what the renderer does by default;
  cached on the curvature, so the frame below does not do it again);
* ``first frame``: ``InkRenderer(1024, 1024).render(mesh, mode="radial")``,
  curvature and smoothing already cached — so it contains the renderer's
  Morton reordering (``cache_friendly_order``), the automatic gain (14
  per-view evaluations), the GL upload and the draw.  Its parts are timed
  again on their own after the frame (``morton``, ``auto gain``) to show
  where the renderer's share goes;

The total a user waits for a first picture is load + curvature + smoothing +
first frame: that is the line the goals are checked on.
* ``frame 2``: the next frame (only uniforms change).

Imports (numpy, trimesh, scipy, inkedu) happen before the first step; the GL
context is made by ``InkRenderer(...)`` before ``first frame`` (not timed).

Wall time and CPU time (``time.process_time``, all threads of the process,
llvmpipe's rasteriser threads included) are both printed: on a shared
machine the wall time grows with the load, the CPU time much less.

Peak memory per step: the process's peak resident set size (``VmHWM``)
*during that step*: on Linux the high-water mark is reset before each step
by writing ``5`` to ``/proc/self/clear_refs`` (kernel >= 4.0), so each
number is the largest RSS the process reached while that step ran (what it
already held included).  Where that reset is not available the numbers are
the running peak (``ru_maxrss``), marked ``*``.

Goals (issue 15, 2 cores): load + curvature + first frame of 5M faces
<= 20 s and <= 4 GB peak, 2M <= 8 s and <= 2 GB; smoothing no slower than
the curvature itself.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

GOAL = {2_000_000: (8.0, 2.0), 5_000_000: (20.0, 4.0)}  # faces: (seconds, GB)


# ------------------------------------------------------------------ the mesh
def bumpy_torus(faces: int, shuffle: bool = False, seed: int = 0):
    """A displaced torus grid of about ``faces`` triangles (vertices, faces)."""
    import numpy as np

    from inkedu.shapes import torus

    nm = max(3, round((faces / 4) ** 0.5))
    v, f = torus(3.0, 1.0, 2 * nm, nm)
    rng = np.random.default_rng(seed)
    ang = np.arctan2(v[:, 1], v[:, 0])
    edge = 2.0 * np.pi / nm  # about the grid's edge length
    v = v * (1.0 + 0.02 * np.sin(7.0 * ang))[:, None] + 0.05 * edge * rng.standard_normal(v.shape)
    if shuffle:
        p = rng.permutation(len(v))
        inv = np.empty_like(p)
        inv[p] = np.arange(len(v))
        v, f = v[p], inv[f][rng.permutation(len(f))]
    return v, f


def _write_mesh(faces: int, path: str, shuffle: bool) -> None:
    import numpy as np
    import trimesh

    from inkedu.io import atomic_write

    v, f = bumpy_torus(faces, shuffle)
    mesh = trimesh.Trimesh(v.astype(np.float32), f.astype(np.int32), process=False)
    with atomic_write(path) as fh:
        fh.write(trimesh.exchange.ply.export_ply(mesh, encoding="binary", vertex_normal=False))


# ------------------------------------------------------------------ memory
def _status_kb(field: str) -> int | None:
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith(field + ":"):
                    return int(line.split()[1])
    except OSError:
        return None
    return None


def _reset_peak() -> bool:
    try:
        with open("/proc/self/clear_refs", "w") as fh:
            fh.write("5")
        return True
    except OSError:
        return False


def _peak_gb() -> float:
    kb = _status_kb("VmHWM")
    if kb is None:
        kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB on Linux
    return kb * 1024 / 1e9


# ------------------------------------------------------------------ worker
def worker(path: str, size: int) -> dict:
    import numpy as np
    import scipy.sparse.csgraph  # noqa: F401  (imports are not what the steps time)
    import trimesh  # noqa: F401

    import inkedu
    from inkedu import curvature, shading
    from inkedu.render.program import cache_friendly_order
    from inkedu.render.renderer import InkRenderer

    row = {"steps": {}}
    exact = _reset_peak()
    row["peak_per_step"] = exact

    def step(name, fn):
        if exact:
            _reset_peak()
        t, c = time.perf_counter(), time.process_time()
        out = fn()
        row["steps"][name] = (time.perf_counter() - t, _peak_gb(), time.process_time() - c)
        return out

    mesh = step("load", lambda: inkedu.load_mesh(path, progress=False))
    row["faces"], row["vertices"] = len(mesh.faces), len(mesh.vertices)
    curv = step("curvature", lambda: curvature.compute(mesh, progress=False))
    step("smoothing", lambda: curv.smoothed(1))
    r = InkRenderer(size, size)
    step("first frame", lambda: r.render(mesh, mode="radial"))
    step("frame 2", lambda: r.render(mesh, mode="radial"))
    # the renderer's parts, on their own
    v, f = np.asarray(mesh.vertices), np.asarray(mesh.faces)
    step("morton", lambda: cache_friendly_order(v, f))
    sm = curv.smoothed(1)
    step("auto gain", lambda: shading.mode_values(sm, "radial"))  # the 14 views of the automatic gain
    r.close()
    return row


# ------------------------------------------------------------------ driver
def _fmt_row(label, t, gb, cpu, exact):
    return f"| {label} | {t:.2f} s | {cpu:.2f} s | {gb:.2f} GB{'' if exact else '*'} |"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", default="1e6,2e6,5e6", help="face counts, comma separated")
    ap.add_argument("--size", type=int, default=1024, help="image size of the frames (default 1024)")
    ap.add_argument("--shuffle", action="store_true", help="vertices and faces in random order")
    ap.add_argument("--json", default=None, help="also write the rows here")
    ap.add_argument("--_worker", nargs=2, metavar=("PLY", "SIZE"), help=argparse.SUPPRESS)
    ap.add_argument("--_write", nargs=2, metavar=("FACES", "PLY"), help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a._write:
        _write_mesh(int(float(a._write[0])), a._write[1], a.shuffle)
        return 0
    if a._worker:
        from inkedu import _progress

        with _progress.silenced():  # stdout carries the result; no bars on stderr either
            print(json.dumps(worker(a._worker[0], int(a._worker[1]))))
        return 0

    from _common import load_average

    sizes = [int(float(s)) for s in a.sizes.split(",") if s.strip()]
    print(f"# inkedu bench/scale.py — {os.cpu_count()} cores, load average {load_average()}, "
          f"{a.size}² frames, {'shuffled' if a.shuffle else 'generator'} order")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in sizes:
            ply = str(Path(tmp) / f"torus_{n}.ply")
            subprocess.run([sys.executable, __file__, "--_write", str(n), ply]
                           + (["--shuffle"] if a.shuffle else []), check=True)
            out = subprocess.run([sys.executable, __file__, "--_worker", ply, str(a.size)],
                                 check=True, capture_output=True, text=True)
            row = json.loads(out.stdout.strip().splitlines()[-1])
            row["requested"] = n
            rows.append(row)
            os.unlink(ply)
            st = row["steps"]
            exact = row["peak_per_step"]
            user = ("load", "curvature", "smoothing", "first frame")  # what a first picture waits for
            total = sum(st[k][0] for k in user)
            cpu = sum(st[k][2] for k in user)
            peak = max(st[k][1] for k in user)
            print(f"\n## {row['faces']:,} faces, {row['vertices']:,} vertices\n")
            print("| step | wall time | CPU time | peak RSS during the step |")
            print("| --- | --- | --- | --- |")
            for name in ("load", "curvature", "smoothing", "first frame", "frame 2", "morton", "auto gain"):
                label = {"morton": "  (renderer part) morton order",
                         "auto gain": "  (renderer part) auto gain, 14 views",
                         "smoothing": "smoothing (1 iteration)",
                         "first frame": "first frame (morton, gain, upload, draw)"}.get(name, name)
                print(_fmt_row(label, *st[name], exact))
            line = (f"load + curvature + smoothing + first frame: {total:.2f} s wall ({cpu:.2f} s CPU), "
                    f"peak {peak:.2f} GB; "
                    f"smoothing / curvature = {st['smoothing'][0] / st['curvature'][0]:.2f}")
            goal = GOAL.get(n)
            if goal:
                ok = total <= goal[0] and peak <= goal[1]
                line += f"  (goal <= {goal[0]:g} s, <= {goal[1]:g} GB: {'OK' if ok else 'MISSED'})"
            print("\n" + line)
    if not rows[0]["peak_per_step"]:
        print("\n* running peak of the process (per-step reset unavailable here)")
    if a.json:
        from inkedu.io import atomic_write

        with atomic_write(a.json, "w") as fh:
            json.dump(rows, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
