#version 300 es
// One triangle covering the viewport, without vertex buffers: vertices (-1,-1), (3,-1),
// (-1,3) from gl_VertexID. vPosition is the image position in [-1, 1]^2 (x right, y up).

out vec2 vPosition;

void main() {
    vec2 corner = vec2(float((gl_VertexID & 1) << 2), float((gl_VertexID & 2) << 1)) - 1.0;
    vPosition = corner;
    gl_Position = vec4(corner, 0.0, 1.0);
}
