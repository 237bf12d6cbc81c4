// The shadow catcher: the real surface is never drawn; its shadow darkens the photograph.
// Blending multiplies this colour into the photo, in linear space (sRGB framebuffer):
// photo * (1 - (1 - ambient) * shadow).
#ifdef FSS_RECEIVER_HISTORY
// With the shadow history (a receiver without its texture cache, shadow_history.glsl): its
// image stores must come from the visible receiver only (the objects' depth pre-pass is in the
// buffer), and the shader writes no depth, so the test may run first.
layout(early_fragment_tests) in;
#endif
in vec3 v_world;
in vec3 v_normal;
uniform float u_ambient;
// The rectangle and the shadow region: receiver_plane.glsl. Outside the region the technique
// would give exactly what is written here (shadow 0, visibility 1, distance 1), so it is not
// run.
// While the maps are reused, the technique's output kept over the region clipped to the
// receiver (shading/receiver_cache.h, receiver_cache.frag), read bilinearly.
uniform bool u_cached;
uniform sampler2D u_cache;
uniform vec4 u_cache_rect;
// The band inside the receiver's edge over which the shadow fades out (receiver.fade; 0 =
// none).
uniform float u_fade;
layout(location = 0) out vec4 o_color;
layout(location = 1) out vec4 o_aov;  // shadow, visibility, distance, mask
#ifdef FSS_RECEIVER_COARSE
// While the maps are fresh: the technique's output at half resolution (receiver_coarse.frag,
// render.coarse_receiver), taken where the four coarse samples around this pixel all hit the
// receiver (a shadow of -2 says one did not) and their shadows differ by at most
// u_coarse_tolerance; the technique runs here otherwise.
uniform sampler2D u_coarse_tex;
uniform float u_coarse_tolerance;
// Where this pixel lies among the samples: sample (i, j) is taken at the corner of pixels
// (2i + 1, 2j + 1) (receiver_coarse.frag), so pixel coordinate x is texel coordinate x / 2.
// Divided by the texture's own size, ceil(w / 2), not half the picture's: for an odd width
// the two differ, and the lookup drifted by up to half a texel towards the far edge (161x159:
// rms against the per-pixel technique 0.0008, twice 160x160's; tests/test_coarse_receiver.cpp).
vec2 fss_coarse_uv() {
  return gl_FragCoord.xy / (2.0 * vec2(textureSize(u_coarse_tex, 0)));
}
// The coarse samples' answer here, when they agree (above), interpolated bilinearly.
bool fss_from_coarse(out float shadow, out float visibility, out float distance) {
  vec2 uv = fss_coarse_uv();
  vec4 s = textureGather(u_coarse_tex, uv, 0);
  float lo = min(min(s.x, s.y), min(s.z, s.w)), hi = max(max(s.x, s.y), max(s.z, s.w));
  if (lo < 0.0 || hi - lo > u_coarse_tolerance) return false;  // a sample missed, or no agreement
  vec3 c = texture(u_coarse_tex, uv).xyz;
  if (lo == 0.0 || hi == 1.0) {
    // Exactly lit or in umbra at a sample: only where all four say the same, visibility too,
    // is that this pixel's answer; beside a penumbra the technique says where it ends.
    vec4 v = textureGather(u_coarse_tex, uv, 1);
    if (hi != lo || any(notEqual(v, v.xxxx))) return false;
    c.xy = vec2(lo, v.x);
  }
  shadow = c.x;
  visibility = c.y;
  distance = c.z;
  return true;
}
// Where the technique runs after all: the parts the four samples agree on are taken from them
// (visibility.glsl, fss_skip_lit; docs/rendering.md, "Two draws, and the parts the samples
// settle").
uniform usampler2D u_coarse_parts;
void fss_skip_settled_parts() {
  vec2 uv = fss_coarse_uv();
  uvec4 lit = textureGather(u_coarse_parts, uv, 0), blocked = textureGather(u_coarse_parts, uv, 1);
  fss_skip_lit = lit.x & lit.y & lit.z & lit.w;
  fss_skip_blocked = blocked.x & blocked.y & blocked.z & blocked.w;
  fss_skip_distance = texture(u_coarse_tex, uv).z;
}
#endif
void main() {
  vec3 N = normalize(v_normal);
  float shadow = 0.0, visibility = 1.0, distance = 1.0;
  vec2 q = fss_region_coords(v_world);
  bool lit = fss_outside_region(q);
  if (!lit && u_cached) {
    vec3 c = texture(u_cache, (q - u_cache_rect.xy) / (u_cache_rect.zw - u_cache_rect.xy)).xyz;
    shadow = c.x;
    visibility = c.y;
    distance = c.z;
  }
#ifndef FSS_RECEIVER_CACHED
#ifdef FSS_RECEIVER_COARSE
  else if (!lit && fss_from_coarse(shadow, visibility, distance)) {
  }
#endif
  else if (!lit) {
#ifdef FSS_RECEIVER_HISTORY
    // No texture cache (a depth receiver): earlier frames' answer where one fits
    // (shadow_history.glsl), else the technique.
    fss_history_technique(v_world, N, true, shadow, visibility, distance);
#else
#if defined(FSS_RECEIVER_SETTLE)
    // The first of the receiver's two draws (renderer.cpp): the technique's draw, next, takes
    // this pixel, and only those this one leaves.
    discard;
#else
#ifdef FSS_RECEIVER_COARSE
    fss_skip_settled_parts();
#endif
    fss_technique(v_world, N, shadow, visibility, distance);
#endif
#endif
  }
#endif
  if (u_fade > 0.0) {
    vec2 inside = fss_inside_rect(v_world);
    shadow *= smoothstep(0.0, u_fade, min(inside.x, inside.y));
  }
  // Alpha is the background's transmittance (Frame::transmittance): multiplied the same way.
  float attenuation = 1.0 - (1.0 - u_ambient) * shadow;
  o_color = vec4(vec3(attenuation), attenuation);
  o_aov = vec4(shadow, visibility, distance, 1.0);
}
