# ---
# jupyter:
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown] slug="intro"
# # 4 · Curvature modes side by side, live
#
# **What you will learn**
#
# * the five pass-2 signals: radial $D_w k_r$ (view-dependent) and mean, Gaussian, max and
#   min principal curvature (view-independent, the paper's §3) — side by side (Figs. 9, 10);
# * the difference between inking **regions** of large curvature and drawing ridge and valley
#   **lines** — computed from the curvature-derivative tensor and measured against the max and
#   mean modes (Fig. 9);
# * how the ink ramp's parameters change the picture, live in a viewer you can orbit;
# * the paper's speed section, measured on **your** machine, and what the paper's 15 vs 25 fps
#   say about the cost of the per-view work.

# %% slug="setup"
# %matplotlib inline
import numpy as np

import inkedu
from inkedu import InkRenderer, orbit
from inkedu import exercises as X
from inkedu import teaching as T

SIZE, FAST = T.nb_settings()   # CI: INKEDU_NB_FAST=1 makes renders small and quick
print(f"image size {SIZE} px, fast mode: {FAST}")

# %% [markdown] slug="why"
# ## Why view-independent modes?
#
# The paper's bottleneck: computing $k_r$ and $D_w k_r$ took **50–60 % of each frame**, and it
# must be redone whenever the view changes. So §3 replaces $D_w k_r$ in pass 2 by a curvature
# that is computed **once** per mesh:
#
# | mode | pass-2 value | inks, with inkedu's default sign | paper |
# | --- | --- | --- | --- |
# | `radial` | $D_w k_r$ (per view) | large positive $D_w k_r$: the side of suggestive contours | §2.2, Figs. 2, 3, 7 |
# | `mean` | $H = (k_1+k_2)/2$ | regions of strongly negative $H$: concave, valley-like parts | §3.1 |
# | `gaussian` | $K = k_1 k_2$ | regions of strongly negative $K$: saddles | §3.2 |
# | `max` | $k_1$ | regions of large $k_1$: sharply bent convex parts, around ridges | §3.3 |
# | `min` | $k_2$ | regions of strongly negative $k_2$: concave parts, around valleys | §3.3 |
#
# Each value is made scale-free (times the mesh radius $R$, or $R^2$) and mapped with
# $t = \mathrm{clamp}(\text{offset} + \text{gain}\cdot\text{value})$. Every mode inks **regions** where its
# value passes a threshold — not ridge or valley *lines*; the next section draws those lines and
# measures how well the regions follow them. The paper's verdict: radial shows the features best
# but is slowest; of the others, **mean and max look best**.

# %% slug="compare"
from inkedu import figures

names = ["vase", "rock"] if FAST else ["vase", "rock", "mountain"]
fig = figures.compare(names, modes=["radial", "mean", "gaussian", "max", "min"],
                      size=160 if FAST else 320, antialias=not FAST,
                      title="pass-2 signals (the paper's Figs. 9, 10)")
fig

# %% [markdown] slug="ridges"
# ## Ridge and valley lines (Fig. 9)
#
# A **ridge** (Ohtake, Belyaev & Seidel 2004) is a line where the principal curvature of largest
# magnitude, $k_1 > 0$, is **maximal along its own principal direction** $e_1$: its derivative
# along $e_1$ crosses zero, and $|k_1|$ is large there. A **valley** is the same for a negative
# $k_1$. The derivative is one entry of the curvature-derivative tensor of notebook 3:
#
# $$D_{e_1} k_1 = C(e_1, e_1, e_1) = C_0 \quad(\texttt{dcurv[:, 0]}),\qquad
#   D_{e_2} k_2 = C(e_2, e_2, e_2) = C_3 \quad(\texttt{dcurv[:, 3]}).$$
#
# `T.ridge_lines(curv)` finds, face by face, where $C(e_1, e_1, e_1)\,e_1$ changes direction (that
# vector does not depend on the arbitrary sign of $e_1$) with the right kind of extremum, and keeps
# segments where $|k_1|$ exceeds rtsc's threshold $0.1/\text{feature size}$ — rtsc's algorithm. On the
# vase the rings are ridges and the flutes valleys:

# %% slug="ridges-compute"
vase = inkedu.data.load("vase")
vcam = orbit(vase, azimuth=20, elevation=25)
cv = inkedu.curvature.compute(vase).smoothed(1)       # the curvature the 'line' style renders with
ridges, valleys = T.ridge_lines(cv, "ridges"), T.ridge_lines(cv, "valleys")
print(ridges, valleys, sep="\n")

# %% [markdown] slug="ridges-measure"
# Now overlay them on the max and mean modes (pass 2 alone, so silhouettes do not count) and
# measure: how much of each mode's ink lies within 2 px of a ridge (max) or a valley (mean, min),
# against the share of the object that lies that close.

