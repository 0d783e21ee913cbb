"""inkedu.teaching's new helpers: the NumPy pipeline against the GPU, feature lines, the series itself."""

from __future__ import annotations

import os
import stat
import tomllib
from fnmatch import fnmatch
from pathlib import Path

import numpy as np
import pytest

import inkedu
from inkedu import InkStyle, orbit
from inkedu import teaching as T
from inkedu.errors import InkeduError, ParameterError

ROOT = Path(__file__).resolve().parents[1]
SIZE = 128


# ---------------------------------------------------------------- the NumPy rasteriser
def _square(z=0.0):
    v = np.array([[-1, -1, z], [1, -1, z], [1, 1, z], [-1, 1, z]], float)
    f = np.array([[0, 1, 2], [0, 2, 3]])
    return v, f


def test_rasterize_a_square_facing_the_camera():
    v, f = _square()
    cam = inkedu.look_at((0, 0, 4), (0, 0, 0), yfov=np.radians(40))
    ras = T.rasterize((v, f), cam, 64, 64, {"x": v[:, 0], "one": np.ones(4), "xy": v[:, :2]})
    # the square spans tan(angle) = 1/4 of tan(20°) on each side of the centre
    half = 32 * (1 / 4) / np.tan(np.radians(20))
    cols = np.flatnonzero(ras.mask.any(axis=0))
    assert abs((cols[-1] - cols[0] + 1) - 2 * half) <= 2
    assert np.allclose(ras["one"][ras.mask], 1.0)
    # x grows to the right, and perspective-correct interpolation of x is exact on a plane
    row = ras["x"][32, cols]
    assert np.all(np.diff(row) > 0) and abs(row[0] + 1) < 0.1 and abs(row[-1] - 1) < 0.1
    assert ras["xy"].shape == (64, 64, 2)
    assert np.allclose(ras.depth[ras.mask], 4.0)
    assert set(np.unique(ras.face[ras.mask])) == {0, 1} and (ras.face[~ras.mask] == -1).all()


def test_rasterize_culls_back_faces_and_keeps_the_nearest():
    v, f = _square()
    cam = inkedu.look_at((0, 0, -4), (0, 0, 0))
    assert not T.rasterize((v, f), cam, 32, 32).mask.any()          # seen from behind: culled
    assert T.rasterize((v, f), cam, 32, 32, cull=False).mask.any()
    near, far = _square(1.0), _square(-1.0)
    both = (np.concatenate([far[0], near[0]]), np.concatenate([far[1], near[1] + 4]))
    cam = inkedu.look_at((0, 0, 6), (0, 0, 0))
    ras = T.rasterize(both, cam, 32, 32, {"z": both[0][:, 2]})
    assert np.allclose(ras["z"][ras.mask], 1.0)


def test_rasterize_refuses_bad_input():
    v, f = _square()
    cam = inkedu.look_at((0, 0, 4), (0, 0, 0))
    with pytest.raises(ParameterError, match="one entry per vertex"):
        T.rasterize((v, f), cam, 8, 8, {"a": np.ones(3)})
    with pytest.raises(ParameterError, match="width"):
        T.rasterize((v, f), cam, 0, 8)
    with pytest.raises(inkedu.MeshError):
        T.rasterize((v, f + 10), cam, 8, 8)


@pytest.mark.gl
@pytest.mark.parametrize("mode,style", [("contour", "paper"), ("radial", "paper"), ("radial", "line"),
                                        ("mean", "line"), ("max", "paper"), ("toon", "line")])
def test_numpy_pipeline_matches_the_gpu(r, bundled, mode, style):
    """The paper's passes in NumPy give the renderer's image: no hidden step."""
    rock = bundled("rock")
    cam = orbit(rock, azimuth=30, elevation=15)
    gpu = r.render(rock, mode=mode, camera=cam, style=style)
    cpu, ras = T.ink_numpy(rock, mode, cam, style, width=SIZE)
    d = np.abs(gpu.astype(int) - cpu.astype(int)).max(axis=2)
    assert (d > 8).mean() < 2e-3, f"{(d > 8).mean():.2%} of the pixels differ"
    assert np.median(d) == 0
    assert set(ras.values) == {"t1", "t2", "u"}


