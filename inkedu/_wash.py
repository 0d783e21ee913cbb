"""Ink-wash helpers of the tutorials (notebook 6): the look in numbers, the effects one at a time.

Reached through :mod:`inkedu.teaching`:

* :func:`tone_stats`, :func:`contour_coverage`, :func:`silhouette`,
  :func:`look_table` — the look metrics of ``bench/look.py`` (mid-tone share,
  distinct tones, paper visibility, contour coverage), which the benchmark
  imports from here;
* :func:`density` — Bousseau et al.'s density modulation, to show that it leaves
  pure ink and pure paper unchanged;
* :data:`FIVE_TONES`, :func:`tones_table` — the five ink tones 焦浓重淡清;
* :data:`WASH_STEPS`, :func:`build_up`, :func:`steps_table` — from ``line`` to
  ``wash`` one effect at a time, every value taken from the presets;
* :func:`hard_edged`, :func:`near_and_far`, :func:`near_far_ink` — scenes for the
  crease lines and for far pale, near dark.
"""

from __future__ import annotations

import numpy as np

from .errors import ParameterError
from .style import FIVE_TONES

__all__ = ["DARK", "silhouette", "contour_coverage", "tone_stats", "look_table", "density", "FIVE_TONES",
           "TONE_NAMES", "tones_table", "WASH_STEPS", "build_up", "steps_table", "hard_edged", "near_and_far",
           "near_far_ink"]

#: "Dark" in the look metrics: grey below this (of 255), grey = the mean of R, G, B.
DARK = 128


def _grey(image) -> np.ndarray:
    img = np.asarray(image, dtype=np.float64)
    if img.ndim == 3:
        img = img[..., :3].mean(axis=2)
    if img.ndim != 2:
        raise ParameterError(f"an image must be (h, w) or (h, w, 3), got shape {np.shape(image)}")
    return img


def _mask(mask, shape) -> np.ndarray:
    m = np.asarray(mask)
    if m.dtype != bool:
        m = m > 0  # a depth image: the object where depth > 0
    if m.shape != tuple(shape):
        raise ParameterError(f"the object mask has shape {m.shape}, the image {tuple(shape)}")
    return m


def silhouette(mask) -> np.ndarray:
    """Inner boundary of a boolean mask: mask pixels with a 4-neighbour outside it.

    Parameters
    ----------
    mask : (h, w) bool

    Returns
    -------
    (h, w) bool
    """
    from scipy import ndimage

    m = np.asarray(mask, dtype=bool)
    er = ndimage.binary_erosion(m, structure=ndimage.generate_binary_structure(2, 1), border_value=0)
    return m & ~er


def contour_coverage(image, mask) -> float:
    """Contour coverage: the share of the object's silhouette pixels under dark ink (grey < 128).

    Parameters
    ----------
    image : (h, w, 3) uint8
    mask : (h, w) bool, or the depth image (object where > 0)

    Returns
    -------
    float
        NaN when the mask is empty.
    """
    g = _grey(image)
    sil = silhouette(_mask(mask, g.shape))
    if not sil.any():
        return float("nan")
    return float((g[sil] < DARK).mean())


