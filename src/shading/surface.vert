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
// The objects' per-vertex shadow while the maps are reused (vertex_cache.vert: two vec4 a
// vertex), as two indicators: x is 1 where the vertex is lit, y is 1 where it is in umbra,
// else 0 (exactly 1 across a triangle only when all three vertices are); z is its distance
// AOV. v_direct is its unshadowed direct light.
layout(std430, binding = 1) readonly buffer FssVertexShadow { vec4 fss_vertex_shadow[]; };
uniform bool u_vertex_cached;
out vec3 v_cached;
out vec3 v_direct;
#ifdef FSS_OBJECT_CACHED
out vec3 v_vertex_aov;  // object.frag: the vertices' shadow, visibility, distance
#endif
// The depth pre-pass (depth_only.frag) and the shading pass must reach exactly the same depths
// for GL_EQUAL to pass.
invariant gl_Position;
void main() {
  vec4 world = u_model * vec4(a_position, 1.0);
  v_world = world.xyz;
  v_normal = u_normal_matrix * a_normal;
  v_uv = a_uv;
  vec4 cached = u_vertex_cached ? fss_vertex_shadow[2 * gl_VertexID] : vec4(0.5);
  v_cached = vec3(cached.x == 0.0 ? 1.0 : 0.0, cached.x == 1.0 ? 1.0 : 0.0, cached.z);
#ifdef FSS_OBJECT_CACHED
  v_vertex_aov = cached.xyz;
#endif
#if defined(FSS_VERTEX_DIRECT) || defined(FSS_OBJECT_CACHED)
  // Read only by object.frag's FSS_VERTEX_DIRECT and FSS_OBJECT_CACHED paths (renderer.cpp's
  // defines, set for both stages): the other programs spend no fetch on it.
  v_direct = u_vertex_cached ? fss_vertex_shadow[2 * gl_VertexID + 1].rgb : vec3(0.0);
#else
  v_direct = vec3(0.0);
#endif
  gl_Position = u_view_proj * world;
}
