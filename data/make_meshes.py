"""Regenerate the bundled meshes in this folder.

Usage::

    python data/make_meshes.py          # write every mesh that is missing or stale
    python data/make_meshes.py --check  # exit 1 if a file differs from its generator

Each mesh comes from a generator in ``inkedu/shapes.py`` with the parameters
in ``inkedu/data.py``'s ``SPECS``; the output is deterministic, so the files
can always be rebuilt bit for bit.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import trimesh

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from inkedu import data  # noqa: E402
from inkedu.io import atomic_write  # noqa: E402


def _same(p: Path, v: np.ndarray, f: np.ndarray) -> bool:
    if not p.exists():
        return False
    m = trimesh.load(str(p), process=False)
    return (m.vertices.shape == v.shape and m.faces.shape == f.shape
            and np.array_equal(m.faces, f) and np.allclose(m.vertices, v.astype(np.float32), atol=0))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="only verify the files")
    args = ap.parse_args(argv)
    stale = 0
    for name in data.names():
        v, f = data.generate(name)
        p = HERE / data.SPECS[name].filename
        if _same(p, v, f):
            print(f"ok      {p.name:16s} {len(f):>8,} faces")
            continue
        stale += 1
        if args.check:
            print(f"STALE   {p.name}")
            continue
        mesh = trimesh.Trimesh(v.astype(np.float32), f.astype(np.int32), process=False)
        with atomic_write(p) as fh:  # complete or untouched
            fh.write(trimesh.exchange.ply.export_ply(mesh, encoding="binary", vertex_normal=False))
        print(f"wrote   {p.name:16s} {len(f):>8,} faces  {p.stat().st_size / 1e6:.1f} MB")
    return 1 if (args.check and stale) else 0


if __name__ == "__main__":
    raise SystemExit(main())
