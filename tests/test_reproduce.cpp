// `auvdx reproduce`: the linear Table 2 cases against the paper's steady-state indices, the
// paper's main QV-vs-CL claim, complete CSV and HTML outputs, the verdict logic on hand-made
// inputs, the paper-table loader's errors, thread-count independence. The command without
// gnuplot: test_reproduce_cli.cpp; the run result codec: test_run_result_codec.cpp.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/studies/gnuplot.hpp"
#include "auvdx/studies/html.hpp"
#include "auvdx/studies/output_set.hpp"
#include "auvdx/studies/reproduce.hpp"
#include "reproduce_test_support.hpp"
#include "table2_rows.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using namespace auvdx::studies;
using reproduce_test::fresh_dir;
using reproduce_test::html_refs;

using auvdx::test::files_of;
using auvdx::test::read_all;

/// The ten real runs, done once for the suite.
const Reproduction& all_cases() {
  static const Reproduction r = [] {
    ReproduceOptions o;
    o.data_dir = AUVDX_DATA_DIR;
    o.exec.show_progress = false;
    return run_reproduction(o);
  }();
  return r;
}

const CaseResult& find_case(const Reproduction& r, const std::string& id) {
  for (const CaseResult& c : r.cases) {
    if (c.id == id) return c;
  }
  throw std::runtime_error("no case " + id);
}

double rel_err(double a, double b) {
  return std::abs(a - b) / std::abs(b);
}

TEST(Reproduce, TableTwoListsItsRowsInThePaperOrderWithTheirUnits) {
  const std::vector<std::string>& rows = auvdx::test::kTableTwoRows;
  EXPECT_EQ(table2_index_names(), rows);
  EXPECT_EQ(table2_index_label("MIAE_y_e"), "MIAE y_e [m]");
  EXPECT_EQ(table2_index_label("std_theta_e"), "std θ_e [rad]");
  EXPECT_EQ(table2_index_label("mean_psi_e"), "mean ψ_e [rad]");
  EXPECT_EQ(table2_index_label("MIAC_tau_u"), "MIAC τ_u [N]");
  EXPECT_EQ(table2_index_label("MIAC_tau_r"), "MIAC τ_r [N·m]");
  EXPECT_EQ(table2_index_label("RMS_e_L"), "RMS ‖e_L‖ [m]");
  EXPECT_EQ(table2_index_label("RMS_e_A"), "RMS ‖e_A‖ [rad]");
  EXPECT_EQ(table2_index_label("mean_K"), "mean K [J]");
  EXPECT_EQ(table2_index_label("no_such"), "no_such");
}

// --- Real cases ---------------------------------------------------------------------------

TEST(Reproduce, LinearCasesMatchThePaperOnSteadyStateIndices) {
  const Reproduction& r = all_cases();
  for (const char* id : {"qv-linear", "cl-linear"}) {
    const CaseResult& c = find_case(r, id);
    const PaperCase& p = *r.paper.find(id);
    ASSERT_FALSE(c.limits_on.diverged) << id;
    // Surge force and kinetic energy are set by the steady-state drag at u_d = |ṗ_d|.
    EXPECT_LT(rel_err(c.limits_on.indices.at("MIAC_tau_u"), p.values.at("MIAC_tau_u")), 0.10) << id;
    EXPECT_LT(rel_err(c.limits_on.indices.at("mean_K"), p.values.at("mean_K")), 0.10) << id;
    EXPECT_LT(rel_err(c.limits_on.indices.at("MIAC_tau_r"), p.values.at("MIAC_tau_r")), 0.20) << id;
  }
}

TEST(Reproduce, QvCrossTrackErrorIsBelowClOnTheLinearTrajectory) {
  const Reproduction& r = all_cases();
  const double qv = find_case(r, "qv-linear").limits_on.indices.at("MIAE_y_e");
  const double cl = find_case(r, "cl-linear").limits_on.indices.at("MIAE_y_e");
  EXPECT_LT(qv, cl);
  // The computed claim agrees with the raw numbers.
  bool found = false;
  for (const Claim& c : r.claims) {
    if (c.qv_id == "qv-linear" && c.index == "MIAE_y_e" && c.limits == "on") {
      found = true;
      EXPECT_TRUE(c.holds);
      EXPECT_TRUE(c.holds_in_paper);
      EXPECT_DOUBLE_EQ(c.qv, qv);
      EXPECT_DOUBLE_EQ(c.cl, cl);
    }
  }
  EXPECT_TRUE(found);
}

