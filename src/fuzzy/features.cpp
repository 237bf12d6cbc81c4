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
  // The filters' taps compare the nearest texel (one fetch) where the filter's half-width
  // is at least this many texels, and take the 2x2 bilinear comparison (a gather: four) where
  // it is narrower, near a contact, where the taps would otherwise crowd onto a few texels
  // and step. The fetches are what the filter costs on llvmpipe: with nearest taps the main
  // pass took 15-25% less on the mesh suite and the analytic scenes (paired), receiver
  // penumbra RMSE within +0.0004 (docs/fuzzy-system.md, "Nearest-texel filter taps").
  const float kNearestFrom = 2.0;
  vec2 size = vec2(textureSize(fss_shadow_maps, 0).xy);
  float cap = fss_max_kernel_fraction * size.x;  // widest kernel in texels, as pcss
  float angle = 6.2831853 * fss_ign(FSS_NOISE_COORD);
  float seen = 0.0, total = 0.0;
  // The AOVs where the accumulator is not run (Feature::sets_aov): the blocked share of each
  // part weighs its blocker's normalised distance (fss_normalised_distance), as the
  // accumulator weighs its one lookup's.
  float blocked = 0.0, dist_sum = 0.0;
  for (int i = 0; i < fss_part_count; ++i) {
    FssPart part = fss_parts[i];
    // Each part turns the pattern by the golden angle more, so the parts' tap errors do not
    // add up in one direction.
    float a_i = angle + 2.3999632 * float(i);
    mat2 rot = mat2(cos(a_i), sin(a_i), -sin(a_i), cos(a_i));
    bool persp = part.origin.w == 1.0;
    float s = part.color.w;
    float w = part.forward.w;
    // Exactly blocked behind the point's tangent plane (fss_part_behind), without the search
    // and filter: there every search tap meets the object's near side, and the filter ran to
    // find about the same 0 (less where it reached lit texels past the silhouette).
    if (fss_part_behind(i, P, N)) {
      total += w;
      blocked += w;  // its blocker is the point's own surface: distance 0
      continue;
    }
#ifdef FSS_PART_SKIP
    // Settled by the four half-resolution samples around this pixel (visibility.glsl,
    // fss_skip_lit): exactly lit or exactly blocked at all four, two pixels apart, while the
    // part's search and filter footprints span tens of pixels of the receiver. The lookups a
    // part costs in a penumbra pixel (up to 32 fetches) are taken only for the parts whose
    // penumbra the pixel may lie in (docs/rendering.md, "Two draws, and the parts the samples
    // settle").
    if (i < 32 && ((fss_skip_lit >> uint(i)) & 1u) != 0u) {
      seen += w;
      total += w;
      continue;
    }
    if (i < 32 && ((fss_skip_blocked >> uint(i)) & 1u) != 0u) {
      total += w;
      blocked += w;
      dist_sum += w * fss_skip_distance;
      continue;
    }
#endif
    vec2 uv;
    float ref, zr, v = 1.0;
    float nd = 0.0;  // the normalised distance of the part's blocker, where v < 1
    bool projected = fss_project(i, P, N, uv, ref, zr);
    // Receiver-plane depth bias (Schuler 2006, "Multiple shadow maps for soft shadows",
    // ShaderX5; Isidoro 2006, GDC "Shadow mapping: GPU-based tips and techniques"): each tap
    // compares against the receiver plane's depth at that tap instead of the kernel centre's
    // (a wide kernel on a surface tilted towards the light would otherwise shadow its own lit
    // side). The gradient comes from the point's own plane (fss_depth_gradient), not from
    // screen derivatives, which mix two surfaces wherever a 2x2 pixel quad straddles an edge
    // (the contact line of an object standing on the ground darkened by up to 0.4 with them).
    // The bilinear footprint's half-texel reach along the gradient is taken off as well
    // (Isidoro's texel-footprint bias).
#ifdef FSS_SURFACE_OFF_MAPS
    // The receivers are in no map (only the objects cast), so a receiver point cannot shadow
    // itself and needs no plane bias. Its taps compare with its own depth: a tap stands for a
    // ray from a shifted light sample to P itself, and what blocks that ray lies in front of P,
    // not of the plane's depth beside it. With the bias on the ground the penumbra leaned
    // towards the plane's far side (4 parts: analytic_box_contact 0.0280 -> 0.0195,
    // analytic_overlap 0.0277 -> 0.0226; docs/fuzzy-system.md, "No plane bias on the
    // receiver").
    vec2 dzduv = vec2(0.0);
#else
    vec2 dzduv = projected ? fss_depth_gradient(i, P, N, uv, ref) : vec2(0.0);
#endif
    ref -= dot(abs(dzduv), 1.0 / size);
    if (projected) {
      float n = part.params.x;
      // A rectangular sub-light (a Rect light's cell, PartGpu::cell): the filter covers the
      // rectangle itself (below). The search stays the disk of the sub-light's width: reaching
      // the rectangle's corners found more blockers nearer the receiver and raised the error
      // (docs/fuzzy-system.md, "The sub-light's shape").
      bool cell = persp && part.cell != vec4(0.0);
      float search = persp ? 0.5 * s * (zr - n) / zr / (part.params.z * n)
                           : 0.5 * s * (zr - n) / part.params.z;
      search = clamp(search, 1.0, cap);
      // A jittered part lies off its cell's centre (PartGpu::cell_offset, c): the sub-light
      // is the cell, so both disks are centred where the cell's centre looks the point up, c
      // times the disk's texels per unit of light offset (radius / (s / 2)). Zero on a grid.
      vec2 sc = part.cell_offset.xy * (search / max(0.5 * s, 1e-9));  // texels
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
      // Every tap off the map (the whole footprint beyond one of its edges): no caster there,
      // the search finds nothing, exactly 1, as the taps would say. The part frusta are fitted
      // to the casters, so much of the shadow region lies off most parts' maps; on llvmpipe
      // a SIMD block whose lanes are all settled leaves the tap loops after one pass (4
      // parts: main pass about 5-10% cheaper on the analytic scenes, paired runs).
      bool off_map = any(lessThan(px + reach, vec2(0.0))) || any(greaterThan(px - reach, size));
      if (off_map || bounds.x >= ref + slack) {
        v = 1.0;
      } else if (inside && bounds.y < ref - slack) {
        v = 0.0;
        nd = fss_normalised_distance(i, fss_linear_depth(i, bounds.y), zr);
      } else {
        float zb = 0.0;  // the relevant blocker nearest the receiver (largest linear depth)
        bool found = false;
        // The search in two rounds: the first kFirst points of the best-candidate sequence cover
        // the disk evenly, and where none of them meets a blocker the rest are not taken.
        // Most part searches find nothing: outside the part's penumbra, on the lit side of the
        // objects. A blocker that they all miss covers little of the search disk, and less of the
        // filter disk inside it, so the part's filtered visibility would have been close to 1.
        // On the analytic scenes the main pass became up to 1.8x faster, receiver penumbra
        // RMSE within +0.0006 (docs/fuzzy-system.md, "The search in two rounds"). With 8
        // parts or more in two loops, not one with `found || k < kFirst` in its condition: the
        // same answers, but that one was about 5% slower on llvmpipe
        // (analytic_sphere_small_light 16 parts 112 and 119 against 105 and 111 ms, paired).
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
        // as long on llvmpipe (paired runs), so there the nearest blocker of all is kept, by
        // the plain search in two loops. The choice is made at compile time (FSS_PART_COUNT,
        // renderer.cpp), since on llvmpipe a branch on the uniform part count costs both sides.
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
        vec2 reach = cell ? 1.5 / vec2(length(part.cell.xy), length(part.cell.zw)) : vec2(1.5);
        float pn = part.params.x, pf = part.params.y;
        float ka = persp ? (1.0 / pn - 1.0 / zr) / part.params.z : (zr - pn) / part.params.z;
        float kb = persp ? (pf - pn) / (pn * pf * part.params.z) : (pf - pn) / part.params.z;
        // The first round only asks whether any of its taps meets a blocker (the nearest
        // texel, one fetch and one compare a tap), and the search with its relevance test
        // runs, from the first tap again, only where one did: on llvmpipe the code inside an
        // `if` costs every lane of the SIMD block whatever its mask, so the relevance test was
        // paid by every tap of every part's first round, while a loop whose lanes are all done
        // is left. The nearest texel of each tap instead of its 2x2 found the same blockers
        // (receiver penumbra RMSE within 0.0001 on the meshes and the analytic scenes): what
        // finds a blocker is where the taps lie over the disk, not a texel more beside each.
        // Main pass 5-10% cheaper (analytic scenes, 4 parts, paired). A tap past the map's
        // edge reads the edge texel, which may detect a caster there; the search then leaves it
        // out as out of bounds.
        bool detected = false;
        for (int k = 0; k < kFirst; ++k) {
          vec2 o = (sc + rot * fss_poisson[k] * search) / size;
          float d = textureLod(fss_shadow_maps, vec3(uv + o, float(i)), 0.0).r;  // nearest
          detected = detected || d < ref + dot(dzduv, o);
        }
        float d_rel = 0.0, d_all = 0.0;  // window depths: the nearest relevant blocker's, any's
        for (int k = 0; detected && k < kSearch; ++k) {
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
            bool relevant = cell ? all(lessThanEqual(abs(inv_axes * oc), vec2(kz) + reach))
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
        // analytic scenes, 7-10% on the meshes, receiver penumbra RMSE within 0.0002.
        for (int k = 0; k < kFirst; ++k) {
          vec2 o = (sc + rot * fss_poisson[k] * search) / size;
          found = fss_blocker_nearest(i, uv + o, ref + dot(dzduv, o), zb) || found;
        }
        for (int k = kFirst; found && k < kSearch; ++k) {
          vec2 o = (sc + rot * fss_poisson[k] * search) / size;
          found = fss_blocker_nearest(i, uv + o, ref + dot(dzduv, o), zb) || found;
        }
#endif
        if (found) nd = fss_normalised_distance(i, zb, zr);
        if (found && cell) {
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
          vec2 au = part.cell.xy * k / size, av = part.cell.zw * k / size;
          vec2 ac = part.cell_offset.xy * k / size;  // the cell's centre (jittered parts)
          vec2 shift = float(i) * vec2(0.41421356, 0.61803399);
#if FSS_PART_COUNT >= 8
          shift += vec2(angle * 0.15915494, fss_ign(FSS_NOISE_COORD + vec2(5.588238)));
#endif
          float lit = 0.0;
          // Bilinear taps where the rectangle is narrow in texels, the nearest texel's where
          // it is wide (below), each in a loop of its own: see kNearestFrom.
          bool fine = k * min(length(part.cell.xy), length(part.cell.zw)) < kNearestFrom;
          for (int t = 0; fine && t < kFilter; ++t) {
            vec2 q = 2.0 * fract(shift + (float(t) + 0.5) * vec2(0.7548776662, 0.5698402910)) - 1.0;
            vec2 o = ac + q.x * au + q.y * av;
            lit += fss_compare_lit(i, uv + o, ref + dot(dzduv, o));
          }
          for (int t = 0; !fine && t < kFilter; ++t) {
            vec2 q = 2.0 * fract(shift + (float(t) + 0.5) * vec2(0.7548776662, 0.5698402910)) - 1.0;
            vec2 o = ac + q.x * au + q.y * av;
            lit += fss_compare_nearest(i, uv + o, ref + dot(dzduv, o));
          }
          v = lit / float(kFilter);
        } else if (found) {
          float wp = persp ? (zr - zb) / zb * s : (zr - zb) * s;
          float radius = clamp(persp ? 0.5 * wp / (part.params.z * zr) : 0.5 * wp / part.params.z, 0.0, cap);
          float lit = 0.0;
          vec2 cc = part.cell_offset.xy * (radius / max(0.5 * s, 1e-9));  // texels
          bool fine = radius < kNearestFrom;
          for (int k = 0; fine && k < kFilter; ++k) {
            vec2 o = (cc + rot * fss_poisson[k] * radius) / size;
            lit += fss_compare_lit(i, uv + o, ref + dot(dzduv, o));
          }
          for (int k = 0; !fine && k < kFilter; ++k) {
            vec2 o = (cc + rot * fss_poisson[k] * radius) / size;
            lit += fss_compare_nearest(i, uv + o, ref + dot(dzduv, o));
          }
          v = lit / float(kFilter);
        }
      }
    }
#ifdef FSS_PART_MASKS
    if (i < 32 && v == 1.0) fss_parts_lit |= 1u << uint(i);
    if (i < 32 && v == 0.0) fss_parts_blocked |= 1u << uint(i);
#endif
    seen += w * v;
    total += w;
    blocked += w * (1.0 - v);
    dist_sum += w * (1.0 - v) * nd;
  }
  float sv = total > 0.0 ? seen / total : 1.0;
  fss_feature_aov_visibility = sv;
  fss_feature_aov_distance = blocked > 0.0 ? dist_sum / blocked : 1.0;
  return sv;)",
       true, 2 * 64,  // search and filter, at most 64 taps each
       /*accumulator=*/false, /*sets_aov=*/true},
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
