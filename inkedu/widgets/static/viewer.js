// inkedu browser viewer: the ink shaders in the reader's browser, with WebGL2.
//
// Hand-written ES module (no bundler, no dependencies), loaded by anywidget
// from inside the inkedu package: nothing is fetched at run time.
//
// What this file does NOT contain: shader logic. The GLSL comes from the
// kernel as text, derived from inkedu/render/shaders/*.vert|frag by
// inkedu.render.webgl.to_webgl2; the uniforms come from
// inkedu.render.program.frame_state; the ramp textures are InkRamp images.
// This file only
//   * uploads what the kernel sends (binary float32 / uint32 buffers once per
//     mesh, ramp textures when they change, uniforms by name and type),
//   * runs the configured passes (the ink pass, an optional outline pass,
//     optional full-screen passes over an offscreen target),
//   * computes the camera (V, P, cam_pos, depth_range, viewport) from the
//     orbit parameters exactly as inkedu.camera.orbit and
//     inkedu.render.program.FrameState.matrices do, so the canvas matches
//     the kernel's render of the same camera,
//   * turns mouse, touch and keys into orbit / zoom / pan at display rate,
//     with no kernel message per frame; the camera goes back to the kernel
//     throttled and on release, and the settled canvas on request.
//
// Model traits (kernel -> browser), see inkedu/widgets/_browser.py:
//   width, height      canvas size in pixels
//   scene              {key, n_vertices, n_indices, attributes: [{name, location, size, offset}],
//                       constants: {location: [4 floats]}, center, radius, distance0, yfov,
//                       limits: {elevation: [lo, hi], zoom: [lo, hi], pan}, triangles}
//   vertex_data        bytes: the float32 attribute arrays one after another
//   index_data         bytes: uint32 triangle indices
//   programs           {key: {vertex, fragment}}   GLSL ES 3.00 text
//   passes             [{name, kind: "mesh"|"screen", program, cull: "back"|"front"|"none",
//                        output: "screen"|<target>, clear: bool, uniforms: {name: value},
//                        textures: {sampler: {texture, unit}}}]
//   textures           {name: {key, width, height, filter, data}}   RGB8 (the ramps)
//   screen_textures    the same, for large rarely changing ones (the post pass's paper tile)
//   frame              {seq, clear: [r, g, b]}
//   camera             {azimuth, elevation, zoom, pan: [x, y, z], source}   (both ways)
// Custom messages:
//   browser -> kernel  {type: "status", webgl2, renderer, version, reason}
//                      {type: "frame", id, seq, camera, width, height} + [PNG bytes]
//                      {type: "error", message}
//   kernel -> browser  {type: "screenshot", id}

const DEG = Math.PI / 180;

// The uniforms this file computes from the camera (every other uniform comes
// from the kernel). Must match inkedu.widgets._browser.CAMERA_UNIFORMS.
export const CAMERA_UNIFORMS = ["M", "V", "P", "cam_pos", "depth_range", "viewport", "post_depth"];

// ------------------------------------------------------------------ camera math
const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const norm = (a) => Math.sqrt(dot(a, a));
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const scale = (a, s) => [a[0] * s, a[1] * s, a[2] * s];

/**
 * The camera of an orbit state, in the scene's (model) space.
 *
 * Mirrors inkedu.camera.orbit (direction, the up vector near the poles, the
 * clip planes of camera._clip_for), Camera.pose, FrameState.matrices
 * (V = inverse pose, P = program.projection_matrix), frame_state's
 * depth_range and its post_depth (program._post_depth: the view depth of the
 * bounding sphere's front and back). Matrices are row-major arrays of 16 numbers.
 *
 * @param {{azimuth:number, elevation:number, zoom:number, pan?:number[]}} cam
 *   degrees, degrees, distance factor, target offset in bounding radii
 * @param {{center:number[], radius:number, distance0:number, yfov:number}} scene model space
 * @param {number} aspect width / height
 */
