// RecordReader (store.hpp): a record read back from a store is untrusted text, so every
// field is bounded in size, nesting, type and count before a study's decoder sees it.
#include <algorithm>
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

}  // namespace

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

double RecordReader::number(const char* key, bool null_is_nan) const {
  const json& v = field(key);
  if (null_is_nan && v.is_null()) return NAN;
  if (!v.is_number())
    throw InputError(kRecordSource, key,
                     null_is_nan ? "expected a number or null" : "expected a number");
  return v.get<double>();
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
  for (const json& x : v) {
    if (x.is_null()) {
      out.push_back(NAN);
    } else if (x.is_number()) {
      out.push_back(x.get<double>());
    } else {
      throw InputError(kRecordSource, key, "expected an array of numbers");
    }
  }
  return out;
}

std::vector<double> RecordReader::numbers(const char* key, std::size_t count) const {
  return numbers(key, {count});
}

}  // namespace auvdx::studies
