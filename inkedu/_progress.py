"""Progress bars for long steps, and one switch that silences them (private).

Every step that can take more than about a second on a big mesh (loading,
curvature, smoothing) shows a ``tqdm.auto`` bar — a widget in Jupyter, a
text bar on a terminal — when its ``progress`` argument is ``None`` (the
default: "only when the input is big") or ``True``.  Code that calls those
steps without passing ``progress`` (the renderer computing curvature on
first use, for instance) is silenced by :func:`silenced`, which the command
line's ``--quiet`` wraps around the whole command.

Examples
--------
>>> from inkedu import _progress
>>> _progress.enabled(None, big=True)
True
>>> with _progress.silenced():
...     _progress.enabled(None, big=True)
False
>>> _progress.enabled(False, big=True)
False
"""

from __future__ import annotations

import threading
from contextlib import contextmanager

__all__ = ["NoBar", "bar", "enabled", "silenced"]

_LOCK = threading.Lock()
_SILENCED = 0


class NoBar:
    """A bar that draws nothing (same methods as the tqdm ones used)."""

    def update(self, n=1):
        pass

    def set_description_str(self, s):
        pass

    def set_postfix_str(self, s):
        pass

    def close(self):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


@contextmanager
def silenced():
    """Within this block, ``progress=None`` means no bar, whatever the size.

    Process-wide (threads included) and re-entrant; an explicit
    ``progress=True`` still shows its bar.
    """
    global _SILENCED
    with _LOCK:
        _SILENCED += 1
    try:
        yield
    finally:
        with _LOCK:
            _SILENCED -= 1


def enabled(progress, big: bool) -> bool:
    """Whether to draw a bar: ``progress`` if given, else ``big`` unless silenced."""
    if progress is not None:
        return bool(progress)
    return bool(big) and _SILENCED == 0


def bar(total, desc, *, progress=None, big=True, unit="step"):
    """A ``tqdm.auto`` bar, or a :class:`NoBar` when :func:`enabled` says no.

    Parameters
    ----------
    total : int
        Number of steps.
    desc : str
        Label, e.g. ``"inkedu load"``.
    progress : bool or None
        The caller's argument (None: decide by ``big``).
    big : bool
        Whether the input is big enough for a bar by default.
    unit : str
    """
    if not enabled(progress, big):
        return NoBar()
    from tqdm.auto import tqdm

    return tqdm(total=total, desc=desc, unit=unit, leave=False, dynamic_ncols=True)
