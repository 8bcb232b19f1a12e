// Integrator order, trajectory and attitude references, exact μ̇, QV/CL equivalence without a
// CG offset, divergence as a result.
#include <gtest/gtest.h>

#include <cmath>

#include "auvdx/core/binding.hpp"
#include "auvdx/core/controller.hpp"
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
        ControlInput<double> in{&eta,
                                &sm.nu,
                                &ed,
                                std::sin(eta[3]),
                                std::cos(eta[3]),
                                std::sin(eta[4]),
                                std::cos(eta[4]),
                                &ref,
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
    qv.x_g_m = cl.x_g_m = 0.0;
    qv.z_g_m = cl.z_g_m = 0.0;
    qv.controller = ControllerKind::kQV;
    cl.controller = ControllerKind::kCL;
    const RunResult a = run(test::setup(scenario, qv), true);
    const RunResult b = run(test::setup(scenario, cl), true);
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
      ReferencePoint a;
      Vec5d fa;
      exo.eval(stage, a, fa);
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

// ---------------------------------------------------------------------------------------------
// The control law of Appendix B on a hand-made state, against τ computed here from the formulas
// of core/MODEL.md in plain double arithmetic, independently of controller.hpp and vehicle.hpp.
namespace auvdx {
namespace {

struct HandState {
  double x, y, z, th, ps;  // η
  double u, v, w, q, r;    // ν
  double ie[3], fh[3];     // ∫ζ_e, f̂
  double pd[3], dpd[3];    // linear reference (p̈_d = p⃛_d = 0)
};

struct HandGains {
  double kx, kth, kps, lam[3], Gam[3], beta[3], phi[3];
};

struct HandTau {
  double tau_u, tau_zeta4, tau_q, tau_r, S[3], ze[3], dfhat[3];
};

// ROPOS (Table 1, x_g = 0.05, z_g = 0.1 in QV's model, 0 in CL's) with every inertial and
// damping parameter scaled by 1.2 (W = 0.2, scale rule) and bounds p̃ = 0.2|p̂|.
HandTau hand_law(const HandState& s, const HandGains& g, double xg, double zg) {
  const double f = 1.2, W = 0.2, grav = 9.81;
  const double m = f * 2268, m11 = m + f * 4380, m22 = m + f * 9518, m33 = m + f * 4268,
               m44 = f * 2883 + f * 5000, m55 = f * 2457 + f * 5000;
  const double m14 = m * zg, m25 = m * xg, m34 = -m * xg, Wt = m * grav;
  const double Y14 = -m14 / m11, Y25 = -m25 / m22, Y34 = -m34 / m33;
  const double N1 = m11, N4 = m44 - m14 * m14 / m11 - m34 * m34 / m33, N5 = m55 - m25 * m25 / m22;
  const double u = s.u, v = s.v, w = s.w, q = s.q, r = s.r;
  // Damping (A3): no cross terms for ROPOS.
  const double d11 = f * 725 + f * 1000 * std::abs(u), d22 = f * 1240 + f * 525 * std::abs(v),
               d33 = f * 825 + f * 400 * std::abs(w), d44 = f * 3000 + f * 100 * std::abs(q),
               d55 = f * 1804 + f * 72 * std::abs(r);
  const double g4 = Wt * (zg * std::sin(s.th) + xg * std::cos(s.th));
  const double F1 = -m33 * w * q - m34 * q * q + m25 * r * r + m22 * v * r - d11 * u;
  const double F2 = -m * zg * q * r - m11 * u * r - d22 * v;
  const double F3 = m14 * q * q + m11 * u * q - d33 * w;
  const double F41 =
      m34 * u * q + (m33 - m11) * u * w + m * zg * v * r - m14 * w * q - d44 * q - g4;
  const double F51 = -m25 * u * r + (m11 - m22) * u * v - d55 * r;
  const double F4 = Y14 * F1 + Y34 * F3 + F41, F5 = Y25 * F2 + F51;
  // Reference (14) for a constant ṗ_d: θ_d, ψ_d constant, q_d = r_d = 0.
  const double a = s.dpd[0], b = s.dpd[1], c = s.dpd[2];
  const double hh = std::sqrt(a * a + b * b), ud = std::sqrt(a * a + b * b + c * c);
  const double thd = -std::atan2(c, hh), psd = std::atan2(b, a);
  const double cth = std::cos(s.th), sth = std::sin(s.th), cps = std::cos(s.ps),
               sps = std::sin(s.ps);
  const double cthd = std::cos(thd), sthd = std::sin(thd);
  const double the = s.th - thd, pse = s.ps - psd;
  // (15)–(17) and their time derivatives along η̇ = J(η)ν.
  const double e[3] = {s.x - s.pd[0], s.y - s.pd[1], s.z - s.pd[2]};
  const double thdot = q, psdot = r / cth;
  const double ed[3] = {cth * cps * u - sps * v + sth * cps * w - a,
                        cth * sps * u + cps * v + sth * sps * w - b, -sth * u + cth * w - c};
  const double R[3][3] = {
      {cps * cth, sps * cth, -sth}, {-sps, cps, 0}, {cps * sth, sps * sth, cth}};
  const double dR[3][3] = {
      {-sps * psdot * cth - cps * sth * thdot, cps * psdot * cth - sps * sth * thdot, -cth * thdot},
      {-cps * psdot, -sps * psdot, 0},
      {-sps * psdot * sth + cps * cth * thdot, cps * psdot * sth + sps * cth * thdot,
       -sth * thdot}};
  double be[3], bed[3];
  for (int i = 0; i < 3; ++i) {
    be[i] = bed[i] = 0;
    for (int j = 0; j < 3; ++j) {
      be[i] += R[i][j] * e[j];
      bed[i] += dR[i][j] * e[j] + R[i][j] * ed[j];
    }
  }
  // (A9)–(A11) and their derivatives (ψ̇_e = r/cθ, θ̇_e = q).
  const double mu_u = ud * (std::cos(pse) * cth * cthd + sth * sthd) - g.kx * be[0];
  const double mu_q = ud * be[2] * std::cos(pse) - g.kth * std::sin(the);
  const double inner = -ud * be[1] * cthd - g.kps * std::sin(pse);
  const double mu_r = inner * cth;
  const double mu_u_d =
      ud * (-std::sin(pse) * psdot * cth * cthd - std::cos(pse) * sth * q * cthd + cth * q * sthd) -
      g.kx * bed[0];
  const double mu_q_d =
      ud * (bed[2] * std::cos(pse) - be[2] * std::sin(pse) * psdot) - g.kth * std::cos(the) * q;
  const double mu_r_d =
      (-ud * bed[1] * cthd - g.kps * std::cos(pse) * psdot) * cth - inner * sth * q;
  // Velocity references are μ (R11); IQV errors, surfaces.
  const double zd[3] = {mu_u - Y14 * mu_q, mu_q, mu_r};
  const double zdd[3] = {mu_u_d - Y14 * mu_q_d, mu_q_d, mu_r_d};
  HandTau out;
  out.ze[0] = (u - Y14 * q) - zd[0];
  out.ze[1] = q - zd[1];
  out.ze[2] = r - zd[2];
  for (int i = 0; i < 3; ++i) {
    out.S[i] = out.ze[i] + g.lam[i] * s.ie[i];
    out.dfhat[i] = out.S[i] / g.beta[i];
  }
  // Bounds (R12, R17) and Π_i (R15, R16).
  const double tm = W * m, t11 = W * m11, t22 = W * m22, t33 = W * m33, t14 = W * std::abs(m14),
               t25 = W * std::abs(m25), t34 = W * std::abs(m34), tW = W * Wt;
  const double B1 = t22 * std::abs(v * r) + t33 * std::abs(w * q) + t34 * q * q + t25 * r * r +
                    W * d11 * std::abs(u);
  const double B2 = t11 * std::abs(u * q) + t14 * q * q + W * d33 * std::abs(w);
  const double B3 = tm * std::abs(zg) * std::abs(v * r) + std::abs(t33 - t11) * std::abs(u * w) +
                    t34 * std::abs(u * q) + t14 * std::abs(w * q) + W * d44 * std::abs(q) +
                    tW * std::abs(zg * sth + xg * cth);
  const double B4 =
      tm * std::abs(zg) * std::abs(q * r) + t11 * std::abs(u * r) + W * d22 * std::abs(v);
  const double B5 =
      t25 * std::abs(u * r) + std::abs(t11 - t22) * std::abs(u * v) + W * d55 * std::abs(r);
  const double Pi1 = B1 + W * N1 * std::abs(zdd[0]) + g.lam[0] * W * N1 * std::abs(out.ze[0]);
  const double Pi2 = B1 * std::abs(Y14) + B2 * std::abs(Y34) + B3 + W * N4 * std::abs(zdd[1]) +
                     g.lam[1] * W * N4 * std::abs(out.ze[1]);
  const double Pi3 =
      B4 * std::abs(Y25) + B5 + W * N5 * std::abs(zdd[2]) + g.lam[2] * W * N5 * std::abs(out.ze[2]);
  // (A36), (A45), (A56) with (Π_i + Γ_i) tanh(S_i/φ_i) (R10); τ_q = τ_ζ4 − Ŷ14 τ_u.
  out.tau_u = -F1 + N1 * zdd[0] - N1 * g.lam[0] * out.ze[0] - s.fh[0] -
              (Pi1 + g.Gam[0]) * std::tanh(out.S[0] / g.phi[0]);
  out.tau_zeta4 = -F4 + N4 * zdd[1] - N4 * g.lam[1] * out.ze[1] - s.fh[1] -
                  (Pi2 + g.Gam[1]) * std::tanh(out.S[1] / g.phi[1]);
  out.tau_r = -F5 + N5 * zdd[2] - N5 * g.lam[2] * out.ze[2] - s.fh[2] -
              (Pi3 + g.Gam[2]) * std::tanh(out.S[2] / g.phi[2]);
  out.tau_q = out.tau_zeta4 - Y14 * out.tau_u;
  return out;
}

const HandState kState{3.1,
                       -1.7,
                       2.2,
                       0.12,
                       0.45,
                       0.62,
                       -0.21,
                       0.13,
                       0.07,
                       -0.11,
                       {0.4, -0.3, 0.2},
                       {15.0, -40.0, 6.0},
                       {2.0, -1.0, 1.5},
                       {0.3, 0.1, 0.15}};
const HandGains kGains{
    0.2, 1.3, 0.8, {0.1, 0.3, 0.7}, {1.0, 2.0, 3.0}, {8.0, 0.2, 0.6}, {0.05, 0.04, 0.03}};

struct LawCall {
  Vec5d eta, nu, eta_dot;
  ReferencePoint ref;
  std::array<double, 3> ie, fh;
  ControlInput<double> in() const {
    return {&eta,
            &nu,
            &eta_dot,
            std::sin(eta[3]),
            std::cos(eta[3]),
            std::sin(eta[4]),
            std::cos(eta[4]),
            &ref,
            ie.data(),
            fh.data()};
  }
};

LawCall law_call(const HandState& s) {
  LawCall c;
  c.eta << s.x, s.y, s.z, s.th, s.ps;
  c.nu << s.u, s.v, s.w, s.q, s.r;
  c.eta_dot = kinematics(c.nu, std::sin(s.th), std::cos(s.th), std::sin(s.ps), std::cos(s.ps));
  const Trajectory tr =
      Trajectory::linear({s.pd[0], s.pd[1], s.pd[2]}, {s.dpd[0], s.dpd[1], s.dpd[2]});
  c.ref = tr.eval(0.0);
  for (int i = 0; i < 3; ++i) {
    c.ie[i] = s.ie[i];
    c.fh[i] = s.fh[i];
  }
  return c;
}

Gains<double> to_gains(const HandGains& h) {
  Gains<double> g;
  g.k_x = h.kx;
  g.k_theta = h.kth;
  g.k_psi = h.kps;
  for (int i = 0; i < 3; ++i) {
    g.lambda[i] = h.lam[i];
    g.Gamma[i] = h.Gam[i];
    g.beta[i] = h.beta[i];
    g.phi[i] = h.phi[i];
  }
  return g;
}

void expect_rel(double got, double want, const char* what) {
  EXPECT_LE(std::abs(got - want), 1e-9 * std::max(1.0, std::abs(want)))
      << what << ": control() " << got << ", by hand " << want;
}

TEST(ControlLaw, MatchesHandComputedTauForQvAndCl) {
  const VehicleParams p = load_vehicle(test::data("vehicles/ropos.yaml")).params();
  const LawCall c = law_call(kState);
  const ActuatorSettings off({1e8, 1e8, 1e8}, false, false);
  for (ControllerKind kind : {ControllerKind::kQV, ControllerKind::kCL}) {
    const NominalModel<double> n = make_nominal<double>(p, 0.05, 0.1, kind, NominalSettings{});
    const ControlOutput<double> o = control(n, to_gains(kGains), off, c.in());
    const bool qv = kind == ControllerKind::kQV;
    const HandTau h = hand_law(kState, kGains, qv ? 0.05 : 0.0, qv ? 0.1 : 0.0);
    SCOPED_TRACE(to_string(kind));
    expect_rel(o.tau_cmd[0], h.tau_u, "tau_u");
    expect_rel(o.tau_cmd[1], h.tau_q, "tau_q");
    expect_rel(o.tau_cmd[2], h.tau_r, "tau_r");
    for (int i = 0; i < 3; ++i) {
      expect_rel(o.tau[i], o.tau_cmd[i], "applied = commanded with limits off");
      expect_rel(o.S[i], h.S[i], "S");
      expect_rel(o.d_int[i], h.ze[i], "d/dt of the integral = zeta_e");
      expect_rel(o.d_fhat[i], h.dfhat[i], "d/dt f_hat = S/beta");
    }
  }
  // The state is not degenerate: every channel's robust term and coupling matter.
  const HandTau qv = hand_law(kState, kGains, 0.05, 0.1), cl = hand_law(kState, kGains, 0.0, 0.0);
  EXPECT_GT(std::abs(qv.tau_q - cl.tau_q), 10.0);
  HandGains swapped = kGains;  // λ2 and λ3 exchanged (the R15 misreading) changes τ
  std::swap(swapped.lam[1], swapped.lam[2]);
  EXPECT_GT(std::abs(hand_law(kState, swapped, 0.05, 0.1).tau_r - qv.tau_r), 1.0);
}

TEST(ControlLaw, SaturationOrderIsTauUFirstThenTauQFromIt) {
  const VehicleParams p = load_vehicle(test::data("vehicles/ropos.yaml")).params();
  const LawCall c = law_call(kState);
  const NominalModel<double> n =
      make_nominal<double>(p, 0.05, 0.1, ControllerKind::kQV, NominalSettings{});
  const HandTau h = hand_law(kState, kGains, 0.05, 0.1);
  const double lim_u = 0.5 * std::abs(h.tau_u);  // τ_u saturates, τ_q and τ_r do not
  const ActuatorSettings on({lim_u, 1e8, 1e8}, true, false);
  const ControlOutput<double> o = control(n, to_gains(kGains), on, c.in());
  EXPECT_TRUE(o.saturated[0]);
  EXPECT_FALSE(o.saturated[1]);
  EXPECT_DOUBLE_EQ(o.tau[0], std::copysign(lim_u, h.tau_u));
  expect_rel(o.tau_cmd[1], h.tau_zeta4 - n.Y14 * o.tau[0], "tau_q from the saturated tau_u");
}

TEST(ControlLaw, AntiWindupFreezesOnlyASaturatedChannelWithLimitsOn) {
  const VehicleParams p = load_vehicle(test::data("vehicles/ropos.yaml")).params();
  const LawCall c = law_call(kState);
  const NominalModel<double> n =
      make_nominal<double>(p, 0.05, 0.1, ControllerKind::kQV, NominalSettings{});
  const HandTau h = hand_law(kState, kGains, 0.05, 0.1);
  const std::array<double, 3> lim{0.5 * std::abs(h.tau_u), 1e8, 0.5 * std::abs(h.tau_r)};
  const Gains<double> g = to_gains(kGains);
  const ControlOutput<double> frozen = control(n, g, ActuatorSettings(lim, true, true), c.in());
  const ControlOutput<double> windup = control(n, g, ActuatorSettings(lim, true, false), c.in());
  const ControlOutput<double> free = control(n, g, ActuatorSettings(lim, false, true), c.in());
  ASSERT_TRUE(frozen.saturated[0] && !frozen.saturated[1] && frozen.saturated[2]);
  for (int i : {0, 2}) {
    EXPECT_EQ(frozen.d_int[i], 0.0);
    EXPECT_EQ(frozen.d_fhat[i], 0.0);
    expect_rel(windup.d_int[i], h.ze[i], "no anti-windup: integrates");
    expect_rel(windup.d_fhat[i], h.dfhat[i], "no anti-windup: adapts");
    // Limits off: monitored (flagged) but nothing is frozen, and nothing is clipped.
    EXPECT_TRUE(free.saturated[i]);
    expect_rel(free.d_int[i], h.ze[i], "limits off: integrates");
    expect_rel(free.d_fhat[i], h.dfhat[i], "limits off: adapts");
    expect_rel(free.tau[i], free.tau_cmd[i], "limits off: applied = commanded");
  }
  expect_rel(frozen.d_int[1], h.ze[1], "unsaturated channel integrates");
  expect_rel(frozen.d_fhat[1], h.dfhat[1], "unsaturated channel adapts");
}

TEST(ControlLaw, AntiWindupChangesASaturatedRunAndNothingWithLimitsOff) {
  const RunSpec base = test::edit_scenario(test::setup("qv-complex-1.yaml"),
                                           [](Scenario& sc) { sc.duration_s = 60.0; });
  auto with_aw = [](const RunSpec& r, bool aw) {
    ControllerConfig c = r.controller();
    c.anti_windup = aw;
    return r.with_controller(c);
  };
  const RunResult on_aw = run(with_aw(base, true), true), on = run(with_aw(base, false), true);
  ASSERT_GT(on.indices.saturated_s[1] + on.indices.saturated_s[2], 0.0);
  EXPECT_NE(on_aw.timeseries.back().f_hat, on.timeseries.back().f_hat);
  const RunSpec off = test::without_limits(base);
  const RunResult off_aw = run(with_aw(off, true), true),
                  off_plain = run(with_aw(off, false), true);
  ASSERT_GT(off_plain.indices.saturated_s[1] + off_plain.indices.saturated_s[2], 0.0);
  ASSERT_EQ(off_aw.timeseries.size(), off_plain.timeseries.size());
  for (std::size_t k = 0; k < off_aw.timeseries.size(); ++k) {
    ASSERT_EQ(off_aw.timeseries[k].f_hat, off_plain.timeseries[k].f_hat) << k;
    ASSERT_EQ(off_aw.timeseries[k].int_e, off_plain.timeseries[k].int_e) << k;
  }
}

// ---------------------------------------------------------------------------------------------
TEST(RunDescription, SettingTheCgInCodeChangesTheRunLikeTheFileOverride) {
  const RunSpec base = test::setup("qv-linear.yaml");
  const RunSpec moved = base.with_vehicle(base.vehicle().with_cg(-0.1, 0.2, "code"));
  RunOverrides ov;
  ov.x_g_m = -0.1;
  ov.z_g_m = 0.2;
  const RunSpec from_file = test::setup("qv-linear.yaml", ov);
  const double xz[2] = {-0.1, 0.2};
  const RunSpec bound = Binding({"x_g", "z_g"}, "code").apply(base, xz, "code");
  const RunResult a = run(base), b = run(moved), c = run(from_file), d = run(bound);
  EXPECT_GT(std::abs(a.indices.miac[1] - b.indices.miac[1]), 1.0);  // g4 changes τ_q
  for (const RunResult* r : {&c, &d}) {
    for (const auto& [name, v] : r->indices.named()) EXPECT_EQ(v, b.indices.get(name)) << name;
  }
}

TEST(RunDescription, SwappingTheVehicleChangesTheRunAndTheLimitsFollowIt) {
  // Open loop, τ_r = 500 N m held for 10 s: ROPOS clips at its 350 N m; a vehicle whose τ_r
  // limit is 120 N m clips at 120 N m, saturated throughout (10 s).
  const RunSpec base = test::edit_scenario(test::setup("ropos-open-loop.yaml"), [](Scenario& sc) {
    sc.open_loop.table = {{0.0, 0.0, 0.0, 500.0}};
    sc.duration_s = 10.0;
  });
  const ParamInfo* f = find_vehicle_param("actuator_limits.tau_r_N_m");
  ASSERT_NE(f, nullptr);
  const RunSpec weak = base.with_vehicle(base.vehicle().with_field(*f, 120.0, "code"));
  const double v120 = 120.0;
  const RunSpec bound = Binding({"actuator_limits.tau_r_N_m"}, "code").apply(base, {&v120, 1});
  const RunResult a = run(base, true), b = run(weak, true), c = run(bound, true);
  for (const Sample<double>& s : a.timeseries) ASSERT_EQ(s.tau[2], 350.0);
  for (const RunResult* r : {&b, &c}) {
    for (const Sample<double>& s : r->timeseries) ASSERT_EQ(s.tau[2], 120.0);
    EXPECT_NEAR(r->indices.saturated_s[2], 10.0, 1e-9);
  }
  EXPECT_LT(b.timeseries.back().nu[4], a.timeseries.back().nu[4]);  // less torque, slower turn
}

TEST(RunDescription, ASimulatorOutlivesTheTemporariesItWasBuiltFrom) {
  // The RunSpec and the closed loop are built from temporaries that die at the end of the
  // full expression; the closed loop holds its own copy of the run.
  auto make = [] {
    VehicleParams p = load_vehicle(test::data("vehicles/ropos.yaml")).params();
    ScenarioFile sf = load_scenario(test::data("scenarios/qv-linear.yaml"));
    sf.scenario.duration_s = 20.0;
    return make_closed_loop<double>(RunSpec(
        Vehicle(std::move(p)),
        ControllerConfig{ControllerKind::kQV, load_gains(test::data("gains/eq26-qv-linear.yaml")),
                         NominalSettings{}, false},
        std::move(sf.scenario)));
  };
  const ClosedLoop<double> cl = make();
  std::vector<double> tau_u;
  const SimStatus st = simulate(cl, [&](const Sample<double>& s) { tau_u.push_back(s.tau[0]); });
  ASSERT_FALSE(st.diverged);
  const RunSpec direct = test::edit_scenario(test::setup("qv-linear.yaml"),
                                             [](Scenario& sc) { sc.duration_s = 20.0; });
  const RunResult r = run(direct, true);
  ASSERT_EQ(tau_u.size(), r.timeseries.size());
  for (std::size_t k = 0; k < tau_u.size(); ++k) ASSERT_EQ(tau_u[k], r.timeseries[k].tau[0]) << k;
}

// ---------------------------------------------------------------------------------------------
TEST(Divergence, AbsurdControllerStateIsReportedAsDiverged) {
  // Reading R26: with limits on, β_1 = 1e-6 makes the law a relay whose estimate f̂_u winds up
  // past 10⁵ × 1400 N; the plant behind the saturated actuator stays finite.
  const RunSpec base = test::setup("qv-linear.yaml");
  ControllerConfig c = base.controller();
  c.gains.gains.beta[0] = kBetaMin;
  const RunResult r = run(base.with_controller(c));
  ASSERT_TRUE(r.status.diverged);
  EXPECT_NE(r.status.reason.find("f_hat_u"), std::string::npos) << r.status.reason;
  EXPECT_NE(r.status.reason.find("1400"), std::string::npos) << r.status.reason;
  for (const auto& [name, v] : r.indices.named()) EXPECT_TRUE(std::isfinite(v)) << name;
  // A larger ratio lets the same run finish.
  const RunResult loose = run(test::edit_scenario(
      base.with_controller(c), [](Scenario& sc) { sc.divergence.max_command_ratio = 1e12; }));
  EXPECT_FALSE(loose.status.diverged) << loose.status.reason;
  // The bundled case itself is untouched by the criterion.
  EXPECT_FALSE(run(base).status.diverged);
}

/// The run with CL's model variant set (and the controller switched to CL).
RunSpec cl_with(const RunSpec& r, NominalSettings::ClModel m) {
  ControllerConfig c = r.controller();
  c.kind = ControllerKind::kCL;
  c.nominal.cl_model = m;
  return r.with_controller(c);
}

TEST(ClModel, DiagonalInertiaDropsTheCouplingsAndKeepsTheRestoringCg) {
  const VehicleParams p = load_vehicle(test::data("vehicles/ropos.yaml")).params();
  NominalSettings s;  // scale rule, W = 0.2
  s.cl_model = NominalSettings::ClModel::kDiagonalInertia;
  const double xg = 0.05, zg = 0.1;
  const NominalModel<double> d = make_nominal<double>(p, xg, zg, ControllerKind::kCL, s);
  EXPECT_EQ(d.md.m14, 0.0);
  EXPECT_EQ(d.md.m25, 0.0);
  EXPECT_EQ(d.md.m34, 0.0);
  EXPECT_EQ(d.md.m_zg, 0.0);
  EXPECT_EQ(d.Y14, 0.0);
  EXPECT_EQ(d.Y25, 0.0);
  EXPECT_EQ(d.N4, d.md.m44);
  EXPECT_EQ(d.t_mzg, 0.0);
  // At rest and pitched, the nominal forces are the restoring moment alone, with the true CG
  // and the nominal (scaled) weight: F4 = −1.2 m g (z_g sin θ + x_g cos θ).
  const double th = 0.3;
  const Vec5d F = generalised_forces(d.md, Vec5d::Zero().eval(), std::sin(th), std::cos(th));
  const double W = 1.2 * p.mass_kg * p.gravity_m_s2;
  EXPECT_NEAR(F[3], -W * (zg * std::sin(th) + xg * std::cos(th)), 1e-9 * W);
  EXPECT_EQ(F[0], 0.0);
  EXPECT_EQ(F[4], 0.0);
  // The default CL model has no restoring moment at all.
  const NominalModel<double> n =
      make_nominal<double>(p, xg, zg, ControllerKind::kCL, NominalSettings{});
  EXPECT_EQ(generalised_forces(n.md, Vec5d::Zero().eval(), std::sin(th), std::cos(th))[3], 0.0);
  // QV ignores the variant.
  const NominalModel<double> q1 = make_nominal<double>(p, xg, zg, ControllerKind::kQV, s);
  const NominalModel<double> q0 =
      make_nominal<double>(p, xg, zg, ControllerKind::kQV, NominalSettings{});
  EXPECT_EQ(q1.md.m14, q0.md.m14);
  EXPECT_EQ(q1.t_mzg, q0.t_mzg);
}

TEST(ClModel, VariantsAgreeWithoutCgAndDifferWithIt) {
  RunOverrides at_zero;
  at_zero.x_g_m = at_zero.z_g_m = 0.0;
  const RunSpec centred = test::setup("qv-linear.yaml", at_zero);
  const RunResult a = run(cl_with(centred, NominalSettings::ClModel::kNoCg), true);
  const RunResult b = run(cl_with(centred, NominalSettings::ClModel::kDiagonalInertia), true);
  ASSERT_EQ(a.timeseries.size(), b.timeseries.size());
  for (std::size_t k = 0; k < a.timeseries.size(); ++k)
    ASSERT_EQ(a.timeseries[k].tau, b.timeseries[k].tau) << k;  // bit for bit
  const RunSpec shifted = test::setup("qv-complex-2.yaml");    // x_g = −0.1, z_g = 0.2
  const double no_cg = run(cl_with(shifted, NominalSettings::ClModel::kNoCg)).indices.rms_e_L;
  const double diag =
      run(cl_with(shifted, NominalSettings::ClModel::kDiagonalInertia)).indices.rms_e_L;
  const double qv = run(shifted).indices.rms_e_L;
  EXPECT_NE(no_cg, diag);
  EXPECT_NE(qv, diag);
}

TEST(ClModel, ScenarioKeyIsReadAndCheckedByName) {
  const std::string dir = test::data("scenarios");
  std::string text = test::read_all(test::data("scenarios/cl-linear.yaml"));
  const std::size_t at = text.find("nominal_model:\n");
  ASSERT_NE(at, std::string::npos);
  const std::size_t line = at + std::string("nominal_model:\n").size();
  std::string good = text, bad = text;
  good.insert(line, "  cl_model: diagonal_inertia\n");
  bad.insert(line, "  cl_model: diagonal\n");
  EXPECT_EQ(parse_scenario(good, "s.yaml", dir).nominal.cl_model,
            NominalSettings::ClModel::kDiagonalInertia);
  try {
    parse_scenario(bad, "s.yaml", dir);
    FAIL() << "cl_model: diagonal accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "nominal_model.cl_model");
    EXPECT_NE(e.problem().find("no_cg, diagonal_inertia"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace auvdx
