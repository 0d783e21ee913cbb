# ---
# jupyter:
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown] slug="intro"
# # 5 · Your own mesh, and figures for a report
#
# **What you will learn**
#
# * loading any mesh file (OBJ, PLY, STL, OFF, GLB …) with `inkedu.load_mesh`;
# * reading the **MeshReport**: what the loader repaired and why it matters for curvature;
# * choosing modes for *your* shape, and exporting a comparison figure (PNG, PDF or SVG)
#   with `inkedu.figures`.

# %% slug="setup"
# %matplotlib inline
import os
import tempfile
from pathlib import Path

import numpy as np

import inkedu
from inkedu import InkRenderer, orbit
from inkedu import exercises as X
from inkedu import teaching as T

SIZE, FAST = T.nb_settings()   # CI: INKEDU_NB_FAST=1 makes renders small and quick
print(f"image size {SIZE} px, fast mode: {FAST}")

# %% [markdown] slug="load"
# ## Load a file
#
# Set `MESH_FILE` to your own file (or the environment variable `INKEDU_NB_MESH`). Without one we
# use a real scanned mesh when the project's shared meshes are present (a checkout of the
# repository), otherwise the vase that ships inside the inkedu package.

# %% slug="load-mesh"
MESH_FILE = os.environ.get("INKEDU_NB_MESH") or inkedu.data.shared_mesh_path("spot_tri_5k.obj")
mesh = inkedu.load_mesh(MESH_FILE) if MESH_FILE else inkedu.data.load("vase")
print(inkedu.mesh.report(mesh))

# %% [markdown] slug="repairs"
# ## What the loader repairs
#
# Files from the wild are rarely clean: OBJ files split vertices along texture seams, STL
# files store every triangle's corners separately, some faces are wound inside out. For
# curvature this matters: a split vertex has no neighbours across the seam, so the
# curvature there is wrong (a mesh of loose triangles has no curvature at all, only
# facets); a flipped face flips a normal and with it the sign of the curvature. Let us
# damage a small scholar's rock on purpose — split all its vertices like an STL file and
# flip a tenth of the faces — and load it back:

# %% slug="repairs-damage"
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

# %% slug="repairs-render"
raw = inkedu.load_mesh(messy_file, prepare=False)      # kept exactly as in the file
with InkRenderer(SIZE, SIZE) as r:
    imgs = [r.render(raw, mode="radial", camera=orbit(raw, 20, 25)),
            r.render(repaired, mode="radial", camera=orbit(repaired, 20, 25))]
T.show(imgs, ["as in the file (prepare=False)", "repaired by load_mesh"]);

# %% [markdown] slug="ex1"
# ## Exercise 1 — read the report
#
# How many vertices did the loader **merge** when reading `messy_file`? The STL stores
# 3 corners per face; the rock really has `len(clean.vertices)` vertices. Compute the
# number from those two facts and check it against the report.

# %% slug="ex1-answer"
my_merged = None

# %% slug="ex1-check"
X.check("merged", my_merged, report=report)

# %% [markdown] slug="modes"
# ## Pick modes for your shape
#
# Different shapes like different signals: `mean` and `max` are the paper's favourites for
# large models, `radial` gives the most view-aware strokes, `gaussian` marks saddles.
# Render your mesh in all of them and choose:

# %% slug="modes-render"
with InkRenderer(SIZE, SIZE) as r:
    cam = orbit(mesh, azimuth=30, elevation=15)
    panels = {m: r.render(mesh, mode=m, camera=cam) for m in inkedu.MODES}
T.show(panels, ncols=4, size=2.6);

# %% [markdown] slug="export"
# ## Export a comparison figure
#
# `inkedu.figures.compare` lays out meshes × modes with captions (mode, filter, frame time),
# one image pixel per figure pixel; `inkedu.figures.save` writes PNG, PDF or SVG by the file
# suffix.

# %% slug="export-figure"
from inkedu import figures

out_dir = Path(os.environ.get("INKEDU_NB_OUT") or tempfile.mkdtemp(prefix="inkedu-figures-"))
out_dir.mkdir(parents=True, exist_ok=True)
my_modes = ["radial", "mean", "max"]
fig = figures.compare({"my mesh": mesh}, modes=my_modes, views=[(30, 15), (-60, 10)],
                      size=160 if FAST else 384, antialias=not FAST,
                      title="my mesh in three ink modes")
path = figures.save(fig, out_dir / "my_mesh_modes.png")
print("saved", path, f"({path.stat().st_size:,} bytes)")
fig

# %% [markdown] slug="ex2"
# ## Exercise 2 — your own figure
#
# Export a figure of **two** meshes (your mesh and a bundled one, e.g. `"rock"`) in the two
# modes you like best — one row per mesh, one column per mode, so four panels — as a **PDF**
# into `out_dir`. Put the path returned by `figures.save` in `my_figure`. The check opens the
# file: a one-page PDF with four rendered panels.

# %% slug="ex2-answer"
my_figure = None

# %% slug="ex2-check"
X.check("figure_pdf", my_figure)

# %% [markdown] slug="end"
# That is the whole method: an ink texture, $n\cdot v$ for the silhouettes, a curvature for the
# interior, and the two lookups combined. How they are combined — multiplied, ink over ink — and
# which sign of the curvature gets ink are inkedu's choices: the paper says neither (notebook 3
# shows the `paper` preset next to inkedu's `line`). Try `inkedu compare` and `inkedu turntable`
# on the command line too.
#
# ---
# ## Solutions

# %% jupyter={"source_hidden": true} slug="ex1-solution" tags=["solution"]
my_merged = 3 * len(clean.faces) - len(clean.vertices)
X.check("merged", my_merged, report=report)

# %% jupyter={"source_hidden": true} slug="ex2-solution" tags=["solution"]
fig2 = figures.compare({"my mesh": mesh, "rock": "rock"}, modes=["mean", "max"],
                       size=160 if FAST else 320, antialias=not FAST)
my_figure = figures.save(fig2, out_dir / "two_meshes.pdf")
X.check("figure_pdf", my_figure)
