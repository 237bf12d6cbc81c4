// The feature registry: every quantity a fuzzy system's InputVariable can name
// (docs/fuzzy-system.md, "Inputs"). Adding a feature is one entry here plus its paragraph in
// that document: a name, a one-line meaning, and the GLSL that computes it in [0, 1] from the
// accumulator over the light's parts (FssAccum, src/visibility/visibility.glsl: the visible
// weight m, the total n, and the blocked parts' normalised occluder distances), or from P and N
// with its own loop over the parts (fss_part_visibility) where it needs more than the
// accumulator holds. The fuzzy technique compiles only the features the loaded system names,
// and the baked table's axes follow this registry's order. A feature needs no AOV to render;
// `fss fis fit` does (it reads visibility and distance from the GPU's AOVs only).
#include "fss/features.h"

#include <fmt/format.h>

namespace fss {

namespace {
// What smooth_visibility's body calls (Feature::helpers).
constexpr std::string_view kSmoothVisibilityHelpers =
R"(// Part i's blocker search and filter over its own penumbra (smooth_visibility, below), from
// its lookup (fss_part_lookup), search disk (fss_search_radius) and turned tap pattern: its
// filtered visibility, and in nd its blocker's normalised distance where that is below 1.
// The filters' taps compare the nearest texel (one fetch) where the filter's half-width
// is at least kNearestFrom texels, and take the 2x2 bilinear comparison (a gather: four) where
// it is narrower, near a contact, where the taps would otherwise crowd onto a few texels
// and step. The fetches are what the filter costs on llvmpipe: with nearest taps the main
// pass took 15-25% less on the mesh suite and the analytic scenes (paired), receiver
// penumbra RMSE within +0.0004 (docs/fuzzy-system.md, "Nearest-texel filter taps").
const float kNearestFrom = 2.0;

// Each part turns the pattern by the golden angle more than the one before, so that the parts'
// tap errors do not add up in one direction; `angle` is the pixel's own turn.
mat2 fss_part_rotation(float angle, int i) {
  float a = angle + 2.3999632 * float(i);
  return mat2(cos(a), sin(a), -sin(a), cos(a));
}

// The search's first round: the first kFirst points of the best-candidate sequence
// cover the disk evenly, and where none of them meets a blocker the rest are not
// taken. Most part searches find nothing: outside the part's penumbra, on the lit
// side of the objects. A blocker that they all miss covers little of the search
// disk, and less of the filter disk inside it, so the part's filtered visibility
// would have been close to 1. On the analytic scenes the main pass became up to
// 1.8x faster, receiver penumbra RMSE within +0.0006 (docs/fuzzy-system.md, "The
// search in two rounds"). It only asks whether any of its taps meets a blocker (the
// nearest texel, one fetch and one compare a tap): what finds a blocker is where the
// taps lie over the disk, not a texel more beside each (receiver penumbra RMSE
// within 0.0001 against 2x2 taps on the meshes and the analytic scenes). Its taps are
// the search's first kFirst (fss_smooth_part): the window depth of the nearest blocker
// among them (the largest; -1 where none blocks) is what the search goes on from. A tap
// past the map's edge blocks nothing, as in the search (fss_nearest_blocks).
float fss_first_round(int i, vec2 uv, float ref, vec2 dzduv, float search, vec2 sc, mat2 rot,
                      vec2 size, int kFirst) {
  float dmax = -1.0;
  for (int k = 0; k < kFirst; ++k) {
    vec2 o = (sc + rot * fss_poisson[k] * search) / size;
    float d;
    if (fss_nearest_blocks(i, uv + o, ref + dot(dzduv, o), d)) dmax = max(dmax, d);
  }
  return dmax;
}

float fss_smooth_part(int i, vec2 uv, float ref, float zr, vec2 dzduv, float search, vec2 sc,
                      mat2 rot, vec2 size, float cap, float angle, int kFirst, int kSearch,
                      int kFilter, float first_d, out float nd) {
  FssPart part = fss_parts[i];
  float s = part.color.w;
  bool persp = part.origin.w == 1.0;
  // A rectangular sub-light (a Rect light's cell, PartGpu::cell): the filter covers the
  // rectangle itself (below). The search stays the disk of the sub-light's width: reaching
  // the rectangle's corners found more blockers nearer the receiver and raised the error
  // (docs/fuzzy-system.md, "The sub-light's shape").
  bool cell = persp && part.cell != vec4(0.0);
  float v = 1.0;
  nd = 0.0;
  float zb = 0.0;  // the relevant blocker nearest the receiver (largest linear depth)
  bool found = false;
  // Of the blockers the search meets, only those that can hide some point of the
  // sub-light count: a blocker at linear depth z found at offset o of the map hides the
  // light offset o / K(z) from this point, K(z) = (zr - z) / (z zr texel) texels per
  // world unit, so it is relevant only if that offset lies within the sub-light (its
  // cell, or the disk of its width), give or take a texel and a half of bilinear reach.
  // A box's wall beside its shadow is seen in the map next to the top face that casts
  // the penumbra there, and the nearest blocker of all was the wall's foot: too small a
  // penumbra (docs/fuzzy-system.md, "Relevant blockers"; 4 parts: analytic_box_contact
  // 0.0336 -> 0.0284, analytic_overlap 0.0365 -> 0.0278). Where none is relevant the
  // nearest of all stands. Only with fewer than 8 parts, whose sub-lights are wide: with
  // 16 the errors moved by -0.0010 (overlap) to +0.0002 and the main pass took 1.1-1.45x
  // as long on llvmpipe (paired runs), so there the nearest blocker of all is kept. The
  // choice is made at compile time (FSS_PART_COUNT, renderer.cpp), since on llvmpipe a
  // branch on the uniform part count costs both sides. Either search stops after the first
  // round's taps where none of them found a blocker in the map (the first loop's test
  // also counted the edge texels that taps past the map's edge read).
#if FSS_PART_COUNT < 8
  bool any_blocker = false;
  // Per part, so that a tap costs a 2x2 product and no division: the cell's axes
  // inverted (texels of light offset per texel of map offset, before K), the bilinear
  // reach in the cell's units, and K as an affine function of the blocker's window
  // depth d. K(z) = (zr - z) / (z zr texel) = (1/z - 1/zr) / texel for a perspective
  // part, and 1/z is affine in d (1/z = 1/n - d (f - n) / (n f)); for a parallel part z
  // itself is (z = n + d (f - n), K = (zr - z) / texel). So K = ka - kb d, and the
  // nearest blocker is the largest d, turned into a linear depth once after the loop
  // (converting every tap's cost, with the division in K, two divisions and the part's
  // near and far loaded again a tap).
  mat2 inv_axes = cell ? inverse(mat2(part.cell.xy, part.cell.zw)) : mat2(1.0);
  vec2 creach = cell ? 1.5 / vec2(length(part.cell.xy), length(part.cell.zw)) : vec2(1.5);
  float pn = part.params.x, pf = part.params.y;
  float ka = persp ? (1.0 / pn - 1.0 / zr) / part.params.z : (zr - pn) / part.params.z;
  float kb = persp ? (pf - pn) / (pn * pf * part.params.z) : (pf - pn) / part.params.z;
  float d_rel = 0.0, d_all = 0.0;  // window depths: the nearest relevant blocker's, any's
  for (int k = 0; k < kSearch; ++k) {
    if (k == kFirst && !any_blocker) break;
    vec2 ot = sc + rot * fss_poisson[k] * search;  // the tap's offset, texels
    vec2 o = ot / size;
    // The nearest texel, as in the first round: 2x2 gathers found the same blockers
    // (receiver penumbra RMSE within 0.0004 on the analytic scenes and the meshes) at
    // four fetches a tap (main pass 13-15% more, 4 parts).
    float m;  // its window depth
    if (fss_nearest_blocks(i, uv + o, ref + dot(dzduv, o), m)) {
      any_blocker = true;
      d_all = max(d_all, m);
      float kz = ka - kb * m;  // K at the blocker's depth
      // The light offset it hides, in the cell's axes (within 1 inside the cell), or
      // against the disk of the sub-light's width; give or take the bilinear reach.
      vec2 oc = ot - kz * part.cell_offset.xy;  // from where the cell's centre hides
      bool relevant = cell ? all(lessThanEqual(abs(inv_axes * oc), vec2(kz) + creach))
                           : length(oc) <= 0.5 * s * kz + 1.5;
      if (relevant) {
        d_rel = max(d_rel, m);
        found = true;
      }
    }
  }
  if (!found && any_blocker) {
    d_rel = d_all;
    found = true;
  }
  if (found) zb = fss_linear_depth(i, d_rel);
#else
  // Nearest-texel taps, as with fewer parts: 16 parts, main pass 13-15% cheaper on the
  // analytic scenes, 7-10% on the meshes, receiver penumbra RMSE within 0.0002. It goes on
  // from the first round (fss_first_round), whose taps were its first kFirst and whose nearest
  // blocker is first_d: the largest linear depth is that of the largest window depth, the
  // linear depth rising with it.
  found = first_d >= 0.0;
  if (found) zb = fss_linear_depth(i, first_d);
  for (int k = kFirst; k < kSearch; ++k) {
    vec2 o = (sc + rot * fss_poisson[k] * search) / size;
    found = fss_blocker_nearest(i, uv + o, ref + dot(dzduv, o), zb) || found;
  }
#endif
  if (found) {
    nd = fss_normalised_distance(i, zb, zr);
    // The filter's taps are ac + g.x au + g.y av, g from a sequence over [-1, 1]^2 (a cell) or
    // the unit disk. A loop for each sequence and comparison: a tap that chose its sequence
    // itself would pay for both on llvmpipe (4 parts: main pass a few ms dearer), an unused loop
    // only one pass.
    vec2 ac, au, av;
    bool fine;
    if (cell) {
      // The rectangle the sub-light's shadow of a blocker point spreads over on the
      // receiver: a light offset d moves the lookup by d (zr - zb) / zb at the receiver
      // (similar triangles), in texels at the receiver's depth. Its taps are a rank-1
      // lattice over the rectangle (Roberts's R2 sequence), each part's shifted on the
      // torus by its own offset (Cranley-Patterson rotation; a shift along the lattice
      // itself would give the parts nearly the same taps), and with 8 parts or more by a
      // per-pixel one as well, where the disk's taps turn: turning would turn the
      // rectangle. With fewer parts (more taps each) the per-pixel shift added more error
      // than it took away (analytic_sphere_small_light, 4 parts: 0.0111 -> 0.0129).
      float k = (zr - zb) / zb / (part.params.z * zr);
      k = min(k, cap / max(0.5 * s, 1e-9));  // the disk's cap on its radius
      au = part.cell.xy * k / size;
      av = part.cell.zw * k / size;
      ac = part.cell_offset.xy * k / size;  // the cell's centre (jittered parts)
      fine = k * min(length(part.cell.xy), length(part.cell.zw)) < kNearestFrom;
    } else {
      // The disk of the sub-light's penumbra, w_i = s (d_r - d_b) / d_b (PCSS), with the
      // search's Poisson taps turned as its were.
      float wp = persp ? (zr - zb) / zb * s : (zr - zb) * s;
      float radius = clamp(persp ? 0.5 * wp / (part.params.z * zr) : 0.5 * wp / part.params.z, 0.0, cap);
      ac = part.cell_offset.xy * (radius / max(0.5 * s, 1e-9)) / size;
      au = rot[0] * radius / size;
      av = rot[1] * radius / size;
      fine = radius < kNearestFrom;
    }
    vec2 shift = float(i) * vec2(0.41421356, 0.61803399);
#if FSS_PART_COUNT >= 8
    shift += vec2(angle * 0.15915494, fss_ign(FSS_NOISE_COORD + vec2(5.588238)));
#endif
    float lit = 0.0;
    // Bilinear taps where the footprint is narrow in texels, the nearest texel's where it
    // is wide: see kNearestFrom.
    for (int t = 0; cell && fine && t < kFilter; ++t) {
      vec2 g = 2.0 * fract(shift + (float(t) + 0.5) * vec2(0.7548776662, 0.5698402910)) - 1.0;
      vec2 o = ac + g.x * au + g.y * av;
      lit += fss_compare_lit(i, uv + o, ref + dot(dzduv, o));
    }
    for (int t = 0; cell && !fine && t < kFilter; ++t) {
      vec2 g = 2.0 * fract(shift + (float(t) + 0.5) * vec2(0.7548776662, 0.5698402910)) - 1.0;
      vec2 o = ac + g.x * au + g.y * av;
      lit += fss_compare_nearest(i, uv + o, ref + dot(dzduv, o));
    }
    for (int t = 0; !cell && fine && t < kFilter; ++t) {
      vec2 o = ac + fss_poisson[t].x * au + fss_poisson[t].y * av;
      lit += fss_compare_lit(i, uv + o, ref + dot(dzduv, o));
    }
    for (int t = 0; !cell && !fine && t < kFilter; ++t) {
      vec2 o = ac + fss_poisson[t].x * au + fss_poisson[t].y * av;
      lit += fss_compare_nearest(i, uv + o, ref + dot(dzduv, o));
    }
    v = lit / float(kFilter);
  }
  return v;
}
)";
}  // namespace

