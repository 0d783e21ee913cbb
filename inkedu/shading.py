"""The numbers between curvature and ink: Eq. (1) and pass 2's value → texture coordinate.

This module is the NumPy reference of the per-vertex mapping the ink shaders
compute, so each formula has one readable source that the GLSL is tested
against (the per-view terms ``n·v``, ``k_r``, ``D_w k_r`` have theirs in
:mod:`inkedu.curvature.view`):

* :func:`toon_intensity` — the paper's Eq. (1),
  ``C_i = a_g a_m + a_l a_m + max(L·n, 0) d_l d_m``;
* :func:`map_value` — pass 2's texture coordinate
  ``t = clamp(offset + gain · value)`` on a **scale-free** value, with a dead
  zone (weak values leave the paper white) and a fade (weak features pale
  gradually instead of popping);
* :func:`auto_gain` — a gain from a robust percentile, so that the strongest
  few per cent of a mesh's features reach the ink band whatever the mesh;
  :func:`mode_values` gives the values it looks at, :func:`gain_for` puts
  the two together for a mode and a style.

Scale-free values
-----------------
Curvature has units 1/length, ``D_w k_r`` and Gaussian curvature
1/length².  Multiplying by the mesh's bounding-sphere radius ``R`` (to the
mode's power, :attr:`inkedu.modes.Mode.value_power`) makes the numbers the
same for the same shape at any size: a sphere has ``k R = 1``
(:func:`inkedu.curvature.scale_length`).

Examples
--------
>>> import numpy as np
>>> from inkedu.shading import toon_intensity, map_value
>>> float(toon_intensity(1.0, a_g=0.1, a_l=0.0, d_l=1.0, a_m=1.0, d_m=0.9))
1.0
>>> map_value(np.array([0.0, -0.5, -2.0]), gain=1.0, offset=1.0, dead_zone=0.1, fade=0.0).tolist()
[1.0, 0.5, 0.0]
"""

from __future__ import annotations

import numpy as np

from . import modes as _modes

__all__ = [
    "AUTO_GAIN_VIEWS",
    "AUTO_GAIN_MIN_NDOTV",
    "AUTO_GAIN_MAX_VERTICES",
    "toon_intensity",
    "map_value",
    "auto_gain",
    "mode_values",
    "gain_for",
]

