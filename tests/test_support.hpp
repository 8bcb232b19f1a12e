#pragma once
// Shared helpers for the core suites: bundled data paths and quick setups.
#include <filesystem>
#include <string>
#include <vector>

#include "auvdx/core/loader.hpp"
#include "auvdx/core/metrics.hpp"

namespace auvdx::test {

inline std::string data(const std::string& rel) {
  return std::string(AUVDX_DATA_DIR) + "/" + rel;
}

inline RunSetup setup(const std::string& scenario, const RunOverrides& ov = {}) {
  return make_run_setup(load_scenario(data("scenarios/" + scenario)), ov);
}

/// Every vehicle file bundled in data/vehicles (invariants run on each).
inline std::vector<std::string> vehicle_files() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(data("vehicles"))) {
    if (e.path().extension() == ".yaml") out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace auvdx::test
