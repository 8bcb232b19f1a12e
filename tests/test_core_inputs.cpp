// Bad input gets a clear error: every kind of bad vehicle, gains or scenario file fails with a
// message naming the file, the key and what is allowed.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <regex>

#include "auvdx/core/errors.hpp"
#include "test_support.hpp"

namespace auvdx {
namespace {

std::string read(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << "fixture text not found: " << from;
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}

struct Expect {
  std::string key;                    ///< must appear in the message
  std::vector<std::string> contains;  ///< further fragments (what is allowed)
};

template <class F>
void expect_input_error(F&& f, const std::string& file, const Expect& e) {
  try {
    f();
    ADD_FAILURE() << "no error for " << e.key;
  } catch (const InputError& err) {
    const std::string msg = err.what();
    EXPECT_NE(msg.find(file), std::string::npos) << msg;
    EXPECT_NE(msg.find(e.key), std::string::npos) << msg;
    for (const auto& c : e.contains) EXPECT_NE(msg.find(c), std::string::npos) << msg;
  }
}

class VehicleFile : public ::testing::Test {
 protected:
  std::string good = read(test::data("vehicles/ropos.yaml"));
  void bad(const std::string& text, const Expect& e) {
    expect_input_error([&] { parse_vehicle(text, "bad-vehicle.yaml"); }, "bad-vehicle.yaml", e);
  }
};

TEST_F(VehicleFile, GoodFileLoads) {
  const VehicleParams p = parse_vehicle(good, "ropos.yaml").params();
  EXPECT_EQ(p.mass_kg, 2268);
  EXPECT_EQ(p.N_r, 1804);
  EXPECT_EQ(p.X_q, 0.0);
  EXPECT_EQ(p.tau_r_limit_N_m, 350);
}

TEST_F(VehicleFile, MissingKey) {
  bad(replace(good, "  Y_vdot_kg: -9518\n", ""), {"added_mass.Y_vdot_kg", {"missing", "required"}});
}

TEST_F(VehicleFile, UnknownKey) {
  bad(replace(good, "mass_kg: 2268", "mass_kg: 2268\nbuoyancy_N: 10"),
      {"buoyancy_N", {"unknown key", "allowed here", "mass_kg"}});
}

TEST_F(VehicleFile, UnitLessKey) {
  bad(replace(good, "mass_kg: 2268", "mass: 2268"), {"mass", {"has no unit", "mass_kg"}});
}

TEST_F(VehicleFile, WrongType) {
  bad(replace(good, "mass_kg: 2268", "mass_kg: heavy"), {"mass_kg", {"expected a plain number"}});
  bad(replace(good, "mass_kg: 2268", "mass_kg: [1, 2]"), {"mass_kg", {"expected a number"}});
  bad(replace(good, "mass_kg: 2268", "mass_kg: 2268 kg"), {"mass_kg", {"SI units"}});
}

TEST_F(VehicleFile, OutOfRangeValue) {
  bad(replace(good, "X_u_Ns_per_m: 725", "X_u_Ns_per_m: -725"),
      {"damping_linear.X_u_Ns_per_m", {"out of range", "allowed: [0,"}});
  bad(replace(good, "X_udot_kg: -4380", "X_udot_kg: 4380"), {"added_mass.X_udot_kg", {"allowed"}});
  bad(replace(good, "z_g_m: 0.1 ", "z_g_m: 0.9 "), {"centre_of_gravity.z_g_m", {"height_m/2"}});
}

TEST_F(VehicleFile, NonPositiveDefiniteInertia) {
  std::string t = replace(good, "J_y_kg_m2: 2883", "J_y_kg_m2: 1");
  t = replace(t, "M_qdot_kg_m2: -5000", "M_qdot_kg_m2: 0");
  t = replace(t, "z_g_m: 0.1 ", "z_g_m: 0.7 ");
  bad(t, {"inertia", {"not positive definite", "allowed: M symmetric positive definite"}});
}

TEST_F(VehicleFile, MissingFileAndMalformedYaml) {
  expect_input_error([] { load_vehicle("/nonexistent/v.yaml"); }, "/nonexistent/v.yaml",
                     {"", {"file not found"}});
  bad("mass_kg: [1, 2", {"", {"not valid YAML"}});
}

class GainsFile : public ::testing::Test {
 protected:
  std::string good = read(test::data("gains/eq26-qv-linear.yaml"));
  void bad(const std::string& text, const Expect& e) {
    expect_input_error([&] { parse_gains(text, "bad-gains.yaml"); }, "bad-gains.yaml", e);
  }
};

TEST_F(GainsFile, GoodFileLoadsEq26) {
  const GainSet g = parse_gains(good, "g.yaml");
  EXPECT_EQ(g.gains.k_psi, 0.8);
  EXPECT_EQ(g.gains.beta[1], 0.2);
  EXPECT_EQ(g.gains.phi[2], 0.05);
}

TEST_F(GainsFile, Errors) {
  bad(replace(good, "k_x_per_s: 0.2\n", ""), {"k_x_per_s", {"missing"}});
  bad(replace(good, "beta2_rad_per_N_m: 0.2", "beta2_rad_per_N_m: 0"),
      {"beta2_rad_per_N_m", {"allowed: [1e-06,"}});
  bad(replace(good, "Gamma1_N: 0.1", "Gamma1_N: -1"), {"Gamma1_N", {"allowed: [0,"}});
  bad(replace(good, "k_x_per_s: 0.2", "k_x_per_s: 0.2\nk_y_per_s: 1"),
      {"k_y_per_s", {"unknown key"}});
  bad(replace(good, "lambda1_per_s: 0.1", "lambda1_per_s: fast"), {"lambda1_per_s", {"number"}});
}

class ScenarioFileTest : public ::testing::Test {
 protected:
  std::string good = read(test::data("scenarios/qv-complex-2.yaml"));
  std::string dir = test::data("scenarios");
  void bad(const std::string& text, const Expect& e) {
    expect_input_error([&] { parse_scenario(text, "bad-scenario.yaml", dir); }, "bad-scenario.yaml",
                       e);
  }
};

TEST_F(ScenarioFileTest, GoodFileLoads) {
  const ScenarioFile f = parse_scenario(good, "s.yaml", dir);
  const Scenario& sc = f.scenario;
  EXPECT_EQ(sc.duration_s, 300);
  EXPECT_EQ(*f.x_g_m, -0.1);
  EXPECT_EQ(sc.trajectory.kind, "complex");
  EXPECT_EQ(sc.disturbance.channel[0].polynomial[0], 12.0);
}

TEST_F(ScenarioFileTest, Errors) {
  bad(replace(good, "duration_s: 300", "duration_s: -3"), {"duration_s", {"(0,"}});
  bad(replace(good, "controller: qv", "controller: pid"),
      {"controller", {"'pid' is not allowed", "qv, cl, open-loop"}});
  bad(replace(good, "kind: complex", "kind: spiral"),
      {"trajectory.kind", {"linear, complex, terms"}});
  bad(replace(good, "  radius_m: 5\n", ""), {"trajectory.radius_m", {"missing"}});
  bad(replace(good, "  error_W: 0.2", "  error_W: 1.5"), {"nominal_model.error_W", {"allowed"}});
  bad(replace(good, "  rule: scale", "  rule: gaussian"),
      {"nominal_model.rule", {"scale, random"}});
  bad(replace(good, "actuator_limits: true", "actuator_limits: maybe"),
      {"actuator_limits", {"true or false"}});
  bad(replace(good, "file: ../disturbances/eq25.yaml", "file: ../disturbances/none.yaml"),
      {"disturbance.file", {"none.yaml", "not found"}});
  bad(replace(good, "time_step_s: 0.05", "time_step_s: 0.05\ntimestep: 1"),
      {"timestep", {"unknown key", "time_step_s"}});
}

TEST_F(ScenarioFileTest, CgOverrideOutsideHullIsRejectedWhenCombined) {
  const ScenarioFile sc =
      parse_scenario(replace(good, "x_g_m: -0.1", "x_g_m: -1.5"), "s.yaml", dir);
  expect_input_error([&] { make_run(sc); }, "s.yaml", {"centre_of_gravity.x_g_m", {"length_m/2"}});
}

TEST_F(ScenarioFileTest, TermsTrajectoryNeedsNoNewCode) {
  const std::string t = replace(
      good, R"(  kind: complex       # (24): [0.5 t + 5 sin(0.025 t), −5 cos(0.025 t), −0.1 t]
  forward_speed_m_s: 0.5
  radius_m: 5
  omega_rad_s: 0.025
  heave_rate_m_s: -0.1)",
      R"(  kind: terms
  x: {polynomial: [0, 0.5], sinusoids: [{amplitude_m: 5, omega_rad_s: 0.025, phase_rad: 0}]}
  y: {sinusoids: [{amplitude_m: 5, omega_rad_s: 0.025, phase_rad: -1.5707963267948966}]}
  z: {polynomial: [0, -0.1]})");
  const Scenario a = parse_scenario(t, "terms.yaml", dir).scenario;
  const Scenario b = parse_scenario(good, "complex.yaml", dir).scenario;
  for (double tt : {0.0, 50.0, 123.4}) {
    const ReferencePoint pa = a.trajectory.eval(tt), pb = b.trajectory.eval(tt);
    EXPECT_NEAR((pa.p - pb.p).norm(), 0.0, 1e-12);
    EXPECT_NEAR((pa.dddp - pb.dddp).norm(), 0.0, 1e-12);
  }
  bad(replace(t, "z: {polynomial: [0, -0.1]}", "z: {polynomial: [0, -0.1], cosines: []}"),
      {"trajectory.z.cosines", {"unknown key"}});
}

}  // namespace
}  // namespace auvdx