@pytest.mark.gl
def test_numpy_pipeline_follows_style_fields(r, bundled):
    vase = bundled("vase")
    cam = orbit(vase, azimuth=20, elevation=25)
    for overrides in ({"depth_dilution": 1.0, "pale": 0.9}, {"combine": "darken"}, {"passes": "pass2"},
                      {"filter": "nearest", "ramp_tones": 3}):
        gpu = r.render(vase, mode="mean", camera=cam, **overrides)
        cpu, _ = T.ink_numpy(vase, "mean", cam, width=SIZE, **overrides)
        d = np.abs(gpu.astype(int) - cpu.astype(int)).max(axis=2)
        assert (d > 8).mean() < 3e-3, overrides
    with pytest.raises(ParameterError, match="suggestive"):
        T.ink_numpy(vase, "radial", cam, suggestive=True)


def test_compare_images():
    a = np.zeros((4, 4, 3), np.uint8)
    b = a.copy()
    b[0, 0] = 20
    t = T.compare_images(a, b)
    assert t.column("max |difference|") == [20] and t.column("share > 8 levels") == [1 / 16]
    with pytest.raises(ParameterError):
        T.compare_images(a, b[:2])


def test_style_differences_are_exactly_the_changed_fields():
    t = T.style_differences("line", "paper", mode="radial")
    line, paper = InkStyle.preset("line").for_mode("radial"), InkStyle.preset("paper").for_mode("radial")
    assert set(t.column("field")) == set(line.changes(paper))
    assert {"gain", "offset", "min_stroke_px", "dead_zone", "smooth"} <= set(t.column("field"))
    row = t.rows[t.column("field").index("gain")]
    assert row[1] == "'auto'" and row[2] == "0.9"
    assert T.style_differences("line", "line").rows == []


# ---------------------------------------------------------------- lines
def _height_field(fn, n=61):
    x, y = np.meshgrid(np.linspace(-1, 1, n), np.linspace(-1, 1, n), indexing="ij")
    z = fn(x, y)
    v = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    return v, inkedu.shapes.uv_grid_faces(n, n, False, False)


def test_ridge_and_valley_lines_of_a_roof():
    """A rounded roof z = -sqrt(x² + ε²) has one ridge, along x = 0; flipped, it is a valley."""
    roof = _height_field(lambda x, y: -np.sqrt(x**2 + 0.05**2))
    curv = inkedu.curvature.compute(roof)
    ridges = T.ridge_lines(curv, "ridges", threshold=1.0)
    assert len(ridges) > 20
    mid = ridges.segments.mean(axis=1)
    inner = np.abs(mid[:, 1]) < 0.8                       # away from the open border
    assert np.abs(mid[inner, 0]).max() < 0.05
    assert ridges.total_length() > 1.2
    assert len(T.ridge_lines(curv, "valleys", threshold=1.0)) == 0
    trough = inkedu.curvature.compute(_height_field(lambda x, y: np.sqrt(x**2 + 0.05**2)))
    valleys = T.ridge_lines(trough, "valleys", threshold=1.0)
    assert len(valleys) > 20 and np.abs(valleys.segments.mean(axis=1)[:, 0]).max() < 0.1
    with pytest.raises(ParameterError):
        T.ridge_lines(curv, "creases")


def test_isolines_and_their_test():
    plane = _height_field(lambda x, y: 0 * x, n=21)
    x = plane[0][:, 0] - 0.013
    lines = T.isolines(plane, x)
    assert len(lines) > 10 and np.allclose(lines.segments[..., 0], 0.013, atol=1e-9)
    half = T.isolines(plane, x, test=plane[0][:, 1])      # keep only y > 0
    assert 0 < len(half) < len(lines) and (half.segments[..., 1] > -1e-9).all()
    with pytest.raises(ParameterError, match="one value per vertex"):
        T.isolines(plane, x[:5])


def test_suggestive_lines_satisfy_their_definition(bundled):
    rock = bundled("rock")
    curv = inkedu.curvature.compute(rock)
    cam = orbit(rock, azimuth=30, elevation=15)
    sc = T.suggestive_lines(curv, cam)
    assert len(sc) > 100 and (sc.strength > 0).all()
    pv = curv.per_view(cam)
    all_zero_crossings = T.isolines(curv, pv.kr)
    assert len(sc) < len(all_zero_crossings)                  # the test and the front side remove some
    assert len(T.suggestive_lines(curv, cam, sug_thresh=10.0)) < len(sc)
    sphere = inkedu.curvature.compute(bundled("sphere"))
    assert len(T.suggestive_lines(sphere, orbit(bundled("sphere")))) == 0   # k_r > 0 everywhere


