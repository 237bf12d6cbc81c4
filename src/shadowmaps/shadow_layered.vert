// Shadow-map pass, one draw for all n parts: instance i renders into layer i of the depth
// texture array (ARB_shader_viewport_layer_array lets the vertex shader write gl_Layer).
layout(location = 0) in vec3 a_position;
uniform mat4 fss_model;  // the caster's motion (Renderer::set_object_transform), world -> world
void main() {
  gl_Position = fss_part_clip(gl_InstanceID, (fss_model * vec4(a_position, 1.0)).xyz);
  gl_Layer = gl_InstanceID;
}
