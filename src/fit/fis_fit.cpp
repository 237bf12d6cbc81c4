#include "fss/tools/fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <nlopt.hpp>
#include <spdlog/spdlog.h>

#include "fss/ar/environment.h"
#include "fss/error.h"
#include "fss/features.h"
#include "fss/outputs/progress.h"
#include "fss/renderer.h"
#include "fss/scene.h"
#include "fss/tools/eval.h"

namespace fss {

void require_fit_features(const FuzzySystem& fis) {
  if (fis.dimensions() != 2) {
    std::string names;
    for (std::size_t f : fis.features()) names += (names.empty() ? "" : ", ") + std::string(features()[f].name);
    throw InputError(fmt::format(
        "{}: fis fit fits systems of two inputs (visibility and one more feature, read back from "
        "the GPU's two AOVs); this one reads {} ({}), so it cannot be fitted",
        fis.source(), fis.dimensions(), names));
  }
}

double fit_error(const ShadowMetrics& m) {
  return m.receiver.penumbra_pixels > 0 ? m.receiver.penumbra_rmse : m.penumbra_rmse;
}

std::vector<float> fuzzy_shadow(const FuzzySystem& fis, const FitScene& s, int table) {
  require_fit_features(fis);
  const std::vector<float> t = fis.bake(table);
  std::vector<float> out(s.gpu.visibility.size(), 0.0f);
  for (std::size_t i = 0; i < out.size(); ++i)
    if (s.gpu.mask[i])
      out[i] = static_cast<float>(FuzzySystem::sample_table(t, table, s.gpu.visibility[i], s.gpu.distance[i]));
  return out;
}

double fuzzy_penumbra_rmse(const FuzzySystem& fis, const FitScene& s, int table) {
  return fit_error(compare_shadow(s.reference, fuzzy_shadow(fis, s, table)));
}

namespace {
struct TermInfo {
  std::string kind;
  std::vector<double> params;
};
std::vector<std::vector<TermInfo>> term_info(const FuzzySystem& fis) {
  std::vector<FuzzySystem::Variable> vars = fis.inputs();
  vars.push_back(fis.output());
  std::vector<std::vector<TermInfo>> out;
  for (auto& v : vars) {
    std::vector<TermInfo> terms;
    for (auto& t : v.terms) {
      std::istringstream in(t.description);
      TermInfo ti;
      in >> ti.kind;
      double x;
      while (in >> x) ti.params.push_back(x);
      terms.push_back(ti);
    }
    out.push_back(terms);
  }
  return out;
}
constexpr double kMinGap = 0.02;  // fraction of the range: keeps neighbouring breakpoints apart
}  // namespace

FisParameterisation::FisParameterisation(const FuzzySystem& fis) {
  std::vector<FuzzySystem::Variable> vars = fis.inputs();
  vars.push_back(fis.output());
  auto info = term_info(fis);
  for (std::size_t v = 0; v < vars.size(); ++v) {
    Variable var{vars[v].minimum, vars[v].maximum, {}, 0};
    const double eps = 1e-9 * (var.hi - var.lo);
    std::set<double> bps;
    for (auto& t : info[v]) {
      // A Rectangle's edges are breakpoints like the others (one spanning the range is fixed).
      if (t.kind != "Triangle" && t.kind != "Trapezoid" && t.kind != "Ramp" && t.kind != "Rectangle")
        throw InputError(fmt::format("fis fit: term kind {} of {} is not supported (Triangle, Trapezoid, Ramp, Rectangle)",
                                     t.kind, vars[v].name));
      for (double p : t.params)
        if (p > var.lo + eps && p < var.hi - eps) bps.insert(p);
    }
    var.breakpoints.assign(bps.begin(), bps.end());
    var.first_gap = lower_.size();
    if (!var.breakpoints.empty()) {
      double prev = var.lo;
      for (std::size_t k = 0; k <= var.breakpoints.size(); ++k) {
        double next = k < var.breakpoints.size() ? var.breakpoints[k] : var.hi;
        lower_.push_back(kMinGap);
        upper_.push_back(1.0);
        initial_.push_back(std::clamp((next - prev) / (var.hi - var.lo), kMinGap, 1.0));
        prev = next;
      }
    }
    for (auto& t : info[v]) {
      for (std::size_t j = 0; j < t.params.size(); ++j) {
        double p = t.params[j];
        Slot s{0, p, vars_.size(), 0};
        auto it = std::find_if(var.breakpoints.begin(), var.breakpoints.end(),
                               [&](double b) { return std::abs(b - p) <= eps; });
        if (it != var.breakpoints.end()) {
          s.kind = 1;
          s.index = static_cast<std::size_t>(it - var.breakpoints.begin());
        } else if (t.kind == "Ramp" && j == 0) {
          // The foot (membership 0) of a ramp at a range end: free to move inwards.
          s.kind = 2;
          s.index = lower_.size();
          const double r = var.hi - var.lo;
          const bool at_hi = p >= var.hi - eps;
          lower_.push_back(at_hi ? var.lo + kMinGap * r : var.lo);
          upper_.push_back(at_hi ? var.hi : var.hi - kMinGap * r);
          initial_.push_back(p);
        }
        slots_.push_back(s);
      }
    }
    vars_.push_back(var);
  }
}

std::vector<double> FisParameterisation::term_parameters(const std::vector<double>& x) const {
  std::vector<std::vector<double>> positions;
  for (auto& v : vars_) {
    std::vector<double> pos;
    const std::size_t n = v.breakpoints.size();
    if (n) {
      double total = 0.0;
      for (std::size_t k = 0; k <= n; ++k) total += x[v.first_gap + k];
      double acc = 0.0;
      for (std::size_t k = 0; k < n; ++k) {
        acc += x[v.first_gap + k];
        pos.push_back(v.lo + (v.hi - v.lo) * acc / total);
      }
    }
    positions.push_back(pos);
  }
  std::vector<double> out;
  for (auto& s : slots_) {
    if (s.kind == 0) out.push_back(s.value);
    else if (s.kind == 1) out.push_back(positions[s.var][s.index]);
    else out.push_back(x[s.index]);
  }
  return out;
}

namespace {
// How far the baked table goes the wrong way: shadow must not grow with visibility (columns)
// nor with distance (rows). 0 for a monotone system.
double monotonicity_violation(const std::vector<float>& t, int n) {
  double worst = 0.0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const float s = t[static_cast<std::size_t>(j) * n + i];
      if (i + 1 < n) worst = std::max(worst, double(t[static_cast<std::size_t>(j) * n + i + 1] - s));
      if (j + 1 < n) worst = std::max(worst, double(t[static_cast<std::size_t>(j + 1) * n + i] - s));
    }
  return worst > 1e-5 ? worst : 0.0;
}

struct Context {
  FuzzySystem* fis;
  const FisParameterisation* param;
  const std::vector<FitScene>* train;
  int table;
  int evaluations = 0;
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> best_params;
  ProgressBar* progress;
  bool allow_violation = false;
};

double objective(const std::vector<double>& x, std::vector<double>& /*grad*/, void* data) {
  auto& c = *static_cast<Context*>(data);
  ++c.evaluations;
  if (c.progress) c.progress->advance();
  std::vector<double> p = c.param->term_parameters(x);
  try {
    c.fis->set_parameters(p);
  } catch (const std::exception& e) {
    return 10.0;  // a system fuzzylite refuses (e.g. no output growth): far worse than any fit
  }
  const std::vector<float> table = c.fis->bake(c.table);
  double penalty = c.allow_violation ? 0.0 : 10.0 * monotonicity_violation(table, c.table);
  double sum = 0.0;
  for (auto& s : *c.train) {
    std::vector<float> shadow(s.gpu.visibility.size(), 0.0f);
    for (std::size_t i = 0; i < shadow.size(); ++i)
      if (s.gpu.mask[i])
        shadow[i] = static_cast<float>(
            FuzzySystem::sample_table(table, c.table, s.gpu.visibility[i], s.gpu.distance[i]));
    sum += fit_error(compare_shadow(s.reference, shadow));
  }
  const double f = sum / c.train->size() + penalty;
  if (f < c.best) {
    c.best = f;
    c.best_params = p;
  }
  return f;
}
}  // namespace

