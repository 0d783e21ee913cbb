"""The curated mutants of ``tools/mutants.py``: small, realistic mistakes the tests must catch.

Each entry is one :class:`Mutant`: a file, an exact piece of its text (it must
occur exactly once: ``tests/test_mutants_list.py`` checks that in CI, so the
list cannot silently rot), its replacement, and the pytest arguments that
should notice (a few files, node ids or ``-k`` expressions, so a mutant runs in
seconds).  Adding one is three lines::

    M("shader-eq1-ambient-light", "inkedu/render/shaders/ink.vert",
      "toon_coef.y * toon_mat.x", "toon_coef.y * toon_mat.y", REF + " -k toon"),

A mutant that no test *can* kill (it gives the same behaviour) is kept with
``equivalent="why"``: listed, not run, not counted.  Group new mutants under
a heading for the work they guard (the ink-wash post pass, the browser
viewer, the reliability fixes add their own sections).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Mutant:
    """One mutant.

    Attributes
    ----------
    name : str
        Unique, ``area-what`` (``--only`` takes globs such as ``shader-*``).
    file : str
        Relative to the repository root.
    original, mutated : str
        ``original`` occurs exactly once in ``file`` and is replaced by ``mutated``.
    tests : str
        pytest arguments (shell syntax): the tests that must fail.
    equivalent : str
        Why no test can kill it (then it is not run); empty for a real mutant.
    """

    name: str
    file: str
    original: str
    mutated: str
    tests: str
    equivalent: str = ""


M = Mutant

# test sets (pytest arguments)
REF = "tests/test_render_reference.py"
PIXELS = "tests/test_render_pixels.py"
PROGRAM = "tests/test_program.py"
SHADING = "tests/test_shading.py"
STYLE = "tests/test_style.py"
ANALYTIC = "tests/test_curvature_analytic.py tests/test_curvature_hostile.py"
ORACLE = "tests/test_curvature_oracle.py"
CLI = "tests/test_cli.py -m 'not gl'"
VERT = "inkedu/render/shaders/ink.vert"
WASH = "tests/test_inkwash.py"
FRAG = "inkedu/render/shaders/ink.frag"

MUTANTS = [
    # ------------------------------------------------------------------ the shaders (paper: Eq. (1), §2, §3)
    M("shader-eq1-ambient-light", VERT, "toon_coef.y * toon_mat.x", "toon_coef.y * toon_mat.y",
      REF + " -k toon"),
    M("shader-eq1-diffuse-clamp", VERT, "max(ndotl, 0.0)", "abs(ndotl)", REF + " -k toon"),
    M("shader-toon-light-direction", VERT, "normalize(light_pos - wp)", "normalize(wp - light_pos)",
      REF + " -k toon"),
    M("shader-fade-linear", VERT, "w = y * y * (3.0 - 2.0 * y);", "w = y;", REF + " -k pass2"),
    M("shader-dead-zone-ignored", VERT, "w = a > dead_zone ? 1.0 : 0.0;", "w = 1.0;", REF + " -k pass2"),
    M("shader-offset-sign", VERT, "clamp(offset + x, 0.0, 1.0)", "clamp(offset - x, 0.0, 1.0)",
      REF + " -k pass2"),
    M("shader-radial-e2-n", VERT, "float s = dot(e2, v);", "float s = dot(e2, n);", REF + " -k radial"),
    M("shader-radial-torsion-sign", VERT, "dwkr = cwww / w2 - 2.0 * ndotv * tr * tr;",
      "dwkr = cwww / w2 + 2.0 * ndotv * tr * tr;", REF + " -k radial"),
    M("shader-radial-k1-k2", VERT, "kr = (k1 * u2 + k2 * s2) / w2;", "kr = (k2 * u2 + k1 * s2) / w2;",
      REF + " -k suggestive"),
    M("shader-suggestive-threshold-sign", VERT, "float sc = dwkr / nv - sc_thresh;",
      "float sc = dwkr / nv + sc_thresh;", REF + " -k suggestive"),
    M("shader-gaussian-value", VERT, "value = k1 * k2;", "value = k1 * k1;", REF + " -k gaussian"),
    M("shader-depth-dilution-direction", VERT, "clamp(depth_dilution * (dist - depth_range.x)",
      "clamp(depth_dilution * (depth_range.y - dist)", PIXELS + " -k depth_dilution"),
    M("shader-blend-ignores-paper", FRAG, "vec3 c = c1 * c2 / max(paper, vec3(1.0 / 255.0));",
      "vec3 c = c1 * c2;", REF + " -k blend"),
    M("shader-min-stroke-sign", FRAG, "return v_tex.x - min_stroke_px * fwidth(v_tex.x);",
      "return v_tex.x + min_stroke_px * fwidth(v_tex.x);", PIXELS + " -k min_stroke"),
    # ------------------------------------------------------------------ shader inputs (render/program.py)
    M("program-scale-above-radius", "inkedu/render/program.py",
      "exp = math.frexp(radius)[1] - 1 if radius > 0 else 0", "exp = math.frexp(radius)[1] if radius > 0 else 0",
      PROGRAM + " -k model_space"),
    M("program-shift-near-meshes", "inkedu/render/program.py", "if off > OFFCENTRE else", "if off < OFFCENTRE else",
      PROGRAM + " -k 'shifted or model_units'"),
    M("program-sc-thresh-scale", "inkedu/render/program.py", "float(0.01 / (fs * fs) * s * s)",
      "float(0.01 / (fs * fs) * s)", REF + " -k suggestive"),
    M("program-value-scale-power", "inkedu/render/program.py", "vscale = (attrs.length / s) ** m.value_power",
      "vscale = attrs.length / s", REF + " -k 'pass2 and gaussian'"),
    M("program-morton-faces-not-renumbered", "inkedu/render/program.py", "return perm, np.take(inv, fr)",
      "return perm, fr", PROGRAM + " -k cache_friendly"),
    M("program-light-in-world-units", "inkedu/render/program.py",
      '"light_pos": np.zeros(3) if style.light is None else sp.point(style.light)',
      '"light_pos": np.zeros(3) if style.light is None else np.asarray(style.light)', REF + " -k toon"),
    M("program-combine-define", "inkedu/render/program.py", '"COMBINE_DARKEN": int(style.combine == "darken")',
      '"COMBINE_DARKEN": int(style.combine == "multiply")', PIXELS + " -k each_pass_alone"),
    M("program-camera-not-in-model-space", "inkedu/render/program.py", "cam_m = sp.camera(camera)",
      "cam_m = camera", PROGRAM + " -k any_scale"),
    # ------------------------------------------------------------------ the mode registry (modes.py)
    M("modes-mean-define", "inkedu/modes.py", 'Mode("mean", "MODE_MEAN"', 'Mode("mean", "MODE_MAX"',
      REF + " -k 'pass2 and mean'"),
    M("modes-gaussian-value-power", "inkedu/modes.py", 'Mode("gaussian", "MODE_GAUSSIAN", True, False, "gaussian", 2,',
      'Mode("gaussian", "MODE_GAUSSIAN", True, False, "gaussian", 1,', REF + " -k 'pass2 and gaussian'"),
    M("modes-radial-percentile", "inkedu/modes.py", "Mapping(sign=+1.0, percentile=60.0,",
      "Mapping(sign=+1.0, percentile=70.0,", SHADING + " -k strongest"),
    M("modes-max-inks-the-wrong-side", "inkedu/modes.py", "Mapping(sign=+1.0, percentile=92.0,",
      "Mapping(sign=-1.0, percentile=92.0,", SHADING + " -k 'features_are_on or strongest'"),
    # ------------------------------------------------------------------ the style (style.py)
    M("style-range-upper-bound", "inkedu/style.py", "x < lo or x > hi or", "x < lo or", STYLE + " -k range"),
    M("style-for-mode-dead-zone-from-fade", "inkedu/style.py", '("dead_zone", "dead_zone"),',
      '("dead_zone", "fade"),', STYLE + " -k for_mode"),
    M("style-for-mode-overwrites", "inkedu/style.py", "                if getattr(self, k) is None}",
      "                }", STYLE + " -k for_mode"),
    M("style-custom-ramp2-unguarded", "inkedu/style.py", "touched = [k for k in changes if k in shaped]",
      "touched = [k for k in changes if k in _SHAPES_RAMP1]", STYLE + " -k custom_ramp"),
    M("style-custom-ramp-reset-ignored", "inkedu/style.py",
      "custom = changes.get(ramp_field, getattr(self, ramp_field))", "custom = getattr(self, ramp_field)",
      STYLE + " -k custom_ramp"),
    M("style-paper-gain", "inkedu/style.py", "gain=round(_LINE.d_l * _LINE.d_m, 12)",
      "gain=round(_LINE.d_l * _LINE.a_m, 12)", STYLE + " -k paper"),
    M("style-paper-offset", "inkedu/style.py", "offset=round(_LINE.a_g * _LINE.a_m + _LINE.a_l * _LINE.a_m, 12)",
      "offset=round(_LINE.a_g * _LINE.d_m + _LINE.a_l * _LINE.a_m, 12)", STYLE + " -k paper"),
    M("style-paper-smooths", "inkedu/style.py", "dead_zone=0.0, fade=0.0, smooth=0,",
      "dead_zone=0.0, fade=0.0, smooth=1,", STYLE + " -k paper"),
    M("style-wash-not-far-pale", "inkedu/style.py", "depth_step=0.02, far_pale=0.45)",
      "depth_step=0.02, far_pale=0.0)", "tests/test_inkwash.py -k far_of_two"),
    M("style-toon-ramp-linear", "inkedu/style.py", 'self.filter or "nearest"', 'self.filter or "linear"',
      STYLE + " -k ramps_per_mode"),
    # ------------------------------------------------------------------ ramps and the CPU references
    M("ramp-profile-linear", "inkedu/ramp.py", "p = x * x * (3.0 - 2.0 * x)", "p = x", "tests/test_ramp.py"),
    M("ramp-sample-texel-centres", "inkedu/ramp.py", "y = v * h - 0.5", "y = v * h", "tests/test_ramp.py"),
    M("shading-eq1-ambient-light", "inkedu/shading.py", "c = a_g * a_m + a_l * a_m +", "c = a_g * a_m + a_l * d_m +",
      SHADING + " -k eq1"),
    M("shading-fade-linear", "inkedu/shading.py", "w = y * y * (3.0 - 2.0 * y)", "w = y",
      SHADING + " -k map_value"),
    M("shading-percentile-inverted", "inkedu/shading.py", "np.percentile(mag, percentile)",
      "np.percentile(mag, 100.0 - percentile)", SHADING + " -k 'percentile or strongest'"),
    M("shading-gain-floor-ignored", "inkedu/shading.py", "P = max(P, float(floor), 1e-12)", "P = max(P, 1e-12)",
      SHADING + " -k percentile"),
    # ------------------------------------------------------------------ curvature
    M("view-torsion-sign", "inkedu/curvature/view.py", "dwkr = cwww * csc2 - 2.0 * ndotv * tr * tr",
      "dwkr = cwww * csc2 + 2.0 * ndotv * tr * tr", ANALYTIC + " -k radial"),
    M("view-kr-k1-k2", "inkedu/curvature/view.py", "kr = (k1 * u2 + k2 * s2) * csc2", "kr = (k2 * u2 + k1 * s2) * csc2",
      ANALYTIC + " -k radial"),
    M("view-sc-threshold-power", "inkedu/curvature/view.py", "sug_thresh / (feature_size * feature_size)",
      "sug_thresh / feature_size", REF + " -k 'suggestive and cpu'"),
    M("view-silhouette-sign", "inkedu/curvature/view.py",
      "np.where(ndotv < 0.0, np.minimum(ndotv, -NDOTV_EPS), np.maximum(ndotv, NDOTV_EPS))",
      "np.maximum(np.abs(ndotv), NDOTV_EPS)", ANALYTIC + " -k silhouette"),
    M("tensor-k1-k2", "inkedu/curvature/tensor.py", "return half_sum + r, half_sum - r,",
      "return half_sum - r, half_sum + r,", ANALYTIC + " -k 'sphere or torus'"),
    M("frames-area-weighted-normals", "inkedu/curvature/frames.py", "    w = L2 * inv\n", "    w = np.ones_like(L2)\n",
      SHADING + " -k vertex_normals"),
    M("smooth-ignores-normal-agreement", "inkedu/curvature/smooth.py",
      "return areas[src] * np.maximum(ndot, 0.0), ndot", "return areas[src], ndot",
      ANALYTIC + " -k smooth"),
    M("derivative-cross-term", "inkedu/curvature/derivative.py",
      'm1 = np.einsum("ij,ij->j", v, d0) + 2.0 * np.einsum("ij,ij->j", u, d1)',
      'm1 = np.einsum("ij,ij->j", v, d0) + np.einsum("ij,ij->j", u, d1)', ANALYTIC + " -k 'torus or ellipsoid'"),
    # ------------------------------------------------------------------ meshes and cameras
    M("mesh-seams-not-merged", "inkedu/mesh.py", "    if not np.any(h[1:] == h[:-1]):",
      "    if True:", "tests/test_mesh.py -k 'seams or formats'"),
    M("mesh-merge-tolerance-absolute", "inkedu/mesh.py",
      "step = MERGE_TOLERANCE * 2.0 * half_extent(p) if len(p) else 0.0", "step = MERGE_TOLERANCE if len(p) else 0.0",
      "tests/test_mesh.py -k 'relative or any_scale'",
      equivalent="_merge_map is given vertices already scaled to an extent in [0.5, 1) (_normalised), so "
                 "the relative step and the bare MERGE_TOLERANCE differ by a factor below 4: only a test "
                 "that pins the constant itself could tell"),
    M("mesh-merge-tolerance-loose", "inkedu/mesh.py", "MERGE_TOLERANCE = 1e-8", "MERGE_TOLERANCE = 1e-4",
      "tests/test_mesh.py -k 'relative or any_scale'"),
    M("mesh-winding-minority", "inkedu/mesh.py", "base = (flipped_area > 0.5 * total_area)",
      "base = (flipped_area < 0.5 * total_area)", "tests/test_mesh.py -k winding"),
    M("mesh-inverted-not-turned", "inkedu/mesh.py", "invert_part = (~open_part) & (part_vol < 0)",
      "invert_part = (~open_part) & (part_vol > 0)", "tests/test_mesh.py -k inverted"),
    M("camera-azimuth-sign", "inkedu/camera.py", "direction = (ce * sa) * r + se * u",
      "direction = (-ce * sa) * r + se * u", "tests/test_camera.py"),
    M("camera-elevation-sign", "inkedu/camera.py", "* r + se * u + (ce * ca) * f",
      "* r - se * u + (ce * ca) * f", "tests/test_camera.py"),
    M("adapter-nearest-is-linear", "inkedu/render/pyrender_adapter.py",
      '{"linear": GL.GL_LINEAR, "nearest": GL.GL_NEAREST}[filter]',
      '{"linear": GL.GL_LINEAR, "nearest": GL.GL_LINEAR}[filter]', PIXELS + " -k nearest"),
    M("adapter-egl-display-unguarded", "inkedu/render/pyrender_adapter.py",
      "            _patch_egl_platform(platform)\n        platform.delete_context()",
      "            pass\n        platform.delete_context()",
      "tests/test_pyrender_adapter.py -k 'creation or closing_one'"),
    M("adapter-egl-display-unguarded-on-close", "inkedu/render/pyrender_adapter.py",
      '        if self.backend == "egl":\n            _patch_egl_platform(self._osr._platform)\n', "",
      "tests/test_pyrender_adapter.py -k 'closing_one or creation'"),
    M("adapter-outline-culls-back-faces", "inkedu/render/pyrender_adapter.py", "GL.glCullFace(GL.GL_FRONT)",
      "GL.glCullFace(GL.GL_BACK)", PIXELS + " -k outline"),
    # ------------------------------------------------------------------ command line
    M("cli-oserror-exit", "inkedu/cli.py", 'return _error(f"{what}{where}", EXIT_RUNTIME)',
      'return _error(f"{what}{where}", EXIT_OK)', CLI + " -k oserror"),
    M("cli-memoryerror-exit", "inkedu/cli.py",
      'return _error("out of memory; try a smaller --size or fewer frames", EXIT_RUNTIME)',
      'return _error("out of memory; try a smaller --size or fewer frames", EXIT_USAGE)', CLI + " -k memory"),
    M("cli-ctrl-c-exit", "inkedu/cli.py", "        return EXIT_INTERRUPTED\n", "        return EXIT_RUNTIME\n",
      CLI + " -k ctrl_c"),
    M("cli-parameter-error-exit", "inkedu/cli.py", "return _error(exc, EXIT_USAGE)", "return _error(exc, EXIT_RUNTIME)",
      CLI + " -k 'suffix or unknown_mode'"),
    M("cli-force-ignored", "inkedu/cli.py", "if path.exists() and not force:", "if False:",
      CLI + " -k without_force"),
    # ------------------------------------------------------------------ widgets and figures
    M("widget-throttle-ignores-render-time", "inkedu/widgets/_kernel.py", "wait = max(dt, 1.0 / self.max_fps)",
      "wait = 1.0 / self.max_fps", "tests/test_widgets.py -k waits"),
    M("widget-throttle-ignores-max-fps", "inkedu/widgets/_kernel.py", "wait = max(dt, 1.0 / self.max_fps)",
      "wait = dt", "tests/test_widgets.py -k 'waits or storm'"),
    M("widget-drag-direction", "inkedu/widgets/_kernel.py", "self.orbit_to(az0 - DRAG_DEGREES_PER_PIXEL * dx",
      "self.orbit_to(az0 + DRAG_DEGREES_PER_PIXEL * dx", "tests/test_widgets.py -k drag"),
    M("widget-gain-slider-ignored", "inkedu/widgets/_viewer.py", "st = st.replace(gain=self.gain.value * g)",
      "st = st.replace(gain=g)", "tests/test_widgets.py -k gain"),
    M("figures-turntable-step", "inkedu/figures/_animation.py", "az = float(start_azimuth) + 360.0 * i / frames",
      "az = float(start_azimuth) + 360.0 * i / max(frames - 1, 1)", "tests/test_figures.py -k turntable"),
    M("figures-still-untimed", "inkedu/figures/_stills.py", 'ms = getattr(self.r, "last_frame_ms", None)',
      "ms = None", "tests/test_figures.py -k 'supersampling or caption'"),
    # ------------------------------------------------------------------ the ink-wash post pass (issue 11)
    M("post-bleed-crosses-nearer-surfaces", "inkedu/render/shaders/post.frag",
      "return clamp(2.0 - (zq - z0) * 100.0, 0.0, 1.0);", "return 1.0;", WASH + " -k agrees"),
    M("post-edge-darkening-lightens", "inkedu/render/shaders/post.frag",
      "c = c - c * (1.0 - c) * edge_dark * g;", "c = c + c * (1.0 - c) * edge_dark * g;", WASH + " -k agrees"),
    M("post-far-pale-inverted", "inkedu/render/shaders/post.frag",
      "(1.0 - (1.0 - b.r / 255.0) * (1.0 - far_pale * z), z)",
      "(1.0 - (1.0 - b.r / 255.0) * (1.0 - far_pale * (1.0 - z)), z)",
      WASH + " -k 'paler or agrees'"),
    M("post-grain-sign", "inkedu/render/shaders/post.frag",
      "c = c - c * (1.0 - c) * grain * (1.0 - 2.0 * h);", "c = c - c * (1.0 - c) * grain * (2.0 * h - 1.0);",
      WASH + " -k agrees"),
    M("post-state-bleed-reach", "inkedu/render/program.py",
      "bleed_r = max(1, int(math.floor(style.bleed_px + 0.5)))", "bleed_r = 1", WASH + " -k 'halos or post_state'"),
    M("post-skipped-for-line", "inkedu/style.py", "POST_FIELDS = (", "POST_FIELDS = () and (",
      WASH + " -k 'mid_tones or halos'"),
    # ------------------------------------------------------------------ reliability (issue 15)
    M("io-temp-left-on-error", "inkedu/io.py",
      "            os.fsync(fh.fileno())\n        _commit(tmp, target)\n"
      "    except BaseException:\n        _discard(tmp)",
      "            os.fsync(fh.fileno())\n        _commit(tmp, target)\n    except BaseException:\n        pass",
      "tests/test_io.py"),
    M("io-rename-first", "inkedu/io.py", "    os.replace(tmp, target)\n    _fsync_dir(target.parent)",
      "    _fsync_dir(target.parent)", "tests/test_io.py"),
    M("ramp-16bit-clipped", "inkedu/ramp.py", 'if im.mode in ("I;16", "I;16L", "I;16B", "I;16N", "I", "F"):',
      'if im.mode in ():', "tests/test_hostile.py tests/test_ramp.py -k '16 or depth or float'"),
    # ------------------------------------------------------------------ framing and smoothing (issue 11)
    M("camera-frame-loose", "inkedu/camera.py",
      "need = np.maximum(np.abs(xs) / (fill * tx), np.abs(ys) / (fill * ty)) + z",
      "need = np.maximum(np.abs(xs) / (0.7 * fill * tx), np.abs(ys) / (0.7 * fill * ty)) + z",
      "tests/test_framing.py -k tightly"),
    M("camera-z-up-front-flipped", "inkedu/camera.py", '"z": ((0.0, 0.0, 1.0), (0.0, -1.0, 0.0))',
      '"z": ((0.0, 0.0, 1.0), (0.0, 1.0, 0.0))', "tests/test_framing.py -k upright"),
    M("smooth-gaussian-weight", "inkedu/curvature/smooth.py", "1.0 - d2 * (0.32 - d2 * 0.0256)",
      "1.0 - d2 * (0.32 + d2 * 0.0256)", "tests/test_smoothing.py -k polynomial"),
    M("style-smooth-radius-ignored", "inkedu/curvature/_result.py",
      "if style.smooth_radius > 0 else self", "if False else self", "tests/test_smoothing.py -k for_style"),
    # ------------------------------------------------------------------ the browser viewer (issue 13)
    M("webgl-no-precision", "inkedu/render/webgl.py",
      'return "\\n".join([ES_VERSION, *_define_lines(defines, check=True), *PRECISION, *body]) + "\\n"',
      'return "\\n".join([ES_VERSION, *_define_lines(defines, check=True), *body]) + "\\n"',
      "tests/test_webgl_shaders.py -k header"),
    M("viewer-browser-camera-dropped", "inkedu/widgets/_browser.py",
      "                self.orbit_to(az, el)\n                self.zoom.value",
      "                pass\n                self.zoom.value",
      "tests/test_widgets_browser.py -k comes_back"),
    # ------------------------------------------------------------------ batch, backends, doctor
    M("batch-resume-failed-rows", "inkedu/batch.py", 'old is not None and old.status == "ok" and',
      "old is not None and", "tests/test_batch.py -k resume"),
    M("batch-resume-missing-file", "inkedu/batch.py", "            and (out / old.image).is_file())",
      "            and True)", "tests/test_batch.py -k resume"),
    M("batch-exit-status", "inkedu/cli.py", "return EXIT_RUNTIME if result.failed else EXIT_OK", "return EXIT_OK",
      "tests/test_batch.py -k exit_codes"),
    M("backend-linux-order", "inkedu/render/backend.py", 'return ("egl", "osmesa", "pyglet")',
      'return ("osmesa", "egl", "pyglet")', "tests/test_backend.py -k default_order"),
    M("backend-macos-order", "inkedu/render/backend.py", 'return ("pyglet", "osmesa")', 'return ("pyglet",)',
      "tests/test_backend.py -k default_order"),
    M("doctor-exit-status", "inkedu/doctor.py", 'return 0 if report["ok"] else 1', "return 0",
      "tests/test_doctor.py -k exits_1"),
    M("doctor-order-ignored", "inkedu/doctor.py",
      "for name in order + [b for b in backend.KNOWN_BACKENDS if b not in order]:",
      "for name in backend.KNOWN_BACKENDS:", "tests/test_doctor.py -k order_they"),
]
