"""The only module that touches pyrender's private attributes.

inkedu renders through one :class:`pyrender.OffscreenRenderer`, but needs five
things pyrender does not offer publicly.  Each is done here, in one place, and
tested in ``tests/test_pyrender_adapter.py``:

1. **Custom shaders** — pyrender asks its ``Renderer._program_cache`` for a
   program for each primitive.  :class:`InkProgramCache` replaces that cache:
   while an ink program is *active* it returns it for every request, otherwise
   it delegates to pyrender's own cache (so a plain pyrender render with the
   default shaders still works in the same context, e.g. for benchmarks).
2. **Single-sampled offscreen framebuffer** — pyrender forces 4× MSAA
   renderbuffers on offscreen rendering, which costs a lot on a software
   rasteriser (Mesa llvmpipe).  With ``antialias=False`` the framebuffer is
   single-sampled (no blit); with ``antialias=True`` pyrender's MSAA stays.
3. **Colour-only readback** — pyrender always reads the depth buffer back
   too; here depth is read only when asked.
4. **Extra vertex buffers** — a dynamic per-vertex buffer (attribute
   location :data:`PERVIEW_LOCATION`) added to a primitive's vertex array, for
   the NumPy per-view path that uploads ``n·v, k_r, D_w k_r, sc_test`` each
   frame.  Primitives are put into the GL context here (rather than lazily by
   pyrender) so the buffer can be attached.
5. **The post-pass target** — for the ink-wash styles the ink draw goes into
   an offscreen RGBA8 target (:class:`PostTarget`, ink grey + packed depth and
   normal) instead of pyrender's framebuffer: ``Renderer._main_fb_ms`` is
   swapped for the target's framebuffer during the draw (after
   ``_configure_main_framebuffer``), then the full-screen post pass draws the
   image into pyrender's own framebuffer before the readback
   (:func:`render_with_post`).

It also fixes one pyrender EGL flaw: ``EGLPlatform.delete_context`` calls
``eglTerminate`` on the display shared by every renderer in the process,
killing the others; here the display is terminated only when the last
context on it is gone, and the context is released before it is destroyed so
its memory is really freed (200 create/render/close cycles do not grow).

**pyglet** (macOS, Windows, a Linux desktop or ``xvfb-run``): the hidden
window is opened here with the context :data:`backend.PYGLET_CONTEXTS`
describes (forward-compatible core 4.1, else 3.3: the ink shaders are GLSL
3.30), not with pyrender's ``PygletPlatform`` request, and the context is
released per window system after each operation like EGL's and OSMesa's.

**fork()**: a GL context does not survive ``fork()`` — Mesa's llvmpipe
rasteriser threads stay behind in the parent and the child waits for them
forever in ``glReadPixels`` (``multiprocessing``'s default start method on
Linux).  A session used in a process other than the one that created it
raises :class:`inkedu.BackendError` (never touching GL, so never hanging).
A *new* session in a forked child works where it can: EGL opens a fresh
display (Mesa's surfaceless platform) when the parent's display was alive at
the fork; OSMesa (one process-wide screen) and pyglet (one X connection)
refuse with a BackendError that says to use the ``spawn`` start method.

Every GL failure is re-raised as :class:`inkedu.BackendError`.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import re
import sys
import threading
import types

import numpy as np

from ..errors import BackendError, InkeduError
from . import backend as _backend
from .backend import SHADER_DIR, ensure_backend
from .webgl import with_defines

__all__ = [
    "SHADER_DIR",
    "PERVIEW_LOCATION",
    "GLSession",
    "InkShaderProgram",
    "InkProgramCache",
    "gl_errors_as_backend_error",
]

#: Attribute location of the per-view buffer of the CPU path (pyrender uses
#: 0–5 for position, normal, tangent, texcoord_0, texcoord_1, color_0 and 6–9
#: for the instance matrix).
PERVIEW_LOCATION = 10

_egl_lock = threading.Lock()
_egl_display_users: dict[int, int] = {}  # EGL display -> live inkedu contexts on it
_inherited_egl_displays: set[int] = set()  # displays alive in the parent at fork time
_first_use_pid: dict[str, int] = {}  # backend -> the process that first opened a context

#: EGL_PLATFORM_SURFACELESS_MESA: a second EGL display (own llvmpipe screen).
_EGL_PLATFORM_SURFACELESS_MESA = 0x31DD

_SPAWN_ADVICE = (
    "start worker processes with multiprocessing.get_context('spawn') (or 'forkserver'), "
    "e.g. concurrent.futures.ProcessPoolExecutor(mp_context=multiprocessing.get_context('spawn')), "
    "or create renderers only inside the workers, never in the parent before it forks"
)


def _after_fork_in_child():
    """Bookkeeping for a forked child: the parent's EGL displays are unusable
    here, and locks held by other parent threads at fork time are never freed."""
    global _egl_lock
    _egl_lock = threading.Lock()
    _inherited_egl_displays.update(_egl_display_users)
    _egl_display_users.clear()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_after_fork_in_child)


def _display_key(display) -> int:
    if isinstance(display, int):
        return display
    return ctypes.cast(display, ctypes.c_void_p).value or 0


class gl_errors_as_backend_error:
    """Context manager: any non-inkedu exception inside becomes a BackendError."""

    def __init__(self, what: str):
        self.what = what

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        if exc is None or isinstance(exc, InkeduError) or not isinstance(exc, Exception):
            return False
        raise BackendError(f"OpenGL failed while {self.what}: {type(exc).__name__}: {exc}") from exc


def _gl():
    import OpenGL.GL as GL  # noqa: N811 (imported after ensure_backend)

    return GL


class InkShaderProgram:
    """A compiled GLSL program from ``shaders/`` with ``#define`` lines.

    Duck-types pyrender's ``ShaderProgram`` (``_add_to_context``,
    ``_in_context``, ``_bind``, ``_unbind``, ``set_uniform``, ``delete``) so
    pyrender's forward pass can bind it and set its camera uniforms.
    Uniform locations are cached; unknown uniform names are ignored (pyrender
    sets material uniforms the ink shader does not have).

    Parameters
    ----------
    vertex, fragment : str
        File names in :data:`SHADER_DIR`.
    defines : dict
        ``{NAME: value}``; inserted as ``#define NAME value`` after ``#version``.
    """

    def __init__(self, vertex: str, fragment: str, defines: dict | None = None):
        self.vertex = vertex
        self.fragment = fragment
        self.defines = dict(defines or {})
        self._program_id = None
        self._vao_id = None
        self._locations: dict[str, int] = {}

    def source(self, name: str) -> str:
        text = (SHADER_DIR / name).read_text()
        if not text.startswith("#version"):
            raise BackendError(f"shader {name} must start with a #version line")
        return with_defines(text, self.defines)

    def _add_to_context(self):
        GL = _gl()
        from OpenGL.GL import shaders as glsh

        if self._program_id is not None:
            return
        try:
            vs = glsh.compileShader(self.source(self.vertex), GL.GL_VERTEX_SHADER)
            fs = glsh.compileShader(self.source(self.fragment), GL.GL_FRAGMENT_SHADER)
            self._vao_id = GL.glGenVertexArrays(1)
            GL.glBindVertexArray(self._vao_id)
            self._program_id = glsh.compileProgram(vs, fs)
            GL.glBindVertexArray(0)
            GL.glDeleteShader(vs)
            GL.glDeleteShader(fs)
        except InkeduError:
            raise
        except Exception as exc:
            raise BackendError(
                f"the ink shaders {self.vertex}/{self.fragment} (defines {self.defines}) "
                f"failed to compile or link: {exc}"
            ) from exc
        self._locations = {}

    def _in_context(self) -> bool:
        return self._program_id is not None

    def _bind(self):
        if self._program_id is None:
            raise BackendError("ink shader program used before it was compiled")
        _gl().glUseProgram(self._program_id)

    def _unbind(self):
        _gl().glUseProgram(0)

    # public names for inkedu's own code; the underscored ones are the protocol
    # pyrender's forward pass calls
    def bind(self):
        """Use this program for the following draws."""
        self._bind()

    def unbind(self):
        """Stop using any program."""
        self._unbind()

    def delete(self):
        if self._program_id is not None:
            GL = _gl()
            GL.glDeleteProgram(self._program_id)
            if self._vao_id is not None:
                GL.glDeleteVertexArrays(1, [self._vao_id])
        self._program_id = None
        self._vao_id = None
        self._locations = {}

    def location(self, name: str) -> int:
        loc = self._locations.get(name)
        if loc is None:
            loc = int(_gl().glGetUniformLocation(self._program_id, name))
            self._locations[name] = loc
        return loc

    def set_uniform(self, name, value):
        """Set a uniform (float, int, bool, (n,) or (4, 4) array); unknown names are ignored."""
        loc = self.location(name)
        if loc < 0:
            return
        GL = _gl()
        if isinstance(value, (bool, np.bool_)):
            GL.glUniform1i(loc, int(value))
        elif isinstance(value, (int, np.integer)):
            GL.glUniform1i(loc, int(value))
        elif isinstance(value, (float, np.floating)):
            GL.glUniform1f(loc, float(value))
        else:
            a = np.asarray(value, dtype=np.float32)
            if a.shape == (4, 4):
                GL.glUniformMatrix4fv(loc, 1, GL.GL_TRUE, np.ascontiguousarray(a))
            elif a.shape == (3, 3):
                GL.glUniformMatrix3fv(loc, 1, GL.GL_TRUE, np.ascontiguousarray(a))
            elif a.ndim == 1 and 1 <= a.size <= 4:
                fn = (GL.glUniform1fv, GL.glUniform2fv, GL.glUniform3fv, GL.glUniform4fv)[a.size - 1]
                fn(loc, 1, a)
            else:
                raise BackendError(f"cannot set uniform {name} from shape {a.shape}")


class InkProgramCache:
    """Stands in for pyrender's ``ShaderProgramCache``.

    ``active`` (an :class:`InkShaderProgram` or None): while set, every
    ``get_program`` call returns it; otherwise pyrender's original cache
    answers (default shaders).  Ink programs are kept by (vertex, fragment,
    defines) and compiled once per context.
    """

    def __init__(self, original):
        self.original = original
        self.active = None
        self._programs: dict[tuple, InkShaderProgram] = {}

    def ink_program(self, vertex: str, fragment: str, defines: dict) -> InkShaderProgram:
        key = (vertex, fragment, tuple(sorted(defines.items())))
        prog = self._programs.get(key)
        if prog is None:
            prog = InkShaderProgram(vertex, fragment, defines)
            self._programs[key] = prog
        if not prog._in_context():
            prog._add_to_context()
        return prog

    @property
    def n_programs(self) -> int:
        return len(self._programs)

    def get_program(self, vertex_shader, fragment_shader, geometry_shader=None, defines=None):
        if self.active is not None:
            return self.active
        return self.original.get_program(vertex_shader, fragment_shader, geometry_shader, defines)

    def clear(self):
        for p in self._programs.values():
            p.delete()
        self._programs = {}
        self.original.clear()


def _patch_egl_platform(platform):
    """Make ``delete_context`` release then destroy the context, and terminate the
    (process-wide) display only when no other inkedu context uses it."""
    display = getattr(platform, "_egl_display", None)
    if display is None:
        return
    key = _display_key(display)
    with _egl_lock:
        _egl_display_users[key] = _egl_display_users.get(key, 0) + 1

    def delete_context(self):
        from OpenGL.EGL import EGL_NO_CONTEXT, EGL_NO_SURFACE, eglDestroyContext, eglMakeCurrent, eglTerminate

        if self._egl_display is None:
            return
        if self._egl_context is not None:
            eglMakeCurrent(self._egl_display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT)
            eglDestroyContext(self._egl_display, self._egl_context)
            self._egl_context = None
        with _egl_lock:
            left = _egl_display_users.get(key, 1) - 1
            if left <= 0:
                _egl_display_users.pop(key, None)
            else:
                _egl_display_users[key] = left
        if left <= 0:
            eglTerminate(self._egl_display)
        self._egl_display = None

    platform.delete_context = types.MethodType(delete_context, platform)


def _refuse_inherited_backend(name: str):
    """Raise when this process is a fork of one that already opened ``name``'s
    process-wide GL state (OSMesa's screen, pyglet's X connection)."""
    pid = _first_use_pid.get(name)
    if pid is not None and pid != os.getpid():
        raise BackendError(
            f"this process ({os.getpid()}) was forked from process {pid}, which had already "
            f"opened {name} OpenGL; {name} cannot open a new context after fork() (rendering "
            f"would hang). {_SPAWN_ADVICE[0].upper()}{_SPAWN_ADVICE[1:]}."
        )


def _offscreen_renderer(width: int, height: int, platform):
    """A pyrender ``OffscreenRenderer`` around ``platform`` (what its ``_create``
    does, with a platform inkedu chose instead of the one it would pick)."""
    import pyrender

    osr = object.__new__(pyrender.OffscreenRenderer)
    osr.viewport_width, osr.viewport_height, osr.point_size = width, height, 1.0
    osr._platform, osr._renderer = platform, None
    platform.init_context()
    try:
        platform.make_current()
        osr._renderer = pyrender.Renderer(width, height)
    except BaseException:
        osr._platform = None
        _discard_platform(platform, "egl" if hasattr(platform, "_egl_display") else "")
        raise
    return osr


def _discard_platform(platform, backend: str):
    """Free a platform whose renderer could not be made, without pyrender's ``eglTerminate``
    of the display other contexts of this process still use."""
    try:
        if backend == "egl" and getattr(platform, "_egl_display", None) is not None:
            _patch_egl_platform(platform)
        platform.delete_context()
    except Exception:
        pass  # the creation error is the one to report


class _SurfacelessEGLDevice:
    """Stands in for pyrender's ``EGLDevice``: Mesa's surfaceless EGL display,
    a second display with its own screen (and rasteriser threads)."""

    name = "surfaceless"

    def get_display(self):
        from OpenGL.EGL import EGL_DEFAULT_DISPLAY
        from pyrender.platforms import egl as pegl

        if pegl._eglGetPlatformDisplayEXT is None:
            raise BackendError("EGL has no eglGetPlatformDisplayEXT")
        return pegl._eglGetPlatformDisplayEXT(_EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, None)


def _egl_platform_for_this_process(width: int, height: int):
    """None (pyrender's default EGL device will do), or an EGL platform on a
    display this process can use when the default one was inherited through
    fork() alive."""
    if not _inherited_egl_displays:
        return None
    from pyrender.platforms import egl as pegl

    device = pegl.get_device_by_index(int(os.environ.get("EGL_DEVICE_ID", "0")))
    if _display_key(device.get_display()) not in _inherited_egl_displays:
        return None
    fresh = _SurfacelessEGLDevice()
    display = fresh.get_display()
    if not _display_key(display) or _display_key(display) in _inherited_egl_displays:
        raise BackendError(
            f"this process ({os.getpid()}) was forked while its parent held EGL contexts, and "
            "EGL offers no second display here to open a fresh one (rendering on the inherited "
            f"one would hang). {_SPAWN_ADVICE[0].upper()}{_SPAWN_ADVICE[1:]}."
        )
    return pegl.EGLPlatform(width, height, device=fresh)


def _pyglet_platform(width: int, height: int):
    """pyrender's ``PygletPlatform`` asking for the core context the ink shaders need."""
    from pyrender.platforms.pyglet_platform import PygletPlatform

    class InkPygletPlatform(PygletPlatform):
        def init_context(self):
            if sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
                raise BackendError("pyglet needs an X display and DISPLAY is not set; "
                                   "run under xvfb-run -a, or use egl/osmesa")
            import pyglet

            pyglet.options["shadow_window"] = False
            if sys.platform.startswith(("linux", "freebsd", "openbsd", "netbsd")):
                from pyglet.libs.x11 import xlib

                xlib.XInitThreads()  # the context is used from Jupyter's comm threads too
            import pyglet.gl as gl
            import pyglet.window

            errors = []
            self._window = None
            for major, minor in _backend.PYGLET_CONTEXTS:
                try:
                    config = gl.Config(major_version=major, minor_version=minor, **_backend.PYGLET_CONFIG)
                    self._window = pyglet.window.Window(config=config, visible=False, resizable=False,
                                                        width=1, height=1)
                    break
                except Exception as exc:  # NoSuchConfigException, ContextException
                    errors.append(f"{major}.{minor}: {type(exc).__name__}: {exc}")
            if self._window is None:
                glsl = _backend.required_glsl()
                need = f"{glsl[0]}.{glsl[1]:02d}"
                raise BackendError(
                    "pyglet could not open an OpenGL core context of version "
                    + " or ".join(f"{c[0]}.{c[1]}" for c in _backend.PYGLET_CONTEXTS)
                    + f" (the ink shaders need GLSL {need}): " + "; ".join(errors)
                    + ". " + _backend.install_hint(("pyglet",))
                )

    return InkPygletPlatform(width, height)


def _release_pyglet(platform):
    """Make the pyglet window's context current nowhere (per window system)."""
    window = getattr(platform, "_window", None)
    if window is None:
        return
    import pyglet.gl as gl

    if sys.platform == "darwin":
        from pyglet.libs.darwin import cocoapy

        cocoapy.ObjCClass("NSOpenGLContext").clearCurrentContext()
    elif sys.platform.startswith(("win32", "cygwin")):
        from pyglet.gl import wgl

        wgl.wglMakeCurrent(None, None)
    else:
        from pyglet.gl import glx

        glx.glXMakeContextCurrent(window.context.x_display, 0, 0, None)
    # pyglet skips wglMakeCurrent when it thinks the context is still current
    gl.current_context = None


def _no_gl_call(*args, **kwargs):
    """Stands in for pyrender's delete methods on a context inherited through fork()."""


def _version_tuple(text: str) -> tuple[int, int]:
    m = re.match(r"\s*(?:OpenGL ES GLSL ES |OpenGL )?(\d+)\.(\d+)", text or "")
    return (int(m.group(1)), int(m.group(2)[:2].ljust(2, "0"))) if m else (0, 0)


class GLSession:
    """One pyrender offscreen context, patched for ink rendering.

    Parameters
    ----------
    width, height : int
        Viewport size in pixels.
    antialias : bool
        Keep pyrender's 4× MSAA framebuffer (True) or render single-sampled.

    Attributes
    ----------
    renderer : pyrender.Renderer
        The inner renderer (its program cache is an :class:`InkProgramCache`).
    programs : InkProgramCache
    backend : str
        ``"egl"``, ``"osmesa"`` or ``"pyglet"``.

    Raises
    ------
    BackendError
        No backend works, the context is older than GLSL 3.30, or this
        process is a fork of one whose GL state cannot be reopened here.
    """

    def __init__(self, width: int, height: int, antialias: bool = False):
        self.backend = ensure_backend()
        self.width, self.height = int(width), int(height)
        self.antialias = bool(antialias)
        self._want_depth = False
        self._closed = True
        self._osr = None
        self._pid = os.getpid()
        self._lock = threading.RLock()
        self._bound_depth = 0
        try:
            self._osr = self._open_context()
        except InkeduError:
            raise
        except Exception as exc:
            raise BackendError(
                f"cannot create a {self.backend} OpenGL context of {self.width}x{self.height}: "
                f"{type(exc).__name__}: {exc}"
            ) from exc
        self._closed = False
        if self.backend == "egl":
            _patch_egl_platform(self._osr._platform)
        self.renderer = self._osr._renderer
        self.programs = InkProgramCache(self.renderer._program_cache)
        self.renderer._program_cache = self.programs
        self.renderer._configure_main_framebuffer = types.MethodType(_configure_main_framebuffer, self.renderer)
        self.renderer._read_main_framebuffer = types.MethodType(_read_main_framebuffer, self.renderer)
        self.renderer._ink_antialias = self.antialias
        self.renderer._ink_want_depth = False
        self.renderer._ink_post_draw = None
        self._buffers: dict[int, tuple[int, int]] = {}  # id(primitive) -> (buffer id, size)
        try:
            self._check_glsl()
        except BaseException:
            self.close()
            raise
        self.release()  # the creating thread does not keep the context

    def _open_context(self):
        import pyrender

        if self.backend in ("osmesa", "pyglet"):
            _refuse_inherited_backend(self.backend)
            _first_use_pid.setdefault(self.backend, os.getpid())
        if self.backend == "pyglet":
            return _offscreen_renderer(self.width, self.height, _pyglet_platform(self.width, self.height))
        if self.backend == "egl":
            platform = _egl_platform_for_this_process(self.width, self.height)
            if platform is not None:
                return _offscreen_renderer(self.width, self.height, platform)
        osr = object.__new__(pyrender.OffscreenRenderer)
        try:
            osr.__init__(self.width, self.height)
        except BaseException:
            # pyrender's half-made renderer would eglTerminate the display every context of
            # this process shares when it is collected: release its context the safe way now
            platform, osr._platform = getattr(osr, "_platform", None), None
            if platform is not None:
                _discard_platform(platform, self.backend)
            raise
        return osr

    def _check_glsl(self):
        need = _backend.required_glsl()
        info = self.gl_info()
        if _version_tuple(info["glsl"]) < need:
            raise BackendError(
                f"the {self.backend} OpenGL context ({info['renderer']}, OpenGL {info['version']}) "
                f"offers GLSL {info['glsl']}, but the ink shaders need GLSL {need[0]}.{need[1]:02d} "
                f"(an OpenGL {need[0]}.{need[1] // 10} core context). "
                + _backend.install_hint((self.backend,))
            )

    # ------------------------------------------------------------------ fork
    @property
    def forked(self) -> bool:
        """True in a process forked from the one that created this session."""
        return os.getpid() != self._pid

    def _refuse_if_forked(self):
        if self.forked:
            again = ("Create a new InkRenderer in this process (EGL opens a fresh display), or: "
                     if self.backend == "egl" else "")
            raise BackendError(
                f"this renderer's OpenGL context was created in process {self._pid}, and this "
                f"process ({os.getpid()}) is a fork of it: a GL context cannot be used after "
                f"fork() (it would hang). {again}{_SPAWN_ADVICE[0].upper()}{_SPAWN_ADVICE[1:]}."
            )

    # ------------------------------------------------------------------ context
    @contextlib.contextmanager
    def bound(self):
        """Hold the context on the calling thread for one operation, then release it.

        A GL context is current in at most one thread at a time (EGL refuses a
        second with ``EGL_BAD_ACCESS``).  Jupyter may call a widget's draw
        from another thread than the one that ran the cells (ipykernel's
        comm subshells), so every public operation of :class:`InkRenderer`
        runs inside ``bound()``: a lock serialises threads, the context is
        made current on entry and released on exit.  Nested use is cheap.
        In a forked child it raises :class:`BackendError` before taking the
        lock (another parent thread may have held it at the fork).
        """
        self._refuse_if_forked()
        with self._lock:
            self._bound_depth += 1
            try:
                if self._bound_depth == 1:
                    self.make_current()
                yield self
            finally:
                self._bound_depth -= 1
                if self._bound_depth == 0 and not self._closed:
                    self.release()

    def release(self):
        """Make the context not current on the calling thread (pyrender's
        ``make_uncurrent`` does nothing for EGL and OSMesa, so it is done here
        per platform)."""
        platform = self._osr._platform if self._osr is not None else None
        if platform is None or self.forked:
            return
        with gl_errors_as_backend_error("releasing the context"):
            if self.backend == "egl" and getattr(platform, "_egl_display", None) is not None:
                from OpenGL.EGL import EGL_NO_CONTEXT, EGL_NO_SURFACE, eglMakeCurrent

                eglMakeCurrent(platform._egl_display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT)
            elif self.backend == "osmesa":
                from OpenGL import GL
                from OpenGL.osmesa import OSMesaMakeCurrent

                OSMesaMakeCurrent(None, None, GL.GL_UNSIGNED_BYTE, 0, 0)
            elif self.backend == "pyglet":
                _release_pyglet(platform)

    @property
    def closed(self) -> bool:
        return self._closed

    def make_current(self):
        if self._closed:
            raise BackendError("this renderer is closed; create a new InkRenderer")
        self._refuse_if_forked()
        with gl_errors_as_backend_error("making the context current"):
            self._osr._platform.make_current()

    @property
    def gl_renderer_name(self) -> str:
        return self.gl_info()["renderer"]

    def gl_info(self) -> dict:
        """``{"backend", "vendor", "renderer", "version", "glsl"}`` of this context (strings)."""
        with self.bound():
            GL = _gl()

            def text(name):
                raw = GL.glGetString(name)
                return raw.decode("ascii", "replace") if raw else "?"

            return {
                "backend": self.backend,
                "vendor": text(GL.GL_VENDOR),
                "renderer": text(GL.GL_RENDERER),
                "version": text(GL.GL_VERSION),
                "glsl": text(GL.GL_SHADING_LANGUAGE_VERSION),
            }

    @property
    def samples(self) -> int:
        """Samples per pixel of the framebuffer drawn into (0 = single-sampled)."""
        with self.bound():
            GL = _gl()
            r = self.renderer
            if r._main_fb_ms is None:
                r._configure_main_framebuffer()
            GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, r._main_fb_ms)
            return int(GL.glGetIntegerv(GL.GL_SAMPLES))

    def close(self):
        """Free every GL resource and the context (idempotent).

        In a forked child nothing is freed (that would hang or reach the
        parent's resources): the session just forgets them.
        """
        if self._closed:
            return
        if self.forked:
            self._abandon()
            return
        with self._lock:
            self._close_locked()

    def _abandon(self):
        """Forget the context without a GL call: pyrender's ``__del__`` methods
        (platform: destroy the context; renderer: delete its GL objects) would
        otherwise run them when the child collects the objects, and hang."""
        self._closed = True
        osr = self._osr
        if osr is not None:
            if osr._platform is not None:
                osr._platform.delete_context = _no_gl_call
            if osr._renderer is not None:
                osr._renderer.delete = _no_gl_call
            osr._renderer = None
            osr._platform = None
        self._osr = None
        self.renderer = None
        self._buffers = {}

    def _close_locked(self):
        if self._closed:
            return
        self._closed = True
        try:
            self._osr._platform.make_current()
            self.renderer.delete()
        except Exception:
            pass
        try:
            self._osr._platform.delete_context()
        except Exception:
            pass
        self._osr._renderer = None
        self._osr._platform = None
        self._osr = None
        self.renderer = None
        self._buffers = {}

    # ------------------------------------------------------------------ meshes
    def ensure_in_context(self, mesh):
        """Upload a pyrender Mesh's primitives now (pyrender would do it lazily)."""
        self.make_current()
        with gl_errors_as_backend_error("uploading vertex attributes"):
            for p in mesh.primitives:
                if p._vaid is None:
                    p._add_to_context()
            self.renderer._meshes.add(mesh)

    def forget_mesh(self, mesh):
        """Delete a pyrender Mesh's GL buffers now."""
        if self._closed:
            return
        self.make_current()
        with gl_errors_as_backend_error("deleting vertex buffers"):
            for p in mesh.primitives:
                self._buffers.pop(id(p), None)
                if p._vaid is not None:
                    p.delete()
            self.renderer._meshes.discard(mesh)

    @staticmethod
    def primitive_buffers(primitive) -> list:
        """The GL buffer names of a primitive (vertex data, instance matrices, indices…)."""
        return list(primitive._buffers)

    def set_vertex_buffer(self, primitive, data: np.ndarray, location: int = PERVIEW_LOCATION):
        """Attach (first call) or refill a float32 (n, k) per-vertex buffer at ``location``."""
        GL = _gl()
        data = np.ascontiguousarray(data, dtype=np.float32)
        if data.ndim != 2 or data.shape[0] != len(primitive.positions) or not 1 <= data.shape[1] <= 4:
            raise BackendError(f"per-vertex buffer must be (n, 1..4), got {data.shape}")
        self.make_current()
        with gl_errors_as_backend_error("uploading a per-vertex buffer"):
            entry = self._buffers.get(id(primitive))
            if entry is None:
                if primitive._vaid is None:
                    primitive._add_to_context()
                buf = int(GL.glGenBuffers(1))
                primitive._buffers.append(buf)  # deleted with the primitive
                GL.glBindVertexArray(primitive._vaid)
                GL.glBindBuffer(GL.GL_ARRAY_BUFFER, buf)
                GL.glBufferData(GL.GL_ARRAY_BUFFER, data.nbytes, data, GL.GL_STREAM_DRAW)
                GL.glVertexAttribPointer(location, data.shape[1], GL.GL_FLOAT, GL.GL_FALSE, 0, ctypes.c_void_p(0))
                GL.glEnableVertexAttribArray(location)
                GL.glBindVertexArray(0)
                GL.glBindBuffer(GL.GL_ARRAY_BUFFER, 0)
                self._buffers[id(primitive)] = (buf, data.nbytes)
            else:
                buf, size = entry
                GL.glBindBuffer(GL.GL_ARRAY_BUFFER, buf)
                if size != data.nbytes:
                    raise BackendError("per-vertex buffer changed size; re-upload the mesh")
                GL.glBufferSubData(GL.GL_ARRAY_BUFFER, 0, data.nbytes, data)
                GL.glBindBuffer(GL.GL_ARRAY_BUFFER, 0)

    def read_vertex_buffer(self, primitive) -> np.ndarray:
        """Read the per-vertex buffer back (for tests)."""
        GL = _gl()
        buf, size = self._buffers[id(primitive)]
        self.make_current()
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, buf)
        raw = GL.glGetBufferSubData(GL.GL_ARRAY_BUFFER, 0, size)
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, 0)
        return np.frombuffer(bytes(raw), dtype=np.float32)

    # ------------------------------------------------------------------ textures
    def make_texture(self, rgb: np.ndarray, filter: str) -> int:
        """A 2D RGB8 texture, row 0 = v 0; clamp-to-edge, no mipmaps, ``filter`` both ways."""
        GL = _gl()
        rgb = np.ascontiguousarray(rgb, dtype=np.uint8)
        if rgb.ndim != 3 or rgb.shape[2] != 3:
            raise BackendError(f"texture must be (h, w, 3) uint8, got {rgb.shape}")
        f = {"linear": GL.GL_LINEAR, "nearest": GL.GL_NEAREST}[filter]
        self.make_current()
        with gl_errors_as_backend_error("creating an ink texture"):
            tex = int(GL.glGenTextures(1))
            GL.glBindTexture(GL.GL_TEXTURE_2D, tex)
            GL.glPixelStorei(GL.GL_UNPACK_ALIGNMENT, 1)
            GL.glTexImage2D(GL.GL_TEXTURE_2D, 0, GL.GL_RGB8, rgb.shape[1], rgb.shape[0], 0,
                            GL.GL_RGB, GL.GL_UNSIGNED_BYTE, rgb)
            GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_MIN_FILTER, f)
            GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_MAG_FILTER, f)
            GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_WRAP_S, GL.GL_CLAMP_TO_EDGE)
            GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_WRAP_T, GL.GL_CLAMP_TO_EDGE)
            GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_BASE_LEVEL, 0)
            GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_MAX_LEVEL, 0)
            GL.glBindTexture(GL.GL_TEXTURE_2D, 0)
        return tex

    def texture_parameters(self, tex: int) -> dict:
        """min/mag filter, wrap and max level of a texture (for tests)."""
        GL = _gl()
        self.make_current()
        GL.glBindTexture(GL.GL_TEXTURE_2D, tex)
        out = {
            "min": int(GL.glGetTexParameteriv(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_MIN_FILTER)),
            "mag": int(GL.glGetTexParameteriv(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_MAG_FILTER)),
            "wrap_s": int(GL.glGetTexParameteriv(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_WRAP_S)),
            "wrap_t": int(GL.glGetTexParameteriv(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_WRAP_T)),
            "max_level": int(GL.glGetTexParameteriv(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_MAX_LEVEL)),
        }
        GL.glBindTexture(GL.GL_TEXTURE_2D, 0)
        return out

    def bind_texture(self, unit: int, tex: int):
        GL = _gl()
        GL.glActiveTexture(GL.GL_TEXTURE0 + int(unit))
        GL.glBindTexture(GL.GL_TEXTURE_2D, int(tex))
        GL.glActiveTexture(GL.GL_TEXTURE0)

    def delete_texture(self, tex: int):
        if self._closed:
            return
        self.make_current()
        with gl_errors_as_backend_error("deleting a texture"):
            _gl().glDeleteTextures([int(tex)])

    # ------------------------------------------------------------------ frames
    def render(self, scene, flags: int, program=None, depth: bool = False, post_draw=None):
        """Draw ``scene`` with ``program`` (None: pyrender's own shaders).

        ``post_draw``, if given, is called with no arguments after pyrender's
        forward pass and before the readback, with the frame's framebuffer
        still bound: extra GL draws (the outline pass) go there.

        Returns
        -------
        color : (h, w, 3) uint8
        depth : (h, w) float32 linear depth (0 = background), or None
        """
        from pyrender.constants import RenderFlags

        self.make_current()
        r = self.renderer
        r.viewport_width, r.viewport_height = self.width, self.height
        r._ink_want_depth = bool(depth)
        r._ink_post_draw = post_draw
        self.programs.active = program
        try:
            with gl_errors_as_backend_error("rendering a frame"):
                out = r.render(scene, flags | RenderFlags.OFFSCREEN)
        finally:
            self.programs.active = None
            r._ink_post_draw = None
        return out

    def finish(self):
        _gl().glFinish()

    def draw_back_faces(self, primitive, program):
        """Draw a primitive's back faces only (front faces culled) with ``program``.

        For the outline pass; call it from a ``post_draw`` callback.
        """
        GL = _gl()
        program._bind()
        GL.glBindVertexArray(primitive._vaid)
        GL.glEnable(GL.GL_DEPTH_TEST)
        GL.glDepthFunc(GL.GL_LESS)
        GL.glDisable(GL.GL_BLEND)
        GL.glEnable(GL.GL_CULL_FACE)
        GL.glCullFace(GL.GL_FRONT)
        try:
            GL.glDrawElementsInstanced(GL.GL_TRIANGLES, primitive.indices.size, GL.GL_UNSIGNED_INT,
                                       ctypes.c_void_p(0), 1)
        finally:
            GL.glCullFace(GL.GL_BACK)
            GL.glBindVertexArray(0)
            program._unbind()


