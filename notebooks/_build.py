"""Write the tutorial notebooks (``NN_*.ipynb``) from the Python source below.

The notebooks are generated, not edited by hand, so that they stay clean,
reviewable in diffs and free of outputs.  After changing this file run::

    .venv/bin/python notebooks/_build.py          # rewrite the notebooks
    .venv/bin/python notebooks/_build.py --check  # exit 1 if they are out of date

Conventions in every notebook:

* a first Markdown cell saying what the reader will learn;
* a setup cell reading ``INKEDU_NB_SIZE`` / ``INKEDU_NB_FAST`` (CI sets them so
  the series runs in a few minutes; see :func:`inkedu.teaching.nb_settings`);
* theory in Markdown with the paper's formulas;
* exercises: an answer cell with ``None`` to replace, then a self-check cell
  (:func:`inkedu.teaching.check`, which only reminds while the answer is None);
* solutions in a "Solutions" appendix at the end (their cells are collapsed in
  JupyterLab), each followed by the same self-check.
"""

from __future__ import annotations

import sys
from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

HERE = Path(__file__).resolve().parent

SETUP = """\
%matplotlib inline
import numpy as np
import matplotlib.pyplot as plt
import inkedu
from inkedu import InkRenderer, InkRamp, ToonRamp, orbit
from inkedu import teaching as T

SIZE, FAST = T.nb_settings()   # CI: INKEDU_NB_FAST=1 makes renders small and quick
print(f"image size {SIZE} px, fast mode: {FAST}")"""


def md(text):
    return new_markdown_cell(text.strip("\n"))


def code(text, hidden=False, tags=()):
    cell = new_code_cell(text.strip("\n"))
    if hidden:
        cell.metadata["jupyter"] = {"source_hidden": True}
    if tags:
        cell.metadata["tags"] = list(tags)
    return cell


def solution(text):
    return code(text, hidden=True, tags=("solution",))


def notebook(cells):
    nb = new_notebook(cells=cells)
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3 (ipykernel)",
                                 "language": "python"}
    nb.metadata["language_info"] = {"name": "python"}
    return nb


