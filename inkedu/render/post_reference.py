"""The post pass in NumPy: the reference of ``shaders/post.frag``, line by line.

GL-free.  Given what the ink draw wrote (the packed ``ink_buf``: see
:class:`inkedu.render.program.PostState`), the frame's
:class:`~inkedu.render.program.PostState` and the paper tile
(:func:`inkedu.render.program.paper_tile`), :func:`apply` computes the image the
post pass draws.  It computes every step at every pixel, ignoring the ``rect``
outside which the shader draws plain paper: so the comparison with the GPU also
checks that ``rect`` leaves out no pixel that ink can reach.  The shader reads
every input with ``texelFetch`` at integer pixels, so the two agree up to
float32 rounding (a test holds them within 2 grey levels on at least 99 % of
the pixels of real renders).

Colour handling
---------------
Everything is in display values (sRGB-encoded, 0..1 as the 8-bit image will
hold them): the ramps' greys, the paper and ink colours, and every formula of
the post pass.  Nothing is linearised and the framebuffer is a plain RGBA8 one
(no ``GL_FRAMEBUFFER_SRGB``), so the PNG an image is saved to shows the numbers
the formulas give; an sRGB monitor shows a ramp's grey 0.5 as mid grey.

Examples
--------
>>> import numpy as np
>>> from inkedu.render import post_reference, program
>>> from inkedu import InkStyle
>>> st = program.post_state(InkStyle.preset("wash"))
>>> ink = np.full((8, 8, 4), 255, np.uint8)            # blank paper everywhere
>>> out = post_reference.apply(ink, st, program.paper_tile(st.seed))
>>> out.shape, out.dtype.name
((8, 8, 3), 'uint8')
"""

from __future__ import annotations

import numpy as np

__all__ = ["apply", "decode", "normals"]


