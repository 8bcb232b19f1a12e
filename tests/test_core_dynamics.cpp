// Integrator order, trajectory and attitude references, exact μ̇, QV/CL equivalence without a
// CG offset, divergence as a result, metrics on hand-made series and the one table of the
// indices, stage-time exogenous inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "auvdx/core/binding.hpp"
#include "auvdx/core/controller.hpp"
#include "auvdx/core/errors.hpp"
#include "auvdx/core/exogenous.hpp"
#include "auvdx/core/integrator.hpp"
#include "test_support.hpp"

namespace auvdx {
namespace {

// ---------------------------------------------------------------------------------------------
// Bogacki–Shampine is third order: halving Δt divides the global error by ≈ 2³ = 8.
TEST(Integrator, ThirdOrderConvergenceOnKnownSolution) {
  // y' = y cos t, y(0) = 1  →  y = exp(sin t); a 2-D linear rotation checks vector states.
  using State = Eigen::Vector3d;
  auto f = [](double t, const State& y, State& dy) {
    dy[0] = y[0] * std::cos(t);
    dy[1] = -y[2];
    dy[2] = y[1];
  };
  const double T = 5.0;
  double prev = 0.0;
  for (int k = 0; k < 5; ++k) {
    const long n = 20L << k;
    const State y = bs3_integrate(f, 0.0, State(1.0, 1.0, 0.0), T / n, n);
    const double err = std::abs(y[0] - std::exp(std::sin(T))) + std::abs(y[1] - std::cos(T)) +
                       std::abs(y[2] - std::sin(T));
    if (k > 0) {
      const double ratio = prev / err;
      EXPECT_GT(ratio, 7.0) << "n = " << n;
      EXPECT_LT(ratio, 9.0) << "n = " << n;
    }
    prev = err;
  }
}

// ---------------------------------------------------------------------------------------------
void expect_derivatives_match(const Trajectory& tr, double t) {
  const double h = 1e-4;
  const ReferencePoint a = tr.eval(t + h), b = tr.eval(t - h), c = tr.eval(t);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR((a.p[i] - b.p[i]) / (2 * h), c.dp[i], 1e-7 * (1 + std::abs(c.dp[i])));
    EXPECT_NEAR((a.dp[i] - b.dp[i]) / (2 * h), c.ddp[i], 1e-7 * (1 + std::abs(c.ddp[i])));
    EXPECT_NEAR((a.ddp[i] - b.ddp[i]) / (2 * h), c.dddp[i], 1e-7 * (1 + std::abs(c.dddp[i])));
  }
}

TEST(Trajectory, DerivativesMatchFiniteDifferences) {
  const Trajectory lin = Trajectory::linear({1, 2, 3}, {0.3, 0.1, 0.15});
  const Trajectory cpx = Trajectory::complex(0.5, 5, 0.025, -0.1);
  Trajectory terms;
  terms.axis[0].polynomial = {1.0, 0.5, -0.01, 2e-4};
  terms.axis[1].sinusoids = {{3.0, 0.1, 0.3}, {0.5, 0.7, -1.0}};
  terms.axis[2].polynomial = {0.0, -0.05};
  terms.axis[2].sinusoids = {{0.2, 0.05, 0.0}};
  for (double t : {0.0, 13.7, 100.0, 251.3}) {
    expect_derivatives_match(lin, t);
    expect_derivatives_match(cpx, t);
    expect_derivatives_match(terms, t);
  }
  // (24) itself at t = 0: p = [0, −5, 0].
  const ReferencePoint p0 = cpx.eval(0.0);
  EXPECT_NEAR(p0.p[1], -5.0, 1e-12);
  EXPECT_NEAR(p0.dp[0], 0.625, 1e-12);
}

TEST(AttitudeReference, HandComputedPoints) {
  // Linear (23): ṗ = (0.3, 0.1, 0.15): θ_d = −atan2(0.15, √0.1), ψ_d = atan2(0.1, 0.3).
  const Trajectory lin = Trajectory::linear({0, 0, 0}, {0.3, 0.1, 0.15});
  AttitudeReference a = attitude_reference(lin.eval(42.0));
  EXPECT_NEAR(a.theta_d, -0.442911, 1e-6);
  EXPECT_NEAR(a.psi_d, 0.32175, 1e-5);
  EXPECT_NEAR(a.u_d, std::sqrt(0.09 + 0.01 + 0.0225), 1e-12);
  EXPECT_NEAR(a.q_d, 0.0, 1e-15);
  EXPECT_NEAR(a.r_d, 0.0, 1e-15);
  // Complex (24) at t = 0: ṗ = (0.625, 0, −0.1) → θ_d = atan(0.1/0.625), ψ_d = 0.
  const Trajectory cpx = Trajectory::complex(0.5, 5, 0.025, -0.1);
  a = attitude_reference(cpx.eval(0.0));
  EXPECT_NEAR(a.theta_d, 0.15865, 1e-5);
  EXPECT_NEAR(a.psi_d, 0.0, 1e-15);
  // At 0.025 t = π/2: ṗ = (0.5, 0.125, −0.1) → ψ_d = atan2(0.125, 0.5), θ_d = atan(0.1/0.515388).
  const double t1 = M_PI / 2 / 0.025;
  a = attitude_reference(cpx.eval(t1));
  EXPECT_NEAR(a.psi_d, 0.24498, 1e-5);
  EXPECT_NEAR(a.theta_d, 0.191647, 1e-6);
  // q_d = θ̇_d and r_d = ψ̇_d against finite differences of (14).
  const double h = 1e-4;
  for (double t : {3.0, t1, 200.0}) {
    const AttitudeReference p = attitude_reference(cpx.eval(t + h)),
                            m = attitude_reference(cpx.eval(t - h)),
                            c = attitude_reference(cpx.eval(t));
    EXPECT_NEAR((p.theta_d - m.theta_d) / (2 * h), c.q_d, 1e-9);
    EXPECT_NEAR((p.psi_d - m.psi_d) / (2 * h), c.r_d, 1e-9);
  }
}

// ---------------------------------------------------------------------------------------------
// μ̇ computed by the controller (forward-mode duals) against central differences of μ along the
// motion: d/ds μ(t + s, η + s J(η)ν) at s = 0, at states sampled from a closed-loop run.
TEST(VirtualCommands, ExactDerivativeMatchesFiniteDifferencesAlongARun) {
  for (const char* scenario : {"qv-complex-1.yaml", "qv-linear.yaml", "cl-linear.yaml"}) {
    const RunSpec s = test::setup(scenario);
    const RunResult r = run(s, true);
    ASSERT_FALSE(r.status.diverged);
    const Gains<double>& g = s.controller().gains.gains;
    int checked = 0;
    for (std::size_t k = 7; k < r.timeseries.size(); k += 211) {
      const Sample<double>& sm = r.timeseries[k];
      auto mu_at = [&](double ds, VirtualCommands<double>* full) {
        const Vec5d eta_dot = kinematics(sm.nu, std::sin(sm.eta[3]), std::cos(sm.eta[3]),
                                         std::sin(sm.eta[4]), std::cos(sm.eta[4]));
        const Vec5d eta = sm.eta + ds * eta_dot;
        const Vec5d ed = kinematics(sm.nu, std::sin(eta[3]), std::cos(eta[3]), std::sin(eta[4]),
                                    std::cos(eta[4]));
        const ReferencePoint ref = s.scenario().trajectory.eval(sm.t + ds);
        const DesiredMotion<Dual<double>> motion = reference_motion(ref);
        ControlInput<double> in{&eta,
                                &sm.nu,
                                &ed,
                                std::sin(eta[3]),
                                std::cos(eta[3]),
                                std::sin(eta[4]),
                                std::cos(eta[4]),
                                &ref,
                                &motion,
                                sm.int_e.data(),
                                sm.f_hat.data()};
        const VirtualCommands<double> vc = virtual_commands(g, in);
        if (full) *full = vc;
        return Eigen::Vector3d(vc.mu_u.v, vc.mu_q.v, vc.mu_r.v);
      };
      VirtualCommands<double> exact;
      mu_at(0.0, &exact);
      // Richardson-extrapolated central difference: O(h⁴) truncation error.
      const double h = 1e-3;
      const Eigen::Vector3d d1 = (mu_at(h, nullptr) - mu_at(-h, nullptr)) / (2 * h);
      const Eigen::Vector3d d2 = (mu_at(2 * h, nullptr) - mu_at(-2 * h, nullptr)) / (4 * h);
      const Eigen::Vector3d fd = (4 * d1 - d2) / 3;
      const Eigen::Vector3d ex(exact.mu_u.d, exact.mu_q.d, exact.mu_r.d);
      for (int i = 0; i < 3; ++i) {
        EXPECT_LT(std::abs(fd[i] - ex[i]), 1e-6 * std::max(std::abs(ex[i]), 1e-3))
            << scenario << " t = " << sm.t << " component " << i << " exact " << ex[i] << " fd "
            << fd[i];
      }
      // The recorded μ is the value of the same function (the run's exogenous inputs are
      // advanced by rotations between exact anchors: equal to a few ulps).
      EXPECT_NEAR(exact.mu_u.v, sm.mu[0], 1e-12 * std::max(1.0, std::abs(sm.mu[0])));
      ++checked;
    }
    EXPECT_GE(checked, 10);
  }
}

// ---------------------------------------------------------------------------------------------
TEST(Controllers, QvAndClAreIdenticalWithoutCgOffset) {
  for (const char* scenario : {"qv-linear.yaml", "qv-complex-1.yaml"}) {
    RunOverrides qv, cl;
    qv.controller = ControllerKind::kQV;
    cl.controller = ControllerKind::kCL;
    const RunResult a =
        run(test::with_params(test::setup(scenario, qv), {"x_g", "z_g"}, {0, 0}), true);
    const RunResult b =
        run(test::with_params(test::setup(scenario, cl), {"x_g", "z_g"}, {0, 0}), true);
    ASSERT_EQ(a.timeseries.size(), b.timeseries.size());
    for (std::size_t k = 0; k < a.timeseries.size(); ++k) {
      for (int i = 0; i < 5; ++i) {
        ASSERT_EQ(a.timeseries[k].eta[i], b.timeseries[k].eta[i]) << scenario << " k=" << k;
        ASSERT_EQ(a.timeseries[k].nu[i], b.timeseries[k].nu[i]) << scenario << " k=" << k;
      }
      for (int i = 0; i < 3; ++i) ASSERT_EQ(a.timeseries[k].tau[i], b.timeseries[k].tau[i]);
    }
  }
  // With the CG offset the two laws differ (the test above is not vacuous).
  RunOverrides cl;
  cl.controller = ControllerKind::kCL;
  const RunResult a = run(test::setup("qv-linear.yaml"), false);
  const RunResult b = run(test::setup("qv-linear.yaml", cl), false);
  EXPECT_GT(std::abs(a.indices.miae[2] - b.indices.miae[2]), 1e-3);
}

TEST(Controllers, NominalModelScalesInertiaAndDampingByOnePlusW) {
  const VehicleParams p = load_vehicle(test::data("vehicles/ropos.yaml")).params();
  NominalSettings ns;  // W = 0.2, scale rule
  const NominalModel<double> qv = make_nominal<double>(p, 0.05, 0.1, ControllerKind::kQV, ns);
  const NominalModel<double> cl = make_nominal<double>(p, 0.05, 0.1, ControllerKind::kCL, ns);
  EXPECT_NEAR(qv.md.m11, 1.2 * (2268 + 4380), 1e-9);
  EXPECT_NEAR(qv.md.m14, 1.2 * 226.8, 1e-9);
  EXPECT_NEAR(qv.md.X_u, 1.2 * 725, 1e-9);
  EXPECT_NEAR(qv.Y14, -226.8 / (2268 + 4380), 1e-12);
  EXPECT_EQ(cl.md.m14, 0.0);
  EXPECT_EQ(cl.Y14, 0.0);
  EXPECT_EQ(cl.md.x_g, 0.0);
  // Random rule: deterministic for a seed, within ±W, different across seeds.
  ns.rule = NominalSettings::Rule::kRandom;
  ns.seed = 3;
  const ParamFactors f1 = nominal_factors(ns), f2 = nominal_factors(ns);
  ns.seed = 4;
  const ParamFactors f3 = nominal_factors(ns);
  EXPECT_EQ(f1, f2);
  EXPECT_NE(f1, f3);
  for (double x : f1) {
    EXPECT_GE(x, 0.8);
    EXPECT_LE(x, 1.2);
  }
}

// ---------------------------------------------------------------------------------------------
TEST(Divergence, UnstableRunIsReportedNotNaN) {
  // Δt = 1.5 s is far beyond the stability region of the stiff closed loop with gains (28).
  const RunSpec s = test::edit_scenario(test::without_limits(test::setup("cl-linear.yaml")),
                                        [](Scenario& sc) { sc.time_step_s = 1.5; });
  const RunResult r = run(s, true);
  ASSERT_TRUE(r.status.diverged);
  EXPECT_GT(r.status.diverged_at_s, 0.0);
  EXPECT_LE(r.status.diverged_at_s, s.scenario().duration_s);
  EXPECT_FALSE(r.status.reason.empty());
  for (const auto& [name, v] : r.indices.named()) EXPECT_TRUE(std::isfinite(v)) << name;
  for (const auto& sm : r.timeseries) {
    for (int i = 0; i < 5; ++i) ASSERT_TRUE(std::isfinite(sm.error[i]));
    for (int i = 0; i < 3; ++i) ASSERT_TRUE(std::isfinite(sm.tau[i]));
  }
}

TEST(Metrics, IndicesOnHandMadeSeries) {
  MetricsAccumulator acc(0.5, 4);
  acc.add(0.0, {1, -2, 0, 0.1, 0}, {10, -20, 1}, {true, false, false}, 4.0);
  acc.add(0.5, {-1, 2, 0, -0.1, 0}, {-30, 20, 3}, {true, true, false}, 6.0);
  const Indices ix = acc.finish();
  EXPECT_DOUBLE_EQ(ix.miae[0], 1.0);
  EXPECT_DOUBLE_EQ(ix.mean[0], 0.0);
  EXPECT_DOUBLE_EQ(ix.std[1], 2.0);  // population std
  EXPECT_DOUBLE_EQ(ix.miac[0], 20.0);
  EXPECT_DOUBLE_EQ(ix.miac[1], 20.0);
  // Saturation time counts intervals: [0, 0.5) starts saturated on τ_u; the last sample
  // starts no interval of the run.
  EXPECT_DOUBLE_EQ(ix.saturated_s[0], 0.5);
  EXPECT_DOUBLE_EQ(ix.saturated_s[1], 0.0);
  EXPECT_DOUBLE_EQ(ix.rms_e_L, std::sqrt(5.0));
  EXPECT_DOUBLE_EQ(ix.rms_e_A, 0.1);
  EXPECT_DOUBLE_EQ(ix.mean_K, 5.0);
  EXPECT_DOUBLE_EQ(ix.get("MIAC_tau_u"), 20.0);
  EXPECT_THROW(ix.get("MIAC_tau_v"), std::out_of_range);
}

/// The 21 rows of the paper's Table 2, in its row order.
const std::vector<std::string> kTable2Rows{
    "MIAE_x_e", "MIAE_y_e",    "MIAE_z_e",     "MIAE_theta_e", "MIAE_psi_e", "mean_x_e",
    "mean_y_e", "mean_z_e",    "mean_theta_e", "mean_psi_e",   "std_x_e",    "std_y_e",
    "std_z_e",  "std_theta_e", "std_psi_e",    "MIAC_tau_u",   "MIAC_tau_q", "MIAC_tau_r",
    "RMS_e_L",  "RMS_e_A",     "mean_K"};

/// Every index in the order of summary.json, sweep.csv and samples.csv.
std::vector<std::string> all_index_names() {
  std::vector<std::string> v = kTable2Rows;
  v.insert(v.end(), {"saturated_s_tau_u", "saturated_s_tau_q", "saturated_s_tau_r", "peak_x_e",
                     "peak_y_e", "peak_z_e", "peak_theta_e", "peak_psi_e"});
  return v;
}

std::vector<std::string> names_of(const std::vector<IndexId>& ids) {
  std::vector<std::string> v;
  for (IndexId id : ids) v.emplace_back(index_info(id).name);
  return v;
}

TEST(Metrics, IndexTableHoldsEveryIndexOnceInTheOutputOrder) {
  EXPECT_EQ(Indices::names(), all_index_names());
  ASSERT_EQ(kIndexInfo.size(), all_index_names().size());
  for (std::size_t i = 0; i < kIndexCount; ++i) {
    EXPECT_EQ(static_cast<std::size_t>(kIndexInfo[i].id), i) << kIndexInfo[i].name;
  }
  // The smooth indices and the rows of Table 2 are the same 21, in the paper's row order.
  EXPECT_EQ(names_of(smooth_indices()), kTable2Rows);
  EXPECT_EQ(names_of(table2_indices()), kTable2Rows);
  EXPECT_FALSE(index_info(IndexId::kPeakX).smooth);
  EXPECT_FALSE(index_info(IndexId::kSaturatedU).table2);
  EXPECT_STREQ(index_info(IndexId::kMiacQ).unit, "N·m");
  EXPECT_STREQ(index_info(IndexId::kMeanTheta).label, "mean θ_e");
  EXPECT_STREQ(index_info(IndexId::kSaturatedR).unit, "s");
}

TEST(Metrics, EveryIndexIsReadFromItsOwnField) {
  // Each field a different value, so reading a neighbour's field shows.
  Indices ix;
  double v = 1.0;
  std::vector<double> expected;
  auto set = [&](double& f) {
    f = v;
    v += 1.0;
  };
  std::vector<double*> order;
  for (auto* a : {&ix.miae, &ix.mean, &ix.std})
    for (double& f : *a) order.push_back(&f);
  for (double& f : ix.miac) order.push_back(&f);
  order.insert(order.end(), {&ix.rms_e_L, &ix.rms_e_A, &ix.mean_K});
  for (double& f : ix.saturated_s) order.push_back(&f);
  for (double& f : ix.peak) order.push_back(&f);
  ASSERT_EQ(order.size(), kIndexCount);
  for (double* f : order) {
    set(*f);
    expected.push_back(*f);
  }
  const auto values = ix.values();
  const auto named = ix.named();
  const std::vector<std::string> names = all_index_names();
  for (std::size_t i = 0; i < kIndexCount; ++i) {
    const auto id = static_cast<IndexId>(i);
    EXPECT_EQ(ix.at(id), expected[i]) << names[i];
    EXPECT_EQ(values[i], expected[i]) << names[i];
    EXPECT_EQ(named[i].first, names[i]);
    EXPECT_EQ(named[i].second, expected[i]) << names[i];
    EXPECT_EQ(ix.get(names[i]), expected[i]) << names[i];
  }
  EXPECT_EQ(ix.at(IndexId::kRmsEA), ix.rms_e_A);
  EXPECT_EQ(ix.at(IndexId::kSaturatedQ), ix.saturated_s[1]);
  EXPECT_EQ(ix.at(IndexId::kPeakPsi), ix.peak[4]);
}

TEST(Metrics, ResolveIndexFindsEachNameAndRefusesOthersListingTheAllowed) {
  const std::vector<std::string> names = all_index_names();
  for (std::size_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(resolve_index(names[i]), static_cast<IndexId>(i)) << names[i];
  }
  for (const std::string bad : {"MIAC_tau_v", "", "rms_e_L", "settling_x_e"}) {
    try {
      resolve_index(bad, "--threshold");
      FAIL() << "resolved '" << bad << "'";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "--threshold");
      EXPECT_EQ(e.key(), bad);
      std::string allowed;
      for (const std::string& n : names) allowed += (allowed.empty() ? "" : ", ") + n;
      EXPECT_EQ(e.problem(), "unknown index; allowed: " + allowed);
    }
  }
}

