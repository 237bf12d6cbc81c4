// TOML scene files (docs/scene-format.md) onto the structs of fss/scene.h.
//
// Every bad input becomes one InputError of the form
//   scene.toml:12:5: light[2].samples: expected a positive integer, got -3
// naming the file, the line and column toml++ recorded for the offending node, the key path
// ([[object]] and [[light]] tables are numbered from 0 in order of appearance) and what was
// expected.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "scene/toml_guard.h"
#include "fss/error.h"
#include "fss/io.h"
#include "fss/lights.h"
#include "fss/scene.h"
#include "fss/parameters.h"
#include "fss/technique.h"

namespace fss {
namespace {

namespace fs = std::filesystem;

constexpr double kInf = std::numeric_limits<double>::infinity();

// An interval a number must lie in, and how to say so in a message.
struct Range {
  double lo = -kInf;
  double hi = kInf;
  bool lo_open = false;
  bool hi_open = false;
  std::string_view what = "a number";

  bool contains(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
};

constexpr Range kAnyNumber{};
constexpr Range kPositive{0.0, kInf, true, false, "a positive number"};
constexpr Range kNonNegative{0.0, kInf, false, false, "a non-negative number"};
constexpr Range kUnit{0.0, 1.0, false, false, "a number in [0, 1]"};
constexpr Range kFov{0.0, 180.0, true, true, "an angle in degrees in (0, 180)"};
constexpr Range kAngularDiameter{0.0, 180.0, false, true, "an angle in degrees in [0, 180)"};
constexpr Range kLodTexels{0.0, 8.0, false, false, "a number of texels in [0, 8]"};

std::string format_double(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::string s = fmt::format("{}", v);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

// The value as the user wrote it, for "got ..." in messages.
std::string describe(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::integer: return fmt::format("{}", n.as_integer()->get());
    case toml::node_type::floating_point: return format_double(n.as_floating_point()->get());
    case toml::node_type::string: return fmt::format("\"{}\"", n.as_string()->get());
    case toml::node_type::boolean: return n.as_boolean()->get() ? "true" : "false";
    case toml::node_type::array: {
      auto size = n.as_array()->size();
      return fmt::format("an array of {} element{}", size, size == 1 ? "" : "s");
    }
    case toml::node_type::table: return "a table";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    default: return "nothing";
  }
}

std::string format_vec(const float* v, int n) {
  std::string s = "[";
  for (int i = 0; i < n; ++i) s += (i ? ", " : "") + format_double(v[i]);
  return s + "]";
}

// Reads one TOML table: every key it knows through the typed getters, and rejects the rest.
class TableReader {
 public:
  // `path` prefixes keys in messages ("light[2]"); `title` names the table in "unknown key"
  // messages ("[[light]]").
  TableReader(const std::string& file, const fs::path& base_dir, const toml::table& table,
              std::string path, std::string title, const std::vector<std::string_view>& keys)
      : file_(file), base_dir_(base_dir), table_(table), path_(std::move(path)) {
    for (auto&& [key, value] : table) {
      bool known = false;
      for (auto k : keys) known = known || key.str() == k;
      if (!known)
        fail_at(key.source(), path_, fmt::format("unknown key '{}' in {}", key.str(), title));
    }
  }

  [[noreturn]] void fail_at(const toml::source_region& where, std::string_view key,
                            std::string_view message) const {
    throw InputError(fmt::format("{}:{}:{}: {}: {}", file_, where.begin.line,
                                 where.begin.column, key, message));
  }
  [[noreturn]] void fail(std::string_view key, std::string_view message) const {
    fail_at(where(key), full(key), message);
  }

  std::string full(std::string_view key) const {
    return path_.empty() ? std::string(key) : fmt::format("{}.{}", path_, key);
  }
  bool has(std::string_view key) const { return table_.get(key) != nullptr; }
  // Where the key was written, or the table itself when it is absent.
  const toml::source_region& where(std::string_view key) const {
    const toml::node* n = table_.get(key);
    return n ? n->source() : table_.source();
  }

