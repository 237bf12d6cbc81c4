// fss::FuzzySystem on top of fuzzylite: the engine comes from fuzzylite's importers and every
// evaluation is fl::Engine::process(); this file only maps our [0, 1] inputs onto the engine's
// variables, validates the system and normalises its output (docs/fuzzy-system.md).
#include <fl/Headers.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <mutex>
#include <optional>
#include <span>
#include <stdexcept>
#include <sstream>

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "detail/embedded.h"
#include "fss/error.h"
#include "fss/features.h"
#include "fss/fuzzy.h"
#include "fss/io.h"

namespace fss {
namespace {

// Samples per axis of the other inputs at which the normalisation bounds are measured
// (docs/fuzzy-system.md): 65 along one other axis, 33 x 33 over two.
int calibration_samples(std::size_t other_axes) { return other_axes <= 1 ? 65 : 33; }

// The most inputs a system may have: the table is a 2D or 3D texture (docs/fuzzy-system.md).
constexpr std::size_t kMaxInputs = 3;
// The largest centroid (integral defuzzifier) resolution accepted: fuzzylite's default is
// 100 (fss's systems use 200 to 600); 100,000 still bakes a 129^2 table in minutes.
constexpr int kMaxResolution = 100000;

// fuzzylite prints numbers with 3 fixed decimals by default, which would make to_fll() and
// parameters() lose precision; 15 significant digits in general format keep "0.25" short and
// round-trip fitted values. This is fuzzylite's process-wide setting, set once.
void configure_fuzzylite_number_format() {
  static std::once_flag once;
  std::call_once(once, [] {
    fl::fuzzylite::setDecimals(15);
    fl::fuzzylite::setScalarFormat(std::ios_base::fmtflags(0));
  });
}

// fuzzylite appends "{at file::function() [line:N]}" to its messages; keep the reason only.
std::string reason_of(const std::exception& e) {
  std::string what = e.what();
  if (auto at = what.find("{at "); at != std::string::npos) what.erase(at);
  while (!what.empty() && std::isspace(static_cast<unsigned char>(what.back()))) what.pop_back();
  return what;
}

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Linear map of t in [0, 1] onto the variable's [minimum, maximum].
double to_range(const fl::Variable& var, double t) {
  return var.getMinimum() + t * (var.getMaximum() - var.getMinimum());
}

std::vector<double> split_numbers(const std::string& text) {
  std::vector<double> out;
  std::istringstream in(text);
  std::string word;
  while (in >> word) out.push_back(fl::Op::toScalar(word));
  return out;
}

}  // namespace

struct FuzzySystem::Impl {
  std::string source;  // file path or name, for messages
  std::string name;    // the engine's name, or `source` when it has none
  std::unique_ptr<fl::Engine> engine;
  // Per table axis (registry order, visibility first): the feature and the engine's input.
  std::vector<std::size_t> features, inputs;
  double lo = 0.0, hi = 1.0;  // output normalisation bounds
  mutable std::mutex mutex;   // fuzzylite engines keep state: one caller at a time

  // Raw defuzzified output of `e` (this system's engine or a clone of it); x in axis order.
  double raw(fl::Engine& e, std::span<const double> x) const {
    for (std::size_t k = 0; k < inputs.size(); ++k) {
      auto* var = e.getInputVariable(inputs[k]);
      var->setValue(to_range(*var, std::clamp(x[k], 0.0, 1.0)));
    }
    e.process();
    return e.getOutputVariable(0)->getValue();
  }

  // Output normalisation: raw values at visibility 1 map to 0 (their minimum exactly), at
  // visibility 0 to 1 (their maximum exactly); a raw NaN (no rule fired) maps to 0.
  double normalise(double r) const {
    if (std::isnan(r)) return 0.0;
    return std::clamp((r - lo) / (hi - lo), 0.0, 1.0);
  }

