#version 330 core
// inkedu ink renderer, fragment stage: the two texture lookups and their blend.
//
// The paper draws pass 1 and pass 2 as two textured passes and combines
// them; here both lookups happen in one draw (two samplers), which gives the
// same picture at half the rasterisation cost. Each pass can still be shown
// alone (PASSES 1 or 2).
//
// Defines:
//   PASSES      1: pass 1 only (ramp1 at t1), 2: pass 2 only, 3: both
//   COMBINE_DARKEN  0: multiply (ink over ink: c1 * c2 / paper), 1: darken (min)
//   SUGGESTIVE  1: draw rtsc suggestive contours (zero crossings of k_r with
//               sc_test > 0, front-facing) as thin ink lines
//   POST        1: a post pass follows (shaders/post.frag). The output then packs,
//               in its four bytes, the ink grey c (r), the normalised view depth
//               in 12 bits and the view normal in 6 + 6 bits (octahedral); see
//               inkedu.render.program.PostState. The ramps then hold ink density
//               (white paper, black ink).

in vec3 v_tex;        // t1 (pass 1), t2 (pass 2), u (second signal)
#if SUGGESTIVE
in vec3 v_sc3;        // k_r, sc_test, n.v
#endif

uniform sampler2D ramp1;
uniform sampler2D ramp2;
uniform vec3 paper;
uniform vec3 line_color;
uniform float line_width;    // suggestive-contour width in pixels
uniform float min_stroke_px; // pass 1: at least this many pixels of ink at the rim

// Pass 1's coordinate. The paper's stroke width lives in L.n units, so where
// the surface turns away quickly the band n.v < stroke_width is thinner than
// a pixel and the silhouette breaks up. Lowering t1 by min_stroke_px pixels'
// worth of its screen gradient (fwidth) keeps a stroke at least that wide.
float pass1_coord() {
#if defined(MODE_TOON)
    return v_tex.x;
#else
    return v_tex.x - min_stroke_px * fwidth(v_tex.x);
#endif
}

layout(location = 0) out vec4 frag_color;
#if POST
in vec4 v_post;              // view normal, normalised view depth

// c, z in [0, 1] and a unit normal as four bytes (inkedu.render.program.PostState):
// r = c8, g = z12 >> 4, b = (z12 & 15) << 4 | ox >> 2, a = (ox & 3) << 6 | oy,
// z12 = round(4094 z) (4095 = background), (ox, oy) the octahedral normal in 6 bits each
vec4 pack_post(float c, float z, vec3 n) {
    n /= abs(n.x) + abs(n.y) + abs(n.z);
    vec2 o = n.xy;
    if (n.z < 0.0) {
        o = (1.0 - abs(n.yx)) * vec2(n.x >= 0.0 ? 1.0 : -1.0, n.y >= 0.0 ? 1.0 : -1.0);
    }
    vec2 q = floor(clamp(o * 0.5 + 0.5, 0.0, 1.0) * 63.0 + 0.5);
    float zq = floor(clamp(z, 0.0, 1.0) * 4094.0 + 0.5);
    float zh = floor(zq / 16.0);
    float qh = floor(q.x / 4.0);
    return vec4(floor(clamp(c, 0.0, 1.0) * 255.0 + 0.5), zh, (zq - zh * 16.0) * 16.0 + qh,
                (q.x - qh * 4.0) * 64.0 + q.y) / 255.0;
}
#endif

void main() {
#if PASSES == 1
    vec3 c = texture(ramp1, vec2(v_tex.z, pass1_coord())).rgb;
#elif PASSES == 2
    vec3 c = texture(ramp2, v_tex.zy).rgb;
#else
    vec3 c1 = texture(ramp1, vec2(v_tex.z, pass1_coord())).rgb;
    vec3 c2 = texture(ramp2, v_tex.zy).rgb;
#if COMBINE_DARKEN
    vec3 c = min(c1, c2);
#else
    vec3 c = c1 * c2 / max(paper, vec3(1.0 / 255.0));
#endif
#endif
#if SUGGESTIVE
    float fw = fwidth(v_sc3.x);
    if (fw > 1e-20 && v_sc3.y > 0.0 && v_sc3.z > 0.0) {
        float d = abs(v_sc3.x) / fw;                 // distance to the zero crossing, pixels
        float line = clamp(0.5 * line_width + 0.5 - d, 0.0, 1.0);
        c = mix(c, line_color, line);
    }
#endif
#if POST
    frag_color = pack_post(dot(c, vec3(1.0 / 3.0)), v_post.w, v_post.xyz);
#else
    frag_color = vec4(clamp(c, 0.0, 1.0), 1.0);
#endif
}
