#include <functional>
#include <map>

#include <fmt/format.h>

#include "fss/error.h"
#include "fss/technique.h"
#include "techniques/technique.h"

namespace fss {

std::unique_ptr<Technique> make_hard_technique(const Parameters&);
std::unique_ptr<Technique> make_sampled_technique(const Parameters&);
std::unique_ptr<Technique> make_fuzzy_technique(const Parameters&);
std::unique_ptr<Technique> make_pcf_technique(const Parameters&);
std::unique_ptr<Technique> make_pcss_technique(const Parameters&);

namespace {
using Factory = std::function<std::unique_ptr<Technique>(const Parameters&)>;
const std::map<std::string, Factory>& registry() {
  static const std::map<std::string, Factory> r = {
      {"hard", make_hard_technique},
      {"sampled", make_sampled_technique},
      {"fuzzy", make_fuzzy_technique},
      {"pcf", make_pcf_technique},
      {"pcss", make_pcss_technique},
  };
  return r;
}
}  // namespace

std::vector<std::string> technique_names() {
  std::vector<std::string> names;
  for (auto& [k, v] : registry()) names.push_back(k);
  return names;
}

bool is_technique(const std::string& name) { return registry().count(name) > 0; }

std::unique_ptr<Technique> make_technique(const std::string& name, const Parameters& options) {
  auto it = registry().find(name);
  if (it == registry().end() && name == "reference")
    throw InputError("technique 'reference' is the CPU ray-traced reference renderer "
                     "(fss::render_reference in fss/tools/reference.h), not a GPU technique");
  if (it == registry().end())
    throw InputError(fmt::format("unknown technique '{}': expected one of {}", name,
                                 fmt::join(technique_names(), ", ")));
  return it->second(options);
}

void check_technique_parameters(const Parameters& options) {
  options.forget_reads();
  // Making a technique reads and checks its keys and does no GL work.
  for (const auto& [name, make] : registry()) make(options);
  const std::vector<std::string> unread = options.unread();
  options.forget_reads();
  if (!unread.empty())
    options.fail(unread.front(), fmt::format("unknown key '{}' in [render]", unread.front()));
}

}  // namespace fss