# %% slug="ridges-overlay"
panels, cases = {}, {}
with InkRenderer(SIZE, SIZE) as r:
    for mode, lines, colour in (("max", ridges, "tab:red"), ("mean", valleys, "tab:blue"),
                                ("min", valleys, "tab:blue")):
        ink2, depth = r.render(vase, mode=mode, camera=vcam, passes="pass2", return_depth=True)
        mask = T.line_mask(lines, vcam, SIZE, SIZE, depth)
        panels[f"{mode} mode, {lines.kind} in colour"] = T.overlay(ink2, {colour: mask})
        cases[f"{mode}-mode ink vs {lines.kind}"] = (ink2[..., 0] < 128, mask, depth > 0)
T.show(panels, size=3.6)
T.near_lines_table(cases, title="view-independent ink near ridge and valley lines (the paper's Fig. 9)")

# %% [markdown] slug="ridges-read"
# The max mode's ink gathers along the ridges and the mean and min modes' along the valleys, far
# more than chance — but as bands that cover a whole neighbourhood of the line, and also where
# the curvature is large without being extremal. That is the difference between the paper's
# region-inking and a line drawing.
#
# ## The viewer: orbit, switch modes, edit the ramp
#
# Drag on the image to orbit (or use the sliders); pick a mode; edit the ink ramp:
#
# * **stroke width** — height of the black band (pass 1: silhouette width);
# * **softness** — the ink-to-paper transition; **tones** quantises it into grey levels;
# * **gain** — multiplies pass 2's automatic gain: more or fewer interior strokes;
# * **filter** — `linear` (GL_LINEAR) or `nearest` (GL_NEAREST).
#
# The ramp strip under the sliders is the texture column the renderer samples (ink at the left).
# The readout shows the render time. Renders are **throttled**: moving a slider quickly never
# queues up work, the viewer always draws the latest state.

# %% slug="viewer"
from inkedu.widgets import InkViewer

if inkedu.data.shared_mesh_path("koala_100k.obj") and not FAST:
    viewer_mesh = inkedu.load_mesh(inkedu.data.shared_mesh_path("koala_100k.obj"))
else:
    viewer_mesh = inkedu.data.load("rock")
viewer = InkViewer(viewer_mesh, mode="mean", width=SIZE, height=SIZE)
T.live(viewer)   # the live viewer (a still of it where no kernel runs)

# %% [markdown] slug="viewer-code"
# Everything the viewer does is available to code, too — useful for scripted comparisons.

# %% slug="viewer-script"
before = viewer.frame().copy()
viewer.stroke_width.value = 0.35
viewer.mode.value = "max"
after = viewer.frame()
print(viewer.state())
T.show([before, after], ["as opened", "stroke width 0.35, mode max"]);

# %% [markdown] slug="speed"
# ## The speed section, on your machine
#
# The paper (Pentium IV, ATI Radeon 7500): **15 fps** for radial at 100K triangles, **25 fps**
# for the view-independent modes at 100K and **20 fps** at 150K. inkedu evaluates
# $n\cdot v$, $k_r$ and $D_w k_r$ in the **vertex shader** — the future work the paper names —
# so its radial mode needs no CPU work per frame. The extra row "per-view on the CPU" adds
# the cost of doing it the paper's way.

# %% slug="speed-table"
if inkedu.data.shared_mesh_path("koala_100k.obj"):
    mesh_100k = inkedu.load_mesh(inkedu.data.shared_mesh_path("koala_100k.obj"))
else:
    mesh_100k = inkedu.data.load("vase")          # ~81K faces when shared/ is absent
mesh_150k = inkedu.data.load("rock_150k")
table = T.speed_table({"~100K": mesh_100k, "~150K": mesh_150k},
                      frames=3 if FAST else 30, size=SIZE if FAST else 512)
table

# %% [markdown] slug="perview-cost"
# The per-view work itself — $n\cdot v$, $k_r$, $D_w k_r$ and the suggestive-contour test for every
# vertex, in NumPy — can be timed on its own:

# %% slug="perview-time"
curv_100k = inkedu.curvature.compute(mesh_100k)
cam_100k = orbit(mesh_100k, azimuth=30, elevation=15)
perview_ms = T.time_per_view(curv_100k, cam_100k, repeats=3 if FAST else 10)
rows_100k = [row for row in table.rows if row[0] == "~100K"]
frame_ms = float(np.median([row[4] for row in rows_100k if row[2] == "view-independent"]))
print(f"per-view work on {len(curv_100k):,} vertices: {perview_ms:.1f} ms; "
      f"a view-independent frame here: {frame_ms:.1f} ms")

