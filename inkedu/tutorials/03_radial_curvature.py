# ---
# jupyter:
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown] slug="intro"
# # 3 · Radial curvature and its derivative: pass 2
#
# **What you will learn**
#
# * principal curvatures $k_1 \ge k_2$ and principal directions, seen on the mesh;
# * how inkedu estimates them (Rusinkiewicz 2004) and how we check the estimate on a sphere and a torus;
# * Euler's formula, Eq. (2), with an angle slider;
# * the projected view vector $w$, the radial plane and the **radial curvature** $k_r$ (Fig. 6);
# * **where $D_w k_r$ comes from**: the unnormalised $w$, the derivative tensor $C$, the geodesic
#   torsion $\tau_r$ — and a finite-difference check on the exact torus;
# * suggestive contours, exactly (DeCarlo et al. 2003), and the threshold on $D_w k_r / (n\cdot v)$;
# * pass 2: the paper's formula as `offset` and `gain`, the `paper` preset next to inkedu's `line`,
#   pass 2 in NumPy against the GPU, the combined image (Figs. 2, 3, 7);
# * **measured**: how much pass-2 ink lies near the suggestive contours (Fig. 8).

# %% slug="setup"
# %matplotlib inline
import matplotlib.pyplot as plt
import numpy as np

import inkedu
from inkedu import InkRenderer, InkStyle, orbit
from inkedu import exercises as X
from inkedu import teaching as T

SIZE, FAST = T.nb_settings()   # CI: INKEDU_NB_FAST=1 makes renders small and quick
print(f"image size {SIZE} px, fast mode: {FAST}")

# %% [markdown] slug="principal"
# ## Principal curvatures and directions
#
# At a point of a smooth surface, cut with planes that contain the normal $n$. Each cut is a
# curve; its curvature depends on the plane's direction. The largest and smallest of these
# **normal curvatures** are the **principal curvatures** $k_1 \ge k_2$, reached along two
# perpendicular **principal directions** $e_1, e_2$. Their mean $H = (k_1+k_2)/2$ and
# product $K = k_1 k_2$ are the mean and Gaussian curvature. inkedu's sign convention:
# outward normals, a sphere of radius $R$ has $k_1 = k_2 = +1/R$.
#
# `inkedu.curvature.compute(mesh)` returns them per vertex (`k_max`, `k_min`, `dir_max`,
# `dir_min`, `mean`, `gaussian`, and more). Below: colour = curvature, black glyphs = the
# max principal direction.

# %% slug="principal-plot"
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

# %% [markdown] slug="estimate"
# ## How they are estimated (Rusinkiewicz 2004)
#
# A mesh has no smooth surface to cut, so inkedu follows Rusinkiewicz's *Estimating
# Curvatures and Their Derivatives on Triangle Meshes* (3DPVT 2004), the method of the
# rtsc program that draws suggestive contours:
#
# 1. vertex normals (weighted by Max 1999), and a tangent frame per face;
# 2. per face, a least-squares fit of the **second fundamental form** $\mathrm{II}$ (a symmetric
#    2×2 tensor) to how the normals change along the three edges: $\mathrm{II}\,e \approx \Delta n$;
# 3. per vertex, the faces' tensors rotated into the vertex frame and averaged, weighted by
#    Voronoi areas; its eigen-decomposition gives $k_1, k_2, e_1, e_2$;
# 4. the same once more one order up — how the tensor changes along the edges — gives the
#    **curvature-derivative tensor** $C$ (4 numbers per vertex), which $D_w k_r$ needs.
#
# A torus ($R = 3$, $r = 1$) has exact curvatures $k_1 = 1/r$ and
# $k_2 = \cos v / (R + r\cos v)$ (`inkedu.shapes.torus_curvature`). How close is the estimate?

# %% slug="estimate-table"
exact_max, exact_min = inkedu.shapes.torus_curvature(torus.vertices, R=3.0, r=1.0)
T.curvature_check(ct, exact_max, exact_min, name="torus (10,000 faces)")

