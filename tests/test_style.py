"""InkStyle (every field typed, validated, documented), its presets, and the mode registry."""

from __future__ import annotations

import math

import numpy as np
import pytest

import inkedu
from inkedu import InkStyle, modes
from inkedu.errors import ParameterError
from inkedu.ramp import InkRamp, ToonRamp
from inkedu.style import GROUPS

FIELDS = InkStyle.fields()
NUMERIC = [f for f in FIELDS if f.kind in ("float", "int")]


# ------------------------------------------------------------------ metadata
def test_every_field_is_documented_with_origin_group_and_range():
    assert len(FIELDS) >= 35
    kinds = {"float", "int", "bool", "choice", "gain", "color", "vec3", "ramp", "levels"}
    for f in FIELDS:
        assert f.kind in kinds, f.name
        assert f.doc and len(f.doc) > 15 and "\n" not in f.doc, f.name
        sources = ("paper", "inkedu", "rtsc", "DeCarlo", "Raskar", "Bousseau", "MNPR", "Park", "Saito")
        assert f.origin and any(src in f.origin for src in sources), f.name
        assert f.group in GROUPS, f.name
        if f.kind in ("float", "int", "gain"):
            assert f.low is not None and f.high is not None and f.low < f.high, f.name
            lo, hi = f.slider
            assert f.low <= lo < hi <= f.high, f.name
        if f.kind == "choice":
            assert f.choices and all(isinstance(c, str) for c in f.choices)
        if f.optional:
            assert f.none_means, f"{f.name}: say what None means"
        assert f.allowed()


def test_defaults_validate_and_line_is_the_default():
    s = InkStyle()
    assert s == InkStyle.preset("line")
    for f in FIELDS:
        assert getattr(s, f.name) == f.default or (f.kind == "color")


@pytest.mark.parametrize("info", NUMERIC, ids=lambda f: f.name)
def test_numbers_out_of_range_name_the_field_value_and_range(info):
    cast = int if info.kind == "int" else float
    for bad in (info.low - 1, info.high + 1, float("nan"), True, "x"):
        if info.kind == "float" and isinstance(bad, (int, float)) and not isinstance(bad, bool) and math.isnan(bad):
            pass
        with pytest.raises(ParameterError) as e:
            InkStyle(**{info.name: bad})
        msg = str(e.value)
        assert info.name in msg and repr(bad) in msg and "[" in msg, msg
    InkStyle(**{info.name: cast(info.low)})
    InkStyle(**{info.name: cast(info.high)})


@pytest.mark.parametrize("name, bad", [
    ("passes", "pass3"), ("combine", "screen"), ("filter", "cubic"), ("per_view", "gpu2"),
    ("suggestive", 1), ("double_sided", "yes"), ("gain", "automatic"), ("gain", math.inf),
    ("paper", "white"), ("paper", (2.0, 0.0)), ("ink", (-1.0, 0.0, 0.0)), ("light", (1.0, 2.0)),
    ("light", (0.0, np.nan, 1.0)), ("ramp1", "black"), ("ramp2", 0.5), ("ramp_tones", 1),
    ("ramp_tones", (0.5, 1.5)), ("tones", 1), ("smooth", 1.5), ("stroke_width", None),
])
def test_other_bad_values(name, bad):
    with pytest.raises(ParameterError, match=name):
        InkStyle(**{name: bad})


def test_values_are_normalised():
    s = InkStyle(paper=0.5, ink=(255, 0, 0), light=[1, 2, 3], ramp_tones=3, smooth=np.int64(2),
                 stroke_width=np.float32(0.25))
    assert s.paper == (0.5, 0.5, 0.5) and s.ink == (1.0, 0.0, 0.0) and s.light == (1.0, 2.0, 3.0)
    assert s.ramp_tones == (0.0, 0.5, 1.0) and type(s.smooth) is int and type(s.stroke_width) is float
    hash(s)  # frozen and hashable: usable as a cache key


def test_frozen():
    import dataclasses

    with pytest.raises(dataclasses.FrozenInstanceError):
        InkStyle().gain = 2.0


# ------------------------------------------------------------------ replace, names
def test_replace_validates_and_suggests():
    s = InkStyle().replace(stroke_width=0.4, suggestive=True)
    assert s.stroke_width == 0.4 and s.suggestive and InkStyle().stroke_width == 0.22
    with pytest.raises(ParameterError, match="stroke_width"):
        s.replace(stroke_width=1.5)
    with pytest.raises(ParameterError, match=r"did you mean 'softness'"):
        s.replace(sofness=0.2)
    with pytest.raises(ParameterError, match="unknown style field 'zzz'"):
        InkStyle.field_info("zzz")
    assert s.replace() is s