  // lo = min over the other inputs of raw(1, ...), hi = max of raw(0, ...), on a grid.
  static void calibrate(Impl& impl) {
    double lo = std::numeric_limits<double>::infinity();
    double hi = -std::numeric_limits<double>::infinity();
    const std::size_t others = impl.inputs.size() - 1;
    const int n = calibration_samples(others);
    std::size_t count = 1;
    for (std::size_t k = 0; k < others; ++k) count *= static_cast<std::size_t>(n);
    std::vector<double> x(impl.inputs.size());
    for (std::size_t c = 0; c < count; ++c) {
      for (std::size_t k = 0, rest = c; k < others; ++k, rest /= n)
        x[k + 1] = static_cast<double>(rest % n) / (n - 1);
      x[0] = 1.0;
      double r1 = impl.raw(*impl.engine, x);
      x[0] = 0.0;
      double r0 = impl.raw(*impl.engine, x);
      if (!std::isnan(r1)) lo = std::min(lo, r1);
      if (!std::isnan(r0)) hi = std::max(hi, r0);
    }
    if (!std::isfinite(lo) || !std::isfinite(hi) || !(hi > lo))
      throw InputError(fmt::format(
          "{}: shadow does not grow as visibility drops (raw output {} at visibility 1, {} at "
          "visibility 0; no rule fired where nan)",
          impl.source, std::isfinite(lo) ? fmt::format("{:.6g}", lo) : "nan",
          std::isfinite(hi) ? fmt::format("{:.6g}", hi) : "nan"));
    impl.lo = lo;
    impl.hi = hi;
  }