# %% [markdown] slug="ex1"
# ## Exercise 1 — the sphere
#
# A sphere of radius $R$ is the same in every direction. What is its **mean curvature** for
# $R = 2$? Write the number and check it; the cell after the check shows inkedu's estimate on a
# sphere of radius 2.

# %% slug="ex1-answer"
my_mean_curvature = None     # the mean curvature of a sphere of radius 2

# %% slug="ex1-check"
X.check("sphere_mean", my_mean_curvature)

# %% slug="ex1-estimate"
sphere2 = inkedu.load_mesh(inkedu.shapes.sphere(radius=2.0, n=20))
print(f"inkedu's estimate, averaged over the sphere: {np.mean(inkedu.curvature.compute(sphere2).mean):.5f}")

# %% [markdown] slug="euler"
# ## Euler's formula, Eq. (2)
#
# Every normal curvature is a mix of the two principal ones. For the cut in direction
# at angle $\varphi$ from $e_1$:
#
# $$k(\varphi) = k_1 \cos^2\varphi + k_2 \sin^2\varphi \qquad (2)$$
#
# Move the slider: at $\varphi = 0$ you get $k_1$, at $90°$ $k_2$; in between, on a saddle
# ($k_1 > 0 > k_2$) the curvature passes through zero.

# %% slug="euler-widget"
from inkedu.widgets import EulerExplorer

euler = EulerExplorer(k1=1.0, k2=-0.5, phi=30)
euler

# %% [markdown] slug="radial"
# ## The radial plane and the radial curvature $k_r$ (Fig. 6)
#
# Which cut matters for a *view*? Let $v$ be the unit vector from the point toward the eye and
# $\cos\theta = n\cdot v$. Project $v$ onto the tangent plane:
#
# $$w = v - (n\cdot v)\,n, \qquad |w| = \sin\theta .$$
#
# The plane spanned by $w$ and $n$ — the **radial plane** — cuts the surface in the **radial
# curve**, and its curvature is the **radial curvature** $k_r$: Euler's formula with $\varphi$
# the angle between $w$ and $e_1$. With $u = v\cdot e_1$ and $s = v\cdot e_2$ (so
# $w = u\,e_1 + s\,e_2$ and $u^2 + s^2 = \sin^2\theta$),
#
# $$k_r = \frac{k_1 u^2 + k_2 s^2}{u^2 + s^2}.$$
#
# It depends on the camera: it must be recomputed for every view. Below, the paper's Fig. 6
# drawn for the torus: $k_r$ in colour with $w$ as glyphs, and at one vertex the radial plane
# with the radial curve it cuts.

# %% slug="fig6"
cam = orbit(torus, azimuth=20, elevation=40)
pv = ct.per_view(cam)
v, w, sin_theta = T.view_vectors(ct, cam)
w_hat = w / np.maximum(sin_theta, 1e-12)[:, None]
fig = plt.figure(figsize=(11, 4.4))
ax2d = fig.add_subplot(1, 2, 1)
T.plot_field(torus, pv.kr, camera=cam, directions=w_hat, ax=ax2d, n_glyphs=glyphs, normals=ct.normals,
             title="k_r in colour, w as glyphs (the paper's Fig. 6)")
vertex = int(np.argmax(np.where(np.abs(pv.ndotv - 0.5) < 0.05, pv.kr, -np.inf)))  # seen at θ ≈ 60°, well curved
T.plot_radial_plane(torus, ct, cam, vertex, ax=fig.add_subplot(1, 2, 2, projection="3d"))
fig.tight_layout()

# %% [markdown] slug="ex2"
# ## Exercise 2 — $k_r$ from Euler's formula
#
# For the torus seen from `cam`, compute $k_r$ at every vertex from `ct.k_max`, `ct.k_min`,
# `ct.dir_max`, `ct.normals` and the unit view vectors `v` — Eq. (2) with the angle between $w$
# and `dir_max`. The check compares it with `pv.kr` from inkedu where the view is not along the
# normal.