TEST(Reproduce, ComplexCasesLoseTheTrajectoryOnlyWithLimitsOn) {
  // The known finding (core/MODEL.md, "Known finding kept visible"): with τ_r limited to 350 N·m
  // the complex runs lose the trajectory; with limits off they track.
  const Reproduction& r = all_cases();
  for (const CaseVerdict& v : r.verdicts) {
    const bool complex = v.id.find("complex") != std::string::npos;
    EXPECT_EQ(v.lost_with_limits, complex) << v.id << ": " << v.text;
    if (complex) {
      ASSERT_TRUE(v.lost_at_s.has_value()) << v.id;
      EXPECT_GT(*v.lost_at_s, 0.0);
      EXPECT_LT(*v.lost_at_s, 300.0);
      EXPECT_GT(v.saturated_on_s[2], 100.0) << v.id;  // τ_r pinned at its limit
    }
  }
}

TEST(Reproduce, CsvHasEveryIndexForEveryCaseAndBothLimitSettings) {
  const fs::path out = fresh_dir("csv");
  Reproduction r = all_cases();
  write_reproduction(r, out.string(), false, 1);
  std::ifstream in(out / "table2.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "case,limits,index,paper,auvdx,ratio");
  std::set<std::string> seen;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string c, lim, idx, paper, auvdx, ratio;
    std::getline(ss, c, ',');
    std::getline(ss, lim, ',');
    std::getline(ss, idx, ',');
    std::getline(ss, paper, ',');
    std::getline(ss, auvdx, ',');
    std::getline(ss, ratio, ',');
    ASSERT_TRUE(seen.insert(c + "/" + lim + "/" + idx).second) << "duplicate row " << line;
    // The paper column is the transcribed Table 2; ratio = auvdx / paper.
    const PaperCase* p = r.paper.find(c);
    ASSERT_NE(p, nullptr) << line;
    EXPECT_NEAR(std::stod(paper), p->values.at(idx), 1e-9) << line;
    EXPECT_NEAR(std::stod(ratio), std::stod(auvdx) / std::stod(paper), 1e-6) << line;
  }
  std::size_t expected = 0;
  for (const PaperCase& p : r.paper.cases) {
    for (const char* lim : {"on", "off"}) {
      for (const std::string& k : table2_index_names()) {
        ++expected;
        EXPECT_TRUE(seen.count(p.id + "/" + lim + "/" + k)) << p.id << " " << lim << " " << k;
      }
    }
  }
  EXPECT_EQ(r.paper.cases.size(), 5u);
  EXPECT_EQ(table2_index_names().size(), 21u);
  EXPECT_EQ(seen.size(), expected);
  // The markdown names every index.
  const std::string md = read_all(out / "table2.md");
  for (const std::string& k : table2_index_names())
    EXPECT_NE(md.find(table2_index_label(k)), std::string::npos) << k;
  fs::remove_all(out);
}

TEST(Reproduce, HtmlReferencesEveryRenderedFigureByNameAndOnlyThose) {
  ASSERT_TRUE(gnuplot_available()) << "gnuplot is required (CI installs gnuplot-nox)";
  const fs::path out = fresh_dir("html");
  Reproduction r = all_cases();
  write_reproduction(r, out.string(), true, 0);
  const std::string html = read_all(out / "report.html");
  const auto refs = html_refs(html);
  const std::set<std::string> ref_set(refs.begin(), refs.end());
  for (const std::string& ref : refs) EXPECT_TRUE(fs::exists(out / ref)) << ref;
  EXPECT_TRUE(r.figures_note.empty()) << r.figures_note;
  // Each figure of each case, by its key, is rendered (SVG and PNG) and shown.
  for (const CaseResult& c : r.cases) {
    for (const std::string& k : run_figure_keys()) {
      const std::string stem = "figures/" + c.id + "/" + c.id + "_" + k;
      EXPECT_TRUE(ref_set.count(stem + ".png")) << stem;
      EXPECT_TRUE(fs::exists(out / (stem + ".svg"))) << stem;
    }
  }
  // The output set lists exactly the files in the directory (no scratch .dat or scripts).
  const std::vector<std::string> listed = manifest_files(out.string());
  std::set<std::string> on_disk;
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    const std::string rel = fs::relative(e.path(), out).string();
    if (e.is_regular_file() && rel != "manifest.json" && rel != ".auvdx.lock") on_disk.insert(rel);
  }
  EXPECT_EQ(std::set<std::string>(listed.begin(), listed.end()), on_disk);
  // A figure that was not rendered is not referenced: drop one and re-render the HTML.
  const std::string id = r.figures.begin()->first;
  const FigureFile gone = r.figures.begin()->second.front();
  r.figures.begin()->second.erase(r.figures.begin()->second.begin());
  const std::string html2 = report_html(r, "figures");
  EXPECT_EQ(html2.find(gone.stem + ".png"), std::string::npos);
  EXPECT_EQ(html_refs(html2).size(), refs.size() - 1);
  // Verdicts are in the page.
  for (const CaseVerdict& v : r.verdicts)
    EXPECT_NE(html.find(html_escape(v.text)), std::string::npos);
  fs::remove_all(out);
}

