#version 330 core
uniform vec3 line_color;
layout(location = 0) out vec4 frag_color;
#if POST
// the post pass's layout (see ink.frag's pack_post): grey, 12-bit depth, a normal facing the eye
in float v_z;
#endif
void main() {
#if POST
    float zq = floor(clamp(v_z, 0.0, 1.0) * 4094.0 + 0.5);
    float zh = floor(zq / 16.0);
    // octahedral (0, 0, 1) -> (0.5, 0.5) -> q = (32, 32): b low bits 32 >> 2 = 8, a = 0 << 6 | 32
    frag_color = vec4(floor(dot(line_color, vec3(1.0 / 3.0)) * 255.0 + 0.5), zh,
                      (zq - zh * 16.0) * 16.0 + 8.0, 32.0) / 255.0;
#else
    frag_color = vec4(line_color, 1.0);
#endif
}