# ---------------------------------------------------------------------- patched methods
# These replace two methods of one pyrender.Renderer instance (bound with MethodType).

def _configure_main_framebuffer(self):
    GL = _gl()
    dims = (self.viewport_width, self.viewport_height)
    if self._main_fb is not None and self._main_fb_dims != dims:
        self._delete_main_framebuffer()
    if self._main_fb is not None:
        return
    w, h = dims
    cb, db = GL.glGenRenderbuffers(2)
    GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, cb)
    GL.glRenderbufferStorage(GL.GL_RENDERBUFFER, GL.GL_RGBA8, w, h)
    GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, db)
    GL.glRenderbufferStorage(GL.GL_RENDERBUFFER, GL.GL_DEPTH_COMPONENT24, w, h)
    fb = GL.glGenFramebuffers(1)
    GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, fb)
    GL.glFramebufferRenderbuffer(GL.GL_DRAW_FRAMEBUFFER, GL.GL_COLOR_ATTACHMENT0, GL.GL_RENDERBUFFER, cb)
    GL.glFramebufferRenderbuffer(GL.GL_DRAW_FRAMEBUFFER, GL.GL_DEPTH_ATTACHMENT, GL.GL_RENDERBUFFER, db)
    self._main_fb, self._main_cb, self._main_db = fb, cb, db
    if self._ink_antialias:
        cbm, dbm = GL.glGenRenderbuffers(2)
        GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, cbm)
        GL.glRenderbufferStorageMultisample(GL.GL_RENDERBUFFER, 4, GL.GL_RGBA8, w, h)
        GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, dbm)
        GL.glRenderbufferStorageMultisample(GL.GL_RENDERBUFFER, 4, GL.GL_DEPTH_COMPONENT24, w, h)
        fbm = GL.glGenFramebuffers(1)
        GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, fbm)
        GL.glFramebufferRenderbuffer(GL.GL_DRAW_FRAMEBUFFER, GL.GL_COLOR_ATTACHMENT0, GL.GL_RENDERBUFFER, cbm)
        GL.glFramebufferRenderbuffer(GL.GL_DRAW_FRAMEBUFFER, GL.GL_DEPTH_ATTACHMENT, GL.GL_RENDERBUFFER, dbm)
        self._main_fb_ms, self._main_cb_ms, self._main_db_ms = fbm, cbm, dbm
    else:  # draw straight into the single-sampled buffers
        self._main_fb_ms, self._main_cb_ms, self._main_db_ms = fb, cb, db
    status = GL.glCheckFramebufferStatus(GL.GL_DRAW_FRAMEBUFFER)
    if status != GL.GL_FRAMEBUFFER_COMPLETE:
        raise BackendError(f"offscreen framebuffer incomplete (status {status:#x})")
    self._main_fb_dims = dims


