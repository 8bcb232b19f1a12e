// Robust tuning over sampled draws: a space with `uncertainty`, `draws`, `sampling`, `seed`
// and a robust aggregate. The cost is the aggregate of the K × cases per-run costs under the
// same K draws for every point (common random numbers); zero-variance draws give the nominal
// cost; one or two threads give the same bytes; bad spaces are refused naming the key; a short
// robust tune lowers the robust cost.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <variant>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/tuning/estimators.hpp"
#include "auvdx/tuning/space.hpp"
#include "auvdx/tuning/tuner.hpp"

namespace {

using namespace auvdx;
using namespace auvdx::tuning;

const std::string kData = AUVDX_DATA_DIR;
const std::string kCoefficients = kData + "/uncertainty/coefficients-20pct.yaml";

/// A unique temporary directory, removed with the object.
struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string& tag)
      : path(std::filesystem::temp_directory_path() /
             ("auvdx-test-robust-" + tag + "-" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
  std::string write(const std::string& name, const std::string& text) const {
    const std::string p = (path / name).string();
    std::ofstream(p) << text;
    return p;
  }
};

RunSpec complex_case(double duration_s) {
  ScenarioFile sc = load_scenario(kData + "/scenarios/qv-complex-1.yaml");
  sc.scenario.duration_s = duration_s;
  return make_run(sc);
}

const char* const kFree =
    "free:\n"
    "  - {name: k_x, lo: 0.02, hi: 2.0, scale: log}\n"
    "  - {name: lambda1, lo: 0.01, hi: 1.0, scale: log}\n"
    "  - {name: Gamma2, lo: 0.01, hi: 100, scale: log}\n";

std::string robust_text(const std::string& uncertainty, int draws, const std::string& aggregate,
                        const std::string& extra = "") {
  return std::string(kFree) + "uncertainty: " + uncertainty + "\ndraws: " + std::to_string(draws) +
         "\naggregate: " + aggregate + "\n" + extra;
}

/// The cost of each draw computed one run at a time: the case drawn at unit point k, then
/// the space's cost of that single run at x.
std::vector<double> per_draw_costs(const RunSpec& nominal, const SearchSpace& sp,
                                   const std::vector<double>& x) {
  std::vector<double> out;
  const SampledDraws& d = *sp.draws;
  for (std::size_t k = 0; k < d.count; ++k) {
    const RunSpec drawn = d.spec.draw(nominal, d.points.row(k));
    out.push_back(case_costs({drawn}, sp, x, false).front().cost);
  }
  return out;
}

TEST(RobustTuning, CostIsTheAggregateOfThePerDrawCosts) {
  const std::vector<RunSpec> cases{complex_case(40.0)};
  struct Agg {
    const char* spelling;
    std::function<double(std::span<const double>)> by_hand;
  };
  const std::vector<Agg> aggs{
      {"mean", [](std::span<const double> c) { return mean(c); }},
      {"worst", [](std::span<const double> c) { return *std::max_element(c.begin(), c.end()); }},
      {"quantile:0.75", [](std::span<const double> c) { return quantile(c, 0.75); }},
      {"cvar:0.8", [](std::span<const double> c) { return cvar(c, 0.8); }},
      {"mean+2*std", [](std::span<const double> c) { return mean_plus_k_std(c, 2.0); }}};
  std::vector<double> first;
  for (const Agg& a : aggs) {
    const SearchSpace sp = parse_space(robust_text(kCoefficients, 5, a.spelling), "robust.yaml");
    ASSERT_TRUE(sp.draws);
    EXPECT_EQ(sp.aggregate_spelling(), a.spelling);
    EXPECT_EQ(sp.draws->points.rows(), 5u);
    EXPECT_EQ(sp.draws->points.cols(), 17u);
    const std::vector<double> x = start_point(cases, sp);
    const std::vector<double> c = per_draw_costs(cases[0], sp, x);
    if (first.empty()) first = c;
    EXPECT_EQ(c, first) << "the draws are the same for every space with the same seed";
    EXPECT_DOUBLE_EQ(cost(cases, sp, x), a.by_hand(c)) << a.spelling;
  }
  // The draws move the plant: the per-draw costs differ from one another.
  EXPECT_NE(*std::min_element(first.begin(), first.end()),
            *std::max_element(first.begin(), first.end()));
  // Another seed, other draws.
  const SearchSpace other =
      parse_space(robust_text(kCoefficients, 5, "cvar:0.8", "seed: 2\n"), "robust.yaml");
  EXPECT_NE(per_draw_costs(cases[0], other, start_point(cases, other)), first);
}

TEST(RobustTuning, OneAggregateFieldHoldsEitherFormOfTheFile) {
  const SearchSpace plain = parse_space(kFree, "plain.yaml");
  ASSERT_TRUE(std::holds_alternative<Aggregate>(plain.aggregate));
  EXPECT_EQ(std::get<Aggregate>(plain.aggregate), Aggregate::kMean);
  EXPECT_EQ(plain.robust(), nullptr);
  const SearchSpace worst = parse_space(std::string(kFree) + "aggregate: worst\n", "worst.yaml");
  ASSERT_TRUE(std::holds_alternative<Aggregate>(worst.aggregate));
  EXPECT_EQ(std::get<Aggregate>(worst.aggregate), Aggregate::kWorst);
  EXPECT_EQ(worst.aggregate_spelling(), "worst");
  const SearchSpace cv = parse_space(robust_text(kCoefficients, 4, "cvar:0.9"), "robust.yaml");
  ASSERT_NE(cv.robust(), nullptr);
  EXPECT_EQ(cv.robust()->kind, RobustAggregate::kCvar);
  EXPECT_EQ(cv.robust()->parameter, 0.9);
  EXPECT_EQ(cv.aggregate_spelling(), "cvar:0.9");
  const SearchSpace ms = parse_space(robust_text(kCoefficients, 4, "mean+2*std"), "robust.yaml");
  ASSERT_NE(ms.robust(), nullptr);
  EXPECT_EQ(ms.robust()->kind, RobustAggregate::kMeanPlusKStd);
  EXPECT_EQ(aggregate_spelling(ms.aggregate), "mean+2*std");
  // Each spelling reads back as itself.
  for (const std::string a : {"mean", "worst", "quantile:0.25", "cvar:0.5", "mean+1.5*std"}) {
    EXPECT_EQ(aggregate_spelling(parse_case_aggregate(a, "f", "aggregate")), a);
  }
  try {
    parse_case_aggregate("median", "s.yaml", "aggregate");
    FAIL() << "median accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "s.yaml");
    EXPECT_EQ(e.key(), "aggregate");
    EXPECT_EQ(e.problem().rfind("'median' is not an aggregate; allowed: mean, worst, ", 0), 0u)
        << e.problem();
  }
  // A robust aggregate without draws is refused when the file is read.
  try {
    parse_space(std::string(kFree) + "aggregate: cvar:0.9\n", "nodraws.yaml");
    FAIL() << "cvar without draws accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "aggregate");
    EXPECT_EQ(e.problem().rfind("'cvar:0.9' aggregates sampled draws", 0), 0u) << e.problem();
  }
  // Least squares takes the mean only, in either form.
  SearchSpace sp = parse_space(kFree, "plain.yaml");
  EXPECT_NO_THROW(check_least_squares(sp));
  sp.aggregate = Aggregate::kWorst;
  EXPECT_THROW(check_least_squares(sp), InputError);
  sp.aggregate = parse_robust_aggregate("cvar:0", "f", "aggregate");
  EXPECT_THROW(check_least_squares(sp), InputError);
}

TEST(RobustTuning, SeveralCasesAggregateOverDrawsTimesCases) {
  const std::vector<RunSpec> cases{complex_case(30.0), complex_case(20.0)};
  const SearchSpace sp = parse_space(robust_text(kCoefficients, 3, "cvar:0.5"), "robust.yaml");
  const std::vector<RunSpec> runs = sampled_cases(cases, sp);
  ASSERT_EQ(runs.size(), 6u);
  // Run k·n + c is case c under draw k.
  for (std::size_t k = 0; k < 3; ++k) {
    for (std::size_t c = 0; c < 2; ++c) {
      EXPECT_EQ(runs[k * 2 + c].scenario().duration_s, cases[c].scenario().duration_s);
      EXPECT_EQ(runs[k * 2 + c].vehicle().params().X_u,
                sp.draws->spec.draw(cases[c], sp.draws->points.row(k)).vehicle().params().X_u);
    }
  }
  const std::vector<double> x = start_point(cases, sp);
  std::vector<double> c;
  for (const CaseCost& e : case_costs(runs, sp, x)) c.push_back(e.cost);
  EXPECT_DOUBLE_EQ(cost(cases, sp, x), cvar(c, 0.5));
}

TEST(RobustTuning, ZeroVarianceDrawsReduceToTheNominalCost) {
  TempDir dir("zero");
  dir.write("fixed.yaml",
            "parameters:\n"
            "  - {name: added_mass.X_udot_kg, relative: true, fixed: 1}\n"
            "  - {name: damping_linear.N_r_Nms, relative: true, fixed: 1}\n"
            "  - {name: x_g, relative: true, fixed: 1}\n");
  const std::vector<RunSpec> cases{complex_case(40.0)};
  const SearchSpace nominal = parse_space(std::string(kFree), (dir.path / "n.yaml").string());
  const std::vector<double> x = start_point(cases, nominal);
  const double c0 = cost(cases, nominal, x);
  for (const char* agg : {"mean", "worst", "quantile:0.9", "cvar:0.9", "mean+2*std"}) {
    for (const char* sampling : {"random", "sobol"}) {
      const std::string space =
          dir.write("space.yaml",
                    robust_text("fixed.yaml", 4, agg, std::string("sampling: ") + sampling + "\n"));
      const SearchSpace sp = load_space(space);
      EXPECT_DOUBLE_EQ(cost(cases, sp, x), c0) << agg << " " << sampling;
    }
  }
}

TEST(RobustTuning, SameSeedSameBytesForOneAndTwoThreads) {
  const std::vector<RunSpec> cases{complex_case(30.0)};
  const SearchSpace sp = parse_space(
      robust_text(kCoefficients, 4, "cvar:0.75", "sampling: sobol\nseed: 3\n"), "robust.yaml");
  TuneOptions o;
  o.method = parse_tune_method("nlopt:LN_BOBYQA");
  o.budget = 8;
  o.show_progress = false;
  o.jobs = 1;
  const TuneResult a = tune(cases, sp, o);
  o.jobs = 2;
  const TuneResult b = tune(cases, sp, o);
  ASSERT_EQ(a.history_cost.size(), b.history_cost.size());
  for (std::size_t i = 0; i < a.history_cost.size(); ++i) {
    EXPECT_EQ(a.history_cost[i], b.history_cost[i]) << i;  // bit for bit
    EXPECT_EQ(a.history_params[i], b.history_params[i]) << i;
  }
  EXPECT_EQ(a.final_params, b.final_params);
  // The space loaded again draws the same points, so the cost repeats exactly.
  const SearchSpace again = parse_space(
      robust_text(kCoefficients, 4, "cvar:0.75", "sampling: sobol\nseed: 3\n"), "robust.yaml");
  EXPECT_EQ(cost(cases, again, a.final_params), a.final_cost);
}

TEST(RobustTuning, AShortRobustTuneLowersTheRobustCost) {
  std::vector<RunSpec> cases{complex_case(40.0)};
  // A poor start: a slow kinematic loop.
  ControllerConfig c = cases[0].controller();
  c.gains.gains.k_x = 0.03;
  cases[0] = cases[0].with_controller(c);
  const SearchSpace sp = parse_space(robust_text(kCoefficients, 4, "cvar:0.75"), "robust.yaml");
  TuneOptions o;
  o.method = parse_tune_method("nlopt:LN_BOBYQA");
  o.budget = 20;
  o.show_progress = false;
  const TuneResult r = tune(cases, sp, o);
  EXPECT_LT(r.final_cost, 0.99 * r.start_cost);
  // Both ends are the robust cost of their points.
  EXPECT_EQ(r.start_cost, cost(cases, sp, r.start_params));
  EXPECT_EQ(r.final_cost, cost(cases, sp, r.final_params));
}

TEST(RobustTuning, BundledRobustSpaceLoadsWithItsDraws) {
  const SearchSpace sp = load_space(kData + "/spaces/gains-qv-robust-cvar.yaml");
  ASSERT_TRUE(sp.draws);
  EXPECT_EQ(sp.aggregate_spelling(), "cvar:0.9");
  EXPECT_EQ(sp.draws->count, 16u);
  EXPECT_EQ(sp.draws->sampling, SampleMethod::kSobol);
  EXPECT_EQ(sp.draws->spec.dimension(), 17u);
  EXPECT_EQ(sp.draws->spec.file, std::filesystem::path(kCoefficients).lexically_normal().string());
}

void expect_space_error(const std::string& text, const std::string& key,
                        const std::string& must_contain, const std::string& file = "bad.yaml") {
  try {
    parse_space(text, file);
    FAIL() << "accepted: " << text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), file) << e.what();
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_NE(e.problem().find("allowed"), std::string::npos) << e.what();
    EXPECT_NE(e.problem().find(must_contain), std::string::npos) << e.what();
  }
}

