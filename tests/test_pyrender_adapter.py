"""The pyrender adapter: the one module that touches pyrender's private attributes."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

import inkedu
from inkedu.errors import BackendError

pytestmark = pytest.mark.gl


@pytest.fixture(scope="module")
def adapter():
    from inkedu.render import pyrender_adapter

    return pyrender_adapter


@pytest.fixture()
def session(adapter):
    s = adapter.GLSession(64, 48, antialias=False)
    yield s
    s.close()


def _scene_with_box():
    import pyrender

    scene = pyrender.Scene(bg_color=[1.0, 1.0, 1.0, 1.0], ambient_light=[0.3, 0.3, 0.3])
    box = trimesh.creation.box(extents=(1, 1, 1))
    mesh = pyrender.Mesh.from_trimesh(box)
    scene.add(mesh)
    pose = inkedu.look_at((1.5, 1.2, 2.5), (0, 0, 0)).pose
    scene.add(pyrender.PerspectiveCamera(yfov=0.8), pose=pose)
    scene.add(pyrender.DirectionalLight(intensity=3.0), pose=pose)
    return scene, mesh


def test_single_sampled_without_antialias_and_msaa_with_it(adapter):
    a = adapter.GLSession(32, 32, antialias=False)
    b = adapter.GLSession(32, 32, antialias=True)
    try:
        assert a.samples == 0
        assert a.renderer._main_fb_ms == a.renderer._main_fb  # no blit needed
        assert b.samples == 4
        assert b.renderer._main_fb_ms != b.renderer._main_fb
        ca, _ = a.render(_scene_with_box()[0], 0)  # a scene's meshes live in one context
        cb, _ = b.render(_scene_with_box()[0], 0)
        assert ca.shape == cb.shape == (32, 32, 3)
        # antialiasing creates intermediate tones along the box's edges
        assert len(np.unique(cb.reshape(-1, 3), axis=0)) > len(np.unique(ca.reshape(-1, 3), axis=0))
    finally:
        a.close()
        b.close()


def test_colour_only_readback_unless_depth_is_asked(session):
    scene, _ = _scene_with_box()
    color, depth = session.render(scene, 0)
    assert color.shape == (48, 64, 3) and color.dtype == np.uint8 and depth is None
    color2, depth2 = session.render(scene, 0, depth=True)
    np.testing.assert_array_equal(color, color2)
    assert depth2.shape == (48, 64) and depth2.dtype == np.float32
    obj = depth2 > 0
    assert obj.any() and (~obj).any()
    assert np.all(color2[~obj] == 255)  # background where depth is 0
    assert 1.0 < depth2[obj].min() < depth2[obj].max() < 5.0  # linear distances


def test_program_cache_swap_and_restore(session):
    from pyrender.shader_program import ShaderProgramCache

    assert isinstance(session.programs.original, ShaderProgramCache)
    assert session.renderer._program_cache is session.programs
    scene, _ = _scene_with_box()
    plain, _ = session.render(scene, 0)
    prog = session.programs.ink_program("ink.vert", "ink.frag",
                                        {"MODE": 1, "PASSES": 1, "PERVIEW_CPU": 0, "SUGGESTIVE": 0, "COMBINE": 0})
    assert prog._in_context()
    # while active, pyrender gets the ink program for any request
    session.programs.active = prog
    assert session.programs.get_program("mesh.vert", "mesh.frag", defines={}) is prog
    session.programs.active = None
    assert session.programs.get_program("mesh.vert", "mesh.frag", defines={"NORMAL_LOC": 1}) is not prog
    from pyrender.constants import RenderFlags

    inked, _ = session.render(scene, RenderFlags.FLAT, program=prog)
    assert not np.array_equal(plain, inked)
    assert session.programs.active is None  # restored after the frame
    again, _ = session.render(scene, 0)
    np.testing.assert_array_equal(plain, again)
    # compiled once per context
    n = session.programs.n_programs
    session.programs.ink_program("ink.vert", "ink.frag",
                                 {"MODE": 1, "PASSES": 1, "PERVIEW_CPU": 0, "SUGGESTIVE": 0, "COMBINE": 0})
    assert session.programs.n_programs == n


def test_attribute_upload_and_per_vertex_buffer(session, adapter):
    _, mesh = _scene_with_box()
    prim = mesh.primitives[0]
    assert prim._vaid is None
    session.ensure_in_context(mesh)
    assert prim._vaid is not None
    assert mesh in session.renderer._meshes  # pyrender will not upload it again
    n = len(prim.positions)
    data = np.arange(n * 4, dtype=np.float32).reshape(n, 4)
    session.set_vertex_buffer(prim, data)
    np.testing.assert_array_equal(session.read_vertex_buffer(prim), data.ravel())
    session.set_vertex_buffer(prim, data * 2)  # refilled in place, no new buffer
    nbuf = len(adapter.GLSession.primitive_buffers(prim))
    session.set_vertex_buffer(prim, data * 3)
    assert len(adapter.GLSession.primitive_buffers(prim)) == nbuf
    np.testing.assert_array_equal(session.read_vertex_buffer(prim), (data * 3).ravel())
    with pytest.raises(BackendError):
        session.set_vertex_buffer(prim, np.zeros((n + 1, 4)))
    session.forget_mesh(mesh)
    assert prim._vaid is None


def test_ink_textures_clamp_and_no_mipmaps(session):
    from OpenGL.GL import GL_CLAMP_TO_EDGE, GL_LINEAR, GL_NEAREST

    rgb = np.zeros((8, 2, 3), np.uint8)
    for filt, gl in (("linear", GL_LINEAR), ("nearest", GL_NEAREST)):
        tex = session.make_texture(rgb, filt)
        p = session.texture_parameters(tex)
        assert p["min"] == gl and p["mag"] == gl  # no *_MIPMAP_* minification
        assert p["wrap_s"] == p["wrap_t"] == GL_CLAMP_TO_EDGE
        assert p["max_level"] == 0
        session.delete_texture(tex)


def test_context_creation_failure_is_a_backend_error(adapter, monkeypatch):
    """...and it leaves the renderers already open working (EGL's display is shared by the
    whole process: a half-made context must not terminate it under them)."""
    sphere = inkedu.data.load("sphere")
    live = inkedu.InkRenderer(40, 40)  # first: it chooses the backend before pyrender is imported
    before = live.render(sphere, mode="contour")
    import pyrender
    import pyrender.offscreen

    def boom(*a, **k):
        raise RuntimeError("no GL context (simulated)")

    # pyrender's OffscreenRenderer (egl, osmesa) and inkedu's own platforms (pyglet,
    # EGL after fork) both end in pyrender.Renderer
    monkeypatch.setattr(pyrender.offscreen, "Renderer", boom)
    monkeypatch.setattr(pyrender, "Renderer", boom)
    with pytest.raises(BackendError, match="simulated"):
        adapter.GLSession(16, 16)
    with pytest.raises(BackendError):
        inkedu.InkRenderer(16, 16)
    try:
        np.testing.assert_array_equal(live.render(sphere, mode="contour"), before)
    finally:
        live.close()


def test_a_failed_context_creation_leaves_other_contexts_working(adapter, monkeypatch):
    """pyrender's half-made OffscreenRenderer must not eglTerminate the display the others share."""
    import gc

    import pyrender
    import pyrender.offscreen

    a = adapter.GLSession(16, 16)
    scene, _ = _scene_with_box()
    ref, _ = a.render(scene, 0)

    def boom(*args, **kwargs):
        raise RuntimeError("no GL context (simulated)")

    with monkeypatch.context() as m:
        m.setattr(pyrender.offscreen, "Renderer", boom)
        m.setattr(pyrender, "Renderer", boom)
        with pytest.raises(BackendError, match="simulated"):
            adapter.GLSession(16, 16)
    gc.collect()
    out, _ = a.render(_scene_with_box()[0], 0)
    np.testing.assert_array_equal(ref, out)
    a.close()


