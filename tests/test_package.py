"""The package as a user meets it: cheap import, lazy public names, errors, docs."""

from __future__ import annotations

import doctest
import importlib
import subprocess
import sys

import pytest

import inkedu


def test_import_is_cheap_and_does_not_bind_opengl():
    code = ("import sys, inkedu; "
            "print(sorted(m for m in ('OpenGL', 'pyrender', 'matplotlib', 'ipywidgets') if m in sys.modules))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"


def test_lazy_public_names_resolve():
    for name in inkedu._LAZY:
        assert getattr(inkedu, name) is not None, name
    assert inkedu.load_mesh is importlib.import_module("inkedu.mesh").load_mesh
    with pytest.raises(AttributeError):
        inkedu.no_such_thing  # noqa: B018


def test_error_family():
    for cls in (inkedu.MeshError, inkedu.BackendError, inkedu.ParameterError):
        assert issubclass(cls, inkedu.InkeduError)
    assert issubclass(inkedu.MeshError, ValueError)
    assert issubclass(inkedu.ParameterError, ValueError)
    assert issubclass(inkedu.BackendError, RuntimeError)


DOCUMENTED = ["inkedu.mesh", "inkedu.data", "inkedu.shapes", "inkedu.ramp", "inkedu.shading",
              "inkedu.modes", "inkedu.style", "inkedu.curvature.view", "inkedu.doctor",
              "inkedu.camera", "inkedu.curvature", "inkedu.curvature.frames", "inkedu.render.backend",
              "inkedu.render.renderer", "inkedu.figures", "inkedu.cli", "inkedu.benchmark",
              "inkedu.batch"]


@pytest.mark.parametrize("module", DOCUMENTED)
def test_docstring_examples_run(module):
    mod = importlib.import_module(module)
    result = doctest.testmod(mod, optionflags=doctest.NORMALIZE_WHITESPACE | doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0
