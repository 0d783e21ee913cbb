"""Pick the OpenGL backend, once, before anything imports OpenGL.

PyOpenGL binds itself to one window-system library (``PYOPENGL_PLATFORM``) the
first time ``OpenGL`` is imported, and pyrender's ``OffscreenRenderer`` reads
the same variable to decide between EGL, OSMesa and pyglet (unset = pyglet).
Left to itself on a machine without a display, pyrender picks pyglet and dies
with "Cannot connect to None".  This module is the one place that decides:

1. if the user set ``PYOPENGL_PLATFORM``, that choice is respected (``egl``,
   ``osmesa``, or a window-system name such as ``glx``, which means pyglet);
2. otherwise each candidate of ``INKEDU_GL_BACKENDS`` (default: see
   :func:`default_backends`) is probed in a short-lived subprocess (so a
   broken driver can crash the probe, never the caller), and the first that
   creates a real OpenGL context wins:

   * **egl** — headless; Mesa's llvmpipe on a CPU-only Linux machine, the
     vendor driver on a GPU machine;
   * **osmesa** — Mesa's pure-software offscreen library;
   * **pyglet** — a hidden 1×1 window of the desktop's own OpenGL (macOS,
     Windows, a Linux desktop, or Linux under ``xvfb-run``);

   on Linux the order is EGL → OSMesa → pyglet; on macOS and Windows pyglet
   comes first;
3. when none works, :class:`inkedu.BackendError` says, for this operating
   system, what is missing and how to install it (apt, brew/pip, a driver).

The ink shaders are GLSL ``#version 330 core`` (:func:`required_glsl`): they
need an OpenGL 3.3 core-profile context or newer.  pyglet is asked for a
forward-compatible core context, 4.1 first (the newest macOS offers) and 3.3
otherwise (:data:`PYGLET_CONTEXTS`); EGL asks for 4.1 core, OSMesa for 3.3
core.

Examples
--------
>>> from inkedu.render import backend
>>> backend.default_backends("linux"), backend.default_backends("darwin")
(('egl', 'osmesa', 'pyglet'), ('pyglet', 'osmesa'))
>>> backend.required_glsl()
(3, 30)
>>> backend.select_backend() in backend.KNOWN_BACKENDS  # doctest: +SKIP
True
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import threading
from pathlib import Path

from ..errors import BackendError

__all__ = [
    "KNOWN_BACKENDS",
    "DEBIAN_PACKAGES",
    "PYGLET_CONTEXTS",
    "PYGLET_CONFIG",
    "SHADER_DIR",
    "default_backends",
    "candidates",
    "platform_choice",
    "required_glsl",
    "install_hint",
    "probe",
    "available_backends",
    "select_backend",
    "ensure_backend",
    "current_backend",
]

#: Backends inkedu knows how to probe.
KNOWN_BACKENDS = ("egl", "osmesa", "pyglet")

#: The Debian/Ubuntu packages that provide each backend (pyglet also needs
#: ``xvfb`` and ``xauth`` on a machine without a display, see
#: :func:`install_hint`).
DEBIAN_PACKAGES = {
    "egl": ("libegl1", "libegl-mesa0", "libgl1-mesa-dri"),
    "osmesa": ("libosmesa6",),
    "pyglet": ("libgl1", "libglx-mesa0", "libgl1-mesa-dri"),
}

#: Debian packages that give pyglet a virtual display (``xvfb-run``).
DEBIAN_XVFB_PACKAGES = ("xvfb", "xauth")

#: The OpenGL (major, minor) versions of the core-profile context pyglet is
#: asked for, in order: 4.1 is the newest macOS offers (``NSOpenGLProfileVersion4_1Core``),
#: 3.3 the oldest that compiles GLSL 3.30.
PYGLET_CONTEXTS = ((4, 1), (3, 3))

#: The rest of pyglet's ``gl.Config``: forward-compatible (macOS gives core
#: contexts only in that form), a depth buffer, no multisampling (inkedu draws
#: into its own framebuffer object, never into the hidden window).
PYGLET_CONFIG = {"forward_compatible": True, "depth_size": 24, "double_buffer": True}

#: Where the ink GLSL files live.
SHADER_DIR = Path(__file__).resolve().parent / "shaders"

# PyOpenGL platform names that mean "the desktop's window-system GL": with one
# of them in PYOPENGL_PLATFORM, inkedu renders through pyglet.
_WINDOW_SYSTEM_PLATFORMS = ("glx", "x11", "linux", "linux2", "posix", "wayland", "xwayland",
                            "darwin", "nt", "win32")

_PROBE_TIMEOUT_S = 30.0

# The probes use ctypes only (no numpy, no PyOpenGL) so they start fast.
# Each prints "ok <renderer string>" or "fail <reason>" and exits 0.
_EGL_PROBE = r"""
import ctypes, ctypes.util, os, sys
os.environ.pop("DISPLAY", None)
try:
    egl = ctypes.CDLL("libEGL.so.1")
