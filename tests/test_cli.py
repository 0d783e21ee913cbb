"""The ``inkedu`` command line: help, every error path, and the commands end to end."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from inkedu import cli
from inkedu.cli import main

REPO = Path(__file__).resolve().parents[1]
COMMANDS = ("render", "compare", "breakdown", "ramps", "turntable", "bench", "batch", "demo", "doctor",
            "tutorials")


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def assert_one_line_error(code, err, expected_code=None, match=None):
    assert code != 0
    if expected_code is not None:
        assert code == expected_code, err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert lines[0].startswith("inkedu: error: "), err
    assert "Traceback" not in err
    if match is not None:
        assert match in lines[0], lines[0]


@pytest.fixture
def ball(tmp_path):
    import trimesh

    p = tmp_path / "ball.obj"
    trimesh.creation.icosphere(subdivisions=2).export(p)
    return p


# --------------------------------------------------------------------------
# help
# --------------------------------------------------------------------------
def test_python_m_inkedu_help_in_a_subprocess():
    out = subprocess.run([sys.executable, "-m", "inkedu", "--help"], capture_output=True, text=True,
                         timeout=120, cwd=REPO)
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("usage: inkedu")
    for cmd in COMMANDS:
        assert cmd in out.stdout


@pytest.mark.parametrize("cmd", COMMANDS)
def test_every_command_has_help(capsys, cmd):
    code, out, err = run(capsys, cmd, "--help")
    assert code == 0
    assert out.startswith(f"usage: inkedu {cmd}")
    assert err == ""


def test_version(capsys):
    import inkedu

    code, out, _ = run(capsys, "--version")
    assert code == 0 and inkedu.__version__ in out


def test_no_command_is_a_usage_error(capsys):
    code, _, err = run(capsys)
    assert_one_line_error(code, err, 2, "choose a command")


def test_console_script_is_declared():
    text = (REPO / "pyproject.toml").read_text()
    assert 'inkedu = "inkedu.cli:main"' in text


# --------------------------------------------------------------------------
# error paths (none of them needs OpenGL: all fail before rendering)
# --------------------------------------------------------------------------
def test_bad_mesh_path(capsys, tmp_path):
    code, out, err = run(capsys, "render", str(tmp_path / "missing.obj"), "-o", str(tmp_path / "o.png"))
    assert_one_line_error(code, err, 1, "missing.obj")
    assert out == "" and not (tmp_path / "o.png").exists()


def test_unreadable_mesh_file(capsys, tmp_path):
    bad = tmp_path / "junk.ply"
    bad.write_bytes(b"ply\nthis is not a mesh\n\x00\x01")
    code, _, err = run(capsys, "render", str(bad), "-o", str(tmp_path / "o.png"))
    assert_one_line_error(code, err, 1)


def test_bad_mesh_among_several(capsys, tmp_path):
    code, _, err = run(capsys, "compare", "torus", "nope_not_a_mesh", "-o", str(tmp_path / "c.png"))
    assert_one_line_error(code, err, 1, "nope_not_a_mesh")


@pytest.mark.parametrize("argv", [
    ["render", "torus", "--mode", "shiny"],
    ["compare", "torus", "--modes", "radial,shiny"],
    ["compare", "torus", "--modes", ","],
    ["turntable", "torus", "--mode", "Radiall"],
    ["bench", "--modes", "fast"],
])
def test_unknown_mode(capsys, tmp_path, argv):
    code, _, err = run(capsys, *argv, "-o", str(tmp_path / "x.png")) if argv[0] != "bench" \
        else run(capsys, *argv)
    assert_one_line_error(code, err, 2)
    assert "mode" in err


@pytest.mark.parametrize("frames", ["0", "-3", "abc", "2.5", "100001"])
def test_bad_frame_count(capsys, tmp_path, frames):
    code, _, err = run(capsys, "turntable", "torus", "--frames", frames, "-o", str(tmp_path / "t.gif"))
    assert_one_line_error(code, err, 2, "--frames")


@pytest.mark.parametrize("argv", [
    ["render", "torus", "--size", "0"],
    ["render", "torus", "--size", "big"],
    ["render", "torus", "--azimuth", "north"],
    ["render", "torus", "--distance", "-1"],
    ["render", "torus", "--stroke-width", "2"],
    ["render", "torus", "--supersample", "9"],
    ["render", "torus", "--style", "novalue"],
    ["compare", "torus", "--view", "30"],
    ["compare", "torus", "--dpi", "0"],
    ["turntable", "torus", "--fps", "0"],
    ["render", "torus", "--bogus-flag"],
])
def test_bad_option_values(capsys, tmp_path, argv):
    suffix = ".gif" if argv[0] == "turntable" else ".png"
    code, _, err = run(capsys, *argv, "-o", str(tmp_path / f"x{suffix}"))
    assert_one_line_error(code, err, 2)


def test_missing_output_option(capsys):
    code, _, err = run(capsys, "render", "torus")
    assert_one_line_error(code, err, 2, "-o")


@pytest.mark.parametrize("argv,name", [
    (["render", "torus"], "x.pdf"),
    (["render", "torus"], "x"),
    (["compare", "torus"], "x.jpg"),
    (["turntable", "torus"], "x.png"),
    (["breakdown", "torus"], "x.gif"),
])
def test_unsupported_output_suffix(capsys, tmp_path, argv, name):
    code, _, err = run(capsys, *argv, "-o", str(tmp_path / name))
    assert_one_line_error(code, err, 2)
    assert not (tmp_path / name).exists()


@pytest.mark.parametrize("argv,name", [
    (["render", "torus"], "x.png"),
    (["compare", "torus"], "x.pdf"),
    (["turntable", "torus"], "x.gif"),
    (["breakdown", "torus"], "x.svg"),
    (["ramps", "torus"], "x.png"),
    (["demo"], "x.png"),
])
def test_existing_output_is_kept_without_force(capsys, tmp_path, argv, name):
    out = tmp_path / name
    out.write_bytes(b"precious")
    code, stdout, err = run(capsys, *argv, "-o", str(out))
    assert_one_line_error(code, err, 1, "--force")
    assert out.read_bytes() == b"precious"
    assert stdout == ""


def test_output_in_a_folder_under_a_file(capsys, tmp_path):
    blocker = tmp_path / "afile"
    blocker.write_text("x")
    code, _, err = run(capsys, "render", "torus", "-o", str(blocker / "sub" / "o.png"))
    assert_one_line_error(code, err, 1, "not a folder")


def test_output_in_a_read_only_folder(capsys, tmp_path, monkeypatch):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    # root may write anywhere, so also make the permission check itself say no
    real_access = os.access
    monkeypatch.setattr(os, "access", lambda p, mode, **kw: False if Path(p) == ro else real_access(p, mode, **kw))
    try:
        code, _, err = run(capsys, "render", "torus", "-o", str(ro / "o.png"))
    finally:
        ro.chmod(0o700)
    assert_one_line_error(code, err, 1, "not writable")


def test_output_is_a_folder(capsys, tmp_path):
    d = tmp_path / "d.png"
    d.mkdir()
    code, _, err = run(capsys, "render", "torus", "-o", str(d), "--force")
    assert_one_line_error(code, err, 1, "folder")


def test_mp4_without_imageio_ffmpeg(capsys, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)
    code, _, err = run(capsys, "turntable", "torus", "-o", str(tmp_path / "t.mp4"))
    assert_one_line_error(code, err, 2, "pip install imageio-ffmpeg")


def test_ramp_image_missing(capsys, tmp_path):
    code, _, err = run(capsys, "render", "torus", "--ramp-image", str(tmp_path / "nope.png"),
                       "-o", str(tmp_path / "o.png"))
    assert_one_line_error(code, err, 1, "nope.png")


def test_an_unexpected_exception_is_one_line_without_debug(capsys, tmp_path, monkeypatch):
    def boom(args):
        raise ZeroDivisionError("oops")

    monkeypatch.setitem(cli._COMMANDS, "render", boom)
    code, _, err = run(capsys, "render", "torus", "-o", str(tmp_path / "o.png"))
    assert_one_line_error(code, err, 1, "--debug")
    with pytest.raises(ZeroDivisionError):
        main(["--debug", "render", "torus", "-o", str(tmp_path / "o.png")])
    with pytest.raises(ZeroDivisionError):
        main(["render", "torus", "-o", str(tmp_path / "o.png"), "--debug"])


def test_a_multiline_inkedu_error_is_printed_on_one_line(capsys, tmp_path, monkeypatch):
    from inkedu.errors import BackendError

    def no_gl(args):
        raise BackendError("no GL here.\n  egl: missing\nInstall them with:\n    apt-get install x")

    monkeypatch.setitem(cli._COMMANDS, "render", no_gl)
    code, _, err = run(capsys, "render", "torus", "-o", str(tmp_path / "o.png"))
    assert_one_line_error(code, err, 1, "apt-get install x")


def _render_raises(monkeypatch, exc):
    """Make the render command fail inside the library, as a full disk or Ctrl-C would."""
    from inkedu import figures

    def still(*args, **kwargs):
        raise exc

    monkeypatch.setattr(figures, "still", still)


def test_an_oserror_at_run_time_is_exit_1_with_the_reason_and_the_file(capsys, tmp_path, monkeypatch):
    out = tmp_path / "o.png"
    _render_raises(monkeypatch, OSError(28, "No space left on device", str(out)))
    code, stdout, err = run(capsys, "render", "torus", "-o", str(out))
    assert_one_line_error(code, err, 1, f"No space left on device: {out}")
    assert stdout == "" and not out.exists()
    with pytest.raises(OSError):
        main(["render", "torus", "-o", str(out), "--debug"])


def test_out_of_memory_is_exit_1_with_what_to_try(capsys, tmp_path, monkeypatch):
    _render_raises(monkeypatch, MemoryError())
    code, stdout, err = run(capsys, "render", "torus", "-o", str(tmp_path / "o.png"))
    assert_one_line_error(code, err, 1, "out of memory; try a smaller --size")
    assert stdout == ""
    with pytest.raises(MemoryError):
        main(["render", "torus", "-o", str(tmp_path / "o.png"), "--debug"])


def test_ctrl_c_is_exit_130_and_one_line(capsys, tmp_path, monkeypatch):
    _render_raises(monkeypatch, KeyboardInterrupt())
    code, stdout, err = run(capsys, "render", "torus", "-o", str(tmp_path / "o.png"))
    assert code == 130
    assert err.splitlines() == ["inkedu: interrupted"] and stdout == ""
    with pytest.raises(KeyboardInterrupt):
        main(["render", "torus", "-o", str(tmp_path / "o.png"), "--debug"])


def test_errors_in_a_subprocess_have_no_traceback(tmp_path):
    out = subprocess.run([sys.executable, "-m", "inkedu", "render", str(tmp_path / "none.obj"),
                          "-o", str(tmp_path / "o.png")], capture_output=True, text=True,
                         timeout=120, cwd=REPO)
    assert out.returncode == 1
    assert "Traceback" not in out.stderr
    assert out.stderr.strip().count("\n") == 0
    assert out.stderr.startswith("inkedu: error: ")


# --------------------------------------------------------------------------
# the commands end to end (GL)
# --------------------------------------------------------------------------
gl = pytest.mark.gl


@gl
def test_render_writes_the_requested_size_and_prints_the_path(capsys, tmp_path, ball):
    out = tmp_path / "sub" / "r.png"  # a missing folder is created
    code, stdout, err = run(capsys, "render", str(ball), "--mode", "radial", "--size", "96x64",
                            "--azimuth", "30", "--elevation", "20", "-o", str(out))
    assert code == 0, err
    assert stdout.strip() == str(out)
    with Image.open(out) as im:
        assert im.size == (96, 64)
    # --force overwrites
    code, _, err = run(capsys, "render", "torus", "--mode", "mean", "--size", "48", "--supersample", "2",
                       "--filter", "nearest", "-o", str(out), "--force", "-q")
    assert code == 0, err
    with Image.open(out) as im:
        assert im.size == (48, 48)


@gl
def test_render_passes_and_ramp_options(capsys, tmp_path):
    for passes in ("pass1", "pass2"):
        out = tmp_path / f"{passes}.png"
        code, _, err = run(capsys, "render", "torus", "--mode", "mean", "--passes", passes,
                           "--stroke-width", "0.3", "--softness", "0.1", "--size", "48", "-o", str(out))
        assert code == 0, err
    a = np.asarray(Image.open(tmp_path / "pass1.png"))
    b = np.asarray(Image.open(tmp_path / "pass2.png"))
    assert not np.array_equal(a, b)


@gl
def test_compare_pdf_has_one_page(capsys, tmp_path, ball):
    from inkedu.figures import count_pdf_pages as _count_pdf_pages

    out = tmp_path / "fig.pdf"
    code, stdout, err = run(capsys, "compare", "torus", str(ball), "--modes", "radial,mean,max",
                            "--size", "64", "-o", str(out), "-q")
    assert code == 0, err
    assert stdout.strip() == str(out)
    assert _count_pdf_pages(out.read_bytes()) == 1


@gl
def test_compare_png_size(capsys, tmp_path):
    from inkedu.figures import layout_metrics

    out = tmp_path / "fig.png"
    code, _, err = run(capsys, "compare", "torus", "--modes", "mean,max", "--size", "80",
                       "--view", "0,20", "--view", "90,20", "-o", str(out))
    assert code == 0, err
    m = layout_metrics(80, 80)
    with Image.open(out) as im:
        assert im.size == (m.label + 2 * 80 + 3 * m.pad, 2 * (80 + m.caption) + 3 * m.pad)


@gl
def test_turntable_gif_has_the_requested_frame_count(capsys, tmp_path):
    out = tmp_path / "spin.gif"
    code, stdout, err = run(capsys, "turntable", "torus", "--mode", "mean", "--frames", "8",
                            "--size", "40", "--elevation", "35", "-o", str(out))
    assert code == 0, err
    assert stdout.strip() == str(out)
    with Image.open(out) as im:
        assert im.n_frames == 8 and im.size == (40, 40)
    assert not list(tmp_path.glob(".*partial*"))


@gl
def test_turntable_mp4_has_the_requested_frame_count(capsys, tmp_path):
    import imageio_ffmpeg as ffmpeg
    out = tmp_path / "spin.mp4"
    code, _, err = run(capsys, "turntable", "torus", "--frames", "6", "--size", "48", "-q",
                       "-o", str(out))
    assert code == 0, err
    assert ffmpeg.count_frames_and_secs(str(out))[0] == 6


@gl
def test_breakdown_and_ramps(capsys, tmp_path):
    code, _, err = run(capsys, "breakdown", "torus", "--mode", "mean", "--size", "48",
                       "-o", str(tmp_path / "b.svg"))
    assert code == 0, err
    code, _, err = run(capsys, "breakdown", "torus", "--mode", "toon", "-o", str(tmp_path / "t.png"))
    assert_one_line_error(code, err, 2, "single pass")
    code, _, err = run(capsys, "ramps", "torus", "--size", "40", "-o", str(tmp_path / "r.png"))
    assert code == 0, err


@gl
def test_bench_prints_a_table(capsys):
    code, out, err = run(capsys, "bench", "--meshes", "torus", "--modes", "radial,mean", "--size", "64",
                         "--frames", "2", "-q")
    assert code == 0, err
    lines = out.splitlines()
    assert any(ln.startswith("mesh") and "fps" in ln for ln in lines)
    assert sum(1 for ln in lines if ln.startswith("torus")) == 2


@gl
def test_bench_json(capsys):
    import json

    code, out, err = run(capsys, "bench", "--meshes", "sphere", "--modes", "mean", "--size", "32",
                         "--frames", "1", "--json", "-q")
    assert code == 0, err
    rows = json.loads(out)
    assert rows[0]["mesh"] == "sphere" and rows[0]["fps"] > 0


@gl
def test_demo_writes_every_mode(capsys, tmp_path):
    out = tmp_path / "out" / "demo_compare.png"
    code, stdout, err = run(capsys, "demo", "--size", "64", "-o", str(out), "-q")
    assert code == 0, err
    hero = out.with_name("demo_styles.png")
    assert stdout.split() == [str(out), str(hero)]
    with Image.open(out) as im:
        assert im.size[0] > 7 * 64
    with Image.open(hero) as im:  # 3 meshes x (paper, line, wash)
        assert 3 * 64 < im.size[0] < 4 * 64 + 200 and 3 * 64 < im.size[1]
    code, _, err = run(capsys, "demo", "--size", "64", "-o", str(out), "-q")
    assert code == 1 and "exists" in err  # no --force: nothing overwritten


@gl
@pytest.mark.slow
def test_make_demo_output_exists(tmp_path):
    makefile = REPO / "Makefile"
    assert makefile.is_file() and "demo:" in makefile.read_text()
    assert shutil.which("make") is not None, "make is needed for the README's main job"
    out = subprocess.run(["make", "demo"], cwd=REPO, capture_output=True, text=True, timeout=900)
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    assert (REPO / "out" / "demo_compare.png").is_file()
    assert (REPO / "out" / "demo_styles.png").is_file()
    assert "demo_compare.png" in out.stdout


# --------------------------------------------------------------------------
# issue 15: quiet means quiet, odd encodings, deep ramp images
# --------------------------------------------------------------------------
@pytest.fixture(scope="module")
def big_mesh(tmp_path_factory):
    """A torus of 202 500 faces: above the curvature bar's threshold (200 000)."""
    import trimesh

    from inkedu.shapes import torus

    v, f = torus(3.0, 1.0, 450, 225)
    p = tmp_path_factory.mktemp("big") / "big_torus.ply"
    trimesh.Trimesh(v, f, process=False).export(p)
    return p