# =============================================================================
# 01 cartoon shading
# =============================================================================
NB1 = [
    md(r"""
# 1 · Cartoon shading: Eq. (1) and 1D ramps

**What you will learn**

* the paper's toon-shading formula, Eq. (1), and what each coefficient does;
* how a **1D texture** (a *ramp*) turns a smooth intensity into a few flat tones;
* why `GL_NEAREST` gives hard bands (the paper's Fig. 1) and `GL_LINEAR` smooth ones (Figs. 2, 3);
* that swapping the ramp swaps the style.

This is the background of the paper (its §1); the ink rendering of notebooks 2–4
is built from the same trick: *compute a number per vertex, use it as a texture coordinate*.
"""),
    code(SETUP),
    md(r"""
## Eq. (1): colour without a specular term

Per vertex $i$ the paper computes

$$C_i = a_g\,a_m + a_l\,a_m + \max(L\cdot n,\,0)\; d_l\, d_m \qquad (1)$$

| symbol | meaning |
| --- | --- |
| $a_g$ | global ambient coefficient |
| $a_l,\ d_l$ | ambient and diffuse coefficients of the (point) light |
| $a_m,\ d_m$ | ambient and diffuse coefficients of the material |
| $L$ | unit vector from the vertex to the light |
| $n$ | unit vertex normal, so $L\cdot n = \cos(\text{angle})$ |

The first two terms are a constant floor (no surface is pitch black); the last one is
Lambert's cosine law. inkedu has Eq. (1) as `inkedu.shading.toon_intensity`:
"""),
    code("""
from inkedu.shading import toon_intensity

ndotl = np.linspace(-1, 1, 401)
coeffs = dict(a_g=0.1, a_l=0.1, d_l=1.0, a_m=1.0, d_m=0.8)
C = toon_intensity(ndotl, **coeffs)

ramp3 = ToonRamp(3, filter="nearest")
fig, ax = plt.subplots(figsize=(6, 3))
ax.plot(ndotl, C, "k-", label="C from Eq. (1)")
ax.plot(ndotl, ramp3.sample(C) / 255, "tab:orange", label="after a 3-tone ramp (GL_NEAREST)")
ax.set_xlabel("L·n"); ax.set_ylabel("intensity"); ax.legend(); fig.tight_layout()
"""),
    md(r"""
## The 1D ramp

Toon shading does not draw $C_i$ directly. $C_i$ becomes a **texture coordinate** into a
tiny 1D texture: a few texels, each one flat tone. With three texels (Fig. 1: one lit tone,
two dark ones) every value of $C$ in $[0, \tfrac13)$ gets the darkest tone, and so on: the
colour boundaries on the surface are where $C$ crosses the ramp's steps.
"""),
    code("""
fig, axes = plt.subplots(1, 3, figsize=(9, 1.6))
for ax, ramp in zip(axes, [ToonRamp(3), ToonRamp(5), ToonRamp([0.15, 0.15, 0.6, 1.0])]):
    T.plot_ramp(ramp, ax=ax, title=repr(ramp))
fig.tight_layout()
"""),
    md(r"""
## On a mesh, with the coefficients on sliders

The renderer's `toon` mode evaluates Eq. (1) per vertex (the light sits at the camera
unless you move it with `light=`) and samples the 1D ramp. Move the sliders: $a_g$ and
$a_l$ lift the whole picture, $d_l d_m$ stretch the lit side. The viewer also has a mode
dropdown, orbiting by drag, and the ramp editor you will meet in notebook 4.
"""),
    code("""
from inkedu.widgets import InkViewer

vase = inkedu.data.load("vase")
toon_viewer = InkViewer(vase, mode="toon", width=SIZE, height=SIZE, elevation=10,
                        controls={"a_g": 0.1, "a_l": 0.1, "d_l": 1.0, "a_m": 1.0, "d_m": 0.8})
toon_viewer
"""),
    md(r"""
## GL_NEAREST versus GL_LINEAR

The texture *filter* decides what happens between texel centres. `GL_NEAREST` takes the
nearest texel: hard bands, the cartoon look of the paper's Fig. 1. `GL_LINEAR` blends the two
neighbours: smooth transitions, the soft look the ink passes use (Figs. 2, 3).
"""),
    code("""
view = orbit(vase, azimuth=30, elevation=10)
with InkRenderer(SIZE, SIZE) as r:
    hard = r.render(vase, mode="toon", camera=view, ramp1=ToonRamp(3, filter="nearest"))
    soft = r.render(vase, mode="toon", camera=view, ramp1=ToonRamp(3, filter="linear"))
T.show([hard, soft], ["GL_NEAREST (Fig. 1)", "GL_LINEAR (Figs. 2, 3)"]);
"""),
    md(r"""
## Swapping the ramp swaps the style

Nothing else changes: same mesh, same Eq. (1), other texture. Many tones look like a
pencil study, two tones like a woodcut, a warm paper colour like a print.
"""),
    code("""
styles = {
    "2 tones (woodcut)": ToonRamp([0.1, 1.0]),
    "8 tones (pencil)": ToonRamp(8, dark=0.45),
    "warm paper": ToonRamp(3, paper=(1.0, 0.93, 0.8)),
    "ink ramp, linear": InkRamp(stroke_width=0.3, softness=0.4),
}
with InkRenderer(SIZE, SIZE) as r:
    imgs = {name: r.render(vase, mode="toon", camera=view, ramp1=ramp) for name, ramp in styles.items()}
T.show(imgs);
"""),
    md(r"""
## Exercise 1 — Eq. (1) by hand

With $a_g = 0.1,\ a_l = 0.1,\ d_l = 1,\ a_m = 1,\ d_m = 0.8$, what is $C$ at a vertex where
the light makes an angle of 60° with the normal? Replace `None` by a number (or a NumPy
expression) and run the self-check.
"""),
    code("""
my_C = None   # your answer: C at an angle of 60 degrees
"""),
    code("""
T.check(my_C, toon_intensity(np.cos(np.radians(60)), **coeffs), what="C at 60°",
        hint="L·n is the cosine of the angle; 0.1·1 + 0.1·1 + cos 60° · 1 · 0.8")
"""),
    md(r"""
## Exercise 2 — a ramp with exactly four tones

Make a `ToonRamp` with **four** tones and render the vase with `GL_NEAREST`. Because the
filter never blends, the picture can contain only those four greys plus the paper
background. Put your image in `my_image`.
"""),
    code("""
my_image = None   # r.render(vase, mode="toon", camera=view, ramp1=...)
"""),
    code("""
T.check(my_image, what="the number of grey levels in your image",
        test=lambda img: len(np.unique(np.asarray(img)[..., 0])) <= 5,
        hint="ToonRamp(4, filter='nearest'): four tones + the background = at most 5 values")
"""),
    md(r"""
**Next:** notebook 2 puts the light at the eye and uses a *2D* ink texture: pass 1 of the
paper.

---
## Solutions
"""),
    solution("""
my_C = 0.1 * 1 + 0.1 * 1 + np.cos(np.radians(60)) * 1.0 * 0.8   # = 0.6
T.check(my_C, toon_intensity(np.cos(np.radians(60)), **coeffs), what="C at 60°")
"""),
    solution("""
with InkRenderer(SIZE, SIZE) as r:
    my_image = r.render(vase, mode="toon", camera=view, ramp1=ToonRamp(4, filter="nearest"))
T.check(my_image, what="the number of grey levels in your image",
        test=lambda img: len(np.unique(np.asarray(img)[..., 0])) <= 5)
T.show([my_image], ["four tones"]);
"""),
]

