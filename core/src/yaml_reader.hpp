#pragma once
// Strict reader over a YAML mapping: every key read is checked for type and range, unknown
// keys are rejected with the list of allowed ones, and every error names the file and the
// full key path. Private to core.
#include <yaml-cpp/yaml.h>

#include <optional>
#include <set>
#include <string>
#include <vector>

namespace auvdx::detail {

/// Loads a YAML file; InputError if missing or malformed.
YAML::Node load_yaml_file(const std::string& path);
YAML::Node load_yaml_string(const std::string& text, const std::string& name);

class Reader {
 public:
  Reader(YAML::Node node, std::string file, std::string path);

  bool has(const std::string& key) const;
  /// A number in [lo, hi]; required unless `def` is given.
  double number(const std::string& key, double lo, double hi, std::optional<double> def = {});
  /// A number in (lo, hi] (exclusive lower bound).
  double positive(const std::string& key, double hi, std::optional<double> def = {});
  std::string string(const std::string& key, std::optional<std::string> def = {});
  /// A string that must be one of `allowed`.
  std::string choice(const std::string& key, const std::vector<std::string>& allowed,
                     std::optional<std::string> def = {});
  bool boolean(const std::string& key, std::optional<bool> def = {});
  std::vector<double> numbers(const std::string& key, std::size_t min_size, std::size_t max_size);
  /// A nested mapping; required unless `optional`.
  std::optional<Reader> child(const std::string& key, bool optional = false);
  /// A sequence of mappings.
  std::vector<Reader> children(const std::string& key, bool optional = false);
  /// Marks a key as known without reading it (read elsewhere).
  void accept(const std::string& key);
  /// Rejects any key that was not read.
  void finish() const;

  const std::string& file() const { return file_; }
  std::string key_path(const std::string& key) const;
  [[noreturn]] void fail(const std::string& key, const std::string& problem) const;
  const YAML::Node& node() const { return node_; }

 private:
  YAML::Node get(const std::string& key) const;
  YAML::Node node_;
  std::string file_, path_;
  std::set<std::string> read_;
};

}  // namespace auvdx::detail
