"""The viewer in a real browser: browser path (WebGL2) against kernel path (jupyter_rfb), in one run.

One notebook shows the same mesh twice in JupyterLab in headless Chromium:
``InkViewer(render="browser")`` (the ink shaders in the page, WebGL2) and
``InkViewer(render="kernel")`` (InkRenderer on the server, frames as images).
For each, interleaved trial by trial so load spikes hit both alike:

* **orbit frames/s**: the pointer circles on the view at about 60 moves/s for
  ``--orbit`` seconds; frames counted where they appear (the canvas's draws;
  the image's new frames);
* **ramp-slider latency**: a key press on the stroke-width slider until the
  view shows the new ramp (the canvas's draw of the new state; the image's
  next frame), page clock, median over ``--trials``;
* **kernel CPU**: CPU seconds the kernel process used per second of orbit
  (what thirty students orbiting cost the server).

Which rasteriser ran is printed: the page's WebGL renderer (SwiftShader on a
machine without a GPU) and the kernel's OpenGL (llvmpipe). Run::

    python bench/viewer.py                      # koala_100k (or rock_150k), 512²
    python bench/viewer.py --size 256 --mesh rock --orbit 3 --trials 5 --json out.json

A benchmark, not a test: numbers depend on the machine and its load (printed).
"""

from __future__ import annotations

import argparse
import json
import platform
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

from _common import ROOT, inkedu, load_average

sys.path.insert(0, str(ROOT / "tests"))
import nbformat  # noqa: E402
from browser_support import LabNotebook, chromium, jupyterlab_server  # noqa: E402

_KEY_CLOCK = """() => { window.__inkKeys = [];
  document.addEventListener('keydown', e => window.__inkKeys.push(performance.now()), true); }"""

_IMG_CLOCK = """(img) => { window.__inkSrc = [];
  new MutationObserver(ms => ms.forEach(m => m.attributeName === 'src' && window.__inkSrc.push(performance.now())))
    .observe(img, {attributes: true, attributeFilter: ['src']}); }"""


def _notebook(mesh_expr: str, size: int, mode: str) -> nbformat.NotebookNode:
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3 (ipykernel)", "language": "python"}
    nb.cells = [nbformat.v4.new_code_cell(c) for c in (
        f"import os, inkedu\nfrom inkedu.widgets import InkViewer\nmesh = {mesh_expr}\n"
        f"gl = InkViewer(mesh, mode={mode!r}, width={size}, height={size}, render='browser')\ngl",
        f"kv = InkViewer(mesh, mode={mode!r}, width={size}, height={size}, render='kernel')\nkv",
    )]
    return nb


def _cpu(nb) -> float:
    t = nb.kernel_json("list(os.times())[:2]")
    return t[0] + t[1]


