#pragma once
// The per-point features a fuzzy system can read (docs/fuzzy-system.md, "Inputs"). Every
// InputVariable of a system is bound by its name to one of these; the fuzzy technique computes
// only the features the loaded system names. The registry itself is src/fuzzy/features.cpp.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace fss {

struct Feature {
  std::string_view name;
  // One line for messages and docs: what the number means.
  std::string_view meaning;
  // GLSL body of `float fss_feature_<name>(vec3 P, vec3 N, FssAccum a)`, where `a` is the
  // accumulator over every part (src/visibility/visibility.glsl) and P, N the receiving point.
  std::string_view glsl;
  // True when the GLSL reads the shadow maps' depth-bounds pyramid (fss_depth_bounds,
  // src/visibility/visibility.glsl); the renderer builds it only for such features.
  bool depth_bounds = false;
  // Lookups (2x2 gathers) per light part it takes beyond the accumulator's one, at most: what
  // running it costs (Technique::lookups_per_point).
  int extra_lookups_per_part = 0;
  // True when the GLSL reads the accumulator `a` (one 2x2 lookup a part, fss_accum_parts):
  // the technique runs that loop only for a system that reads such a feature, or whose AOVs
  // must hold m / n (fis_aov = "paper").
  bool accumulator = true;
  // True when the GLSL also sets fss_feature_aov_visibility and fss_feature_aov_distance (the
  // light's seen share and the blocked parts' mean normalised occluder distance, by its own
  // lookups): the AOVs where the accumulator is not run.
  bool sets_aov = false;
  // GLSL placed before the feature's function where it is computed: the functions and
  // constants its body calls (a function body cannot hold them). Empty for most.
  std::string_view helpers = {};
};

// Every feature is a number in [0, 1]; a system's variable range is mapped linearly onto it.
// Registry order is also the order of the baked table's axes (visibility first).
const std::vector<Feature>& features();
// Index of `name` in features(), or nullopt.
std::optional<std::size_t> find_feature(std::string_view name);
// "visibility, distance, ..." for messages.
std::string feature_names();
// GLSL defining fss_feature_<name> for each of `used` (indices into features(), in that order)
// and `FSS_FUZZY_VEC fss_fuzzy_features(vec3 P, vec3 N, FssAccum a)` returning them in that
// order, with FSS_FUZZY_DIMENSIONS and FSS_FUZZY_VEC (float, vec2, vec3) defined. Where
// `computed` (one flag per entry of `used`; empty = all) is false, the feature is the constant
// 1 instead of its GLSL: an axis the system's rules never read (FuzzySystem::reads).
std::string features_glsl(const std::vector<std::size_t>& used,
                          const std::vector<bool>& computed = {});

}  // namespace fss
