"""Atomic saves (inkedu.io): a real Ctrl-C / SIGTERM mid-write or a full disk never
leaves a half-written file, and an existing file survives intact."""

from __future__ import annotations

import errno
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from inkedu import figures
from inkedu.io import atomic_path, atomic_write, is_partial

ROOT = Path(__file__).resolve().parents[1]
OLD = b"the old file, which must survive"


def _partials(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if is_partial(p))


# ---------------------------------------------------------------- the helpers
def test_atomic_write_replaces_only_on_success(tmp_path):
    p = tmp_path / "a.bin"
    p.write_bytes(OLD)
    with pytest.raises(RuntimeError), atomic_write(p) as fh:
        fh.write(b"half")
        raise RuntimeError("boom")
    assert p.read_bytes() == OLD and _partials(tmp_path) == []
    with pytest.raises(KeyboardInterrupt), atomic_write(p) as fh:
        fh.write(b"half")
        raise KeyboardInterrupt
    assert p.read_bytes() == OLD and _partials(tmp_path) == []
    with atomic_write(p) as fh:
        fh.write(b"new")
    assert p.read_bytes() == b"new" and _partials(tmp_path) == []


def test_atomic_path_keeps_the_suffix_and_cleans_up(tmp_path):
    p = tmp_path / "movie.mp4"
    with atomic_path(p) as tmp:
        assert tmp.parent == tmp_path and tmp.suffix == ".mp4" and is_partial(tmp)
        tmp.write_bytes(b"frames")
    assert p.read_bytes() == b"frames" and _partials(tmp_path) == []
    with pytest.raises(ValueError), atomic_path(p) as tmp:
        tmp.write_bytes(b"half")
        raise ValueError
    assert p.read_bytes() == b"frames" and _partials(tmp_path) == []


def test_new_files_get_normal_permissions_and_replaced_ones_keep_theirs(tmp_path):
    umask = os.umask(0o022)
    os.umask(umask)
    p = tmp_path / "n.txt"
    with atomic_write(p, "w") as fh:
        fh.write("x")
    assert (p.stat().st_mode & 0o777) == (0o666 & ~umask)  # not mkstemp's 0o600
    os.chmod(p, 0o640)
    with atomic_write(p, "w") as fh:
        fh.write("y")
    assert (p.stat().st_mode & 0o777) == 0o640


def test_bad_mode_is_refused(tmp_path):
    with pytest.raises(ValueError, match="mode"), atomic_write(tmp_path / "x", "ab"):
        pass


# ---------------------------------------------------------------- a full disk
class _FullDisk:
    """A file object that takes ``limit`` bytes, then fails like a full disk."""

    def __init__(self, fh, limit):
        self._fh, self._left = fh, limit

    def write(self, data):
        if len(data) > self._left:
            raise OSError(errno.ENOSPC, "No space left on device")
        self._left -= len(data)
        return self._fh.write(data)

    def __getattr__(self, name):
        return getattr(self._fh, name)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self._fh.close()


@pytest.mark.parametrize("what", ["image", "figure", "gif"])
def test_full_disk_leaves_the_old_file_intact(tmp_path, monkeypatch, what):
    name = {"image": "out.png", "figure": "fig.pdf", "gif": "spin.gif"}[what]
    p = tmp_path / name
    p.write_bytes(OLD)
    real_fdopen = os.fdopen
    monkeypatch.setattr("inkedu.io.os.fdopen", lambda fd, *a, **k: _FullDisk(real_fdopen(fd, *a, **k), 1000))
    rng = np.random.default_rng(0)
    img = rng.integers(0, 255, (200, 200, 3), dtype=np.uint8)
    with pytest.raises(OSError) as info:
        if what == "image":
            figures.save_image(img, p)
        elif what == "figure":
            figures.save(figures.grid([[img]]), p)
        else:
            figures.write_animation(p, [img, img[::-1]], fps=10)
    assert info.value.errno == errno.ENOSPC
    assert p.read_bytes() == OLD
    assert _partials(tmp_path) == []


# ---------------------------------------------------------------- real signals
_WRITER = textwrap.dedent("""
    import signal, sys, numpy as np
    from inkedu import figures, cli
    # a background job starts with SIGINT ignored; a user's terminal does not
    signal.signal(signal.SIGINT, signal.default_int_handler)
    out = sys.argv[1]
    # random pixels: PNG compression takes seconds, long enough to be interrupted
    img = np.random.default_rng(0).integers(0, 255, (5000, 5000, 3), dtype=np.uint8)
    print("ready", flush=True)
    with cli._sigterm_unwinds():   # what `inkedu` does for SIGTERM
        figures.save_image(img, out)
    print("finished", flush=True)
""")


def _wait_for_partial(folder: Path, proc, timeout=60.0) -> bool:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if _partials(folder):
            return True
        if proc.poll() is not None:
            return False
        time.sleep(0.01)
    return False


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_real_signal_mid_write_keeps_the_old_file(tmp_path, sig):
    out = tmp_path / "big.png"
    out.write_bytes(OLD)
    proc = subprocess.Popen([sys.executable, "-c", _WRITER, str(out)], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "ready"
        assert _wait_for_partial(tmp_path, proc), "the save never started"
        time.sleep(0.2)  # well inside the write
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode != 0, "the write finished before the signal; make the image bigger"
    assert "finished" not in err
    assert out.read_bytes() == OLD, "the old file was damaged"
    assert _partials(tmp_path) == [], "a temporary file was left behind"


def test_sigterm_during_turntable_leaves_nothing_and_exits_143(tmp_path):
    pytest.importorskip("imageio_ffmpeg")
    out = tmp_path / "spin.mp4"
    proc = subprocess.Popen([sys.executable, "-m", "inkedu", "turntable", "torus", "--frames", "2000",
                             "--size", "64", "-q", "-o", str(out)], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert _wait_for_partial(tmp_path, proc), "no partial file appeared"
        time.sleep(0.3)
        proc.send_signal(signal.SIGTERM)
        stdout, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 143, err
    assert "terminated" in err and len(err.strip().splitlines()) == 1, err
    assert stdout == ""
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == []
