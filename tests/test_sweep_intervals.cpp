// The envelope stated as intervals along x_g: every interval end the sweep reports agrees,
// to its stated tolerance, with a bisection done here independently by single runs of
// `auvdx simulate --xg … --zg …`; the nominal CG's margin is its distance to the nearer end;
// and the answer is stated in sentences with units.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run_support.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using namespace auvdx::test;
using nlohmann::json;

const double kLimit = 4.2;  // RMS_e_L<=4.2: between the values of this small grid

/// Whether one run at (x_g, z_g) meets RMS_e_L<=kLimit: ok and the index at most the limit.
bool passes(double xg, double zg, const std::string& dir) {
  std::ostringstream x, z;
  x.precision(17);
  z.precision(17);
  x << xg;
  z << zg;
  fs::remove_all(dir);
  const CliResult r = run_auvdx({"simulate", "--scenario", data("scenarios/qv-linear.yaml"), "--xg",
                                 x.str(), "--zg", z.str(), "--set", "duration_s=8", "--out", dir});
  EXPECT_EQ(r.code, 0) << r.out;
  const json s = json::parse(read_all(dir + "/summary.json"));
  return s["status"] == "ok" && s["indices"]["RMS_e_L"].get<double>() <= kLimit;
}

TEST(SweepIntervals, EndsAgreeWithAnIndependentBisectionBySimulate) {
  const std::string d = fresh_path("intervals");
  const std::string tol = "0.01";
  const CliResult r =
      run_auvdx({"sweep", "--scenario", data("scenarios/qv-linear.yaml"), "--xg", "-0.2:0.2:3",
                 "--zg", "0:0.3:2", "--set", "duration_s=8", "--controllers", "qv", "--require",
                 "RMS_e_L<=4.2", "--boundary-tol", tol, "--jobs", "2", "--out", d});
  ASSERT_EQ(r.code, 0) << r.out;
  const auto rows = csv_rows(d + "/envelope-intervals.csv");
  ASSERT_EQ(rows[0], (std::vector<std::string>{"controller", "z_g", "x_g_lo", "x_g_lo_end",
                                               "x_g_lo_uncertainty", "x_g_hi", "x_g_hi_end",
                                               "x_g_hi_uncertainty"}));
  ASSERT_GE(rows.size(), 2u);
  const std::vector<double> xs{-0.2, 0.0, 0.2};
  std::size_t bisected = 0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const double z = std::stod(rows[k][1]);
    for (const int end : {0, 1}) {
      const double x = std::stod(rows[k][2 + 3 * end]);
      const std::string kind = rows[k][3 + 3 * end];
      const double unc = std::stod(rows[k][4 + 3 * end]);
      const std::string where = "z_g " + rows[k][1] + (end ? " hi" : " lo");
      EXPECT_TRUE(passes(x, z, d + "-sim")) << where << ": the reported end must meet them";
      if (kind == "grid-edge") {
        EXPECT_EQ(x, end ? xs.back() : xs.front()) << where;
        EXPECT_EQ(unc, 0.0) << where;
        continue;
      }
      ASSERT_EQ(kind, "bisected") << where;
      ++bisected;
      EXPECT_LE(unc, std::stod(tol)) << where;
      EXPECT_GT(unc, 0.0) << where;
      // The independent bisection: from the grid's passing point next to this end and the
      // failing one beyond it, halve until the bracket is no wider than the tolerance.
      double pass = x, fail = 0;
      for (std::size_t i = 0; i < xs.size(); ++i) {
        if (xs[i] > x - 1e-12 && end == 0) {
          pass = xs[i];
          fail = xs[i - 1];
          break;
        }
        if (xs[xs.size() - 1 - i] < x + 1e-12 && end == 1) {
          pass = xs[xs.size() - 1 - i];
          fail = xs[xs.size() - i];
          break;
        }
      }
      EXPECT_FALSE(passes(fail, z, d + "-sim")) << where << ": the grid point beyond fails";
      while (std::abs(pass - fail) > std::stod(tol)) {
        const double mid = 0.5 * (pass + fail);
        (passes(mid, z, d + "-sim") ? pass : fail) = mid;
      }
      EXPECT_LE(std::abs(x - pass), std::stod(tol)) << where << ": " << x << " vs " << pass;
      EXPECT_FALSE(passes(end ? x + unc : x - unc, z, d + "-sim"))
          << where << ": the bracket's outer side fails";
    }
  }
  EXPECT_GE(bisected, 2u) << "the grid must have ends to bisect";
  // The nominal CG of qv-linear (x_g = 0.05 m, z_g = 0.1 m) on the nearest line z_g = 0.
  const json sum = json::parse(read_all(d + "/summary.json"));
  const json& n = sum["envelope_intervals"]["nominal"]["qv"];
  EXPECT_EQ(n["line_z_g_m"].get<double>(), 0.0);
  const double lo = n["interval_m"][0].get<double>(), hi = n["interval_m"][1].get<double>();
  const double margin = n["margin_m"].get<double>();
  if (n["inside"].get<bool>())
    EXPECT_DOUBLE_EQ(margin, std::min(0.05 - lo, hi - 0.05));
  else
    EXPECT_DOUBLE_EQ(margin, -(0.05 < lo ? lo - 0.05 : 0.05 - hi));
  ASSERT_EQ(sum["answer"].size(), 1u);
  const std::string answer = sum["answer"][0];
  EXPECT_EQ(answer.rfind("QV meets RMS ‖e_L‖ ≤ 4.2 m for x_g from ", 0), 0u) << answer;
  EXPECT_NE(answer.find(" m at z_g = 0 m"), std::string::npos) << answer;
  EXPECT_NE(answer.find("nominal CG (x_g = 0.05 m, z_g = 0.1 m)"), std::string::npos) << answer;
  EXPECT_NE(r.out.find(answer), std::string::npos) << "printed: " << r.out;
  // The report states the same answer at its top, before its own summary.
  const CliResult rep = run_auvdx({"report", d});
  ASSERT_EQ(rep.code, 0) << rep.out;
  EXPECT_NE(rep.out.find(answer), std::string::npos) << rep.out;
  const std::string html = read_all(d + "/report.html");
  const std::size_t top = html.find("<h2>Answer</h2>"), rest = html.find("<h2>Summary</h2>");
  ASSERT_NE(top, std::string::npos) << html;
  EXPECT_LT(top, rest);
  const std::size_t at = html.find("QV meets RMS ‖e_L‖ ≤ 4.2 m for x_g from ", top);
  EXPECT_TRUE(at != std::string::npos && at < rest) << html.substr(top, 800);
  fs::remove_all(d);
  fs::remove_all(d + "-sim");
}