def _smoothstep(e0, e1, x):
    t = np.clip((x - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def decode(ink_buf: np.ndarray):
    """Ink grey ``c`` and depth ``z`` (1 = background) of an ``ink_buf`` image.

    Parameters
    ----------
    ink_buf : (h, w, 4) uint8

    Returns
    -------
    c, z : (h, w) float64
    """
    a = np.asarray(ink_buf).astype(np.float64)
    c = a[..., 0] / 255.0
    z = (a[..., 1] * 16.0 + np.floor(a[..., 2] / 16.0)) / 4095.0
    return c, z


def normals(ink_buf: np.ndarray) -> np.ndarray:
    """The unit view normals of an ``ink_buf`` image (octahedral, 6 bits a coordinate).

    Returns
    -------
    (h, w, 3) float64
    """
    a = np.asarray(ink_buf).astype(np.float64)
    hi = np.floor(a[..., 2] / 16.0)
    ah = np.floor(a[..., 3] / 64.0)
    o = np.stack([(a[..., 2] - hi * 16.0) * 4.0 + ah, a[..., 3] - ah * 64.0], axis=-1) / 63.0 * 2.0 - 1.0
    n = np.concatenate([o, 1.0 - np.abs(o).sum(axis=-1, keepdims=True)], axis=-1)
    t = np.maximum(-n[..., 2], 0.0)
    n[..., 0] += np.where(n[..., 0] >= 0.0, -t, t)
    n[..., 1] += np.where(n[..., 1] >= 0.0, -t, t)
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


def apply(ink_buf, state, paper, *, return_steps: bool = False):
    """The post pass's output for one frame.

    Parameters
    ----------
    ink_buf : (h, w, 4) uint8
        The ink draw's packed image, top row first (as
        :meth:`inkedu.InkRenderer.post_inputs` returns them).
    state : inkedu.render.program.PostState
    paper : (t, t, 3) uint8
        The paper tile, row 0 = the screen's bottom row.
    return_steps : bool
        Also return a dict of intermediate images (``c0``, ``bleed``,
        ``line``, ``c``) for teaching and debugging.

    Returns
    -------
    (h, w, 3) uint8
        Top row first, like the renderer's images.
    """
    u = state.uniforms
    d = state.defines
    # GL orientation (row 0 = bottom), like gl_FragCoord
    ink = np.asarray(ink_buf)[::-1]
    h_img, w_img = ink.shape[:2]
    raw_c, z = decode(ink)
    fp = u["far_pale"]
    cz = 1.0 - (1.0 - raw_c) * (1.0 - fp * z)
    normal = normals(ink) if d.get("POST_LINES") else None
    yy, xx = np.mgrid[0:h_img, 0:w_img]

    def at(arr, dx, dy):
        """arr at (x + dx, y + dy), clamped to the image (texelFetch of a clamped coordinate)."""
        return arr[np.clip(yy + dy, 0, h_img - 1), np.clip(xx + dx, 0, w_img - 1)]

    t = np.asarray(paper)
    tp = t[yy % t.shape[0], xx % t.shape[1]] / 255.0
    hgt = tp[..., 0]
    c0, z0 = cz, z
    sl, sr, sd, su = ((at(cz, dx, dy), at(z, dx, dy)) for dx, dy in ((-1, 0), (1, 0), (0, -1), (0, 1)))
    c = c0.copy()
    steps = {"c0": c0}
    if d.get("POST_BLEED"):
        def accept(zq):
            return np.clip(2.0 - (zq - z0) * 100.0, 0.0, 1.0)

        wsum = np.ones_like(c0)
        csum = c0.copy()
        for cq, zq in (sl, sr, sd, su):
            a = accept(zq)
            wsum += a
            csum += a * cq
        hb = np.floor(hgt * 255.0 + 0.5).astype(np.int64)
        jr = (hb > 153).astype(np.int64) - (hb < 102).astype(np.int64)
        R = np.maximum(u["bleed_r"] + jr, 1)
        D = np.maximum(u["bleed_d"] + jr, 1)
        for ox, oy in ((R, 0), (-R, 0), (0, R), (0, -R), (D, D), (-D, D), (D, -D), (-D, -D)):
            iy = np.clip(yy + oy, 0, h_img - 1)
            ix = np.clip(xx + ox, 0, w_img - 1)
            a = 0.6 * accept(z[iy, ix])
            wsum += a
            csum += a * cz[iy, ix]
        c = c0 - u["bleed"] * np.maximum(0.0, c0 - csum / wsum)
        steps["bleed"] = c
    g = 0.5 * np.hypot(sr[0] - sl[0], su[0] - sd[0])
    c = c - c * (1.0 - c) * u["edge_dark"] * g
    line = np.zeros_like(c)
    if d.get("POST_LINES"):
        obj = z0 < 1.0
        d2 = np.maximum(sl[1] + sr[1] - 2.0 * z0, sd[1] + su[1] - 2.0 * z0)
        ez = _smoothstep(0.5, 1.0, d2 * u["depth_k"])
        okx = (sl[1] < 1.0) & (sr[1] < 1.0)
        oky = (sd[1] < 1.0) & (su[1] < 1.0)
        dxn = np.where(okx, np.linalg.norm(at(normal, 1, 0) - at(normal, -1, 0), axis=-1), 0.0)
        dyn = np.where(oky, np.linalg.norm(at(normal, 0, 1) - at(normal, 0, -1), axis=-1), 0.0)
        en = _smoothstep(0.5, 1.0, np.maximum(dxn, dyn) * u["crease_k"])
        line = np.where(obj, u["lines"] * np.maximum(ez, en) * (1.0 - fp * z0), 0.0)
        c = c * (1.0 - line)
    steps["line"] = line
    c = c - c * (1.0 - c) * u["grain"] * (1.0 - 2.0 * hgt)
    sk = _smoothstep(u["dry_th"], u["dry_th"] + 0.2, tp[..., 1])
    c = c + u["dry"] * sk * np.clip(1.0 - 2.0 * c, 0.0, 1.0) * (1.0 - c) * (1.0 - line)
    c = np.clip(c, 0.0, 1.0)
    steps["c"] = c
    ink_rgb = np.asarray(u["ink_rgb"], dtype=np.float64)
    paper_rgb = np.asarray(u["paper_rgb"], dtype=np.float64)
    col = ink_rgb + (paper_rgb - ink_rgb) * c[..., None]
    col = col * (1.0 + u["relief"] * (2.0 * tp[..., 2:3] - 1.0))
    out = np.round(np.clip(col, 0.0, 1.0) * 255.0).astype(np.uint8)[::-1]
    out = np.ascontiguousarray(out)
    if return_steps:
        return out, {k: np.ascontiguousarray(v[::-1]) for k, v in steps.items()}
    return out