TEST(Metrics, SettlingTimeOnHandMadeSeries) {
  // Reading R25 (core/MODEL.md) on 20 samples, Δt = 1 s (final 10 % = the last 2 samples):
  //  x_e: a step from 1 to 0 after t = 4 s → e_f = 0, band 0.05, settled at t = 5 s;
  //  y_e: ±1 to the end → never settles;
  //  z_e: 0 throughout → settled at t_0;
  //  θ_e: 0.004 rad then 0 → inside the 0.005-rad floor → settled at t_0;
  //  ψ_e: 0.3 rad until t = 18 s, then 0 → leaves the band inside the final 10 %: not settled.
  MetricsAccumulator acc(1.0, 20);
  for (int k = 0; k < 20; ++k) {
    const double x = k <= 4 ? 1.0 : 0.0;
    const double y = k % 2 == 0 ? 1.0 : -1.0;
    const double th = k <= 4 ? 0.004 : 0.0;
    const double ps = k <= 18 ? 0.3 : 0.0;
    acc.add(static_cast<double>(k), {x, y, 0.0, th, ps}, {0, 0, 0}, {false, false, false}, 0.0);
  }
  const Indices ix = acc.finish();
  ASSERT_TRUE(ix.settling_s[0].has_value());
  EXPECT_DOUBLE_EQ(*ix.settling_s[0], 5.0);
  EXPECT_FALSE(ix.settling_s[1].has_value());
  ASSERT_TRUE(ix.settling_s[2].has_value());
  EXPECT_DOUBLE_EQ(*ix.settling_s[2], 0.0);
  ASSERT_TRUE(ix.settling_s[3].has_value());
  EXPECT_DOUBLE_EQ(*ix.settling_s[3], 0.0);
  EXPECT_FALSE(ix.settling_s[4].has_value());
  EXPECT_DOUBLE_EQ(ix.peak[0], 1.0);
  EXPECT_DOUBLE_EQ(ix.peak[4], 0.3);
}

