# ---
# jupyter:
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown] slug="intro"
# # 6 · Ink wash (水墨): tones, wash, paper, bleed, dry brush
#
# **What you will learn**
#
# * the five ink tones (墨分五色: 焦 浓 重 淡 清) as a ramp, and a light-ink **wash of form**
#   inside the silhouette;
# * why **greys must be created first**: the density formula of watercolour rendering,
#   $c' = c - c(1-c)(d-1)$, leaves pure ink and pure paper unchanged (shown with numbers);
# * the screen-space **post pass**, one effect at a time from `line` to `wash`, each with its
#   formula and its source: paper grain and relief (fixed to the screen, seeded), bleed that
#   respects depth, edge darkening (Bousseau et al. 2006), dry brush (飞白), crease and
#   depth-discontinuity lines (Saito & Takahashi 1990), far pale, near dark (远淡近浓);
# * one effect **by hand in NumPy** on a real render's buffers, against the GPU, and the whole
#   pass against its NumPy reference;
# * the look **measured**: mid-tone share, distinct tones, paper visibility and contour coverage
#   of `line` against `wash`;
# * sliders for every effect, and your **own preset**, saved, loaded and registered.

# %% slug="setup"
# %matplotlib inline
import os
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import inkedu
from inkedu import InkRenderer, InkStyle, orbit
from inkedu import exercises as X
from inkedu import teaching as T
from inkedu.render import post_reference, program

SIZE, FAST = T.nb_settings()   # CI: INKEDU_NB_FAST=1 makes renders small and quick
print(f"image size {SIZE} px, fast mode: {FAST}")
out_dir = Path(os.environ.get("INKEDU_NB_OUT") or tempfile.mkdtemp(prefix="inkedu-styles-"))
r = InkRenderer(SIZE, SIZE)    # one renderer for the notebook: shaders and curvature are made once

# %% [markdown] slug="goal"
# ## From pen and ink to ink wash
#
# Notebooks 1–5 drew with the `line` style: black strokes on white paper. Measured on real
# scans, only 2–7 % of an object's pixels come out as mid-tones that way, and the paper is pure
# white — pen-and-ink line art, while the paper's title promises ink wash. The `wash` preset adds
# what a painter would expect: graded ink, a light wash that models form, paper with grain,
# strokes that bleed into it, dry-brush breaks and paler ink far away. The same rock, the same
# camera, the same two passes:

# %% slug="goal-render"
rock = inkedu.data.load("rock")
cam = orbit(rock, azimuth=30, elevation=15)
line_img, rock_depth = r.render(rock, mode="radial", camera=cam, style="line", return_depth=True)
wash_img = r.render(rock, mode="radial", camera=cam, style="wash")
T.show({"style 'line' (notebooks 1–5)": line_img, "style 'wash'": wash_img}, size=4);

# %% [markdown] slug="describe"
# Every difference is a field of `InkStyle` with its value, its default, where it comes from
# (`origin`) and what it does. These are all the fields `wash` changes:

# %% slug="describe-wash"
InkStyle.preset("wash").describe(only_changed=True)

# %% [markdown] slug="greys-first"
# ## Greys must be created first
#
# Watercolour renderers darken and lighten pigment with a **density** $d$ (Bousseau, Kaplan,
# Thollot & Sillion, *Interactive watercolor rendering with temporal coherence and
# abstraction*, NPAR 2006). With $c$ the paper fraction of a pixel (1 paper, 0 ink):
#
# $$c' = c\,\bigl(1 - (1-c)(d-1)\bigr) = c - c\,(1-c)\,(d-1).$$
#
# $d = 1$ changes nothing, $d > 1$ darkens, $d < 1$ lightens. Edge darkening
# ($d - 1 = E\,|\nabla c|$) and paper granulation ($d - 1 = g\,(1 - 2h)$, $h$ the paper's
# height) are both this formula. Look at its two ends:

# %% slug="density-table"
c_values = np.array([0.0, 0.25, 0.5, 0.75, 1.0])
T.Table(["d", *[f"c = {c:g}" for c in c_values]],
        [[d, *T.density(c_values, d)] for d in (0.5, 1.0, 1.5, 2.0)],
        title="c' = c − c(1 − c)(d − 1): pure ink (c = 0) and pure paper (c = 1) never change")

