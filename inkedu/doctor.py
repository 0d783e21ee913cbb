"""``inkedu doctor``: what inkedu finds on this machine, to paste when asking for help.

It reports the platform, Python, inkedu and the packages the renderer
stands on; every OpenGL backend inkedu knows, each probed in its own
subprocess, with why it failed; the one chosen for this process with its GL
renderer, version and GLSL version (the ink shaders need GLSL 3.30); a tiny
test render; and whether the browser viewer can be used (``anywidget`` and
a Jupyter front end installed).

Run it as ``python -m inkedu doctor`` or ``inkedu doctor`` (``--json`` for a
machine-readable report).  The exit status is 0 when a backend works and
renders, 1 otherwise.

Examples
--------
>>> from inkedu import doctor
>>> sorted(doctor.browser_viewer())
['anywidget', 'detail', 'front_ends', 'usable']
>>> report = doctor.collect()              # doctest: +SKIP
>>> print(doctor.format_report(report))    # doctest: +SKIP
"""

from __future__ import annotations

import importlib.metadata
import importlib.util
import os
import platform
import sys
import time
from pathlib import Path

from .errors import InkeduError

__all__ = ["collect", "format_report", "run", "browser_viewer"]

#: Distributions whose versions the report lists.
PACKAGES = ("numpy", "trimesh", "pyrender-maintained", "PyOpenGL", "pyglet", "anywidget",
            "ipywidgets", "jupyterlab", "notebook")

#: Environment variables that change the backend choice.
ENV_VARS = ("INKEDU_GL_BACKENDS", "PYOPENGL_PLATFORM", "EGL_DEVICE_ID", "DISPLAY", "WAYLAND_DISPLAY")

#: Jupyter front ends the browser viewer runs in: (import name, distribution, label).
FRONT_ENDS = (("jupyterlab", "jupyterlab", "JupyterLab"), ("notebook", "notebook", "Jupyter Notebook"))

_TEST_SIZE = 64


def _version(dist: str) -> str | None:
    try:
        return importlib.metadata.version(dist)
    except importlib.metadata.PackageNotFoundError:
        return None


def browser_viewer() -> dict:
    """Whether the browser viewer can be used in this Python.

    Returns
    -------
    dict
        ``usable`` (bool), ``detail`` (str: what was found or what is
        missing, with the install command), ``anywidget`` (version or None),
        ``front_ends`` (``{label: version}`` of the installed ones).
    """
    anywidget = _version("anywidget") if importlib.util.find_spec("anywidget") else None
    fronts = {label: _version(dist) or "?" for mod, dist, label in FRONT_ENDS
              if importlib.util.find_spec(mod) is not None}
    missing = []
    if anywidget is None:
        missing.append("anywidget (python -m pip install anywidget)")
    if not fronts:
        missing.append("a Jupyter front end (python -m pip install jupyterlab)")
    if missing:
        detail = "no: missing " + " and ".join(missing)
    else:
        detail = f"yes: anywidget {anywidget}, " + ", ".join(f"{k} {v}" for k, v in fronts.items())
        from .widgets import browser_viewer_status  # the viewer's own check: ES module shipped, shaders derive

        ok, why = browser_viewer_status()
        if not ok:
            missing.append(why)
            detail = f"no: {why}"
    return {"usable": not missing, "detail": detail, "anywidget": anywidget, "front_ends": fronts}


def _test_render() -> dict:
    """Render a small sphere with the ink shaders; what a first tutorial cell does."""
    import numpy as np

    from . import data
    from .render.renderer import InkRenderer

    mesh = data.load("sphere")
    with InkRenderer(_TEST_SIZE, _TEST_SIZE) as r:
        t0 = time.perf_counter()
        img = r.render(mesh, mode="radial")
        ms = 1000.0 * (time.perf_counter() - t0)
    grey = np.asarray(img, dtype=float).mean(axis=2)
    ink = float((grey < 128).mean())
    paper = float(grey[0, 0])
    ok = 0.0 < ink < 0.9 and paper > 128
    detail = (f"sphere, radial, {_TEST_SIZE}x{_TEST_SIZE} in {ms:.0f} ms, "
              f"{100 * ink:.1f} % ink on paper {paper:.0f}/255")
    if not ok:
        detail += " — not the expected picture (ink on light paper)"
    return {"ok": ok, "detail": detail, "ms": ms, "ink": ink}