  // Variables in axis order, then the output.
  std::vector<fl::Variable*> variables() const {
    std::vector<fl::Variable*> out;
    for (std::size_t i : inputs) out.push_back(engine->getInputVariable(i));
    out.push_back(engine->getOutputVariable(0));
    return out;
  }
};

FuzzySystem::FuzzySystem(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FuzzySystem::FuzzySystem(FuzzySystem&&) noexcept = default;
FuzzySystem& FuzzySystem::operator=(FuzzySystem&&) noexcept = default;
FuzzySystem::~FuzzySystem() = default;

FuzzySystem FuzzySystem::load(const std::filesystem::path& file) {
  std::string text = read_text_file(file);
  std::string ext = lower(file.extension().string());
  if (!ext.empty()) ext.erase(0, 1);
  return parse(text, ext, file.string());
}

FuzzySystem FuzzySystem::parse(const std::string& text, const std::string& format,
                               const std::string& name) {
  configure_fuzzylite_number_format();
  std::string fmt_name = lower(format);
  std::unique_ptr<fl::Importer> importer;
  if (fmt_name == "fll")
    importer = std::make_unique<fl::FllImporter>();
  else if (fmt_name == "fis")
    importer = std::make_unique<fl::FisImporter>();
  else if (fmt_name == "fcl")
    importer = std::make_unique<fl::FclImporter>();
  else
    throw InputError(fmt::format(
        "{}: unknown fuzzy system format '{}' (expected a .fll, .fis or .fcl file)", name, format));

  auto impl = std::make_unique<Impl>();
  impl->source = name;
  try {
    impl->engine.reset(importer->fromString(text));
  } catch (const std::exception& e) {
    throw InputError(fmt::format("{}: not a fuzzy system: {}", name, reason_of(e)));
  }
  if (!impl->engine) throw InputError(fmt::format("{}: not a fuzzy system", name));
  fl::Engine& e = *impl->engine;
  impl->name = e.getName().empty() ? name : e.getName();

  const std::size_t n_in = e.numberOfInputVariables();
  if (n_in < 2 || n_in > kMaxInputs || e.numberOfOutputVariables() != 1)
    throw InputError(fmt::format(
        "{}: expected 2 to {} input variables, each named after a feature ({}), and 1 output, "
        "found {} input{} and {} output{}",
        name, kMaxInputs, feature_names(), n_in, n_in == 1 ? "" : "s",
        e.numberOfOutputVariables(), e.numberOfOutputVariables() == 1 ? "" : "s"));
  // Every input is bound by name to a feature (src/fuzzy/features.cpp); axes follow the
  // registry's order, whatever order the file lists them in.
  std::vector<std::optional<std::size_t>> input_of(fss::features().size());
  for (std::size_t i = 0; i < n_in; ++i) {
    const std::string& var = e.getInputVariable(i)->getName();
    auto f = find_feature(var);
    if (!f)
      throw InputError(fmt::format("{}: input variable '{}' names no feature; known features: {}",
                                   name, var, feature_names()));
    if (input_of[*f])
      throw InputError(fmt::format("{}: input variable '{}' appears twice", name, var));
    input_of[*f] = i;
  }
  if (!input_of[0])
    throw InputError(fmt::format(
        "{}: needs an input variable named '{}' (the shadow is normalised along it)", name,
        fss::features()[0].name));
  for (std::size_t f = 0; f < input_of.size(); ++f)
    if (input_of[f]) {
      impl->features.push_back(f);
      impl->inputs.push_back(*input_of[f]);
    }
  std::string status;
  if (!e.isReady(&status))
    throw InputError(fmt::format("{}: fuzzy system is not ready: {}", name, status));
  // Every evaluation integrates the output over `resolution` points, and a bake evaluates
  // the table's entries: an unbounded resolution is an unbounded bake (a hang, not an error).
  if (auto* integral = dynamic_cast<fl::IntegralDefuzzifier*>(e.getOutputVariable(0)->getDefuzzifier());
      integral && integral->getResolution() > kMaxResolution)
    throw InputError(fmt::format("{}: output {}: defuzzifier resolution {} exceeds the limit {} "
                                 "(docs/fuzzy-system.md)", name, e.getOutputVariable(0)->getName(),
                                 integral->getResolution(), kMaxResolution));
  for (auto* var : impl->variables())
    if (!(var->getMaximum() > var->getMinimum()) || !std::isfinite(var->range()))
      throw InputError(fmt::format("{}: variable {} needs a finite range minimum < maximum", name,
                                   var->getName()));
  try {
    Impl::calibrate(*impl);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& ex) {
    throw InputError(fmt::format("{}: cannot evaluate the fuzzy system: {}", name, reason_of(ex)));
  }
  return FuzzySystem(std::move(impl));
}

FuzzySystem FuzzySystem::paper() { return shipped("paper"); }

std::vector<std::string> FuzzySystem::shipped_names() {
  // The fis/*.fll files that CMakeLists.txt embeds (FSS_EMBEDDED), in this order.
  return {"paper", "paper-minmax", "fitted", "smooth-visibility", "smooth-16", "smooth-4"};
}

FuzzySystem FuzzySystem::shipped(const std::string& name) {
  const auto names = shipped_names();
  if (std::find(names.begin(), names.end(), name) == names.end())
    throw InputError(fmt::format("unknown shipped fuzzy system '{}': expected one of {} or a "
                                 "file name (.fll, .fis, .fcl)", name, fmt::join(names, ", ")));
  const std::string file = "fis/" + name + ".fll";
  return parse(detail::embedded(file), "fll", file);
}

double FuzzySystem::evaluate_raw(std::span<const double> x) const {
  if (x.size() != impl_->inputs.size())
    throw std::invalid_argument(fmt::format("{}: {} inputs given, the system reads {}",
                                            impl_->source, x.size(), impl_->inputs.size()));
  std::lock_guard lock(impl_->mutex);
  return impl_->raw(*impl_->engine, x);
}

double FuzzySystem::evaluate(std::span<const double> x) const {
  return impl_->normalise(evaluate_raw(x));
}

double FuzzySystem::evaluate_raw(double visibility, double distance) const {
  const double x[] = {visibility, distance};
  return evaluate_raw(x);
}

double FuzzySystem::evaluate(double visibility, double distance) const {
  const double x[] = {visibility, distance};
  return evaluate(x);
}

int FuzzySystem::dimensions() const {
  return static_cast<int>(impl_->inputs.size());
}

const std::vector<std::size_t>& FuzzySystem::features() const {
  return impl_->features;
}

namespace {
// Marks in `named` every input variable that a proposition of `e` names.
void mark_named(const fl::Expression* e, const fl::Engine& engine, std::vector<bool>& named) {
  if (!e) return;
  if (e->type() == fl::Expression::Proposition) {
    const auto* v = static_cast<const fl::Proposition*>(e)->variable;
    for (std::size_t i = 0; i < engine.numberOfInputVariables(); ++i)
      if (engine.getInputVariable(i) == v) named[i] = true;
    return;
  }
  const auto* op = static_cast<const fl::Operator*>(e);
  mark_named(op->left, engine, named);
  mark_named(op->right, engine, named);
}
}  // namespace

std::vector<bool> FuzzySystem::reads() const {
  std::lock_guard lock(impl_->mutex);
  const fl::Engine& e = *impl_->engine;
  std::vector<bool> named(e.numberOfInputVariables(), false);
  for (std::size_t b = 0; b < e.numberOfRuleBlocks(); ++b) {
    const fl::RuleBlock* block = e.getRuleBlock(b);
    if (!block->isEnabled()) continue;
    for (std::size_t r = 0; r < block->numberOfRules(); ++r) {
      const fl::Rule* rule = block->getRule(r);
      // An unloaded rule's variables are unknown: count every input as read.
      if (!rule->isLoaded() || !rule->getAntecedent()->isLoaded()) return std::vector<bool>(impl_->inputs.size(), true);
      mark_named(rule->getAntecedent()->getExpression(), e, named);
    }
  }
  std::vector<bool> out;
  for (std::size_t k : impl_->inputs) out.push_back(named[k]);
  return out;
}

const std::string& FuzzySystem::source() const {
  return impl_->source;
}

std::vector<float> FuzzySystem::bake(int size) const {
  if (size < 2) throw InputError(fmt::format("fuzzy table size must be at least 2, got {}", size));
  std::unique_ptr<fl::Engine> prototype;
  {
    std::lock_guard lock(impl_->mutex);
    prototype.reset(impl_->engine->clone());
  }
  const std::size_t dims = impl_->inputs.size();
  const std::size_t row = static_cast<std::size_t>(size);
  std::size_t rows = 1;  // every axis but the first
  for (std::size_t k = 1; k < dims; ++k) rows *= row;
  std::vector<float> table(rows * row);
  const double step = 1.0 / (size - 1);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rows), [&](const tbb::blocked_range<std::size_t>& r) {
    std::unique_ptr<fl::Engine> engine(prototype->clone());  // each task its own state
    std::vector<double> x(dims);
    for (std::size_t j = r.begin(); j < r.end(); ++j) {
      for (std::size_t k = 1, rest = j; k < dims; ++k, rest /= row)
        x[k] = static_cast<double>(rest % row) * step;
      for (int i = 0; i < size; ++i) {
        x[0] = i * step;
        table[j * row + static_cast<std::size_t>(i)] =
            static_cast<float>(impl_->normalise(impl_->raw(*engine, x)));
      }
    }
  });
  return table;
}

