"""The hosted-CI workflow (.github/workflows/tests.yml) is valid YAML whose steps make sense.

It cannot run here; this checks what can be checked without GitHub: it
parses, runs on Linux, macOS and Windows, sets up a Python the package
accepts, installs ``.[test]``, runs ``python -m pytest`` with only declared
markers deselected, and gives each OS the OpenGL it needs.
"""

from __future__ import annotations

import re
import shlex
import tomllib
from pathlib import Path

import pytest
import yaml  # PyYAML is in the test extra

REPO = Path(__file__).resolve().parents[1]
WORKFLOW = REPO / ".github" / "workflows" / "tests.yml"


@pytest.fixture(scope="module")
def workflow():
    return yaml.safe_load(WORKFLOW.read_text())


@pytest.fixture(scope="module")
def job(workflow):
    jobs = workflow["jobs"]
    assert list(jobs) == ["test"]
    return jobs["test"]


def _runs(job):
    return [s["run"] for s in job["steps"] if "run" in s]


def _step(job, **match):
    found = [s for s in job["steps"] if all(k in s and v in str(s[k]) for k, v in match.items())]
    assert len(found) == 1, (match, found)
    return found[0]


def test_parses_and_triggers_on_push_and_pull_request(workflow):
    triggers = workflow.get("on", workflow.get(True))  # YAML 1.1 reads a bare `on` as True
    assert {"push", "pull_request"} <= set(triggers)
    assert workflow["name"] == "tests"


def test_matrix_covers_linux_macos_windows_with_a_supported_python(job):
    matrix = job["strategy"]["matrix"]
    assert {o.split("-")[0] for o in matrix["os"]} == {"ubuntu", "macos", "windows"}
    assert job["runs-on"] == "${{ matrix.os }}"
    assert job["strategy"]["fail-fast"] is False
    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    lowest = tuple(int(x) for x in re.search(r">=\s*(\d+)\.(\d+)", project["requires-python"]).groups())
    for v in matrix["python"]:
        assert isinstance(v, str), "quote Python versions (3.10 would read as 3.1)"
        assert tuple(int(x) for x in v.split(".")[:2]) >= lowest


def test_steps_check_out_set_up_python_install_and_test(job):
    uses = [s.get("uses", "") for s in job["steps"]]
    assert uses[0].startswith("actions/checkout@v")
    setup = _step(job, uses="actions/setup-python@")
    assert setup["with"]["python-version"] == "${{ matrix.python }}"
    runs = _runs(job)
    install = [r for r in runs if "pip install" in r]
    assert install == ['python -m pip install -e ".[test]"']
    i_install = runs.index(install[0])
    i_doctor = runs.index("python -m inkedu doctor")
    tests = [i for i, r in enumerate(runs) if r.startswith("python -m pytest")]
    assert tests and i_install < i_doctor < min(tests)


def test_pytest_deselects_only_declared_markers_and_existing_tests(job):
    declared = {m.split(":")[0].strip() for m in
                tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["pytest"]["ini_options"]["markers"]}
    pytest_steps = [s for s in job["steps"] if str(s.get("run", "")).startswith("python -m pytest")]
    conditions = {s.get("if") for s in pytest_steps}
    assert conditions == {"runner.os != 'Windows'", "runner.os == 'Windows'"}
    for s in pytest_steps:
        argv = shlex.split(s["run"])
        expr = argv[argv.index("-m", 3) + 1]
        words = set(re.findall(r"[A-Za-z_]+", expr)) - {"not", "and", "or"}
        assert words and words <= declared, (expr, declared)
        assert "not browser" in expr  # Debian's chromium is not on hosted runners
        for i, a in enumerate(argv):
            if a == "--deselect":
                path, _, name = argv[i + 1].partition("::")
                assert f"def {name}(" in (REPO / path).read_text(), argv[i + 1]


def test_each_os_gets_its_opengl(job):
    linux = _step(job, run="tools/sysdeps.sh")
    assert linux["if"] == "runner.os == 'Linux'"
    groups = shlex.split(linux["run"])[2:]
    assert shlex.split(linux["run"])[:2] == ["sudo", "tools/sysdeps.sh"]
    script = (REPO / "tools" / "sysdeps.sh").read_text()
    for g in groups:
        assert re.search(rf"^\s*{g}\)", script, re.M), g
    assert {"gl", "xvfb"} <= set(groups)
    win = _step(job, uses="install-mesa-windows-action")
    assert win["if"] == "runner.os == 'Windows'"
    assert win["with"]["path"] == "${{ env.pythonLocation }}"  # opengl32.dll beside python.exe