def collect(*, render: bool = True) -> dict:
    """Everything the report shows, as a JSON-serialisable dict.

    Parameters
    ----------
    render : bool
        Also open a context on the chosen backend (GL strings) and render a
        small sphere.

    Returns
    -------
    dict
        Keys ``platform``, ``python``, ``inkedu``, ``packages``, ``env``,
        ``order`` (backends tried, in order), ``order_from`` (``"default"``,
        ``"INKEDU_GL_BACKENDS"`` or ``"PYOPENGL_PLATFORM"``), ``backends`` (list of ``{"name", "ok", "detail"}``),
        ``chosen``, ``gl`` (``{"vendor", "renderer", "version", "glsl"}`` or
        None), ``glsl_required``, ``render``, ``browser``, ``error`` (str or
        None) and ``ok`` (bool: a backend works and renders).
    """
    from . import __version__
    from .render import backend

    env = {k: os.environ.get(k) for k in ENV_VARS}  # before the choice sets PYOPENGL_PLATFORM
    need = backend.required_glsl()
    report: dict = {
        "platform": {"system": sys.platform, "platform": platform.platform(),
                     "machine": platform.machine()},
        "python": {"version": platform.python_version(), "executable": sys.executable},
        "inkedu": {"version": __version__, "path": str(Path(__file__).resolve().parent)},
        "packages": {p: _version(p) for p in PACKAGES},
        "env": env,
        "order": None,
        "order_from": None,
        "backends": [],
        "chosen": None,
        "gl": None,
        "glsl_required": f"{need[0]}.{need[1]:02d}",
        "render": None,
        "browser": browser_viewer(),
        "error": None,
        "ok": False,
    }
    try:
        user = backend.platform_choice()
        order = [user] if user else list(backend.candidates())
    except InkeduError as exc:
        report["error"] = str(exc)
        user, order = None, []
    report["order"] = order
    report["order_from"] = ("PYOPENGL_PLATFORM" if user else
                            "INKEDU_GL_BACKENDS" if (env["INKEDU_GL_BACKENDS"] or "").strip() else
                            "default")
    for name in order + [b for b in backend.KNOWN_BACKENDS if b not in order]:
        ok, detail = backend.probe(name)
        report["backends"].append({"name": name, "ok": ok, "detail": detail,
                                   "tried": name in order})
    if report["error"] is None:
        try:
            report["chosen"] = backend.select_backend()
        except InkeduError as exc:
            report["error"] = str(exc)
    if report["chosen"] and render:
        try:
            from .render.pyrender_adapter import GLSession

            session = GLSession(8, 8)
            try:
                info = session.gl_info()
            finally:
                session.close()
            report["gl"] = {k: info[k] for k in ("vendor", "renderer", "version", "glsl")}
            report["render"] = _test_render()
        except InkeduError as exc:
            report["error"] = str(exc)
    report["ok"] = bool(report["chosen"] and report["error"] is None
                        and (not render or (report["render"] or {}).get("ok")))
    if report["ok"] is False and report["error"] is None and report["render"]:
        report["error"] = "the test render did not look right: " + report["render"]["detail"]
    return report


def format_report(report: dict) -> str:
    """The report of :func:`collect` as aligned text lines."""
    lines = ["inkedu doctor (paste all of this when asking for help)"]

    def row(key, value):
        lines.append(f"{key:<15}{value}")

    p = report["platform"]
    row("platform", f"{p['platform']} ({p['system']}, {p['machine']})")
    row("python", f"{report['python']['version']}  {report['python']['executable']}")
    row("inkedu", f"{report['inkedu']['version']}  {report['inkedu']['path']}")
    row("packages", ", ".join(f"{k} {v}" for k, v in report["packages"].items() if v))
    row("environment", " ".join(f"{k}={v}" for k, v in report["env"].items() if v is not None)
        or "(no GL-related variables set)")
    order = report["order"] or []
    source = {"PYOPENGL_PLATFORM": " (PYOPENGL_PLATFORM decides)",
              "INKEDU_GL_BACKENDS": " (from INKEDU_GL_BACKENDS)"}.get(report["order_from"], "")
    row("backends", "tried in this order: " + (", ".join(order) if order else "(none)") + source)
    for b in report["backends"]:
        state = "ok" if b["ok"] else "fail"
        note = "" if b["tried"] else "  (not tried)"
        lines.append(f"  {b['name']:<8}{state:<6}{b['detail']}{note}")
    row("chosen", report["chosen"] or "none")
    if report["gl"]:
        gl = report["gl"]
        row("GL renderer", f"{gl['renderer']} ({gl['vendor']})")
        row("GL version", gl["version"])
        row("GLSL", f"{gl['glsl']} (the ink shaders need {report['glsl_required']})")
    if report["render"]:
        row("test render", ("ok: " if report["render"]["ok"] else "FAILED: ") + report["render"]["detail"])
    row("browser viewer", report["browser"]["detail"])
    if report["ok"]:
        row("result", "OK: inkedu can render here")
    else:
        row("result", "FAILED: inkedu cannot render here")
        for ln in (report["error"] or "").splitlines():
            lines.append("  " + ln)
    return "\n".join(lines)


def run(*, as_json: bool = False, stream=None) -> int:
    """Collect, print the report and return the exit status (0 ok, 1 not).

    Parameters
    ----------
    as_json : bool
        Print JSON instead of text.
    stream : file, optional
        Where to print; default ``sys.stdout``.
    """
    import json

    stream = sys.stdout if stream is None else stream
    report = collect()
    stream.write((json.dumps(report, indent=2) if as_json else format_report(report)) + "\n")
    stream.flush()
    return 0 if report["ok"] else 1