def _read_main_framebuffer(self, scene, flags):
    GL = _gl()
    w, h = self._main_fb_dims
    want_depth = self._ink_want_depth
    post = getattr(self, "_ink_post_draw", None)
    if post is not None:
        post()
    if self._main_fb_ms != self._main_fb:
        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, self._main_fb_ms)
        GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, self._main_fb)
        GL.glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL.GL_COLOR_BUFFER_BIT, GL.GL_LINEAR)
        if want_depth:
            GL.glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL.GL_DEPTH_BUFFER_BIT, GL.GL_NEAREST)
    GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, self._main_fb)
    GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
    buf = np.empty((h, w, 3), dtype=np.uint8)  # RGB + a row flip is the cheapest readback
    GL.glReadPixels(0, 0, w, h, GL.GL_RGB, GL.GL_UNSIGNED_BYTE, buf)
    color = np.ascontiguousarray(buf[::-1])
    depth = None
    if want_depth:
        d = np.empty((h, w), dtype=np.float32)
        GL.glReadPixels(0, 0, w, h, GL.GL_DEPTH_COMPONENT, GL.GL_FLOAT, d)
        d = d[::-1].copy()
        bg = d >= 1.0
        zn = scene.main_camera_node.camera.znear
        zf = scene.main_camera_node.camera.zfar
        ndc = 2.0 * d - 1.0
        with np.errstate(divide="ignore", invalid="ignore"):
            if zf is None:  # infinite far plane
                lin = 2.0 * zn / (1.0 - ndc)
            else:
                lin = (2.0 * zn * zf) / (zf + zn - ndc * (zf - zn))
        lin[bg] = 0.0
        depth = lin.astype(np.float32)
    return color, depth


