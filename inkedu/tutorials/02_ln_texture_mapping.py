# ---
# jupyter:
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown] slug="intro"
# # 2 · L·n texture mapping: pass 1, the silhouettes
#
# **What you will learn**
#
# * why the paper puts the **light at the eye**, so that $L\cdot n$ becomes $n\cdot v$;
# * the paper's **2D ink texture** (Fig. 4), built by hand, both of its axes;
# * pass 1 **by hand in NumPy** — $n\cdot v$ per vertex → texture coordinate → grey → image — and
#   the same picture from the GPU;
# * pass 1 alone (Fig. 5); what the texture filter and `softness` really do;
# * how wide a stroke is **on screen**: $R\,(1-\sqrt{1-s^2})$ on a sphere of radius $R$, and
#   inkedu's `min_stroke_px`;
# * what pass 1 cannot show, and so why pass 2 exists.

# %% slug="setup"
# %matplotlib inline
import matplotlib.pyplot as plt
import numpy as np

import inkedu
from inkedu import InkRamp, InkRenderer, InkStyle, orbit
from inkedu import exercises as X
from inkedu import teaching as T

SIZE, FAST = T.nb_settings()   # CI: INKEDU_NB_FAST=1 makes renders small and quick
print(f"image size {SIZE} px, fast mode: {FAST}")

# %% [markdown] slug="light-at-eye"
# ## Light at the eye
#
# With the point light at the camera, $L$ is the unit view vector $v$ (from the vertex toward
# the eye), so
#
# $$L\cdot n = n\cdot v = \cos\theta,$$
#
# $\theta$ the angle between the normal and the line of sight. Facing the viewer,
# $n\cdot v \approx 1$; at the **silhouette** the surface turns away and $n\cdot v \to 0$.
# So *a small value of $n\cdot v$ means "near a contour"* — no line extraction needed.
# inkedu computes the per-view quantities with `Curvature.per_view`:

# %% slug="ndotv"
rock = inkedu.data.load("rock")
curv = inkedu.curvature.compute(rock)          # normals, curvatures … (once per mesh, cached)
cam = orbit(rock, azimuth=30, elevation=15)
pv = curv.per_view(cam)                        # n·v, k_r, D_w k_r for this camera

fig, axes = plt.subplots(1, 2, figsize=(9, 3.8))
T.plot_field(rock, pv.ndotv, camera=cam, ax=axes[0], cmap="gray", limits=(0, 1),
             title="n·v on the rock (dark = near the silhouette)")
axes[1].hist(pv.ndotv[pv.ndotv > 0], bins=50, color="0.3")
axes[1].set_xlabel("n·v of the front-facing vertices")
fig.tight_layout()

# %% [markdown] slug="texture"
# ## The 2D ink texture (Fig. 4)
#
# The paper's pass 1:
#
# 1. define a 2D ink texture with `GL_LINEAR` filtering;
# 2. use $n\cdot v$ per vertex as the **vertical** texture coordinate $v$;
# 3. lighting off, texturing on, draw.
#
# `inkedu.InkRamp` is that texture: a black band of height `stroke_width` at $v = 0$, a
# smooth transition of height `softness`, then paper. The horizontal coordinate $u$ is left
# free by the paper; along it inkedu pales the ink by `pale`, and it can feed it a second signal
# (normalised depth with `depth_dilution`, off by default: $u = 0$), so far strokes are paler.
# **The width of the black band in the texture is the stroke width in the image**: in the paper's
# mapping every pixel whose $n\cdot v$ is below `stroke_width` is solid ink. inkedu's default
# style (`line`) adds one thing the paper does not have, `min_stroke_px = 1.5`: the fragment
# shader lowers $n\cdot v$ by 1.5 pixels' worth of its screen gradient, which widens every stroke
# by about 1.5 px so that none is thinner than that (`style="paper"` or `min_stroke_px=0` gives
# the paper's mapping).

# %% slug="texture-plot"
ramps = [InkRamp(stroke_width=w, softness=0.1) for w in (0.1, 0.25, 0.4)]
fig, axes = plt.subplots(1, 3, figsize=(9, 3))
for ax, ramp in zip(axes, ramps):
    T.plot_ramp(ramp, ax=ax, title=f"stroke_width = {ramp.stroke_width}")
fig.tight_layout()

