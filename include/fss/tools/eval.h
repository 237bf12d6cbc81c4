#pragma once
// Measuring techniques against the ray-traced reference (fss/reference.h): image metrics on
// the shadow AOV and the `fss eval` runner (docs/evaluation.md).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "fss/renderer.h"
#include "fss/scene.h"

namespace fss {

// RMSE over one set of pixels and over its penumbra part.
struct RegionErrors {
  double rmse = 0.0, penumbra_rmse = 0.0;  // 0 when the set (or its penumbra) is empty
  std::size_t pixels = 0, penumbra_pixels = 0;
  double far_max_error = 0.0;  // as ShadowMetrics::far_max_error, over this set
};

// Errors of a shadow image against the reference's, over the reference's receiving pixels
// (mask 1). The penumbra is where the reference is strictly between 0 and 1.
struct ShadowMetrics {
  double rmse = 0.0;           // root mean square error over receiving pixels
  double penumbra_rmse = 0.0;  // the same over the reference's penumbra (0 when it has none)
  double max_error = 0.0;      // largest absolute error over receiving pixels
  // Largest absolute error where the reference is exactly lit or exactly umbra and no
  // penumbra pixel of it lies within kFarFromPenumbra pixels: lit must stay lit and umbra
  // umbra away from every penumbra (a technique's blur may reach into the next pixels).
  double far_max_error = 0.0;
  static constexpr int kFarFromPenumbra = 2;
  double ssim = 1.0;           // mean SSIM (Wang et al. 2004) over receiving pixels
  std::size_t pixels = 0, penumbra_pixels = 0;
  // The same pixels split by what they show, from the reference's receiver mask
  // (Frame::receiver): the ground that catches the shadow, and the objects themselves
  // (self-shadowing, terminator). Each pixel is in exactly one of them, so their pixel counts
  // add up to the totals; both stay empty when the reference has no receiver mask.
  RegionErrors receiver, object;
};

// RMSE of a - b over the pixels where mask is nonzero (every pixel when mask is empty).
double rmse(const std::vector<float>& a, const std::vector<float>& b,
            const std::vector<std::uint8_t>& mask = {});
// Mean SSIM of two w x h images with values in [0, 1] (dynamic range L = 1), Wang, Bovik,
// Sheikh, Simoncelli 2004: 11x11 Gaussian window, sigma 1.5, K1 = 0.01, K2 = 0.03, averaged
// over the pixels where mask is nonzero (all when empty).
double ssim(const std::vector<float>& a, const std::vector<float>& b, int w, int h,
            const std::vector<std::uint8_t>& mask = {});
ShadowMetrics compare_shadow(const Frame& reference, const Frame& test);
// Same, with the test given as a bare shadow image of the reference's size.
ShadowMetrics compare_shadow(const Frame& reference, const std::vector<float>& shadow);

// "name[:parts][@fis-file]", e.g. "sampled:64", "fuzzy:16@fis/fitted.fll".
struct TechniqueSpec {
  std::string label;    // as written
  std::string name;     // a technique name (fss/technique.h)
  int parts = 0;        // light parts override, 0 = the scene's
  std::string fis;      // fuzzy system override, empty = the scene's
};
// Throws InputError for a malformed spec or unknown technique.
TechniqueSpec parse_technique_spec(const std::string& spec);

// The reference of `scene` with `samples` rays per area light and random `seed`
// (ReferenceOptions::seed), read from `cache_dir` when a file there was made from the same
// scene text, meshes, sample count and seed, else rendered and stored there (atomically).
// `reused` says which.
Frame cached_reference(const Scene& scene, int samples, const std::filesystem::path& cache_dir,
                       bool* reused = nullptr, unsigned seed = 1);
// The reference's own noise, from two references of the same scene with different seeds:
// their errors are independent with equal spread, so RMSE(a, b) / sqrt(2) estimates the RMSE
// of either one against the exact blocked fraction. Reported as ShadowMetrics fields (rmse,
// penumbra_rmse, receiver, object; over a's pixels and penumbra); max_error and ssim are a's
// against b's, not divided.
ShadowMetrics reference_noise(const Frame& a, const Frame& b);

struct EvalOptions {
  std::vector<std::filesystem::path> scenes;
  std::vector<std::string> techniques = {"hard", "pcf", "pcss", "sampled:16", "sampled:64", "fuzzy:16"};
  std::optional<int> reference_samples;  // unset = each scene's [render] reference_samples
  std::filesystem::path out;             // folder for results, heat maps, plots, cache
  int frames = 20;                       // timed frames per technique (median taken)
  int warmup = 3;                        // untimed frames first
  bool plots = true;                     // quality-versus-time PNGs through gnuplot
  // Also render each reference with a second seed and report its noise (reference_noise):
  // results.md's scene headings and reference_noise.csv. Doubles the reference time.
  bool reference_noise = false;
  // Overrides every scene's render.shadow_lod (texels; 0 = full casters) for the GPU
  // techniques, to measure what the shadow level of detail changes. The reference is exact.
  std::optional<float> shadow_lod;
  // Scores the frame after a camera-only change instead of the first: the maps reused and the
  // technique's output read from the shadow cache (render.shadow_cache, docs/rendering.md).
  bool reused = false;
};

struct EvalRow {
  std::string scene;       // file stem
  std::string technique;   // spec label
  int parts = 0;           // shadow maps (parts) the technique used
  ShadowMetrics metrics;
  double gpu_ms = 0.0;     // median of shadow + main pass GPU time
  double shadow_ms = 0.0;  // median of the shadow pass alone (maps and their by-products)
  double main_ms = 0.0;    // median of the main pass alone
};

// Renders and measures everything, writes results.csv, results.md (and reference_noise.csv
// when asked), heat maps
// (<scene>-<technique>-error.png) and plots (<scene>-quality-time.png) into options.out.
// Needs a current GL context (fss::HeadlessContext).
std::vector<EvalRow> run_eval(const EvalOptions& options);

// Temporal stability on a video with known poses (`fss eval SCENE --video CLIP`,
// docs/ar.md "Temporal stability"): on the clip's longest still stretch (frames whose true
// pose equals the one before), the pose jitter of a projected board corner, raw and smoothed,
// and per technique the shadow flicker: the mean absolute frame-to-frame change of the shadow
// AOV over receiver pixels (there the truth does not change while the camera stands still).
struct TemporalOptions {
  Scene scene;                         // an AR scene (with [ar]); its technique is replaced
  std::filesystem::path video, truth;  // the clip and its true poses (fss ar synth-video)
  std::filesystem::path out;           // folder: temporal.md, temporal.csv
  std::vector<std::string> techniques = {"hard", "pcss", "sampled:16", "fuzzy:16"};
};
struct PoseJitter {
  double rms_px = 0.0;        // RMS distance of the projected corner from its mean
  double step_px = 0.0;       // mean frame-to-frame motion of the projected corner
  double bias_px = 0.0;       // distance of its mean from the true projection
};
struct TemporalRow {
  std::string technique;
  double flicker_raw = 0.0, flicker_smoothed = 0.0;  // mean |shadow(t) - shadow(t-1)|
  double flicker_true = 0.0;  // the same drawn with the true pose (the technique's own noise)
  std::size_t pixels = 0;     // receiver pixels per frame pair, on average
};
struct TemporalResult {
  int still_from = 0, still_to = 0;  // the still stretch [from, to) in frames
  PoseJitter raw, smoothed;
  std::vector<TemporalRow> rows;
};
// Needs a current GL context. Throws InputError for a clip without a still stretch of 3
// frames, a truth file that does not match the clip, or a scene without [ar].
TemporalResult run_temporal_eval(const TemporalOptions& options);


}  // namespace fss
