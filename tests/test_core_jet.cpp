// A whole closed-loop run in ceres::Jet has exactly the double run as its real part, and its
// derivative parts agree with finite differences (the tuner differentiates through it).
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "test_support.hpp"

namespace auvdx {
namespace {

using J = ceres::Jet<double, 3>;

TEST(JetRun, RealPartEqualsDoubleRun) {
  for (const char* scenario : {"qv-complex-1.yaml", "cl-linear.yaml"}) {
    const RunSpec s = test::setup(scenario);
    const RunResult ref = run(s, true);
    Gains<J> g = s.controller().gains.gains.cast<J>();
    g.k_x.v[0] = 1.0;
    const auto cl = make_closed_loop<J>(s, g, J(s.vehicle().x_g_m(), 1), J(s.vehicle().z_g_m(), 2));
    // Not bit-identical: Jet division computes a·(1/b) where double computes a/b, so the
    // real parts agree to rounding, amplified only by the loop's own sensitivity.
    std::size_t k = 0;
    double worst = 0.0;
    auto rel = [](double a, double b) { return std::abs(a - b) / std::max(1.0, std::abs(b)); };
    const SimStatus st = simulate(cl, [&](const Sample<J>& sm) {
      const Sample<double>& d = ref.timeseries[k++];
      for (int i = 0; i < 5; ++i) worst = std::max(worst, rel(sm.error[i].a, d.error[i]));
      for (int i = 0; i < 5; ++i) worst = std::max(worst, rel(sm.nu[i].a, d.nu[i]));
      for (int i = 0; i < 3; ++i) worst = std::max(worst, rel(sm.tau[i].a, d.tau[i]));
      worst = std::max(worst, rel(sm.kinetic_energy.a, d.kinetic_energy));
    });
    EXPECT_EQ(st.diverged, ref.status.diverged);
    EXPECT_EQ(k, ref.timeseries.size()) << scenario;
    EXPECT_LT(worst, 1e-9) << scenario;
  }
}

TEST(JetRun, DerivativePartMatchesFiniteDifferences) {
  // d/dp of Σ y_e² over a 60-s QV linear run (limits off: smooth), p = k_x, x_g, z_g.
  const RunSpec s = test::edit_scenario(test::without_limits(test::setup("qv-linear.yaml")),
                                        [](Scenario& sc) { sc.duration_s = 60.0; });
  auto cost = [&](double kx, double xg, double zg) {
    Gains<double> g = s.controller().gains.gains;
    g.k_x = kx;
    double c = 0;
    simulate(make_closed_loop<double>(s, g, xg, zg),
             [&](const Sample<double>& sm) { c += sm.error[1] * sm.error[1]; });
    return c;
  };
  Gains<J> g = s.controller().gains.gains.cast<J>();
  g.k_x.v[0] = 1.0;
  J c(0.0);
  simulate(make_closed_loop<J>(s, g, J(s.vehicle().x_g_m(), 1), J(s.vehicle().z_g_m(), 2)),
           [&](const Sample<J>& sm) { c += sm.error[1] * sm.error[1]; });
  const double kx = s.controller().gains.gains.k_x, xg = s.vehicle().x_g_m(),
               zg = s.vehicle().z_g_m();
  const double h = 1e-5;
  const double fd[3] = {(cost(kx + h, xg, zg) - cost(kx - h, xg, zg)) / (2 * h),
                        (cost(kx, xg + h, zg) - cost(kx, xg - h, zg)) / (2 * h),
                        (cost(kx, xg, zg + h) - cost(kx, xg, zg - h)) / (2 * h)};
  EXPECT_DOUBLE_EQ(c.a, cost(kx, xg, zg));
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(c.v[i], fd[i], 1e-5 * std::max(1.0, std::abs(fd[i]))) << "parameter " << i;
  }
}

}  // namespace
}  // namespace auvdx
