#pragma once
// Shared by the suites that check the ceres objective's exact gradient (test_gradient, and
// test_tuning's Jacobian tests): ½‖r‖² by central differences and their comparison with an
// exact gradient (tuning/tuner.hpp least_squares_cost's, or one of a given derivative scalar).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "auvdx/core/run.hpp"
#include "auvdx/tuning/space.hpp"
#include "auvdx/tuning/tuner.hpp"

namespace gradient_test {

/// Central differences of ½‖r‖² with step h_i = 1e-5·max(|x_i|, 1e-2) (truncation error
/// O(h²) ≈ 1e-10 relative, round-off ε·f/h ≈ 1e-11/1e-5: both far below the 1e-4 bound).
inline std::vector<double> central_gradient(const std::vector<auvdx::RunSpec>& cases,
                                            const auvdx::tuning::SearchSpace& sp,
                                            const std::vector<double>& x) {
  using auvdx::tuning::least_squares_cost;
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

/// An exact gradient g_ad of ½‖r‖² at x (with the cost f_ad it came with) against central
/// differences: the cost equals the double run's, the relative error of the whole gradient is
/// below 1e-4 and each component is within 1e-4 of the largest.
inline void expect_matches_central_differences(const std::vector<auvdx::RunSpec>& cases,
                                               const auvdx::tuning::SearchSpace& sp,
                                               const std::vector<double>& x, double f_ad,
                                               const std::vector<double>& g_ad) {
  using auvdx::tuning::least_squares_cost;
  ASSERT_EQ(g_ad.size(), x.size());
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

/// least_squares_cost's gradient at x against central differences.
inline void expect_gradient_matches(const std::vector<auvdx::RunSpec>& cases,
                                    const auvdx::tuning::SearchSpace& sp,
                                    const std::vector<double>& x) {
  std::vector<double> g_ad;
  const double f_ad = auvdx::tuning::least_squares_cost(cases, sp, x, &g_ad);
  expect_matches_central_differences(cases, sp, x, f_ad, g_ad);
}

}  // namespace gradient_test