TEST(RobustTuning, BadRobustSpacesAreRefusedNamingTheFileAndKey) {
  const std::string f(kFree);
  expect_space_error(f + "aggregate: cvar:0.9\n", "aggregate", "uncertainty: FILE and draws: K");
  expect_space_error(f + "aggregate: cvar:1.5\n", "aggregate", "quantile:Q");
  expect_space_error(f + "aggregate: median\n", "aggregate", "cvar:Q");
  expect_space_error(f + "draws: 8\n", "draws", "uncertainty: FILE");
  expect_space_error(f + "sampling: sobol\n", "sampling", "uncertainty: FILE");
  expect_space_error(f + "uncertainty: " + kCoefficients + "\n", "draws", "[2, 100000]");
  expect_space_error(robust_text(kCoefficients, 1, "mean"), "draws", "[2, 100000]");
  expect_space_error(f + "uncertainty: " + kCoefficients + "\ndraws: 2.5\n", "draws", "integer");
  expect_space_error(robust_text(kCoefficients, 4, "mean", "sampling: halton\n"), "sampling",
                     "random, sobol");
  expect_space_error(robust_text("no-such-file.yaml", 4, "mean"), "uncertainty",
                     "relative to the space file");
  // A parameter both free and drawn.
  expect_space_error(
      "free: [{name: x_g, lo: -0.1, hi: 0.1}]\nuncertainty: " + kCoefficients + "\ndraws: 4\n",
      "uncertainty", "either tuned or drawn");
  // Errors inside the uncertainty file name that file.
  TempDir dir("bad");
  dir.write("u.yaml", "parameters:\n  - {name: k_y, uniform: {lo: 0, hi: 1}}\n");
  try {
    parse_space(robust_text("u.yaml", 4, "mean"), (dir.path / "s.yaml").string());
    FAIL() << "unknown uncertain parameter accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), (dir.path / "u.yaml").string()) << e.what();
  }
  // Ceres is least squares: only the mean over cases and draws.
  const std::vector<RunSpec> cases{complex_case(10.0)};
  TuneOptions o;
  o.method = parse_tune_method("ceres");
  o.budget = 2;
  o.show_progress = false;
  for (const char* agg : {"cvar:0.9", "worst", "mean+2*std"}) {
    const SearchSpace sp = parse_space(robust_text(kCoefficients, 2, agg), "robust.yaml");
    try {
      tune(cases, sp, o);
      FAIL() << agg << " accepted with ceres";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "robust.yaml");
      EXPECT_EQ(e.key(), "aggregate");
      EXPECT_NE(e.problem().find("allowed with --method ceres: mean"), std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
