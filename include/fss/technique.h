#pragma once
// Shadow techniques. Each is one file in src/techniques/ behind the Technique interface
// (src/techniques/technique.h); this header is what users see: the names.
#include <string>
#include <vector>

#include "fss/parameters.h"

namespace fss {

// Names accepted by [render] technique and --technique: "hard", "sampled", "fuzzy", "pcf",
// "pcss", and any technique registered since. ("reference", the ray tracer of
// fss/tools/reference.h, is a renderer of its own, not among them.)
std::vector<std::string> technique_names();
bool is_technique(const std::string& name);

// The technique keys of [render] (RenderOptions::technique_options): each technique reads its
// own (e.g. pcf_radius, fis) and checks their values; a key that no technique reads is an
// unknown key. Throws InputError naming the file, line and key.
void check_technique_parameters(const Parameters& options);

}  // namespace fss