def test_quiet_silences_every_bar_even_the_renderers_curvature(big_mesh, tmp_path):
    out = tmp_path / "q.png"
    env = dict(os.environ, TQDM_MININTERVAL="0")
    res = subprocess.run([sys.executable, "-m", "inkedu", "render", str(big_mesh), "-s", "48", "-q",
                          "-o", str(out)], capture_output=True, text=True, cwd=REPO, env=env, timeout=600)
    assert res.returncode == 0, res.stderr
    assert res.stderr == "", res.stderr  # before: "inkedu curvature: ...%|..." under -q
    assert res.stdout.strip() == str(out)


def test_without_quiet_the_big_steps_show_their_bars(big_mesh, tmp_path):
    res = subprocess.run([sys.executable, "-m", "inkedu", "render", str(big_mesh), "-s", "48",
                          "-o", str(tmp_path / "v.png")], capture_output=True, text=True, cwd=REPO,
                         timeout=600)
    assert res.returncode == 0, res.stderr
    assert "inkedu curvature" in res.stderr


def test_an_ascii_stdout_still_reports_a_non_ascii_path(tmp_path):
    out = tmp_path / "墨 ñ.png"
    env = dict(os.environ, PYTHONIOENCODING="ascii")
    res = subprocess.run([sys.executable, "-m", "inkedu", "render", "sphere", "-s", "32", "-q",
                          "-o", str(out)], capture_output=True, text=True, cwd=REPO, env=env,
                         encoding="ascii", errors="strict", timeout=300)
    assert res.returncode == 0, res.stderr
    assert out.exists()
    assert res.stderr == ""
    assert res.stdout.strip().endswith(r"\u58a8 \xf1.png")