FitResult fit_fuzzy_system(FuzzySystem& fis, const std::vector<FitScene>& train, const FitOptions& o) {
  if (train.empty()) throw InputError("fis fit: expected at least one training scene");
  require_fit_features(fis);
  FisParameterisation param(fis);
  if (param.size() == 0) throw InputError("fis fit: the system has no free membership parameters");
  const std::vector<double> start_params = fis.parameters();
  ProgressBar bar("fis fit", static_cast<std::size_t>(o.max_evaluations));
  Context c{&fis, &param, &train, o.table_size, 0, std::numeric_limits<double>::infinity(), {},
            o.progress ? &bar : nullptr};
  // A start that is itself not monotone is not held to it (penalty measured from there on).
  {
    fis.set_parameters(param.term_parameters(param.initial()));
    c.allow_violation = monotonicity_violation(fis.bake(o.table_size), o.table_size) > 0.0;
    if (c.allow_violation) spdlog::warn("fis fit: the starting system is not monotone; not enforcing it");
  }
  std::vector<double> grad;
  std::vector<double> x = param.initial();
  FitResult r;
  r.initial_objective = objective(x, grad, &c);
  nlopt::opt opt(nlopt::LN_BOBYQA, static_cast<unsigned>(param.size()));
  opt.set_lower_bounds(param.lower());
  opt.set_upper_bounds(param.upper());
  opt.set_min_objective(objective, &c);
  opt.set_maxeval(o.max_evaluations);
  opt.set_xtol_rel(1e-4);
  std::vector<double> step(param.size());
  for (std::size_t i = 0; i < step.size(); ++i) step[i] = 0.2 * (param.upper()[i] - param.lower()[i]);
  opt.set_initial_step(step);
  double fmin = 0.0;
  try {
    opt.optimize(x, fmin);
  } catch (const nlopt::roundoff_limited&) {
  } catch (const nlopt::forced_stop&) {
  }
  bar.finish();
  r.algorithm = opt.get_algorithm_name();
  r.evaluations = c.evaluations;
  r.final_objective = c.best;
  r.parameters = c.best_params.empty() ? start_params : c.best_params;
  fis.set_parameters(r.parameters);
  return r;
}

