// Per receiving point: which light parts it sees, and how far it is from what blocks the
// others (paper, "Fuzzy Soft Shadow": m, the number of visible parts, and dist, the point's
// distance from the occluder). Needs parts.glsl.
// The pixel that per-pixel noise (rotated tap patterns) is keyed to: the fragment's window
// position, or what a stage without one defines before this file (vertex_cache.vert: the
// vertex's index).
#ifndef FSS_NOISE_COORD
#define FSS_NOISE_COORD gl_FragCoord.xy
#endif
// Interleaved gradient noise (Jimenez 2014, "Next generation post processing in Call of Duty:
// Advanced Warfare"): a value in [0, 1) per pixel that neighbours do not repeat.
float fss_ign(vec2 p) { return fract(52.9829189 * fract(dot(p, vec2(0.06711056, 0.00583715)))); }
uniform sampler2DArray fss_shadow_maps;  // raw depths, compare mode off; gathered 2x2
uniform int fss_part_count;
uniform bool fss_filter_nearest;         // true: one texel per part, m is an integer count

// Direct light at P with normal N, unshadowed: Lambert summed over the parts, each with its
// share of the light and its light's colour (a directional part shines along -forward).
vec3 fss_lambert(vec3 P, vec3 N) {
  vec3 direct = vec3(0.0);
  for (int i = 0; i < fss_part_count; ++i) {
    FssPart p = fss_parts[i];
    vec3 L = p.origin.w == 1.0 ? normalize(p.origin.xyz - P) : -p.forward.xyz;
    direct += p.forward.w * p.color.rgb * max(dot(N, L), 0.0);
  }
  return direct;
}

// Linear depth along the part's view axis of a window-space depth d in [0, 1].
float fss_linear_depth(int i, float d) {
  float n = fss_parts[i].params.x, f = fss_parts[i].params.y;
  if (fss_parts[i].origin.w == 0.0) return n + d * (f - n);
  float z_ndc = 2.0 * d - 1.0;
  return 2.0 * n * f / (f + n - z_ndc * (f - n));
}

// Per-part classes shared by the plane receiver's two passes (docs/rendering.md, "Two draws,
// and the parts the samples settle"). A half-resolution sample (receiver_coarse.frag, where
// FSS_PART_MASKS is defined) sets bit i of fss_parts_lit / fss_parts_blocked where part i came
// out exactly 1 / exactly 0 at it; a full-resolution pixel between four samples
// (receiver.frag, FSS_PART_SKIP) takes the parts all four agree on from fss_skip_lit /
// fss_skip_blocked without their lookups, with fss_skip_distance (the samples' interpolated
// distance) as the blocked ones' normalised distance. Parts 0 to 31 only. Read and written by
// the features that filter each part (features.cpp, smooth_visibility); others ignore them.
uint fss_parts_lit = 0u, fss_parts_blocked = 0u;
uint fss_skip_lit = 0u, fss_skip_blocked = 0u;
float fss_skip_distance = 1.0;

uniform vec2 fss_poisson[64];  // best-candidate points in the unit disk (poisson.cpp, bind_poisson)

// Bilinear weights of the 2x2 texels textureGather returns at uv, in its order: (i0,j1),
// (i1,j1), (i1,j0), (i0,j0).
vec4 fss_bilinear_weights(vec2 uv) {
  vec2 f = fract(uv * vec2(textureSize(fss_shadow_maps, 0).xy) - 0.5);
  return vec4((1.0 - f.x) * f.y, f.x * f.y, f.x * (1.0 - f.y), (1.0 - f.x) * (1.0 - f.y));
}

// One bilinear 2x2 comparison at uv: the lit fraction (outside the map = lit, the frustum
// holds every caster). For filters that need nothing else (smooth_visibility's PCF taps).
float fss_compare_lit(int i, vec2 uv, float ref) {
  if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0)))) return 1.0;
  vec4 lit = vec4(greaterThanEqual(textureGather(fss_shadow_maps, vec3(uv, float(i)), 0), vec4(ref)));
  if (all(equal(lit, vec4(1.0)))) return 1.0;
  if (all(equal(lit, vec4(0.0)))) return 0.0;
  return dot(fss_bilinear_weights(uv), lit);
}

// The nearest texel's comparison at uv: 1 lit, 0 blocked (outside the map = lit). One fetch
// where fss_compare_lit's gather takes four: for filters wide enough that their taps fall
// on distinct texels, where the bilinear weights add nothing the other taps do not.
float fss_compare_nearest(int i, vec2 uv, float ref) {
  if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0)))) return 1.0;
  return float(textureLod(fss_shadow_maps, vec3(uv, float(i)), 0.0).r >= ref);
}