  bool number(std::string_view key, float& out, const Range& range = kAnyNumber) const {
    const toml::node* n = table_.get(key);
    if (!n) return false;
    out = static_cast<float>(check_number(*n, full(key), range));
    return true;
  }

  bool number(std::string_view key, std::optional<float>& out, const Range& range) const {
    float v = 0.0f;
    if (!number(key, v, range)) return false;
    out = v;
    return true;
  }

  // An integer in [lo, hi]; `what` says so ("a positive integer").
  bool integer(std::string_view key, std::int64_t& out, std::int64_t lo, std::int64_t hi,
               std::string_view what) const {
    const toml::node* n = table_.get(key);
    if (!n) return false;
    const auto k = full(key);
    if (n->is_floating_point()) {
      double v = n->as_floating_point()->get();
      std::string hint = std::isfinite(v) && v == std::floor(v)
                             ? fmt::format(" (a float; write {:.0f})", v)
                             : std::string(" (a float)");
      fail_at(n->source(), k, fmt::format("expected {}, got {}{}", what, describe(*n), hint));
    }
    if (!n->is_integer())
      fail_at(n->source(), k, fmt::format("expected {}, got {}", what, describe(*n)));
    std::int64_t v = n->as_integer()->get();
    if (v < lo || v > hi) fail_at(n->source(), k, fmt::format("expected {}, got {}", what, v));
    out = v;
    return true;
  }

  // A positive integer, at most `hi` (said in the message when it is a real bound).
  bool positive_int(std::string_view key, int& out, int hi = std::numeric_limits<int>::max()) const {
    std::int64_t v = 0;
    const std::string what = hi == std::numeric_limits<int>::max()
                                 ? std::string("a positive integer")
                                 : fmt::format("a positive integer <= {}", hi);
    if (!integer(key, v, 1, hi, what)) return false;
    out = static_cast<int>(v);
    return true;
  }

  // The number of light parts n: `parts`, or `samples`, its older name, kept so that scenes
  // written before the rename load unchanged (docs/scene-format.md). Not both.
  bool parts(int& out) const {
    if (has("parts") && has("samples"))
      fail("samples", "expected `parts` or its alias `samples`, not both");
    // Bounded: each part is a shadow-map layer, and the part grid's cols * rows must not
    // overflow (UBSan found it wrapping for counts near 2^31).
    return positive_int(has("samples") ? "samples" : "parts", out, kMaxLightParts);
  }

  bool boolean(std::string_view key, bool& out) const {
    const toml::node* n = table_.get(key);
    if (!n) return false;
    if (!n->is_boolean())
      fail_at(n->source(), full(key),
              fmt::format("expected true or false, got {}", describe(*n)));
    out = n->as_boolean()->get();
    return true;
  }

  bool string(std::string_view key, std::string& out) const {
    const toml::node* n = table_.get(key);
    if (!n) return false;
    if (!n->is_string())
      fail_at(n->source(), full(key), fmt::format("expected a string, got {}", describe(*n)));
    out = n->as_string()->get();
    return true;
  }

  template <class E>
  bool choice(std::string_view key, E& out,
              std::initializer_list<std::pair<std::string_view, E>> options) const {
    std::string expected;
    for (auto& [name, value] : options)
      expected += fmt::format("{}\"{}\"", expected.empty() ? "" : ", ", name);
    const toml::node* n = table_.get(key);
    if (!n) return false;
    if (!n->is_string())
      fail_at(n->source(), full(key),
              fmt::format("expected one of {}, got {}", expected, describe(*n)));
    const std::string& s = n->as_string()->get();
    for (auto& [name, value] : options) {
      if (s == name) {
        out = value;
        return true;
      }
    }
    fail_at(n->source(), full(key), fmt::format("expected one of {}, got \"{}\"", expected, s));
  }

