"""Helpers the tutorial notebooks call, so that their cells stay short.

Nothing here is needed to render; it is the plotting and checking that the
notebooks teach with:

* :func:`show` — a row (or grid) of rendered images with titles;
* :func:`plot_ramp` — an ink / toon ramp texture with its axes explained;
* :func:`plot_field` — a per-vertex value drawn on the mesh in colour, with
  optional principal-direction glyphs (matplotlib only, no OpenGL);
* :func:`euler_kr`, :func:`plot_euler` — Euler's formula, Eq. (2);
* :func:`curvature_check` — estimated against exact principal curvatures;
* :func:`speed_table` — the paper's speed section measured on this machine;
* :class:`Table` — a small table that prints as text and shows as HTML;
* the paper's passes by hand: :func:`rasterize` (a NumPy rasteriser) and
  :func:`ink_numpy` (both passes in NumPy), :func:`compare_images` against
  the GPU, :func:`style_differences` (inkedu's defaults against the paper's);
* feature lines to measure the ink against: :func:`suggestive_lines`,
  :func:`ridge_lines`, :func:`line_mask`, :func:`near_lines`, :func:`overlay`;
* :func:`plot_radial_plane` (the paper's Fig. 6), :func:`sphere_ring`,
  :func:`time_per_view`, :func:`view_vectors`;
* :func:`copy_tutorials` — the series itself (``inkedu tutorials DIR``);
* :func:`check` — a general self-check; each exercise's own check is in
  :mod:`inkedu.exercises`.
"""

from __future__ import annotations

import html
import math

import numpy as np

from .benchmark import PAPER_FPS as _BENCH_PAPER_FPS

__all__ = [
    "show", "plot_ramp", "plot_field", "euler_kr", "plot_euler", "curvature_check",
    "speed_table", "PAPER_FPS", "Table", "dark_fraction", "nb_settings", "check", "NotQuite",
    # by hand: the paper's passes in NumPy
    "project", "rasterize", "Raster", "ink_numpy", "compare_images", "style_differences",
    # lines and measurements
    "Lines", "isolines", "suggestive_lines", "ridge_lines", "line_mask", "near_lines", "near_lines_table",
    "overlay", "sphere_ring", "time_per_view", "view_vectors", "plot_radial_plane", "radial_curve", "torus_kr", "live",
    # the series
    "tutorials_dir", "tutorial_files", "copy_tutorials", "DEFAULT_TUTORIALS_DIR",
]

#: The paper's reported frame rates by (kind, size label), e.g.
#: ``("view-dependent", "~100K"): 15.0`` — :data:`inkedu.benchmark.PAPER_FPS`
#: keyed by the labels the notebooks use.
PAPER_FPS = {(kind, f"~{n // 1000}K"): fps for (kind, n), fps in _BENCH_PAPER_FPS.items()}


def nb_settings(default_size=512):
    """The notebooks' size switches, read from the environment.

    ``INKEDU_NB_SIZE`` (pixels, default ``default_size``) and ``INKEDU_NB_FAST``
    (any non-empty value: smaller renders, fewer timed frames), which CI sets so
    the whole tutorial series runs in a few minutes.

    Returns
    -------
    (size, fast) : (int, bool)
    """
    import os

    fast = bool(os.environ.get("INKEDU_NB_FAST"))
    size = int(os.environ.get("INKEDU_NB_SIZE", 160 if fast else default_size))
    return size, fast


# --------------------------------------------------------------------- tables
class Table:
    """Rows of values with column names; prints as text, displays as HTML."""

    def __init__(self, columns, rows, title=None, note=None):
        self.columns = list(columns)
        self.rows = [list(r) for r in rows]
        self.title = title
        self.note = note

    def column(self, name):
        """All values of column ``name``."""
        i = self.columns.index(name)
        return [r[i] for r in self.rows]

    @staticmethod
    def _fmt(v):
        if isinstance(v, float):
            if math.isnan(v):
                return "—"
            return f"{v:.3g}" if abs(v) < 1e-2 or abs(v) >= 1e4 else f"{v:.2f}"
        return str(v)

    def __str__(self):
        cells = [self.columns] + [[self._fmt(v) for v in r] for r in self.rows]
        widths = [max(len(c[i]) for c in cells) for i in range(len(self.columns))]
        line = lambda c: "  ".join(s.ljust(w) for s, w in zip(c, widths))  # noqa: E731
        out = [self.title] if self.title else []
        out += [line(cells[0]), "  ".join("-" * w for w in widths)]
        out += [line(c) for c in cells[1:]]
        if self.note:
            out.append(self.note)
        return "\n".join(out)

    __repr__ = __str__

    def _repr_html_(self):
        head = "".join(f"<th>{html.escape(c)}</th>" for c in self.columns)
        body = "".join(
            "<tr>" + "".join(f"<td>{html.escape(self._fmt(v))}</td>" for v in r) + "</tr>"
            for r in self.rows
        )
        cap = f"<caption>{html.escape(self.title)}</caption>" if self.title else ""
        note = f"<p><small>{html.escape(self.note)}</small></p>" if self.note else ""
        return f"<table>{cap}<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>{note}"


