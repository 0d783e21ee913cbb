"""The tutorial exercises' self-checks: one function per exercise, callable without a notebook.

A notebook's check cell calls :func:`check` with the exercise's name, the
student's answer and whatever the exercise is about (a mesh, a camera)::

    from inkedu import exercises as X
    X.check("c_at_60", my_C, coeffs=coeffs)

* ``None`` means "not answered yet": a reminder is printed, nothing fails.
* A right answer prints ``Correct: ...`` and returns True.
* A wrong one raises :class:`NotQuite` (an ``AssertionError``) whose message
  says what is wrong **without giving the expected value away** — too large
  or too small, right at one input but not at another, upside down, the
  wrong shape — followed by the exercise's hint.  In Jupyter it shows as
  one red line, not a traceback.

Answers of the wrong kind (a string for a number, a list of the wrong
length, a function that raises) get a message that says what was expected,
never a raw NumPy error.

:data:`EXERCISES` lists every exercise of the series (``tests/test_exercises.py``
runs each check on its solution and on known-wrong answers).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["NotQuite", "Checked", "Exercise", "EXERCISES", "check", "number", "array", "function_values"]


class NotQuite(AssertionError):
    """A self-check that did not pass; the message says why (never the expected value)."""

    def _render_traceback_(self):  # IPython: show this instead of a traceback
        return [f"\x1b[1;31mNot quite:\x1b[0m {self}"]


@dataclass(frozen=True)
class Exercise:
    """One exercise: where it is, what the answer is called, a hint, and its check.

    ``check(answer, **context)`` returns normally when the answer is right
    and raises :class:`NotQuite` (with a specific message) when it is not.
    """

    name: str
    notebook: str
    what: str
    hint: str
    check: Callable
    probe: tuple | None = None  # for answers that are functions: a call that returns None while unanswered


EXERCISES: dict[str, Exercise] = {}


def _exercise(name, notebook, what, hint, probe=None):
    def register(fn):
        EXERCISES[name] = Exercise(name, notebook, what, hint, fn, probe)
        return fn

    return register


def _unanswered(ex, answer) -> bool:
    if answer is None:
        return True
    if ex.probe is not None and callable(answer):
        try:
            return answer(*ex.probe) is None
        except Exception:  # noqa: BLE001 - a broken function is an answer; its check reports it
            return False
    return False


class Checked:
    """What :func:`check` returns: true when the answer was checked and right.

    It shows nothing as the last expression of a notebook cell (the printed
    line says it all).
    """

    def __init__(self, ok: bool):
        self.ok = bool(ok)

    def __bool__(self):
        return self.ok

    def __repr__(self):
        return f"Checked({self.ok})"

    def _ipython_display_(self):
        pass


def check(name: str, answer, **context) -> Checked:
    """Run exercise ``name``'s self-check on ``answer``.

    Returns
    -------
    Checked
        True when correct, False when not answered yet (``answer is None``, or
        a function that still returns None).

    Raises
    ------
    NotQuite
        The answer is wrong; the message says how, and gives the hint.
    KeyError
        No exercise of that name.
    """
    ex = EXERCISES.get(name)
    if ex is None:
        raise KeyError(f"no exercise called {name!r}; the exercises are {', '.join(EXERCISES)}")
    if _unanswered(ex, answer):
        print(f"Not answered yet: replace None with {ex.what} in the exercise cell above "
              "(a solution is at the end of the notebook).")
        return Checked(False)
    try:
        ex.check(answer, **context)
    except NotQuite as exc:
        raise NotQuite(f"{exc} Hint: {ex.hint}") from None
    print(f"Correct: {ex.what} checks out.")
    return Checked(True)


# ---------------------------------------------------------------------- answer kinds
def number(answer, what) -> float:
    """The answer as a finite float, or NotQuite saying what kind of thing it is."""
    if isinstance(answer, str):
        raise NotQuite(f"{what} should be a number, not the text {answer!r} (remove the quotes).")
    if isinstance(answer, bool):
        raise NotQuite(f"{what} should be a number, not {answer}.")
    if isinstance(answer, np.ndarray) and answer.size == 1:
        answer = answer.reshape(-1)[0]
    if not isinstance(answer, (numbers.Real, np.floating, np.integer)):
        raise NotQuite(f"{what} should be one number, got {_kind(answer)}.")
    x = float(answer)
    if not math.isfinite(x):
        raise NotQuite(f"{what} is {x}: not a finite number.")
    return x


def array(answer, what, shape) -> np.ndarray:
    """The answer as a float array of ``shape``, or NotQuite saying what is off."""
    if answer is None:
        raise NotQuite(f"{what} is None.")
    if callable(answer):
        raise NotQuite(f"{what} should be an array of numbers, not a function: call it.")
    try:
        a = np.asarray(answer, dtype=np.float64)
    except (TypeError, ValueError):
        raise NotQuite(f"{what} should be an array of numbers; got {_kind(answer)} that is not one.") \
            from None
    if a.shape != tuple(shape):
        extra = ""
        if a.ndim == 0:
            extra = " (a single number)"
        elif a.size == int(np.prod(shape)):
            extra = " (the right number of values in the wrong arrangement: transposed? reshape it)"
        raise NotQuite(f"{what} has shape {a.shape}{extra} but should have shape {tuple(shape)}.")
    bad = ~np.isfinite(a)
    if bad.any():
        raise NotQuite(f"{what} has {int(bad.sum())} NaN or infinite values (did something divide by zero?).")
    return a


def function_values(fn, what, inputs) -> list[float]:
    """Call the student's function on each input tuple; NotQuite if it is not a function or fails."""
    if not callable(fn):
        raise NotQuite(f"{what} should be a function (def ...: return ...), got {_kind(fn)}.")
    out = []
    for args in inputs:
        shown = ", ".join(f"{a:g}" for a in args)
        try:
            y = fn(*args)
        except Exception as exc:  # noqa: BLE001 - the student's code: report, don't crash
            raise NotQuite(f"{what}({shown}) raised {type(exc).__name__}: {exc}.") from None
        if y is None:
            raise NotQuite(f"{what}({shown}) returned None: replace the None with a formula.")
        out.append(number(y, f"{what}({shown})"))
    return out