export function orbitCamera(cam, scene, aspect) {
  const az = cam.azimuth * DEG;
  const el = cam.elevation * DEG;
  const c = scene.center;
  const r = scene.radius;
  const pan = cam.pan || [0, 0, 0];
  const target = [c[0] + pan[0] * r, c[1] + pan[1] * r, c[2] + pan[2] * r];
  const distance = scene.distance0 * cam.zoom;
  const dir = [Math.cos(el) * Math.sin(az), Math.sin(el), Math.cos(el) * Math.cos(az)];
  const pos = [target[0] + distance * dir[0], target[1] + distance * dir[1], target[2] + distance * dir[2]];
  let up = [0, 1, 0];
  if (Math.abs(dir[1]) > 0.999) up = scale([-Math.sin(az), 0, -Math.cos(az)], Math.sign(dir[1]));
  const d = norm(sub(pos, c));
  const zfar = d + 2 * r;
  const znear = Math.max(d - 1.5 * r, zfar * 1e-4);
  // Camera.pose: the camera looks down its -z axis
  const f = sub(target, pos);
  const z = scale(f, -1 / norm(f));
  let x = cross(up, z);
  if (norm(x) < 1e-9 * Math.max(norm(up), 1e-300)) {
    const alt = Math.abs(z[1]) > 0.9 ? [0, 0, -1] : [0, 1, 0];
    x = cross(alt, z);
  }
  x = scale(x, 1 / norm(x));
  const y = cross(z, x);
  const V = [x[0], x[1], x[2], -dot(x, pos),
             y[0], y[1], y[2], -dot(y, pos),
             z[0], z[1], z[2], -dot(z, pos),
             0, 0, 0, 1];
  const t = Math.tan(scene.yfov / 2);
  const P = [1 / (aspect * t), 0, 0, 0,
             0, 1 / t, 0, 0,
             0, 0, (zfar + znear) / (znear - zfar), (2 * zfar * znear) / (znear - zfar),
             0, 0, -1, 0];
  const zc = -dot(sub(c, pos), z);  // the centre's view depth (along -z)
  const z0 = Math.max(zc - r, 0);
  const z1 = Math.max(zc + r, z0 + 1e-6);
  return { position: pos, target, up, x, y, z, znear, zfar, distance, V, P,
           depth_range: [d - r, d + r], post_depth: [z0, 1 / (z1 - z0)] };
}

/** Wrap an azimuth to [-180, 180) and clamp the rest to the limits. */
export function clampCamera(cam, limits) {
  const el = limits.elevation || [-89, 89];
  const zm = limits.zoom || [0.4, 2.5];
  const pmax = limits.pan === undefined ? 2 : limits.pan;
  let az = ((cam.azimuth + 180) % 360 + 360) % 360 - 180;
  const pan = (cam.pan || [0, 0, 0]).slice();
  const pl = norm(pan);
  if (pl > pmax) for (let i = 0; i < 3; i++) pan[i] *= pmax / pl;
  return {
    azimuth: az,
    elevation: Math.min(el[1], Math.max(el[0], cam.elevation)),
    zoom: Math.min(zm[1], Math.max(zm[0], cam.zoom)),
    pan,
  };
}

// ------------------------------------------------------------------ helpers
function bytesOf(value) {
  if (!value) return null;
  if (value instanceof Uint8Array) return value;
  if (value instanceof ArrayBuffer) return new Uint8Array(value);
  if (ArrayBuffer.isView(value)) return new Uint8Array(value.buffer, value.byteOffset, value.byteLength);
  return null;
}

function aligned(bytes) {
  // a Float32Array / Uint32Array view needs a 4-byte aligned offset: copy if not
  return bytes.byteOffset % 4 === 0 ? bytes : bytes.slice();
}

/** Compile and link a program; returns {program, uniforms: {name: {loc, type, size}}} or throws. */
export function compileProgram(gl, vertexSource, fragmentSource) {
  const shaders = [];
  for (const [type, src, what] of [[gl.VERTEX_SHADER, vertexSource, "vertex"],
                                   [gl.FRAGMENT_SHADER, fragmentSource, "fragment"]]) {
    const sh = gl.createShader(type);
    gl.shaderSource(sh, src);
    gl.compileShader(sh);
    if (!gl.getShaderParameter(sh, gl.COMPILE_STATUS)) {
      const log = gl.getShaderInfoLog(sh);
      gl.deleteShader(sh);
      shaders.forEach((s) => gl.deleteShader(s));
      throw new Error(`${what} shader failed to compile: ${log}`);
    }
    shaders.push(sh);
  }
  const program = gl.createProgram();
  shaders.forEach((s) => gl.attachShader(program, s));
  gl.linkProgram(program);
  shaders.forEach((s) => { gl.detachShader(program, s); gl.deleteShader(s); });
  if (!gl.getProgramParameter(program, gl.LINK_STATUS)) {
    const log = gl.getProgramInfoLog(program);
    gl.deleteProgram(program);
    throw new Error(`program failed to link: ${log}`);
  }
  const uniforms = {};
  const n = gl.getProgramParameter(program, gl.ACTIVE_UNIFORMS);
  for (let i = 0; i < n; i++) {
    const info = gl.getActiveUniform(program, i);
    const name = info.name.replace(/\[0\]$/, "");
    uniforms[name] = { loc: gl.getUniformLocation(program, info.name), type: info.type, size: info.size };
  }
  return { program, uniforms };
}

