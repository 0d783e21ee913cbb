"""Write (or check) the golden hashes of the `line` style's images.

The hashes in ``tests/data/golden_line.json`` were made with the renderer as it
was *before* the style model (issue 10) existed, from its default keywords; the
test ``tests/test_golden_line.py`` renders the same cases with ``style="line"``
and compares bytes.  Run ``python tools/golden_line.py --check`` to compare
without the test runner, ``--write`` only when a deliberate change to `line`
is made (and say so in the commit).
"""
from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
GOLDEN = ROOT / "tests" / "data" / "golden_line.json"

MESHES = ("sphere", "torus", "ellipsoid", "rock", "mountain", "vase", "rock_150k")
VIEWS = ((30.0, 20.0), (-60.0, 10.0))
SIZE = (160, 128)  # width, height: not square, to catch aspect mistakes
#: non-default keywords (old names) whose images must not change either
EXTRAS = {
    "suggestive": ("vase", "radial", {"suggestive": True}),
    "pass1": ("rock", "radial", {"passes": "pass1"}),
    "pass2": ("rock", "mean", {"passes": "pass2"}),
    "depth": ("mountain", "mean", {"depth_dilution": 1.0}),
    "stroke": ("torus", "contour", {"stroke_width": 0.35, "softness": 0.05}),
    "nearest": ("vase", "max", {"filter": "nearest"}),
    "darken": ("rock", "radial", {"combine": "darken"}),
    "outline": ("rock", "radial", {"outline_px": 1.5}),
    "toon_light": ("vase", "toon", {"tones": 4, "light": (5.0, 5.0, 5.0), "a_g": 0.2}),
    "gain": ("ellipsoid", "mean", {"gain": -2.0, "dead_zone": 0.1, "fade": 0.2}),
    "smooth0": ("rock", "radial", {"smooth": 0}),
    "cpu": ("rock", "radial", {"per_view": "cpu"}),
}


def digest(img) -> str:
    a = np.ascontiguousarray(img)
    return hashlib.sha256(repr(a.shape).encode() + a.tobytes()).hexdigest()


def cases():
    from inkedu.modes import NAMES as MODES  # the registry (seven modes when the hashes were made)

    for mesh in MESHES:
        for mode in MODES:
            for az, el in VIEWS:
                yield f"{mesh}/{mode}/az{az:g}_el{el:g}", mesh, mode, (az, el), {}
    for name, (mesh, mode, kw) in EXTRAS.items():
        yield f"extra/{name}", mesh, mode, VIEWS[0], kw


def render_all(render):
    """``render(mesh, mode, camera, kw) -> image`` for every case; returns {key: sha256}."""
    import inkedu

    out = {}
    meshes = {}
    for key, name, mode, (az, el), kw in cases():
        mesh = meshes.get(name)
        if mesh is None:
            mesh = meshes[name] = inkedu.data.load(name)
        cam = inkedu.orbit(mesh, azimuth=az, elevation=el)
        out[key] = digest(render(mesh, mode, cam, kw))
    return out


def _old_render(r):
    return lambda mesh, mode, cam, kw: r.render(mesh, mode=mode, camera=cam, **kw)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--write", action="store_true")
    g.add_argument("--check", action="store_true")
    a = ap.parse_args(argv)
    import inkedu

    with inkedu.InkRenderer(*SIZE) as r:
        if a.write:
            hashes = render_all(_old_render(r))
            from inkedu.io import atomic_write

            GOLDEN.parent.mkdir(parents=True, exist_ok=True)
            with atomic_write(GOLDEN, "w") as fh:
                fh.write(json.dumps({"size": SIZE, "hashes": hashes}, indent=1, sort_keys=True) + "\n")
            print(f"wrote {len(hashes)} hashes to {GOLDEN}")
            return 0
        ref = json.loads(GOLDEN.read_text())["hashes"]
        got = render_all(lambda mesh, mode, cam, kw: r.render(mesh, mode=mode, camera=cam,
                                                              style="line", **kw))
        bad = [k for k in ref if got.get(k) != ref[k]]
        print(f"{len(ref) - len(bad)}/{len(ref)} identical")
        for k in bad:
            print("  differs:", k)
        return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
