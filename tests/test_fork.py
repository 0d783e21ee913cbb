"""A process holding a live renderer forks (issue 15 item 6): the child never hangs.

Before the fix the child of a parent with a live ``InkRenderer`` waited forever
in ``glReadPixels`` (Mesa llvmpipe's rasteriser threads do not survive
``fork()``), on EGL and OSMesa alike, whether it used the inherited renderer or
made a new one.  Now the inherited renderer raises a BackendError naming the
``spawn`` start method, closing it is harmless, a new renderer works on EGL (a
fresh display) and raises the same clear error on OSMesa and pyglet, and the
parent keeps rendering.  Each case runs in a subprocess with a timeout.
"""

from __future__ import annotations

import json
import os
import textwrap

import pytest
from xvfb_support import display_prefix, run_on  # tests/ is on sys.path

from inkedu.render import backend

pytestmark = [pytest.mark.gl,
              pytest.mark.skipif(not hasattr(os, "fork"), reason="no fork() on this system (Windows)")]

#: Seconds a forked child may take before it counts as hung.
CHILD_TIMEOUT_S = 45

FORK_SCRIPT = textwrap.dedent(
    f"""
    import gc, json, multiprocessing as mp, sys, time
    import numpy as np
    import inkedu
    from inkedu.render.renderer import InkRenderer

    SPHERE = inkedu.data.load("sphere")

    def report(q, fn):
        t0 = time.perf_counter()
        try:
            img = fn()
            out = {{"kind": "image", "same_as_parent": bool(np.array_equal(img, REF))}}
        except inkedu.BackendError as exc:
            out = {{"kind": "BackendError", "message": str(exc)}}
        except Exception as exc:
            out = {{"kind": type(exc).__name__, "message": str(exc)}}
        out["s"] = time.perf_counter() - t0
        q.put(out)

    def use_inherited(q):
        def go():
            try:
                return R.render(SPHERE, mode="radial")
            finally:
                R.close()  # must neither hang nor touch the parent's context
                gc.collect()
        report(q, go)

    def use_new(q):
        def go():
            with InkRenderer(64, 64) as r2:
                return r2.render(SPHERE, mode="radial")
        report(q, go)

    def spawned(q):
        with InkRenderer(64, 64) as r3:
            q.put({{"kind": "image", "dark": float((r3.render(inkedu.data.load("sphere"),
                    mode="radial").mean(axis=2) < 128).mean())}})

    if __name__ == "__main__":
        R = InkRenderer(64, 64)
        REF = R.render(SPHERE, mode="radial")
        results = {{"backend": R.backend}}
        cases = [("inherited", "fork", use_inherited), ("new", "fork", use_new)]
        if "spawn" in sys.argv:
            cases.append(("spawn", "spawn", spawned))
        for name, method, fn in cases:
            ctx = mp.get_context(method)
            q = ctx.Queue()
            p = ctx.Process(target=fn, args=(q,))
            p.start()
            p.join({CHILD_TIMEOUT_S})
            hung = p.is_alive()
            if hung:
                p.kill()
                p.join()
            res = {{"kind": "hung"}} if hung else (q.get(timeout=10) if not q.empty() or p.exitcode == 0
                                                  else {{"kind": "died"}})
            res["exitcode"] = p.exitcode
            results[name] = res
        results["parent_after"] = bool(np.array_equal(R.render(SPHERE, mode="radial"), REF))
        R.close()
        print("RESULT " + json.dumps(results))
    """
)


def _fork_results(name, tmp_path, *extra):
    if name != "pyglet" and not backend.probe(name)[0]:
        pytest.skip(f"{name} is not installed here: {backend.probe(name)[1]}")
    if name == "pyglet" and display_prefix("pyglet") is None:
        pytest.skip("pyglet needs xvfb-run here (tools/sysdeps.sh xvfb)")
    script = tmp_path / "fork_case.py"  # a file: 'spawn' re-imports the main module
    script.write_text(FORK_SCRIPT)
    done = run_on(name, [str(script), *extra], timeout=4 * CHILD_TIMEOUT_S + 60)
    assert done.returncode == 0, (done.stdout + done.stderr)[-3000:]
    res = json.loads(done.stdout.split("RESULT ", 1)[1])
    assert res["backend"] == name
    return res


def _assert_clear_fork_error(res):
    assert res["kind"] == "BackendError", res
    msg = res["message"]
    assert "fork" in msg and "spawn" in msg, msg
    assert res["s"] < 10, res  # raised at once, no GL call waited on


@pytest.mark.parametrize("name", ["egl", "osmesa", "pyglet"])
def test_forked_child_never_hangs_and_the_parent_keeps_rendering(name, tmp_path):
    res = _fork_results(name, tmp_path)
    # the inherited renderer: a clear error, and closing it is harmless
    _assert_clear_fork_error(res["inherited"])
    assert res["inherited"]["exitcode"] == 0
    if name == "egl":  # a new renderer in the child gets a fresh EGL display
        assert res["new"]["kind"] == "image" and res["new"]["same_as_parent"], res["new"]
    else:  # OSMesa's screen and pyglet's X connection are process-wide: refuse clearly
        _assert_clear_fork_error(res["new"])
    assert res["new"]["exitcode"] == 0
    assert res["parent_after"], "the parent's renderer changed after its children used theirs"


def test_spawn_works_beside_a_live_renderer(tmp_path):
    res = _fork_results("egl", tmp_path, "spawn")
    assert res["spawn"]["kind"] == "image" and res["spawn"]["exitcode"] == 0
    assert 0.01 < res["spawn"]["dark"] < 0.5
