// Virtual objects: Lambert over the light parts plus ambient, darkened by the technique's
// shadow (cast by other objects and by themselves).
// The history's image stores must come from the visible surface only (the depth pre-pass and
// GL_EQUAL), and the shader writes no depth: the test may run first.
layout(early_fragment_tests) in;
in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv;
in vec3 v_cached;  // surface.vert: all three vertices lit (x), in umbra (y); distance (z)
uniform vec3 u_albedo;   // linear; the base colour factor
// The base colour texture, an sRGB texture so that sampling returns linear values (glTF 2.0,
// 3.9.2: albedo = factor * texture). Untextured objects get a 1x1 white texel: exactly 1.0.
uniform sampler2D u_base_color;
uniform float u_ambient;
uniform bool u_flip_facing;     // the object's motion mirrors it: GL's facing is reversed
uniform bool u_vertex_cached;   // v_cached holds its vertices' shadow (surface.vert)
uniform bool u_composite_only;  // draw(): nobody reads the AOVs, only the colour counts
// The objects' shadow kept from earlier frames while the maps are reused (shadow_history.h):
// records of (world point, shadow) and (visibility, distance), read from last frame's, written
// to this frame's.
uniform bool u_history;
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
// (docs/rendering.md, "The objects' shadow kept from earlier frames").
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

layout(location = 0) out vec4 o_color;
layout(location = 1) out vec4 o_aov;
void main() {
  vec3 N = normalize(v_normal);
  bool front = gl_FrontFacing != u_flip_facing;
  if (!front) N = -N;  // open scanned meshes show their inside
  vec3 direct = vec3(0.0);
  for (int i = 0; i < fss_part_count; ++i) {
    FssPart p = fss_parts[i];
    vec3 L = p.origin.w == 1.0 ? normalize(p.origin.xyz - v_world) : -p.forward.xyz;
    direct += p.forward.w * p.color.rgb * max(dot(N, L), 0.0);
  }
  float shadow, visibility, distance;
  // While the maps are reused: a triangle whose three vertices are all lit is taken as lit
  // without the technique, one whose three are all in umbra as umbra, on the side whose
  // normal the vertices were computed with (docs/rendering.md, "The shadow kept while the
  // maps are reused").
  bool cached = u_vertex_cached && front;
  if (cached && v_cached.x >= 0.9999) {
    shadow = 0.0;
    visibility = 1.0;
    distance = 1.0;
  } else if (cached && v_cached.y >= 0.9999) {
    shadow = 1.0;
    visibility = 0.0;
    distance = v_cached.z;  // the vertices' blocker distance, interpolated
  } else if (u_composite_only && direct == vec3(0.0)) {
    // Facing away from every part: no shadow changes this colour.
    shadow = 1.0;
    visibility = 0.0;
    distance = 0.0;
  } else {
    ivec2 at;
    vec4 record;
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    if (u_history && front && fss_history_find(v_world, N, at, record)) {
      shadow = record.w;
      vec2 aux = u_history_aux ? imageLoad(u_history_aux_in, at).xy : vec2(1.0 - shadow, 1.0);
      visibility = aux.x;
      distance = aux.y;
      if (u_history_count) atomicCounterIncrement(fss_history_reused);
    } else {
      fss_technique(v_world, N, shadow, visibility, distance);
      record = vec4(v_world, shadow);
      if (u_history_count && u_history && front) atomicCounterIncrement(fss_history_computed);
    }
    // Kept for the next frame with the point it was computed at, reused or not.
    if (u_history && front) {
      imageStore(u_history_out, pixel, record);
      if (u_history_aux) imageStore(u_history_aux_out, pixel, vec4(visibility, distance, 0.0, 0.0));
    }
  }
  vec3 albedo = u_albedo * texture(u_base_color, v_uv).rgb;
  // Alpha 0: nothing of the background shows through an object (Frame::transmittance).
  o_color = vec4(albedo * (u_ambient + (1.0 - u_ambient) * direct * (1.0 - shadow)), 0.0);
  o_aov = vec4(shadow, visibility, distance, 1.0);
}
