#include "auvdx/core/errors.hpp"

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
    : std::runtime_error(compose(file, key, problem)),
      file_(std::move(file)),
      key_(std::move(key)),
      problem_(std::move(problem)) {}

}  // namespace auvdx
