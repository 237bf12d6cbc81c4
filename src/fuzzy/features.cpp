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

std::string features_glsl(const std::vector<std::size_t>& used) {
  static const char* kVec[] = {"float", "float", "vec2", "vec3", "vec4"};
  const auto& all = features();
  std::string out = fmt::format(
      "// Generated from src/fuzzy/features.cpp for the loaded fuzzy system's inputs.\n"
      "#define FSS_FUZZY_DIMENSIONS {}\n#define FSS_FUZZY_VEC {}\n",
      used.size(), used.size() < 5 ? kVec[used.size()] : "float");
  std::string call;
  for (std::size_t k : used) {
    out += fmt::format("float fss_feature_{}(vec3 P, vec3 N, FssAccum a) {{ {} }}\n",
                       all.at(k).name, all.at(k).glsl);
    call += fmt::format("{}fss_feature_{}(P, N, a)", call.empty() ? "" : ", ", all.at(k).name);
  }
  out += fmt::format(
      "FSS_FUZZY_VEC fss_fuzzy_features(vec3 P, vec3 N, FssAccum a) {{ return FSS_FUZZY_VEC({}); }}\n",
      call);
  return out;
}

}  // namespace fss
