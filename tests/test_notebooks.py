"""The tutorial notebooks: editable pairs, stored clean, structured as lessons, and they run.

The series lives in ``inkedu/tutorials/`` (``notebooks/`` links to it): each
notebook is a pair, ``NN_name.py`` (jupytext percent format, the source) and
``NN_name.ipynb`` (stored without outputs), kept in step by
``tools/notebooks.py``.

Execution uses nbclient with the ``python3`` kernel (the venv's own
interpreter; a fresh venv needs nothing but ``ipykernel``).  The series is
first copied out with :func:`inkedu.teaching.copy_tutorials` — what ``inkedu
tutorials DIR`` does for a pip user — and runs in that copy, so nothing may
depend on the repository checkout.  The kernel inherits ``INKEDU_NB_FAST=1``
and ``INKEDU_NB_SIZE`` (small renders, few timed frames).  Each executed
notebook is also turned into the HTML page ``make html`` writes.

``INKEDU_NB_BUDGET_S`` (default 240) bounds the whole series' wall time.
"""

from __future__ import annotations

import ast
import importlib.util
import os
import re
import shutil
import time
from pathlib import Path

import nbformat
import pytest

from inkedu.exercises import EXERCISES
from inkedu.teaching import copy_tutorials, tutorials_dir

ROOT = Path(__file__).resolve().parents[1]
NB_DIR = tutorials_dir()
NOTEBOOKS = sorted(NB_DIR.glob("[0-9][0-9]_*.ipynb"))
EXPECTED = ["01_cartoon_shading", "02_ln_texture_mapping", "03_radial_curvature", "04_curvature_modes",
            "05_your_mesh_and_figures"]
BUDGET_S = float(os.environ.get("INKEDU_NB_BUDGET_S", "240"))
FAST_ENV = {"INKEDU_NB_FAST": "1", "INKEDU_NB_SIZE": os.environ.get("INKEDU_NB_SIZE", "128"),
            "MPLBACKEND": "module://matplotlib_inline.backend_inline"}

_TIMES: dict[str, float] = {}


