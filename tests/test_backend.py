"""Headless GL backend selection (inkedu.render.backend)."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import pytest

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


def _run(code, **env):
    full = {k: v for k, v in os.environ.items() if k not in ("PYOPENGL_PLATFORM", "INKEDU_GL_BACKENDS")}
    full.update(env)
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=full, timeout=120)


def test_some_backend_is_available():
    avail = backend.available_backends()
    assert avail, f"no GL backend works here; install with: {backend.install_hint()}"
    for name in avail:
        ok, detail = backend.probe(name)
        assert ok and detail


@pytest.mark.parametrize("name", backend.KNOWN_BACKENDS)
def test_sphere_renders_on_each_available_backend(name):
    if not backend.probe(name)[0]:
        pytest.skip(f"{name} is not installed on this machine: {backend.probe(name)[1]}")
    done = _run(RENDER_SPHERE, INKEDU_GL_BACKENDS=name)
    assert done.returncode == 0, done.stderr[-2000:]
    lines = dict(line.split(" ", 1) for line in done.stdout.splitlines() if " " in line)
    assert lines["BACKEND"].split() == [name, name]
    lit, covered = map(float, lines["LIT"].split())
    # an icosphere of radius 1 at distance 4 with yfov 0.8 covers about 20 % of the frame
    assert 0.1 < covered < 0.4
    assert lit > 0.1


def test_automatic_choice_prefers_egl_then_osmesa():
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


def test_missing_backend_gives_a_clear_error(monkeypatch):
    monkeypatch.delenv("PYOPENGL_PLATFORM", raising=False)
    monkeypatch.setattr(backend, "_chosen", None)
    monkeypatch.setattr(backend, "_probe_cache", {})
    monkeypatch.setitem(backend._PROBES, "egl", backend._PROBES["egl"].replace("libEGL.so.1", "libEGL-missing.so.9"))
    monkeypatch.setitem(backend._PROBES, "osmesa", 'print("fail libOSMesa not found")')
    with pytest.raises(BackendError) as info:
        backend.select_backend()
    msg = str(info.value)
    assert "libEGL-missing.so.9 not found" in msg
    assert "libOSMesa not found" in msg
    assert "apt-get install -y libegl1 libegl-mesa0 libgl1-mesa-dri libosmesa6" in msg
    assert "PYOPENGL_PLATFORM" not in os.environ


def test_missing_backend_in_a_fresh_process_is_an_inkedu_error_not_a_crash():
    code = textwrap.dedent(
        """
        from inkedu.render import backend
        backend._PROBES["egl"] = 'print("fail simulated: no EGL")'
        backend._PROBES["osmesa"] = 'print("fail simulated: no OSMesa")'
        try:
            backend.select_backend()
        except backend.BackendError as exc:
            print("ERROR", type(exc).__name__, "|", str(exc).splitlines()[0])
        """
    )
    done = _run(code)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("ERROR BackendError | inkedu found no working offscreen OpenGL backend")


def test_crashing_probe_is_contained(monkeypatch):
    monkeypatch.setattr(backend, "_probe_cache", {})
    monkeypatch.setitem(backend._PROBES, "egl", "import os; os.abort()")
    ok, detail = backend.probe("egl", refresh=True)
    assert not ok and "crashed" in detail


def test_unknown_backend_names_are_refused(monkeypatch):
    monkeypatch.setenv("INKEDU_GL_BACKENDS", "egl,vulkan")
    with pytest.raises(BackendError, match="vulkan"):
        backend._candidates_from_env()
    with pytest.raises(BackendError, match="unknown GL backend"):
        backend.probe("glx")


def test_opengl_imported_first_is_detected():
    code = textwrap.dedent(
        """
        import OpenGL.platform  # binds PyOpenGL before inkedu can choose
        from inkedu.render import backend
        try:
            backend.select_backend()
        except backend.BackendError as exc:
            print("ERROR", "import inkedu" in str(exc))
        else:
            print("NOERROR")
        """
    )
    done = _run(code)
    assert done.stdout.strip() == "ERROR True", done.stdout + done.stderr
