"""rtsc's feature size, made deterministic, and the minimal bounding sphere.

rtsc (``compute_feature_size``) defines the feature size of a mesh as 1 %
of the reciprocal of the 10th-percentile absolute principal curvature,
capped at 5 % of the radius of the mesh's bounding sphere::

    samples      = |k1[i]|, |k2[i]| for 500 vertices i (with replacement)
    feature_size = min(0.01 / percentile_10(samples), 0.05 * bsphere.r)

rtsc draws the 500 vertices with a linear congruential generator held in a
``static`` variable (``randq = 1664525 * randq + 1013904223`` mod 2³²,
starting from 0), so only its first call is reproducible.  inkedu always
restarts that generator from 0: the same 500 indices ``randq % n`` rtsc
draws on its first call (all vertices' indices mod ``n``; fewer than 500
vertices: ``n`` draws), the same order statistic (element
``int(0.1 · 2 · nsamp)`` of the sorted samples) and trimesh2's exact
minimal enclosing sphere.  This reproduces rtsc's value (to float32
rounding of the curvatures) and is deterministic for a given vertex order.

Fallbacks: a flat mesh (percentile 0) gets the cap; a mesh whose cap is 0
(all vertices coincide) gets 1.0.

Both functions work on the points scaled by a power of two that brings
their extent near 1 (exact; :mod:`inkedu._scale`) and scale the result
back, so their tolerances are relative and any finite coordinates work.
"""

from __future__ import annotations

from itertools import combinations

import numpy as np

from .._scale import extent_exponent

__all__ = ["feature_size_rtsc", "bounding_sphere", "NSAMPLES"]

NSAMPLES = 500
_FRAC = 0.1
_MULT = 0.01
_MAX_FRAC_OF_RADIUS = 0.05


def _lcg(n):
    """rtsc's generator from randq = 0: its first ``n`` outputs (uint64)."""
    out = np.empty(n, dtype=np.uint64)
    r = 0
    for i in range(n):  # 500 fixed draws, independent of the mesh size
        r = (1664525 * r + 1013904223) & 0xFFFFFFFF
        out[i] = r
    return out


_DRAWS = _lcg(NSAMPLES)


def _ball_through(pts):
    """Smallest sphere with all of ``pts`` (k <= 4 points) on its surface.

    Returns ``(center, radius)``, or ``None`` if the points are degenerate.
    """
    p0 = pts[0]
    if len(pts) == 1:
        return p0.copy(), 0.0
    A = pts[1:] - p0
    # centre = p0 + A^T x with 2 A A^T x = |A|^2 (centre in the affine hull)
    G = 2.0 * A @ A.T
    rhs = np.einsum("ij,ij->i", A, A)
    try:
        x = np.linalg.solve(G, rhs)
    except np.linalg.LinAlgError:
        return None
    c = p0 + A.T @ x
    if not np.all(np.isfinite(c)):
        return None
    return c, float(np.linalg.norm(c - p0))


def _min_ball_small(pts):
    """Exact minimal enclosing ball of at most 5 points (brute force)."""
    best = None
    scale = max(float(np.abs(pts).max()), 1.0)
    for k in range(1, min(len(pts), 4) + 1):
        for sub in combinations(range(len(pts)), k):
            ball = _ball_through(pts[list(sub)])
            if ball is None:
                continue
            c, r = ball
            if best is not None and r >= best[1]:
                continue
            if np.all(np.linalg.norm(pts - c, axis=1) <= r + 1e-12 * scale):
                best = (c, r, [pts[i] for i in sub])
    return best


def bounding_sphere(points):
    """Exact minimal enclosing sphere of a point set.

    A pivoting scheme (as in Gärtner's miniball): keep a support set of at
    most 4 points and its minimal ball; repeatedly add the point farthest
    outside it and recompute the minimal ball of the (at most 5) support
    points.  The radius grows strictly, so this terminates; each step is
    one vectorised farthest-point query.

    Parameters
    ----------
    points : (n, 3) float

    Returns
    -------
    center : (3,) float
    radius : float
    """
    P = np.asarray(points, dtype=np.float64)
    if len(P) == 0:
        return np.zeros(3), 0.0
    e = extent_exponent(P)
    if e:
        c, r = bounding_sphere(np.ldexp(P, -e))  # extent ~1: the tolerances are relative
        return np.ldexp(c, e), float(np.ldexp(r, e))
    c = P[0].copy()
    support = [P[0]]
    r = 0.0
    scale = max(float(np.abs(P).max()), 1.0)
    for _ in range(1000):
        d2 = np.einsum("ij,ij->i", P - c, P - c)
        i = int(np.argmax(d2))
        if d2[i] <= (r + 1e-12 * scale) ** 2:
            break
        best = _min_ball_small(np.array(support + [P[i]]))
        if best is None:  # pragma: no cover - numerical safety net
            break
        c, r, support = best
    return c, r


def feature_size_rtsc(k1, k2, vertices):
    """rtsc's feature size, deterministic (see the module docstring).

    Parameters
    ----------
    k1, k2 : (n,) float
        Principal curvatures (any order).
    vertices : (n, 3) float

    Returns
    -------
    float
        Positive and finite.
    """
    nv = len(k1)
    if nv == 0:
        return 1.0
    P = np.asarray(vertices, dtype=np.float64)
    e = extent_exponent(P) if len(P) else 0
    if e:  # a length: compute at extent ~1, scale back
        fs = feature_size_rtsc(np.ldexp(np.asarray(k1, float), e), np.ldexp(np.asarray(k2, float), e),
                               np.ldexp(P, -e))
        return float(np.ldexp(fs, e))
    nsamp = min(nv, NSAMPLES)
    idx = (_DRAWS[:nsamp] % np.uint64(nv)).astype(np.intp)
    samples = np.concatenate([np.abs(k1[idx]), np.abs(k2[idx])])
    which = int(_FRAC * samples.size)
    q = float(np.partition(samples, which)[which])
    fs = _MULT / q if q > 0.0 else np.inf
    # the cap needs the minimal sphere only when it can bind: r >= diam/2 >= lower
    far = P[np.argmax(np.einsum("ij,ij->i", P - P[0], P - P[0]))]
    lower = 0.5 * float(np.sqrt(np.max(np.einsum("ij,ij->i", P - far, P - far))))
    if not fs <= _MAX_FRAC_OF_RADIUS * lower:
        _, r = bounding_sphere(P)
        fs = min(fs, _MAX_FRAC_OF_RADIUS * r)
    if not (np.isfinite(fs) and fs > 0.0):
        fs = 1.0
    return float(fs)