def test_custom_ramp_and_its_shape_fields_are_one_or_the_other():
    img = InkRamp.from_image(np.linspace(255, 0, 16).astype(np.uint8)[:, None])
    s = InkStyle().replace(ramp1=img)
    assert s.ramps("radial")[0] is img
    with pytest.raises(ParameterError, match="custom ramp1"):
        s.replace(stroke_width=0.3)
    with pytest.raises(ParameterError, match="custom ramp1"):
        InkStyle().replace(ramp1=img, softness=0.3)
    back = s.replace(ramp1=None, stroke_width=0.3)
    assert back.ramps("radial")[0].stroke_width == 0.3
    # pass 2's shape fields are independent of ramp1
    assert s.replace(feature_width=0.3).feature_width == 0.3
    with pytest.raises(ParameterError, match="custom ramp2"):
        InkStyle(ramp2=img).replace(feature_width=0.3)


# ------------------------------------------------------------------ presets
def test_presets_exist_and_are_documented():
    assert InkStyle.presets()[:3] == ("paper", "line", "wash")
    for name in InkStyle.presets():
        assert isinstance(InkStyle.preset(name), InkStyle)
        assert InkStyle.preset_doc(name)
        assert repr(InkStyle.preset(name)) == f"InkStyle.preset({name!r})"
    with pytest.raises(ParameterError, match="did you mean 'wash'"):
        InkStyle.preset("wahs")


def test_paper_preset_is_the_paper_literally():
    p, line = InkStyle.preset("paper"), InkStyle.preset("line")
    # pass 2: C = a_g a_m + a_l a_m + value d_l d_m  ->  offset, gain
    assert p.offset == pytest.approx(p.a_g * p.a_m + p.a_l * p.a_m)
    assert p.gain == pytest.approx(p.d_l * p.d_m)
    # the Fig. 4 ramp on both passes
    r1, r2 = p.ramps("radial")
    np.testing.assert_array_equal(r1.texture_rgb(), r2.texture_rgb())
    assert r1.filter == "linear"
    # none of inkedu's additions
    assert p.dead_zone == 0 and p.fade == 0 and p.smooth == 0 and p.min_stroke_px == 0
    assert p.combine == "multiply" and not p.suggestive and p.outline_px == 0 and p.depth_dilution == 0
    # and each difference from line is a field whose origin names inkedu
    for name in p.changes(line):
        assert name in ("feature_width", "feature_softness", "gain", "offset", "dead_zone", "fade",
                        "smooth", "min_stroke_px"), name
    table = p.describe(mode="radial")
    assert not next(r for r in table if r["field"] == "percentile")["used"]  # fixed gain: no percentile


def test_register_your_own_preset(tmp_path):
    mine = InkStyle.preset("line").replace(stroke_width=0.35, ramp_tones=4)
    InkStyle.register("my_bold", mine, "thicker strokes, four greys")
    try:
        assert InkStyle.preset("my_bold") is mine and "my_bold" in InkStyle.presets()
        assert InkStyle.coerce("my_bold") is mine
        with pytest.raises(ParameterError, match="built-in"):
            InkStyle.register("line", mine)
        with pytest.raises(ParameterError):
            InkStyle.register("bad name!", mine)
        path = mine.save(tmp_path / "bold.json")
        again = InkStyle.load(path)
        assert again == mine
        assert not list(tmp_path.glob(".*.tmp"))
    finally:
        from inkedu import style as style_module

        style_module._PRESETS.pop("my_bold", None)


def test_save_refuses_custom_ramps_and_load_refuses_garbage(tmp_path):
    with pytest.raises(ParameterError, match="custom ramp"):
        InkStyle(ramp1=InkRamp()).to_dict()
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(ParameterError, match="invalid JSON"):
        InkStyle.load(bad)
    bad.write_text('{"fields": {"gian": 1}}')
    with pytest.raises(ParameterError, match="did you mean 'gain'"):
        InkStyle.load(bad)
    with pytest.raises(ParameterError, match="cannot read"):
        InkStyle.load(tmp_path / "missing.json")


def test_coerce():
    assert InkStyle.coerce(None) is InkStyle.preset("line")
    assert InkStyle.coerce("paper") is InkStyle.preset("paper")
    s = InkStyle(gain=1.0)
    assert InkStyle.coerce(s) is s
    assert InkStyle.coerce({"gain": 2.0}).gain == 2.0
    with pytest.raises(ParameterError, match="style must be"):
        InkStyle.coerce(3)


def test_parse_value_types_text_by_the_field():
    P = InkStyle.parse_value
    assert P("gain", "auto") == "auto" and P("gain", "-2.5") == -2.5
    assert P("suggestive", "true") is True and P("double_sided", "off") is False
    assert P("percentile", "none") is None and P("tones", "5") == 5
    assert P("light", "1,2,3") == (1.0, 2.0, 3.0) and P("ramp_tones", "0,0.5,1") == (0.0, 0.5, 1.0)
    assert P("passes", "pass1") == "pass1"
    for name, text in (("suggestive", "maybe"), ("stroke_width", "wide"), ("ramp1", "x.png")):
        with pytest.raises(ParameterError):
            P(name, text)


