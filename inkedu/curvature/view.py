r"""Per-view quantities: ``n·v``, radial curvature ``k_r``, ``D_w k_r``, the SC test.

This is the CPU reference of what the renderer's vertex shader evaluates
(DeCarlo et al. 2003; rtsc's ``compute_perview``).  Everything it needs is
uploaded once per mesh; per frame only the camera position changes.

The formulas, per vertex
------------------------
Inputs (all from :class:`inkedu.curvature.Curvature`): position ``p``,
unit normal ``n``, principal directions ``x̂ = dir_max``, ``ŷ = dir_min =
n × x̂``, principal curvatures ``k1 = k_max``, ``k2 = k_min``, the
derivative tensor ``C = (C0, C1, C2, C3)`` in the ``(x̂, ŷ)`` frame, the
mesh's ``feature_size`` and ``sug_thresh`` (0.01 by default)::

    d      = camera - p
    v      = d / |d|                       (v = n where |d| = 0)
    ndotv  = n · v                          (cos θ)
    u      = v · x̂,   s = v · ŷ            (w = u x̂ + s ŷ, the view vector
    sin2   = u² + s²                         projected on the tangent plane;
                                             |w|² = sin²θ)
    if sin2 > SIN2_EPS:
        kr    = (k1 u² + k2 s²) / sin2                     Euler's formula, unit w
        Cwww  = u² (u C0 + 3 s C1) + s² (3 u C2 + s C3)     C(w, w, w)
        tr    = (k2 - k1) u s / sin2                       radial torsion
        dwkr  = Cwww / sin2 - 2 ndotv tr²
    else:                                   (looking straight down the normal)
        kr    = (k1 + k2) / 2               the mean of Euler's formula over all w
        dwkr  = 0
    nv_safe = sign(ndotv) · max(|ndotv|, NDOTV_EPS)     (sign(0) = +1)
    sc_test = dwkr / nv_safe - sug_thresh / feature_size²

``dwkr`` is rtsc's ``D_w k_r``: ``sin θ · [C(ŵ,ŵ,ŵ) − 2 tr² cot θ]``, the
derivative of the radial curvature along the *unnormalised* ``w``
(``|w| = sin θ``), pointing toward the camera.  rtsc draws suggestive
contours at zero crossings of ``kr`` where ``sc_test > 0``.

Degenerate views, decided here and mirrored by the shader:

* ``sin2 <= SIN2_EPS`` (``w`` undefined, view along the normal): ``kr`` is
  the mean curvature and ``dwkr`` is 0.  (``Cwww / sin2`` tends to 0 there;
  the torsion term has no limit, and is dropped.)
* ``|ndotv| < NDOTV_EPS`` (the contour generator): ``kr`` and ``dwkr`` need
  no special case; ``sc_test`` divides by ``±NDOTV_EPS`` instead of
  ``ndotv``, so it stays finite, large, and of the sign of ``dwkr``
  (times the side of the contour the vertex is on).

The scale-free forms the renderer maps to texture coordinates are
``kr · R`` and ``dwkr · R²`` with ``R`` the mesh's bounding-sphere radius
(:func:`inkedu.curvature.scale_length`, :meth:`PerView.scale_free`); the
feature size enters only the suggestive-contour threshold.

The vertex shader ``inkedu/render/shaders/ink.vert`` evaluates exactly these
lines (in float32); a test compares the two pixel by pixel.

Examples
--------
>>> import numpy as np
>>> from inkedu.curvature.view import ndotv
>>> float(ndotv(np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0]]), (0.0, 0.0, 5.0))[0])
1.0
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError

__all__ = ["SIN2_EPS", "NDOTV_EPS", "SUG_THRESH", "PerView", "per_view", "ndotv"]

#: ``sin²θ`` below which the tangent view direction ``w`` is treated as undefined.
SIN2_EPS = 1e-12
#: ``|n·v|`` below which ``sc_test`` divides by ``±NDOTV_EPS`` instead.
NDOTV_EPS = 1e-6
#: rtsc's default suggestive-contour threshold (scaled by ``1/feature_size²``).
SUG_THRESH = 0.01


def _readonly(a):
    a.flags.writeable = False
    return a


@dataclass(frozen=True, eq=False)
class PerView:
    """View-dependent per-vertex fields for one camera position.

    Attributes
    ----------
    camera_position : (3,) float
    ndotv : (n,) float64
        ``n · v``, ``v`` the unit vector from the vertex toward the camera.
    kr : (n,) float64
        Radial curvature (Euler's formula with unit ``w``); the mean
        curvature where ``sin²θ <= SIN2_EPS``.
    dwkr : (n,) float64
        rtsc's ``D_w k_r`` (see the module docstring); 0 where
        ``sin²θ <= SIN2_EPS``.
    sc_test : (n,) float64
        ``dwkr / ndotv − sug_thresh / feature_size²`` (``ndotv`` clamped
        away from 0 by ``NDOTV_EPS``, keeping its sign).
    sin2theta : (n,) float64
        ``|w|² = 1 − ndotv²``, the squared sine of the view angle.
    feature_size : float
    sug_thresh : float
    length : float
        ``R``, the length that makes the fields scale-free.
    """

    camera_position: np.ndarray
    ndotv: np.ndarray
    kr: np.ndarray
    dwkr: np.ndarray
    sc_test: np.ndarray
    sin2theta: np.ndarray
    feature_size: float
    sug_thresh: float
    length: float = 1.0

    @property
    def scthresh(self) -> float:
        """rtsc's threshold ``sug_thresh / feature_size²``."""
        return self.sug_thresh / self.feature_size**2

    def scale_free(self, name: str) -> np.ndarray:
        """``kr · R`` or ``dwkr · R²`` (dimensionless; ``R`` = :attr:`length`).

        These are the values the renderer maps to texture coordinates.

        Parameters
        ----------
        name : {"kr", "dwkr", "sc_test"}
            ``sc_test`` is scaled like ``dwkr`` (``· R²``).
        """
        r = self.length
        if name == "kr":
            return self.kr * r
        if name in ("dwkr", "sc_test"):
            return getattr(self, name) * (r * r)
        raise ParameterError(f"unknown per-view field {name!r}; use 'kr', 'dwkr' or 'sc_test'")


def per_view(soa, camera_position, feature_size, sug_thresh=SUG_THRESH, length=1.0):
    """Evaluate the per-view formulas (module docstring) for all vertices.

    Parameters
    ----------
    soa : dict
        Contiguous per-vertex component arrays: ``px py pz`` (position),
        ``nx ny nz`` (normal), ``xx xy xz`` (dir_max), ``yx yy yz``
        (dir_min), ``k1 k2`` and ``c0 c1 c2 c3``.
    camera_position : (3,) float or inkedu.Camera
    feature_size : float
    sug_thresh : float
    length : float
        ``R`` for :meth:`PerView.scale_free`.

    Returns
    -------
    PerView
    """
    cam = _camera_position(camera_position)
    sug_thresh = float(sug_thresh)
    if not np.isfinite(sug_thresh):
        raise ParameterError("sug_thresh must be finite")
    g = soa
    dx, dy, dz = _unit_view(g, cam)
    ndotv = dx * g["nx"] + dy * g["ny"] + dz * g["nz"]
    u = dx * g["xx"] + dy * g["xy"] + dz * g["xz"]
    s = dx * g["yx"] + dy * g["yy"] + dz * g["yz"]
    u2 = u * u
    s2 = s * s
    sin2 = u2 + s2
    k1, k2 = g["k1"], g["k2"]
    good = sin2 > SIN2_EPS
    csc2 = 1.0 / np.where(good, sin2, 1.0)
    kr = (k1 * u2 + k2 * s2) * csc2
    cwww = u2 * (u * g["c0"] + 3.0 * s * g["c1"]) + s2 * (3.0 * u * g["c2"] + s * g["c3"])
    tr = (k2 - k1) * u * s * csc2
    dwkr = cwww * csc2 - 2.0 * ndotv * tr * tr
    if not good.all():
        bad = ~good
        kr[bad] = 0.5 * (k1[bad] + k2[bad])
        dwkr[bad] = 0.0
    nv_safe = np.where(ndotv < 0.0, np.minimum(ndotv, -NDOTV_EPS), np.maximum(ndotv, NDOTV_EPS))
    sc_test = dwkr / nv_safe - sug_thresh / (feature_size * feature_size)
    return PerView(
        camera_position=_readonly(cam),
        ndotv=_readonly(ndotv),
        kr=_readonly(kr),
        dwkr=_readonly(dwkr),
        sc_test=_readonly(sc_test),
        sin2theta=_readonly(sin2),
        feature_size=float(feature_size),
        sug_thresh=sug_thresh,
        length=float(length),
    )


def _camera_position(camera_position) -> np.ndarray:
    position = getattr(camera_position, "position", camera_position)  # an inkedu.Camera too
    try:
        cam = np.asarray(position, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise ParameterError(
            f"camera_position must be 3 finite numbers, got {camera_position!r}") from exc
    if cam.shape != (3,) or not np.all(np.isfinite(cam)):
        raise ParameterError(
            f"camera_position must be 3 finite numbers, got {camera_position!r}")
    return cam


def _unit_view(g, cam):
    """Unit vectors vertex → eye, components (the normal where the eye sits on a vertex)."""
    dx = cam[0] - g["px"]
    dy = cam[1] - g["py"]
    dz = cam[2] - g["pz"]
    ln = np.sqrt(dx * dx + dy * dy + dz * dz)
    at_eye = ~(ln > 0.0)
    inv = 1.0 / np.where(at_eye, 1.0, ln)
    dx *= inv
    dy *= inv
    dz *= inv
    if at_eye.any():  # camera exactly at a vertex: look along its normal
        dx[at_eye], dy[at_eye], dz[at_eye] = g["nx"][at_eye], g["ny"][at_eye], g["nz"][at_eye]
    return dx, dy, dz


def ndotv(positions, normals, camera_position) -> np.ndarray:
    """``n · v`` alone (pass 1 of the modes without curvature), as :func:`per_view` computes it.

    Parameters
    ----------
    positions, normals : (n, 3) float
    camera_position : (3,) float or inkedu.Camera

    Returns
    -------
    (n,) float64
    """
    p = np.asarray(positions, dtype=np.float64)
    n = np.asarray(normals, dtype=np.float64)
    g = {"px": p[:, 0], "py": p[:, 1], "pz": p[:, 2], "nx": n[:, 0], "ny": n[:, 1], "nz": n[:, 2]}
    dx, dy, dz = _unit_view(g, _camera_position(camera_position))
    return dx * g["nx"] + dy * g["ny"] + dz * g["nz"]
