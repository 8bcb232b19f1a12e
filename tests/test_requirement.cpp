// Requirements on a run's indices: the one grammar (INDEX<=V, <, >=, >), what each comparison
// means at and beside its value and for NaN, texts that read back to the same requirement,
// refused duplicates and contradictions, the deprecated --threshold spellings, and
// `requirements:` in a scenario file.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/core/requirement.hpp"

namespace {

using namespace auvdx;

/// The message of the InputError `f` throws ("" when it throws none).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Requirement, EachComparisonMeansWhatItSaysAtAndBesideItsValue) {
  const double v = 1.2, below = std::nextafter(v, 0.0), above = std::nextafter(v, 2.0);
  struct Case {
    const char* text;
    bool at_below, at_value, at_above;
  };
  for (const Case& c :
       {Case{"RMS_e_L<=1.2", true, true, false}, Case{"RMS_e_L<1.2", true, false, false},
        Case{"RMS_e_L>=1.2", false, true, true}, Case{"RMS_e_L>1.2", false, false, true}}) {
    const Requirement r = parse_requirement(c.text, "--require", "require");
    EXPECT_EQ(r.index, IndexId::kRmsEL) << c.text;
    EXPECT_EQ(r.value, v) << c.text;
    EXPECT_EQ(r.holds(below), c.at_below) << c.text;
    EXPECT_EQ(r.holds(v), c.at_value) << c.text;
    EXPECT_EQ(r.holds(above), c.at_above) << c.text;
    EXPECT_FALSE(r.holds(std::numeric_limits<double>::quiet_NaN())) << c.text;
    EXPECT_EQ(r.text(), c.text);
  }
}

TEST(Requirement, TextReadsBackToTheSameDoubleAndSpacesAreAllowed) {
  for (const char* t : {"MIAC_tau_q<=0.1", "RMS_e_A > 1e-300", " mean_K >= -3.5 ", "peak_z_e<2"}) {
    const Requirement r = parse_requirement(t, "f.yaml", "requirements");
    EXPECT_EQ(parse_requirement(r.text(), "x", "y"), r) << t;
  }
  const Requirement r = parse_requirement("RMS_e_L <= 0.1", "x", "y");
  EXPECT_EQ(r.text(), "RMS_e_L<=0.1");
  EXPECT_EQ(r.sentence(), "RMS ‖e_L‖ ≤ 0.1 m");
  EXPECT_EQ(r.broken_text(), "RMS_e_L > 0.1");
  const Requirement third = parse_requirement("RMS_e_L<=0.30000000000000004", "x", "y");
  EXPECT_EQ(third.value, 0.1 + 0.2);
  EXPECT_EQ(third.text(), "RMS_e_L<=0.30000000000000004");
}

