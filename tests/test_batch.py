"""``inkedu batch`` / :mod:`inkedu.batch`: inputs, naming, manifest, resume, dask, CLI, Ctrl-C.

The slow tests share one 2-worker LocalCluster (made by ``batch.local_cluster``,
the one the command uses) and render small images (64 px) of bundled meshes.
"""

from __future__ import annotations

import csv
import hashlib
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import psutil
import pytest
import trimesh
from PIL import Image

from inkedu import batch, data
from inkedu.cli import main
from inkedu.errors import ParameterError

REPO = Path(__file__).resolve().parents[1]


def run_cli(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def write_broken(path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("this is not\na mesh file\n")
    return path


def write_ball(path: Path, subdivisions=2, radius=1.0) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    trimesh.creation.icosphere(subdivisions=subdivisions, radius=radius).export(path)
    return path


def sha256(path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def pngs(folder: Path) -> dict:
    """{relative path: (mtime_ns, bytes)} of every PNG below ``folder`` (hidden ones too)."""
    return {p.relative_to(folder).as_posix(): (p.stat().st_mtime_ns, p.read_bytes())
            for p in folder.rglob("*.png")}


# --------------------------------------------------------------------------
# no cluster: inputs, names, parameters, files
# --------------------------------------------------------------------------
def test_find_meshes_files_folders_globs_and_bundled_names(tmp_path):
    a = write_ball(tmp_path / "models" / "a.obj")
    b = write_ball(tmp_path / "models" / "sub" / "b.PLY")
    write_ball(tmp_path / "models" / ".hidden" / "c.obj")
    (tmp_path / "models" / "notes.txt").write_text("not a mesh")
    (tmp_path / "models" / "sub" / ".d.obj").write_text("hidden file")
    odd = tmp_path / "odd.mesh"
    shutil.copy(a, odd)
    found = batch.find_meshes([tmp_path / "models", "torus", str(odd), str(tmp_path / "models" / "*.obj")])
    assert found == [str(a.resolve()), str(b.resolve()), "torus", str(odd.resolve())]
    assert batch.find_meshes(str(tmp_path / "models" / "**" / "*.PLY")) == [str(b.resolve())]
    with pytest.raises(ParameterError, match="no mesh file, folder or bundled mesh called 'nope'"):
        batch.find_meshes(["torus", "nope"])
    (tmp_path / "empty").mkdir()
    with pytest.raises(ParameterError, match="holds no mesh files"):
        batch.find_meshes([tmp_path / "empty"])
    with pytest.raises(ParameterError, match="holds no mesh files"):
        batch.find_meshes([str(tmp_path / "*.stl")])


def test_folder_names_disambiguate_equal_stems_and_stick():
    srcs = ["/m/a/chair.obj", "/m/b/chair.obj", "/m/a/Chair.ply", "/m/table.obj", "torus"]
    names = batch._folders(srcs, {})
    assert names["/m/table.obj"] == "table" and names["torus"] == "torus"
    chairs = {names[s] for s in srcs[:3]}
    assert len(chairs) == 3 and all(n.lower().startswith("chair-") and len(n) == 14 for n in chairs)
    # the name depends on the path, not on the order of the inputs
    assert batch._folders(srcs[::-1], {}) == names
    # names the manifest already gives are kept; a newcomer with a taken stem gets a suffix
    again = batch._folders(["/m/a/chair.obj", "/n/chair.obj"], {"/m/a/chair.obj": "chair"})
    assert again["/m/a/chair.obj"] == "chair" and again["/n/chair.obj"].startswith("chair-")
    # a mesh cannot take the manifest's own name
    assert batch._folders(["/x/manifest.csv.obj"], {})["/x/manifest.csv.obj"] != "manifest.csv"


def test_views_names_and_parameter_errors():
    assert batch.orbit_views(3) == [(30.0, 20.0), (150.0, 20.0), (270.0, 20.0)]
    assert batch.orbit_views(1) == [batch.DEFAULT_VIEW]
    assert batch.image_name("line", "max", (0.0, -0.0, 7.25)) == "line_max_az0_el0_d7.25.png"
    assert batch.image_name("line", "mean", (1 / 3, 20)) == "line_mean_az0.3333_el20.png"
    bad = [dict(modes=["radial", "bogus"]), dict(styles=["watercolour"]), dict(views=0),
           dict(views=[(30.0,)]), dict(views=[(30.0, 20.0, -1.0)]), dict(views=[(float("nan"), 0)]),
           dict(size=0), dict(size=9000), dict(size=(64, 32.5)), dict(workers=0),
           dict(workers=2, scheduler="tcp://127.0.0.1:1"), dict(manifest="xml")]
    for kw in bad:
        with pytest.raises(ParameterError):
            batch.render_collection(["torus"], "/nonexistent/never/written", **kw)
    assert not Path("/nonexistent").exists()
    with pytest.raises(ParameterError, match="unknown style 'nope'; choose from paper, line, wash"):
        batch.render_collection(["torus"], "/nonexistent/x", styles=["line", "nope"])


def test_stale_temporaries_of_a_killed_run_are_removed(tmp_path):
    """What a killed process leaves (inkedu.io's .NAME.<random>.partial.SUFFIX) goes before a rerun writes."""
    (tmp_path / "img.png").write_bytes(b"whole")
    (tmp_path / ".img.123-abcd.partial.png").write_bytes(b"half")
    (tmp_path / ".hidden.png").write_bytes(b"not ours")
    batch._remove_stale_temporaries(tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == [".hidden.png", "img.png"]


def _some_rows():
    return [batch.ManifestRow("/m/a b,c.obj", "ab" * 32, 1280, "line", "mean", 30.0, 20.0, None, "64",
                              "a b,c/line_mean_az30_el20.png", 0.123456, "ok", ""),
            batch.ManifestRow("/m/x.obj", "", None, "line", "radial", 1 / 3, -10.0, 4.5, "64x32",
                              "x/line_radial_az0.3333_el-10_d4.5.png", None, "failed",
                              'could not read "x", line 1')]


@pytest.mark.parametrize("fmt", ["csv", "parquet"])
def test_manifest_round_trip(tmp_path, fmt):
    rows = _some_rows()
    path = batch._write_manifest(tmp_path, rows, fmt)
    assert path.name == f"manifest.{fmt}"
    assert batch.read_manifest(tmp_path) == rows
    other = "parquet" if fmt == "csv" else "csv"
    batch._write_manifest(tmp_path, rows[:1], other)
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"manifest.{other}"]
    assert batch.read_manifest(tmp_path) == rows[:1]


def test_manifest_is_csv_without_pyarrow(monkeypatch, tmp_path):
    assert batch._manifest_format("auto") == "parquet"  # pyarrow is a test dependency
    monkeypatch.setattr(batch, "_have_pyarrow", lambda: False)
    assert batch._manifest_format("auto") == "csv"
    with pytest.raises(ParameterError, match="pyarrow"):
        batch._manifest_format("parquet")
    (tmp_path / "manifest.csv").write_text("what,is,this\n1,2,3\n")
    with pytest.raises(batch.InkeduError, match="not an inkedu batch manifest"):
        batch.read_manifest(tmp_path)


@pytest.mark.parametrize("argv, match", [
    (["batch", "torus", "-o", "{out}", "--views", "0"], "--views must be between"),
    (["batch", "torus", "-o", "{out}", "--views", "2", "--view", "30,20"], "not allowed with"),
    (["batch", "torus", "-o", "{out}", "--workers", "2", "--scheduler", "tcp://h:1"], "not allowed with"),
    (["batch", "torus", "-o", "{out}", "--modes", "radial,nope"], "unknown mode"),
    (["batch", "torus", "-o", "{out}", "--styles", "watercolour"], "unknown style"),
    (["batch", "no_such_mesh_file.obj", "-o", "{out}"], "no mesh file"),
    (["batch", "torus"], "required"),
])
def test_cli_usage_errors_exit_2(capsys, tmp_path, argv, match):
    out = tmp_path / "out"
    code, stdout, err = run_cli(capsys, *[a.format(out=out) for a in argv])
    assert code == 2, err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("inkedu: error: ") and match in lines[0], err
    assert stdout == "" and not out.exists()


# --------------------------------------------------------------------------
# on a 2-worker LocalCluster
# --------------------------------------------------------------------------
@pytest.fixture(scope="module")
def cluster():
    from dask.distributed import Client

    lc = batch.local_cluster(2)
    client = Client(lc)
    client.wait_for_workers(2, timeout=120)
    yield lc, client
    client.close()
    lc.close()


@pytest.fixture
def client(cluster):
    cluster[1].wait_for_workers(2, timeout=120)  # after a test killed one, its nanny restarts it
    return cluster[1]


def _ink_image(path, size=64):
    a = np.asarray(Image.open(path))
    assert a.shape == (size, size, 3) and a.dtype == np.uint8
    assert (a < 128).any() and (a > 240).any()  # ink and paper
    return a


@pytest.mark.slow
def test_collection_with_a_broken_file_then_resume_fix_and_force(client, tmp_path):
    broken = write_broken(tmp_path / "in" / "broken.obj")
    out = tmp_path / "out"
    kw = dict(modes=["radial", "contour"], views=2, size=64, client=client, manifest="csv",
              progress=False)
    res = batch.render_collection(["torus", "sphere", broken], out, **kw)
    assert len(res) == 3 * 2 * 2 and (res.rendered, res.failed, res.skipped) == (8, 4, 0)
    by = {}
    for r in res:
        by.setdefault(r.mesh, []).append(r)
    assert set(by) == {"torus", "sphere", str(broken.resolve())}
    for name in ("torus", "sphere"):
        assert all(r.status == "ok" and r.error == "" for r in by[name])
        assert {r.faces for r in by[name]} == {len(data.load(name).faces)}
        assert {r.hash for r in by[name]} == {sha256(data.path(name))}
        assert {r.image.split("/")[0] for r in by[name]} == {name}
        for r in by[name]:
            _ink_image(out / r.image)
            assert r.seconds > 0 and r.size == "64"
    assert sorted((r.mode, r.azimuth) for r in by["torus"]) == [
        ("contour", 30.0), ("contour", 210.0), ("radial", 30.0), ("radial", 210.0)]
    bad = by[str(broken.resolve())]
    assert all(r.status == "failed" and "contains no triangles" in r.error for r in bad)
    assert not (out / "broken").exists()
    assert res.failures() == [(str(broken.resolve()), 4, bad[0].error)]
    assert f"failed: {broken.resolve()} (4 images)" in res.summary()
    assert batch.read_manifest(out) == list(res)
    assert sorted(p.name for p in out.iterdir()) == ["manifest.csv", "sphere", "torus"]

    # a rerun renders nothing that is done, tries the broken mesh again, changes nothing
    manifest = (out / "manifest.csv").read_bytes()
    before = pngs(out)
    res2 = batch.render_collection(["torus", "sphere", broken], out, **kw)
    assert (res2.rendered, res2.failed, res2.skipped) == (0, 4, 8)
    assert (out / "manifest.csv").read_bytes() == manifest
    assert pngs(out) == before

    # only an ok row is trusted: a row left failed beside its image (a worker killed after
    # writing the file) is rendered again, and the manifest says ok once more
    victim = by["torus"][0].image
    with open(out / "manifest.csv", newline="", encoding="utf-8") as fh:
        table = list(csv.DictReader(fh))
    for row in table:
        if row["image"] == victim:
            row["status"], row["error"] = "failed", "worker lost"
    with open(out / "manifest.csv", "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=list(table[0]))
        w.writeheader()
        w.writerows(table)
    res2b = batch.render_collection(["torus", "sphere", broken], out, **kw)
    assert (res2b.rendered, res2b.failed, res2b.skipped) == (1, 4, 7)
    assert {r.image: r.status for r in batch.read_manifest(out)}[victim] == "ok"
    again = pngs(out)
    assert {k: v[1] for k, v in again.items()} == {k: v[1] for k, v in before.items()}  # the same bytes
    assert again[victim][0] != before[victim][0]  # written again
    before = again

    # the broken file is fixed: exactly its images are rendered
    write_ball(broken)
    res3 = batch.render_collection(["torus", "sphere", broken], out, **kw)
    assert (res3.rendered, res3.failed, res3.skipped) == (4, 0, 8)
    fixed = [r for r in res3 if r.mesh == str(broken.resolve())]
    assert {r.hash for r in fixed} == {sha256(broken)} and {r.faces for r in fixed} == {320}
    after = pngs(out)
    assert {k: v for k, v in after.items() if not k.startswith("broken/")} == before
    for r in fixed:
        _ink_image(out / r.image)

    # the mesh changes again: its images are redone (same names), nothing else
    write_ball(broken, subdivisions=3)
    res4 = batch.render_collection(["torus", "sphere", broken], out, **kw)
    assert (res4.rendered, res4.failed, res4.skipped) == (4, 0, 8)
    assert {r.faces for r in res4 if r.mesh == str(broken.resolve())} == {1280}
    assert pngs(out).keys() == after.keys()

    # an image deleted by hand is rendered again; --force renders everything
    (out / by["torus"][0].image).unlink()
    res5 = batch.render_collection(["torus", "sphere", broken], out, **kw)
    assert (res5.rendered, res5.skipped) == (1, 11)
    res6 = batch.render_collection(["torus", "sphere", broken], out, force=True, **kw)
    assert (res6.rendered, res6.failed, res6.skipped) == (12, 0, 0)
    assert not [p for p in out.rglob(".*")]  # no temporary file left anywhere

    # broken again: failed rows, and no stale image of the old mesh beside them
    write_broken(broken)
    res7 = batch.render_collection(["torus", "sphere", broken], out, **kw)
    assert (res7.rendered, res7.failed, res7.skipped) == (0, 4, 8)
    assert list((out / "broken").glob("*.png")) == []


@pytest.mark.slow
def test_batch_image_equals_inkedu_render(client, tmp_path, capsys):
    ball = write_ball(tmp_path / "in" / "ball.obj")
    out = tmp_path / "out"
    res = batch.render_collection(["vase", ball], out, modes=["mean", "toon"], styles=["line", "paper"],
                                  views=[(30.0, 20.0), (135.0, -15.0), (300.0, 35.0, 6.0)], size=64,
                                  client=client, progress=False)
    assert res.failed == 0 and len(res) == 24
    for r in res:
        argv = ["render", r.mesh, "--mode", r.mode, "--azimuth", repr(r.azimuth), "--style", r.style,
                "--elevation", repr(r.elevation), "--size", "64", "-o", tmp_path / "ref.png", "-f"]
        if r.distance is not None:
            argv += ["--distance", repr(r.distance)]
        code, _, err = run_cli(capsys, *argv)
        assert code == 0, err
        assert (tmp_path / "ref.png").read_bytes() == (out / r.image).read_bytes(), r.image
    assert {r.image for r in res if r.distance and r.style == "line"} == {
        "vase/line_mean_az300_el35_d6.png", "vase/line_toon_az300_el35_d6.png",
        "ball/line_mean_az300_el35_d6.png", "ball/line_toon_az300_el35_d6.png"}
    line, paper = (out / "vase/line_mean_az30_el20.png").read_bytes(), (out / "vase/paper_mean_az30_el20.png")
    assert paper.read_bytes() != line


@pytest.mark.slow
def test_same_stem_in_two_folders_does_not_overwrite(client, tmp_path):
    a = write_ball(tmp_path / "a" / "ball.obj", radius=1.0)
    b = write_ball(tmp_path / "b" / "ball.obj", subdivisions=1)
    out = tmp_path / "out"
    res = batch.render_collection([tmp_path / "a", tmp_path / "b"], out, views=1, size=64,
                                  client=client, progress=False, manifest="parquet")
    folders = {r.mesh: r.image.split("/")[0] for r in res}
    assert set(folders) == {str(a.resolve()), str(b.resolve())}
    assert len(set(folders.values())) == 2 and all(f.startswith("ball-") for f in folders.values())
    imgs = [(out / r.image).read_bytes() for r in res]
    assert imgs[0] != imgs[1]
    # names stick: adding a third "ball" keeps the first two where they are
    c = write_ball(tmp_path / "c" / "ball.obj", subdivisions=3)
    res2 = batch.render_collection([tmp_path / "a", tmp_path / "b", c], out, views=1, size=64,
                                   client=client, progress=False, manifest="parquet")
    assert (res2.rendered, res2.skipped) == (1, 2)
    assert {r.mesh: r.image.split("/")[0] for r in res2 if r.mesh != str(c.resolve())} == folders
    assert sorted(p.name for p in out.iterdir() if p.is_file()) == ["manifest.parquet"]


@pytest.mark.slow
def test_cli_exit_codes_with_a_running_scheduler(client, tmp_path, capsys):
    address = client.scheduler.address
    out = tmp_path / "out"
    code, stdout, err = run_cli(capsys, "batch", "torus", "-o", out, "--scheduler", address,
                                "--size", "64", "--views", "2", "--modes", "mean", "--manifest", "csv")
    assert code == 0, err
    assert stdout == f"{out / 'manifest.csv'}\n"
    assert "inkedu batch: 2 images: 2 rendered, 0 failed, 0 skipped" in err
    assert "img" in err  # the progress bar (tqdm) was drawn
    assert sorted(p.name for p in (out / "torus").iterdir()) == [
        "line_mean_az210_el20.png", "line_mean_az30_el20.png"]
    broken = write_broken(tmp_path / "broken.stl")
    code, stdout, err = run_cli(capsys, "batch", "torus", broken, "-o", out, "--scheduler", address,
                                "--size", "64", "--views", "2", "--modes", "mean", "-q", "--manifest",
                                "csv")
    assert code == 1, err
    assert stdout == f"{out / 'manifest.csv'}\n"
    assert "2 rendered" not in err and "0 rendered, 2 failed, 2 skipped" in err
    assert f"inkedu batch: failed: {broken.resolve()} (2 images): " in err
    assert "img/s" not in err and "%|" not in err  # -q: no bar
    assert "Traceback" not in err


def _kill_a_busy_worker(client, out: Path, found: dict, timeout=90.0):
    """SIGKILL the process of a worker that is running a batch task, once images appear."""
    pids = client.run(os.getpid)
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if next(out.glob("*/*.png"), None) is not None:
            busy = {a: list(ks) for a, ks in client.processing().items() if ks and a in pids}
            if busy:
                addr = sorted(busy)[0]
                os.kill(pids[addr], signal.SIGKILL)
                found.update(addr=addr, pid=pids[addr], keys=busy[addr],
                             done=len(list(out.glob("*/*.png"))))
                return
        time.sleep(0.01)


def _killing_batch(client, tmp_path, n_meshes=8):
    # copies of a 10,800-face mesh: every task takes a moment, so a worker can be caught at work
    srcs = []
    for i in range(n_meshes):
        p = tmp_path / "in" / f"m{i}.ply"
        p.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(data.path("sphere" if i % 2 else "ellipsoid"), p)
        srcs.append(p)
    out = tmp_path / "out"
    found: dict = {}
    killer = threading.Thread(target=_kill_a_busy_worker, args=(client, out, found), daemon=True)
    killer.start()
    kw = dict(modes=["radial", "mean"], views=12, size=64, client=client, progress=False)
    res = batch.render_collection(srcs, out, **kw)
    killer.join(timeout=5)
    assert found, "no worker was caught rendering"
    assert not psutil.pid_exists(found["pid"]) or \
        psutil.Process(found["pid"]).status() == psutil.STATUS_ZOMBIE
    assert found["done"] < len(res)  # it was killed mid-batch
    return srcs, out, res, kw


@pytest.mark.slow
def test_worker_killed_mid_batch_dask_retries_and_the_batch_completes(client, tmp_path):
    srcs, out, res, _ = _killing_batch(client, tmp_path)
    assert len(res) == 8 * 24 and res.failed == 0 and res.rendered == 8 * 24
    assert all((out / r.image).is_file() for r in res)
    assert not [p for p in out.rglob(".*")]


@pytest.mark.slow
def test_worker_killed_without_retries_reports_exactly_what_is_missing(cluster, client, tmp_path):
    scheduler = cluster[0].scheduler
    saved = scheduler.allowed_failures
    scheduler.allowed_failures = 0  # a task on a worker that dies is not tried again
    try:
        srcs, out, res, kw = _killing_batch(client, tmp_path)
    finally:
        scheduler.allowed_failures = saved
    failed = [r for r in res if r.status != "ok"]
    assert failed and res.failed == len(failed) and res.rendered == len(res) - len(failed)
    assert all("the worker rendering this mesh died" in r.error for r in failed)
    lost = {r.mesh for r in failed}
    assert all(r.status == "failed" for r in res if r.mesh in lost)  # whole meshes, nothing else
    assert all((out / r.image).is_file() for r in res if r.status == "ok")
    client.wait_for_workers(2, timeout=120)
    again = batch.render_collection(srcs, out, **kw)
    assert (again.rendered, again.failed, again.skipped) == (len(failed), 0, len(res) - len(failed))


@pytest.mark.slow
def test_ctrl_c_cancels_cleanly_and_a_rerun_finishes(client, tmp_path):
    srcs = []
    for i in range(24):
        p = tmp_path / "in" / f"s{i:02d}.ply"
        p.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(data.path("sphere"), p)
        srcs.append(p)
    out = tmp_path / "out"
    argv = [sys.executable, "-m", "inkedu", "batch", tmp_path / "in", "-o", out, "--views", "12",
            "--modes", "radial,mean", "--size", "64", "--workers", "2", "--manifest", "csv", "-q"]
    proc = subprocess.Popen([str(a) for a in argv], cwd=tmp_path, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        deadline = time.monotonic() + 120
        while len(list(out.glob("*/*.png"))) < 30 and proc.poll() is None \
                and time.monotonic() < deadline:
            time.sleep(0.02)
        assert proc.poll() is None, proc.communicate()
        family = psutil.Process(proc.pid).children(recursive=True)
        workers = [p for p in family if "multiprocessing.spawn" in " ".join(p.cmdline())]
        assert len(workers) == 2
        os.killpg(proc.pid, signal.SIGINT)  # what Ctrl-C in a terminal does
        stdout, stderr = proc.communicate(timeout=90)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, stderr
    assert stderr.strip().splitlines()[-1] == "inkedu: interrupted" and "Traceback" not in stderr
    gone = psutil.wait_procs(family, timeout=10)[1]
    assert gone == [], f"orphan processes: {gone}"
    assert not [p for p in out.rglob(".*")]  # no half-written image
    rows = batch.read_manifest(out)
    assert all(r.status == "ok" and (out / r.image).is_file() for r in rows)
    done = len(list(out.glob("*/*.png")))
    assert 30 <= done < 24 * 24
    res = batch.render_collection([tmp_path / "in"], out, modes=["radial", "mean"], views=12,
                                  size=64, client=client, progress=False, manifest="csv")
    assert (res.rendered, res.failed, res.skipped) == (24 * 24 - len(rows), 0, len(rows))
    assert len(list(out.glob("*/*.png"))) == 24 * 24
