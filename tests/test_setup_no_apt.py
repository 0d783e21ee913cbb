"""Set-up without apt (issue 16): ``make demo`` / ``make test`` skip the Debian step
with one line and go on, on a system without apt-get/dpkg or with
``INKEDU_NO_APT=1`` (tools/sysdeps.sh, Makefile)."""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

import pytest
from xvfb_support import run_group  # tests/ is on sys.path

REPO = Path(__file__).resolve().parents[1]
SYSDEPS = REPO / "tools" / "sysdeps.sh"
STAMP = REPO / ".venv" / ".inkedu-installed"

needs_bash = pytest.mark.skipif(shutil.which("bash") is None or os.name != "posix",
                                reason="tools/sysdeps.sh is a bash script (POSIX systems)")


def _path_without_apt(tmp_path) -> str:
    """A PATH with every program of this one except dpkg* and apt*."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    for d in os.environ.get("PATH", "").split(os.pathsep):
        if not os.path.isdir(d):
            continue
        for name in os.listdir(d):
            src = os.path.join(d, name)
            dst = bin_dir / name
            if name.startswith(("dpkg", "apt")) or dst.exists() or not os.access(src, os.X_OK):
                continue
            dst.symlink_to(src)
    return str(bin_dir)


def _env(**extra):
    env = {k: v for k, v in os.environ.items() if k not in ("MAKEFLAGS", "MAKELEVEL", "MFLAGS", "INKEDU_NO_APT")}
    env.update(extra)
    return env


def _skip_lines(text):
    return [ln for ln in text.splitlines() if ln.startswith("sysdeps.sh:")]


@needs_bash
def test_forced_off_debian_step_is_one_line_and_exit_0():
    done = run_group([str(SYSDEPS), "gl", "browser", "xvfb"], env=_env(INKEDU_NO_APT="1"), timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout == ""
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and "skipping the Debian packages (gl browser xvfb)" in lines[0], lines
    assert "inkedu doctor" in lines[0]


@needs_bash
def test_system_without_dpkg_or_apt_get_skips_with_one_line(tmp_path):
    path = _path_without_apt(tmp_path)
    assert shutil.which("dpkg-query", path=path) is None and shutil.which("apt-get", path=path) is None
    done = run_group([str(SYSDEPS), "gl"], env=_env(PATH=path), timeout=60)
    assert done.returncode == 0, done.stderr
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("sysdeps.sh: no apt-get/dpkg here: skipping"), lines


@needs_bash
def test_unknown_group_is_refused():
    done = run_group([str(SYSDEPS), "gl", "vulkan"], env=_env(INKEDU_NO_APT="1"), timeout=60)
    assert done.returncode == 2 and "unknown group 'vulkan'" in done.stderr


def _require_make_and_venv():
    if shutil.which("make") is None:
        pytest.skip("make is not installed (Windows: use the python -m commands of the README)")
    if not STAMP.is_file() or STAMP.stat().st_mtime < (REPO / "pyproject.toml").stat().st_mtime:
        pytest.skip("the Makefile's .venv is not set up (`make test` sets it up first)")


@needs_bash
def test_make_test_without_apt_skips_the_debian_step_and_runs_pytest(tmp_path):
    _require_make_and_venv()
    path = _path_without_apt(tmp_path)
    done = run_group(["make", "-C", str(REPO), "test", "PYTEST_ARGS=-q -p no:cacheprovider tests/test_package.py"],
                     env=_env(PATH=path), timeout=300)
    out = done.stdout + done.stderr
    assert done.returncode == 0, out[-3000:]
    assert len(_skip_lines(out)) == 1, out[-3000:]
    assert "skipping the Debian packages (gl browser xvfb)" in _skip_lines(out)[0]
    assert " passed" in done.stdout, out[-3000:]


@needs_bash
@pytest.mark.gl
@pytest.mark.slow
def test_make_demo_with_the_debian_step_forced_off_renders(tmp_path):
    _require_make_and_venv()
    done = run_group(["make", "-C", str(REPO), "demo"], env=_env(INKEDU_NO_APT="1"), timeout=600)
    out = done.stdout + done.stderr
    assert done.returncode == 0, out[-3000:]
    assert len(_skip_lines(out)) == 1 and "INKEDU_NO_APT is set" in _skip_lines(out)[0], out[-3000:]
    assert "out/demo_compare.png" in done.stdout
    assert (REPO / "out" / "demo_compare.png").stat().st_size > 10_000


def test_the_two_commands_without_make_exist():
    """Windows has no make: `python -m inkedu demo` and `python -m pytest` do the same jobs."""
    done = run_group([sys.executable, "-m", "inkedu", "demo", "--help"], env=_env(), timeout=120)
    assert done.returncode == 0 and "every mode" in done.stdout, done.stderr
    done = run_group([sys.executable, "-m", "pytest", "--version"], env=_env(), timeout=120)
    assert done.returncode == 0, done.stderr
