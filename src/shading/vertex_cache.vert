// Fills an object's per-vertex shadow (render.shadow_cache): the technique's output at each
// vertex, moved and with its normal as the object pass sees them, and its unshadowed direct
// light, written at twice the vertex's index (drawn as points with the rasteriser off).
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
uniform mat4 u_model;
uniform mat3 u_normal_matrix;
layout(std430, binding = 1) writeonly buffer FssVertexShadowOut { vec4 fss_vertex_out[]; };
void main() {
  vec3 P = (u_model * vec4(a_position, 1.0)).xyz;
  vec3 N = normalize(u_normal_matrix * a_normal);
  float shadow, visibility, distance;
  fss_technique(P, N, shadow, visibility, distance);
  fss_vertex_out[2 * gl_VertexID] = vec4(shadow, visibility, distance, 1.0);
  // The unshadowed direct light too: with the parts and the surface still, the object pass
  // interpolates it instead of summing the parts per pixel (docs/rendering.md).
  fss_vertex_out[2 * gl_VertexID + 1] = vec4(fss_lambert(P, N), 1.0);
  gl_Position = vec4(0.0, 0.0, 0.0, 1.0);
}