def _kind(x) -> str:
    """'an int', 'a list': the type of an answer with its article."""
    name = type(x).__name__
    return f"{'an' if name[:1].lower() in 'aeiou' else 'a'} {name}"


def _direction(x, expected) -> str:
    return "too large" if x > expected else "too small"


def _close(x, y, rtol, atol=0.0) -> bool:
    return abs(x - y) <= atol + rtol * abs(y)


def _compare_function(fn, what, inputs, exact, rtol=1e-6, atol=1e-12, names=("s",)):
    got = function_values(fn, what, inputs)
    want = [exact(*args) for args in inputs]
    ok = [_close(g, w, rtol, atol) for g, w in zip(got, want)]
    if all(ok):
        return
    bad = [args for args, good in zip(inputs, ok) if not good]
    good = [args for args, o in zip(inputs, ok) if o]

    def fmt(args):
        return ", ".join(f"{n} = {a:g}" for n, a in zip(names, args))

    msg = f"{what} is not right at {fmt(bad[0])}"
    if good:
        msg += f" (it is at {fmt(good[0])}: is it really a formula in {', '.join(names)}?)"
    i = inputs.index(bad[0])
    raise NotQuite(msg + f"; there it is {_direction(got[i], want[i])}.")


def _compare_arrays(a, ref, what, where, rtol, atol, share=1.0):
    good = np.abs(a - ref) <= atol + rtol * np.abs(ref)
    frac = float(good.mean()) if good.size else 1.0
    if frac >= share:
        return
    raise NotQuite(f"{what} agrees with inkedu's at {frac:.0%} of the {where}; it should agree almost everywhere.")


# ====================================================================== notebook 1
@_exercise("c_at_60", "01", "C at 60°",
           "L·n is the cosine of the angle between the light and the normal; put it into Eq. (1).")
def _c_at_60(answer, coeffs):
    from .shading import toon_intensity

    x = number(answer, "your C")
    if x > 1.5 and _close(x / 100.0, 0.6, 0.2):
        raise NotQuite("your C looks like a percentage; Eq. (1) gives a value between 0 and 1.")
    expected = float(toon_intensity(math.cos(math.radians(60.0)), **coeffs))
    if not _close(x, expected, 1e-3, 1e-6):
        raise NotQuite(f"your C = {x:g} is {_direction(x, expected)}.")


@_exercise("four_tones", "01", "a ramp with exactly four tones",
           "ToonRamp(levels, filter=...): how many levels, and which filter never blends texels?")