# ---------------------------------------------------------------------- the post pass (ink wash)
# A separate block: the offscreen target the ink draw renders into when a style has a
# post pass, and the frame that draws it (ink draw -> target, then the post pass's
# full-screen triangle -> pyrender's main framebuffer, then pyrender's readback).

def _texture_2d(GL, internal, fmt, typ, width, height) -> int:
    tex = int(GL.glGenTextures(1))
    GL.glBindTexture(GL.GL_TEXTURE_2D, tex)
    GL.glTexImage2D(GL.GL_TEXTURE_2D, 0, internal, width, height, 0, fmt, typ, None)
    for pname, val in ((GL.GL_TEXTURE_MIN_FILTER, GL.GL_NEAREST), (GL.GL_TEXTURE_MAG_FILTER, GL.GL_NEAREST),
                       (GL.GL_TEXTURE_WRAP_S, GL.GL_CLAMP_TO_EDGE), (GL.GL_TEXTURE_WRAP_T, GL.GL_CLAMP_TO_EDGE),
                       (GL.GL_TEXTURE_BASE_LEVEL, 0), (GL.GL_TEXTURE_MAX_LEVEL, 0)):
        GL.glTexParameteri(GL.GL_TEXTURE_2D, pname, val)
    GL.glBindTexture(GL.GL_TEXTURE_2D, 0)
    return tex


