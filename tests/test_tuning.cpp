// Tuning: the Ceres Jacobian against central differences, each method lowering the cost from
// a poor start, determinism across thread counts and concurrent calls, bad space files, the
// worst-case aggregate over cases. The tune command: test_tune_cli.cpp, test_tune_robust.cpp.
#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>
#include <string>
#include <type_traits>
#include <utility>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/tuning/space.hpp"
#include "auvdx/tuning/tuner.hpp"
#include "gradient_test_support.hpp"
#include "test_support.hpp"

namespace {

using namespace auvdx;
using namespace auvdx::tuning;

using auvdx::test::kData;
using auvdx::test::setup_for;
using gradient_test::expect_gradient_matches;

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
  o.method = parse_tune_method(GetParam().method);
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
  o.method = parse_tune_method(GetParam().method);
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
  o.method = parse_tune_method(method);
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
  o.method = parse_tune_method("nlopt:LN_BOBYQA");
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
  o.method = parse_tune_method("nlopt:GN_CRS2_LM");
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
    try {
      o.method = parse_tune_method(m);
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
  o.method = parse_tune_method("heuristic");
  try {
    tune(cases, wide, o);
    FAIL() << "accepted z_g beyond h/2";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "wide.yaml");
    EXPECT_NE(std::string(e.what()).find("h/2"), std::string::npos) << e.what();
  }
}

TEST(TuningOptions, MethodSpellingsRoundTripThroughTheOneNameTable) {
  for (const auto& [kind, name] : kTuneMethodNames.entries) {
    EXPECT_EQ(kTuneMethodNames.parse(name, "f", "k"), kind) << name;
    EXPECT_STREQ(kTuneMethodNames.name(kind), name);
  }
  EXPECT_EQ(kTuneMethodNames.names(), (std::vector<std::string>{"nlopt", "ceres", "heuristic"}));
  EXPECT_EQ(TuneOptions{}.method.spelling(), "nlopt:LN_BOBYQA");
  for (const std::string m : {"nlopt:LN_BOBYQA", "nlopt:LN_SBPLX", "nlopt:GN_MLSL_LDS+LN_BOBYQA",
                              "nlopt:AUGLAG+LN_COBYLA", "ceres", "heuristic"}) {
    EXPECT_EQ(parse_tune_method(m).spelling(), m);
  }
  const TuneMethod g = parse_tune_method("nlopt:GN_MLSL_LDS+LN_SBPLX");
  EXPECT_EQ(g.kind, TuneMethodKind::kNlopt);
  EXPECT_EQ(g.algorithm, "GN_MLSL_LDS");
  EXPECT_EQ(g.local, "LN_SBPLX");
  EXPECT_EQ(parse_tune_method("heuristic").kind, TuneMethodKind::kHeuristic);
  EXPECT_EQ(parse_tune_method("ceres").kind, TuneMethodKind::kCeres);
  try {
    parse_tune_method("simplex");
    FAIL() << "accepted simplex";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "--method");
    EXPECT_EQ(e.key(), "method");
    EXPECT_EQ(e.problem(),
              "'simplex' is not a method; allowed: nlopt:ALG[+LOCAL], ceres, heuristic");
  }
  // The names are those of kTuneMethodNames exactly: no prefix or case folding.
  for (const std::string bad : {"Ceres", "heuristic ", "nlopt", "nlopt:", "ceres:LN_BOBYQA"}) {
    EXPECT_THROW(parse_tune_method(bad), InputError) << bad;
  }
  // A method built in code is checked by tune() with the same rules.
  const std::vector<RunSpec> cases{setup_for("qv-linear.yaml", 5)};
  TuneOptions o;
  o.jobs = 1;
  o.budget = 2;
  o.method.algorithm = "LN_FOO";
  try {
    tune(cases, small_space(), o);
    FAIL() << "tune accepted LN_FOO";
  } catch (const InputError& e) {
    EXPECT_NE(e.problem().find("unknown NLopt algorithm 'LN_FOO' in 'nlopt:LN_FOO'"),
              std::string::npos)
        << e.what();
  }
}

TEST(TuningOptions, StopReasonsRoundTripAndNameTheBudgetEnd) {
  EXPECT_EQ(kStopReasonNames.names(),
            (std::vector<std::string>{"interrupted", "wall-time budget reached",
                                      "evaluation budget reached"}));
  for (const auto& [reason, name] : kStopReasonNames.entries) {
    EXPECT_EQ(kStopReasonNames.parse(name, "f", "k"), reason) << name;
  }
  RunSpec s = setup_for("qv-linear.yaml", 10);
  make_poor(s);
  TuneOptions o;
  o.jobs = 1;
  o.budget = 3;
  o.method = parse_tune_method("nlopt:LN_BOBYQA");
  EXPECT_EQ(tune({s}, small_space(), o).termination, "evaluation budget reached");
  o.method = parse_tune_method("heuristic");
  EXPECT_EQ(tune({s}, small_space(), o).termination, "evaluation budget reached after 1 pass(es)");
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
  o.method = parse_tune_method("ceres");
  EXPECT_THROW(tune(cases, sp, o), InputError);  // not a sum of squares
}

}  // namespace