double FuzzySystem::sample_table(const std::vector<float>& table, int size,
                                 std::span<const double> x) {
  // GL_LINEAR-like with texel centres on the grid points and clamp-to-edge, interpolated along
  // x first, then y, then z: the arithmetic of fss_fuzzy_lookup (src/techniques/fuzzy.glsl).
  const std::size_t dims = x.size();
  std::size_t expected = 1;
  for (std::size_t k = 0; k < dims; ++k) expected *= static_cast<std::size_t>(size);
  if (dims < 1 || size < 2 || table.size() != expected)
    throw std::invalid_argument(fmt::format("a {}-D table of side {} has {} entries, not {}", dims,
                                            size, expected, table.size()));
  std::vector<std::size_t> i0(dims);
  std::vector<double> f(dims);
  for (std::size_t k = 0; k < dims; ++k) {
    double t = std::clamp(x[k], 0.0, 1.0) * (size - 1);
    int i = std::min(static_cast<int>(std::floor(t)), size - 2);
    i0[k] = static_cast<std::size_t>(i);
    f[k] = t - i;
  }
  // The 2^dims corners, then pairwise lerps along axis 0, 1, ...
  std::vector<double> c(std::size_t{1} << dims);
  for (std::size_t corner = 0; corner < c.size(); ++corner) {
    std::size_t index = 0, stride = 1;
    for (std::size_t k = 0; k < dims; ++k, stride *= static_cast<std::size_t>(size))
      index += (i0[k] + ((corner >> k) & 1u)) * stride;
    c[corner] = table[index];
  }
  for (std::size_t k = 0, n = c.size(); k < dims; ++k, n /= 2)
    for (std::size_t m = 0; m < n / 2; ++m) c[m] = c[2 * m] + f[k] * (c[2 * m + 1] - c[2 * m]);
  return c[0];
}

