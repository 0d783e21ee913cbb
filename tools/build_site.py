"""Browse the tutorials without running them: execute the series and write HTML with outputs.

::

    .venv/bin/python tools/build_site.py                 # -> out/site/index.html + one page per notebook
    .venv/bin/python tools/build_site.py --fast          # small renders (INKEDU_NB_FAST=1), as CI runs them
    .venv/bin/python tools/build_site.py --only 03       # one notebook

``make html`` runs the first.  The notebooks are executed in a temporary copy
of the series (``inkedu.teaching.copy_tutorials``), so the stored ``.ipynb``
files stay without outputs; figures are embedded in the pages (PNG data
URIs); a viewer shown with ``T.live`` appears as a still of its first frame,
other widgets as a note that they need a kernel.  Every file is written to a
temporary name and renamed.
"""

from __future__ import annotations

import argparse
import html
import os
import re
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import nbformat  # noqa: E402

OUT = ROOT / "out" / "site"


def execute(path: Path, cwd: Path, timeout: int = 900):
    """Run a notebook top to bottom (in ``cwd``); return it with outputs and the seconds it took."""
    from nbclient import NotebookClient

    nb = nbformat.read(path, as_version=4)
    client = NotebookClient(nb, kernel_name="python3", timeout=timeout, allow_errors=False,
                            resources={"metadata": {"path": str(cwd)}})
    t0 = time.perf_counter()
    client.execute()
    return nb, time.perf_counter() - t0


WIDGET = "application/vnd.jupyter.widget-view+json"
NO_KERNEL = ("<p><em>An interactive widget: run the notebook (<code>jupyter lab</code>) "
             "to use it.</em></p>")


def static_widgets(nb):
    """Outputs a page without a kernel can show: a widget's still (``T.live``) or a short note.

    Widgets need a running kernel; a widget output that carries a PNG still keeps
    only the still, one without gets a note, and jupyter_rfb's invisible helper
    output (``RFBOutputContext``) and progress bars are dropped.
    """
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        kept = []
        for out in cell.outputs:
            data = out.get("data", {})
            if WIDGET in data:
                text = str(data.get("text/plain", ""))
                if text.startswith("RFBOutputContext") or "%|" in text:  # rfb's helper, a tqdm bar
                    continue
                if "image/png" in data:
                    out["data"] = {"image/png": data["image/png"]}
                else:
                    out["data"] = {"text/html": NO_KERNEL}
            kept.append(out)
        cell.outputs = kept
    nb.metadata.pop("widgets", None)
    return nb


def to_html(nb) -> str:
    """One notebook as a stand-alone HTML page (JupyterLab look, images embedded)."""
    from nbconvert import HTMLExporter

    body, _ = HTMLExporter(template_name="lab").from_notebook_node(static_widgets(nb))
    return body


def summary(nb) -> tuple[str, str]:
    """(title, the 'What you will learn' bullets as HTML) from a notebook's first cell."""
    import mistune

    first = nb.cells[0].source if nb.cells else ""
    title = next((ln.lstrip("# ").strip() for ln in first.splitlines() if ln.startswith("# ")), "notebook")
    learn = first.split("**What you will learn**", 1)[-1] if "**What you will learn**" in first else ""
    bullets = []
    for ln in learn.strip().splitlines():  # the bullet list: "* ..." lines and their indented continuations
        if ln.startswith("* ") or (bullets and ln.startswith("  ")):
            bullets.append(ln)
        elif bullets:
            break
    return title, mistune.html("\n".join(bullets)) if bullets else ""


def index_html(entries) -> str:
    """The index page: one entry per notebook with its title, what it teaches and its run time."""
    items = []
    for name, title, learn, seconds in entries:
        items.append(f"<li><h2><a href='{html.escape(name)}'>{html.escape(title)}</a></h2>"
                     f"<div class='learn'>{learn}</div>"
                     f"<p class='meta'>executed in {seconds:.0f} s</p></li>")
    mathjax = ("<script>window.MathJax={tex:{inlineMath:[['$','$']],displayMath:[['$$','$$']]}};</script>"
               "<script async src='https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-chtml.js'></script>")
    return ("<!doctype html><html><head><meta charset='utf-8'><title>inkedu tutorials</title>" + mathjax +
            "<style>body{font-family:system-ui,sans-serif;max-width:52em;margin:2em auto;padding:0 1em;"
            "line-height:1.45}li{list-style:none;margin:0 0 1.5em}h2{margin:.2em 0}"
            ".meta{color:#777;font-size:.85em}</style></head><body>"
            "<h1>inkedu tutorials</h1><p>The series executed, with its outputs: read it here, run it with "
            "<code>inkedu tutorials DIR</code> and <code>jupyter lab DIR</code>.</p>"
            f"<ol>{''.join(items)}</ol></body></html>\n")


def _write(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def build(out: Path = OUT, only=None, fast=False) -> list[Path]:
    """Execute the series and write ``out/NN_name.html`` and ``out/index.html``; return the pages."""
    from inkedu.teaching import copy_tutorials

    if fast:
        os.environ.setdefault("INKEDU_NB_FAST", "1")
    os.environ.setdefault("MPLBACKEND", "module://matplotlib_inline.backend_inline")
    pages, entries = [], []
    with tempfile.TemporaryDirectory(prefix="inkedu-site-") as tmp:
        work = Path(tmp)
        os.environ.setdefault("INKEDU_NB_OUT", str(work / "figures"))
        (work / "figures").mkdir()
        copies = [p for p in copy_tutorials(work, force=True) if p.suffix == ".ipynb"]
        for path in sorted(copies):
            if only and not any(path.name.startswith(o) for o in only):
                continue
            nb, seconds = execute(path, work)
            page = out / f"{path.stem}.html"
            _write(page, to_html(nb))
            title, learn = summary(nb)
            entries.append((page.name, title, learn, seconds))
            pages.append(page)
            print(f"{page.relative_to(ROOT) if page.is_relative_to(ROOT) else page}  ({seconds:.0f} s)")
    if not only:
        _write(out / "index.html", index_html(entries))
        pages.append(out / "index.html")
    return pages


def images_in(page_html: str) -> int:
    """How many embedded PNG images a page holds."""
    return len(re.findall(r"data:image/png;base64,", page_html))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", type=Path, default=OUT, help=f"output folder (default {OUT.relative_to(ROOT)})")
    p.add_argument("--only", action="append", metavar="NN", help="only notebooks starting with NN (repeatable)")
    p.add_argument("--fast", action="store_true", help="small renders (INKEDU_NB_FAST=1)")
    args = p.parse_args(argv)
    build(args.out, args.only, args.fast)
    return 0


if __name__ == "__main__":
    sys.exit(main())