# %% [markdown] slug="ex1"
# ## Exercise 1 — build the texture by hand, $u$ axis included
#
# The GPU stores the texture as rows of texels, **row 0 at $v = 0$** (the stroke band). An
# `InkRamp` of size $256 \times 32$ holds, in row $i$ and column $j$,
#
# * $v_i = (i + 0.5)/256$ (texel centres) and $u_j = j/31$ (first column $u = 0$, last $u = 1$);
# * the paper fraction $p = \mathrm{smoothstep}\big((v_i - \text{stroke\_width})/\text{softness}\big)$,
#   with $\mathrm{smoothstep}(x) = 3x^2 - 2x^3$ on $x$ clamped to $[0, 1]$;
# * the amount of ink $(1 - p)\,(1 - \text{pale}\cdot u_j)$: full ink in the band at $u = 0$, paler
#   toward $u = 1$;
# * the grey level $\mathrm{round}\big(255\,(1 - \text{ink})\big)$ (black ink on white paper).
#
# Build that array for the values below and put it in `my_texture`; the check compares it
# with `InkRamp(...).texture_rgb()`.

# %% slug="ex1-answer"
sw, soft, pale = 0.22, 0.12, 0.7
v = (np.arange(256) + 0.5) / 256      # one value per row
u = np.arange(32) / 31                # one value per column

my_texture = None   # (256, 32) grey levels 0..255, row i at v[i], column j at u[j]

# %% slug="ex1-check"
X.check("ink_texture", my_texture, stroke_width=sw, softness=soft, pale=pale)

# %% [markdown] slug="u-axis"
# The $u$ axis at work: with `depth_dilution`, inkedu feeds the normalised distance to the eye
# into $u$ (0 at the nearest point of the bounding sphere, 1 at the farthest), so the far side
# of the rock is drawn with the paler columns of the texture — "far pale, near dark", a rule of
# ink painting the paper's free axis can carry.

# %% slug="u-axis-render"
with InkRenderer(SIZE, SIZE) as r:
    near_dark = {f"depth_dilution = {d}": r.render(rock, mode="contour", camera=orbit(rock, 30, 40),
                                                   depth_dilution=d, pale=0.85)
                 for d in (0.0, 1.0)}
T.show(near_dark);

# %% [markdown] slug="by-hand"
# ## Pass 1 by hand, then on the GPU
#
# Everything the GPU does for pass 1 fits in a few lines of NumPy. First **per vertex**:
# $n\cdot v$ is the texture coordinate, and looking it up gives a grey per vertex
# (`InkRamp.sample` reproduces the GPU's texture lookup). Drawn per face, that is already a
# recognisable pass 1, but coarse: a triangle is either in the band or not.

# %% slug="by-hand-vertex"
ramp = InkStyle.preset("paper").ramps("contour")[0]    # the pass-1 texture of the paper style
t1 = pv.ndotv                                           # texture coordinate per vertex
grey_per_vertex = ramp.sample(t1)                       # 0..255 per vertex
T.plot_field(rock, grey_per_vertex, camera=cam, cmap="gray", limits=(0, 255), colorbar=False,
             title="grey per vertex (each face the mean of its corners)");

# %% [markdown] slug="by-hand-pixels"
# The GPU does not interpolate the greys; it interpolates the **texture coordinate** across each
# triangle (perspective-correctly) and looks the texture up **per pixel**. That is why a stroke
# can be much thinner than a triangle. `T.rasterize` is a small NumPy rasteriser (z-buffer,
# back faces culled, perspective-correct interpolation) that does exactly this:

# %% slug="by-hand-raster"
raster = T.rasterize(rock, cam, SIZE, SIZE, {"t1": t1})
numpy_pass1 = np.where(raster.mask, ramp.sample(raster["t1"]), 255).astype(np.uint8)
numpy_pass1 = np.repeat(numpy_pass1[..., None], 3, axis=2)

with InkRenderer(SIZE, SIZE) as r:
    gpu_pass1 = r.render(rock, mode="contour", camera=cam, style="paper")
T.show([numpy_pass1, gpu_pass1], ["NumPy: coordinate per pixel", "GPU: InkRenderer, style 'paper'"])
T.compare_images(numpy_pass1, gpu_pass1)

# %% [markdown] slug="by-hand-note"
# The two images agree to a grey level or so: there is nothing else in pass 1. (The `paper`
# style is used because inkedu's default, `line`, adds `min_stroke_px`, see above;
# `T.ink_numpy` is the same computation for any mode and style, pass 2 included, and notebook 3
# uses it.)
#
# ## Pass 1 alone (Fig. 5)
#
# The `contour` mode is pass 1 by itself. Same rock, three ramps:

