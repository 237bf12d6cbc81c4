#pragma once
// The fuzzy inference system that turns (visibility, distance) into a shadow amount
// (paper, section "Fuzzy Soft Shadow"). The system is data: an FLL, FIS or FCL file read by
// fuzzylite, fis/paper.fll by default. See docs/fuzzy-system.md.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "fss/parameters.h"

namespace fss {

// The [render] keys of the "fuzzy" technique, read by it (src/techniques/fuzzy.cpp):
//   fis = "file.fll"       the fuzzy system (FLL, FIS or FCL); absent = fis/paper.fll
//   fis_table_size = 129   side of the baked lookup table, texels (129 puts the paper terms'
//                          breakpoints on texel centres)
struct FuzzyTechniqueOptions {
  std::filesystem::path fis;
  int table_size = 129;
  // Throws InputError naming the file, line and key for a bad value or a missing file.
  static FuzzyTechniqueOptions read(const Parameters& parameters);
};

// Inputs, both in [0, 1]:
//   visibility = m / n, the fraction of the light's parts visible from the point;
//   distance   = (d_receiver - d_blocker) / d_receiver, the point's distance from its occluders
//                averaged over the blocked parts and normalised by its distance to the light
//                (1 where nothing is blocked).
// Output: shadow in [0, 1], 0 = lit, 1 = umbra.
class FuzzySystem {
 public:
  // Throws InputError naming the file when it is missing or not a usable system: it needs
  // two inputs (named visibility and distance, or taken in that order) and one output.
  static FuzzySystem load(const std::filesystem::path& file);
  // Same, from text in the given format ("fll", "fis" or "fcl"); `name` is used in messages.
  static FuzzySystem parse(const std::string& text, const std::string& format,
                           const std::string& name);
  // The paper's system (fis/paper.fll, compiled into the library).
  static FuzzySystem paper();

  FuzzySystem(FuzzySystem&&) noexcept;
  FuzzySystem& operator=(FuzzySystem&&) noexcept;
  ~FuzzySystem();

  // Mamdani inference through fuzzylite, then the output normalisation described in
  // docs/fuzzy-system.md, so that visibility 1 gives exactly 0 and visibility 0 exactly 1.
  double evaluate(double visibility, double distance) const;
  // The raw defuzzified output of the engine, before normalisation (for plots and tests).
  double evaluate_raw(double visibility, double distance) const;

  // Baked table, size x size, row-major with visibility along x (columns) and distance along
  // y (rows); entry (i, j) = evaluate(i / (size - 1), j / (size - 1)). Texel centres sit on
  // those grid points, so a GL texture of it is sampled at ((v * (size-1) + 0.5) / size, ...).
  std::vector<float> bake(int size) const;
  // Bilinear lookup into a baked table, exactly as the GPU samples it (for tests).
  static double sample_table(const std::vector<float>& table, int size, double visibility,
                             double distance);

  // The system as FLL text (fuzzylite's exporter).
  std::string to_fll() const;
  const std::string& name() const;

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
  std::vector<Variable> inputs() const;
  Variable output() const;
  // Membership of x in term `term` of input `input` (input = -1 means the output variable).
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
