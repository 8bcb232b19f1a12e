#pragma once
/// \file requirement.hpp
/// What a designer asks of a run: requirements on its indices, written one way everywhere —
/// `INDEX<=VALUE` (also `<`, `>=`, `>`), given as `--require` on every command and as
/// `requirements:` (a list of such strings) in a scenario or study file. A run meets its
/// requirements when every one holds; an index that is NaN meets none. Whether a diverged or
/// infeasible run meets them is the studies' concern (a diverged run never does).
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "auvdx/core/metrics.hpp"

namespace auvdx {

/// The comparison of a requirement, in the order of kComparisonText.
enum class Comparison : unsigned char { kLess, kAtMost, kAtLeast, kGreater };

/// One requirement: index `op` value.
struct Requirement {
  IndexId index = IndexId::kRmsEL;
  Comparison op = Comparison::kAtMost;
  double value = 0;

  /// Whether an index value meets the requirement; NaN never does.
  bool holds(double x) const;
  /// As written on a command line, the value in the shortest text that reads back to the
  /// same double: "RMS_e_L<=1.2" (with `gap` " ": "RMS_e_L <= 1.2").
  std::string text(const char* gap = "") const;
  /// As read in a sentence, with the index's label and unit: "RMS ‖e_L‖ ≤ 1.2 m".
  std::string sentence() const;
  /// The opposite comparison as it reads when the requirement is broken: "RMS_e_L > 1.2".
  std::string broken_text() const;
  bool operator==(const Requirement&) const = default;
};

/// Parses one requirement. Spaces around the index, the operator and the value are allowed;
/// the index must be one of kIndexInfo's names and the value a finite number. InputError(source,
/// key, …) otherwise, naming what was written, the grammar and every index name.
Requirement parse_requirement(std::string_view text, const std::string& source,
                              const std::string& key);

/// A set of requirements that must all hold. Adding the same requirement twice, or two that no
/// value can meet together (RMS_e_L<=1 and RMS_e_L>2), is an InputError naming both.
struct Requirements {
  std::vector<Requirement> all;

  bool empty() const { return all.empty(); }
  /// Whether every requirement holds for `values` (indexed by index_position).
  bool hold(const std::array<double, kIndexCount>& values) const;
  /// Whether every requirement holds for `values` (indexed by index_position; a value missing
  /// from a shorter vector fails).
  bool hold(const std::vector<double>& values) const;
  /// "RMS_e_L<=1.2 RMS_e_A<=0.2" joined by `sep`, as written.
  std::string text(const std::string& sep = ", ") const;
  /// "RMS ‖e_L‖ ≤ 1.2 m and RMS ‖e_A‖ ≤ 0.2 rad" ("no requirement" when empty).
  std::string sentence() const;
  /// Adds one, refusing duplicates and contradictions (InputError(source, key, …)).
  void add(const Requirement& r, const std::string& source, const std::string& key);
};

/// Parses every text in order (each named `key` in `source`) into one set.
Requirements parse_requirements(const std::vector<std::string>& texts, const std::string& source,
                                const std::string& key);

/// The requirement an old `--threshold ARG` meant — "INDEX=VALUE" or "INDEX<=VALUE", both
/// INDEX ≤ VALUE — and the sentence telling the user what to write instead, e.g.
/// "--threshold is deprecated and goes in the next release; write --require 'RMS_e_L<=1.2'".
struct DeprecatedThreshold {
  Requirement requirement;
  std::string message;
};
DeprecatedThreshold parse_deprecated_threshold(const std::string& arg, const std::string& flag);

}  // namespace auvdx