def _press_and_wait(nb, slider, seen, timeout_s=30.0):
    """Press ArrowRight on a slider's handle; wait until ``seen(t_press)`` gives a time; latency in ms."""
    handle = slider.locator(".noUi-handle").first
    handle.focus()
    n = nb.page.evaluate("() => window.__inkKeys.length")
    nb.page.keyboard.press("ArrowRight")
    t_key = nb.page.evaluate(f"() => window.__inkKeys[{n}]")
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        t = seen(t_key)
        if t is not None:
            return t - t_key
        time.sleep(0.01)
    return float("nan")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--mesh", default=None, help="bundled name (default: koala_100k from shared/, else rock_150k)")
    ap.add_argument("--mode", default="radial")
    ap.add_argument("--orbit", type=float, default=4.0, help="seconds of orbiting per trial")
    ap.add_argument("--trials", type=int, default=5)
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args(argv)

    koala = inkedu.data.shared_mesh_path("koala_100k.obj")
    if args.mesh:
        mesh_expr, label = f"inkedu.data.load({args.mesh!r})", args.mesh
    elif koala:
        mesh_expr, label = f"inkedu.load_mesh({str(koala)!r})", "koala_100k"
    else:
        mesh_expr, label = "inkedu.data.load('rock_150k')", "rock_150k"
    tmp = Path(tempfile.mkdtemp(prefix="inkedu-bench-viewer-"))
    nbformat.write(_notebook(mesh_expr, args.size, args.mode), tmp / "bench_viewer.ipynb")
    res = {"browser": {"fps": [], "latency_ms": [], "cpu_per_s": []},
           "kernel": {"fps": [], "latency_ms": [], "cpu_per_s": []}}
    try:
        with jupyterlab_server({"bench_viewer.ipynb": tmp / "bench_viewer.ipynb"}, log_dir=tmp) as server, \
                chromium() as context:
            nb = LabNotebook(context, server, "bench_viewer.ipynb", tmp / "artifacts")
            nb.open()
            run = nb.run_all(timeout_s=600)
            if run["errors"]:
                raise SystemExit(f"the notebook failed: {run['errors']}")
            hosts = nb.page.locator(".inkedu-viewer")
            gl_host = nb.gl_view()
            nb.wait_gl(gl_host, "a first frame", lambda st: st["frames"] >= 1, timeout_s=120)
            img = hosts.nth(1).locator("img").first
            img.wait_for(state="attached")
            sliders = nb.page.locator(".inkedu-stroke-width")
            gl_slider, k_slider = sliders.nth(0), sliders.nth(1)
            nb.page.evaluate(_KEY_CLOCK)
            img.evaluate(_IMG_CLOCK)
            faces = nb.kernel_json("len(mesh.faces)")
            webgl = gl_host.evaluate("el => el.inkeduView.info().renderer")
            kernel_gl = nb.kernel_json("kv._ink_renderer.gl_renderer")

            def gl_seen(t_key):
                st = nb.gl_stats(gl_host)
                times = [t for t in st["seqDrawnAt"].values() if t > t_key]
                return min(times) if times else None

            def img_seen(t_key):
                times = nb.page.evaluate("() => window.__inkSrc")
                later = [t for t in times if t > t_key]
                return later[0] if later else None

            for trial in range(args.trials):
                for path in ("browser", "kernel") if trial % 2 == 0 else ("kernel", "browser"):
                    c0 = _cpu(nb)
                    if path == "browser":
                        o = nb.gl_orbit_fps(gl_host, duration_s=args.orbit)
                    else:
                        o = nb.orbit_fps(img, duration_s=args.orbit)
                    res[path]["cpu_per_s"].append((_cpu(nb) - c0) / o["duration_s"])
                    res[path]["fps"].append(o["fps"])
                    time.sleep(1.0)  # let the last frames and camera syncs drain
                    lat = _press_and_wait(nb, gl_slider if path == "browser" else k_slider,
                                          gl_seen if path == "browser" else img_seen)
                    res[path]["latency_ms"].append(lat)
                    time.sleep(0.5)
                print(f"trial {trial + 1}/{args.trials}: " + ", ".join(
                    f"{p} {res[p]['fps'][-1]:.1f} fps / {res[p]['latency_ms'][-1]:.0f} ms" for p in res),
                    flush=True)
            kernel_renders = nb.kernel_json("[gl.render_count, kv.render_count]")
            nb.close()
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    med = {p: {k: statistics.median(v) for k, v in d.items()} for p, d in res.items()}
    print(f"\nInkViewer in JupyterLab, headless Chromium: {label} ({faces:,} triangles), {args.mode}, "
          f"{args.size}², {args.trials} interleaved trials, {args.orbit:g} s orbits")
    print(f"machine: {platform.processor() or platform.machine()}, load average {load_average()} (shared)")
    print(f"browser path rasteriser: {webgl}")
    print(f"kernel path rasteriser:  {kernel_gl}")
    print(f"kernel renders during the run: browser viewer {kernel_renders[0]}, kernel viewer {kernel_renders[1]}\n")
    print("| path | orbit frames/s (median) | ramp slider → pixels, ms (median) | kernel CPU s per orbit s |")
    print("| --- | --- | --- | --- |")
    for p in ("browser", "kernel"):
        m = med[p]
        print(f"| {p} | {m['fps']:.1f} | {m['latency_ms']:.0f} | {m['cpu_per_s']:.2f} |")
    ratio = med["browser"]["fps"] / med["kernel"]["fps"] if med["kernel"]["fps"] > 0 else float("inf")
    print(f"\nbrowser / kernel orbit frame rate: {ratio:.2f}x")
    if args.json:
        args.json.write_text(json.dumps({"mesh": label, "faces": faces, "size": args.size, "mode": args.mode,
                                         "webgl": webgl, "kernel_gl": kernel_gl, "trials": res, "median": med,
                                         "kernel_renders": kernel_renders, "load": load_average()}, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
