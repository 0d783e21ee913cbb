"""GL backend selection (inkedu.render.backend): EGL, OSMesa and pyglet.

The backend of a process is chosen once, before OpenGL is imported, so every
backend other than this test process's own is exercised in a subprocess
(pyglet under ``xvfb-run`` when there is no display, see ``xvfb_support``).
"""

from __future__ import annotations

import json
import os
import re
import sys
import textwrap

import numpy as np
import pytest
from xvfb_support import child_env, display_prefix, run_group, run_on  # tests/ is on sys.path

from inkedu.errors import BackendError
from inkedu.render import backend

pytestmark = pytest.mark.gl

RENDER_SPHERE = textwrap.dedent(
    """
    import os, sys
    import numpy as np
    from inkedu.render.backend import select_backend
    chosen = select_backend()
    import pyrender, trimesh
    import OpenGL
    mesh = pyrender.Mesh.from_trimesh(trimesh.creation.icosphere(subdivisions=3))
    scene = pyrender.Scene(bg_color=[0, 0, 0, 1], ambient_light=[0.3, 0.3, 0.3])
    scene.add(mesh)
    pose = np.eye(4); pose[2, 3] = 4.0
    scene.add(pyrender.PerspectiveCamera(yfov=0.8), pose=pose)
    scene.add(pyrender.DirectionalLight(intensity=3.0), pose=pose)
    r = pyrender.OffscreenRenderer(96, 96)
    color, depth = r.render(scene)
    r.delete()
    print("BACKEND", chosen, os.environ.get("PYOPENGL_PLATFORM"))
    print("LIT", float((color.max(axis=2) > 40).mean()), float((depth > 0).mean()))
    """
)

#: The renders compared across backends: every mode on three bundled meshes.
RENDER_SET = textwrap.dedent(
    """
    import sys
    import numpy as np
    import inkedu
    from inkedu.modes import NAMES as MODES
    from inkedu.render.renderer import InkRenderer
    out = {}
    with InkRenderer(160, 160, antialias=bool(int(sys.argv[2]))) as r:
        for name in ("torus", "vase", "sphere"):
            m = inkedu.data.load(name)
            for mode in MODES:
                out[f"{name}/{mode}"] = r.render(m, mode=mode, camera=inkedu.orbit(m, 30, 20))
        print("RENDERER", r.backend, "|", r.gl_renderer)
    np.savez_compressed(sys.argv[1], **out)
    """
)


def _run(code, **env):
    return run_group([sys.executable, "-c", code], env=child_env(None, **env), timeout=120)


def _backend_present(name: str) -> tuple[bool, str]:
    """Whether ``name`` works on this machine (pyglet: under xvfb-run if need be)."""
    if name != "pyglet":
        return backend.probe(name)
    prefix = display_prefix("pyglet")
    if prefix is None:
        return False, "no display and no xvfb-run"
    done = run_on("pyglet", ["-c", "from inkedu.render import backend; print(backend.probe('pyglet'))"])
    ok = done.returncode == 0 and done.stdout.startswith("(True")
    return ok, (done.stdout + done.stderr).strip()[-300:]


def test_some_backend_is_available():
    avail = backend.available_backends()
    assert avail, f"no GL backend works here; install with: {backend.install_hint()}"
    for name in avail:
        ok, detail = backend.probe(name)
        assert ok and detail


def test_default_order_per_operating_system():
    assert backend.default_backends("linux") == ("egl", "osmesa", "pyglet")
    assert backend.default_backends("darwin") == ("pyglet", "osmesa")  # the module docstring says so
    assert backend.default_backends("win32") == ("pyglet",)
    for p in ("linux", "darwin", "win32"):
        assert set(backend.default_backends(p)) <= set(backend.KNOWN_BACKENDS)


