#pragma once
// Shared by every fuzz target: the input as text, and the checks every loader must pass
// whatever the input: only the documented exceptions leave it, and every message it gives is
// valid UTF-8 (messages reach JSON and HTML outputs).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/yaml_reader.hpp"

namespace auvdx::fuzz {

inline std::string text(const std::uint8_t* data, std::size_t size) {
  return size == 0 ? std::string() : std::string(reinterpret_cast<const char*>(data), size);
}

/// A finding: print what broke and abort (libFuzzer saves the input; the replay test fails).
[[noreturn]] inline void finding(const std::string& what) {
  std::fprintf(stderr, "fuzz finding: %s\n", what.c_str());
  std::abort();
}

/// Checks an InputError a loader threw: a named source and a UTF-8 message.
inline void check_error(const InputError& e) {
  if (!valid_utf8(e.what()))
    finding("InputError message is not valid UTF-8: " + printable(e.what()));
  if (e.file().empty()) finding(std::string("InputError names no source: ") + e.what());
}

/// Runs `f(text)`: an InputError is an expected outcome (checked); any other exception
/// escapes to libFuzzer, which reports it as a crash.
template <class F>
int run(const std::uint8_t* data, std::size_t size, F&& f) {
  const std::string t = text(data, size);
  try {
    f(t);
  } catch (const InputError& e) {
    check_error(e);
  }
  return 0;
}

}  // namespace auvdx::fuzz
