"""Measure the look of the ink renderer with numbers: ink, not noise.

For each mesh and mode, at a few orbit views (512² by default), this prints

* ``contour%`` — contour coverage: the share of the object's silhouette
  pixels (inner boundary of the object mask, from the depth image) that are
  under dark ink. Goal >= 95 %.
* ``speckle%`` — the share of dark pixels that lie in connected dark blobs
  (8-connected) smaller than 10 pixels. Goal <= 5 %.
* ``sc2px%`` — (curvature modes) the share of pixels on rtsc's suggestive
  contours (zero crossings of ``k_r`` with ``sc_test > 0``, front-facing, from
  the *unsmoothed* curvature, drawn 1 px wide by the renderer's own overlay
  on blank paper) that lie within 2 px of dark ink. Goal >= 70 % in radial
  mode. ``sc2px_in%`` is the same for suggestive-contour pixels more than
  3 px inside the silhouette (those the contour strokes cannot explain).
* ``ink%`` — dark pixels as a share of the object's pixels (how much of the
  surface is not paper).

"Dark" means grey < 128 (of 255); the image's grey is the mean of R, G, B.
Run::

    python bench/look.py                       # all modes, the shared real meshes
    python bench/look.py --meshes koala_100k.obj --modes radial --views 4
    python bench/look.py --style smooth=0 dead_zone=0   # see what the defaults buy

Meshes come from ``../shared/meshes`` (names) or the bundled set
(``inkedu.data`` names).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from _common import inkedu, load_average, shared_dir
from scipy import ndimage

DARK = 128
SMALL_BLOB = 10
DEFAULT_MESHES = ("spot_tri_5k.obj", "blub_14k.obj", "wingnut_6k.obj", "hammer_60k.obj",
                  "nefertiti_lowres_70k.obj", "koala_100k.obj", "penguin_hr_27k.obj",
                  "boot_40k.obj", "goathead_5.5k.obj")
MODES = ("contour", *inkedu.modes.CURVATURE_NAMES)


def grey(img):
    return np.asarray(img, dtype=np.float64).mean(axis=2)


def silhouette(mask):
    """Inner boundary of a boolean mask (mask pixels with a 4-neighbour outside)."""
    er = ndimage.binary_erosion(mask, structure=ndimage.generate_binary_structure(2, 1), border_value=0)
    return mask & ~er


def contour_coverage(img, mask):
    sil = silhouette(mask)
    n = int(sil.sum())
    if n == 0:
        return float("nan")
    return float((grey(img)[sil] < DARK).mean())


def speckle(img, mask=None):
    dark = grey(img) < DARK
    if mask is not None:
        dark &= mask
    total = int(dark.sum())
    if total == 0:
        return 0.0
    lab, nlab = ndimage.label(dark, structure=np.ones((3, 3)))
    sizes = np.bincount(lab.ravel())
    small = sizes < SMALL_BLOB
    small[0] = False
    return float(small[lab].sum() / total)


def sc_pixels(renderer, mesh, camera):
    """rtsc suggestive-contour pixels (raw curvature), 1 px lines on blank paper."""
    blank = inkedu.InkRamp(stroke_width=0.0, softness=0.0)
    img = renderer.render(mesh, mode="radial", camera=camera, ramp1=blank, ramp2=blank,
                          suggestive=True, line_width=1.0, smooth=0, line_color=0.0)
    return grey(img) < DARK


def sc_near_ink(img, sc, mask, radius=2.0, inside=0):
    dark = grey(img) < DARK
    if not dark.any() or not sc.any():
        return float("nan")
    dist = ndimage.distance_transform_edt(~dark)
    sel = sc.copy()
    if inside > 0:
        dm = ndimage.distance_transform_edt(mask)
        sel &= dm > inside
    if not sel.any():
        return float("nan")
    return float((dist[sel] <= radius).mean())


def measure(renderer, mesh, mode, camera, **style):
    img, depth = renderer.render(mesh, mode=mode, camera=camera, return_depth=True, **style)
    mask = depth > 0
    out = dict(contour=contour_coverage(img, mask), speckle=speckle(img, mask),
               ink=float((grey(img)[mask] < DARK).mean()) if mask.any() else float("nan"))
    if inkedu.modes.get(mode).needs_curvature:
        sc = sc_pixels(renderer, mesh, camera)
        out["sc2px"] = sc_near_ink(img, sc, mask)
        out["sc2px_in"] = sc_near_ink(img, sc, mask, inside=3)
    return out, img


def load(name):
    d = shared_dir()
    if d is not None and (d / "meshes" / name).exists():
        return inkedu.load_mesh(d / "meshes" / name)
    return inkedu.data.load(name)


def parse_style(items):
    style = {}
    for it in items or ():
        k, _, v = it.partition("=")
        try:
            style[k] = int(v)
        except ValueError:
            try:
                style[k] = float(v)
            except ValueError:
                style[k] = {"True": True, "False": False}.get(v, v)
    return style


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--meshes", nargs="+", default=None)
    ap.add_argument("--modes", nargs="+", default=list(MODES))
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--views", type=int, default=3, help="orbit views per mesh (azimuths spread, elevation 15)")
    ap.add_argument("--style", nargs="*", help="extra style keywords, key=value")
    ap.add_argument("--save", help="save a contact sheet PNG here")
    a = ap.parse_args(argv)
    names = a.meshes
    if names is None:
        d = shared_dir()
        names = [n for n in DEFAULT_MESHES if d is not None and (d / "meshes" / n).exists()] or ["rock", "vase"]
    style = parse_style(a.style)
    print(f"# inkedu look metrics, {a.size}², {a.views} views, style {style or 'defaults'}, load {load_average()}")
    print(f"# dark = grey < {DARK}; speckle blobs < {SMALL_BLOB} px; goals: contour >= 95, speckle <= 5, "
          "radial sc2px >= 70")
    print(f"{'mesh':<26} {'mode':<9} {'contour%':>9} {'speckle%':>9} {'sc2px%':>7} {'sc2px_in%':>9} {'ink%':>6}")
    rows, sheet = [], []
    with inkedu.InkRenderer(a.size, a.size) as r:
        for name in names:
            mesh = load(name)
            cams = [inkedu.orbit(mesh, azimuth=35 + 360.0 * i / a.views, elevation=15) for i in range(a.views)]
            line = []
            for mode in a.modes:
                ms = []
                for cam in cams:
                    m, img = measure(r, mesh, mode, cam, **style)
                    ms.append(m)
                    if cam is cams[0]:
                        line.append(img)
                agg = {k: float(np.nanmean([m.get(k, np.nan) for m in ms])) for k in
                       ("contour", "speckle", "sc2px", "sc2px_in", "ink")}
                rows.append(dict(mesh=name, mode=mode, **agg))

                def pct(x):
                    return "   -" if not np.isfinite(x) else f"{100 * x:.1f}"
                print(f"{name:<26} {mode:<9} {pct(agg['contour']):>9} {pct(agg['speckle']):>9} "
                      f"{pct(agg['sc2px']):>7} {pct(agg['sc2px_in']):>9} {pct(agg['ink']):>6}")
                sys.stdout.flush()
            sheet.append(np.concatenate(line, axis=1))
    if a.save:
        from PIL import Image

        w = max(s.shape[1] for s in sheet)
        sheet = [np.pad(s, ((0, 0), (0, w - s.shape[1]), (0, 0)), constant_values=255) for s in sheet]
        from inkedu.io import atomic_write

        with atomic_write(a.save) as fh:
            Image.fromarray(np.concatenate(sheet, axis=0)).save(fh, format=Image.registered_extensions().get(
                Path(a.save).suffix.lower(), "PNG"))
    # summary per mode
    print("# mean over meshes:")
    for mode in a.modes:
        sel = [r_ for r_ in rows if r_["mode"] == mode]
        c = np.nanmean([r_["contour"] for r_ in sel])
        s = np.nanmean([r_["speckle"] for r_ in sel])
        sc = np.nanmean([r_["sc2px"] for r_ in sel]) if mode != "contour" else float("nan")
        print(f"#   {mode:<9} contour {100 * c:5.1f}%  speckle {100 * s:5.1f}%"
              + (f"  sc2px {100 * sc:5.1f}%" if np.isfinite(sc) else ""))
    return rows


if __name__ == "__main__":
    main()