// The same comparison, with the bilinear weight `wb` of the blocking texels and their
// weighted linear depth sum `zb` (PCSS's blocker estimate).
float fss_compare(int i, vec2 uv, float ref, inout float zb, inout float wb) {
  if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0)))) return 1.0;
  vec4 d = textureGather(fss_shadow_maps, vec3(uv, float(i)), 0);
  vec4 lit = vec4(greaterThanEqual(d, vec4(ref)));
  if (all(equal(lit, vec4(1.0)))) return 1.0;
  vec4 w = fss_bilinear_weights(uv);
  vec4 bw = w * (1.0 - lit);
  zb += dot(bw, vec4(fss_linear_depth(i, d.x), fss_linear_depth(i, d.y),
                     fss_linear_depth(i, d.z), fss_linear_depth(i, d.w)));
  wb += dot(bw, vec4(1.0));
  if (all(equal(lit, vec4(0.0)))) return 0.0;
  return dot(w, lit);
}

// Gradient of the window depth over part i's map, d(ref)/d(uv), along the plane through P
// with normal N (the receiver plane of receiver-plane depth bias). Over a plane the window depth
// is an affine function of uv (both z/w and 1/w are linear in the projected coordinates), so
// two tangent points about a texel away give it exactly. Zero when the plane is seen edge-on
// by the part (no finite gradient).
vec2 fss_depth_gradient(int i, vec3 P, vec3 N, vec2 uv, float ref) {
  vec3 t1 = normalize(cross(N, abs(N.x) < 0.9 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0)));
  vec3 t2 = cross(N, t1);
  float z = max(dot(P - fss_parts[i].origin.xyz, fss_parts[i].forward.xyz), 1e-6);
  float e = 4.0 * fss_parts[i].params.z * (fss_parts[i].origin.w == 1.0 ? z : 1.0);  // 4 texels
  vec2 uv1, uv2;
  float r1, r2, z1, z2;
  fss_project(i, P + e * t1, N, uv1, r1, z1);
  fss_project(i, P + e * t2, N, uv2, r2, z2);
  vec2 a = uv1 - uv, b = uv2 - uv;
  float det = a.x * b.y - a.y * b.x;
  if (abs(det) < 1e-12) return vec2(0.0);
  // Solve [a b]^T g = (r1 - ref, r2 - ref) for g.
  float da = r1 - ref, db = r2 - ref;
  return vec2(b.y * da - a.y * db, a.x * db - b.x * da) / det;
}

// Where part i's filtered lookups of P start (smooth_visibility, fuzzy/features.cpp): the
// uv, window depth and linear depth of fss_project, and the window depth's gradient over the
// map along P's tangent plane, `size` the maps' side in texels; false where P does not project.
// Receiver-plane depth bias (Schuler 2006, "Multiple shadow maps for soft shadows", ShaderX5;
// Isidoro 2006, GDC "Shadow mapping: GPU-based tips and techniques"): each tap compares against
// the receiver plane's depth at that tap instead of the kernel centre's (a wide kernel on a
// surface tilted towards the light would otherwise shadow its own lit side). The gradient
// comes from the point's own plane (fss_depth_gradient), not from screen derivatives, which
// mix two surfaces wherever a 2x2 pixel quad straddles an edge (the contact line of an object
// standing on the ground darkened by up to 0.4 with them). The bilinear footprint's half-texel
// reach along the gradient is taken off `ref` as well (Isidoro's texel-footprint bias).
bool fss_part_lookup(int i, vec3 P, vec3 N, vec2 size, out vec2 uv, out float ref, out float zr,
                     out vec2 dzduv) {
  bool projected = fss_project(i, P, N, uv, ref, zr);
#ifdef FSS_SURFACE_OFF_MAPS
  // The receivers are in no map (only the objects cast), so a receiver point cannot shadow
  // itself and needs no plane bias. Its taps compare with its own depth: a tap stands for a
  // ray from a shifted light sample to P itself, and what blocks that ray lies in front of P,
  // not of the plane's depth beside it. With the bias on the ground the penumbra leaned
  // towards the plane's far side (4 parts: analytic_box_contact 0.0280 -> 0.0195,
  // analytic_overlap 0.0277 -> 0.0226; docs/fuzzy-system.md, "No plane bias on the
  // receiver").
  dzduv = vec2(0.0);
#else
  dzduv = projected ? fss_depth_gradient(i, P, N, uv, ref) : vec2(0.0);
#endif
  ref -= dot(abs(dzduv), 1.0 / size);
  return projected;
}