def _four_tones(answer, mesh, camera, size=96, renderer=None):
    from .ramp import RampBase
    from .render.renderer import InkRenderer

    if not isinstance(answer, RampBase):
        raise NotQuite(f"my_ramp should be a ramp such as ToonRamp(...), got {_kind(answer)}.")
    own = renderer is None
    r = InkRenderer(size, size) if own else renderer
    try:
        img, depth = r.render(mesh, mode="toon", camera=camera, ramp1=answer, return_depth=True)
    finally:
        if own:
            r.close()
    greys = np.unique(img[depth > 0].reshape(-1, 3), axis=0)
    n = len(greys)
    if n == 4:
        return
    msg = f"the vase drawn with your ramp shows {n} different colours, not 4"
    if answer.filter == "linear":
        msg += " (GL_LINEAR blends neighbouring texels into in-between greys)"
    raise NotQuite(msg + ".")


# ====================================================================== notebook 2
@_exercise("ink_texture", "02", "your ink texture",
           "row i holds v = (i + 0.5)/256, column j holds u = j/31; ink = (1 − smoothstep) · (1 − pale·u); "
           "grey = 255 · (1 − ink).")
def _ink_texture(answer, stroke_width, softness, pale, shape=(256, 32)):
    from .ramp import InkRamp

    a = array(answer, "my_texture", shape)
    ref = InkRamp(stroke_width=stroke_width, softness=softness, pale=pale, size=shape).texture_rgb()[..., 0]
    ref = ref.astype(np.float64)
    if np.all(np.abs(a - ref) <= 1.0):
        return
    if a.max() <= 1.0 and np.all(np.abs(a * 255 - ref) <= 1.5):
        raise NotQuite("your texture holds values from 0 to 1; store grey levels 0..255 like the GPU texture.")
    if np.all(np.abs(a[::-1] - ref) <= 1.0):
        raise NotQuite("your texture is upside down: row 0 is v = 0 (the stroke band), as OpenGL stores it.")
    if np.allclose(a, a[:, :1]):
        raise NotQuite("every column of your texture is the same: along u the ink pales by pale·u.")
    rows = np.flatnonzero(np.abs(a - ref).max(1) > 1.0)
    raise NotQuite(f"your texture differs from InkRamp's in {len(rows)} of {shape[0]} rows "
                   f"(first at v = {(rows[0] + 0.5) / shape[0]:.3f}).")


@_exercise("ink_fraction", "02", "the inked fraction of the disc",
           "the ink ring is ρ > R·√(1 − s²); the area fraction of a ring is 1 − (inner radius / R)².",
           probe=(0.6,))
def _ink_fraction(answer):
    inputs = [(s,) for s in (0.6, 0.1, 0.3, 0.45, 0.8, 1.0)]
    _compare_function(answer, "my_fraction", inputs, lambda s: s * s)


@_exercise("ring_width", "02", "the width of the ink ring",
           "the ring goes from ρ = R·√(1 − s²) out to ρ = R.", probe=(40.0, 0.5))
def _ring_width(answer):
    inputs = [(R, s) for R in (40.0, 100.0, 7.5) for s in (0.2, 0.5, 0.9)]
    _compare_function(answer, "my_ring_width", inputs, lambda R, s: R * (1.0 - math.sqrt(1.0 - s * s)),
                      names=("R", "s"))


# ====================================================================== notebook 3
@_exercise("sphere_mean", "03", "the sphere's mean curvature",
           "k1 = k2 = 1/R on a sphere, and H is their mean.")
def _sphere_mean(answer, radius=2.0):
    x = number(answer, "your mean curvature")
    expected = 1.0 / radius
    if _close(x, radius, 1e-3):
        raise NotQuite("that is the radius; curvature is one over a length.")
    if not _close(x, expected, 1e-2):
        raise NotQuite(f"your mean curvature {x:g} is {_direction(x, expected)}.")


@_exercise("kr_euler", "03", "your k_r",
           "w = v − (v·n) n; cos φ = (w·dir_max)/|w|; k_r = k_max cos²φ + k_min sin²φ.")
def _kr_euler(answer, curv, camera):
    a = array(answer, "my_kr", (len(curv),))
    pv = curv.per_view(camera)
    ok = np.abs(pv.ndotv) < 0.95  # where w is not tiny
    _compare_arrays(a[ok], pv.kr[ok], "your k_r", "vertices", rtol=1e-3, atol=1e-4, share=0.999)


