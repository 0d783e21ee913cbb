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
* ``prec%`` — precision of the interior ink: the share of dark pixels more
  than 3 px inside the silhouette that lie within 3 px of a suggestive contour
  (as for ``sc2px``; curvature modes) or of an occluding contour (``n·v`` below
  0.03 on the front side, drawn by the renderer's pass 1 with a thin hard ramp,
  plus depth discontinuities of more than 5 % between 4-neighbours). Recall
  (``sc2px``) says how many contour pixels are inked; precision how much of the
  ink is on them (crease lines and washes of form count against it).
* ``mid%`` — mid-tone share: object pixels with grey in [64, 192]. Goal for
  ``wash`` >= 25 %.
* ``tones`` — distinct tones: how many of the 8 grey bins of width 32 hold at
  least 1 % of the object's pixels. Goal for ``wash`` >= 5.
* ``bg`` / ``bg_sd`` — paper visibility: mean and standard deviation of the
  grey of the background (non-object) pixels. Goal for ``wash``: mean >= 200,
  sd >= 2 (the paper is there, and it is not a flat fill).

"Dark" means grey < 128 (of 255); the image's grey is the mean of R, G, B.
Run::

    python bench/look.py                       # all modes, the shared real meshes
    python bench/look.py --meshes koala_100k.obj --modes radial --views 4
    python bench/look.py --style smooth=0 dead_zone=0   # see what the defaults buy
    python bench/look.py --preset wash --meshes all --modes radial mean   # the ink-wash goals

