"""Procedural meshes that inkedu generates itself, deterministically.

Analytic surfaces (for checking curvature against exact values) and three
subjects that suit ink painting: a scholar's rock (供石, a noise-displaced
sphere with ridges), an ink-landscape mountain (ridged fractal noise) and a
vase of revolution with rings and flutes.  Every generator takes its size
and a seed and returns ``(vertices, faces)`` with outward winding and y up
(except the analytic torus, which keeps the textbook "about z" axis).

All randomness comes from :func:`numpy.random.default_rng` with a fixed
seed, and the noise is a sum of sinusoids (spectral synthesis), which is
smooth, vectorised and bit-for-bit reproducible.

Examples
--------
>>> from inkedu import shapes
>>> v, f = shapes.torus(R=3.0, r=1.0, n_major=40, n_minor=20)
>>> v.shape, f.shape
((800, 3), (1600, 3))
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "uv_grid_faces",
    "cube_sphere",
    "sphere",
    "ellipsoid",
    "torus",
    "torus_curvature",
    "torus_frame",
    "torus_project",
    "ellipsoid_curvature",
    "spectral_noise",
    "rock",
    "mountain",
    "vase",
]


def uv_grid_faces(n_u: int, n_v: int, wrap_u: bool, wrap_v: bool) -> np.ndarray:
    """Faces of an ``n_u × n_v`` vertex grid (index ``i * n_v + j``).

    Parameters
    ----------
    n_u, n_v : int
        Grid size.
    wrap_u, wrap_v : bool
        Join the last row/column to the first (periodic directions).

    Returns
    -------
    (m, 3) int64
        Two triangles per quad, wound counter-clockwise in (u, v).
    """
    iu = np.arange(n_u if wrap_u else n_u - 1)
    jv = np.arange(n_v if wrap_v else n_v - 1)
    i, j = np.meshgrid(iu, jv, indexing="ij")
    i, j = i.ravel(), j.ravel()
    i1 = (i + 1) % n_u
    j1 = (j + 1) % n_v
    a = i * n_v + j
    b = i1 * n_v + j
    c = i1 * n_v + j1
    d = i * n_v + j1
    return np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)]).astype(np.int64)


def cube_sphere(n: int) -> tuple[np.ndarray, np.ndarray]:
    """A unit sphere made of the six faces of a cube, each an ``n × n`` grid.

    Gives ``12 n²`` near-uniform triangles with no poles (unlike a lat-long
    grid), with a face count that can be tuned freely.

    Parameters
    ----------
    n : int
        Quads along each cube edge (>= 1).

    Returns
    -------
    vertices : (6 n² + 2, 3) float64
        Unit vectors.
    faces : (12 n², 3) int64
    """
    t = np.tan(np.linspace(-np.pi / 4, np.pi / 4, n + 1))  # equal-angle spacing
    a, b = np.meshgrid(t, t, indexing="ij")
    one = np.ones_like(a)
    blocks = []
    # (x, y, z) for the six faces, each oriented so that (a, b, outward) is right-handed
    for axis in range(3):
        for sign in (1.0, -1.0):
            p = np.empty(a.shape + (3,))
            u_ax, v_ax = [k for k in range(3) if k != axis]
            p[..., axis] = sign * one
            if sign > 0:
                p[..., u_ax], p[..., v_ax] = a, b
            else:
                p[..., u_ax], p[..., v_ax] = b, a
            blocks.append(p.reshape(-1, 3))
    pts = np.concatenate(blocks)
    grid = uv_grid_faces(n + 1, n + 1, False, False)
    faces = np.concatenate([grid + k * (n + 1) ** 2 for k in range(6)])
    # weld the shared cube edges
    key = np.round(pts / np.linalg.norm(pts, axis=1, keepdims=True), 9)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first)
    remap = np.empty(len(order), np.int64)
    remap[order] = np.arange(len(order))
    verts = key[first[order]]
    faces = remap[inverse.ravel()[faces]]
    verts /= np.linalg.norm(verts, axis=1, keepdims=True)
    # orient outward (cube faces were built with a consistent but unchecked handedness)
    tri = verts[faces]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    flip = np.einsum("ij,ij->i", normal, tri.mean(axis=1)) < 0
    faces[flip] = faces[flip][:, ::-1]
    return verts, faces


def sphere(radius: float = 1.0, n: int = 30) -> tuple[np.ndarray, np.ndarray]:
    """Sphere of ``radius`` as a cube sphere of ``12 n²`` faces."""
    v, f = cube_sphere(n)
    return radius * v, f


def ellipsoid(a: float = 3.0, b: float = 2.0, c: float = 1.0, n: int = 30) -> tuple[np.ndarray, np.ndarray]:
    """Ellipsoid with semi-axes ``a, b, c`` along x, y, z (``12 n²`` faces)."""
    v, f = cube_sphere(n)
    return v * np.array([a, b, c]), f


def torus(R: float = 3.0, r: float = 1.0, n_major: int = 100, n_minor: int = 50) -> tuple[np.ndarray, np.ndarray]:
    """Torus about the z axis: tube radius ``r`` at distance ``R`` from the axis.

    Vertex ``i * n_minor + j`` sits at major angle ``u = 2π i / n_major`` and
    minor angle ``v = 2π j / n_minor``.

    Returns
    -------
    vertices : (n_major * n_minor, 3) float64
    faces : (2 * n_major * n_minor, 3) int64
    """
    u = 2 * np.pi * np.arange(n_major) / n_major
    v = 2 * np.pi * np.arange(n_minor) / n_minor
    U, V = np.meshgrid(u, v, indexing="ij")
    rho = R + r * np.cos(V)
    verts = np.stack([rho * np.cos(U), rho * np.sin(U), r * np.sin(V)], -1).reshape(-1, 3)
    faces = uv_grid_faces(n_major, n_minor, True, True)
    return verts, faces


def torus_curvature(points, R: float = 3.0, r: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Exact principal curvatures of the torus at ``points`` (outward normals).

    Parameters
    ----------
    points : (n, 3) float
        Points on (or near) the torus about z.

    Returns
    -------
    k_max, k_min : (n,) float64
        ``1/r`` (around the tube) and ``cos v / (R + r cos v)`` (around the
        axis), ordered by value.
    """
    p = np.asarray(points, float)
    rho = np.hypot(p[:, 0], p[:, 1])
    cos_v = np.clip((rho - R) / r, -1, 1)
    k_tube = np.full(len(p), 1.0 / r)
    k_ring = cos_v / (R + r * cos_v)
    return np.maximum(k_tube, k_ring), np.minimum(k_tube, k_ring)


