#include "cli/render_job.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "fss/ar/environment.h"
#include "fss/context.h"
#include "fss/error.h"
#include "fss/fuzzy.h"
#include "fss/prepare.h"
#include "fss/io.h"
#include "fss/outputs/outputs.h"
#include "fss/tools/reference.h"
#include "fss/renderer.h"
#include "fss/technique.h"

namespace fss::cli {

void run_render_job(const RenderJob& job) {
  // Every argument is checked before the (slow) GL work, so bad input never costs a render.
  check_output_path(job.output, "-o");
  check_output_name("-o", job.output, OutputKind::Composite);
  const auto& names = aov_names();
  for (const auto& [name, file] : job.aovs) {
    if (std::find(names.begin(), names.end(), name) == names.end())
      throw InputError(fmt::format("--aov {}={}: unknown AOV '{}', expected one of {}", name, file,
                                   name, fmt::join(names, ", ")));
    check_output_path(file, "--aov " + name);
    check_output_name("--aov " + name, file, OutputKind::Aov);
  }
  // "reference" is the CPU ray tracer below, whether or not the GPU registry lists it.
  if (!job.technique.empty() && job.technique != "reference" && !is_technique(job.technique))
    throw InputError(fmt::format("--technique {}: expected one of {} or reference", job.technique,
                                 fmt::join(technique_names(), ", ")));

  Scene scene = job.scene ? *job.scene : load_scene(job.scene_file);
  // [ar] places the scene on a tracked photo or video, which only `fss ar` does; rendering it
  // here from [camera] alone would silently give a different picture.
  if (scene.ar.present)
    throw InputError(fmt::format(
        "{}: the scene has an [ar] table, which fss render does not use; composite it over its "
        "photo or video with `fss ar {} -o OUT`, or remove [ar] to render it from [camera]",
        scene.file.string(), scene.file.string()));
  if (!job.technique.empty()) scene.render.technique = job.technique;
  if (job.parts > 0) scene.render.parts = job.parts;
  if (!job.fis.empty()) {
    // A file is relative to the working directory here (not to the scene). Checked as the key is.
    scene.render.technique_options.set("fis", fis_value_from_command_line(job.fis), "--fis");
    check_technique_parameters(scene.render.technique_options);
  }

  // An output that is an input or another output would be lost: refused before any work.
  {
    std::vector<std::pair<std::string, std::filesystem::path>> outputs{{"-o", job.output}};
    for (const auto& [name, file] : job.aovs) outputs.emplace_back("--aov " + name, file);
    check_outputs_apart(outputs, scene_input_files(scene));
  }

  if (scene.render.technique == "reference") {
    // The CPU ray tracer: no GL, same outputs; its progress bar shows on a terminal.
    auto t0 = std::chrono::steady_clock::now();
    ReferenceOptions ro;
    ro.progress = true;
    Frame frame = render_reference(scene, ro);
    write_composite(frame, job.output);
    for (const auto& [name, file] : job.aovs) write_aov(frame, name, file);
    std::cout << job.output << "\n";
    if (job.print_stats)
      std::cout << fmt::format("technique        reference (Embree, {} rays per area light)\n"
                               "cpu time         {:.1f} ms\n",
                               scene.render.reference_samples,
                               std::chrono::duration<double, std::milli>(
                                   std::chrono::steady_clock::now() - t0).count());
    return;
  }

  HeadlessContext context;
  spdlog::info("GL: {}", context.description());
  Renderer renderer(prepare_scene_with_environment(scene));
  Frame frame = renderer.render();

  write_composite(frame, job.output);
  for (const auto& [name, file] : job.aovs) write_aov(frame, name, file);
  std::cout << job.output << "\n";

  if (job.print_stats) {
    const RenderStats& s = renderer.stats();
    std::cout << fmt::format(
        "technique        {}\n"
        "renderer         {}\n"
        "light parts      {} ({} layered path)\n"
        "shadow maps      {} x {}^2 DEPTH32F = {:.1f} MiB, casters cover {:.0f}% of each\n"
        "triangles        {} in the scene, {} drawn (shadow pass draws casters once per part)\n"
        "shadow casters   {} triangles per part of {} ({})\n"
        "camera pass      {} object triangles handed to the GL{}{}\n"
        "receiver         {}\n"
        "gpu shadow pass  {:.3f} ms\n"
        "gpu main pass    {:.3f} ms\n"
        "readback (cpu)   {:.3f} ms\n",
        s.technique, s.gl_renderer, s.parts, s.layered_path, s.parts, s.shadow_map_size,
        s.shadow_map_bytes / (1024.0 * 1024.0), 100.0 * s.map_coverage, s.scene_triangles,
        s.triangles_drawn, s.caster_triangles, s.caster_source_triangles,
        s.lod_tolerance > 0.0f
            ? fmt::format("level of detail within {:.3g} world units, {:.0f} ms", s.lod_tolerance, s.lod_ms)
            : std::string("level of detail off"),
        s.camera_triangles,
        s.camera_triangles < s.scene_triangles ? " (clusters out of view or turned away left out)" : "",
        s.deferred_objects ? "; objects shaded deferred, once a pixel" : "",
        fmt::format("{}{}",
                    s.shadow_region_w > 0.0f
                        ? fmt::format("technique run only in the {:.3g} x {:.3g} region a shadow can reach",
                                      s.shadow_region_w, s.shadow_region_h)
                        : std::string("technique run on every pixel"),
                    s.coarse_receiver ? ", at half resolution first (render.coarse_receiver)" : ""),
        s.gpu.shadow_ms, s.gpu.main_ms, s.gpu.readback_ms);
  }
}

}  // namespace fss::cli
