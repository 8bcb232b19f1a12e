// The exact gradient of the ceres objective ½‖r‖² (tuning/tuner.hpp least_squares_cost) and
// the residuals' Jacobian of the ceres method. With gains only (plant and nominal model in
// double) they run in VDual (tuning/src/vdual.hpp), on every instruction set this processor
// has: the values are the double run's bit for bit, the derivatives those of ceres::Jet to
// rounding and the same bits on every instruction set. The fast run gives the gradient of the
// all-Jet run (CG among the parameters: both models in Jet) to rounding, and both agree with
// central differences (gradient_test_support.hpp); so does the gradient with the CG free.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "auvdx/core/batch.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/tuning/space.hpp"
#include "auvdx/tuning/tuner.hpp"
#include "gradient.hpp"  // tuning/src: the derivative scalar of each path (private)
#include "gradient_test_support.hpp"
#include "test_support.hpp"

namespace auvdx {
namespace {

using tuning::least_squares_cost;
using tuning::SearchSpace;
using tuning::detail::cost_with_gradient;
using tuning::detail::DerivativeScalar;
using tuning::detail::residuals_with_jacobian;
using tuning::detail::vdual_covers;

/// The reference: the closed loop in ceres::Jet (gains only: models in double, as VDual's).
const DerivativeScalar kCeresJet{BatchIsa::kBest, true};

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

/// The first n of the twelve gains (n ≤ 12), or the twelve and φ_u (n = 13).
SearchSpace first_gains(std::size_t n) {
  std::vector<tuning::ParamSpec> free = tuning::load_space(test::data("spaces/gains-qv.yaml")).free;
  free.resize(std::min<std::size_t>(n, 12));
  if (n == 13) free.push_back({"phi_u", 0.01, 1.0, true});
  return tuning::make_space(std::move(free), "gains");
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

/// Each derivative within 1e-12 of the reference's (relative to it, or to 1e-3 of the largest
/// for a component near zero).
void expect_derivatives_near(const std::vector<double>& g, const std::vector<double>& ref,
                             const SearchSpace& sp) {
  ASSERT_EQ(g.size(), ref.size());
  const double gmax = max_abs(ref);
  ASSERT_GT(gmax, 0.0);
  for (std::size_t i = 0; i < g.size(); ++i) {
    EXPECT_NEAR(g[i], ref[i], 1e-12 * std::max(std::abs(ref[i]), 1e-3 * gmax)) << sp.free[i].name;
  }
}

TEST(Gradient, VDualCoversGainsOnlyUpToItsKernelSizes) {
  for (BatchIsa isa : batch_isas()) {
    EXPECT_TRUE(vdual_covers(first_gains(3), isa)) << to_string(isa);
    EXPECT_TRUE(vdual_covers(first_gains(12), isa)) << to_string(isa);
    EXPECT_EQ(vdual_covers(first_gains(13), isa), isa == BatchIsa::kAvx512) << to_string(isa);
    // The CG free: the models in the derivative scalar, which ceres::Jet runs.
    EXPECT_FALSE(vdual_covers(gains_space(true), isa)) << to_string(isa);
  }
  if (best_batch_isa() != BatchIsa::kAvx512) {
    EXPECT_THROW(vdual_covers(first_gains(12), BatchIsa::kAvx512), std::invalid_argument);
  }
}

TEST(Gradient, VDualOnEveryInstructionSetMatchesCeresJet) {
  const std::vector<RunSpec> cases = smooth_cases();
  for (std::size_t n : {3, 12, 13}) {
    const SearchSpace sp = first_gains(n);
    const std::vector<double> x = tuning::start_point(cases, sp);
    std::vector<double> g_jet;
    const double f_jet = cost_with_gradient(cases, sp, x, g_jet, kCeresJet);
    const double f_double = least_squares_cost(cases, sp, x, nullptr);
    std::vector<double> g_first;
    for (BatchIsa isa : batch_isas()) {
      if (!vdual_covers(sp, isa)) continue;
      SCOPED_TRACE(std::string(to_string(isa)) + ", " + std::to_string(n) + " gains");
      std::vector<double> g;
      const double f = cost_with_gradient(cases, sp, x, g, {isa});
      // The value parts are the double run's operations: the same cost, bit for bit. (Jet forms
      // a quotient's value as a·(1/b), which moves the last bits of the run.)
      EXPECT_EQ(f, f_double);
      EXPECT_NEAR(f, f_jet, 1e-13 * f_jet);
      expect_derivatives_near(g, g_jet, sp);
      // Slot by slot the same IEEE operations whatever the register width.
      if (g_first.empty()) {
        g_first = g;
      } else {
        EXPECT_EQ(g, g_first);
      }
    }
    EXPECT_FALSE(g_first.empty());
  }
}

TEST(Gradient, VDualOnEveryInstructionSetMatchesCentralDifferences) {
  const std::vector<RunSpec> cases = smooth_cases();
  const SearchSpace sp = first_gains(12);
  const std::vector<double> x = tuning::start_point(cases, sp);
  for (BatchIsa isa : batch_isas()) {
    SCOPED_TRACE(to_string(isa));
    std::vector<double> g;
    const double f = cost_with_gradient(cases, sp, x, g, {isa});
    gradient_test::expect_matches_central_differences(cases, sp, x, f, g);
  }
}

/// The stacked residuals and Jacobian (rows × n) of the ceres method at v.
struct Jacobian {
  std::vector<double> r, j;
  std::vector<tuning::CaseCost> cc;
};
Jacobian jacobian_at(const std::vector<RunSpec>& cases, const SearchSpace& sp,
                     const std::vector<double>& v, bool log_vars, DerivativeScalar with) {
  long rows = 0;
  for (const RunSpec& c : cases) rows += 8 * c.scenario().sample_count();
  Jacobian out;
  out.r.assign(static_cast<std::size_t>(rows), 0.0);
  out.j.assign(static_cast<std::size_t>(rows) * v.size(), 0.0);
  residuals_with_jacobian(cases, sp, v, log_vars, out.r.data(), out.j.data(), out.cc, false, with);
  return out;
}

TEST(Gradient, VDualJacobianOnEveryInstructionSetMatchesCeresJet) {
  const std::vector<RunSpec> cases = smooth_cases();
  const SearchSpace sp = first_gains(12);
  const std::vector<double> x0 = tuning::start_point(cases, sp);
  // The ceres method's variables: ln p for the log-scaled gains (all twelve here).
  std::vector<double> y(x0.size()), x(x0.size());
  for (std::size_t i = 0; i < x0.size(); ++i) {
    ASSERT_TRUE(sp.free[i].log);
    y[i] = std::log(x0[i]);
    x[i] = std::exp(y[i]);
  }
  const Jacobian jet = jacobian_at(cases, sp, y, true, kCeresJet);
  const std::size_t n = y.size(), rows = jet.r.size();
  // Scale of each column of the reference.
  std::vector<double> col_max(n, 0.0);
  for (std::size_t k = 0; k < rows; ++k) {
    for (std::size_t i = 0; i < n; ++i)
      col_max[i] = std::max(col_max[i], std::abs(jet.j[k * n + i]));
  }
  // ½‖r‖² summed case by case as least_squares_cost sums it.
  auto half_sq = [&](const std::vector<double>& r) {
    double f = 0;
    std::size_t k = 0;
    for (const RunSpec& c : cases) {
      double ss = 0;
      for (long m = 0; m < 8 * c.scenario().sample_count(); ++m, ++k) ss += r[k] * r[k];
      f += 0.5 * ss;
    }
    return f;
  };
  const double f_double = least_squares_cost(cases, sp, x, nullptr);
  std::vector<double> first_r, first_j;
  for (BatchIsa isa : batch_isas()) {
    SCOPED_TRACE(to_string(isa));
    const Jacobian v = jacobian_at(cases, sp, y, true, {isa});
    ASSERT_EQ(v.cc.size(), cases.size());
    EXPECT_EQ(half_sq(v.r), f_double);  // the double run's residuals, bit for bit
    double worst = 0;
    for (std::size_t k = 0; k < rows; ++k) {
      for (std::size_t i = 0; i < n; ++i) {
        worst = std::max(worst, std::abs(v.j[k * n + i] - jet.j[k * n + i]) / col_max[i]);
      }
    }
    EXPECT_LT(worst, 1e-11);
    if (first_r.empty()) {
      first_r = v.r;
      first_j = v.j;
    } else {
      EXPECT_EQ(v.r, first_r);
      EXPECT_EQ(v.j, first_j);
    }
    // In the parameters themselves (no log variables), Jᵀr is the gradient.
    const Jacobian p = jacobian_at(cases, sp, x, false, {isa});
    std::vector<double> jtr(n, 0.0), g;
    for (std::size_t k = 0; k < rows; ++k) {
      for (std::size_t i = 0; i < n; ++i) jtr[i] += p.j[k * n + i] * p.r[k];
    }
    cost_with_gradient(cases, sp, x, g, {isa});
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_NEAR(jtr[i], g[i], 1e-12 * max_abs(g)) << sp.free[i].name;
      // d/d ln p = p · d/dp.
      EXPECT_NEAR(v.j[i], x[i] * p.j[i], 1e-12 * col_max[i]) << sp.free[i].name;
    }
  }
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
  // samples carry the constant penalty residuals (zero derivative) on every path.
  const std::vector<RunSpec> cases{
      test::edit_scenario(test::setup_for("qv-complex-1.yaml", 20, false),
                          [](Scenario& sc) { sc.divergence.max_speed_m_s = 0.3; })};
  const SearchSpace fast = gains_space(false);
  const SearchSpace all_jet = gains_space(true);
  const std::vector<double> x12 = tuning::start_point(cases, fast);
  ASSERT_TRUE(tuning::case_costs(cases, fast, x12)[0].diverged);
  std::vector<double> g12, g14, g_jet;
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
  // VDual on every instruction set against ceres::Jet with the same models.
  const double f_jet = cost_with_gradient(cases, fast, x12, g_jet, kCeresJet);
  for (BatchIsa isa : batch_isas()) {
    SCOPED_TRACE(to_string(isa));
    std::vector<double> g;
    const double f = cost_with_gradient(cases, fast, x12, g, {isa});
    EXPECT_EQ(f, least_squares_cost(cases, fast, x12, nullptr));
    EXPECT_NEAR(f, f_jet, 1e-13 * f_jet);
    expect_derivatives_near(g, g_jet, fast);
  }
}

}  // namespace
}  // namespace auvdx