# =============================================================================
# 02 L·n texture mapping
# =============================================================================
NB2 = [
    md(r"""
# 2 · L·n texture mapping: pass 1, the silhouettes

**What you will learn**

* why the paper puts the **light at the eye**, so that $L\cdot n$ becomes $n\cdot v$;
* the paper's **2D ink texture** (Fig. 4) and how its black band becomes the **stroke width**;
* pass 1 alone — soft ink silhouettes (Fig. 5);
* what pass 1 cannot show, and so why pass 2 exists.
"""),
    code(SETUP),
    md(r"""
## Light at the eye

With the point light at the camera, $L$ is the unit view vector $v$ (from the vertex toward
the eye), so

$$L\cdot n = n\cdot v = \cos\theta,$$

$\theta$ the angle between the normal and the line of sight. Facing the viewer,
$n\cdot v \approx 1$; at the **silhouette** the surface turns away and $n\cdot v \to 0$.
So *a small value of $n\cdot v$ means "near a contour"* — no line extraction needed.
inkedu computes the per-view quantities with `Curvature.per_view`:
"""),
    code("""
rock = inkedu.data.load("rock")
curv = inkedu.curvature.compute(rock)          # normals, curvatures … (once per mesh, cached)
cam = orbit(rock, azimuth=30, elevation=15)
pv = curv.per_view(cam.position)               # n·v, k_r, D_w k_r for this camera

fig, axes = plt.subplots(1, 2, figsize=(9, 3.8))
T.plot_field(rock, pv.ndotv, camera=cam, ax=axes[0], cmap="gray", limits=(0, 1),
             title="n·v on the rock (dark = near the silhouette)")
axes[1].hist(pv.ndotv[pv.ndotv > 0], bins=50, color="0.3")
axes[1].set_xlabel("n·v of the front-facing vertices"); fig.tight_layout()
"""),
    md(r"""
## The 2D ink texture (Fig. 4)

The paper's pass 1:

1. define a 2D ink texture with `GL_LINEAR` filtering;
2. use $n\cdot v$ per vertex as the **vertical** texture coordinate $v$;
3. lighting off, texturing on, draw.

`inkedu.InkRamp` is that texture: a black band of height `stroke_width` at $v = 0$, a
smooth transition of height `softness`, then paper. The horizontal coordinate $u$ is left
free by the paper; inkedu can feed it a second signal (e.g. depth, so far strokes are
paler). **The width of the black band in the texture is the stroke width in the image**:
every pixel whose $n\cdot v$ is below `stroke_width` is solid ink.
"""),
    code("""
ramps = [InkRamp(stroke_width=w, softness=0.1) for w in (0.1, 0.25, 0.4)]
fig, axes = plt.subplots(1, 3, figsize=(9, 3))
for ax, ramp in zip(axes, ramps):
    T.plot_ramp(ramp, ax=ax, title=f"stroke_width = {ramp.stroke_width}")
fig.tight_layout()
"""),
    md(r"""
## Pass 1 alone (Fig. 5)

The `contour` mode is pass 1 by itself. Same rock, three ramps:
"""),
    code("""
with InkRenderer(SIZE, SIZE) as r:
    pass1 = [r.render(rock, mode="contour", camera=cam, ramp1=ramp) for ramp in ramps]
T.show(pass1, [f"stroke_width {ramp.stroke_width}" for ramp in ramps],
       suptitle="pass 1: n·v through the ink texture (the paper's Fig. 5)");
"""),
    md(r"""
`softness` blurs the band's edge; the *filter* matters too — `GL_NEAREST` snaps the
transition to texels, which gives the hard toon-like boundary of notebook 1.
"""),
    code("""
variants = {"soft (softness 0.5)": InkRamp(stroke_width=0.2, softness=0.5),
            "hard (softness 0)": InkRamp(stroke_width=0.2, softness=0.0),
            "3 grey tones": InkRamp(stroke_width=0.15, softness=0.5, tones=3),
            "GL_NEAREST": InkRamp(stroke_width=0.2, softness=0.5, filter="nearest")}
with InkRenderer(SIZE, SIZE) as r:
    T.show({k: r.render(rock, mode="contour", camera=cam, ramp1=v) for k, v in variants.items()});
"""),
    md(r"""
## What pass 1 cannot show

$n\cdot v$ only knows how much the surface faces you. A crease or ridge that faces the
viewer has $n\cdot v \approx 1$ on both sides and leaves **no ink**, even when it is the most
important feature of the shape. Compare pass 1 with the full two-pass rendering, where
pass 2 adds ink from curvature (notebook 3):
"""),
    code("""
vase = inkedu.data.load("vase")
vcam = orbit(vase, azimuth=20, elevation=25)
with InkRenderer(SIZE, SIZE) as r:
    only1 = r.render(vase, mode="contour", camera=vcam)
    both = r.render(vase, mode="radial", camera=vcam)
T.show([only1, both], ["pass 1 only: rings and flutes are invisible", "pass 1 × pass 2 (radial)"]);
"""),
    md(r"""
## Exercise — predict the stroke from the band

Take a **sphere** seen from far away with a hard ramp (`softness=0`). A pixel at distance
$\rho$ from the centre of the disc (radius $R$) sees the normal at angle $\theta$ with
$\sin\theta = \rho/R$, so $n\cdot v = \sqrt{1-\rho^2/R^2}$. The ink covers the ring where
$n\cdot v <$ `stroke_width` $= s$.

**What fraction of the disc's area is inked?** Write it as a formula in `s` (a Python
function). The self-check renders the sphere and measures it. (The measurement comes out
a little above the smooth-sphere answer: the mesh is made of flat triangles, $n\cdot v$ is
interpolated linearly across each one, and the disc's edge is cut into pixels — so the
check allows 15 %.)
"""),
    code("""
def my_fraction(s):
    return None    # replace by a formula in s
"""),
    code("""
sphere = inkedu.data.load("sphere")
far = orbit(sphere, distance=60.0, yfov=np.radians(3.0))   # far away: almost orthographic
s = 0.6
with InkRenderer(256, 256) as r:                  # a sphere is cheap: always 256 px
    disc, depth = r.render(sphere, mode="contour", camera=far, return_depth=True,
                           ramp1=InkRamp(stroke_width=s, softness=0.0, filter="nearest"))
inside = np.asarray(depth) > 0                    # pixels covered by the sphere
ink = np.asarray(disc)[..., 0] < 128              # pixels with ink
measured = (ink & inside).sum() / max(inside.sum(), 1)
print(f"measured inked fraction of the disc: {measured:.3f}")
T.check(my_fraction(s), measured, what="the inked fraction for s = 0.6", rtol=0.15,
        hint="the ink ring is ρ > R·sqrt(1 - s²); area fraction = 1 - ρ²/R²")
"""),
    md(r"""
**Next:** notebook 3 — radial curvature, its derivative, and pass 2.

---
## Solutions
"""),
    solution("""
def my_fraction(s):
    # ink where sqrt(1 - rho²/R²) < s, i.e. rho²/R² > 1 - s²: the outer ring of area fraction s²
    return s ** 2

T.check(my_fraction(s), measured, what="the inked fraction for s = 0.6", rtol=0.15)
"""),
]