  // A path to an existing file, resolved against the scene's folder.
  bool file(std::string_view key, fs::path& out) const {
    const toml::node* n = table_.get(key);
    if (!n) return false;
    if (!n->is_string() || n->as_string()->get().empty())
      fail_at(n->source(), full(key),
              fmt::format("expected a file name, got {}", describe(*n)));
    fs::path p = fs::path(n->as_string()->get());
    if (p.is_relative()) p = base_dir_ / p;
    p = p.lexically_normal();
    std::error_code ec;
    if (!fs::is_regular_file(p, ec))
      fail_at(n->source(), full(key),
              fmt::format("file not found: {}", p.string()));
    out = p;
    return true;
  }

  // An array of exactly N numbers, each in `range`.
  template <int N>
  bool vec(std::string_view key, glm::vec<N, float>& out, const Range& range = kAnyNumber) const {
    const toml::node* n = table_.get(key);
    if (!n) return false;
    out = read_vec<N>(*n, full(key), range);
    return true;
  }

  template <int N>
  bool vec(std::string_view key, std::optional<glm::vec<N, float>>& out,
           const Range& range = kAnyNumber) const {
    glm::vec<N, float> v{0.0f};
    if (!vec<N>(key, v, range)) return false;
    out = v;
    return true;
  }

  // A vector that must not be zero, normalised.
  bool direction(std::string_view key, glm::vec3& out) const {
    if (!vec<3>(key, out)) return false;
    float len = glm::length(out);
    if (!(len > 1e-12f) || !std::isfinite(len))
      fail(key, fmt::format("expected a non-zero direction, got {}", format_vec(&out.x, 3)));
    out /= len;
    return true;
  }

  // An array of [x, y, z] points.
  bool points(std::string_view key, std::vector<glm::vec3>& out) const {
    const toml::node* n = table_.get(key);
    if (!n) return false;
    const auto k = full(key);
    if (!n->is_array())
      fail_at(n->source(), k,
              fmt::format("expected an array of [x, y, z] points, got {}", describe(*n)));
    const toml::array& a = *n->as_array();
    out.clear();
    for (std::size_t i = 0; i < a.size(); ++i)
      out.push_back(read_vec<3>(*a.get(i), fmt::format("{}[{}]", k, i), kAnyNumber));
    return true;
  }

  template <int N>
  glm::vec<N, float> read_vec(const toml::node& n, const std::string& key,
                              const Range& range) const {
    const std::string expected =
        range.what == kAnyNumber.what
            ? fmt::format("an array of {} numbers", N)
            : fmt::format("an array of {} numbers, each {}", N, range.what);
    if (!n.is_array())
      fail_at(n.source(), key, fmt::format("expected {}, got {}", expected, describe(n)));
    const toml::array& a = *n.as_array();
    if (a.size() != static_cast<std::size_t>(N))
      fail_at(n.source(), key, fmt::format("expected {}, got {}", expected, describe(n)));
    glm::vec<N, float> v{0.0f};
    for (int i = 0; i < N; ++i)
      v[i] = static_cast<float>(
          check_number(*a.get(static_cast<std::size_t>(i)), fmt::format("{}[{}]", key, i), range));
    return v;
  }

  double check_number(const toml::node& n, const std::string& key, const Range& range) const {
    double v = 0.0;
    if (n.is_floating_point())
      v = n.as_floating_point()->get();
    else if (n.is_integer())
      v = static_cast<double>(n.as_integer()->get());
    else
      fail_at(n.source(), key, fmt::format("expected {}, got {}", range.what, describe(n)));
    if (!std::isfinite(v))
      fail_at(n.source(), key, fmt::format("expected a finite number, got {}", describe(n)));
    // Finite doubles beyond float range would become inf once stored.
    if (std::abs(v) > static_cast<double>(std::numeric_limits<float>::max()))
      fail_at(n.source(), key, fmt::format("expected a finite number, got {} (too large)",
                                           describe(n)));
    if (!range.contains(v))
      fail_at(n.source(), key, fmt::format("expected {}, got {}", range.what, describe(n)));
    return v;
  }

