"""Keep the tutorial pairs in step: ``NN_name.py`` (jupytext percent format) ↔ ``NN_name.ipynb``.

The ``.py`` file is the editable source (reviewable diffs, ruff-checked); the
``.ipynb`` beside it is what JupyterLab opens, stored without outputs.  Both
live in ``inkedu/tutorials/`` (``notebooks/`` is a link to it) and ship in the
wheel.  With jupytext installed, JupyterLab saves both files of a pair
(``jupytext.toml``); this tool does the same from the command line and
gives every cell a stable id::

    .venv/bin/python tools/notebooks.py             # .py -> .ipynb (adds missing slugs to the .py)
    .venv/bin/python tools/notebooks.py --check     # exit 1 if a pair differs (what the tests run)
    .venv/bin/python tools/notebooks.py --from-ipynb 03_radial_curvature   # .ipynb -> .py, outputs dropped

Cell ids: each cell's metadata holds a ``slug`` (``# %% slug="setup"`` in
the ``.py``), unique within its notebook; the notebook cell's ``id`` is that
slug, so ids do not change when cells are added or moved.  A cell without a
slug gets one made from its first heading or first line of code.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
import tempfile
from pathlib import Path

import nbformat

ROOT = Path(__file__).resolve().parents[1]
TUTORIALS = ROOT / "inkedu" / "tutorials"
KEEP_METADATA = ("slug", "tags", "jupyter")
KERNELSPEC = {"display_name": "Python 3 (ipykernel)", "language": "python", "name": "python3"}
SLUG = re.compile(r"^[a-z0-9][a-z0-9-]{0,63}$")


def _config(folder: Path):
    from jupytext.config import load_jupytext_config

    cfg = load_jupytext_config(str(folder))
    if cfg is None:
        raise SystemExit(f"no jupytext.toml in {folder}")
    return cfg


def pairs(folder: Path = TUTORIALS) -> list[tuple[Path, Path]]:
    """(``.py``, ``.ipynb``) of every notebook ``NN_*.py`` in ``folder``."""
    return [(py, py.with_suffix(".ipynb")) for py in sorted(folder.glob("[0-9][0-9]_*.py"))]


def slugify(text: str) -> str:
    """A cell slug from its text: the first heading or line, lower case, words joined by '-'."""
    lines = [ln.strip() for ln in text.splitlines() if ln.strip() and not ln.strip().startswith(("%", "#!"))]
    heads = [ln.lstrip("#").strip() for ln in lines if ln.startswith("#")]
    first = heads[0] if heads else (lines[0] if lines else "cell")
    slug = ""
    for word in re.findall(r"[a-z0-9]+", first.lower()):  # whole words, at most 48 characters
        if len(slug) + len(word) + 1 > 48:
            break
        slug = f"{slug}-{word}" if slug else word
    return slug[:48] or "cell"


def _add_slugs(nb) -> bool:
    seen, added = set(), False
    for cell in nb.cells:
        slug = cell.metadata.get("slug")
        if not slug:
            base = slugify(cell.source)
            slug, k = base, 2
            while slug in seen:
                slug, k = f"{base}-{k}", k + 1
            cell.metadata["slug"] = slug
            added = True
        seen.add(slug)
    return added


def problems(nb, name: str) -> list[str]:
    """What is wrong with a source notebook's slugs and solution cells."""
    out, seen = [], set()
    for i, cell in enumerate(nb.cells):
        slug = cell.metadata.get("slug")
        if not slug or not SLUG.match(slug):
            out.append(f"{name}: cell {i} has no valid slug (lower-case letters, digits, '-'): {slug!r}")
        elif slug in seen:
            out.append(f"{name}: slug {slug!r} is used twice")
        seen.add(slug)
        tags = cell.metadata.get("tags", [])
        hidden = cell.metadata.get("jupyter", {}).get("source_hidden", False)
        if "solution" in tags and not hidden:
            out.append(f"{name}: solution cell {slug!r} is not collapsed (jupyter.source_hidden)")
    return out


def to_ipynb(nb, folder: Path = TUTORIALS):
    """The stored notebook made from a source: ids = slugs, kept metadata only, no outputs.

    The notebook metadata holds the kernelspec and the jupytext filters of
    ``jupytext.toml`` (what jupytext's contents manager writes when JupyterLab
    saves the notebook, so a save without a kernel changes nothing).
    """
    cells = []
    for cell in nb.cells:
        meta = {k: cell.metadata[k] for k in sorted(KEEP_METADATA) if k in cell.metadata}  # as JSON stores it
        if cell.cell_type == "markdown":
            c = nbformat.v4.new_markdown_cell(cell.source, metadata=meta)
        elif cell.cell_type == "raw":
            c = nbformat.v4.new_raw_cell(cell.source, metadata=meta)
        else:
            c = nbformat.v4.new_code_cell(cell.source, metadata=meta)
        c["id"] = meta["slug"]
        cells.append(c)
    out = nbformat.v4.new_notebook(cells=cells)
    cfg = _config(folder)
    out.metadata = {"jupytext": {"cell_metadata_filter": cfg.cell_metadata_filter,
                                 "notebook_metadata_filter": cfg.notebook_metadata_filter},
                    "kernelspec": dict(KERNELSPEC), "language_info": {"name": "python"}}
    nbformat.validate(out)
    return out


