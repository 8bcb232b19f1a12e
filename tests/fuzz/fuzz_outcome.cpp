// Fuzz target: a study's result record as the results store's `record` column holds it (and as
// an MPI worker sends it): auvdx::studies::decode_outcome. The input is tried twice: as given,
// and — when it is a JSON object — with its checksum recomputed, so the field checks behind the
// checksum are reached too. A record that is accepted must survive an encode/decode round trip
// bit for bit.
#include <cstring>
#include <nlohmann/json.hpp>

#include "auvdx/studies/study.hpp"
#include "fuzz_support.hpp"

namespace {

namespace st = auvdx::studies;

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

void decode_and_round_trip(const std::string& record) {
  const st::RunOutcome r = st::decode_outcome(record);
  const std::string again = st::encode_outcome(r);
  if (!auvdx::valid_utf8(again)) auvdx::fuzz::finding("encoded record is not UTF-8");
  const st::RunOutcome r2 = st::decode_outcome(again);
  if (r2.status != r.status || r2.reason != r.reason || !same_bits(r2.indices, r.indices) ||
      r2.retune.has_value() != r.retune.has_value() ||
      std::memcmp(&r2.diverged_at_s, &r.diverged_at_s, sizeof(double)) != 0) {
    auvdx::fuzz::finding("record changed in an encode/decode round trip");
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
  const std::string record = auvdx::fuzz::text(data, size);
  auvdx::fuzz::run(data, size, [&](const std::string&) { decode_and_round_trip(record); });
  // Bounded nesting before the target's own JSON parse (its destructor recurses).
  if (record.size() < 65536 && record.find("[[[[[[[[") == std::string::npos &&
      record.find("{\"\":{\"\":{") == std::string::npos) {
    const std::string fixed = with_checksum(record);
    if (!fixed.empty())
      auvdx::fuzz::run(data, size, [&](const std::string&) { decode_and_round_trip(fixed); });
  }
  return 0;
}