TEST(Reproduce, ReportAndMarkdownStateTheLimitsOfTheRunsNotTheRoposDefaults) {
  ReproduceOptions o;
  o.data_dir = AUVDX_DATA_DIR;
  o.exec.show_progress = false;
  o.keep_series = false;
  o.case_ids = {"qv-linear"};
  o.reading.limits = std::array<double, 3>{1500.0, 1800.0, 400.0};
  const Reproduction r = run_reproduction(o);
  ASSERT_EQ(r.cases.size(), 1u);
  EXPECT_EQ(r.cases[0].limits, (std::array<double, 3>{1500.0, 1800.0, 400.0}));
  const std::string html = report_html(r, "figures");
  const std::string md = table2_markdown(r);
  for (const std::string* text : {&html, &md}) {
    EXPECT_NE(text->find("|τ_u| ≤ 1500 N, |τ_q| ≤ 1800 N·m, |τ_r| ≤ 400 N·m"), std::string::npos)
        << *text;
    EXPECT_EQ(text->find("≤ 1400"), std::string::npos);
    EXPECT_EQ(text->find("≤ 1768"), std::string::npos);
  }
}

TEST(Reproduce, SameNumbersForOneAndTwoThreads) {
  ReproduceOptions o;
  o.data_dir = AUVDX_DATA_DIR;
  o.exec.show_progress = false;
  o.keep_series = false;
  o.case_ids = {"cl-linear", "qv-complex-2"};
  o.exec.jobs = 1;
  const Reproduction a = run_reproduction(o);
  o.exec.jobs = 2;
  const Reproduction b = run_reproduction(o);
  ASSERT_EQ(a.cases.size(), 2u);
  EXPECT_EQ(a.cases[0].id, "cl-linear");  // the order asked for, not completion order
  EXPECT_EQ(table2_csv(a.rows), table2_csv(b.rows));
}

TEST(Reproduce, ReadingSwitchesReachTheRuns) {
  ReproduceOptions o;
  o.data_dir = AUVDX_DATA_DIR;
  o.exec.show_progress = false;
  o.keep_series = false;
  o.case_ids = {"qv-complex-1"};
  // Limits too large to bind: the limits-on run is the limits-off run, sample for sample.
  o.reading.limits = std::array<double, 3>{1e8, 1e8, 1e8};
  const Reproduction wide = run_reproduction(o);
  const CaseResult& c = wide.cases.at(0);
  for (const std::string& k : table2_index_names())
    EXPECT_DOUBLE_EQ(c.limits_on.indices.at(k), c.limits_off.indices.at(k)) << k;
  EXPECT_FALSE(wide.verdicts.at(0).lost_with_limits);
  EXPECT_NE(table2_markdown(wide).find("actuator limits"), std::string::npos);
  // W = 0: exact nominal model, no robust bounds; the numbers differ from W = 0.2.
  o.reading = {};
  o.reading.nominal_error_W = 0.0;
  const Reproduction w0 = run_reproduction(o);
  o.reading = {};
  const Reproduction base = run_reproduction(o);
  EXPECT_TRUE(base.reading.empty());
  EXPECT_NE(w0.reading.find("W = 0"), std::string::npos) << w0.reading;
  EXPECT_NE(w0.cases[0].limits_off.indices.at("MIAC_tau_r"),
            base.cases[0].limits_off.indices.at("MIAC_tau_r"));
  // Bounds W_b = W reproduce the default run exactly (same fields as make_nominal fills);
  // W_b = 0 removes the robust term's model part and changes the numbers.
  o.reading = {};
  o.reading.bound_W = 0.2;
  const Reproduction same = run_reproduction(o);
  EXPECT_EQ(table2_csv(same.rows), table2_csv(base.rows));
  o.reading.bound_W = 0.0;
  const Reproduction no_bound = run_reproduction(o);
  EXPECT_NE(no_bound.cases[0].limits_on.indices.at("MIAC_tau_r"),
            base.cases[0].limits_on.indices.at("MIAC_tau_r"));
  EXPECT_NE(no_bound.reading.find("robust-term bounds"), std::string::npos);
  // Invalid switches name the option.
  o.reading = {};
  o.reading.nominal_sign = 0.5;
  try {
    run_reproduction(o);
    FAIL() << "expected InputError";
  } catch (const auvdx::InputError& e) {
    EXPECT_EQ(e.file(), "--nominal-sign");
    EXPECT_EQ(e.key(), "nominal-sign");
    EXPECT_NE(e.problem().find("0.5"), std::string::npos) << e.problem();
  }
}

