"""Render the key figure of each tutorial notebook into ``docs/img/`` for the README.

Each image is made with the same inkedu calls as the notebook's key cell, so
the README's "Tutorials" section shows what the reader will see::

    .venv/bin/python tools/screenshots.py            # all, 256 px panels
    .venv/bin/python tools/screenshots.py --size 192 --only 3

Writes ``docs/img/hero.png`` (the README's top figure, as ``inkedu demo`` makes it) and
``docs/img/01_cartoon_shading.png`` … ``docs/img/06_ink_wash.png``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import inkedu  # noqa: E402  (chooses the GL backend first)
from inkedu import InkRamp, InkRenderer, ToonRamp, figures, orbit  # noqa: E402

OUT = ROOT / "docs" / "img"


def nb1_cartoon(size):
    """Notebook 1: GL_NEAREST vs GL_LINEAR toon shading, and a swapped ramp."""
    vase = inkedu.data.load("vase")
    view = orbit(vase, azimuth=30, elevation=10)
    ramps = {"GL_NEAREST, 3 tones (Fig. 1)": ToonRamp(3, filter="nearest"),
             "GL_LINEAR, 3 tones (Figs. 2, 3)": ToonRamp(3, filter="linear"),
             "8 tones (pencil)": ToonRamp(8, dark=0.45)}
    with InkRenderer(size, size, antialias=True) as r:
        imgs = [r.render(vase, mode="toon", camera=view, ramp1=ramp) for ramp in ramps.values()]
    return figures.grid([imgs], [list(ramps)], title="1 · cartoon shading, Eq. (1)")


def nb2_pass1(size):
    """Notebook 2: pass 1 alone, three stroke widths (Fig. 5)."""
    rock = inkedu.data.load("rock")
    cam = orbit(rock, azimuth=30, elevation=15)
    ramps = [InkRamp(stroke_width=w, softness=0.1) for w in (0.1, 0.25, 0.4)]
    with InkRenderer(size, size, antialias=True) as r:
        imgs = [r.render(rock, mode="contour", camera=cam, ramp1=ramp) for ramp in ramps]
    return figures.grid([imgs], [[f"stroke_width {ramp.stroke_width}" for ramp in ramps]],
                        title="2 · pass 1: n·v through the ink texture (Fig. 5)")


def nb3_radial(size):
    """Notebook 3: pass 1, pass 2 (D_w k_r) and the combined image."""
    rock = inkedu.data.load("rock")
    return figures.breakdown(rock, mode="radial", view=(30, 15), size=size,
                             title="3 · radial curvature: pass 1 × pass 2 (Figs. 2, 3, 7)")


def nb4_modes(size):
    """Notebook 4: the five pass-2 signals side by side (Figs. 9, 10)."""
    return figures.compare(["vase", "rock"], modes=["radial", "mean", "gaussian", "max", "min"],
                           size=size, title="4 · pass-2 signals (Figs. 9, 10)")


def nb5_figures(size):
    """Notebook 5: a comparison figure of a loaded mesh file."""
    path = inkedu.data.shared_mesh_path("spot_tri_5k.obj") or inkedu.data.path("vase")
    mesh = inkedu.load_mesh(path)
    return figures.compare({"my mesh": mesh}, modes=["radial", "mean", "max"],
                           views=[(30, 15), (-60, 10)], size=size,
                           title="5 · your mesh, exported with inkedu.figures")


def hero(size):
    """The README's hero figure: what ``inkedu demo`` writes as ``out/demo_styles.png``."""
    from inkedu.cli import DEMO_HERO_MESHES, DEMO_HERO_STYLES

    return figures.compare(list(DEMO_HERO_MESHES), modes=["radial"], styles=list(DEMO_HERO_STYLES),
                           size=size, title="inkedu · the paper's method, pen and ink, ink wash")


def nb6_wash(size):
    """Notebook 6: from line to wash, one effect at a time."""
    rock = inkedu.data.load("rock")
    steps = {"line": {}, "+ wash of form": dict(style="wash", bleed=0.0, edge_darkening=0.0, dry_brush=0.0,
                                                 paper_grain=0.0, far_pale=0.0),
             "+ paper, bleed, dry brush": dict(style="wash", far_pale=0.0), "wash": dict(style="wash")}
    cam = figures.camera_for(rock, (30, 15))
    with figures.StillRenderer(size) as sr:
        imgs = [sr.render(rock, "radial", cam, **kw)[0] for kw in steps.values()]
    return figures.grid([imgs], [list(steps)], title="6 · ink wash: graded ink, paper, bleed, dry brush")


SHOTS = {
    "hero.png": hero,
    "01_cartoon_shading.png": nb1_cartoon,
    "02_ln_texture_mapping.png": nb2_pass1,
    "03_radial_curvature.png": nb3_radial,
    "04_curvature_modes.png": nb4_modes,
    "05_your_mesh_and_figures.png": nb5_figures,
    "06_ink_wash.png": nb6_wash,
}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=256, help="pixel size of each panel")
    ap.add_argument("--only", type=int, nargs="*", help="notebook numbers to render (default: all)")
    ap.add_argument("--out", type=Path, default=OUT, help="output folder (default docs/img)")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    for name, make in SHOTS.items():
        if args.only and (not name[:2].isdigit() or int(name[:2]) not in args.only):
            continue
        t0 = time.perf_counter()
        fig = make(args.size)
        path = figures.save(fig, args.out / name)
        print(f"{path.relative_to(ROOT) if path.is_relative_to(ROOT) else path}"
              f"  {figures.pixel_size(fig)[0]}x{figures.pixel_size(fig)[1]}"
              f"  {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
