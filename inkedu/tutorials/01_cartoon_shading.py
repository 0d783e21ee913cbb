# ---
# jupyter:
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown] slug="intro"
# # 1 · Cartoon shading: Eq. (1) and 1D ramps
#
# **What you will learn**
#
# * the paper's toon-shading formula, Eq. (1), and what each coefficient does;
# * how a **1D texture** (a *ramp*) turns a smooth intensity into a few flat tones;
# * why `GL_NEAREST` gives hard bands (the paper's Fig. 1) and `GL_LINEAR` smooth ones (Figs. 2, 3)
#   on a ramp of a few texels;
# * that swapping the ramp swaps the style.
#
# This is the background of the paper (its §1); the ink rendering of notebooks 2–4
# is built from the same trick: *compute a number per vertex, use it as a texture coordinate*.

# %% slug="setup"
# %matplotlib inline
import matplotlib.pyplot as plt
import numpy as np

import inkedu
from inkedu import InkRamp, InkRenderer, ToonRamp, orbit
from inkedu import exercises as X
from inkedu import teaching as T

SIZE, FAST = T.nb_settings()   # CI: INKEDU_NB_FAST=1 makes renders small and quick
print(f"image size {SIZE} px, fast mode: {FAST}")

# %% [markdown] slug="eq1"
# ## Eq. (1): colour without a specular term
#
# Per vertex $i$ the paper computes
#
# $$C_i = a_g\,a_m + a_l\,a_m + \max(L\cdot n,\,0)\; d_l\, d_m \qquad (1)$$
#
# | symbol | meaning |
# | --- | --- |
# | $a_g$ | global ambient coefficient |
# | $a_l,\ d_l$ | ambient and diffuse coefficients of the (point) light |
# | $a_m,\ d_m$ | ambient and diffuse coefficients of the material |
# | $L$ | unit vector from the vertex to the light¹ |
# | $n$ | unit vertex normal, so $L\cdot n = \cos(\text{angle})$ |
#
# The first two terms are a constant floor (no surface is pitch black); the last one is
# Lambert's cosine law. inkedu has Eq. (1) as `inkedu.shading.toon_intensity`.
#
# ¹ *The paper defines $L$ the other way round, from the light to the vertex. With that
# direction $L\cdot n$ would be negative on the lit side and $\max(L\cdot n, 0)$ would light the
# dark side, so inkedu keeps the usual convention (vertex → light), the one under which
# Eq. (1) works as the paper intends.*

# %% slug="eq1-plot"
from inkedu.shading import toon_intensity

ndotl = np.linspace(-1, 1, 401)
coeffs = dict(a_g=0.1, a_l=0.1, d_l=1.0, a_m=1.0, d_m=0.8)
C = toon_intensity(ndotl, **coeffs)

ramp3 = ToonRamp(3, filter="nearest")
fig, ax = plt.subplots(figsize=(6, 3))
ax.plot(ndotl, C, "k-", label="C from Eq. (1)")
ax.plot(ndotl, ramp3.sample(C) / 255, "tab:orange", label="after a 3-tone ramp (GL_NEAREST)")
ax.set_xlabel("L·n")
ax.set_ylabel("intensity")
ax.legend()
fig.tight_layout()

# %% [markdown] slug="ramp"
# ## The 1D ramp
#
# Toon shading does not draw $C_i$ directly. $C_i$ becomes a **texture coordinate** into a
# tiny 1D texture: a few texels, each one flat tone. With three texels (Fig. 1: one lit tone,
# two dark ones) every value of $C$ in $[0, \tfrac13)$ gets the darkest tone, and so on: the
# colour boundaries on the surface are where $C$ crosses the ramp's steps.

# %% slug="ramps-plot"
fig, axes = plt.subplots(1, 3, figsize=(9, 1.6))
for ax, ramp in zip(axes, [ToonRamp(3), ToonRamp(5), ToonRamp([0.15, 0.15, 0.6, 1.0])]):
    T.plot_ramp(ramp, ax=ax, title=repr(ramp))
fig.tight_layout()

# %% [markdown] slug="viewer-intro"
# ## On a mesh, with the coefficients on sliders
#
# The renderer's `toon` mode evaluates Eq. (1) per vertex (the light sits at the camera
# unless you move it with `light=`) and samples the 1D ramp. Move the sliders: $a_g$ and
# $a_l$ lift the whole picture, $d_l d_m$ stretch the lit side. The viewer also has a mode
# dropdown, orbiting by drag, and the ramp editor you will meet in notebook 4.