def test_gl_failure_during_a_frame_is_a_backend_error(session, monkeypatch):
    from OpenGL.error import GLError

    scene, _ = _scene_with_box()

    def broken(*a, **k):
        raise GLError(err=1282, result=None, baseOperation="glDrawElements")

    monkeypatch.setattr(session.renderer, "render", broken)
    with pytest.raises(BackendError, match="rendering a frame"):
        session.render(scene, 0)


def test_shader_compile_failure_is_a_backend_error(session):
    with pytest.raises(BackendError, match="compile"):
        session.programs.ink_program("ink.vert", "ink.frag", {"MODE": "garbage(", "PASSES": 1})


def test_closing_one_context_leaves_another_working(adapter):
    a = adapter.GLSession(16, 16)
    b = adapter.GLSession(16, 16)
    a.render(_scene_with_box()[0], 0)
    scene, _ = _scene_with_box()
    ref, _ = b.render(scene, 0)
    a.close()
    out, _ = b.render(scene, 0)  # pyrender's eglTerminate would have killed this one
    np.testing.assert_array_equal(ref, out)
    b.close()
    b.close()  # idempotent
    with pytest.raises(BackendError, match="closed"):
        b.render(scene, 0)


def test_rendering_from_another_thread_works():
    """Jupyter may draw a widget from a comm-subshell thread, not the thread that
    created the renderer: the context must follow the caller (EGL_BAD_ACCESS otherwise)."""
    import threading

    mesh = inkedu.data.load("sphere")
    with inkedu.InkRenderer(64, 64) as r:
        first = r.render(mesh, mode="contour")
        out = {}

        def worker(key, az):
            try:
                out[key] = r.render(mesh, mode="contour", camera=inkedu.orbit(mesh, azimuth=az))
            except Exception as exc:  # pragma: no cover - reported below
                out[key] = exc

        threads = [threading.Thread(target=worker, args=(k, 10.0 * k)) for k in range(4)]
        for t in threads:
            t.start()
        for t in threads:
            t.join(60)
        for k in range(4):
            assert isinstance(out[k], np.ndarray), out[k]
            assert out[k].shape == (64, 64, 3) and out[k].min() < 50
        again = r.render(mesh, mode="contour")
        np.testing.assert_array_equal(first, again)


def test_context_is_released_after_each_call():
    mesh = inkedu.data.load("sphere")
    with inkedu.InkRenderer(32, 32) as r:
        r.render(mesh, mode="contour")
        session = r._gl
        assert session._bound_depth == 0
        assert session._lock.acquire(blocking=False)
        session._lock.release()
