// The technique's answers kept from earlier frames while the maps are reused
// (shading/shadow_history.h): records of (world point, shadow) and (visibility, distance), read
// from last frame's, written to this frame's. Used by the receiver when its texture cache is
// off (a depth receiver). Needs the technique's GLSL before it.
uniform bool u_history_aux;    // visibility and distance kept as well (the AOVs are read)
uniform bool u_history_count;  // count reused and recomputed pixels
uniform mat4 u_history_view_proj;  // the camera the records to read were written with
uniform float u_history_pixel;     // a pixel's world size per unit of clip w
uniform mat4 u_view_proj;
layout(rgba32f, binding = 0) uniform readonly image2D u_history_in;
layout(rgba32f, binding = 1) uniform writeonly image2D u_history_out;
layout(rg16, binding = 2) uniform readonly image2D u_history_aux_in;
layout(rg16, binding = 3) uniform writeonly image2D u_history_aux_out;
layout(binding = 0, offset = 0) uniform atomic_uint fss_history_reused;
layout(binding = 0, offset = 4) uniform atomic_uint fss_history_computed;

// A record of last frame's whose world point lies in this pixel's footprint: on screen within
// kHistoryReach pixels of its centre either way, and within that much of a pixel's size of this
// point's tangent plane (the same surface); of those, the one nearest the centre. Looked for
// among the 2x2 records nearest where last frame's camera saw this point (a record reused
// keeps its own point, so it may sit off its pixel's centre). Half a pixel would be the
// pixel's own square; three quarters catch the records that the camera's uneven motion
// bunches past it (with 0.5, 2-4% of a moving Bunny's pixels found none, with 0.75 about 1%),
// and since the nearest is taken, the error against the centres' values barely moves
// (docs/rendering.md, "The objects' shadow kept on their surfaces", last paragraphs).
const float kHistoryReach = 0.75;
// And only where the shadow is smooth at the pixel's scale: all four records hold a point of
// this surface and their answers span at most kHistorySpread. Where the shadow changes faster
// than that from pixel to pixel (small objects, sharp self-shadows, silhouettes), a point
// three quarters of a pixel off is another answer, and the technique runs: on the mesh suite
// (320x240) taking the nearest record alone raised the elephant's object penumbra RMSE from
// 0.106 to 0.163 (sampled), with these two conditions it stays at 0.106. 0.2 sits above the
// fuzzy default's per-pixel tap noise (0.05 turned most of a moving bunny's pixels back to the
// technique).
const float kHistorySpread = 0.2;
bool fss_history_find(vec3 P, vec3 N, out ivec2 found, out vec4 record) {
  vec4 q = u_history_view_proj * vec4(P, 1.0);
  if (q.w <= 0.0) return false;
  ivec2 size = imageSize(u_history_in);
  vec2 p = (q.xy / q.w * 0.5 + 0.5) * vec2(size) - 0.5;
  ivec2 base = ivec2(floor(p));
  float w = (u_view_proj * vec4(P, 1.0)).w;
  float slab = kHistoryReach * u_history_pixel * w;  // off the tangent plane, world units
  float best = kHistoryReach;
  bool any_found = false;
  float lo = 2.0, hi = -1.0;  // the span of the records' answers
  for (int k = 0; k < 4; ++k) {
    ivec2 c = base + ivec2(k & 1, k >> 1);
    if (any(lessThan(c, ivec2(0))) || any(greaterThanEqual(c, size))) return false;
    vec4 r = imageLoad(u_history_in, c);
    if (r.w < 0.0 || abs(dot(r.xyz - P, N)) > slab) return false;  // none, or another surface
    lo = min(lo, r.w);
    hi = max(hi, r.w);
    vec4 o = u_view_proj * vec4(r.xyz, 1.0);
    if (o.w <= 0.0) return false;
    vec2 off = abs((o.xy / o.w * 0.5 + 0.5) * vec2(size) - gl_FragCoord.xy);
    float d = max(off.x, off.y);
    if (d <= best) {
      best = d;
      found = c;
      record = r;
      any_found = true;
    }
  }
  return any_found && hi - lo <= kHistorySpread;
}

// The technique's answer at P (normal N) on this fragment: a record's where one fits, else the
// technique's own; with `keep` it is kept for the next frame with the point it was computed at,
// reused or not (without, no record is read nor written: an open mesh's inside). The technique
// is called at this one place: with a second inlined copy in the object pass llvmpipe took the
// Elephant's reused fuzzy frame from 106 to 146 ms.
void fss_history_technique(vec3 P, vec3 N, bool keep, out float shadow, out float visibility,
                           out float distance) {
  ivec2 at;
  vec4 record;
  bool reused = keep && fss_history_find(P, N, at, record);
  if (reused) {
    shadow = record.w;
    vec2 aux = u_history_aux ? imageLoad(u_history_aux_in, at).xy : vec2(1.0 - shadow, 1.0);
    visibility = aux.x;
    distance = aux.y;
  } else {
    fss_technique(P, N, shadow, visibility, distance);
    record = vec4(P, shadow);
  }
  if (!keep) return;
  if (u_history_count && reused) atomicCounterIncrement(fss_history_reused);
  if (u_history_count && !reused) atomicCounterIncrement(fss_history_computed);
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  imageStore(u_history_out, pixel, record);
  if (u_history_aux) imageStore(u_history_aux_out, pixel, vec4(visibility, distance, 0.0, 0.0));
}