# -------------------------------------------------------------------- images
def show(images, titles=None, ncols=None, size=3.2, suptitle=None):
    """Show images side by side (a grid when there are more than ``ncols``).

    Parameters
    ----------
    images : sequence of arrays, or dict title -> array
    titles : sequence of str, optional
    ncols : int, optional (default: all in one row, at most 5)
    size : float, inches per panel

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    if isinstance(images, dict):
        titles = list(images) if titles is None else titles
        images = list(images.values())
    images = list(images)
    n = len(images)
    ncols = ncols or min(n, 5)
    nrows = math.ceil(n / ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(size * ncols, size * nrows + 0.3),
                             squeeze=False)
    for i, ax in enumerate(axes.flat):
        ax.set_axis_off()
        if i < n:
            img = np.asarray(images[i])
            ax.imshow(img, cmap="gray" if img.ndim == 2 else None, vmin=0,
                      vmax=255 if img.dtype == np.uint8 else 1)
            if titles is not None and i < len(titles):
                ax.set_title(titles[i], fontsize=10)
    if suptitle:
        fig.suptitle(suptitle)
    fig.tight_layout()
    return fig


def dark_fraction(image, threshold=128) -> float:
    """Fraction of pixels darker than ``threshold`` (how much ink is on the paper)."""
    img = np.asarray(image)
    if img.ndim == 3:
        img = img[..., :3].mean(axis=2)
    return float((img < threshold).mean())


def plot_ramp(ramp, ax=None, title=None):
    """Draw a ramp texture as the renderer samples it.

    For a 2D ink texture the vertical axis is ``v``, the texture coordinate
    that ``L·n`` (pass 1) or the curvature value (pass 2) drives; the black
    band at small ``v`` is the stroke.  A 1D toon ramp is drawn as a strip.
    """
    import matplotlib.pyplot as plt

    img = np.asarray(ramp.image() if hasattr(ramp, "image") else ramp)
    if ax is None:
        _, ax = plt.subplots(figsize=(3.2, 3.0))
    if img.ndim == 3 and img.shape[2] >= 3:
        img = img[..., :3]
    elif img.ndim == 3:
        img = img[..., 0]
    vmax = 255 if img.dtype == np.uint8 else 1
    if img.ndim == 1 or (img.ndim >= 2 and img.shape[0] == 1):
        strip = img.reshape(1, -1, *img.shape[2:]) if img.ndim != 1 else img[None, :]
        ax.imshow(strip, cmap="gray", vmin=0, vmax=vmax, aspect="auto",
                  extent=(0, 1, 0, 1), interpolation="nearest")
        ax.set_yticks([])
        ax.set_xlabel("texture coordinate t (e.g. L·n)")
    else:
        # image() has v = 1 (paper) in its top row: draw it with v pointing up
        ax.imshow(img, cmap="gray", vmin=0, vmax=vmax, origin="upper",
                  extent=(0, 1, 0, 1), interpolation="nearest", aspect="auto")
        ax.set_xlabel("u (second signal, optional)")
        ax.set_ylabel("v  (L·n or curvature → t)")
    if title is None:
        name = type(ramp).__name__ if hasattr(ramp, "image") else "ramp"
        title = name
    ax.set_title(title, fontsize=10)
    return ax


# ------------------------------------------------------------ mesh plotting
def _view_matrix(camera):
    pose = np.asarray(camera.pose, float)
    return np.linalg.inv(pose)


def _project(camera, points):
    """World points -> (x, y) in normalised image units and depth (positive, in front)."""
    view = _view_matrix(camera)
    p = points @ view[:3, :3].T + view[:3, 3]
    depth = -p[:, 2]
    f = 1.0 / math.tan(float(getattr(camera, "yfov", math.radians(40))) / 2.0)
    d = np.maximum(depth, 1e-9)
    return np.column_stack([f * p[:, 0] / d, f * p[:, 1] / d]), depth


def plot_field(mesh, values=None, *, azimuth=30.0, elevation=20.0, camera=None,
               directions=None, ax=None, cmap="coolwarm", symmetric=None, clip=98.0, limits=None,
               n_glyphs=500, glyph_length=None, title=None, colorbar=True, normals=None):
    """Draw a per-vertex value on the mesh in colour, optionally with direction glyphs.

    This is a small matplotlib "renderer" (painter's algorithm with back faces
    removed), independent of OpenGL, for teaching: it shows *what the numbers
    are* on the surface, e.g. the mean curvature in colour and the maximum
    principal direction as short line segments.

    Parameters
    ----------
    mesh : trimesh.Trimesh
    values : (n_vertices,) array, optional
        Colour per vertex (faces get the mean of their corners).  None: grey shading.
    azimuth, elevation : float
        Orbit angles (degrees) when ``camera`` is not given.
    camera : inkedu.Camera, optional
    directions : (n_vertices, 3) array or sequence of them, optional
        Tangent directions to draw as glyphs (e.g. ``curv.dir_max``), at up to
        ``n_glyphs`` visible vertices.  Glyphs are unsigned line segments.
    cmap : str
    symmetric : bool, optional
        Centre the colour scale on zero (default: when values change sign).
    clip : float
        Percentile of ``|values|`` used as the colour limit (robust to spikes).
    limits : (float, float), optional
        Explicit colour limits (override ``symmetric`` and ``clip``).
    normals : (n_vertices, 3), optional
        Vertex normals for the glyph visibility test (default ``mesh.vertex_normals``).

    Returns
    -------
    matplotlib.axes.Axes
    """
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection, PolyCollection

    from .camera import orbit

    cam = camera if camera is not None else orbit(mesh, azimuth=azimuth, elevation=elevation)
    V = np.asarray(mesh.vertices, float)
    F = np.asarray(mesh.faces)
    xy, depth = _project(cam, V)
    eye = np.asarray(cam.position, float)

    tri = V[F]
    fn = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    centre = tri.mean(axis=1)
    facing = np.einsum("ij,ij->i", fn, eye - centre) > 0
    order = np.argsort(-depth[F].mean(axis=1)[facing])
    keep = np.flatnonzero(facing)[order]

    if ax is None:
        _, ax = plt.subplots(figsize=(4.5, 4.2))
    polys = xy[F[keep]]
    if values is not None:
        vals = np.asarray(values, float)
        fv = vals[F[keep]].mean(axis=1)
        finite = np.isfinite(vals)
        lim = float(np.percentile(np.abs(vals[finite]), clip)) if finite.any() else 1.0
        lim = lim or 1.0
        sym = (vals[finite].min() < 0 < vals[finite].max()) if symmetric is None else symmetric
        vmin, vmax = (-lim, lim) if sym else (float(np.percentile(vals[finite], 100 - clip)), lim)
        if limits is not None:
            vmin, vmax = (float(x) for x in limits)
        if vmax <= vmin:
            vmin, vmax = vmin - 1.0, vmax + 1.0
        coll = PolyCollection(polys, array=fv, cmap=cmap, edgecolors="face", linewidths=0.2)
        coll.set_clim(vmin, vmax)
    else:
        unit = fn[keep] / np.maximum(np.linalg.norm(fn[keep], axis=1, keepdims=True), 1e-30)
        view = eye - centre[keep]
        view /= np.maximum(np.linalg.norm(view, axis=1, keepdims=True), 1e-30)
        shade = np.clip(np.einsum("ij,ij->i", unit, view), 0, 1)
        grey = 0.25 + 0.7 * shade
        coll = PolyCollection(polys, facecolors=np.column_stack([grey, grey, grey]),
                              edgecolors="face", linewidths=0.2)
    ax.add_collection(coll)
    if values is not None and colorbar:
        plt.colorbar(coll, ax=ax, fraction=0.046, pad=0.02)

    if directions is not None:
        dirs_list = [directions] if np.ndim(directions) == 2 else list(directions)
        nrm = np.asarray(normals if normals is not None else mesh.vertex_normals, float)
        to_eye = eye - V
        to_eye /= np.maximum(np.linalg.norm(to_eye, axis=1, keepdims=True), 1e-30)
        front = np.einsum("ij,ij->i", nrm, to_eye) > 0.25
        # a coarse depth buffer from the visible faces hides glyphs behind the surface
        grid = 160
        lo, hi = xy.min(axis=0), xy.max(axis=0)
        span = np.maximum(hi - lo, 1e-9)

        def cell(p):
            ij = np.clip(((p - lo) / span * (grid - 1)).round().astype(int), 0, grid - 1)
            return ij[:, 0] * grid + ij[:, 1]

        zbuf = np.full(grid * grid, np.inf)
        samples = np.concatenate([V[F[keep]].mean(axis=1), V[np.unique(F[keep])]])
        sxy, sdepth = _project(cam, samples)
        np.minimum.at(zbuf, cell(sxy), sdepth)
        scale = float(np.median(np.linalg.norm(V[F[:, 0]] - V[F[:, 1]], axis=1)))
        tol = 3.0 * scale
        visible = front & (depth <= zbuf[cell(xy)] + tol)
        idx = np.flatnonzero(visible)
        if len(idx) > n_glyphs:
            idx = np.random.default_rng(0).choice(idx, n_glyphs, replace=False)
        length = glyph_length or 0.04 * float(np.linalg.norm(mesh.extents))
        colours = ["k", "tab:green", "tab:purple"]
        for j, dirs in enumerate(dirs_list):
            d = np.asarray(dirs, float)[idx]
            a, _ = _project(cam, V[idx] - 0.5 * length * d)
            b, _ = _project(cam, V[idx] + 0.5 * length * d)
            ax.add_collection(LineCollection(np.stack([a, b], axis=1), colors=colours[j % 3],
                                             linewidths=0.9))

    pad = 0.05 * float(np.max(xy.max(axis=0) - xy.min(axis=0)))
    ax.set_xlim(xy[:, 0].min() - pad, xy[:, 0].max() + pad)
    ax.set_ylim(xy[:, 1].min() - pad, xy[:, 1].max() + pad)
    ax.set_aspect("equal")
    ax.set_axis_off()
    if title:
        ax.set_title(title, fontsize=10)
    return ax


# ------------------------------------------------------------------ Euler
def euler_kr(k1, k2, phi):
    """Euler's formula, Eq. (2): ``k_r = k1 cos²φ + k2 sin²φ`` (φ in radians)."""
    c = np.cos(phi)
    s = np.sin(phi)
    return k1 * c * c + k2 * s * s


