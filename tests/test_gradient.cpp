// The exact gradient of the ceres objective ½‖r‖² (tuning/tuner.hpp least_squares_cost): the
// fast Jet run (gains only: plant and nominal model in double) gives the gradient of the
// all-Jet run (CG among the parameters: both models in Jet) to rounding, and both agree with
// central differences (gradient_test_support.hpp); so does the gradient with the CG free.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "auvdx/core/loader.hpp"
#include "auvdx/tuning/space.hpp"
#include "auvdx/tuning/tuner.hpp"
#include "gradient_test_support.hpp"
#include "test_support.hpp"

namespace auvdx {
namespace {

using tuning::least_squares_cost;
using tuning::SearchSpace;

/// The twelve k/λ/Γ/β gains of gains-qv.yaml, optionally followed by x_g and z_g.
SearchSpace gains_space(bool with_cg) {
  const SearchSpace g = tuning::load_space(test::data("spaces/gains-qv.yaml"));
  std::vector<tuning::ParamSpec> free = g.free;
  if (with_cg) {
    free.push_back({"x_g", -0.2, 0.2, false});
    free.push_back({"z_g", 0.0, 0.3, false});
  }
  return tuning::make_space(std::move(free), with_cg ? "gains-and-cg" : "gains");
}

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

// Limits off (monitored only): the runs are smooth in the parameters, so the central
// differences are a fair reference. One QV and one CL case: CL's model leaves the CG out, its
// plant does not.
std::vector<RunSpec> smooth_cases() {
  return {test::setup_for("qv-complex-1.yaml", 20, false),
          test::setup_for("cl-linear.yaml", 20, false)};
}

TEST(Gradient, GainsOnlyWithModelsInDoubleEqualsAllJetRun) {
  const std::vector<RunSpec> cases = smooth_cases();
  const SearchSpace fast = gains_space(false);
  const SearchSpace all_jet = gains_space(true);
  const std::vector<double> x12 = tuning::start_point(cases, fast);
  const std::vector<double> x14 = tuning::start_point(cases, all_jet);
  ASSERT_EQ(x14.size(), 14u);
  ASSERT_TRUE(std::equal(x12.begin(), x12.end(), x14.begin()));
  std::vector<double> g12, g14;
  const double f12 = least_squares_cost(cases, fast, x12, &g12);
  const double f14 = least_squares_cost(cases, all_jet, x14, &g14);
  ASSERT_EQ(g12.size(), 12u);
  ASSERT_EQ(g14.size(), 14u);
  // The same residuals: the model coefficients are computed in double on one path and in Jet
  // (a·(1/b) for a/b) on the other, so the two agree to rounding, not bit for bit.
  EXPECT_NEAR(f12, f14, 1e-12 * f14);
  EXPECT_DOUBLE_EQ(f12, least_squares_cost(cases, fast, x12, nullptr));
  const double gmax = max_abs(g14);
  ASSERT_GT(gmax, 0.0);
  for (std::size_t i = 0; i < 12; ++i) {
    EXPECT_NEAR(g12[i], g14[i], 1e-12 * std::max(std::abs(g14[i]), 1e-3 * gmax))
        << fast.free[i].name;
  }
  // The CG enters the all-Jet run: its derivatives are not zero.
  EXPECT_GT(std::abs(g14[12]) + std::abs(g14[13]), 0.0);
  gradient_test::expect_gradient_matches(cases, fast, x12);
}

TEST(Gradient, CgFreeMatchesCentralDifferences) {
  // x_g and z_g with two gains (the Jet<4> path), both models in Jet.
  const std::vector<RunSpec> cases = smooth_cases();
  const SearchSpace sp = tuning::parse_space(R"(
free:
  - {name: k_theta, lo: 0.1,  hi: 10,  scale: log}
  - {name: beta2,   lo: 0.01, hi: 10,  scale: log}
  - {name: x_g,     lo: -0.2, hi: 0.2}
  - {name: z_g,     lo: 0.0,  hi: 0.3}
weights: {rms_e_L: 1, rms_e_A: 2, effort: 0.1}
)",
                                             "cg-space");
  const std::vector<double> x = tuning::start_point(cases, sp);
  std::vector<double> g;
  least_squares_cost(cases, sp, x, &g);
  ASSERT_GT(std::abs(g[2]) + std::abs(g[3]), 0.0);
  gradient_test::expect_gradient_matches(cases, sp, x);
}

TEST(Gradient, FastAndAllJetAgreeAfterADivergence) {
  // A speed bound the vehicle passes while it accelerates: the run "diverges" and its last
  // samples carry the constant penalty residuals (zero derivative) on both paths.
  const std::vector<RunSpec> cases{
      test::edit_scenario(test::setup_for("qv-complex-1.yaml", 20, false),
                          [](Scenario& sc) { sc.divergence.max_speed_m_s = 0.3; })};
  const SearchSpace fast = gains_space(false);
  const SearchSpace all_jet = gains_space(true);
  const std::vector<double> x12 = tuning::start_point(cases, fast);
  ASSERT_TRUE(tuning::case_costs(cases, fast, x12)[0].diverged);
  std::vector<double> g12, g14;
  const double f12 = least_squares_cost(cases, fast, x12, &g12);
  const double f14 = least_squares_cost(cases, all_jet, tuning::start_point(cases, all_jet), &g14);
  EXPECT_DOUBLE_EQ(f12, least_squares_cost(cases, fast, x12, nullptr));
  EXPECT_NEAR(f12, f14, 1e-12 * f14);
  const double gmax = max_abs(g14);
  ASSERT_GT(gmax, 0.0);
  for (std::size_t i = 0; i < 12; ++i) {
    EXPECT_NEAR(g12[i], g14[i], 1e-12 * std::max(std::abs(g14[i]), 1e-3 * gmax))
        << fast.free[i].name;
  }
}

}  // namespace
}  // namespace auvdx
