// The tune command with a robust space (sampled draws, a robust aggregate): the Monte Carlo
// report of the tuned against the start gains (DIR/montecarlo, fresh draws, the threshold
// reaching it, the reported costs those of the space), --mc-samples checked before any
// output, ceres refusing a non-mean aggregate. The robust cost itself: test_robust_tuning.cpp.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "auvdx/core/errors.hpp"
#include "auvdx/tuning/space.hpp"
#include "auvdx/tuning/tuner.hpp"
#include "test_support.hpp"
#include "tune_test_support.hpp"

namespace {

using namespace auvdx;
using namespace auvdx::tuning;

using auvdx::test::kData;
using auvdx::test::setup_for;
using namespace tune_test;

TEST(TuningCli, RobustSpaceWritesTheMonteCarloReportOfTheTunedGains) {
  const std::string out = temp_out("robust");
  std::filesystem::remove_all(out);
  run_cli({"--scenario", kData + "/scenarios/qv-complex-1.yaml", "--space",
           kData + "/spaces/gains-qv-robust-cvar.yaml", "--method", "nlopt:LN_BOBYQA", "--budget",
           "3", "--duration", "20", "--jobs", "2", "--mc-samples", "8", "--require",
           "RMS_e_L<=0.001", "--out", out});
  std::ifstream js(out + "/summary.json");
  const nlohmann::json s = nlohmann::json::parse(js);
  EXPECT_EQ(s["aggregate"], "cvar:0.9");
  EXPECT_EQ(s["draws"]["count"], 16);
  EXPECT_EQ(s["draws"]["sampling"], "sobol");
  EXPECT_EQ(s["montecarlo"]["samples"], 8);
  EXPECT_EQ(s["montecarlo"]["seed"], 2);  // fresh draws: the space's seed + 1
  EXPECT_EQ(s["montecarlo"]["cases"], nlohmann::json::array({"tuned", "start"}));
  // The Monte Carlo set: both cases under the same 8 draws.
  for (const char* f : {"samples.csv", "summary.json", "report.html"}) {
    EXPECT_TRUE(std::filesystem::exists(out + "/montecarlo/" + f)) << f;
  }
  // The requirement reaches the report: no run keeps RMS‖e_L‖ below 1 mm.
  std::ifstream mj(out + "/montecarlo/summary.json");
  const nlohmann::json m = nlohmann::json::parse(mj);
  EXPECT_EQ(m["cases"]["tuned"]["runs"]["broke_requirement"], 8) << m["cases"]["tuned"]["runs"];
  std::ifstream ms(out + "/montecarlo/samples.csv");
  std::string line;
  int rows = 0;
  std::getline(ms, line);
  while (std::getline(ms, line)) ++rows;
  EXPECT_EQ(rows, 16);
  std::ifstream page(out + "/report.html");
  const std::string html((std::istreambuf_iterator<char>(page)), std::istreambuf_iterator<char>());
  EXPECT_NE(html.find("montecarlo/report.html"), std::string::npos);
  // The reported robust costs are those of the space at the start and tuned points.
  const SearchSpace sp = load_space(kData + "/spaces/gains-qv-robust-cvar.yaml");
  std::vector<double> x0, x1;
  for (const auto& p : s["parameters"]) {
    x0.push_back(p["start"].get<double>());
    x1.push_back(p["tuned"].get<double>());
  }
  const std::vector<RunSpec> cases{setup_for("qv-complex-1.yaml", 20)};
  EXPECT_DOUBLE_EQ(cost(cases, sp, x0), s["start_cost"].get<double>());
  EXPECT_DOUBLE_EQ(cost(cases, sp, x1), s["final_cost"].get<double>());
  std::filesystem::remove_all(out);
}

TEST(TuningCli, MonteCarloSamplesAreCheckedBeforeAnyOutput) {
  const std::string out = temp_out("mc-flags");
  std::filesystem::remove_all(out);
  struct Bad {
    std::string space, samples, says;
  };
  for (const Bad& b : {Bad{"gains-qv-robust-cvar.yaml", "100", "power of two"},
                       Bad{"gains-qv-robust-cvar.yaml", "1", "[2, 10000000]"},
                       Bad{"gains-qv.yaml", "64", "no sampled draws"}}) {
    try {
      run_cli({"--scenario", kData + "/scenarios/qv-complex-1.yaml", "--space",
               kData + "/spaces/" + b.space, "--budget", "2", "--mc-samples", b.samples, "--out",
               out});
      ADD_FAILURE() << b.samples << " accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "--mc-samples") << e.what();
      EXPECT_NE(e.problem().find(b.says), std::string::npos) << e.what();
    }
    EXPECT_FALSE(std::filesystem::exists(out));
  }
}

TEST(TuningCli, CeresWithANonMeanAggregateIsRefusedBeforeAnyOutput) {
  const std::string out = temp_out("ceres-cvar");
  std::filesystem::remove_all(out);
  try {
    run_cli({"--scenario", kData + "/scenarios/qv-complex-1.yaml", "--space",
             kData + "/spaces/gains-qv-robust-cvar.yaml", "--method", "ceres", "--budget", "2",
             "--out", out});
    ADD_FAILURE() << "cvar accepted with ceres";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), kData + "/spaces/gains-qv-robust-cvar.yaml");
    EXPECT_EQ(e.key(), "aggregate");
    EXPECT_NE(e.problem().find("allowed with --method ceres: mean"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