TEST(Reproduce, UnknownCaseIdIsAnInputErrorNamingTheAllowedIds) {
  ReproduceOptions o;
  o.data_dir = AUVDX_DATA_DIR;
  o.exec.show_progress = false;
  o.case_ids = {"qv-linear", "qv-helix"};
  try {
    run_reproduction(o);
    FAIL() << "expected InputError";
  } catch (const auvdx::InputError& e) {
    EXPECT_EQ(e.file(), "--cases");
    EXPECT_EQ(e.key(), "cases");
    EXPECT_NE(e.problem().find("qv-helix"), std::string::npos);
    EXPECT_NE(e.problem().find("cl-complex-1"), std::string::npos);
  }
}

// --- Verdict logic on hand-made inputs ----------------------------------------------------

PaperCase unit_paper() {
  PaperCase p;
  p.id = "hand";
  p.label = "hand-made";
  for (const std::string& k : table2_index_names()) p.values[k] = 1.0;
  return p;
}

RunSummary summary_all(double v, double rms_e_L) {
  RunSummary s;
  for (const std::string& k : table2_index_names()) s.indices[k] = v;
  s.indices["RMS_e_L"] = rms_e_L;
  s.indices["saturated_s_tau_u"] = 1.5;
  s.indices["saturated_s_tau_q"] = 0.0;
  s.indices["saturated_s_tau_r"] = 2.0;
  s.end_time_s = 100;
  return s;
}

CaseResult hand_case(const RunSummary& on, const RunSummary& off) {
  CaseResult c;
  c.id = "hand";
  c.label = "hand-made";
  c.limits_on = on;
  c.limits_off = off;
  return c;
}

TEST(ReproduceVerdict, CaseWithinToleranceIsReportedAsSuch) {
  // Every index 20 % above the paper (inside 25 %), RMS ‖e_L‖ equal on and off.
  const CaseVerdict v =
      case_verdict(unit_paper(), hand_case(summary_all(1.2, 1.2), summary_all(1.2, 1.2)));
  EXPECT_TRUE(v.within_tolerance);
  EXPECT_TRUE(v.deviations_on.empty());
  EXPECT_FALSE(v.lost_with_limits);
  EXPECT_EQ(v.status_on, "ok");
  EXPECT_DOUBLE_EQ(v.saturated_on_s[0], 1.5);
  EXPECT_DOUBLE_EQ(v.saturated_on_s[2], 2.0);
  EXPECT_NE(v.text.find("21 of 21"), std::string::npos) << v.text;
}

TEST(ReproduceVerdict, CaseOutsideToleranceListsExactlyTheDifferingIndices) {
  RunSummary on = summary_all(1.0, 1.0);
  on.indices["MIAE_y_e"] = 1.30;    // +30 %: differs
  on.indices["mean_theta_e"] = -1;  // sign flipped: differs
  on.indices["MIAC_tau_r"] = 0.76;  // −24 %: within
  on.indices["std_z_e"] = 1.25;     // exactly +25 %: within (strict >)
  const CaseVerdict v = case_verdict(unit_paper(), hand_case(on, summary_all(1.0, 1.0)));
  EXPECT_FALSE(v.within_tolerance);
  ASSERT_EQ(v.deviations_on.size(), 2u);
  EXPECT_EQ(v.deviations_on[0].index, "MIAE_y_e");
  EXPECT_NEAR(v.deviations_on[0].ratio, 1.30, 1e-12);
  EXPECT_EQ(v.deviations_on[1].index, "mean_theta_e");
  EXPECT_NEAR(v.deviations_on[1].ratio, -1.0, 1e-12);
  EXPECT_TRUE(v.deviations_off.empty());
  EXPECT_FALSE(v.lost_with_limits);
  EXPECT_NE(v.text.find("19 of 21"), std::string::npos) << v.text;
}