def tone_stats(image, mask) -> dict:
    """Mid-tone share, distinct tones and the paper's grey of an image.

    Parameters
    ----------
    image : (h, w, 3) uint8
    mask : (h, w) bool, or the depth image (object where > 0)

    Returns
    -------
    dict
        ``mid``: share of the object's pixels with grey in [64, 192];
        ``tones``: how many of the 8 grey bins of width 32 hold at least 1 %
        of the object's pixels; ``bg``, ``bg_sd``: mean and standard deviation
        of the background's grey (the paper). NaN where there are no such pixels.
    """
    g = _grey(image)
    m = _mask(mask, g.shape)
    obj, bg = g[m], g[~m]
    out = dict(mid=float("nan"), tones=float("nan"), bg=float("nan"), bg_sd=float("nan"))
    if obj.size:
        out["mid"] = float(((obj >= 64) & (obj <= 192)).mean())
        hist = np.bincount(np.clip(obj // 32, 0, 7).astype(int), minlength=8) / obj.size
        out["tones"] = float((hist >= 0.01).sum())
    if bg.size:
        out["bg"], out["bg_sd"] = float(bg.mean()), float(bg.std())
    return out


def look_table(cases, title=None):
    """:func:`tone_stats` and :func:`contour_coverage` of several images, as one table.

    Parameters
    ----------
    cases : dict of label -> (image, depth or mask)

    Returns
    -------
    inkedu.teaching.Table
    """
    from .teaching import Table

    rows = []
    for label, (img, mask) in cases.items():
        t = tone_stats(img, mask)
        rows.append([label, t["mid"], int(t["tones"]) if np.isfinite(t["tones"]) else t["tones"],
                     t["bg"], t["bg_sd"], contour_coverage(img, mask)])
    return Table(["image", "mid-tone share", "distinct tones", "paper mean", "paper sd", "contour coverage"],
                 rows, title=title or "the look in numbers (bench/look.py's metrics)",
                 note="mid-tones: object pixels with grey 64..192; tones: grey bins of 32 holding >= 1 % of the "
                      "object; paper: grey of the background; contour: silhouette pixels under ink (grey < 128). "
                      "The wash goals: mid >= 25 %, >= 5 tones, paper mean >= 200 and sd >= 2, contour >= 95 %")


def density(c, d):
    """Bousseau et al.'s density modulation (NPAR 2006): ``c' = c - c (1 - c)(d - 1)``.

    ``c`` is the paper fraction (1 paper, 0 ink), ``d`` the density (1: no
    change, above 1 darker, below 1 lighter).  The post pass uses it for edge
    darkening (``d - 1 = E·|∇c|``) and paper granulation (``d - 1 =
    paper_grain·(1 - 2h)``).  At ``c = 0`` and ``c = 1`` it changes nothing,
    whatever ``d`` is.

    Parameters
    ----------
    c, d : float or array (broadcast together)

    Returns
    -------
    float array
    """
    c = np.asarray(c, dtype=np.float64)
    return c - c * (1.0 - c) * (np.asarray(d, dtype=np.float64) - 1.0)


#: The five ink tones (墨分五色) of :data:`inkedu.style.FIVE_TONES`: character, pinyin, English.
TONE_NAMES = (("焦", "jiāo", "scorched"), ("浓", "nóng", "thick"), ("重", "zhòng", "heavy"),
              ("淡", "dàn", "light"), ("清", "qīng", "clear"))


def tones_table():
    """The five tones with their paper fractions and grey levels (``ramp_tones="five"``).

    Returns
    -------
    inkedu.teaching.Table
    """
    from .teaching import Table

    rows = [[f"{ch} {py}", en, p, int(round(255 * p))] for (ch, py, en), p in zip(TONE_NAMES, FIVE_TONES)]
    rows.append(["(paper)", "paper", 1.0, 255])
    return Table(["tone", "meaning", "paper fraction p", "grey (0..255, black ink on white)"], rows,
                 title="墨分五色: the five ink tones of inkedu.style.FIVE_TONES")


#: The ink-wash effects in the order notebook 6 adds them, from ``line`` to ``wash``:
#: (label, the style fields of that step).
WASH_STEPS = (
    ("graded ink: five tones", ("stroke_width", "softness", "ramp_tones", "feature_width", "feature_softness")),
    ("wash of form", ("wash", "wash_falloff", "wash_layers")),
    ("paper", ("paper", "ink", "paper_grain", "paper_relief", "paper_seed")),
    ("bleed", ("bleed", "bleed_px")),
    ("edge darkening", ("edge_darkening",)),
    ("dry brush", ("dry_brush", "dry_threshold")),
    ("crease and depth lines", ("edge_lines", "crease_deg", "depth_step")),
    ("far pale, near dark", ("far_pale", "depth_dilution")),
)


def _steps(start, end, steps):
    from .style import InkStyle

    a, b = InkStyle.coerce(start), InkStyle.coerce(end)
    changed = b.changes(a)
    named = {f for _, fields in steps for f in fields}
    missing = [f for f in changed if f not in named]
    if missing:
        raise ParameterError(f"the steps do not name {', '.join(missing)}, which the end style changes; "
                             "add them to a step")
    return a, b, changed


def build_up(start="line", end="wash", steps=WASH_STEPS) -> list:
    """The styles from ``start`` to ``end``, one step of effects at a time.

    Each step sets its fields to ``end``'s values (only those that differ
    from ``start``); the last style is ``end`` itself.

    Parameters
    ----------
    start, end : str or InkStyle
        Preset names or styles.
    steps : sequence of (label, field names)
        Default :data:`WASH_STEPS`. Every field ``end`` changes must be in a step.

    Returns
    -------
    list of (label, InkStyle)
        ``start`` first (labelled with its name), then one entry per step that
        changes something.
    """
    a, b, changed = _steps(start, end, steps)
    out = [(start if isinstance(start, str) else "start", a)]
    style = a
    for label, fields in steps:
        delta = {f: changed[f] for f in fields if f in changed}
        if delta:
            style = style.replace(**delta)
            out.append((f"+ {label}", style))
    return out


def steps_table(start="line", end="wash", steps=WASH_STEPS):
    """Each step's fields: the value before and after, where the formula comes from, what it does.

    Returns
    -------
    inkedu.teaching.Table
    """
    from .teaching import Table

    a, b, changed = _steps(start, end, steps)
    shown_a = {r["field"]: r for r in a.describe()}
    shown_b = {r["field"]: r for r in b.describe()}
    rows = []
    for label, fields in steps:
        for f in fields:
            if f in changed:
                r = shown_b[f]
                rows.append([label, f, shown_a[f]["value"], r["value"], r["origin"], r["doc"]])
    na = start if isinstance(start, str) else "start"
    nb = end if isinstance(end, str) else "end"
    return Table(["step", "field", na, nb, "origin", "what it does"], rows,
                 title=f"from {na!r} to {nb!r}, one effect at a time")


def hard_edged(mesh):
    """A copy of a mesh with each face's corners split, so every face keeps its own normal.

    A CAD model's hard edges: the normal jumps across every edge (a box's
    rims are creases, not rounded).  Render it as it is (do not pass it
    through :func:`inkedu.load_mesh`, which would merge the corners again);
    its curvature is meaningless, so use the ``contour`` mode.

    Parameters
    ----------
    mesh : trimesh.Trimesh

    Returns
    -------
    trimesh.Trimesh
    """
    import trimesh

    f = np.asarray(mesh.faces)
    v = np.asarray(mesh.vertices, dtype=np.float64)[f].reshape(-1, 3)
    return trimesh.Trimesh(v, np.arange(len(v)).reshape(-1, 3), process=False)


def near_and_far(behind=4.0):
    """Two identical unit spheres, one ``behind`` units behind the other, and a camera that sees both.

    The near sphere is on the left half of the image, the far one on the right
    (:func:`near_far_ink` measures them).

    Returns
    -------
    mesh : trimesh.Trimesh
    camera : inkedu.Camera
    """
    import trimesh

    from .camera import look_at

    a = trimesh.creation.icosphere(subdivisions=3, radius=1.0)
    b = a.copy()
    a.apply_translation([-1.3, 0.0, 1.5])
    b.apply_translation([1.3, 0.0, 1.5 - float(behind)])
    return trimesh.util.concatenate([a, b]), look_at([0.0, 0.0, 12.0], [0.0, 0.0, -0.5])


def near_far_ink(image, mask):
    """Mean ink (1 - grey/255) over the object's pixels in the left and in the right half of an image.

    Returns
    -------
    (float, float)
        The near (left) and the far (right) sphere of :func:`near_and_far`.
    """
    g = _grey(image)
    m = _mask(mask, g.shape)
    half = g.shape[1] // 2
    ink = 1.0 - g / 255.0
    left, right = m[:, :half], m[:, half:]
    if not left.any() or not right.any():
        raise ParameterError("near_far_ink needs the object in both halves of the image")
    return float(ink[:, :half][left].mean()), float(ink[:, half:][right].mean())
