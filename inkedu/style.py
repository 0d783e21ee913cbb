"""The ink style: every parameter that changes an image, in one typed, visible object.

An :class:`InkStyle` is a frozen dataclass.  Each field carries its default,
its valid range or choices, a one-line doc, the group it belongs to, and its
*origin*: the paper (section or equation), rtsc / DeCarlo et al., or an inkedu
addition.  Nothing that changes a picture lives anywhere else: the renderer
reads a style and does exactly what its fields say.

Presets
-------
``paper``
    The paper's method literally: the Fig. 4 ramp on both passes, pass 2's
    mapping ``t = offset + gain·value`` with the paper's Eq. (1) coefficients
    (``offset = a_g a_m + a_l a_m = 0.1``, ``gain = d_l d_m = 0.9``), the
    passes multiplied, none of inkedu's additions (no dead zone, no fade, no
    automatic gain, no smoothing, no minimum stroke width).
``line``
    inkedu's defaults (the pen-and-ink look of the first release): automatic
    gain from a robust percentile, a dead zone and fade, 1-ring curvature
    smoothing, a minimum silhouette width in pixels.
``wash``
    Ink wash (水墨), the look of the paper's title: the five ink tones
    (焦浓重淡清, ``ramp_tones="five"``) in both ramps, a light-ink wash of form
    inside the silhouette (``wash``: pass 1's ramp greys toward the rim), and
    the screen-space post pass (``shaders/post.frag``): rice paper (grain,
    relief, warm colour), ink bleeding into the paper around strokes (never
    across a nearer surface), edge darkening, dry brush (飞白) in dark strokes,
    crease and depth-discontinuity lines (so CAD rims are inked), and far pale,
    near dark (远淡近浓).  Tuned with ``bench/look.py`` for every shared mesh:
    mid-tones >= 25 % of the object, >= 5 tones, contour coverage >= 95 %.
``xieyi``
    Bold free-hand brush (写意): thick, wet strokes in continuous ink, little
    wash (kept near the rim), strong bleed with dark wet edges, heavy dry
    brush; paper a little warmer and the depth fade weaker than ``wash``.

Every effect of ``wash`` and ``xieyi`` is a field that can be switched off
(0); ``line`` and ``paper`` have them all off, draw no post pass and keep their
images byte for byte.

Examples
--------
>>> from inkedu import InkStyle
>>> InkStyle.presets()
('paper', 'line', 'wash', 'xieyi')
>>> s = InkStyle.preset("line").replace(stroke_width=0.3)
>>> s.stroke_width
0.3
>>> InkStyle.preset("paper").gain, InkStyle.preset("paper").offset
(0.9, 0.1)
>>> InkStyle().replace(stroke_widht=0.3)  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
inkedu.errors.ParameterError: unknown style field 'stroke_widht' (did you mean 'stroke_width' ...
>>> InkStyle(softness=2.0)
Traceback (most recent call last):
...
inkedu.errors.ParameterError: softness must be a number in [0, 1], got 2.0
"""

from __future__ import annotations

import dataclasses
import difflib
import html
import json
import math
from collections import OrderedDict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import modes as _modes
from .errors import ParameterError
from .ramp import InkRamp, RampBase, ToonRamp, as_color

__all__ = ["InkStyle", "FieldInfo", "StyleTable", "GROUPS", "FIVE_TONES", "POST_FIELDS"]

#: The groups fields are shown in, in order.
GROUPS = ("pass 1", "pass 2", "passes", "texture", "ink wash", "lines", "post", "toon (Eq. 1)", "implementation")

#: The five ink tones of ink painting (墨分五色), as paper fractions (0 = ink,
#: 1 = paper) for ``ramp_tones="five"``: 焦 scorched 0, 浓 thick 0.18, 重 heavy
#: 0.38, 淡 light 0.62, 清 clear 0.82 (then paper).
FIVE_TONES = (0.0, 0.18, 0.38, 0.62, 0.82)

#: The fields that switch the screen-space post pass on (any of them > 0).
POST_FIELDS = ("paper_grain", "paper_relief", "bleed", "edge_darkening", "dry_brush", "edge_lines", "far_pale")


@dataclass(frozen=True)
class FieldInfo:
    """What a style field is, where it comes from, and what it accepts.

    Attributes
    ----------
    name, kind : str
        ``kind`` is one of ``float``, ``int``, ``bool``, ``choice``,
        ``gain`` (a float or ``"auto"``), ``color``, ``vec3``, ``ramp``,
        ``levels`` (None, an int >= 2 or grey levels in [0, 1]).
    default : object
    doc : str
        One line.
    origin : str
        The paper's section or equation, rtsc / DeCarlo et al., or inkedu.
    group : str
        One of :data:`GROUPS`.
    low, high : float or None
        The valid range (inclusive) of a number.
    choices : tuple or None
        What a ``choice`` accepts.
    step : float or None
        A sensible slider step.
    optional : bool
        Whether None is accepted.
    none_means : str
        What None stands for.
    modes : str
        Which modes use the field: ``all``, ``ink`` (every mode but toon),
        ``curvature`` (modes with a pass 2), ``toon``.
    ui : (float, float) or None
        A slider's range where the valid range is too wide for one.
    """

    name: str
    kind: str
    default: Any
    doc: str
    origin: str
    group: str
    low: float | None = None
    high: float | None = None
    choices: tuple | None = None
    step: float | None = None
    optional: bool = False
    none_means: str = ""
    modes: str = "all"
    ui: tuple | None = None

    @property
    def slider(self) -> tuple[float, float]:
        """The range a slider for this field spans (narrower than the valid range where that is huge)."""
        if self.ui is not None:
            return self.ui
        return (self.low, self.high)

    def allowed(self) -> str:
        """What the field accepts, in words."""
        k = self.kind
        if k == "choice":
            s = "one of " + ", ".join(map(repr, self.choices))
        elif k in ("float", "int"):
            what = "an integer" if k == "int" else "a number"
            s = f"{what} in [{_num(self.low)}, {_num(self.high)}]"
        elif k == "gain":
            s = f"'auto' or a number in [{_num(self.low)}, {_num(self.high)}]"
        elif k == "bool":
            s = "True or False"
        elif k == "color":
            s = "a grey level in [0, 1] or an RGB triple"
        elif k == "vec3":
            s = "3 finite numbers"
        elif k == "ramp":
            s = "an InkRamp or ToonRamp"
        elif k == "levels":
            s = "an integer >= 2, a sequence of >= 2 grey levels in [0, 1], or 'five' (焦浓重淡清)"
        else:  # pragma: no cover - every kind is listed above
            s = k
        return s + (" or None" if self.optional else "")

    def uses(self, mode: str) -> bool:
        """Whether ``mode`` reads this field."""
        m = _modes.get(mode)
        return (self.modes == "all" or (self.modes == "ink" and m.name != "toon")
                or (self.modes == "curvature" and m.needs_curvature)
                or (self.modes == "toon" and m.name == "toon"))


