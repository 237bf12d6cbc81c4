#pragma once
// Parameters that a component reads itself: the keys of a scene-file table that belong to one
// technique (pcf_radius, the fuzzy system, ...) are kept here as written, with where they were
// written, and each technique asks for its own when it is made (the way pbrt-v4's
// `Create(const ParameterDictionary&)` does). The scene parser does not know them; it only
// checks that some technique reads every key (fss::check_technique_parameters), so a typo is
// still an error that names the file, line and key.
#include <cstdint>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace fss {

class Parameters {
 public:
  using Value = std::variant<bool, std::int64_t, double, std::string>;

  Parameters() = default;
  // `table` prefixes keys in messages ("render" gives "render.pcf_radius"); relative file
  // names are resolved against `base_dir` (the scene file's folder).
  Parameters(std::string table, std::filesystem::path base_dir);

  // Sets (or replaces) a value; `where` is "file:line:column" when it came from a file.
  void set(const std::string& key, Value value, std::string where = {});
  bool has(const std::string& key) const;
  void erase(const std::string& key);
  std::vector<std::string> keys() const;  // sorted

  // Typed reads: the value, or `fallback` when the key is absent. A value of the wrong type or
  // outside [lo, hi] throws InputError "file:line:col: table.key: expected <what>, got ...".
  double number(const std::string& key, double fallback, double lo, double hi,
                std::string_view what) const;
  int integer(const std::string& key, int fallback, int lo, int hi, std::string_view what) const;
  std::string string(const std::string& key, const std::string& fallback = {}) const;
  // A file name, resolved against the base folder; it must exist. Empty when absent.
  std::filesystem::path file(const std::string& key) const;

  [[noreturn]] void fail(const std::string& key, std::string_view message) const;

  // Keys that no typed read has asked for, in sorted order.
  std::vector<std::string> unread() const;
  void forget_reads() const { read_.clear(); }

  bool operator==(const Parameters& other) const;

 private:
  struct Entry {
    Value value;
    std::string where;
    bool operator==(const Entry&) const = default;
  };
  const Entry* find(const std::string& key) const;
  std::string full(const std::string& key) const;

  std::string table_;
  std::filesystem::path base_dir_;
  std::map<std::string, Entry> entries_;
  mutable std::set<std::string> read_;
};

}  // namespace fss