except OSError as exc:
    print("fail libEGL.so.1 not found (%s)" % exc); sys.exit(0)
egl.eglGetProcAddress.restype = ctypes.c_void_p
egl.eglGetProcAddress.argtypes = [ctypes.c_char_p]
egl.eglGetDisplay.restype = ctypes.c_void_p
egl.eglGetDisplay.argtypes = [ctypes.c_void_p]
egl.eglInitialize.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_int), ctypes.POINTER(ctypes.c_int)]
egl.eglChooseConfig.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_int), ctypes.POINTER(ctypes.c_void_p),
                                ctypes.c_int, ctypes.POINTER(ctypes.c_int)]
egl.eglBindAPI.argtypes = [ctypes.c_uint]
egl.eglCreateContext.restype = ctypes.c_void_p
egl.eglCreateContext.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.POINTER(ctypes.c_int)]
egl.eglMakeCurrent.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
egl.eglDestroyContext.argtypes = [ctypes.c_void_p, ctypes.c_void_p]
egl.eglTerminate.argtypes = [ctypes.c_void_p]
display = None
q = egl.eglGetProcAddress(b"eglQueryDevicesEXT")
g = egl.eglGetProcAddress(b"eglGetPlatformDisplayEXT")
if q and g:
    Query = ctypes.CFUNCTYPE(ctypes.c_uint, ctypes.c_int, ctypes.POINTER(ctypes.c_void_p),
                             ctypes.POINTER(ctypes.c_int))(q)
    GetPD = ctypes.CFUNCTYPE(ctypes.c_void_p, ctypes.c_uint, ctypes.c_void_p, ctypes.c_void_p)(g)
    n = ctypes.c_int(0)
    if Query(0, None, ctypes.byref(n)) and n.value > 0:
        devs = (ctypes.c_void_p * n.value)()
        Query(n.value, devs, ctypes.byref(n))
        display = GetPD(0x313F, devs[0], None)  # EGL_PLATFORM_DEVICE_EXT
    else:
        print("fail EGL reports no device (is a Mesa or vendor EGL driver installed?)"); sys.exit(0)
else:
    display = egl.eglGetDisplay(None)
if not display:
    print("fail no EGL display"); sys.exit(0)
major, minor = ctypes.c_int(), ctypes.c_int()
if not egl.eglInitialize(display, ctypes.byref(major), ctypes.byref(minor)):
    print("fail eglInitialize failed (no EGL driver: libegl-mesa0 / libgl1-mesa-dri missing?)"); sys.exit(0)
attrs = (ctypes.c_int * 15)(0x3033, 0x0001, 0x3022, 8, 0x3024, 8, 0x3023, 8, 0x3025, 24,
                            0x3040, 0x0008, 0x3042, 0x0008, 0x3038)
cfg = ctypes.c_void_p(); ncfg = ctypes.c_int(0)
if not egl.eglChooseConfig(display, attrs, ctypes.byref(cfg), 1, ctypes.byref(ncfg)) or ncfg.value < 1:
    print("fail no EGL config with desktop OpenGL"); sys.exit(0)
egl.eglBindAPI(0x30A2)  # EGL_OPENGL_API
cattrs = (ctypes.c_int * 7)(0x3098, 4, 0x30FB, 1, 0x30FD, 0x1, 0x3038)
ctx = egl.eglCreateContext(display, cfg, None, cattrs)
if not ctx:
    print("fail cannot create an OpenGL 4.1 core context through EGL"); sys.exit(0)