# %% [markdown] slug="greys-measured"
# Whatever $d$ is, ink stays ink and paper stays paper (in between, the post pass clamps $c'$ to
# $[0, 1]$). An image of black strokes on white paper has hardly any $c$ strictly between 0 and
# 1, so the modulations of watercolour have nothing to work on. Measured: the two density
# effects (`paper_grain`, `edge_darkening`, on white paper with black ink so that only the
# density acts) applied to `line`, and to `line` with the five tones and the wash that `wash`
# uses. `T.build_up` gives the styles from `line` to `wash`, one effect at a time (all values
# from the presets; the next sections go through them).

# %% slug="greys-measured-render"
steps = dict(T.build_up("line", "wash"))      # "line", "+ graded ink: five tones", "+ wash of form", ...
density_only = dict(paper_grain=0.6, edge_darkening=1.0)
rows, panels = [], {}
for label, base in (("line", steps["line"]), ("line + five tones + wash", steps["+ wash of form"])):
    before = r.render(rock, mode="radial", camera=cam, style=base)
    after = r.render(rock, mode="radial", camera=cam, style=base.replace(**density_only))
    changed = np.abs(before.astype(int) - after.astype(int)).max(axis=2) > 2
    obj = rock_depth > 0
    rows.append([label, changed[obj].mean(), T.tone_stats(before, obj)["mid"], T.tone_stats(after, obj)["mid"]])
    panels[f"{label}: + grain, edge darkening"] = after
T.show(panels, size=3.6)
T.Table(["style", "object pixels changed by > 2 levels", "mid-tones before", "mid-tones after"], rows,
        title="the same density effects on line art and on a wash")

# %% [markdown] slug="greys-read"
# On `line` the density effects touch only the soft edges of the strokes, and the share of
# mid-tones stays where it was; on the same rock with its greys created first — five tones and a
# wash — they change more than half of the object. So `wash` makes greys in the ramps first (the next
# two sections) and modulates them in the post pass afterwards.

# %% [markdown] slug="tones"
# ## The five tones (墨分五色)
#
# Ink painters grade ink into five tones — 焦 scorched, 浓 thick, 重 heavy, 淡 light, 清 clear —
# and then the paper. With `ramp_tones="five"` inkedu snaps the ramp's paper fraction $p$ (the
# smoothstep of notebook 2, $p = \mathrm{smoothstep}\big((v - \text{stroke\_width})/\text{softness}\big)$)
# down to the nearest of the five levels:
#
# $$q(p) = \max\{\ell \in \texttt{FIVE\_TONES} : \ell \le p\},\qquad q(1) = 1 .$$

# %% slug="tones-table"
T.tones_table()

# %% [markdown] slug="wash"
# ## The light-ink wash of form
#
# The tones alone still leave the inside of the silhouette white. A **wash of form** greys the
# pass-1 ramp toward the rim: with $v = n\cdot v$ the ramp coordinate,
#
# $$p_\text{wash}(v) = p(v)\,\bigl(1 - \text{wash}\cdot(1 - v)^{\text{wash\_falloff}}\bigr),$$
#
# paper where the surface faces the eye, grey where it turns away — the shading of an ink
# painting, grey times a power of the light as in Park et al.'s sumi-e (2009). `wash_layers` snaps
# the wash, too, toward the tones ($p \mathrel{+}= \text{wash\_layers}\,(q(p) - p)$): flat layered
# washes (积墨) rather than a smooth gradient. Here are the ramps' profiles and pass 1 alone:

# %% slug="wash-profiles"
v = np.linspace(0, 1, 513)
fig, ax = plt.subplots(figsize=(6, 3.0))
for label in ("line", "+ graded ink: five tones", "+ wash of form"):
    ax.plot(v, steps[label].ramps("contour")[0].sample(v) / 255, label=label)
ax.plot(v, steps["+ wash of form"].replace(wash_layers=0.0).ramps("contour")[0].sample(v) / 255, "--",
        label="+ wash of form, wash_layers = 0")
