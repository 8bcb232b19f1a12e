#pragma once
// Shared by the sweep suites: bundled data paths, a unique temporary root per test process,
// file and store helpers and a small sweep configuration.
#include <gtest/gtest.h>
#include <sqlite3.h>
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
#include "auvdx/studies/sweep/checkpoint.hpp"
#include "auvdx/studies/sweep_report.hpp"

namespace sweep_test {

namespace fs = std::filesystem;
using namespace auvdx;
using namespace auvdx::studies;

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

// Rows committed in a store, read through a connection of its own (−1 while there is none).
inline long committed_rows(const std::string& path) {
  if (!fs::exists(path)) return -1;
  sqlite3* db = nullptr;
  long n = -1;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_busy_timeout(db, 1000);
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db, "SELECT count(*) FROM runs", -1, &st, nullptr) == SQLITE_OK &&
        sqlite3_step(st) == SQLITE_ROW)
      n = sqlite3_column_int64(st, 0);
    sqlite3_finalize(st);
  }
  sqlite3_close(db);
  return n;
}

// Runs one SQL statement on a store (as a user's sqlite3 session would).
inline void exec_sql(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* err = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err);
  const std::string msg = err ? err : "";
  sqlite3_free(err);
  sqlite3_close(db);
  ASSERT_EQ(rc, SQLITE_OK) << sql << ": " << msg;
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
  cfg.threshold = parse_threshold("RMS_e_L=1.0");
  return cfg;
}

inline SweepRunOptions quiet(const std::string& dir, int jobs) {
  SweepRunOptions o;
  o.out_dir = dir;
  o.jobs = jobs;
  o.show_progress = false;
  return o;
}

}  // namespace sweep_test
