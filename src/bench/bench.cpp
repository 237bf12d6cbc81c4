// fss bench: the paper's Table 1. Builds the models and a renderer per model and technique,
// then per kind of row (maps re-rendered every frame, maps reused) draws warm-up frames and
// timed frames into an offscreen framebuffer, one frame of every renderer a round, and keeps
// the medians.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <map>
#include <memory>
#include <thread>

#include <epoxy/gl.h>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "fss/ar/environment.h"
#include "fss/tools/bench.h"
#include "fss/tools/eval.h"
#include "bench/bench_models.h"
#include "fss/tools/stats.h"
#include "fss/context.h"
#include "fss/error.h"
#include "fss/fuzzy.h"
#include "fss/image.h"
#include "fss/lights.h"
#include "fss/outputs/outputs.h"
#include "fss/renderer.h"
#include "fss/scene.h"
#include "fss/technique.h"

namespace fss {

namespace {

// Bump when the way models are built changes, so that old caches are rebuilt.
constexpr int kModelVersion = 2;

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", &tm);
  return buf;
}

struct BuiltModel {
  std::filesystem::path file;
  std::size_t triangles = 0;
};

// out_dir/models/<name>-<target>.ply, rebuilt when the header's key does not match.
BuiltModel build_model(const BenchModelSpec& spec, std::size_t target, const BenchOptions& o,
                       std::map<std::filesystem::path, Mesh>& sources) {
  namespace fs = std::filesystem;
  const fs::path src = o.models_dir / spec.source;
  if (!fs::exists(src))
    throw InputError(fmt::format("--models {}: {} is missing (CGAL's meshes, package "
                                 "libcgal-demo; run scripts/setup.sh)",
                                 o.models_dir.string(), spec.source));
  const std::string key = fmt::format("fss-bench v{} source={} bytes={} target={}", kModelVersion,
                                      spec.source, fs::file_size(src), target);
  const fs::path dir = o.out_dir / "models";
  fs::create_directories(dir);
  BuiltModel m;
  m.file = dir / fmt::format("{}-{}.ply", spec.name, target);
  std::string comment;
  if (read_ply_header(m.file, comment, m.triangles) && comment.rfind(key, 0) == 0) {
    spdlog::info("bench: {} from the cache {} ({} triangles)", spec.name, m.file.string(), m.triangles);
    return m;
  }
  auto it = sources.find(src);
  if (it == sources.end()) it = sources.emplace(src, load_mesh(src)).first;
  ResizeReport r;
  Mesh mesh = resize_to_triangle_count(it->second, target, &r);
  spdlog::info("bench: {} from {}: {} triangles, {} subdivisions, simplified to {}, final {}",
               spec.name, spec.source, r.source_triangles, r.subdivisions, r.simplified_triangles,
               r.triangles);
  write_ply(m.file, mesh,
            fmt::format("{} subdivisions={} simplified={} error={:.3g}", key, r.subdivisions,
                        r.simplified_triangles, r.simplify_error));
  m.triangles = mesh.triangle_count();
  return m;
}

}  // namespace

