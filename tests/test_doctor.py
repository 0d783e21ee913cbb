"""``inkedu doctor`` / ``python -m inkedu doctor``: the report a student pastes."""

from __future__ import annotations

import json
import os
import platform
import shutil
import sys
from pathlib import Path

import pytest
from xvfb_support import child_env, run_group, run_on  # tests/ is on sys.path

import inkedu
from inkedu import doctor
from inkedu.render import backend

pytestmark = pytest.mark.gl


def _doctor(*args, backend_name=None, **env):
    return run_on(backend_name, ["-m", "inkedu", "doctor", *args], **env) if backend_name else \
        run_group([sys.executable, "-m", "inkedu", "doctor", *args], env=child_env(None, **env))


def _rows(text):
    return {ln[:15].strip(): ln[15:] for ln in text.splitlines() if ln[:1] not in (" ", "") and len(ln) > 15}


def test_python_m_inkedu_doctor_reports_what_a_teacher_needs():
    done = _doctor()
    assert done.returncode == 0, done.stdout + done.stderr
    out = done.stdout
    rows = _rows(out)
    assert platform.system() in rows["platform"] and sys.platform in rows["platform"]
    assert rows["python"].startswith(platform.python_version())
    assert rows["inkedu"].startswith(inkedu.__version__)
    assert "pyrender-maintained" in rows["packages"] and "pyglet" in rows["packages"]
    # every backend inkedu knows, with its probe's answer (why it failed, if it did)
    for name in backend.KNOWN_BACKENDS:
        ok, detail = backend.probe(name)
        line = next(ln for ln in out.splitlines() if ln.startswith(f"  {name} "))
        assert ("ok" if ok else "fail") == line.split()[1], line
        assert detail[:40] in line
    first = backend.available_backends()[0]
    assert rows["chosen"].strip() == first
    assert rows["GL renderer"].startswith(backend.probe(first)[1])
    assert rows["GL version"].strip()[0].isdigit()
    assert "the ink shaders need 3.30" in rows["GLSL"]
    assert rows["test render"].startswith("ok: sphere, radial")
    assert rows["browser viewer"].startswith("yes" if doctor.browser_viewer()["usable"] else "no")
    assert rows["result"].startswith("OK")


def test_inkedu_script_doctor_json():
    script = Path(sys.executable).with_name("inkedu.exe" if os.name == "nt" else "inkedu")
    if not script.exists():
        script = shutil.which("inkedu")
    assert script, "the inkedu console script is not installed beside this Python"
    done = run_group([str(script), "doctor", "--json"], env=child_env(None))
    assert done.returncode == 0, done.stderr
    rep = json.loads(done.stdout)
    assert rep["ok"] is True and rep["error"] is None
    assert [b["name"] for b in rep["backends"]][: len(rep["order"])] == rep["order"]
    assert {b["name"] for b in rep["backends"]} == set(backend.KNOWN_BACKENDS)
    assert rep["chosen"] in rep["order"]
    assert rep["gl"]["renderer"] and rep["gl"]["version"] and rep["gl"]["glsl"]
    assert rep["render"]["ok"] and 0 < rep["render"]["ink"] < 0.9
    assert rep["glsl_required"] == "3.30"


def test_the_report_lists_the_backends_in_the_order_they_are_tried():
    """INKEDU_GL_BACKENDS=osmesa,egl: those two first, in that order, then the untried ones."""
    done = _doctor("--json", INKEDU_GL_BACKENDS="osmesa,egl")
    rep = json.loads(done.stdout)
    assert rep["order"] == ["osmesa", "egl"] and rep["order_from"] == "INKEDU_GL_BACKENDS"
    rows = [(b["name"], b["tried"]) for b in rep["backends"]]
    assert rows[:2] == [("osmesa", True), ("egl", True)]
    assert {name for name, _ in rows[2:]} == set(backend.KNOWN_BACKENDS) - {"osmesa", "egl"}
    assert not any(tried for _, tried in rows[2:])
    working = [b["name"] for b in rep["backends"][:2] if b["ok"]]
    assert rep["chosen"] == (working[0] if working else None)


def test_doctor_exits_1_and_says_why_when_no_backend_works():
    done = _doctor(INKEDU_GL_BACKENDS=",")
    assert done.returncode == 1, done.stdout + done.stderr
    assert "FAILED" in done.stdout and "INKEDU_GL_BACKENDS=',' names no backend" in done.stdout
    assert "Traceback" not in done.stdout + done.stderr


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="DISPLAY only matters on Linux")
def test_doctor_without_a_display_on_pyglet_names_the_fix():
    env = child_env("pyglet")
    env.pop("DISPLAY", None)
    done = run_group([sys.executable, "-m", "inkedu", "doctor"], env=env)
    assert done.returncode == 1
    assert "chosen         none" in done.stdout
    assert "DISPLAY is not set" in done.stdout and "xvfb-run" in done.stdout


def test_doctor_on_pyglet_under_a_display():
    done = _doctor(backend_name="pyglet")
    assert done.returncode == 0, done.stdout + done.stderr
    rows = _rows(done.stdout)
    assert rows["chosen"].strip() == "pyglet"
    assert "(from INKEDU_GL_BACKENDS)" in rows["backends"]
    assert rows["test render"].startswith("ok")


def test_browser_viewer_needs_anywidget_and_a_front_end(monkeypatch):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name in ("anywidget", "notebook", "jupyterlab") else real(name, *a))
    info = doctor.browser_viewer()
    assert info["usable"] is False
    assert "pip install anywidget" in info["detail"] and "pip install jupyterlab" in info["detail"]
    monkeypatch.setattr(importlib.util, "find_spec", real)
    info = doctor.browser_viewer()
    have = real("anywidget") is not None and (real("jupyterlab") or real("notebook")) is not None
    assert info["usable"] is have


def test_cli_lists_doctor():
    done = run_group([sys.executable, "-m", "inkedu", "--help"], env=child_env(None))
    assert "doctor" in done.stdout