def ipynb_text(py: Path) -> str:
    """The exact text the ``.ipynb`` of ``py`` should hold."""
    import jupytext

    nb = jupytext.read(py, config=_config(py.parent))
    bad = problems(nb, py.name)
    if bad:
        raise ValueError("; ".join(bad))
    return nbformat.writes(to_ipynb(nb, py.parent)) + "\n"


def py_text(ipynb_nb, folder: Path) -> str:
    """The ``.py`` jupytext writes for a stored notebook: the canonical form of a source.

    jupytext's contents manager (JupyterLab) refuses a pair whose ``.ipynb`` is newer
    than its ``.py`` when the two differ as text, so the source must be exactly this.
    """
    import jupytext

    return jupytext.writes(ipynb_nb, "py:percent", config=_config(folder))


def _write(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def sync(folder: Path = TUTORIALS) -> list[Path]:
    """Write every ``.ipynb`` from its ``.py`` (and missing slugs into the ``.py``); return the files changed."""
    import jupytext

    cfg = _config(folder)
    changed = []
    for py, ipynb in pairs(folder):
        nb = jupytext.read(py, config=cfg)
        _add_slugs(nb)
        bad = problems(nb, py.name)
        if bad:
            raise SystemExit("; ".join(bad))
        canonical = py_text(to_ipynb(nb, folder), folder)
        if py.read_text(encoding="utf-8") != canonical:
            _write(py, canonical)
            changed.append(py)
        text = ipynb_text(py)
        if not ipynb.exists() or ipynb.read_text(encoding="utf-8") != text:
            _write(ipynb, text)
            changed.append(ipynb)
    return changed


def from_ipynb(name: str, folder: Path = TUTORIALS) -> Path:
    """Rewrite ``name.py`` from ``name.ipynb`` (an edit made without jupytext), outputs dropped."""
    ipynb = folder / f"{Path(name).stem}.ipynb"
    nb = nbformat.read(ipynb, as_version=4)
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs, cell.execution_count = [], None
        if "id" in cell and "slug" not in cell.metadata and SLUG.match(str(cell["id"])):
            cell.metadata["slug"] = cell["id"]
    _add_slugs(nb)
    py = ipynb.with_suffix(".py")
    _write(py, py_text(to_ipynb(nb, folder), folder))
    return py


def differences(folder: Path = TUTORIALS) -> list[str]:
    """Why each pair in ``folder`` is out of step (empty: all in step)."""
    import jupytext

    cfg = _config(folder)
    out = []
    for py, ipynb in pairs(folder):
        if not ipynb.exists():
            out.append(f"{ipynb.name} is missing")
            continue
        src = jupytext.read(py, config=cfg)
        out += problems(src, py.name)
        try:
            want = ipynb_text(py)
        except ValueError:
            continue
        if py.read_text(encoding="utf-8") != py_text(to_ipynb(src, folder), folder):
            out.append(f"{py.name} is not in the form jupytext writes (blank lines, cell headers)")
        have = ipynb.read_text(encoding="utf-8")
        if have == want:
            continue
        stored = nbformat.reads(have, as_version=4)
        expect = nbformat.reads(want, as_version=4)
        if len(stored.cells) != len(expect.cells):
            out.append(f"{ipynb.name} has {len(stored.cells)} cells, {py.name} {len(expect.cells)}")
            continue
        for i, (a, b) in enumerate(zip(stored.cells, expect.cells)):
            for key in ("cell_type", "id", "source", "metadata", "outputs", "execution_count"):
                if a.get(key) != b.get(key):
                    out.append(f"{ipynb.name}: cell {i} ({b.get('id')}) differs from {py.name} in its {key}")
                    break
        if not out or not out[-1].startswith(ipynb.name):
            out.append(f"{ipynb.name} differs from {py.name} in its notebook metadata or formatting")
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--check", action="store_true", help="exit 1 if a pair is out of step")
    p.add_argument("--from-ipynb", metavar="NAME", help="rewrite NAME.py from NAME.ipynb")
    args = p.parse_args(argv)
    if args.from_ipynb:
        print("wrote", from_ipynb(args.from_ipynb))
        return 0
    if args.check:
        diff = differences()
        for d in diff:
            print(d)
        if diff:
            print("out of step: run .venv/bin/python tools/notebooks.py (or make notebooks)")
        return 1 if diff else 0
    for path in sync():
        print("wrote", path.relative_to(ROOT))
    return 0


if __name__ == "__main__":
    sys.exit(main())
