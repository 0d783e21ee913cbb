"""Figures: layout, pixel sizes, file formats, animations (inkedu.figures)."""

from __future__ import annotations

import math
import time
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from PIL import Image

from inkedu import figures as F
from inkedu.errors import MeshError, ParameterError


def _img(h=40, w=60, seed=0):
    rng = np.random.default_rng(seed)
    return rng.integers(0, 256, size=(h, w, 3), dtype=np.uint8)


def _pdf_pages(path) -> int:
    return F.count_pdf_pages(path.read_bytes())


# --------------------------------------------------------------------------
# layout (no GL)
# --------------------------------------------------------------------------
def test_grid_pixel_size_follows_the_documented_formula():
    img = _img(40, 60)
    fig = F.grid([[img, img, img], [img, img, img]], captions=[["a", "b", "c"]] * 2,
                 row_labels=["one", "two"], title="title")
    m = F.layout_metrics(40, 60)
    w = m.label + 3 * 60 + 4 * m.pad
    h = m.title + 2 * (40 + m.caption) + 3 * m.pad
    assert F.pixel_size(fig) == (w, h)
    assert fig.inkedu_layout["pixels"] == (w, h)


def test_grid_panels_are_pixel_exact_on_white_paper():
    img = _img(48, 64, seed=3)
    fig = F.grid([[img, img]], captions=[["x", "y"]])
    a = F.to_array(fig)
    m = fig.inkedu_layout["metrics"]
    assert a.shape[:2] == (F.pixel_size(fig)[1], F.pixel_size(fig)[0])
    y0, x0 = m.pad, m.pad
    assert np.array_equal(a[y0:y0 + 48, x0:x0 + 64], img)
    x1 = x0 + 64 + m.pad
    assert np.array_equal(a[y0:y0 + 48, x1:x1 + 64], img)
    # the corner and the gap between panels are paper white
    assert (a[0, 0] == 255).all()
    assert (a[y0:y0 + 48, x0 + 64:x1] == 255).all()


def test_grid_accepts_grey_float_and_rgba_and_blank_cells():
    grey = np.linspace(0, 1, 30 * 20).reshape(30, 20)
    rgba = np.zeros((30, 20, 4), np.uint8)
    rgba[..., 3] = 255
    fig = F.grid([[grey, rgba], [None, grey]])
    assert F.pixel_size(fig)[0] == 2 * 20 + 3 * F.layout_metrics(30, 20).pad


def test_grid_figures_display_in_jupyter_without_pyplot():
    fig = F.grid([[_img(20, 30)]])
    png = fig._repr_png_()
    assert png.startswith(b"\x89PNG")
    import io

    with Image.open(io.BytesIO(png)) as im:
        assert im.size == F.pixel_size(fig)


@pytest.mark.parametrize("bad", [[], [[]], [[None]], [[np.zeros((3, 3, 2))]], [[np.zeros(5)]]])
def test_grid_refuses_bad_input(bad):
    with pytest.raises(ParameterError):
        F.grid(bad)


def test_grid_refuses_captions_of_the_wrong_shape():
    with pytest.raises(ParameterError):
        F.grid([[_img()]], captions=[["a"], ["b"]])
    with pytest.raises(ParameterError):
        F.grid([[_img()]], row_labels=["a", "b"])


