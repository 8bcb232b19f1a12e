// Per-parameter nominal-model errors (nominal_error.<field>, nominal_model.errors): each one
// changes exactly its own parameter of the controller's model by the factor 1 + e, leaves the
// robust-term bounds to W / bound_W, reproduces the rule's runs when it repeats the rule, and
// bad values are refused with the allowed range.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "auvdx/core/binding.hpp"
#include "auvdx/core/controller.hpp"
#include "auvdx/core/metrics.hpp"
#include "test_support.hpp"

namespace auvdx {
namespace {

/// Every inertial/damping field's nominal_error name.
std::vector<std::string> error_names() {
  std::vector<std::string> out;
  for (const std::string& n : bindable_names()) {
    if (n.rfind("nominal_error.", 0) == 0) out.push_back(n);
  }
  return out;
}

std::size_t index_of(const std::string& field) {
  const ParamInfo* f = find_vehicle_param(field);
  EXPECT_NE(f, nullptr) << field;
  return static_cast<std::size_t>(f - vehicle_param_table().data());
}

RunSpec with_nominal(const RunSpec& r, const std::function<void(NominalSettings&)>& f) {
  ControllerConfig c = r.controller();
  f(c.nominal);
  return r.with_controller(c);
}

TEST(NominalErrors, BindingOneErrorChangesExactlyThatParameterByTheFactor) {
  const RunSpec base = test::setup("qv-linear.yaml");  // scale rule, W = 0.2
  for (NominalSettings::Rule rule :
       {NominalSettings::Rule::kScale, NominalSettings::Rule::kRandom}) {
    const RunSpec r0 = with_nominal(base, [&](NominalSettings& n) { n.rule = rule; });
    const double e = -0.35;
    const RunSpec r1 = Binding({"nominal_error.added_mass.X_udot_kg"}, "code").apply(r0, {&e, 1});
    const ParamFactors f0 = nominal_factors(r0.controller().nominal);
    const ParamFactors f1 = nominal_factors(r1.controller().nominal);
    const std::size_t ix = index_of("added_mass.X_udot_kg");
    for (std::size_t i = 0; i < f0.size(); ++i) {
      if (i == ix) {
        EXPECT_EQ(f1[i], 1.0 + e);
      } else {
        EXPECT_EQ(f1[i], f0[i]) << vehicle_param_table()[i].key;
      }
    }
    // Through the nominal model: m̂11 = m̂ − (1 + e) X_u̇, the other masses as before, and the
    // robust-term bound stays W.
    const VehicleParams& p = r0.vehicle().params();
    const double xg = p.x_g_m, zg = p.z_g_m;
    const NominalSettings& s0 = r0.controller().nominal;
    const NominalSettings& s1 = r1.controller().nominal;
    const NominalModel<double> a = make_nominal<double>(p, xg, zg, ControllerKind::kQV, s0);
    const NominalModel<double> b = make_nominal<double>(p, xg, zg, ControllerKind::kQV, s1);
    EXPECT_DOUBLE_EQ(b.md.m11, a.md.m - (1.0 + e) * p.X_udot_kg);
    EXPECT_EQ(b.md.m22, a.md.m22);
    EXPECT_EQ(b.md.m44, a.md.m44);
    EXPECT_EQ(b.md.X_u, a.md.X_u);
    EXPECT_EQ(b.W, a.W);
    EXPECT_EQ(b.t_m22, a.t_m22);
    EXPECT_DOUBLE_EQ(b.t_m11, 0.2 * std::abs(b.md.m11));
    // The binding reads the value back.
    EXPECT_EQ(Binding({"nominal_error.X_udot_kg"}, "code").values(r1).front(), e);
  }
}

TEST(NominalErrors, ValueWithoutOverrideIsTheRulesError) {
  const RunSpec base = test::setup("qv-linear.yaml");
  const Binding b({"nominal_error.mass_kg", "nominal_error.damping_linear.N_r_Nms"}, "code");
  for (double sign : {1.0, -1.0}) {
    const RunSpec r = with_nominal(base, [&](NominalSettings& n) { n.sign = sign; });
    for (double v : b.values(r)) EXPECT_NEAR(v, 0.2 * sign, 1e-15);
  }
}

TEST(NominalErrors, ZeroErrorsReproduceTheExactModelRun) {
  // With the bounds fixed by bound_W, W = 0.2 with every per-parameter error 0 is the W = 0
  // run (same p̂ = p, same p̃), bit for bit; and errors equal to the rule's reproduce the rule.
  const RunSpec base = test::edit_scenario(test::setup("qv-complex-1.yaml"),
                                           [](Scenario& s) { s.duration_s = 60.0; });
  const RunSpec bounded = with_nominal(base, [](NominalSettings& n) { n.bound_W = 0.2; });
  const std::vector<std::string> names = error_names();
  ASSERT_GE(names.size(), 20u);
  const Binding all(names, "code");
  const double w0 = 0.0;
  const RunResult exact = run(Binding({"W"}, "code").apply(bounded, {&w0, 1}), true);
  const std::vector<double> zeros(names.size(), 0.0);
  const RunResult zeroed = run(all.apply(bounded, zeros), true);
  const std::vector<double> rule(names.size(), 0.2);
  const RunResult ruled = run(all.apply(bounded, rule), true);
  const RunResult scaled = run(bounded, true);
  ASSERT_EQ(exact.timeseries.size(), zeroed.timeseries.size());
  for (std::size_t k = 0; k < exact.timeseries.size(); ++k) {
    ASSERT_EQ(exact.timeseries[k].tau, zeroed.timeseries[k].tau) << k;
    ASSERT_EQ(scaled.timeseries[k].tau, ruled.timeseries[k].tau) << k;
  }
  EXPECT_NE(exact.indices.rms_e_L, scaled.indices.rms_e_L);  // the error matters at all
}

TEST(NominalErrors, OutOfRangeAndUnknownNamesAreRefusedWithWhatIsAllowed) {
  const Binding b({"nominal_error.added_mass.X_udot_kg"}, "code");
  for (double bad : {1.0, -1.0, 2.0, std::nan("")}) {
    try {
      b.check_value(0, bad, "u.yaml");
      FAIL() << bad << " accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.key(), "nominal_error.added_mass.X_udot_kg");
      EXPECT_NE(e.problem().find("(-1, 1)"), std::string::npos) << e.what();
    }
  }
  b.check_value(0, 0.999, "u.yaml");
  // Applying an out-of-range value is refused by the controller's validation.
  const RunSpec base = test::setup("qv-linear.yaml");
  const double one = 1.0;
  try {
    b.apply(base, {&one, 1}, "u.yaml");
    FAIL() << "e = 1 applied";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "u.yaml");
    EXPECT_EQ(e.key(), "nominal_model.errors.added_mass.X_udot_kg");
    EXPECT_NE(e.problem().find("(-1, 1)"), std::string::npos) << e.what();
  }
  for (const char* name :
       {"nominal_error.length_m", "nominal_error.x_g_m", "nominal_error.actuator_limits.tau_u_N",
        "nominal_error.K_p_Nms", "nominal_error.nope"}) {
    try {
      Binding({name}, "s.yaml");
      FAIL() << name << " bound";
    } catch (const InputError& e) {
      EXPECT_EQ(e.key(), name);
      EXPECT_NE(e.problem().find("nominal_error.added_mass.X_udot_kg"), std::string::npos)
          << e.what();
    }
  }
  // Every listed name resolves, and only inertial and damping fields are listed.
  for (const std::string& n : error_names()) {
    const Parameter p = resolve_parameter(n, "code");
    EXPECT_EQ(p.kind, ParamKind::kNominalError);
    EXPECT_TRUE(p.field->role == ParamRole::kInertial || p.field->role == ParamRole::kDamping);
  }
}

TEST(NominalErrors, ScenarioFileKeyIsReadAndChecked) {
  const std::string dir = test::data("scenarios");
  std::string text = test::read_all(test::data("scenarios/qv-linear.yaml"));
  const std::size_t at = text.find("nominal_model:\n");
  ASSERT_NE(at, std::string::npos);
  const std::size_t line = at + std::string("nominal_model:\n").size();
  auto with = [&](const std::string& ins) {
    std::string t = text;
    t.insert(line, ins);
    return t;
  };
  const ScenarioFile sf = parse_scenario(
      with("  errors: {added_mass.X_udot_kg: 0.1, mass_kg: -0.05}\n"), "s.yaml", dir);
  EXPECT_EQ(sf.nominal.param_error[index_of("X_udot_kg")], 0.1);
  EXPECT_EQ(sf.nominal.param_error[index_of("mass_kg")], -0.05);
  EXPECT_EQ(std::count_if(sf.nominal.param_error.begin(), sf.nominal.param_error.end(),
                          [](const auto& e) { return e.has_value(); }),
            2);
  struct Bad {
    const char* ins;
    const char* key;
    const char* says;
  };
  for (const Bad& b :
       {Bad{"  errors: {geometry.length_m: 0.1}\n", "nominal_model.errors.geometry.length_m",
            "not an inertial or damping parameter"},
        Bad{"  errors: {X_udot: 0.1}\n", "nominal_model.errors.X_udot", "unknown vehicle field"},
        Bad{"  errors: {X_udot_kg: 1.0}\n", "nominal_model.errors.X_udot_kg", "(-1, 1)"},
        Bad{"  errors: {X_udot_kg: 0.1, added_mass.X_udot_kg: 0.2}\n",
            "nominal_model.errors.added_mass.X_udot_kg", "given twice"}}) {
    try {
      parse_scenario(with(b.ins), "s.yaml", dir);
      FAIL() << b.ins << " accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "s.yaml");
      EXPECT_EQ(e.key(), b.key) << e.what();
      EXPECT_NE(e.problem().find(b.says), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace auvdx
