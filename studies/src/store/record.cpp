// The one codec of a stored record (store.hpp: RecordWriter, RecordReader). A record read back
// from a store, or sent by another process, is untrusted text: it is bounded in size and
// nesting, its version and checksum are checked, and every field is checked in type and count
// before a study's decoder sees it.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iterator>
#include <map>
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
constexpr int kMaxRecordDepth = 4;

std::string dump(const json& j) {
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

/// `"key":value` of every member of the object `j`, by key, each as json::dump writes it (a
/// string of plain ASCII, e.g. RecordWriter::doubles' megabytes of base64, quoted directly:
/// dump writes it as is).
std::map<std::string, std::string> entries_of(const json& j) {
  std::map<std::string, std::string> out;
  for (const auto& [k, v] : j.items()) {
    std::string& e = out[k];
    e = dump(json(k)) + ":";
    const std::string* s = v.is_string() ? &v.get_ref<const std::string&>() : nullptr;
    if (s && std::all_of(s->begin(), s->end(), [](unsigned char c) {
          return c >= 0x20 && c < 0x7f && c != '"' && c != '\\';
        })) {
      e.reserve(e.size() + s->size() + 2);
      (e += '"').append(*s) += '"';
    } else {
      e += dump(v);
    }
  }
  return out;
}

/// The object of `entries` as json::dump writes it: keys in order, joined by commas.
std::string object_text(const std::map<std::string, std::string>& entries) {
  std::string out = "{";
  for (const auto& [k, e] : entries) {
    if (out.size() > 1) out += ',';
    out += e;
  }
  return out += '}';
}

std::string checksum_of(const std::map<std::string, std::string>& entries) {
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx",
                static_cast<unsigned long long>(fnv1a64(object_text(entries))));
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

constexpr char kBase64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/// The base64 of `v`'s bit patterns, 8 bytes per number, least significant first.
std::string base64(const std::vector<double>& v) {
  std::string b(8 * v.size(), '\0');
  for (std::size_t i = 0; i < v.size(); ++i) {
    const auto u = std::bit_cast<std::uint64_t>(v[i]);
    for (std::size_t k = 0; k < 8; ++k) b[8 * i + k] = static_cast<char>(u >> (8 * k));
  }
  std::string out((b.size() + 2) / 3 * 4, '=');
  for (std::size_t i = 0, o = 0; i < b.size(); i += 3, o += 4) {
    std::uint32_t n = static_cast<unsigned char>(b[i]) << 16;
    if (i + 1 < b.size()) n |= static_cast<unsigned char>(b[i + 1]) << 8;
    if (i + 2 < b.size()) n |= static_cast<unsigned char>(b[i + 2]);
    for (std::size_t k = 0; k < 4 && i + k <= b.size(); ++k)
      out[o + k] = kBase64[(n >> (18 - 6 * k)) & 63];
  }
  return out;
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

RecordWriter& RecordWriter::doubles(const char* key, const std::vector<double>& v) {
  j_[key] = base64(v);
  return *this;
}

std::string RecordWriter::str() const {
  // A field under one of these keys would be overwritten: every record refused on reading.
  AUVDX_ASSERT(!j_.contains("v") && !j_.contains("checksum"), "RecordWriter: a reserved key");
  // The dump of the object with "v" and then "checksum" (checksum_of the rest), each value
  // dumped once: a record may hold megabytes of series.
  std::map<std::string, std::string> entries = entries_of(j_);
  entries["v"] = "\"v\":" + std::to_string(kVersion);
  entries["checksum"] = "\"checksum\":\"" + checksum_of(entries) + "\"";
  return object_text(entries);
}

RecordReader::RecordReader(const std::string& text, std::size_t max_bytes) {
  if (text.size() > max_bytes)
    throw InputError(kRecordSource, "record",
                     std::to_string(text.size()) + " bytes; allowed: at most " +
                         std::to_string(max_bytes) + ", a record auvdx wrote");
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
  if (sum != checksum_of(entries_of(j_)))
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

std::vector<double> RecordReader::doubles(const char* key, std::size_t count) const {
  const json& f = field(key);
  if (!f.is_string()) throw InputError(kRecordSource, key, "expected a string");
  const std::string& s = f.get_ref<const std::string&>();
  // The one text base64() writes for `count` numbers: its length, its alphabet, and the
  // padding it puts, nothing else (a string re-encoded otherwise is refused).
  const std::size_t bytes = 8 * count, length = (bytes + 2) / 3 * 4;
  if (count > s.size() || s.size() != length)
    throw InputError(kRecordSource, key,
                     std::to_string(s.size()) + " characters; allowed: " + std::to_string(length) +
                         ", the base64 of " + std::to_string(count) + " numbers");
  int value[256];
  std::fill(std::begin(value), std::end(value), -1);
  for (int k = 0; k < 64; ++k) value[static_cast<unsigned char>(kBase64[k])] = k;
  std::string b;
  b.reserve(bytes + 2);
  for (std::size_t i = 0; i < s.size(); i += 4) {
    std::uint32_t n = 0;
    for (std::size_t k = 0; k < 4; ++k) {
      const int d = value[static_cast<unsigned char>(s[i + k])];
      const bool pad = 3 * (i / 4) + k > bytes;
      if (pad ? s[i + k] != '=' : d < 0)
        throw InputError(kRecordSource, key, "not base64 as auvdx writes it");
      n = n << 6 | static_cast<std::uint32_t>(pad ? 0 : d);
    }
    for (int k = 2; k >= 0; --k) b += static_cast<char>(n >> (8 * k));
  }
  std::vector<double> out(count);
  for (std::size_t i = 0; i < count; ++i) {
    std::uint64_t u = 0;
    for (std::size_t k = 0; k < 8; ++k)
      u |= std::uint64_t{static_cast<unsigned char>(b[8 * i + k])} << (8 * k);
    out[i] = std::bit_cast<double>(u);
  }
  if (b.find_first_not_of('\0', bytes) != std::string::npos)
    throw InputError(kRecordSource, key, "not base64 as auvdx writes it");
  return out;
}

}  // namespace auvdx::studies