#: Directions (from the mesh's centre) of the views the automatic gain of the
#: view-dependent mode looks from: the 6 axes and the 8 box diagonals, at 3
#: bounding radii.  Only vertices facing the view (``n·v >`` :data:`AUTO_GAIN_MIN_NDOTV`) count.
AUTO_GAIN_VIEWS = tuple([(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
                        + [(sx, sy, sz) for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
#: ``n·v`` above which a vertex counts as seen by one of :data:`AUTO_GAIN_VIEWS`.
AUTO_GAIN_MIN_NDOTV = 0.05
#: Above this many vertices the view-dependent gain looks at every k-th vertex
#: only (a fixed stride, so it stays deterministic): a percentile of 250,000
#: samples is as good as of millions, and 14 views of a 5M mesh took seconds.
AUTO_GAIN_MAX_VERTICES = 250_000


# --------------------------------------------------------------------------------------
# Eq. (1)
# --------------------------------------------------------------------------------------

def toon_intensity(ndotl, a_g=0.1, a_l=0.0, d_l=1.0, a_m=1.0, d_m=0.9):
    """The paper's Eq. (1): ``C = a_g a_m + a_l a_m + max(L·n, 0) d_l d_m``.

    Parameters
    ----------
    ndotl : array_like
        ``L·n`` per vertex (cosine between the unit light vector and normal).
    a_g : float
        Global ambient coefficient.
    a_l, d_l : float
        Ambient and diffuse coefficients of the light.
    a_m, d_m : float
        Ambient and diffuse coefficients of the material.

    Returns
    -------
    ndarray
        ``C``, clamped to [0, 1]: the toon ramp's texture coordinate.
    """
    ndotl = np.asarray(ndotl, dtype=float)
    c = a_g * a_m + a_l * a_m + np.maximum(ndotl, 0.0) * d_l * d_m
    return np.clip(c, 0.0, 1.0)


# --------------------------------------------------------------------------------------
# value → texture coordinate
# --------------------------------------------------------------------------------------

def map_value(value, gain: float, offset: float = 1.0, dead_zone: float = 0.0,
              fade: float = 0.0) -> np.ndarray:
    """Pass 2's vertical texture coordinate from a scale-free value.

    ``x = gain · value``; ``t = clamp(offset + x, 0, 1)``; then, with
    ``a = |x|`` (how strong the feature is, in ramp units):

    * ``a <= dead_zone`` → ``t = 1`` (paper): weak values leave no ink;
    * between ``dead_zone`` and ``dead_zone + fade`` the ink fades in
      (``t = mix(1, t, smoothstep(dead_zone, dead_zone + fade, a))``);
    * above, ``t`` as mapped.

    With the defaults ``offset = 1`` and a negative ``x`` on the inked side,
    ``x = -1`` reaches ``t = 0`` (solid ink) and ``x >= 0`` stays paper.

    Parameters
    ----------
    value : array_like
        Scale-free value per vertex.
    gain, offset : float
    dead_zone, fade : float >= 0
        In units of ``|gain · value|``.

    Returns
    -------
    ndarray in [0, 1]
        Identical (to float rounding) to what ``ink.vert`` computes.
    """
    x = float(gain) * np.asarray(value, dtype=np.float64)
    t = np.clip(float(offset) + x, 0.0, 1.0)
    a = np.abs(x)
    dz, fd = float(dead_zone), float(fade)
    if fd > 0:
        y = np.clip((a - dz) / fd, 0.0, 1.0)
        w = y * y * (3.0 - 2.0 * y)
    else:
        w = (a > dz).astype(np.float64)
    return 1.0 + (t - 1.0) * w


def auto_gain(values, sign: float = 1.0, percentile: float = 95.0, floor: float = 0.0,
              contrast: float = 0.0) -> float:
    """A gain that sends the ``percentile``-th strongest inked value to solid ink.

    Parameters
    ----------
    values : array_like
        Scale-free values (e.g. over the front-facing vertices of a few views).
    sign : {+1, -1}
        +1 inks positive values (gain negative: ``t = 1 - value/P``), -1 inks
        negative ones.
    percentile : float in (0, 100)
    floor : float >= 0
        Smallest allowed ``P``; keeps uniform curvature from becoming ink.
    contrast : float >= 0
        ``P`` is at least ``contrast`` times the median inked magnitude.
        Features are values that stand out from the rest: on a surface whose
        curvature hardly varies (the tube of a torus in "max" mode) nothing
        stands out, so it stays paper instead of going solid black.  On
        real meshes the view-independent modes' percentiles are 2-9 times
        their median, so ``contrast=2`` (their default in
        mode's default, :mod:`inkedu.modes`) hardly bites; radial mode does not use it.

    Returns
    -------
    float
        ``-sign / max(P, floor, contrast·median)``, ``P`` the percentile of
        ``|values|`` on the inked side (1 if that side is empty).

    Examples
    --------
    >>> import numpy as np
    >>> auto_gain(np.array([-3.0, 1.0, 2.0, 4.0]), sign=+1, percentile=50)
    -0.5
    >>> auto_gain(np.full(50, 6.0), sign=+1, percentile=90, contrast=2.0)  # uniform: P = 2 x 6
    -0.08333333333333333
    """
    v = np.asarray(values, dtype=np.float64).ravel()
    v = v[np.isfinite(v)]
    side = v[v * sign > 0]
    if side.size == 0:
        P = 1.0
    else:
        mag = np.abs(side)
        P = max(float(np.percentile(mag, percentile)), float(contrast) * float(np.median(mag)))
    P = max(P, float(floor), 1e-12)
    return -float(sign) / P


def mode_values(curv, mode: str) -> np.ndarray:
    """The scale-free values a mode maps, over a mesh (what :func:`auto_gain` looks at).

    View-independent modes: the mode's curvature at every vertex, times
    ``R^p``.  Radial: ``D_w k_r · R²`` at the vertices facing each of the
    :data:`AUTO_GAIN_VIEWS` (14 views around the mesh), pooled; on meshes
    above :data:`AUTO_GAIN_MAX_VERTICES` vertices, at every k-th vertex.

    Parameters
    ----------
    curv : inkedu.curvature.Curvature
    mode : str
        A mode with a pass 2.

    Returns
    -------
    (k,) float
    """
    from .camera import bounding_sphere

    m = _modes.get(mode)
    R = curv.length ** m.value_power
    if m.view_dependent:
        from .curvature.view import per_view

        center, radius = bounding_sphere(curv.vertices)
        step = -(-len(curv) // AUTO_GAIN_MAX_VERTICES)
        soa = curv.soa() if step == 1 else {k: a[::step] for k, a in curv.soa().items()}
        vals = []
        for d in AUTO_GAIN_VIEWS:
            d = np.asarray(d, float) / np.linalg.norm(d)
            pv = per_view(soa, center + 3.0 * radius * d, curv.feature_size)
            vals.append(pv.dwkr[pv.ndotv > AUTO_GAIN_MIN_NDOTV])
        return np.concatenate(vals) * R
    return np.asarray(getattr(curv, m.value)) * R


def gain_for(curv, mode: str, style) -> float:
    """Pass 2's gain for ``mode`` under ``style``: the style's number, or the automatic one.

    Parameters
    ----------
    curv : inkedu.curvature.Curvature
        The curvature the renderer uses (already smoothed as the style says).
    mode : str
    style : inkedu.InkStyle

    Returns
    -------
    float
    """
    s = style.for_mode(mode)
    if s.gain != "auto":
        return float(s.gain)
    sign = _modes.get(mode).mapping.sign
    return auto_gain(mode_values(curv, mode), sign=sign, percentile=s.percentile, floor=s.gain_floor,
                     contrast=s.gain_contrast)
