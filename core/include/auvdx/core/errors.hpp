#pragma once
/// \file errors.hpp
/// The user-input error channel: every bad file, key or value becomes an InputError whose
/// message names the file, the key and what is allowed. Numerical outcomes (a diverged run)
/// are never exceptions; they are reported in result structs.
#include <stdexcept>
#include <string>

namespace auvdx {

class InputError : public std::runtime_error {
 public:
  InputError(std::string file, std::string key, std::string problem);
  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string file_, key_, problem_;
};

}  // namespace auvdx
