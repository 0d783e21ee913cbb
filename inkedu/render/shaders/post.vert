#version 330 core
// inkedu post pass, vertex stage: one triangle that covers the screen,
// made from gl_VertexID (no vertex buffers; draw 3 vertices with any VAO).
// Vertices (-1,-1), (3,-1), (-1,3) in clip space.
void main() {
    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