ax.set_xlabel("v = n·v (the pass-1 coordinate)")
ax.set_ylabel("grey (1 = paper)")
ax.legend(fontsize=8)
fig.tight_layout()

# %% slug="wash-render"
T.show({"five tones, no wash": r.render(rock, mode="contour", camera=cam, style=steps["+ graded ink: five tones"]),
        "wash, wash_layers = 0": r.render(rock, mode="contour", camera=cam, style=steps["+ wash of form"],
                                          wash_layers=0.0),
        "wash, wash_layers = 0.6": r.render(rock, mode="contour", camera=cam, style=steps["+ wash of form"])},
       suptitle="pass 1 alone (mode 'contour')", size=3.2);

# %% [markdown] slug="build-up"
# ## From `line` to `wash`, one effect at a time
#
# Now the greys are there, the post pass can modulate them. Each step below sets a few fields
# to their `wash` values; the last one is `wash` itself. The table says for each field where its
# formula comes from and what it does (the sections after it take the effects one by one):

# %% slug="build-up-table"
T.steps_table("line", "wash")

# %% slug="build-up-render"
built = {label: r.render(rock, mode="radial", camera=cam, style=style) for label, style in steps.items()}
T.show(built, ncols=3, size=2.8);

# %% [markdown] slug="buffers"
# ## Inside the post pass
#
# The post pass (`shaders/post.frag`) runs in the same frame, after the two passes. The ink draw
# then writes, per pixel, four bytes instead of a colour: the ink grey $c$ (paper fraction), the
# depth $z$ across the object's bounding sphere in 12 bits (0 at its front, 1 at its back; 4095 is
# the background) and the view normal (octahedral, 6 + 6 bits). `r.post_inputs()` reads them back;
# `post_reference.decode` and `post_reference.normals` unpack them. Every step of the post pass
# reads only these and a paper tile, with `texelFetch` at whole pixels — so NumPy can redo it exactly.

# %% slug="buffers-read"
wash_img = r.render(rock, mode="radial", camera=cam, style="wash")
buf = r.post_inputs()                    # ink (h, w, 4) uint8, state (uniforms), paper tile
c, z = post_reference.decode(buf["ink"])
n = post_reference.normals(buf["ink"])
T.show({"ink grey c": c, "depth z (1 = background)": z,
        "view normal (n + 1)/2": np.where(z[..., None] < 1, (n + 1) / 2, 1.0),
        "the image": wash_img}, size=2.8);

# %% [markdown] slug="paper"
# ## Paper: grain and relief, fixed to the screen, seeded
#
# `program.paper_tile(seed)` makes a 256 × 256 tileable sheet of rice paper from a seed (cloudy
# floc, fine grain and fibres, filtered on the torus so it has no seams): red = height $h$,
# green = fibres, blue = the paper lit from the upper left, $s$. The post pass reads it at
# $(x \bmod 256,\ y \bmod 256)$ of each pixel: the paper is **fixed to the screen** (a turntable is
# a model turning on paper), and the same seed gives the same bytes. Two formulas use it:
#
# * granulation (Bousseau et al. 2006's paper term; inkedu's sign and scale): pigment settles in
#   the valleys, $d = 1 + \text{paper\_grain}\,(1 - 2h)$ in the density formula above;
# * relief (MNPR's substrate lighting, Montesdeoca et al. 2018): the colour is multiplied by
#   $1 + \text{paper\_relief}\,(2s - 1)$, on blank paper too.

# %% slug="paper-tile"
tile = buf["paper"]
T.show({"height h (granulation)": tile[..., 0], "fibres (dry brush)": tile[..., 1],
        "lit paper s (relief)": tile[..., 2], "seed 7: height": program.paper_tile(7)[..., 0]}, size=2.8);

# %% slug="paper-fixed"
from scipy import ndimage

view_a, depth_a = r.render(rock, mode="radial", camera=orbit(rock, 0, 15), style="wash", return_depth=True)
view_b, depth_b = r.render(rock, mode="radial", camera=orbit(rock, 90, 15), style="wash", return_depth=True)
other_seed = r.render(rock, mode="radial", camera=orbit(rock, 0, 15), style="wash", paper_seed=7)
blank = ~ndimage.binary_dilation((depth_a > 0) | (depth_b > 0), iterations=8)   # away from ink and bleed
print(f"blank paper identical in two views: {(view_a[blank] == view_b[blank]).all(axis=1).mean():.1%}; "
      f"with paper_seed=7: {(view_a[blank] == other_seed[blank]).all(axis=1).mean():.1%}")

