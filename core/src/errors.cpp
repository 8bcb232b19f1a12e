#include "auvdx/core/errors.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "auvdx/core/constants.hpp"
#include "auvdx/core/text.hpp"

namespace auvdx {

namespace {
std::string compose(const std::string& file, const std::string& key, const std::string& problem) {
  std::string msg = file.empty() ? std::string("input") : file;
  if (!key.empty()) msg += ": key '" + key + "'";
  msg += ": " + problem;
  return msg;
}
}  // namespace

InputError::InputError(std::string file, std::string key, std::string problem)
    : std::runtime_error(utf8_sanitized(compose(file, key, problem))),
      file_(std::move(file)),
      key_(std::move(key)),
      problem_(std::move(problem)) {}

std::string fmt_value(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}

void check_range(const std::string& source, const std::string& key, double x, double lo,
                 double hi) {
  if (!std::isfinite(x)) {
    throw InputError(source, key, "expected a finite number, got '" + fmt_value(x) + "'");
  }
  if (x < lo || x > hi) {
    throw InputError(source, key,
                     "value " + fmt_value(x) + " is out of range; allowed: [" + fmt_value(lo) +
                         ", " + fmt_value(hi) + "]");
  }
}

void check_positive(const std::string& source, const std::string& key, double x, double hi) {
  if (!std::isfinite(x)) {
    throw InputError(source, key, "expected a finite number, got '" + fmt_value(x) + "'");
  }
  if (!(x > 0.0) || x > hi) {
    throw InputError(
        source, key,
        "value " + fmt_value(x) + " is out of range; allowed: (0, " + fmt_value(hi) + "]");
  }
}

void assertion_failed(const char* expr, const char* file, int line, const char* msg) {
  std::fprintf(stderr, "auvdx: internal error: %s (%s) at %s:%d\n", msg, expr, file, line);
  std::abort();
}

double wrap_angle(double a) {
  return a - kTwoPi * std::ceil((a - kPi) / kTwoPi);
}

}  // namespace auvdx