const std::vector<Feature>& features() {
  static const std::vector<Feature> registry = {
      {"visibility",
       "m / n, the share of the light's parts the point sees (paper, cases a and b)",
       // fss_accum_end's own division, so that a point seeing every part gets exactly 1.
       "float v, d; fss_accum_end(a, v, d); return v;"},
      {"distance",
       "(d_receiver - d_blocker) / d_receiver averaged over the blocked parts; 1 where none is "
       "blocked (paper: dist)",
       "float v, d; fss_accum_end(a, v, d); return d;"},
      {"distance_spread",
       "largest minus smallest normalised occluder distance among the blocked parts; 0 where "
       "fewer than two parts are blocked (occluders at one depth, or several)",
       "return a.blocked_sum > 0.0 ? clamp(a.dist_max - a.dist_min, 0.0, 1.0) : 0.0;"},
      {"smooth_visibility",
       "each part's visibility filtered over that part's own penumbra on the receiver (PCSS "
       "per sub-light), averaged over the parts; 1 where every tap of every part sees the light",
       // Between two parts' shadow edges m / n is constant; what varies there is where the point
       // lies inside each part's penumbra. Part i stands for a sub-light of width
       // s_i = L / sqrt(n) (parts SSBO color.w). For a locally flat occluder, shifting the
       // lookup in map i is the same as moving the light sample inside that sub-light, so
       // filtering map i over the penumbra the sub-light casts on the receiver and averaging
       // over the parts tiles the convolution with the whole light (the filter widths of
       // multi-view soft shadows; Mehta et al. 2012, "Axis-aligned filtering for interactive
       // sampled soft shadows", derive the same similar-triangle widths). Per part, PCSS
       // (Fernando 2005): a blocker search over the sub-light's cone through the near plane,
       // (s_i / 2) (d_r - d_near) / d_near, then PCF over w_i = s_i (d_r - d_b,i) / d_b,i, d_b,i
       // the blocker nearest the receiver among the search taps (the mean of all blockers takes
       // in a wall's upper texels next to its foot and blurs the contact). Poisson taps
       // (regular 2x2 offsets band): 128 / n per part, at least 16 and at most the 64 of the
       // table, so that few parts still take enough samples of their wide penumbrae (4 parts,
       // 32 taps: receiver penumbra RMSE 0.021 -> 0.011 on analytic_sphere_small_light); with
       // fewer than 8 parts at most 20 of them search and 1.5 times as many filter (below).
       // Rotated per pixel by interleaved gradient noise (Jimenez 2014) and per part by the
       // golden angle, so the parts' tap errors do not line up. Every tap lit gives exactly 1
       // for that part, none exactly 0, and the weighted mean keeps both ends.
       R"(// From the uniform part count, not FSS_PART_COUNT: loop bounds known at compile time
  // get the loops unrolled, and an unrolled filter inside `if (found)` costs every lane on
  // llvmpipe, where a loop is left once its lanes are done (16 parts: main pass 1.4x as long).
  const int kTaps = clamp(128 / max(fss_part_count, 1), 16, 64);
  // The search's first round (below): 8 taps, 4 with 8 parts or more, whose sub-lights and
  // search disks are narrow enough that 4 well-spread taps find what 8 find (16 parts: main
  // pass 10-30% cheaper on the analytic scenes, receiver penumbra RMSE +0.0000 to +0.0003;
  // 2 taps raised it by up to 0.008; docs/fuzzy-system.md, "The search in two rounds"; with 4
  // parts 4 taps raised the meshes' receivers by up to 0.009, elephant 0.0226 -> 0.0311).
  // With fewer than 8 parts, whose wide sub-lights each took 32 search taps and 32 filter
  // taps, the search is what costs: the filter runs only where a blocker was found. A search
  // of 20 taps and a filter of 48 made the 4-part main pass 10-15% cheaper on the analytic
  // scenes (docs/fuzzy-system.md, "Taps with few parts").
  const int kFirst = min(FSS_PART_COUNT >= 8 ? 4 : 8, kTaps);
#if FSS_PART_COUNT < 8
  const int kSearch = min(kTaps, 20);
  const int kFilter = min(kTaps + kTaps / 2, 64);
#else
  const int kSearch = kTaps;
  const int kFilter = kTaps;
#endif
  vec2 size = vec2(textureSize(fss_shadow_maps, 0).xy);
  float cap = fss_max_kernel_fraction * size.x;  // widest kernel in texels, as pcss
  float angle = 6.2831853 * fss_ign(FSS_NOISE_COORD);
  float seen = 0.0, total = 0.0;
  // The AOVs where the accumulator is not run (Feature::sets_aov): the blocked share of each
  // part weighs its blocker's normalised distance (fss_normalised_distance), as the
  // accumulator weighs its one lookup's.
  float blocked = 0.0, dist_sum = 0.0;
  // Two loops over each 32 parts. llvmpipe runs the code of an `if` over every lane of a SIMD
  // block whatever its mask, and one pass of every loop: with the search's later taps and the
  // filters inside the part loop, every part of every pixel paid a masked pass of each (five
  // loops and the filters' set-up), though most parts are settled by the first round. So the
  // first loop settles what it can (the tangent plane, the samples' masks, the map's edge, the
  // depth bounds, the first round) and notes the parts whose first round met a blocker; the
  // second takes only those, one a pass, as many passes as the block's busiest lane has
  // (docs/rendering.md, "Only the parts a first round found a blocker for pay for it"). The
  // answers are the same taps' as in one loop. With fewer than 8 parts the lanes of a block
  // keep most parts busy, so the second loop would only add its recomputed lookups: there the
  // search and filter run inside the first.
  for (int base = 0; base < fss_part_count; base += 32) {
    int end = min(base + 32, fss_part_count);
    uint pending = 0u;  // bit i - base: part i's search and filter are still to run
#if FSS_PART_COUNT >= 8
    float first_d[32];  // a pending part's first-round blocker (fss_first_round)
#endif
    for (int i = base; i < end; ++i) {
      float w = fss_parts[i].forward.w;
      float v = 1.0;
      float nd = 0.0;  // the normalised distance of the part's blocker, where v < 1
      // Exactly blocked behind the point's tangent plane (fss_part_behind), without the search
      // and filter: there every search tap meets the object's near side, and the filter ran to
      // find about the same 0 (less where it reached lit texels past the silhouette). Its
      // blocker is the point's own surface: distance 0.
      bool settled = fss_part_behind(i, P, N);
      if (settled) v = 0.0;
#ifdef FSS_PART_SKIP
      // Settled by the four half-resolution samples around this pixel (visibility.glsl,
      // fss_skip_lit): exactly lit or exactly blocked at all four, two pixels apart, while the
      // part's search and filter footprints span tens of pixels of the receiver. The lookups
      // a part costs in a penumbra pixel (up to 32 fetches) are taken only for the parts whose
      // penumbra the pixel may lie in (docs/rendering.md, "Two draws, and the parts the
      // samples settle").
      else if (i < 32 && ((fss_skip_lit >> uint(i)) & 1u) != 0u) {
        settled = true;
      } else if (i < 32 && ((fss_skip_blocked >> uint(i)) & 1u) != 0u) {
        settled = true;
        v = 0.0;
        nd = fss_skip_distance;
      }
#endif
      if (!settled) {
        vec2 uv, dzduv;
        float ref, zr;
        if (fss_part_lookup(i, P, N, size, uv, ref, zr, dzduv)) {
          vec2 sc;  // the search disk's centre, texels off uv (fss_search_radius)
          float search = fss_search_radius(i, zr, cap, sc);
          // Min-max early outs (depth_bounds.comp): if the whole search footprint (taps plus
          // their bilinear reach) lies in front of the bound, no tap can find a blocker and the
          // part is exactly visible; if it lies wholly behind, every search tap blocks and, since
          // the filter radius never exceeds the search radius (d_b >= d_near), so does every
          // filter tap: exactly 0. Either answer is the one the taps would give, at 4 fetches.
          float reach = search + 1.5;
          // Compiled in only where the technique asked for the pyramid (FSS_DEPTH_BOUNDS,
          // techniques/fuzzy.cpp): behind a uniform its four fetches a part ran on llvmpipe even
          // with the pyramid off (main pass 3-10% cheaper without them on the analytic scenes).
#ifdef FSS_DEPTH_BOUNDS
          vec2 bounds = fss_depth_bounds_at(i, uv + sc / size, reach);
#else
          vec2 bounds = vec2(-1.0, 2.0);
#endif
          float slack = length(dzduv) * reach / size.x;
          vec2 px = uv * size + sc;
          bool inside = all(greaterThanEqual(px - reach, vec2(0.0))) && all(lessThanEqual(px + reach, size));
          // Every tap off the map (the whole footprint beyond one of its edges): no caster
          // there, the search finds nothing, exactly 1, as the taps would say. The part frusta
          // are fitted to the casters, so much of the shadow region lies off most parts' maps.
          bool off_map = any(lessThan(px + reach, vec2(0.0))) || any(greaterThan(px - reach, size));
          if (off_map || bounds.x >= ref + slack) {
            v = 1.0;
          } else if (inside && bounds.y < ref - slack) {
            v = 0.0;
            nd = fss_normalised_distance(i, fss_linear_depth(i, bounds.y), zr);
          } else {
            mat2 rot = fss_part_rotation(angle, i);
#if FSS_PART_COUNT >= 8
            first_d[i - base] = fss_first_round(i, uv, ref, dzduv, search, sc, rot, size, kFirst);
            if (first_d[i - base] >= 0.0) pending |= 1u << uint(i - base);
#else
            // With fewer parts the block's lanes keep most of them busy: taken at once (a second
            // loop made the 4-part main pass a few ms dearer, its lookups recomputed). Their
            // search is its own first round: it stops after kFirst taps where none met a
            // blocker in the map, and then the part is lit, as a first round that found none
            // made it; one that found only the edge texels past the map also ended lit. Until
            // 2026-12-25 a first round ran before it all the same, and a part it found a blocker
            // for took its kFirst taps twice (main pass 3-5 ms shorter without, 4 parts, bench
            // meshes, paired; the pictures the same to the byte).
            v = fss_smooth_part(i, uv, ref, zr, dzduv, search, sc, rot, size, cap, angle, kFirst,
                                kSearch, kFilter, -1.0, nd);
#endif
          }
        }
      }
      if (((pending >> uint(i - base)) & 1u) == 0u) {
#ifdef FSS_PART_MASKS
        if (!settled && i < 32 && v == 1.0) fss_parts_lit |= 1u << uint(i);
        if (!settled && i < 32 && v == 0.0) fss_parts_blocked |= 1u << uint(i);
#endif
        seen += w * v;
        total += w;
        blocked += w * (1.0 - v);
        dist_sum += w * (1.0 - v) * nd;
      }
    }
    // The parts whose first round met a blocker: the search from its first tap, then the
    // filter over the part's own penumbra.
#if FSS_PART_COUNT >= 8
    while (pending != 0u) {
      int i = base + findLSB(pending);
      pending &= pending - 1u;
      float w = fss_parts[i].forward.w;
      vec2 uv, dzduv, sc;
      float ref, zr, nd;
      fss_part_lookup(i, P, N, size, uv, ref, zr, dzduv);
      float search = fss_search_radius(i, zr, cap, sc);
      float v = fss_smooth_part(i, uv, ref, zr, dzduv, search, sc, fss_part_rotation(angle, i),
                                size, cap, angle, kFirst, kSearch, kFilter, first_d[i - base], nd);
#ifdef FSS_PART_MASKS
      if (i < 32 && v == 1.0) fss_parts_lit |= 1u << uint(i);
      if (i < 32 && v == 0.0) fss_parts_blocked |= 1u << uint(i);
#endif
      seen += w * v;
      total += w;
      blocked += w * (1.0 - v);
      dist_sum += w * (1.0 - v) * nd;
    }
#endif
  }
  float sv = total > 0.0 ? seen / total : 1.0;
  fss_feature_aov_visibility = sv;
  fss_feature_aov_distance = blocked > 0.0 ? dist_sum / blocked : 1.0;
  return sv;)",
       true, 2 * 64,  // search and filter, at most 64 taps each
       /*accumulator=*/false, /*sets_aov=*/true, kSmoothVisibilityHelpers},
  };
  return registry;
}