# %% slug="viewer"
from inkedu.widgets import InkViewer

vase = inkedu.data.load("vase")
toon_viewer = InkViewer(vase, mode="toon", width=SIZE, height=SIZE, elevation=10,
                        controls={"a_g": 0.1, "a_l": 0.1, "d_l": 1.0, "a_m": 1.0, "d_m": 0.8})
T.live(toon_viewer)   # the live viewer (a still of it where no kernel runs)

# %% [markdown] slug="filters"
# ## GL_NEAREST versus GL_LINEAR
#
# The texture *filter* decides what happens between texel centres. `GL_NEAREST` takes the
# nearest texel: hard bands, the cartoon look of the paper's Fig. 1. `GL_LINEAR` blends the two
# neighbours: smooth transitions, the soft look the ink passes use (Figs. 2, 3). The filter
# matters here because the ramp has only **three** texels; notebook 2 shows that on a ramp
# of 256 texels the two filters give almost the same picture.

# %% slug="filters-render"
view = orbit(vase, azimuth=30, elevation=10)
with InkRenderer(SIZE, SIZE) as r:
    hard = r.render(vase, mode="toon", camera=view, ramp1=ToonRamp(3, filter="nearest"))
    soft = r.render(vase, mode="toon", camera=view, ramp1=ToonRamp(3, filter="linear"))
T.show([hard, soft], ["GL_NEAREST (Fig. 1)", "GL_LINEAR (Figs. 2, 3)"]);

# %% [markdown] slug="styles"
# ## Swapping the ramp swaps the style
#
# Nothing else changes: same mesh, same Eq. (1), other texture. Many tones look like a
# pencil study, two tones like a woodcut, a warm paper colour like a print.

# %% slug="styles-render"
styles = {
    "2 tones (woodcut)": ToonRamp([0.1, 1.0]),
    "8 tones (pencil)": ToonRamp(8, dark=0.45),
    "warm paper": ToonRamp(3, paper=(1.0, 0.93, 0.8)),
    "ink ramp, linear": InkRamp(stroke_width=0.3, softness=0.4),
}
with InkRenderer(SIZE, SIZE) as r:
    imgs = {name: r.render(vase, mode="toon", camera=view, ramp1=ramp) for name, ramp in styles.items()}
T.show(imgs);

# %% [markdown] slug="ex1"
# ## Exercise 1 — Eq. (1) by hand
#
# With $a_g = 0.1,\ a_l = 0.1,\ d_l = 1,\ a_m = 1,\ d_m = 0.8$ (the `coeffs` above), what is
# $C$ at a vertex where the light makes an angle of 60° with the normal? Replace `None` by a
# number (or a NumPy expression) and run the self-check.

# %% slug="ex1-answer"
my_C = None   # your answer: C at an angle of 60 degrees

# %% slug="ex1-check"
X.check("c_at_60", my_C, coeffs=coeffs)

# %% [markdown] slug="ex2"
# ## Exercise 2 — a ramp with exactly four tones
#
# Make a ramp `my_ramp` that draws the vase in **exactly four** tones. The check renders the
# vase from `view` with your ramp in `toon` mode and counts the different colours on the vase
# (not on the background): it must find four. A ramp with three or five tones fails, and so
# does one whose filter blends neighbouring texels into in-between greys.

# %% slug="ex2-answer"
my_ramp = None   # a ToonRamp(...)

# %% slug="ex2-check"
X.check("four_tones", my_ramp, mesh=vase, camera=view)

# %% [markdown] slug="next"
# **Next:** notebook 2 puts the light at the eye and uses a *2D* ink texture: pass 1 of the
# paper.
#
# ---
# ## Solutions

# %% jupyter={"source_hidden": true} slug="ex1-solution" tags=["solution"]
my_C = 0.1 * 1 + 0.1 * 1 + np.cos(np.radians(60)) * 1.0 * 0.8   # a_g a_m + a_l a_m + cos 60° d_l d_m
X.check("c_at_60", my_C, coeffs=coeffs)

# %% jupyter={"source_hidden": true} slug="ex2-solution" tags=["solution"]
my_ramp = ToonRamp(4, filter="nearest")   # four texels, never blended
X.check("four_tones", my_ramp, mesh=vase, camera=view)
with InkRenderer(SIZE, SIZE) as r:
    T.show([r.render(vase, mode="toon", camera=view, ramp1=my_ramp)], ["four tones"]);