TEST(ReproduceVerdict, DivergedRunLosesTheTrajectoryAtItsDivergenceTime) {
  RunSummary on = summary_all(1.0, 1.0);
  on.diverged = true;
  on.diverged_at_s = 42.5;
  on.reason = "position error beyond 100 m";
  const CaseVerdict v = case_verdict(unit_paper(), hand_case(on, summary_all(1.0, 1.0)));
  EXPECT_TRUE(v.lost_with_limits);
  ASSERT_TRUE(v.lost_at_s.has_value());
  EXPECT_DOUBLE_EQ(*v.lost_at_s, 42.5);
  EXPECT_NE(v.status_on.find("diverged at 42.50 s"), std::string::npos) << v.status_on;
  EXPECT_FALSE(v.within_tolerance);  // a diverged run never agrees, whatever its indices
}

TEST(ReproduceVerdict, RmsRuleAndLossTimeFromTheErrorSeries) {
  // Off: peak ‖e_L‖ = 6 m. On: crosses 2 × 6 = 12 m first at t = 30 s.
  RunSummary off = summary_all(1.0, 1.0);
  off.t_s = {0, 10, 20, 30, 40};
  off.e_L_m = {6, 3, 1, 0.5, 0.5};
  RunSummary on = summary_all(1.0, 3.5);
  on.t_s = {0, 10, 20, 30, 40};
  on.e_L_m = {6, 8, 11.9, 12.5, 40};
  const CaseVerdict lost = case_verdict(unit_paper(), hand_case(on, off));
  EXPECT_TRUE(lost.lost_with_limits);
  ASSERT_TRUE(lost.lost_at_s.has_value());
  EXPECT_DOUBLE_EQ(*lost.lost_at_s, 30.0);
  // RMS ratio 2.9 ≤ 3: kept.
  on.indices["RMS_e_L"] = 2.9;
  const CaseVerdict kept = case_verdict(unit_paper(), hand_case(on, off));
  EXPECT_FALSE(kept.lost_with_limits);
  EXPECT_FALSE(kept.lost_at_s.has_value());
}

TEST(ReproduceVerdict, DiffersUsesTheRelativeBandAroundThePaper) {
  EXPECT_FALSE(differs(-0.3411, -0.30, 0.25));
  EXPECT_TRUE(differs(-0.3411, 0.30, 0.25));  // opposite sign
  EXPECT_TRUE(differs(0.0, 1e-9, 0.25));
  EXPECT_FALSE(differs(0.0, 0.0, 0.25));
  EXPECT_TRUE(differs(1.0, std::nan(""), 0.25));
}

TEST(ReproduceVerdict, ClaimsComeFromTheNumbers) {
  PaperTable t;
  t.file = "hand";
  for (const char* id : {"qv-linear", "cl-linear"}) {
    PaperCase p = unit_paper();
    p.id = id;
    p.values["MIAE_y_e"] = std::string(id) == "qv-linear" ? 0.14 : 0.61;
    p.values["MIAE_z_e"] = std::string(id) == "qv-linear" ? 0.10 : 0.47;
    t.cases.push_back(p);
  }
  RunSummary q = summary_all(1.0, 1.0), c = summary_all(1.0, 1.0);
  q.indices["MIAE_y_e"] = 0.1;
  c.indices["MIAE_y_e"] = 0.6;
  q.indices["MIAE_z_e"] = 0.2;  // QV worse in z_e: the claim fails
  c.indices["MIAE_z_e"] = 0.15;
  CaseResult cq = hand_case(q, q), cc = hand_case(c, c);
  cq.id = "qv-linear";
  cc.id = "cl-linear";
  const auto claims = paper_claims(t, {cq, cc});
  ASSERT_EQ(claims.size(), 4u);  // y_e, z_e × on, off; the complex pair is absent
  for (const Claim& cl : claims) {
    EXPECT_TRUE(cl.holds_in_paper);
    EXPECT_EQ(cl.holds, cl.index == "MIAE_y_e") << cl.text;
  }
}