def test_line_mask_and_near_lines():
    cam = inkedu.look_at((0, 0, 5), (0, 0, 0))
    seg = np.array([[[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]]])
    mask = T.line_mask(seg, cam, 64, 64)
    rows = np.flatnonzero(mask.any(axis=1))
    assert len(rows) <= 2 and mask.sum() > 20
    hidden = T.line_mask(seg, cam, 64, 64, depth=np.full((64, 64), 2.0))   # a surface in front
    assert not hidden.any()
    ink = np.zeros((64, 64), bool)
    ink[rows[0] - 1: rows[0] + 2, 10:50] = True
    m = T.near_lines(ink, mask, radius=2)
    assert m["ink_near_lines"] == 1.0 and m["enrichment"] > 5
    far = np.zeros_like(ink)
    far[5:8, 10:50] = True
    assert T.near_lines(far, mask, radius=2)["ink_near_lines"] == 0.0
    table = T.near_lines_table({"near": (ink, mask, None), "far": (far, mask, None)})
    assert table.column("ink vs lines") == ["near", "far"]


def test_overlay_paints_masks():
    img = np.full((8, 8, 3), 255, np.uint8)
    m = np.zeros((8, 8), bool)
    m[3, 3] = True
    out = T.overlay(img, {"red": m})
    assert tuple(out[3, 3]) == (255, 0, 0) and tuple(out[0, 0]) == (255, 255, 255)
    assert T.overlay(img, {"red": m}, width=2)[3, 4].tolist() == [255, 0, 0]


# ---------------------------------------------------------------- smaller helpers
def test_sphere_ring_on_a_drawn_disc():
    yy, xx = np.mgrid[:200, :200] + 0.5
    rho = np.hypot(xx - 100, yy - 100)
    depth = (rho < 80).astype(float)
    img = np.where((rho >= 60) & (rho < 80), 0, 255).astype(np.uint8)
    m = T.sphere_ring(img, depth)
    assert abs(m["radius_px"] - 80) < 0.5 and abs(m["width_px"] - 20) < 0.6
    assert abs(m["fraction"] - (1 - (60 / 80) ** 2)) < 0.01


def test_exact_torus_frame_and_radial_curvature(bundled):
    torus = bundled("torus")
    P = np.asarray(torus.vertices)
    fr = inkedu.shapes.torus_frame(P)
    curv = inkedu.curvature.compute(torus)
    assert np.einsum("ij,ij->i", fr["normals"], curv.normals).min() > 0.999
    kmax, kmin = inkedu.shapes.torus_curvature(P)
    assert np.allclose(fr["k_max"], kmax) and np.allclose(fr["k_min"], kmin)
    assert np.allclose(inkedu.shapes.torus_project(P + 0.05 * fr["normals"]), P, atol=1e-6)
    e = np.array([0.0, 0.6, 0.8])
    kr = T.torus_kr(P, e)
    assert np.all(kr <= fr["k_max"] + 1e-12) and np.all(kr >= fr["k_min"] - 1e-12)
    far = curv.per_view(P.mean(axis=0) + 1e4 * e)
    ok = np.abs(far.ndotv) < 0.9
    assert np.median(np.abs(far.kr[ok] - kr[ok])) < 5e-3


def test_view_vectors_and_time_per_view(bundled):
    curv = inkedu.curvature.compute(bundled("torus"))
    cam = orbit(bundled("torus"), 20, 30)
    v, w, sin = T.view_vectors(curv, cam)
    assert np.allclose(np.linalg.norm(v, axis=1), 1)
    assert np.allclose(sin**2, curv.per_view(cam).sin2theta, atol=1e-9)
    assert np.allclose(np.einsum("ij,ij->i", w, curv.normals), 0, atol=1e-12)
    assert T.time_per_view(curv, cam, repeats=2) > 0


