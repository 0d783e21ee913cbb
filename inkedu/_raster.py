"""A small NumPy rasteriser and the ink pipeline on top of it, for teaching.

What the GPU does between inkedu's vertex shader and its fragment shader,
written out in NumPy so a student can run the paper's method by hand and
compare the result with :meth:`inkedu.InkRenderer.render` pixel by pixel:

* :func:`project` — world points to pixel coordinates with the camera's
  OpenGL matrices (:func:`inkedu.render.program.projection_matrix`);
* :func:`rasterize` — triangles to pixels: back faces culled, a z-buffer,
  per-vertex values interpolated **perspective-correctly** (as OpenGL
  interpolates a shader's outputs);
* :func:`ink_numpy` — both passes of the paper: per-vertex texture
  coordinates (``n·v``; ``t = clamp(offset + gain·value)``), rasterised,
  looked up in the ramps per pixel (:meth:`inkedu.InkRamp.sample`) and
  multiplied, as ``shaders/ink.frag`` does.

Nothing here is used to render; it is slow next to the GPU (a second or so
for 50K triangles at 256²) and exists to show there is no magic.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import MeshError, ParameterError

__all__ = ["Raster", "project", "rasterize", "ink_numpy"]

#: Candidate pixels per chunk of faces (bounds the memory of :func:`rasterize`).
_CHUNK = 2_000_000


def _arrays(mesh):
    try:
        v = np.asarray(mesh.vertices, dtype=np.float64)
        f = np.asarray(mesh.faces, dtype=np.int64)
    except AttributeError:
        try:
            v, f = (np.asarray(a) for a in mesh)
            v, f = v.astype(np.float64), f.astype(np.int64)
        except (TypeError, ValueError):
            raise MeshError("give a trimesh.Trimesh or a (vertices, faces) pair") from None
    if v.ndim != 2 or v.shape[1] != 3 or f.ndim != 2 or f.shape[1] != 3 or len(f) == 0:
        raise MeshError("need (n, 3) vertices and (m, 3) faces")
    if f.min() < 0 or f.max() >= len(v):
        raise MeshError("face indices outside the vertex list")
    return v, f


def _size(width, height):
    for name, x in (("width", width), ("height", height)):
        if isinstance(x, bool) or not isinstance(x, (int, np.integer)) or not (1 <= x <= 4096):
            raise ParameterError(f"{name} must be an integer in 1..4096, got {x!r}")
    return int(width), int(height)


def project(camera, points, width, height):
    """World points to window coordinates, as OpenGL maps them.

    Parameters
    ----------
    camera : inkedu.Camera
    points : (n, 3) float
    width, height : int

    Returns
    -------
    x, y : (n,) float
        Pixel coordinates, x to the right and y **down** from the top-left
        corner; pixel ``(row, col)`` has its centre at ``(col + 0.5, row + 0.5)``.
    z : (n,) float
        Normalised device depth in [-1, 1] (what the z-buffer compares).
    w : (n,) float
        Clip-space w: the distance in front of the camera along its axis.
    """
    from .render.program import projection_matrix

    width, height = _size(width, height)
    p = np.asarray(points, dtype=np.float64)
    V = np.linalg.inv(camera.pose)
    P = projection_matrix(camera.yfov, camera.znear, camera.zfar, width / height)
    clip = np.column_stack([p, np.ones(len(p))]) @ (P @ V).T
    w = clip[:, 3]
    safe = np.where(np.abs(w) > 1e-300, w, 1e-300)
    ndc = clip[:, :3] / safe[:, None]
    x = (ndc[:, 0] + 1.0) * 0.5 * width
    y = (1.0 - ndc[:, 1]) * 0.5 * height
    return x, y, ndc[:, 2], w


@dataclass(frozen=True, eq=False)
class Raster:
    """Which face covers each pixel, and per-vertex values interpolated there.

    Attributes
    ----------
    mask : (h, w) bool
        Pixels covered by a (front-facing) triangle.
    face : (h, w) int
        The visible face per pixel, -1 on the background.
    depth : (h, w) float
        Distance in front of the camera along its axis (0 on the background),
        like ``InkRenderer.render(..., return_depth=True)``.
    values : dict of str -> (h, w) or (h, w, k) float
        The per-vertex arrays given to :func:`rasterize`, interpolated
        perspective-correctly (0 on the background).
    """

    mask: np.ndarray
    face: np.ndarray
    depth: np.ndarray
    values: dict = field(default_factory=dict)
    _geometry: tuple = field(default=(), repr=False)

    def __getitem__(self, name):
        return self.values[name]

    def fwidth(self, name) -> np.ndarray:
        """GLSL's ``fwidth(value) = |dFdx| + |dFdy|`` of an interpolated value, per pixel.

        As a GPU computes it: per 2×2 pixel quad, from the differences of
        the value at the quad's first pixel and its right and upper
        neighbours, each evaluated on the triangle that covers the pixel
        (extrapolated past its edges, like the GPU's helper pixels).

        Returns
        -------
        (h, w) float
            0 on the background.
        """
        x, yg, w, f, per_vertex = self._geometry
        a = per_vertex[name]
        if a.ndim != 1:
            raise ParameterError(f"fwidth needs a scalar value; {name!r} has shape {a.shape}")
        h, wd = self.mask.shape
        rows, cols = np.nonzero(self.mask)
        face = f[self.face[rows, cols]]
        py = h - 1 - rows
        qx = (cols // 2) * 2 + 0.5
        qy = (py // 2) * 2 + 0.5
        X, Y, W, A = x[face], yg[face], w[face], a[face]

        def at(cx, cy):
            ar = (X[:, 1] - X[:, 0]) * (Y[:, 2] - Y[:, 0]) - (X[:, 2] - X[:, 0]) * (Y[:, 1] - Y[:, 0])
            l0 = ((X[:, 1] - cx) * (Y[:, 2] - cy) - (X[:, 2] - cx) * (Y[:, 1] - cy)) / ar
            l1 = ((X[:, 2] - cx) * (Y[:, 0] - cy) - (X[:, 0] - cx) * (Y[:, 2] - cy)) / ar
            lam = np.stack([l0, l1, 1.0 - l0 - l1], 1) / W
            return (lam * A).sum(1) / lam.sum(1)

        base = at(qx, qy)
        out = np.zeros((h, wd))
        out[rows, cols] = np.abs(at(qx + 1.0, qy) - base) + np.abs(at(qx, qy + 1.0) - base)
        return out


def rasterize(mesh, camera, width, height, values=None, *, cull=True) -> Raster:
    """Scan-convert a triangle mesh with a z-buffer and interpolate per-vertex values.

    The same steps as OpenGL's fixed pipeline: project the corners, drop
    back faces (counter-clockwise on screen is front), test every pixel
    centre inside each triangle's bounding box with edge functions, keep the
    nearest triangle per pixel, and interpolate each per-vertex value with
    perspective-correct barycentric weights ``(λ_i / w_i) / Σ_j (λ_j / w_j)``.

    Parameters
    ----------
    mesh : trimesh.Trimesh or (vertices, faces)
    camera : inkedu.Camera
    width, height : int
    values : dict of str -> (n,) or (n, k) array, optional
        Per-vertex values to interpolate (e.g. ``{"t1": ndotv}``).
    cull : bool
        Drop back faces (as the renderer does unless ``double_sided``).

    Returns
    -------
    Raster

    Raises
    ------
    MeshError, ParameterError
        Bad mesh, size or values (with what is wrong).
    """
    from .camera import as_camera

    v, f = _arrays(mesh)
    width, height = _size(width, height)
    cam = as_camera(camera, v)
    vals = {}
    for name, a in (values or {}).items():
        a = np.asarray(a, dtype=np.float64)
        if a.shape[:1] != (len(v),) or a.ndim > 2:
            raise ParameterError(f"values[{name!r}] must have one entry per vertex: shape ({len(v)},) "
                                 f"or ({len(v)}, k), got {a.shape}")
        vals[name] = a
    x, y, z, w = project(cam, v, width, height)
    yg = height - y  # OpenGL window y (up), where counter-clockwise is front facing
    x0, x1, x2 = x[f[:, 0]], x[f[:, 1]], x[f[:, 2]]
    y0, y1, y2 = yg[f[:, 0]], yg[f[:, 1]], yg[f[:, 2]]
    area = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
    front = (w[f] > 0).all(axis=1) & (np.abs(area) > 1e-12)
    if cull:
        front &= area > 0
    fi = np.flatnonzero(front)
    xs = np.stack([x0, x1, x2], 1)[fi]
    ys = np.stack([y0, y1, y2], 1)[fi]
    i0 = np.clip(np.ceil(xs.min(1) - 0.5), 0, width).astype(np.int64)
    i1 = np.clip(np.floor(xs.max(1) - 0.5), -1, width - 1).astype(np.int64)
    j0 = np.clip(np.ceil(ys.min(1) - 0.5), 0, height).astype(np.int64)
    j1 = np.clip(np.floor(ys.max(1) - 0.5), -1, height - 1).astype(np.int64)
    nx = np.maximum(i1 - i0 + 1, 0)
    ny = np.maximum(j1 - j0 + 1, 0)
    counts = nx * ny

    zbuf = np.full(width * height, np.inf)
    fbuf = np.full(width * height, -1, dtype=np.int64)
    bary = np.zeros((width * height, 3))
    starts = np.concatenate([[0], np.cumsum(counts)])
    a = 0
    while a < len(fi):
        b = int(np.searchsorted(starts, starts[a] + _CHUNK, side="right")) - 1
        b = max(b, a + 1)
        sl = slice(a, b)
        c = counts[sl]
        total = int(c.sum())
        a = b
        if total == 0:
            continue
        k = np.repeat(np.arange(len(c)), c)
        local = np.arange(total) - np.repeat(starts[sl] - starts[sl.start], c)
        px = i0[sl][k] + local % nx[sl][k]
        py = j0[sl][k] + local // nx[sl][k]
        cx, cy = px + 0.5, py + 0.5
        X, Y = xs[sl][k], ys[sl][k]
        ar = area[fi[sl]][k]
        l0 = ((X[:, 1] - cx) * (Y[:, 2] - cy) - (X[:, 2] - cx) * (Y[:, 1] - cy)) / ar
        l1 = ((X[:, 2] - cx) * (Y[:, 0] - cy) - (X[:, 0] - cx) * (Y[:, 2] - cy)) / ar
        l2 = 1.0 - l0 - l1
        inside = (l0 >= 0) & (l1 >= 0) & (l2 >= 0)
        if not inside.any():
            continue
        k, px, py = k[inside], px[inside], py[inside]
        lam = np.stack([l0[inside], l1[inside], l2[inside]], 1)
        face = fi[sl][k]
        zz = (lam * z[f[face]]).sum(1)
        pix = (height - 1 - py) * width + px  # image rows from the top
        order = np.lexsort((zz, pix))
        pix, zz, face, lam = pix[order], zz[order], face[order], lam[order]
        first = np.ones(len(pix), bool)
        first[1:] = pix[1:] != pix[:-1]
        pix, zz, face, lam = pix[first], zz[first], face[first], lam[first]
        better = zz < zbuf[pix]
        pix, zz, face, lam = pix[better], zz[better], face[better], lam[better]
        zbuf[pix], fbuf[pix], bary[pix] = zz, face, lam

    covered = fbuf >= 0
    out = {}
    depth = np.zeros(width * height)
    if covered.any():
        cf = f[fbuf[covered]]
        pw = bary[covered] / w[cf]  # perspective-correct weights
        norm = pw.sum(1)
        depth[covered] = 1.0 / norm
        pw /= norm[:, None]
        for name, arr in vals.items():
            img = np.zeros((width * height,) + arr.shape[1:])
            img[covered] = np.einsum("ij,ij...->i...", pw, arr[cf])
            out[name] = img.reshape((height, width) + arr.shape[1:])
    else:
        for name, arr in vals.items():
            out[name] = np.zeros((height, width) + arr.shape[1:])
    return Raster(mask=covered.reshape(height, width), face=fbuf.reshape(height, width),
                  depth=depth.reshape(height, width), values=out, _geometry=(x, yg, w, f, vals))


def ink_numpy(mesh, mode="radial", camera=None, style=None, *, width=256, height=None, curvature=None,
              **overrides):
    """The paper's two passes in NumPy: what ``InkRenderer.render`` computes, step by step.

    Per vertex: ``t1 = n·v`` (pass 1; Eq. (1) into the toon ramp for
    ``toon``), ``t2 = map_value(value·R^p)`` with the style's gain, offset,
    dead zone and fade (pass 2), ``u`` from depth when ``depth_dilution`` is
    set.  Rasterised with :func:`rasterize`; per pixel the ramps are looked up
    (:meth:`inkedu.InkRamp.sample`, GL_LINEAR or GL_NEAREST) and multiplied
    (``combine="multiply"``: ``c1·c2 / paper``) or darkened (``min``).

    Parameters
    ----------
    mesh, mode, camera, style, **overrides
        As for :meth:`inkedu.InkRenderer.render`.
    width, height : int
        Image size (height defaults to width).
    curvature : inkedu.curvature.Curvature, optional

    Returns
    -------
    image : (h, w, 3) uint8
    raster : Raster
        With the per-pixel ``t1``, ``t2`` and ``u``.

    Notes
    -----
    ``min_stroke_px`` uses :meth:`Raster.fwidth` (the screen derivative of
    ``n·v`` per 2×2 pixel quad, as the GPU computes it).  Suggestive-contour
    lines and the outline are not reproduced.
    """
    from . import modes as _modes
    from .camera import as_camera, bounding_sphere
    from .curvature import compute
    from .curvature.view import ndotv as _ndotv
    from .shading import gain_for, map_value, toon_intensity
    from .style import InkStyle

    m = _modes.get(mode)
    st = InkStyle.coerce(style)
    if overrides:
        st = st.replace(**overrides)
    st = st.for_mode(m.name)
    if st.suggestive or st.outline_px > 0:
        raise ParameterError("ink_numpy does not draw suggestive contours or outlines; "
                             "set suggestive=False and outline_px=0")
    height = width if height is None else height
    v, f = _arrays(mesh)
    cam = as_camera(camera, v)
    curv = None
    if m.needs_curvature:
        curv = (curvature if curvature is not None else compute((v, f))).smoothed(st.smooth)
        normals = np.asarray(curv.normals)
    elif curvature is not None:
        normals = np.asarray(curvature.normals)
    else:
        from .curvature.frames import vertex_normals

        normals = vertex_normals(v, f)
    # ---- per vertex (ink.vert)
    eye = np.asarray(cam.position, dtype=np.float64)
    if m.name == "toon":
        L = (eye - v) if st.light is None else (np.asarray(st.light) - v)
        L /= np.maximum(np.linalg.norm(L, axis=1, keepdims=True), 1e-300)
        t1 = toon_intensity(np.einsum("ij,ij->i", normals, L), st.a_g, st.a_l, st.d_l, st.a_m, st.d_m)
    else:
        t1 = _ndotv(v, normals, eye)
    t2 = np.ones(len(v))
    if m.needs_curvature:
        if m.view_dependent:
            value = curv.per_view(eye).dwkr
        else:
            value = np.asarray(getattr(curv, m.value))
        value = value * curv.length ** m.value_power
        t2 = map_value(value, gain_for(curv, m.name, st), st.offset, st.dead_zone, st.fade)
    center, radius = bounding_sphere(v)
    d_c = float(np.linalg.norm(eye - center))
    dist = np.linalg.norm(eye - v, axis=1)
    u = np.clip(st.depth_dilution * (dist - (d_c - radius)) / max(2.0 * radius, 1e-300), 0.0, 1.0)
    # ---- rasterise (the GPU interpolates the coordinates, not the greys)
    ras = rasterize((v, f), cam, width, height, {"t1": t1, "t2": t2, "u": u}, cull=not st.double_sided)
    # ---- per pixel (ink.frag)
    r1, r2 = st.ramps(m.name)
    T1, T2, U = ras["t1"], ras["t2"], ras["u"]
    if m.name != "toon" and st.min_stroke_px > 0:
        T1 = T1 - st.min_stroke_px * ras.fwidth("t1")

    def rgb(x):
        x = np.asarray(x, dtype=np.float64)
        return np.repeat(x[..., None], 3, axis=-1) if x.ndim == 2 else x

    c1 = rgb(r1.sample(T1, U))
    paper = np.asarray(r1.paper_rgb, dtype=np.float64)
    if r2 is None or st.passes == "pass1":
        c = c1
    else:
        c2 = rgb(r2.sample(T2, U))
        if st.passes == "pass2":
            c = c2
        elif st.combine == "darken":
            c = np.minimum(c1, c2)
        else:
            c = c1 * c2 / (np.maximum(paper, 1.0 / 255.0) * 255.0)
    img = np.where(ras.mask[..., None], c, paper * 255.0)
    return np.clip(np.round(img), 0, 255).astype(np.uint8), ras
