#pragma once
// The ROPOS vehicle of Herman (2024), Table 1, the gains (26) and the linear-trajectory
// scenario of Table 2's first column, all written in code: the same values as
// data/vehicles/ropos.yaml, data/gains/eq26-qv-linear.yaml and data/scenarios/qv-linear.yaml,
// without reading a file. Shared by both examples.
#include <auvdx/auvdx.hpp>

namespace example {

inline auvdx::Vehicle ropos() {
  auvdx::VehicleParams p;
  p.name = "ROPOS";
  p.source = "Herman 2024, Table 1 (written in code)";
  p.length_m = 1.75;
  p.width_m = 2.6;
  p.height_m = 1.45;
  p.mass_kg = 2268;
  p.J_x_kg_m2 = 1937;
  p.J_y_kg_m2 = 2883;
  p.J_z_kg_m2 = 2457;
  p.X_udot_kg = -4380;
  p.Y_vdot_kg = -9518;
  p.Z_wdot_kg = -4268;
  p.K_pdot_kg_m2 = -5000;
  p.M_qdot_kg_m2 = -5000;
  p.N_rdot_kg_m2 = -5000;
  p.x_g_m = 0.05;
  p.z_g_m = 0.1;
  p.X_u = 725;
  p.Y_v = 1240;
  p.Z_w = 825;
  p.K_p = 3000;
  p.M_q = 3000;
  p.N_r = 1804;
  p.X_uu = 1000;
  p.Y_vv = 525;
  p.Z_ww = 400;
  p.K_pp = 100;
  p.M_qq = 100;
  p.N_rr = 72;
  p.gravity_m_s2 = 9.81;
  p.tau_u_limit_N = 1400;
  p.tau_q_limit_N_m = 1768;
  p.tau_r_limit_N_m = 350;
  // Validated like a vehicle file: ranges, M positive definite, CG inside the hull.
  return auvdx::Vehicle(p, "example::ropos");
}

/// QV with the gains (26); nominal model with every inertial and damping parameter 20 % high.
inline auvdx::ControllerConfig qv_gains_26() {
  auvdx::ControllerConfig c;
  c.kind = auvdx::ControllerKind::kQV;
  c.gains.name = "(26)";
  c.gains.gains.k_x = 0.2;
  c.gains.gains.k_theta = 1.0;
  c.gains.gains.k_psi = 0.8;
  c.gains.gains.lambda = {0.1, 0.1, 0.1};
  c.gains.gains.Gamma = {0.1, 0.1, 0.1};
  c.gains.gains.beta = {8, 0.2, 8};
  c.gains.gains.phi = {0.05, 0.05, 0.05};
  c.nominal.error_W = 0.2;
  c.nominal.rule = auvdx::NominalSettings::Rule::kScale;
  c.nominal.sign = 1.0;
  return c;
}

/// The disturbance (25): per channel a constant plus two sinusoids (cos a = sin(a + π/2)).
inline auvdx::Disturbance eq25() {
  using auvdx::Sinusoid;
  const double c = -auvdx::kPi / 2;
  auvdx::Disturbance d;
  d.kind = "sinusoidal";
  d.channel[0] = {{12.0}, {Sinusoid{1.0, 0.05, 0}, Sinusoid{0.5, 0.02, 0}}};
  d.channel[1] = {{1.0}, {Sinusoid{0.2, 0.02, 0}, Sinusoid{0.3, 0.03, c}}};
  d.channel[2] = {{3.0}, {Sinusoid{0.4, 0.05, 0}, Sinusoid{0.3, 0.01, c}}};
  d.channel[3] = {{0.7}, {Sinusoid{0.4, 0.01, 0}, Sinusoid{0.7, 0.05, c}}};
  d.channel[4] = {{1.2}, {Sinusoid{0.4, 0.03, 0}, Sinusoid{0.2, 0.02, c}}};
  return d;
}

/// The linear trajectory (23), p_d = (0.3 t, 0.1 t, 0.15 t), from (−4, 2, 0), under (25).
inline auvdx::Scenario linear_scenario(double duration_s) {
  auvdx::Scenario s;
  s.name = "linear trajectory (23), in code";
  s.duration_s = duration_s;
  s.time_step_s = 0.05;
  s.initial_pose << -4, 2, 0, 0, 0;
  s.trajectory = auvdx::Trajectory::linear({0, 0, 0}, {0.3, 0.1, 0.15});
  s.disturbance = eq25();
  return s;
}

}  // namespace example
