// The control law of Appendix B on hand-made states: τ against hand computation, saturation
// order, anti-windup.
#include <gtest/gtest.h>

#include <cmath>

#include "auvdx/core/binding.hpp"
#include "auvdx/core/controller.hpp"
#include "auvdx/core/simulate.hpp"
#include "test_support.hpp"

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
  DesiredMotion<Dual<double>> motion;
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
            &motion,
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
  c.motion = reference_motion(c.ref);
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

}  // namespace
}  // namespace auvdx
