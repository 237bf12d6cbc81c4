// The half-resolution samples' lookups, shared by the plane receiver (receiver.frag,
// FSS_RECEIVER_COARSE: receiver_coarse.frag's samples) and the objects (object.frag,
// FSS_OBJECT_COARSE: object_coarse.frag's), in whichever of the two the program is built for.
// A sample lies on a pixel's surface where its distance from the eye is within this fraction of
// the pixel's (object_coarse.frag takes a sample only where its four pixels are so; object.frag
// only the samples on its own surface).
const float fss_surface_depth = 0.01;
#if defined(FSS_RECEIVER_COARSE) || defined(FSS_OBJECT_COARSE)
// While the maps are fresh: the technique's output at half resolution, taken where the four
// coarse samples around this pixel were all taken (a shadow of -2 says one was not) and their
// shadows differ by at most u_coarse_tolerance; the technique runs here otherwise.
uniform sampler2D u_coarse_tex;
uniform float u_coarse_tolerance;
// Where this pixel lies among the samples: sample (i, j) is taken at the corner of pixels
// (2i + 1, 2j + 1) (receiver_coarse.frag, object_coarse.frag), so pixel coordinate x is
// texel coordinate x / 2.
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