OffscreenTarget::OffscreenTarget(int w, int h) {
  glCreateRenderbuffers(1, &color);
  glNamedRenderbufferStorage(color, GL_SRGB8_ALPHA8, w, h);
  glCreateRenderbuffers(1, &depth);
  glNamedRenderbufferStorage(depth, GL_DEPTH_COMPONENT24, w, h);
  glCreateFramebuffers(1, &fbo);
  glNamedFramebufferRenderbuffer(fbo, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color);
  glNamedFramebufferRenderbuffer(fbo, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
  if (glCheckNamedFramebufferStatus(fbo, GL_DRAW_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw RuntimeError(fmt::format("bench: the {}x{} offscreen framebuffer is incomplete", w, h));
}

OffscreenTarget::~OffscreenTarget() {
  glDeleteFramebuffers(1, &fbo);
  glDeleteRenderbuffers(1, &color);
  glDeleteRenderbuffers(1, &depth);
}

// The model stands on the receiver at the origin, one unit tall, seen from the front and
// above at 1280x720 like an AR view of a table top; the rect light is up and to the left so
// the shadow falls beside the model, in view.
Scene bench_scene(const BenchOptions& o, const std::filesystem::path& mesh,
                  const std::string& technique) {
  // NAME[:PARTS][@FIS] as fss eval takes it: "sampled:64", "fuzzy:4", "fuzzy@paper".
  const TechniqueSpec spec = parse_technique_spec(technique);
  Scene s;
  s.file = "bench";
  s.render.width = o.width;
  s.render.height = o.height;
  s.render.technique = spec.name;
  if (!spec.fis.empty()) s.render.technique_options.set("fis", fis_value_from_command_line(spec.fis));
  s.render.ambient = 0.3f;
  s.render.shadow_map_size = o.shadow_map_size;
  s.camera.position = {0.0f, 1.3f, 2.6f};
  s.camera.target = {0.3f, 0.4f, 0.0f};
  s.camera.fov_y = 40.0f;
  s.background.color = {0.62f, 0.58f, 0.52f};  // a neutral table-top colour
  s.receiver.size = {8.0f, 8.0f};
  Light light;
  light.type = Light::Type::Rect;
  light.center = {-1.6f, 3.0f, 1.2f};
  light.normal = glm::normalize(glm::vec3(0.0f, 0.5f, 0.0f) - light.center);
  light.size = {1.0f, 1.0f};
  light.parts = spec.parts > 0 ? spec.parts : o.parts;
  s.lights.push_back(light);
  Object obj;
  obj.mesh = mesh;
  obj.fit_height = 1.0f;
  obj.color = {0.8f, 0.78f, 0.74f};
  s.objects.push_back(obj);
  return s;
}

std::string cpu_description() {
  std::ifstream in("/proc/cpuinfo");
  std::string line, model;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) model = line.substr(colon + 1);
      break;
    }
  }
  const auto first = model.find_first_not_of(" \t");
  model = first == std::string::npos ? "unknown CPU" : model.substr(first);
  return fmt::format("{} ({} threads)", model, std::thread::hardware_concurrency());
}