class PostTarget:
    """The ink draw's offscreen framebuffer when a post pass follows, and a cached paper image.

    ``ink`` (RGBA8: the packed ink buffer of ``ink.frag``) and ``depth``
    (DEPTH_COMPONENT24) textures of the viewport's size, ``GL_NEAREST``,
    clamped; and ``paper`` (RGBA8), the post pass's output on blank paper, kept
    while the paper's colour, light and seed stay the same (the post pass then
    only draws around the object).  The ink draw is single-sampled even on an
    antialiased renderer (the post pass's filters soften the edges; a
    multisampled buffer would average packed bytes).  Create and use it with
    the context current; :meth:`delete` frees it.
    """

    def __init__(self):
        self.fbo = None
        self.paper_fbo = None
        self.vao = None
        self.paper_key = None
        self.textures: dict[str, int] = {}
        self.dims = (None, None)

    def ensure(self, width: int, height: int):
        """Make (or remake, on a size change) the framebuffers."""
        if self.fbo is not None and self.dims == (width, height):
            return
        self.delete()
        GL = _gl()
        with gl_errors_as_backend_error("creating the post pass's framebuffer"):
            self.textures = {
                "ink": _texture_2d(GL, GL.GL_RGBA8, GL.GL_RGBA, GL.GL_UNSIGNED_BYTE, width, height),
                "depth": _texture_2d(GL, GL.GL_DEPTH_COMPONENT24, GL.GL_DEPTH_COMPONENT, GL.GL_UNSIGNED_INT,
                                     width, height),
                "paper": _texture_2d(GL, GL.GL_RGBA8, GL.GL_RGBA, GL.GL_UNSIGNED_BYTE, width, height),
            }
            self.fbo = int(GL.glGenFramebuffers(1))
            GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, self.fbo)
            GL.glFramebufferTexture2D(GL.GL_DRAW_FRAMEBUFFER, GL.GL_COLOR_ATTACHMENT0, GL.GL_TEXTURE_2D,
                                      self.textures["ink"], 0)
            GL.glFramebufferTexture2D(GL.GL_DRAW_FRAMEBUFFER, GL.GL_DEPTH_ATTACHMENT, GL.GL_TEXTURE_2D,
                                      self.textures["depth"], 0)
            ok = GL.glCheckFramebufferStatus(GL.GL_DRAW_FRAMEBUFFER) == GL.GL_FRAMEBUFFER_COMPLETE
            self.paper_fbo = int(GL.glGenFramebuffers(1))
            GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, self.paper_fbo)
            GL.glFramebufferTexture2D(GL.GL_DRAW_FRAMEBUFFER, GL.GL_COLOR_ATTACHMENT0, GL.GL_TEXTURE_2D,
                                      self.textures["paper"], 0)
            ok = ok and GL.glCheckFramebufferStatus(GL.GL_DRAW_FRAMEBUFFER) == GL.GL_FRAMEBUFFER_COMPLETE
            GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, 0)
            self.vao = int(GL.glGenVertexArrays(1))
        self.dims = (width, height)
        self.paper_key = None
        if not ok:
            self.delete()
            raise BackendError("the post pass's framebuffer is incomplete")

    def delete(self):
        """Free the framebuffers and textures (the context must be current)."""
        GL = _gl()
        try:
            fbos = [f for f in (self.fbo, self.paper_fbo) if f is not None]
            if fbos:
                GL.glDeleteFramebuffers(len(fbos), fbos)
            if self.textures:
                GL.glDeleteTextures(list(self.textures.values()))
            if self.vao is not None:
                GL.glDeleteVertexArrays(1, [self.vao])
        finally:
            self.fbo, self.paper_fbo, self.vao, self.paper_key = None, None, None, None
            self.textures, self.dims = {}, (None, None)

    def read(self) -> dict:
        """The last frame's ink buffer and depth, top row first (for the NumPy reference and tests).

        Returns
        -------
        dict
            ``ink``: (h, w, 4) uint8; ``depth``: (h, w) float32 window depth.
        """
        if self.fbo is None:
            raise BackendError("no post pass has been drawn yet")
        GL = _gl()
        w, h = self.dims
        with gl_errors_as_backend_error("reading the post pass's inputs"):
            GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, self.fbo)
            GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
            buf = np.empty((h, w, 4), dtype=np.uint8)
            GL.glReadPixels(0, 0, w, h, GL.GL_RGBA, GL.GL_UNSIGNED_BYTE, buf)
            d = np.empty((h, w), dtype=np.float32)
            GL.glReadPixels(0, 0, w, h, GL.GL_DEPTH_COMPONENT, GL.GL_FLOAT, d)
            GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, 0)
        return {"ink": np.ascontiguousarray(buf[::-1]), "depth": np.ascontiguousarray(d[::-1])}