@pytest.mark.parametrize("name", backend.KNOWN_BACKENDS)
def test_sphere_renders_on_each_available_backend(name):
    ok, why = _backend_present(name)
    if not ok:
        pytest.skip(f"{name} is not installed on this machine: {why}")
    done = run_on(name, ["-c", RENDER_SPHERE])
    assert done.returncode == 0, done.stderr[-2000:]
    lines = dict(line.split(" ", 1) for line in done.stdout.splitlines() if " " in line)
    # pyglet leaves PYOPENGL_PLATFORM unset: that is how pyrender and PyOpenGL read "window system"
    assert lines["BACKEND"].split() == [name, name if name != "pyglet" else "None"]
    lit, covered = map(float, lines["LIT"].split())
    # an icosphere of radius 1 at distance 4 with yfov 0.8 covers about 20 % of the frame
    assert 0.1 < covered < 0.4
    assert lit > 0.1


def test_pyglet_context_is_what_the_ink_shaders_need():
    """The hidden window's context: core profile, forward-compatible (as macOS requires),
    OpenGL >= 3.3 and GLSL >= the shaders' #version."""
    code = textwrap.dedent(
        """
        import json
        from inkedu.render.pyrender_adapter import GLSession
        s = GLSession(8, 8)
        with s.bound():
            from OpenGL import GL
            info = dict(s.gl_info(), flags=int(GL.glGetIntegerv(GL.GL_CONTEXT_FLAGS)),
                        profile=int(GL.glGetIntegerv(GL.GL_CONTEXT_PROFILE_MASK)),
                        major=int(GL.glGetIntegerv(GL.GL_MAJOR_VERSION)),
                        minor=int(GL.glGetIntegerv(GL.GL_MINOR_VERSION)))
        s.close()
        print("INFO", json.dumps(info))
        """
    )
    done = run_on("pyglet", ["-c", code])
    assert done.returncode == 0, done.stderr[-2000:]
    info = json.loads(done.stdout.split("INFO ", 1)[1])
    assert info["backend"] == "pyglet"
    assert info["flags"] & 0x1, "GL_CONTEXT_FLAG_FORWARD_COMPATIBLE_BIT not set"
    assert info["profile"] & 0x1, "not a core profile (GL_CONTEXT_CORE_PROFILE_BIT)"
    assert (info["major"], info["minor"]) >= min(backend.PYGLET_CONTEXTS)
    glsl = tuple(int(x) for x in re.match(r"(\d+)\.(\d+)", info["glsl"]).groups())
    assert glsl >= backend.required_glsl()


