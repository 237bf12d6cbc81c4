#pragma once
// The fuzzy inference system that turns a point's features (visibility, distance, ...) into a
// shadow amount (paper, section "Fuzzy Soft Shadow"). The system is data: an FLL, FIS or FCL
// file read by fuzzylite: fis/smooth-16.fll or fis/smooth-4.fll by default (by part count),
// fis/paper.fll for the paper's own. See docs/fuzzy-system.md.
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "fss/parameters.h"

namespace fss {

// The [render] keys of the "fuzzy" technique, read by it (src/techniques/fuzzy.cpp):
//   fis = "file.fll"       the fuzzy system (FLL, FIS or FCL) or a shipped name ("paper");
//                          absent = FuzzyTechniqueOptions::default_system(parts per light)
//   fis_table_size = 129   side of the baked lookup table along every axis, texels (129 puts
//                          the paper terms' breakpoints on texel centres); absent = 129 for a
//                          two-input system, 33 for a three-input one (33^3 texels)
// A fis value with no folder and no extension names a shipped system (FuzzySystem::shipped);
// anything else is a file.
bool is_shipped_system_name(const std::string& value);
// The fis key's value for a system named on a command line (--fis, --start, eval and bench
// specs): a shipped name as it is, a file made absolute against the working directory.
std::string fis_value_from_command_line(const std::string& name_or_file);

struct FuzzyTechniqueOptions {
  // A shipped system by name (fss::FuzzySystem::shipped: "paper", "paper-minmax", ...), or a
  // file; both empty = default_system(the scene's parts per light). A value with no folder and
  // no extension is a name.
  std::string shipped;
  std::filesystem::path fis;
  int table_size = 129;
  bool table_size_set = false;  // false: default_table_size(the system's inputs)
  static int default_table_size(int dimensions);
  // Most entries a baked table may have (size^inputs): 2^24, e.g. 4096^2 or 256^3.
  static constexpr double kMaxTableEntries = 16777216.0;
  // The shipped system fitted for the part count nearest `parts`: "smooth-4" below 8 parts,
  // "smooth-16" from 8 on. fis = "paper" gives the paper's own system.
  static std::string default_system(int parts);
  // [render] depth_bounds: whether features that filter the maps (smooth_visibility) build
  // the depth-bounds pyramid and skip the taps where it decides (same answer either way).
  // "auto" (fss decides) builds it nowhere today: the pyramid reads every texel of every map
  // once, and since the search's first round and the off-map rule settle most lit parts for
  // as little, its early outs no longer save what the reading costs (docs/fuzzy-system.md).
  enum class DepthBounds { automatic, on, off } depth_bounds = DepthBounds::automatic;
  bool use_depth_bounds() const;
  // [render] fis_aov: what the visibility and distance AOVs hold.
  //   "system" (default): what the system's own features compute anyway: m / n and the
  //            occluder distance of each part's one lookup where it reads visibility,
  //            distance or distance_spread in a rule; otherwise (the smooth systems, whose
  //            visibility input is a placeholder) the filtered visibility and the distance of
  //            the blockers its search found, so that no lookup is made for the AOVs alone.
  //   "paper":  m / n and the occluder distance, whatever the system reads (one more lookup a
  //            part for the smooth systems);
  //   "inputs": the system's own first two inputs in axis order (visibility, then its second
  //            feature), which is what `fss fis fit` fits a system on.
  enum class Aov { system, paper, inputs } aov = Aov::system;
  // Throws InputError naming the file, line and key for a bad value or a missing file.
  static FuzzyTechniqueOptions read(const Parameters& parameters);
};

// Inputs: 2 or 3 features of the receiving point, each in [0, 1], bound by the input
// variables' names to the feature registry (include/fss/features.h): visibility = m / n, which
// every system reads, distance, distance_spread. Their order here ("axis order") is the
// registry's, whatever order the file lists them in, so visibility is always axis 0.
// Output: shadow in [0, 1], 0 = lit, 1 = umbra.
class FuzzySystem {
 public:
  // Throws InputError naming the file when it is missing or not a usable system: it needs
  // 2 or 3 inputs, each named after a different feature, one of them visibility (an unknown
  // name is an error listing the known features), and one output.
  static FuzzySystem load(const std::filesystem::path& file);
  // Same, from text in the given format ("fll", "fis" or "fcl"); `name` is used in messages.
  static FuzzySystem parse(const std::string& text, const std::string& format,
                           const std::string& name);
  // The paper's system (fis/paper.fll, compiled into the library).
  static FuzzySystem paper();
  // A system shipped with fss and compiled into the library, by name: fis/<name>.fll
  // ("paper", "paper-minmax", "fitted", "smooth-visibility"). Throws InputError naming the
  // shipped names for any other.
  static FuzzySystem shipped(const std::string& name);
  static std::vector<std::string> shipped_names();

  FuzzySystem(FuzzySystem&&) noexcept;
  FuzzySystem& operator=(FuzzySystem&&) noexcept;
  ~FuzzySystem();

  // Mamdani inference through fuzzylite, then the output normalisation described in
  // docs/fuzzy-system.md, so that visibility 1 gives exactly 0 and visibility 0 exactly 1.
  // x holds dimensions() values in axis order; std::invalid_argument for another count.
  double evaluate(std::span<const double> x) const;
  // The raw defuzzified output of the engine, before normalisation (for plots and tests).
  double evaluate_raw(std::span<const double> x) const;
  // Two-input shorthands: evaluate({visibility, distance}) for a visibility-distance system.
  double evaluate(double visibility, double distance) const;
  double evaluate_raw(double visibility, double distance) const;

  // Number of inputs (2 or 3), and the feature of each axis (indices into fss::features()).
  int dimensions() const;
  const std::vector<std::size_t>& features() const;
  // Per axis, whether any enabled rule names that input. The output does not depend on an
  // input no rule names (a placeholder axis, like the `any` visibility of the smooth systems,
  // which keeps visibility the normalisation's axis), so the renderer need not compute it.
  std::vector<bool> reads() const;

  // Baked table, size^dimensions() entries with axis 0 (visibility) varying fastest, then
  // axis 1, then axis 2; entry (i, j[, k]) = evaluate(i / (size - 1), j / (size - 1)[, ...]).
  // Texel centres sit on those grid points, so a GL texture of it is sampled at
  // ((v * (size-1) + 0.5) / size, ...).
  std::vector<float> bake(int size) const;
  // Multilinear lookup into a baked table of x.size() axes, exactly as the GPU samples it.
  static double sample_table(const std::vector<float>& table, int size, std::span<const double> x);
  static double sample_table(const std::vector<float>& table, int size, double visibility,
                             double distance);

  // The system as FLL text (fuzzylite's exporter).
  std::string to_fll() const;
  const std::string& name() const;
  // The file (or name) it was loaded from, for messages.
  const std::string& source() const;

  // Access for plotting and fitting: names and ranges of the variables and their terms.
  struct Term {
    std::string name;
    std::string description;  // fuzzylite's own text of the term, e.g. "Triangle 0 0.25 0.5"
  };
  struct Variable {
    std::string name;
    double minimum = 0.0, maximum = 1.0;
    std::vector<Term> terms;
  };
  std::vector<Variable> inputs() const;  // in axis order
  Variable output() const;
  // Membership of x in term `term` of input `input` (axis order; -1 means the output variable).
  double membership(int input, int term, double x) const;

  // Parameters of every term in order (for fitting) and setting them back.
  std::vector<double> parameters() const;
  void set_parameters(const std::vector<double>& p);

 private:
  struct Impl;
  explicit FuzzySystem(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace fss