# =============================================================================
# 03 radial curvature
# =============================================================================
NB3 = [
    md(r"""
# 3 · Radial curvature and its derivative: pass 2

**What you will learn**

* principal curvatures $k_1 \ge k_2$ and principal directions, seen on the mesh;
* how inkedu estimates them (Rusinkiewicz 2004) and how we check the estimate on a sphere and a torus;
* Euler's formula, Eq. (2), with an angle slider;
* the projected view vector $w$, the radial plane and the **radial curvature** $k_r$;
* its derivative $D_w k_r$, the signal of pass 2; the combined image (Figs. 2, 3, 7);
* how the result relates to **suggestive contours** (Fig. 8).
"""),
    code(SETUP),
    md(r"""
## Principal curvatures and directions

At a point of a smooth surface, cut with planes that contain the normal $n$. Each cut is a
curve; its curvature depends on the plane's direction. The largest and smallest of these
**normal curvatures** are the **principal curvatures** $k_1 \ge k_2$, reached along two
perpendicular **principal directions** $e_1, e_2$. Their mean $H = (k_1+k_2)/2$ and
product $K = k_1 k_2$ are the mean and Gaussian curvature. inkedu's sign convention:
outward normals, a sphere of radius $R$ has $k_1 = k_2 = +1/R$.

`inkedu.curvature.compute(mesh)` returns them per vertex (`k_max`, `k_min`, `dir_max`,
`dir_min`, `mean`, `gaussian`, and more). Below: colour = curvature, black glyphs = the
max principal direction.
"""),
    code("""
ellipsoid = inkedu.data.load("ellipsoid")
torus = inkedu.data.load("torus")
ce = inkedu.curvature.compute(ellipsoid)
ct = inkedu.curvature.compute(torus)
glyphs = 150 if FAST else 500
fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
T.plot_field(ellipsoid, ce.mean, directions=ce.dir_max, azimuth=35, elevation=30, ax=axes[0],
             cmap="viridis", n_glyphs=glyphs, normals=ce.normals,
             title="ellipsoid: mean curvature, max principal direction")
T.plot_field(torus, ct.k_min, directions=[ct.dir_max, ct.dir_min], azimuth=20, elevation=45,
             ax=axes[1], n_glyphs=glyphs, normals=ct.normals,
             title="torus: k_min (< 0 inside the hole); dir_max black, dir_min green")
fig.tight_layout()
"""),
    md(r"""
## How they are estimated (Rusinkiewicz 2004)

A mesh has no smooth surface to cut, so inkedu follows Rusinkiewicz's *Estimating
Curvatures and Their Derivatives on Triangle Meshes* (3DPVT 2004), the method of the
rtsc program that draws suggestive contours:

1. vertex normals (weighted by Max 1999), and a tangent frame per face;
2. per face, a least-squares fit of the **second fundamental form** $\mathrm{II}$ (a symmetric
   2×2 tensor) to how the normals change along the three edges: $\mathrm{II}\,e \approx \Delta n$;
3. per vertex, the faces' tensors rotated into the vertex frame and averaged, weighted by
   Voronoi areas; its eigen-decomposition gives $k_1, k_2, e_1, e_2$;
4. the same once more one order up — how the tensor changes along the edges — gives the
   **curvature-derivative tensor** $C$ (4 numbers per vertex), which $D_w k_r$ needs.

A torus ($R = 3$, $r = 1$) has exact curvatures $k_1 = 1/r$ and
$k_2 = \cos v / (R + r\cos v)$ (`inkedu.shapes.torus_curvature`). How close is the estimate?
"""),
    code("""
exact_max, exact_min = inkedu.shapes.torus_curvature(torus.vertices, R=3.0, r=1.0)
T.curvature_check(ct, exact_max, exact_min, name="torus (10,000 faces)")
"""),
    md(r"""
## Exercise 1 — the sphere

A sphere of radius $R$ is the same in every direction. What should its **mean curvature** be
for $R = 2$? Write the number; the check compares it with inkedu's estimate on a sphere of
radius 2 built by `inkedu.shapes.sphere`.
"""),
    code("""
my_mean_curvature = None     # the mean curvature of a sphere of radius 2
"""),
    code("""
sphere2 = inkedu.load_mesh(inkedu.shapes.sphere(radius=2.0, n=20))
estimated = float(np.mean(inkedu.curvature.compute(sphere2).mean))
print(f"inkedu's estimate, averaged over the sphere: {estimated:.5f}")
T.check(my_mean_curvature, estimated, what="the sphere's mean curvature", rtol=0.01,
        hint="k1 = k2 = 1/R on a sphere")
"""),
    md(r"""
## Euler's formula, Eq. (2)

Every normal curvature is a mix of the two principal ones. For the cut in direction
at angle $\varphi$ from $e_1$:

$$k(\varphi) = k_1 \cos^2\varphi + k_2 \sin^2\varphi \qquad (2)$$

Move the slider: at $\varphi = 0$ you get $k_1$, at $90°$ $k_2$; in between, on a saddle
($k_1 > 0 > k_2$) the curvature passes through zero.
"""),
    code("""
from inkedu.widgets import EulerExplorer

euler = EulerExplorer(k1=1.0, k2=-0.5, phi=30)
euler
"""),
    md(r"""
## The radial plane and the radial curvature $k_r$ (Fig. 6)

Which cut matters for a *view*? Project the view vector $v$ onto the tangent plane at the
vertex: that is $w$. The plane spanned by $w$ and $n$ — the **radial plane** — cuts the
surface in the **radial curve**, and its curvature is the **radial curvature**
$k_r = k_1\cos^2\varphi + k_2\sin^2\varphi$ with $\varphi$ the angle between $w$ and $e_1$
(Eq. (2) again). It depends on the camera: it must be recomputed for every view.

With $u = v\cdot e_1$ and $s = v\cdot e_2$ (so $w = u\,e_1 + s\,e_2$), $\cos^2\varphi = u^2/(u^2+s^2)$.
"""),
    md(r"""
## Exercise 2 — $k_r$ from Euler's formula

For the torus seen from `cam` below, compute $k_r$ at every vertex from `ct.k_max`, `ct.k_min`,
`ct.dir_max`, the normals and the view vectors — Eq. (2) with the angle between $w$ and
`dir_max`. The check compares it with `pv.kr` from inkedu where the view is not along the
normal.
"""),
    code("""
cam = orbit(torus, azimuth=20, elevation=40)
pv = ct.per_view(cam.position)
v = cam.position - torus.vertices
v /= np.linalg.norm(v, axis=1, keepdims=True)      # unit view vectors, toward the eye

my_kr = None    # (n_vertices,) array: k_max cos²φ + k_min sin²φ
"""),
    code("""
ok = np.abs(pv.ndotv) < 0.95          # where w is not tiny
T.check(None if my_kr is None else np.asarray(my_kr)[ok], pv.kr[ok], what="your k_r",
        rtol=1e-3, atol=1e-4, hint="w = v - (v·n) n; cos φ = (w·dir_max)/|w|")
"""),
    md(r"""
## $D_w k_r$: the derivative of the radial curvature

Pass 2 of the paper colours vertex $i$ with

$$C_i = a_g\,a_m + a_l\,a_m + D_w k_r(i)\; d_l\, d_m ,$$

i.e. it uses the **derivative of $k_r$ in the direction $w$** as the texture coordinate.
Following rtsc (DeCarlo et al. 2003), with the derivative tensor $C$,

$$D_w k_r = \frac{C(w,w,w)}{\|w\|^2} - 2\,(n\cdot v)\,\tau_r^2, \qquad
\tau_r = \frac{(k_2-k_1)\,u\,s}{u^2+s^2},$$

$$C(w,w,w) = u^2(u\,C_0 + 3s\,C_1) + s^2(3u\,C_2 + s\,C_3).$$

Where $k_r$ crosses zero **and** $D_w k_r > 0$ the surface is about to turn away from you:
these are **suggestive contours**, the lines an artist would draw next to real contours.
inkedu inks where $D_w k_r$ is strongly positive. Below, $k_r$ and $D_w k_r$ on the rock:
"""),
    code("""
rock = inkedu.data.load("rock")
cr = inkedu.curvature.compute(rock)
rcam = orbit(rock, azimuth=30, elevation=15)
rpv = cr.per_view(rcam.position)
L = cr.length                      # R: makes the values scale-free
fig, axes = plt.subplots(1, 2, figsize=(10, 4))
T.plot_field(rock, rpv.kr * L, camera=rcam, ax=axes[0], title="k_r · R")
T.plot_field(rock, rpv.dwkr * L**2, camera=rcam, ax=axes[1], title="D_w k_r · R²")
fig.tight_layout()
"""),
    md(r"""
## Pass 2 and the combined image (Figs. 2, 3, 7)

Pass 2 maps the scale-free value into the ink texture with
$t = \mathrm{clamp}(\text{offset} + \text{gain}\cdot\text{value})$ (`inkedu.shading.map_value`; the
default gain comes from a robust percentile of the mesh's values) and the two passes are
multiplied: ink over ink. `inkedu.figures.breakdown` shows the three images:
"""),
    code("""
from inkedu import figures

fig = figures.breakdown(rock, mode="radial", view=(30, 15), size=SIZE, antialias=not FAST)
fig
"""),
    md(r"""
## Comparison with suggestive contours (Fig. 8)

The paper claims that its $D_w k_r$ ink *approximates suggestive contours*. inkedu can draw
rtsc's suggestive-contour test ($k_r = 0$, $D_w k_r / (n\cdot v) >$ threshold) as lines
(`suggestive=True`) over the same rendering: the ink should gather around the lines.
"""),
    code("""
with InkRenderer(SIZE, SIZE) as r:
    ink = r.render(rock, mode="radial", camera=rcam)
    lines = r.render(rock, mode="radial", camera=rcam, passes="pass1", suggestive=True)
    over = r.render(rock, mode="radial", camera=rcam, suggestive=True)
T.show([ink, lines, over], ["radial ink (D_w k_r)", "contours + suggestive contours",
                            "both together (Fig. 8 vs Fig. 3)"]);
"""),
    md(r"""
**Next:** notebook 4 — the view-*independent* curvatures, side by side, with live sliders and a
speed table.

---
## Solutions
"""),
    solution("""
my_mean_curvature = 1 / 2.0     # k1 = k2 = 1/R, so H = 1/R
T.check(my_mean_curvature, estimated, what="the sphere's mean curvature", rtol=0.01)
"""),
    solution("""
n = ct.normals
w = v - np.einsum("ij,ij->i", v, n)[:, None] * n          # project v onto the tangent plane
w_len = np.linalg.norm(w, axis=1)
cos_phi = np.einsum("ij,ij->i", w, ct.dir_max) / np.maximum(w_len, 1e-12)
my_kr = ct.k_max * cos_phi**2 + ct.k_min * (1 - cos_phi**2)
T.check(np.asarray(my_kr)[ok], pv.kr[ok], what="your k_r", rtol=1e-3, atol=1e-4)
"""),
]

