// One level of the shadow maps' depth-bounds pyramid (min-max shadow maps: Dmitriev and
// Uralsky 2007, "Soft shadows using hierarchical min-max shadow maps", GDC; Guennebaud et al.
// 2006 use the same hierarchy for back-projection soft shadows). Texel (x, y) of level 0 holds
// the smallest and largest window depth of the 8x8 map texels it covers; every further level
// halves the previous one. A filter that finds its whole footprint inside one side of a bound
// knows the answer of every tap without taking them (smooth_visibility, features.cpp).
// All levels live in level 0 of one texture (ShadowMaps::enable_depth_bounds says why): each
// dispatch writes one level's square from the depth maps (level 0) or from the level below it.
layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;

uniform ivec3 u_level;                    // the level written: x, y of its corner, side
uniform ivec4 u_from;                     // what it reads: x, y, side; w: 0 the depth maps, 1 the atlas
uniform sampler2DArray u_depth;           // the parts' depth maps, compare mode off
layout(rg32f, binding = 0) uniform image2DArray u_atlas;

void main() {
  ivec3 p = ivec3(gl_GlobalInvocationID);
  if (p.x >= u_level.z || p.y >= u_level.z) return;
  vec2 b = vec2(1.0, 0.0);
  if (u_from.w == 0) {
    // 16 gathers of 2x2: the 8x8 map texels from 8p. Where the map's side does not divide by
    // 8 the last block reaches past it, and clamp-to-edge repeats texels inside: the bounds
    // are those of the texels that exist.
    vec2 texel = 1.0 / vec2(textureSize(u_depth, 0).xy);
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i) {
        vec2 uv = (vec2(8 * p.xy + 2 * ivec2(i, j)) + 1.0) * texel;
        vec4 d = textureGather(u_depth, vec3(uv, float(p.z)), 0);
        b = vec2(min(b.x, min(min(d.x, d.y), min(d.z, d.w))), max(b.y, max(max(d.x, d.y), max(d.z, d.w))));
      }
  } else {
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) {
        ivec2 t = 2 * p.xy + ivec2(i, j);
        if (t.x >= u_from.z || t.y >= u_from.z) continue;
        vec2 s = imageLoad(u_atlas, ivec3(u_from.xy + t, p.z)).xy;
        b = vec2(min(b.x, s.x), max(b.y, s.y));
      }
  }
  imageStore(u_atlas, ivec3(u_level.xy + p.xy, p.z), vec4(b, 0.0, 0.0));
}
