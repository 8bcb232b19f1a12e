// Sizes bounded before anything is created, through the auvdx command: draws, trajectories,
// design rows, bootstrap resamples and grid points that would need more memory than the limit,
// and integers that do not fit their flag's type, each end with exit code 2 and a message
// naming the flag, the estimate and the allowed range, and leave no --out behind. Empty flag
// values (`--zg ''`, what an unset shell variable gives) are refused instead of read as "not
// given", and --shard with the one-run local sensitivity is refused.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "cli_run_support.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using namespace auvdx::test;

std::vector<std::string> cat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// Runs `args` with --out OUT and expects a refusal: exit code 2, every phrase in the message,
// and no OUT (no directory, lock or store) afterwards.
void expect_refused(const std::vector<std::string>& args, const std::vector<std::string>& phrases,
                    const std::string& name) {
  const std::string out = fresh_path("bounds-" + name);
  const CliResult r = run_auvdx(cat(args, {"--out", out}));
  EXPECT_EQ(r.code, 2) << name << ": " << r.out;
  for (const std::string& p : phrases)
    EXPECT_NE(r.out.find(p), std::string::npos) << name << ": no '" << p << "' in: " << r.out;
  EXPECT_EQ(r.out.find("bad_alloc"), std::string::npos) << name << ": " << r.out;
  EXPECT_EQ(r.out.find("max_size"), std::string::npos) << name << ": " << r.out;
  EXPECT_FALSE(fs::exists(out)) << name << ": " << out << " was created";
}

std::vector<std::string> montecarlo(const std::string& samples) {
  return {"montecarlo",
          "--scenario",
          data("scenarios/qv-linear.yaml"),
          "--uncertainty",
          data("uncertainty/coefficients-20pct.yaml"),
          "--samples",
          samples};
}

std::vector<std::string> sensitivity(const std::string& method) {
  return {"sensitivity", "--method", method, "--scenario", data("scenarios/qv-linear.yaml"),
          "--duration",  "5"};
}

TEST(CliBounds, MonteCarloDrawsAboveTheMemoryLimitAreRefusedWithTheEstimate) {
  for (const std::string n : {"1000000000", "2147483648"})
    expect_refused(montecarlo(n), {"--samples", n + " draws need about", "MiB", "allowed: 2 to"},
                   "mc-" + n);
  // A limit given on the command line is the one the message states.
  expect_refused(cat(montecarlo("100000"), {"--max-memory-mb", "16"}),
                 {"--samples", "100000 draws", "above the limit of 16.00 MiB", "allowed: 2 to"},
                 "mc-limit");
}

TEST(CliBounds, IntegersThatDoNotFitTheFlagAreRefusedByName) {
  expect_refused(montecarlo("1e20"),
                 {"--samples", "'1e20' is not an integer", "[0, 9223372036854775807]"}, "mc-1e20");
  expect_refused(montecarlo("100000000000000000000"),
                 {"--samples", "out of range", "[0, 9223372036854775807]"}, "mc-huge");
  const std::string unc = data("uncertainty/groups-6.yaml");
  expect_refused(cat(sensitivity("morris"), {"--uncertainty", unc, "--levels", "2147483648"}),
                 {"--levels", "out of range", "[0, 2147483647]"}, "levels-2-31");
  // --jobs takes [0, kMaxJobs]: 2^32 + 1 is refused by name, never wrapped to 1.
  expect_refused(cat(montecarlo("16"), {"--jobs", "4294967297"}),
                 {"--jobs", "out of range", "[0, 4096]"}, "jobs-2-32");
}

