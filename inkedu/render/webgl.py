"""The ink shaders for WebGL2: GLSL ES 3.00 derived from the one source in ``shaders/``.

The desktop shaders (``#version 330 core``) are the single source of every
picture inkedu draws.  The browser viewer (:mod:`inkedu.widgets`) runs the
*same* files in the reader's browser; this module derives their WebGL2 form
(GLSL ES 3.00) as text, with no shader logic of its own:

1. the ``#version 330 core`` line becomes ``#version 300 es``;
2. the variant's ``#define`` lines follow, exactly as the offscreen renderer
   inserts them (:func:`with_defines`, shared with
   :class:`~inkedu.render.pyrender_adapter.InkShaderProgram`);
3. default precisions follow (``highp`` float, int and sampler2D: the
   offscreen path computes in 32-bit floats, so does the browser);
4. the rest of the file is unchanged (GLSL 3.30 and GLSL ES 3.00 share
   ``in``/``out``, ``layout(location = N)`` vertex inputs, ``texture()``,
   ``fwidth`` and the preprocessor).

Constructs that GLSL ES 3.00 lacks are refused with a clear error rather
than left to a browser's compile log (:data:`UNSUPPORTED`).

Examples
--------
>>> from inkedu.render.webgl import to_webgl2, shader_text
>>> es = to_webgl2(shader_text("ink.frag"), {"MODE_MEAN": 1, "PASSES": 3})
>>> es.splitlines()[:4]
['#version 300 es', '#define MODE_MEAN 1', '#define PASSES 3', 'precision highp float;']
"""

from __future__ import annotations

import re

from ..errors import ParameterError
from .backend import SHADER_DIR as _SHADER_DIR

__all__ = ["SHADER_DIR", "ES_VERSION", "PRECISION", "UNSUPPORTED", "shader_text", "with_defines",
           "to_webgl2", "webgl2_program", "ink_variants", "post_variants", "all_programs"]

#: Where the GLSL files live (the one shader source; :data:`inkedu.render.backend.SHADER_DIR`).
SHADER_DIR = _SHADER_DIR

#: The version line of the derived shaders.
ES_VERSION = "#version 300 es"

#: Default precisions of the derived shaders (after the defines).
PRECISION = ("precision highp float;", "precision highp int;", "precision highp sampler2D;")

_DESKTOP_VERSION = re.compile(r"^#version\s+3[34]0(\s+core)?\s*$")

#: Desktop-only constructs (regex → what to use instead) that GLSL ES 3.00 refuses.
UNSUPPORTED = {
    r"\bnoperspective\b": "smooth or flat interpolation",
    r"\bgl_FragColor\b|\bgl_FragData\b": "an `out vec4` fragment output",
    r"\btexture[123]D\s*\(": "texture()",
    r"\bsampler1D\b|\bsampler2DRect\b|\bsamplerBuffer\b": "sampler2D",
    r"\bdouble\b|\bdvec[234]\b": "float",
    r"^\s*#extension\b": "no extension (WebGL2 core only)",
    r"\bgeometry\b.*\blayout\b|\blayout\s*\(\s*(points|lines|triangles)\b": "no geometry stage",
}


def shader_text(name: str) -> str:
    """The text of a shader file in :data:`SHADER_DIR` (``"ink.vert"``, ``"outline.frag"``, ...).

    Raises
    ------
    ParameterError
        No such shader, or it does not start with a ``#version`` line.
    """
    path = SHADER_DIR / str(name)
    if not path.is_file():
        names = sorted(p.name for p in SHADER_DIR.iterdir() if p.suffix in (".vert", ".frag"))
        raise ParameterError(f"no shader {name!r} in {SHADER_DIR}; there are {', '.join(names)}")
    text = path.read_text()
    if not text.startswith("#version"):
        raise ParameterError(f"shader {name} must start with a #version line")
    return text


def _define_lines(defines, check: bool = False) -> list[str]:
    out = []
    for k, v in sorted(dict(defines or {}).items()):
        if not check:  # the offscreen renderer's form: verbatim (its compiler reports bad ones)
            out.append(f"#define {k} {v}")
            continue
        if not re.fullmatch(r"[A-Za-z_]\w*", str(k)):
            raise ParameterError(f"{k!r} is not a preprocessor name")
        if isinstance(v, bool):
            v = int(v)
        if not isinstance(v, (int, float)) and not re.fullmatch(r"[\w.+-]+", str(v)):
            raise ParameterError(f"define {k} = {v!r} is not a number or a name")
        out.append(f"#define {k} {v}")
    return out


