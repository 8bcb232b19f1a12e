// Tuning: the Ceres Jacobian against central differences, each method lowering the cost from
// a poor start, determinism across thread counts and concurrent calls, bad space files.
#include <gtest/gtest.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>
#include <utility>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/core/text.hpp"
#include "auvdx/studies/commands.hpp"
#include "auvdx/studies/tune/tune.hpp"
#include "auvdx/tuning/space.hpp"
#include "auvdx/tuning/tuner.hpp"

namespace {

using namespace auvdx;
using namespace auvdx::tuning;

const std::string kData = AUVDX_DATA_DIR;

RunSpec setup_for(const std::string& scenario, double duration_s, bool limits = true) {
  ScenarioFile sc = load_scenario(kData + "/scenarios/" + scenario);
  sc.scenario.duration_s = duration_s;
  RunOverrides ov;
  ov.no_limits = !limits;
  return make_run(sc, ov);
}

/// A deliberately poor start: slow kinematic loop, weak sliding gains, sluggish adaptation.
void make_poor(RunSpec& s) {
  ControllerConfig c = s.controller();
  Gains<double>& g = c.gains.gains;
  g.k_x = 0.03;
  g.k_theta = 0.3;
  g.k_psi = 0.15;
  g.lambda = {0.02, 0.02, 0.02};
  g.beta = {60.0, 5.0, 60.0};
  s = s.with_controller(c);
}

SearchSpace small_space() {
  return parse_space(R"(
free:
  - {name: k_x,     lo: 0.02, hi: 2,   scale: log}
  - {name: k_psi,   lo: 0.08, hi: 8,   scale: log}
  - {name: lambda1, lo: 0.01, hi: 1,   scale: log}
  - {name: beta1,   lo: 0.1,  hi: 100, scale: log}
)",
                     "small-space");
}

/// Central differences of ½‖r‖² with step h_i = 1e-5·max(|x_i|, 1e-2) (truncation error
/// O(h²) ≈ 1e-10 relative, round-off ε·f/h ≈ 1e-11/1e-5: both far below the 1e-4 bound).
std::vector<double> central_gradient(const std::vector<RunSpec>& cases, const SearchSpace& sp,
                                     const std::vector<double>& x) {
  std::vector<double> g(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double h = 1e-5 * std::max(std::abs(x[i]), 1e-2);
    std::vector<double> xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    g[i] =
        (least_squares_cost(cases, sp, xp, nullptr) - least_squares_cost(cases, sp, xm, nullptr)) /
        (2 * h);
  }
  return g;
}

void expect_gradient_matches(const std::vector<RunSpec>& cases, const SearchSpace& sp,
                             const std::vector<double>& x) {
  std::vector<double> g_ad;
  const double f_ad = least_squares_cost(cases, sp, x, &g_ad);
  EXPECT_DOUBLE_EQ(f_ad, least_squares_cost(cases, sp, x, nullptr));
  const std::vector<double> g_fd = central_gradient(cases, sp, x);
  double num = 0, den = 0, gmax = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    num += (g_ad[i] - g_fd[i]) * (g_ad[i] - g_fd[i]);
    den += g_fd[i] * g_fd[i];
    gmax = std::max(gmax, std::abs(g_fd[i]));
  }
  ASSERT_GT(den, 0.0);
  EXPECT_LT(std::sqrt(num / den), 1e-4);
  for (std::size_t i = 0; i < x.size(); ++i) {
    EXPECT_NEAR(g_ad[i], g_fd[i], 1e-4 * gmax) << sp.free[i].name;
  }
}

TEST(TuningJacobian, JetGradientMatchesCentralDifferencesFewParameters) {
  // Limits off and the start at the paper's gains: the run is smooth in the parameters.
  const std::vector<RunSpec> cases{setup_for("qv-linear.yaml", 40, false)};
  const SearchSpace sp = small_space();
  expect_gradient_matches(cases, sp, start_point(cases, sp));
}

TEST(TuningJacobian, JetGradientMatchesCentralDifferencesGainsAndCg) {
  // Seven parameters (the Jet<17> path), CG included, two cases averaged.
  const std::vector<RunSpec> cases{setup_for("qv-linear.yaml", 40, false),
                                   setup_for("qv-complex-1.yaml", 40, false)};
  const SearchSpace sp = parse_space(R"(
free:
  - {name: k_theta, lo: 0.1,  hi: 10,  scale: log}
  - {name: lambda2, lo: 0.01, hi: 1,   scale: log}
  - {name: lambda3, lo: 0.01, hi: 1,   scale: log}
  - {name: Gamma3,  lo: 0.01, hi: 100, scale: log}
  - {name: beta3,   lo: 0.1,  hi: 100, scale: log}
  - {name: x_g,     lo: -0.2, hi: 0.2}
  - {name: z_g,     lo: 0.0,  hi: 0.3}
weights: {rms_e_L: 1, rms_e_A: 2, effort: 0.1}
)",
                                     "cg-space");
  expect_gradient_matches(cases, sp, start_point(cases, sp));
}

