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
constexpr std::size_t kMaxRecordBytes = 1 << 20;
constexpr int kMaxRecordDepth = 4;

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

/// Deepest nesting of arrays/objects outside strings (bounded work for any text).
int nesting_depth(const std::string& s) {
  int depth = 0, deepest = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (in_string) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return deepest;
}

const json& field(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end()) throw InputError(kSource, key, "missing in a row record");
  return *it;
}

double number_or_nan(const json& j, const char* key) {
  const json& v = field(j, key);
  if (v.is_null()) return NAN;
  if (!v.is_number()) throw InputError(kSource, key, "expected a number or null");
  return v.get<double>();
}

std::vector<double> numbers(const json& j, const char* key) {
  const json& v = field(j, key);
  if (!v.is_array()) throw InputError(kSource, key, "expected an array of numbers");
  std::vector<double> out;
  for (const json& x : v) {
    if (!x.is_number()) throw InputError(kSource, key, "expected an array of numbers");
    out.push_back(x.get<double>());
  }
  return out;
}

std::string text(const json& j, const char* key) {
  const json& v = field(j, key);
  if (!v.is_string()) throw InputError(kSource, key, "expected a string");
  return v.get<std::string>();
}

RowResult result_from_json(const json& j, std::size_t n_indices) {
  RowResult r;
  r.status = parse_row_status(text(j, "status"), kSource);
  const json& d = field(j, "diverged_at_s");
  if (!d.is_number()) throw InputError(kSource, "diverged_at_s", "expected a number");
  r.diverged_at_s = d.get<double>();
  r.reason = text(j, "reason");
  r.indices = numbers(j, "indices");
  const std::size_t want = r.status == RowStatus::kInfeasible ? 0 : n_indices;
  if (r.indices.size() != want) {
    throw InputError(kSource, "indices",
                     std::to_string(r.indices.size()) + " values; allowed: " +
                         std::to_string(want) + " for status " + to_string(r.status));
  }
  if (j.contains("tuned_gains")) {
    r.tuned = true;
    r.tuned_gains = numbers(j, "tuned_gains");
    if (r.tuned_gains.size() != kGainInfo.size())
      throw InputError(kSource, "tuned_gains", "allowed: one value per gain (15)");
    r.tune_start_cost = number_or_nan(j, "tune_start_cost");
    r.tune_final_cost = number_or_nan(j, "tune_final_cost");
    const json& e = field(j, "tune_evaluations");
    if (!e.is_number_integer())
      throw InputError(kSource, "tune_evaluations", "expected an integer");
    r.tune_evaluations = e.get<long>();
    r.tune_termination = text(j, "tune_termination");
  }
  return r;
}

}  // namespace

std::uint64_t fnv1a64(const std::string& s) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

std::string format_checkpoint_record(std::size_t row, const RowResult& r) {
  json j = record_json(row, r);
  const std::string canonical = sweep_detail::safe_dump(j);
  j["checksum"] = hex64(fnv1a64(canonical));
  return sweep_detail::safe_dump(j);
}

CheckpointRecord parse_checkpoint_record(const std::string& line, std::size_t n_indices) {
  if (line.size() > kMaxRecordBytes)
    throw InputError(kSource, "record", "longer than 1 MiB; allowed: a record auvdx wrote");
  if (nesting_depth(line) > kMaxRecordDepth)
    throw InputError(kSource, "record", "nested too deeply; allowed: a record auvdx wrote");
  json j;
  try {
    j = json::parse(line);
  } catch (const json::exception&) {
    throw InputError(kSource, "record", "not a JSON object; allowed: a record auvdx wrote");
  }
  if (!j.is_object()) throw InputError(kSource, "record", "not a JSON object");
  const std::string sum = text(j, "checksum");
  j.erase("checksum");
  if (sum != hex64(fnv1a64(sweep_detail::safe_dump(j)))) {
    throw InputError(kSource, "checksum",
                     "does not match the record (edited or corrupted); allowed: records as "
                     "auvdx wrote them");
  }
  const json& row = field(j, "row");
  if (!row.is_number_unsigned()) throw InputError(kSource, "row", "expected an integer ≥ 0");
  CheckpointRecord rec;
  rec.row = row.get<std::size_t>();
  rec.result = result_from_json(j, n_indices);
  return rec;
}

namespace sweep_detail {

std::string safe_dump(const json& j, int indent) {
  return j.dump(indent, ' ', false, json::error_handler_t::replace);
}

}  // namespace sweep_detail

}  // namespace auvdx::studies
