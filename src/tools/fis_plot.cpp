// plot_fuzzy_system: data files in a scratch folder, one gnuplot script, PNG committed
// atomically (fss/io.h).
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "fss/error.h"
#include "fss/io.h"
#include "tools/gnuplot.h"
#include "fss/tools/plot.h"

namespace fss {
namespace {

constexpr int kCurveSamples = 401;  // samples per membership curve
constexpr int kSliceSamples = 257;  // samples per shadow(visibility) slice
const double kSliceDistances[] = {0.0, 0.25, 0.5, 0.75, 1.0};
const char* const kColours[] = {"#1b9e77", "#d95f02", "#7570b3", "#e7298a",
                                "#66a61e", "#e6ab02", "#a6761d", "#666666"};

// Scratch folder removed on every exit path.
struct ScratchDir {
  std::filesystem::path path;
  ScratchDir() {
    static std::atomic<unsigned> counter{0};
    path = std::filesystem::temp_directory_path() /
           fmt::format("fss-fis-plot-{}-{}", ::getpid(), counter++);
    std::filesystem::create_directories(path);
    register_temporary(path);
  }
  ~ScratchDir() {
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(path, ec)) forget_temporary(e.path());
    std::filesystem::remove_all(path, ec);
    forget_temporary(path);
  }
};

std::string gnuplot_quote(const std::string& s) {  // gnuplot single-quoted string
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

bool on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (!path) return false;
  std::stringstream dirs(path);
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    auto candidate = std::filesystem::path(dir.empty() ? "." : dir) / program;
    if (::access(candidate.c_str(), X_OK) == 0 && std::filesystem::is_regular_file(candidate))
      return true;
  }
  return false;
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  register_temporary(path);  // inside the scratch folder, which forgets it when done
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw RuntimeError(fmt::format("{}: cannot write plot data", path.string()));
}

// Membership curves of one variable (input 0, 1 or -1 = output): data file plus plot command.
std::string membership_panel(const FuzzySystem& system, int input,
                             const FuzzySystem::Variable& var, const std::filesystem::path& dir) {
  auto file = dir / fmt::format("mf{}.dat", input + 1);
  std::string data;
  std::vector<double> best_x(var.terms.size()), best_mu(var.terms.size(), -1.0);
  std::vector<double> best_end(var.terms.size());
  for (int s = 0; s < kCurveSamples; ++s) {
    double x = var.minimum + (var.maximum - var.minimum) * s / (kCurveSamples - 1);
    data += fmt::format("{:.6f}", x);
    for (std::size_t t = 0; t < var.terms.size(); ++t) {
      double mu = system.membership(input, static_cast<int>(t), x);
      data += fmt::format(" {:.6f}", mu);
      if (mu > best_mu[t] + 1e-12) best_mu[t] = mu, best_x[t] = x;
      if (std::abs(mu - best_mu[t]) <= 1e-12) best_end[t] = x;
    }
    data += "\n";
  }
  write_text(file, data);

  std::string script;
  double range = var.maximum - var.minimum;
  for (std::size_t t = 0; t < var.terms.size(); ++t) {
    // Label above the middle of the term's plateau, kept inside the panel.
    double x = std::clamp(0.5 * (best_x[t] + best_end[t]), var.minimum + 0.07 * range,
                          var.maximum - 0.07 * range);
    // Neighbouring labels alternate between two heights so long names do not collide.
    script += fmt::format("set label {} {} at {:.6f},{:.6f} center tc rgb '{}' font ',11'\n",
                          t + 1, gnuplot_quote(var.terms[t].name), x,
                          best_mu[t] + (t % 2 ? 0.19 : 0.07), kColours[t % 8]);
  }
  script += "plot ";
  for (std::size_t t = 0; t < var.terms.size(); ++t)
    script += fmt::format("{}{} using 1:{} with lines lw 2.5 lc rgb '{}' title {}",
                          t ? ", " : "", gnuplot_quote(file.string()), t + 2, kColours[t % 8],
                          gnuplot_quote(var.terms[t].name));
  script += "\nunset label\n";
  return script;
}

}  // namespace