std::optional<std::size_t> find_feature(std::string_view name) {
  const auto& all = features();
  for (std::size_t i = 0; i < all.size(); ++i)
    if (all[i].name == name) return i;
  return std::nullopt;
}

std::string feature_names() {
  std::string out;
  for (const auto& f : features()) out += (out.empty() ? "" : ", ") + std::string(f.name);
  return out;
}

std::string features_glsl(const std::vector<std::size_t>& used, const std::vector<bool>& computed) {
  static const char* kVec[] = {"float", "float", "vec2", "vec3", "vec4"};
  const auto& all = features();
  std::string out = fmt::format(
      "// Generated from src/fuzzy/features.cpp for the loaded fuzzy system's inputs.\n"
      "#define FSS_FUZZY_DIMENSIONS {}\n#define FSS_FUZZY_VEC {}\n"
      "// Set by a feature with sets_aov (its own lookups' m / n and distance).\n"
      "float fss_feature_aov_visibility = 1.0, fss_feature_aov_distance = 1.0;\n",
      used.size(), used.size() < 5 ? kVec[used.size()] : "float");
  std::string call;
  for (std::size_t j = 0; j < used.size(); ++j) {
    const std::size_t k = used[j];
    const bool compute = computed.empty() || computed.at(j);
    if (compute && !all.at(k).helpers.empty()) out += fmt::format("{}\n", all.at(k).helpers);
    out += fmt::format("float fss_feature_{}(vec3 P, vec3 N, FssAccum a) {{ {} }}\n",
                       all.at(k).name,
                       compute ? all.at(k).glsl
                               : std::string_view("return 1.0; /* no rule reads it */"));
    call += fmt::format("{}fss_feature_{}(P, N, a)", call.empty() ? "" : ", ", all.at(k).name);
  }
  out += fmt::format(
      "FSS_FUZZY_VEC fss_fuzzy_features(vec3 P, vec3 N, FssAccum a) {{ return FSS_FUZZY_VEC({}); }}\n",
      call);
  return out;
}

}  // namespace fss
