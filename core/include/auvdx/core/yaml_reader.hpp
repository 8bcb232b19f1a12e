#pragma once
/// \file yaml_reader.hpp
/// The one strict reader of every auvdx YAML file (vehicle, gains, scenario, disturbance,
/// search space, paper table): every key read is checked for type and range, unknown keys
/// are rejected with the list of allowed ones, a key written without its unit gets a pointed
/// message, and every error is an InputError naming the file and the full key path. The
/// YAML library stays behind this interface (it is not a dependency of code that includes it):
/// none of its exceptions leaves a YamlReader function, only InputError does.
///
/// Every mapping the reader wraps (the top level, each child() and each children() element)
/// is checked when it is wrapped: each key must be a plain scalar name (a list, mapping or
/// null as a key is refused, naming the key path), valid UTF-8 and given once (YAML
/// libraries keep the first of two equal keys silently; here a repeated key is an error).
/// Every string returned (string(), choice(), keys()) is valid UTF-8, so nothing read here
/// can break a JSON writer later; file names given to from_file/from_string must be UTF-8 too.
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "auvdx/core/text.hpp"

namespace auvdx {

class YamlReader {
 public:
  /// A reader over the top-level mapping of a file; InputError if missing, not a regular
  /// file, malformed, or not a mapping.
  static YamlReader from_file(const std::string& path);
  /// The same over text; `name` stands for the file in messages.
  static YamlReader from_string(const std::string& text, const std::string& name);

  bool has(const std::string& key) const;
  /// A number in [lo, hi]; required unless `def` is given.
  double number(const std::string& key, double lo, double hi, std::optional<double> def = {});
  /// A number in (0, hi] (exclusive lower bound).
  double positive(const std::string& key, double hi, std::optional<double> def = {});
  std::string string(const std::string& key, std::optional<std::string> def = {});
  /// A string that must be one of `allowed`.
  std::string choice(const std::string& key, const std::vector<std::string>& allowed,
                     std::optional<std::string> def = {});
  bool boolean(const std::string& key, std::optional<bool> def = {});
  std::vector<double> numbers(const std::string& key, std::size_t min_size, std::size_t max_size);
  /// A list of strings (each valid UTF-8); empty when the key is absent.
  std::vector<std::string> strings(const std::string& key);
  /// A nested mapping; required unless `optional`.
  std::optional<YamlReader> child(const std::string& key, bool optional = false);
  /// A sequence of mappings.
  std::vector<YamlReader> children(const std::string& key, bool optional = false);
  /// The keys of this mapping, in file order.
  std::vector<std::string> keys() const;
  /// Marks a key as known without reading it (read elsewhere).
  void accept(const std::string& key);
  /// Rejects any key that was not read.
  void finish() const;

  const std::string& file() const { return file_; }
  std::string key_path(const std::string& key) const;
  [[noreturn]] void fail(const std::string& key, const std::string& problem) const;

  struct Node;  ///< the YAML library's node (private to the implementation)

 private:
  YamlReader(std::shared_ptr<const Node> node, std::string file, std::string path);
  /// number() and positive(): a number from lo (excluded when `lo_open`) to hi.
  double number_in(const std::string& key, double lo, double hi, bool lo_open,
                   std::optional<double> def);
  /// Refuses non-scalar, null, non-UTF-8 and repeated keys of this mapping.
  void check_keys() const;
  std::shared_ptr<const Node> node_;
  std::string file_, path_;
  std::set<std::string> read_;
};

}  // namespace auvdx
