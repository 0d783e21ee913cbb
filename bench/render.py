"""Frame-time benchmark of the ink renderer against a plain pyrender render.

For each mesh and image size, the camera orbits the mesh; at every camera
position every ink mode is rendered once and so is the same mesh through
pyrender's default shader (same context, size and antialiasing, colour
readback only). Modes are interleaved frame by frame, so a load spike from
other processes hits all of them alike; the table reports the median over
the orbit (after warm-up) of the wall time of one ``render`` call including
the colour readback, the fps, and the ratio to the plain render.

Meshes: ``../shared/meshes/koala_100k.obj`` (100K triangles) and the bundled
generated ``rock_150k`` (150K). Run::

    python bench/render.py                  # 512² and 1024², AA off, 30 frames
    python bench/render.py --sizes 512 --frames 15 --aa
    python bench/render.py --sizes 512 --styles line wash --modes radial mean
    python bench/render.py --json out.json

Targets (2-core CPU, Mesa llvmpipe, 512², AA off): radial >= 40 fps at 100K
triangles, view-independent modes >= 35 fps at 150K, every mode <= 1.2x plain,
a ``wash`` frame <= 1.5x a ``line`` frame. Besides the wall time, the process
CPU time per frame (llvmpipe's threads included) is reported: on a machine
shared with other jobs it is the steadier of the two.
This is a benchmark, not a test: numbers depend on the machine and its load
(printed with the results).
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import sys
import time

from _common import inkedu, load_average, median, shared_mesh, timed

MODES = inkedu.modes.NAMES
VIEW_INDEPENDENT = tuple(n for n in MODES if inkedu.modes.get(n).needs_curvature
                         and not inkedu.modes.get(n).view_dependent)


def meshes(names):
    out = []
    for name in names:
        if name == "koala_100k":
            m = shared_mesh("koala_100k.obj")
            if m is None:
                print("(../shared/meshes/koala_100k.obj not found; skipped)", file=sys.stderr)
                continue
        else:
            m = inkedu.data.load(name)
        out.append((name, m))
    return out


def _mode_style(m, overrides):
    """'radial+outline' = radial with outline_px=1.5; 'radial+sc' = with the suggestive overlay."""
    base, _, extra = m.partition("+")
    st = dict(overrides)
    if extra == "outline":
        st["outline_px"] = 1.5
    elif extra == "sc":
        st["suggestive"] = True
    elif extra:
        raise SystemExit(f"unknown mode suffix {extra!r}")
    return base, st


def _cpu_timed(fn):
    """(wall ms, process CPU ms) of fn(): the CPU time counts llvmpipe's threads too and is
    less disturbed by other processes on a shared machine than the wall time."""
    c = time.process_time()
    ms, out = timed(fn)
    return ms, (time.process_time() - c) * 1000.0, out


def bench_one(renderer, mesh, frames, warmup, modes, styles=("line",), cpu=None, **overrides):
    """Median ms per frame for every (mode, style) and for plain pyrender, interleaved per camera.

    ``cpu``, a dict, receives the median process CPU ms per key as well.
    """
    keys = [(m, st) for st in styles for m in modes]
    times = {k: [] for k in keys}
    times["plain"] = []
    cpus = {k: [] for k in times}
    for m, st in keys:  # upload + curvature + auto gains outside the timing
        base, kw = _mode_style(m, overrides)
        renderer.render(mesh, mode=base, camera=inkedu.orbit(mesh), style=st, **kw)
    renderer.render_plain(mesh, camera=inkedu.orbit(mesh))
    for i in range(warmup + frames):
        cam = inkedu.orbit(mesh, azimuth=360.0 * i / max(frames, 1), elevation=15.0)
        for m, st in keys:
            base, kw = _mode_style(m, overrides)
            ms, cms, _ = _cpu_timed(lambda b=base, s=st, k=kw, c=cam: renderer.render(mesh, mode=b, camera=c,
                                                                                       style=s, **k))
            if i >= warmup:
                times[(m, st)].append(ms)
                cpus[(m, st)].append(cms)
        ms, cms, _ = _cpu_timed(lambda c=cam: renderer.render_plain(mesh, camera=c))
        if i >= warmup:
            times["plain"].append(ms)
            cpus["plain"].append(cms)
    if cpu is not None:
        cpu.update({k: median(v) for k, v in cpus.items()})
    return {k: median(v) for k, v in times.items()}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--meshes", nargs="+", default=["koala_100k", "rock_150k"])
    ap.add_argument("--sizes", nargs="+", type=int, default=[512, 1024])
    ap.add_argument("--frames", type=int, default=30)
    ap.add_argument("--warmup", type=int, default=3)
    ap.add_argument("--aa", action="store_true", help="4x MSAA (default off)")
    ap.add_argument("--modes", nargs="+", default=list(MODES),
                    help="modes; 'radial+sc' adds the suggestive overlay, 'radial+outline' the outline pass")
    ap.add_argument("--styles", nargs="+", default=["line"], help="InkStyle presets (default: line)")
    ap.add_argument("--per-view", default="gpu", choices=("gpu", "cpu"))
    ap.add_argument("--json", help="also write the results here")
    a = ap.parse_args(argv)

    rows = []
    print(f"# inkedu render benchmark  python {platform.python_version()}  load {load_average()}")
    for name, mesh in meshes(a.meshes):
        for size in a.sizes:
            with inkedu.InkRenderer(size, size, antialias=a.aa) as r:
                if not rows:
                    print(f"# GL renderer: {r.gl_renderer} ({r.backend}), AA {'on' if a.aa else 'off'}, "
                          f"per_view={a.per_view}, {a.frames} frames after {a.warmup} warm-up")
                    print(f"{'mesh':<11} {'faces':>7} {'size':>5} {'style':<7} {'mode':<14} {'ms':>8} {'fps':>7} "
                          f"{'x plain':>8} {'x line':>7} {'cpu ms':>7} {'cpu x line':>10}")
                cpu = {}
                res = bench_one(r, mesh, a.frames, a.warmup, a.modes, a.styles, cpu=cpu, per_view=a.per_view)
            plain = res["plain"]
            for key in [(m, st) for st in a.styles for m in a.modes] + ["plain"]:
                m, st = key if key != "plain" else ("plain", "-")
                ms = res[key]
                line_ms = res.get((m, "line"))
                line_cpu = cpu.get((m, "line"))
                row = dict(mesh=name, faces=int(len(mesh.faces)), size=size, style=st, mode=m, ms=ms,
                           fps=1000.0 / ms, ratio=ms / plain, vs_line=(ms / line_ms) if line_ms else None,
                           cpu_ms=cpu[key], cpu_vs_line=(cpu[key] / line_cpu) if line_cpu else None)
                rows.append(row)
                vs = f"{row['vs_line']:7.2f}" if row["vs_line"] is not None else f"{'':7}"
                cvs = f"{row['cpu_vs_line']:10.2f}" if row["cpu_vs_line"] is not None else f"{'':10}"
                print(f"{name:<11} {row['faces']:>7} {size:>5} {st:<7} {m:<14} {ms:8.1f} {row['fps']:7.1f} "
                      f"{row['ratio']:8.2f} {vs} {cpu[key]:7.1f} {cvs}")
            sys.stdout.flush()
    print(f"# load after: {load_average()}")
    # targets
    def get(mesh, size, mode, style="line"):
        for r_ in rows:
            if r_["mesh"] == mesh and r_["size"] == size and r_["mode"] == mode and r_["style"] == style:
                return r_
        return None

    if not a.aa and 512 in a.sizes:
        rad = get("koala_100k", 512, "radial")
        if rad:
            print(f"target radial >= 40 fps at 100K, 512²: {rad['fps']:.1f} fps "
                  f"{'OK' if rad['fps'] >= 40 else 'MISSED'}")
        vi = [get("rock_150k", 512, m) for m in VIEW_INDEPENDENT]
        vi = [v for v in vi if v]
        if vi:
            worst = min(v["fps"] for v in vi)
            print(f"target view-independent >= 35 fps at 150K, 512²: worst {worst:.1f} fps "
                  f"{'OK' if worst >= 35 else 'MISSED'}")
        ratios = [r_["ratio"] for r_ in rows if r_["size"] == 512 and r_["mode"] in MODES
                  and r_["style"] == "line"]
        if ratios:
            print(f"target every mode <= 1.2x plain (512², line): worst {max(ratios):.2f}x "
                  f"{'OK' if max(ratios) <= 1.2 else 'MISSED'}")
        for st in a.styles:
            if st == "line":
                continue
            vs = [r_["vs_line"] for r_ in rows if r_["size"] == 512 and r_["style"] == st
                  and r_["faces"] >= 90_000 and r_["vs_line"] is not None]
            if vs:
                cvs = [r_["cpu_vs_line"] for r_ in rows if r_["size"] == 512 and r_["style"] == st
                       and r_["faces"] >= 90_000 and r_["cpu_vs_line"] is not None]
                print(f"target a {st} frame <= 1.5x a line frame (512², >= 100K faces): worst {max(vs):.2f}x "
                      f"{'OK' if max(vs) <= 1.5 else 'MISSED'} (median over modes {statistics.median(vs):.2f}x; "
                      f"CPU time: worst {max(cvs):.2f}x, median {statistics.median(cvs):.2f}x)")
    if a.json:
        from inkedu.io import atomic_write

        with atomic_write(a.json, "w") as fh:
            json.dump(rows, fh, indent=1)
    return rows


if __name__ == "__main__":
    main()
