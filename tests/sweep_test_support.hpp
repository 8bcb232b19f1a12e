#pragma once
// Shared by the sweep suites: bundled data paths, a unique temporary root per test process,
// file and store helpers and a small sweep configuration.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/commands.hpp"
#include "auvdx/studies/gnuplot.hpp"
#include "auvdx/studies/output_set.hpp"
#include "auvdx/studies/store.hpp"
#include "auvdx/studies/sweep.hpp"
#include "auvdx/studies/sweep_report.hpp"
#include "store_test_support.hpp"

namespace sweep_test {

namespace fs = std::filesystem;
using namespace auvdx;
using namespace auvdx::studies;
using store_test::committed_rows;
using store_test::exec_sql;

inline std::string data(const std::string& rel) {
  return std::string(AUVDX_DATA_DIR) + "/" + rel;
}

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// One unique temporary directory per test process, removed when the process ends; each
// test's directories live inside it.
class TempRoot {
 public:
  TempRoot() {
    std::string tmpl = (fs::temp_directory_path() / "auvdx-test-sweep-XXXXXX").string();
    AUVDX_ASSERT(::mkdtemp(tmpl.data()) != nullptr, "mkdtemp");
    path_ = tmpl;
  }
  ~TempRoot() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

inline const fs::path& temp_root() {
  static TempRoot root;
  return root.path();
}

inline std::string fresh_dir(const std::string& name) {
  const fs::path d = temp_root() / name;
  fs::remove_all(d);
  return d.string();
}

inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// Message of the InputError thrown by f ("" if none).
template <class F>
std::string input_error(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// 3 × 3 (x_g, z_g) grid on the linear trajectory, 40 s per run, QV and CL with gains (26).
inline SweepConfig small_config() {
  SweepConfig cfg;
  cfg.scenario_file = data("scenarios/qv-linear.yaml");
  cfg.axes.push_back(make_cg_axis("x_g", "-0.1:0.1:3"));
  cfg.axes.push_back(make_cg_axis("z_g", "0:0.3:3"));
  cfg.axes.push_back(parse_param_axis("duration_s=40"));
  cfg.requirements = parse_requirements({"RMS_e_L<=1.0"}, "code", "requirements");
  return cfg;
}

inline ExecutionOptions quiet(const std::string& dir, int jobs) {
  ExecutionOptions o;
  o.store_dir = dir;
  o.jobs = jobs;
  o.show_progress = false;
  return o;
}

}  // namespace sweep_test
