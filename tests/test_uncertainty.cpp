// Uncertainty files: distributions and their inverse CDFs, the map from unit points to runs,
// zero-variance files reproducing the nominal run, and strict errors naming file and key.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "auvdx/core/binding.hpp"
#include "auvdx/core/errors.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/tuning/sampling.hpp"
#include "auvdx/tuning/uncertainty.hpp"
#include "test_support.hpp"

using namespace auvdx;
using namespace auvdx::tuning;

namespace {

double phi(double x) {
  return 0.5 * std::erfc(-x / std::sqrt(2.0));
}

TEST(Distribution, InverseCdfsMatchTheirDistributions) {
  const Distribution u = Distribution::uniform(-1.0, 3.0);
  EXPECT_DOUBLE_EQ(u.quantile(0.25), 0.0);
  EXPECT_DOUBLE_EQ(u.quantile(0.0), -1.0);
  EXPECT_DOUBLE_EQ(u.quantile(1.0), 3.0);
  const Distribution n = Distribution::normal(2.0, 0.5);
  EXPECT_DOUBLE_EQ(n.quantile(0.5), 2.0);
  EXPECT_NEAR(n.quantile(0.975), 2.0 + 0.5 * 1.959963984540054, 1e-12);
  EXPECT_NEAR(n.quantile(0.1), 2.0 - 0.5 * 1.2815515655446004, 1e-12);
  const auto [lo, hi] = n.sampled_range();
  EXPECT_NEAR(lo, 2.0 - 0.5 * 8.2095, 1e-3);  // Φ⁻¹(2⁻⁵³) ≈ −8.2095
  EXPECT_NEAR(hi, 2.0 + 0.5 * 8.2095, 1e-3);
  const Distribution l = Distribution::lognormal(std::log(3.0), 0.4);
  EXPECT_NEAR(l.quantile(0.5), 3.0, 1e-12);
  EXPECT_NEAR(l.quantile(0.975), 3.0 * std::exp(0.4 * 1.959963984540054), 1e-11);
  // Truncated normal: F(x) = (Φ(x) − Φ(a))/(Φ(b) − Φ(a)) inverts the quantile, in the body
  // and far in a tail (where a naive Φ would lose every digit).
  const Distribution t = Distribution::truncated_normal(0.0, 1.0, -0.5, 2.0);
  for (double v : {0.0, 0.1, 0.5, 0.9, 1.0}) {
    const double x = t.quantile(v);
    EXPECT_NEAR((phi(x) - phi(-0.5)) / (phi(2.0) - phi(-0.5)), v, 1e-12) << v;
  }
  const Distribution tail = Distribution::truncated_normal(0.0, 1.0, 9.0, 10.0);
  const double x = tail.quantile(0.5);
  const double sf9 = 0.5 * std::erfc(9 / std::sqrt(2.0)),
               sf10 = 0.5 * std::erfc(10 / std::sqrt(2.0));
  EXPECT_NEAR((sf9 - 0.5 * std::erfc(x / std::sqrt(2.0))) / (sf9 - sf10), 0.5, 1e-9);
  EXPECT_GT(x, 9.0);
  EXPECT_LT(x, 9.2);
  // Discrete: values sorted, cumulative 0.25, 0.75, 1.
  const Distribution d = Distribution::discrete({0.1, -0.1, 0.0}, {1, 1, 2});
  EXPECT_EQ(d.parameters(), (std::vector<double>{-0.1, 0.0, 0.1}));
  EXPECT_DOUBLE_EQ(d.quantile(0.0), -0.1);
  EXPECT_DOUBLE_EQ(d.quantile(0.2499), -0.1);
  EXPECT_DOUBLE_EQ(d.quantile(0.25), 0.0);
  EXPECT_DOUBLE_EQ(d.quantile(0.7499), 0.0);
  EXPECT_DOUBLE_EQ(d.quantile(0.75), 0.1);
  EXPECT_DOUBLE_EQ(d.quantile(1.0), 0.1);
}

TEST(Distribution, SobolDrawsReproduceMoments) {
  // The same unit points through two inverse CDFs: moments of the normal and the discrete.
  const PointSet p = unit_samples(SampleMethod::kSobol, 4096, 2, 3);
  const Distribution n = Distribution::normal(1.0, 2.0);
  const Distribution d = Distribution::discrete({1, 2, 3}, {1, 1, 2});  // mean 9/4
  double sn = 0, sn2 = 0, sd = 0;
  for (std::size_t i = 0; i < p.rows(); ++i) {
    const double x = n.quantile(p(i, 0));
    sn += x;
    sn2 += x * x;
    sd += d.quantile(p(i, 1));
  }
  const double m = sn / 4096;
  EXPECT_NEAR(m, 1.0, 0.01);
  EXPECT_NEAR(std::sqrt(sn2 / 4096 - m * m), 2.0, 0.01);
  EXPECT_NEAR(sd / 4096, 2.25, 1e-3);
}

TEST(Uncertainty, ZeroVarianceFileGivesTheNominalRun) {
  const RunSpec nominal = test::setup("qv-complex-1.yaml");
  const UncertaintySpec s = load_uncertainty(test::data("uncertainty/nominal.yaml"));
  s.check_nominal(nominal);
  const std::vector<double> expect = s.binding.values(nominal);
  const Binding everything(bindable_names(), "test");
  const std::vector<double> all = everything.values(nominal);
  const PointSet p = unit_samples(SampleMethod::kRandom, 50, s.dimension(), 1);
  for (std::size_t i = 0; i < p.rows(); ++i) {
    EXPECT_EQ(s.values(nominal, p.row(i)), expect) << i;
    EXPECT_EQ(everything.values(s.draw(nominal, p.row(i))), all) << i;
  }
  const std::vector<double> zero(s.dimension(), 0.0);
  const RunSpec r = s.draw(nominal, zero);
  EXPECT_EQ(r.scenario().initial_pose, nominal.scenario().initial_pose);
  const Indices a = run(nominal).indices, b = run(r).indices;
  EXPECT_EQ(a.named(), b.named());
}

TEST(Uncertainty, RelativeDrawsScaleTheNominalAndAbsoluteOnesDoNot) {
  const RunSpec qv = test::setup("qv-complex-1.yaml");
  const RunSpec cl = test::setup("cl-complex-1.yaml");
  const UncertaintySpec s = parse_uncertainty(
      "parameters:\n"
      "  - {name: added_mass.X_udot_kg, relative: true, uniform: {lo: 0.8, hi: 1.2}}\n"
      "  - {name: z_g, uniform: {lo: 0.05, hi: 0.15}}\n"
      "  - {name: initial_x_m, normal: {mean: 0, std: 0.5}}\n",
      "u.yaml");
  s.check_nominal(qv);
  const double x_udot = qv.vehicle().params().X_udot_kg;
  const std::vector<double> lo = {0.0, 0.0, 0.5}, hi = {1.0, 0.5, 0.5};
  EXPECT_DOUBLE_EQ(s.values(qv, lo)[0], 0.8 * x_udot);
  EXPECT_DOUBLE_EQ(s.values(qv, hi)[0], 1.2 * x_udot);
  EXPECT_DOUBLE_EQ(s.values(qv, hi)[1], 0.1);
  EXPECT_DOUBLE_EQ(s.values(qv, hi)[2], 0.0);
  const RunSpec r = s.draw(qv, hi);
  EXPECT_DOUBLE_EQ(r.vehicle().params().X_udot_kg, 1.2 * x_udot);
  EXPECT_DOUBLE_EQ(r.vehicle().z_g_m(), 0.1);
  // Common random numbers: QV and CL runs given the same unit points get the same draws.
  const PointSet p = unit_samples(SampleMethod::kSobol, 64, 3, 9);
  for (std::size_t i = 0; i < p.rows(); ++i) {
    const std::vector<double> a = s.values(qv, p.row(i)), b = s.values(cl, p.row(i));
    EXPECT_EQ(a[1], b[1]);
    EXPECT_EQ(a[2], b[2]);
    EXPECT_EQ(a[0] / qv.vehicle().params().X_udot_kg, b[0] / cl.vehicle().params().X_udot_kg);
  }
}

TEST(Uncertainty, TheEntriesAreTheOneListBoundInOrder) {
  const UncertaintySpec s = parse_uncertainty(
      "parameters:\n"
      "  - {name: added_mass.X_udot_kg, relative: true, uniform: {lo: 0.8, hi: 1.2}}\n"
      "  - {name: z_g, normal: {mean: 0.1, std: 0.01}}\n",
      "u.yaml");
  ASSERT_EQ(s.dimension(), 2u);
  ASSERT_EQ(s.params.size(), 2u);
  ASSERT_EQ(s.binding.size(), 2u);
  EXPECT_EQ(s.params[0].name, "added_mass.X_udot_kg");
  EXPECT_TRUE(s.params[0].relative);
  EXPECT_EQ(s.params[0].dist.kind(), DistKind::kUniform);
  EXPECT_EQ(s.params[0].key, "parameters[0]");
  EXPECT_EQ(s.params[1].name, "z_g");
  EXPECT_FALSE(s.params[1].relative);
  EXPECT_EQ(s.params[1].dist.parameters(), (std::vector<double>{0.1, 0.01}));
  EXPECT_EQ(s.params[1].key, "parameters[1]");
  EXPECT_EQ(s.binding[1].name, "z_g");
  // Entries built in code without a key are named by their parameter in messages.
  const UncertaintySpec c =
      make_uncertainty({{"x_g", Distribution::uniform(-0.01, 0.01), false, ""},
                        {"W", Distribution::uniform(0.5, 1.5), true, ""}},
                       "code");
  EXPECT_EQ(c.params[0].key, "x_g");
  EXPECT_EQ(c.params[1].key, "W");
  try {
    make_uncertainty({{"x_g", Distribution::fixed(0.0), false, "first"},
                      {"x_g", Distribution::fixed(0.01), false, ""}},
                     "code");
    FAIL() << "x_g twice accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "x_g.name");
    EXPECT_NE(e.problem().find("already uncertain in first"), std::string::npos) << e.problem();
  }
  const RunSpec nominal = test::setup("qv-complex-1.yaml");  // W = 0.2
  c.check_nominal(nominal);
  const std::vector<double> u{0.5, 1.0};
  EXPECT_DOUBLE_EQ(c.values(nominal, u)[1], 1.5 * c.binding.values(nominal)[1]);
  EXPECT_NEAR(c.values(nominal, u)[0], 0.0, 1e-15);
}

TEST(Uncertainty, ExampleFilesLoadAndFitTheRopos) {
  const RunSpec nominal = test::setup("qv-complex-1.yaml");
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(test::data("uncertainty"))) {
    const UncertaintySpec s = load_uncertainty(e.path().string());
    EXPECT_FALSE(s.name.empty()) << e.path();
    s.check_nominal(nominal);
    const PointSet p = unit_samples(SampleMethod::kSobol, 16, s.dimension(), 2);
    for (std::size_t i = 0; i < p.rows(); ++i) s.draw(nominal, p.row(i));  // valid runs
    ++files;
  }
  EXPECT_GE(files, 3u);
}