TEST(TuningCost, LeastSquaresIsTheMeanSquareCounterpartOfTheRmsCost) {
  // With only the position weight, ½‖r‖² = MS‖e_L‖ = RMS‖e_L‖² of the double run.
  const std::vector<RunSpec> cases{setup_for("qv-linear.yaml", 40)};
  const SearchSpace sp = parse_space(R"(
free: [{name: k_x, lo: 0.02, hi: 2, scale: log}]
weights: {rms_e_L: 1, rms_e_A: 0, effort: 0, saturation: 0}
)",
                                     "rms-only");
  const std::vector<double> x = start_point(cases, sp);
  const double rms = cost(cases, sp, x);
  EXPECT_NEAR(least_squares_cost(cases, sp, x, nullptr), rms * rms, 1e-9 * rms * rms);
  const CaseCost c = case_costs(cases, sp, x).front();
  EXPECT_DOUBLE_EQ(c.cost, c.indices.rms_e_L);
}

TEST(TuningCost, DivergedRunCostsItsIndicesPlusThePenaltyForTheTimeLeft) {
  // J = w_L·RMS‖e_L‖ + w_A·RMS‖e_A‖ + w_u·Σ MIAC_i/τ_i,max + w_s·Σ t_sat,i/T
  //     + P·(1 + (T − t_div)/T), recomputed here from the case's own indices.
  const SearchSpace sp = small_space();
  const CostWeights& w = sp.weights;
  int diverged = 0;
  for (double bound : {0.5, 4.8, 5.4, 1e3}) {
    RunSpec s = setup_for("qv-linear.yaml", 60);
    make_poor(s);
    Scenario sc = s.scenario();
    sc.divergence.max_position_error_m = bound;
    s = s.with_scenario(sc);
    const CaseCost c = case_costs({s}, sp, start_point({s}, sp)).front();
    const double T = s.scenario().duration_s;
    const auto lim = s.vehicle().actuator_limits();
    double j = w.rms_e_L * c.indices.rms_e_L + w.rms_e_A * c.indices.rms_e_A;
    for (int i = 0; i < 3; ++i) {
      j += w.effort * c.indices.miac[i] / lim[i] + w.saturation * c.indices.saturated_s[i] / T;
    }
    if (c.diverged) {
      ++diverged;
      j += w.divergence_penalty * (1.0 + (T - c.diverged_at_s) / T);
    }
    EXPECT_NEAR(c.cost, j, 1e-12 * j) << "bound " << bound;
  }
  EXPECT_GE(diverged, 1);  // the 0.5-m bound trips on the initial 4.5-m offset
}

struct MethodCase {
  std::string method;
  long budget;
};
class TuningMethods : public ::testing::TestWithParam<MethodCase> {};

TEST_P(TuningMethods, LowersTheCostFromAPoorStartOnQvLinear) {
  RunSpec s = setup_for("qv-linear.yaml", 60);
  make_poor(s);
  const std::vector<RunSpec> cases{s};
  const SearchSpace sp = small_space();
  TuneOptions o;
  o.method = GetParam().method;
  o.budget = GetParam().budget;
  o.jobs = 1;
  const TuneResult r = tune(cases, sp, o);
  EXPECT_DOUBLE_EQ(r.start_cost, cost(cases, sp, start_point(cases, sp)));
  EXPECT_LT(r.final_cost, 0.85 * r.start_cost) << r.termination;
  EXPECT_LE(r.evaluations, o.budget);
  ASSERT_EQ(r.history_cost.size(), static_cast<std::size_t>(r.evaluations));
  // The reported best is reproducible and is what the returned gains give.
  EXPECT_DOUBLE_EQ(cost(cases, sp, r.final_params), r.final_cost);
  EXPECT_DOUBLE_EQ(r.gains.gains.k_x, r.final_params[0]);
  EXPECT_DOUBLE_EQ(r.gains.gains.beta[0], r.final_params[3]);
  EXPECT_DOUBLE_EQ(r.gains.gains.k_theta, 0.3);  // fixed parameters keep the start value
}