double FuzzySystem::sample_table(const std::vector<float>& table, int size, double visibility,
                                 double distance) {
  const double x[] = {visibility, distance};
  return sample_table(table, size, x);
}

std::string FuzzySystem::to_fll() const {
  std::lock_guard lock(impl_->mutex);
  return fl::FllExporter().toString(impl_->engine.get());
}

const std::string& FuzzySystem::name() const {
  return impl_->name;
}

std::vector<FuzzySystem::Variable> FuzzySystem::inputs() const {
  std::lock_guard lock(impl_->mutex);
  std::vector<Variable> out;
  auto vars = impl_->variables();
  for (std::size_t k = 0; k + 1 < vars.size(); ++k) {
    Variable v{vars[k]->getName(), vars[k]->getMinimum(), vars[k]->getMaximum(), {}};
    for (auto* t : vars[k]->terms())
      v.terms.push_back({t->getName(), t->className() + " " + t->parameters()});
    out.push_back(std::move(v));
  }
  return out;
}

FuzzySystem::Variable FuzzySystem::output() const {
  std::lock_guard lock(impl_->mutex);
  auto* o = impl_->engine->getOutputVariable(0);
  Variable v{o->getName(), o->getMinimum(), o->getMaximum(), {}};
  for (auto* t : o->terms()) v.terms.push_back({t->getName(), t->className() + " " + t->parameters()});
  return v;
}

double FuzzySystem::membership(int input, int term, double x) const {
  std::lock_guard lock(impl_->mutex);
  const int n = static_cast<int>(impl_->inputs.size());
  if (input < -1 || input >= n) throw std::out_of_range(fmt::format("no fuzzy input {}", input));
  fl::Variable* var = impl_->variables()[input < 0 ? n : input];
  if (term < 0 || static_cast<std::size_t>(term) >= var->numberOfTerms())
    throw std::out_of_range(fmt::format("variable {} has no term {}", var->getName(), term));
  return var->getTerm(static_cast<std::size_t>(term))->membership(x);
}

std::vector<double> FuzzySystem::parameters() const {
  std::lock_guard lock(impl_->mutex);
  std::vector<double> out;
  for (auto* var : impl_->variables())
    for (auto* t : var->terms())
      for (double p : split_numbers(t->parameters())) out.push_back(p);
  return out;
}

void FuzzySystem::set_parameters(const std::vector<double>& p) {
  // Configure a copy, validate it, then swap it in: a bad vector leaves the system unchanged.
  auto next = std::make_unique<Impl>();
  {
    std::lock_guard lock(impl_->mutex);
    next->source = impl_->source;
    next->name = impl_->name;
    next->features = impl_->features;
    next->inputs = impl_->inputs;
    next->engine.reset(impl_->engine->clone());
  }
  std::size_t expected = parameters().size();
  if (p.size() != expected)
    throw InputError(fmt::format("{}: expected {} fuzzy term parameters, got {}", impl_->source,
                                 expected, p.size()));
  std::size_t k = 0;
  for (auto* var : next->variables())
    for (auto* t : var->terms()) {
      std::size_t n = split_numbers(t->parameters()).size();
      std::string text;
      for (std::size_t i = 0; i < n; ++i) text += fl::Op::str(p[k + i]) + " ";
      try {
        t->configure(text);
      } catch (const std::exception& e) {
        throw InputError(fmt::format("{}: term {} of {} rejects parameters '{}': {}",
                                     impl_->source, t->getName(), var->getName(), text,
                                     reason_of(e)));
      }
      k += n;
    }
  Impl::calibrate(*next);
  impl_ = std::move(next);
}

}  // namespace fss