def plot_euler(k1, k2, phi_deg=None, ax=None):
    """Plot ``k_r(φ)`` of Eq. (2) over 0..180°, with a marker at ``phi_deg``."""
    import matplotlib.pyplot as plt

    if ax is None:
        fig, ax = plt.subplots(figsize=(4.6, 2.6))
    else:
        fig = ax.figure
    phi = np.linspace(0, 180, 361)
    ax.plot(phi, euler_kr(k1, k2, np.radians(phi)), "k-", lw=1.5, label="k_r(φ)")
    ax.axhline(k1, color="tab:red", lw=0.8, ls="--", label="k1 (φ = 0°)")
    ax.axhline(k2, color="tab:blue", lw=0.8, ls="--", label="k2 (φ = 90°)")
    ax.axhline(0, color="0.6", lw=0.5)
    if phi_deg is not None:
        ax.plot([phi_deg], [euler_kr(k1, k2, math.radians(phi_deg))], "o", color="tab:orange")
    ax.set_xlabel("φ, angle between w and the max principal direction (deg)")
    ax.set_ylabel("k_r")
    ax.set_xlim(0, 180)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    return fig


# -------------------------------------------------------- curvature checks
def curvature_check(curv, exact_max, exact_min, name="mesh"):
    """Compare estimated principal curvatures with exact ones.

    Returns a :class:`Table` with RMS and max absolute errors of ``k_max``,
    ``k_min`` and the mean curvature, relative to the largest exact value.
    """
    emax, emin = np.asarray(exact_max, float), np.asarray(exact_min, float)
    scale = float(np.max(np.abs(np.concatenate([emax, emin])))) or 1.0
    rows = []
    for label, est, ex in [("k_max", curv.k_max, emax), ("k_min", curv.k_min, emin),
                           ("mean", curv.mean, 0.5 * (emax + emin))]:
        err = np.asarray(est, float) - ex
        rows.append([label, float(np.sqrt(np.mean(err**2))), float(np.max(np.abs(err))),
                     float(np.sqrt(np.mean(err**2)) / scale)])
    return Table(["quantity", "RMS error", "max error", "RMS / max|k|"], rows,
                 title=f"estimated vs exact curvature on the {name}")


