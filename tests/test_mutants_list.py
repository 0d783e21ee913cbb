"""tools/mutants.py's list stays applicable, and the runner judges mutants right.

``make mutants`` is not run in CI (it takes minutes); this is: every mutant's
original text must still occur exactly once in its file (a refactoring that
moves it makes the list stale, and this test says which entry), its test paths
must exist, and the runner must tell a killed mutant from a survivor on a tiny
project of its own.
"""

from __future__ import annotations

import importlib.util
import sys

import pytest
from conftest import ROOT

_spec = importlib.util.spec_from_file_location("inkedu_mutants", ROOT / "tools" / "mutants.py")
mutants = importlib.util.module_from_spec(_spec)
sys.modules["inkedu_mutants"] = mutants
_spec.loader.exec_module(mutants)


def test_every_mutant_applies_to_the_current_code():
    problems = mutants.check_list()
    assert not problems, "stale entries in tools/mutant_list.py:\n" + "\n".join(problems)


def test_the_list_covers_the_issue_and_the_style_model():
    names = {m.name for m in mutants.MUTANTS}
    assert len(names) == len(mutants.MUTANTS) >= 30
    # the five survivors of issue 17
    assert {"shader-eq1-ambient-light", "shader-fade-linear", "cli-oserror-exit",
            "widget-throttle-ignores-render-time", "figures-turntable-step"} <= names
    areas = {n.split("-")[0] for n in names}
    assert {"shader", "program", "modes", "style", "view", "mesh", "cli", "widget", "batch", "backend",
            "doctor"} <= areas
    for m in mutants.MUTANTS:
        assert m.tests.strip() and mutants.test_paths(m.tests), f"{m.name}: no test files"
        assert not m.equivalent or len(m.equivalent) > 20, f"{m.name}: say why it is equivalent"


@pytest.fixture
def toy(tmp_path):
    (tmp_path / "pkg.py").write_text("def area(w, h):\n    return w * h\n")
    (tmp_path / "test_pkg.py").write_text("from pkg import area\n\n\ndef test_area():\n"
                                          "    assert area(2, 3) == 6\n")
    return tmp_path


@pytest.mark.parametrize("original,mutated,status", [
    ("w * h", "w + h", "killed"),
    ("w * h", "h * w", "survived"),
    ("w / h", "w * h", "error"),  # not in the file: a stale entry
])
def test_the_runner_judges_a_mutant_and_restores_the_file(toy, original, mutated, status):
    before = (toy / "pkg.py").read_text()
    m = mutants.Mutant("toy", "pkg.py", original, mutated, "test_pkg.py")
    outcome = mutants.judge(m, toy, timeout=120)
    assert outcome.status == status, outcome
    assert (toy / "pkg.py").read_text() == before


def test_a_hanging_mutant_is_killed_by_the_timeout(toy):
    m = mutants.Mutant("toy", "pkg.py", "return w * h", "import time; time.sleep(60)", "test_pkg.py")
    outcome = mutants.judge(m, toy, timeout=3)
    assert outcome.status == "killed" and "timeout" in outcome.detail


def test_test_paths_leave_out_the_selection_expressions():
    assert mutants.test_paths("tests/a.py tests/b.py::t -k 'x or y' -m 'not gl'") == ["tests/a.py",
                                                                                       "tests/b.py::t"]
