// World-space geometry (the scene file's placement is applied on the CPU at load) seen by the
// camera, moved by u_model (Renderer::set_object_transform; identity unless moved).
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
uniform mat4 u_view_proj;
uniform mat4 u_model;
uniform mat3 u_normal_matrix;  // inverse transpose of u_model's upper 3x3
out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv;
// The depth pre-pass (depth_only.frag) and the shading pass must reach exactly the same depths
// for GL_EQUAL to pass.
invariant gl_Position;
void main() {
  vec4 world = u_model * vec4(a_position, 1.0);
  v_world = world.xyz;
  v_normal = u_normal_matrix * a_normal;
  v_uv = a_uv;
  gl_Position = u_view_proj * world;
}
