#pragma once
// The ground truth: a CPU ray tracer (Embree 3) that renders the same scene, camera and AOVs
// as the GPU renderer, with shadow = the fraction of each light's area that a point cannot
// see, estimated by stratified sampling of the light (exact for point lights). It is the
// reference every technique is measured against (fss eval, docs/evaluation.md).
#include <optional>

#include "fss/prepare.h"
#include "fss/renderer.h"
#include "fss/scene.h"

namespace fss {

struct ReferenceOptions {
  // Shadow rays per area light and pixel (stratified, jittered); unset = the scene's
  // [render] reference_samples. Point lights and point sets are always exact.
  std::optional<int> samples;
  unsigned seed = 1;        // fixed: the same scene and options give the same image
  bool progress = true;     // progress bar on stderr when it is a terminal
};

// Renders `scene` at its [render] size. The Frame has the same meaning as Renderer::render():
// shadow, visibility = 1 - shadow, distance (the GPU's normalisation, docs/fuzzy-system.md),
// mask and the composite with the GPU's shading model, plus Frame::receiver (which pixels see
// the receiver), which the GPU does not fill. Uses every core (TBB); the result does
// not depend on the number of threads (each pixel has its own random stream).
// It is a renderer of its own, not a GPU technique: it takes the same PreparedScene as
// fss::Renderer (fss/prepare.h), so both see the same lights, receiver and background.
Frame render_reference(const PreparedScene& scene, const ReferenceOptions& options = {});
// prepare_scene_with_environment(scene), then the above.
Frame render_reference(const Scene& scene, const ReferenceOptions& options = {});

}  // namespace fss