// The blocker search's radius in part i's map, texels, at linear depth zr: the sub-light's
// cone (width s = color.w) through the near plane n, (s / 2) (zr - n) / n on the near plane
// seen from zr (PCSS, Fernando 2005), at least a texel and at most `cap`. A jittered part lies
// off its cell's centre (PartGpu::cell_offset, c): the sub-light is the cell, so the search
// and filter disks are centred where the cell's centre looks the point up, c times the disk's
// texels per unit of light offset (radius / (s / 2)), `centre` texels off the part's own
// lookup; zero on a grid.
float fss_search_radius(int i, float zr, float cap, out vec2 centre) {
  FssPart part = fss_parts[i];
  float s = part.color.w, n = part.params.x;
  float search = part.origin.w == 1.0 ? 0.5 * s * (zr - n) / zr / (part.params.z * n)
                                      : 0.5 * s * (zr - n) / part.params.z;
  search = clamp(search, 1.0, cap);
  centre = part.cell_offset.xy * (search / max(0.5 * s, 1e-9));
  return search;
}

// The depth-bounds pyramid (src/shadowmaps/depth_bounds.comp), built only for techniques
// that ask for it: per part, the (min, max) window depth over 8x8 texels at level 0, 16x16 at
// level 1, and so on, every level in level 0 of one texture (a mip atlas). A technique that
// reads it compiles its lookups only where it is built (FSS_DEPTH_BOUNDS, techniques/fuzzy.cpp).
uniform sampler2DArray fss_depth_bounds;
uniform ivec4 fss_depth_bounds_level[16];  // per level: x, y of its corner in the atlas, side
                                           // (16: ShadowMaps::kMaxDepthBoundsLevels)
uniform int fss_depth_bounds_levels;

// (min, max) window depth of part i's map over at least the square of half-width `reach`
// texels around uv: 2x2 tiles of the first level whose tiles are at least 2 * reach wide
// cover it (the tiles around uv reach half a tile past it either way). Parts of the square
// outside the map are left out; the caller decides what outside means. The level differs from
// pixel to pixel, so it is an offset into the atlas, never a texelFetch level.
vec2 fss_depth_bounds_at(int i, vec2 uv, float reach) {
  float size = float(textureSize(fss_shadow_maps, 0).x);
  int k = clamp(int(ceil(log2(max(2.0 * reach / 8.0, 1.0)))), 0, fss_depth_bounds_levels - 1);
  float tile = 8.0 * exp2(float(k));
  ivec4 level = fss_depth_bounds_level[k];
  ivec2 i0 = ivec2(floor(uv * size / tile - 0.5));
  vec2 b = vec2(1.0, 0.0);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 2; ++x) {
      ivec2 t = clamp(i0 + ivec2(x, y), ivec2(0), ivec2(level.z - 1));
      vec2 d = texelFetch(fss_depth_bounds, ivec3(level.xy + t, i), 0).xy;
      b = vec2(min(b.x, d.x), max(b.y, d.y));
    }
  return b;
}

// Whether the nearest texel at uv blocks `ref`, and its window depth `d` (outside the map
// nothing blocks). One fetch: 2x2 gathers found the same blockers at four
// (docs/fuzzy-system.md, "Nearest-texel taps").
bool fss_nearest_blocks(int i, vec2 uv, float ref, out float d) {
  d = 1.0;
  if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0)))) return false;
  d = textureLod(fss_shadow_maps, vec3(uv, float(i)), 0.0).r;
  return d < ref;
}

// Blocker search tap: the linear depth of the nearest texel at uv, folded into zmax (the
// largest is the blocker nearest the receiver), if it blocks `ref`; false where it does not.
bool fss_blocker_nearest(int i, vec2 uv, float ref, inout float zmax) {
  float d;
  if (!fss_nearest_blocks(i, uv, ref, d)) return false;
  zmax = max(zmax, fss_linear_depth(i, d));
  return true;
}

// True where the tangent plane of P (normal N) has part i's whole sub-light behind it (the
// ball of radius params.w about a perspective part, PartGpu): every ray from the sub-light to
// P meets P's own surface first, as the reference's rays do, so the part is exactly blocked
// whatever its map says. These are an object's far side from the part, where a map lookup
// meets the object's near side anyway but a filter reaching past the silhouette does not
// (docs/fuzzy-system.md, "The far side").
bool fss_part_behind(int i, vec3 P, vec3 N) {
  return fss_parts[i].origin.w == 1.0 && fss_parts[i].params.w >= 0.0 &&
         dot(N, fss_parts[i].origin.xyz - P) <= -fss_parts[i].params.w;
}

// The far-side rule for a technique's own lookups (pcf, pcss): where part i lies behind P's
// tangent plane (fss_part_behind) it is exactly blocked, v = 0, with the point's own depth as
// the blocker's (zb = zr, as fss_part_visibility keeps the distance input's meaning), P
// projected all the same. False elsewhere, v and zb untouched and uv, ref, zr unset.
bool fss_part_blocked_behind(int i, vec3 P, vec3 N, out vec2 uv, out float ref, out float zr,
                             inout float v, inout float zb) {
  if (!fss_part_behind(i, P, N)) return false;
  fss_project(i, P, N, uv, ref, zr);
  v = 0.0;
  zb = zr;
  return true;
}