# %% [markdown] slug="bleed"
# ## Bleed: ink soaks into the paper, never across a nearer surface
#
# Wet ink runs into lighter paper around it. The post pass blurs the ink grey over 13 taps —
# the pixel, its four neighbours (weight 1) and eight taps on a ring of radius `bleed_px`
# (weight 0.6; the ring reaches one pixel farther where the paper is high, one less in its
# valleys) — and lets the pixel take ink from the blur, never lose it:
#
# $$c' = c - \text{bleed}\cdot\max\bigl(0,\ c - \bar c\bigr),\qquad
#   \bar c = \frac{\sum_q a_q w_q c_q}{\sum_q a_q w_q},\qquad
#   a_q = \mathrm{clamp}\bigl(2 - 100\,(z_q - z_0),\ 0,\ 1\bigr).$$
#
# $a_q$ is what makes it respect depth: a tap more than 0.02 behind the pixel gives nothing, so
# the ink of a far surface does not run over a nearer one, while a near stroke does bleed onto the
# paper and the surfaces behind it. Sources: Park et al. 2009's diffusion $I\cdot\mathrm{blur}(I)^\alpha$
# and MNPR's depth-aware bleeding; the one-sided form is inkedu's. The NumPy reference returns the
# grey before and after the bleed, so we can see exactly what it adds:

# %% slug="bleed-render"
ref, stages = post_reference.apply(buf["ink"], buf["state"], buf["paper"], return_steps=True)
T.show({"bleed = 0": r.render(rock, mode="radial", camera=cam, style="wash", bleed=0.0),
        "bleed = 0.8 (wash)": wash_img,
        "bleed = 1, bleed_px = 8": r.render(rock, mode="radial", camera=cam, style="wash", bleed=1.0, bleed_px=8.0),
        "ink the bleed adds (× 4)": np.clip(1 - 4 * (stages["c0"] - stages["bleed"]), 0, 1)}, size=2.8);

# %% [markdown] slug="edges"
# ## Edge darkening — by hand, against the GPU
#
# Pigment gathers at the edges of a wash as it dries (Bousseau et al. 2006; MNPR). The density
# is raised by the grey's gradient, from central differences of the four neighbours:
#
# $$d = 1 + E\,|\nabla c|,\qquad |\nabla c| \approx \tfrac12\sqrt{(c_{x+1} - c_{x-1})^2 + (c_{y+1} - c_{y-1})^2},
#   \qquad c' = c - c\,(1-c)\,E\,|\nabla c| .$$
#
# To redo it by hand we draw a style whose post pass does nothing else — the greys of tones and
# wash, edge darkening 3, black ink on white paper — so the GPU's image is $\mathrm{round}(255\,c')$.
# Then the same in NumPy, from the ink buffer the GPU read:

# %% slug="edges-by-hand"
only_edges = steps["+ wash of form"].replace(edge_darkening=3.0)
gpu_edges = r.render(rock, mode="radial", camera=cam, style=only_edges)
c, _ = post_reference.decode(r.post_inputs()["ink"])
cp = np.pad(c, 1, mode="edge")                    # texelFetch of a clamped coordinate repeats the border
grad = 0.5 * np.hypot(cp[1:-1, 2:] - cp[1:-1, :-2], cp[2:, 1:-1] - cp[:-2, 1:-1])
by_hand = np.round(255 * np.clip(c - c * (1 - c) * 3.0 * grad, 0, 1)).astype(np.uint8)
by_hand = np.repeat(by_hand[..., None], 3, axis=2)
T.show({"c (what the ink draw wrote)": c, "|∇c|": grad, "edge darkening in NumPy": by_hand,
        "on the GPU": gpu_edges}, size=2.8)
T.compare_images(by_hand, gpu_edges, labels=("NumPy by hand", "GPU"), tolerance=2)