def render_with_post(session: GLSession, target: PostTarget, scene, flags: int, program, post_program,
                     post_uniforms: dict, units: dict, paper_texture: int, paper_key=None, depth: bool = False,
                     post_draw=None):
    """One frame with a post pass: the ink draw into ``target``, then the post pass into the output.

    pyrender's forward pass draws into whatever ``Renderer._main_fb_ms`` names;
    it names ``target``'s framebuffer for the ink draw.  Before pyrender's
    readback, ``post_draw`` (the outline pass) still draws into the target, then
    the post program draws into pyrender's own framebuffer with ``target``'s
    textures bound, and the readback proceeds as usual (so antialiasing, depth
    and colour readback are pyrender's).

    When ``paper_key`` is given (a hashable naming the paper's look) and the
    output is single-sampled, the frame starts from a cached
    image of blank paper (drawn by the same program with an empty ``rect``,
    remade when the key changes) and the post program runs only inside its
    ``rect`` uniform (scissor); elsewhere it would draw that same paper.  Depth
    (``depth=True``) is blitted from ``target`` when the output is
    single-sampled (exact); into a multisampled output the post program writes
    it (``POST_DEPTH_OUT``: within one 24-bit step, float32 cannot hold every
    24-bit depth near 1).

    Parameters
    ----------
    session : GLSession
    target : PostTarget
    scene, flags, program, depth
        As for :meth:`GLSession.render`.
    post_program : InkShaderProgram
        ``post.vert`` / ``post.frag``.
    post_uniforms : dict
        Uniform name → value (:attr:`inkedu.render.program.PostState.uniforms`).
    units : dict
        Sampler name (``ink_buf``, ``paper_tex``, ``depth_buf``) → texture unit.
    paper_texture : int
        The paper tile's texture.
    paper_key : hashable, optional
    post_draw : callable, optional
        Extra draws into the target after the ink draw.

    Returns
    -------
    color, depth
        As :meth:`GLSession.render`.
    """
    GL = _gl()
    session.make_current()
    r = session.renderer
    w, h = session.width, session.height
    r.viewport_width, r.viewport_height = w, h
    with gl_errors_as_backend_error("setting up the post pass"):
        r._configure_main_framebuffer()
        target.ensure(w, h)
    main_ms = r._main_fb_ms
    bound = {"ink_buf": target.textures["ink"], "depth_buf": target.textures["depth"],
             "paper_tex": int(paper_texture)}
    rect = post_uniforms.get("rect")
    single = main_ms == r._main_fb  # pyrender's output is single-sampled (no antialiasing)
    partial = paper_key is not None and rect is not None and single

    def draw(uniforms):
        post_program.bind()
        for name, unit in units.items():
            post_program.set_uniform(name, int(unit))
            GL.glActiveTexture(GL.GL_TEXTURE0 + int(unit))
            GL.glBindTexture(GL.GL_TEXTURE_2D, bound[name])
        for name, value in uniforms.items():
            post_program.set_uniform(name, value)
        GL.glBindVertexArray(target.vao)
        GL.glDrawArrays(GL.GL_TRIANGLES, 0, 3)
        GL.glBindVertexArray(0)
        for unit in units.values():
            GL.glActiveTexture(GL.GL_TEXTURE0 + int(unit))
            GL.glBindTexture(GL.GL_TEXTURE_2D, 0)
        GL.glActiveTexture(GL.GL_TEXTURE0)
        post_program.unbind()

    def post():
        if post_draw is not None:
            post_draw()
        r._main_fb_ms = main_ms
        GL.glViewport(0, 0, w, h)
        GL.glDisable(GL.GL_BLEND)
        GL.glDisable(GL.GL_CULL_FACE)
        if depth and single:  # the ink draw's depth, bit for bit
            GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, target.fbo)
            GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, main_ms)
            GL.glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL.GL_DEPTH_BUFFER_BIT, GL.GL_NEAREST)
            GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, 0)
        if depth and not single:  # into a multisampled buffer only the shader can write (POST_DEPTH_OUT)
            GL.glEnable(GL.GL_DEPTH_TEST)
            GL.glDepthFunc(GL.GL_ALWAYS)
            GL.glDepthMask(GL.GL_TRUE)
        else:
            GL.glDisable(GL.GL_DEPTH_TEST)
        if not partial:
            GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, main_ms)
            draw(post_uniforms)
        else:
            if target.paper_key != paper_key:
                GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, target.paper_fbo)
                draw(dict(post_uniforms, rect=np.array([1e9, 1e9, -1e9, -1e9])))
                target.paper_key = paper_key
            GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, target.paper_fbo)
            GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, main_ms)
            GL.glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL.GL_COLOR_BUFFER_BIT, GL.GL_NEAREST)
            GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, 0)
            # the pixels whose centres lie in rect (x + 0.5 in [x0, x1], likewise y)
            x0, y0, x1, y1 = (float(v) for v in rect)
            sx0, sy0 = max(0, int(np.ceil(x0 - 0.5))), max(0, int(np.ceil(y0 - 0.5)))
            sx1, sy1 = min(w, int(np.floor(x1 - 0.5)) + 1), min(h, int(np.floor(y1 - 0.5)) + 1)
            if sx1 > sx0 and sy1 > sy0:
                GL.glEnable(GL.GL_SCISSOR_TEST)
                GL.glScissor(sx0, sy0, sx1 - sx0, sy1 - sy0)
                try:
                    draw(post_uniforms)
                finally:
                    GL.glDisable(GL.GL_SCISSOR_TEST)
        GL.glDepthFunc(GL.GL_LESS)
        GL.glEnable(GL.GL_DEPTH_TEST)

    r._main_fb_ms = target.fbo
    try:
        return session.render(scene, flags, program=program, depth=depth, post_draw=post)
    finally:
        r._main_fb_ms = main_ms