def test_figures_need_no_pyplot(tmp_path):
    import subprocess
    import sys

    code = (
        "import sys, numpy as np\n"
        "from inkedu import figures as F\n"
        "fig = F.grid([[np.zeros((8, 8))]], captions=[['a']])\n"
        f"F.save(fig, {str(tmp_path / 'x.png')!r})\n"
        "print('matplotlib.pyplot' in sys.modules, type(fig).__module__)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["False", "matplotlib.figure"]


# --------------------------------------------------------------------------
# save (no GL)
# --------------------------------------------------------------------------
@pytest.fixture
def fig():
    img = _img(50, 70)
    return F.grid([[img, img], [img, img]], captions=[["radial · linear · 1.0 ms"] * 2] * 2,
                  row_labels=["a", "b"])


def test_save_png_has_the_figure_pixel_size(fig, tmp_path):
    out = F.save(fig, tmp_path / "f.png")
    with Image.open(out) as im:
        assert im.format == "PNG"
        assert im.size == F.pixel_size(fig)


def test_save_png_dpi_scales_the_pixel_size(fig, tmp_path):
    out = F.save(fig, tmp_path / "f.png", dpi=200)
    w, h = F.pixel_size(fig)
    with Image.open(out) as im:
        assert abs(im.size[0] - 2 * w) <= 1 and abs(im.size[1] - 2 * h) <= 1


def test_save_pdf_is_one_page(fig, tmp_path):
    out = F.save(fig, tmp_path / "f.pdf")
    data = out.read_bytes()
    assert data.startswith(b"%PDF")
    assert _pdf_pages(out) == 1


def test_save_svg_parses_as_xml(fig, tmp_path):
    out = F.save(fig, tmp_path / "f.svg")
    root = ET.parse(out).getroot()
    assert root.tag.endswith("svg")
    assert out.read_text().count("<image") == 4  # the four panels, embedded


def test_save_picks_the_format_by_suffix_case_insensitively(fig, tmp_path):
    out = F.save(fig, tmp_path / "F.PNG")
    with Image.open(out) as im:
        assert im.format == "PNG"


@pytest.mark.parametrize("name", ["f.jpg", "f.gif", "f", "f.eps"])
def test_save_refuses_other_suffixes(fig, tmp_path, name):
    with pytest.raises(ParameterError, match="png"):
        F.save(fig, tmp_path / name)
    assert not (tmp_path / name).exists()


@pytest.mark.parametrize("dpi", [0, -10, "x", float("nan")])
def test_save_refuses_bad_dpi(fig, tmp_path, dpi):
    with pytest.raises(ParameterError):
        F.save(fig, tmp_path / "f.png", dpi=dpi)


def test_save_into_a_missing_folder_is_an_oserror(fig, tmp_path):
    with pytest.raises(OSError):
        F.save(fig, tmp_path / "no" / "such" / "f.png")


def test_save_image_formats(tmp_path):
    img = _img(20, 30)
    for name in ("a.png", "a.jpg", "a.tif", "a.webp", "a.bmp"):
        out = F.save_image(img, tmp_path / name)
        with Image.open(out) as im:
            assert im.size == (30, 20)
    with pytest.raises(ParameterError):
        F.save_image(img, tmp_path / "a.pdf")


# --------------------------------------------------------------------------
# animations (no GL)
# --------------------------------------------------------------------------
def _frames(n, h=32, w=48):
    out = []
    for i in range(n):
        a = np.full((h, w, 3), 255, np.uint8)
        a[:, (i * 3) % w] = 0  # a moving line: no two frames alike
        out.append(a)
    return out


def test_gif_has_the_requested_frame_count(tmp_path):
    n = F.write_animation(tmp_path / "a.gif", _frames(12), fps=10)
    assert n == 12
    with Image.open(tmp_path / "a.gif") as im:
        assert im.n_frames == 12
        assert im.size == (48, 32)
        assert im.info.get("loop") == 0
        assert im.info.get("duration") == 100


def test_gif_keeps_grey_exact(tmp_path):
    frames = _frames(3)
    frames[0][:, :10] = 128
    F.write_animation(tmp_path / "g.gif", frames, fps=5)
    with Image.open(tmp_path / "g.gif") as im:
        first = np.asarray(im.convert("RGB"))
    assert (first[:, :10] == 128).all()


def test_animation_refuses_bad_input(tmp_path):
    with pytest.raises(ParameterError):
        F.write_animation(tmp_path / "a.avi", _frames(2))
    with pytest.raises(ParameterError):
        F.write_animation(tmp_path / "a.gif", [], fps=10)
    with pytest.raises(ParameterError):
        F.write_animation(tmp_path / "a.gif", _frames(2), fps=0)
    with pytest.raises(ParameterError):
        F.write_animation(tmp_path / "a.gif", [_img(10, 10), _img(12, 10)])


def test_mp4_has_the_requested_frame_count(tmp_path):
    import imageio_ffmpeg as ffmpeg
    frames = _frames(10, h=33, w=47)  # odd sizes are padded to even
    F.write_animation(tmp_path / "a.mp4", frames, fps=10)
    nframes, _secs = ffmpeg.count_frames_and_secs(str(tmp_path / "a.mp4"))
    assert nframes == 10


def test_mp4_without_imageio_ffmpeg_says_what_to_install(tmp_path, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)
    with pytest.raises(ParameterError, match="pip install imageio-ffmpeg"):
        F.write_animation(tmp_path / "a.mp4", _frames(2))


# --------------------------------------------------------------------------
# meshes and views (no GL)
# --------------------------------------------------------------------------
def test_resolve_mesh_from_name_path_and_arrays(tmp_path):
    import trimesh

    mesh, label = F.resolve_mesh("torus")
    assert label == "torus" and len(mesh.faces) > 0
    p = tmp_path / "ball.ply"
    trimesh.creation.icosphere(subdivisions=1).export(p)
    mesh, label = F.resolve_mesh(p)
    assert label == "ball" and len(mesh.faces) == 80
    ico = trimesh.creation.icosphere(subdivisions=0)
    mesh, label = F.resolve_mesh((np.asarray(ico.vertices), np.asarray(ico.faces)))
    assert label == "mesh" and len(mesh.faces) == 20


def test_resolve_mesh_unknown_name_lists_the_bundled_meshes():
    with pytest.raises(MeshError, match="torus"):
        F.resolve_mesh("no_such_mesh_here")


def test_resolve_meshes_keeps_dict_labels():
    out = F.resolve_meshes({"ring": "torus", "ball": "sphere"}, progress=False)
    assert [label for _, label in out] == ["ring", "ball"]


def test_camera_for_views():
    mesh, _ = F.resolve_mesh("sphere")
    cam = F.camera_for(mesh, (30, 20))
    assert cam.pose.shape == (4, 4)
    assert F.camera_for(mesh, cam) is cam
    F.camera_for(mesh, {"azimuth": 10, "elevation": 5})
    for bad in [(1,), (1, 2, 3, 4), ("a", "b"), (0, 0, -1), {"zoom": 2}]:
        with pytest.raises(ParameterError):
            F.camera_for(mesh, bad)


def test_caption_names_mode_filter_and_time():
    from inkedu.ramp import InkRamp

    assert F.caption("radial", "line", 12.34) == "radial · linear · 12.3 ms"
    assert F.caption("max", {"filter": "nearest"}, 123.4) == "max · nearest · 123 ms"
    assert F.caption("toon", None, None) == "toon · nearest · – ms"
    custom = F.caption("mean", None, 1.0, overrides={"ramp1": InkRamp(filter="nearest")})
    assert custom == "mean · nearest · 1.0 ms"


# --------------------------------------------------------------------------
# the figure pipeline with a stand-in renderer (no GL): layout, captions, calls
# --------------------------------------------------------------------------
class _FakeRenderer:
    calls: list = []
    cameras: list = []

    def __init__(self, width=512, height=512, antialias=False):
        self.width, self.height, self.antialias = width, height, antialias
        self.last_frame_ms = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def render(self, mesh, mode="radial", camera=None, style=None, **overrides):
        from inkedu import InkStyle

        st = InkStyle.coerce(style).replace(**overrides)
        type(self).calls.append((self.width, self.height, mode, st.passes))
        type(self).cameras.append(camera)
        img = np.full((self.height, self.width, 3), 255, np.uint8)
        img[self.height // 4: 3 * self.height // 4, self.width // 4: 3 * self.width // 4] = 0
        self.last_frame_ms = 1.5
        return img


@pytest.fixture
def fake_renderer(monkeypatch):
    import sys
    import types

    mod = types.ModuleType("inkedu.render.renderer")
    mod.InkRenderer = _FakeRenderer
    monkeypatch.setitem(sys.modules, "inkedu.render.renderer", mod)
    _FakeRenderer.calls = []
    _FakeRenderer.cameras = []
    return _FakeRenderer


def test_compare_layout_and_captions_with_a_stand_in(fake_renderer, tmp_path):
    fig = F.compare({"ring": "torus", "ball": "sphere"}, modes="radial,mean", size=(50, 40),
                    views=[(0, 0), (90, 0)], supersample=2, progress=False)
    assert fig.inkedu_layout["rows"] == 4 and fig.inkedu_layout["cols"] == 2
    assert fig.inkedu_layout["cell"] == (40, 50)
    # supersampled at 2x; one warm-up render per mesh; then rows x cols panels
    assert {c[:2] for c in fake_renderer.calls} == {(100, 80)}
    assert len(fake_renderer.calls) == 2 + 4 * 2
    texts = [t.get_text() for t in fig.texts]
    assert texts.count("radial · linear · 1.5 ms") == 4
    assert "ring · az 0° · el 0°" in texts and "ball · az 90° · el 0°" in texts
    img = fig.inkedu_images[0][0]
    assert img.shape == (40, 50, 3) and img[20, 25].tolist() == [0, 0, 0]
    with Image.open(F.save(fig, tmp_path / "c.png")) as im:
        assert im.size == F.pixel_size(fig)


def test_breakdown_asks_for_each_pass(fake_renderer):
    fig = F.breakdown("torus", "max", size=32, warmup=False)
    assert [c[3] for c in fake_renderer.calls] == ["pass1", "pass2", "both"]
    assert fig.inkedu_layout["cols"] == 3
    with pytest.raises(ParameterError):
        F.breakdown("torus", "contour")


def test_ramp_gallery_rows_are_ramps(fake_renderer):
    fig = F.ramp_gallery("torus", None, size=32)
    assert fig.inkedu_layout["rows"] == 2
    assert fig.inkedu_layout["cols"] == len(F.gallery_ramps())
    assert [c[2] for c in fake_renderer.calls][-1] == "toon"  # a ToonRamp renders in toon mode
    texts = [t.get_text() for t in fig.texts]
    assert any(t.startswith("nearest · nearest") for t in texts)


def test_turntable_writes_every_frame(fake_renderer, tmp_path):
    out = F.turntable("torus", tmp_path / "t.gif", frames=5, size=24, progress=False)
    assert out.is_file()
    assert sum(1 for c in fake_renderer.calls) == 5
    with pytest.raises(ParameterError):
        F.turntable("torus", tmp_path / "t.gif", frames=0)
    with pytest.raises(ParameterError):
        F.turntable("torus", tmp_path / "t.mov", frames=3)


@pytest.mark.parametrize("frames,start", [(8, 10.0), (5, -90.0), (1, 0.0)])
def test_turntable_is_one_full_turn_in_equal_steps(fake_renderer, frames, start):
    """Frame i looks from azimuth start + 360 i / N: equal steps, and the last frame is not
    the first (the loop closes with one more step of 360/N, not a repeated frame)."""
    list(F.turntable_frames("torus", "mean", frames, size=16, elevation=25.0, start_azimuth=start,
                            progress=False))
    cams = fake_renderer.cameras
    assert len(cams) == frames
    offsets = np.array([c.position - c.target for c in cams])
    azimuth = np.degrees(np.arctan2(offsets[:, 0], offsets[:, 2]))  # 0 on +z, 90 on +x
    elevation = np.degrees(np.arcsin(offsets[:, 1] / np.linalg.norm(offsets, axis=1)))
    np.testing.assert_allclose(elevation, 25.0, atol=1e-9)
    turned = (azimuth - start) % 360.0
    turned[np.isclose(turned, 360.0)] = 0.0
    np.testing.assert_allclose(turned, 360.0 * np.arange(frames) / frames, atol=1e-9)
    distance = np.linalg.norm(offsets, axis=1)
    np.testing.assert_allclose(distance, distance[0], rtol=1e-12)


def test_unknown_mode_is_refused(fake_renderer):
    with pytest.raises(ParameterError, match="unknown mode"):
        F.compare("torus", modes=["radial", "shiny"])
    with pytest.raises(ParameterError):
        F.compare("torus", modes=[])


# --------------------------------------------------------------------------
# rendered figures (GL)
# --------------------------------------------------------------------------
gl = pytest.mark.gl


@gl
def test_compare_png_has_the_requested_panel_size(tmp_path):
    fig = F.compare(["torus", "sphere"], modes=["radial", "mean", "max"], size=96)
    assert fig.inkedu_layout["rows"] == 2 and fig.inkedu_layout["cols"] == 3
    assert fig.inkedu_layout["cell"] == (96, 96)
    out = F.save(fig, tmp_path / "c.png")
    m = F.layout_metrics(96, 96)
    with Image.open(out) as im:
        assert im.size == (m.label + 3 * 96 + 4 * m.pad, 2 * (96 + m.caption) + 3 * m.pad)
    imgs = fig.inkedu_images
    assert all(i.shape == (96, 96, 3) and i.dtype == np.uint8 for r in imgs for i in r)
    # ink on paper: every panel has dark and white pixels
    for r in imgs:
        for i in r:
            assert i.min() < 128 and i.max() == 255
    caps = [t.get_text() for t in fig.texts]
    assert any(c.startswith("radial · linear · ") and c.endswith(" ms") for c in caps)
    assert "torus" in caps and "sphere" in caps


@gl
def test_compare_pdf_and_svg(tmp_path):
    fig = F.compare("torus", modes="mean,gaussian", views=[(0, 30), (90, 10)], size=64)
    assert fig.inkedu_layout["rows"] == 2
    pdf = F.save(fig, tmp_path / "c.pdf")
    assert _pdf_pages(pdf) == 1
    svg = F.save(fig, tmp_path / "c.svg")
    ET.parse(svg)


@gl
def test_compare_refuses_unknown_modes_before_loading():
    with pytest.raises(ParameterError, match="unknown mode"):
        F.compare("no_such_mesh", modes=["radial", "shiny"])


@gl
def test_supersampling_keeps_the_size():
    t0 = time.perf_counter()
    img, ms = F.still("torus", "mean", size=(80, 60), supersample=2)
    wall_ms = (time.perf_counter() - t0) * 1000.0
    assert img.shape == (60, 80, 3)
    # the frame time is the renderer's measurement of one frame: positive, finite, in
    # milliseconds, and shorter than the whole call (which also loads and warms up)
    assert isinstance(ms, float) and math.isfinite(ms) and 0 < ms < wall_ms


@gl
def test_breakdown_has_three_panels(tmp_path):
    fig = F.breakdown("torus", "mean", size=64)
    assert fig.inkedu_layout["cols"] == 3
    caps = " ".join(t.get_text() for t in fig.texts)
    assert "pass 1" in caps and "pass 2" in caps and "combined" in caps
    p1, p2, both = fig.inkedu_images[0]
    assert not np.array_equal(p1, p2)
    with Image.open(F.save(fig, tmp_path / "b.png")) as im:
        assert im.size == F.pixel_size(fig)


@gl
def test_ramp_gallery_shows_each_ramp_with_its_image(tmp_path):
    from inkedu.ramp import InkRamp

    ramps = {"thin": InkRamp(stroke_width=0.1), "hard": InkRamp(filter="nearest")}
    fig = F.ramp_gallery("torus", ramps, mode="mean", size=64)
    assert fig.inkedu_layout["rows"] == 2 and fig.inkedu_layout["cols"] == 2
    thin, hard = fig.inkedu_images[0]
    assert not np.array_equal(thin, hard)
    fig2 = F.ramp_gallery("torus", None, size=48)
    assert fig2.inkedu_layout["cols"] == len(F.gallery_ramps())
    F.save(fig2, tmp_path / "r.pdf")


@gl
def test_turntable_gif_has_the_requested_frame_count(tmp_path):
    out = F.turntable("torus", tmp_path / "spin.gif", mode="mean", frames=6, size=48,
                      elevation=30, progress=False)
    with Image.open(out) as im:
        assert im.n_frames == 6
        assert im.size == (48, 48)