# %% [markdown] slug="dry"
# ## Dry brush (飞白)
#
# A brush running dry leaves the paper's high fibres white inside a stroke. With $f$ the fibre
# channel of the paper tile and $t$ = `dry_threshold`,
#
# $$s = \mathrm{smoothstep}(t,\ t + 0.2,\ f),\qquad c' = c + \text{dry\_brush}\cdot s\cdot
#   \mathrm{clamp}(1 - 2c,\ 0,\ 1)\cdot(1 - c)\cdot(1 - \text{line}),$$
#
# so only strokes (dark, $c < \tfrac12$) break up, washes do not, and neither do the crease lines
# below. Source: MNPR's dry brush (the paper's height against a threshold); inkedu uses the
# fibres. It shows best in the thick strokes of the `xieyi` (写意, free-hand) preset:

# %% slug="dry-render"
T.show({f"dry_brush = {d:g}": r.render(rock, mode="radial", camera=cam, style="xieyi", dry_brush=d)
        for d in (0.0, InkStyle.preset("xieyi").dry_brush, 1.0)}, size=3.2);

# %% [markdown] slug="lines"
# ## Crease and depth-discontinuity lines
#
# Pass 1 inks where $n\cdot v$ is small. A CAD part's rims are **creases** — the normal jumps —
# and on flat faces $n\cdot v$ is nowhere near 0, so pass 1 leaves them white. The post pass finds
# them in its buffers, as Saito & Takahashi (1990) did with their G-buffers:
#
# * a **depth discontinuity** where the pixel is nearer than its neighbours' mean;
# * a **crease** where the normal turns across two pixels: the chord $|n_r - n_l|$ is
#   $2\sin(\theta/2)$ for a turn $\theta$.
#
# $$\Delta^2 z = \max(z_l + z_r - 2z,\ z_d + z_u - 2z),\qquad
#   e_z = \mathrm{smoothstep}\Bigl(\tfrac12,\ 1,\ \frac{\Delta^2 z}{\text{depth\_step}}\Bigr),\qquad
#   e_n = \mathrm{smoothstep}\Bigl(\tfrac12,\ 1,\ \frac{|n_r - n_l|}{2\sin(\text{crease\_deg}/2)}\Bigr),$$
#
# $$\text{line} = \text{edge\_lines}\cdot\max(e_z, e_n)\cdot(1 - \text{far\_pale}\cdot z),\qquad
#   c' = c\,(1 - \text{line}).$$
#
# A box with hard edges (`T.hard_edged` keeps each face's own normals), and a CAD scan when the
# project's shared meshes are there; contour coverage is the share of silhouette pixels under ink:

# %% slug="lines-render"
import trimesh

cad = {"box": T.hard_edged(trimesh.creation.box())}
if inkedu.data.shared_mesh_path("wingnut_6k.obj"):
    cad["wingnut"] = inkedu.load_mesh(inkedu.data.shared_mesh_path("wingnut_6k.obj"))
looks = {}
for name, mesh in cad.items():
    cad_cam = orbit(mesh, azimuth=30, elevation=25)
    for label, kw in (("line", dict(style="line")), ("wash, edge_lines = 0", dict(style="wash", edge_lines=0.0)),
                      ("wash", dict(style="wash"))):
        looks[f"{name}: {label}"] = r.render(mesh, mode="contour", camera=cad_cam, return_depth=True, **kw)
T.show({label: img for label, (img, _) in looks.items()}, ncols=3, size=2.8)
T.look_table(looks, title="crease and depth lines: contour coverage")


# %% [markdown] slug="lines-read"
# On the box pass 1 inks only the parts of the silhouette where perspective makes $n\cdot v$
# small; the wash without lines gets further (its wash greys the grazing faces, the bleed darkens
# the rims), but only the depth and crease lines ink all of it — and the box's inner edges too.

