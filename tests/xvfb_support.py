"""Run a child process on a chosen GL backend, with an X display when pyglet needs one.

pyglet opens a (hidden) window, so on a Linux machine without a desktop its
tests run under ``xvfb-run`` (Debian's ``xvfb`` package, which ``make test``
installs through ``tools/sysdeps.sh xvfb``).  The backend of a process is
chosen once, before OpenGL is imported, so every test of another backend than
the test process's own runs in a subprocess built here.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys

import pytest

#: xvfb-run: a free server number (-a), a 24-bit screen.
XVFB_ARGS = ("-a", "-s", "-screen 0 640x480x24")


def display_prefix(backend: str) -> list[str] | None:
    """The command prefix that gives ``backend`` what it needs, or None if unavailable.

    Only pyglet on Linux without ``DISPLAY`` needs one: ``xvfb-run -a ...``.
    """
    if backend != "pyglet" or not sys.platform.startswith("linux") or os.environ.get("DISPLAY"):
        return []
    xvfb_run = shutil.which("xvfb-run")
    return [xvfb_run, *XVFB_ARGS] if xvfb_run else None


def require_display(backend: str) -> list[str]:
    """:func:`display_prefix`, or skip the test with the install command."""
    prefix = display_prefix(backend)
    if prefix is None:
        pytest.skip("pyglet needs a display here and xvfb-run is missing: install Debian's "
                    "xvfb and xauth (tools/sysdeps.sh xvfb, which `make test` runs)")
    return prefix


def child_env(backend: str | None, **extra) -> dict:
    """This environment without the parent's GL choice, then ``INKEDU_GL_BACKENDS=backend``."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYOPENGL_PLATFORM", "INKEDU_GL_BACKENDS")}
    if backend is not None:
        env["INKEDU_GL_BACKENDS"] = backend
    env.update(extra)
    return env


def run_on(backend: str | None, args, *, timeout: float = 120, **extra_env) -> subprocess.CompletedProcess:
    """Run ``[sys.executable, *args]`` on ``backend`` (None: the automatic choice).

    Skips the test when pyglet needs a display and none can be made.  On a
    timeout the whole process group (xvfb-run, Xvfb, Python) is killed and
    :class:`subprocess.TimeoutExpired` raised.
    """
    prefix = require_display(backend) if backend else []
    return run_group([*prefix, sys.executable, *args], env=child_env(backend, **extra_env),
                     timeout=timeout)


def run_group(cmd, *, env=None, timeout: float = 120, cwd=None) -> subprocess.CompletedProcess:
    """:func:`subprocess.run` in a new process group that a timeout kills entirely."""
    posix = os.name == "posix"
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=env, cwd=cwd, start_new_session=posix)
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        if posix:
            os.killpg(proc.pid, signal.SIGKILL)
        else:  # pragma: no cover - Windows
            proc.kill()
        out, err = proc.communicate()
        raise subprocess.TimeoutExpired(cmd, timeout, output=out, stderr=err) from None
    return subprocess.CompletedProcess(cmd, proc.returncode, out, err)
