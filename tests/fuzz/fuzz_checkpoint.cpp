// Fuzz target: a sweep row record as the results store's `record` column holds it
// (auvdx::studies::parse_checkpoint_record; the input is the column value). The input is tried
// twice: as given, and — when it is a JSON object — with its checksum recomputed, so the field
// checks behind the checksum are reached too. A record that is accepted must survive a
// format/parse round trip.
#include <nlohmann/json.hpp>

#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/sweep/checkpoint.hpp"
#include "fuzz_support.hpp"

namespace {

namespace st = auvdx::studies;

void parse_and_round_trip(const std::string& record, std::size_t n_indices) {
  const st::CheckpointRecord r = st::parse_checkpoint_record(record, n_indices);
  const std::string again = st::format_checkpoint_record(r.row, r.result);
  if (!auvdx::valid_utf8(again)) auvdx::fuzz::finding("formatted record is not UTF-8");
  const st::CheckpointRecord r2 = st::parse_checkpoint_record(again, n_indices);
  if (r2.row != r.row || r2.result.status != r.result.status ||
      r2.result.indices.size() != r.result.indices.size() || r2.result.tuned != r.result.tuned) {
    auvdx::fuzz::finding("record changed in a format/parse round trip");
  }
}

/// `record` with "checksum" set to the one a writer would have computed; empty if `record` is
/// not a JSON object.
std::string with_checksum(const std::string& record) {
  nlohmann::json j = nlohmann::json::parse(record, nullptr, false);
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
  const std::string record = auvdx::fuzz::text(data, size);
  auvdx::fuzz::run(data, size,
                   [&](const std::string&) { parse_and_round_trip(record, n_indices); });
  // Bounded nesting before the target's own JSON parse (its destructor recurses).
  if (record.size() < 65536 && record.find("[[[[[[[[") == std::string::npos &&
      record.find("{\"\":{\"\":{") == std::string::npos) {
    const std::string fixed = with_checksum(record);
    if (!fixed.empty()) {
      auvdx::fuzz::run(data, size,
                       [&](const std::string&) { parse_and_round_trip(fixed, n_indices); });
    }
  }
  return 0;
}