  const toml::table& table() const { return table_; }

 private:
  const std::string& file_;
  const fs::path& base_dir_;
  const toml::table& table_;
  std::string path_;
};

class SceneReader {
 public:
  SceneReader(const std::string& name, const fs::path& base_dir)
      : name_(name), base_dir_(base_dir) {}

  Scene read(const toml::table& root) {
    Scene scene;
    scene.file = name_;
    for (auto&& [key, value] : root) {
      const std::string_view k = key.str();
      if (k == "render" || k == "camera" || k == "background" || k == "receiver" ||
          k == "ar" || k == "environment") {
        if (!value.is_table())
          fail_at(value.source(), k,
                  fmt::format("expected a table [{}], got {}", k, describe(value)));
      } else if (k == "object" || k == "light") {
        if (!value.is_array_of_tables())
          fail_at(value.source(), k,
                  fmt::format("expected an array of tables [[{}]], got {}", k,
                              value.is_table() ? std::string("a single table (write [[") +
                                                     std::string(k) + "]])"
                                               : describe(value)));
      } else if (value.is_table()) {
        fail_at(key.source(), k, fmt::format("unknown table [{}]", k));
      } else if (value.is_array_of_tables()) {
        fail_at(key.source(), k, fmt::format("unknown table [[{}]]", k));
      } else {
        fail_at(key.source(), k, fmt::format("unknown key '{}'", k));
      }
    }

    if (auto* t = root["render"].as_table()) scene.render = read_render(*t);
    if (auto* t = root["camera"].as_table()) scene.camera = read_camera(*t);
    if (auto* t = root["background"].as_table()) scene.background = read_background(*t);
    if (auto* t = root["receiver"].as_table()) scene.receiver = read_receiver(*t);
    if (auto* t = root["environment"].as_table()) scene.environment = read_environment(*t);
    if (auto* t = root["ar"].as_table()) { scene.ar = read_ar(*t); scene.ar.present = true; }
    if (auto* a = root["object"].as_array()) {
      for (std::size_t i = 0; i < a->size(); ++i)
        scene.objects.push_back(read_object(*a->get(i)->as_table(), i));
    }
    if (auto* a = root["light"].as_array()) {
      for (std::size_t i = 0; i < a->size(); ++i)
        scene.lights.push_back(read_light(*a->get(i)->as_table(), i));
    }
    if (scene.lights.empty() && scene.environment.image.empty()) {
      toml::source_region start;
      start.begin = {1, 1};
      fail_at(start, "light",
              "expected at least one [[light]] (or an [environment] image), got none");
    }
    return scene;
  }

 private:
  [[noreturn]] void fail_at(const toml::source_region& where, std::string_view key,
                            std::string_view message) const {
    throw InputError(fmt::format("{}:{}:{}: {}: {}", name_, where.begin.line, where.begin.column,
                                 key, message));
  }

  TableReader reader(const toml::table& t, std::string path, std::string title,
                     const std::vector<std::string_view>& keys) const {
    return TableReader(name_, base_dir_, t, std::move(path), std::move(title), keys);
  }