# %% slug="fig5"
with InkRenderer(SIZE, SIZE) as r:
    pass1 = [r.render(rock, mode="contour", camera=cam, ramp1=ramp) for ramp in ramps]
T.show(pass1, [f"stroke_width {ramp.stroke_width}" for ramp in ramps],
       suptitle="pass 1: n·v through the ink texture (the paper's Fig. 5)");

# %% [markdown] slug="filters"
# ## Softness, tones and the filter
#
# `softness` blurs the band's edge; `softness=0` makes it hard, `tones` quantises it into grey
# levels. The texture *filter* hardly matters here: an `InkRamp` has 256 texels along $v$, so
# neighbouring texels differ by a grey level or two, and `GL_NEAREST` and `GL_LINEAR` give
# images that differ by at most a couple of grey levels per pixel (measured below). The hard,
# toon-like boundary of notebook 1 came from a texture with **few texels** (three); a
# few-texel ink ramp with `GL_NEAREST` gives visible steps.

# %% slug="filters-render"
variants = {"soft (softness 0.5)": InkRamp(stroke_width=0.2, softness=0.5),
            "hard (softness 0)": InkRamp(stroke_width=0.2, softness=0.0),
            "3 grey tones": InkRamp(stroke_width=0.15, softness=0.5, tones=3),
            "GL_NEAREST, 256 texels": InkRamp(stroke_width=0.2, softness=0.5, filter="nearest"),
            "GL_NEAREST, 8 texels": InkRamp(stroke_width=0.2, softness=0.5, filter="nearest", size=(8, 2))}
with InkRenderer(SIZE, SIZE) as r:
    imgs = {k: r.render(rock, mode="contour", camera=cam, ramp1=rp) for k, rp in variants.items()}
T.show(imgs)
T.compare_images(imgs["soft (softness 0.5)"], imgs["GL_NEAREST, 256 texels"],
                 labels=("GL_LINEAR", "GL_NEAREST (256 texels)"), tolerance=2)

# %% [markdown] slug="cannot"
# ## What pass 1 cannot show
#
# $n\cdot v$ only knows how much the surface faces you. A crease or ridge that faces the
# viewer has $n\cdot v \approx 1$ on both sides and leaves **no ink**, even when it is the most
# important feature of the shape. Compare pass 1 with the full two-pass rendering, where
# pass 2 adds ink from curvature (notebook 3):

# %% slug="cannot-render"
vase = inkedu.data.load("vase")
vcam = orbit(vase, azimuth=20, elevation=25)
with InkRenderer(SIZE, SIZE) as r:
    only1 = r.render(vase, mode="contour", camera=vcam)
    both = r.render(vase, mode="radial", camera=vcam)
T.show([only1, both], ["pass 1 only: rings and flutes are invisible", "pass 1 × pass 2 (radial)"]);


# %% [markdown] slug="ex2"
# ## Exercise 2 — predict the ink from the band
#
# Take a **sphere** of radius $R$ seen from far away (almost orthographic) with a hard ramp
# (`softness=0`). A pixel at distance $\rho$ from the centre of the disc sees the normal at angle
# $\theta$ with $\sin\theta = \rho/R$, so $n\cdot v = \sqrt{1-\rho^2/R^2}$. The ink covers the ring
# where $n\cdot v <$ `stroke_width` $= s$.
#
# **What fraction of the disc's area is inked?** Write it as a function of `s`. The check
# tries several values of $s$.

# %% slug="ex2-answer"
def my_fraction(s):
    return None    # replace by a formula in s


# %% slug="ex2-check"
X.check("ink_fraction", my_fraction)

# %% [markdown] slug="ex2-measure"
# Now measure it. The renders below use the bundled sphere (10,800 flat triangles) at 256 px,
# once with the paper's mapping (`min_stroke_px=0`) and once with inkedu's default. With the
# paper's mapping the measurement is within a per cent of the smooth-sphere answer (the mesh
# is made of flat triangles and the disc's edge is cut into pixels); with the default the inked
# fraction comes out clearly higher, and the reason is `min_stroke_px = 1.5`, not the
# triangles: at $s = 0.6$ it measures about 0.397 by default and 0.3625 with `min_stroke_px=0`,
# against 0.36 in theory.