// Values built in code get the same InputError as the same bad value in a file (the source
// given in code is the file name here, so the whole messages must be equal).
namespace auvdx {
namespace {

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return {};
}

TEST(CodeAndFile, VehicleGivesTheFileMessage) {
  const std::string good = read(test::data("vehicles/ropos.yaml"));
  VehicleParams p = parse_vehicle(good, "v.yaml").params();
  p.X_u = -725;
  const std::string from_code = message_of([&] { Vehicle(p, "bad-vehicle.yaml"); });
  const std::string from_file = message_of([&] {
    parse_vehicle(replace(good, "X_u_Ns_per_m: 725", "X_u_Ns_per_m: -725"), "bad-vehicle.yaml");
  });
  EXPECT_EQ(from_code, from_file);
  EXPECT_NE(from_code.find("damping_linear.X_u_Ns_per_m"), std::string::npos) << from_code;
}

TEST(CodeAndFile, ControllerGivesTheGainsFileMessage) {
  const std::string good = read(test::data("gains/eq26-qv-linear.yaml"));
  ControllerConfig c;
  c.gains = parse_gains(good, "g.yaml");
  c.gains.gains.Gamma[0] = -1;
  const std::string from_code = message_of([&] { c.validate("bad-gains.yaml"); });
  const std::string from_file = message_of(
      [&] { parse_gains(replace(good, "Gamma1_N: 0.1", "Gamma1_N: -1"), "bad-gains.yaml"); });
  EXPECT_EQ(from_code, from_file);
}

TEST(CodeAndFile, ScenarioGivesTheScenarioFileMessage) {
  const std::string good = read(test::data("scenarios/qv-complex-2.yaml"));
  const std::string dir = test::data("scenarios");
  Scenario s = parse_scenario(good, "s.yaml", dir).scenario;
  s.duration_s = -3;
  const std::string from_code = message_of([&] { s.validate("bad-scenario.yaml"); });
  const std::string from_file = message_of([&] {
    parse_scenario(replace(good, "duration_s: 300", "duration_s: -3"), "bad-scenario.yaml", dir);
  });
  EXPECT_EQ(from_code, from_file);
  Scenario r = parse_scenario(good, "s.yaml", dir).scenario;
  r.divergence.max_command_ratio = 0.5;
  const std::string ratio = message_of([&] { r.validate("code"); });
  EXPECT_NE(ratio.find("divergence.max_command_ratio"), std::string::npos) << ratio;
  EXPECT_NE(ratio.find("allowed: [1,"), std::string::npos) << ratio;
}

TEST(CodeAndFile, BetaBelowTheFloorIsRefusedFromCodeAndFromAFile) {
  // Reading R27: β_i ≥ 1e-6. From code: ControllerConfig::validate (and so every RunSpec).
  const RunSpec base = test::setup("qv-linear.yaml");
  ControllerConfig c = base.controller();
  c.gains.gains.beta[0] = 1e-300;
  const std::string from_code = message_of([&] { (void)base.with_controller(c, "code"); });
  EXPECT_NE(from_code.find("beta1_m_per_N"), std::string::npos) << from_code;
  EXPECT_NE(from_code.find("allowed: [1e-06, 1e+07]"), std::string::npos) << from_code;
  c.gains.gains.beta[0] = kBetaMin;
  EXPECT_NO_THROW((void)base.with_controller(c, "code"));
  // From a gains file (in a unique temporary directory): refused with the same problem text.
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      ("auvdx-test-beta-" + std::to_string(::getpid()) + "-" +
       std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
  std::filesystem::create_directories(dir);
  const std::string gfile = (dir / "gains.yaml").string();
  {
    std::ofstream out(gfile);
    out << replace(read(test::data("gains/eq26-qv-linear.yaml")), "beta1_m_per_N: 8",
                   "beta1_m_per_N: 1e-300");
  }
  RunOverrides ov;
  ov.gains_file = gfile;
  const std::string from_file = message_of([&] { (void)test::setup("qv-linear.yaml", ov); });
  std::filesystem::remove_all(dir);
  const auto problem = [](const std::string& m) { return m.substr(m.find("key '")); };
  EXPECT_EQ(problem(from_file), problem(from_code)) << from_file;
}

TEST(GainsSave, NamesWithQuotesBackslashesAndControlCharactersRoundTrip) {
  GainSet g = load_gains(test::data("gains/eq26-qv-linear.yaml"));
  g.name = "tuned \"best\" C:\\runs\tnew";
  g.source = "line one\nline two";
  g.gains.k_x = 0.123456789012345678;
  const std::string dir = ::testing::TempDir() + "auvdx-save-gains-" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/gains.yaml";
  save_gains(g, path);
  const GainSet back = load_gains(path);
  std::filesystem::remove_all(dir);
  EXPECT_EQ(back.name, g.name);
  EXPECT_EQ(back.source, g.source);
  EXPECT_EQ(back.gains.k_x, g.gains.k_x);  // %.17g round trip
}

}  // namespace
}  // namespace auvdx
