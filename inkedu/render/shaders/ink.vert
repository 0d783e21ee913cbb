#version 330 core
// inkedu ink renderer, vertex stage: per-view curvature terms on the GPU.
//
// The paper's two passes become two texture coordinates computed here, per
// vertex, from attributes uploaded once per mesh (the paper's future work:
// "compute curvatures and curvature derivatives in the vertex processor"):
//   pass 1:  t1 = L.n = n.v  (light at the eye)          -> v of ramp 1
//   pass 2:  t2 = clamp(offset + gain * value)           -> v of ramp 2
// with value = D_w k_r (radial) or a precomputed curvature, scale-free.
// CPU references, line by line: the per-view terms are
// inkedu.curvature.view.per_view (rtsc's compute_perview), map_value is
// inkedu.shading.map_value, the toon branch inkedu.shading.toon_intensity.
//
// Everything is in model space (inkedu.render.program): positions, the camera
// and lengths are divided by an exact power of two near the mesh's radius
// (curvatures multiplied by it), so the float32 numbers here stay near 1 at
// any mesh scale.  What each attribute and uniform holds: inkedu/render/program.py.
//
// Defines (inserted after #version; inkedu.modes names the mode symbols):
//   MODE_TOON, MODE_CONTOUR, MODE_RADIAL, MODE_MEAN, MODE_GAUSSIAN, MODE_MAX,
//   MODE_MIN    exactly one is defined: the mode
//   PERVIEW_CPU 1 when n.v, k_r, D_w k_r, sc_test come from the CPU buffer
//   SUGGESTIVE  1 when the suggestive-contour overlay needs v_sc3
//   POST        1 when a post pass follows (inkedu.render.program.post_state):
//               the fragment stage also needs the view normal and depth (v_post)

layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec4 tangent;     // dir_max.xyz, k_max
layout(location = 3) in vec2 texcoord_0;  // C0, C1  (derivative tensor, dir_max/dir_min frame)
layout(location = 4) in vec2 texcoord_1;  // C2, C3
layout(location = 5) in vec4 color_0;     // k_min, unused, unused, 1
layout(location = 6) in mat4 inst_m;      // pyrender's instance matrix
#if PERVIEW_CPU
layout(location = 10) in vec4 perview;    // n.v, k_r, D_w k_r, sc_test from NumPy
#endif

uniform mat4 M;
uniform mat4 V;
uniform mat4 P;
uniform vec3 cam_pos;

uniform float value_scale;   // (R/s)^p: makes the model-space pass-2 value scale-free
uniform float gain;          // t2 = clamp(offset + gain * value)
uniform float offset;
uniform float dead_zone;     // |gain*value| <= dead_zone -> paper
uniform float fade;          // ink fades in over (dead_zone, dead_zone + fade]
uniform float sc_thresh;     // sug_thresh / feature_size^2 (model units)
uniform float depth_dilution;// u = depth_dilution * normalised depth
uniform vec2 depth_range;    // distances mapped to u = 0 and u = 1
// toon (Eq. 1): C = a_g a_m + a_l a_m + max(L.n, 0) d_l d_m
uniform vec4 toon_coef;      // a_g, a_l, d_l, (unused)
uniform vec2 toon_mat;       // a_m, d_m
uniform vec3 light_pos;
uniform int light_at_eye;

// Interpolated per-vertex texture coordinates (the paper's per-vertex v):
// v_tex = (t1, t2, u). The suggestive-contour overlay also needs
// v_sc3 = (k_r, sc_test, n.v). Fewer varyings = cheaper triangle setup on
// a software rasteriser, so v_sc3 exists only with SUGGESTIVE.
out vec3 v_tex;
#if SUGGESTIVE
out vec3 v_sc3;
#endif
#if POST
uniform vec2 post_depth;     // z0, 1/(z1 - z0): view depth across the bounding sphere -> 0..1
out vec4 v_post;             // view-space normal, normalised view depth
#endif

float map_value(float value) {
    float x = gain * value;
    float t = clamp(offset + x, 0.0, 1.0);
    float a = abs(x);
    float w;
    if (fade > 0.0) {
        float y = clamp((a - dead_zone) / fade, 0.0, 1.0);
        w = y * y * (3.0 - 2.0 * y);
    } else {
        w = a > dead_zone ? 1.0 : 0.0;
    }
    return 1.0 + (t - 1.0) * w;
}

void main() {
    mat4 model = M * inst_m;
    vec4 wp4 = model * vec4(position, 1.0);
    vec3 wp = wp4.xyz / wp4.w;
    mat3 R = mat3(model);
    vec3 n = normalize(R * normal);
    vec3 e1 = R * tangent.xyz;
    vec3 e2 = cross(n, e1);
    float k1 = tangent.w;
    float k2 = color_0.x;
    vec4 C = vec4(texcoord_0, texcoord_1);

    vec3 v = cam_pos - wp;
    float dist = length(v);
    v = v / max(dist, 1e-30);

#if PERVIEW_CPU
    float ndotv = perview.x;
    float kr = perview.y;
    float dwkr = perview.z;
    float sc = perview.w;
#else
    // ---- rtsc compute_perview ----
    float ndotv = dot(n, v);
    float u = dot(e1, v);
    float s = dot(e2, v);
    float u2 = u * u;
    float s2 = s * s;
    float w2 = u2 + s2;
    float kr = 0.5 * (k1 + k2);   // looking straight down the normal: w undefined
    float dwkr = 0.0;
    if (w2 > 1e-12) {
        kr = (k1 * u2 + k2 * s2) / w2;
        float cwww = u2 * (u * C.x + 3.0 * s * C.y) + s2 * (3.0 * u * C.z + s * C.w);
        float tr = (k2 - k1) * u * s / w2;
        dwkr = cwww / w2 - 2.0 * ndotv * tr * tr;
    }
    float nv = ndotv >= 0.0 ? max(ndotv, 1e-6) : min(ndotv, -1e-6);
    float sc = dwkr / nv - sc_thresh;
#endif

    float value = 0.0;
#if defined(MODE_RADIAL)
    value = dwkr;
#elif defined(MODE_MEAN)
    value = 0.5 * (k1 + k2);
#elif defined(MODE_GAUSSIAN)
    value = k1 * k2;
#elif defined(MODE_MAX)
    value = k1;
#elif defined(MODE_MIN)
    value = k2;
#endif
    value *= value_scale;

    float t1;
#if defined(MODE_TOON)
    vec3 L = light_at_eye != 0 ? v : normalize(light_pos - wp);
    float ndotl = dot(n, L);
    float c = toon_coef.x * toon_mat.x + toon_coef.y * toon_mat.x
              + max(ndotl, 0.0) * toon_coef.z * toon_mat.y;
    t1 = clamp(c, 0.0, 1.0);
#else
    t1 = ndotv;   // interpolated unclamped; the texture lookup clamps to the edge
#endif
    float u_coord = clamp(depth_dilution * (dist - depth_range.x) / max(depth_range.y - depth_range.x, 1e-30), 0.0, 1.0);
    v_tex = vec3(t1, map_value(value), u_coord);
#if SUGGESTIVE
    v_sc3 = vec3(kr, sc, ndotv);
#endif
    gl_Position = P * V * vec4(wp, 1.0);
#if POST
    // the view depth is clip w for a perspective projection (pyrender's, program.projection_matrix)
    v_post = vec4(mat3(V) * n, (gl_Position.w - post_depth.x) * post_depth.y);
#endif
}