# %% slug="ex2-render"
sphere = inkedu.data.load("sphere")
far = orbit(sphere, distance=60.0, yfov=np.radians(3.0))   # far away: almost orthographic
hard = InkRamp(stroke_width=0.6, softness=0.0, filter="nearest")
rows = []
with InkRenderer(256, 256) as r:                 # a sphere is cheap: always 256 px
    for msp in (0.0, 1.5):
        disc, depth = r.render(sphere, mode="contour", camera=far, return_depth=True, ramp1=hard,
                               min_stroke_px=msp)
        rows.append([f"min_stroke_px = {msp}", T.sphere_ring(disc, depth)["fraction"], 0.6**2])
T.Table(["render", "measured inked fraction", "s² (smooth sphere)"], rows,
        title="the sphere at stroke_width s = 0.6")


# %% [markdown] slug="ex3"
# ## Exercise 3 — how wide is a stroke on screen?
#
# The ring of Exercise 2 runs from $\rho = R\sqrt{1-s^2}$ to the rim $\rho = R$. Write its width
# as a function of the disc radius $R$ (in pixels) and $s$: `my_ring_width(R, s)`.

# %% slug="ex3-answer"
def my_ring_width(R, s):
    return None    # the width of the ink ring, in the units of R


# %% slug="ex3-check"
X.check("ring_width", my_ring_width)

# %% [markdown] slug="ex3-measure"
# The stroke width in the texture is fixed ($s$ in $n\cdot v$ units), but on screen it grows
# **in proportion to the object's size**: the same sphere twice as large on screen has a ring
# twice as wide. Below, the sphere is drawn at several sizes (narrower field of view = larger
# disc) and the ring is measured. With the paper's mapping the measurements follow
# $R\,(1-\sqrt{1-s^2})$; `min_stroke_px = 1.5` adds about 1.5 px to every stroke, which matters
# most where the stroke would otherwise be thinner than a pixel.

# %% slug="ex3-render"
s = 0.3
ring = InkRamp(stroke_width=s, softness=0.0, filter="nearest")
fovs = [40, 20, 10, 5, 2.5]
measured = {0.0: [], 1.5: []}
radii = []
with InkRenderer(256, 256) as r:
    for fov in fovs:
        cam_s = orbit(sphere, distance=60.0, yfov=np.radians(fov))
        for msp in measured:
            img, depth = r.render(sphere, mode="contour", camera=cam_s, return_depth=True, ramp1=ring,
                                  min_stroke_px=msp)
            m = T.sphere_ring(img, depth)
            measured[msp].append(m["width_px"])
        radii.append(m["radius_px"])
radii = np.array(radii)
fig, ax = plt.subplots(figsize=(5.5, 3.4))
ax.plot(radii, radii * (1 - np.sqrt(1 - s * s)), "k-", label="R (1 − √(1 − s²))")
ax.plot(radii, measured[0.0], "o", color="tab:blue", label="measured, min_stroke_px = 0 (the paper)")
ax.plot(radii, measured[1.5], "s", color="tab:orange", label="measured, min_stroke_px = 1.5 (inkedu's line)")
ax.set_xlabel("disc radius R on screen (px)")
ax.set_ylabel("ink ring width (px)")
ax.set_title(f"stroke width on screen, stroke_width s = {s}")
ax.legend(fontsize=8)
fig.tight_layout()

# %% [markdown] slug="next"
# **Next:** notebook 3 — radial curvature, its derivative, and pass 2.
#
# ---
# ## Solutions

# %% jupyter={"source_hidden": true} slug="ex1-solution" tags=["solution"]
x = np.clip((v - sw) / soft, 0, 1)
paper_fraction = x * x * (3 - 2 * x)                              # (256,)
ink = (1 - paper_fraction)[:, None] * (1 - pale * u)[None, :]     # (256, 32)
my_texture = np.round(255 * (1 - ink))
X.check("ink_texture", my_texture, stroke_width=sw, softness=soft, pale=pale)


# %% jupyter={"source_hidden": true} slug="ex2-solution" tags=["solution"]
def my_fraction(s):
    # ink where sqrt(1 - rho²/R²) < s, i.e. rho²/R² > 1 - s²: the outer ring of area fraction s²
    return s ** 2


X.check("ink_fraction", my_fraction)


# %% jupyter={"source_hidden": true} slug="ex3-solution" tags=["solution"]
def my_ring_width(R, s):
    return R * (1 - np.sqrt(1 - s * s))


X.check("ring_width", my_ring_width)