def test_required_glsl_comes_from_the_shaders_and_matches_the_contexts_asked_for():
    need = backend.required_glsl()
    assert need == (3, 30)
    first_lines = {f.name: f.read_text().splitlines()[0] for f in backend.SHADER_DIR.glob("*.*")
                   if f.suffix in (".vert", ".frag")}
    assert first_lines and all(ln == "#version 330 core" for ln in first_lines.values()), first_lines
    # GLSL 3.30 is OpenGL 3.3; 4.1 is the newest core profile macOS offers
    assert min(backend.PYGLET_CONTEXTS) == (need[0], need[1] // 10)
    assert backend.PYGLET_CONTEXTS[0] == (4, 1)
    assert backend.PYGLET_CONFIG["forward_compatible"] is True


def _render_set(name, path, antialias):
    done = run_on(name, ["-c", RENDER_SET, str(path), str(int(antialias))], timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    renderer = done.stdout.split("RENDERER ", 1)[1].strip()
    with np.load(path) as z:
        return renderer, {k: z[k] for k in z.files}


@pytest.mark.slow
@pytest.mark.parametrize("antialias", [False, True], ids=["single", "msaa"])
def test_egl_and_pyglet_renders_agree(tmp_path, antialias):
    """The same scenes on EGL and on pyglet (Xvfb): identical when both run the same
    Mesa llvmpipe (measured: 0 differing pixels in 21 images); on other drivers at
    most 1 % of pixels may differ by more than 8 grey levels."""
    for name in ("egl", "pyglet"):
        ok, why = _backend_present(name)
        if not ok:
            pytest.skip(f"{name} is not available here: {why}")
    r_egl, egl = _render_set("egl", tmp_path / "egl.npz", antialias)
    r_pyg, pyg = _render_set("pyglet", tmp_path / "pyglet.npz", antialias)
    assert r_egl.startswith("egl |") and r_pyg.startswith("pyglet |")
    assert egl.keys() == pyg.keys() and len(egl) == 21
    same_driver = r_egl.split("|", 1)[1] == r_pyg.split("|", 1)[1]
    for key in egl:
        a, b = egl[key].astype(int), pyg[key].astype(int)
        assert a.shape == b.shape == (160, 160, 3)
        diff = np.abs(a - b).max(axis=2)
        if same_driver:
            assert diff.max() == 0, f"{key}: {int((diff > 0).sum())} pixels differ"
        else:  # pragma: no cover - a machine whose EGL and GLX drivers differ
            assert (diff > 8).mean() <= 0.01, key
        assert (a.mean(axis=2) < 128).any()  # something was drawn


@pytest.mark.slow
def test_whole_render_module_passes_on_pyglet():
    """tests/test_render_pixels.py, all of it, on the pyglet backend (Xvfb without a
    display), and the adapter's tests (threads, release, close) with it."""
    here = os.path.dirname(os.path.abspath(__file__))
    modules = [os.path.join(here, m) for m in ("test_render_pixels.py", "test_pyrender_adapter.py")]
    code = textwrap.dedent(
        f"""
        import sys, pytest
        rc = pytest.main(["-q", "-p", "no:cacheprovider", "-x", *{modules!r}])
        from inkedu.render import backend
        print("BACKEND", backend.current_backend())
        sys.exit(int(rc))
        """
    )
    done = run_on("pyglet", ["-c", code], timeout=480)
    tail = (done.stdout + done.stderr)[-3000:]
    assert done.returncode == 0, tail
    assert "BACKEND pyglet" in done.stdout, tail
    summary = re.search(r"(\d+) passed", done.stdout)
    assert summary and int(summary.group(1)) >= 40, tail
    assert not re.search(r"\d+ (failed|errors?)\b", done.stdout), tail


def test_automatic_choice_follows_the_default_order():
    done = _run(RENDER_SPHERE)
    assert done.returncode == 0, done.stderr[-2000:]
    chosen = done.stdout.split("BACKEND ")[1].split()[0]
    expected = backend.available_backends()[0]
    assert chosen == expected


def test_user_choice_of_platform_is_respected():
    done = _run("import os, inkedu\nfrom inkedu.render.backend import select_backend\nprint(select_backend())",
                PYOPENGL_PLATFORM="osmesa")
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "osmesa"


def test_window_system_platforms_mean_pyglet_and_pyglet_is_not_a_platform():
    code = ("import os\nfrom inkedu.render.backend import select_backend\n"
            "print(select_backend(), os.environ['PYOPENGL_PLATFORM'])")
    done = _run(code, PYOPENGL_PLATFORM="glx")
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["pyglet", "glx"]
    for value, words in (("pyglet", "INKEDU_GL_BACKENDS=pyglet"), ("vulkan", "egl, osmesa")):
        done = _run("from inkedu.render.backend import select_backend\n"
                    "try:\n    select_backend()\nexcept Exception as e:\n    print(type(e).__name__, e)",
                    PYOPENGL_PLATFORM=value)
        assert done.stdout.startswith("BackendError"), done.stdout + done.stderr
        assert repr(value) in done.stdout and words in done.stdout


def _all_probes_fail(monkeypatch):
    monkeypatch.delenv("PYOPENGL_PLATFORM", raising=False)
    monkeypatch.delenv("INKEDU_GL_BACKENDS", raising=False)
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.setattr(backend, "_chosen", None)
    monkeypatch.setattr(backend, "_probe_cache", {})
    monkeypatch.setitem(backend._PROBES, "egl", backend._PROBES["egl"].replace("libEGL.so.1", "libEGL-missing.so.9"))
    monkeypatch.setitem(backend._PROBES, "osmesa", 'print("fail libOSMesa not found")')
    monkeypatch.setitem(backend._PROBES, "pyglet", 'print("fail simulated: no pyglet")')


def test_missing_backend_gives_a_clear_error(monkeypatch):
    _all_probes_fail(monkeypatch)
    monkeypatch.setattr(backend, "_system", lambda: "debian")
    with pytest.raises(BackendError) as info:
        backend.select_backend(("egl", "osmesa", "pyglet"))
    msg = str(info.value)
    assert "libEGL-missing.so.9 not found" in msg
    assert "libOSMesa not found" in msg
    assert "simulated: no pyglet" in msg
    assert ("apt-get install -y libegl1 libegl-mesa0 libgl1-mesa-dri libosmesa6 libgl1 "
            "libglx-mesa0 xvfb xauth") in msg
    assert "inkedu doctor" in msg
    assert "PYOPENGL_PLATFORM" not in os.environ


@pytest.mark.parametrize("system, needles", [
    ("debian", ["apt-get update", "apt-get install -y", "libegl1", "libosmesa6"]),
    ("linux", ["libEGL.so.1", "libOSMesa", "dnf install", "pacman"]),
    ("darwin", ["OpenGL 4.1", "pyglet", "pip install", "brew install"]),
    ("win32", ["driver", "OpenGL 3.3", "opengl32.dll", "pip install"]),
])
def test_install_hint_names_what_is_missing_on_each_system(system, needles):
    hint = backend.install_hint(system=system)
    for n in needles:
        assert n in hint, (n, hint)


def test_empty_backend_list_is_refused_and_hints_never_list_nothing(monkeypatch):
    monkeypatch.setenv("INKEDU_GL_BACKENDS", ",")
    with pytest.raises(BackendError, match=r"INKEDU_GL_BACKENDS=',' names no backend.*egl, osmesa, pyglet"):
        backend.candidates()
    for system in ("debian", "linux", "darwin", "win32"):
        hint = backend.install_hint((), system=system)
        assert hint == backend.install_hint(None, system=system)
        assert hint == backend.install_hint(backend.default_backends(), system=system)
    assert backend.install_hint((), system="debian").split("install -y ", 1)[1].strip()


def test_missing_backend_in_a_fresh_process_is_an_inkedu_error_not_a_crash():
    code = textwrap.dedent(
        """
        from inkedu.render import backend
        for name in backend.KNOWN_BACKENDS:
            backend._PROBES[name] = 'print("fail simulated: no %s")' % name
        try:
            backend.select_backend()
        except backend.BackendError as exc:
            print("ERROR", type(exc).__name__, "|", str(exc).splitlines()[0])
        """
    )
    done = _run(code)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("ERROR BackendError | inkedu found no working OpenGL backend")


def test_crashing_probe_is_contained(monkeypatch):
    monkeypatch.setattr(backend, "_probe_cache", {})
    monkeypatch.setitem(backend._PROBES, "egl", "import os; os.abort()")
    ok, detail = backend.probe("egl", refresh=True)
    assert not ok and "crashed" in detail


def test_pyglet_probe_without_a_display_says_what_to_do(monkeypatch):
    if not sys.platform.startswith("linux"):
        pytest.skip("DISPLAY only matters on Linux")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.setattr(backend, "_probe_cache", {})
    ok, detail = backend.probe("pyglet", refresh=True)
    assert not ok and "DISPLAY" in detail and "xvfb-run" in detail


def test_unknown_backend_names_are_refused(monkeypatch):
    monkeypatch.setenv("INKEDU_GL_BACKENDS", "egl,vulkan")
    with pytest.raises(BackendError, match="vulkan"):
        backend.candidates()
    with pytest.raises(BackendError, match="unknown GL backend"):
        backend.probe("glx")


def test_opengl_imported_first_is_detected():
    code = textwrap.dedent(
        """
        import OpenGL.platform  # binds PyOpenGL before inkedu can choose
        from inkedu.render import backend
        try:
            backend.select_backend(("egl", "osmesa"))
        except backend.BackendError as exc:
            print("ERROR", "import inkedu" in str(exc))
        else:
            print("NOERROR")
        """
    )
    done = _run(code)
    assert done.stdout.strip() == "ERROR True", done.stdout + done.stderr
