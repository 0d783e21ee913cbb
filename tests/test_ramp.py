"""Ink ramps (inkedu.ramp): the paper's Fig. 4 texture and the toon ramp of Eq. (1)."""

from __future__ import annotations

import numpy as np
import pytest

from inkedu.errors import ParameterError
from inkedu.ramp import InkRamp, ToonRamp


def test_black_band_width_is_stroke_width():
    r = InkRamp(stroke_width=0.3, softness=0.0, filter="nearest", size=(200, 4))
    v = (np.arange(200) + 0.5) / 200
    g = r.sample(v)
    assert np.all(g[v < 0.3] == 0)
    assert np.all(g[v > 0.3] == 255)
    # the band scales with stroke_width
    wide = InkRamp(stroke_width=0.5, softness=0.0, filter="nearest", size=(200, 4)).sample(v)
    assert (wide == 0).sum() > (g == 0).sum()


def test_softness_gives_a_monotone_transition():
    r = InkRamp(stroke_width=0.2, softness=0.4)
    v = np.linspace(0, 1, 101)
    g = r.sample(v)
    assert np.all(np.diff(g) >= -1e-9)
    mid = g[(v > 0.25) & (v < 0.55)]
    assert np.all((mid > 0) & (mid < 255))
    hard = InkRamp(stroke_width=0.2, softness=0.0, filter="nearest").sample(v)
    assert set(np.unique(hard)) <= {0.0, 255.0}


def test_the_transition_is_smooth_at_both_ends():
    """The ink-to-paper transition starts and ends with zero slope (no visible edge where the
    band meets it, nor where it meets the paper) and is symmetric about its middle."""
    r = InkRamp(stroke_width=0.2, softness=0.4)
    eps = 1e-4
    for end in (0.2, 0.6):  # the band's top and the paper's start
        below, at, above = r.profile(np.array([end - eps, end, end + eps]))
        assert abs(above - below) / (2 * eps) < 0.01, end
    x = np.linspace(0.0, 0.4, 41)
    np.testing.assert_allclose(r.profile(0.2 + x) + r.profile(0.6 - x), 1.0, atol=1e-12)
    assert r.profile(0.4) == pytest.approx(0.5)
    assert np.all(np.diff(r.profile(0.2 + x)) > 0)


def test_tones_quantise_the_transition():
    r = InkRamp(stroke_width=0.1, softness=0.8, tones=4, filter="nearest", pale=0.0)
    levels = np.unique(r.image())
    assert len(levels) <= 4
    assert len(np.unique(InkRamp(stroke_width=0.1, softness=0.8, filter="nearest", pale=0.0).image())) > 4


def test_image_orientation_paper_on_top_ink_at_bottom():
    img = InkRamp(stroke_width=0.25, softness=0.0).image()
    assert img.dtype == np.uint8 and img.ndim == 2
    assert img[0, 0] == 255 and img[-1, 0] == 0


def test_paper_colour_and_rgb():
    r = InkRamp(paper=(0.95, 0.92, 0.85), stroke_width=0.2, softness=0.1)
    img = r.image()
    assert img.shape[2] == 3
    np.testing.assert_allclose(img[0, 0] / 255.0, (0.95, 0.92, 0.85), atol=1 / 255)
    np.testing.assert_allclose(r.paper_rgb, (0.95, 0.92, 0.85))
    assert r.sample(0.9).shape == (3,)


def test_pale_along_u_makes_far_ink_lighter():
    r = InkRamp(stroke_width=0.3, softness=0.0, pale=0.6)
    assert r.sample(0.1, u=0.0) < r.sample(0.1, u=1.0)
    assert r.sample(0.1, u=1.0) == pytest.approx(0.6 * 255, abs=3)
    flat = InkRamp(stroke_width=0.3, softness=0.0, pale=0.0)
    assert flat.sample(0.1, u=0.0) == flat.sample(0.1, u=1.0)


def test_grain_varies_along_u_deterministically():
    a = InkRamp(grain=0.5, seed=3, pale=0.0).image()
    b = InkRamp(grain=0.5, seed=3, pale=0.0).image()
    np.testing.assert_array_equal(a, b)
    assert a[-1].std() > 0  # the stroke band varies along u
    assert InkRamp(grain=0.0, pale=0.0).image()[-1].std() == 0


def test_linear_vs_nearest_sampling_and_clamp_to_edge():
    r = InkRamp(stroke_width=0.5, softness=0.0, size=(2, 1))
    # two texels: ink at v<0.5, paper above; linear blends between texel centres
    assert r.sample(0.5, filter="linear") == pytest.approx(127.5)
    assert r.sample(0.5, filter="nearest") == 255
    assert r.sample(-3.0) == 0 and r.sample(7.0) == 255  # clamped, not wrapped


