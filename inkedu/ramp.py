"""Ink ramps: the greyscale textures the paper's two passes look up.

The paper draws no lines: every vertex gets a scalar, the scalar becomes a
texture coordinate, and a small greyscale texture does the drawing.

* :class:`InkRamp` is the 2D ink texture of the paper's Fig. 4.  Its vertical
  coordinate ``v`` is the pass's scalar (pass 1: ``L·n``; pass 2: the mapped
  curvature ``t``).  Near ``v = 0`` lies a **black band whose width is the
  stroke width** (the paper: "the width of the black band in the texture is the
  stroke width in the image"), then a soft transition (``softness``), optional
  grey tone levels, then paper.  The horizontal coordinate ``u`` is a second,
  optional signal (default constant 0); along ``u`` the ink pales toward the
  paper (``pale``) and may carry a brush grain, so feeding normalised depth
  into ``u`` gives "far pale, near dark".
* :class:`ToonRamp` is the 1D ramp of cartoon shading (paper's Eq. (1) and
  Fig. 1): a few flat tones indexed by the lit intensity.

Sampling follows OpenGL: ``filter="linear"`` (``GL_LINEAR``) blends
neighbouring texels, ``"nearest"`` (``GL_NEAREST``) gives hard bands; the
texture is clamped to its edge texels and never mipmapped.
:meth:`InkRamp.sample` reproduces the GPU lookup in NumPy.

Orientation of :meth:`InkRamp.image`: rows top to bottom go from ``v = 1``
(paper) at the top to ``v = 0`` (the stroke band) at the bottom, columns left
to right from ``u = 0`` to ``u = 1`` — the texture as drawn with v pointing up.

Examples
--------
>>> from inkedu.ramp import InkRamp, ToonRamp
>>> r = InkRamp(stroke_width=0.2, softness=0.1)
>>> img = r.image()
>>> img.shape, img.dtype.name
((256, 32), 'uint8')
>>> int(r.sample(0.05)), int(r.sample(0.9))   # in the band: ink; above: paper
(0, 255)
>>> ToonRamp(3).image().ravel().tolist()     # three flat tones, dark to light
[76, 166, 255]
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

from .errors import ParameterError

__all__ = ["FILTERS", "MAX_TEXTURE_SIZE", "InkRamp", "ToonRamp", "RampBase", "as_color"]

#: Texture filters a ramp may ask for (OpenGL ``GL_LINEAR`` / ``GL_NEAREST``).
FILTERS = ("linear", "nearest")


def as_color(value, name) -> np.ndarray:
    """A colour as (3,) float in [0, 1]; accepts a grey float, 3 floats or 3 ints 0..255."""
    if isinstance(value, str):
        raise ParameterError(f"{name} must be a grey level in [0, 1] or an RGB triple, got {value!r}")
    arr = np.asarray(value, dtype=float).reshape(-1)
    if arr.size == 1:
        arr = np.repeat(arr, 3)
    if arr.size != 3 or not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} must be a grey level in [0, 1] or an RGB triple, got {value!r}")
    if np.any(arr > 1.0):
        if np.all(arr <= 255) and np.all(arr >= 0):
            arr = arr / 255.0
        else:
            raise ParameterError(f"{name} must be in [0, 1] (or 0..255), got {value!r}")
    if np.any(arr < 0.0):
        raise ParameterError(f"{name} must be in [0, 1], got {value!r}")
    return arr


def _check_filter(filter) -> str:
    if filter not in FILTERS:
        raise ParameterError(f"filter must be one of {FILTERS}, got {filter!r}")
    return filter


def _fraction(value, name, lo=0.0, hi=1.0, open_lo=False) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"{name} must be a number in [{lo}, {hi}], got {value!r}") from exc
    if not np.isfinite(x) or x < lo or x > hi or (open_lo and x == lo):
        raise ParameterError(f"{name} must be a number in {'(' if open_lo else '['}{lo}, {hi}], got {value!r}")
    return x


#: Longest side of a ramp image: OpenGL 4.1 and later guarantee textures of
#: at least 16384 texels per side (Mesa's llvmpipe allows exactly that), so
#: a larger picture is refused here, in one line, before GL sees it.
MAX_TEXTURE_SIZE = 16384


def _check_ramp_size(h, w, what):
    if h < 1 or w < 1:
        raise ParameterError(f"{what} is empty ({h} x {w} pixels)")
    if h > MAX_TEXTURE_SIZE or w > MAX_TEXTURE_SIZE:
        raise ParameterError(
            f"{what} is {w} x {h} pixels; a ramp texture may be at most {MAX_TEXTURE_SIZE} "
            f"pixels on a side (what OpenGL guarantees) - scale it down (a few hundred rows are plenty)")


def _read_ramp_image(path) -> np.ndarray:
    """A ramp file as an (h, w, 3) uint8 array, read at its real bit depth."""
    from PIL import Image

    try:
        im = Image.open(path)
    except (OSError, ValueError, Image.DecompressionBombError) as exc:
        raise ParameterError(f"cannot read a ramp image from {path!s}: {exc}") from None
    with im:
        _check_ramp_size(im.height, im.width, f"the ramp image {path!s}")
        try:
            if im.mode in ("I;16", "I;16L", "I;16B", "I;16N", "I", "F"):
                # 16-bit and float pictures: keep their depth (convert("RGB") clips them)
                arr = np.asarray(im)
                if im.mode == "I" and arr.size and (arr.min() < 0 or arr.max() > 65535):
                    raise ParameterError(
                        f"the ramp image {path!s} holds 32-bit integers outside 0..65535; "
                        "save it as an 8-bit, 16-bit or float picture")
                if im.mode != "F":
                    arr = arr.astype(np.uint16)
            else:
                arr = np.asarray(im.convert("RGB"))
        except (OSError, ValueError, SyntaxError, Image.DecompressionBombError) as exc:
            if isinstance(exc, ParameterError):
                raise
            raise ParameterError(f"cannot read a ramp image from {path!s}: {exc}") from None
    return _as_ramp_array(arr, f"the ramp image {path!s}")


def _as_ramp_array(source, what="a ramp image") -> np.ndarray:
    """Any supported picture array as (h, w, 3) uint8 (see :meth:`InkRamp.from_image`)."""
    try:
        arr = np.asarray(source)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"{what} must be an array of numbers ({exc})") from None
    if arr.dtype == object or arr.dtype.kind not in "uif":
        raise ParameterError(
            f"{what} must hold numbers (uint8 0..255, uint16 0..65535 or float 0..1), "
            f"got dtype {arr.dtype}")
    if arr.ndim == 2:
        arr = arr[..., None]
    if arr.ndim != 3 or arr.shape[2] not in (1, 3, 4):
        raise ParameterError(f"a ramp image must be (h, w), (h, w, 3) or (h, w, 4); got {np.shape(source)}")
    _check_ramp_size(arr.shape[0], arr.shape[1], what)
    arr = arr[..., :3]
    if arr.dtype.kind == "f":
        if not np.all(np.isfinite(arr)):
            raise ParameterError(f"{what} has NaN or infinite values")
        out = np.round(np.clip(arr, 0.0, 1.0) * 255.0).astype(np.uint8)
    elif arr.dtype == np.uint8:
        out = arr
    elif arr.dtype == np.uint16:
        out = np.round(arr.astype(np.float64) * (255.0 / 65535.0)).astype(np.uint8)
    else:
        if arr.size and (arr.min() < 0 or arr.max() > 255):
            raise ParameterError(
                f"{what}: integer values must lie in 0..255 (or be uint16 0..65535), "
                f"found {arr.min()}..{arr.max()}")
        out = arr.astype(np.uint8)
    if out.shape[2] == 1:
        out = np.repeat(out, 3, axis=2)
    return np.ascontiguousarray(out)


def _sample_texture(tex: np.ndarray, u, v, filter: str) -> np.ndarray:
    """Sample a (h, w, c) float texture stored bottom row = v 0, as GL_CLAMP_TO_EDGE would."""
    h, w = tex.shape[:2]
    u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
    v = np.clip(np.asarray(v, dtype=float), 0.0, 1.0)
    u, v = np.broadcast_arrays(u, v)
    if filter == "nearest":
        i = np.clip(np.floor(v * h).astype(int), 0, h - 1)
        j = np.clip(np.floor(u * w).astype(int), 0, w - 1)
        return tex[i, j]
    y = v * h - 0.5
    x = u * w - 0.5
    i0 = np.floor(y).astype(int)
    j0 = np.floor(x).astype(int)
    fy = (y - i0)[..., None]
    fx = (x - j0)[..., None]
    i1, j1 = np.clip(i0 + 1, 0, h - 1), np.clip(j0 + 1, 0, w - 1)
    i0, j0 = np.clip(i0, 0, h - 1), np.clip(j0, 0, w - 1)
    top = tex[i0, j0] * (1 - fx) + tex[i0, j1] * fx
    bot = tex[i1, j0] * (1 - fx) + tex[i1, j1] * fx
    return top * (1 - fy) + bot * fy


class RampBase:
    """Shared by InkRamp and ToonRamp: texture storage, image(), sample(), keys."""

    _texture: np.ndarray  # (h, w, 3) uint8, row 0 is v = 0
    filter: str
    paper_rgb: np.ndarray
    ink_rgb: np.ndarray

    @property
    def shape(self) -> tuple[int, int]:
        """(h, w) of the texture: h texels along v, w along u."""
        return self._texture.shape[:2]

    @property
    def is_grey(self) -> bool:
        t = self._texture
        return bool(np.array_equal(t[..., 0], t[..., 1]) and np.array_equal(t[..., 0], t[..., 2]))

    def texture_rgb(self) -> np.ndarray:
        """The texture as uploaded: (h, w, 3) uint8, **row 0 is v = 0** (GL order)."""
        return self._texture

    def image(self) -> np.ndarray:
        """The texture for display.

        Returns
        -------
        (h, w) uint8 when grey, else (h, w, 3) uint8
            Top row is ``v = 1`` (paper end), bottom row ``v = 0`` (stroke
            band); columns run from ``u = 0`` to ``u = 1``.
        """
        img = self._texture[::-1]
        if self.is_grey:
            return np.ascontiguousarray(img[..., 0])
        return np.ascontiguousarray(img)

    def sample(self, v, u=0.0, filter: str | None = None) -> np.ndarray:
        """Look the ramp up in NumPy exactly as the GPU does (clamp to edge).

        Parameters
        ----------
        v : array_like
            Vertical coordinate(s), the pass's scalar; clamped to [0, 1].
        u : array_like
            Horizontal coordinate(s); clamped to [0, 1].
        filter : {"linear", "nearest"}, optional
            Default: the ramp's own.

        Returns
        -------
        ndarray, float
            Grey values 0..255 (shape of the broadcast inputs) for a grey ramp,
            else RGB with a trailing axis of 3.
        """
        f = _check_filter(filter or self.filter)
        out = _sample_texture(self._texture.astype(float), u, v, f)
        if self.is_grey:
            return out[..., 0]
        return out

    @property
    def key(self) -> str:
        """A digest of the texture bytes (used to cache GL textures; filter not included)."""
        cached = getattr(self, "_key", None)
        if cached is None or cached[0] is not self._texture:
            h = hashlib.blake2b(self._texture.tobytes(), digest_size=12)
            h.update(repr(self._texture.shape).encode())
            cached = (self._texture, h.hexdigest())
            self._key = cached
        return cached[1]

    def with_filter(self, filter: str):
        """A copy of this ramp that samples with another filter."""
        import copy

        other = copy.copy(self)
        other.filter = _check_filter(filter)
        return other


class InkRamp(RampBase):
    """The paper's 2D ink texture (Fig. 4), parametric or from an image.

    Parameters
    ----------
    stroke_width : float in [0, 1]
        Height of the black band at ``v = 0``. In pass 1, where ``v = L·n``, a
        wider band gives wider silhouette strokes; in pass 2 it sets how much
        of a feature's range is solid ink.
    softness : float in [0, 1]
        Height of the smooth (smoothstep) transition from ink to paper above
        the band. 0 gives a hard edge.
    tones : int or sequence of float, optional
        Quantise the transition into grey levels: an int ``N >= 2`` gives N
        evenly spaced levels; a sequence gives the levels themselves (0 = ink,
        1 = paper). None: continuous.
    paper : float or (3,) float
        Paper colour (grey in [0, 1] or RGB); also the renderer's background.
    ink : float or (3,) float
        Colour of the black band.
    pale : float in [0, 1]
        How much the ink pales toward the paper at ``u = 1`` (linearly in
        ``u``). Used by depth dilution: far strokes are paler.
    grain : float in [0, 1]
        Amplitude of a deterministic brush-grain variation along ``u``
        (0 = none).
    seed : int
        Seed of the grain pattern.
    wash : float in [0, 1]
        Ink of a light wash above the stroke (grey interiors): the paper
        fraction ``p(v)`` of the stroke profile is multiplied by
        ``1 - wash·(1 - v)^wash_falloff``, so the ramp greys toward its
        stroke end and is paper only at ``v = 1``. In pass 1 (``v = n·v``)
        this is a wash of form: light where the surface faces the eye,
        darker toward the silhouette. 0 (default): no wash, the paper's
        Fig. 4 texture.
    wash_falloff : float in [0.1, 8]
        Exponent of ``(1 - v)``: larger values keep the wash nearer the
        stroke end.
    layers : float in [0, 1]
        With ``tones``: how far the wash, too, snaps down to the tone levels
        (``p += layers·(q(p) - p)``, ``q`` the quantised paper fraction): flat
        layered washes (积墨) rather than a smooth gradient. 0: only the
        stroke transition is quantised.
    filter : {"linear", "nearest"}
        Texture filter: ``"linear"`` (the paper's ``GL_LINEAR``, soft strokes)
        or ``"nearest"`` (hard toon-like edges).
    size : (int, int)
        Texture size ``(h, w)``: texels along v and along u.

    Notes
    -----
    Texel row ``i`` (from the bottom) holds the profile at
    ``v = (i + 0.5) / h``: ink for ``v < stroke_width``, a smoothstep up to
    paper over ``softness``, paper above.

    References
    ----------
    The paper, §2.1 and Fig. 4 (see ``shared/PAPER.md``).

    Examples
    --------
    >>> r = InkRamp(stroke_width=0.3, softness=0.0, filter="nearest")
    >>> int(r.sample(0.29)), int(r.sample(0.31))
    (0, 255)
    """

    def __init__(self, stroke_width: float = 0.22, softness: float = 0.12, tones=None,
                 paper=1.0, ink=0.0, pale: float = 0.7, grain: float = 0.0, seed: int = 0,
                 filter: str = "linear", size=(256, 32), wash: float = 0.0, wash_falloff: float = 1.0,
                 layers: float = 0.0):
        self.stroke_width = _fraction(stroke_width, "stroke_width")
        self.softness = _fraction(softness, "softness")
        self.pale = _fraction(pale, "pale")
        self.grain = _fraction(grain, "grain")
        self.wash = _fraction(wash, "wash")
        self.wash_falloff = _fraction(wash_falloff, "wash_falloff", 0.1, 8.0)
        self.layers = _fraction(layers, "layers")
        self.filter = _check_filter(filter)
        self.paper_rgb = as_color(paper, "paper")
        self.ink_rgb = as_color(ink, "ink")
        try:
            h, w = (int(s) for s in size)
        except (TypeError, ValueError) as exc:
            raise ParameterError(f"size must be (h, w) integers, got {size!r}") from exc
        if not (2 <= h <= 4096 and 1 <= w <= 4096):
            raise ParameterError(f"size must be (h, w) with 2 <= h <= 4096 and 1 <= w <= 4096, got {size!r}")
        self.tones = self.check_tones(tones)
        self.seed = int(seed)
        self._texture = self._build(h, w)

    @staticmethod
    def check_tones(tones, name="tones"):
        """Tone levels as a sorted tuple in [0, 1] (None stays None); an int N gives N even levels."""
        if tones is None:
            return None
        if isinstance(tones, (int, np.integer)) and not isinstance(tones, bool):
            if tones < 2:
                raise ParameterError(f"{name} must be at least 2 levels, got {tones}")
            return tuple(np.linspace(0.0, 1.0, int(tones)).tolist())
        try:
            levels = tuple(float(x) for x in tones)
        except (TypeError, ValueError) as exc:
            raise ParameterError(f"{name} must be an int or a sequence of levels in [0, 1], got {tones!r}") from exc
        if len(levels) < 2 or any(not (0.0 <= x <= 1.0) for x in levels):
            raise ParameterError(f"{name} needs >= 2 levels in [0, 1], got {tones!r}")
        return tuple(sorted(levels))

    def profile(self, v) -> np.ndarray:
        """Paper fraction (0 = ink, 1 = paper) of the ramp at ``v``, before tones/colour."""
        v = np.asarray(v, dtype=float)
        sw, soft = self.stroke_width, self.softness
        if soft <= 0:
            p = (v >= sw).astype(float)
        else:
            x = np.clip((v - sw) / soft, 0.0, 1.0)
            p = x * x * (3.0 - 2.0 * x)
        return self._quantise(p)

    def _quantise(self, p):
        if self.tones is None:
            return p
        levels = np.asarray(self.tones)
        idx = np.clip(np.searchsorted(levels, p, side="right") - 1, 0, len(levels) - 1)
        return np.where(p >= 1.0, 1.0, levels[idx])

    def _build(self, h, w) -> np.ndarray:
        v = (np.arange(h) + 0.5) / h
        u = np.arange(w) / (w - 1) if w > 1 else np.zeros(1)  # first column u=0, last u=1
        p = self.profile(v)[:, None]  # (h, 1) paper fraction
        if self.wash > 0:  # a grey interior: ink over ink, paper fractions multiply
            p = p * (1.0 - self.wash * (1.0 - v[:, None]) ** self.wash_falloff)
            if self.layers > 0:
                p = p + self.layers * (self._quantise(p) - p)
        ink_amount = (1.0 - p) * (1.0 - self.pale * u[None, :])  # (h, w)
        if self.grain > 0:
            rng = np.random.default_rng(self.seed)
            g = rng.random(w)
            g = 0.5 * (g + np.roll(g, 1))  # a little smoother than white noise
            ink_amount = ink_amount * (1.0 - self.grain * g[None, :])
        ink_amount = np.clip(ink_amount, 0.0, 1.0)[..., None]
        rgb = self.paper_rgb * (1.0 - ink_amount) + self.ink_rgb * ink_amount
        return np.ascontiguousarray(np.round(rgb * 255.0).astype(np.uint8))

    @classmethod
    def from_image(cls, source, filter: str = "linear", paper=None) -> InkRamp:
        """An ink ramp from a picture (path or array), e.g. a scanned brush ramp.

        Parameters
        ----------
        source : str, Path or array_like
            Image file or (h, w) / (h, w, 3|4) array, oriented for display:
            top row is ``v = 1`` (paper), bottom row ``v = 0`` (ink), as
            :meth:`image` returns.  Values are read at their real depth:
            ``uint8`` 0..255, ``uint16`` 0..65535 (16-bit PNG/TIFF), float
            0..1 (float TIFF; NaN/inf refused, others clipped), other integer
            types 0..255.  The texture itself is 8-bit (what GL samples).
        filter : {"linear", "nearest"}
        paper : colour, optional
            The background colour; default: the top-left texel.

        Returns
        -------
        InkRamp

        Raises
        ------
        ParameterError
            Unreadable file, wrong shape or value type (e.g. an object
            array), integers out of range, or a side longer than
            ``MAX_TEXTURE_SIZE`` (more than GL is sure to accept).
        """
        arr = _read_ramp_image(source) if isinstance(source, (str, Path)) else _as_ramp_array(source)
        self = cls.__new__(cls)
        self.stroke_width = float("nan")
        self.softness = float("nan")
        self.tones = None
        self.pale = 0.0
        self.grain = 0.0
        self.wash = 0.0
        self.wash_falloff = 1.0
        self.layers = 0.0
        self.seed = 0
        self.filter = _check_filter(filter)
        self._texture = np.ascontiguousarray(arr[::-1])
        self.paper_rgb = as_color(paper, "paper") if paper is not None else self._texture[-1, 0] / 255.0
        self.ink_rgb = self._texture[0, 0] / 255.0
        return self

    @classmethod
    def toon(cls, n: int = 3, filter: str = "nearest", **kwargs) -> ToonRamp:
        """Shortcut for :class:`ToonRamp` ``(levels=n, filter=filter, ...)``."""
        return ToonRamp(levels=n, filter=filter, **kwargs)

    def __repr__(self):
        if np.isnan(self.stroke_width):
            return f"InkRamp.from_image(<{self.shape[0]}x{self.shape[1]}>, filter={self.filter!r})"
        wash = f", wash={self.wash:g}" if self.wash > 0 else ""
        return (f"InkRamp(stroke_width={self.stroke_width:g}, softness={self.softness:g}, "
                f"tones={None if self.tones is None else len(self.tones)}{wash}, filter={self.filter!r})")


class ToonRamp(RampBase):
    """The 1D toon-shading ramp of the paper's Eq. (1) / Fig. 1: N flat tones.

    Stored as an (N, 1) texture: texel ``i`` covers ``v`` in
    ``[i/N, (i+1)/N)``, where ``v`` is the Eq. (1) intensity ``C_i``. With
    ``filter="nearest"`` the picture has at most N tones (hard bands);
    ``"linear"`` blends neighbouring texels (smooth transitions).

    Parameters
    ----------
    levels : int or sequence of float
        Number of tones (evenly spaced from ``dark`` to 1), or the grey tones
        themselves, dark to light, in [0, 1].
    filter : {"nearest", "linear"}
    dark : float
        Darkest tone when ``levels`` is an int.
    paper : float or (3,) float
        Paper/background colour; tones are multiplied into it.

    Examples
    --------
    >>> ToonRamp([0.2, 1.0]).image().ravel().tolist()
    [51, 255]
    """

    def __init__(self, levels=3, filter: str = "nearest", dark: float = 0.3, paper=1.0):
        self.filter = _check_filter(filter)
        dark = _fraction(dark, "dark")
        if isinstance(levels, (int, np.integer)) and not isinstance(levels, bool):
            if not (2 <= levels <= 256):
                raise ParameterError(f"a toon ramp needs 2..256 levels, got {levels}")
            tones = np.linspace(dark, 1.0, int(levels))
        else:
            try:
                tones = np.asarray([float(x) for x in levels])
            except (TypeError, ValueError) as exc:
                raise ParameterError(f"levels must be an int or a sequence of tones, got {levels!r}") from exc
            if len(tones) < 1 or np.any(~np.isfinite(tones)) or np.any((tones < 0) | (tones > 1)):
                raise ParameterError(f"toon tones must lie in [0, 1], got {levels!r}")
        self.tones = tuple(float(t) for t in tones)
        self.levels = len(self.tones)
        self.paper_rgb = as_color(paper, "paper")
        self.ink_rgb = np.zeros(3)
        rgb = np.asarray(self.tones)[:, None] * self.paper_rgb[None, :]
        self._texture = np.ascontiguousarray(np.round(rgb * 255.0).astype(np.uint8)[:, None, :])

    def image(self) -> np.ndarray:
        """The tones as a (1, N) row, dark to light (grey) or (1, N, 3)."""
        img = self._texture[:, 0][None]
        if self.is_grey:
            return np.ascontiguousarray(img[..., 0])
        return np.ascontiguousarray(img)

    def __repr__(self):
        return f"ToonRamp(levels={self.levels}, filter={self.filter!r})"
