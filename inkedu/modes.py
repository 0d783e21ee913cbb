"""The rendering modes: the one registry every other part of inkedu reads.

A *mode* says what drives the two texture lookups of the paper:

====================  =========================================  ===============
mode                  pass 2 value (scale-free)                  paper
====================  =========================================  ===============
``toon``              — (Eq. (1) into a 1D ramp, no pass 2)      §1, Eq. (1)
``contour``           — (pass 1 alone: ``L·n`` → ink ramp)       §2.1
``radial``            ``D_w k_r · R²`` (per view)                §2.2
``mean``              ``H · R``                                  §3.1
``gaussian``          ``K · R²``                                 §3.2
``max``               ``k_max · R``                              §3.3
``min``               ``k_min · R``                              §3.3
====================  =========================================  ===============

``R`` is the bounding-sphere radius of the mesh (half its box diagonal), so
the numbers are the same for the same shape at any size (a sphere has
``k R = 1``).  This module is GL-free: the renderer, the CLI, figures, widgets
and the browser viewer all take their mode lists, shader defines, captions and
mapping defaults from :data:`REGISTRY`.

Examples
--------
>>> from inkedu import modes
>>> modes.NAMES
('toon', 'contour', 'radial', 'mean', 'gaussian', 'max', 'min')
>>> m = modes.get("radial")
>>> m.define, m.needs_curvature, m.view_dependent, m.value_power
('MODE_RADIAL', True, True, 2)
>>> [m.name for m in modes.curvature_modes()]
['radial', 'mean', 'gaussian', 'max', 'min']
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass

from .errors import ParameterError

__all__ = ["Mode", "Mapping", "REGISTRY", "NAMES", "CURVATURE_NAMES", "get", "check",
           "curvature_modes"]


@dataclass(frozen=True)
class Mapping:
    """A mode's defaults for pass 2's mapping ``t = clamp(offset + gain·value)``.

    ``sign`` picks which side of the value is inked (+1 positive values, -1
    negative ones): the automatic gain is ``-sign / P`` with ``P`` the
    ``percentile``-th percentile of the inked side's magnitude, at least
    ``floor`` and at least ``contrast`` times its median (see
    :func:`inkedu.shading.auto_gain`).  ``dead_zone`` and ``fade`` are in units
    of the mapped value ``|gain·value|`` (see :func:`inkedu.shading.map_value`).
    These are inkedu's choices (the paper gives no numbers); they were tuned
    with ``bench/look.py`` and are the ``None`` defaults of the matching
    :class:`inkedu.InkStyle` fields.
    """

    sign: float
    percentile: float
    dead_zone: float
    fade: float
    floor: float
    contrast: float


@dataclass(frozen=True)
class Mode:
    """One rendering mode.

    Attributes
    ----------
    name : str
        What users type (``mode="radial"``).
    define : str
        The preprocessor symbol the ink shaders test (``#ifdef MODE_RADIAL``).
    needs_curvature : bool
        Whether the mesh's curvature must be computed (pass 2 exists).
    view_dependent : bool
        Whether the pass-2 value changes with the camera (radial only).
    value : str or None
        The per-vertex quantity pass 2 maps: a :class:`~inkedu.curvature.Curvature`
        attribute (``"mean"``, ``"gaussian"``, ``"k_max"``, ``"k_min"``) or
        ``"dwkr"`` (per view); None for toon / contour.
    value_power : int
        Power of the length ``R`` that makes the value scale-free (1 for a
        curvature, 2 for ``D_w k_r`` and Gaussian curvature; 0 without pass 2).
    mapping : Mapping or None
        Pass-2 mapping defaults (None for toon / contour).
    ramps : {"toon", "contour", "ink"}
        Which textures the mode looks up: a 1D toon ramp; the pass-1 ink ramp
        alone; or both ink ramps.
    caption : str
        A short description for figure captions and menus.
    paper : str
        Where the paper describes it.
    """

    name: str
    define: str
    needs_curvature: bool
    view_dependent: bool
    value: str | None
    value_power: int
    mapping: Mapping | None
    ramps: str
    caption: str
    paper: str


REGISTRY: dict[str, Mode] = {m.name: m for m in (
    Mode("toon", "MODE_TOON", False, False, None, 0, None, "toon",
         "cartoon shading: Eq. (1) into a 1D ramp", "§1, Eq. (1), Fig. 1"),
    Mode("contour", "MODE_CONTOUR", False, False, None, 0, None, "contour",
         "pass 1 alone: L·n into the ink ramp (silhouettes)", "§2.1, Fig. 5"),
    Mode("radial", "MODE_RADIAL", True, True, "dwkr", 2,
         Mapping(sign=+1.0, percentile=60.0, dead_zone=0.35, fade=0.5, floor=4.0, contrast=0.0),
         "ink", "radial curvature derivative D_w k_r (view-dependent)", "§2.2, Figs. 6-8"),
    Mode("mean", "MODE_MEAN", True, False, "mean", 1,
         Mapping(sign=-1.0, percentile=80.0, dead_zone=0.30, fade=0.5, floor=3.0, contrast=2.0),
         "ink", "mean curvature (precomputed)", "§3.1, Fig. 9"),
    Mode("gaussian", "MODE_GAUSSIAN", True, False, "gaussian", 2,
         Mapping(sign=-1.0, percentile=80.0, dead_zone=0.30, fade=0.5, floor=9.0, contrast=2.0),
         "ink", "Gaussian curvature (precomputed)", "§3.2, Fig. 9"),
    Mode("max", "MODE_MAX", True, False, "k_max", 1,
         Mapping(sign=+1.0, percentile=92.0, dead_zone=0.30, fade=0.5, floor=3.0, contrast=2.0),
         "ink", "maximum principal curvature (precomputed)", "§3.3, Fig. 9"),
    Mode("min", "MODE_MIN", True, False, "k_min", 1,
         Mapping(sign=-1.0, percentile=80.0, dead_zone=0.30, fade=0.5, floor=3.0, contrast=2.0),
         "ink", "minimum principal curvature (precomputed)", "§3.3, Fig. 9"),
)}

#: Every mode name, in the order menus and figures show them.
NAMES: tuple[str, ...] = tuple(REGISTRY)
#: The modes with a pass 2 (they need the mesh's curvature).
CURVATURE_NAMES: tuple[str, ...] = tuple(n for n, m in REGISTRY.items() if m.needs_curvature)


def check(name) -> str:
    """``name`` if it is a mode, else a :class:`ParameterError` that lists the modes."""
    if isinstance(name, str) and name in REGISTRY:
        return name
    hint = ""
    if isinstance(name, str):
        close = difflib.get_close_matches(name, NAMES, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
    raise ParameterError(f"unknown mode {name!r}{hint}; choose one of {', '.join(NAMES)}")


def get(name) -> Mode:
    """The :class:`Mode` called ``name`` (ParameterError if there is none)."""
    return REGISTRY[check(name)]


def curvature_modes() -> list[Mode]:
    """The modes that have a pass 2, in registry order."""
    return [REGISTRY[n] for n in CURVATURE_NAMES]
