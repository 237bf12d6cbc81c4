// The plane receiver's rectangle and shadow region, as Renderer's set_plane_uniforms sets
// them: shared by the receiver's pass (receiver.frag) and its half-resolution samples
// (receiver_coarse.frag), which must agree on both.
// The receiver's rectangle: centre, unit axes (light_axes of its normal), half extents.
uniform vec3 u_rect_center, u_rect_u, u_rect_v;
uniform vec2 u_rect_half;
// Where on the plane any shadow can fall (shadowmaps/shadow_region.cpp): outside that
// rectangle every part is seen with certainty, and the technique would give shadow 0,
// visibility 1, distance 1 (no blocked part), so it is not run.
uniform bool u_region_cull;
uniform vec3 u_region_origin, u_region_u, u_region_v;
uniform vec4 u_region;  // lo.x, lo.y, hi.x, hi.y in the plane's axes

// How far inside the rectangle's edges P lies, along each axis (negative outside).
vec2 fss_inside_rect(vec3 P) {
  vec3 r = P - u_rect_center;
  return u_rect_half - abs(vec2(dot(r, u_rect_u), dot(r, u_rect_v)));
}
// P in the region's plane coordinates.
vec2 fss_region_coords(vec3 P) {
  vec3 d = P - u_region_origin;
  return vec2(dot(d, u_region_u), dot(d, u_region_v));
}
// Whether the point at region coordinates q is lit with certainty (outside the region).
bool fss_outside_region(vec2 q) {
  return u_region_cull && (any(lessThan(q, u_region.xy)) || any(greaterThan(q, u_region.zw)));
}
