// Fuzz target: the sweep's checkpoint store (auvdx::studies::parse_checkpoint for the whole
// text, parse_checkpoint_record for its first line). The first line is tried twice: as
// given, and — when it is a JSON object — with its checksum recomputed, so the field checks
// behind the checksum are reached too. A record that is accepted must survive a
// format/parse round trip.
#include <nlohmann/json.hpp>

#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/sweep/checkpoint.hpp"
#include "fuzz_support.hpp"

namespace {

namespace st = auvdx::studies;

void parse_and_round_trip(const std::string& line, std::size_t n_indices) {
  const st::CheckpointRecord r = st::parse_checkpoint_record(line, n_indices);
  const std::string again = st::format_checkpoint_record(r.row, r.result);
  if (!auvdx::valid_utf8(again)) auvdx::fuzz::finding("formatted record is not UTF-8");
  const st::CheckpointRecord r2 = st::parse_checkpoint_record(again, n_indices);
  if (r2.row != r.row || r2.result.status != r.result.status ||
      r2.result.indices.size() != r.result.indices.size() || r2.result.tuned != r.result.tuned) {
    auvdx::fuzz::finding("record changed in a format/parse round trip");
  }
}

/// `line` with "checksum" set to the one a writer would have computed; empty if `line` is
/// not a JSON object.
std::string with_checksum(const std::string& line) {
  nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return {};
  j.erase("checksum");
  const auto dump = [](const nlohmann::json& x) {
    return x.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  };
  char sum[20];
  std::snprintf(sum, sizeof sum, "%016llx", static_cast<unsigned long long>(st::fnv1a64(dump(j))));
  j["checksum"] = sum;
  return dump(j);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::size_t n_indices = auvdx::Indices::names().size();
  const std::string t = auvdx::fuzz::text(data, size);
  const std::string line = t.substr(0, t.find('\n'));
  auvdx::fuzz::run(data, size, [&](const std::string&) {
    const st::CheckpointContents all = st::parse_checkpoint(t, 64, n_indices);
    if (all.records.size() > 64) auvdx::fuzz::finding("more records than rows");
  });
  auvdx::fuzz::run(data, size, [&](const std::string&) { parse_and_round_trip(line, n_indices); });
  // Bounded nesting before the target's own JSON parse (its destructor recurses).
  if (line.size() < 65536 && line.find("[[[[[[[[") == std::string::npos &&
      line.find("{\"\":{\"\":{") == std::string::npos) {
    const std::string fixed = with_checksum(line);
    if (!fixed.empty()) {
      auvdx::fuzz::run(data, size,
                       [&](const std::string&) { parse_and_round_trip(fixed, n_indices); });
    }
  }
  return 0;
}
