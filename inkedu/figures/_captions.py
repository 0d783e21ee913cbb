"""Panel captions: ``"radial · linear · 12.3 ms"`` (mode, texture filter, frame time)."""

from __future__ import annotations

import numpy as np

from ..style import InkStyle

#: What pass 2 shows, per mode (for breakdown captions).
SIGNALS = {
    "radial": "D_w k_r", "mean": "mean curvature", "gaussian": "Gaussian curvature",
    "max": "max principal k1", "min": "min principal k2", "toon": "L·n", "contour": "n·v",
}

PASS_CAPTIONS = {
    "pass1": "pass 1 · n·v (silhouettes)",
    "pass2": "pass 2 · {signal}",
    "both": "combined",
}


def filter_name(mode, style=None, overrides=None) -> str:
    """The texture filter of ``mode``'s pass-1 ramp under a style (``"custom"`` for odd ramps)."""
    st = InkStyle.coerce(style)
    if overrides:
        st = st.replace(**overrides)
    f = getattr(st.ramps(mode)[0], "filter", None)
    return str(f) if f else "custom"


def fmt_ms(ms) -> str:
    """A frame time for a caption (``"– ms"`` when unknown)."""
    if ms is None or not np.isfinite(ms):
        return "– ms"
    if ms >= 100:
        return f"{ms:.0f} ms"
    return f"{ms:.1f} ms"


def caption(mode, style=None, ms=None, extra=None, overrides=None) -> str:
    """``"radial · linear · 12.3 ms"``: mode, texture filter, frame time.

    Parameters
    ----------
    mode : str
    style : str, InkStyle, dict or None
        The style the panel was rendered with (its pass-1 ramp's filter is shown).
    ms : float, optional
        Frame time in milliseconds.
    extra : str, optional
        Inserted after the mode (e.g. the style's name).
    overrides : dict, optional
        Field overrides the panel was rendered with.
    """
    parts = [str(mode), filter_name(mode, style, overrides), fmt_ms(ms)]
    if extra:
        parts.insert(1, str(extra))
    return " · ".join(parts)