@_exercise("paper_mapping", "03", "(offset, gain)",
           "match C_i = a_g·a_m + a_l·a_m + value·d_l·d_m term by term with t = offset + gain·value.")
def _paper_mapping(answer, a_g, a_l, a_m, d_l, d_m):
    if isinstance(answer, (str, bytes)) or not hasattr(answer, "__len__") or len(answer) != 2:
        raise NotQuite("my_mapping should be a pair (offset, gain).")
    off = number(answer[0], "your offset")
    gain = number(answer[1], "your gain")
    want_off, want_gain = a_g * a_m + a_l * a_m, d_l * d_m
    if _close(off, want_gain, 1e-6) and _close(gain, want_off, 1e-6) and not _close(off, want_off, 1e-6):
        raise NotQuite("your offset and gain are swapped.")
    if not _close(off, want_off, 1e-6, 1e-9):
        raise NotQuite(f"your offset {off:g} is {_direction(off, want_off)}.")
    if not _close(gain, want_gain, 1e-6, 1e-9):
        raise NotQuite(f"your gain {gain:g} is {_direction(gain, want_gain)}.")


def _torus_dwkr_fd(points, toward_eye, R=3.0, r=1.0, h=1e-4):
    """``D_w k_r`` on the exact torus by central differences along the unnormalised ``w``."""
    from .shapes import torus_frame, torus_project
    from .teaching import torus_kr

    p = np.asarray(points, dtype=np.float64)
    v = np.asarray(toward_eye, dtype=np.float64)
    n = torus_frame(p, R, r)["normals"]
    w = v - (n @ v)[:, None] * n
    plus = torus_kr(torus_project(p + h * w, R, r), v, R, r)
    minus = torus_kr(torus_project(p - h * w, R, r), v, R, r)
    return (plus - minus) / (2 * h)


@_exercise("dwkr_fd", "03", "your finite differences of k_r along w",
           "step along the unnormalised w = v − (v·n) n (|w| = sin θ), project back with "
           "shapes.torus_project, and divide the difference of k_r by the length of the parameter step.")
def _dwkr_fd(answer, points, toward_eye, R=3.0, r=1.0):
    p = np.asarray(points, dtype=np.float64)
    a = array(answer, "my_dwkr", (len(p),))
    ref = _torus_dwkr_fd(p, toward_eye, R, r)
    good = np.abs(a - ref) <= 1e-3 + 1e-2 * np.abs(ref)
    if good.mean() >= 0.99:
        return
    v = np.asarray(toward_eye, dtype=np.float64)
    from .shapes import torus_frame

    n = torus_frame(p, R, r)["normals"]
    sin = np.sqrt(np.clip(1 - (n @ v) ** 2, 0, 1))
    if np.mean(np.abs(a * sin - ref) <= 1e-3 + 1e-2 * np.abs(ref)) >= 0.99:
        raise NotQuite("your derivative is along the unit vector ŵ; the paper's D_w uses w itself, "
                       "whose length is sin θ.")
    raise NotQuite(f"your finite differences agree with the exact torus at {good.mean():.0%} of the points.")


# ====================================================================== notebook 4
def _view_dependent_modes():
    """The curvature modes whose pass-2 value changes with the camera, found by moving it."""
    from . import data, modes
    from .camera import orbit
    from .curvature import compute

    torus = data.load("torus")
    curv = compute(torus)
    cams = orbit(torus, azimuth=0, elevation=20), orbit(torus, azimuth=90, elevation=40)
    changed = set()
    for m in modes.curvature_modes():
        if m.view_dependent:
            a, b = (curv.per_view(c).dwkr for c in cams)
        else:
            a = b = curv.value(m.name)
        if not np.allclose(a, b):
            changed.add(m.name)
    return changed


@_exercise("view_dependent", "04", "the set of view-dependent modes",
           "which pass-2 value needs the camera position to be computed?")
def _view_dependent(answer):
    from . import modes

    if isinstance(answer, str):
        raise NotQuite(f"give a set of mode names, e.g. {{{answer!r}}}, not a single string.")
    if not isinstance(answer, (set, frozenset, list, tuple)):
        raise NotQuite(f"my_modes should be a set of mode names, got {_kind(answer)}.")
    names = set(answer)
    unknown = [n for n in names if n not in modes.NAMES]
    if unknown:
        raise NotQuite(f"{unknown[0]!r} is not a mode; the pass-2 modes are {', '.join(modes.CURVATURE_NAMES)}.")
    extra = names - set(modes.CURVATURE_NAMES)
    if extra:
        raise NotQuite(f"{sorted(extra)[0]!r} has no pass 2; the question is about pass-2 values.")
    want = _view_dependent_modes()
    if names == want:
        return
    wrong = sorted(names - want)
    if wrong:
        raise NotQuite(f"{wrong[0]!r} is computed once per mesh: moving the camera does not change it.")
    raise NotQuite("a mode whose value changes with the camera is missing from your set.")