# %% [markdown] slug="far"
# ## Far pale, near dark (远淡近浓)
#
# In a landscape painting the far mountains are pale. The post pass scales the **ink** of every
# pixel it reads (so bleed and lines pale too) by the depth $z$ across the bounding sphere,
# 0 at its front and 1 at its back:
#
# $$1 - c' = (1 - c)\,(1 - \text{far\_pale}\cdot z).$$
#
# Sources: MNPR's atmospheric fade over a depth range, Park et al.'s fog. (The ramps' $u$ axis
# can carry depth as well, `depth_dilution` of notebook 2; `wash` leaves it at 0.)
#
# ## Exercise 1 — far pale by hand
#
# Write `my_far_pale(c, z, far_pale)`: the grey $c'$ (paper fraction) that the post pass gives a
# pixel of grey $c$ at depth $z$. The check compares it with the post pass's NumPy reference at
# several inputs (values the ink buffer can hold: $c = k/255$, $z = j/4095$). The cell after it
# uses your function on a scene of two identical spheres, one 4 units behind the other.

# %% slug="ex1-answer"
def my_far_pale(c, z, far_pale):
    return None    # replace by a formula in c, z and far_pale


# %% slug="ex1-check"
X.check("far_pale", my_far_pale)

# %% slug="ex1-spheres"
pair, pair_cam = T.near_and_far()
pale_only = InkStyle.preset("line").replace(far_pale=0.45)   # the post pass with far pale and nothing else
gpu_pair, pair_depth = r.render(pair, mode="contour", camera=pair_cam, style=pale_only, return_depth=True)
c_pair, z_pair = post_reference.decode(r.post_inputs()["ink"])
plain_pair = r.render(pair, mode="contour", camera=pair_cam, style="line")
T.show({"line": plain_pair, "line + far_pale = 0.45": gpu_pair}, size=3.6)
T.Table(["image", "mean ink, near sphere", "mean ink, far sphere"],
        [["line", *T.near_far_ink(plain_pair, pair_depth)], ["far_pale = 0.45", *T.near_far_ink(gpu_pair, pair_depth)]],
        title="two identical spheres (mean of 1 − grey over each one's pixels)")

# %% [markdown] slug="ex1-read"
# Without far pale the far sphere carries *more* ink per pixel than the near one: it is smaller
# on screen, and its strokes keep their minimum width in pixels (`min_stroke_px`). With
# `far_pale = 0.45` it is the paler one — and the near sphere pales a little too, since $z$ runs
# across the bounding sphere of the whole scene. Once your function passes, the next cell applies
# it to the ink buffer the GPU read and compares it with the GPU's image.

# %% slug="ex1-compare"
from IPython.display import display

if my_far_pale(0.0, 0.5, 0.45) is not None:
    mine = np.vectorize(my_far_pale)(c_pair, z_pair, 0.45)
    mine = np.repeat(np.round(255 * np.clip(mine, 0, 1)).astype(np.uint8)[..., None], 3, axis=2)
    display(T.compare_images(mine, gpu_pair, labels=("my_far_pale on the ink buffer", "GPU"), tolerance=1))

# %% [markdown] slug="reference"
# ## The whole pass against its NumPy reference
#
# `post_reference.apply` is the post pass line by line in NumPy (every step at every pixel). On
# the `wash` frame read back above, it agrees with the GPU to float32 rounding:

# %% slug="reference-compare"
T.show({"NumPy: post_reference.apply": ref, "GPU: post.frag": wash_img}, size=3.6)
T.compare_images(ref, wash_img, labels=("post_reference", "GPU"), tolerance=2)

# %% [markdown] slug="numbers"
# ## Ink wash by the numbers
#
# `bench/look.py` measures the look with four numbers (`T.look_table` uses the same functions):
# the **mid-tone share** (object pixels with grey 64–192), the **distinct tones** (grey bins of
# width 32 holding at least 1 % of the object), the **paper** (mean and standard deviation of
# the background's grey) and the **contour coverage**. The goals set for `wash`: at least 25 %
# mid-tones, 5 tones, paper mean ≥ 200 with sd ≥ 2 (paper that is there and not a flat fill),
# contour coverage ≥ 95 %; `line` keeps its look.

# %% slug="numbers-table"
if inkedu.data.shared_mesh_path("koala_100k.obj") and not FAST:
    measured = inkedu.load_mesh(inkedu.data.shared_mesh_path("koala_100k.obj"))
else:
    measured = rock