# %% slug="ex2-answer"
v = cam.position - torus.vertices
v /= np.linalg.norm(v, axis=1, keepdims=True)      # unit view vectors, toward the eye

my_kr = None    # (n_vertices,) array: k_max cos²φ + k_min sin²φ

# %% slug="ex2-check"
X.check("kr_euler", my_kr, curv=ct, camera=cam)

# %% [markdown] slug="derive"
# ## Where $D_w k_r$ comes from
#
# The paper's pass 2 uses the **derivative of $k_r$ in the direction $w$** at each vertex. Here is
# the derivation behind the formula inkedu evaluates (`inkedu/curvature/view.py`, the same lines
# in the vertex shader, after rtsc's `compute_perview`).
#
# **1. $w$ is not a unit vector.** $D_w$ differentiates along $w$ itself, so with $\hat w = w/|w|$
#
# $$D_w k_r = |w|\,D_{\hat w} k_r = \sin\theta\; D_{\hat w} k_r ,$$
#
# which vanishes where you look straight down the normal ($\theta = 0$, $w = 0$).
#
# **2. Two things change as you move along $\hat w$.** $k_r = \mathrm{II}(\hat w, \hat w)$, and both the
# tensor $\mathrm{II}$ and the direction $\hat w$ vary over the surface:
#
# $$D_{\hat w} k_r = (D_{\hat w}\mathrm{II})(\hat w, \hat w) + 2\,\mathrm{II}(\hat w, D_{\hat w}\hat w).$$
#
# **3. The derivative tensor.** $C = D\,\mathrm{II}$ is symmetric in its three arguments, so in the
# principal frame it has four numbers, $C_0 = \partial_1 \mathrm{II}_{11}$, $C_1 = \partial_2 \mathrm{II}_{11}$,
# $C_2 = \partial_1 \mathrm{II}_{22}$, $C_3 = \partial_2 \mathrm{II}_{22}$ (`curv.dcurv`), and for
# $w = u\,e_1 + s\,e_2$
#
# $$C(w, w, w) = u^2\,(u\,C_0 + 3s\,C_1) + s^2\,(3u\,C_2 + s\,C_3) = \sin^3\theta\; C(\hat w, \hat w, \hat w).$$
#
# **4. The turning of $\hat w$: geodesic torsion.** Hold the view vector $v$ fixed (exact for an
# orthographic camera; rtsc and inkedu neglect its change along the surface, a term of order
# 1/distance for a perspective camera). With the shape operator $S$ ($D_x n = S(x)$,
# $\mathrm{II}(x, y) = S(x)\cdot y$), the tangential part of $D_{\hat w} w$ is $-(n\cdot v)\,S(\hat w)$, and
# normalising gives
#
# $$D_{\hat w}\hat w = -\cot\theta\,\big(S(\hat w) - k_r\,\hat w\big) = -\cot\theta\;\tau_r\,\hat w_\perp,
# \qquad \tau_r = \mathrm{II}(\hat w, \hat w_\perp) = \frac{(k_2 - k_1)\,u\,s}{u^2 + s^2},$$
#
# where $\hat w_\perp = n \times \hat w$ and $\tau_r$ is the **geodesic torsion** of the surface in the
# direction $\hat w$. So $2\,\mathrm{II}(\hat w, D_{\hat w}\hat w) = -2\,\tau_r^2 \cot\theta$.
#
# **5. Together**, $D_{\hat w} k_r = C(\hat w,\hat w,\hat w) - 2\,\tau_r^2\cot\theta$, and multiplying by
# $|w| = \sin\theta$:
#
# $$D_w k_r = \frac{C(w, w, w)}{|w|^2} - 2\,(n\cdot v)\,\tau_r^2 .$$
#
# Where $k_r = 0$, Euler's formula gives $\tau_r^2 = -k_1 k_2 = -K$, so there the last term is
# $+2K\cos\theta$. The estimate of $C$ on meshes is Rusinkiewicz's (3DPVT 2004); this closed form of
# $D_w k_r$, torsion term included, is the one of Rusinkiewicz 2004 and DeCarlo, Finkelstein &
# Rusinkiewicz, *Interactive rendering of suggestive contours with temporal coherence* (NPAR 2004),
# which rtsc implements — not of the 2003 suggestive-contours paper, which defines the lines.

