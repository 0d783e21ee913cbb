"""The tutorials in a real browser: JupyterLab + headless Debian Chromium via Playwright.

``pytest -m browser tests/test_browser.py`` starts JupyterLab on a free localhost
port (token, temporary root with copies of the notebooks), opens a notebook in
headless Chromium, runs all cells through the app's command registry and then
uses the widgets like a person would: drags the stroke-width slider's handle and
drags on the viewer, and checks that the image the browser shows changes. The
orbit frame rate is measured and reported (not asserted); screenshots, decoded
frames, the server log and a ``report.json`` go to ``artifacts/browser/<test>/``.

Tests:

* ``test_harness_fixture_*`` exercise the harness on ``tests/data/``'s small
  fixture notebooks (a ``jupyter_rfb`` viewer; a notebook that raises), so a
  failure there is the harness's, not the tutorials'.
* ``test_notebook4_in_jupyterlab`` is the real thing on
  ``notebooks/04_curvature_modes.ipynb`` with ``INKEDU_NB_FAST=1`` and
  ``INKEDU_NB_SIZE=256`` in the server's (so the kernel's) environment.

What the page must provide (DOM classes from ``widget.add_class``):
``inkedu-viewer`` on the viewer (an ``<img>``, or an element with an ``<img>``
inside: jupyter_rfb or ipywidgets.Image), and ``inkedu-stroke-width`` on the
stroke-width slider (an ipywidgets 8 slider), preferably in the viewer's cell.
"""

from __future__ import annotations

import re
import shutil
import time
from pathlib import Path

import numpy as np
import pytest
from browser_support import (  # tests/ is on sys.path (pytest's rootdir-relative import mode)
    ARTIFACTS,
    REPO,
    LabNotebook,
    chromium,
    image_difference,
    jupyterlab_server,
    require_browser_stack,
    write_report,
)

pytestmark = pytest.mark.browser

DATA = Path(__file__).resolve().parent / "data"
NOTEBOOKS = REPO / "notebooks"
NOTEBOOK4 = "04_curvature_modes.ipynb"
FIXTURE = "harness/browser_fixture.ipynb"
ERROR_FIXTURE = "harness/browser_error_fixture.ipynb"

VIEWER_CLASS = "inkedu-viewer"
STROKE_CLASS = "inkedu-stroke-width"

#: The server's (and so the kernels') environment: small, quick tutorial runs.
SERVER_ENV = {"INKEDU_NB_FAST": "1", "INKEDU_NB_SIZE": "256"}

#: Share of pixels that must change (by more than JPEG noise) for "the image changed".
MIN_CHANGED = 0.002

ERRORISH = re.compile(r"Traceback|\b\w*(Error|Exception)\b")

THREADISH = re.compile(r"EGL_BAD_ACCESS|MakeCurrent|make_current|current thread|different thread", re.I)
THREAD_HINT = (
    "\n(hint: JupyterLab (4.6 here) with ipykernel 7 sends widget comm messages to kernel subshells by default"
    " (setting commsOverSubshells), so widget callbacks such as jupyter_rfb's get_frame run in a"
    " subshell *thread*, not in the thread that ran the cells; an OpenGL context made current in"
    " one thread cannot be used in another. Reproduce the old behaviour with"
    " INKEDU_BROWSER_COMMS_OVER_SUBSHELLS=disabled to confirm.)"
)


def _served_notebooks() -> dict[str, Path]:
    files = {f"harness/{p.name}": p for p in DATA.glob("browser_*fixture.ipynb")}
    if NOTEBOOKS.is_dir():
        for p in NOTEBOOKS.rglob("*"):
            if p.is_file() and ".ipynb_checkpoints" not in p.parts:
                files[str(p.relative_to(NOTEBOOKS))] = p
    return files


@pytest.fixture(scope="module")
def lab_server():
    require_browser_stack()
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    with jupyterlab_server(_served_notebooks(), env=SERVER_ENV, log_dir=ARTIFACTS) as server:
        yield server


