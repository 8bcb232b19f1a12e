#pragma once
// Shared helpers for the core suites: bundled data paths and quick setups.
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "auvdx/core/binding.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/core/metrics.hpp"

namespace auvdx::test {

inline std::string data(const std::string& rel) {
  return std::string(AUVDX_DATA_DIR) + "/" + rel;
}

inline RunSpec setup(const std::string& scenario, const RunOverrides& ov = {}) {
  return load_run(data("scenarios/" + scenario), ov);
}

/// `r` with the bindable parameters `names` set to `values` through a Binding (as --set does).
inline RunSpec with_params(const RunSpec& r, const std::vector<std::string>& names,
                           const std::vector<double>& values) {
  return Binding(names, "test").apply(r, values, "test");
}

/// The bundled data directory, as the prefix of a path ("/scenarios/...").
inline const std::string kData = AUVDX_DATA_DIR;

/// A bundled scenario run for `duration_s` seconds; limits = false: without actuator limits
/// (limits_enforced = 0, as --no-limits sets it).
inline RunSpec setup_for(const std::string& scenario, double duration_s, bool limits = true) {
  ScenarioFile sc = load_scenario(kData + "/scenarios/" + scenario);
  sc.scenario.duration_s = duration_s;
  const RunSpec r = make_run(sc);
  return limits ? r : with_params(r, {"limits_enforced"}, {0.0});
}

/// The run with its scenario edited by `f(Scenario&)` (validated again).
template <class F>
RunSpec edit_scenario(const RunSpec& r, F f) {
  Scenario s = r.scenario();
  f(s);
  return r.with_scenario(std::move(s));
}

/// The run with the vehicle's actuator limits only monitored, not enforced.
inline RunSpec without_limits(const RunSpec& r) {
  return r.with_vehicle(r.vehicle().with_limits_enforced(false));
}

/// A whole file's bytes.
inline std::string read_all(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The lines of a CSV file split at every comma (for files whose cells hold no quoted comma).
inline std::vector<std::vector<std::string>> csv_rows(const std::filesystem::path& p) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(read_all(p));
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) f.push_back(cell);
    rows.push_back(f);
  }
  return rows;
}

/// The files of an output directory and their contents, without the lock (it holds a pid)
/// and without the staging area an interrupted run leaves for the next one to clear.
inline std::map<std::string, std::string> files_of(const std::filesystem::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    const std::string rel = std::filesystem::relative(e.path(), dir).string();
    if (rel == ".auvdx.lock" || rel.rfind(".staging-", 0) == 0) continue;
    if (e.is_regular_file()) out[rel] = read_all(e.path());
  }
  return out;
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
