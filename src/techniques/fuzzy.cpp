// "fuzzy": the paper's Fuzzy Soft Shadow. The light is split like "sampled"; the shadow
// amount comes from the Mamdani fuzzy system (fuzzylite) baked into a table with one axis per
// feature the system reads (a 2D or 3D texture), whose GLSL comes from the feature registry.
#include <epoxy/gl.h>

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "fss/error.h"
#include "fss/features.h"
#include "fss/fuzzy.h"
#include "gl/gl_util.h"
#include "techniques/poisson.h"
#include "techniques/technique.h"

namespace fss {
namespace {
class Fuzzy final : public Technique {
 public:
  explicit Fuzzy(const Parameters& p) : options_(FuzzyTechniqueOptions::read(p)) {}
  std::string name() const override { return "fuzzy"; }
  std::vector<LightPart> parts(const Scene& scene) const override {
    return split_lights(scene.lights, scene.render.parts.value_or(0));
  }
  std::vector<std::string> shader_files() const override { return {"src/techniques/fuzzy.glsl"}; }
  std::string generated_glsl() const override { return glsl_; }
  void prepare(const Scene& scene) override {
    FuzzySystem fis = !options_.fis.empty() ? FuzzySystem::load(options_.fis)
                      : FuzzySystem::shipped(options_.shipped.empty()
                                                 ? FuzzyTechniqueOptions::default_system(parts_per_light(scene))
                                                 : options_.shipped);
    const int dims = fis.dimensions();
    size_ = options_.table_size_set ? options_.table_size
                                    : FuzzyTechniqueOptions::default_table_size(dims);
    // A bake evaluates size^dims points: bounded so that a large size on a 3-input system is
    // an error now rather than hours of baking (4096^3 would be 68 G evaluations).
    if (std::pow(static_cast<double>(size_), dims) > FuzzyTechniqueOptions::kMaxTableEntries)
      throw InputError(fmt::format(
          "[render] fis_table_size {}: a {}-input system bakes {}^{} entries, more than the "
          "limit {} (at most {} per side for {} inputs)", size_, dims, size_, dims,
          FuzzyTechniqueOptions::kMaxTableEntries,
          static_cast<int>(std::floor(std::pow(double(FuzzyTechniqueOptions::kMaxTableEntries), 1.0 / dims) + 1e-9)), dims));
    // Only the features some rule reads are computed, and the per-part accumulator (a lookup
    // a part) only where one of those reads it or the AOVs must hold m / n: the smooth systems
    // read smooth_visibility alone (their visibility is the normalisation's placeholder axis),
    // and the accumulator's 16 lookups took 10-15% of the default's main pass (16 parts,
    // 1280x720 meshes, paired runs: Elephant 267-274 -> 232-236 ms, Boboboy 443-449 -> 391-400).
    // With fis_aov = "inputs" every input is computed: the fit reads them.
    const bool inputs = options_.aov == FuzzyTechniqueOptions::Aov::inputs;
    std::vector<bool> computed = inputs ? std::vector<bool>(fis.features().size(), true) : fis.reads();
    bool accumulate = inputs || options_.aov == FuzzyTechniqueOptions::Aov::paper;
    bool aov_source = false;
    bool reads_bounds = false;
    extra_lookups_ = 0;
    for (std::size_t j = 0; j < fis.features().size(); ++j) {
      if (!computed[j]) continue;
      const Feature& f = features()[fis.features()[j]];
      accumulate = accumulate || f.accumulator;
      aov_source = aov_source || f.sets_aov;
      reads_bounds = reads_bounds || f.depth_bounds;
      extra_lookups_ += f.extra_lookups_per_part;
    }
    // A system whose rules read nothing that sets the AOVs still gets them from the loop.
    accumulate_ = accumulate || !aov_source;
    glsl_ = features_glsl(fis.features(), computed);
    if (accumulate_) glsl_ += "#define FSS_FUZZY_ACCUM 1\n";
    if (inputs) glsl_ += "#define FSS_FUZZY_AOV_INPUTS 1\n";
    depth_bounds_ = reads_bounds && options_.use_depth_bounds();
    // Before the features' code, which compiles the pyramid's lookups only with it.
    if (depth_bounds_) glsl_ = "#define FSS_DEPTH_BOUNDS 1\n" + glsl_;
    std::vector<float> table = fis.bake(size_);
    GLuint t;
    const GLenum target = dims == 3 ? GL_TEXTURE_3D : GL_TEXTURE_2D;
    glCreateTextures(target, 1, &t);
    table_ = gl::Texture(t);
    if (dims == 3) {
      glTextureStorage3D(t, 1, GL_R32F, size_, size_, size_);
      glTextureSubImage3D(t, 0, 0, 0, 0, size_, size_, size_, GL_RED, GL_FLOAT, table.data());
    } else {
      glTextureStorage2D(t, 1, GL_R32F, size_, size_);
      glTextureSubImage2D(t, 0, 0, 0, size_, size_, GL_RED, GL_FLOAT, table.data());
    }
    gl::set_filter_clamped(t, GL_NEAREST, GL_NEAREST);
  }
  bool needs_depth_bounds() const override { return depth_bounds_; }
  int lookups_per_point(int parts) const override { return ((accumulate_ ? 1 : 0) + extra_lookups_) * parts; }
  // Every feature's search and filter is capped at an eighth of the map (features.cpp).
  float filter_reach_texels(int map_size) const override { return kMaxKernelFraction * map_size + 1.0f; }
  // The most parts any one light is split into: what the shipped systems were fitted for.
  int parts_per_light(const Scene& scene) const {
    std::vector<int> count;
    for (const LightPart& p : parts(scene)) {
      if (p.light_index >= static_cast<int>(count.size())) count.resize(p.light_index + 1, 0);
      ++count[p.light_index];
    }
    return count.empty() ? 1 : *std::max_element(count.begin(), count.end());
  }
  void bind(unsigned program, int first_unit) const override {
    // Features that filter the parts' maps (smooth_visibility) read the shared Poisson taps;
    // a location of -1 (no such feature compiled) is ignored by GL.
    bind_poisson(program);
    glBindTextureUnit(first_unit, table_.get());
    glProgramUniform1i(program, glGetUniformLocation(program, "fss_fuzzy_table"), first_unit);
  }