Meshes come from ``../shared/meshes`` (names) or the bundled set
(``inkedu.data`` names).
"""

from __future__ import annotations

import argparse
import sys
import warnings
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
                          suggestive=True, line_width=1.0, smooth=0, line_color=0.0, style="line")
    return grey(img) < DARK


def contour_pixels(renderer, mesh, camera):
    """Occluding contours: front-side n·v < 0.03 (pass 1 with a thin hard ramp), the silhouette,
    and depth discontinuities of more than 5 % between 4-neighbours."""
    thin = inkedu.InkRamp(stroke_width=0.03, softness=0.0, filter="nearest")
    img, depth = renderer.render(mesh, mode="contour", camera=camera, ramp1=thin, min_stroke_px=1.0,
                                 style="line", return_depth=True)
    out = grey(img) < DARK
    mask = depth > 0
    out |= silhouette(mask)
    z = np.where(mask, depth, np.inf)
    for ax in (0, 1):
        a, b = np.take(z, range(z.shape[ax] - 1), axis=ax), np.take(z, range(1, z.shape[ax]), axis=ax)
        with np.errstate(invalid="ignore"):
            jump = np.abs(a - b) > 0.05 * np.minimum(a, b)
        near = np.where(a < b, jump, False), np.where(b < a, jump, False)  # mark the nearer side
        pad = [(0, 0), (0, 0)]
        pad[ax] = (0, 1)
        out |= np.pad(near[0], pad) & mask
        pad[ax] = (1, 0)
        out |= np.pad(near[1], pad) & mask
    return out


def precision(img, mask, near, radius=3.0, inside=3):
    """Share of the dark pixels more than ``inside`` px within the silhouette that lie within
    ``radius`` px of a ``near`` pixel."""
    dark = (grey(img) < DARK) & mask
    dark &= ndimage.distance_transform_edt(mask) > inside
    if not dark.any():
        return float("nan")
    if not near.any():
        return 0.0
    dist = ndimage.distance_transform_edt(~near)
    return float((dist[dark] <= radius).mean())


def tone_stats(img, mask):
    """Mid-tone share, distinct tones (bins of 32 holding >= 1 % of the object) and the paper's grey."""
    g = grey(img)
    obj = g[mask]
    bg = g[~mask]
    out = dict(mid=float("nan"), tones=float("nan"), bg=float("nan"), bg_sd=float("nan"))
    if obj.size:
        out["mid"] = float(((obj >= 64) & (obj <= 192)).mean())
        hist = np.bincount(np.clip(obj // 32, 0, 7).astype(int), minlength=8) / obj.size
        out["tones"] = float((hist >= 0.01).sum())
    if bg.size:
        out["bg"], out["bg_sd"] = float(bg.mean()), float(bg.std())
    return out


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


def measure(renderer, mesh, mode, camera, preset="line", refs=None, **style):
    """The metrics of one image; ``refs`` caches the reference pixels (sc, contours) per camera."""
    img, depth = renderer.render(mesh, mode=mode, camera=camera, return_depth=True, style=preset, **style)
    mask = depth > 0
    refs = {} if refs is None else refs
    out = dict(contour=contour_coverage(img, mask), speckle=speckle(img, mask),
               ink=float((grey(img)[mask] < DARK).mean()) if mask.any() else float("nan"))
    out.update(tone_stats(img, mask))
    if "contours" not in refs:
        refs["contours"] = contour_pixels(renderer, mesh, camera)
    near = refs["contours"]
    if inkedu.modes.get(mode).needs_curvature:
        if "sc" not in refs:
            refs["sc"] = sc_pixels(renderer, mesh, camera)
        sc = refs["sc"]
        out["sc2px"] = sc_near_ink(img, sc, mask)
        out["sc2px_in"] = sc_near_ink(img, sc, mask, inside=3)
        near = near | sc
    out["prec"] = precision(img, mask, near)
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
    warnings.filterwarnings("ignore", "Mean of empty slice", RuntimeWarning)  # sc2px in contour mode
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--meshes", nargs="+", default=None,
                    help="mesh names (shared or bundled); 'all': every mesh in ../shared/meshes")
    ap.add_argument("--preset", default="line", help="the InkStyle preset (line, wash, ...)")
    ap.add_argument("--modes", nargs="+", default=list(MODES))
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--views", type=int, default=3, help="orbit views per mesh (azimuths spread, elevation 15)")
    ap.add_argument("--style", nargs="*", help="extra style keywords, key=value")
    ap.add_argument("--save", help="save a contact sheet PNG here")
    a = ap.parse_args(argv)
    names = a.meshes
    d = shared_dir()
    if names == ["all"]:
        names = sorted(p.name for p in (d / "meshes").glob("*.obj")) if d is not None else ["rock", "vase"]
    if names is None:
        names = [n for n in DEFAULT_MESHES if d is not None and (d / "meshes" / n).exists()] or ["rock", "vase"]
    style = parse_style(a.style)
    print(f"# inkedu look metrics, {a.size}², {a.views} views, preset {a.preset}, overrides {style or 'none'}, "
          f"load {load_average()}")
    print(f"# dark = grey < {DARK}; speckle blobs < {SMALL_BLOB} px; goals: contour >= 95, speckle <= 5, "
          "radial sc2px >= 70; wash: mid >= 25, tones >= 5, bg >= 200, bg_sd >= 2")
    print(f"{'mesh':<26} {'mode':<9} {'contour%':>9} {'speckle%':>9} {'sc2px%':>7} {'sc2px_in%':>9} {'ink%':>6} "
          f"{'prec%':>6} {'mid%':>6} {'tones':>5} {'bg':>6} {'bg_sd':>5}")
    rows, sheet = [], []
    keys = ("contour", "speckle", "sc2px", "sc2px_in", "ink", "prec", "mid", "tones", "bg", "bg_sd")

    def pct(x):
        return "   -" if not np.isfinite(x) else f"{100 * x:.1f}"

    def num(x, fmt):
        return "   -" if not np.isfinite(x) else format(x, fmt)

    with inkedu.InkRenderer(a.size, a.size) as r:
        for name in names:
            mesh = load(name)
            cams = [inkedu.orbit(mesh, azimuth=35 + 360.0 * i / a.views, elevation=15) for i in range(a.views)]
            refs = [{} for _ in cams]
            line = []
            for mode in a.modes:
                ms = []
                for cam, ref in zip(cams, refs):
                    m, img = measure(r, mesh, mode, cam, a.preset, ref, **style)
                    ms.append(m)
                    if cam is cams[0]:
                        line.append(img)
                agg = {k: float(np.nanmean([m.get(k, np.nan) for m in ms])) for k in keys}
                agg["tones"] = float(np.nanmin([m["tones"] for m in ms]))  # the worst view
                rows.append(dict(mesh=name, mode=mode, **agg))
                print(f"{name:<26} {mode:<9} {pct(agg['contour']):>9} {pct(agg['speckle']):>9} "
                      f"{pct(agg['sc2px']):>7} {pct(agg['sc2px_in']):>9} {pct(agg['ink']):>6} "
                      f"{pct(agg['prec']):>6} {pct(agg['mid']):>6} {num(agg['tones'], '.0f'):>5} "
                      f"{num(agg['bg'], '.1f'):>6} {num(agg['bg_sd'], '.1f'):>5}")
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
        mean = {k: float(np.nanmean([r_[k] for r_ in sel])) for k in keys}
        worst = dict(contour=min(r_["contour"] for r_ in sel), speckle=max(r_["speckle"] for r_ in sel),
                     mid=min(r_["mid"] for r_ in sel), tones=min(r_["tones"] for r_ in sel),
                     bg=min(r_["bg"] for r_ in sel), bg_sd=min(r_["bg_sd"] for r_ in sel))
        sc = mean["sc2px"] if mode != "contour" else float("nan")
        print(f"#   {mode:<9} contour {100 * mean['contour']:5.1f}%  speckle {100 * mean['speckle']:5.1f}%"
              + (f"  sc2px {100 * sc:5.1f}%" if np.isfinite(sc) else "")
              + f"  prec {100 * mean['prec']:5.1f}%  mid {100 * mean['mid']:5.1f}%  bg {mean['bg']:.1f}"
              + f"  | worst mesh: contour {100 * worst['contour']:.1f}%  speckle {100 * worst['speckle']:.1f}%"
              + f"  mid {100 * worst['mid']:.1f}%  tones {worst['tones']:.0f}  bg {worst['bg']:.1f}"
              + f"  bg_sd {worst['bg_sd']:.1f}"
              + (f"  sc2px {100 * min(r_['sc2px'] for r_ in sel):.1f}%" if np.isfinite(sc) else ""))
    return rows


if __name__ == "__main__":
    main()