def _num(x):
    if x is None:
        return "-inf"
    return f"{x:g}"


def _f(default, kind, doc, origin, group, *, low=None, high=None, choices=None, step=None,
       optional=False, none_means="", modes="all", ui=None):
    info = dict(kind=kind, doc=doc, origin=origin, group=group, low=low, high=high,
                choices=choices, step=step, optional=optional, none_means=none_means, modes=modes,
                ui=ui)
    return field(default=default, metadata={"inkedu": info})


_P21 = "paper §2.1, Fig. 4"
_P22 = "paper §2.2"
_EQ1 = "paper Eq. (1)"
_MAPD = "inkedu (tuned with bench/look.py; per mode in inkedu.modes)"


@dataclass(frozen=True, eq=True)
class InkStyle:
    """How an ink image looks: the paper's parameters and inkedu's additions.

    Every field is validated when the style is made (also by
    :meth:`replace`); a bad value raises :class:`~inkedu.errors.ParameterError`
    naming the field, the value and what is allowed.  ``InkStyle()`` is the
    ``line`` preset.  See :meth:`describe` for the table of fields, values,
    defaults, origins and docs, and :meth:`fields` for their metadata.

    Fields whose default is None take the mode's value (``dead_zone``,
    ``fade``, ``percentile``, ``gain_floor``, ``gain_contrast``: see
    :data:`inkedu.modes.REGISTRY`; :meth:`for_mode` fills them in).

    Examples
    --------
    >>> from inkedu import InkStyle
    >>> s = InkStyle.preset("line")
    >>> s.for_mode("radial").dead_zone
    0.35
    >>> InkStyle.field_info("stroke_width").origin
    'paper §2.1, Fig. 4'
    >>> s.describe(mode="radial").row("dead_zone")[:40]
    "dead_zone = 0.35 (the mode's) (default N"
    """

    # ---- pass 1: silhouettes (paper §2.1)
    stroke_width: float = _f(0.22, "float", "height of the pass-1 ramp's black band in L·n units: the stroke width",
                             _P21, "pass 1", low=0.0, high=1.0, step=0.01, modes="ink")
    softness: float = _f(0.12, "float", "height of the pass-1 ramp's smooth ink-to-paper transition above the band",
                         "inkedu (the paper's Fig. 4 texture; its profile is not given)", "pass 1",
                         low=0.0, high=1.0, step=0.01, modes="ink")
    min_stroke_px: float = _f(1.5, "float", "pass 1 keeps at least this many pixels of ink at the rim "
                              "(L·n lowered by that many pixels of its screen gradient); 0 = the paper's mapping",
                              "inkedu", "pass 1", low=0.0, high=50.0, step=0.1, modes="ink", ui=(0.0, 8.0))
    ramp1: RampBase | None = _f(None, "ramp", "a custom pass-1 texture (e.g. InkRamp.from_image) instead of the "
                                "parametric one", _P21, "pass 1", optional=True,
                                none_means="built from stroke_width, softness, ramp_tones, pale, paper, ink")
    # ---- pass 2: interior features (paper §2.2, §3)
    feature_width: float = _f(0.12, "float", "height of the pass-2 ramp's black band: how much of a feature's "
                              "range is solid ink", "inkedu (the paper uses the pass-1 texture)", "pass 2",
                              low=0.0, high=1.0, step=0.01, modes="curvature")
    feature_softness: float = _f(0.5, "float", "height of the pass-2 ramp's ink-to-paper transition",
                                 "inkedu", "pass 2", low=0.0, high=1.0, step=0.01, modes="curvature")
    ramp2: RampBase | None = _f(None, "ramp", "a custom pass-2 texture instead of the parametric one", _P22,
                                "pass 2", optional=True,
                                none_means="built from feature_width, feature_softness, ramp_tones, pale, paper, ink")
    gain: float | str = _f("auto", "gain", "pass-2 gain in t = clamp(offset + gain·value), value scale-free; "
                           "'auto': -sign/P, P a percentile of the inked side",
                           "paper §2.2: gain = d_l·d_m; 'auto' is inkedu's", "pass 2",
                           low=-1e6, high=1e6, step=0.05, modes="curvature", ui=(-2.0, 2.0))
    offset: float = _f(1.0, "float", "pass-2 offset in t = clamp(offset + gain·value); 1: value 0 is paper",
                       "paper §2.2: offset = a_g·a_m + a_l·a_m (inkedu default 1)", "pass 2",
                       low=-10.0, high=10.0, step=0.05, modes="curvature", ui=(-1.0, 2.0))
    percentile: float | None = _f(None, "float", "percentile of the inked side's magnitude that the automatic "
                                  "gain maps to solid ink", _MAPD, "pass 2", low=1.0, high=100.0, step=1.0,
                                  optional=True, none_means="the mode's", modes="curvature")
    gain_floor: float | None = _f(None, "float", "least magnitude P the automatic gain may use (uniform curvature "
                                  "such as a sphere's is no feature)", _MAPD, "pass 2", low=0.0, high=1e6,
                                  step=0.5, optional=True, none_means="the mode's", modes="curvature",
                                  ui=(0.0, 20.0))
    gain_contrast: float | None = _f(None, "float", "P is at least this many times the median inked magnitude "
                                     "(a feature must stand out)", _MAPD, "pass 2", low=0.0, high=100.0,
                                     step=0.1, optional=True, none_means="the mode's", modes="curvature",
                                     ui=(0.0, 10.0))
    dead_zone: float | None = _f(None, "float", "|gain·value| at or below which pass 2 leaves the paper white",
                                 _MAPD, "pass 2", low=0.0, high=10.0, step=0.01, optional=True,
                                 none_means="the mode's", modes="curvature", ui=(0.0, 2.0))
    fade: float | None = _f(None, "float", "weak features fade in (smoothstep) over (dead_zone, dead_zone + fade]",
                            _MAPD, "pass 2", low=0.0, high=10.0, step=0.01, optional=True,
                            none_means="the mode's", modes="curvature", ui=(0.0, 2.0))
    smooth: int = _f(1, "int", "iterations of 1-ring curvature and derivative-tensor smoothing (once per mesh)",
                     "rtsc diffuse_curv / diffuse_dcurv, 1-ring form", "pass 2", low=0, high=20, step=1,
                     modes="curvature")
    smooth_radius: float = _f(0.0, "float", "σ of rtsc's Gaussian smoothing of the curvature and derivative "
                              "tensors, in feature sizes (rtsc: 0.5); calms a scan's bumps; 0 = off; before smooth",
                              "rtsc diffuse_curv / diffuse_dcurv (Gaussian, σ = 0.5 feature size)", "pass 2",
                              low=0.0, high=4.0, step=0.05, modes="curvature")
    # ---- how the passes combine
    passes: str = _f("both", "choice", "which lookups to show: both, or each pass alone (for teaching)",
                     "paper §2 (two passes)", "passes", choices=("both", "pass1", "pass2"))
    combine: str = _f("multiply", "choice", "blend of the passes: c1·c2/paper (ink over ink) or min(c1, c2)",
                      "inkedu (the paper does not say how the passes combine)", "passes",
                      choices=("multiply", "darken"), modes="curvature")
    # ---- the textures
    filter: str | None = _f(None, "choice", "texture filter of both ramps: GL_LINEAR (soft) or GL_NEAREST",
                            "paper §2.1 (GL_LINEAR)", "texture", choices=("linear", "nearest"), optional=True,
                            none_means="the ramps' own: linear for ink ramps, nearest for the toon ramp")
    ramp_tones: tuple | None = _f(None, "levels", "quantise the ink ramps' ink-to-paper transition into grey "
                                  "levels (an int N, the levels with 0 = ink and 1 = paper, or 'five')",
                                  "inkedu; 'five' = the five ink tones 焦浓重淡清 (墨分五色)", "texture",
                                  optional=True, none_means="continuous", modes="ink")
    depth_dilution: float = _f(0.0, "float", "normalised depth into the ramps' u axis: far strokes paler "
                               "(far pale, near dark); 0 = off",
                               "inkedu (the paper leaves the u axis open)", "texture", low=0.0, high=1.0,
                               step=0.05, modes="ink")
    pale: float = _f(0.7, "float", "how much the ink ramps pale toward the paper at u = 1", "inkedu", "texture",
                     low=0.0, high=1.0, step=0.05, modes="ink")
    paper: tuple = _f((1.0, 1.0, 1.0), "color", "paper colour (also the background)", "inkedu", "texture")
    ink: tuple = _f((0.0, 0.0, 0.0), "color", "colour of the ramps' black band", "inkedu", "texture",
                    modes="ink")
    # ---- ink wash: graded ink inside the silhouette (the ramps; no post pass needed)
    wash: float = _f(0.0, "float", "light-ink wash of form: pass 1's ramp multiplies its paper fraction by "
                     "1 - wash·(1 - n·v)^wash_falloff (grey toward the rim, paper where the surface faces the eye)",
                     "inkedu; grey interiors after Park et al. 2009 (grey × pow(n·l, s)) and Bousseau et al. 2006 "
                     "(greys first, then modulate)", "ink wash", low=0.0, high=1.0, step=0.05, modes="ink")
    wash_falloff: float = _f(1.0, "float", "exponent of (1 - n·v) in the wash: larger keeps the wash nearer the "
                             "silhouette", "inkedu", "ink wash", low=0.1, high=8.0, step=0.05, modes="ink",
                             ui=(0.25, 4.0))
    wash_layers: float = _f(0.0, "float", "with ramp_tones: the wash snaps down to the tone levels by this much "
                            "(p += wash_layers·(q(p) - p)): flat layered washes instead of a smooth gradient",
                            "inkedu; layered ink (积墨) of ink painting", "ink wash", low=0.0, high=1.0, step=0.05,
                            modes="ink")
    # ---- lines
    suggestive: bool = _f(False, "bool", "overlay rtsc's suggestive contours (zero crossings of k_r with "
                          "D_w k_r / n·v above threshold) as thin lines",
                          "DeCarlo et al. 2003; rtsc (the paper's Fig. 8)", "lines", modes="curvature")
    line_width: float = _f(1.5, "float", "width of the suggestive-contour lines, pixels", "inkedu", "lines",
                           low=0.0, high=50.0, step=0.1, modes="curvature", ui=(0.0, 8.0))
    line_color: tuple | None = _f(None, "color", "colour of the suggestive contours and the outline", "inkedu",
                                  "lines", optional=True, none_means="the pass-1 ramp's ink")
    outline_px: float = _f(0.0, "float", "width of a back-face hull outline, pixels; 0 = off",
                           "Raskar & Cohen 1999 (inkedu addition)", "lines", low=0.0, high=50.0, step=0.1,
                           modes="ink", ui=(0.0, 8.0))
    # ---- the screen-space post pass (shaders/post.frag; NumPy reference inkedu.render.post_reference)
    paper_grain: float = _f(0.0, "float", "paper granulation of the greys: density d = 1 + paper_grain·(1 - 2h), "
                            "c' = c - c(1 - c)(d - 1), h the paper height (pigment settles in the valleys)",
                            "Bousseau et al. NPAR 2006 (paper and density modulation); inkedu's sign and scale",
                            "post", low=0.0, high=1.0, step=0.05)
    paper_relief: float = _f(0.0, "float", "light on the paper's relief: the colour is multiplied by "
                             "1 + paper_relief·(2s - 1), s the lit paper tile (visible on blank paper too)",
                             "MNPR substrate lighting (Montesdeoca et al. 2018); inkedu", "post", low=0.0, high=0.5,
                             step=0.01, ui=(0.0, 0.2))
    paper_seed: int = _f(0, "int", "seed of the procedural paper tile (256² px, tileable, fixed to the screen)",
                         "inkedu (fibres + floc + grain, FFT-filtered, inkedu.render.program.paper_tile)", "post",
                         low=0, high=2**31 - 1, step=1, ui=(0, 100))
    bleed: float = _f(0.0, "float", "ink bleeds into lighter paper around it: c' = c - bleed·max(0, c - blur(c)), "
                      "the blur taking no ink from behind a nearer surface",
                      "Park et al. 2009 (diffusion I·blur(I)^α); MNPR depth-aware bleeding; inkedu's one-sided form",
                      "post", low=0.0, high=1.0, step=0.05)
    bleed_px: float = _f(3.0, "float", "reach of the bleed, pixels (the outer ring of the 13-tap blur)",
                         "inkedu", "post", low=1.0, high=16.0, step=0.5, ui=(1.0, 8.0))
    edge_darkening: float = _f(0.0, "float", "pigment gathers at the edges of a wash: d = 1 + E·|∇c|, "
                               "c' = c - c(1 - c)(d - 1)", "Bousseau et al. NPAR 2006 (edge darkening); MNPR",
                               "post", low=0.0, high=8.0, step=0.1, ui=(0.0, 4.0))
    dry_brush: float = _f(0.0, "float", "dry brush (飞白): where the paper's fibres stand above dry_threshold the "
                          "brush skips: c' = c + dry_brush·s·k·(1 - c), k = clamp(1 - 2c) (strokes, not washes)",
                          "MNPR dry brush (paper height against a threshold); inkedu", "post", low=0.0, high=1.0,
                          step=0.05)
    dry_threshold: float = _f(0.55, "float", "fibre height above which the dry brush skips (s = smoothstep over "
                              "[t, t + 0.2])", "inkedu", "post", low=0.0, high=1.0, step=0.05)
    edge_lines: float = _f(0.0, "float", "opacity of crease and depth-discontinuity lines found in the normal and "
                           "depth buffers (rims of CAD parts, folds); 0 = off",
                           "Saito & Takahashi 1990 (G-buffer edges); Decaudin 1996; inkedu", "post", low=0.0,
                           high=1.0, step=0.05)
    crease_deg: float = _f(40.0, "float", "normal turn across 2 px at which a crease line is full (it fades in "
                           "from half of that)", "inkedu", "post", low=1.0, high=180.0, step=1.0, ui=(5.0, 120.0))
    depth_step: float = _f(0.02, "float", "second difference of depth (in bounding diameters) at which a "
                           "depth-discontinuity line is full (fades in from half)", "inkedu", "post", low=1e-4,
                           high=1.0, step=0.005, ui=(0.002, 0.2))
    far_pale: float = _f(0.0, "float", "far pale, near dark (远淡近浓): ink density times 1 - far_pale·z, z the "
                         "depth across the bounding sphere (0 front, 1 back)",
                         "MNPR atmospheric fade; Park et al. 2009 fog; inkedu", "post", low=0.0, high=1.0,
                         step=0.05)
    # ---- toon (Eq. 1)
    tones: int = _f(3, "int", "levels of the toon ramp", "paper §1, Fig. 1 (3 tones)", "toon (Eq. 1)",
                    low=2, high=256, step=1, modes="toon", ui=(2, 16))
    light: tuple | None = _f(None, "vec3", "point-light position", _EQ1, "toon (Eq. 1)", optional=True,
                             none_means="at the eye (the paper's §2 choice)", modes="toon")
    a_g: float = _f(0.1, "float", "global ambient coefficient", _EQ1, "toon (Eq. 1)", low=0.0, high=10.0,
                    step=0.05, modes="toon", ui=(0.0, 2.0))
    a_l: float = _f(0.0, "float", "ambient coefficient of the light", _EQ1, "toon (Eq. 1)", low=0.0, high=10.0,
                    step=0.05, modes="toon", ui=(0.0, 2.0))
    d_l: float = _f(1.0, "float", "diffuse coefficient of the light", _EQ1, "toon (Eq. 1)", low=0.0, high=10.0,
                    step=0.05, modes="toon", ui=(0.0, 2.0))
    a_m: float = _f(1.0, "float", "ambient coefficient of the material", _EQ1, "toon (Eq. 1)", low=0.0,
                    high=10.0, step=0.05, modes="toon", ui=(0.0, 2.0))
    d_m: float = _f(0.9, "float", "diffuse coefficient of the material", _EQ1, "toon (Eq. 1)", low=0.0,
                    high=10.0, step=0.05, modes="toon", ui=(0.0, 2.0))
    # ---- implementation
    per_view: str = _f("gpu", "choice", "where n·v, k_r, D_w k_r are computed: vertex shader, or NumPy + upload "
                       "per frame (the reference); same picture", "paper §4 future work (GPU)", "implementation",
                       choices=("gpu", "cpu"))
    double_sided: bool = _f(False, "bool", "draw back faces too (default: culled)", "inkedu", "implementation")

    # ------------------------------------------------------------------ validation
    def __post_init__(self):
        for f in dataclasses.fields(self):
            info = _INFO[f.name]
            object.__setattr__(self, f.name, _validate(info, getattr(self, f.name)))

    # ------------------------------------------------------------------ metadata
    @classmethod
    def fields(cls) -> tuple[FieldInfo, ...]:
        """Metadata of every field, in declaration order."""
        return tuple(_INFO.values())

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        return tuple(_INFO)

    @classmethod
    def field_info(cls, name: str) -> FieldInfo:
        """Metadata of one field (ParameterError, with suggestions, if there is none)."""
        cls.check_names([name])
        return _INFO[name]

    @classmethod
    def check_names(cls, names) -> None:
        """Raise a ParameterError naming the first unknown field and the closest ones."""
        for n in names:
            if n not in _INFO:
                close = difflib.get_close_matches(str(n), list(_INFO), n=3)
                hint = f" (did you mean {' or '.join(map(repr, close))}?)" if close else ""
                raise ParameterError(f"unknown style field {n!r}{hint}; see InkStyle.field_names()")

    # ------------------------------------------------------------------ presets
    @classmethod
    def presets(cls, *, registered: bool = True) -> tuple[str, ...]:
        """The names :meth:`preset` accepts (``registered=False``: the built-in ones only)."""
        return tuple(n for n in _PRESETS if registered or n in _BUILTIN)

    @classmethod
    def preset(cls, name: str) -> InkStyle:
        """A named style (see the module docstring)."""
        if isinstance(name, str) and name in _PRESETS:
            return _PRESETS[name][0]
        close = difflib.get_close_matches(str(name), list(_PRESETS), n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise ParameterError(f"unknown style preset {name!r}{hint}; choose one of {', '.join(_PRESETS)}")

    @classmethod
    def preset_doc(cls, name: str) -> str:
        """One line on what a preset is for."""
        cls.preset(name)
        return _PRESETS[name][1]

    @classmethod
    def register(cls, name: str, style: InkStyle, doc: str = "") -> None:
        """Add (or replace) a preset of your own, e.g. one you tuned in a notebook."""
        if not isinstance(name, str) or not name.isidentifier():
            raise ParameterError(f"a preset name must be an identifier-like string, got {name!r}")
        if name in _BUILTIN:
            raise ParameterError(f"{name!r} is a built-in preset; choose another name")
        if not isinstance(style, InkStyle):
            raise ParameterError(f"register needs an InkStyle, got {type(style).__name__}")
        _PRESETS[name] = (style, str(doc))

    @classmethod
    def coerce(cls, style) -> InkStyle:
        """An InkStyle from what ``render(style=...)`` accepts.

        None → ``line``; a preset name; an InkStyle; a dict of fields
        (applied to ``line``).
        """
        if style is None:
            return _PRESETS["line"][0]
        if isinstance(style, InkStyle):
            return style
        if isinstance(style, str):
            return cls.preset(style)
        if isinstance(style, dict):
            return _PRESETS["line"][0].replace(**style)
        raise ParameterError(f"style must be a preset name ({', '.join(_PRESETS)}), an InkStyle or a dict "
                             f"of fields; got {type(style).__name__}")

    # ------------------------------------------------------------------ changing
    def replace(self, **changes) -> InkStyle:
        """A copy with some fields changed (validated, unknown names refused).

        A parametric-ramp field (``stroke_width``, ``softness``, ...) cannot be
        changed while that pass uses a custom ramp: set ``ramp1=None`` (or
        ``ramp2=None``) in the same call.
        """
        if not changes:
            return self
        self.check_names(changes)
        for ramp_field, shaped in (("ramp1", _SHAPES_RAMP1), ("ramp2", _SHAPES_RAMP2)):
            custom = changes.get(ramp_field, getattr(self, ramp_field))
            touched = [k for k in changes if k in shaped]
            if custom is not None and touched:
                raise ParameterError(
                    f"{touched[0]} shapes the parametric {'pass-1' if ramp_field == 'ramp1' else 'pass-2'} "
                    f"ramp, but this style uses a custom {ramp_field}; give one or the other "
                    f"({ramp_field}=None to go back to the parametric ramp)")
        return dataclasses.replace(self, **changes)

    def for_mode(self, mode: str) -> InkStyle:
        """This style with the mode-default fields (None) filled in from :mod:`inkedu.modes`.

        Also checks the combination: ``passes="pass2"`` needs a mode with a
        pass 2, ``suggestive=True`` a curvature mode.
        """
        m = _modes.get(mode)
        if self.passes == "pass2" and not m.needs_curvature:
            raise ParameterError(f'mode {m.name!r} has no pass 2; passes="pass2" needs a curvature mode '
                                 f"({', '.join(_modes.CURVATURE_NAMES)})")
        if self.suggestive and not m.needs_curvature:
            raise ParameterError("suggestive=True needs curvature: use a curvature mode such as 'radial'")
        if m.mapping is None:
            return self
        mp = m.mapping
        fill = {k: getattr(mp, src) for k, src in (("percentile", "percentile"), ("gain_floor", "floor"),
                                                  ("gain_contrast", "contrast"), ("dead_zone", "dead_zone"),
                                                  ("fade", "fade"))
                if getattr(self, k) is None}
        return dataclasses.replace(self, **fill) if fill else self

    # ------------------------------------------------------------------ ramps
    def ramps(self, mode: str) -> tuple[RampBase, RampBase | None]:
        """The (pass-1, pass-2) textures this style gives ``mode``.

        toon: a :class:`~inkedu.ToonRamp` of ``tones`` levels (or ``ramp1``)
        and None; contour: the pass-1 ramp and None; curvature modes: both.
        ``filter``, when set, overrides the ramps' own filter.
        """
        m = _modes.get(mode)
        # with the post pass the ramps hold ink density (white paper, black ink); it paints the colours
        paper, ink = ((1.0, 1.0, 1.0), (0.0, 0.0, 0.0)) if self.has_post else (self.paper, self.ink)
        if m.ramps == "toon":
            if self.ramp1 is not None:
                return _with_filter(self.ramp1, self.filter), None
            return _cached_ramp(("toon", self.tones, self.filter or "nearest", paper)), None
        r1 = self.ramp1 if self.ramp1 is not None else _cached_ramp(
            ("ink", self.stroke_width, self.softness, self.ramp_tones, paper, ink, self.pale, "linear",
             self.wash, self.wash_falloff, self.wash_layers))
        r1 = _with_filter(r1, self.filter)
        if m.ramps == "contour":
            return r1, None
        r2 = self.ramp2 if self.ramp2 is not None else _cached_ramp(
            ("ink", self.feature_width, self.feature_softness, self.ramp_tones, paper, ink,
             self.pale, "linear", 0.0, 1.0, 0.0))
        return r1, _with_filter(r2, self.filter)

    @property
    def has_post(self) -> bool:
        """Whether this style draws the screen-space post pass (any of :data:`POST_FIELDS` above 0).

        Without it a frame is the ink draw alone, straight into the output
        framebuffer (``line`` and ``paper`` pay nothing for the post pass).
        """
        return any(getattr(self, n) > 0 for n in POST_FIELDS)

    # ------------------------------------------------------------------ showing
    def changes(self, base: InkStyle | str | None = None) -> dict:
        """The fields that differ from ``base`` (default: the ``line`` preset)."""
        b = InkStyle.coerce(base)
        return {n: getattr(self, n) for n in _INFO if not _same(getattr(self, n), getattr(b, n))}

    def describe(self, mode: str | None = None, *, only_changed: bool = False) -> StyleTable:
        """A table of every field: value, default, origin, doc (fit for a notebook).

        Parameters
        ----------
        mode : str, optional
            Show the values this mode uses (mode defaults filled in) and
            mark the fields the mode does not read.
        only_changed : bool
            Only the fields that differ from their defaults.
        """
        s = self.for_mode(mode) if mode is not None else self
        rows = []
        for info in _INFO.values():
            value = getattr(s, info.name)
            raw = getattr(self, info.name)
            if only_changed and _same(raw, info.default):
                continue
            used = True if mode is None else info.uses(mode)
            if info.name in ("percentile", "gain_floor", "gain_contrast") and s.gain != "auto":
                used = False  # only the automatic gain reads them
            if info.name in _SHAPES_RAMP1 and self.ramp1 is not None and info.name not in _SHAPES_RAMP2:
                used = False
            note = ""
            if raw is None and value is not None:
                note = f" ({info.none_means})"
            elif value is None and info.none_means:
                note = f" ({info.none_means})"
            rows.append(dict(field=info.name, value=_show(value) + note, default=_show(info.default),
                             changed=not _same(raw, info.default), used=used, group=info.group,
                             origin=info.origin, doc=info.doc, allowed=info.allowed()))
        title = "InkStyle" + (f" for mode {mode!r}" if mode else "")
        return StyleTable(rows, title=title)

    def __repr__(self):
        ch = self.changes()
        name = next((n for n, (st, _) in _PRESETS.items() if st == self), None)
        if name is not None:
            return f"InkStyle.preset({name!r})"
        inner = ", ".join(f"{k}={_show(v)}" for k, v in ch.items())
        return f"InkStyle({inner})"

    # ------------------------------------------------------------------ saving
    def to_dict(self, *, only_changed: bool = False) -> dict:
        """Plain values (JSON-friendly); custom ramps cannot be written this way."""
        out = {}
        for n in _INFO:
            v = getattr(self, n)
            if only_changed and _same(v, _INFO[n].default):
                continue
            if isinstance(v, RampBase):
                raise ParameterError(f"{n} is a custom ramp, which a style file cannot hold; "
                                     "save the ramp's image (ramp.image()) and load it with InkRamp.from_image")
            out[n] = list(v) if isinstance(v, tuple) else v
        return out

    @classmethod
    def from_dict(cls, data: dict, base: InkStyle | str | None = "line") -> InkStyle:
        """The style ``base`` with the fields in ``data`` (as :meth:`to_dict` writes them)."""
        if not isinstance(data, dict):
            raise ParameterError(f"a style must be a mapping of field names to values, got {type(data).__name__}")
        return cls.coerce(base).replace(**data)

    def save(self, path) -> Path:
        """Write the fields that differ from their defaults as JSON (atomically)."""
        p = Path(path)
        text = json.dumps({"inkedu_style": 1, "fields": self.to_dict(only_changed=True)}, indent=1)
        tmp = p.with_name(f".{p.name}.tmp")
        try:
            tmp.write_text(text + "\n", encoding="utf-8")
            tmp.replace(p)
        finally:
            if tmp.exists():
                tmp.unlink()
        return p

    @classmethod
    def load(cls, path) -> InkStyle:
        """Read a style written by :meth:`save`."""
        try:
            data = json.loads(Path(path).read_text(encoding="utf-8"))
        except OSError as exc:
            raise ParameterError(f"cannot read a style from {path}: {exc.strerror or exc}") from None
        except json.JSONDecodeError as exc:
            raise ParameterError(f"{path} is not a style file (invalid JSON: {exc.msg})") from None
        if not isinstance(data, dict) or "fields" not in data:
            raise ParameterError(f"{path} is not an inkedu style file (no 'fields')")
        return cls.from_dict(data["fields"])

    @classmethod
    def parse_value(cls, name: str, text: str):
        """A field's value from text, as the CLI's ``--set NAME=VALUE`` gives it.

        ``none`` → None, ``true``/``false`` → bools, ``a,b,c`` → a triple,
        numbers → numbers; choices and ``auto`` stay strings.
        """
        info = cls.field_info(name)
        t = str(text).strip()
        low = t.lower()
        if low in ("none", "null", "") and info.optional:
            return None
        if info.kind == "bool":
            if low in ("1", "true", "yes", "on"):
                return True
            if low in ("0", "false", "no", "off"):
                return False
            raise ParameterError(f"{name} must be true or false, got {text!r}")
        if info.kind in ("choice",) or (info.kind == "gain" and low == "auto") or (
                info.kind == "levels" and low == "five"):
            return low
        if info.kind == "ramp":
            raise ParameterError(f"{name} is a texture; on the command line use --ramp-image FILE")
        try:
            if info.kind in ("color", "vec3", "levels") and "," in t:
                return tuple(float(x) for x in t.split(","))
            if info.kind in ("int", "levels"):
                return int(t)
            return float(t)
        except ValueError:
            raise ParameterError(f"{name} must be {info.allowed()}, got {text!r}") from None


# ---------------------------------------------------------------------- tables
class StyleTable:
    """Rows of (field, value, default, origin, doc); text for print, HTML for notebooks."""

    columns = ("field", "value", "default", "origin", "doc")

    def __init__(self, rows, title="InkStyle"):
        self.rows = list(rows)
        self.title = title

    def __len__(self):
        return len(self.rows)

    def __iter__(self):
        return iter(self.rows)

    def row(self, name: str) -> str:
        """One field as a sentence."""
        for r in self.rows:
            if r["field"] == name:
                return f"{r['field']} = {r['value']} (default {r['default']}; {r['origin']}): {r['doc']}"
        raise KeyError(name)

    def __str__(self):
        cells = [list(self.columns)] + [[r[c] for c in self.columns] for r in self.rows]
        widths = [min(max(len(c[i]) for c in cells), 48) for i in range(len(self.columns))]

        def line(c, mark=" "):
            return mark + "  ".join(str(s)[:w].ljust(w) for s, w in zip(c, widths))

        out = [self.title, line(cells[0]), " " + "  ".join("-" * w for w in widths)]
        for r, c in zip(self.rows, cells[1:]):
            out.append(line(c, "*" if r["changed"] else (" " if r["used"] else "-")))
        out.append("(* changed from the default; - not used by this mode)")
        return "\n".join(out)

    __repr__ = __str__

    def _repr_html_(self):
        head = "".join(f"<th style='text-align:left'>{c}</th>" for c in self.columns)
        body = []
        group = None
        for r in self.rows:
            if r["group"] != group:
                group = r["group"]
                body.append(f"<tr><td colspan='5'><b>{html.escape(group)}</b></td></tr>")
            style = "" if r["used"] else " style='color:#999'"
            val = html.escape(r["value"])
            val = f"<b>{val}</b>" if r["changed"] else val
            body.append(f"<tr{style}><td><code>{html.escape(r['field'])}</code></td><td>{val}</td>"
                        f"<td>{html.escape(r['default'])}</td><td>{html.escape(r['origin'])}</td>"
                        f"<td>{html.escape(r['doc'])}</td></tr>")
        return (f"<table><caption>{html.escape(self.title)} (bold: changed; grey: not used by this mode)"
                f"</caption><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>")


# ---------------------------------------------------------------------- validation
def _validate(info: FieldInfo, value):
    name = info.name
    if value is None:
        if info.optional:
            return None
        raise ParameterError(f"{name} must be {info.allowed()}, got None")
    k = info.kind
    if k == "float":
        return _number(info, value, float)
    if k == "int":
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
            raise ParameterError(f"{name} must be {info.allowed()}, got {value!r}")
        return _number(info, value, int)
    if k == "gain":
        if isinstance(value, str):
            if value == "auto":
                return value
            raise ParameterError(f"{name} must be {info.allowed()}, got {value!r}")
        return _number(info, value, float)
    if k == "bool":
        if isinstance(value, (bool, np.bool_)):
            return bool(value)
        raise ParameterError(f"{name} must be True or False, got {value!r}")
    if k == "choice":
        if isinstance(value, str) and value in info.choices:
            return value
        raise ParameterError(f"{name} must be {info.allowed()}, got {value!r}")
    if k == "color":
        return tuple(float(x) for x in as_color(value, name))
    if k == "vec3":
        try:
            arr = np.asarray(value, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise ParameterError(f"{name} must be 3 finite numbers, got {value!r}") from None
        if arr.shape != (3,) or not np.all(np.isfinite(arr)):
            raise ParameterError(f"{name} must be 3 finite numbers, got {value!r}")
        return tuple(float(x) for x in arr)
    if k == "ramp":
        if isinstance(value, RampBase):
            return value
        raise ParameterError(f"{name} must be an InkRamp or ToonRamp, got {type(value).__name__}")
    if k == "levels":
        if isinstance(value, str) and value == "five":
            return FIVE_TONES
        return InkRamp.check_tones(value, name)
    raise AssertionError(k)  # pragma: no cover


def _number(info, value, cast):
    name = info.name
    if isinstance(value, (bool, np.bool_, str)):
        raise ParameterError(f"{name} must be {info.allowed()}, got {value!r}")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be {info.allowed()}, got {value!r}") from None
    lo = -math.inf if info.low is None else info.low
    hi = math.inf if info.high is None else info.high
    if not math.isfinite(x) or x < lo or x > hi or (cast is int and x != int(x)):
        raise ParameterError(f"{name} must be {info.allowed()}, got {value!r}")
    return int(x) if cast is int else x


def _same(a, b) -> bool:
    if isinstance(a, RampBase) or isinstance(b, RampBase):
        return a is b
    return a == b


def _show(v) -> str:
    if v is None:
        return "None"
    if isinstance(v, float):
        return f"{v:g}"
    if isinstance(v, tuple):
        if len(v) == 3 and len(set(v)) == 1 and all(isinstance(x, float) for x in v):
            return f"{v[0]:g}"  # a grey
        return "(" + ", ".join(_show(x) for x in v) + ")"
    if isinstance(v, str):
        return repr(v)
    return repr(v)


# ---------------------------------------------------------------------- ramps cache
_RAMPS: OrderedDict = OrderedDict()


def _cached_ramp(key):
    r = _RAMPS.get(key)
    if r is None:
        if key[0] == "toon":
            _, levels, filt, paper = key
            r = ToonRamp(levels, filter=filt, paper=paper)
        else:
            _, sw, soft, tones, paper, ink, pale, filt, wash, falloff, layers = key
            r = InkRamp(stroke_width=sw, softness=soft, tones=tones, paper=paper, ink=ink, pale=pale,
                        filter=filt, wash=wash, wash_falloff=falloff, layers=layers)
        _RAMPS[key] = r
        while len(_RAMPS) > 64:
            _RAMPS.popitem(last=False)
    else:
        _RAMPS.move_to_end(key)
    return r


def _with_filter(ramp, filt):
    if filt is None or ramp.filter == filt:
        return ramp
    key = ("filter", id(ramp), ramp.key, filt)
    r = _RAMPS.get(key)
    if r is None or r.key != ramp.key:
        r = _RAMPS[key] = ramp.with_filter(filt)
    return r


# ---------------------------------------------------------------------- field table
_INFO: dict[str, FieldInfo] = {
    f.name: FieldInfo(name=f.name, default=f.default, **f.metadata["inkedu"])
    for f in dataclasses.fields(InkStyle)
}
# the fields that shape each parametric ramp (refused while that pass has a custom ramp)
_SHAPES_RAMP1 = ("stroke_width", "softness", "wash", "wash_falloff", "wash_layers")
_SHAPES_RAMP2 = ("feature_width", "feature_softness")

_LINE = InkStyle()
_PAPER = InkStyle(
    feature_width=_LINE.stroke_width, feature_softness=_LINE.softness,  # the Fig. 4 ramp on both passes
    gain=round(_LINE.d_l * _LINE.d_m, 12),  # d_l·d_m
    offset=round(_LINE.a_g * _LINE.a_m + _LINE.a_l * _LINE.a_m, 12),  # a_g·a_m + a_l·a_m
    dead_zone=0.0, fade=0.0, smooth=0, min_stroke_px=0.0, combine="multiply",
)
_WASH = _LINE.replace(
    ramp_tones="five", wash=0.45, wash_falloff=0.7, wash_layers=0.6, softness=0.2, feature_width=0.05,
    feature_softness=0.9, paper=(0.96, 0.94, 0.89), ink=(0.07, 0.065, 0.06),
    paper_grain=0.6, paper_relief=0.06, bleed=0.8, bleed_px=4.0, edge_darkening=1.0, dry_brush=0.4,
    dry_threshold=0.55, edge_lines=0.9, crease_deg=40.0, depth_step=0.02, far_pale=0.45)
_XIEYI = _WASH.replace(
    ramp_tones=None, stroke_width=0.3, softness=0.18, wash=0.45, wash_falloff=1.6, feature_width=0.12,
    feature_softness=0.6, bleed=1.0, bleed_px=5.0, edge_darkening=2.0, dry_brush=0.85, dry_threshold=0.5,
    edge_lines=1.0, far_pale=0.3, paper=(0.95, 0.92, 0.85))
_PRESETS: dict[str, tuple[InkStyle, str]] = {
    "paper": (_PAPER, "the paper's method literally: Fig. 4 ramp on both passes, t = offset + gain·value "
                      "with Eq. (1)'s coefficients, passes multiplied, no inkedu additions"),
    "line": (_LINE, "inkedu's pen-and-ink defaults: automatic gain, dead zone and fade, smoothing, "
                    "a minimum stroke width"),
    "wash": (_WASH, "ink wash (水墨): five-tone graded ink, a light wash of form, rice paper, bleed, dry brush, "
                    "crease and depth lines, far pale near dark"),
    "xieyi": (_XIEYI, "bold free-hand brush (写意): thick wet strokes, strong bleed and dry brush, little wash"),
}
_BUILTIN = frozenset(_PRESETS)
