#pragma once
/// \file text.hpp
/// Small text helpers shared by every layer: joining and splitting lists, and one name table
/// per enumeration (to_string / parse), so every enum is spelled in exactly one place.
#include <array>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "auvdx/core/errors.hpp"

namespace auvdx {

/// "a, b, c" (or with another separator).
std::string join(const std::vector<std::string>& items, std::string_view sep = ", ");
/// Splits on `sep`; empty fields are kept ("a,,b" → {"a", "", "b"}); "" → {""}.
std::vector<std::string> split(std::string_view text, char sep);

/// True when `s` is well-formed UTF-8 (no overlong forms, no surrogates, at most U+10FFFF).
bool valid_utf8(std::string_view s);
/// Offset of the first byte of `s` that does not start a well-formed UTF-8 sequence, or npos.
std::size_t first_invalid_utf8(std::string_view s);
/// `s` with every byte that is not part of well-formed UTF-8, and every ASCII control
/// character, written as \xNN; at most `max_bytes` bytes of it, then "…". For messages.
std::string printable(std::string_view s, std::size_t max_bytes = 200);
/// `s` with only the bytes that are not well-formed UTF-8 written as \xNN (everything else,
/// line breaks included, kept): what every InputError message is passed through.
std::string utf8_sanitized(std::string_view s);

/// One enumeration's names: the single table from which to_string and parsing are derived.
template <class E, std::size_t N>
struct EnumNames {
  std::array<std::pair<E, const char*>, N> entries;

  const char* name(E e) const {
    for (const auto& [v, n] : entries) {
      if (v == e) return n;
    }
    return "?";
  }
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& kv : entries) out.emplace_back(kv.second);
    return out;
  }
  /// Parses `text`; InputError(file, key, "'text' is not allowed; allowed: …") otherwise.
  E parse(std::string_view text, const std::string& file, const std::string& key) const {
    for (const auto& [v, n] : entries) {
      if (text == n) return v;
    }
    throw InputError(file, key,
                     "'" + std::string(text) + "' is not allowed; allowed: " + join(names()));
  }
};

}  // namespace auvdx