  RenderOptions read_render(const toml::table& t) const {
    // The keys every technique shares are read here; all others are kept, as written, for the
    // technique they belong to (fss/parameters.h), which reads and checks its own.
    static constexpr std::string_view kCommon[] = {
        "width", "height", "technique", "ambient", "shadow_map_size", "bias_slope",
        "bias_constant", "normal_offset", "shadow_filter", "parts", "samples",
        "reference_samples", "msaa", "shadow_lod", "shadow_cache", "coarse_receiver", "coarse_objects",
        "cluster_culling", "deferred_objects"};
    RenderOptions o;
    o.technique_options = Parameters("render", base_dir_);
    std::vector<std::string_view> keys(std::begin(kCommon), std::end(kCommon));
    for (auto&& [key, value] : t) {
      if (std::find(std::begin(kCommon), std::end(kCommon), key.str()) != std::end(kCommon))
        continue;
      keys.push_back(key.str());
      const auto& where = value.source();
      const std::string at = fmt::format("{}:{}:{}", name_, where.begin.line, where.begin.column);
      Parameters::Value v;
      if (auto* i = value.as_integer()) v = i->get();
      else if (auto* d = value.as_floating_point()) v = d->get();
      else if (auto* str = value.as_string()) v = str->get();
      else if (auto* b = value.as_boolean()) v = b->get();
      else
        fail_at(where, fmt::format("render.{}", key.str()),
                fmt::format("expected a number, string or boolean, got {}", describe(value)));
      o.technique_options.set(std::string(key.str()), std::move(v), at);
    }
    auto r = reader(t, "render", "[render]", keys);
    r.positive_int("width", o.width);
    r.positive_int("height", o.height);
    // "reference" is the ray-traced reference renderer (fss/tools/reference.h), not a GPU
    // technique; the file may still ask for it.
    if (r.string("technique", o.technique) && !is_technique(o.technique) &&
        o.technique != "reference") {
      std::string names;
      for (auto& n : technique_names())
        names += fmt::format("{}\"{}\"", names.empty() ? "" : ", ", n);
      r.fail("technique", fmt::format("expected one of {} or \"reference\", got \"{}\" (unknown technique)",
                                      names, o.technique));
    }
    r.number("ambient", o.ambient, kUnit);
    // Bounded as written; the renderer may still shrink a size the GL or the memory cap
    // cannot hold, with a warning.
    r.positive_int("shadow_map_size", o.shadow_map_size, kMaxShadowMapSize);
    r.number("bias_slope", o.bias_slope);
    r.number("bias_constant", o.bias_constant);
    r.number("normal_offset", o.normal_offset, kNonNegative);
    r.number("shadow_lod", o.shadow_lod, kLodTexels);
    r.boolean("shadow_cache", o.shadow_cache);
    r.boolean("coarse_receiver", o.coarse_receiver);
    r.boolean("coarse_objects", o.coarse_objects);
    r.boolean("cluster_culling", o.cluster_culling);
    r.boolean("deferred_objects", o.deferred_objects);
    r.string("shadow_filter", o.shadow_filter);
    if (r.has("shadow_filter") && o.shadow_filter != "bilinear" && o.shadow_filter != "nearest")
      r.fail("shadow_filter",
             fmt::format("expected one of \"bilinear\", \"nearest\", got \"{}\"", o.shadow_filter));
    int parts = 0;
    if (r.parts(parts)) o.parts = parts;
    // Rays per pixel and area light of the reference: bounded, or a typo is days of tracing.
    r.positive_int("reference_samples", o.reference_samples, kMaxReferenceSamples);
    o.msaa_set = r.positive_int("msaa", o.msaa);
    if (o.msaa_set && o.msaa != 1 && o.msaa != 2 && o.msaa != 4 && o.msaa != 8)
      r.fail("msaa", fmt::format("expected 1, 2, 4 or 8 samples per pixel, got {}", o.msaa));
    // Every other key must belong to some technique: each reads (and checks) its own.
    check_technique_parameters(o.technique_options);
    return o;
  }