# ------------------------------------------------------------- speed table
_KIND = {"radial": "view-dependent"}


def speed_table(meshes, frames=30, size=512, modes=("radial", "mean", "max"), cpu_radial=True):
    """The paper's speed section, measured on this machine, with the paper's numbers beside.

    Times whole ``render()`` calls with :func:`inkedu.benchmark.fps_table`
    (the camera orbits a few degrees per frame, so view-dependent work is
    redone every frame).  inkedu evaluates ``n·v``, ``k_r`` and ``D_w k_r`` in
    the vertex shader, so its radial mode costs no CPU work per frame; the
    paper computed them on the CPU every frame, which made radial its slow
    mode (50–60 % of each frame).  With ``cpu_radial`` one more row times the
    radial mode the paper's way (``per_view="cpu"``: NumPy per vertex, then
    upload, every frame).

    Parameters
    ----------
    meshes : dict
        ``{"~100K": mesh, "~150K": mesh}``; the labels pick the paper's rows.
    frames : int
    size : int or (width, height)
    modes : sequence of str
    cpu_radial : bool

    Returns
    -------
    Table
        Columns: size, triangles, kind, mode, ms/frame, fps here, fps in the paper.
    """
    from .benchmark import fps_table

    def rows_for(label, mesh, modes, cpu):
        bench = fps_table({label: mesh}, modes=list(modes), size=size, frames=frames, warmup=1,
                          progress=False, per_view="cpu" if cpu else "gpu")
        for b in bench:
            kind = _KIND.get(b["mode"], "view-independent")
            paper = PAPER_FPS.get((kind, label), float("nan"))
            desc = b["mode"]
            if b["mode"] == "radial":
                desc = ("radial, per-view on the CPU (the paper's way)" if cpu
                        else "radial, per-view in the vertex shader")
                paper = paper if cpu else float("nan")
            yield [label, f"{b['faces']:,}", kind, desc, b["ms_median"], b["fps"], paper]

    rows = []
    for label, mesh in meshes.items():
        rows += rows_for(label, mesh, modes, False)
        if cpu_radial and "radial" in modes:
            rows += rows_for(label, mesh, ["radial"], True)
    w, h = (size, size) if np.isscalar(size) else size
    return Table(["size", "triangles", "kind", "mode", "ms/frame", "fps here", "fps in the paper"],
                 rows, title=f"frames per second at {w}×{h}, median of {frames} frames",
                 note="paper: Pentium IV 2.0 GHz, 512 MB, ATI Radeon 7500 (2007); "
                      "— = the paper gives no number for this row")


