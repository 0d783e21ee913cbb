#version 330 core
// Optional outline ("shell") pass for hard-edged meshes (Raskar & Cohen 1999;
// the inverted hull of toon rendering). Pass 1 inks the silhouette where
// L.n falls to 0, which a smooth surface always does at its rim; at a crease
// silhouette (CAD parts, boxes) the surface folds away at once and L.n never
// gets small. Drawing the back faces, pushed outline_px pixels outward in
// screen space along their normals, in ink, gives such rims a stroke too.
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;

uniform mat4 M;
uniform mat4 V;
uniform mat4 P;
uniform vec2 viewport;     // pixels
uniform float outline_px;  // how far the shell reaches past the rim, pixels
#if POST
uniform vec2 post_depth;   // as in ink.vert: view depth -> 0..1 across the bounding sphere
out float v_z;
#endif

void main() {
    vec4 c = P * V * M * vec4(position, 1.0);
    vec3 nv = mat3(V * M) * normal;
    vec2 nd = (P * vec4(nv, 0.0)).xy;
    float len = length(nd);
    if (len > 1e-20) {
        c.xy += (nd / len) * (2.0 * outline_px / viewport) * c.w;
    }
    gl_Position = c;
#if POST
    v_z = (-(V * M * vec4(position, 1.0)).z - post_depth.x) * post_depth.y;
#endif
}