  Camera read_camera(const toml::table& t) const {
    auto r = reader(t, "camera", "[camera]",
                    {"projection", "position", "target", "up", "fov_y", "half_height",
                     "near_plane", "far_plane", "intrinsics", "rvec", "tvec"});
    Camera c;
    r.choice<Camera::Projection>("projection", c.projection,
                                 {{"perspective", Camera::Projection::Perspective},
                                  {"orthographic", Camera::Projection::Orthographic}});
    r.vec<3>("position", c.position);
    r.vec<3>("target", c.target);
    r.direction("up", c.up);
    r.number("fov_y", c.fov_y, kFov);
    r.number("half_height", c.half_height, kPositive);
    r.number("near_plane", c.near_plane, kPositive);
    r.number("far_plane", c.far_plane, kPositive);
    if (!(c.far_plane > c.near_plane))
      r.fail(r.has("far_plane") ? "far_plane" : "near_plane",
             fmt::format("expected far_plane > near_plane, got near_plane {} and far_plane {}",
                         format_double(c.near_plane), format_double(c.far_plane)));
    if (r.has("intrinsics")) c.intrinsics = read_intrinsics(r, "pixels");
    r.vec<3>("rvec", c.rvec);
    r.vec<3>("tvec", c.tvec);
    if (!c.intrinsics) {
      // position/target/up only matter without intrinsics.
      glm::vec3 forward = c.target - c.position;
      float len = glm::length(forward);
      if (!(len > 1e-6f))
        r.fail(r.has("target") ? "target" : "position",
               fmt::format("the camera position and target must differ, both are {}",
                           format_vec(&c.position.x, 3)));
      if (glm::length(glm::cross(forward / len, c.up)) < 1e-6f)
        r.fail("up", fmt::format("up {} is parallel to the view direction (target - position)",
                                 format_vec(&c.up.x, 3)));
    }
    return c;
  }

  Background read_background(const toml::table& t) const {
    auto r = reader(t, "background", "[background]", {"image", "color"});
    Background b;
    r.file("image", b.image);
    r.vec<3>("color", b.color, kUnit);
    return b;
  }

  // intrinsics = [fx, fy, cx, cy] with positive focal lengths, in `unit`.
  template <class R>
  glm::vec4 read_intrinsics(R& r, const char* unit) const {
    glm::vec4 k{0.0f};
    r.template vec<4>("intrinsics", k);
    if (!(k.x > 0.0f) || !(k.y > 0.0f))
      r.fail("intrinsics", fmt::format("expected [fx, fy, cx, cy] with positive focal lengths fx "
                                       "and fy ({}), got {}", unit, format_vec(&k.x, 4)));
    return k;
  }

  Receiver read_receiver(const toml::table& t) const {
    auto r = reader(t, "receiver", "[receiver]",
                    {"point", "normal", "size", "fade", "enabled", "depth", "depth_kind", "depth_scale",
                     "focal_length", "baseline", "disparity_offset", "intrinsics", "stride",
                     "max_depth_jump", "fill_holes"});
    Receiver rc;
    r.vec<3>("point", rc.point);
    r.direction("normal", rc.normal);
    r.vec<2>("size", rc.size, kPositive);
    r.number("fade", rc.fade, kNonNegative);
    r.boolean("enabled", rc.enabled);
    // A receiver from a depth or disparity image (docs/depth.md).
    r.file("depth", rc.depth);
    r.choice<Receiver::DepthKind>("depth_kind", rc.depth_kind,
                                  {{"disparity", Receiver::DepthKind::Disparity},
                                   {"depth16", Receiver::DepthKind::Depth16}});
    r.number("depth_scale", rc.depth_scale, kPositive);
    r.number("focal_length", rc.focal_length, kPositive);
    r.number("baseline", rc.baseline, kPositive);
    r.number("disparity_offset", rc.disparity_offset);
    if (r.has("intrinsics")) rc.depth_intrinsics = read_intrinsics(r, "pixels of the depth image");
    r.positive_int("stride", rc.stride);
    r.number("max_depth_jump", rc.max_depth_jump, kNonNegative);
    r.boolean("fill_holes", rc.fill_holes);
    if (rc.depth.empty()) {
      for (auto key : {"depth_kind", "depth_scale", "focal_length", "baseline",
                       "disparity_offset", "intrinsics", "stride", "max_depth_jump", "fill_holes"})
        if (r.has(key)) r.fail(key, "only applies with depth = \"<depth or disparity image>\"");
    }
    return rc;
  }