def torus_project(points, R: float = 3.0, r: float = 1.0) -> np.ndarray:
    """The nearest points on the torus about z (tube radius ``r`` at distance ``R``).

    Parameters
    ----------
    points : (n, 3) float
        Points near the torus (not on its axis or its core circle).

    Returns
    -------
    (n, 3) float64
    """
    p = np.asarray(points, float)
    u = np.arctan2(p[:, 1], p[:, 0])
    v = np.arctan2(p[:, 2], np.hypot(p[:, 0], p[:, 1]) - R)
    rho = R + r * np.cos(v)
    return np.column_stack([rho * np.cos(u), rho * np.sin(u), r * np.sin(v)])


def torus_frame(points, R: float = 3.0, r: float = 1.0) -> dict:
    """Exact normal, principal directions and curvatures of the torus about z.

    At major angle ``u`` and minor angle ``v`` the outward normal is
    ``(cos v cos u, cos v sin u, sin v)``; around the tube (direction
    ``(-sin v cos u, -sin v sin u, cos v)``) the curvature is ``1/r``, around
    the axis (direction ``(-sin u, cos u, 0)``) it is ``cos v / (R + r cos v)``.
    ``1/r`` is always the larger, so ``dir_max`` goes around the tube.

    Parameters
    ----------
    points : (n, 3) float
        Points on (or near: they are projected) the torus.

    Returns
    -------
    dict
        ``normals``, ``dir_max``, ``dir_min`` (n, 3) and ``k_max``, ``k_min`` (n,),
        with ``dir_min = normals × dir_max`` as in :class:`inkedu.curvature.Curvature`.

    Examples
    --------
    >>> import numpy as np
    >>> fr = torus_frame(np.array([[4.0, 0.0, 0.0]]))     # outer equator
    >>> fr["normals"].round(6).tolist(), float(fr["k_min"][0])
    ([[1.0, 0.0, 0.0]], 0.25)
    """
    p = np.asarray(points, float)
    u = np.arctan2(p[:, 1], p[:, 0])
    v = np.arctan2(p[:, 2], np.hypot(p[:, 0], p[:, 1]) - R)
    cu, su, cv, sv = np.cos(u), np.sin(u), np.cos(v), np.sin(v)
    n = np.column_stack([cv * cu, cv * su, sv])
    e1 = np.column_stack([-sv * cu, -sv * su, cv])
    return {"normals": n, "dir_max": e1, "dir_min": np.cross(n, e1),
            "k_max": np.full(len(p), 1.0 / r), "k_min": cv / (R + r * cv)}


