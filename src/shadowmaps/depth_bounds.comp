// One level of the shadow maps' depth-bounds pyramid (min-max shadow maps: Dmitriev and
// Uralsky 2007, "Soft shadows using hierarchical min-max shadow maps", GDC; Guennebaud et al.
// 2006 use the same hierarchy for back-projection soft shadows). Texel (x, y) of level 0 holds
// the smallest and largest window depth of the 8x8 map texels it covers; every further level
// halves the previous one. A filter that finds its whole footprint inside one side of a bound
// knows the answer of every tap without taking them (smooth_visibility, features.cpp).
layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;

uniform int u_level;                      // 0: from the depth maps; k > 0: from level k - 1
uniform sampler2DArray u_depth;           // the parts' depth maps, compare mode off
layout(rg32f, binding = 0) uniform readonly image2DArray u_src;   // level u_level - 1
layout(rg32f, binding = 1) uniform writeonly image2DArray u_dst;  // level u_level

void main() {
  ivec3 p = ivec3(gl_GlobalInvocationID);
  ivec2 size = imageSize(u_dst).xy;
  if (p.x >= size.x || p.y >= size.y) return;
  vec2 b = vec2(1.0, 0.0);
  if (u_level == 0) {
    vec2 texel = 1.0 / vec2(textureSize(u_depth, 0).xy);
    // 16 gathers of 2x2: the 8x8 block starting at 8p.
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i) {
        vec2 uv = (vec2(8 * p.xy + 2 * ivec2(i, j)) + 1.0) * texel;
        vec4 d = textureGather(u_depth, vec3(uv, float(p.z)), 0);
        b = vec2(min(b.x, min(min(d.x, d.y), min(d.z, d.w))), max(b.y, max(max(d.x, d.y), max(d.z, d.w))));
      }
  } else {
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) {
        vec2 s = imageLoad(u_src, ivec3(2 * p.xy + ivec2(i, j), p.z)).xy;
        b = vec2(min(b.x, s.x), max(b.y, s.y));
      }
  }
  imageStore(u_dst, p, vec4(b, 0.0, 0.0));
}