// Numbers that mislead come with a warning: a run that ends ok with an input beyond its limit
// for more than half of it (counted again here from sweep.csv), and a grid where no point
// could run (with the reason).
TEST(SweepIntervals, SaturatedRunsAndAnInfeasibleGridAreWarnedOf) {
  const std::string d = fresh_path("saturated");
  const CliResult r =
      run_auvdx({"sweep", "--scenario", data("scenarios/qv-complex-1.yaml"), "--xg", "-0.3:0.3:3",
                 "--zg", "0:0.4:2", "--set", "duration_s=60", "--controllers", "qv", "--out", d});
  ASSERT_EQ(r.code, 0) << r.out;
  const auto rows = csv_rows(d + "/sweep.csv");
  std::size_t col[3], st = 0;
  for (std::size_t k = 0; k < rows[0].size(); ++k) {
    if (rows[0][k] == "status") st = k;
    for (int c = 0; c < 3; ++c)
      if (rows[0][k] == std::string("saturated_s_tau_") + "uqr"[c]) col[c] = k;
  }
  std::size_t ok = 0, saturated = 0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    if (rows[k][st] != "ok") continue;
    ++ok;
    bool any = false;
    for (int c = 0; c < 3; ++c) any |= std::stod(rows[k][col[c]]) > 30.0;
    saturated += any;
  }
  ASSERT_GT(saturated, 0u) << "the limits-on complex case saturates";
  const std::string w = std::to_string(saturated) + " of the " + std::to_string(ok) +
                        " qv runs that ended ok had an input beyond its limit for more than half "
                        "the run";
  EXPECT_NE(r.out.find("warning: " + w), std::string::npos) << r.out;
  const json sum = json::parse(read_all(d + "/summary.json"));
  ASSERT_EQ(sum["warnings"].size(), 1u);
  EXPECT_EQ(sum["warnings"][0].get<std::string>().rfind(w, 0), 0u) << sum["warnings"];
  // One run: the status line says it.
  const CliResult one = run_auvdx({"simulate", "--scenario", data("scenarios/qv-complex-1.yaml"),
                                   "--set", "duration_s=60", "--out", d + "-sim"});
  ASSERT_EQ(one.code, 0) << one.out;
  EXPECT_NE(one.out.find("status: ok (1201 samples); warning: "), std::string::npos) << one.out;
  EXPECT_NE(one.out.find("beyond its limit for "), std::string::npos) << one.out;
  // A grid of CG points outside the REMUS hull: no point could run, and why.
  const CliResult none =
      run_auvdx({"sweep", "--scenario", data("scenarios/remus-complex.yaml"), "--xg", "0", "--zg",
                 "0.2", "--controllers", "qv", "--out", d + "-hull"});
  ASSERT_EQ(none.code, 0) << none.out;
  EXPECT_NE(none.out.find("warning: no qv point could run: every one is infeasible (the first: "
                          "centre_of_gravity.z_g_m: z_g = 0.2 m lies outside the hull"),
            std::string::npos)
      << none.out;
  for (const char* x : {"", "-sim", "-hull"}) fs::remove_all(d + x);
}

TEST(SweepIntervals, BoundaryToleranceMustBePositive) {
  for (const char* bad : {"0", "-1", "nan"}) {
    const CliResult r =
        run_auvdx({"sweep", "--scenario", data("scenarios/qv-linear.yaml"), "--xg", "-0.2:0.2:3",
                   "--zg", "0", "--boundary-tol", bad, "--out", fresh_path("tol")});
    EXPECT_EQ(r.code, 2) << bad << ": " << r.out;
    EXPECT_NE(r.out.find("--boundary-tol"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("allowed: a finite length > 0 in m"), std::string::npos) << r.out;
  }
}

}  // namespace