/** Set one uniform from a number or an array, by the type the program declares. */
export function setUniform(gl, u, value) {
  const v = Array.isArray(value) || ArrayBuffer.isView(value) ? value : [value];
  switch (u.type) {
    case gl.FLOAT: gl.uniform1f(u.loc, Number(v[0])); break;
    case gl.FLOAT_VEC2: gl.uniform2fv(u.loc, v); break;
    case gl.FLOAT_VEC3: gl.uniform3fv(u.loc, v); break;
    case gl.FLOAT_VEC4: gl.uniform4fv(u.loc, v); break;
    case gl.INT: case gl.BOOL: case gl.SAMPLER_2D: gl.uniform1i(u.loc, Number(v[0]) | 0); break;
    case gl.INT_VEC2: case gl.BOOL_VEC2: gl.uniform2iv(u.loc, v); break;
    case gl.INT_VEC3: case gl.BOOL_VEC3: gl.uniform3iv(u.loc, v); break;
    case gl.INT_VEC4: case gl.BOOL_VEC4: gl.uniform4iv(u.loc, v); break;
    case gl.FLOAT_MAT3: gl.uniformMatrix3fv(u.loc, true, v); break;  // row-major (WebGL2 transposes)
    case gl.FLOAT_MAT4: gl.uniformMatrix4fv(u.loc, true, v); break;
    default: throw new Error(`uniform of GL type 0x${u.type.toString(16)} is not supported`);
  }
}

function flipRows(pixels, w, h) {
  const row = w * 4;
  const out = new Uint8ClampedArray(pixels.length);
  for (let y = 0; y < h; y++) out.set(pixels.subarray((h - 1 - y) * row, (h - y) * row), y * row);
  return out;
}

// ------------------------------------------------------------------ the renderer
/**
 * Everything on one WebGL2 context: buffers, textures, programs, targets and
 * the pass list. Knows nothing of widgets (tests drive it on a bare page).
 */
export class InkGL {
  constructor(canvas) {
    this.canvas = canvas;
    const opts = { antialias: false, alpha: false, depth: true, stencil: false,
                   premultipliedAlpha: false, preserveDrawingBuffer: false,
                   powerPreference: "high-performance" };
    this.gl = canvas.getContext("webgl2", opts);
    this.programs = new Map();  // key -> {program, uniforms} | {error}
    this.textures = new Map();  // name -> {tex, key, width, height}
    this.targets = new Map();   // name -> {fb, color, depth, width, height}
    this.mesh = null;
    this.screenVao = null;
  }

  get ok() { return !!this.gl; }

  info() {
    const gl = this.gl;
    if (!gl) return { webgl2: false };
    const ext = gl.getExtension("WEBGL_debug_renderer_info");
    return {
      webgl2: true,
      version: gl.getParameter(gl.VERSION),
      renderer: ext ? gl.getParameter(ext.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER),
      vendor: ext ? gl.getParameter(ext.UNMASKED_VENDOR_WEBGL) : gl.getParameter(gl.VENDOR),
      max_texture_size: gl.getParameter(gl.MAX_TEXTURE_SIZE),
    };
  }

  program(key, sources) {
    let p = this.programs.get(key);
    if (p === undefined) {
      try {
        p = compileProgram(this.gl, sources.vertex, sources.fragment);
      } catch (e) {
        p = { error: String(e.message || e) };
      }
      this.programs.set(key, p);
    }
    if (p.error) throw new Error(`${key}: ${p.error}`);
    return p;
  }