/// The InputError of parsing `text` (a failure when there is none).
InputError error_of(const std::string& text) {
  try {
    parse_uncertainty(text, "bad.yaml");
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "accepted:\n" << text;
  return InputError("", "", "");
}

TEST(Uncertainty, BadFilesNameFileAndKey) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"parameters: []\n", "parameters"},
      {"name: x\n", "parameters"},
      {"colour: red\nparameters:\n  - {name: x_g, fixed: 0}\n", "colour"},
      {"parameters:\n  - {uniform: {lo: 0, hi: 1}}\n", "parameters[0].name"},
      {"parameters:\n  - {name: limits_enforced, uniform: {lo: 0, hi: 1}}\n", "parameters[0].name"},
      {"parameters:\n  - {name: x_g}\n", "parameters[0]"},
      {"parameters:\n  - {name: x_g, fixed: 0, colour: 1}\n", "parameters[0].colour"},
      {"parameters:\n  - {name: x_g, fixed: 0, uniform: {lo: 0, hi: 1}}\n",
       "parameters[0].uniform"},
      {"parameters:\n  - {name: x_g, uniform: {lo: 0}}\n", "parameters[0].uniform.hi"},
      {"parameters:\n  - {name: x_g, uniform: {lo: 0, hi: 1, std: 1}}\n",
       "parameters[0].uniform.std"},
      {"parameters:\n  - {name: x_g, uniform: {lo: 0.1, hi: 0.1}}\n", "parameters[0].uniform.lo"},
      {"parameters:\n  - {name: x_g, normal: {mean: 0, std: 0}}\n", "parameters[0].normal.std"},
      {"parameters:\n  - {name: x_g, normal: {mean: 0, std: -1}}\n", "parameters[0].normal.std"},
      {"parameters:\n  - {name: W, lognormal: {median: 0.1, mu: -2, sigma: 1}}\n",
       "parameters[0].lognormal.mu"},
      {"parameters:\n  - {name: W, lognormal: {median: 0, sigma: 1}}\n",
       "parameters[0].lognormal.median"},
      {"parameters:\n  - {name: W, truncated_normal: {mean: 0.1, std: 0.1, lo: 0.3, hi: 0.2}}\n",
       "parameters[0].truncated_normal.lo"},
      {"parameters:\n  - {name: W, discrete: {values: [0.1, 0.2], weights: [1, 0]}}\n",
       "parameters[0].discrete.weights"},
      {"parameters:\n  - {name: W, discrete: {values: [0.1, 0.2], weights: [1]}}\n",
       "parameters[0].discrete.weights"},
      {"parameters:\n  - {name: W, discrete: {values: [0.1]}}\n", "parameters[0].discrete.values"},
      {"parameters:\n  - {name: W, discrete: {values: [0.1, 0.1]}}\n",
       "parameters[0].discrete.values"},
      {"parameters:\n  - {name: warp_factor, fixed: 1}\n", "parameters[0].name"},
      {"parameters:\n  - {name: K_p_Nms, fixed: 1}\n", "parameters[0].name"},  // roll
      {"parameters:\n  - {name: X_udot_kg, fixed: -1}\n"
       "  - {name: added_mass.X_udot_kg, fixed: -2}\n",
       "parameters[1].name"},
      {"parameters:\n  - {name: x_g, uniform: {lo: -60, hi: 0}}\n", "parameters[0].uniform"},
      {"parameters:\n  - {name: k_x, normal: {mean: 1, std: 0.2}}\n", "parameters[0].normal"},
      {"parameters:\n  - {name: k_x, fixed: 0}\n", "parameters[0].fixed"},
      {"parameters:\n  - {name: W, truncated_normal: {mean: 0.5, std: 0.1, lo: 0, hi: 2}}\n",
       "parameters[0].truncated_normal"},
      {"parameters:\n  - {name: initial_x_m, relative: true, uniform: {lo: 0.9, hi: 1.1}}\n",
       "parameters[0].relative"},
      {"parameters:\n  - {name: x_g, relative: maybe, fixed: 1}\n", "parameters[0].relative"},
  };
  for (const auto& [text, key] : cases) {
    const InputError e = error_of(text);
    EXPECT_EQ(e.file(), "bad.yaml") << text;
    EXPECT_EQ(e.key(), key) << text << e.what();
    EXPECT_FALSE(e.problem().empty()) << text;
  }
  EXPECT_NE(
      error_of("parameters:\n  - {name: x_g, normal: {mean: 0, std: 0}}\n").problem().find("fixed"),
      std::string::npos);  // points to the way to write zero variance
  try {
    load_uncertainty("/nonexistent/u.yaml");
    ADD_FAILURE() << "a missing file was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/u.yaml");
  }
}

