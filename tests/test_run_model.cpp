// The run description: CG, vehicle and limits set in code reach the run; a closed loop outlives
// its temporaries; absurd controller states diverge; the CL model variants.
#include <gtest/gtest.h>

#include <cmath>

#include "auvdx/core/binding.hpp"
#include "auvdx/core/controller.hpp"
#include "auvdx/core/simulate.hpp"
#include "test_support.hpp"

namespace auvdx {
namespace {

// ---------------------------------------------------------------------------------------------
TEST(RunDescription, SettingTheCgInCodeChangesTheRunLikeTheFileOverride) {
  const RunSpec base = test::setup("qv-linear.yaml");
  const RunSpec moved = base.with_vehicle(base.vehicle().with_cg(-0.1, 0.2, "code"));
  ScenarioFile sf = load_scenario(test::data("scenarios/qv-linear.yaml"));
  sf.x_g_m = -0.1;
  sf.z_g_m = 0.2;
  const RunSpec from_file = make_run(sf);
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
  const RunSpec centred = test::with_params(test::setup("qv-linear.yaml"), {"x_g", "z_g"}, {0, 0});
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

TEST(Binding, DisturbancePhaseShiftsEverySinusoidOfTheDisturbance) {
  const RunSpec base = test::setup("qv-linear.yaml");  // eq25: sinusoidal disturbance
  const Binding b({"disturbance_phase_rad"}, "test");
  EXPECT_EQ(b.values(base), std::vector<double>{0.0});  // an offset: its nominal is 0
  const RunSpec shifted = b.apply(base, std::vector<double>{0.5});
  std::size_t sinusoids = 0;
  for (std::size_t c = 0; c < base.scenario().disturbance.channel.size(); ++c) {
    const auto& a = base.scenario().disturbance.channel[c].sinusoids;
    const auto& s = shifted.scenario().disturbance.channel[c].sinusoids;
    ASSERT_EQ(a.size(), s.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
      EXPECT_DOUBLE_EQ(s[k].phase_rad, a[k].phase_rad + 0.5);
      EXPECT_EQ(s[k].amplitude, a[k].amplitude);
      EXPECT_EQ(s[k].omega_rad_s, a[k].omega_rad_s);
      ++sinusoids;
    }
  }
  ASSERT_GT(sinusoids, 0u);
  // Offsets compose: 0.2 then 0.3 is the run of 0.5; and the shift changes the run.
  const RunSpec twice = b.apply(b.apply(base, std::vector<double>{0.2}), std::vector<double>{0.3});
  const RunResult r_shift = run(shifted), r_twice = run(twice), r_base = run(base);
  EXPECT_NEAR(r_twice.indices.rms_e_L, r_shift.indices.rms_e_L, 1e-12);
  EXPECT_NE(r_shift.indices.rms_e_L, r_base.indices.rms_e_L);
  EXPECT_THROW(b.check_value(0, 4.0, "test"), InputError);  // outside [−π, π]
}

TEST(Binding, LimitsEnforcedIsASwitchAndTimeStepIsTheScenarioStep) {
  const RunSpec base = test::setup("qv-complex-1.yaml");  // limits on, τ_u saturates at first
  const Binding b({"limits_enforced", "time_step_s"}, "test");
  EXPECT_EQ(b.values(base), (std::vector<double>{1.0, 0.05}));
  const RunSpec off = b.apply(base, std::vector<double>{0.0, 0.025});
  EXPECT_FALSE(off.vehicle().limits_enforced());
  EXPECT_EQ(off.scenario().time_step_s, 0.025);
  EXPECT_EQ(b.values(off), (std::vector<double>{0.0, 0.025}));
  // The switch is the vehicle's limits flag, nothing else: the same run as the edit in code.
  const RunSpec by_hand =
      test::edit_scenario(test::without_limits(base), [](Scenario& sc) { sc.time_step_s = 0.025; });
  EXPECT_EQ(run(off).indices.named(), run(by_hand).indices.named());
  EXPECT_NE(run(off).indices.named(), run(base).indices.named());
  EXPECT_THROW(b.check_value(0, 0.5, "test"), InputError);  // 0 or 1 only
  EXPECT_NO_THROW(b.check_value(0, 1.0, "test"));
  EXPECT_THROW(b.check_value(1, 0.0, "test"), InputError);  // a step is positive
  EXPECT_THROW(b.check_value(1, ScenarioLimits::kMaxTimeStep_s * 2, "test"), InputError);
  // A duration in (0, kMaxDuration_s], the bounds the scenario file enforces.
  const Binding d({"duration_s"}, "test");
  EXPECT_NO_THROW(d.check_value(0, 0.5, "test"));
  EXPECT_NO_THROW(d.check_value(0, ScenarioLimits::kMaxDuration_s, "test"));
  EXPECT_THROW(d.check_value(0, 0.0, "test"), InputError);
  EXPECT_THROW(d.check_value(0, ScenarioLimits::kMaxDuration_s * 1.5, "test"), InputError);
}

}  // namespace
}  // namespace auvdx