# %% [markdown] slug="ex3"
# ## Exercise 3 — check the formula with finite differences on the exact torus
#
# On the exact torus everything is known in closed form: `inkedu.shapes.torus_frame(points)`
# gives the normals, principal directions and curvatures, `inkedu.shapes.torus_project(points)`
# moves points back onto the surface, and `T.torus_kr(points, toward_eye)` is the exact $k_r$ for an
# eye far away in the direction `toward_eye` (so $v$ is the same everywhere, as in step 4).
#
# At the 200 vertices `P` below, compute $D_w k_r$ **by central differences**: step a small
# distance $\pm h$ along the unnormalised $w$, project back onto the torus, evaluate $k_r$ there,
# and divide the difference by $2h$. Put the result in `my_dwkr`; the check compares it with the
# exact torus, and the cell after it compares both with inkedu's mesh estimate
# `per_view(...).dwkr`.

# %% slug="ex3-answer"
center = np.asarray(torus.vertices).mean(axis=0)
toward_eye = (cam.position - center) / np.linalg.norm(cam.position - center)
far_eye = center + 1e4 * toward_eye                 # the same direction, practically at infinity
pv_far = ct.per_view(far_eye)
seen = np.flatnonzero((pv_far.ndotv > 0.2) & (pv_far.ndotv < 0.95))
chosen = np.random.default_rng(0).choice(seen, 200, replace=False)
P = np.asarray(torus.vertices)[chosen]             # (200, 3) points on the torus
h = 1e-4

my_dwkr = None    # (200,) finite-difference D_w k_r at P

# %% slug="ex3-check"
X.check("dwkr_fd", my_dwkr, points=P, toward_eye=toward_eye)


# %% slug="ex3-compare"
def compare_dwkr(fd):
    """Finite differences on the exact torus against inkedu's D_w k_r on the mesh."""
    est = pv_far.dwkr[chosen]
    fig, ax = plt.subplots(figsize=(4.2, 3.6))
    ax.plot(fd, est, ".", ms=4)
    lim = np.abs(fd).max() * 1.05
    ax.plot([-lim, lim], [-lim, lim], "k-", lw=0.6)
    ax.set_xlabel("finite differences on the exact torus")
    ax.set_ylabel("inkedu: per_view(...).dwkr on the mesh")
    rel = np.median(np.abs(est - fd)) / np.median(np.abs(fd))
    ax.set_title(f"D_w k_r: median difference {rel:.1%}", fontsize=10)
    fig.tight_layout()


if my_dwkr is not None:
    compare_dwkr(my_dwkr)

# %% [markdown] slug="suggestive"
# ## $D_w k_r$ and suggestive contours
#
# DeCarlo et al. (2003) define **suggestive contours** exactly: the points where $n\cdot v$ has a
# **local minimum along $w$** — places that would become contours if the eye moved a little.
# Since (with $v$ fixed) $D_w(n\cdot v) = S(w)\cdot v = \mathrm{II}(w, w) = |w|^2 k_r$, the first derivative
# vanishes where $k_r = 0$, and the minimum condition is $D_w k_r > 0$: suggestive contours are the
# zero crossings of $k_r$ where $D_w k_r > 0$ (on the front side, $n\cdot v > 0$).
#
# rtsc draws them where $k_r$ crosses zero and $D_w k_r / (n\cdot v) > t$, with
# $t = 0.01 / \text{feature size}^2$ (`per_view(...).sc_test` is $D_w k_r/(n\cdot v) - t$). On the
# front side, dividing by $n\cdot v > 0$ keeps the sign, so the test is $D_w k_r > t\,(n\cdot v)$: the
# derivative must be positive by a margin that is largest where the surface faces you and shrinks
# toward the contour, where suggestive contours join the real ones.
#
# Pass 2 of the paper does not draw lines: it inks **regions** through the texture. inkedu's radial
# mode inks where $D_w k_r$ is strongly positive — the side on which suggestive contours lie.
# Below, $k_r$ and $D_w k_r$ on the rock, scale-free (times the mesh radius $R$, or $R^2$):

