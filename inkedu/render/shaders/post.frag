#version 330 core
// inkedu post pass: ink wash on paper, in screen space, after the ink draw.
//
// Inputs (inkedu.render.program.PostState says what each holds):
//   ink_buf    the ink draw, four bytes a pixel: ink grey c (paper fraction:
//              1 paper, 0 ink), the normalised view depth z in 12 bits (4095 =
//              background) and the view normal, octahedral, 6 + 6 bits
//   paper_tex  the paper tile (program.paper_tile): r height h, g fibres, b lit paper
//   depth_buf  the ink draw's depth buffer (only with POST_DEPTH_OUT)
// Every read is a texelFetch at an integer pixel (no filtering), so the NumPy
// reference inkedu.render.post_reference.apply gives the same numbers.
// 14 reads per pixel with every effect on (1 + 4 + 8 ink, 1 paper).
//
// Steps, each off at 0 (formulas and sources: the InkStyle fields of the same name):
//   far pale      ink density times 1 - far_pale z, at every read (远淡近浓)
//   bleed         c -= bleed max(0, c - blur(c)); the 13-tap blur takes no ink from
//                 behind a nearer surface (Park et al. 2009; MNPR)
//   edge darkening, paper granulation: Bousseau et al. 2006's density
//                 c' = c - c (1 - c)(d - 1), d - 1 = E |grad c| and grain (1 - 2h)
//   lines         crease (normal turn across 2 px) and depth-discontinuity
//                 (second difference of depth) lines (Saito & Takahashi 1990)
//   dry brush     where the fibres stand high, strokes lift toward paper (飞白)
//   colour        mix(ink_rgb, paper_rgb, c) * (1 + relief (2 lit - 1))
// Outside `rect` no tap can reach ink, and the result is the paper alone (what
// the steps give for c = 1); the renderer draws only inside it (scissor) over a
// cached image of the paper, a full-screen draw gives the same picture.
// Colours are display (sRGB-encoded) values throughout; nothing is linearised.
//
// Defines: POST_BLEED, POST_LINES (compile those steps in), POST_DEPTH_OUT
// (write the depth buffer through, for depth readback).
//
// Portability: this is the GLSL subset that is also GLSL ES 3.00 (WebGL2) once the
// first line is "#version 300 es" followed by "precision highp float;
// precision highp int;": texelFetch of 2D single-sampled RGBA8 textures only,
// integer & on non-negative ints, no doubles, no round().

uniform sampler2D ink_buf;
uniform sampler2D paper_tex;
#if POST_DEPTH_OUT
uniform sampler2D depth_buf;
#endif
uniform vec3 ink_rgb;
uniform vec3 paper_rgb;
uniform float grain;       // paper_grain
uniform float relief;      // paper_relief
uniform float bleed;
uniform int bleed_r;       // outer ring radius, pixels (axes)
uniform int bleed_d;       // outer ring offset, pixels (diagonals)
uniform float edge_dark;   // edge_darkening
uniform float dry;         // dry_brush
uniform float dry_th;      // dry_threshold
uniform float lines;       // edge_lines
uniform float crease_k;    // 1 / (2 sin(crease_deg / 2)): full line at that chord
uniform float depth_k;     // 1 / depth_step
uniform float far_pale;
uniform vec4 rect;         // x0, y0, x1, y1: outside it there is no ink within reach (plain paper)

out vec4 frag_color;

ivec2 g_size;

// the four bytes (0..255) of the ink buffer at pixel q, clamped to the image
vec4 bytes_at(ivec2 q) {
    return floor(texelFetch(ink_buf, clamp(q, ivec2(0), g_size - 1), 0) * 255.0 + 0.5);
}

// ink grey (already paled by depth) and depth
vec2 ink_of(vec4 b) {
    float z = (b.g * 16.0 + floor(b.b / 16.0)) / 4095.0;
    return vec2(1.0 - (1.0 - b.r / 255.0) * (1.0 - far_pale * z), z);
}

// the unit view normal (octahedral decoding)
vec3 normal_of(vec4 b) {
    float hi = floor(b.b / 16.0);
    float ah = floor(b.a / 64.0);
    vec2 o = vec2((b.b - hi * 16.0) * 4.0 + ah, b.a - ah * 64.0) / 63.0 * 2.0 - 1.0;
    vec3 n = vec3(o, 1.0 - abs(o.x) - abs(o.y));
    float t = max(-n.z, 0.0);
    n.x += n.x >= 0.0 ? -t : t;
    n.y += n.y >= 0.0 ? -t : t;
    return normalize(n);
}

// weight of a blur tap at depth zq for a pixel at depth z0: ink does not run across a
// nearer surface (1 when the tap is not behind, 0 when it is 0.02 deeper)
float accept(float zq, float z0) {
    return clamp(2.0 - (zq - z0) * 100.0, 0.0, 1.0);
}