INSTANTIATE_TEST_SUITE_P(All, TuningMethods,
                         ::testing::Values(MethodCase{"nlopt:LN_BOBYQA", 60},
                                           MethodCase{"nlopt:LN_SBPLX", 80},
                                           MethodCase{"nlopt:GN_CRS2_LM", 80},
                                           MethodCase{"nlopt:GN_MLSL_LDS+LN_BOBYQA", 80},
                                           MethodCase{"ceres", 25}, MethodCase{"heuristic", 80}),
                         [](const auto& info) {
                           std::string n = info.param.method;
                           for (char& c : n) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return n;
                         });

// An interrupted search (TuneOptions::stop) ends at its next evaluation and still returns the
// best point evaluated so far, for every method.
TEST_P(TuningMethods, StopRequestKeepsTheBestPointSoFar) {
  RunSpec s = setup_for("qv-linear.yaml", 60);
  make_poor(s);
  const std::vector<RunSpec> cases{s};
  const SearchSpace sp = small_space();
  std::atomic<bool> stop{false};
  TuneOptions o;
  o.method = GetParam().method;
  o.budget = 1000;
  o.jobs = 1;
  o.stop = StopToken(&stop);
  o.on_evaluation = [&stop](long evaluations, double) {
    if (evaluations >= 8) stop.store(true);
  };
  const TuneResult r = tune(cases, sp, o);
  EXPECT_NE(r.termination.find("interrupted"), std::string::npos) << r.termination;
  EXPECT_GE(r.evaluations, 8);
  EXPECT_LT(r.evaluations, 40);  // a batch or a Ceres iteration may finish, not the budget
  EXPECT_LE(r.final_cost, r.start_cost);
  EXPECT_DOUBLE_EQ(cost(cases, sp, r.final_params), r.final_cost);
  // Stopped before it began: the start point alone, reported as such.
  stop.store(true);
  o.on_evaluation = nullptr;
  const TuneResult r0 = tune(cases, sp, o);
  EXPECT_EQ(r0.evaluations, 1);
  EXPECT_DOUBLE_EQ(r0.final_cost, r0.start_cost);
  EXPECT_NE(r0.termination.find("interrupted"), std::string::npos) << r0.termination;
}

TuneResult tune_with(const std::string& method, int jobs) {
  RunSpec a = setup_for("qv-linear.yaml", 30), b = setup_for("cl-linear.yaml", 30);
  make_poor(a);
  TuneOptions o;
  o.method = method;
  o.budget = 60;
  o.seed = 42;
  o.starts = 3;
  o.jobs = jobs;
  return tune({a, b}, small_space(), o);
}

TEST(TuningDeterminism, SameSeedSameResultForOneAndTwoThreads) {
  for (const std::string m : {"nlopt:GN_CRS2_LM", "heuristic"}) {
    const TuneResult r1 = tune_with(m, 1), r2 = tune_with(m, 2);
    EXPECT_EQ(r1.history_cost, r2.history_cost) << m;
    EXPECT_EQ(r1.history_params, r2.history_params) << m;
    EXPECT_EQ(r1.final_params, r2.final_params) << m;
    EXPECT_EQ(r1.best_start, r2.best_start) << m;
    EXPECT_LT(r1.final_cost, r1.start_cost) << m;
  }
  // A different seed moves the random starts.
  RunSpec a = setup_for("qv-linear.yaml", 30);
  TuneOptions o;
  o.method = "nlopt:LN_BOBYQA";
  o.budget = 4;
  o.starts = 2;
  o.jobs = 1;
  o.seed = 1;
  const TuneResult s1 = tune({a}, small_space(), o);
  o.seed = 2;
  const TuneResult s2 = tune({a}, small_space(), o);
  EXPECT_NE(s1.history_params[2], s2.history_params[2]);
}

TEST(TuningDeterminism, ConcurrentCallsWithOneJobMatchSerial) {
  // The sweep calls tune(jobs = 1) from several TBB tasks at once.
  RunSpec s = setup_for("qv-linear.yaml", 30);
  make_poor(s);
  const std::vector<RunSpec> cases{s};
  const SearchSpace sp = small_space();
  TuneOptions o;
  o.method = "nlopt:GN_CRS2_LM";
  o.budget = 40;
  o.jobs = 1;
  o.seed = 5;
  const TuneResult serial = tune(cases, sp, o);
  std::vector<TuneResult> par(4);
  tbb::parallel_for(0, 4, [&](int i) { par[i] = tune(cases, sp, o); });
  for (const auto& r : par) EXPECT_EQ(r.history_cost, serial.history_cost);
}