# %% slug="suggestive-plot"
rock = inkedu.data.load("rock")
cr = inkedu.curvature.compute(rock)
rcam = orbit(rock, azimuth=30, elevation=15)
rpv = cr.per_view(rcam)
L = cr.length                      # R: makes the values scale-free
fig, axes = plt.subplots(1, 2, figsize=(10, 4))
T.plot_field(rock, rpv.kr * L, camera=rcam, ax=axes[0], title="k_r · R")
T.plot_field(rock, rpv.dwkr * L**2, camera=rcam, ax=axes[1], title="D_w k_r · R²")
fig.tight_layout()
front = rpv.ndotv > 0
print(f"front-facing vertices with D_w k_r > 0: {np.mean(rpv.dwkr[front] > 0):.0%}; "
      f"passing rtsc's test D_w k_r / (n·v) > t: {np.mean(rpv.sc_test[front] > 0):.0%}")

# %% [markdown] slug="pass2"
# ## Pass 2: the paper's formula as `offset` and `gain`
#
# The paper colours vertex $i$ in pass 2 with Eq. (1) where $\max(L\cdot n, 0)$ is replaced by
# $D_w k_r(i)$, and uses the colour as the vertical texture coordinate:
#
# $$C_i = a_g\,a_m + a_l\,a_m + D_w k_r(i)\; d_l\, d_m .$$
#
# That is a straight line in the value: inkedu writes pass 2's texture coordinate as
# $t = \mathrm{clamp}(\text{offset} + \text{gain}\cdot\text{value})$, so the paper's formula is
#
# $$\text{offset} = a_g\,a_m + a_l\,a_m, \qquad \text{gain} = d_l\,d_m,$$
#
# with the value made scale-free ($D_w k_r\,R^2$). The `paper` preset does exactly that with the
# Eq. (1) coefficients of `InkStyle` ($a_g = 0.1$, $a_l = 0$, $a_m = 1$, $d_l = 1$, $d_m = 0.9$), and
# none of inkedu's additions.

# %% slug="pass2-paper"
paper, line = InkStyle.preset("paper"), InkStyle.preset("line")
offset_eq1 = paper.a_g * paper.a_m + paper.a_l * paper.a_m
gain_eq1 = paper.d_l * paper.d_m
print(f"paper preset: offset = {paper.offset:g} (a_g·a_m + a_l·a_m = {offset_eq1:g}), "
      f"gain = {paper.gain:g} (d_l·d_m = {gain_eq1:g})")

# %% [markdown] slug="ex4"
# ## Exercise 4 — the mapping for other coefficients
#
# With $a_g = 0.2,\ a_l = 0.1,\ a_m = 1,\ d_l = 1,\ d_m = 0.5$, what `offset` and `gain` reproduce the
# paper's pass-2 formula? Put the pair in `my_mapping`.

# %% slug="ex4-answer"
coefficients = dict(a_g=0.2, a_l=0.1, a_m=1.0, d_l=1.0, d_m=0.5)
my_mapping = None    # (offset, gain)

# %% slug="ex4-check"
X.check("paper_mapping", my_mapping, **coefficients)