def _tool(name):
    spec = importlib.util.spec_from_file_location(f"_tools_{name}", ROOT / "tools" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _read(path):
    return nbformat.read(path, as_version=4)


def _code(nb):
    return [c for c in nb.cells if c.cell_type == "code"]


# ---------------------------------------------------------------- the files
def test_the_series_and_its_sources():
    assert [p.stem for p in NOTEBOOKS] == EXPECTED
    assert sorted(p.stem for p in NB_DIR.glob("[0-9][0-9]_*.py")) == EXPECTED
    assert (NB_DIR / "jupytext.toml").is_file()
    assert not (ROOT / "notebooks" / "_build.py").exists()
    assert (ROOT / "notebooks").resolve() == NB_DIR.resolve(), "notebooks/ should be the link to inkedu/tutorials"


def test_every_pair_holds_the_same_cells():
    """tools/notebooks.py --check: each .ipynb is exactly what its .py source gives."""
    diff = _tool("notebooks").differences()
    assert diff == [], "\n".join(diff)


def test_pair_check_catches_an_edit(tmp_path):
    """An edited source, a cell lost from the .ipynb, a duplicate slug: all reported; sync repairs them."""
    tool = _tool("notebooks")
    for f in ("01_cartoon_shading.py", "01_cartoon_shading.ipynb", "jupytext.toml"):
        shutil.copy(NB_DIR / f, tmp_path / f)
    assert tool.differences(tmp_path) == []
    py = tmp_path / "01_cartoon_shading.py"
    py.write_text(py.read_text().replace("Lambert's cosine law", "Lambert's law"))
    assert any("cell" in d and "source" in d for d in tool.differences(tmp_path))
    # a new cell without a slug (as JupyterLab would add it) gets one, and the pair is written
    py.write_text(py.read_text() + "\n# %%\nprint('a new cell')\n")
    changed = tool.sync(tmp_path)
    assert {p.name for p in changed} == {"01_cartoon_shading.py", "01_cartoon_shading.ipynb"}
    assert tool.differences(tmp_path) == []
    assert 'slug="print-a-new-cell"' in py.read_text()
    # a duplicated slug is refused
    py.write_text(py.read_text().replace('slug="print-a-new-cell"', 'slug="setup"'))
    assert any("used twice" in d for d in tool.differences(tmp_path))


def test_jupyterlab_opens_and_saves_a_pair(tmp_path):
    """jupytext's contents manager (what JupyterLab uses here) opens each notebook even when its
    .ipynb is newer than its .py, keeps the cell ids, and saving it leaves the pair in step."""
    import asyncio

    from jupyter_server.services.contents.largefilemanager import AsyncLargeFileManager
    from jupytext.async_contentsmanager import build_async_jupytext_contents_manager_class

    copy_tutorials(tmp_path)
    for p in tmp_path.glob("*.ipynb"):
        os.utime(p, (time.time() + 5, time.time() + 5))     # the .ipynb newer than its .py
    cm = build_async_jupytext_contents_manager_class(AsyncLargeFileManager)(root_dir=str(tmp_path))

    async def open_and_save(name):
        model = await cm.get(name)
        await cm.save({"type": "notebook", "format": "json", "content": model["content"]}, name)
        return model["content"]

    for path in NOTEBOOKS:
        nb = asyncio.run(open_and_save(path.name))
        assert [c["id"] for c in nb.cells] == [c["id"] for c in _read(path).cells]
    assert _tool("notebooks").differences(tmp_path) == []


def test_slugs():
    tool = _tool("notebooks")
    assert tool.slugify("## Exercise 2 — a ramp with exactly four tones") == "exercise-2-a-ramp-with-exactly-four-tones"
    assert tool.slugify("%matplotlib inline\nimport numpy as np") == "import-numpy-as-np"
    assert tool.slugify("") == "cell"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_stored_without_outputs_and_with_stable_ids(path):
    nb = _read(path)
    nbformat.validate(nb)
    assert nb.metadata["kernelspec"]["name"] == "python3"
    ids = [c["id"] for c in nb.cells]
    assert len(set(ids)) == len(ids)
    for cell in nb.cells:
        assert cell["id"] == cell.metadata["slug"], "a cell id is its slug, not its position"
        assert not re.fullmatch(r"\d+-\d+", cell["id"])
    for cell in _code(nb):
        assert cell.outputs == [], f"{path.name}: a code cell has stored outputs"
        assert cell.execution_count is None, f"{path.name}: stored execution count"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_lesson_structure(path):
    """Learning goals first, formulas, exercises with self-checks, solutions last, tagged and collapsed."""
    nb = _read(path)
    first = nb.cells[0]
    assert first.cell_type == "markdown" and "What you will learn" in first.source
    text = "\n".join(c.source for c in nb.cells)
    assert "$" in text, "no formula"
    assert "Exercise" in text
    assert "inkedu" in nb.cells[1].source and "nb_settings" in nb.cells[1].source
    heads = [i for i, c in enumerate(nb.cells) if c.cell_type == "markdown" and "## Solutions" in c.source]
    assert len(heads) == 1, "one Solutions section"
    before, after = nb.cells[:heads[0]], nb.cells[heads[0] + 1:]
    solutions = [c for c in after if c.cell_type == "code"]
    assert solutions and all("solution" in c.metadata.get("tags", []) for c in solutions)
    assert all(c.metadata.get("jupyter", {}).get("source_hidden") for c in solutions)
    assert not any("solution" in c.metadata.get("tags", []) for c in before)
    # every exercise is checked in the lesson and re-checked in its solution
    checked = [n for c in _code(nb) for n in re.findall(r'X\.check\("(\w+)"', c.source)]
    in_lesson = {n for c in before if c.cell_type == "code" for n in re.findall(r'X\.check\("(\w+)"', c.source)}
    in_solutions = {n for c in solutions for n in re.findall(r'X\.check\("(\w+)"', c.source)}
    assert checked and in_lesson == in_solutions


def test_every_exercise_is_registered_and_used():
    used = {}
    for path in NOTEBOOKS:
        for c in _code(_read(path)):
            for name in re.findall(r'X\.check\("(\w+)"', c.source):
                used.setdefault(name, set()).add(path.name[:2])
    assert set(used) == set(EXERCISES), "an exercise is checked but not registered, or registered but unused"
    for name, nbs in used.items():
        assert nbs == {EXERCISES[name].notebook}, f"{name} is checked in notebook {nbs}"


@pytest.mark.parametrize("path", sorted(NB_DIR.glob("[0-9][0-9]_*.py")), ids=lambda p: p.stem)
def test_notebooks_find_their_data_in_the_package(path):
    """No path into a repository checkout: meshes come from inkedu.data (shared meshes optional)."""
    src = path.read_text(encoding="utf-8")
    ast.parse(src)  # the source is plain Python (magics are comments)
    for bad in ("../", "notebooks/", "data.path(", "data_dir(", "__file__", "/work/"):
        assert bad not in src, f"{path.name} refers to {bad!r}"
    for line in src.splitlines():
        if "shared_mesh_path(" in line and "inkedu.load_mesh(inkedu.data.shared_mesh_path" not in line:
            assert " or " in line or line.lstrip().startswith(("if ", "MESH_FILE")), \
                f"{path.name}: a shared mesh without a fallback: {line.strip()}"


# ---------------------------------------------------------------- running them
def _execute(path, cwd):
    from nbclient import NotebookClient

    nb = _read(path)
    client = NotebookClient(nb, kernel_name="python3", timeout=300, allow_errors=False,
                            resources={"metadata": {"path": str(cwd)}})
    t0 = time.perf_counter()
    client.execute()
    elapsed = time.perf_counter() - t0
    errors = [o for c in _code(nb) for o in c.outputs if o.output_type == "error"]
    assert not errors, f"{path.name}: {errors[0]['ename']}: {errors[0]['evalue']}"
    stderr = "".join(o.get("text", "") for c in _code(nb) for o in c.outputs
                     if o.output_type == "stream" and o.name == "stderr")
    assert "Traceback" not in stderr, stderr
    return nb, elapsed


@pytest.fixture(scope="module")
def copied(tmp_path_factory):
    """The series as a pip user gets it: ``inkedu tutorials DIR``, outside the repository."""
    dest = tmp_path_factory.mktemp("inkedu-tutorials")
    copy_tutorials(dest, force=True)
    return dest


@pytest.fixture
def fast_env(monkeypatch, tmp_path):
    for k, v in FAST_ENV.items():
        monkeypatch.setenv(k, v)
    monkeypatch.setenv("INKEDU_NB_OUT", str(tmp_path))


@pytest.mark.notebooks
@pytest.mark.gl
@pytest.mark.slow
@pytest.mark.parametrize("name", EXPECTED)
def test_notebook_executes(name, copied, fast_env):
    nb, elapsed = _execute(copied / f"{name}.ipynb", copied)
    _TIMES[name] = elapsed
    print(f"{name}: {elapsed:.1f} s")
    # the self-checks ran with the solutions: each solution cell says "Correct"
    for c in _code(nb):
        if "solution" in c.metadata.get("tags", []) and "X.check(" in c.source:
            text = "".join(o.get("text", "") for o in c.outputs if o.output_type == "stream")
            assert text.count("Correct") == c.source.count("X.check("), f"{name}: {c['id']} did not pass its checks"
    # and the exercise cells, still unanswered, only remind
    for c in _code(nb):
        if "X.check(" in c.source and "solution" not in c.metadata.get("tags", []):
            text = "".join(o.get("text", "") for o in c.outputs if o.output_type == "stream")
            assert text.count("Not answered yet") == c.source.count("X.check(") and "Correct" not in text, c["id"]
    # the page `make html` writes: figures embedded, no widget left without a still or a note
    site = _tool("build_site")
    page = site.to_html(nb)
    assert site.images_in(page) >= 3, f"{name}: the HTML page has too few figures"
    assert "RFBOutputContext" not in page


@pytest.mark.notebooks
@pytest.mark.gl
@pytest.mark.slow
def test_series_within_budget(copied, fast_env):
    """The whole series in at most INKEDU_NB_BUDGET_S seconds (4 minutes in CI).

    Uses the times of the notebooks already executed in this session and
    executes the others now (when this test is run on its own)."""
    for name in EXPECTED:
        if name not in _TIMES:
            _TIMES[name] = _execute(copied / f"{name}.ipynb", copied)[1]
    total = sum(_TIMES.values())
    print("notebook times:", {k: round(v, 1) for k, v in _TIMES.items()}, f"total {total:.1f} s")
    assert total <= BUDGET_S, f"the series took {total:.0f} s > {BUDGET_S:.0f} s"


def test_site_index_and_summary():
    """The index page lists each notebook with its title and what it teaches."""
    site = _tool("build_site")
    nb = _read(NOTEBOOKS[1])
    title, learn = site.summary(nb)
    assert title.startswith("2 · L·n texture mapping") and "<li>" in learn
    page = site.index_html([("02_ln_texture_mapping.html", title, learn, 3.0)])
    assert "href='02_ln_texture_mapping.html'" in page and "executed in 3 s" in page