if not egl.eglMakeCurrent(display, None, None, ctx):
    print("fail eglMakeCurrent failed"); sys.exit(0)
name = "unknown"
try:
    gl = ctypes.CDLL("libOpenGL.so.0")
    gl.glGetString.restype = ctypes.c_char_p
    gl.glGetString.argtypes = [ctypes.c_uint]
    name = (gl.glGetString(0x1F01) or b"unknown").decode("ascii", "replace")
except OSError:
    pass
egl.eglMakeCurrent(display, None, None, None)
egl.eglDestroyContext(display, ctx)
egl.eglTerminate(display)
print("ok " + name)
"""

_OSMESA_PROBE = r"""
import ctypes, ctypes.util, sys
path = ctypes.util.find_library("OSMesa")
if path is None:
    print("fail libOSMesa not found"); sys.exit(0)
try:
    osm = ctypes.CDLL(path)
except OSError as exc:
    print("fail cannot load %s (%s)" % (path, exc)); sys.exit(0)
if not hasattr(osm, "OSMesaCreateContextAttribs"):
    print("fail libOSMesa too old (no OSMesaCreateContextAttribs)"); sys.exit(0)
osm.OSMesaCreateContextAttribs.restype = ctypes.c_void_p
osm.OSMesaCreateContextAttribs.argtypes = [ctypes.POINTER(ctypes.c_int), ctypes.c_void_p]
osm.OSMesaMakeCurrent.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_uint, ctypes.c_int, ctypes.c_int]
osm.OSMesaDestroyContext.argtypes = [ctypes.c_void_p]
# OSMESA_FORMAT=RGBA, DEPTH_BITS=24, PROFILE=CORE, MAJOR=3, MINOR=3
attrs = (ctypes.c_int * 11)(0x22, 0x1908, 0x30, 24, 0x33, 0x34, 0x36, 3, 0x37, 3, 0)
ctx = osm.OSMesaCreateContextAttribs(attrs, None)
if not ctx:
    print("fail OSMesa cannot create an OpenGL 3.3 core context"); sys.exit(0)
buf = (ctypes.c_ubyte * (4 * 4 * 4))()
if not osm.OSMesaMakeCurrent(ctx, buf, 0x1401, 4, 4):
    print("fail OSMesaMakeCurrent failed"); sys.exit(0)
osm.OSMesaDestroyContext(ctx)
print("ok OSMesa " + path)
"""

# The pyglet probe imports pyglet (not PyOpenGL) and opens the same hidden
# window the renderer will; it checks the GLSL version the ink shaders need.
_PYGLET_PROBE = r"""
import ctypes, os, re, sys
CONTEXTS = %(contexts)r
CONFIG = %(config)r
NEED = %(need)r
if sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
    print("fail no X display (DISPLAY is not set): on a machine without a desktop run under "
          "xvfb-run -a, or use egl/osmesa"); sys.exit(0)
try:
    import pyglet
except ImportError as exc:
    print("fail pyglet is not installed (%%s)" %% exc); sys.exit(0)
pyglet.options["shadow_window"] = False
try:
    import pyglet.gl as gl
    import pyglet.window
except Exception as exc:
    print("fail pyglet cannot open the display: %%s: %%s" %% (type(exc).__name__, exc)); sys.exit(0)
window, errors = None, []
for major, minor in CONTEXTS:
    try:
        config = gl.Config(major_version=major, minor_version=minor, **CONFIG)
        window = pyglet.window.Window(config=config, visible=False, width=1, height=1)
        break
    except Exception as exc:
        errors.append("%%d.%%d: %%s: %%s" %% (major, minor, type(exc).__name__, exc))
if window is None:
    print("fail no OpenGL %%s core context, which the ink shaders (GLSL %%d.%%02d) need: %%s" %% (
        " or ".join("%%d.%%d" %% c for c in CONTEXTS), NEED[0], NEED[1], "; ".join(errors))); sys.exit(0)
window.switch_to()
def text(name):
    ptr = gl.glGetString(name)
    return (ctypes.cast(ptr, ctypes.c_char_p).value or b"?").decode("ascii", "replace")