// Visibility of part i from P in [0, 1] (bilinear 2x2 comparison, or the nearest texel), and
// the linear depth of the blockers among those texels (`blocked` = their bilinear weight).
// Exactly 0 where the part is behind P's tangent plane (fss_part_behind); the blocker depth is
// still the map's, so that the distance input keeps its meaning there.
float fss_part_visibility(int i, vec3 P, vec3 N, out float blocker_depth, out float receiver_depth) {
  vec2 uv;
  float ref;
  bool seen = fss_project(i, P, N, uv, ref, receiver_depth);
  blocker_depth = receiver_depth;
  const bool behind = fss_part_behind(i, P, N);
  // Outside the part's frustum there is no caster between the point and the part: the
  // frustum was fitted around every caster. Behind the light: lit as well.
  if (!seen || any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0)))) return behind ? 0.0 : 1.0;
  vec4 d = textureGather(fss_shadow_maps, vec3(uv, float(i)), 0);
  // The nearest texel is the one of largest bilinear weight.
  vec2 f = fract(uv * vec2(textureSize(fss_shadow_maps, 0).xy) - 0.5);
  vec4 w = fss_filter_nearest
      ? vec4(f.x < 0.5 && f.y >= 0.5, f.x >= 0.5 && f.y >= 0.5, f.x >= 0.5 && f.y < 0.5,
             f.x < 0.5 && f.y < 0.5)
      : fss_bilinear_weights(uv);
  vec4 lit = vec4(greaterThanEqual(d, vec4(ref)));
  float vis = dot(w, lit);
  float wb = dot(w, 1.0 - lit);
  if (wb > 0.0) {
    vec4 zb = vec4(fss_linear_depth(i, d.x), fss_linear_depth(i, d.y), fss_linear_depth(i, d.z),
                   fss_linear_depth(i, d.w));
    blocker_depth = dot(w * (1.0 - lit), zb) / wb;
  }
  return behind ? 0.0 : vis;
}

// Normalised distance between a point and its blocker along a part (docs/fuzzy-system.md):
// (d_receiver - d_blocker) / d_receiver for a point light part, which is scale-invariant and
// in [0, 1]; for a parallel part the light is at infinity, so the casters' bounding diameter
// takes the receiver distance's place.
float fss_normalised_distance(int i, float blocker_depth, float receiver_depth) {
  float gap = max(receiver_depth - blocker_depth, 0.0);
  float norm = fss_parts[i].origin.w == 1.0 ? receiver_depth : fss_parts[i].params.w;
  return clamp(gap / max(norm, 1e-6), 0.0, 1.0);
}

// Weighted sums over the parts: visibility v = m / n (weighted by the parts' shares of the
// light) and the distance from the occluders averaged over the blocked parts (1 when nothing
// blocks). Every technique that loops over parts accumulates through these. dist_min and
// dist_max bound the blocked parts' normalised distances (the distance_spread feature,
// src/fuzzy/features.cpp).
struct FssAccum {
  float seen, total, dist_sum, blocked_sum, dist_min, dist_max;
};

FssAccum fss_accum_begin() { return FssAccum(0.0, 0.0, 0.0, 0.0, 1.0, 0.0); }

void fss_accum_add(inout FssAccum a, int i, float v, float blocker_depth, float receiver_depth) {
  float w = fss_parts[i].forward.w;
  a.seen += w * v;
  a.total += w;
  float b = w * (1.0 - v);
  if (b > 0.0) {
    float nd = fss_normalised_distance(i, blocker_depth, receiver_depth);
    a.dist_sum += b * nd;
    a.blocked_sum += b;
    a.dist_min = min(a.dist_min, nd);
    a.dist_max = max(a.dist_max, nd);
  }
}

void fss_accum_end(FssAccum a, out float visibility, out float distance) {
  // Same sums in the same order: a point that sees every part gets exactly 1.
  visibility = a.total > 0.0 ? a.seen / a.total : 1.0;
  distance = a.blocked_sum > 0.0 ? a.dist_sum / a.blocked_sum : 1.0;
}

// The accumulator over every part of the point's lookups.
FssAccum fss_accum_parts(vec3 P, vec3 N) {
  FssAccum a = fss_accum_begin();
  for (int i = 0; i < fss_part_count; ++i) {
    float zb, zr;
    float v = fss_part_visibility(i, P, N, zb, zr);
    fss_accum_add(a, i, v, zb, zr);
  }
  return a;
}

// The point's visibility and distance over every part (paper: m and dist).
void fss_visibility(vec3 P, vec3 N, out float visibility, out float distance) {
  fss_accum_end(fss_accum_parts(P, N), visibility, distance);
}