# -------------------------------------------------------------- by hand: NumPy pipeline
def compare_images(a, b, labels=("NumPy", "GPU"), tolerance=8) -> Table:
    """How far two images of the same size are apart, pixel by pixel.

    Returns a :class:`Table` with the mean and largest difference (grey
    levels 0..255, the largest over the colour channels) and the share of
    pixels that differ by more than ``tolerance`` levels.
    """
    from .errors import ParameterError

    x, y = np.asarray(a), np.asarray(b)
    if x.shape != y.shape:
        raise ParameterError(f"the images differ in shape: {x.shape} and {y.shape}")
    d = np.abs(x.astype(np.int32) - y.astype(np.int32))
    if d.ndim == 3:
        d = d.max(axis=2)
    rows = [[f"{labels[0]} vs {labels[1]}", float(d.mean()), int(d.max()), float((d > tolerance).mean())]]
    return Table(["images", "mean |difference|", "max |difference|", f"share > {tolerance} levels"], rows,
                 title="pixel differences (grey levels 0..255)")


def style_differences(style, base="paper", mode=None) -> Table:
    """The fields where ``style`` differs from ``base``, from their :meth:`InkStyle.describe` rows.

    ``style_differences("line", "paper", mode="radial")`` lists every
    default of inkedu's ``line`` preset that is not the paper's: the value
    in each style (mode defaults filled in), where the field comes from and
    what it does.

    Returns
    -------
    Table
    """
    from .style import InkStyle

    a, b = InkStyle.coerce(style), InkStyle.coerce(base)
    name_a = style if isinstance(style, str) else "style"
    name_b = base if isinstance(base, str) else "base"
    fa, fb = (a.for_mode(mode), b.for_mode(mode)) if mode is not None else (a, b)
    differ = set(fa.changes(fb))
    rows_a = {r["field"]: r for r in a.describe(mode=mode)}
    rows_b = {r["field"]: r for r in b.describe(mode=mode)}
    rows = [[name, rows_a[name]["value"], rows_b[name]["value"], rows_a[name]["origin"], rows_a[name]["doc"]]
            for name in rows_a if name in differ]
    return Table(["field", name_a, name_b, "origin", "what it does"], rows,
                 title=f"InkStyle fields where {name_a!r} differs from {name_b!r}"
                       + (f" (mode {mode!r})" if mode else ""),
                 note="every field with its range and doc: InkStyle.preset(name).describe(mode=...)")


def overlay(image, lines, width=1):
    """An image with line masks painted over it.

    Parameters
    ----------
    image : (h, w, 3) uint8
    lines : dict of colour -> (h, w) bool
        E.g. ``{"tab:red": ridge_mask, "tab:blue": valley_mask}`` (any
        matplotlib colour).
    width : int
        Dilate each mask by ``width - 1`` pixels.

    Returns
    -------
    (h, w, 3) uint8
    """
    from matplotlib.colors import to_rgb
    from scipy.ndimage import binary_dilation

    out = np.array(image, dtype=np.uint8, copy=True)
    for colour, mask in lines.items():
        m = np.asarray(mask, bool)
        if width > 1:
            m = binary_dilation(m, iterations=int(width) - 1)
        out[m] = np.round(np.asarray(to_rgb(colour)) * 255).astype(np.uint8)
    return out