void main() {
    g_size = textureSize(ink_buf, 0);
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec3 tp = texelFetch(paper_tex, p & (textureSize(paper_tex, 0) - 1), 0).rgb;  // a power-of-two tile
    vec2 fc = gl_FragCoord.xy;
    if (fc.x < rect.x || fc.y < rect.y || fc.x > rect.z || fc.y > rect.w) {
        // blank paper with no ink in reach: what the steps below give for c = 1
        frag_color = vec4(clamp(paper_rgb * (1.0 + relief * (2.0 * tp.b - 1.0)), 0.0, 1.0), 1.0);
#if POST_DEPTH_OUT
        gl_FragDepth = texelFetch(depth_buf, p, 0).r;
#endif
        return;
    }
    float h = tp.r;
    vec2 s0 = ink_of(bytes_at(p));
    float c0 = s0.x;
    float z0 = s0.y;
    vec4 bl = bytes_at(p + ivec2(-1, 0));
    vec4 br = bytes_at(p + ivec2(1, 0));
    vec4 bd = bytes_at(p + ivec2(0, -1));
    vec4 bu = bytes_at(p + ivec2(0, 1));
    vec2 sl = ink_of(bl);
    vec2 sr = ink_of(br);
    vec2 sd = ink_of(bd);
    vec2 su = ink_of(bu);
    float c = c0;
#if POST_BLEED
    float a;
    float wsum = 1.0;
    float csum = c0;
    a = accept(sl.y, z0); wsum += a; csum += a * sl.x;
    a = accept(sr.y, z0); wsum += a; csum += a * sr.x;
    a = accept(sd.y, z0); wsum += a; csum += a * sd.x;
    a = accept(su.y, z0); wsum += a; csum += a * su.x;
    // the outer ring reaches one pixel farther on high paper, one less in its valleys
    int hb = int(h * 255.0 + 0.5);
    int jr = (hb > 153 ? 1 : 0) - (hb < 102 ? 1 : 0);
    int R = max(bleed_r + jr, 1);
    int D = max(bleed_d + jr, 1);
    vec2 s;
    s = ink_of(bytes_at(p + ivec2(R, 0)));   a = 0.6 * accept(s.y, z0); wsum += a; csum += a * s.x;
    s = ink_of(bytes_at(p + ivec2(-R, 0)));  a = 0.6 * accept(s.y, z0); wsum += a; csum += a * s.x;
    s = ink_of(bytes_at(p + ivec2(0, R)));   a = 0.6 * accept(s.y, z0); wsum += a; csum += a * s.x;
    s = ink_of(bytes_at(p + ivec2(0, -R)));  a = 0.6 * accept(s.y, z0); wsum += a; csum += a * s.x;
    s = ink_of(bytes_at(p + ivec2(D, D)));   a = 0.6 * accept(s.y, z0); wsum += a; csum += a * s.x;
    s = ink_of(bytes_at(p + ivec2(-D, D)));  a = 0.6 * accept(s.y, z0); wsum += a; csum += a * s.x;
    s = ink_of(bytes_at(p + ivec2(D, -D)));  a = 0.6 * accept(s.y, z0); wsum += a; csum += a * s.x;
    s = ink_of(bytes_at(p + ivec2(-D, -D))); a = 0.6 * accept(s.y, z0); wsum += a; csum += a * s.x;
    c = c0 - bleed * max(0.0, c0 - csum / wsum);
#endif
    // edge darkening (Bousseau et al. 2006): d - 1 = E |grad c|
    float g = 0.5 * length(vec2(sr.x - sl.x, su.x - sd.x));
    c = c - c * (1.0 - c) * edge_dark * g;
    float line = 0.0;
#if POST_LINES
    if (z0 < 1.0) {
        // depth discontinuity: this pixel is nearer than its neighbours' mean
        float d2 = max(sl.y + sr.y - 2.0 * z0, sd.y + su.y - 2.0 * z0);
        float ez = smoothstep(0.5, 1.0, d2 * depth_k);
        // crease: the normal turns across the pixel (between object neighbours)
        float dx = (sl.y < 1.0 && sr.y < 1.0) ? length(normal_of(br) - normal_of(bl)) : 0.0;
        float dy = (sd.y < 1.0 && su.y < 1.0) ? length(normal_of(bu) - normal_of(bd)) : 0.0;
        float en = smoothstep(0.5, 1.0, max(dx, dy) * crease_k);
        line = lines * max(ez, en) * (1.0 - far_pale * z0);
        c = c * (1.0 - line);
    }
#endif
    // paper granulation: pigment settles in the valleys (h < 0.5)
    c = c - c * (1.0 - c) * grain * (1.0 - 2.0 * h);
    // dry brush: strokes (c < 0.5), not washes, skip where the fibres stand high
    float sk = smoothstep(dry_th, dry_th + 0.2, tp.g);
    c = c + dry * sk * clamp(1.0 - 2.0 * c, 0.0, 1.0) * (1.0 - c) * (1.0 - line);
    c = clamp(c, 0.0, 1.0);
    vec3 col = mix(ink_rgb, paper_rgb, c) * (1.0 + relief * (2.0 * tp.b - 1.0));
    frag_color = vec4(clamp(col, 0.0, 1.0), 1.0);
#if POST_DEPTH_OUT
    gl_FragDepth = texelFetch(depth_buf, p, 0).r;
#endif
}
