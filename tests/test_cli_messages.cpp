// Bad input through the auvdx command: each message names what the user typed (the flag, the
// subcommand or the file and key), what is allowed, and nothing misleading; exit code 2 and
// no --out left behind.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli_run_support.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using namespace auvdx::test;

void expect_message(const CliResult& r, const std::vector<std::string>& phrases,
                    const std::vector<std::string>& absent = {}) {
  EXPECT_EQ(r.code, 2) << r.out;
  for (const std::string& p : phrases)
    EXPECT_NE(r.out.find(p), std::string::npos) << "no '" << p << "' in: " << r.out;
  for (const std::string& p : absent)
    EXPECT_EQ(r.out.find(p), std::string::npos) << "'" << p << "' in: " << r.out;
}

TEST(CliMessages, UnknownSubcommandIsNamedWithTheAllowedOnes) {
  expect_message(run_auvdx({"simulat", "--scenario", data("scenarios/qv-linear.yaml")}),
                 {"auvdx: error: unknown subcommand 'simulat'",
                  "allowed: simulate, tune, reproduce, sweep, report, montecarlo, sensitivity, "
                  "merge"},
                 {"A subcommand is required"});
  expect_message(run_auvdx({}), {"a subcommand is required", "allowed: simulate, tune"});
}

TEST(CliMessages, BadRetuneMethodNamesTheRetuneFlag) {
  const std::string out = fresh_path("messages-retune");
  expect_message(
      run_auvdx({"sweep", "--scenario", data("scenarios/qv-linear.yaml"), "--controllers", "qv",
                 "--param", "duration_s=5", "--retune", data("spaces/gains-qv.yaml"),
                 "--retune-method", "nlopt:GN_CRS3", "--out", out}),
      {"--retune-method: key 'retune-method'", "GN_CRS3"}, {"--method:"});
  EXPECT_FALSE(fs::exists(out));
}

TEST(CliMessages, MissingKeySaysWhatTheKeyAcceptsWithItsUnitAndRange) {
  const std::string dir = fresh_path("messages-missing-key");
  fs::create_directories(dir);
  std::string text = auvdx::test::read_all(data("scenarios/qv-linear.yaml"));
  const std::string root = std::string(AUVDX_DATA_DIR) + "/";
  for (std::size_t at; (at = text.find("../")) != std::string::npos;) text.replace(at, 3, root);
  text.erase(text.find("duration_s: 200\n"), std::string("duration_s: 200\n").size());
  const std::string scenario = dir + "/no-duration.yaml";
  std::ofstream(scenario) << text;
  const std::string out = dir + "/out";
  expect_message(run_auvdx({"simulate", "--scenario", scenario, "--out", out}),
                 {scenario + ": key 'duration_s': missing; required: a number in (0, 1e+06] s"},
                 {"inf"});
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

TEST(CliMessages, StepLongerThanTheDurationBlamesTheFlagsTyped) {
  const std::string out = fresh_path("messages-dt");
  const std::string scenario = data("scenarios/qv-linear.yaml");
  expect_message(
      run_auvdx({"simulate", "--scenario", scenario, "--dt", "2", "--duration", "1", "--out", out}),
      {"--dt: key 'dt': value 2 s exceeds --duration 1 s",
       "allowed: --dt no longer than --duration"},
      {"time_step_s"});
  expect_message(
      run_auvdx({"simulate", "--scenario", scenario, "--duration", "0.01", "--out", out}),
      {"--duration: key 'duration': value 0.01 s is shorter than the time_step_s 0.05 s",
       "allowed: --duration of at least 0.05 s"});
  expect_message(run_auvdx({"tune", "--scenario", scenario, "--space", data("spaces/gains-qv.yaml"),
                            "--duration", "0.01", "--out", out}),
                 {"--duration: key 'duration'", "allowed: --duration of at least 0.05 s"});
  EXPECT_FALSE(fs::exists(out));
}

TEST(CliMessages, EmptyOutSaysSoAndWhatItTakes) {
  expect_message(
      run_auvdx({"simulate", "--scenario", data("scenarios/qv-linear.yaml"), "--out", ""}),
      {"--out: key 'out': is empty", "allowed: a directory path"},
      {"input: cannot be created", "Invalid argument"});
  expect_message(
      run_auvdx({"montecarlo", "--scenario", data("scenarios/qv-linear.yaml"), "--uncertainty",
                 data("uncertainty/coefficients-20pct.yaml"), "--out="}),
      {"--out: key 'out': is empty", "allowed: a directory path"});
}

}  // namespace
