"""Pieces both viewer paths share: PNG encoding, the ramp strip, mesh coercion, field controls."""

from __future__ import annotations

import io

import ipywidgets as W
import numpy as np

#: degrees of orbit per pixel of mouse drag (the kernel path; viewer.js uses the same number)
DRAG_DEGREES_PER_PIXEL = 0.5


def png_bytes(image) -> bytes:
    """Encode an (h, w), (h, w, 3) or (h, w, 4) array (uint8 or float in [0, 1]) as PNG."""
    from PIL import Image

    arr = np.asarray(image)
    if arr.dtype != np.uint8:
        arr = np.clip(np.rint(arr * 255.0), 0, 255).astype(np.uint8)
    if arr.ndim == 3 and arr.shape[2] == 1:
        arr = arr[:, :, 0]
    buf = io.BytesIO()
    Image.fromarray(arr).save(buf, format="PNG")
    return buf.getvalue()


def decode_png(data: bytes) -> np.ndarray:
    """PNG bytes → (h, w, 3) uint8 (what the viewer shows, alpha dropped)."""
    from PIL import Image

    with Image.open(io.BytesIO(bytes(data))) as im:
        return np.asarray(im.convert("RGB")).copy()


def ramp_preview(image, height=24, width=256) -> np.ndarray:
    """Turn a ramp texture into a displayable uint8 strip, ``t = 0`` on the left.

    A 2D :class:`~inkedu.InkRamp` image has ``v = 1`` in its top row and
    ``v = 0`` (the stroke band) in its bottom row; its ``u = 0`` column (the
    one used when no second signal is given) is laid out horizontally.  A 1D
    :class:`~inkedu.ToonRamp` image (one row, dark to light) is stretched.
    """
    arr = np.asarray(image)
    if arr.dtype != np.uint8:
        arr = np.clip(np.rint(arr * 255.0), 0, 255).astype(np.uint8)
    if arr.ndim == 3:
        arr = arr[..., :3].mean(axis=2).astype(np.uint8)
    if arr.ndim == 1:
        arr = arr[None, :]
    row = arr[::-1, 0] if arr.shape[0] > 1 else arr[0]
    cols = np.linspace(0, len(row) - 1, width).round().astype(int)
    return np.repeat(row[cols][None, :], height, axis=0)


def as_mesh(mesh):
    """A Trimesh from what InkViewer accepts: a Trimesh, a path, a bundled name, (V, F)."""
    import trimesh

    if isinstance(mesh, trimesh.Trimesh):
        return mesh
    from ..figures import resolve_mesh

    return resolve_mesh(mesh)[0]


def field_control(info, value, layout, style):
    """A widget for one InkStyle field, from its metadata (range, step, choices, doc)."""
    from ..errors import ParameterError

    desc = info.name.replace("_", " ")
    common = dict(description=desc, layout=layout, style=style)
    if info.kind == "bool":
        w = W.Checkbox(value=bool(value), indent=False, **common)
    elif info.kind == "choice":
        w = W.Dropdown(options=list(info.choices), value=value, **common)
    elif info.kind == "int":
        w = W.IntSlider(value=int(value), min=int(info.low), max=int(min(info.high, 64)),
                        step=int(info.step or 1), continuous_update=True, **common)
    elif info.kind in ("float", "gain"):
        lo, hi = info.slider
        if value is None or isinstance(value, str):
            raise ParameterError(f"{info.name} is {value!r}, no number to start a slider from; "
                                 f"give one: controls={{{info.name!r}: value}}")
        w = W.FloatSlider(value=float(value), min=lo, max=hi, step=info.step or (hi - lo) / 100,
                          continuous_update=True, readout_format=".2f", **common)
    else:
        raise ParameterError(f"{info.name} ({info.kind}) cannot be put on a slider; set it with style=")
    w.tooltip = f"{info.doc} [{info.origin}]"
    return w