TEST(Uncertainty, RelativeRangesAreCheckedAgainstTheNominal) {
  const RunSpec nominal = test::setup("qv-complex-1.yaml");  // W = 0.2, disturbance scale 1
  auto refused = [&](const std::string& text, const std::string& key) {
    const UncertaintySpec s = parse_uncertainty(text, "rel.yaml");  // fine without a nominal
    try {
      s.check_nominal(nominal);
      ADD_FAILURE() << "accepted against the nominal:\n" << text;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "rel.yaml");
      EXPECT_EQ(e.key(), key) << e.what();
    }
  };
  refused("parameters:\n  - {name: W, relative: true, uniform: {lo: 0.5, hi: 5}}\n",
          "parameters[0].uniform");  // 0.2 × 5 = 1 > 0.95
  refused(
      "parameters:\n  - {name: disturbance_scale, relative: true, normal: {mean: 1, std: "
      "0.2}}\n",
      "parameters[0].normal");  // the lower tail goes negative
  refused(
      "parameters:\n  - {name: initial_x_m, fixed: 0}\n"
      "  - {name: damping_linear.X_q_Ns, relative: true, uniform: {lo: 0.5, hi: 1.5}}\n",
      "parameters[1].relative");  // nominal 0
  const UncertaintySpec ok = parse_uncertainty(
      "parameters:\n  - {name: W, relative: true, uniform: {lo: 0.5, hi: 4}}\n", "rel.yaml");
  ok.check_nominal(nominal);
  const std::vector<double> top = {1.0};
  EXPECT_DOUBLE_EQ(ok.values(nominal, top)[0], 0.8);
}

}  // namespace