  setMesh(scene, vertexBytes, indexBytes) {
    const gl = this.gl;
    this.dropMesh();
    const vb = aligned(vertexBytes);
    const ib = aligned(indexBytes);
    const need = scene.attributes.reduce((m, a) => Math.max(m, a.offset + 4 * a.size * scene.n_vertices), 0);
    if (vb.byteLength < need) throw new Error(`vertex data has ${vb.byteLength} bytes, the layout needs ${need}`);
    if (ib.byteLength !== 4 * scene.n_indices) {
      throw new Error(`index data has ${ib.byteLength} bytes, expected ${4 * scene.n_indices}`);
    }
    const vao = gl.createVertexArray();
    gl.bindVertexArray(vao);
    const vbo = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, vbo);
    gl.bufferData(gl.ARRAY_BUFFER, vb, gl.STATIC_DRAW);
    for (const a of scene.attributes) {
      gl.enableVertexAttribArray(a.location);
      gl.vertexAttribPointer(a.location, a.size, gl.FLOAT, false, 0, a.offset);
    }
    const ibo = gl.createBuffer();
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, ibo);
    gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, ib, gl.STATIC_DRAW);
    gl.bindVertexArray(null);
    gl.bindBuffer(gl.ARRAY_BUFFER, null);
    // constant attributes (pyrender's instance matrix: identity columns)
    for (const [loc, v] of Object.entries(scene.constants || {})) gl.vertexAttrib4fv(Number(loc), v);
    this.mesh = { vao, vbo, ibo, count: scene.n_indices, key: scene.key };
  }

  dropMesh() {
    const gl = this.gl;
    if (!this.mesh) return;
    gl.deleteVertexArray(this.mesh.vao);
    gl.deleteBuffer(this.mesh.vbo);
    gl.deleteBuffer(this.mesh.ibo);
    this.mesh = null;
  }

  setTexture(name, t) {
    const gl = this.gl;
    const data = bytesOf(t.data);
    if (!data || data.byteLength !== t.width * t.height * 3) {
      throw new Error(`texture ${name}: ${data ? data.byteLength : 0} bytes for ${t.width}x${t.height} RGB`);
    }
    let entry = this.textures.get(name);
    if (!entry) {
      entry = { tex: gl.createTexture() };
      this.textures.set(name, entry);
    }
    const f = t.filter === "nearest" ? gl.NEAREST : gl.LINEAR;
    gl.bindTexture(gl.TEXTURE_2D, entry.tex);
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
    // row 0 is v = 0, as in the kernel's glTexImage2D (no flip)
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGB8, t.width, t.height, 0, gl.RGB, gl.UNSIGNED_BYTE, data);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, f);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, f);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_BASE_LEVEL, 0);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAX_LEVEL, 0);
    gl.bindTexture(gl.TEXTURE_2D, null);
    Object.assign(entry, { key: t.key, width: t.width, height: t.height });
  }

  target(name, w, h) {
    // an offscreen colour + depth target that later passes can sample ("@name", "@name.depth")
    const gl = this.gl;
    let t = this.targets.get(name);
    if (t && t.width === w && t.height === h) return t;
    if (t) { gl.deleteFramebuffer(t.fb); gl.deleteTexture(t.color); gl.deleteTexture(t.depth); }
    const color = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D, color);
    gl.texStorage2D(gl.TEXTURE_2D, 1, gl.RGBA8, w, h);
    const depth = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D, depth);
    gl.texStorage2D(gl.TEXTURE_2D, 1, gl.DEPTH_COMPONENT24, w, h);
    for (const tex of [color, depth]) {
      gl.bindTexture(gl.TEXTURE_2D, tex);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
    }
    gl.bindTexture(gl.TEXTURE_2D, null);
    const fb = gl.createFramebuffer();
    gl.bindFramebuffer(gl.FRAMEBUFFER, fb);
    gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, color, 0);
    gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.DEPTH_ATTACHMENT, gl.TEXTURE_2D, depth, 0);
    const status = gl.checkFramebufferStatus(gl.FRAMEBUFFER);
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    if (status !== gl.FRAMEBUFFER_COMPLETE) throw new Error(`target ${name} incomplete (0x${status.toString(16)})`);
    t = { fb, color, depth, width: w, height: h };
    this.targets.set(name, t);
    return t;
  }

  textureFor(ref) {
    if (ref.startsWith("@")) {
      const [name, part] = ref.slice(1).split(".");
      const t = this.targets.get(name);
      if (!t) throw new Error(`pass input ${ref}: no target ${name} was drawn before`);
      return part === "depth" ? t.depth : t.color;
    }
    const e = this.textures.get(ref);
    if (!e) throw new Error(`no texture ${ref}`);
    return e.tex;
  }

  /**
   * Draw the passes. `camera` is orbitCamera's result; `programs` the sources by key.
   * Returns the milliseconds the commands took to issue.
   */
  draw(passes, programs, camera, clear, width, height) {
    const gl = this.gl;
    const t0 = performance.now();
    const builtins = { M: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1], V: camera.V, P: camera.P,
                       cam_pos: camera.position, depth_range: camera.depth_range, viewport: [width, height],
                       post_depth: camera.post_depth };
    const cleared = new Set();
    for (const pass of passes) {
      const out = pass.output || "screen";
      const fb = out === "screen" ? null : this.target(out, width, height).fb;
      gl.bindFramebuffer(gl.FRAMEBUFFER, fb);
      gl.viewport(0, 0, width, height);
      if (!cleared.has(out) || pass.clear) {
        gl.clearColor(clear[0], clear[1], clear[2], 1);
        gl.clearDepth(1);
        gl.depthMask(true);
        gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
        cleared.add(out);
      }
      const p = this.program(pass.program, programs[pass.program] || {});
      gl.useProgram(p.program);
      for (const [name, u] of Object.entries(p.uniforms)) {
        if (name in (pass.uniforms || {})) setUniform(gl, u, pass.uniforms[name]);
        else if (name in builtins) setUniform(gl, u, builtins[name]);
      }
      for (const [sampler, bind] of Object.entries(pass.textures || {})) {
        gl.activeTexture(gl.TEXTURE0 + bind.unit);
        gl.bindTexture(gl.TEXTURE_2D, this.textureFor(bind.texture));
        if (p.uniforms[sampler]) gl.uniform1i(p.uniforms[sampler].loc, bind.unit);
      }
      gl.disable(gl.BLEND);
      if (pass.kind === "screen") {
        gl.disable(gl.DEPTH_TEST);
        gl.disable(gl.CULL_FACE);
        gl.bindVertexArray(this.fullScreenTriangle());
        gl.drawArrays(gl.TRIANGLES, 0, 3);
      } else {
        if (!this.mesh) continue;
        gl.enable(gl.DEPTH_TEST);
        gl.depthFunc(gl.LESS);
        gl.depthMask(true);
        if (pass.cull === "none") gl.disable(gl.CULL_FACE);
        else { gl.enable(gl.CULL_FACE); gl.cullFace(pass.cull === "front" ? gl.FRONT : gl.BACK); }
        gl.bindVertexArray(this.mesh.vao);
        gl.drawElements(gl.TRIANGLES, this.mesh.count, gl.UNSIGNED_INT, 0);
      }
      gl.bindVertexArray(null);
      for (const bind of Object.values(pass.textures || {})) {
        gl.activeTexture(gl.TEXTURE0 + bind.unit);
        gl.bindTexture(gl.TEXTURE_2D, null);
      }
    }
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    return performance.now() - t0;
  }

  fullScreenTriangle() {
    // location 0 holds a triangle that covers the viewport (for a post.vert that reads it);
    // a shader using gl_VertexID instead ignores it
    if (this.screenVao) return this.screenVao;
    const gl = this.gl;
    this.screenVao = gl.createVertexArray();
    gl.bindVertexArray(this.screenVao);
    const buf = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, buf);
    gl.bufferData(gl.ARRAY_BUFFER, new Float32Array([-1, -1, 3, -1, -1, 3]), gl.STATIC_DRAW);
    gl.enableVertexAttribArray(0);
    gl.vertexAttribPointer(0, 2, gl.FLOAT, false, 0, 0);
    gl.bindVertexArray(null);
    gl.bindBuffer(gl.ARRAY_BUFFER, null);
    return this.screenVao;
  }

  /** The drawing buffer as top-down RGBA bytes (call right after draw, in the same task). */
  readPixels(width, height) {
    const gl = this.gl;
    const px = new Uint8Array(width * height * 4);
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    gl.pixelStorei(gl.PACK_ALIGNMENT, 1);
    gl.readPixels(0, 0, width, height, gl.RGBA, gl.UNSIGNED_BYTE, px);
    return flipRows(px, width, height);
  }

  dispose() {
    const gl = this.gl;
    if (!gl) return;
    this.dropMesh();
    for (const t of this.textures.values()) gl.deleteTexture(t.tex);
    for (const p of this.programs.values()) if (p.program) gl.deleteProgram(p.program);
    for (const t of this.targets.values()) {
      gl.deleteFramebuffer(t.fb); gl.deleteTexture(t.color); gl.deleteTexture(t.depth);
    }
    this.textures.clear(); this.programs.clear(); this.targets.clear();
    const lose = gl.getExtension("WEBGL_lose_context");
    if (lose) lose.loseContext();  // give the GPU memory back now, not at garbage collection
  }
}