# %% [markdown] slug="defaults"
# ## inkedu's defaults next to the paper's
#
# The paper leaves much open (the texture's profile, how values are scaled, how the passes
# combine, the sign), so inkedu's default style `line` differs from `paper` in several
# fields. Every one is a documented `InkStyle` field (`InkStyle.preset("line").describe(mode="radial")`
# lists them all, with ranges and docs); here are exactly the ones where the two presets differ,
# from those `describe()` rows:

# %% slug="defaults-table"
T.style_differences("line", "paper", mode="radial")

# %% [markdown] slug="sign"
# Two of these change the picture completely. **The sign:** read literally, with the black band at
# low coordinates, the paper's formula puts the *smallest* (most negative) $D_w k_r$ into the band:
# it inks where the radial curvature decreases toward the eye. inkedu's `line` preset inks large
# **positive** $D_w k_r$ (gain $= -1/P$, $P$ a percentile of the positive values), the side of the
# suggestive contours — that is inkedu's choice, not the paper's. **The scale:** the paper's gain
# $d_l d_m$ knows nothing of the mesh, so its band catches a large part of the surface; the
# automatic gain with a dead zone keeps only strong features.

# %% slug="sign-render"
with InkRenderer(SIZE, SIZE) as r:
    both_styles = {"style='paper' (the formula as written)": r.render(rock, mode="radial", camera=rcam,
                                                                      style="paper"),
                   "style='line' (inkedu's default)": r.render(rock, mode="radial", camera=rcam, style="line")}
T.show(both_styles, size=4.0);

# %% [markdown] slug="by-hand"
# ## Pass 2 by hand, then on the GPU
#
# As for pass 1 in notebook 2, pass 2 is a few lines of NumPy: the value per vertex, the texture
# coordinate per vertex, interpolated per pixel, looked up, and multiplied with pass 1.

# %% slug="by-hand-paper"
ramp1, ramp2 = paper.ramps("radial")
t1 = rpv.ndotv                                          # pass 1 coordinate per vertex
value = rpv.dwkr * cr.length**2                         # scale-free D_w k_r per vertex
t2 = np.clip(paper.offset + paper.gain * value, 0, 1)   # the paper's mapping
raster = T.rasterize(rock, rcam, SIZE, SIZE, {"t1": t1, "t2": t2})
c1 = ramp1.sample(raster["t1"])                         # per pixel, 0..255
c2 = ramp2.sample(raster["t2"])
by_hand = np.where(raster.mask, c1 * c2 / 255, 255).round().astype(np.uint8)
by_hand = np.repeat(by_hand[..., None], 3, axis=2)
T.show([by_hand, both_styles["style='paper' (the formula as written)"]], ["NumPy", "GPU, style='paper'"])
T.compare_images(by_hand, both_styles["style='paper' (the formula as written)"])

# %% [markdown] slug="by-hand-line"
# The `line` style adds the automatic gain, a dead zone and fade (`inkedu.shading.map_value`),
# one ring of curvature smoothing and `min_stroke_px`. `T.ink_numpy` runs the same NumPy pipeline
# with any style and mode, additions included:

# %% slug="by-hand-line-render"
numpy_line, _ = T.ink_numpy(rock, "radial", rcam, "line", width=SIZE)
T.compare_images(numpy_line, both_styles["style='line' (inkedu's default)"])

# %% [markdown] slug="breakdown"
# ## The combined image (Figs. 2, 3, 7)
#
# The paper draws two textured passes and says that together they look like an ink painting,
# but it never says how the two passes are combined. inkedu **multiplies** them (ink over ink:
# `combine="multiply"`, or `"darken"` for the darker of the two) — its choice, like the sign above.
# `inkedu.figures.breakdown` shows pass 1, pass 2 and their product:

# %% slug="breakdown-figure"
from inkedu import figures

fig = figures.breakdown(rock, mode="radial", view=(30, 15), size=SIZE, antialias=not FAST)
fig