# %% [markdown] slug="ex1"
# ## Exercise 1 — which modes depend on the view?
#
# Which modes' pass-2 values change when the camera moves? Put their names in the set `my_modes`
# (you may compute it — `curv.per_view(cam)` and `curv.value(mode)` give the values — or reason it
# out). The check moves a camera itself.

# %% slug="ex1-answer"
my_modes = None     # e.g. {"mean", "min"}

# %% slug="ex1-check"
X.check("view_dependent", my_modes)

# %% [markdown] slug="ex2"
# ## Exercise 2 — set the stroke width by eye
#
# Use the viewer (slider or code) to find a stroke width for which between 8 % and 20 % of
# the image is ink (`T.dark_fraction`) for the mesh of the viewer, in mode `mean`, seen from
# azimuth 30°, elevation 15° (the viewer's start). Put it in `my_stroke_width`. The check
# renders that view afresh with your stroke width, whatever state the viewer is in.

# %% slug="ex2-answer"
my_stroke_width = None

# %% slug="ex2-check"
ex2_view = orbit(viewer_mesh, azimuth=30, elevation=15)
X.check("stroke_width_share", my_stroke_width, mesh=viewer_mesh, camera=ex2_view, mode="mean", size=SIZE)

# %% [markdown] slug="ex3"
# ## Exercise 3 — what 15 vs 25 fps say about the per-view work
#
# At 100K triangles the paper's radial mode ran at 15 fps and its view-independent modes at 25 fps.
# The only difference between the two is the per-view work (for a view-independent mode the
# curvature is ready).
#
# **(a)** What share of the radial mode's frame time was the per-view work, by these numbers?
# Put it in `my_share` (a fraction between 0 and 1), and compare it with the 50–60 % the paper
# states.
#
# **(b)** Write `my_radial_fps(frame_ms, perview_ms)`: the frame rate of a radial mode done the
# paper's way, whose frame is a view-independent frame (`frame_ms`) plus the per-view work
# (`perview_ms`). The cell after the checks applies it to this machine's measurements and
# compares with the measured "per-view on the CPU" row of the table.

# %% slug="ex3-answer"
my_share = None


def my_radial_fps(frame_ms, perview_ms):
    return None


# %% slug="ex3-check"
X.check("perview_share", my_share)
X.check("radial_fps", my_radial_fps)

# %% slug="ex3-compare"
if my_radial_fps(40.0, 26.7) is not None:
    cpu_row = [row for row in rows_100k if "CPU" in row[3]]
    measured = cpu_row[0][5] if cpu_row else float("nan")
    print(f"predicted: {my_radial_fps(frame_ms, perview_ms):.1f} fps; measured (per-view on the CPU, "
          f"with its upload): {measured:.1f} fps; the paper's own ratio: {15 / 25:.2f} of the "
          f"view-independent rate, here {my_radial_fps(frame_ms, perview_ms) * frame_ms / 1000:.2f}")

# %% [markdown] slug="next"
# **Next:** notebook 5 — your own mesh, and figures for a report.
#
# ---
# ## Solutions

# %% jupyter={"source_hidden": true} slug="ex1-solution" tags=["solution"]
my_modes = {"radial"}     # D_w k_r needs the view vector; the other four are properties of the surface
X.check("view_dependent", my_modes)

# %% jupyter={"source_hidden": true} slug="ex2-solution" tags=["solution"]
candidates = np.linspace(0.02, 0.6, 12 if FAST else 30)
with InkRenderer(SIZE, SIZE) as r:
    shares = [T.dark_fraction(r.render(viewer_mesh, mode="mean", camera=ex2_view, stroke_width=w))
              for w in candidates]
my_stroke_width = float(candidates[np.argmin(np.abs(np.array(shares) - 0.14))])
print(f"stroke width {my_stroke_width:.2f} -> about {shares[np.argmin(np.abs(np.array(shares) - 0.14))]:.1%} ink")
X.check("stroke_width_share", my_stroke_width, mesh=viewer_mesh, camera=ex2_view, mode="mean", size=SIZE)

# %% jupyter={"source_hidden": true} slug="ex3-solution" tags=["solution"]
my_share = 1 - (1 / 25) / (1 / 15)       # (1/15 − 1/25) / (1/15) = 1 − 15/25 = 0.4: less than the 50–60 % stated


def my_radial_fps(frame_ms, perview_ms):
    return 1000.0 / (frame_ms + perview_ms)


X.check("perview_share", my_share)
X.check("radial_fps", my_radial_fps)
cpu_row = [row for row in rows_100k if "CPU" in row[3]]
print(f"predicted here: {my_radial_fps(frame_ms, perview_ms):.1f} fps; measured: "
      f"{cpu_row[0][5] if cpu_row else float('nan'):.1f} fps")