# =============================================================================
# 04 curvature modes
# =============================================================================
NB4 = [
    md(r"""
# 4 · Curvature modes side by side, live

**What you will learn**

* the five pass-2 signals: radial $D_w k_r$ (view-dependent) and mean, Gaussian, max and
  min principal curvature (view-independent, the paper's §3) — side by side (Figs. 9, 10);
* how the ink ramp's parameters change the picture, live in a viewer you can orbit;
* the paper's speed section, measured on **your** machine.
"""),
    code(SETUP),
    md(r"""
## Why view-independent modes?

The paper's bottleneck: computing $k_r$ and $D_w k_r$ took **50–60 % of each frame**, and it
must be redone whenever the view changes. So §3 replaces $D_w k_r$ in pass 2 by a curvature
that is computed **once** per mesh:

| mode | pass-2 value | inks (inkedu default) | paper |
| --- | --- | --- | --- |
| `radial` | $D_w k_r$ (per view) | $D_w k_r > 0$: where the surface turns away | §2.2, Figs. 2, 3, 7 |
| `mean` | $H = (k_1+k_2)/2$ | concave valleys | §3.1 |
| `gaussian` | $K = k_1 k_2$ | saddles | §3.2 |
| `max` | $k_1$ | sharp convex ridges | §3.3 |
| `min` | $k_2$ | valleys | §3.3 |

Each value is made scale-free (times the mesh radius $R$, or $R^2$) and mapped with
$t = \mathrm{clamp}(\text{offset} + \text{gain}\cdot\text{value})$. The paper's verdict: radial shows
the features best but is slowest; of the others, **mean and max look best**.
"""),
    code("""
from inkedu import figures

names = ["vase", "rock"] if FAST else ["vase", "rock", "mountain"]
fig = figures.compare(names, modes=["radial", "mean", "gaussian", "max", "min"],
                      size=160 if FAST else 320, antialias=not FAST,
                      title="pass-2 signals (the paper's Figs. 9, 10)")
fig
"""),
    md(r"""
## The viewer: orbit, switch modes, edit the ramp

The viewer draws **in your browser**: `render="auto"` runs the same ink shaders on your
computer's GPU with WebGL2, so orbiting runs at display rate and costs the server nothing
(without WebGL2 it renders in the kernel instead and says so). Drag on the image to orbit
(shift-drag pans, the wheel zooms; or use the sliders); pick a mode; edit the ink ramp:

* **stroke width** — height of the black band (pass 1: silhouette width);
* **softness** — the ink-to-paper transition; **tones** quantises it into grey levels;
* **gain** — multiplies pass 2's automatic gain: more or fewer interior strokes;
* **filter** — `linear` (GL_LINEAR, soft) or `nearest` (GL_NEAREST, hard).

The ramp strip under the sliders is the texture column the renderer samples (ink at the left).
A slider sends only the new ramp texture or uniform to the browser; nothing is re-rendered on the
server. `viewer.frame()` renders the same view in the kernel, `viewer.screenshot()` returns what
your browser shows.
"""),
    code("""
from inkedu.widgets import InkViewer

if inkedu.data.shared_mesh_path("koala_100k.obj") and not FAST:
    viewer_mesh = inkedu.load_mesh(inkedu.data.shared_mesh_path("koala_100k.obj"))
else:
    viewer_mesh = inkedu.data.load("rock")
viewer = InkViewer(viewer_mesh, mode="mean", width=SIZE, height=SIZE, render="auto")
viewer
"""),
    md(r"""
Everything the viewer does is available to code, too — useful for scripted comparisons.
"""),
    code("""
before = viewer.frame().copy()
viewer.stroke_width.value = 0.35
viewer.mode.value = "max"
after = viewer.frame()
print(viewer.state())
T.show([before, after], ["as opened", "stroke width 0.35, mode max"]);
"""),
    md(r"""
## The speed section, on your machine

The paper (Pentium IV, ATI Radeon 7500): **15 fps** for radial at 100K triangles, **25 fps**
for the view-independent modes at 100K and **20 fps** at 150K. inkedu evaluates
$n\cdot v$, $k_r$ and $D_w k_r$ in the **vertex shader** — the future work the paper names —
so its radial mode needs no CPU work per frame. The extra row "per-view on the CPU" adds
the cost of doing it the paper's way.
"""),
    code("""
if inkedu.data.shared_mesh_path("koala_100k.obj"):
    mesh_100k = inkedu.load_mesh(inkedu.data.shared_mesh_path("koala_100k.obj"))
else:
    mesh_100k = inkedu.data.load("vase")          # ~81K faces when shared/ is absent
mesh_150k = inkedu.data.load("rock_150k")
table = T.speed_table({"~100K": mesh_100k, "~150K": mesh_150k},
                      frames=3 if FAST else 30, size=SIZE if FAST else 512)
table
"""),
    md(r"""
## Exercise 1 — which modes depend on the view?

Move the camera and compute each mode's pass-2 value again: only the view-dependent
ones change. Put the names of the modes whose value changes between `cam_a` and `cam_b`
in the set `my_modes`.
"""),
    code("""
rock = inkedu.data.load("rock")
curv = inkedu.curvature.compute(rock)
cam_a, cam_b = orbit(rock, azimuth=0), orbit(rock, azimuth=90)
values = {
    "radial": lambda cam: curv.per_view(cam.position).dwkr,
    "mean": lambda cam: curv.mean,
    "gaussian": lambda cam: curv.gaussian,
    "max": lambda cam: curv.k_max,
    "min": lambda cam: curv.k_min,
}

my_modes = None     # e.g. {"mean", "min"}
"""),
    code("""
changed = {m for m, f in values.items() if not np.allclose(f(cam_a), f(cam_b))}
T.check(my_modes, changed, what="the set of view-dependent modes",
        hint="which value needs the camera position to be computed?")
"""),
    md(r"""
## Exercise 2 — set the stroke width by eye

Use the viewer (slider or code) to find a stroke width for which between 8 % and 20 % of
the image is ink (`T.dark_fraction`). Put it in `my_stroke_width`.
"""),
    code("""
my_stroke_width = None
"""),
    code("""
def ink_share(width):
    viewer.stroke_width.value = width
    return T.dark_fraction(viewer.frame())

T.check(my_stroke_width, what="the ink share of your stroke width",
        test=lambda w: 0.08 <= ink_share(w) <= 0.20,
        hint="try values between 0.05 and 0.5; print(ink_share(0.2))")
"""),
    md(r"""
**Next:** notebook 5 — your own mesh, and figures for a report.

---
## Solutions
"""),
    solution("""
my_modes = {"radial"}     # D_w k_r needs the view vector; the other four are properties of the surface
T.check(my_modes, changed, what="the set of view-dependent modes")
"""),
    solution("""
viewer.mode.value = "mean"
candidates = np.linspace(0.02, 0.6, 30)
shares = [ink_share(w) for w in candidates]
my_stroke_width = float(candidates[np.argmin(np.abs(np.array(shares) - 0.14))])
print(f"stroke width {my_stroke_width:.2f} -> {ink_share(my_stroke_width):.1%} ink")
T.check(my_stroke_width, what="the ink share of your stroke width",
        test=lambda w: 0.08 <= ink_share(w) <= 0.20)
"""),
]