/** RGBA pixels (top-down) to PNG bytes, through a 2D canvas. */
async function encodePNG(pixels, w, h) {
  const c = document.createElement("canvas");
  c.width = w; c.height = h;
  c.getContext("2d").putImageData(new ImageData(pixels, w, h), 0, 0);
  const blob = await new Promise((resolve) => c.toBlob(resolve, "image/png"));
  return new Uint8Array(await blob.arrayBuffer());
}

function pngDataURL(pixels, w, h) {
  const c = document.createElement("canvas");
  c.width = w; c.height = h;
  c.getContext("2d").putImageData(new ImageData(pixels, w, h), 0, 0);
  return c.toDataURL("image/png");
}

// ------------------------------------------------------------------ the widget view
let viewCounter = 0;

const CSS = `
.inkedu-gl { position: relative; display: inline-block; line-height: 0; }
.inkedu-gl canvas { touch-action: none; cursor: grab; outline: none; display: block; }
.inkedu-gl canvas:focus-visible { outline: 2px solid #888; }
.inkedu-gl canvas.dragging { cursor: grabbing; }
.inkedu-gl-readout { font: 11px/1.4 var(--jp-code-font-family, monospace); color: #666;
  line-height: 1.4; padding: 2px 0; white-space: nowrap; overflow: hidden; text-overflow: ellipsis; }
.inkedu-gl-message { font: 12px/1.4 var(--jp-ui-font-family, sans-serif); color: #a33;
  line-height: 1.4; padding: 4px 0; max-width: 100%; white-space: normal; }
`;