/// Expects an InputError naming the file, the key and what is allowed.
void expect_space_error(const std::string& text, const std::string& key,
                        const std::string& must_contain) {
  try {
    parse_space(text, "bad-space.yaml");
    FAIL() << "accepted: " << text;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(e.file(), "bad-space.yaml");
    EXPECT_EQ(e.key(), key) << msg;
    EXPECT_NE(msg.find("bad-space.yaml"), std::string::npos) << msg;
    EXPECT_NE(msg.find(key), std::string::npos) << msg;
    EXPECT_NE(msg.find("allowed"), std::string::npos) << msg;
    EXPECT_NE(msg.find(must_contain), std::string::npos) << msg;
  }
}

TEST(TuningSpaceFile, BadFilesFailWithClearMessages) {
  expect_space_error("free: [{name: k_y, lo: 0.1, hi: 1}]", "free[0].name", "lambda1");
  expect_space_error("free: [{name: k_x, lo: 0.1, hi: 1}, {name: beta1, lo: 2, hi: 1}]",
                     "free[1].lo", "lo < hi");
  expect_space_error("free: [{name: x_g, lo: -0.1, hi: 0.1, scale: log}]", "free[0].lo",
                     "0 < lo < hi");
  expect_space_error("free: [{name: x_g, lo: 0, hi: 0.1, scale: log}]", "free[0].lo",
                     "0 < lo < hi");
  expect_space_error("free: [{name: k_x, lo: 0.1, hi: 1, scale: cubic}]", "free[0].scale",
                     "linear, log");
  expect_space_error("free: [{name: k_x, lo: 0.1, hi: 1}]\naggregate: median", "aggregate",
                     "mean, worst");
  expect_space_error("free: [{name: k_x, lo: 0.1, hi: 1}]\nweights: {rms_e_X: 1}",
                     "weights.rms_e_X", "rms_e_L");
  expect_space_error("free: []", "free", "k_x");
  expect_space_error("free: [{name: k_x, lo: 0.1, hi: 1}, {name: k_x, lo: 0.2, hi: 1}]",
                     "free[1].name", "once");
}

// A SearchSpace is built only by make_space/load_space/parse_space, and its free parameters
// and their binding cannot be changed apart.
static_assert(std::is_const_v<decltype(SearchSpace::free)>);
static_assert(std::is_const_v<decltype(SearchSpace::binding)>);
static_assert(!std::is_default_constructible_v<SearchSpace>);
static_assert(!std::is_copy_assignable_v<SearchSpace>);

TEST(TuningSpaceFile, BoundsOutsideWhatAParameterAcceptsAreRefused) {
  // Absurd log bounds would evaluate k_x = inf (old behaviour); the gain accepts (0, 1e7].
  expect_space_error("free: [{name: k_x, lo: 1e-300, hi: 1e300, scale: log}]", "free[0].hi",
                     "(0, 1e+07]");
  expect_space_error("free: [{name: Gamma1, lo: -1, hi: 1}]", "free[0].lo", "[0, 1e+07]");
  expect_space_error("free: [{name: k_x, lo: 0, hi: 1}]", "free[0].lo", "(0, 1e+07]");
  // A positive lo whose ratio hi/lo overflows cannot be searched in ln p.
  expect_space_error("free: [{name: k_x, lo: 5e-324, hi: 1, scale: log}]", "free[0].lo",
                     "finite hi/lo");
  // The same rule from code.
  try {
    make_space({{"beta2", 0.1, 2e7, true}}, "code-space");
    FAIL() << "accepted beta2 up to 2e7";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "code-space");
    EXPECT_EQ(e.key(), "free[0].hi");
  }
}

TEST(TuningSpaceFile, EveryPointOfASpaceIsAValueItsParameterAccepts) {
  // from_unit stays inside [lo, hi] for every u, and every such value passes the binding's
  // own range check (the one simulate's loaders apply), also at the extreme bounds.
  const SearchSpace extreme = parse_space(
      "free: [{name: k_x, lo: 1e-300, hi: 1e7, scale: log}, "
      "{name: Gamma3, lo: 0, hi: 1e6}, {name: phi_u, lo: 1e-3, hi: 1e6, scale: log}]",
      "extreme.yaml");
  for (const std::string f :
       {"gains-qv.yaml", "gains-qv-robust.yaml", "gains-and-cg.yaml", "remus-gains.yaml"}) {
    const SearchSpace sp = load_space(kData + "/spaces/" + f);
    for (const SearchSpace* s : {&sp, &extreme}) {
      for (std::size_t i = 0; i < s->free.size(); ++i) {
        const ParamSpec& p = s->free[i];
        for (double u = 0.0; u <= 1.0; u += 1.0 / 64) {
          const double x = from_unit(p, u);
          ASSERT_TRUE(x >= p.lo && x <= p.hi) << p.name << " u = " << u << " x = " << x;
          EXPECT_NO_THROW(s->binding.check_value(i, x, "test")) << p.name << " x = " << x;
        }
        EXPECT_EQ(from_unit(p, 0.0), p.lo) << p.name;
        EXPECT_EQ(from_unit(p, 1.0), p.hi) << p.name;
      }
    }
  }
}