# %% [markdown] slug="fig8"
# ## Measured: pass 2 against the suggestive contours (Fig. 8)
#
# The paper's claim: the features its $D_w k_r$ pass finds approximate suggestive contours. We can
# measure it. `T.suggestive_lines` computes rtsc's suggestive contours on the mesh (zero crossings
# of $k_r$ with the test above), `T.line_mask` draws their visible parts into pixels, and
# `T.near_lines_table` counts how much of pass 2's ink lies within 2 px of a line, against the share
# of the whole object that lies that close (what ink spread at random would give).

# %% slug="fig8-measure"
M = max(SIZE, 256)                          # measure at a resolution where 2 px is a narrow band
sc_lines = T.suggestive_lines(cr.smoothed(1), rcam)   # one set of lines (smoothed curvature) for both
cases, overlays = {}, {}
with InkRenderer(M, M) as r:
    overlays["the renderer's overlay (suggestive=True)"] = r.render(rock, mode="radial", camera=rcam,
                                                                    suggestive=True)
    for style in ("line", "paper"):
        ink2, depth = r.render(rock, mode="radial", camera=rcam, style=style, passes="pass2", return_depth=True)
        lines = T.line_mask(sc_lines, rcam, M, M, depth)
        cases[f"pass 2, style '{style}'"] = (ink2[..., 0] < 128, lines, depth > 0)
        overlays[f"pass 2 of '{style}', suggestive contours in red"] = T.overlay(ink2, {"tab:red": lines})
print(sc_lines)
T.show(overlays)
T.near_lines_table(cases, radius=2.0, title="pass-2 ink near the suggestive contours (the paper's Fig. 8)")

# %% [markdown] slug="fig8-read"
# With inkedu's sign (positive $D_w k_r$) nearly all of pass 2's ink lies within 2 px of a suggestive
# contour, far more than the share of the rock that lies that close; the literal reading of the
# paper's formula inks the other side of the lines (negative $D_w k_r$), and less of its ink lies near
# them than chance would put there.
#
# **Next:** notebook 4 — the view-*independent* curvatures, side by side, against ridge and valley
# lines, with live sliders and the speed section.
#
# ---
# ## Solutions

# %% jupyter={"source_hidden": true} slug="ex1-solution" tags=["solution"]
my_mean_curvature = 1 / 2.0     # k1 = k2 = 1/R, so H = 1/R
X.check("sphere_mean", my_mean_curvature)

# %% jupyter={"source_hidden": true} slug="ex2-solution" tags=["solution"]
n = ct.normals
w = v - np.einsum("ij,ij->i", v, n)[:, None] * n          # project v onto the tangent plane
w_len = np.linalg.norm(w, axis=1)
cos_phi = np.einsum("ij,ij->i", w, ct.dir_max) / np.maximum(w_len, 1e-12)
my_kr = ct.k_max * cos_phi**2 + ct.k_min * (1 - cos_phi**2)
X.check("kr_euler", my_kr, curv=ct, camera=cam)

# %% jupyter={"source_hidden": true} slug="ex3-solution" tags=["solution"]
n_exact = inkedu.shapes.torus_frame(P)["normals"]
w_exact = toward_eye - (n_exact @ toward_eye)[:, None] * n_exact      # unnormalised: |w| = sin θ
k_plus = T.torus_kr(inkedu.shapes.torus_project(P + h * w_exact), toward_eye)
k_minus = T.torus_kr(inkedu.shapes.torus_project(P - h * w_exact), toward_eye)
my_dwkr = (k_plus - k_minus) / (2 * h)
X.check("dwkr_fd", my_dwkr, points=P, toward_eye=toward_eye)
compare_dwkr(my_dwkr)

# %% jupyter={"source_hidden": true} slug="ex4-solution" tags=["solution"]
c = coefficients
my_mapping = (c["a_g"] * c["a_m"] + c["a_l"] * c["a_m"], c["d_l"] * c["d_m"])
X.check("paper_mapping", my_mapping, **coefficients)