def test_from_image_round_trip(tmp_path):
    src = InkRamp(stroke_width=0.3, softness=0.2, pale=0.5)
    img = src.image()
    again = InkRamp.from_image(img)
    np.testing.assert_array_equal(again.image(), img)
    from PIL import Image

    p = tmp_path / "ramp.png"
    Image.fromarray(img).save(p)
    loaded = InkRamp.from_image(p, filter="nearest")
    np.testing.assert_array_equal(loaded.image(), img)
    assert loaded.filter == "nearest"
    assert loaded.paper_rgb[0] == pytest.approx(1.0)
    floats = InkRamp.from_image(img.astype(float) / 255.0)
    np.testing.assert_array_equal(floats.image(), img)


def test_from_image_rejects_garbage(tmp_path):
    with pytest.raises(ParameterError):
        InkRamp.from_image(np.zeros((4, 4, 2)))
    bad = tmp_path / "x.png"
    bad.write_text("not a picture")
    with pytest.raises(ParameterError):
        InkRamp.from_image(bad)


@pytest.mark.parametrize("kwargs", [
    dict(stroke_width=1.5), dict(softness=-0.1), dict(filter="cubic"), dict(tones=1),
    dict(paper="white"), dict(size=(1, 1)), dict(pale=2.0), dict(stroke_width=float("nan")),
])
def test_bad_parameters_raise(kwargs):
    with pytest.raises(ParameterError):
        InkRamp(**kwargs)


def test_toon_ramp_levels():
    t = ToonRamp(3)
    assert t.shape == (3, 1) and t.filter == "nearest"
    row = t.image().ravel()
    assert len(row) == 3 and np.all(np.diff(row.astype(int)) > 0) and row[-1] == 255
    assert ToonRamp([0.1, 0.5, 0.9, 1.0]).levels == 4
    g = t.sample(np.linspace(0, 1, 50))
    assert len(np.unique(g)) == 3
    assert len(np.unique(t.sample(np.linspace(0, 1, 50), filter="linear"))) > 3
    assert InkRamp.toon(4).levels == 4
    with pytest.raises(ParameterError):
        ToonRamp(1)
    with pytest.raises(ParameterError):
        ToonRamp([0.5, 1.5])


def test_key_changes_with_content_not_identity():
    assert InkRamp().key == InkRamp().key
    assert InkRamp().key != InkRamp(stroke_width=0.4).key
    assert InkRamp().with_filter("nearest").filter == "nearest"


def test_public_names():
    import inkedu

    assert inkedu.InkRamp is InkRamp and inkedu.ToonRamp is ToonRamp


# ---- ramp images at their real depth (issue 15) -------------------------------------

def _ramp_values(n=256, w=8):
    return np.linspace(0.0, 1.0, n)[:, None] * np.ones((1, w))


def test_a_16_bit_png_ramp_keeps_its_grey_levels(tmp_path):
    from PIL import Image

    g = np.round(_ramp_values() * 65535).astype(np.uint16)
    p = tmp_path / "g16.png"
    Image.fromarray(g).save(p)
    assert Image.open(p).mode.startswith("I")
    img = InkRamp.from_image(p).image()
    expected = np.round(_ramp_values() * 255).astype(np.uint8)
    np.testing.assert_array_equal(img, expected)  # not a 0/255 texture


def test_a_float_tiff_ramp_keeps_its_grey_levels(tmp_path):
    from PIL import Image

    p = tmp_path / "f32.tif"
    Image.fromarray(_ramp_values().astype(np.float32), mode="F").save(p)
    img = InkRamp.from_image(p).image()
    np.testing.assert_array_equal(img, np.round(_ramp_values() * 255).astype(np.uint8))  # not 0/1
    assert 0.45 < (img < 128).mean() < 0.55


def test_uint16_arrays_are_read_at_16_bits():
    g = np.round(_ramp_values() * 65535).astype(np.uint16)
    np.testing.assert_array_equal(InkRamp.from_image(g).image(),
                                  np.round(_ramp_values() * 255).astype(np.uint8))


@pytest.mark.parametrize("bad", [
    np.array([[None]]), np.array([["a", "b"]]), np.ones((4, 4), dtype=bool), np.full((3, 3), 300),
    np.full((3, 3), -1), np.zeros((16385, 2), np.uint8), np.zeros((2, 16385, 3), np.uint8),
    np.zeros((0, 4)), np.zeros((4, 4, 2)), np.array([[np.nan]]), np.zeros(5),
], ids=["None", "str", "bool", "300", "neg", "tall", "wide", "empty", "2ch", "nan", "1d"])
def test_bad_ramp_arrays_are_refused_clearly(bad):
    with pytest.raises(ParameterError):
        InkRamp.from_image(bad)


def test_a_ramp_image_larger_than_gl_allows_is_refused_in_one_line(tmp_path):
    from PIL import Image

    from inkedu.ramp import MAX_TEXTURE_SIZE

    p = tmp_path / "huge.png"
    Image.new("L", (4, MAX_TEXTURE_SIZE + 1), 200).save(p)
    with pytest.raises(ParameterError, match=str(MAX_TEXTURE_SIZE)) as info:
        InkRamp.from_image(p)
    assert "\n" not in str(info.value)