def near_lines_table(cases, radius=2.0, title=None) -> Table:
    """:func:`near_lines` for several (ink, lines, inside) cases, as one table.

    Parameters
    ----------
    cases : dict of label -> (ink mask, line mask, object mask)
    radius : float, pixels
    """
    rows = []
    for label, (ink, ln, inside) in cases.items():
        m = near_lines(ink, ln, inside, radius)
        rows.append([label, m["ink_near_lines"], m["area_near_lines"], m["enrichment"], m["lines_near_ink"]])
    return Table(["ink vs lines", f"ink within {radius:g} px of a line", "object within the same distance",
                  "enrichment (ratio)", f"line pixels with ink within {radius:g} px"], rows,
                 title=title or "how much ink lies near the lines",
                 note="enrichment > 1: the ink gathers at the lines more than ink spread at random would")


def sphere_ring(image, depth, threshold=128) -> dict:
    """The ink ring of a sphere seen from far away, measured on an image.

    Returns
    -------
    dict
        ``radius_px`` (of the disc, from its area), ``inner_px`` (radius of
        the paper-white inside, from its area), ``width_px`` (their
        difference: the stroke width on screen) and ``fraction`` (inked share
        of the disc).
    """
    inside = np.asarray(depth) > 0
    img = np.asarray(image)
    grey = img[..., :3].mean(axis=2) if img.ndim == 3 else img
    ink = (grey < threshold) & inside
    area = int(inside.sum())
    R = math.sqrt(area / math.pi) if area else 0.0
    inner = math.sqrt(max(area - int(ink.sum()), 0) / math.pi)
    return {"radius_px": R, "inner_px": inner, "width_px": R - inner,
            "fraction": ink.sum() / area if area else float("nan")}


def time_per_view(curv, camera, repeats=5) -> float:
    """Median milliseconds of one :meth:`Curvature.per_view` call (the paper's per-frame CPU work)."""
    import time

    times = []
    for _ in range(max(1, int(repeats))):
        t0 = time.perf_counter()
        curv.per_view(camera)
        times.append((time.perf_counter() - t0) * 1000.0)
    return float(np.median(times))


def view_vectors(curv, camera):
    """Per vertex: the unit view vector ``v`` (toward the eye), ``w`` (its tangent part) and ``|w| = sin θ``.

    Returns
    -------
    v, w : (n, 3) float
    sin_theta : (n,) float
    """
    eye = np.asarray(getattr(camera, "position", camera), dtype=np.float64)
    v = eye - np.asarray(curv.vertices)
    v /= np.maximum(np.linalg.norm(v, axis=1, keepdims=True), 1e-300)
    n = np.asarray(curv.normals)
    w = v - np.einsum("ij,ij->i", v, n)[:, None] * n
    return v, w, np.linalg.norm(w, axis=1)


def torus_kr(points, toward_eye, R=3.0, r=1.0):
    """Exact radial curvature of the torus about z at ``points``, for an eye far away.

    Parameters
    ----------
    points : (n, 3) float
        Points on the torus (see :func:`inkedu.shapes.torus_project`).
    toward_eye : (3,) float
        Unit vector toward the eye, the same at every point (an orthographic
        view, as the per-view formula assumes when it differentiates).

    Returns
    -------
    (n,) float
        ``(k_max u² + k_min s²) / (u² + s²)`` with ``u = v·dir_max``, ``s = v·dir_min``
        from :func:`inkedu.shapes.torus_frame`.
    """
    from .shapes import torus_frame

    fr = torus_frame(points, R, r)
    v = np.asarray(toward_eye, dtype=np.float64)
    u = fr["dir_max"] @ v
    s = fr["dir_min"] @ v
    return (fr["k_max"] * u * u + fr["k_min"] * s * s) / np.maximum(u * u + s * s, 1e-300)