  Environment read_environment(const toml::table& t) const {
    auto r = reader(t, "environment", "[environment]",
                    {"image", "count", "parts", "samples", "exposure", "rotation_deg", "background",
                     "ambient"});
    Environment e;
    if (!r.file("image", e.image))
      r.fail("image", "expected image = \"<equirectangular .exr or .hdr>\", got none");
    r.positive_int("count", e.count);
    r.parts(e.parts);
    r.number("exposure", e.exposure);
    r.number("rotation_deg", e.rotation_deg);
    r.boolean("background", e.background);
    r.boolean("ambient", e.ambient);
    return e;
  }

  // [ar] with its [ar.target] and [ar.smoothing] tables (docs/ar.md).
  ArOptions read_ar(const toml::table& t) const {
    auto r = reader(t, "ar", "[ar]",
                    {"image", "video", "intrinsics", "target", "smoothing", "lost_frames",
                     "margin", "fade", "undistort"});
    ArOptions a;
    r.file("image", a.image);
    r.file("video", a.video);
    if (r.has("image") && r.has("video"))
      r.fail("video", "expected either 'image' or 'video', got both");
    r.file("intrinsics", a.intrinsics);
    std::int64_t lost = 0;
    if (r.integer("lost_frames", lost, 0, 1000000, "a non-negative integer"))
      a.lost_frames = static_cast<int>(lost);
    r.number("margin", a.margin, kNonNegative);
    r.number("fade", a.fade, kNonNegative);
    r.boolean("undistort", a.undistort);
    for (const char* sub : {"target", "smoothing"}) {
      const toml::node* n = t.get(sub);
      if (n && !n->is_table())
        r.fail(sub, fmt::format("expected a table [ar.{}], got {}", sub, describe(*n)));
    }
    if (auto* tt = t["target"].as_table()) {
      auto g = reader(*tt, "ar.target", "[ar.target]",
                      {"type", "cols", "rows", "square", "marker", "separation", "dictionary"});
      ArTarget& tg = a.target;
      g.choice<ArTarget::Type>("type", tg.type,
                               {{"chessboard", ArTarget::Type::Chessboard},
                                {"aruco", ArTarget::Type::Aruco},
                                {"charuco", ArTarget::Type::Charuco}});
      g.positive_int("cols", tg.cols);
      g.positive_int("rows", tg.rows);
      const int min_side = tg.type == ArTarget::Type::Aruco ? 1 : 2;
      for (const char* k : {"cols", "rows"}) {
        const int v = std::string_view(k) == "cols" ? tg.cols : tg.rows;
        if (v < min_side || (tg.type != ArTarget::Type::Aruco && tg.cols * tg.rows < 6))
          g.fail(g.has(k) ? k : "type",
                 fmt::format("expected at least {} per side (and 6 corners in all) for a {}, "
                             "got cols {} and rows {}",
                             min_side, tg.type == ArTarget::Type::Chessboard ? "chessboard"
                                                                             : "charuco board",
                             tg.cols, tg.rows));
      }
      g.number("square", tg.square, kPositive);
      g.number("marker", tg.marker, kNonNegative);
      g.number("separation", tg.separation, kNonNegative);
      if (tg.type == ArTarget::Type::Charuco && tg.marker >= tg.square)
        g.fail("marker", fmt::format("expected a marker smaller than the square ({}), got {}",
                                     format_double(tg.square), format_double(tg.marker)));
      g.string("dictionary", tg.dictionary);
    }
    if (auto* st = t["smoothing"].as_table()) {
      auto g = reader(*st, "ar.smoothing", "[ar.smoothing]",
                      {"enabled", "min_cutoff", "beta", "d_cutoff"});
      g.boolean("enabled", a.smoothing.enabled);
      g.number("min_cutoff", a.smoothing.min_cutoff, kPositive);
      g.number("beta", a.smoothing.beta, kNonNegative);
      g.number("d_cutoff", a.smoothing.d_cutoff, kPositive);
    }
    return a;
  }

