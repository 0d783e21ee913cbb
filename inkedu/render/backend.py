"""Pick the headless OpenGL backend, once, before anything imports OpenGL.

PyOpenGL binds itself to one window-system library (``PYOPENGL_PLATFORM``) the
first time ``OpenGL`` is imported, and pyrender's ``OffscreenRenderer`` reads
the same variable to decide between EGL, OSMesa and pyglet.  Left unset on a
machine without a display, pyrender falls back to pyglet and dies with
"Cannot connect to None".  This module is the one place that decides:

1. if the user set ``PYOPENGL_PLATFORM``, that choice is respected;
2. otherwise each candidate of ``INKEDU_GL_BACKENDS`` (default ``egl,osmesa``)
   is probed in a short-lived subprocess (so a broken driver can crash the
   probe, never the caller), and the first that creates a real OpenGL
   context wins: EGL is Mesa's llvmpipe on a CPU-only machine and the vendor
   driver on a GPU machine; OSMesa is Mesa's pure-software fallback;
3. when none works, :class:`inkedu.BackendError` says which libraries are
   missing and the one command that installs them.

Examples
--------
>>> from inkedu.render import backend
>>> backend.select_backend() in ("egl", "osmesa")  # doctest: +SKIP
True
"""

from __future__ import annotations

import os
import subprocess
import sys
import threading

from ..errors import BackendError

__all__ = [
    "KNOWN_BACKENDS",
    "DEBIAN_PACKAGES",
    "install_hint",
    "probe",
    "available_backends",
    "select_backend",
    "ensure_backend",
    "current_backend",
]

#: Backends inkedu knows how to probe, in default order of preference.
KNOWN_BACKENDS = ("egl", "osmesa")

#: The Debian/Ubuntu packages that provide each backend.
DEBIAN_PACKAGES = {
    "egl": ("libegl1", "libegl-mesa0", "libgl1-mesa-dri"),
    "osmesa": ("libosmesa6",),
}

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
egl.eglChooseConfig.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_int), ctypes.POINTER(ctypes.c_void_p), ctypes.c_int, ctypes.POINTER(ctypes.c_int)]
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
    Query = ctypes.CFUNCTYPE(ctypes.c_uint, ctypes.c_int, ctypes.POINTER(ctypes.c_void_p), ctypes.POINTER(ctypes.c_int))(q)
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
attrs = (ctypes.c_int * 15)(0x3033, 0x0001, 0x3022, 8, 0x3024, 8, 0x3023, 8, 0x3025, 24, 0x3040, 0x0008, 0x3042, 0x0008, 0x3038)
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

_PROBES = {"egl": _EGL_PROBE, "osmesa": _OSMESA_PROBE}

_lock = threading.Lock()
_probe_cache: dict[str, tuple[bool, str]] = {}
_chosen: str | None = None


def install_hint(backends=KNOWN_BACKENDS) -> str:
    """The one shell command that installs the Debian packages for ``backends``."""
    pkgs: list[str] = []
    for b in backends:
        pkgs.extend(DEBIAN_PACKAGES.get(b, ()))
    prefix = "" if _is_root() else "sudo "
    return f"{prefix}apt-get update && {prefix}apt-get install -y " + " ".join(pkgs)


def _is_root() -> bool:
    try:
        return os.geteuid() == 0
    except AttributeError:  # pragma: no cover - not POSIX
        return False


def probe(name: str, *, refresh: bool = False) -> tuple[bool, str]:
    """Check in a subprocess whether backend ``name`` can create a GL context.

    Parameters
    ----------
    name : {"egl", "osmesa"}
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


def available_backends(candidates=KNOWN_BACKENDS) -> list[str]:
    """The backends among ``candidates`` that work on this machine."""
    return [b for b in candidates if probe(b)[0]]


def _candidates_from_env() -> tuple[str, ...]:
    raw = os.environ.get("INKEDU_GL_BACKENDS", "")
    if not raw.strip():
        return KNOWN_BACKENDS
    names = tuple(s.strip().lower() for s in raw.split(",") if s.strip())
    unknown = [n for n in names if n not in KNOWN_BACKENDS]
    if unknown:
        raise BackendError(
            f"INKEDU_GL_BACKENDS names unknown backend(s) {', '.join(unknown)}; "
            f"use a comma-separated list of {', '.join(KNOWN_BACKENDS)}"
        )
    return names


def select_backend(candidates=None) -> str:
    """Choose the GL backend for this process and set ``PYOPENGL_PLATFORM``.

    Parameters
    ----------
    candidates : sequence of str, optional
        Backends to try in order. Default: ``INKEDU_GL_BACKENDS`` from the
        environment, else ``("egl", "osmesa")``.

    Returns
    -------
    str
        The backend in use (``PYOPENGL_PLATFORM``'s value).

    Raises
    ------
    BackendError
        When no candidate works, or OpenGL was already imported with another
        platform than the one chosen.
    """
    global _chosen
    if _chosen is not None:
        return _chosen
    user = os.environ.get("PYOPENGL_PLATFORM", "").strip()
    if user:
        _chosen = user.lower()
        return _chosen
    if candidates is None:
        candidates = _candidates_from_env()
    failures = []
    for name in candidates:
        ok, detail = probe(name)
        if ok:
            _check_not_imported(name)
            os.environ["PYOPENGL_PLATFORM"] = name
            _chosen = name
            return name
        failures.append(f"  {name}: {detail}")
    raise BackendError(
        "inkedu found no working offscreen OpenGL backend (it needs no GPU and no "
        "display, but it needs Mesa's EGL or OSMesa libraries).\n"
        + "\n".join(failures)
        + "\nInstall them with:\n    "
        + install_hint(candidates)
        + "\n(or run `make test` / `make demo`, which install them), then restart Python."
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


def _reset_for_tests() -> None:
    """Forget the choice and the probe cache (tests only)."""
    global _chosen
    with _lock:
        _probe_cache.clear()
        _chosen = None
