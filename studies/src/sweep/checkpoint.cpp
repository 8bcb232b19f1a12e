// A sweep row's record (with its checksum), as the store's `record` column holds it
// (sweep/checkpoint.hpp).
#include "auvdx/studies/sweep/checkpoint.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/output.hpp"
#include "internal.hpp"

namespace auvdx::studies {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kSource = "store record";

std::string hex64(std::uint64_t h) {
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

json record_json(std::size_t row, const RowResult& r) {
  json j;
  j["row"] = row;
  j["status"] = to_string(r.status);
  j["diverged_at_s"] = r.diverged_at_s;
  j["reason"] = r.reason;
  j["indices"] = r.indices;
  if (r.tuned) {
    j["tuned_gains"] = r.tuned_gains;
    j["tune_start_cost"] = finite_or_null(r.tune_start_cost);
    j["tune_final_cost"] = finite_or_null(r.tune_final_cost);
    j["tune_evaluations"] = r.tune_evaluations;
    j["tune_termination"] = r.tune_termination;
  }
  return j;
}

RowResult result_from_json(const RecordReader& j, std::size_t n_indices) {
  RowResult r;
  r.status = parse_row_status(j.text("status"), kSource);
  r.diverged_at_s = j.number("diverged_at_s");
  r.reason = j.text("reason");
  r.indices = j.numbers("indices", r.status == RowStatus::kInfeasible ? 0 : n_indices);
  if (j.has("tuned_gains")) {
    r.tuned = true;
    r.tuned_gains = j.numbers("tuned_gains", kGainInfo.size());
    r.tune_start_cost = j.number("tune_start_cost", true);
    r.tune_final_cost = j.number("tune_final_cost", true);
    r.tune_evaluations = static_cast<long>(j.integer("tune_evaluations"));
    r.tune_termination = j.text("tune_termination");
  }
  return r;
}

}  // namespace

std::string format_checkpoint_record(std::size_t row, const RowResult& r) {
  json j = record_json(row, r);
  const std::string canonical = sweep_detail::safe_dump(j);
  j["checksum"] = hex64(fnv1a64(canonical));
  return sweep_detail::safe_dump(j);
}

CheckpointRecord parse_checkpoint_record(const std::string& line, std::size_t n_indices) {
  const RecordReader reader(line);
  json j = reader.object();
  const std::string sum = reader.text("checksum");
  j.erase("checksum");
  if (sum != hex64(fnv1a64(sweep_detail::safe_dump(j)))) {
    throw InputError(kSource, "checksum",
                     "does not match the record (edited or corrupted); allowed: records as "
                     "auvdx wrote them");
  }
  const long long row = reader.integer("row");
  if (row < 0) throw InputError(kSource, "row", "expected an integer ≥ 0");
  CheckpointRecord rec;
  rec.row = static_cast<std::size_t>(row);
  rec.result = result_from_json(reader, n_indices);
  return rec;
}

namespace sweep_detail {

std::string safe_dump(const json& j, int indent) {
  return j.dump(indent, ' ', false, json::error_handler_t::replace);
}

}  // namespace sweep_detail

}  // namespace auvdx::studies