// --- Paper table loader -------------------------------------------------------------------

std::string table_yaml(const std::string& values) {
  return "source: test\ncases:\n  - id: a\n    label: A\n    scenario: s.yaml\n    values: {" +
         values + "}\n";
}

std::string full_values(const std::string& skip = "") {
  std::string v;
  for (const std::string& k : table2_index_names()) {
    if (k == skip) continue;
    v += (v.empty() ? "" : ", ") + k + ": 1.5";
  }
  return v;
}

TEST(ReproducePaperTable, LoadsTheBundledTable) {
  const PaperTable t = load_paper_table(std::string(AUVDX_DATA_DIR) + "/paper/table2.yaml");
  ASSERT_EQ(t.cases.size(), 5u);
  EXPECT_DOUBLE_EQ(t.find("qv-complex-1")->values.at("MIAC_tau_q"), 1568.8);
  EXPECT_DOUBLE_EQ(t.find("cl-linear")->values.at("mean_y_e"), 0.6108);
  for (const PaperCase& c : t.cases) EXPECT_TRUE(fs::exists(c.scenario_file)) << c.scenario_file;
}

TEST(ReproducePaperTable, RejectsMissingUnknownAndDuplicateEntries) {
  const PaperTable ok = parse_paper_table(table_yaml(full_values()), "t.yaml", "/base");
  EXPECT_EQ(ok.cases[0].scenario_file, "/base/s.yaml");
  auto key_of = [](const std::string& text) {
    try {
      parse_paper_table(text, "t.yaml", "/base");
    } catch (const auvdx::InputError& e) {
      EXPECT_EQ(e.file(), "t.yaml");
      return e.key();
    }
    return std::string("no error");
  };
  EXPECT_EQ(key_of(table_yaml(full_values("RMS_e_A"))), "cases[0].values.RMS_e_A");
  EXPECT_EQ(key_of(table_yaml(full_values() + ", MIAE_w_e: 1")), "cases[0].values.MIAE_w_e");
  EXPECT_EQ(key_of(table_yaml(full_values("mean_K") + ", mean_K: fast")), "cases[0].values.mean_K");
  const std::string one = table_yaml(full_values());
  const std::string twice = one + one.substr(one.find("  - id"));
  EXPECT_EQ(key_of(twice), "cases[1].id");
}

TEST(ReproducePaperTable, HostileInputOnlyEverThrowsInputErrorNamingTheFile) {
  const std::string ok = table_yaml(full_values());
  const std::vector<std::string> hostile{
      "",
      "[1, 2]",
      "source: x\ncases: 5\n",
      "source: x\ncases: []\n",
      "source: x\ncases: [7]\n",
      "[a, b]: 1\ncases: []\n",
      "source: {a: 1}\ncases: []\n",
      ok + "source: twice\n",
      "source: test\ncases:\n  - id: a\n    id: b\n",
      "source: test\ncases:\n  - {id: [x], scenario: s.yaml, values: {}}\n",
      "source: test\ncases:\n  - {id: 'a/b', scenario: s.yaml, values: {" + full_values() + "}}\n",
      "source: test\ncases:\n  - {id: '..', scenario: s.yaml, values: {" + full_values() + "}}\n",
      "source: \"\xff\xfe\"\ncases: []\n",
      "source: test\ncases:\n  - {id: a, label: \"\xc3\x28\", scenario: s.yaml, values: {" +
          full_values() + "}}\n",
      "source: test\ncases:\n  - {id: a, scenario: s.yaml, values: {" + full_values() +
          ", [k]: 1}}\n",
      "source: test\ncases:\n  - {id: a, scenario: s.yaml, values: {" + full_values("mean_K") +
          ", mean_K: .nan}}\n",
      std::string(200, '[') + std::string(200, ']'),
      "a: &x [*x]\n",
      "\t\x01\x02: :\n",
  };
  for (const std::string& text : hostile) {
    try {
      parse_paper_table(text, "hostile.yaml");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const auvdx::InputError& e) {
      EXPECT_EQ(e.file(), "hostile.yaml") << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not an InputError: " << e.what() << " for: " << text;
    }
  }
  EXPECT_NO_THROW(parse_paper_table(ok, "ok.yaml"));
  EXPECT_EQ(parse_paper_table(ok, "ok.yaml").cases[0].scenario_file, "s.yaml");
}

}  // namespace
