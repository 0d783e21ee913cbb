"""Throughput of ``inkedu batch`` (dask) with 1 and 2 workers against a bare loop.

The same images (meshes x views x modes, one size) are made three ways, in
the same run, rounds interleaved so a load spike from other processes hits
all of them alike:

* **bare** -- one fresh Python process, one renderer, a plain loop: load each
  mesh, render every view and mode, write each PNG (what a batch worker does
  for its tasks, without dask, manifest or atomic writes);
* **batch, 1 worker** and **batch, 2 workers** -- :func:`inkedu.batch.render_collection`
  on a fresh LocalCluster each round, into an empty folder.

Times are medians over the rounds; "render s" is the time from the first
task submitted to the last row back (the cluster already up, as the bare
process's time starts after its imports); "wall s" adds starting and closing
the cluster.  The per-image overhead is (batch 1 worker - bare) / images.
Each fresh process computes the curvature of every mesh again, as a batch
does.  Run::

    python bench/batch.py                       # 6 bundled meshes x 8 views x 2 modes, 256 px
    python bench/batch.py --rounds 5 --size 128 --views 12 --modes radial,mean,max

This is a benchmark, not a test: numbers depend on the machine and its load
(printed with the results).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _common import load_average, median  # (puts this checkout first on sys.path)

from inkedu import batch

DEFAULT_MESHES = "sphere,torus,ellipsoid,rock,vase,mountain"


def bare_loop(meshes, views, modes, size, out: Path) -> float:
    """Render and write every image in this process; seconds after the imports."""
    from inkedu import figures

    t0 = time.perf_counter()
    with figures.StillRenderer(size, 1, True) as sr:
        for name in meshes:
            mesh, _ = figures.resolve_mesh(name)
            (out / name).mkdir(parents=True, exist_ok=True)
            for mode in modes:
                for view in views:
                    img, _ = sr.render(mesh, mode, figures.camera_for(mesh, view))
                    figures.save_image(img, out / name / batch.image_name("line", mode, view))
    return time.perf_counter() - t0


def run_bare(args, out: Path) -> dict:
    """``bare_loop`` in a fresh interpreter (curvature and GL context from scratch)."""
    t = time.perf_counter()
    done = subprocess.run([sys.executable, __file__, "--_bare", str(out), "--meshes", args.meshes,
                           "--views", str(args.views), "--modes", args.modes, "--size", str(args.size)],
                          capture_output=True, text=True, check=True)
    wall = time.perf_counter() - t
    return {"render": float(done.stdout.strip().splitlines()[-1]), "wall": wall}


def run_batch(args, workers: int, out: Path) -> dict:
    t = time.perf_counter()
    res = batch.render_collection(args.meshes.split(","), out, modes=args.modes.split(","),
                                  views=args.views, size=args.size, workers=workers,
                                  progress=False, manifest="csv")
    wall = time.perf_counter() - t
    if res.failed or res.rendered != len(res):
        raise SystemExit(f"batch with {workers} workers: {res.summary()}")
    return {"render": res.seconds, "wall": wall}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--meshes", default=DEFAULT_MESHES, help=f"bundled names (default {DEFAULT_MESHES})")
    ap.add_argument("--views", type=int, default=8, help="views per mesh (default 8)")
    ap.add_argument("--modes", default="radial,mean", help="modes (default radial,mean)")
    ap.add_argument("--size", type=int, default=256, help="image size in pixels (default 256)")
    ap.add_argument("--rounds", type=int, default=3, help="rounds of the three runners (default 3)")
    ap.add_argument("--json", type=Path, default=None, help="also write the timings as JSON")
    ap.add_argument("--_bare", type=Path, default=None, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    views = batch.orbit_views(args.views)
    modes = args.modes.split(",")
    meshes = args.meshes.split(",")
    if args._bare is not None:
        print(bare_loop(meshes, views, modes, args.size, args._bare))
        return 0

    n_images = len(meshes) * len(views) * len(modes)
    runners = {"bare loop, 1 process": lambda out: run_bare(args, out),
               "batch, 1 worker": lambda out: run_batch(args, 1, out),
               "batch, 2 workers": lambda out: run_batch(args, 2, out)}
    times = {k: [] for k in runners}
    names = list(runners)
    print(f"inkedu batch benchmark: {len(meshes)} meshes x {len(views)} views x {len(modes)} modes "
          f"= {n_images} images of {args.size} px, {args.rounds} rounds", file=sys.stderr)
    with tempfile.TemporaryDirectory(prefix="inkedu-bench-batch-") as tmp:
        for r in range(args.rounds):
            order = names[r % len(names):] + names[:r % len(names)]
            for name in order:
                out = Path(tmp) / f"r{r}-{names.index(name)}"
                times[name].append(runners[name](out))
                print(f"  round {r + 1}: {name}: {times[name][-1]['render']:.2f} s", file=sys.stderr)

    med = {k: {"render": median([t["render"] for t in v]), "wall": median([t["wall"] for t in v])}
           for k, v in times.items()}
    bare = med["bare loop, 1 process"]["render"]
    print(f"\n{platform.node()} · {os.cpu_count()} CPUs · load {load_average()} · "
          f"{n_images} images of {args.size}² · median of {args.rounds} rounds")
    print(f"{'runner':<22} {'render s':>9} {'images/s':>9} {'vs bare':>8} {'ms/image over bare':>19}"
          f" {'wall s':>7}")
    for k in names:
        s = med[k]["render"]
        over = (s - bare) / n_images * 1000.0
        print(f"{k:<22} {s:>9.2f} {n_images / s:>9.1f} {bare / s:>7.2f}x "
              f"{('' if k.startswith('bare') else f'{over:+.1f}'):>19} {med[k]['wall']:>7.2f}")
    one, two = med["batch, 1 worker"]["render"], med["batch, 2 workers"]["render"]
    print(f"2 workers / 1 worker: {one / two:.2f}x images/s")
    if args.json:
        args.json.write_text(json.dumps({"images": n_images, "size": args.size, "rounds": times,
                                         "median": med}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