@pytest.fixture(scope="module")
def browser(lab_server):
    with chromium() as context:
        yield context


@pytest.fixture
def open_notebook(request, lab_server, browser):
    """``open_notebook(path)`` -> an opened :class:`LabNotebook`; its kernel is stopped afterwards."""
    pages: list[LabNotebook] = []
    artifacts = ARTIFACTS / re.sub(r"[^\w.-]+", "_", request.node.name)
    shutil.rmtree(artifacts, ignore_errors=True)

    def _open(path: str) -> LabNotebook:
        nb = LabNotebook(browser, lab_server, path, artifacts)
        pages.append(nb)
        try:
            nb.open()
        except BaseException:
            nb.screenshot("failure-open")
            raise
        return nb

    yield _open
    for nb in pages:
        nb.close()
    lab_server.shutdown_kernels()


def _report(capsys, record_property, name: str, data: dict) -> None:
    for key in ("fps", "orbit_frames", "run_all_s", "total_s"):
        if key in data:
            record_property(key, data[key])
    line = (f"[browser] {name}: orbit {data.get('fps', float('nan')):.1f} frames/s "
            f"({data.get('orbit_frames')} frames in {data.get('orbit_s', 0):.1f} s, "
            f"{data.get('pointer_moves_per_s', 0):.0f} pointer moves/s), image "
            f"{data.get('image_size')}, run-all {data.get('run_all_s', 0):.1f} s, "
            f"total {data.get('total_s', 0):.1f} s; artifacts: {data.get('artifacts')}")
    with capsys.disabled():
        print("\n" + line)


def _drive_viewer(nb: LabNotebook, *, orbit_s: float = 3.0) -> dict:
    """Run all cells and exercise the viewer; returns measurements. Asserts along the way."""
    t0 = time.monotonic()
    out: dict = {"notebook": nb.path, "artifacts": str(nb.artifacts)}
    try:
        run = nb.run_all(timeout_s=900)
        out["run_all_s"] = round(run["seconds"], 1)
        assert not run["errors"], "error output in the notebook:\n" + "\n\n".join(
            f"cell {e['cell']}: {e['ename']}: {e['evalue']}\n{_strip_ansi(e['traceback'])}" for e in run["errors"]
        )
        assert run["done"] == run["code"], f"not every code cell ran: {run}"

        host = nb.widget(VIEWER_CLASS)
        if nb.is_gl_view(host):  # InkViewer(render="browser" / "auto" with WebGL2): a canvas
            out.update(_drive_gl_viewer(nb, host, orbit_s=orbit_s))
            out["total_s"] = round(time.monotonic() - t0, 1)
            out["steps"] = nb.log
            write_report(nb.artifacts / "report.json", out)
            return out
        img = nb.viewer_image(VIEWER_CLASS)
        first = nb.settled_frame(img)
        _assert_no_errors_shown(nb, "running all cells")
        out["image_size"] = f"{first.pixels.shape[1]}x{first.pixels.shape[0]}"
        first.save(nb.artifacts / "frame-0-initial.png")
        nb.screenshot("viewer", img)
        assert first.pixels.shape[0] > 8 and first.pixels.shape[1] > 8, f"tiny image {first.pixels.shape}"
        assert first.pixels.std() > 1.0, "the viewer shows a blank image"

        # -- the stroke-width slider changes the image
        cell = nb.page.locator(".jp-Cell", has=nb.page.locator(f".{VIEWER_CLASS}")).first
        slider = cell.locator(f".{STROKE_CLASS}").first
        if not slider.count():
            slider = nb.widget(STROKE_CLASS)
        before, after = nb.move_slider(slider)
        out["stroke_width"] = [before, after]
        assert before != after, f"the stroke-width slider did not move ({before!r})"
        stroked = nb.settled_frame(img, changed_from=first, abort=lambda: _bad_outputs(nb))
        stroked.save(nb.artifacts / "frame-1-stroke-width.png")
        nb.screenshot("stroke-width-moved", cell)
        _assert_no_errors_shown(nb, f"moving the stroke-width slider {before} -> {after}")
        diff = image_difference(first, stroked)
        out["stroke_diff"] = diff
        assert diff["changed"] >= MIN_CHANGED, (
            f"moving stroke width {before} -> {after} did not change the image: {diff}")

        # -- dragging on the viewer orbits the mesh
        nb.drag(img, dx=0.25 * img.bounding_box()["width"], dy=0.1 * img.bounding_box()["height"],
                duration_s=0.8)
        orbited = nb.settled_frame(img, changed_from=stroked, abort=lambda: _bad_outputs(nb))
        orbited.save(nb.artifacts / "frame-2-orbit.png")
        nb.screenshot("orbited", img)
        _assert_no_errors_shown(nb, "dragging on the viewer")
        diff = image_difference(stroked, orbited)
        out["orbit_diff"] = diff
        assert diff["changed"] >= MIN_CHANGED, f"dragging on the viewer did not change the image: {diff}"

        # -- interactive frame rate while orbiting (reported, not asserted)
        fps = nb.orbit_fps(img, duration_s=orbit_s)
        out.update(fps=round(fps["fps"], 1), orbit_frames=fps["frames"], orbit_s=round(fps["duration_s"], 2),
                   pointer_moves_per_s=round(fps["moves_per_s"], 1), orbit=fps)
        final = nb.settled_frame(img)
        final.save(nb.artifacts / "frame-3-after-fps-orbit.png")
        nb.screenshot("after-orbit")

        out["stderr_outputs"] = _assert_no_errors_shown(nb, "orbiting for the frame rate")
    except BaseException:
        nb.screenshot("failure")
        out["steps"] = nb.log
        out["console"] = nb.console[-50:]
        write_report(nb.artifacts / "report.json", out)
        raise
    out["total_s"] = round(time.monotonic() - t0, 1)
    out["steps"] = nb.log
    write_report(nb.artifacts / "report.json", out)
    return out


