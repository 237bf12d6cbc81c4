// Shadow-map pass for drivers without ARB_shader_viewport_layer_array: the vertex shader
// passes the instance on and the geometry shader routes each triangle to its layer.
layout(location = 0) in vec3 a_position;
out vec3 v_world;
flat out int v_layer;
uniform mat4 fss_model;  // the caster's motion (Renderer::set_object_transform), world -> world
void main() {
  v_world = (fss_model * vec4(a_position, 1.0)).xyz;
  v_layer = gl_InstanceID;
}