def ellipsoid_curvature(points, a: float = 3.0, b: float = 2.0, c: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Exact mean and Gaussian curvature of the ellipsoid ``x²/a² + y²/b² + z²/c² = 1``.

    Returns
    -------
    mean, gaussian : (n,) float64
        Positive for outward normals.
    """
    p = np.asarray(points, float)
    x, y, z = p.T
    s = x**2 / a**4 + y**2 / b**4 + z**2 / c**4
    gaussian = 1.0 / (a * b * c) ** 2 / s**2
    num = np.abs(x**2 + y**2 + z**2 - a**2 - b**2 - c**2)
    mean = num / (2 * (a * b * c) ** 2 * s**1.5)
    return mean, gaussian


def spectral_noise(points, n_waves: int = 48, base_frequency: float = 1.0, roughness: float = 0.55,
                   lacunarity: float = 1.9, octaves: int = 6, ridged: bool = False,
                   seed: int = 0) -> np.ndarray:
    """Smooth fractal noise at ``points`` from a sum of random plane waves.

    Parameters
    ----------
    points : (n, d) float
        Sample positions (d = 2 or 3).
    n_waves : int
        Plane waves per octave.
    base_frequency : float
        Angular frequency of the first octave (radians per unit length).
    roughness : float
        Amplitude ratio between octaves (0.5 ≈ natural terrain).
    lacunarity : float
        Frequency ratio between octaves.
    octaves : int
        Number of octaves.
    ridged : bool
        Fold each octave as ``1 - |noise|`` to make sharp crests (ridged
        multifractal), the look of eroded rock and mountain ridges.
    seed : int
        Seed of the deterministic generator.

    Returns
    -------
    (n,) float64
        Roughly zero-mean noise with unit-order amplitude.
    """
    p = np.asarray(points, float)
    rng = np.random.default_rng(seed)
    out = np.zeros(len(p))
    amp, freq, total = 1.0, base_frequency, 0.0
    for _ in range(octaves):
        dirs = rng.standard_normal((n_waves, p.shape[1]))
        dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
        phase = rng.uniform(0, 2 * np.pi, n_waves)
        jitter = rng.uniform(0.7, 1.3, n_waves)
        layer = np.sin(freq * (p @ (dirs * jitter[:, None]).T) + phase).sum(1) / np.sqrt(n_waves / 2)
        if ridged:
            layer = 1.0 - np.abs(layer)
            layer = layer * layer - 0.35
        out += amp * layer
        total += amp
        amp *= roughness
        freq *= lacunarity
    return out / total


def rock(n: int = 64, seed: int = 7) -> tuple[np.ndarray, np.ndarray]:
    """A scholar's rock (供石): a tall sphere displaced by ridged fractal noise.

    Parameters
    ----------
    n : int
        Cube-sphere resolution; ``12 n²`` faces (n = 64 gives 49,152).
    seed : int

    Returns
    -------
    vertices, faces
        About 1.6 units tall along y, centred at the origin.
    """
    v, f = cube_sphere(n)
    d = spectral_noise(v, base_frequency=1.6, octaves=6, ridged=True, seed=seed)
    bumps = spectral_noise(v, base_frequency=0.9, octaves=2, seed=seed + 1)
    radius = 1.0 + 0.22 * d + 0.18 * bumps
    out = v * radius[:, None]
    out *= np.array([0.62, 1.0, 0.55])  # a standing stone: taller than wide
    out[:, 0] += 0.12 * np.sin(2.2 * out[:, 1])  # a gentle twist of the silhouette
    return out, f


def mountain(n: int = 200, seed: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """An ink-landscape mountain: ridged fractal height field on a square.

    Parameters
    ----------
    n : int
        Vertices per side; ``2 (n-1)²`` faces (n = 200 gives 79,202).
    seed : int

    Returns
    -------
    vertices, faces
        Ground plane x–z in [-1, 1]², height along +y, an open surface whose
        border sinks to height 0.
    """
    s = np.linspace(-1, 1, n)
    X, Z = np.meshgrid(s, s, indexing="ij")
    xz = np.stack([X.ravel(), Z.ravel()], 1)
    ridges = spectral_noise(xz * 3.0, base_frequency=1.0, octaves=7, ridged=True, seed=seed)
    envelope = np.exp(-1.6 * ((X.ravel() + 0.15) ** 2 + 1.4 * (Z.ravel() - 0.1) ** 2))
    peak2 = 0.6 * np.exp(-9 * ((X.ravel() - 0.55) ** 2 + (Z.ravel() + 0.45) ** 2))
    border = np.clip((1 - np.maximum(np.abs(X.ravel()), np.abs(Z.ravel()))) * 8, 0, 1)
    h = 1.5 * (0.75 * envelope + peak2) * (0.7 + 0.6 * ridges) * border
    verts = np.stack([X.ravel(), h, Z.ravel()], 1)
    faces = uv_grid_faces(n, n, False, False)
    # grid (i along x, j along z): (x, z) counter-clockwise seen from -y; flip for +y up
    faces = faces[:, ::-1]
    return verts, faces


def vase(n_around: int = 256, n_up: int = 160) -> tuple[np.ndarray, np.ndarray]:
    """A closed vase of revolution about y, with rings (grooves) and flutes.

    Parameters
    ----------
    n_around, n_up : int
        Samples around the axis and along the profile; about
        ``2 n_around n_up`` faces (256 × 160 gives 81,408).

    Returns
    -------
    vertices, faces
        Height 2 along y from y = -1, closed at the foot and at the lip.
    """
    t = np.linspace(0.0, 1.0, n_up)
    theta = 2 * np.pi * np.arange(n_around) / n_around
    T, TH = np.meshgrid(t, theta, indexing="ij")
    # body profile: foot, round belly, narrow neck, flared lip
    prof = (0.28 + 0.42 * np.sin(np.pi * np.clip(T * 1.25, 0, 1)) ** 1.4
            + 0.18 * np.exp(-((T - 0.95) / 0.05) ** 2))
    rings = 0.025 * np.sin(2 * np.pi * 14 * T) * np.exp(-((T - 0.35) / 0.18) ** 2)
    flutes = 0.03 * np.cos(12 * TH) * np.exp(-((T - 0.62) / 0.12) ** 2)
    close = np.sin(np.pi * T) ** 0.15  # radius -> 0 at both ends: a closed surface
    radius = (prof + rings + flutes) * close
    y = 2.0 * T - 1.0
    verts = np.stack([radius * np.cos(TH), y, radius * np.sin(TH)], -1).reshape(-1, 3)
    faces = uv_grid_faces(n_up, n_around, False, True)
    # collapse the first and last rings to single pole vertices
    n_ring = n_around
    bottom, top = 0, (n_up - 1) * n_ring
    idx = np.arange(len(verts))
    idx[:n_ring] = bottom
    idx[top:] = top
    faces = idx[faces]
    keep = (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])
    faces = faces[keep]
    used = np.unique(faces)
    remap = np.full(len(verts), -1, np.int64)
    remap[used] = np.arange(len(used))
    verts, faces = verts[used], remap[faces]
    verts[remap[bottom]] = [0.0, -1.0, 0.0]
    verts[remap[top]] = [0.0, 1.0, 0.0]
    tri = verts[faces]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    radial = tri.mean(axis=1) * np.array([1.0, 0.0, 1.0])
    if np.einsum("ij,ij->", normal, radial) < 0:
        faces = faces[:, ::-1]
    return verts, faces
