// `auvdx simulate` end to end: output files and their keys, errors with exit code 2 and no
// output left behind, a diverged run reported as a result, --help with examples; refused
// flags (non-finite numbers, memory above the limit, non-UTF-8 paths) and output sets of
// simulate and tune that survive a refusal or a kill -9 whole.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;

struct Result {
  int code;
  std::string out;
};

Result sh(const std::string& cmd) {
  std::array<char, 4096> buf{};
  std::string out;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  while (p && fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int st = p ? pclose(p) : -1;
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

std::string bin() {
  return AUVDX_BIN;
}
std::string data(const std::string& rel) {
  return std::string(AUVDX_DATA_DIR) + "/" + rel;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("auvdx-test-" + name + "-" + std::to_string(getpid()));
  fs::remove_all(d);
  return d;
}

TEST(CliSimulate, WritesTimeseriesAndSummaryWithTheDocumentedKeys) {
  const fs::path out = fresh_dir("ok");
  const Result r = sh(bin() + " simulate --scenario " + data("scenarios/qv-linear.yaml") +
                      " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("MIAE"), std::string::npos);
  std::ifstream in(out / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_TRUE(j["diverged_at_s"].is_null());
  for (const char* k :
       {"MIAE_x_e", "MIAE_y_e",    "MIAE_z_e",     "MIAE_theta_e", "MIAE_psi_e", "mean_x_e",
        "mean_y_e", "mean_z_e",    "mean_theta_e", "mean_psi_e",   "std_x_e",    "std_y_e",
        "std_z_e",  "std_theta_e", "std_psi_e",    "MIAC_tau_u",   "MIAC_tau_q", "MIAC_tau_r",
        "RMS_e_L",  "RMS_e_A",     "mean_K"}) {
    ASSERT_TRUE(j["indices"].contains(k)) << k;
    EXPECT_TRUE(j["indices"][k].is_number()) << k;
  }
  // 200 s at 0.05 s: 4001 samples plus the header.
  std::ifstream ts(out / "timeseries.csv");
  std::string line;
  int rows = 0;
  std::getline(ts, line);
  EXPECT_NE(line.find("tau_q_N_m"), std::string::npos);
  while (std::getline(ts, line)) ++rows;
  EXPECT_EQ(rows, 4001);
  // No temporary files left behind.
  for (const auto& e : fs::directory_iterator(out)) {
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
  }
  fs::remove_all(out);
}

TEST(CliSimulate, DivergedRunIsAResult) {
  const fs::path out = fresh_dir("div");
  const Result r = sh(bin() + " simulate --scenario " + data("scenarios/cl-linear.yaml") +
                      " --dt 1.5 --no-limits --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("diverged at t ="), std::string::npos) << r.out;
  std::ifstream in(out / "summary.json");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text.find("NaN"), std::string::npos);
  EXPECT_EQ(text.find("nan"), std::string::npos);
  const nlohmann::json j = nlohmann::json::parse(text);
  EXPECT_EQ(j["status"], "diverged");
  EXPECT_GT(j["diverged_at_s"].get<double>(), 0.0);
  fs::remove_all(out);
}

TEST(CliSimulate, BadInputFailsClearlyAndWritesNothing) {
  const fs::path out = fresh_dir("bad");
  const fs::path bad =
      fs::temp_directory_path() / ("auvdx-bad-" + std::to_string(getpid()) + ".yaml");
  {
    std::ifstream in(data("scenarios/qv-linear.yaml"));
    std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    s.replace(s.find("duration_s: 200"), 15, "duration: 200");
    // Make the relative vehicle/gains paths absolute so the copy still finds them.
    for (const char* rel : {"../vehicles/", "../gains/", "../disturbances/"}) {
      const auto pos = s.find(rel);
      s.replace(pos, 3, data("scenarios") + "/../");
    }
    std::ofstream(bad) << s;
  }
  Result r = sh(bin() + " simulate --scenario " + bad.string() + " --out " + out.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find(bad.string()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("'duration'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("duration_s"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out));
  // A bad override on the command line.
  r = sh(bin() + " simulate --scenario " + data("scenarios/qv-linear.yaml") + " --zg 5 --out " +
         out.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("z_g"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out));
  r = sh(bin() + " simulate --scenario " + data("scenarios/qv-linear.yaml") +
         " --controller pid --out " + out.string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("pid"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out));
  fs::remove(bad);
}

TEST(CliSimulate, HelpHasExamples) {
  Result r = sh(bin() + " simulate --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("Examples:"), std::string::npos);
  r = sh(bin() + " --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("simulate"), std::string::npos);
}

using auvdx::test::files_of;
using auvdx::test::read_all;

TEST(CliSimulate, NonFiniteNumericFlagsAreRefusedNamingTheFlagAndWriteNothing) {
  const fs::path out = fresh_dir("nan");
  const std::string base = bin() + " simulate --scenario " + data("scenarios/qv-linear.yaml");
  for (const std::string flag : {"--dt", "--duration", "--xg", "--zg", "--max-memory-mb"}) {
    for (const char* v : {"nan", "inf", "-inf"}) {
      const Result r = sh(base + " " + flag + " " + v + " --out " + out.string());
      EXPECT_EQ(r.code, 2) << flag << " " << v << ": " << r.out;
      EXPECT_NE(r.out.find(flag), std::string::npos) << flag << " " << v << ": " << r.out;
      EXPECT_FALSE(fs::exists(out)) << flag << " " << v;
    }
  }
}

TEST(CliSimulate, ARunAboveTheMemoryLimitIsRefusedWithTheEstimateBeforeItStarts) {
  // 1e6 s at 0.05 s: 2e7 samples, several GB of time series; refused at once.
  const fs::path out = fresh_dir("memory");
  const auto t0 = std::chrono::steady_clock::now();
  const Result r = sh(bin() + " simulate --scenario " + data("scenarios/qv-linear.yaml") +
                      " --duration 1e6 --max-memory-mb 512 --out " + out.string());
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("20000001 samples"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("MiB"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--max-memory-mb"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--dt"), std::string::npos) << r.out;  // how to lower it
  EXPECT_LT(s, 30.0) << "the run was started";
  EXPECT_FALSE(fs::exists(out));
}

TEST(CliSimulate, NonUtf8ScenarioPathIsRefusedByNameAndTheOldSetStays) {
  // A scenario reached through a path with byte 0xff (its vehicle and gains beside it).
  const fs::path work = fresh_dir("utf8");
  fs::create_directories(work / "scenarios");
  for (const char* d : {"vehicles", "gains", "disturbances"})
    fs::create_directory_symlink(data(d), work / d);
  const fs::path bad = work / "scenarios" / "qv-\xff.yaml";
  fs::create_symlink(data("scenarios/qv-linear.yaml"), bad);
  const fs::path out = work / "out";
  const std::string good = bin() + " simulate --scenario " + data("scenarios/qv-linear.yaml") +
                           " --duration 20 --out " + out.string();
  ASSERT_EQ(sh(good).code, 0);
  const auto old_set = files_of(out);
  ASSERT_TRUE(old_set.count("timeseries.csv") && old_set.count("summary.json"));
  const Result r =
      sh(bin() + " simulate --scenario '" + bad.string() + "' --duration 10 --out " + out.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("UTF-8"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("type_error"), std::string::npos) << r.out;
  EXPECT_EQ(files_of(out), old_set);
  fs::remove_all(work);
}

TEST(CliTune, NanDurationAndNegativeSeedAreRefusedBeforeAnyOutput) {
  const fs::path out = fresh_dir("tune-flags");
  const std::string base = bin() + " tune --scenario " + data("scenarios/qv-linear.yaml") +
                           " --space " + data("spaces/gains-qv.yaml") +
                           " --method nlopt:LN_BOBYQA --budget 2 --jobs 1 --out " + out.string();
  for (const std::string extra : {"--duration nan", "--seed -5", "--wall nan", "--seed 1e3"}) {
    const Result r = sh(base + " " + extra);
    EXPECT_EQ(r.code, 2) << extra << ": " << r.out;
    EXPECT_NE(r.out.find(extra.substr(0, extra.find(' '))), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(out)) << extra;
  }
}

TEST(CliTune, KilledWhileRenderingTheReportLeavesTheCompleteOldSet) {
  const fs::path work = fresh_dir("tune-killed");
  const fs::path out = work / "out";
  // A gnuplot stand-in that kills the auvdx process running it (found among its ancestors).
  fs::create_directories(work / "bin");
  std::ofstream(work / "bin" / "gnuplot")
      << "#!/bin/sh\np=$PPID\nwhile [ \"$p\" -gt 1 ]; do\n"
         "  if [ \"$(cat /proc/$p/comm)\" = auvdx ]; then kill -9 \"$p\"; exit 1; fi\n"
         "  p=$(awk '{print $4}' /proc/$p/stat)\ndone\nexit 1\n";
  fs::permissions(work / "bin" / "gnuplot", fs::perms::owner_all);
  const std::string base = bin() + " tune --scenario " + data("scenarios/qv-linear.yaml") +
                           " --space " + data("spaces/gains-qv.yaml") +
                           " --method nlopt:LN_BOBYQA --duration 5 --jobs 1 --out " + out.string();
  ASSERT_EQ(sh("AUVDX_NO_GNUPLOT=1 " + base + " --budget 3").code, 0);
  // The output set; the tuning's store (its resume state) stays outside the set.
  const auto set_of = [](const fs::path& dir) {
    auto files = files_of(dir);
    std::erase_if(files, [](const auto& f) { return f.first.rfind("store.sqlite", 0) == 0; });
    return files;
  };
  const auto old_set = set_of(out);
  for (const char* f : {"gains.yaml", "history.csv", "summary.json", "report.html",
                        "timeseries-before.csv", "timeseries-after.csv"})
    ASSERT_TRUE(old_set.count(f)) << f;
  const Result killed = sh("PATH=" + (work / "bin").string() + ":$PATH " + base + " --budget 5");
  EXPECT_NE(killed.code, 0) << killed.out;
  EXPECT_EQ(killed.out.find("error"), std::string::npos) << killed.out;  // killed, not refused
  EXPECT_EQ(set_of(out), old_set);
  // The next run replaces the whole set and clears what the killed one left.
  ASSERT_EQ(sh("AUVDX_NO_GNUPLOT=1 " + base + " --budget 4").code, 0);
  const std::string history = read_all(out / "history.csv");
  EXPECT_EQ(std::count(history.begin(), history.end(), '\n'), 5);  // header + 4 evaluations
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_NE(e.path().filename().string().rfind(".staging-", 0), 0u) << e.path();
  fs::remove_all(work);
}

}  // namespace