BenchReport run_bench(const BenchOptions& o, const BenchProgress& progress) {
  if (o.width < 1 || o.height < 1)
    throw InputError(fmt::format("--width/--height {}x{}: expected positive sizes", o.width, o.height));
  check_image_dimensions("--width/--height", o.width, o.height);
  if (o.parts < 1 || o.parts > kMaxLightParts)
    throw InputError(fmt::format("--parts {}: expected 1 to {}", o.parts, kMaxLightParts));
  if (o.frames < 1 || o.frames > 100000) throw InputError(fmt::format("--frames {}: expected 1 to 100000", o.frames));
  if (o.warmup < 0 || o.warmup > 100000) throw InputError(fmt::format("--warmup {}: expected 0 to 100000", o.warmup));
  // Up to 10x the paper's counts: 12.6M triangles for the largest model, about 0.5 GB.
  if (!(o.scale_counts > 0.0 && o.scale_counts <= 10.0))
    throw InputError(fmt::format("--scale-counts {}: expected a factor in (0, 10]", o.scale_counts));
  if (!(o.shadow_map_size >= 1 && o.shadow_map_size <= kMaxShadowMapSize))
    throw InputError(fmt::format("--shadow-map-size {}: expected 1 to {}", o.shadow_map_size, kMaxShadowMapSize));
  if (o.techniques.empty()) throw InputError("--techniques: expected at least one technique");
  if (o.maps.empty()) throw InputError("--maps: expected rendered, reused or both");
  for (const auto& m : o.maps)
    if (m != "rendered" && m != "reused")
      throw InputError(fmt::format("--maps {}: expected rendered or reused", m));
  for (const auto& t : o.techniques) {
    try {
      parse_technique_spec(t);
    } catch (const InputError& e) {
      throw InputError(fmt::format("--techniques: {}", e.what()));
    }
  }
  std::vector<BenchModelSpec> models;
  for (const auto& m : paper_models())
    if (o.only.empty() || std::find(o.only.begin(), o.only.end(), m.name) != o.only.end())
      models.push_back(m);
  for (const auto& name : o.only)
    if (std::none_of(models.begin(), models.end(), [&](const auto& m) { return m.name == name; }))
      throw InputError(fmt::format("--only {}: expected one of Elephant, Bunny, Lucy, Dog, Boboboy", name));

  BenchReport rep;
  rep.options = o;
  rep.gl_renderer = gl_renderer_string();
  rep.cpu = cpu_description();
  rep.date = utc_now();

  const int per_run = o.warmup + o.frames + 1;
  const int total = static_cast<int>(models.size() * o.techniques.size() * o.maps.size()) * per_run;
  int done = 0;
  auto report = [&](const std::string& what) {
    if (progress) progress(done, total, what);
  };

  // Every model and technique gets its renderer first, and then each kind of row draws its
  // frames in turns, one frame of every renderer a round: this machine's speed drifts by tens
  // of percent over a run, and ratios between rows (a model against another, a technique
  // against `hard`) are what the benchmark is read for, so every row sees the same drift.
  struct Run {
    const BenchModelSpec* spec = nullptr;
    std::size_t want = 0, built_triangles = 0;
    std::string tech;
    Scene scene;
    std::unique_ptr<Renderer> renderer;
  };
  std::vector<Run> runs;
  {
    std::map<std::filesystem::path, Mesh> sources;
    for (const auto& spec : models) {
      const auto want = static_cast<std::size_t>(
          std::max(1.0, std::round(static_cast<double>(spec.triangles) * o.scale_counts)));
      report(fmt::format("building {} ({} triangles)", spec.name, want));
      const BuiltModel built = build_model(spec, want, o, sources);
      sources.clear();  // the stand-ins share few sources; free the big meshes early
      for (const auto& tech : o.techniques) {
        report(fmt::format("{} {}", spec.name, tech));
        Run r;
        r.spec = &spec;
        r.want = want;
        r.built_triangles = built.triangles;
        r.tech = tech;
        r.scene = bench_scene(o, built.file, tech);
        r.renderer = std::make_unique<Renderer>(prepare_scene_with_environment(r.scene));
        runs.push_back(std::move(r));
      }
    }
  }
  OffscreenTarget target(o.width, o.height);
  // rows_by_run[k]: run k's rows, in the order of o.maps.
  std::vector<std::vector<BenchRow>> rows_by_run(runs.size());
  for (const auto& maps : o.maps) {
    const bool reuse = maps == "reused";
    struct State {
      int frame_index = 0;
      std::uint64_t fills = 0;
      std::vector<double> wall, shadow, main, gpu;
    };
    std::vector<State> states(runs.size());
    for (std::size_t k = 0; k < runs.size(); ++k) states[k].fills = runs[k].renderer->stats().shadow_cache_fills;
    // Pass times arrive through timer queries one frame late: the stats after draw k are
    // frame k-1's, so frame i's times are read after the next draw.
    auto frame = [&](std::size_t k, bool timed) {
      Run& run = runs[k];
      State& st = states[k];
      Renderer& renderer = *run.renderer;
      if (!reuse) renderer.invalidate_shadows();
      // The camera moves a little every frame (an AR view), so that a reused frame is a real
      // camera-only change and not a redraw of the same picture.
      Camera c = run.scene.camera;
      const float a = 0.01f * static_cast<float>(st.frame_index++ % 8);
      c.position.x += a;
      renderer.set_camera(c);
      const auto t0 = std::chrono::steady_clock::now();
      renderer.draw(target.fbo, o.width, o.height);
      glFinish();
      const auto t1 = std::chrono::steady_clock::now();
      const double ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
      if (timed) st.wall.push_back(ms);
      // The frame that filled the caches (the first to reuse the maps), untimed: what a
      // viewer's first still frame costs once.
      if (renderer.stats().shadow_cache_fills != st.fills) {
        st.fills = renderer.stats().shadow_cache_fills;
        spdlog::info("{} {}: caches filled in a {:.0f} ms frame ({} surface samples on {} triangles, {:.0f} MB)",
                     run.spec->name, run.tech, ms, renderer.stats().surface_cache_samples,
                     renderer.stats().surface_cache_triangles,
                     renderer.stats().surface_cache_bytes / double(1 << 20));
      }
      ++done;
      report(fmt::format("{} {} ({})", run.spec->name, run.tech, maps));
    };
    auto record = [&](std::size_t k) {
      const PassTimes& p = runs[k].renderer->stats().gpu;
      const double shadow_ms = reuse ? 0.0 : p.shadow_ms;  // reused: no shadow pass ran
      states[k].shadow.push_back(shadow_ms);
      states[k].main.push_back(p.main_ms);
      states[k].gpu.push_back(shadow_ms + p.main_ms);
    };
    for (int i = 0; i < o.warmup; ++i)
      for (std::size_t k = 0; k < runs.size(); ++k) frame(k, false);
    for (int i = 0; i < o.frames; ++i)
      for (std::size_t k = 0; k < runs.size(); ++k) {
        frame(k, true);
        if (i > 0) record(k);  // timed frame i-1
      }
    for (std::size_t k = 0; k < runs.size(); ++k) {
      frame(k, false);  // collects the last timed frame's pass times
      record(k);
    }
    for (std::size_t k = 0; k < runs.size(); ++k) {
      const Run& run = runs[k];
      const State& st = states[k];
      const RenderStats& stats = run.renderer->stats();
      BenchRow row;
      row.model = run.spec->name;
      row.source = run.spec->source;
      row.technique = run.tech;
      row.target_triangles = run.want;
      row.triangles = stats.scene_triangles;
      row.parts = stats.parts;
      row.maps = maps;
      row.caster_triangles = stats.caster_triangles;
      row.frames = o.frames;
      row.frame_ms = median(st.wall);
      row.fps = row.frame_ms > 0.0 ? 1000.0 / row.frame_ms : 0.0;
      row.gpu_ms = median(st.gpu);
      row.shadow_ms = median(st.shadow);
      row.main_ms = median(st.main);
      row.frame_ms_min = *std::min_element(st.wall.begin(), st.wall.end());
      row.frame_ms_max = *std::max_element(st.wall.begin(), st.wall.end());
      row.paper_fps = run.spec->paper_fps;
      if (row.triangles != run.built_triangles)
        spdlog::warn("bench: {} has {} triangles but {} were drawn", run.spec->name,
                     run.built_triangles, row.triangles);
      rows_by_run[k].push_back(row);
    }
  }
  // The table's order: model, technique, then the kinds of row.
  for (auto& rows : rows_by_run)
    for (auto& row : rows) rep.rows.push_back(std::move(row));
  if (o.images)
    for (Run& run : runs) {
      run.renderer->set_camera(run.scene.camera);
      Frame f = run.renderer->render();
      write_composite(f, o.out_dir / fmt::format("{}-{}.png", run.spec->name, run.tech));
    }
  report("done");
  return rep;
}