TEST(Metrics, SettlingTimeFindsThePeakAndTheLastExcursionAnywhere) {
  // x_e is 1 at sample p, 0.03 at sample p + 1 and 0 elsewhere (Δt = 1 s; fewer than 20
  // samples, so the final value is the last sample's, 0). The band is 5 % of the peak, 0.05:
  // the 0.03 sample is inside it, p is the last sample outside, and the run settles at p + 1
  // unless that is the last sample. A 0.03 counted as the peak would give the 0.02-m floor and
  // put the last excursion at p + 1. Every size and position, across the series' blocks, and
  // the same below zero (the peak deviation then comes from the series' minimum).
  for (const double sign : {1.0, -1.0}) {
    for (int n = 3; n <= 14; ++n) {
      for (int p = 0; p <= n - 2; ++p) {
        MetricsAccumulator acc(1.0, n);
        for (int k = 0; k < n; ++k) {
          const double x = sign * (k == p ? 1.0 : (k == p + 1 && k < n - 1) ? 0.03 : 0.0);
          acc.add(static_cast<double>(k), {x, 0, 0, 0, 0}, {0, 0, 0}, {false, false, false}, 0.0);
        }
        const Indices ix = acc.finish();
        const std::string what = "n = " + std::to_string(n) + ", p = " + std::to_string(p) +
                                 ", sign " + std::to_string(sign);
        if (p + 1 < n - 1) {
          ASSERT_TRUE(ix.settling_s[0].has_value()) << what;
          EXPECT_EQ(*ix.settling_s[0], static_cast<double>(p + 1)) << what;
        } else {
          EXPECT_FALSE(ix.settling_s[0].has_value()) << what;
        }
      }
    }
  }
}

