#pragma once
/// \file errors.hpp
/// The user-input error channel: every bad file, flag, key or value becomes an InputError
/// whose message names the source (a file path, a command-line flag such as "--xg", or
/// "code" for a value set through the C++ API), the key and what is allowed. Numerical
/// outcomes (a diverged run) are never exceptions; they are reported in result structs.
/// A broken internal invariant is not an input error: it is an AUVDX_ASSERT.
#include <stdexcept>
#include <string>

namespace auvdx {

class InputError : public std::runtime_error {
 public:
  /// `source`: file path, command-line flag or "code"; `key`: the key or parameter name.
  InputError(std::string source, std::string key, std::string problem);
  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string file_, key_, problem_;
};

/// Number formatting used in error messages ("0.05", "1e+07").
std::string fmt_value(double x);

/// Checks lo ≤ x ≤ hi and finiteness with the one message used for files and for code:
/// "value X is out of range; allowed: [lo, hi]".
void check_range(const std::string& source, const std::string& key, double x, double lo,
                 double hi);
/// Checks 0 < x ≤ hi: "value X is out of range; allowed: (0, hi]".
void check_positive(const std::string& source, const std::string& key, double x, double hi);

[[noreturn]] void assertion_failed(const char* expr, const char* file, int line, const char* msg);

}  // namespace auvdx

/// Checks an internal invariant in every build type; aborts with a message when it fails.
#define AUVDX_ASSERT(cond, msg) \
  ((cond) ? static_cast<void>(0) : ::auvdx::assertion_failed(#cond, __FILE__, __LINE__, msg))
