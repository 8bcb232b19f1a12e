// The tune command: gains, history and summary it writes (gains.yaml loads), an unknown
// algorithm and non-finite numbers or negative seeds refused naming the flag before any
// output, a process that is not the writer (an MPI rank other than 0) writing nothing. With a
// robust space: test_tune_robust.cpp.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "auvdx/core/engine.hpp"
#include "auvdx/core/errors.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/core/text.hpp"
#include "auvdx/studies/tune/tune.hpp"
#include "test_support.hpp"
#include "tune_test_support.hpp"

namespace {

using namespace auvdx;
using namespace auvdx::tuning;

using auvdx::test::kData;
using namespace tune_test;

TEST(TuningCli, WritesLoadableGainsHistoryAndSummary) {
  const std::string out =
      (std::filesystem::temp_directory_path() / ("auvdx-test-tune-" + std::to_string(::getpid())))
          .string();
  std::filesystem::remove_all(out);
  run_cli({"--scenario", kData + "/scenarios/qv-linear.yaml", "--scenario",
           kData + "/scenarios/cl-linear.yaml", "--space", kData + "/spaces/gains-qv.yaml",
           "--method", "nlopt:LN_BOBYQA", "--budget", "20", "--duration", "30", "--jobs", "1",
           "--out", out});
  std::ifstream js(out + "/summary.json");
  const nlohmann::json s = nlohmann::json::parse(js);
  EXPECT_EQ(s["method"], "nlopt:LN_BOBYQA");
  EXPECT_EQ(s["evaluations"], 20);
  EXPECT_LE(s["final_cost"].get<double>(), s["start_cost"].get<double>());
  ASSERT_EQ(s["cases"].size(), 2u);
  EXPECT_TRUE(s["cases"][1]["after"]["indices"].contains("RMS_e_L"));
  // gains.yaml loads and holds the tuned values; fixed gains (φ) are the start's.
  const GainSet g = load_gains(out + "/gains.yaml");
  EXPECT_NEAR(g.gains.k_x, s["parameters"][0]["tuned"].get<double>(), 1e-9);
  EXPECT_NEAR(g.gains.beta[2], s["parameters"][11]["tuned"].get<double>(), 1e-9);
  EXPECT_DOUBLE_EQ(g.gains.phi[0], 0.05);
  // history.csv: a header and one row per evaluation, with every free parameter.
  std::ifstream hs(out + "/history.csv");
  std::string line;
  std::getline(hs, line);
  EXPECT_EQ(line.rfind("evaluation,cost,best_cost,k_x,", 0), 0u) << line;
  int rows = 0;
  while (std::getline(hs, line)) ++rows;
  EXPECT_EQ(rows, 20);
  EXPECT_TRUE(std::filesystem::exists(out + "/report.html"));
  std::filesystem::remove_all(out);
}

TEST(TuningCli, UnknownAlgorithmIsAnInputErrorBeforeAnyOutput) {
  const std::string out = (std::filesystem::temp_directory_path() /
                           ("auvdx-test-tune-bad-" + std::to_string(::getpid())))
                              .string();
  std::filesystem::remove_all(out);
  EXPECT_THROW(run_cli({"--scenario", kData + "/scenarios/qv-linear.yaml", "--space",
                        kData + "/spaces/gains-qv.yaml", "--method", "nlopt:GN_CRS3", "--duration",
                        "5", "--out", out}),
               InputError);
  EXPECT_FALSE(std::filesystem::exists(out));
  std::filesystem::remove_all(out);
}

TEST(TuningCli, NonFiniteNumbersAndNegativeSeedsAreRefusedNamingTheFlagBeforeAnyOutput) {
  const std::string out = (std::filesystem::temp_directory_path() /
                           ("auvdx-test-tune-flags-" + std::to_string(::getpid())))
                              .string();
  std::filesystem::remove_all(out);
  const std::vector<std::string> base{"--scenario", kData + "/scenarios/qv-linear.yaml",
                                      "--space",    kData + "/spaces/gains-qv.yaml",
                                      "--budget",   "2",
                                      "--jobs",     "1",
                                      "--out",      out};
  const std::vector<std::pair<std::vector<std::string>, std::string>> bad{
      {{"--duration", "nan"}, "--duration"},
      {{"--duration", "inf"}, "--duration"},
      {{"--wall", "nan"}, "--wall"},
      {{"--seed", "-5"}, "--seed"},
      {{"--seed", "1.5"}, "--seed"},
      {{"--max-memory-mb", "nan"}, "--max-memory-mb"},
      {{"--duration", "1e6", "--max-memory-mb", "64"}, "--max-memory-mb"}};
  for (const auto& [extra, flag] : bad) {
    std::vector<std::string> args = base;
    args.insert(args.end(), extra.begin(), extra.end());
    try {
      run_cli(args);
      ADD_FAILURE() << "accepted " << join(extra, " ");
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), flag) << e.what();
      EXPECT_NE(e.problem().find("allowed"), std::string::npos) << e.what();
    } catch (const CLI::ParseError& e) {  // a CLI11 range check (also exit 2, flag named)
      EXPECT_NE(std::string(e.what()).find(flag), std::string::npos) << e.what();
    }
    EXPECT_FALSE(std::filesystem::exists(out)) << join(extra, " ");
  }
  std::filesystem::remove_all(out);
}

/// A backend that evaluates in this process's threads but is not the writer (an MPI rank
/// other than 0).
class NonWriterBackend final : public Backend {
 public:
  std::size_t execute(const EngineJob& job, const EngineOptions& opt) override {
    return threads_.execute(job, opt);
  }
  bool writer() const override { return false; }

 private:
  ThreadBackend threads_;
};

TEST(TuningCli, AProcessThatIsNotTheWriterWritesNothing) {
  const std::string out = temp_out("nonwriter");
  std::filesystem::remove_all(out);
  auvdx::studies::TuneCommandOptions o;
  o.scenarios = {kData + "/scenarios/qv-linear.yaml"};
  o.space = kData + "/spaces/gains-qv.yaml";
  o.budget = 2;
  o.duration = 10.0;
  o.jobs = 1;
  o.out = out;
  NonWriterBackend backend;
  EXPECT_EQ(auvdx::studies::tune_command(o, StopToken{}, &backend), 0);
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
