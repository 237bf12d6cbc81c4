// Fills the receiver's shadow cache (shading/receiver_cache.h): texel (i, j) holds the
// technique's output at the plane point of its centre, the same value the receiver's pass
// would compute for a pixel that sees that point.
uniform vec3 u_region_origin, u_region_u, u_region_v, u_normal;
uniform vec4 u_cache_rect;    // lo.x, lo.y, hi.x, hi.y in the plane's axes
uniform vec2 u_cache_texels;
layout(location = 0) out vec4 o_cache;  // shadow, visibility, distance, 1
void main() {
  vec2 q = mix(u_cache_rect.xy, u_cache_rect.zw, gl_FragCoord.xy / u_cache_texels);
  vec3 P = u_region_origin + q.x * u_region_u + q.y * u_region_v;
  float shadow, visibility, distance;
  fss_technique(P, u_normal, shadow, visibility, distance);
  o_cache = vec4(shadow, visibility, distance, 1.0);
}
