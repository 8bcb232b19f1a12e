// Input checks shared by the subcommands (UTF-8 text, finite numbers, seeds).
#include "auvdx/studies/common/checks.hpp"

#include <cmath>
#include <cstdio>

#include "auvdx/core/errors.hpp"

namespace auvdx::studies {

namespace {

/// Length of the well-formed UTF-8 sequence starting at s[i], or 0 when it is not one.
std::size_t utf8_sequence(std::string_view s, std::size_t i) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = b(i);
  if (c < 0x80) return 1;
  std::size_t n = 0;
  unsigned char lo = 0x80, hi = 0xBF;  // allowed range of the second byte
  if (c >= 0xC2 && c <= 0xDF) {
    n = 2;
  } else if (c >= 0xE0 && c <= 0xEF) {
    n = 3;
    if (c == 0xE0) lo = 0xA0;  // no overlong forms
    if (c == 0xED) hi = 0x9F;  // no surrogates
  } else if (c >= 0xF0 && c <= 0xF4) {
    n = 4;
    if (c == 0xF0) lo = 0x90;
    if (c == 0xF4) hi = 0x8F;  // ≤ U+10FFFF
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  if (b(i + 1) < lo || b(i + 1) > hi) return 0;
  for (std::size_t k = 2; k < n; ++k) {
    if (b(i + k) < 0x80 || b(i + k) > 0xBF) return 0;
  }
  return n;
}

/// Offset of the first byte that does not start a well-formed sequence, or npos.
std::size_t first_invalid(std::string_view s) {
  for (std::size_t i = 0; i < s.size();) {
    const std::size_t n = utf8_sequence(s, i);
    if (n == 0) return i;
    i += n;
  }
  return std::string_view::npos;
}

}  // namespace

bool valid_utf8(std::string_view s) {
  return first_invalid(s) == std::string_view::npos;
}

void require_utf8(const std::string& source, const std::string& key, const std::string& text) {
  const std::size_t at = first_invalid(text);
  if (at == std::string_view::npos) return;
  char byte[8];
  std::snprintf(byte, sizeof byte, "0x%02X", static_cast<unsigned char>(text[at]));
  throw InputError(source, key,
                   "is not valid UTF-8 (byte " + std::string(byte) + " at offset " +
                       std::to_string(at) + "); allowed: UTF-8 text");
}

void require_finite(const std::string& flag, const std::string& key, double value,
                    const std::string& allowed) {
  if (std::isfinite(value)) return;
  throw InputError(flag, key,
                   "value " + fmt_value(value) + " is not a finite number; allowed: " + allowed);
}

void require_finite(const std::string& flag, const std::string& key,
                    const std::optional<double>& value, const std::string& allowed) {
  if (value) require_finite(flag, key, *value, allowed);
}

std::uint64_t parse_seed(const std::string& flag, const std::string& key, const std::string& text) {
  const std::string allowed = "allowed: an integer in [0, 18446744073709551615]";
  bool digits = !text.empty() && text.size() <= 20;
  for (char c : text) digits = digits && c >= '0' && c <= '9';
  if (!digits) throw InputError(flag, key, "'" + text + "' is not a seed; " + allowed);
  std::uint64_t v = 0;
  for (char c : text) {
    const std::uint64_t d = static_cast<std::uint64_t>(c - '0');
    if (v > (UINT64_MAX - d) / 10)
      throw InputError(flag, key, "'" + text + "' is too large; " + allowed);
    v = v * 10 + d;
  }
  return v;
}

void require_utf8_run(const RunSpec& run, const RunSources& from) {
  const Scenario& sc = run.scenario();
  require_utf8(from.scenario_flag, "scenario", sc.file);
  require_utf8(sc.file, "name", sc.name);
  require_utf8(from.vehicle_file, "name", run.vehicle().name());
  const GainSet& g = run.controller().gains;
  require_utf8(from.gains_file, "name", g.name);
  require_utf8(from.gains_file, "source", g.source);
}

}  // namespace auvdx::studies
