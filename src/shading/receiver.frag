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
// While the maps are fresh, with FSS_RECEIVER_COARSE: the technique's output at half
// resolution (receiver_coarse.frag, render.coarse_receiver) and its lookups, in
// coarse_samples.glsl.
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