# ------------------------------------------------------------------ modes, ramps
def test_for_mode_fills_the_registry_defaults():
    s = InkStyle()
    for m in modes.curvature_modes():
        r = s.for_mode(m.name)
        assert (r.dead_zone, r.fade, r.percentile, r.gain_floor, r.gain_contrast) == (
            m.mapping.dead_zone, m.mapping.fade, m.mapping.percentile, m.mapping.floor, m.mapping.contrast)
    assert s.for_mode("toon") is s
    assert InkStyle(dead_zone=0.05).for_mode("mean").dead_zone == 0.05
    with pytest.raises(ParameterError, match="no pass 2"):
        InkStyle(passes="pass2").for_mode("contour")
    with pytest.raises(ParameterError, match="suggestive"):
        InkStyle(suggestive=True).for_mode("toon")


def test_ramps_per_mode():
    s = InkStyle()
    t, none = s.ramps("toon")
    assert isinstance(t, ToonRamp) and t.levels == 3 and t.filter == "nearest" and none is None
    r1, none = s.ramps("contour")
    assert isinstance(r1, InkRamp) and none is None and r1.stroke_width == 0.22
    r1, r2 = s.ramps("radial")
    assert (r1.stroke_width, r1.softness, r2.stroke_width, r2.softness) == (0.22, 0.12, 0.12, 0.5)
    assert s.ramps("radial")[0] is r1  # built once
    n1, n2 = s.replace(filter="nearest").ramps("mean")
    assert n1.filter == n2.filter == "nearest"
    assert s.replace(tones=5, filter="linear").ramps("toon")[0].levels == 5
    toned = s.replace(ramp_tones=4).ramps("mean")[0]
    assert len(np.unique(toned.texture_rgb()[:, 0])) == 4  # along v at u = 0: four greys


def test_describe_is_a_table_of_every_field():
    table = InkStyle.preset("line").describe()
    assert len(table) == len(FIELDS)
    row = next(r for r in table if r["field"] == "stroke_width")
    assert set(row) >= {"field", "value", "default", "origin", "doc"}
    assert row["origin"].startswith("paper §2.1")
    text = str(table)
    assert "stroke_width" in text and "origin" in text
    html = table._repr_html_()
    assert html.startswith("<table>") and "<code>stroke_width</code>" in html
    radial = InkStyle().describe(mode="radial")
    dz = next(r for r in radial if r["field"] == "dead_zone")
    assert dz["value"].startswith("0.35") and "mode" in dz["value"]
    assert not next(r for r in radial if r["field"] == "a_g")["used"]  # toon only
    changed = InkStyle(stroke_width=0.3).describe(only_changed=True)
    assert [r["field"] for r in changed] == ["stroke_width"]


def test_mode_registry_is_the_one_list():
    assert modes.NAMES == tuple(modes.REGISTRY) == inkedu.MODES
    defines = [m.define for m in modes.REGISTRY.values()]
    assert len(set(defines)) == len(defines) and all(d.startswith("MODE_") for d in defines)
    for m in modes.REGISTRY.values():
        assert m.caption and m.paper.startswith("§")
        assert m.needs_curvature == (m.mapping is not None) == (m.value is not None)
        assert m.value_power == (0 if m.value is None else (2 if m.value in ("dwkr", "gaussian") else 1))
    assert [m.name for m in modes.REGISTRY.values() if m.view_dependent] == ["radial"]
    with pytest.raises(ParameterError, match="did you mean 'mean'"):
        modes.check("maen")


def test_every_pass2_mode_has_its_branch_in_the_vertex_shader():
    from inkedu.render.pyrender_adapter import SHADER_DIR

    src = (SHADER_DIR / "ink.vert").read_text() + (SHADER_DIR / "ink.frag").read_text()
    for m in modes.REGISTRY.values():
        if m.needs_curvature or m.name == "toon":
            assert f"defined({m.define})" in src, m.define
    assert "MODE ==" not in src  # no mode numbered by its place in a tuple


# ------------------------------------------------------------------ through the renderer
@pytest.mark.gl
def test_render_takes_a_style_name_object_or_overrides():
    mesh = inkedu.data.load("vase")
    cam = inkedu.orbit(mesh, 30, 20)
    with inkedu.InkRenderer(96, 96) as r:
        a = r.render(mesh, "mean", cam, style="line")
        b = r.render(mesh, "mean", cam)
        c = r.render(mesh, "mean", cam, style=InkStyle())
        np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(a, c)
        paper = r.render(mesh, "mean", cam, style="paper")
        assert (np.abs(paper.astype(int) - a).max(axis=2) > 40).mean() > 0.01
        wide = r.render(mesh, "mean", cam, stroke_width=0.5)
        np.testing.assert_array_equal(wide, r.render(mesh, "mean", cam, style=InkStyle(stroke_width=0.5)))
        with pytest.raises(ParameterError, match=r"unknown style field 'stroke_widht' \(did you mean 'stroke_width'"):
            r.render(mesh, "mean", cam, stroke_widht=0.3)
        with pytest.raises(ParameterError, match="softness"):
            r.render(mesh, "mean", cam, style="paper", softness=-1)
        with pytest.raises(ParameterError, match="unknown style preset"):
            r.render(mesh, "mean", cam, style="watercolour")