void plot_fuzzy_system(const FuzzySystem& system, const std::filesystem::path& png,
                       int table_size) {
  if (!on_path("gnuplot"))
    throw RuntimeError(fmt::format("{}: cannot plot: gnuplot is not on PATH (Debian: apt-get "
                                   "install gnuplot-nox)",
                                   png.string()));
  ScratchDir scratch;
  const auto& dir = scratch.path;
  auto inputs = system.inputs();
  auto output = system.output();

  // Control surfaces over (axis 0, axis 1): the values the renderer bakes; points where no
  // rule fires are marked. A three-input system gets one surface per slice of its third input.
  const int dims = system.dimensions();
  const std::vector<double> third = dims == 3 ? std::vector<double>{0.0, 0.5, 1.0}
                                              : std::vector<double>{};
  const std::size_t n_maps = third.empty() ? 1 : third.size();
  std::vector<int> nan_counts(n_maps, 0);
  auto at = [&](double v, double d, std::size_t map) {
    std::vector<double> x = {v, d};
    if (!third.empty()) x.push_back(third[map]);
    return x;
  };
  for (std::size_t m = 0; m < n_maps; ++m) {
    std::string surface, nan_points;
    for (int j = 0; j < table_size; ++j) {
      for (int i = 0; i < table_size; ++i) {
        double v = static_cast<double>(i) / (table_size - 1), d = static_cast<double>(j) / (table_size - 1);
        auto x = at(v, d, m);
        surface += fmt::format("{:.6f} {:.6f} {:.6f}\n", v, d, system.evaluate(x));
        if (std::isnan(system.evaluate_raw(x))) {
          nan_points += fmt::format("{:.6f} {:.6f}\n", v, d);
          ++nan_counts[m];
        }
      }
      surface += "\n";
    }
    write_text(dir / fmt::format("surface{}.dat", m), surface);
    write_text(dir / fmt::format("nan{}.dat", m), nan_points.empty() ? std::string("-1 -1\n") : nan_points);
  }

  // Slices at fixed distances (at the middle slice of a third input).
  const std::size_t slice_map = n_maps / 2;
  std::string slices;
  for (int s = 0; s < kSliceSamples; ++s) {
    double v = static_cast<double>(s) / (kSliceSamples - 1);
    slices += fmt::format("{:.6f}", v);
    for (double d : kSliceDistances) slices += fmt::format(" {:.6f}", system.evaluate(at(v, d, slice_map)));
    slices += "\n";
  }
  write_text(dir / "slices.dat", slices);

  auto tmp_png = temporary_path_for(png);
  std::string gp;
  gp += "set terminal pngcairo size 1400,900 font 'Sans,10' noenhanced\n";
  gp += fmt::format("set output {}\n", gnuplot_quote(tmp_png.string()));
  gp += fmt::format("set multiplot title {} font ',14'\n",
                    gnuplot_quote(fmt::format("Fuzzy system '{}': membership functions and "
                                              "control surface",
                                              system.name())));
  gp += "set grid lc rgb '#dddddd'\nset key off\n";
  gp += "set lmargin 9\nset rmargin 3\nset tmargin 2\nset bmargin 4\n";
  // Top row: one membership panel per input, then the output.
  const int panels = dims + 1;
  for (int k = 0; k < panels; ++k) {
    const bool is_output = k == dims;
    const auto& var = is_output ? output : inputs[static_cast<std::size_t>(k)];
    gp += fmt::format("set origin {:.4f},0.48\nset size {:.4f},0.48\n", static_cast<double>(k) / panels,
                      1.0 / panels);
    gp += fmt::format("set title {}\n", gnuplot_quote(fmt::format("{} {}", is_output ? "output" : "input", var.name)));
    gp += fmt::format("set xlabel {}\nset ylabel 'membership'\n", gnuplot_quote(var.name));
    gp += fmt::format("set xrange [{}:{}]\nset yrange [0:1.32]\nset ytics 0,0.25,1\n", var.minimum,
                      var.maximum);
    gp += membership_panel(system, is_output ? -1 : k, var, dir);
  }

  // Heat maps of the surfaces: half the bottom row, shared among the slices of a third input.
  const double map_width = 0.5 / static_cast<double>(n_maps) * (n_maps > 1 ? 1.5 : 1.0);
  for (std::size_t m = 0; m < n_maps; ++m) {
    gp += fmt::format("set origin {:.4f},0\nset size {:.4f},0.48\nset lmargin 10\nset rmargin {}\nset bmargin 3.5\nset key off\n",
                      m * map_width, map_width, n_maps > 1 ? 3 : 14);
    std::string what = third.empty()
                           ? fmt::format("shadow({}, {}), {}x{} grid", inputs[0].name, inputs[1].name,
                                         table_size, table_size)
                           : fmt::format("{} = {}", inputs[2].name, third[m]);
    gp += fmt::format("set title {}\n",
                      gnuplot_quote(what + (nan_counts[m] ? fmt::format(", {} points fire no rule "
                                                                        "(crosses, shadow 0)",
                                                                        nan_counts[m])
                                                          : std::string(", every point fires a rule"))));
    gp += fmt::format("set xlabel {}\nset ylabel {}\n", gnuplot_quote(inputs[0].name + " (0..1)"),
                      gnuplot_quote(inputs[1].name + " (0..1)"));
    gp += "set xrange [0:1]\nset yrange [0:1]\nset ytics 0,0.25,1\nset xtics 0,0.25,1\n";
    gp += "set cbrange [0:1]\nset cblabel 'shadow (0 = lit, 1 = umbra)'\nset cbtics 0,0.25,1\n";
    gp += "set palette defined (0 '#fffbe6', 0.3 '#f4a259', 0.65 '#8c3b5e', 1 '#0b0b1f')\n";
    gp += m + 1 == n_maps ? "set colorbox\n" : "unset colorbox\n";
    gp += "unset grid\n";
    gp += fmt::format("plot {} using 1:2:3 with image, {} using 1:2 with points pt 2 ps 0.5 lc rgb "
                      "'#00c0ff'\n",
                      gnuplot_quote((dir / fmt::format("surface{}.dat", m)).string()),
                      gnuplot_quote((dir / fmt::format("nan{}.dat", m)).string()));
  }

  // Slices through the surface at fixed distances.
  const double slice_x = n_maps * map_width;
  gp += fmt::format("set origin {:.4f},0\nset size {:.4f},0.48\nset lmargin 9\nset rmargin 3\nset grid lc rgb '#dddddd'\nunset colorbox\n",
                    slice_x, 1.0 - slice_x);
  gp += fmt::format("set title {}\n",
                    gnuplot_quote(third.empty()
                                      ? fmt::format("shadow against visibility at fixed {} (direct evaluation)", inputs[1].name)
                                      : fmt::format("shadow against visibility at fixed {}, {} = {}", inputs[1].name,
                                                    inputs[2].name, third[slice_map])));
  gp += "set xlabel 'visibility'\nset ylabel 'shadow'\nset yrange [-0.02:1.02]\n";
  gp += "set key inside top right vertical font ',10'\n";
  gp += "plot ";
  for (std::size_t s = 0; s < std::size(kSliceDistances); ++s)
    gp += fmt::format("{}{} using 1:{} with lines lw 2 lc rgb '{}' title '{} {}'",
                      s ? ", " : "", gnuplot_quote((dir / "slices.dat").string()), s + 2,
                      kColours[s], inputs[1].name, kSliceDistances[s]);
  gp += "\nunset multiplot\nset output\n";
  write_text(dir / "plot.gp", gp);

  std::string failure = run_gnuplot(dir / "plot.gp", dir / "gnuplot.err");
  std::error_code ec;
  if (failure.empty() && (std::filesystem::file_size(tmp_png, ec) == 0 || ec))
    failure = "gnuplot wrote no picture (disk full?)";
  if (!failure.empty()) {
    discard_temporary(tmp_png);
    throw RuntimeError(fmt::format("{}: {}", png.string(), failure));
  }
  commit_file(tmp_png, png);
}

}  // namespace fss