TEST(Metrics, SaturationTimeCountsIntervalsNotSamples) {
  // Reading R24: 11 samples (10 intervals of 0.1 s); τ_q saturated at every sample → 1.0 s;
  // τ_r saturated at samples 0..3 only → intervals [0, 0.4) → 0.4 s; τ_u only at the last
  // sample, which starts no interval → 0.
  MetricsAccumulator acc(0.1, 11);
  for (int k = 0; k <= 10; ++k) {
    acc.add(0.1 * k, {0, 0, 0, 0, 0}, {0, 0, 0}, {k == 10, true, k <= 3}, 0.0);
  }
  const Indices ix = acc.finish();
  EXPECT_NEAR(ix.saturated_s[0], 0.0, 1e-12);
  EXPECT_NEAR(ix.saturated_s[1], 1.0, 1e-12);
  EXPECT_NEAR(ix.saturated_s[2], 0.4, 1e-12);
}

}  // namespace
}  // namespace auvdx

namespace auvdx {
namespace {

TEST(Exogenous, StageValuesMatchDirectEvaluationOverALongRun) {
  // The run-time evaluator (rotations between exact anchors) against Trajectory::eval and
  // Disturbance::eval at every stage time of a 300-s run.
  const RunSpec s = test::setup("qv-complex-1.yaml");
  const double h = s.scenario().time_step_s;
  Exogenous exo(s.scenario(), h);
  double worst = 0.0;
  for (long k = 0; k <= 6000; ++k) {
    const double tk = static_cast<double>(k) * h;
    exo.set_base(tk);
    for (int stage = 0; stage < 3; ++stage) {
      const double t = tk + Exogenous::kStageOffset[stage] * h;
      EXPECT_EQ(exo.stage_of(t), stage);
      const TimeInputs& in = exo.inputs(stage);
      const ReferencePoint& a = in.ref;
      const Vec5d& fa = in.f;
      const ReferencePoint b = s.scenario().trajectory.eval(t);
      const Vec5d fb = s.scenario().disturbance.eval(t);
      worst = std::max({worst, (a.p - b.p).cwiseAbs().maxCoeff(),
                        (a.dp - b.dp).cwiseAbs().maxCoeff(), (a.ddp - b.ddp).cwiseAbs().maxCoeff(),
                        (a.dddp - b.dddp).cwiseAbs().maxCoeff(), (fa - fb).cwiseAbs().maxCoeff()});
    }
  }
  EXPECT_LT(worst, 1e-11);
  // A time off the grid is recognised as such.
  EXPECT_EQ(exo.stage_of(exo.base() + 0.3 * h), -1);
}

}  // namespace
}  // namespace auvdx