def _drive_gl_viewer(nb: LabNotebook, host, *, orbit_s: float) -> dict:
    """The browser path (a WebGL2 canvas): the slider and a drag change the canvas; frames/s while orbiting."""
    out: dict = {"path": "browser"}
    host = nb.gl_view(VIEWER_CLASS)
    first_stats = nb.wait_gl(host, "a first frame", lambda st: st["frames"] >= 1 and not st["error"])
    first = nb.gl_grab(host)
    out["image_size"] = f"{first.shape[1]}x{first.shape[0]}"
    out["webgl"] = host.evaluate("el => el.inkeduView.info().renderer")
    nb.screenshot("viewer", host)
    _assert_no_errors_shown(nb, "running all cells")
    assert first.std() > 1.0, "the viewer shows a blank canvas"

    cell = nb.page.locator(".jp-Cell", has=nb.page.locator(f".{VIEWER_CLASS}")).first
    slider = cell.locator(f".{STROKE_CLASS}").first
    if not slider.count():
        slider = nb.widget(STROKE_CLASS)
    seq0 = first_stats["seqDrawn"]
    before, after = nb.move_slider(slider)
    out["stroke_width"] = [before, after]
    assert before != after, f"the stroke-width slider did not move ({before!r})"
    nb.wait_gl(host, "the new ramp", lambda st: st["seqDrawn"] != seq0)
    time.sleep(0.5)  # the slider may send a few values: let the last one arrive
    stroked = nb.gl_grab(host)
    changed = float((np.abs(first.astype(int) - stroked.astype(int)).max(axis=2) > 24).mean())
    out["stroke_changed"] = changed
    assert changed >= MIN_CHANGED, f"moving stroke width {before} -> {after} did not change the canvas"
    _assert_no_errors_shown(nb, f"moving the stroke-width slider {before} -> {after}")

    canvas = host.locator("canvas").first
    nb.drag(canvas, dx=0.25 * canvas.bounding_box()["width"], dy=0.1 * canvas.bounding_box()["height"],
            duration_s=0.8)
    orbited = nb.gl_grab(host)
    changed = float((np.abs(stroked.astype(int) - orbited.astype(int)).max(axis=2) > 24).mean())
    out["orbit_changed"] = changed
    assert changed >= MIN_CHANGED, "dragging on the canvas did not change it"
    _assert_no_errors_shown(nb, "dragging on the viewer")

    fps = nb.gl_orbit_fps(host, duration_s=orbit_s)
    out.update(fps=round(fps["fps"], 1), orbit_frames=fps["frames"], orbit_s=round(fps["duration_s"], 2),
               pointer_moves_per_s=round(fps["moves_per_s"], 1), orbit=fps)
    nb.screenshot("after-orbit")
    out["stderr_outputs"] = _assert_no_errors_shown(nb, "orbiting for the frame rate")
    errors = [c for c in nb.console if c.startswith(("error:", "pageerror:"))]
    assert not errors, "JavaScript console errors:\n" + "\n".join(errors[-20:])
    return out