@_exercise("stroke_width_share", "04", "the ink share of your stroke width",
           "try values between 0.05 and 0.5 and print the share each gives.")
def _stroke_width_share(answer, mesh, camera, mode="mean", size=128, low=0.08, high=0.20):
    from .render.renderer import InkRenderer
    from .teaching import dark_fraction

    w = number(answer, "my_stroke_width")
    if not 0.0 <= w <= 1.0:
        raise NotQuite(f"a stroke width is a height in the texture, between 0 and 1; got {w:g}.")
    with InkRenderer(size, size) as r:
        share = dark_fraction(r.render(mesh, mode=mode, camera=camera, stroke_width=w))
    if share < low:
        raise NotQuite(f"with stroke_width = {w:g} only {share:.1%} of the image is ink: widen the band.")
    if share > high:
        raise NotQuite(f"with stroke_width = {w:g}, {share:.1%} of the image is ink: narrow the band.")


@_exercise("perview_share", "04", "the per-view share of the paper's radial frame",
           "a frame at 25 fps takes 1/25 s; one at 15 fps takes 1/15 s; the difference is the per-view work.")
def _perview_share(answer):
    x = number(answer, "my_share")
    want = 1.0 - 15.0 / 25.0
    if x > 1.0:
        raise NotQuite(f"give the share as a fraction between 0 and 1{' (not a percentage)' if x <= 100 else ''}.")
    if _close(x, 15.0 / 25.0, 1e-3):
        raise NotQuite("15/25 is the ratio of the frame rates; the share of time is about frame times.")
    if not _close(x, want, 1e-2):
        raise NotQuite(f"your share {x:g} is {_direction(x, want)}.")


@_exercise("radial_fps", "04", "your predicted frame rate",
           "the radial frame is the view-independent frame plus the per-view work; fps = 1000 / (ms per frame).",
           probe=(40.0, 26.7))
def _radial_fps(answer):
    inputs = [(40.0, 26.7), (10.0, 5.0), (3.5, 12.0), (100.0, 0.0)]
    _compare_function(answer, "my_radial_fps", inputs, lambda f, p: 1000.0 / (f + p), rtol=1e-3,
                      names=("frame_ms", "perview_ms"))


# ====================================================================== notebook 5
@_exercise("merged", "05", "the number of merged vertices",
           "the file holds 3 corners per face; the rock really has len(clean.vertices) vertices.")
def _merged(answer, report):
    x = number(answer, "my_merged")
    if x != int(x):
        raise NotQuite(f"a number of vertices is a whole number; got {x:g}.")
    want = int(report.merged_vertices)
    if int(x) != want:
        raise NotQuite(f"{int(x):,} is {_direction(x, want)}.")


def _pdf_images(data: bytes) -> int:
    import re

    return len(re.findall(rb"/Subtype\s*/Image", data))


@_exercise("figure_pdf", "05", "your figure file",
           "figures.save(figures.compare({...two meshes...}, modes=[...two modes...]), out_dir / 'name.pdf')")
def _figure_pdf(answer, panels=4):
    from .figures import count_pdf_pages

    if not isinstance(answer, (str, Path)) and not hasattr(answer, "__fspath__"):
        raise NotQuite(f"my_figure should be the path figures.save returned, got {_kind(answer)}.")
    p = Path(answer)
    if not p.is_file():
        raise NotQuite(f"there is no file at {p}.")
    if p.suffix.lower() != ".pdf":
        raise NotQuite(f"{p.name} is not a .pdf file.")
    data = p.read_bytes()
    if data[:5] != b"%PDF-":
        raise NotQuite(f"{p.name} is called .pdf but is not a PDF.")
    pages = count_pdf_pages(data)
    if pages != 1:
        raise NotQuite(f"{p.name} has {pages} pages; one figure is one page.")
    n = _pdf_images(data)
    if n != panels:
        raise NotQuite(f"{p.name} holds {n} rendered panels; two meshes in two modes make {panels}.")
