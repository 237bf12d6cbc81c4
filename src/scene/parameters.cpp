// fss::Parameters (fss/parameters.h): values as written, read by the component they belong to.
#include "fss/parameters.h"

#include <cmath>

#include <fmt/format.h>

#include "fss/error.h"

namespace fss {

namespace {
// The value as the user wrote it, for "got ..." in messages (as the scene parser says it).
std::string describe(const Parameters::Value& v) {
  if (auto* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  if (auto* i = std::get_if<std::int64_t>(&v)) return fmt::format("{}", *i);
  if (auto* d = std::get_if<double>(&v)) {
    if (std::isnan(*d)) return "nan";
    if (std::isinf(*d)) return *d > 0 ? "inf" : "-inf";
    std::string s = fmt::format("{}", *d);
    if (s.find_first_of(".e") == std::string::npos) s += ".0";
    return s;
  }
  return fmt::format("\"{}\"", std::get<std::string>(v));
}
}  // namespace

Parameters::Parameters(std::string table, std::filesystem::path base_dir)
    : table_(std::move(table)), base_dir_(std::move(base_dir)) {}

void Parameters::set(const std::string& key, Value value, std::string where) {
  entries_[key] = Entry{std::move(value), std::move(where)};
}

bool Parameters::has(const std::string& key) const { return entries_.count(key) > 0; }

void Parameters::erase(const std::string& key) { entries_.erase(key); }

std::vector<std::string> Parameters::keys() const {
  std::vector<std::string> k;
  for (auto& [key, e] : entries_) k.push_back(key);
  return k;
}

const Parameters::Entry* Parameters::find(const std::string& key) const {
  auto it = entries_.find(key);
  if (it == entries_.end()) return nullptr;
  read_.insert(key);
  return &it->second;
}

std::string Parameters::full(const std::string& key) const {
  return table_.empty() ? key : fmt::format("{}.{}", table_, key);
}

void Parameters::fail(const std::string& key, std::string_view message) const {
  auto it = entries_.find(key);
  const std::string where = it == entries_.end() ? std::string() : it->second.where;
  throw InputError(where.empty() ? fmt::format("{}: {}", full(key), message)
                                 : fmt::format("{}: {}: {}", where, full(key), message));
}

double Parameters::number(const std::string& key, double fallback, double lo, double hi,
                          std::string_view what) const {
  const Entry* e = find(key);
  if (!e) return fallback;
  double v = 0.0;
  if (auto* d = std::get_if<double>(&e->value)) v = *d;
  else if (auto* i = std::get_if<std::int64_t>(&e->value)) v = static_cast<double>(*i);
  else fail(key, fmt::format("expected {}, got {}", what, describe(e->value)));
  if (!(v >= lo && v <= hi)) fail(key, fmt::format("expected {}, got {}", what, describe(e->value)));
  return v;
}

int Parameters::integer(const std::string& key, int fallback, int lo, int hi,
                        std::string_view what) const {
  const Entry* e = find(key);
  if (!e) return fallback;
  if (auto* d = std::get_if<double>(&e->value)) {
    const std::string hint = std::isfinite(*d) && *d == std::floor(*d)
                                 ? fmt::format(" (a float; write {:.0f})", *d)
                                 : std::string(" (a float)");
    fail(key, fmt::format("expected {}, got {}{}", what, describe(e->value), hint));
  }
  auto* i = std::get_if<std::int64_t>(&e->value);
  if (!i) fail(key, fmt::format("expected {}, got {}", what, describe(e->value)));
  if (*i < lo || *i > hi) fail(key, fmt::format("expected {}, got {}", what, *i));
  return static_cast<int>(*i);
}

std::string Parameters::string(const std::string& key, const std::string& fallback) const {
  const Entry* e = find(key);
  if (!e) return fallback;
  auto* s = std::get_if<std::string>(&e->value);
  if (!s) fail(key, fmt::format("expected a string, got {}", describe(e->value)));
  return *s;
}

std::filesystem::path Parameters::file(const std::string& key) const {
  const Entry* e = find(key);
  if (!e) return {};
  auto* s = std::get_if<std::string>(&e->value);
  if (!s || s->empty()) fail(key, fmt::format("expected a file name, got {}", describe(e->value)));
  std::filesystem::path p(*s);
  if (p.is_relative() && !base_dir_.empty()) p = base_dir_ / p;
  p = p.lexically_normal();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(p, ec)) fail(key, fmt::format("file not found: {}", p.string()));
  return p;
}

std::vector<std::string> Parameters::unread() const {
  std::vector<std::string> out;
  for (auto& [key, e] : entries_)
    if (!read_.count(key)) out.push_back(key);
  return out;
}

bool Parameters::operator==(const Parameters& o) const {
  return table_ == o.table_ && base_dir_ == o.base_dir_ && entries_ == o.entries_;
}

}  // namespace fss