def _assert_no_errors_shown(nb: LabNotebook, when: str) -> list[dict]:
    """No error output in the notebook model, no traceback in any (widget) output, no broken widget.

    Errors raised in widget callbacks (e.g. jupyter_rfb's ``get_frame``) do not reach the
    notebook model: they are printed into Output widgets, so the DOM is checked too.
    Returns the harmless stderr outputs (warnings) for the report.
    """
    errors = nb.error_outputs()
    assert not errors, f"error output after {when}:\n" + "\n\n".join(
        f"cell {e['cell']}: {e['ename']}: {e['evalue']}\n{_strip_ansi(e['traceback'])}" for e in errors)
    problems = nb.dom_problems()
    bad = _bad_outputs(nb, problems)
    if bad:
        nb.screenshot("error-shown")
    hint = ""
    if any(p.get("inWidget") and THREADISH.search(p["text"]) for p in bad):
        hint = THREAD_HINT
    assert not bad, f"error shown in the notebook after {when}:{hint}\n" + "\n\n".join(
        f"[{p['kind']}{' in a widget' if p.get('inWidget') else ''}] {_strip_ansi(p['text'])}" for p in bad)
    return problems


def _bad_outputs(nb: LabNotebook, problems: list[dict] | None = None) -> list[dict]:
    """The shown outputs that are errors: tracebacks / exception names in stderr, broken widgets."""
    problems = nb.dom_problems() if problems is None else problems
    return [p for p in problems if p["kind"] == "widget-error" or ERRORISH.search(p["text"])]


def _strip_ansi(text: str) -> str:
    return re.sub(r"\x1b\[[0-9;]*m", "", text)


# --------------------------------------------------------------------------- harness self-tests


def test_harness_fixture_viewer(open_notebook, capsys, record_property):
    """The harness drives a small jupyter_rfb viewer + slider (tests/data/browser_fixture.ipynb)."""
    nb = open_notebook(FIXTURE)
    out = _drive_viewer(nb, orbit_s=2.0)
    _report(capsys, record_property, "fixture", out)


def test_harness_fixture_reports_errors(open_notebook):
    """A cell that raises is reported with its exception (tests/data/browser_error_fixture.ipynb)."""
    nb = open_notebook(ERROR_FIXTURE)
    run = nb.run_all(timeout_s=300)
    assert [(e["cell"], e["ename"]) for e in run["errors"]] == [(2, "ZeroDivisionError")], run


# --------------------------------------------------------------------------- the tutorial


def test_notebook4_in_jupyterlab(open_notebook, capsys, record_property):
    """Notebook 4 runs in JupyterLab without errors; its viewer reacts to the slider and to drags."""
    if not (NOTEBOOKS / NOTEBOOK4).is_file():
        pytest.fail(f"{NOTEBOOKS / NOTEBOOK4} does not exist: the browser test needs tutorial notebook 4",
                    pytrace=False)
    t0 = time.monotonic()
    nb = open_notebook(NOTEBOOK4)
    out = _drive_viewer(nb, orbit_s=3.0)
    out["total_s"] = round(time.monotonic() - t0, 1)
    _report(capsys, record_property, "notebook 4", out)