FitScene make_fit_scene(const std::filesystem::path& file, const FitSceneOptions& o,
                        Frame* sampled_4n) {
  const Scene scene = load_scene(file);
  FitScene s;
  s.name = scene.file.stem().string();
  s.reference = cached_reference(scene, o.reference_samples.value_or(scene.render.reference_samples),
                                 o.cache);
  // One preparation for both renders: technique and parts do not enter it.
  PreparedScene g = prepare_scene_with_environment(scene);
  g.scene.render.technique = "fuzzy";
  g.scene.render.parts = o.parts;
  if (!o.fis.empty()) {
    g.scene.render.technique_options.set("fis", o.fis);
    g.scene.render.technique_options.set("fis_aov", "inputs");
  }
  s.gpu = Renderer(g).render();
  if (sampled_4n) {
    g.scene.render.technique = "sampled";
    g.scene.render.parts = 4 * o.parts;
    *sampled_4n = Renderer(std::move(g)).render();
  }
  return s;
}

FitComparison compare_fit(const FuzzySystem& start, const FuzzySystem& fitted,
                          const FitScene& scene, const Frame& sampled_4n) {
  const int table = 129;
  FitComparison c;
  c.start = fuzzy_penumbra_rmse(start, scene, table);
  c.fitted = fuzzy_penumbra_rmse(fitted, scene, table);
  // sampled:n from the same render: shadow = 1 - visibility.
  std::vector<float> sampled(scene.gpu.visibility.size());
  for (std::size_t k = 0; k < sampled.size(); ++k)
    sampled[k] = scene.gpu.mask[k] ? 1.0f - scene.gpu.visibility[k] : 0.0f;
  c.sampled_n = fit_error(compare_shadow(scene.reference, sampled));
  c.sampled_4n = fit_error(compare_shadow(scene.reference, sampled_4n));
  return c;
}

}  // namespace fss
