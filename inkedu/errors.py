"""One family of exceptions for everything inkedu refuses.

Every error inkedu raises on purpose derives from :class:`InkeduError`, and
each also derives from the built-in exception a Python user would expect
(``ValueError`` for bad input, ``RuntimeError`` for a broken environment), so
``except ValueError`` keeps working in user code.

Messages say *what* is wrong and *what to do*, in words a student follows.
"""

from __future__ import annotations

__all__ = [
    "InkeduError",
    "MeshError",
    "BackendError",
    "ParameterError",
]


class InkeduError(Exception):
    """Base class of every exception inkedu raises on purpose."""


class MeshError(InkeduError, ValueError):
    """The mesh given to inkedu cannot be used (missing, unreadable, empty, NaN...)."""


class BackendError(InkeduError, RuntimeError):
    """No offscreen OpenGL backend works, or a GL call failed."""


class ParameterError(InkeduError, ValueError):
    """An argument has the wrong shape, type or value (unknown mode, bad ramp...)."""
