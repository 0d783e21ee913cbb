"""Atomic file writes: a file inkedu writes is either complete or untouched.

Every output inkedu makes (images, figures, animations, bundled meshes) is
written to a temporary file **in the same folder** (so the final rename
never crosses a file system), flushed and ``fsync``-ed, then moved over the
target with :func:`os.replace` — atomic on POSIX and Windows.  If anything
goes wrong before that — an exception, a full disk, Ctrl-C
(``KeyboardInterrupt``), or SIGTERM in the ``inkedu`` command (which turns
it into a clean exit) — the temporary file is removed and an existing file
of the same name is left exactly as it was.

* :func:`atomic_write` gives a file object (for writers that take one:
  Pillow, matplotlib, ``json.dump``, ``bytes``);
* :func:`atomic_path` gives a temporary *path* with the target's suffix
  (for writers that need a file name, such as ffmpeg, which picks the
  container from the suffix).

Temporary names start with a dot and contain ``.partial``:
``.NAME.<random>.partial.SUFFIX``.  A new file gets the usual permissions
(``0o666`` less the umask); a replaced file keeps its own.

Examples
--------
>>> import os, tempfile
>>> from inkedu.io import atomic_write
>>> path = os.path.join(tempfile.mkdtemp(), "note.txt")
>>> with atomic_write(path, "w") as fh:
...     _ = fh.write("complete or not at all")
>>> open(path).read()
'complete or not at all'
>>> try:
...     with atomic_write(path, "w") as fh:
...         _ = fh.write("half a")
...         raise RuntimeError("disk on fire")
... except RuntimeError:
...     pass
>>> open(path).read()                       # the old file is intact
'complete or not at all'
>>> sorted(os.listdir(os.path.dirname(path)))   # and no temporary file is left
['note.txt']
"""

from __future__ import annotations

import contextlib
import os
import secrets
import stat
from pathlib import Path

__all__ = ["PARTIAL_TAG", "atomic_path", "atomic_write", "is_partial"]

#: Part of every temporary name (``.NAME.<random>.partial.SUFFIX``).
PARTIAL_TAG = ".partial"


def is_partial(path) -> bool:
    """Whether ``path`` is named like one of :mod:`inkedu.io`'s temporary files."""
    name = Path(path).name
    return name.startswith(".") and PARTIAL_TAG in name


def _temp_name(target: Path) -> Path:
    return target.with_name(f".{target.stem}.{secrets.token_hex(4)}{PARTIAL_TAG}{target.suffix}")


def _open_new(path: Path) -> int:
    """Create ``path`` exclusively with mode 0o666 (the umask applies)."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)
    return os.open(path, flags, 0o666)


def _fsync_dir(folder: Path) -> None:
    """Make the rename itself durable (POSIX); a no-op where folders cannot be opened."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _commit(tmp: Path, target: Path) -> None:
    try:
        mode = stat.S_IMODE(os.stat(target).st_mode)
    except FileNotFoundError:
        mode = None
    if mode is not None:
        os.chmod(tmp, mode)
    os.replace(tmp, target)
    _fsync_dir(target.parent)


def _discard(tmp: Path) -> None:
    with contextlib.suppress(FileNotFoundError):
        tmp.unlink()


@contextlib.contextmanager
def atomic_path(path):
    """A temporary path beside ``path``; on success it replaces ``path``.

    Use it for writers that need a file *name*.  The temporary path has the
    same suffix as ``path``.  On leaving the block normally, the file is
    fsync-ed and renamed over ``path``; on any exception (including
    ``KeyboardInterrupt`` and ``SystemExit``) it is deleted and ``path`` is
    not touched.

    Parameters
    ----------
    path : str or os.PathLike
        The file to (re)place.  Its folder must exist.

    Yields
    ------
    pathlib.Path
        Where to write.  It exists (empty) when the block starts.

    Raises
    ------
    OSError
        When the folder is missing or not writable, or the writer left no
        file.
    """
    target = Path(path)
    tmp = _temp_name(target)
    os.close(_open_new(tmp))
    try:
        yield tmp
        fd = os.open(tmp, os.O_RDONLY | getattr(os, "O_BINARY", 0))
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        _commit(tmp, target)
    except BaseException:
        _discard(tmp)
        raise


@contextlib.contextmanager
def atomic_write(path, mode: str = "wb", *, encoding: str | None = None, newline: str | None = None):
    """Open a temporary file beside ``path``; on success it replaces ``path``.

    Parameters
    ----------
    path : str or os.PathLike
        The file to (re)place.  Its folder must exist.
    mode : {"wb", "w"}
        Binary or text.
    encoding, newline : str, optional
        For text mode (default encoding: UTF-8).

    Yields
    ------
    file object
        Write to it; do not close it yourself.

    Raises
    ------
    ValueError
        For another mode.
    OSError
        When the folder is missing or not writable, or the disk is full
        (the old file is then left as it was).
    """
    if mode not in ("wb", "w"):
        raise ValueError(f"atomic_write writes new files: mode must be 'wb' or 'w', got {mode!r}")
    target = Path(path)
    tmp = _temp_name(target)
    fd = _open_new(tmp)
    try:
        if mode == "wb":
            fh = os.fdopen(fd, "wb")
        else:
            fh = os.fdopen(fd, "w", encoding=encoding or "utf-8", newline=newline)
    except BaseException:
        os.close(fd)
        _discard(tmp)
        raise
    try:
        with fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        _commit(tmp, target)
    except BaseException:
        _discard(tmp)
        raise