def radial_curve(mesh, curv, camera, vertex, radius=None):
    """The radial curve at a vertex: where the radial plane (``n`` and ``w``) cuts the mesh near it.

    Returns
    -------
    segments : (k, 2, 3) float
        Line segments (:func:`trimesh.intersections.mesh_plane` on the faces
        within ``radius`` of the vertex; default 12 % of the mesh's size).
    """
    import trimesh

    V = np.asarray(mesh.vertices, float)
    F = np.asarray(mesh.faces)
    p = V[vertex]
    n = np.asarray(curv.normals[vertex])
    _, w, sin = (a[vertex] for a in view_vectors(curv, camera))
    what = w / max(float(sin), 1e-12)
    size = radius or 0.12 * float(np.linalg.norm(np.ptp(V, axis=0)))
    near = np.linalg.norm(V[F].mean(axis=1) - p, axis=1) < size
    patch = trimesh.Trimesh(V, F[near], process=False)
    segs = trimesh.intersections.mesh_plane(patch, plane_normal=np.cross(what, n), plane_origin=p)
    return np.asarray(segs, dtype=np.float64).reshape(-1, 2, 3)


def plot_radial_plane(mesh, curv, camera, vertex, *, radius=None, ax=None, title=None):
    """The paper's Fig. 6 in 3D: at one vertex, ``n``, ``v``, ``w``, the radial plane and the radial curve.

    The radial plane contains the normal ``n`` and ``w`` (the view vector
    projected onto the tangent plane); it cuts the surface in the radial
    curve (red, :func:`radial_curve`), whose curvature at the vertex is ``k_r``.

    Parameters
    ----------
    mesh : trimesh.Trimesh
    curv : inkedu.curvature.Curvature
    camera : inkedu.Camera
    vertex : int
    radius : float, optional
        Size of the surface patch shown (default: 12 % of the mesh's size).
    ax : a matplotlib 3D axes, optional

    Returns
    -------
    matplotlib.axes.Axes
    """
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

    V = np.asarray(mesh.vertices, float)
    F = np.asarray(mesh.faces)
    p = V[vertex]
    n = np.asarray(curv.normals[vertex])
    v, w, sin = (a[vertex] for a in view_vectors(curv, camera))
    what = w / max(float(sin), 1e-12)
    size = radius or 0.12 * float(np.linalg.norm(np.ptp(V, axis=0)))
    near = np.linalg.norm(V[F].mean(axis=1) - p, axis=1) < 0.6 * size
    if ax is None:
        fig = plt.figure(figsize=(5, 4.6))
        ax = fig.add_subplot(projection="3d")
    ax.add_collection3d(Poly3DCollection(V[F[near]], facecolor=(0.85, 0.85, 0.85, 0.5),
                                         edgecolor=(0.6, 0.6, 0.6, 0.3), linewidths=0.2))
    h = 0.6 * size  # the radial plane: spanned by w-hat and n
    corners = np.array([p + a * h * what + b * h * n for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))])
    ax.add_collection3d(Poly3DCollection([corners], facecolor=(0.3, 0.5, 1.0, 0.15), edgecolor="tab:blue"))
    segs = radial_curve(mesh, curv, camera, vertex, radius=0.6 * size)
    if len(segs):
        ax.add_collection3d(Line3DCollection(segs, colors="tab:red", linewidths=2.2))
    L = 0.45 * size
    for vec, colour, label in ((n, "k", "n"), (v, "tab:orange", "v"), (w, "tab:green", "w")):
        ax.quiver(*p, *(L * vec), color=colour, linewidth=1.8, arrow_length_ratio=0.15)
        ax.text(*(p + 1.12 * L * vec), label, color=colour, fontsize=9)
    r = 0.6 * size
    ax.set_xlim(p[0] - r, p[0] + r)
    ax.set_ylim(p[1] - r, p[1] + r)
    ax.set_zlim(p[2] - r, p[2] + r)
    ax.set_box_aspect((1, 1, 1))
    look = np.cross(what, n) + 0.3 * n + 0.15 * what  # almost square onto the radial plane
    look /= np.linalg.norm(look)
    ax.view_init(elev=float(np.degrees(np.arcsin(np.clip(look[2], -1, 1)))),
                 azim=float(np.degrees(np.arctan2(look[1], look[0]))))
    ax.set_axis_off()
    theta = np.degrees(np.arccos(np.clip(np.dot(n, v), -1, 1)))
    ax.set_title(title or f"radial plane (blue) and radial curve (red), θ = {theta:.0f}°", fontsize=9)
    return ax


def live(widget):
    """Display a viewer together with a still of its current frame.

    JupyterLab shows the live widget; a page without a kernel (the HTML of
    ``make html``, a notebook viewer) shows the still instead.  Works with
    any widget that has a ``frame()`` method returning an image (e.g.
    :class:`inkedu.widgets.InkViewer`).
    """
    import base64

    from IPython.display import display

    from .widgets import png_bytes

    bundle = dict(widget._repr_mimebundle_())
    bundle["image/png"] = base64.b64encode(png_bytes(widget.frame())).decode("ascii")
    display(bundle, raw=True)


# -------------------------------------------------------------- the tutorials themselves
def tutorials_dir():
    """The folder of the tutorial notebooks inside the installed package (``inkedu/tutorials``)."""
    from pathlib import Path

    return Path(__file__).resolve().parent / "tutorials"


def tutorial_files() -> list:
    """The files of the series: the notebooks, their paired ``.py`` sources, ``jupytext.toml``, README."""
    d = tutorials_dir()
    files = sorted(d.glob("[0-9][0-9]_*.ipynb")) + sorted(d.glob("[0-9][0-9]_*.py"))
    files += [p for p in (d / "jupytext.toml", d / "README.md") if p.exists()]
    return files


#: Where ``inkedu tutorials`` copies the series when no folder is given.
DEFAULT_TUTORIALS_DIR = "inkedu-tutorials"


def copy_tutorials(dest=None, force=False) -> list:
    """Copy the tutorial series into ``dest`` (default ``./inkedu-tutorials``).

    The notebooks read their meshes from the installed package
    (:func:`inkedu.data.load`), so the copy runs anywhere.

    Parameters
    ----------
    dest : str or Path, optional
    force : bool
        Overwrite files that are already there (otherwise nothing is written
        and :class:`~inkedu.errors.InkeduError` names the first one).

    Returns
    -------
    list of Path
        The files written.
    """
    import os
    import tempfile
    from pathlib import Path

    from .errors import InkeduError

    out = Path(DEFAULT_TUTORIALS_DIR if dest is None else dest)
    files = tutorial_files()
    if not files:
        raise InkeduError(f"the tutorials are missing from this installation ({tutorials_dir()})")
    if out.exists() and not out.is_dir():
        raise InkeduError(f"{out} exists and is not a folder")
    existing = [out / f.name for f in files if (out / f.name).exists()]
    if existing and not force:
        raise InkeduError(f"{existing[0]} already exists ({len(existing)} of the {len(files)} files are there); "
                          "use --force (force=True) to overwrite them")
    out.mkdir(parents=True, exist_ok=True)
    umask = os.umask(0)
    os.umask(umask)
    written = []
    for f in files:
        target = out / f.name
        fd, tmp = tempfile.mkstemp(prefix=f".{f.name}.", suffix=".tmp", dir=out)
        try:
            with os.fdopen(fd, "wb") as fh:
                fh.write(f.read_bytes())
            os.chmod(tmp, 0o666 & ~umask)  # an ordinary file, not mkstemp's private one
            os.replace(tmp, target)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise
        written.append(target)
    return written


# -------------------------------------------------------------- exercises
from ._lines import Lines, isolines, line_mask, near_lines, ridge_lines, suggestive_lines  # noqa: E402
from ._raster import Raster, ink_numpy, project, rasterize  # noqa: E402
from .exercises import NotQuite  # noqa: E402


def check(answer, expected=None, *, what="your answer", test=None, rtol=1e-2, atol=1e-6, hint=None):
    """A general self-check (the tutorials use :func:`inkedu.exercises.check`).

    ``answer is None`` means "not attempted yet": a reminder is printed and
    nothing fails.  Otherwise the answer is compared with ``expected``
    (numbers or arrays, with ``rtol`` / ``atol``; anything else with ``==``),
    or ``test(answer)`` must be true.  A wrong answer raises
    :class:`~inkedu.exercises.NotQuite` saying so — never what was expected
    — and, for an array of the wrong shape or type, what was needed.

    Returns
    -------
    bool
        True when checked and correct, False when not attempted.
    """
    from .exercises import array

    if answer is None:
        print(f"Not answered yet: replace None with {what} in the exercise cell above "
              "(a solution is at the end of the notebook).")
        return False
    suffix = f" Hint: {hint}" if hint else ""
    if test is not None:
        try:
            ok = bool(test(answer))
        except NotQuite as exc:
            raise NotQuite(f"{exc}{suffix}") from None
        except Exception as exc:  # noqa: BLE001 - report what went wrong with the answer, not a traceback
            raise NotQuite(f"{what} could not be checked ({type(exc).__name__}: {exc}).{suffix}") from None
    else:
        try:
            exp = np.asarray(expected, dtype=np.float64)
        except (TypeError, ValueError):
            ok = answer == expected
        else:
            try:
                got = array(answer, what, exp.shape)
            except NotQuite as exc:
                raise NotQuite(f"{exc}{suffix}") from None
            ok = bool(np.allclose(got, exp, rtol=rtol, atol=atol))
            if not ok and exp.ndim == 0:
                raise NotQuite(f"{what} = {float(got):g} is {'too large' if got > exp else 'too small'}.{suffix}")
    if not ok:
        raise NotQuite(f"{what} is not right yet.{suffix}")
    print(f"Correct: {what} checks out.")
    return True