def with_defines(text: str, defines) -> str:
    """``text`` with ``#define NAME value`` lines (sorted by name) after its ``#version`` line.

    What the offscreen renderer compiles (:class:`~inkedu.render.pyrender_adapter.InkShaderProgram`).
    """
    lines = text.splitlines()
    if not lines or not lines[0].startswith("#version"):
        raise ParameterError("a shader must start with a #version line")
    return "\n".join([lines[0], *_define_lines(defines), *lines[1:]]) + "\n"


def to_webgl2(source: str, defines=None) -> str:
    """The WebGL2 (GLSL ES 3.00) form of a desktop ``#version 330 core`` shader.

    Parameters
    ----------
    source : str
        The shader text as stored in ``shaders/`` (no defines inserted yet).
    defines : dict, optional
        ``{NAME: value}``, the variant (as for the offscreen renderer).

    Returns
    -------
    str
        ``#version 300 es``, the ``#define`` lines, default precisions, then
        the source's body unchanged (same line order, so a compile log's
        line numbers are the source's plus a fixed offset).

    Raises
    ------
    ParameterError
        The source is not GLSL 3.30/3.40 or uses a construct GLSL ES 3.00 lacks.
    """
    lines = str(source).splitlines()
    if not lines or not _DESKTOP_VERSION.match(lines[0].strip()):
        first = lines[0] if lines else ""
        raise ParameterError(f"to_webgl2 derives from '#version 330 core' shaders; this one starts with {first!r}")
    body = lines[1:]
    code = _strip_comments("\n".join(body))
    for pattern, instead in UNSUPPORTED.items():
        m = re.search(pattern, code, flags=re.MULTILINE)
        if m:
            raise ParameterError(f"the shader uses {m.group(0).strip()!r}, which GLSL ES 3.00 (WebGL2) lacks; "
                                 f"use {instead}")
    return "\n".join([ES_VERSION, *_define_lines(defines, check=True), *PRECISION, *body]) + "\n"


def _strip_comments(text: str) -> str:
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.DOTALL)
    return re.sub(r"//[^\n]*", "", text)


def webgl2_program(vertex: str, fragment: str, defines=None) -> dict:
    """A program for the browser: ``{"key", "vertex", "fragment"}`` (GLSL ES 3.00 text).

    ``key`` names the variant (files and defines), so the browser compiles
    each variant once.
    """
    d = dict(defines or {})
    key = f"{vertex}|{fragment}|" + ",".join(f"{k}={v}" for k, v in sorted(d.items()))
    return {"key": key, "vertex": to_webgl2(shader_text(vertex), d),
            "fragment": to_webgl2(shader_text(fragment), d)}


def ink_variants() -> list[dict]:
    """Every define set the ink shaders are compiled with (all modes, passes, overlays, blends,
    with and without a post pass).

    The browser viewer never uses ``PERVIEW_CPU`` (its per-view terms are
    computed in the vertex shader), so it is 0 here; the offscreen renderer
    also compiles ``PERVIEW_CPU = 1``.
    """
    from .. import modes as _modes

    out = []
    for m in _modes.REGISTRY.values():
        passes = (1, 2, 3) if m.needs_curvature else (1,)
        suggestive = (0, 1) if m.needs_curvature else (0,)
        for p in passes:
            for sug in suggestive:
                for dark in (0, 1):
                    for post in (0, 1):
                        out.append({m.define: 1, "PASSES": p, "PERVIEW_CPU": 0, "SUGGESTIVE": sug,
                                    "COMBINE_DARKEN": dark, "POST": post})
    return out


def post_variants() -> list[dict]:
    """Every define set of the post pass (``post.vert`` / ``post.frag``) the browser compiles
    (``POST_DEPTH_OUT`` is for the offscreen renderer's depth readback only)."""
    return [{"POST_BLEED": b, "POST_LINES": li, "POST_DEPTH_OUT": 0} for b in (0, 1) for li in (0, 1)]


def all_programs() -> list[dict]:
    """Every program the browser viewer may compile (:func:`webgl2_program` of each variant):
    the ink pass, the outline pass (with and without a post pass) and the post pass."""
    progs = [webgl2_program("ink.vert", "ink.frag", d) for d in ink_variants()]
    progs += [webgl2_program("outline.vert", "outline.frag", {"POST": p}) for p in (0, 1)]
    progs += [webgl2_program("post.vert", "post.frag", d) for d in post_variants()]
    return progs