TEST(Requirement, BadTextNamesTheSourceTheKeyTheGrammarAndTheIndices) {
  const std::string no_op =
      error_of([] { parse_requirement("RMS_e_L=1", "--require", "require"); });
  EXPECT_NE(no_op.find("--require"), std::string::npos) << no_op;
  EXPECT_NE(no_op.find("INDEX<=VALUE"), std::string::npos) << no_op;
  EXPECT_NE(no_op.find("old --threshold spelling"), std::string::npos) << no_op;
  const std::string unknown =
      error_of([] { parse_requirement("RMS_e_X<=1", "s.yaml", "requirements"); });
  EXPECT_NE(unknown.find("s.yaml"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("RMS_e_X"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("MIAE_x_e"), std::string::npos) << "lists the indices: " << unknown;
  EXPECT_NE(unknown.find("peak_psi_e"), std::string::npos) << unknown;
  for (const char* bad : {"RMS_e_L<=", "RMS_e_L<=abc", "RMS_e_L<=1m", "RMS_e_L<=nan",
                          "RMS_e_L<=inf", "<=1", "RMS_e_L<=1<=2", ""}) {
    const std::string m = error_of([&] { parse_requirement(bad, "--require", "require"); });
    EXPECT_NE(m.find("--require"), std::string::npos) << "'" << bad << "' accepted";
  }
}

TEST(Requirement, RepeatsAndContradictionsAreRefusedNamingBoth) {
  Requirements r;
  r.add(parse_requirement("RMS_e_L>=0.5", "x", "y"), "x", "y");
  r.add(parse_requirement("RMS_e_L<=1", "x", "y"), "x", "y");  // a band: both can hold
  r.add(parse_requirement("RMS_e_A<1", "x", "y"), "x", "y");
  EXPECT_EQ(r.all.size(), 3u);
  const std::string rep =
      error_of([&] { r.add(parse_requirement("RMS_e_L<=2", "x", "y"), "--require", "require"); });
  EXPECT_NE(rep.find("RMS_e_L<=1"), std::string::npos) << rep;
  EXPECT_NE(rep.find("RMS_e_L<=2"), std::string::npos) << rep;
  Requirements lo;
  lo.add(parse_requirement("RMS_e_L<=1", "x", "y"), "x", "y");
  EXPECT_NE(error_of([&] {
              lo.add(parse_requirement("RMS_e_L>2", "x", "y"), "x", "y");
            }).find("cannot both hold"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              lo.add(parse_requirement("RMS_e_L>1", "x", "y"), "x", "y");
            }).find("cannot both hold"),
            std::string::npos);
  lo.add(parse_requirement("RMS_e_L>=1", "x", "y"), "x", "y");  // exactly 1 still meets both
  std::vector<double> v(kIndexCount, 0.0);
  EXPECT_FALSE(lo.hold(v));
  v[index_position(IndexId::kRmsEL)] = 1.0;
  EXPECT_TRUE(lo.hold(v));
}

TEST(Requirement, AllMustHoldAndAMissingValueFails) {
  const Requirements r = parse_requirements({"RMS_e_L<=1", "MIAC_tau_q<5"}, "x", "y");
  std::vector<double> v(kIndexCount, 0.0);
  v[index_position(IndexId::kRmsEL)] = 1.0;
  v[index_position(IndexId::kMiacQ)] = 4.9;
  EXPECT_TRUE(r.hold(v));
  v[index_position(IndexId::kMiacQ)] = 5.0;
  EXPECT_FALSE(r.hold(v));
  v[index_position(IndexId::kMiacQ)] = 4.9;
  v[index_position(IndexId::kRmsEL)] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(r.hold(v));
  EXPECT_FALSE(r.hold(std::vector<double>(3, 0.0))) << "indices missing from a short vector";
  EXPECT_TRUE(Requirements{}.hold(std::vector<double>{}));
  EXPECT_EQ(r.text(), "RMS_e_L<=1, MIAC_tau_q<5");
  EXPECT_EQ(r.sentence(), "RMS ‖e_L‖ ≤ 1 m and MIAC τ_q < 5 N·m");
}

TEST(Requirement, DeprecatedThresholdSpellingsSayWhatToWrite) {
  for (const char* old : {"RMS_e_L=1.2", "RMS_e_L<=1.2"}) {
    const DeprecatedThreshold d = parse_deprecated_threshold(old, "--threshold");
    EXPECT_EQ(d.requirement.text(), "RMS_e_L<=1.2") << old;
    EXPECT_EQ(d.message,
              "--threshold is deprecated and goes in the next release; write --require "
              "'RMS_e_L<=1.2'");
  }
  EXPECT_NE(error_of([] {
              parse_deprecated_threshold("RMS_e_L>=1", "--threshold");
            }).find("--require with any comparison"),
            std::string::npos);
  EXPECT_NE(
      error_of([] { parse_deprecated_threshold("RMS_e_Q=1", "--threshold"); }).find("RMS_e_Q"),
      std::string::npos);
}

TEST(Requirement, ScenarioFilesListTheirRequirements) {
  const std::string base =
      "name: t\nduration_s: 10\ntrajectory:\n  kind: linear\n  start_m: [0, 0, 0]\n"
      "  velocity_m_s: [1, 0, 0]\n";
  const ScenarioFile none = parse_scenario(base, "t.yaml", ".");
  EXPECT_TRUE(none.requirements.empty());
  const ScenarioFile two =
      parse_scenario(base + "requirements: ['RMS_e_L<=1', 'RMS_e_A < 0.2']\n", "t.yaml", ".");
  EXPECT_EQ(two.requirements.text(), "RMS_e_L<=1, RMS_e_A<0.2");
  const std::string bad =
      error_of([&] { parse_scenario(base + "requirements: ['RMS_e_L=1']\n", "t.yaml", "."); });
  EXPECT_NE(bad.find("t.yaml"), std::string::npos) << bad;
  EXPECT_NE(bad.find("requirements"), std::string::npos) << bad;
  const std::string not_list =
      error_of([&] { parse_scenario(base + "requirements: 'RMS_e_L<=1'\n", "t.yaml", "."); });
  EXPECT_NE(not_list.find("list of strings"), std::string::npos) << not_list;
  const std::string nested =
      error_of([&] { parse_scenario(base + "requirements: [[1]]\n", "t.yaml", "."); });
  EXPECT_NE(nested.find("element 0"), std::string::npos) << nested;
}

}  // namespace