# =============================================================================
# 05 your mesh and figures
# =============================================================================
NB5 = [
    md(r"""
# 5 · Your own mesh, and figures for a report

**What you will learn**

* loading any mesh file (OBJ, PLY, STL, OFF, GLB …) with `inkedu.load_mesh`;
* reading the **MeshReport**: what the loader repaired and why it matters for curvature;
* choosing modes for *your* shape, and exporting a comparison figure (PNG, PDF or SVG)
  with `inkedu.figures`.
"""),
    code(SETUP),
    md(r"""
## Load a file

Set `MESH_FILE` to your own file. By default we use a real scanned mesh when the project's
shared meshes are present, otherwise the bundled vase.
"""),
    code("""
import os, tempfile
from pathlib import Path

MESH_FILE = os.environ.get("INKEDU_NB_MESH") or inkedu.data.shared_mesh_path("spot_tri_5k.obj") \\
    or inkedu.data.path("vase")
mesh = inkedu.load_mesh(MESH_FILE)
print(inkedu.mesh.report(mesh))
"""),
    md(r"""
## What the loader repairs

Files from the wild are rarely clean: OBJ files split vertices along texture seams, STL
files store every triangle's corners separately, some faces are wound inside out. For
curvature this matters: a split vertex has no neighbours across the seam, so the
curvature there is wrong (a mesh of loose triangles has no curvature at all, only
facets); a flipped face flips a normal and with it the sign of the curvature. Let us
damage a small scholar's rock on purpose — split all its vertices like an STL file and
flip a tenth of the faces — and load it back:
"""),
    code("""
import trimesh

clean = inkedu.load_mesh(inkedu.shapes.rock(n=24, seed=7))      # 6,912 faces
F = np.asarray(clean.faces).copy()
flip = np.arange(len(F)) % 10 == 0
F[flip] = F[flip][:, ::-1]                                   # inside-out faces
soup = trimesh.Trimesh(clean.vertices[F].reshape(-1, 3),      # 3 separate corners per face
                       np.arange(3 * len(F)).reshape(-1, 3), process=False)
messy_file = Path(tempfile.mkdtemp()) / "messy_rock.stl"
soup.export(messy_file)

repaired = inkedu.load_mesh(messy_file)
report = inkedu.mesh.report(repaired)
print(report)
"""),
    code("""
raw = inkedu.load_mesh(messy_file, prepare=False)      # kept exactly as in the file
with InkRenderer(SIZE, SIZE) as r:
    imgs = [r.render(raw, mode="radial", camera=orbit(raw, 20, 25)),
            r.render(repaired, mode="radial", camera=orbit(repaired, 20, 25))]
T.show(imgs, ["as in the file (prepare=False)", "repaired by load_mesh"]);
"""),
    md(r"""
## Exercise 1 — read the report

How many vertices did the loader **merge** when reading `messy_file`? The STL stores
3 corners per face; the rock really has `len(clean.vertices)` vertices. Compute the
number from those two facts (not from the report!) and check.
"""),
    code("""
my_merged = None
"""),
    code("""
T.check(my_merged, report.merged_vertices, what="the number of merged vertices", rtol=0,
        hint="3 * number of faces  -  number of real vertices")
"""),
    md(r"""
## Pick modes for your shape

Different shapes like different signals: `mean` and `max` are the paper's favourites for
large models, `radial` gives the most view-aware strokes, `gaussian` marks saddles.
Render your mesh in all of them and choose:
"""),
    code("""
with InkRenderer(SIZE, SIZE) as r:
    cam = orbit(mesh, azimuth=30, elevation=15)
    panels = {m: r.render(mesh, mode=m, camera=cam) for m in inkedu.MODES}
T.show(panels, ncols=4, size=2.6);
"""),
    md(r"""
## Export a comparison figure

`inkedu.figures.compare` lays out meshes × modes with captions (mode, filter, frame time),
one image pixel per figure pixel; `inkedu.figures.save` writes PNG, PDF or SVG by the file
suffix.
"""),
    code("""
from inkedu import figures

out_dir = Path(os.environ.get("INKEDU_NB_OUT", tempfile.mkdtemp(prefix="inkedu-figures-")))
my_modes = ["radial", "mean", "max"]
fig = figures.compare({"my mesh": mesh}, modes=my_modes, views=[(30, 15), (-60, 10)],
                      size=160 if FAST else 384, antialias=not FAST,
                      title="my mesh in three ink modes")
path = figures.save(fig, out_dir / "my_mesh_modes.png")
print("saved", path, f"({path.stat().st_size:,} bytes)")
fig
"""),
    md(r"""
## Exercise 2 — your own figure

Export a figure of **two** meshes (your mesh and a bundled one, e.g. `"rock"`) in the two
modes you like best, as a **PDF**, into `out_dir`. Put the path returned by
`figures.save` in `my_figure`.
"""),
    code("""
my_figure = None
"""),
    code("""
T.check(my_figure, what="your figure file",
        test=lambda p: Path(p).suffix == ".pdf" and Path(p).read_bytes()[:5] == b"%PDF-",
        hint="figures.save(figures.compare([...], modes=[...]), out_dir / 'name.pdf')")
"""),
    md(r"""
That is the whole paper: an ink texture, $n\cdot v$ for the silhouettes, a curvature for the
interior, multiplied. Try `inkedu compare` and `inkedu turntable` on the command line too.

---
## Solutions
"""),
    solution("""
my_merged = 3 * len(clean.faces) - len(clean.vertices)
T.check(my_merged, report.merged_vertices, what="the number of merged vertices", rtol=0)
"""),
    solution("""
fig2 = figures.compare({"my mesh": mesh, "rock": "rock"}, modes=["mean", "max"],
                       size=160 if FAST else 320, antialias=not FAST)
my_figure = figures.save(fig2, out_dir / "two_meshes.pdf")
T.check(my_figure, what="your figure file",
        test=lambda p: Path(p).suffix == ".pdf" and Path(p).read_bytes()[:5] == b"%PDF-")
"""),
]

NOTEBOOKS = {
    "01_cartoon_shading.ipynb": NB1,
    "02_ln_texture_mapping.ipynb": NB2,
    "03_radial_curvature.ipynb": NB3,
    "04_curvature_modes.ipynb": NB4,
    "05_your_mesh_and_figures.ipynb": NB5,
}


def build() -> dict[str, str]:
    """The notebooks' JSON text by file name."""
    out = {}
    for name, cells in NOTEBOOKS.items():
        nb = notebook(cells)
        for i, cell in enumerate(nb.cells):
            cell["id"] = f"{name[:2]}-{i:02d}"  # stable ids: clean diffs
        nbformat.validate(nb)
        out[name] = nbformat.writes(nb) + "\n"
    return out


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    texts = build()
    if "--check" in argv:
        stale = [n for n, t in texts.items()
                 if not (HERE / n).exists() or (HERE / n).read_text() != t]
        if stale:
            print("out of date (run notebooks/_build.py):", ", ".join(stale))
            return 1
        print("notebooks are up to date")
        return 0
    from inkedu.io import atomic_write

    for name, text in texts.items():
        with atomic_write(HERE / name, "w") as fh:
            fh.write(text)
        print("wrote", HERE / name)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