TEST(TuningSpaceFile, BundledSpacesLoad) {
  const SearchSpace a = load_space(kData + "/spaces/gains-qv.yaml");
  EXPECT_EQ(a.free.size(), 12u);
  const SearchSpace b = load_space(kData + "/spaces/gains-and-cg.yaml");
  EXPECT_EQ(b.free.back().name, "z_g");
  EXPECT_FALSE(b.free.back().log);
}

TEST(TuningOptions, UnknownMethodOrAlgorithmFailsWithClearMessage) {
  const std::vector<RunSpec> cases{setup_for("qv-linear.yaml", 10)};
  TuneOptions o;
  o.jobs = 1;
  for (const std::string m :
       {"nlopt:LN_BOBYQUA", "nlopt:GN_MLSL_LDS+LN_FOO", "simplex", "nlopt:GN_MLSL_LDS"}) {
    o.method = m;
    try {
      tune(cases, small_space(), o);
      FAIL() << "accepted method " << m;
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("allowed"), std::string::npos) << msg;
      if (m.find("BOBYQUA") != std::string::npos) {
        EXPECT_NE(msg.find("LN_BOBYQUA"), std::string::npos) << msg;
        EXPECT_NE(msg.find("GN_CRS2_LM"), std::string::npos) << msg;  // the list of names
      }
    }
  }
  // CG bounds beyond the hull of the vehicle.
  const SearchSpace wide = parse_space("free: [{name: z_g, lo: 0, hi: 0.9}]", "wide.yaml");
  o.method = "heuristic";
  try {
    tune(cases, wide, o);
    FAIL() << "accepted z_g beyond h/2";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "wide.yaml");
    EXPECT_NE(std::string(e.what()).find("h/2"), std::string::npos) << e.what();
  }
}

/// Runs `auvdx tune ARGS…` through the registered subcommand.
void run_cli(std::vector<std::string> args) {
  CLI::App app;
  auvdx::studies::CliContext ctx;
  auvdx::studies::register_tune(app, ctx);
  args.insert(args.begin(), "tune");
  std::reverse(args.begin(), args.end());  // CLI11 parses a reversed vector
  app.parse(args);
}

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

std::string temp_out(const std::string& tag) {
  return (std::filesystem::temp_directory_path() /
          ("auvdx-test-tune-" + tag + "-" + std::to_string(::getpid())))
      .string();
}

TEST(TuningCli, RobustSpaceWritesTheMonteCarloReportOfTheTunedGains) {
  const std::string out = temp_out("robust");
  std::filesystem::remove_all(out);
  run_cli({"--scenario", kData + "/scenarios/qv-complex-1.yaml", "--space",
           kData + "/spaces/gains-qv-robust-cvar.yaml", "--method", "nlopt:LN_BOBYQA", "--budget",
           "3", "--duration", "20", "--jobs", "2", "--mc-samples", "8", "--threshold",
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
  // The threshold reaches the report: no run keeps RMS‖e_L‖ below 1 mm.
  std::ifstream mj(out + "/montecarlo/summary.json");
  const nlohmann::json m = nlohmann::json::parse(mj);
  EXPECT_EQ(m["cases"]["tuned"]["runs"]["above_threshold"], 8) << m["cases"]["tuned"]["runs"];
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

TEST(TuningCost, WorstCaseAggregateIsTheMaximumOverCases) {
  const std::vector<RunSpec> cases{setup_for("qv-linear.yaml", 30),
                                   setup_for("qv-complex-1.yaml", 30)};
  SearchSpace sp = small_space();
  const auto x = start_point(cases, sp);
  const auto c = case_costs(cases, sp, x);
  EXPECT_DOUBLE_EQ(cost(cases, sp, x), 0.5 * (c[0].cost + c[1].cost));
  sp.aggregate = Aggregate::kWorst;
  EXPECT_DOUBLE_EQ(cost(cases, sp, x), std::max(c[0].cost, c[1].cost));
  TuneOptions o;
  o.method = "ceres";
  EXPECT_THROW(tune(cases, sp, o), InputError);  // not a sum of squares
}

}  // namespace
