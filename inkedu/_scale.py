"""Scale-free arithmetic on point sets (private).

Geometry code squares and cubes lengths (areas, volumes, the curvature
fit's normal equations), so a mesh whose coordinates are 1e160 overflows
and one at 1e-160 underflows long before its coordinates do.  The cure
used across inkedu: compute on the points multiplied by a **power of two**
that brings their extent near 1, then scale the results back.  Multiplying
by a power of two is exact in binary floating point, so for any mesh of
ordinary size the results are bit-for-bit those of the unscaled
computation; only the overflow and underflow disappear.

Examples
--------
>>> import numpy as np
>>> from inkedu._scale import extent_exponent, safe_norm
>>> p = np.array([[0.0, 0, 0], [3e200, 4e200, 0]])
>>> e = extent_exponent(p)
>>> bool(0.5 <= np.ptp(np.ldexp(p, -e), axis=0).max() < 1.0)
True
>>> bool(np.isclose(safe_norm(p[1]), 5e200))   # np.linalg.norm gives inf
True
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["extent_exponent", "half_extent", "safe_norm"]


def half_extent(points) -> float:
    """Half the largest side of the axis-aligned box, computed without overflow.

    Parameters
    ----------
    points : (n, 3) float, finite, n >= 1

    Returns
    -------
    float
        ``max(hi - lo) / 2``, finite for any finite input.
    """
    p = np.asarray(points, dtype=np.float64)
    lo, hi = p.min(axis=0), p.max(axis=0)
    return float(np.max(0.5 * hi - 0.5 * lo))


def extent_exponent(points) -> int:
    """The ``e`` with ``points * 2**-e`` of largest extent in ``[0.5, 1)``.

    Parameters
    ----------
    points : (n, 3) float, finite, n >= 1

    Returns
    -------
    int
        0 when every point coincides (nothing to scale) — unless the
        coordinates themselves are huge or tiny, then the exponent of the
        largest coordinate.
    """
    h = half_extent(points)
    if h > 0.0:
        return math.frexp(h)[1] + 1
    m = float(np.max(np.abs(np.asarray(points, dtype=np.float64)))) if np.size(points) else 0.0
    return math.frexp(m)[1] if m > 0.0 else 0


def safe_norm(x, axis=None):
    """Euclidean norm that neither overflows nor underflows (``hypot`` style).

    Parameters
    ----------
    x : array_like of float
    axis : int, optional
        As in :func:`numpy.linalg.norm`.

    Returns
    -------
    float or ndarray
    """
    a = np.asarray(x, dtype=np.float64)
    m = np.max(np.abs(a), axis=axis, keepdims=True) if a.size else np.zeros(())
    e = np.frexp(m)[1]  # scale by a power of two: exact, so 3-4-5 stays 5
    r = np.ldexp(np.sqrt(np.sum(np.ldexp(a, -e) ** 2, axis=axis, keepdims=True)), e)
    if axis is None:
        return float(r.reshape(()))
    return np.squeeze(r, axis=axis)
