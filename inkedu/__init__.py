"""inkedu: ink-wash (水墨) rendering of 3D meshes by two-pass 2D texture mapping.

A teaching implementation of the 2007 paper on view-dependent and
view-independent ink rendering: pass 1 maps ``L·n`` (light at the eye) into a
greyscale ink texture and draws silhouettes; pass 2 maps a curvature value
(``D_w k_r``, mean, Gaussian, max or min principal curvature) into the same
kind of texture and draws interior features.

The pipeline, module by module::

    mesh.load_mesh ─▶ curvature.compute ─▶ Curvature.per_view
        ─▶ modes / style.InkStyle / ramp.InkRamp ─▶ render.InkRenderer ─▶ figures / widgets / cli

Importing :mod:`inkedu` is cheap: heavy modules (pyrender, matplotlib,
ipywidgets) load on first use.  The offscreen OpenGL backend is chosen by
:mod:`inkedu.render.backend` before anything imports OpenGL.
"""

from __future__ import annotations

import importlib

from .errors import BackendError, InkeduError, MeshError, ParameterError

__version__ = "0.1.0"

# public name -> (module that defines it, its name there), loaded lazily (PEP 562)
_LAZY = {
    "load_mesh": ("inkedu.mesh", "load_mesh"),
    "MeshReport": ("inkedu.mesh", "MeshReport"),
    "InkRenderer": ("inkedu.render.renderer", "InkRenderer"),
    "InkStyle": ("inkedu.style", "InkStyle"),
    "MODES": ("inkedu.modes", "NAMES"),
    "InkRamp": ("inkedu.ramp", "InkRamp"),
    "ToonRamp": ("inkedu.ramp", "ToonRamp"),
    "orbit": ("inkedu.camera", "orbit"),
    "look_at": ("inkedu.camera", "look_at"),
    "Camera": ("inkedu.camera", "Camera"),
}
_SUBMODULES = {
    "curvature", "data", "mesh", "shapes", "modes", "style", "ramp", "shading", "camera", "render",
    "benchmark", "teaching", "batch", "doctor", "exercises",
    "figures", "widgets", "cli", "errors",
}

__all__ = [
    "__version__",
    "InkeduError",
    "MeshError",
    "BackendError",
    "ParameterError",
    *sorted(_LAZY),
    *sorted(_SUBMODULES),
]


def __getattr__(name):
    if name in _LAZY:
        module, attr = _LAZY[name]
        value = getattr(importlib.import_module(module), attr)
        globals()[name] = value
        return value
    if name in _SUBMODULES:
        module = importlib.import_module(f"inkedu.{name}")
        globals()[name] = module
        return module
    raise AttributeError(f"module 'inkedu' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
