// The one codec of a stored record (store.hpp: RecordWriter, RecordReader). A record read back
// from a store, or sent by another process, is untrusted text: it is bounded in size and
// nesting, its version and checksum are checked, and every field is checked in type and count
// before a study's decoder sees it.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/text.hpp"
#include "auvdx/studies/store.hpp"
#include "internal.hpp"

namespace auvdx::studies {

using nlohmann::json;
using store_detail::nesting_depth;

namespace {

constexpr const char* kRecordSource = "store record";
constexpr std::size_t kMaxRecordBytes = 1 << 20;
constexpr int kMaxRecordDepth = 4;

std::string dump(const json& j) {
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string checksum_of(const json& j) {
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(fnv1a64(dump(j))));
  return buf;
}

json number_json(double x) {
  if (std::isnan(x)) return nullptr;
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return x;
}

double number_of(const json& v, const char* key) {
  if (v.is_null()) return NAN;
  if (v.is_number()) return v.get<double>();
  if (v.is_string()) {
    const std::string& s = v.get_ref<const std::string&>();
    if (s == "inf") return INFINITY;
    if (s == "-inf") return -INFINITY;
  }
  throw InputError(kRecordSource, key, "expected a number, null, \"inf\" or \"-inf\"");
}

}  // namespace

RecordWriter& RecordWriter::text(const char* key, const std::string& v) {
  j_[key] = v;
  return *this;
}

RecordWriter& RecordWriter::number(const char* key, double v) {
  j_[key] = number_json(v);
  return *this;
}

RecordWriter& RecordWriter::integer(const char* key, long long v) {
  j_[key] = v;
  return *this;
}

RecordWriter& RecordWriter::numbers(const char* key, const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(number_json(x));
  j_[key] = std::move(a);
  return *this;
}

std::string RecordWriter::str() const {
  // A field under one of these keys would be overwritten: every record refused on reading.
  AUVDX_ASSERT(!j_.contains("v") && !j_.contains("checksum"), "RecordWriter: a reserved key");
  json j = j_;
  j["v"] = kVersion;
  j["checksum"] = checksum_of(j);
  return dump(j);
}

RecordReader::RecordReader(const std::string& text) {
  if (text.size() > kMaxRecordBytes)
    throw InputError(kRecordSource, "record", "longer than 1 MiB; allowed: a record auvdx wrote");
  if (nesting_depth(text) > kMaxRecordDepth)
    throw InputError(kRecordSource, "record", "nested too deeply; allowed: a record auvdx wrote");
  try {
    j_ = json::parse(text);
  } catch (const json::exception&) {
    throw InputError(kRecordSource, "record", "not JSON; allowed: a record auvdx wrote");
  }
  if (!j_.is_object())
    throw InputError(kRecordSource, "record", "not a JSON object; allowed: a record auvdx wrote");
  const std::string sum = this->text("checksum");
  j_.erase("checksum");
  if (sum != checksum_of(j_))
    throw InputError(kRecordSource, "checksum",
                     "does not match the record (edited or corrupted); allowed: records as "
                     "auvdx wrote them");
  if (integer("v") != RecordWriter::kVersion)
    throw InputError(kRecordSource, "v",
                     "record version " + std::to_string(integer("v")) +
                         "; allowed: " + std::to_string(RecordWriter::kVersion));
}

bool RecordReader::has(const char* key) const {
  return j_.contains(key);
}

const json& RecordReader::field(const char* key) const {
  const auto it = j_.find(key);
  if (it == j_.end()) throw InputError(kRecordSource, key, "missing in a record");
  return *it;
}

std::string RecordReader::text(const char* key) const {
  const json& v = field(key);
  if (!v.is_string()) throw InputError(kRecordSource, key, "expected a string");
  return v.get<std::string>();
}

double RecordReader::number(const char* key) const {
  return number_of(field(key), key);
}

long long RecordReader::integer(const char* key) const {
  const json& v = field(key);
  if (!v.is_number_integer()) throw InputError(kRecordSource, key, "expected an integer");
  return v.get<long long>();
}

std::vector<double> RecordReader::numbers(const char* key,
                                          std::initializer_list<std::size_t> counts) const {
  const json& v = field(key);
  if (!v.is_array()) throw InputError(kRecordSource, key, "expected an array of numbers");
  if (std::find(counts.begin(), counts.end(), v.size()) == counts.end()) {
    std::vector<std::string> allowed;
    for (std::size_t c : counts) allowed.push_back(std::to_string(c));
    throw InputError(kRecordSource, key,
                     std::to_string(v.size()) + " values; allowed: " + join(allowed, " or "));
  }
  std::vector<double> out;
  out.reserve(v.size());
  for (const json& x : v) out.push_back(number_of(x, key));
  return out;
}

std::vector<double> RecordReader::numbers(const char* key, std::size_t count) const {
  return numbers(key, {count});
}

}  // namespace auvdx::studies