m_cam = orbit(measured, azimuth=35, elevation=15)
T.look_table({f"{style}, {mode}": r.render(measured, mode=mode, camera=m_cam, style=style, return_depth=True)
              for mode in ("radial", "mean") for style in ("line", "wash", "xieyi")},
             title="line against wash (and xieyi): the look in numbers")

# %% [markdown] slug="numbers-read"
# `line` keeps its pen-and-ink numbers — few mid-tones, pure white paper. `wash` moves half of
# the object or more into the mid-tones and puts visible paper behind it; `xieyi`'s thick strokes keep
# more solid ink and fewer mid-tones. `python bench/look.py --preset wash --meshes all --modes
# radial mean` measures every shared mesh the same way (and precision and speckle as well).

# %% [markdown] slug="viewer"
# ## Sliders
#
# Every `InkStyle` field knows its range and its doc, so the viewer builds a control for any of
# them: `controls=[...field names...]`. Orbit by dragging; the style menu switches presets (a
# viewer made after you register a preset of your own lists that one too).

# %% slug="viewer-live"
from inkedu.widgets import InkViewer

viewer = InkViewer(rock, style="wash", width=SIZE, height=SIZE,
                   controls=["wash", "paper_grain", "paper_seed", "bleed", "bleed_px", "edge_darkening",
                             "dry_brush", "edge_lines", "far_pale"])
T.live(viewer)   # the live viewer (a still of it where no kernel runs)

# %% [markdown] slug="ex2"
# ## Exercise 2 — your own preset
#
# Make an ink-wash preset of your own, starting from `wash` (or `xieyi`) with
# `InkStyle.preset(...).replace(...)`: change **at least two fields** (a new `paper_seed` and
# more or less of an effect, say — try them on the sliders). It must still be ink wash by the
# numbers: drawn on the rock in radial mode, at least 25 % mid-tones, 5 tones, paper mean ≥ 200
# and sd ≥ 2. Then
#
# 1. save it: `path = style.save(out_dir / "my_style.json")` (JSON of the fields that differ
#    from the defaults);
# 2. read it back, `InkStyle.load(path)`, and register what you read:
#    `InkStyle.register(name, loaded, "a line on what it is for")`;
# 3. put the name in `my_preset` and the path in `my_style_file`.
#
# From then on `r.render(mesh, style=name)`, a new viewer's style menu and the command line's
# `--style my_style.json` all take it.

# %% slug="ex2-answer"
my_preset = None       # the name you registered, e.g. "my_wash"
my_style_file = None   # the path style.save(...) returned

# %% slug="ex2-check"
X.check("own_preset", my_preset, file=my_style_file, mesh=rock, size=SIZE, renderer=r)


# %% [markdown] slug="end"
# That is the whole series: the paper's two texture lookups, the curvatures that drive them, and
# — beyond the paper — the tones, washes and paper of ink painting, each one a documented field you
# can switch off. On the command line: `inkedu render MESH --style wash`, `--style my_style.json`,
# `--set bleed=1`.
#
# ---
# ## Solutions

# %% jupyter={"source_hidden": true} slug="ex1-solution" tags=["solution"]
def my_far_pale(c, z, far_pale):
    return 1 - (1 - c) * (1 - far_pale * z)    # less ink far away; paper (c = 1) stays paper


X.check("far_pale", my_far_pale)
mine = np.repeat(np.round(255 * np.clip(my_far_pale(c_pair, z_pair, 0.45), 0, 1)).astype(np.uint8)[..., None], 3,
                 axis=2)
T.compare_images(mine, gpu_pair, labels=("my_far_pale on the ink buffer", "GPU"), tolerance=1)

# %% jupyter={"source_hidden": true} slug="ex2-solution" tags=["solution"]
my_style = InkStyle.preset("wash").replace(paper_seed=7, bleed=1.0, bleed_px=6.0, far_pale=0.6)
my_style_file = my_style.save(out_dir / "my_wash.json")
InkStyle.register("my_wash", InkStyle.load(my_style_file), "wash on another sheet, wetter, more distance")
my_preset = "my_wash"
print(my_style_file.read_text())
X.check("own_preset", my_preset, file=my_style_file, mesh=rock, size=SIZE, renderer=r)
T.show({"my_wash": r.render(rock, mode="radial", camera=cam, style="my_wash")}, size=3.6);
