// `fss eval`: every technique against the ray-traced reference, side by side with its GPU
// time (fss/eval.h, docs/evaluation.md).
#include "fss/ar/environment.h"
#include "fss/tools/eval.h"
#include "eval/eval_internal.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>
#include <spdlog/spdlog.h>

#include "fss/context.h"
#include "fss/error.h"
#include "fss/fuzzy.h"
#include "fss/prepare.h"
#include "fss/outputs/outputs.h"
#include "fss/io.h"
#include "tools/gnuplot.h"
#include "fss/tools/reference.h"
#include "fss/tools/stats.h"
#include "fss/technique.h"
#include "fss/outputs/progress.h"

namespace fss {
namespace fs = std::filesystem;

TechniqueSpec parse_technique_spec(const std::string& spec) {
  TechniqueSpec t;
  t.label = spec;
  std::string rest = spec;
  if (auto at = rest.find('@'); at != std::string::npos) {
    t.fis = rest.substr(at + 1);
    rest = rest.substr(0, at);
    if (t.fis.empty()) throw InputError(fmt::format("technique '{}': expected a file after '@'", spec));
  }
  if (auto colon = rest.find(':'); colon != std::string::npos) {
    std::string n = rest.substr(colon + 1);
    rest = rest.substr(0, colon);
    char* end = nullptr;
    long v = std::strtol(n.c_str(), &end, 10);
    if (n.empty() || *end || v <= 0 || v > 4096)
      throw InputError(fmt::format("technique '{}': expected a positive number of parts after ':', got '{}'", spec, n));
    t.parts = static_cast<int>(v);
  }
  t.name = rest;
  if (!is_technique(t.name))  // "reference" is not a GPU technique: it is the yardstick
    throw InputError(fmt::format("technique '{}': expected one of {} (reference is what they are measured against)",
                                 spec, fmt::join(technique_names(), ", ")));
  return t;
}

// ---- reference cache ----

namespace {

std::uint64_t fnv1a(std::string_view s, std::uint64_t h = 1469598103934665603ull) {
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

// What the reference depends on: the scene's text, its meshes (path, size, time), the sample
// count, the seed and the renderer's version (v2: the Frame has a receiver mask).
std::string reference_key(const Scene& scene, int samples, unsigned seed) {
  std::string k = fmt::format("fss-reference-v2 samples={} seed={} ", samples, seed);
  if (!scene.file.empty() && fs::exists(scene.file)) k += read_text_file(scene.file);
  for (auto& o : scene.objects)
    if (!o.mesh.empty()) {
      std::error_code ec;
      auto size = fs::file_size(o.mesh, ec);
      auto time = fs::last_write_time(o.mesh, ec).time_since_epoch().count();
      k += fmt::format(" mesh={}:{}:{}", o.mesh.string(), size, time);
    }
  return fmt::format("{:016x}", fnv1a(k));
}

template <class T>
void put(std::string& out, const std::vector<T>& v) {
  out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}
template <class T>
bool get(std::istream& in, std::vector<T>& v, std::size_t n) {
  v.resize(n);
  return static_cast<bool>(in.read(reinterpret_cast<char*>(v.data()), n * sizeof(T)));
}

// The camera moved sideways by `pixels` of an image `height` pixels high (at the target's
// distance for a perspective camera): an AR view panning onto the scored one.
Camera panned(const Camera& c, float pixels, int height) {
  Camera out = c;
  if (c.intrinsics) {
    out.intrinsics->z += pixels;  // the principal point: the picture moves by that much
    return out;
  }
  const glm::vec3 forward = glm::normalize(c.target - c.position);
  const glm::vec3 right = glm::normalize(glm::cross(forward, c.up));
  const float pixel = c.projection == Camera::Projection::Perspective
                          ? 2.0f * glm::length(c.target - c.position) *
                                std::tan(glm::radians(0.5f * c.fov_y)) / static_cast<float>(height)
                          : 2.0f * c.half_height / static_cast<float>(height);
  out.position += pixels * pixel * right;
  out.target += pixels * pixel * right;
  return out;
}

}  // namespace

void write_frame(const fs::path& path, const Frame& f, const std::string& key) {
  std::string out = fmt::format("FSSFRAME2 {} {} {}\n", key, f.width, f.height);
  put(out, f.composite);
  put(out, f.shadow);
  put(out, f.visibility);
  put(out, f.distance);
  put(out, f.mask);
  // Always the full size: a frame without a receiver mask stores zeros and reads back with one.
  std::vector<std::uint8_t> receiver = f.receiver;
  receiver.resize(f.mask.size(), 0);
  put(out, receiver);
  write_file_atomic(path, out, Commit::now);  // a cache: kept even if the run fails later
}

bool read_frame(const fs::path& path, const std::string& key, Frame& f) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::string magic, k;
  int w = 0, h = 0;
  in >> magic >> k >> w >> h;
  if (magic != "FSSFRAME2" || k != key || w <= 0 || h <= 0 || in.get() != '\n') return false;
  const std::size_t n = static_cast<std::size_t>(w) * h;
  f.width = w;
  f.height = h;
  return get(in, f.composite, 3 * n) && get(in, f.shadow, n) && get(in, f.visibility, n) &&
         get(in, f.distance, n) && get(in, f.mask, n) && get(in, f.receiver, n);
}

Frame cached_reference(const Scene& scene, int samples, const fs::path& dir, bool* reused,
                       unsigned seed) {
  const std::string key = reference_key(scene, samples, seed);
  const std::string stem = scene.file.stem().string();
  const fs::path file = dir / (seed == 1 ? fmt::format("{}-reference-{}.bin", stem, samples)
                                         : fmt::format("{}-reference-{}-seed{}.bin", stem, samples, seed));
  Frame f;
  if (read_frame(file, key, f) && f.width == scene.render.width && f.height == scene.render.height) {
    if (reused) *reused = true;
    return f;
  }
  ReferenceOptions o;
  o.samples = samples;
  o.seed = seed;
  f = render_reference(scene, o);
  write_frame(file, f, key);
  if (reused) *reused = false;
  return f;
}

// ---- heat maps ----

namespace {
// Draws text in a small bitmap-free way: OpenCV's Hershey font.
void label(cv::Mat& img, const std::string& s, int x, int y) {
  cv::putText(img, s, cv::Point(x, y), cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}
}  // namespace

std::vector<std::uint8_t> error_heat_map(const std::vector<float>& a, const std::vector<float>& b,
                                         const std::vector<std::uint8_t>& mask, int w, int h,
                                         float max_error, int& out_w, int& out_h) {
  const int bar = 64;
  out_w = w + bar;
  out_h = h;
  cv::Mat grey(h, w, CV_8UC1);
  for (int i = 0; i < w * h; ++i)
    grey.data[i] = static_cast<std::uint8_t>(
        std::lround(255.0f * std::min(std::abs(a[i] - b[i]) / max_error, 1.0f)));
  cv::Mat colour;
  cv::applyColorMap(grey, colour, cv::COLORMAP_INFERNO);  // BGR
  cv::Mat img(h, out_w, CV_8UC3, cv::Scalar(40, 40, 40));
  for (int i = 0; i < w * h; ++i) {
    cv::Vec3b c = mask[i] ? colour.at<cv::Vec3b>(i / w, i % w) : cv::Vec3b(96, 96, 96);
    img.at<cv::Vec3b>(i / w, i % w) = c;
  }
  // Colour bar: top = max_error, bottom = 0.
  const int top = 12, bottom = h - 12, x0 = w + 6, x1 = w + 20;
  cv::Mat ramp(1, 256, CV_8UC1);
  for (int i = 0; i < 256; ++i) ramp.data[i] = static_cast<std::uint8_t>(i);
  cv::Mat ramp_c;
  cv::applyColorMap(ramp, ramp_c, cv::COLORMAP_INFERNO);
  for (int y = top; y <= bottom; ++y) {
    int k = static_cast<int>(std::lround(255.0 * (bottom - y) / std::max(bottom - top, 1)));
    for (int x = x0; x <= x1; ++x) img.at<cv::Vec3b>(y, x) = ramp_c.at<cv::Vec3b>(0, k);
  }
  label(img, fmt::format(">={:.2g}", max_error), x0 + 16, top + 8);
  label(img, fmt::format("{:.2g}", 0.5 * max_error), x0 + 16, (top + bottom) / 2 + 4);
  label(img, "0", x0 + 16, bottom);
  label(img, "|err|", w + 4, h - 1);
  cv::Mat rgb;
  cv::cvtColor(img, rgb, cv::COLOR_BGR2RGB);
  return std::vector<std::uint8_t>(rgb.data, rgb.data + rgb.total() * 3);
}

// ---- the runner ----

namespace {

std::string safe_name(std::string s) {
  for (char& c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.')) c = '_';
  return s;
}

// gnuplot pngcairo: gpu_ms on x (log), penumbra RMSE on y, one labelled point per technique.
void plot_quality_time(const fs::path& png, const std::string& scene, const std::vector<EvalRow>& rows) {
  const fs::path tmp_png = temporary_path_for(png);
  const fs::path data = temporary_path_for(png.parent_path() / (png.stem().string() + ".dat"));
  const fs::path script = temporary_path_for(png.parent_path() / (png.stem().string() + ".gp"));
  std::string d;
  for (auto& r : rows) d += fmt::format("{:.6f} {:.6f} \"{}\"\n", r.gpu_ms, r.metrics.penumbra_rmse, r.technique);
  {
    std::ofstream data_out(data), script_out(script);
    data_out << d;
    script_out << fmt::format(
        "set terminal pngcairo size 640,420 font 'sans,10' noenhanced\n"
        "set output '{}'\n"
        "set title 'Quality versus GPU time: {}'\n"
        "set xlabel 'GPU time per frame, ms (median, shadow + main pass; log scale)'\n"
        "set ylabel 'penumbra RMSE of the shadow (lower is better)'\n"
        "set logscale x\nset grid\nset key off\nset yrange [0:*]\nset offsets graph 0.1, graph 0.25, graph 0.1, 0\n"
        "plot '{}' using 1:2 with points pt 7 ps 1.3 lc rgb '#c03020', "
        "'' using 1:2:3 with labels offset 0.8,0.8 left\n",
        tmp_png.string(), scene, data.string());
  }
  const fs::path errors = temporary_path_for(png.parent_path() / (png.stem().string() + ".err"));
  std::string failure = run_gnuplot(script, errors);
  discard_temporary(data);
  discard_temporary(script);
  std::error_code ec;
  if (failure.empty() && (fs::file_size(tmp_png, ec) == 0 || ec)) failure = "no picture written (disk full?)";
  if (!failure.empty()) {
    discard_temporary(tmp_png);
    spdlog::warn("{}: no plot: {}", png.string(), failure);
    return;
  }
  commit_file(tmp_png, png);
}

// What results.md says about a scene's reference.
struct ReferenceInfo {
  int samples = 0;
  std::optional<ShadowMetrics> noise;  // with --reference-noise
};

void write_results(const fs::path& out, const std::vector<EvalRow>& rows, const std::string& gl,
                   const std::map<std::string, ReferenceInfo>& refs) {
  // The first eight columns are the older file's, so that readers of it keep working.
  std::string csv =
      "scene,technique,parts,rmse,penumbra_rmse,max_error,ssim,gpu_ms,"
      "receiver_rmse,receiver_penumbra_rmse,object_rmse,object_penumbra_rmse,shadow_ms,main_ms,"
      "far_max_error,receiver_far_max_error\n";
  for (auto& r : rows) {
    const ShadowMetrics& m = r.metrics;
    csv += fmt::format("{},{},{},{:.5f},{:.5f},{:.5f},{:.5f},{:.3f},{:.5f},{:.5f},{:.5f},{:.5f},{:.3f},{:.3f},{:.5f},{:.5f}\n",
                       r.scene, r.technique, r.parts, m.rmse, m.penumbra_rmse, m.max_error, m.ssim,
                       r.gpu_ms, m.receiver.rmse, m.receiver.penumbra_rmse, m.object.rmse,
                       m.object.penumbra_rmse, r.shadow_ms, r.main_ms, m.far_max_error,
                       m.receiver.far_max_error);
  }
  write_file_atomic(out / "results.csv", csv);
  bool any_noise = false;
  std::string noise_csv =
      "scene,reference_samples,penumbra_noise,receiver_penumbra_noise,object_penumbra_noise,"
      "receiver_penumbra_pixels,object_penumbra_pixels\n";
  for (auto& [scene, info] : refs)
    if (info.noise) {
      any_noise = true;
      const ShadowMetrics& n = *info.noise;
      noise_csv += fmt::format("{},{},{:.5f},{:.5f},{:.5f},{},{}\n", scene, info.samples, n.penumbra_rmse,
                               n.receiver.penumbra_rmse, n.object.penumbra_rmse,
                               n.receiver.penumbra_pixels, n.object.penumbra_pixels);
    }
  if (any_noise) write_file_atomic(out / "reference_noise.csv", noise_csv);

  std::string md = fmt::format(
      "# fss eval results\n\nGPU: {}\n\nErrors are on the shadow AOV over the reference's receiving pixels; "
      "the penumbra is where the reference is strictly between 0 and 1. *receiver* = pixels "
      "showing the ground that catches the shadow, *object* = pixels on the objects themselves "
      "(self-shadowing); each pixel is in one of the two. gpu_ms = median of the "
      "shadow + main pass GPU times (timer queries) over the timed frames, shadow maps re-rendered "
      "every frame; a scene's techniques render their frames in turns, one frame each a round.\n",
      gl);
  std::string current;
  for (auto& r : rows) {
    if (r.scene != current) {
      current = r.scene;
      auto it = refs.find(r.scene);
      const ReferenceInfo info = it == refs.end() ? ReferenceInfo{} : it->second;
      std::string noise;
      if (info.noise)
        noise = fmt::format("; its noise, penumbra RMSE: {:.4f} (receiver {:.4f}, object {:.4f})",
                            info.noise->penumbra_rmse, info.noise->receiver.penumbra_rmse,
                            info.noise->object.penumbra_rmse);
      md += fmt::format("\n## {} (reference: {} rays per area light{})\n\n", r.scene, info.samples, noise);
      md += "| technique | maps | RMSE | penumbra RMSE | receiver RMSE | receiver penumbra RMSE "
            "| object RMSE | object penumbra RMSE | max error | max error 2 px from penumbra (receiver) | SSIM | GPU ms | shadow + main ms |\n"
            "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    }
    const ShadowMetrics& m = r.metrics;
    md += fmt::format("| {} | {} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | {:.3f} | {:.3f} ({:.3f}) | {:.4f} | {:.2f} | {:.1f} + {:.1f} |\n",
                      r.technique, r.parts, m.rmse, m.penumbra_rmse, m.receiver.rmse,
                      m.receiver.penumbra_rmse, m.object.rmse, m.object.penumbra_rmse, m.max_error,
                      m.far_max_error, m.receiver.far_max_error, m.ssim, r.gpu_ms, r.shadow_ms,
                      r.main_ms);
  }
  write_file_atomic(out / "results.md", md);
}

}  // namespace

std::vector<EvalRow> run_eval(const EvalOptions& opt) {
  if (opt.scenes.empty()) throw InputError("eval: expected at least one scene");
  if (opt.techniques.empty()) throw InputError("eval: expected at least one technique");
  if (opt.frames < 1 || opt.frames > 100000)
    throw InputError(fmt::format("--frames {}: expected 1 to 100000", opt.frames));
  if (opt.warmup < 0 || opt.warmup > 100000)
    throw InputError(fmt::format("--warmup {}: expected 0 to 100000", opt.warmup));
  if (opt.reference_samples && (*opt.reference_samples < 1 || *opt.reference_samples > kMaxReferenceSamples))
    throw InputError(fmt::format("--reference-samples {}: expected 1 to {}", *opt.reference_samples,
                                 kMaxReferenceSamples));
  // Everything is checked before any (slow) work, and before anything is created.
  std::vector<TechniqueSpec> specs;
  for (auto& t : opt.techniques) specs.push_back(parse_technique_spec(t));
  std::vector<Scene> scenes;
  for (auto& s : opt.scenes) scenes.push_back(load_scene(s));
  if (fs::exists(opt.out) && !fs::is_directory(opt.out))
    throw InputError(fmt::format("-o {}: exists and is not a folder", opt.out.string()));
  {
    // Every file this run writes, against every file it reads.
    std::vector<std::pair<std::string, fs::path>> outputs{
        {"results", opt.out / "results.csv"}, {"results", opt.out / "results.md"},
        {"reference noise", opt.out / "reference_noise.csv"}};
    std::vector<std::pair<std::string, fs::path>> inputs;
    for (auto& scene : scenes) {
      const std::string name = scene.file.stem().string();
      for (auto& input : scene_input_files(scene)) inputs.push_back(std::move(input));
      outputs.emplace_back("plot", opt.out / fmt::format("{}-quality-time.png", name));
      for (auto& spec : specs)
        outputs.emplace_back("error map", opt.out / fmt::format("{}-{}-error.png", name, safe_name(spec.label)));
    }
    check_outputs_apart(outputs, inputs);
  }
  if (!fs::is_directory(opt.out)) fs::create_directories(opt.out);
  const fs::path cache = opt.out / "cache";
  fs::create_directories(cache);

  std::vector<EvalRow> rows;
  std::map<std::string, ReferenceInfo> refs;
  std::string gl = gl_renderer_string();
  // Each reference, each technique's frames (rendered in turns, below) and its scoring.
  const std::size_t per_technique = static_cast<std::size_t>(opt.warmup + opt.frames) + 1;
  ProgressBar progress("eval", scenes.size() * (specs.size() * per_technique + (opt.reference_noise ? 2 : 1)));
  for (auto& scene : scenes) {
    const std::string name = scene.file.stem().string();
    const int samples = opt.reference_samples.value_or(scene.render.reference_samples);
    refs[name].samples = samples;
    bool reused = false;
    Frame ref = cached_reference(scene, samples, cache, &reused);
    spdlog::info("{}: reference {}", name, reused ? "reused from the cache" : "rendered");
    progress.advance();
    if (opt.reference_noise) {
      Frame second = cached_reference(scene, samples, cache, &reused, 2);
      refs[name].noise = reference_noise(ref, second);
      spdlog::info("{}: second reference {}; reference noise (penumbra RMSE) {:.4f}, receiver {:.4f}", name,
                   reused ? "reused from the cache" : "rendered", refs[name].noise->penumbra_rmse,
                   refs[name].noise->receiver.penumbra_rmse);
      progress.advance();
    }
    std::vector<EvalRow> scene_rows;
    // Meshes, photo and panorama lights are loaded once per scene: the technique, its parts
    // and its options do not enter the preparation.
    const PreparedScene prepared = prepare_scene_with_environment(scene);
    // Every technique's renderer first, then the timed frames in turns (one frame of each
    // technique, round after round): this machine's speed drifts by a third over minutes, and
    // turns put every technique of a scene under the same drift, so that their ratios are
    // measured side by side rather than minutes apart.
    std::vector<std::unique_ptr<Renderer>> renderers;
    for (auto& spec : specs) {
      PreparedScene p = prepared;
      Scene& s = p.scene;
      s.render.technique = spec.name;
      if (spec.parts > 0) s.render.parts = spec.parts;
      if (opt.shadow_lod) s.render.shadow_lod = *opt.shadow_lod;
      // A shipped system's name ("fuzzy:16@paper-minmax") as it is; a file relative to here.
      if (!spec.fis.empty()) s.render.technique_options.set("fis", fis_value_from_command_line(spec.fis));
      renderers.push_back(std::make_unique<Renderer>(std::move(p)));
    }
    const std::size_t n = specs.size();
    std::vector<Frame> frames(n);
    std::vector<std::vector<double>> ms(n), shadow_ms(n), main_ms(n);
    for (int i = 0; i < opt.warmup; ++i)
      for (std::size_t k = 0; k < n; ++k) {
        renderers[k]->invalidate_shadows();
        frames[k] = renderers[k]->render();
        progress.advance();
      }
    for (int i = 0; i < opt.frames; ++i)
      for (std::size_t k = 0; k < n; ++k) {
        renderers[k]->invalidate_shadows();
        frames[k] = renderers[k]->render();
        const PassTimes& t = renderers[k]->stats().gpu;
        shadow_ms[k].push_back(std::max(t.shadow_ms, 0.0));
        main_ms[k].push_back(std::max(t.main_ms, 0.0));
        ms[k].push_back(shadow_ms[k].back() + main_ms[k].back());
        progress.advance();
      }
    for (std::size_t k = 0; k < n; ++k) {
      const TechniqueSpec& spec = specs[k];
      Renderer& renderer = *renderers[k];
      Frame& frame = frames[k];
      if (opt.reused) {
        // Camera-only changes: the maps stay, the shadow caches are filled on the first and
        // read from then on. The camera pans onto the scored view over three frames (3.3, 2.2
        // and 1.1 pixels off, then on it), so that the objects' pixels may take their shadow
        // from earlier frames' records (docs/rendering.md).
        const Camera scored = renderer.scene().camera;
        for (float off : {3.3f, 2.2f, 1.1f}) {
          renderer.set_camera(panned(scored, off, renderer.scene().render.height));
          renderer.render();
        }
        renderer.set_camera(scored);
        frame = renderer.render();
      }
      EvalRow row;
      row.scene = name;
      row.technique = spec.label;
      row.parts = renderer.stats().parts;
      row.metrics = compare_shadow(ref, frame);
      row.gpu_ms = median(ms[k]);
      row.shadow_ms = median(shadow_ms[k]);
      row.main_ms = median(main_ms[k]);
      int hw, hh;
      auto heat = error_heat_map(ref.shadow, frame.shadow, ref.mask, ref.width, ref.height, 0.5f, hw, hh);
      write_png(opt.out / fmt::format("{}-{}-error.png", name, safe_name(spec.label)), hw, hh, 3, heat.data());
      scene_rows.push_back(row);
      progress.advance();
    }
    if (opt.plots) plot_quality_time(opt.out / fmt::format("{}-quality-time.png", name), name, scene_rows);
    rows.insert(rows.end(), scene_rows.begin(), scene_rows.end());
  }
  // Under the command's OutputBatch every file lands at the end, together: an interrupted or
  // failed run leaves the folder's previous results whole (only the reference cache grows).
  write_results(opt.out, rows, gl, refs);
  progress.finish();
  return rows;
}

}  // namespace fss