  Object read_object(const toml::table& t, std::size_t index) const {
    auto r = reader(t, fmt::format("object[{}]", index), "[[object]]",
                    {"mesh", "shape", "center", "radius", "size", "position", "rotation_deg",
                     "scale", "fit_height", "color", "cast_shadows"});
    Object o;
    const bool has_mesh = r.has("mesh"), has_shape = r.has("shape");
    if (has_mesh && has_shape)
      r.fail("shape", "expected either 'mesh' or 'shape', got both");
    if (!has_mesh && !has_shape)
      r.fail("mesh",
             "expected mesh = \"<file>\" or shape = \"sphere\" | \"box\" | \"plane\", got neither");
    if (has_mesh) {
      o.shape = Object::Shape::Mesh;
      r.file("mesh", o.mesh);
    } else {
      r.choice<Object::Shape>("shape", o.shape,
                              {{"sphere", Object::Shape::Sphere},
                               {"box", Object::Shape::Box},
                               {"plane", Object::Shape::Plane}});
    }
    r.vec<3>("center", o.center);
    r.number("radius", o.radius, kPositive);
    r.vec<3>("size", o.size, kPositive);
    r.vec<3>("position", o.position);
    r.vec<3>("rotation_deg", o.rotation_deg);
    r.number("scale", o.scale, kPositive);
    r.number("fit_height", o.fit_height, kPositive);
    o.color_set = r.vec<3>("color", o.color, kUnit);
    r.boolean("cast_shadows", o.cast_shadows);
    return o;
  }

  Light read_light(const toml::table& t, std::size_t index) const {
    auto r = reader(t, fmt::format("light[{}]", index), "[[light]]",
                    {"type", "center", "normal", "size", "radius", "angular_diameter_deg",
                     "positions", "parts", "samples", "pattern", "seed", "color", "intensity", "pixel"});
    Light l;
    r.choice<Light::Type>("type", l.type,
                          {{"rect", Light::Type::Rect},
                           {"disk", Light::Type::Disk},
                           {"point", Light::Type::Point},
                           {"directional", Light::Type::Directional},
                           {"points", Light::Type::Points}});
    r.vec<3>("center", l.center);
    r.direction("normal", l.normal);
    r.vec<2>("size", l.size, kPositive);
    r.number("radius", l.radius, kPositive);
    r.number("angular_diameter_deg", l.angular_diameter_deg, kAngularDiameter);
    r.points("positions", l.positions);
    if (l.type == Light::Type::Points && l.positions.empty())
      r.fail("positions", fmt::format("a \"points\" light needs positions, a non-empty array of "
                                      "[x, y, z], got {}",
                                      r.has("positions") ? "an empty array" : "none"));
    r.parts(l.parts);
    r.choice<Light::Pattern>("pattern", l.pattern,
                             {{"grid", Light::Pattern::Grid},
                              {"jittered", Light::Pattern::Jittered}});
    std::int64_t seed = 0;
    if (r.integer("seed", seed, 0, std::numeric_limits<unsigned>::max(),
                  "a non-negative integer below 2^32"))
      l.seed = static_cast<unsigned>(seed);
    r.vec<3>("color", l.color, kNonNegative);
    r.number("intensity", l.intensity, kNonNegative);
    r.vec<2>("pixel", l.pixel, kNonNegative);  // informational (fss light estimate)
    return l;
  }

  const std::string& name_;
  const fs::path& base_dir_;
};

}  // namespace

Scene parse_scene(const std::string& text, const std::string& name,
                  const std::filesystem::path& base_dir) {
  detail::check_toml_text(text, name);  // what toml++ 3.3 must not see (scene/toml_guard.h)
  toml::table root;
  try {
    root = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: {}", name, e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
  return SceneReader(name, base_dir).read(root);
}

Scene load_scene(const std::filesystem::path& file) {
  std::string text = read_text_file(file);
  Scene scene = parse_scene(text, file.string(), file.parent_path());
  scene.file = file;
  return scene;
}

}  // namespace fss