def test_plot_radial_plane_draws_the_radial_curve(bundled):
    import matplotlib

    matplotlib.use("Agg")
    torus = bundled("torus")
    curv = inkedu.curvature.compute(torus)
    cam = orbit(torus, 20, 40)
    pv = curv.per_view(cam)
    vertex = int(np.argmin(np.abs(pv.ndotv - 0.5) + 10 * (pv.ndotv < 0)))
    segs = T.radial_curve(torus, curv, cam, vertex)
    assert len(segs) > 5
    p, n = torus.vertices[vertex], curv.normals[vertex]
    _, w, _ = T.view_vectors(curv, cam)
    normal = np.cross(w[vertex], n)
    assert np.allclose((segs.reshape(-1, 3) - p) @ normal, 0, atol=1e-9)   # in the radial plane
    assert np.min(np.linalg.norm(segs.reshape(-1, 3) - p, axis=1)) < 0.2   # through the vertex
    ax = T.plot_radial_plane(torus, curv, cam, vertex)
    assert len(ax.collections) >= 3


def test_live_shows_a_still_beside_the_widget(monkeypatch):
    import IPython.display

    shown = []
    monkeypatch.setattr(IPython.display, "display", lambda obj, raw=False: shown.append((obj, raw)))

    class Fake:
        def _repr_mimebundle_(self):
            return {"text/plain": "Fake()", "application/vnd.jupyter.widget-view+json": {"model_id": "x"}}

        def frame(self):
            return np.zeros((4, 4, 3), np.uint8)

    T.live(Fake())
    (bundle, raw), = shown
    assert raw and set(bundle) == {"text/plain", "application/vnd.jupyter.widget-view+json", "image/png"}


# ---------------------------------------------------------------- the series for pip users
def test_copy_tutorials(tmp_path):
    dest = tmp_path / "series"
    written = T.copy_tutorials(dest)
    names = sorted(p.name for p in written)
    assert names == sorted(p.name for p in T.tutorial_files())
    assert {"jupytext.toml", "README.md", "01_cartoon_shading.ipynb", "01_cartoon_shading.py"} <= set(names)
    for p in written:
        assert p.read_bytes() == (T.tutorials_dir() / p.name).read_bytes()
        assert stat.S_IMODE(os.stat(p).st_mode) & 0o044, "copies are ordinary readable files"
    assert not [p for p in dest.iterdir() if p.name.startswith(".")], "no temporary files left"
    (dest / "01_cartoon_shading.ipynb").write_text("my work")
    with pytest.raises(InkeduError, match="already exists.*force"):
        T.copy_tutorials(dest)
    assert (dest / "01_cartoon_shading.ipynb").read_text() == "my work"   # nothing overwritten
    T.copy_tutorials(dest, force=True)
    original = (T.tutorials_dir() / "01_cartoon_shading.ipynb").read_bytes()
    assert (dest / "01_cartoon_shading.ipynb").read_bytes() == original
    (tmp_path / "a_file").write_text("x")
    with pytest.raises(InkeduError, match="not a folder"):
        T.copy_tutorials(tmp_path / "a_file")


def test_cli_tutorials(tmp_path, capsys, monkeypatch):
    from inkedu.cli import main

    assert main(["tutorials", str(tmp_path / "t")]) == 0
    out = capsys.readouterr()
    assert out.out.strip() == str(tmp_path / "t") and "jupyter lab" in out.err
    assert (tmp_path / "t" / "03_radial_curvature.ipynb").is_file()
    assert main(["tutorials", str(tmp_path / "t")]) == 1
    err = capsys.readouterr().err
    assert err.startswith("inkedu: error:") and "--force" in err and len(err.strip().splitlines()) == 1
    assert main(["tutorials", str(tmp_path / "t"), "--force", "-q"]) == 0
    assert capsys.readouterr().err == ""
    monkeypatch.chdir(tmp_path)
    assert main(["tutorials", "-q"]) == 0
    assert (tmp_path / T.DEFAULT_TUTORIALS_DIR / "05_your_mesh_and_figures.ipynb").is_file()


def test_the_wheel_ships_the_series():
    """Every file of the series is package data (or a module) of the namespace package inkedu.tutorials."""
    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    patterns = cfg["package-data"]["inkedu.tutorials"]
    assert cfg["packages"]["find"].get("namespaces", True), "inkedu.tutorials has no __init__.py"
    for f in T.tutorial_files():
        assert f.suffix == ".py" or any(fnmatch(f.name, pat) for pat in patterns), f.name