renderer, version = text(gl.GL_RENDERER), text(gl.GL_VERSION)
glsl = text(gl.GL_SHADING_LANGUAGE_VERSION)
window.close()
m = re.match(r"\s*(\d+)\.(\d+)", glsl)
have = (int(m.group(1)), int(m.group(2)[:2].ljust(2, "0"))) if m else (0, 0)
if have < NEED:
    print("fail %%s gives OpenGL %%s with GLSL %%s; the ink shaders need GLSL %%d.%%02d" %% (
        renderer, version, glsl, NEED[0], NEED[1])); sys.exit(0)
print("ok " + renderer)
"""

_lock = threading.Lock()
_probe_cache: dict[str, tuple[bool, str]] = {}
_chosen: str | None = None


def _after_fork_in_child() -> None:
    # a lock held by another thread at fork time would never be released here
    global _lock
    _lock = threading.Lock()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_after_fork_in_child)


def default_backends(platform: str | None = None) -> tuple[str, ...]:
    """The backends tried, in order, when ``INKEDU_GL_BACKENDS`` is not set.

    Parameters
    ----------
    platform : str, optional
        A ``sys.platform`` value; default: this machine's.

    Returns
    -------
    tuple of str
        Linux (and other Unix): ``("egl", "osmesa", "pyglet")``; macOS:
        ``("pyglet", "osmesa")``; Windows: ``("pyglet",)``.
    """
    p = sys.platform if platform is None else platform
    if p == "darwin":
        return ("pyglet", "osmesa")
    if p.startswith(("win32", "cygwin")):
        return ("pyglet",)
    return ("egl", "osmesa", "pyglet")


def required_glsl() -> tuple[int, int]:
    """The GLSL version the ink shaders declare, as (major, minor): (3, 30).

    Read from the ``#version`` lines of ``shaders/``; the newest one counts.
    """
    need = (0, 0)
    for f in sorted(SHADER_DIR.glob("*.*")):
        if f.suffix not in (".vert", ".frag", ".glsl"):
            continue
        m = re.match(r"#version\s+(\d)(\d\d)", f.read_text().lstrip())
        if m:
            need = max(need, (int(m.group(1)), int(m.group(2))))
    return need


_PROBES = {
    "egl": _EGL_PROBE,
    "osmesa": _OSMESA_PROBE,
    "pyglet": _PYGLET_PROBE % {"contexts": PYGLET_CONTEXTS, "config": PYGLET_CONFIG,
                               "need": required_glsl()},
}


def _system() -> str:
    """"debian" (apt-get and dpkg present), "linux" (another Unix), "darwin" or "win32"."""
    if sys.platform == "darwin":
        return "darwin"
    if sys.platform.startswith(("win32", "cygwin")):
        return "win32"
    if shutil.which("apt-get") and shutil.which("dpkg-query"):
        return "debian"
    return "linux"


def _is_root() -> bool:
    try:
        return os.geteuid() == 0
    except AttributeError:  # pragma: no cover - not POSIX
        return False


_PIP_PYGLET = 'python -m pip install "pyglet>=2.1,<3"'


def install_hint(backends=None, *, system: str | None = None) -> str:
    """What to install so that one of ``backends`` works, for this operating system.

    Parameters
    ----------
    backends : sequence of str, optional
        Default (and when empty): :func:`default_backends` of this machine.
    system : {"debian", "linux", "darwin", "win32"}, optional
        Which advice to give; default: this machine's (``"debian"`` where
        ``apt-get`` and ``dpkg-query`` exist).

    Returns
    -------
    str
        On Debian/Ubuntu one ``apt-get`` command line (as root, or with
        ``sudo``); elsewhere a short sentence naming what to install and how.
    """
    backends = tuple(backends or ()) or default_backends()
    system = system or _system()
    if system == "debian":
        pkgs: list[str] = []
        for b in backends:
            extra = DEBIAN_XVFB_PACKAGES if b == "pyglet" and not os.environ.get("DISPLAY") else ()
            for p in (*DEBIAN_PACKAGES.get(b, ()), *extra):
                if p not in pkgs:
                    pkgs.append(p)
        prefix = "" if _is_root() else "sudo "
        return f"{prefix}apt-get update && {prefix}apt-get install -y " + " ".join(pkgs)
    if system == "darwin":
        return ("macOS has OpenGL 4.1 built in and inkedu reaches it through pyglet, which is "
                f"installed with inkedu (or: {_PIP_PYGLET}); run Python from a logged-in desktop "
                "session, not a bare SSH login (no window server). If pip is missing, install "
                "Python with Homebrew: brew install python")
    if system == "win32":
        return ("inkedu renders through pyglet (installed with inkedu, or: "
                f"{_PIP_PYGLET}), which needs an OpenGL 3.3 driver: install your graphics card's "
                "driver from Intel, AMD or NVIDIA. In a virtual machine, over Remote Desktop or "
                "without a GPU, Windows only has OpenGL 1.1: put Mesa's software opengl32.dll "
                "(https://github.com/pal1000/mesa-dist-win) next to python.exe")
    what = {"egl": "Mesa's EGL (libEGL.so.1 and the Mesa EGL/DRI drivers)",
            "osmesa": "Mesa's OSMesa (libOSMesa.so)",
            "pyglet": "Mesa's GLX (libGL.so.1) and an X display (or xvfb-run)"}
    needs = "; or ".join(what[b] for b in backends if b in what)
    return (f"install {needs} from your distribution, e.g. Fedora: sudo dnf install mesa-libEGL "
            "mesa-libOSMesa mesa-libGL mesa-dri-drivers; Arch: sudo pacman -S mesa")


def probe(name: str, *, refresh: bool = False) -> tuple[bool, str]:
    """Check in a subprocess whether backend ``name`` can create a GL context.

    Parameters
    ----------
    name : {"egl", "osmesa", "pyglet"}
        Backend to try.
    refresh : bool
        Probe again instead of returning the cached answer.

    Returns
    -------
    ok : bool
        True when an OpenGL context was created and made current.
    detail : str
        The GL renderer string on success, else why it failed.
    """
    if name not in _PROBES:
        raise BackendError(
            f"unknown GL backend {name!r}; inkedu knows {', '.join(KNOWN_BACKENDS)}"
        )
    with _lock:
        if not refresh and name in _probe_cache:
            return _probe_cache[name]
    env = dict(os.environ)
    if name != "pyglet":  # headless backends must not reach for the X server
        env.pop("DISPLAY", None)
    try:
        done = subprocess.run(
            [sys.executable, "-I", "-c", _PROBES[name]],
            capture_output=True,
            text=True,
            timeout=_PROBE_TIMEOUT_S,
            env=env,
        )
    except subprocess.TimeoutExpired:
        result = (False, f"the {name} probe hung for {_PROBE_TIMEOUT_S:.0f} s")
    except OSError as exc:  # pragma: no cover - cannot start python itself
        result = (False, f"cannot start the probe: {exc}")
    else:
        lines = [ln for ln in done.stdout.splitlines() if ln.startswith(("ok", "fail"))]
        if done.returncode != 0:
            result = (False, f"the {name} probe crashed (exit code {done.returncode})")
        elif not lines:
            result = (False, f"the {name} probe printed nothing: {done.stderr.strip()[:200]}")
        else:
            word, _, detail = lines[-1].partition(" ")
            result = (word == "ok", detail)
    with _lock:
        _probe_cache[name] = result
    return result


def available_backends(candidates=None) -> list[str]:
    """The backends among ``candidates`` (default :func:`default_backends`) that work here."""
    return [b for b in (candidates or default_backends()) if probe(b)[0]]


def candidates() -> tuple[str, ...]:
    """The backends :func:`select_backend` tries, in order: ``INKEDU_GL_BACKENDS``
    (comma-separated) when set, else :func:`default_backends`.

    Raises
    ------
    BackendError
        ``INKEDU_GL_BACKENDS`` names an unknown backend, or none at all (``","``).
    """
    raw = os.environ.get("INKEDU_GL_BACKENDS")
    if raw is None or not raw.strip():
        return default_backends()
    names = tuple(s.strip().lower() for s in raw.split(",") if s.strip())
    if not names:
        raise BackendError(
            f"INKEDU_GL_BACKENDS={raw!r} names no backend; set it to a comma-separated list of "
            f"{', '.join(KNOWN_BACKENDS)} (this machine's default is "
            f"{','.join(default_backends())}), or unset it"
        )
    unknown = [n for n in names if n not in KNOWN_BACKENDS]
    if unknown:
        raise BackendError(
            f"INKEDU_GL_BACKENDS names unknown backend(s) {', '.join(unknown)}; "
            f"use a comma-separated list of {', '.join(KNOWN_BACKENDS)}"
        )
    return names


_env_candidates = candidates  # select_backend's parameter shadows the name


def _backend_of_platform(value: str) -> str:
    """The inkedu backend a user's ``PYOPENGL_PLATFORM`` means."""
    v = value.strip().lower()
    if v in ("egl", "osmesa"):
        return v
    if v in _WINDOW_SYSTEM_PLATFORMS:
        return "pyglet"
    hint = (" (pyglet is inkedu's name, not PyOpenGL's: unset PYOPENGL_PLATFORM and set "
            "INKEDU_GL_BACKENDS=pyglet)" if v == "pyglet" else "")
    raise BackendError(
        f"PYOPENGL_PLATFORM={value!r} is not a platform inkedu can render with{hint}; use egl, "
        f"osmesa or a window system ({', '.join(_WINDOW_SYSTEM_PLATFORMS[:3])}, darwin, nt), "
        "or unset it and let inkedu choose"
    )