namespace {
// The paper's FPS goes beside the paper's own frame only: its system, maps re-rendered.
std::string paper_fps_cell(const BenchRow& x) {
  return x.technique == "fuzzy@paper" && x.maps == "rendered" ? fmt::format("{:.2f}", x.paper_fps)
                                                               : "";
}
}  // namespace

std::string bench_csv(const BenchReport& r) {
  std::string s =
      "model,source,target_triangles,triangles,caster_triangles,technique,parts,maps,width,height,"
      "frames,frame_ms,fps,gpu_ms,shadow_ms,main_ms,frame_ms_min,frame_ms_max,paper_fps\n";
  for (const auto& x : r.rows)
    s += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{:.3f},{:.2f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.2f}\n",
                     x.model, x.source, x.target_triangles, x.triangles, x.caster_triangles,
                     x.technique, x.parts, x.maps,
                     r.options.width, r.options.height, x.frames, x.frame_ms, x.fps, x.gpu_ms,
                     x.shadow_ms, x.main_ms, x.frame_ms_min, x.frame_ms_max, x.paper_fps);
  return s;
}

namespace {

// The default fuzzy technique against averaging four times its parts, where a run has both
// for a model and maps: what it costs for the accuracy of 4n maps (docs/benchmarks.md, "The
// default fuzzy system against averaging"). Empty where no such pair ran.
std::string default_against_averaging(const BenchReport& r) {
  std::string rows;
  // A row's label is the spec it was run from (NAME[:PARTS][@FIS], already checked).
  for (const BenchRow& f : r.rows) {
    const TechniqueSpec fs = parse_technique_spec(f.technique);
    if (fs.name != "fuzzy" || !fs.fis.empty()) continue;
    for (const BenchRow& a : r.rows) {
      if (a.model != f.model || a.maps != f.maps || a.parts != 4 * f.parts ||
          parse_technique_spec(a.technique).name != "sampled" || a.frame_ms <= 0.0)
        continue;
      const double gpu_a = a.shadow_ms + a.main_ms, gpu_f = f.shadow_ms + f.main_ms;
      rows += fmt::format("| {} | {} | {} | {} | {:.2f} | {:.2f} | {:.2f}x | {} |\n", f.model, f.maps,
                          f.technique, a.technique, f.frame_ms, a.frame_ms, f.frame_ms / a.frame_ms,
                          gpu_a > 0.0 ? fmt::format("{:.2f}x", gpu_f / gpu_a) : std::string("-"));
    }
  }
  if (rows.empty()) return rows;
  return "\n## The default fuzzy technique against averaging four times its parts\n\n"
         "| Model | Maps | Default | Averaging | Default frame ms | Averaging frame ms | Frame ratio | GPU ratio "
         "(shadow + main) |\n|---|---|---|---|---:|---:|---:|---:|\n" +
         rows;
}

}  // namespace

