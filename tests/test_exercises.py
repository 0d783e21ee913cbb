"""Every exercise's self-check: its solution passes, known-wrong answers fail, nothing is given away.

One row per exercise of the series: (notebook, exercise, the context its
check needs, the solution, wrong answers).  The checks are called directly
(:func:`inkedu.exercises.check`), without running a notebook;
``tests/test_notebooks.py`` makes sure every exercise used in a notebook has
a row here and runs the notebooks' own solutions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

import inkedu
from inkedu import exercises as X
from inkedu.exercises import EXERCISES, NotQuite


@dataclass
class Case:
    notebook: str
    name: str
    context: object  # callable(tmp_path, renderers) -> dict
    solution: object  # callable(ctx) -> answer
    wrong: object  # callable(ctx) -> list of (answer, words the message must contain)
    secret: object = None  # callable(ctx) -> str the messages must never contain
    gl: bool = False
    extra: dict = field(default_factory=dict)


# ---------------------------------------------------------------- contexts
COEFFS = dict(a_g=0.1, a_l=0.1, d_l=1.0, a_m=1.0, d_m=0.8)


def _vase_view(tmp, renderers):
    vase = inkedu.data.load("vase")
    return dict(mesh=vase, camera=inkedu.orbit(vase, azimuth=30, elevation=10), renderer=renderers(96))


def _texture_ctx(tmp, renderers):
    return dict(stroke_width=0.22, softness=0.12, pale=0.7)


def _texture(sw, soft, pale, flip=False, no_u=False, scale=255.0):
    v = (np.arange(256) + 0.5) / 256
    u = np.zeros(32) if no_u else np.arange(32) / 31
    x = np.clip((v - sw) / soft, 0, 1)
    p = x * x * (3 - 2 * x)
    ink = (1 - p)[:, None] * (1 - pale * u)[None, :]
    t = np.round(255 * (1 - ink)) / 255 * scale
    return t[::-1] if flip else t


def _torus_view(tmp, renderers):
    torus = inkedu.data.load("torus")
    return dict(curv=inkedu.curvature.compute(torus), camera=inkedu.orbit(torus, azimuth=20, elevation=40))


def _kr(ctx, squared=True):
    c = ctx["curv"]
    v = ctx["camera"].position - c.vertices
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    w = v - np.einsum("ij,ij->i", v, c.normals)[:, None] * c.normals
    cos = np.einsum("ij,ij->i", w, c.dir_max) / np.maximum(np.linalg.norm(w, axis=1), 1e-12)
    if squared:
        return c.k_max * cos**2 + c.k_min * (1 - cos**2)
    return c.k_max * cos + c.k_min * np.sqrt(np.clip(1 - cos**2, 0, 1))


def _fd_ctx(tmp, renderers):
    torus = inkedu.data.load("torus")
    cam = inkedu.orbit(torus, azimuth=20, elevation=40)
    centre = np.asarray(torus.vertices).mean(axis=0)
    e = (cam.position - centre) / np.linalg.norm(cam.position - centre)
    P = np.asarray(torus.vertices)[::97][:120]
    n = inkedu.shapes.torus_frame(P)["normals"]
    keep = (n @ e > 0.2) & (n @ e < 0.95)
    return dict(points=P[keep], toward_eye=e)


def _fd(ctx, unit=False, h=1e-4):
    from inkedu.shapes import torus_frame, torus_project
    from inkedu.teaching import torus_kr

    P, e = ctx["points"], ctx["toward_eye"]
    n = torus_frame(P)["normals"]
    w = e - (n @ e)[:, None] * n
    if unit:
        w = w / np.linalg.norm(w, axis=1, keepdims=True)
    return (torus_kr(torus_project(P + h * w), e) - torus_kr(torus_project(P - h * w), e)) / (2 * h)


def _share_ctx(tmp, renderers):
    rock = inkedu.data.load("rock")
    return dict(mesh=rock, camera=inkedu.orbit(rock, azimuth=30, elevation=15), mode="mean", size=96)


def _stroke_width_solution(ctx):
    with inkedu.InkRenderer(ctx["size"], ctx["size"]) as r:
        from inkedu.teaching import dark_fraction

        for w in np.linspace(0.02, 0.6, 30):
            s = dark_fraction(r.render(ctx["mesh"], mode=ctx["mode"], camera=ctx["camera"], stroke_width=w))
            if 0.10 <= s <= 0.18:
                return float(w)
    raise AssertionError("no stroke width gives 10-18 % ink")


def _messy_ctx(tmp, renderers):
    import trimesh

    clean = inkedu.load_mesh(inkedu.shapes.rock(n=12, seed=7))
    F = np.asarray(clean.faces)
    soup = trimesh.Trimesh(clean.vertices[F].reshape(-1, 3), np.arange(3 * len(F)).reshape(-1, 3), process=False)
    path = tmp / "messy.stl"
    soup.export(path)
    return dict(report=inkedu.mesh.report(inkedu.load_mesh(path)), _clean=clean)


def _pdf_ctx(tmp, renderers):
    from inkedu import figures

    def save(meshes, modes, name):
        fig = figures.compare(meshes, modes=modes, size=48, antialias=False)
        return figures.save(fig, tmp / name)

    text = tmp / "fake.pdf"
    text.write_text("not a pdf")
    return dict(_save=save, _fake=text, _tmp=tmp)


def _pdf_wrong(ctx):
    s = ctx["_save"]
    return [(s({"a": "sphere", "b": "torus"}, ["mean", "max"], "two.png"), "not a .pdf"),
            (s({"a": "sphere"}, ["radial", "mean", "max"], "three.pdf"), "3 rendered panels"),
            (ctx["_tmp"] / "nothing.pdf", "no file"),
            (ctx["_fake"], "not a PDF"),
            (42, "path")]


# ---------------------------------------------------------------- the table
CASES = [
    Case("01", "c_at_60", lambda t, r: dict(coeffs=COEFFS),
         lambda c: 0.1 + 0.1 + math.cos(math.radians(60)) * 0.8,
         lambda c: [(0.4, "too small"), (0.2 + 0.8 * math.cos(60), "too small"), (1.0, "too large"),
                    (60, "percentage"), ("0.6", "quotes"), ([0.6, 0.6], "one number")],
         secret=lambda c: "0.6"),
    Case("01", "four_tones", _vase_view,
         lambda c: inkedu.ToonRamp(4, filter="nearest"),
         lambda c: [(inkedu.ToonRamp(3, filter="nearest"), "3 different"),
                    (inkedu.ToonRamp(5, filter="nearest"), "5 different"),
                    (inkedu.ToonRamp(4, filter="linear"), "GL_LINEAR"), (4, "ToonRamp")],
         gl=True),
    Case("02", "ink_texture", _texture_ctx,
         lambda c: _texture(0.22, 0.12, 0.7),
         lambda c: [(_texture(0.22, 0.12, 0.7, flip=True), "upside down"),
                    (_texture(0.22, 0.12, 0.7, no_u=True), "every column"),
                    (_texture(0.22, 0.12, 0.7, scale=1.0), "0 to 1"),
                    (_texture(0.25, 0.12, 0.7), "differs"),
                    (_texture(0.22, 0.12, 0.7).T, "shape"),
                    (np.full((256, 32), np.nan), "NaN")]),
    Case("02", "ink_fraction", lambda t, r: {},
         lambda c: (lambda s: s**2),
         lambda c: [(lambda s: 0.36, "is it really a formula"), (lambda s: s, "too large"),
                    (lambda s: 1 - s * s, "not right"), (0.36, "function"), (lambda s: 1 / 0, "raised")]),
    Case("02", "ring_width", lambda t, r: {},
         lambda c: (lambda R, s: R * (1 - math.sqrt(1 - s * s))),
         lambda c: [(lambda R, s: R * s, "too large"), (lambda R, s: R * (1 - s), "not right"),
                    (lambda R, s: 1 - math.sqrt(1 - s * s), "not right")]),
    Case("03", "sphere_mean", lambda t, r: {},
         lambda c: 0.5,
         lambda c: [(2.0, "radius"), (0.25, "too small"), (1.0, "too large")], secret=lambda c: "0.5"),
    Case("03", "kr_euler", _torus_view,
         _kr,
         lambda c: [(_kr(c, squared=False), "agrees"), (_kr(c)[:100], "shape"), ("k_r", "array of numbers"),
                    (lambda: 0, "function")]),
    Case("03", "paper_mapping", lambda t, r: dict(a_g=0.2, a_l=0.1, a_m=1.0, d_l=1.0, d_m=0.5),
         lambda c: (0.3, 0.5),
         lambda c: [((0.5, 0.3), "swapped"), ((0.2, 0.5), "offset"), ((0.3, 1.0), "gain"), (0.3, "pair")],
         secret=lambda c: "0.3"),
    Case("03", "dwkr_fd", _fd_ctx,
         _fd,
         lambda c: [(_fd(c, unit=True), "unit vector"), (np.zeros(len(c["points"])), "agree"),
                    (_fd(c)[:-1], "shape")]),
    Case("04", "view_dependent", lambda t, r: {},
         lambda c: {"radial"},
         lambda c: [({"radial", "mean"}, "computed once"), (set(), "missing"), ("radial", "single string"),
                    ({"toon"}, "no pass 2"), ({"radiall"}, "not a mode"), (3, "set")]),
    Case("04", "stroke_width_share", _share_ctx,
         _stroke_width_solution,
         lambda c: [(0.0, "widen"), (1.0, "narrow"), (2.0, "between 0 and 1"), ("0.2", "quotes")],
         gl=True),
    Case("04", "perview_share", lambda t, r: {},
         lambda c: 1 - 15 / 25,
         lambda c: [(15 / 25, "ratio of the frame rates"), (40, "percentage"), (0.55, "too large")]),
    Case("04", "radial_fps", lambda t, r: {},
         lambda c: (lambda f, p: 1000 / (f + p)),
         lambda c: [(lambda f, p: 1000 / f, "is it really"), (lambda f, p: f + p, "not right"),
                    (lambda f, p: 1000 / f - 1000 / p if p else 1000 / f, "not right")]),
    Case("05", "merged", _messy_ctx,
         lambda c: 3 * len(c["_clean"].faces) - len(c["_clean"].vertices),
         lambda c: [(3 * len(c["_clean"].faces), "too large"), (len(c["_clean"].vertices), "too small"),
                    (10.5, "whole number")],
         secret=lambda c: f"{c['report'].merged_vertices:,}"),
    Case("05", "figure_pdf", _pdf_ctx,
         lambda c: c["_save"]({"my mesh": "sphere", "rock": "rock"}, ["mean", "max"], "two_meshes.pdf"),
         _pdf_wrong, gl=True),
]


def _context(case, tmp_path, renderers):
    ctx = case.context(tmp_path, renderers)
    return ctx, {k: v for k, v in ctx.items() if not k.startswith("_")}


def test_the_table_covers_every_exercise():
    assert sorted(c.name for c in CASES) == sorted(EXERCISES)
    for c in CASES:
        assert EXERCISES[c.name].notebook == c.notebook


@pytest.mark.parametrize("case", CASES, ids=lambda c: f"{c.notebook}-{c.name}")
def test_solution_passes_and_wrong_answers_fail(case, tmp_path, renderers, capsys, request):
    if case.gl:
        request.applymarker(pytest.mark.gl)
    ctx, kwargs = _context(case, tmp_path, renderers)
    assert X.check(case.name, case.solution(ctx), **kwargs)
    assert "Correct" in capsys.readouterr().out
    secret = case.secret(ctx) if case.secret else None
    for answer, words in case.wrong(ctx):
        with pytest.raises(NotQuite) as err:
            X.check(case.name, answer, **kwargs)
        msg = str(err.value)
        assert words in msg, f"{case.name}: {answer!r} gave {msg!r}"
        assert "Hint:" in msg
        assert "Traceback" not in msg and "numpy" not in msg.lower()
        if secret is not None:
            assert secret not in msg.replace(repr(answer), ""), f"{case.name} gives the answer away: {msg!r}"


def test_unanswered_is_a_reminder_not_a_failure(capsys):
    assert not X.check("sphere_mean", None)
    assert "Not answered yet" in capsys.readouterr().out

    def stub(s):
        return None

    assert not X.check("ink_fraction", stub)   # the exercise cell's stub, untouched
    assert "Not answered yet" in capsys.readouterr().out
    with pytest.raises(KeyError, match="no exercise called"):
        X.check("no_such_exercise", 1)


def test_notquite_shows_as_one_line_in_jupyter():
    lines = NotQuite("your C = 0.4 is too small.")._render_traceback_()
    assert len(lines) == 1 and "too small" in lines[0]


def test_general_check_does_not_reveal_the_expected_value(capsys):
    from inkedu import teaching as T

    assert not T.check(None, 3.0, what="x")
    assert T.check(3.0, 3.0, what="x")
    with pytest.raises(NotQuite) as err:
        T.check(2.0, 3.14159, what="x", hint="think")
    assert "3.14" not in str(err.value) and "too small" in str(err.value) and "think" in str(err.value)
    with pytest.raises(NotQuite, match=r"shape \(3,\).*\(4,\)"):
        T.check([1, 2, 3], np.zeros(4), what="the array")
    with pytest.raises(NotQuite, match="array of numbers"):
        T.check("abc", np.zeros(4), what="the array")
    with pytest.raises(NotQuite, match="could not be checked"):
        T.check(5, what="x", test=lambda a: a.shape)
    with pytest.raises(NotQuite, match="not right yet"):
        T.check(5, what="x", test=lambda a: a > 6)


def test_answer_kinds_are_explained():
    with pytest.raises(NotQuite, match="wrong arrangement"):
        X.array(np.zeros((4, 2)), "a", (8,))
    with pytest.raises(NotQuite, match="a single number"):
        X.array(3.0, "a", (8,))
    with pytest.raises(NotQuite, match="one number"):
        X.number({"a": 1}, "a")
    with pytest.raises(NotQuite, match="not a finite number"):
        X.number(float("inf"), "a")
    assert X.number(np.array([2.5]), "a") == 2.5
    with pytest.raises(NotQuite, match="returned None"):
        X.function_values(lambda s: None, "f", [(1.0,)])
    assert Path(inkedu.__file__).parent.joinpath("exercises.py").is_file()