def platform_choice() -> str | None:
    """The backend the user's ``PYOPENGL_PLATFORM`` names (None when it is unset).

    ``egl`` and ``osmesa`` are themselves; a window-system name (``glx``,
    ``x11``, ``wayland``, ``darwin``, ``nt``...) means pyglet.

    Raises
    ------
    BackendError
        For any other value (``pyglet`` included: that is inkedu's name, not PyOpenGL's).
    """
    user = os.environ.get("PYOPENGL_PLATFORM", "").strip()
    return _backend_of_platform(user) if user else None


def select_backend(candidates=None) -> str:
    """Choose the GL backend for this process (and set ``PYOPENGL_PLATFORM``).

    Parameters
    ----------
    candidates : sequence of str, optional
        Backends to try in order. Default: ``INKEDU_GL_BACKENDS`` from the
        environment, else :func:`default_backends`.

    Returns
    -------
    str
        ``"egl"`` or ``"osmesa"`` (then ``PYOPENGL_PLATFORM`` has that value),
        or ``"pyglet"`` (then ``PYOPENGL_PLATFORM`` stays unset, which is what
        pyrender and PyOpenGL read as "the window system's GL").

    Raises
    ------
    BackendError
        When no candidate works, or OpenGL was already imported with another
        platform than the one chosen.
    """
    global _chosen
    if _chosen is not None:
        return _chosen
    user = platform_choice()
    if user:
        _chosen = user
        return _chosen
    if candidates is None:
        candidates = _env_candidates()
    failures = []
    for name in candidates:
        ok, detail = probe(name)
        if ok:
            if name != "pyglet":
                _check_not_imported(name)
                os.environ["PYOPENGL_PLATFORM"] = name
            _chosen = name
            return name
        failures.append(f"  {name}: {detail}")
    raise BackendError(
        "inkedu found no working OpenGL backend (it needs no GPU: Mesa's EGL or OSMesa render "
        "on the CPU without a display; pyglet uses the desktop's OpenGL).\n"
        + "\n".join(failures)
        + "\nTo fix it:\n    "
        + install_hint(candidates)
        + "\n(on Debian/Ubuntu `make test` / `make demo` install the packages), then restart "
        "Python; `python -m inkedu doctor` shows what was found."
    )


def _check_not_imported(name: str) -> None:
    if "OpenGL.platform" in sys.modules or "OpenGL" in sys.modules:
        raise BackendError(
            "OpenGL was imported before inkedu could choose its offscreen backend, so "
            f"PyOpenGL is bound to another platform. Either `import inkedu` before "
            f"anything that imports OpenGL, or set PYOPENGL_PLATFORM={name} in the "
            "environment before starting Python."
        )


def ensure_backend() -> str:
    """Same as :func:`select_backend`; call it before importing pyrender."""
    return select_backend()


def current_backend() -> str | None:
    """The backend chosen so far in this process, or None."""
    return _chosen