def test_a_16_bit_ramp_image_renders_like_its_8_bit_twin(capsys, tmp_path):
    ramp = np.linspace(0.0, 1.0, 64)[:, None] * np.ones((1, 4))
    Image.fromarray(np.round(ramp * 65535).astype(np.uint16)).save(tmp_path / "g16.png")
    Image.fromarray(np.round(ramp * 255).astype(np.uint8)).save(tmp_path / "g8.png")
    for name in ("g16", "g8"):
        code, _, err = run(capsys, "render", "torus", "-s", "48", "--ramp-image", str(tmp_path / f"{name}.png"),
                           "-o", str(tmp_path / f"{name}_out.png"))
        assert code == 0, err
    a = np.asarray(Image.open(tmp_path / "g16_out.png"))
    b = np.asarray(Image.open(tmp_path / "g8_out.png"))
    np.testing.assert_array_equal(a, b)


def test_a_huge_ramp_image_is_one_line(capsys, tmp_path):
    Image.new("L", (4, 20000), 128).save(tmp_path / "huge.png")
    code, _, err = run(capsys, "render", "torus", "-s", "32", "--ramp-image", str(tmp_path / "huge.png"),
                       "-o", str(tmp_path / "x.png"))
    assert_one_line_error(code, err, 2, match="16384")


def test_a_far_distance_is_one_line_without_warnings(capsys, tmp_path):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        code, _, err = run(capsys, "render", "torus", "-s", "32", "--distance", "1e300",
                           "-o", str(tmp_path / "x.png"))
    assert_one_line_error(code, err, 2, match="distance")