TEST(CliBounds, SensitivityDesignsAboveTheMemoryLimitAreRefusedWithTheEstimate) {
  const std::string unc = data("uncertainty/groups-6.yaml");
  expect_refused(cat(sensitivity("morris"), {"--uncertainty", unc, "--trajectories", "2000000000"}),
                 {"--trajectories", "2000000000 trajectories need about", "MiB", "allowed: 2 to"},
                 "morris");
  expect_refused(cat(sensitivity("sobol"), {"--uncertainty", unc, "--samples", "1073741824"}),
                 {"--samples", "1073741824 base rows need about", "MiB", "allowed: 16 to"},
                 "sobol");
  expect_refused(cat(sensitivity("sobol"), {"--uncertainty", unc, "--bootstrap", "2000000000"}),
                 {"--bootstrap", "2000000000 resamples need about", "MiB", "allowed: 10 to"},
                 "bootstrap");
  expect_refused(
      cat(sensitivity("local"), {"--grid", "x_g=-0.3:0.3:100000", "--grid", "z_g=0:0.4:100000"}),
      {"--grid", "10000000000 grid points need about", "MiB", "allowed: 1 to"}, "grid");
}

TEST(CliBounds, SweepGridsAboveTheMemoryLimitAreRefusedWithTheEstimate) {
  expect_refused(
      {"sweep", "--scenario", data("scenarios/qv-linear.yaml"), "--xg", "-0.3:0.3:100000", "--zg",
       "0:0.4:100000", "--max-runs", "1000000000000"},
      {"--xg/--zg/--param", "10000000000 grid points need about", "MiB", "allowed: 1 to"}, "sweep");
}

TEST(CliBounds, TuneMonteCarloReportAboveTheMemoryLimitIsRefusedWithTheEstimate) {
  expect_refused(
      {"tune", "--scenario", data("scenarios/qv-linear.yaml"), "--space",
       data("spaces/gains-qv-robust-cvar.yaml"), "--budget", "2", "--duration", "5", "--mc-samples",
       "8388608", "--max-memory-mb", "1024"},
      {"--mc-samples", "8388608 draws need about", "above the limit of 1024 MiB", "allowed: 2 to"},
      "tune-mc");
}

TEST(CliBounds, EmptyFlagValuesAreRefusedNotReadAsNotGiven) {
  const std::vector<std::string> sweep{"sweep", "--scenario", data("scenarios/qv-linear.yaml"),
                                       "--param", "duration_s=5"};
  expect_refused(cat(sweep, {"--zg", ""}), {"--zg", "is empty", "allowed: z_g range"}, "zg");
  expect_refused(cat(sweep, {"--xg", ""}), {"--xg", "is empty", "allowed: x_g range"}, "xg");
  expect_refused(cat(sweep, {"--zg="}), {"--zg", "is empty"}, "zg-eq");
  expect_refused(cat(sweep, {"--threshold", ""}), {"--threshold", "is empty"}, "threshold");
  expect_refused(cat(sweep, {"--require", ""}), {"--require", "is empty"}, "require");
  expect_refused(cat(sweep, {"--jobs", ""}), {"--jobs", "is empty"}, "jobs");
  expect_refused({"simulate", "--scenario", data("scenarios/qv-linear.yaml"), "--xg", ""},
                 {"--xg", "is empty", "allowed: CG x offset x_g in m"}, "simulate-xg");
  expect_refused(cat(montecarlo("16"), {"--controllers", ""}), {"--controllers", "is empty"},
                 "mc-controllers");
  expect_refused(cat(sensitivity("local"), {"--grid", ""}), {"--grid", "is empty"}, "grid");
  expect_refused({"tune", "--scenario", data("scenarios/qv-linear.yaml"), "--space",
                  data("spaces/gains-qv.yaml"), "--method", ""},
                 {"--method", "is empty"}, "tune-method");
  expect_refused({"reproduce", "--cases", ""}, {"--cases", "is empty"}, "reproduce-cases");
}

TEST(CliBounds, LocalSensitivityWithoutAGridRefusesShards) {
  expect_refused(cat(sensitivity("local"), {"--controllers", "qv", "--shard", "1/2"}),
                 {"--shard", "--method local without --grid",
                  "allowed: --shard with --method "
                  "morris, sobol or local --grid"},
                 "local-shard");
}

}  // namespace
