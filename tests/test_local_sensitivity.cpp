// Exact local sensitivities (tuning/local.hpp): the Jet gradients of the smooth indices
// against central differences of the double simulator, for the 15 gains and for x_g, z_g, on
// runs kept off the actuator limits (limits not enforced, so each index is a smooth function
// of the parameters); the values against run(); the elasticity convention; bad bindings.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "auvdx/core/binding.hpp"
#include "auvdx/core/errors.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/tuning/local.hpp"
#include "table2_rows.hpp"

namespace {

using namespace auvdx;
using namespace auvdx::tuning;

const std::string kData = AUVDX_DATA_DIR;

/// A short run with the limits monitored but not enforced (no clamp: smooth in the gains).
RunSpec smooth_run(const std::string& scenario, double duration_s) {
  ScenarioFile sc = load_scenario(kData + "/scenarios/" + scenario);
  sc.scenario.duration_s = duration_s;
  return Binding({"limits_enforced"}, "test").apply(make_run(sc), std::vector<double>{0.0});
}

std::vector<std::string> all_gain_names() {
  std::vector<std::string> v;
  for (const GainInfo& g : kGainInfo) v.emplace_back(g.name);
  return v;
}

/// Central difference of every smooth index in parameter j of `b`, relative step `rel`.
std::vector<double> central_difference(const RunSpec& r, const Binding& b, std::size_t j,
                                       double rel) {
  std::vector<double> x = b.values(r);
  const double h = rel * std::max(std::abs(x[j]), 1e-2);
  std::vector<double> xp = x, xm = x;
  xp[j] += h;
  xm[j] -= h;
  const RunResult rp = run(b.apply(r, xp)), rm = run(b.apply(r, xm));
  EXPECT_FALSE(rp.status.diverged);
  EXPECT_FALSE(rm.status.diverged);
  std::vector<double> d;
  for (const std::string& name : smooth_index_names())
    d.push_back((rp.indices.get(name) - rm.indices.get(name)) / (2 * h));
  return d;
}

/// Checks every (index, parameter) derivative to relative 1e-5. A derivative far below the
/// scale of its index (|∂f/∂p|·|p| < 1e-7·|f|, e.g. a pitch error against a yaw gain) is
/// compared on that scale instead: there the difference quotient carries the rounding of f.
void expect_matches_differences(const RunSpec& r, const Binding& b) {
  const LocalSensitivity ls = local_sensitivity(r, b);
  ASSERT_FALSE(ls.status.diverged);
  ASSERT_EQ(ls.value.size(), smooth_index_names().size());
  const RunResult base = run(r);
  for (std::size_t i = 0; i < ls.indices.size(); ++i) {
    const double v = base.indices.get(ls.indices[i]);
    EXPECT_NEAR(ls.value[i], v, 1e-12 * std::max(1.0, std::abs(v))) << ls.indices[i];
  }
  for (std::size_t j = 0; j < b.size(); ++j) {
    const std::vector<double> fd = central_difference(r, b, j, 1e-4);
    const double p = std::max(std::abs(ls.point[j]), 1e-2);
    for (std::size_t i = 0; i < ls.indices.size(); ++i) {
      const double d = ls.derivative(i, j);
      const double floor = 1e-7 * std::abs(ls.value[i]) / p;
      EXPECT_NEAR(d, fd[i], 1e-5 * std::abs(fd[i]) + floor)
          << ls.indices[i] << " w.r.t. " << b[j].name;
    }
  }
}

TEST(LocalSensitivity, GainsMatchCentralDifferencesQV) {
  const RunSpec r = smooth_run("qv-linear.yaml", 20);
  expect_matches_differences(r, Binding(all_gain_names(), "test"));
}

TEST(LocalSensitivity, GainsMatchCentralDifferencesCL) {
  const RunSpec r = smooth_run("cl-linear.yaml", 20);
  expect_matches_differences(r, Binding({"k_x", "lambda1", "Gamma2", "beta3", "phi_r"}, "test"));
}

TEST(LocalSensitivity, CentreOfGravityMatchesCentralDifferences) {
  // The complex trajectory turns the vehicle, so both CG coordinates act on every channel.
  const RunSpec r = smooth_run("qv-complex-1.yaml", 30);
  expect_matches_differences(r, Binding({"x_g", "z_g"}, "test"));
  const RunSpec c = smooth_run("cl-complex-1.yaml", 30);
  expect_matches_differences(c, Binding({"z_g", "x_g", "k_psi"}, "test"));
}

TEST(LocalSensitivity, ElasticityIsTheLogDerivativeAndUndefinedAtZero) {
  RunSpec r = smooth_run("qv-linear.yaml", 10);
  // x_g = 0: the elasticity in x_g is undefined, the derivative is still there.
  r = Binding({"x_g"}, "test").apply(r, std::vector<double>{0.0});
  const LocalSensitivity ls = local_sensitivity(r, Binding({"x_g", "k_x"}, "test"));
  const std::size_t L = ls.index_position("RMS_e_L");
  EXPECT_FALSE(ls.elasticity(L, 0).has_value());
  EXPECT_NE(ls.derivative(L, 0), 0.0);
  ASSERT_TRUE(ls.elasticity(L, 1).has_value());
  EXPECT_DOUBLE_EQ(*ls.elasticity(L, 1), ls.point[1] / ls.value[L] * ls.derivative(L, 1));
  // A log-derivative: scaling k_x by (1 + ε) moves RMS_e_L by about (1 + ε·elasticity).
  const double eps = 1e-4;
  const Binding kx({"k_x"}, "test");
  const double up = run(kx.apply(r, std::vector<double>{ls.point[1] * (1 + eps)})).indices.rms_e_L;
  const double dn = run(kx.apply(r, std::vector<double>{ls.point[1] * (1 - eps)})).indices.rms_e_L;
  EXPECT_NEAR((std::log(up) - std::log(dn)) / (2 * eps), *ls.elasticity(L, 1), 1e-5);
}

TEST(LocalSensitivity, SaturationIsReported) {
  ScenarioFile sc = load_scenario(kData + "/scenarios/qv-complex-1.yaml");
  sc.scenario.duration_s = 20;
  const LocalSensitivity on = local_sensitivity(make_run(sc), Binding({"k_x"}, "test"));
  // The paper's complex case starts 2.2 m off the path: τ_u saturates at first.
  EXPECT_TRUE(on.saturated);
  EXPECT_GT(on.all.saturated_s[0], 0.0);
  // Limits only monitored: the same commands are counted as saturated but reach the plant
  // unclamped, so the indices stay smooth and no warning is due.
  const RunSpec unclamped =
      Binding({"limits_enforced"}, "test").apply(make_run(sc), std::vector<double>{0.0});
  const LocalSensitivity off = local_sensitivity(unclamped, Binding({"k_x"}, "test"));
  EXPECT_FALSE(off.saturated);
  EXPECT_GT(off.all.saturated_s[0], 0.0);
}

TEST(LocalSensitivity, RefusesWhatItCannotDifferentiate) {
  const RunSpec r = smooth_run("qv-linear.yaml", 5);
  try {
    local_sensitivity(r, Binding({"k_x", "W"}, "test"), "--params");
    FAIL() << "W accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "--params");
    EXPECT_EQ(e.key(), "W");
    EXPECT_NE(e.problem().find("not differentiable"), std::string::npos);
    EXPECT_NE(e.problem().find("x_g, z_g"), std::string::npos);
  }
  EXPECT_THROW(local_sensitivity(r, Binding(), "--params"), InputError);
  const LocalSensitivity ls = local_sensitivity(r, Binding({"k_x"}, "test"));
  for (const char* bad : {"peak_x_e", "saturated_s_tau_u", "no_such"}) {
    try {
      ls.index_position(bad);
      FAIL() << bad;
    } catch (const InputError& e) {
      EXPECT_EQ(e.key(), bad);
      EXPECT_NE(e.problem().find("RMS_e_L"), std::string::npos) << e.what();
    }
  }
  EXPECT_FALSE(is_smooth_index("peak_psi_e"));
  EXPECT_TRUE(is_smooth_index("MIAC_tau_r"));
  EXPECT_EQ(smooth_index_names().size(), 21u);
}

TEST(LocalSensitivity, SmoothIndicesAreTableTwosRowsInOrder) {
  const std::vector<std::string>& rows = auvdx::test::kTableTwoRows;
  EXPECT_EQ(smooth_index_names(), rows);
  for (const std::string& n : Indices::names()) {
    const bool listed = std::find(rows.begin(), rows.end(), n) != rows.end();
    EXPECT_EQ(is_smooth_index(n), listed) << n;
    EXPECT_EQ(non_smooth_reason(n).empty(), listed) << n;
  }
  EXPECT_FALSE(is_smooth_index("settling_x_e"));
  EXPECT_EQ(non_smooth_reason("no_such"), "not an index");
}

}  // namespace
