// World-space geometry (transforms are applied on the CPU at load) seen by the camera.
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
uniform mat4 u_view_proj;
out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv;
// The depth pre-pass (depth_only.frag) and the shading pass must reach exactly the same depths
// for GL_EQUAL to pass.
invariant gl_Position;
void main() {
  v_world = a_position;
  v_normal = a_normal;
  v_uv = a_uv;
  gl_Position = u_view_proj * vec4(a_position, 1.0);
}