function render({ model, el }) {
  const id = `view-${++viewCounter}-${Math.random().toString(36).slice(2, 8)}`;
  if (!document.getElementById("inkedu-gl-style")) {
    const st = document.createElement("style");
    st.id = "inkedu-gl-style";
    st.textContent = CSS;
    document.head.appendChild(st);
  }
  const root = document.createElement("div");
  root.className = "inkedu-gl";
  const canvas = document.createElement("canvas");
  canvas.tabIndex = 0;
  canvas.setAttribute("aria-label", "ink rendering: drag to orbit, shift-drag or right-drag to pan, " +
                      "wheel or pinch to zoom, arrow keys to orbit, +/- to zoom, 0 to reset");
  const readout = document.createElement("div");
  readout.className = "inkedu-gl-readout";
  const message = document.createElement("div");
  message.className = "inkedu-gl-message";
  root.append(canvas, readout, message);
  el.appendChild(root);

  const state = {
    width: 0, height: 0, dirty: new Set(["size", "scene", "textures"]), raf: 0, disposed: false,
    camera: null, cameraHome: null, frames: 0, drawTimes: [], lastDrawMs: 0, seqDrawn: -1, seqDrawnAt: {},
    lastSync: 0, syncTimer: 0, settleTimer: 0, pushedVersion: -1, version: 0, error: null,
  };
  const ink = new InkGL(canvas);
  const listeners = [];
  const on = (target, type, fn, opts) => { target.addEventListener(type, fn, opts); listeners.push([target, type, fn, opts]); };

  function showError(msg, send = true) {
    state.error = msg;
    message.textContent = msg;
    if (send) model.send({ type: "error", message: msg, view: id });
  }

  const info = ink.info();
  if (!ink.ok) {
    const reason = "this browser gives no WebGL2 context";
    message.textContent = `WebGL2 is not available (${reason}).`;
    model.send({ type: "status", webgl2: false, reason, view: id });
    return () => { root.remove(); };
  }
  model.send({ type: "status", view: id, ...info });

  function scene() { return model.get("scene") || {}; }

  function applyKernelCamera(force) {
    const c = model.get("camera") || {};
    if (!force && c.source === id) return;  // our own update coming back
    if (c.azimuth === undefined) return;
    state.camera = clampCamera({ azimuth: c.azimuth, elevation: c.elevation, zoom: c.zoom, pan: c.pan },
                               scene().limits || {});
    if (!state.cameraHome) state.cameraHome = { ...state.camera, pan: [0, 0, 0] };
  }

  function process() {
    // apply what the kernel changed since the last frame, then draw
    const d = state.dirty;
    if (d.has("size")) {
      state.width = model.get("width");
      state.height = model.get("height");
      canvas.width = state.width;
      canvas.height = state.height;
      canvas.style.width = `${state.width}px`;
      canvas.style.height = `${state.height}px`;
      root.style.width = `${state.width}px`;
    }
    if (d.has("scene")) {
      const s = scene();
      if (s.key !== undefined) {
        const vb = bytesOf(model.get("vertex_data"));
        const ib = bytesOf(model.get("index_data"));
        if (vb && ib) ink.setMesh(s, vb, ib);
      }
    }
    if (d.has("textures")) {
      const all = { ...(model.get("screen_textures") || {}), ...(model.get("textures") || {}) };
      for (const [name, t] of Object.entries(all)) {
        const have = ink.textures.get(name);
        if (!have || have.key !== t.key) ink.setTexture(name, t);
      }
    }
    if (d.has("camera") || !state.camera) applyKernelCamera(!state.camera);
    d.clear();
  }

  function drawNow() {
    if (state.disposed) return false;
    try {
      process();
      const s = scene();
      const passes = model.get("passes") || [];
      if (!state.camera || s.key === undefined || !passes.length || !ink.mesh) return false;
      const cam = orbitCamera(state.camera, s, state.width / state.height);
      const frame = model.get("frame") || {};
      const ms = ink.draw(passes, model.get("programs") || {}, cam, frame.clear || [1, 1, 1],
                          state.width, state.height);
      const now = performance.now();
      state.frames += 1;
      if (state.frames === 1) state.firstDrawEpochMs = Date.now();
      state.lastDrawMs = ms;
      state.drawTimes.push(now);
      while (state.drawTimes.length && now - state.drawTimes[0] > 2000) state.drawTimes.shift();
      if (frame.seq !== state.seqDrawn) {
        state.seqDrawn = frame.seq;
        state.seqDrawnAt[frame.seq] = now;
      }
      state.version += 1;
      if (state.error) { state.error = null; message.textContent = ""; }
      updateReadout(now);
      return true;
    } catch (e) {
      showError(`inkedu viewer: ${e.message || e}`);
      return false;
    }
  }

  let readoutAt = 0;
  function updateReadout(now) {
    if (now - readoutAt < 500) return;
    readoutAt = now;
    const s = scene();
    const n = state.drawTimes.length;
    const span = n > 1 ? (state.drawTimes[n - 1] - state.drawTimes[0]) / 1000 : 0;
    const fps = span > 0 ? (n - 1) / span : 0;
    const gpu = (info.renderer || "").replace(/^ANGLE \((.*)\)$/, "$1");
    readout.textContent = `WebGL2 · ${(s.triangles || 0).toLocaleString("en")} triangles` +
      (fps > 0 && span > 0.5 ? ` · ${fps.toFixed(1)} fps` : "") + ` · ${gpu}`;
    readout.title = info.renderer || "";
  }

  function requestDraw() {
    if (state.raf || state.disposed) return;
    state.raf = requestAnimationFrame(() => {
      state.raf = 0;
      if (drawNow()) scheduleSettle();
    });
  }

  // ---- kernel -> browser
  const watch = { width: "size", height: "size", scene: "scene", vertex_data: "scene", index_data: "scene",
                  textures: "textures", screen_textures: "textures", camera: "camera", programs: "programs",
                  passes: "passes",
                  frame: "frame" };
  const handlers = [];
  for (const [attr, what] of Object.entries(watch)) {
    const fn = () => {
      if (attr === "camera" && (model.get("camera") || {}).source === id) return;  // our own update, echoed
      state.dirty.add(what);
      requestDraw();
    };
    model.on(`change:${attr}`, fn);
    handlers.push([`change:${attr}`, fn]);
  }
  const onMsg = (msg) => {
    if (msg && msg.type === "screenshot") sendFrame(msg.id === undefined ? null : msg.id, "request");
  };
  model.on("msg:custom", onMsg);
  handlers.push(["msg:custom", onMsg]);

  // ---- browser -> kernel
  function syncCamera(final) {
    // throttled while the pointer moves; always on release
    const now = performance.now();
    clearTimeout(state.syncTimer);
    const send = () => {
      state.lastSync = performance.now();
      const c = state.camera;
      model.set("camera", { azimuth: c.azimuth, elevation: c.elevation, zoom: c.zoom, pan: c.pan, source: id });
      model.save_changes();
    };
    if (final || now - state.lastSync >= 250) send();
    else state.syncTimer = setTimeout(send, 250 - (now - state.lastSync));
  }

  function scheduleSettle() {
    // once the picture has been still for a while, send it to the kernel (viewer.screenshot())
    clearTimeout(state.settleTimer);
    if (!model.get("push_frames")) return;
    state.settleTimer = setTimeout(() => {
      if (state.version !== state.pushedVersion && !drag.active) sendFrame(null, "settled");
    }, 400);
  }

  function checkGLError() {
    // gl.getError waits for the GPU: only here (a read-back waits anyway), never per frame
    const err = ink.gl.getError();
    if (err !== ink.gl.NO_ERROR) showError(`WebGL error 0x${err.toString(16)} while drawing`);
  }

  async function sendFrame(requestId, reason) {
    if (!drawNow()) {
      model.send({ type: "frame", id: requestId, reason, error: state.error || "nothing to draw yet", view: id });
      return;
    }
    const w = state.width, h = state.height;
    const px = ink.readPixels(w, h);
    checkGLError();
    const version = state.version;
    const frame = model.get("frame") || {};
    const c = state.camera;
    const png = await encodePNG(px, w, h);
    state.pushedVersion = version;
    model.send({ type: "frame", id: requestId, reason, seq: frame.seq, width: w, height: h, view: id,
                 camera: { azimuth: c.azimuth, elevation: c.elevation, zoom: c.zoom, pan: c.pan } },
               undefined, [png.buffer]);
  }

  // ---- interaction: mouse, touch, pen (pointer events), wheel, keys
  const drag = { active: false, pointers: new Map(), mode: null, start: null, cam0: null, pinch0: null };
  const DRAG_DEG_PER_PX = 0.5;  // inkedu.widgets.DRAG_DEGREES_PER_PIXEL, as the kernel path

  function setCamera(c, final) {
    state.camera = clampCamera(c, scene().limits || {});
    requestDraw();
    syncCamera(final);
  }

  function panBy(cam0, dx, dy) {
    // move the orbit target in the view plane: one pixel = one pixel of the picture at the target
    const s = scene();
    const cam = orbitCamera(cam0, s, state.width / state.height);
    const perPx = 2 * cam.distance * Math.tan(s.yfov / 2) / state.height / s.radius;
    const pan = (cam0.pan || [0, 0, 0]).slice();
    for (let i = 0; i < 3; i++) pan[i] += (-dx * cam.x[i] + dy * cam.y[i]) * perPx;
    return { ...cam0, pan };
  }

  function pointerList() { return [...drag.pointers.values()]; }

  function startGesture(e) {
    const pts = pointerList();
    drag.cam0 = { ...state.camera, pan: state.camera.pan.slice() };
    if (pts.length >= 2) {
      const [a, b] = pts;
      drag.mode = "pinch";
      drag.pinch0 = { d: Math.hypot(a.x - b.x, a.y - b.y) || 1, mx: (a.x + b.x) / 2, my: (a.y + b.y) / 2 };
    } else {
      drag.mode = (e && (e.shiftKey || e.button === 1 || e.button === 2)) ? "pan" : "orbit";
      drag.start = { x: pts[0].x, y: pts[0].y };
    }
  }

  on(canvas, "pointerdown", (e) => {
    if (!state.camera) return;
    canvas.focus({ preventScroll: true });
    canvas.setPointerCapture(e.pointerId);
    drag.pointers.set(e.pointerId, { x: e.clientX, y: e.clientY });
    drag.active = true;
    canvas.classList.add("dragging");
    startGesture(e);
    e.preventDefault();
  });
  function movePointer(e) {
    if (!drag.active || !drag.pointers.has(e.pointerId)) return;
    drag.pointers.set(e.pointerId, { x: e.clientX, y: e.clientY });
    const pts = pointerList();
    const c0 = drag.cam0;
    if (drag.mode === "pinch" && pts.length >= 2) {
      const [a, b] = pts;
      const d = Math.hypot(a.x - b.x, a.y - b.y) || 1;
      const mx = (a.x + b.x) / 2, my = (a.y + b.y) / 2;
      const panned = panBy(c0, mx - drag.pinch0.mx, my - drag.pinch0.my);
      setCamera({ ...panned, zoom: c0.zoom * drag.pinch0.d / d }, false);
    } else if (drag.mode === "pan") {
      setCamera(panBy(c0, pts[0].x - drag.start.x, pts[0].y - drag.start.y), false);
    } else if (drag.mode === "orbit") {
      const dx = pts[0].x - drag.start.x, dy = pts[0].y - drag.start.y;
      setCamera({ ...c0, azimuth: c0.azimuth - DRAG_DEG_PER_PX * dx,
                  elevation: c0.elevation + DRAG_DEG_PER_PX * dy }, false);
    }
  }
  on(canvas, "pointermove", movePointer);
  const endPointer = (e) => {
    if (!drag.pointers.has(e.pointerId)) return;
    const p = drag.pointers.get(e.pointerId);
    if (e.type === "pointerup" && (p.x !== e.clientX || p.y !== e.clientY)) movePointer(e);  // where it let go
    drag.pointers.delete(e.pointerId);
    if (drag.pointers.size) { startGesture(null); return; }  // pinch -> one finger: keep going
    drag.active = false;
    drag.mode = null;
    canvas.classList.remove("dragging");
    syncCamera(true);
    scheduleSettle();
  };
  on(canvas, "pointerup", endPointer);
  on(canvas, "pointercancel", endPointer);
  on(canvas, "contextmenu", (e) => e.preventDefault());
  on(canvas, "wheel", (e) => {
    if (!state.camera) return;
    e.preventDefault();
    const dy = e.deltaY * (e.deltaMode === 1 ? 16 : e.deltaMode === 2 ? 400 : 1);
    setCamera({ ...state.camera, zoom: state.camera.zoom * Math.exp(dy * 0.001) }, false);
    clearTimeout(state.wheelTimer);
    state.wheelTimer = setTimeout(() => syncCamera(true), 300);
  }, { passive: false });
  on(canvas, "keydown", (e) => {
    if (!state.camera) return;
    const c = state.camera;
    const step = e.altKey ? 1 : 5;
    let next = null;
    if (e.shiftKey && e.key.startsWith("Arrow")) {
      const px = 0.05 * state.height;
      const d = { ArrowLeft: [-px, 0], ArrowRight: [px, 0], ArrowUp: [0, -px], ArrowDown: [0, px] }[e.key];
      next = panBy(c, d[0], d[1]);
    } else if (e.key === "ArrowLeft") next = { ...c, azimuth: c.azimuth - step };
    else if (e.key === "ArrowRight") next = { ...c, azimuth: c.azimuth + step };
    else if (e.key === "ArrowUp") next = { ...c, elevation: c.elevation + step };
    else if (e.key === "ArrowDown") next = { ...c, elevation: c.elevation - step };
    else if (e.key === "+" || e.key === "=") next = { ...c, zoom: c.zoom / 1.1 };
    else if (e.key === "-" || e.key === "_") next = { ...c, zoom: c.zoom * 1.1 };
    else if (e.key === "0" || e.key === "Home") next = { ...state.cameraHome, pan: [0, 0, 0] };
    if (next) {
      e.preventDefault();
      e.stopPropagation();  // keep JupyterLab's notebook shortcuts out of it
      setCamera(next, true);
    }
  });

  // context loss: rebuild everything from the model when the browser gives the GPU back
  on(canvas, "webglcontextlost", (e) => { e.preventDefault(); showError("WebGL context lost; waiting for it back", false); });
  on(canvas, "webglcontextrestored", () => {
    ink.programs.clear(); ink.textures.clear(); ink.targets.clear(); ink.mesh = null; ink.screenVao = null;
    ["size", "scene", "textures", "camera"].forEach((k) => state.dirty.add(k));
    requestDraw();
  });

  // for tests and benchmarks (no kernel involved): el.inkeduView
  el.inkeduView = {
    id,
    info: () => ({ ...info }),
    stats: () => ({ frames: state.frames, firstDrawEpochMs: state.firstDrawEpochMs || null,
                    lastDrawMs: state.lastDrawMs, seqDrawn: state.seqDrawn, mesh: ink.mesh && ink.mesh.key,
                    seqDrawnAt: { ...state.seqDrawnAt }, error: state.error, width: state.width,
                    height: state.height, camera: state.camera && { ...state.camera } }),
    camera: () => state.camera && { ...state.camera },
    grab: () => {
      if (!drawNow()) return null;
      const px = ink.readPixels(state.width, state.height);
      checkGLError();
      return pngDataURL(px, state.width, state.height);
    },
  };

  requestDraw();
  return () => {
    state.disposed = true;
    cancelAnimationFrame(state.raf);
    clearTimeout(state.syncTimer);
    clearTimeout(state.settleTimer);
    clearTimeout(state.wheelTimer);
    for (const [ev, fn] of handlers) model.off(ev, fn);
    for (const [t, type, fn, opts] of listeners) t.removeEventListener(type, fn, opts);
    ink.dispose();
    delete el.inkeduView;
    root.remove();
  };
}

export default { render };
