#pragma once
// Fitting a fuzzy system's membership functions to the ray-traced reference (`fss fis fit`,
// docs/evaluation.md). The GPU renders each scene once with the fuzzy technique; from its
// visibility and distance AOVs the shadow of any candidate system is computed on the CPU
// through the system's baked table (the GPU's own lookup), so one objective evaluation costs a
// bake and a table lookup per penumbra pixel, never a render.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "fss/fuzzy.h"
#include "fss/renderer.h"
#include "fss/tools/eval.h"

namespace fss {

// One scene's pixels, as the objective sees them.
struct FitScene {
  std::string name;
  Frame reference;   // the reference render (shadow, mask)
  Frame gpu;         // the fuzzy technique's render: visibility, distance AOVs
};

// Renders a fit scene from a scene file: the reference (cached in `cache`, keyed by the scene's
// text), the fuzzy technique's AOVs with `parts` parts and, when `sampled_4n` is given,
// "sampled" with 4 x parts for comparison. Needs a current GL context.
struct FitSceneOptions {
  int parts = 16;
  std::optional<int> reference_samples;   // unset = the scene's [render] reference_samples
  std::filesystem::path cache = "out/fit-cache";
  // The system to fit (a shipped name or a file; empty = the paper's): its first two inputs
  // are rendered into the visibility and distance AOVs (fis_aov = "inputs"), so that a system
  // reading smooth_visibility is fitted on that feature.
  std::string fis;
};
FitScene make_fit_scene(const std::filesystem::path& file, const FitSceneOptions& options,
                        Frame* sampled_4n = nullptr);

// Penumbra RMSE of four shadows of one fit scene against its reference: the start system and
// the fitted one through the baked table (129^2), plain averaging of the same n maps
// (1 - visibility) and averaging of 4n maps.
struct FitComparison {
  double start = 0, fitted = 0, sampled_n = 0, sampled_4n = 0;
};
FitComparison compare_fit(const FuzzySystem& start, const FuzzySystem& fitted,
                          const FitScene& scene, const Frame& sampled_4n);

// The shadow the system gives on the scene's pixels (0 outside the mask), baked at `table`.
// The fit reads the features from two AOVs (the system's first two inputs, fis_aov =
// "inputs"): throws InputError naming the file for a system of three inputs.
void require_fit_features(const FuzzySystem& fis);

// What the fit minimises and reports: the penumbra RMSE on the receiver (the ground catching
// the shadow) where the reference knows it, else over every receiving pixel. The objects' own
// pixels are left out because their error (terminators, self-shadowing at grazing light) is a
// floor every technique shares (docs/evaluation.md), which a fit must not learn.
double fit_error(const ShadowMetrics& m);

std::vector<float> fuzzy_shadow(const FuzzySystem& fis, const FitScene& scene, int table);
// fit_error of that shadow against the reference.
double fuzzy_penumbra_rmse(const FuzzySystem& fis, const FitScene& scene, int table);

// Free parameters that keep the system valid and monotone by construction: per variable, the
// distinct breakpoints strictly inside its range are kept in order as cumulative sums of
// positive gaps, and a Ramp's foot at a range end may move inwards (its shoulder stays, so
// visibility 0 and 1 keep their exact ends).
class FisParameterisation {
 public:
  // Throws InputError when the system has terms other than Triangle, Trapezoid and Ramp.
  explicit FisParameterisation(const FuzzySystem& fis);
  std::size_t size() const { return lower_.size(); }
  const std::vector<double>& lower() const { return lower_; }
  const std::vector<double>& upper() const { return upper_; }
  std::vector<double> initial() const { return initial_; }
  // The term parameters (FuzzySystem::set_parameters order) for free parameters x.
  std::vector<double> term_parameters(const std::vector<double>& x) const;

 private:
  struct Variable {
    double lo, hi;
    std::vector<double> breakpoints;  // sorted distinct interior values
    std::size_t first_gap = 0;        // index of its first gap in x
  };
  struct Slot {  // where each term parameter comes from
    int kind;    // 0 fixed, 1 breakpoint k of variable v, 2 free foot x[index]
    double value;
    std::size_t var, index;
  };
  std::vector<Variable> vars_;
  std::vector<Slot> slots_;
  std::vector<double> lower_, upper_, initial_;
};

struct FitOptions {
  int max_evaluations = 300;
  int table_size = 65;   // bake size during the fit (the final report uses the scene's)
  bool progress = true;
};

struct FitResult {
  std::vector<double> parameters;   // FuzzySystem::set_parameters order
  double initial_objective = 0.0;   // mean penumbra RMSE over the training scenes
  double final_objective = 0.0;
  int evaluations = 0;
  std::string algorithm;
};

// Minimises the mean penumbra RMSE over `train` with NLopt's LN_BOBYQA (bounded,
// derivative-free), starting from `fis`; a system whose table is not monotone (shadow must not
// grow with visibility or distance) is penalised. On return `fis` holds the best parameters.
FitResult fit_fuzzy_system(FuzzySystem& fis, const std::vector<FitScene>& train, const FitOptions& options);

}  // namespace fss