 private:
  FuzzyTechniqueOptions options_;
  gl::Texture table_;
  std::string glsl_;
  int size_ = 0;
  bool depth_bounds_ = false;
  int extra_lookups_ = 0;  // its features' lookups per part beyond the accumulator's
  bool accumulate_ = true;  // the per-part accumulator runs (FSS_FUZZY_ACCUM)
};
}  // namespace
std::unique_ptr<Technique> make_fuzzy_technique(const Parameters& p) { return std::make_unique<Fuzzy>(p); }

std::string FuzzyTechniqueOptions::default_system(int parts) {
  // The shipped fits are for 4 and 16 parts; between them the nearer on a log scale (the
  // geometric mean of 4 and 16 is 8). Both read smooth_visibility, which beats plain
  // averaging of the same maps at any part count (docs/evaluation.md).
  return parts < 8 ? "smooth-4" : "smooth-16";
}

bool FuzzyTechniqueOptions::use_depth_bounds() const {
  // "auto" is off: since the search's first round (4 or 8 taps) and the off-map rule settle
  // the lit parts, the pyramid's 4-fetch early outs save about what its build costs (paired
  // runs, 2026-12-18: the 1280x720 mesh bench 3-20% faster without it, main pass unchanged;
  // docs/fuzzy-system.md, "Min-max early outs").
  return depth_bounds == DepthBounds::on;
}

int FuzzyTechniqueOptions::default_table_size(int dimensions) {
  // 129 = 128 + 1 and 33 = 32 + 1 both put the paper terms' breakpoints (multiples of 1/4) on
  // texel centres; 33^3 keeps a 3D bake at 36k evaluations instead of 129^3 = 2.1M.
  return dimensions >= 3 ? 33 : 129;
}

bool is_shipped_system_name(const std::string& value) {
  const std::filesystem::path p(value);
  return !value.empty() && !p.has_parent_path() && !p.has_extension();
}

std::string fis_value_from_command_line(const std::string& name_or_file) {
  return is_shipped_system_name(name_or_file) ? name_or_file
                                              : std::filesystem::absolute(name_or_file).string();
}

FuzzyTechniqueOptions FuzzyTechniqueOptions::read(const Parameters& p) {
  FuzzyTechniqueOptions o;
  const std::string value = p.has("fis") ? p.string("fis") : std::string();
  if (is_shipped_system_name(value)) {
    const auto names = FuzzySystem::shipped_names();
    if (std::find(names.begin(), names.end(), value) == names.end())
      p.fail("fis", fmt::format("expected a shipped system ({}) or a file name (.fll, .fis, "
                                ".fcl), got \"{}\"", fmt::join(names, ", "), value));
    o.shipped = value;
  } else {
    o.fis = p.file("fis");
  }
  if (p.has("depth_bounds")) {
    const std::string v = p.string("depth_bounds");
    if (v == "auto") o.depth_bounds = DepthBounds::automatic;
    else if (v == "on") o.depth_bounds = DepthBounds::on;
    else if (v == "off") o.depth_bounds = DepthBounds::off;
    else p.fail("depth_bounds", fmt::format("expected \"auto\", \"on\" or \"off\", got \"{}\"", v));
  }
  if (p.has("fis_aov")) {
    const std::string v = p.string("fis_aov");
    if (v == "system") o.aov = Aov::system;
    else if (v == "paper") o.aov = Aov::paper;
    else if (v == "inputs") o.aov = Aov::inputs;
    else p.fail("fis_aov", fmt::format("expected \"system\", \"paper\" or \"inputs\", got \"{}\"", v));
  }
  o.table_size_set = p.has("fis_table_size");
  o.table_size = p.integer("fis_table_size", o.table_size, 1, 4096, "a positive integer <= 4096");
  return o;
}
}  // namespace fss