std::string bench_markdown(const BenchReport& r) {
  const BenchOptions& o = r.options;
  std::string s = "# fss bench: the paper's Table 1\n\n";
  s += fmt::format("- GL renderer: `{}`\n- CPU: {}\n- Date: {}\n", r.gl_renderer, r.cpu, r.date);
  if (!r.command.empty()) s += fmt::format("- Command: `{}`\n", r.command);
  s += fmt::format(
      "- {}x{}, {} light parts, {}^2 shadow maps, {} warm-up and {} timed frames per row, "
      "drawn in turns (one frame of every row of a kind a round); "
      "maps `rendered`: re-rendered every frame (the paper's frame), `reused`: kept while the "
      "camera moves; triangle counts x {}\n\n",
      o.width, o.height, o.parts, o.shadow_map_size, o.warmup, o.frames, o.scale_counts);
  s += "| Model | Source mesh | Paper triangles | Built triangles | Caster triangles per part | "
       "Technique | Parts | Maps | Frame ms (median) | FPS | GPU shadow ms | GPU main ms | "
       "Paper FPS |\n";
  s += "|---|---|---:|---:|---:|---|---:|---|---:|---:|---:|---:|---:|\n";
  for (const auto& x : r.rows) {
    const auto paper = static_cast<std::size_t>(
        std::llround(static_cast<double>(x.target_triangles) / o.scale_counts));
    s += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {} |\n",
                     x.model, x.source, paper, x.triangles, x.caster_triangles, x.technique,
                     x.parts, x.maps, x.frame_ms, x.fps, x.shadow_ms, x.main_ms,
                     paper_fps_cell(x));
  }
  s += "\nFrame ms: wall time of one `Renderer::draw` into an offscreen framebuffer plus "
       "`glFinish`; FPS = 1000 / median frame ms. GPU pass times: medians of GL timestamp "
       "queries. The paper's FPS is for FSS (fuzzy) on an Intel i7-4790 and an NVIDIA GTX 960.\n";
  s += default_against_averaging(r);
  return s;
}

std::string bench_table(const BenchReport& r) {
  std::string s = fmt::format("{}\n{}\n", r.gl_renderer, r.cpu);
  s += fmt::format("{:<9} {:>10} {:>9} {:<14} {:>5} {:<8} {:>10} {:>8} {:>10} {:>10} {:>9}\n",
                   "model", "triangles", "casters", "tech", "parts", "maps", "frame ms", "fps",
                   "shadow ms", "main ms", "paper fps");
  for (const auto& x : r.rows)
    s += fmt::format("{:<9} {:>10} {:>9} {:<14} {:>5} {:<8} {:>10.2f} {:>8.2f} {:>10.2f} {:>10.2f} {:>9}\n",
                     x.model, x.triangles, x.caster_triangles, x.technique, x.parts, x.maps,
                     x.frame_ms, x.fps, x.shadow_ms, x.main_ms,
                     paper_fps_cell(x));
  return s;
}

}  // namespace fss
